#include "uavloc/mavlink/url.hpp"

#include <charconv>

namespace uavloc::mav {
namespace {

[[noreturn]] void bad(std::string_view url, const std::string& why) {
  throw UrlError("bad MAVLink URL '" + std::string(url) + "': " + why +
                 " (expected udpin://ADDR:PORT, udpout://HOST:PORT, tcp://HOST:PORT or "
                 "serial://DEVICE:BAUD)");
}

template <class T>
bool parse_uint(std::string_view s, T& out, T max) {
  uint64_t v = 0;
  auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc() || p != s.data() + s.size() || s.empty() || v > max) return false;
  out = static_cast<T>(v);
  return true;
}

}  // namespace

std::string Endpoint::str() const {
  switch (transport) {
    case Transport::kUdpIn: return "udpin://" + host + ":" + std::to_string(port);
    case Transport::kUdpOut: return "udpout://" + host + ":" + std::to_string(port);
    case Transport::kTcp: return "tcp://" + host + ":" + std::to_string(port);
    case Transport::kSerial: return "serial://" + device + ":" + std::to_string(baud);
  }
  return "?";
}

Endpoint parse_url(std::string_view url) {
  const auto sep = url.find("://");
  if (sep == std::string_view::npos) bad(url, "missing scheme");
  const std::string_view scheme = url.substr(0, sep);
  const std::string_view rest = url.substr(sep + 3);
  Endpoint e;
  if (scheme == "serial") {
    e.transport = Transport::kSerial;
    const auto colon = rest.rfind(':');
    std::string_view dev = rest;
    e.baud = 57600;
    if (colon != std::string_view::npos && colon > 0) {
      dev = rest.substr(0, colon);
      if (!parse_uint<uint32_t>(rest.substr(colon + 1), e.baud, 4'000'000) || e.baud == 0)
        bad(url, "baud rate must be a positive number");
    }
    if (dev.empty() || dev[0] != '/') bad(url, "serial device must be an absolute path");
    e.device = std::string(dev);
    return e;
  }
  if (scheme == "udpin") {
    e.transport = Transport::kUdpIn;
  } else if (scheme == "udpout") {
    e.transport = Transport::kUdpOut;
  } else if (scheme == "tcp") {
    e.transport = Transport::kTcp;
  } else {
    bad(url, "unknown scheme '" + std::string(scheme) + "'");
  }
  const auto colon = rest.rfind(':');
  if (colon == std::string_view::npos) bad(url, "missing :PORT");
  e.host = std::string(rest.substr(0, colon));
  if (e.host.empty()) {
    if (e.transport != Transport::kUdpIn) bad(url, "missing host");
    e.host = "0.0.0.0";
  }
  if (!parse_uint<uint16_t>(rest.substr(colon + 1), e.port, 65535) || e.port == 0)
    bad(url, "port must be 1..65535");
  return e;
}

}  // namespace uavloc::mav
