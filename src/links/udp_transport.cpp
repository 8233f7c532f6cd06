#include <arpa/inet.h>
#include <netdb.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "voxplore/core/error.hpp"
#include "voxplore/links/byte_transport.hpp"

namespace voxplore::links {
namespace {

sockaddr_in resolve(const std::string& host, int port, const char* what) {
  if (port < 0 || port > 65535) throw InvalidArgument(std::string("udp link: ") + what + " port " + std::to_string(port) + " outside 0..65535");
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(std::uint16_t(port));
  if (::inet_pton(AF_INET, host.c_str(), &a.sin_addr) == 1) return a;
  addrinfo hints{};
  hints.ai_family = AF_INET;
  hints.ai_socktype = SOCK_DGRAM;
  addrinfo* res = nullptr;
  const int rc = ::getaddrinfo(host.c_str(), nullptr, &hints, &res);
  if (rc != 0 || res == nullptr)
    throw InvalidArgument(std::string("udp link: ") + what + " host '" + host + "' does not resolve (" + ::gai_strerror(rc) + ")");
  a.sin_addr = reinterpret_cast<sockaddr_in*>(res->ai_addr)->sin_addr;
  ::freeaddrinfo(res);
  return a;
}

std::string text(const sockaddr_in& a) {
  char b[INET_ADDRSTRLEN] = {};
  ::inet_ntop(AF_INET, &a.sin_addr, b, sizeof(b));
  return std::string(b) + ":" + std::to_string(ntohs(a.sin_port));
}

}  // namespace

UdpTransport::UdpTransport(UdpSettings settings) : settings_(std::move(settings)) {
  static_assert(sizeof(peer_) >= sizeof(sockaddr_in), "peer storage too small");
  const sockaddr_in local = resolve(settings_.bind_host, settings_.bind_port, "bind");
  if (settings_.remote_port != 0) {
    const sockaddr_in remote = resolve(settings_.remote_host, settings_.remote_port, "remote");
    std::memcpy(peer_, &remote, sizeof(remote));
    peer_length_ = sizeof(remote);
    have_peer_ = true;
  }
  fd_ = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0);
  if (fd_ < 0) throw Error(std::string("udp link: cannot create a socket (") + std::strerror(errno) + ")");
  if (::bind(fd_, reinterpret_cast<const sockaddr*>(&local), sizeof(local)) != 0) {
    const std::string why = std::strerror(errno);
    ::close(fd_);
    fd_ = -1;
    throw Error("udp link: cannot bind " + text(local) + " (" + why + ")");
  }
  sockaddr_in bound{};
  socklen_t len = sizeof(bound);
  ::getsockname(fd_, reinterpret_cast<sockaddr*>(&bound), &len);
  bound_port_ = ntohs(bound.sin_port);
}

UdpTransport::~UdpTransport() {
  if (fd_ >= 0) ::close(fd_);
}

std::string UdpTransport::describe() const {
  std::string s = "udp " + settings_.bind_host + ":" + std::to_string(bound_port_) + " -> ";
  if (have_peer_) {
    sockaddr_in a{};
    std::memcpy(&a, peer_, sizeof(a));
    s += text(a);
  } else {
    s += "(whoever sends first)";
  }
  return s;
}

bool UdpTransport::write(const std::uint8_t* data, std::size_t n) {
  if (!have_peer_) {
    error_ = "udp link: no peer yet (nothing received)";
    return false;
  }
  const ssize_t w = ::sendto(fd_, data, n, MSG_NOSIGNAL, reinterpret_cast<const sockaddr*>(peer_), socklen_t(peer_length_));
  if (w == ssize_t(n)) return true;
  error_ = std::string("udp link: send failed (") + (w < 0 ? std::strerror(errno) : "short datagram") + ")";
  return false;
}

std::size_t UdpTransport::read(std::uint8_t* buffer, std::size_t capacity, double timeout_s) {
  pollfd p{fd_, POLLIN, 0};
  const int ms = timeout_s <= 0.0 ? 0 : timeout_s > 10.0 ? 10000 : int(timeout_s * 1000.0 + 0.999);
  if (::poll(&p, 1, ms) <= 0) return 0;
  sockaddr_in from{};
  socklen_t len = sizeof(from);
  const ssize_t n = ::recvfrom(fd_, buffer, capacity, 0, reinterpret_cast<sockaddr*>(&from), &len);
  if (n <= 0) {
    // ECONNREFUSED after a send to a closed port is reported here: the peer is not up yet.
    if (n < 0 && errno != EAGAIN && errno != EWOULDBLOCK) error_ = std::string("udp link: receive failed (") + std::strerror(errno) + ")";
    return 0;
  }
  if (settings_.remote_port == 0) {
    std::memcpy(peer_, &from, sizeof(from));
    peer_length_ = sizeof(from);
    have_peer_ = true;
  }
  return std::size_t(n);
}

}  // namespace voxplore::links
