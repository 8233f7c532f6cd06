// The flight-controller links' byte transports (src/links): a serial port over a
// pseudo-terminal (raw 8N1: every byte value passes unchanged both ways; the device vanishing
// and coming back at the same path is reopened), UDP on loopback (a fixed peer and a learned
// one; a port in use is a clear error), and the settings' validation.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <poll.h>
#include <stdlib.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include "voxplore/core/error.hpp"
#include "voxplore/links/byte_transport.hpp"

using namespace voxplore;
using namespace voxplore::links;
namespace fs = std::filesystem;

namespace {

/// A pseudo-terminal's master side; slave() is the path a serial port opens.
struct Pty {
  int master = -1;
  std::string slave_path;
  Pty() {
    master = ::posix_openpt(O_RDWR | O_NOCTTY);
    if (master < 0 || ::grantpt(master) != 0 || ::unlockpt(master) != 0) return;
    slave_path = ::ptsname(master);
  }
  ~Pty() { close(); }
  void close() {
    if (master >= 0) ::close(master);
    master = -1;
  }
  std::vector<std::uint8_t> readAll(std::size_t n, double timeout_s = 2.0) const {
    std::vector<std::uint8_t> out;
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    while (out.size() < n && std::chrono::steady_clock::now() < end) {
      pollfd p{master, POLLIN, 0};
      if (::poll(&p, 1, 50) <= 0) continue;
      std::uint8_t b[512];
      const ssize_t r = ::read(master, b, sizeof(b));
      if (r > 0) out.insert(out.end(), b, b + r);
    }
    return out;
  }
};

std::vector<std::uint8_t> readFrom(ByteTransport& t, std::size_t n, double timeout_s = 2.0) {
  std::vector<std::uint8_t> out;
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (out.size() < n && std::chrono::steady_clock::now() < end) {
    std::uint8_t b[512];
    const std::size_t r = t.read(b, sizeof(b), 0.05);
    out.insert(out.end(), b, b + r);
  }
  return out;
}

std::vector<std::uint8_t> everyByte() {
  std::vector<std::uint8_t> v;
  for (int round = 0; round < 4; ++round)
    for (int i = 0; i < 256; ++i) v.push_back(std::uint8_t(i));
  return v;
}

}  // namespace

TEST(SerialTransport, RawBytesPassBothWaysOverAPseudoTerminal) {
  Pty pty;
  ASSERT_FALSE(pty.slave_path.empty()) << "no pseudo-terminal";
  SerialTransport port(SerialSettings{pty.slave_path, 115200, true, 0.05});
  ASSERT_TRUE(port.isOpen()) << port.lastError();
  EXPECT_EQ(port.describe(), "serial " + pty.slave_path + " 115200 8N1");
  const std::vector<std::uint8_t> bytes = everyByte();  // CR, LF, XON, XOFF, ^C, ^D, 0xFF ...
  ASSERT_TRUE(port.write(bytes.data(), bytes.size())) << port.lastError();
  EXPECT_EQ(pty.readAll(bytes.size()), bytes);  // no output processing
  ASSERT_EQ(::write(pty.master, bytes.data(), bytes.size()), ssize_t(bytes.size()));
  EXPECT_EQ(readFrom(port, bytes.size()), bytes);  // no input processing, no echo
  EXPECT_TRUE(pty.readAll(1, 0.2).empty());
}

TEST(SerialTransport, ADeviceThatVanishesIsReopenedWhenItComesBack) {
  const fs::path dir = fs::temp_directory_path() / ("voxplore_serial_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const fs::path link = dir / "ttyFC";
  auto pty = std::make_unique<Pty>();
  ASSERT_FALSE(pty->slave_path.empty());
  fs::create_symlink(pty->slave_path, link);
  SerialTransport port(SerialSettings{link.string(), 921600, true, 0.05});
  ASSERT_TRUE(port.isOpen()) << port.lastError();
  const std::uint8_t hello[] = {0xFD, 1, 2, 3};
  ASSERT_EQ(::write(pty->master, hello, 4), 4);
  EXPECT_EQ(readFrom(port, 4).size(), 4u);
  // The device goes away (a USB adapter unplugged): reads notice and close it.
  pty.reset();
  fs::remove(link);
  std::uint8_t b[64];
  for (int i = 0; i < 20 && port.isOpen(); ++i) port.read(b, sizeof(b), 0.02);
  EXPECT_FALSE(port.isOpen());
  EXPECT_FALSE(port.lastError().empty());
  EXPECT_FALSE(port.write(hello, 4));
  // It comes back at the same path.
  pty = std::make_unique<Pty>();
  ASSERT_FALSE(pty->slave_path.empty());
  fs::create_symlink(pty->slave_path, link);
  const auto got = [&] {
    std::vector<std::uint8_t> out;
    for (int i = 0; i < 100 && out.size() < 4; ++i) {
      if (port.isOpen() && out.empty() && ::write(pty->master, hello, 4) != 4) break;
      const std::size_t n = port.read(b, sizeof(b), 0.02);
      out.insert(out.end(), b, b + n);
    }
    return out;
  }();
  EXPECT_TRUE(port.isOpen()) << port.lastError();
  EXPECT_EQ(port.reopenCount(), 1u);
  EXPECT_EQ(got, std::vector<std::uint8_t>(hello, hello + 4));
  fs::remove_all(dir);
}

TEST(SerialTransport, SettingsAreValidatedAndANonTerminalIsRefused) {
  EXPECT_THROW(SerialTransport(SerialSettings{"/dev/ttyS0", 12345, true, 0.5}), InvalidArgument);
  EXPECT_THROW(SerialTransport(SerialSettings{"", 115200, true, 0.5}), InvalidArgument);
  EXPECT_THROW(SerialTransport(SerialSettings{"/dev/ttyS0", 115200, true, 0.0}), InvalidArgument);
  SerialTransport null_port(SerialSettings{"/dev/null", 115200, true, 0.5});
  EXPECT_FALSE(null_port.isOpen());
  EXPECT_NE(null_port.lastError().find("not a terminal"), std::string::npos) << null_port.lastError();
  SerialTransport missing(SerialSettings{"/nonexistent/ttyACM9", 57600, true, 0.5});
  EXPECT_FALSE(missing.isOpen());
  EXPECT_NE(missing.lastError().find("cannot open"), std::string::npos) << missing.lastError();
  std::uint8_t b[4];
  EXPECT_EQ(missing.read(b, 4, 0.01), 0u);
  EXPECT_EQ(SerialTransport::speedOf(921600) != 0, true);
  EXPECT_EQ(SerialTransport::speedOf(100), 0u);
}

TEST(UdpTransport, DatagramsReachAFixedPeerAndALearnedOne) {
  UdpTransport fc(UdpSettings{"127.0.0.1", 0, "127.0.0.1", 0});  // answers whoever sends
  UdpTransport companion(UdpSettings{"127.0.0.1", 0, "127.0.0.1", fc.boundPort()});
  ASSERT_GT(fc.boundPort(), 0);
  std::uint8_t nothing[1] = {0};
  EXPECT_FALSE(fc.write(nothing, 1));  // no peer yet
  const std::vector<std::uint8_t> bytes = everyByte();
  ASSERT_TRUE(companion.write(bytes.data(), 280)) << companion.lastError();
  EXPECT_EQ(readFrom(fc, 280), std::vector<std::uint8_t>(bytes.begin(), bytes.begin() + 280));
  ASSERT_TRUE(fc.write(bytes.data() + 5, 100)) << fc.lastError();
  EXPECT_EQ(readFrom(companion, 100), std::vector<std::uint8_t>(bytes.begin() + 5, bytes.begin() + 105));
  EXPECT_NE(fc.describe().find("127.0.0.1:" + std::to_string(companion.boundPort())), std::string::npos) << fc.describe();
}

TEST(UdpTransport, APortInUseIsAClearError) {
  UdpTransport first(UdpSettings{"127.0.0.1", 0, "127.0.0.1", 0});
  try {
    UdpTransport second(UdpSettings{"127.0.0.1", first.boundPort(), "127.0.0.1", 0});
    FAIL() << "a second bind of the same port succeeded";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("cannot bind 127.0.0.1:" + std::to_string(first.boundPort())), std::string::npos) << e.what();
  }
  EXPECT_THROW(UdpTransport(UdpSettings{"127.0.0.1", 70000, "127.0.0.1", 0}), InvalidArgument);
}
