// Small shared helpers of the simulator's sparse grids and caches.
#pragma once

#include <cstddef>
#include <cstdint>

namespace voxplore::sim {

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

/// FNV-1a, 64 bits: the keys of cache files.
struct Fnv1a {
  std::uint64_t h = 0xcbf29ce484222325ull;
  void bytes(const void* p, std::size_t n) {
    const auto* b = static_cast<const unsigned char*>(p);
    for (std::size_t i = 0; i < n; ++i) h = (h ^ b[i]) * 0x100000001b3ull;
  }
  template <typename T>
  void value(const T& v) {
    bytes(&v, sizeof v);
  }
};

}  // namespace voxplore::sim
