#include <fcntl.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <termios.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <thread>

#include "voxplore/core/error.hpp"
#include "voxplore/links/byte_transport.hpp"

namespace voxplore::links {
namespace {

double monotonicS() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

int timeoutMs(double s) { return s <= 0.0 ? 0 : s > 10.0 ? 10000 : int(s * 1000.0 + 0.999); }

}  // namespace

unsigned SerialTransport::speedOf(int baud) {
  switch (baud) {
    case 9600: return B9600;
    case 19200: return B19200;
    case 38400: return B38400;
    case 57600: return B57600;
    case 115200: return B115200;
    case 230400: return B230400;
    case 460800: return B460800;
    case 500000: return B500000;
    case 576000: return B576000;
    case 921600: return B921600;
    case 1000000: return B1000000;
    case 1500000: return B1500000;
    case 2000000: return B2000000;
    case 3000000: return B3000000;
    case 4000000: return B4000000;
    default: return 0;
  }
}

SerialTransport::SerialTransport(SerialSettings settings) : settings_(std::move(settings)) {
  if (settings_.device.empty()) throw InvalidArgument("serial link: the device path is empty");
  if (speedOf(settings_.baud) == 0)
    throw InvalidArgument("serial link: baud rate " + std::to_string(settings_.baud) +
                          " is not a standard rate; allowed: 9600, 19200, 38400, 57600, 115200, 230400, 460800, 500000, 576000, "
                          "921600, 1000000, 1500000, 2000000, 3000000, 4000000");
  if (!(settings_.reopen_period_s > 0.0 && settings_.reopen_period_s <= 60.0))
    throw InvalidArgument("serial link: reopen_period_s " + std::to_string(settings_.reopen_period_s) + " outside (0, 60]");
  tryOpen();
}

SerialTransport::~SerialTransport() {
  if (fd_ >= 0) ::close(fd_);
}

std::string SerialTransport::describe() const {
  return "serial " + settings_.device + " " + std::to_string(settings_.baud) + " 8N1";
}

void SerialTransport::fail(const std::string& what) {
  error_ = settings_.device + ": " + what;
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  next_open_s_ = monotonicS() + settings_.reopen_period_s;
}

bool SerialTransport::tryOpen() {
  const int fd = ::open(settings_.device.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) {
    error_ = settings_.device + ": cannot open (" + std::strerror(errno) + ")";
    next_open_s_ = monotonicS() + settings_.reopen_period_s;
    return false;
  }
  fd_ = fd;
  if (!::isatty(fd)) {
    fail("not a terminal device");
    return false;
  }
  if (settings_.exclusive && ::ioctl(fd, TIOCEXCL) != 0) {
    fail(std::string("cannot take it exclusively (") + std::strerror(errno) + ")");
    return false;
  }
  termios t{};
  if (::tcgetattr(fd, &t) != 0) {
    fail(std::string("tcgetattr: ") + std::strerror(errno));
    return false;
  }
  // Raw bytes, 8 data bits, no parity, one stop bit, no flow control, the modem lines ignored.
  ::cfmakeraw(&t);
  t.c_cflag &= ~tcflag_t(PARENB | CSTOPB | CSIZE | CRTSCTS);
  t.c_cflag |= CS8 | CLOCAL | CREAD;
  t.c_iflag &= ~tcflag_t(IXON | IXOFF | IXANY);
  t.c_cc[VMIN] = 0;
  t.c_cc[VTIME] = 0;
  const speed_t speed = speedOf(settings_.baud);
  if (::cfsetispeed(&t, speed) != 0 || ::cfsetospeed(&t, speed) != 0 || ::tcsetattr(fd, TCSANOW, &t) != 0) {
    fail(std::string("cannot set ") + std::to_string(settings_.baud) + " 8N1 raw (" + std::strerror(errno) + ")");
    return false;
  }
  ::tcflush(fd, TCIOFLUSH);
  if (opens_++ > 0) ++reopens_;
  error_.clear();
  return true;
}

bool SerialTransport::write(const std::uint8_t* data, std::size_t n) {
  if (fd_ < 0 && !(monotonicS() >= next_open_s_ && tryOpen())) return false;
  std::size_t done = 0;
  const double give_up = monotonicS() + 0.1;
  while (done < n) {
    const ssize_t w = ::write(fd_, data + done, n - done);
    if (w > 0) {
      done += std::size_t(w);
      continue;
    }
    if (w < 0 && errno == EINTR) continue;
    if (w < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) {
      // The output queue is full (a slow baud rate): wait for room, briefly.
      const double left = give_up - monotonicS();
      if (left <= 0.0) {
        error_ = settings_.device + ": output queue full, " + std::to_string(n - done) + " bytes not sent";
        return false;
      }
      pollfd p{fd_, POLLOUT, 0};
      ::poll(&p, 1, timeoutMs(left));
      continue;
    }
    fail(std::string("write failed (") + (w < 0 ? std::strerror(errno) : "no progress") + ")");
    return false;
  }
  return true;
}

std::size_t SerialTransport::read(std::uint8_t* buffer, std::size_t capacity, double timeout_s) {
  if (fd_ < 0) {
    const double now = monotonicS();
    if (now < next_open_s_ || !tryOpen()) {
      // Away: wait out the timeout (or until the next attempt) without spinning.
      const double wait = std::min(timeout_s, std::max(0.0, next_open_s_ - now));
      if (wait > 0.0) std::this_thread::sleep_for(std::chrono::duration<double>(wait));
      return 0;
    }
  }
  pollfd p{fd_, POLLIN, 0};
  const int r = ::poll(&p, 1, timeoutMs(timeout_s));
  if (r < 0) {
    if (errno != EINTR) fail(std::string("poll failed (") + std::strerror(errno) + ")");
    return 0;
  }
  if (r == 0) return 0;
  if (p.revents & (POLLERR | POLLNVAL)) {
    fail("the device reported an error (gone?)");
    return 0;
  }
  const ssize_t n = ::read(fd_, buffer, capacity);
  if (n > 0) return std::size_t(n);
  if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR)) return 0;
  // Readable but nothing to read, or EIO: the other end hung up (USB unplugged, pty closed).
  fail(n == 0 ? "hung up" : std::string("read failed (") + std::strerror(errno) + ")");
  return 0;
}

}  // namespace voxplore::links
