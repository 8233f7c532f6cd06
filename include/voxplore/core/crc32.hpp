// CRC-32 (IEEE 802.3, reflected polynomial 0xEDB88320): the checksum of voxplore's binary
// files (map files, the simulator's caches).
#pragma once

#include <cstddef>
#include <cstdint>

namespace voxplore {

/// CRC-32 of n bytes; crc32("123456789", 9) == 0xCBF43926. Pass a previous result as `crc`
/// to continue over more bytes.
std::uint32_t crc32(const void* data, std::size_t n, std::uint32_t crc = 0);

}  // namespace voxplore
