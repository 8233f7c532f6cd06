// Internal bits of Voxel::flags (not part of the public map header): the map's own pending-
// change bits and the scratch bits an integrator sets during one update and clears before
// OccupancyMap::commitUpdate().
#pragma once

#include <cstddef>
#include <cstdint>

#include "voxplore/core/occupancy_map.hpp"

namespace voxplore {

constexpr std::uint8_t kScratchFlag = 1u << 1;
constexpr std::uint8_t kScratchFlag2 = 1u << 5;
/// The voxel's state changed since the last commit; bits 3–4 hold its state then.
constexpr std::uint8_t kPendingFlag = 1u << 2;
constexpr int kPendingStateShift = 3;
constexpr std::uint8_t kPendingStateMask = 3u << kPendingStateShift;

/// The integrators' access to the scratch bits of a map's voxels.
struct MapScratch {
  /// Sets scratch bit `bit` (kScratchFlag or kScratchFlag2) of voxel `linear`; returns
  /// whether it was already set.
  static bool testAndSet(OccupancyMap& map, std::size_t linear, std::uint8_t bit = kScratchFlag) {
    std::uint8_t& f = map.voxels_[linear].flags;
    const bool was = (f & bit) != 0;
    f = static_cast<std::uint8_t>(f | bit);
    return was;
  }
  static bool test(const OccupancyMap& map, std::size_t linear, std::uint8_t bit = kScratchFlag) {
    return (map.voxels_[linear].flags & bit) != 0;
  }
  static void clear(OccupancyMap& map, std::size_t linear, std::uint8_t bit = kScratchFlag) {
    map.voxels_[linear].flags &= static_cast<std::uint8_t>(~bit);
  }
};

}  // namespace voxplore
