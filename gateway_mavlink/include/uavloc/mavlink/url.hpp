#pragma once
// MAVLink transport URLs as ground stations name them (MAVSDK / mavproxy style):
//   udpin://ADDR:PORT     listen (default 0.0.0.0:14550); replies go to the last sender
//   udpout://HOST:PORT    send to HOST:PORT, receive on the same socket
//   tcp://HOST:PORT       client
//   serial://DEVICE:BAUD  e.g. serial:///dev/ttyACM0:57600 (baud default 57600)
#include <cstdint>
#include <stdexcept>
#include <string>
#include <string_view>

namespace uavloc::mav {

enum class Transport { kUdpIn, kUdpOut, kTcp, kSerial };

struct Endpoint {
  Transport transport = Transport::kUdpIn;
  std::string host;    // udp/tcp
  uint16_t port = 0;   // udp/tcp
  std::string device;  // serial
  uint32_t baud = 0;   // serial
  std::string str() const;
};

class UrlError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

// Throws UrlError naming the URL and what is wrong with it.
Endpoint parse_url(std::string_view url);

}  // namespace uavloc::mav
