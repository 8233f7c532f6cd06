// The harness of the MAVLink codec's receiving side (src/links/mavlink): bytes from a serial
// port or a UDP socket, as a hostile or broken peer would send them.
#include <algorithm>
#include <array>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>

#include "fuzz/harnesses.hpp"
#include "voxplore/links/mavlink/frame.hpp"
#include "voxplore/links/mavlink/messages.hpp"

namespace voxplore::fuzz {
namespace {

[[noreturn]] void finding(const std::string& what) {
  std::fprintf(stderr, "fuzz_mavlink: %s\n", what.c_str());
  std::abort();
}

}  // namespace

int fuzzMavlink(const std::uint8_t* data, std::size_t size) {
  using namespace voxplore::mavlink;
  if (size < 2 || size > (1u << 24)) return 0;
  // The first byte sets up the parser: bit 0 signing (bit 1: required), bit 2 an own address;
  // the second the size of the reads (1..64 bytes), so frames fall across reads everywhere.
  const std::uint8_t setup = data[0];
  const std::size_t read_size = std::size_t(data[1] % 64) + 1;
  data += 2;
  size -= 2;
  try {
    FrameParser parser;
    if (setup & 1) {
      SigningKey key;
      key.secret.fill(0x42);
      parser.enableSigning(key, (setup & 2) != 0, [] { return std::uint64_t(1796083200) * 1000000u; });
    }
    if (setup & 4) parser.setOwnAddress(1, 191);
    std::uint64_t delivered = 0;
    const auto check = [&](const Frame& f) {
      ++delivered;
      const MessageDef* def = MessageSet::standard().find(f.msgid);
      if (def == nullptr) finding("a frame of an unknown message delivered");
      if (f.version != 1 && f.version != 2) finding("a frame of version " + std::to_string(f.version));
      for (std::size_t i = f.length; i < kMaxPayload; ++i)
        if (f.payload[i] != 0) finding("a payload not zero-filled past its length");
      // Every payload byte belongs to one field: unpacking and packing again gives it back.
      std::array<std::uint8_t, 1024> object{};
      std::array<std::uint8_t, kMaxPayload> again{};
      def->unpack(f.payload.data(), object.data());
      def->pack(object.data(), again.data());
      if (!std::equal(again.begin(), again.begin() + std::ptrdiff_t(def->maxLength()), f.payload.begin()))
        finding(def->name() + ": pack(unpack(payload)) differs from the payload");
      if ((setup & 2) && (setup & 1) && !f.is_signed) finding("an unsigned frame delivered while signing is required");
    };
    for (std::size_t at = 0; at < size; at += read_size) {
      parser.push(data + at, std::min(read_size, size - at), check);
      if (parser.buffered() > kMaxFrameLength + 1) finding("the parser holds " + std::to_string(parser.buffered()) + " bytes");
    }
    const ParserStats& s = parser.stats();
    if (s.frames != delivered) finding("the frame count differs from the frames delivered");
    if (s.bytes != size) finding("the byte count differs from the bytes pushed");
  } catch (const std::exception& e) {
    finding(std::string("the parser threw: ") + e.what());
  }
  return 0;
}

}  // namespace voxplore::fuzz
