// The MAVLink checksum: CRC-16/MCRF4XX (the X.25 CRC without the final inversion),
// polynomial 0x1021 reflected, initial value 0xFFFF. checksum("123456789") == 0x6F91.
#pragma once

#include <cstddef>
#include <cstdint>

namespace voxplore::mavlink {

constexpr std::uint16_t kChecksumInit = 0xFFFF;

inline std::uint16_t checksumAccumulate(std::uint8_t byte, std::uint16_t crc) {
  std::uint8_t t = std::uint8_t(byte ^ std::uint8_t(crc & 0xFF));
  t = std::uint8_t(t ^ std::uint8_t(t << 4));
  return std::uint16_t((crc >> 8) ^ (std::uint16_t(t) << 8) ^ (std::uint16_t(t) << 3) ^ (std::uint16_t(t) >> 4));
}

inline std::uint16_t checksum(const void* data, std::size_t n, std::uint16_t crc = kChecksumInit) {
  const auto* p = static_cast<const std::uint8_t*>(data);
  for (std::size_t i = 0; i < n; ++i) crc = checksumAccumulate(p[i], crc);
  return crc;
}

}  // namespace voxplore::mavlink
