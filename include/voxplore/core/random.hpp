// Seeded random draws shared by every component.
//
// Every draw here is defined by the generator's raw output alone (a few integer operations
// and IEEE-rounded double operations on it), unlike std::uniform_*_distribution, whose
// algorithms the C++ standard leaves to each library. std::mt19937_64's output is itself fully specified, so
// a seed replays bit for bit on every platform and compiler.
#pragma once

#include <cstdint>
#include <random>

namespace voxplore {

/// splitmix64 (Steele, Lea & Flood 2014) of a seed and a stream index: statistically
/// independent sub-seeds, one per random stream of a run, from one user seed.
inline std::uint64_t subSeed(std::uint64_t seed, std::uint64_t stream) {
  std::uint64_t z = seed + 0x9E3779B97F4A7C15ull * (stream + 1);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

/// subSeed() folded to 32 bits (high half xor low half), for generators seeded with 32 bits
/// such as ompl::RNG's std::mt19937.
inline std::uint32_t subSeed32(std::uint64_t seed, std::uint64_t stream) {
  const std::uint64_t z = subSeed(seed, stream);
  return static_cast<std::uint32_t>(z ^ (z >> 32));
}

/// Uniform integer in [0, n), n > 0, by masking to the next power of two and rejecting:
/// unbiased, and on average fewer than two draws.
inline std::uint64_t uniformBelow(std::mt19937_64& rng, std::uint64_t n) {
  std::uint64_t mask = n - 1;
  for (int s = 1; s < 64; s *= 2) mask |= mask >> s;
  while (true) {
    const std::uint64_t v = rng() & mask;
    if (v < n) return v;
  }
}

/// Uniform double in [0, 1): the top 53 bits of one draw, scaled exactly.
inline double uniform01(std::mt19937_64& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }

/// Uniform double in (0, 1]: the top 53 bits k of one draw, plus one half, times 2^-53.
/// Never 0, so its logarithm is finite. From k = 2^52 on (values ≥ 1/2) the half rounds to
/// even, so the largest k gives exactly 1. (The signed conversion only converts faster; the
/// value is the same.)
/// Any generator of 64-bit words (std::mt19937_64, the depth noise's xoshiro256++).
template <class Generator>
inline double uniformOpen01(Generator& rng) {
  return (static_cast<double>(static_cast<std::int64_t>(rng() >> 11)) + 0.5) * 0x1.0p-53;
}

}  // namespace voxplore
