// Keys of sparse integer grid cells (hash maps of blocks, points and cells).
#pragma once

#include <cstdint>

namespace voxplore {

/// Key of an integer grid cell: 21 bits per axis, offset so that indices in ±2^20 fit.
inline std::uint64_t packCell(std::int64_t x, std::int64_t y, std::int64_t z) {
  constexpr std::int64_t kOffset = 1 << 20;
  constexpr std::uint64_t kMask = (1u << 21) - 1u;
  return (static_cast<std::uint64_t>(x + kOffset) & kMask) | ((static_cast<std::uint64_t>(y + kOffset) & kMask) << 21) |
         ((static_cast<std::uint64_t>(z + kOffset) & kMask) << 42);
}

/// Inverse of packCell().
inline void unpackCell(std::uint64_t k, std::int64_t* x, std::int64_t* y, std::int64_t* z) {
  constexpr std::int64_t kOffset = 1 << 20;
  constexpr std::uint64_t kMask = (1u << 21) - 1u;
  *x = static_cast<std::int64_t>(k & kMask) - kOffset;
  *y = static_cast<std::int64_t>((k >> 21) & kMask) - kOffset;
  *z = static_cast<std::int64_t>((k >> 42) & kMask) - kOffset;
}

}  // namespace voxplore
