#pragma once
// A UDP socket for MAVLink links (udpin: bound, replies to the last sender; udpout: sends to a
// fixed peer). RAII over the fd; errors throw std::system_error naming the address.
#include <netinet/in.h>

#include <chrono>
#include <cstdint>
#include <optional>
#include <string>

namespace uavloc::net {

class UdpSocket {
 public:
  UdpSocket();  // unbound IPv4 datagram socket
  ~UdpSocket();
  UdpSocket(const UdpSocket&) = delete;
  UdpSocket& operator=(const UdpSocket&) = delete;

  void bind(const std::string& addr, uint16_t port);
  void set_peer(const std::string& host, uint16_t port);  // where send() goes
  bool has_peer() const { return peer_.has_value(); }
  // Sends to the peer (the last sender when none was set); returns false when there is none.
  bool send(const uint8_t* data, size_t n);
  // Waits up to timeout for a datagram; returns its size (0 on timeout). Remembers the sender
  // as peer when `learn_peer` (udpin).
  size_t recv(uint8_t* buf, size_t cap, std::chrono::milliseconds timeout, bool learn_peer);
  int fd() const { return fd_; }

 private:
  int fd_;
  std::optional<sockaddr_in> peer_;
};

// Resolves an IPv4 address or host name (getaddrinfo).
sockaddr_in resolve_ipv4(const std::string& host, uint16_t port);

}  // namespace uavloc::net
