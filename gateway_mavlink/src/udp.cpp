#include "uavloc/mavlink/udp.hpp"

#include <netdb.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <system_error>

namespace uavloc::net {

sockaddr_in resolve_ipv4(const std::string& host, uint16_t port) {
  addrinfo hints{};
  hints.ai_family = AF_INET;
  hints.ai_socktype = SOCK_DGRAM;
  addrinfo* res = nullptr;
  if (int rc = getaddrinfo(host.c_str(), nullptr, &hints, &res); rc != 0 || !res) {
    throw std::system_error(EINVAL, std::generic_category(),
                            "cannot resolve '" + host + "': " + gai_strerror(rc));
  }
  sockaddr_in a;
  std::memcpy(&a, res->ai_addr, sizeof a);
  freeaddrinfo(res);
  a.sin_port = htons(port);
  return a;
}

UdpSocket::UdpSocket() : fd_(::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0)) {
  if (fd_ < 0) throw std::system_error(errno, std::generic_category(), "socket");
}

UdpSocket::~UdpSocket() { ::close(fd_); }

void UdpSocket::bind(const std::string& addr, uint16_t port) {
  const int one = 1;
  ::setsockopt(fd_, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
  const sockaddr_in a = resolve_ipv4(addr, port);
  if (::bind(fd_, reinterpret_cast<const sockaddr*>(&a), sizeof a) != 0) {
    throw std::system_error(errno, std::generic_category(),
                            "bind udp " + addr + ":" + std::to_string(port));
  }
}

void UdpSocket::set_peer(const std::string& host, uint16_t port) { peer_ = resolve_ipv4(host, port); }

bool UdpSocket::send(const uint8_t* data, size_t n) {
  if (!peer_) return false;
  const ssize_t r = ::sendto(fd_, data, n, 0, reinterpret_cast<const sockaddr*>(&*peer_), sizeof *peer_);
  return r == static_cast<ssize_t>(n);
}

size_t UdpSocket::recv(uint8_t* buf, size_t cap, std::chrono::milliseconds timeout, bool learn_peer) {
  pollfd p{fd_, POLLIN, 0};
  const int r = ::poll(&p, 1, static_cast<int>(timeout.count()));
  if (r <= 0) return 0;
  sockaddr_in from{};
  socklen_t len = sizeof from;
  const ssize_t n = ::recvfrom(fd_, buf, cap, 0, reinterpret_cast<sockaddr*>(&from), &len);
  if (n <= 0) return 0;
  if (learn_peer) peer_ = from;
  return static_cast<size_t>(n);
}

}  // namespace uavloc::net
