// Settings of the occupancy map (thesis §2.4, DESIGN §4.1).
#pragma once

#include "voxplore/core/pose.hpp"

namespace voxplore {

/// Grid limits validate() enforces: voxels per axis, voxels in all.
constexpr double kMaxVoxelsPerAxis = 16384.0;
constexpr double kMaxVoxels = 4.0e9;

/// What a depth reading that is not a measurement means (DESIGN §4.1, docs/decisions.md). A
/// reading d is valid when d > 0, d ≥ d_min and d < d_max. Otherwise it is "no return"
/// (nothing within d_max along its ray: the pixel clears its ray out to d_max) or invalid
/// (no information: ignored), by this policy:
///   0                   no return if zero_is_no_return (the simulator), else invalid (a real
///                       sensor writes 0 where it could not measure);
///   finite, ≥ d_max     no return if beyond_range_is_no_return, else invalid (a real
///                       sensor's far readings are noise; a saturation code such as 65535 mm
///                       decodes to one of these);
///   below d_min, NaN, ±inf, negative: always invalid.
/// IntegrationStats counts each kind per frame.
struct DepthPixelPolicy {
  bool zero_is_no_return = true;
  bool beyond_range_is_no_return = true;

  /// The simulator's camera: 0 and readings at or beyond d_max mean "nothing within range".
  static DepthPixelPolicy simulator() { return {true, true}; }
  /// A real depth sensor: neither is known to mean "nothing there"; nothing clears without a
  /// measured surface behind it.
  static DepthPixelPolicy realSensor() { return {false, false}; }
  bool operator==(const DepthPixelPolicy& o) const {
    return zero_is_no_return == o.zero_is_no_return && beyond_range_is_no_return == o.beyond_range_is_no_return;
  }
};

struct MapConfig {
  Vec3 box_min_W = Vec3(-5.0, -5.0, 0.0);  ///< exploration box, world frame, metres
  Vec3 box_max_W = Vec3(5.0, 5.0, 3.0);
  double resolution_m = 0.1;               ///< voxel edge r (thesis: 0.1 m, 0.2 m large scenes)
  double truncation_voxels = 3.0;          ///< D_trunc = truncation_voxels · r (thesis: 3r)
  int weight_cap = 1000;                   ///< cap of the TSDF running-average weight
  /// Which readings are "no return" and clear their ray out to d_max, and which are invalid.
  /// The simulator's by default; DepthPixelPolicy::realSensor() for a real sensor, whose 0
  /// also means "could not measure" (glare, black surfaces, too close). Stored in map files.
  DepthPixelPolicy depth_pixels = DepthPixelPolicy::simulator();
  /// Original-code frontier variant: a frontier must also have no occupied 6-neighbour.
  bool frontier_requires_no_occupied_neighbour = false;

  double truncationM() const { return truncation_voxels * resolution_m; }

  /// Throws InvalidArgument naming the field, its value and the allowed range.
  void validate() const;
};

}  // namespace voxplore
