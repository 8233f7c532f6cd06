// Settings of the occupancy map (thesis §2.4, DESIGN §4.1).
#pragma once

#include "voxplore/core/pose.hpp"

namespace voxplore {

/// Grid limits validate() enforces: voxels per axis, voxels in all.
constexpr double kMaxVoxelsPerAxis = 16384.0;
constexpr double kMaxVoxels = 4.0e9;

struct MapConfig {
  Vec3 box_min_W = Vec3(-5.0, -5.0, 0.0);  ///< exploration box, world frame, metres
  Vec3 box_max_W = Vec3(5.0, 5.0, 3.0);
  double resolution_m = 0.1;               ///< voxel edge r (thesis: 0.1 m, 0.2 m large scenes)
  double truncation_voxels = 3.0;          ///< D_trunc = truncation_voxels · r (thesis: 3r)
  int weight_cap = 1000;                   ///< cap of the TSDF running-average weight
  /// A pixel with no return (0 or ≥ d_max) means "nothing closer than d_max" and clears its
  /// frustum up to d_max. True for the simulator; set false for sensors whose no-return also
  /// means "could not measure" (glare, black surfaces).
  bool no_return_is_far = true;
  /// Original-code frontier variant: a frontier must also have no occupied 6-neighbour.
  bool frontier_requires_no_occupied_neighbour = false;

  double truncationM() const { return truncation_voxels * resolution_m; }

  /// Throws InvalidArgument naming the field, its value and the allowed range.
  void validate() const;
};

}  // namespace voxplore
