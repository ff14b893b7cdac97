#include "uavloc/mavlink/signing.hpp"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <iterator>
#include <stdexcept>

namespace uavloc::mav {
namespace {

constexpr int64_t kSigningEpochUnixS = 1420070400;  // 2015-01-01T00:00:00Z

int hex_value(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

// The library calls this for an unsigned frame and for a signed frame that failed its check;
// mavlink_signature_check sets last_status on every path, and the decoder resets it to NONE before
// each byte, so NONE here means "unsigned". Only unsigned frames are let through: a wrong
// signature or a replay stays rejected.
bool accept_unsigned(const mavlink_status_t* status, uint32_t /*msgid*/) {
  return status->signing != nullptr && status->signing->last_status == MAVLINK_SIGNING_STATUS_NONE;
}

}  // namespace

SigningKey parse_signing_key(std::string_view s) {
  SigningKey key{};
  if (s.size() == key.size()) {  // raw bytes (64 hex digits are never 32 bytes long)
    std::copy(s.begin(), s.end(), key.begin());
    return key;
  }
  const auto space = [](char c) { return std::isspace(static_cast<unsigned char>(c)) != 0; };
  while (!s.empty() && space(s.front())) s.remove_prefix(1);
  while (!s.empty() && space(s.back())) s.remove_suffix(1);
  if (s.size() != 2 * key.size()) {
    throw std::invalid_argument("expected 32 raw bytes or 64 hex digits, got " + std::to_string(s.size()) +
                                " bytes");
  }
  for (size_t i = 0; i < key.size(); ++i) {
    const int hi = hex_value(s[2 * i]), lo = hex_value(s[2 * i + 1]);
    if (hi < 0 || lo < 0) {
      throw std::invalid_argument("64 characters but not hex digits (expected 32 raw bytes or 64 hex digits)");
    }
    key[i] = static_cast<uint8_t>(hi << 4 | lo);
  }
  return key;
}

SigningKey load_signing_key(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw std::runtime_error("signing key " + path + ": cannot open (" + std::strerror(errno) + ")");
  const std::string contents((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  if (f.bad()) throw std::runtime_error("signing key " + path + ": read error");
  try {
    const SigningKey key = parse_signing_key(contents);
    if (std::all_of(key.begin(), key.end(), [](uint8_t b) { return b == 0; })) {
      // All zeros is SETUP_SIGNING's "disable signing": never a real key.
      throw std::invalid_argument("the key is all zeros");
    }
    return key;
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error("signing key " + path + ": " + e.what());
  }
}

uint64_t signing_timestamp(int64_t unix_ns) {
  const int64_t since = unix_ns - kSigningEpochUnixS * 1'000'000'000;
  return since > 0 ? static_cast<uint64_t>(since / 10'000) : 0;
}

const char* to_string(SigningReject r) {
  switch (r) {
    case SigningReject::kUnsigned: return "unsigned";
    case SigningReject::kBadSignature: return "bad signature";
    case SigningReject::kReplay: return "replayed (timestamp not newer than its stream's last)";
    case SigningReject::kStaleTimestamp: return "stale timestamp (a new stream > 1 min behind our clock)";
    case SigningReject::kTooManyStreams: return "too many signing streams";
  }
  return "?";
}

Signing::Signing(const SigningKey& key, uint8_t link_id, bool require_signed, int64_t unix_ns_now) {
  std::copy(key.begin(), key.end(), state_.secret_key);
  state_.link_id = link_id;
  state_.flags = MAVLINK_SIGNING_FLAG_SIGN_OUTGOING;
  state_.accept_unsigned_callback = require_signed ? nullptr : accept_unsigned;
  state_.timestamp = signing_timestamp(unix_ns_now);
}

void Signing::advance_clock(int64_t unix_ns) {
  state_.timestamp = std::max(state_.timestamp, signing_timestamp(unix_ns));
}

void Signing::attach(mavlink_status_t& status) {
  status.signing = &state_;
  status.signing_streams = &streams_;
}

}  // namespace uavloc::mav
