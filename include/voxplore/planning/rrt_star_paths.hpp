// Collision-free paths from the drone to each exploration goal with RRT* (thesis §2.5.4,
// DESIGN §4.4). OMPL does the planning; this header stays OMPL-free (pimpl) so that linking
// voxplore::planning does not drag OMPL's headers into users' code.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "voxplore/core/distance_field.hpp"
#include "voxplore/core/occupancy_map.hpp"
#include "voxplore/core/pose.hpp"

namespace voxplore {

struct RrtStarConfig {
  /// A state is valid when the distance field there is ≥ this (DESIGN: the mav radius).
  double collision_radius_m = 0.3;
  /// Longest edge RRT* adds to its tree (thesis/original: 1.5 m).
  double range_m = 1.5;
  /// Planning time per goal and per try when max_iterations == 0 (thesis §2.5.4: 5 ms).
  double budget_s = 0.005;
  /// Extra tries, each one more budget on the same tree, while only an approximate path exists.
  int retries = 1;
  /// Goal region radius: the path end may be this far from the goal (d_max / 2, thesis §2.5.4).
  double goal_radius_m = 2.5;
  /// The line of sight from the path end to the goal may not be steeper than this (original code).
  double goal_elevation_max_rad = 0.4;
  /// 0: stop each try on the time budget. > 0: stop each try after exactly this many RRT*
  /// iterations instead, ignoring time — the deterministic mode (bit-for-bit replays).
  int max_iterations = 0;
  /// Shorten the result with OMPL's PathSimplifier (the simplified path is re-checked).
  bool simplify = true;
  /// Stop a try at the first path that reaches the goal region (thesis §2.5.4, step 6) rather
  /// than spending the whole budget improving it (RRT*'s asymptotic optimisation).
  bool stop_at_first_exact = true;
  /// Fraction of RRT* samples drawn in the goal ball instead of the whole box (OMPL's default).
  double goal_bias = 0.05;
  /// An invalid start (too close to an obstacle) is moved to the nearest valid point within
  /// this distance; 0 disables the recovery. A hovering drone's start is always invalid: its
  /// camera never sees right above or under it (two unknown cones meet at the camera, vertical
  /// field ±37°), and the nearest point 0.48 m clear of them lies 0.8 m to the side.
  double start_recovery_radius_m = 1.0;
  /// States keep the collision radius from the faces of the map box too (the box bounds the
  /// flight, and a floor lying on its bottom face is only partly in the map).
  bool box_faces_are_obstacles = true;

  /// Throws InvalidArgument naming the field, its value and the allowed range.
  void validate() const;
};

enum class PathStatus : std::uint8_t {
  kExact = 0,        ///< the path ends in the goal region (distance, line of sight, elevation)
  kApproximate = 1,  ///< the path ends at the tree node closest to the goal (thesis §2.5.4)
  kNoPath = 2,       ///< the tree never left the start (boxed in by obstacles)
  kStartBlocked = 3, ///< the start is invalid and no valid point lies within the recovery radius
  kInvalidInput = 4, ///< non-finite start or goal, start outside the map box, or a stale field
};

/// Short English name of a status ("exact", "approximate", ...).
const char* pathStatusName(PathStatus status);

struct PathResult {
  /// Waypoints in the world frame, from the start to the path end. When start_recovered, the
  /// first segment goes from the requested start to the recovered one (it is where the drone
  /// is, so it is kept; that segment is free of occupied voxels but has less clearance).
  std::vector<Vec3> waypoints_W;
  bool exact = false;                ///< the path end is in the goal region
  bool found = false;                ///< waypoints_W holds a usable path (exact or approximate)
  double length_m = 0.0;             ///< polyline length of waypoints_W
  double distance_to_goal_m = 0.0;   ///< ‖path end − goal‖ (infinity when !found)
  PathStatus status = PathStatus::kNoPath;
  bool start_recovered = false;      ///< the start was invalid and was moved
  Vec3 start_used_W = Vec3::Zero();  ///< the start RRT* planned from (recovered or requested)
  unsigned int iterations = 0;       ///< RRT* iterations over all tries
  int tries = 0;                     ///< solve calls made (1 + retries used)
  bool simplified = false;           ///< the PathSimplifier result was kept
};

/// RRT* in R³ over the map box (thesis §2.5.4): valid states keep `collision_radius_m` from
/// every occupied or unknown voxel (the distance field), motions are checked voxel by voxel,
/// and the goal region of goal g is {p : ‖p − g‖ ≤ goal_radius, no occupied voxel on p→g,
/// elevation of p→g ≤ goal_elevation_max}.
///
/// Holds references to `map` and `edf`: both must outlive this object, may change between
/// plan() calls (the field must then be up to date with the map) but not during one.
/// plan() is const and reentrant: concurrent calls share only immutable data.
class RrtStarPaths {
 public:
  /// Validates `config` and that `edf` was computed on a grid of the map's size (throws
  /// InvalidArgument otherwise).
  RrtStarPaths(const OccupancyMap& map, const DistanceField& edf, const RrtStarConfig& config);
  ~RrtStarPaths();
  RrtStarPaths(const RrtStarPaths&) = delete;
  RrtStarPaths& operator=(const RrtStarPaths&) = delete;
  RrtStarPaths(RrtStarPaths&&) noexcept;
  RrtStarPaths& operator=(RrtStarPaths&&) noexcept;

  const RrtStarConfig& config() const;

  /// Plans from start_W towards goal_W. Never throws for planning failures (they are normal
  /// in exploration): see PathResult::status. With max_iterations > 0 the same (start, goal,
  /// seed, map) gives the same path bit for bit.
  PathResult plan(const Vec3& start_W, const Vec3& goal_W, std::uint64_t seed) const;

  /// True when p_W is a valid state (distance field ≥ collision radius).
  bool isValid(const Vec3& p_W) const;
  /// True when every voxel the segment a→b touches is valid (the planner's motion check).
  bool isMotionValid(const Vec3& a_W, const Vec3& b_W) const;
  /// True when p_W is in the goal region of goal_W.
  bool inGoalRegion(const Vec3& p_W, const Vec3& goal_W) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace voxplore
