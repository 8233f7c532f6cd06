// Byte streams to a flight controller: a serial port (termios) and UDP. The MAVLink link reads
// and writes through this interface, so that it runs unchanged over a UART, a USB CDC device,
// a pseudo-terminal (the simulator's emulated flight controller) or PX4 SITL's UDP ports.
//
// Nothing here throws once constructed: a device that disappears is closed, reported, and
// opened again by later calls; errors are kept as text for the link's status.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

namespace voxplore::links {

class ByteTransport {
 public:
  virtual ~ByteTransport() = default;
  /// Writes every byte or none that it can help (false: not open or the write failed; the
  /// reason is in lastError()). Never blocks longer than the port's own output queue allows.
  virtual bool write(const std::uint8_t* data, std::size_t n) = 0;
  /// Waits up to timeout_s for bytes and reads at most `capacity`: the count read, 0 on
  /// timeout or while the device is away (it is reopened here, at most every reopen period).
  virtual std::size_t read(std::uint8_t* buffer, std::size_t capacity, double timeout_s) = 0;
  virtual bool isOpen() const = 0;
  /// "serial /dev/ttyUSB0 921600 8N1", "udp 0.0.0.0:14540 -> 127.0.0.1:14580".
  virtual std::string describe() const = 0;
  virtual std::string lastError() const = 0;
  /// Times the device was (re)opened after the first.
  virtual std::uint64_t reopenCount() const = 0;
};

struct SerialSettings {
  std::string device;       ///< e.g. /dev/ttyACM0, /dev/serial/by-id/...
  int baud = 921600;        ///< one of the standard rates 9600 .. 4000000
  bool exclusive = true;    ///< TIOCEXCL: no second process opens the port
  double reopen_period_s = 0.5;
};

/// Raw 8N1 without flow control. Validates the settings (throws InvalidArgument for an
/// unsupported baud rate or an empty device); a device that cannot be opened yet is retried.
class SerialTransport final : public ByteTransport {
 public:
  explicit SerialTransport(SerialSettings settings);
  ~SerialTransport() override;
  SerialTransport(const SerialTransport&) = delete;
  SerialTransport& operator=(const SerialTransport&) = delete;

  bool write(const std::uint8_t* data, std::size_t n) override;
  std::size_t read(std::uint8_t* buffer, std::size_t capacity, double timeout_s) override;
  bool isOpen() const override { return fd_ >= 0; }
  std::string describe() const override;
  std::string lastError() const override { return error_; }
  std::uint64_t reopenCount() const override { return reopens_; }

  /// The termios speed constant of a baud rate, or 0 when it has none.
  static unsigned speedOf(int baud);

 private:
  bool tryOpen();
  void fail(const std::string& what);

  SerialSettings settings_;
  int fd_ = -1;
  std::string error_;
  std::uint64_t opens_ = 0, reopens_ = 0;
  double next_open_s_ = 0.0;
};

struct UdpSettings {
  std::string bind_host = "0.0.0.0";
  int bind_port = 14540;          ///< PX4 SITL sends its offboard API stream here
  std::string remote_host = "127.0.0.1";
  int remote_port = 14580;        ///< and listens here; 0: answer whoever sent last
};

class UdpTransport final : public ByteTransport {
 public:
  /// Binds at once (throws Error naming the address when it cannot, e.g. a port in use).
  explicit UdpTransport(UdpSettings settings);
  ~UdpTransport() override;
  UdpTransport(const UdpTransport&) = delete;
  UdpTransport& operator=(const UdpTransport&) = delete;

  bool write(const std::uint8_t* data, std::size_t n) override;
  std::size_t read(std::uint8_t* buffer, std::size_t capacity, double timeout_s) override;
  bool isOpen() const override { return fd_ >= 0; }
  std::string describe() const override;
  std::string lastError() const override { return error_; }
  std::uint64_t reopenCount() const override { return 0; }
  /// The port bound (the one asked for, or the one the system chose for 0).
  int boundPort() const { return bound_port_; }

 private:
  UdpSettings settings_;
  int fd_ = -1;
  int bound_port_ = 0;
  bool have_peer_ = false;
  unsigned char peer_[128] = {};  ///< sockaddr_storage of the remote
  unsigned peer_length_ = 0;
  std::string error_;
};

}  // namespace voxplore::links
