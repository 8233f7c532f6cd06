// A WebSocket client for the suites, written from RFC 6455 and the Foxglove protocol's
// description: the handshake with the subprotocol, masked frames out, frames in (with the
// extended lengths), and a receive buffer that can be made small so that the client stalls.
#pragma once

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>

namespace voxplore::test {

struct Frame {
  int opcode = -1;  // -1: nothing within the time allowed; -2: the connection ended
  std::string payload;
};

class WsClient {
 public:
  /// Connects and sends the handshake; `rcvbuf` > 0 shrinks the receive buffer first.
  WsClient(std::uint16_t port, const std::string& subprotocol = "foxglove.websocket.v1", int rcvbuf = 0) {
    fd_ = ::socket(AF_INET, SOCK_STREAM, 0);
    if (rcvbuf > 0) ::setsockopt(fd_, SOL_SOCKET, SO_RCVBUF, &rcvbuf, sizeof rcvbuf);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_port = htons(port);
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    connected_ = ::connect(fd_, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0;
    std::string req = "GET / HTTP/1.1\r\nHost: 127.0.0.1:" + std::to_string(port) +
                      "\r\nUpgrade: websocket\r\nConnection: Upgrade\r\nSec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\n"
                      "Sec-WebSocket-Version: 13\r\n";
    if (!subprotocol.empty()) req += "Sec-WebSocket-Protocol: " + subprotocol + "\r\n";
    req += "\r\n";
    sendAll(req);
  }
  ~WsClient() { ::close(fd_); }

  /// The HTTP response head.
  std::string response(int timeout_ms = 5000) {
    const auto end = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeout_ms);
    while (buf_.find("\r\n\r\n") == std::string::npos && std::chrono::steady_clock::now() < end)
      if (!fill(50)) break;
    const std::size_t p = buf_.find("\r\n\r\n");
    if (p == std::string::npos) return {};
    std::string head = buf_.substr(0, p);
    buf_.erase(0, p + 4);
    return head;
  }

  void send(int opcode, const std::string& payload) {
    std::string f;
    f.push_back(static_cast<char>(0x80 | opcode));
    const unsigned char mask[4] = {0x12, 0x34, 0x56, 0x78};
    if (payload.size() < 126) {
      f.push_back(static_cast<char>(0x80 | payload.size()));
    } else if (payload.size() < 65536) {
      f.push_back(static_cast<char>(0x80 | 126));
      f.push_back(static_cast<char>(payload.size() >> 8));
      f.push_back(static_cast<char>(payload.size() & 0xFF));
    } else {
      f.push_back(static_cast<char>(0x80 | 127));
      for (int i = 7; i >= 0; --i) f.push_back(static_cast<char>((static_cast<std::uint64_t>(payload.size()) >> (8 * i)) & 0xFF));
    }
    f.append(reinterpret_cast<const char*>(mask), 4);
    for (std::size_t i = 0; i < payload.size(); ++i) f.push_back(static_cast<char>(payload[i] ^ mask[i % 4]));
    sendAll(f);
  }
  void sendJson(const nlohmann::json& j) { send(0x1, j.dump()); }

  Frame read(int timeout_ms = 5000) {
    const auto end = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeout_ms);
    for (;;) {
      if (buf_.size() >= 2) {
        const auto b1 = static_cast<unsigned char>(buf_[1]);
        std::size_t len = b1 & 0x7F, head = 2;
        if (len == 126 && buf_.size() >= 4) {
          len = (std::size_t(static_cast<unsigned char>(buf_[2])) << 8) | static_cast<unsigned char>(buf_[3]);
          head = 4;
        } else if (len == 127 && buf_.size() >= 10) {
          len = 0;
          for (int i = 0; i < 8; ++i) len = (len << 8) | static_cast<unsigned char>(buf_[2 + i]);
          head = 10;
        } else if (len >= 126) {
          head = 0;
        }
        if (head && buf_.size() >= head + len) {
          Frame f{static_cast<unsigned char>(buf_[0]) & 0x0F, buf_.substr(head, len)};
          buf_.erase(0, head + len);
          return f;
        }
      }
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(end - std::chrono::steady_clock::now()).count();
      bool got = false;
      if (!fill(static_cast<int>(std::max<long long>(0, std::min<long long>(50, left))), &got)) return Frame{-2, {}};
      if (!got && left <= 0) return Frame{};
    }
  }
  /// The next text frame's JSON (skipping binary frames when `skip_binary`).
  nlohmann::json readJson(int timeout_ms = 5000) {
    for (;;) {
      const Frame f = read(timeout_ms);
      if (f.opcode == 0x1) return nlohmann::json::parse(f.payload);
      if (f.opcode != 0x2) return nlohmann::json();
    }
  }
  bool connected() const { return connected_; }

 private:
  void sendAll(const std::string& s) {
    std::size_t off = 0;
    while (off < s.size()) {
      const ssize_t n = ::send(fd_, s.data() + off, s.size() - off, MSG_NOSIGNAL);
      if (n <= 0) return;
      off += static_cast<std::size_t>(n);
    }
  }
  /// False when the peer closed; `got`: bytes arrived.
  bool fill(int timeout_ms, bool* got = nullptr) {
    pollfd p{fd_, POLLIN, 0};
    if (::poll(&p, 1, timeout_ms) <= 0) return true;
    char b[65536];
    const ssize_t n = ::recv(fd_, b, sizeof b, 0);
    if (n <= 0) return false;
    buf_.append(b, static_cast<std::size_t>(n));
    if (got) *got = true;
    return true;
  }
  int fd_ = -1;
  bool connected_ = false;
  std::string buf_;
};

/// Polls `f` every 10 ms for up to 5 s.
template <typename F>
bool eventually(F f) {
  for (int i = 0; i < 500; ++i) {
    if (f()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return false;
}

}  // namespace voxplore::test
