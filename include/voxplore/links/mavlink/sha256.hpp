// SHA-256 (FIPS 180-4), for MAVLink v2 message signing: the signature is the first 48 bits of
// SHA-256 over the secret key and the frame.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

namespace voxplore::mavlink {

class Sha256 {
 public:
  using Digest = std::array<std::uint8_t, 32>;

  Sha256();
  void update(const void* data, std::size_t n);
  /// The digest of everything updated so far; the object is spent afterwards (reset() it).
  Digest finish();
  void reset();

  static Digest of(const void* data, std::size_t n);

 private:
  void block(const std::uint8_t* p);

  std::array<std::uint32_t, 8> h_{};
  std::array<std::uint8_t, 64> buffer_{};
  std::size_t buffered_ = 0;
  std::uint64_t length_bytes_ = 0;
};

}  // namespace voxplore::mavlink
