// The OctoMap (Hornung et al., Autonomous Robots 2013; Debian's liboctomap 1.9) that NBVP and
// AEP read, as their public code and FLYBO keep it (thesis §3.3.4: "NBVP depends inherently on
// OctoMap"). It is fed the same noisy depth frames and poses as voxplore's own map, at the
// planner's resolution, and its update is modelled as the separate mapping thread FLYBO gave
// it (thesis Table 3.2: NBVP_flybo against NBVP_legacy, whose map update blocked its planner).
//
// The mapping-thread model, in simulated time: a frame offered at t is taken only when the
// update of the previous frame taken (at t_prev, costing c_prev) has ended, t ≥ t_prev + c_prev;
// otherwise it is dropped and counted. c is the measured wall time of the insertion, or in
// deterministic runs a modelled cost per frame plus per point, so a replay drops exactly the
// same frames. A frame's content is readable from the moment it is taken (up to one update
// time early: decisions.md, "NBVP and AEP on OctoMap").
//
// No-return pixels (0, NaN, or at or beyond d_max) insert nothing, as the simulators of the
// original code drop them from the point cloud; points farther than max_range_m clear their
// ray up to max_range_m only (OctoMap's maxrange).
//
// Thread safety: on the drone frames arrive on the mapping thread while the planner reads.
// A planner holds lock() for its whole iteration; offer() only tries the lock and drops the
// frame (counted as busy) when a planner holds it. No OctoMap header is public.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <utility>
#include <vector>

#include "voxplore/core/camera.hpp"
#include "voxplore/core/depth_image.hpp"
#include "voxplore/core/occupancy_map.hpp"
#include "voxplore/core/pose.hpp"

namespace voxplore {

struct OctomapViewConfig {
  double resolution_m = 0.4;          ///< (0.01, 5] m
  double max_range_m = 5.0;           ///< (0, 100] m; rays longer than this only clear to it
  double probability_hit = 0.65;      ///< (0.5, 1)
  double probability_miss = 0.4;      ///< (0, 0.5)
  double clamping_min = 0.12;         ///< (0, 0.5)
  double clamping_max = 0.97;         ///< (0.5, 1)
  double occupancy_threshold = 0.7;   ///< a voxel above it is occupied, [clamping_min, clamping_max]
  /// Every pixel_stride-th pixel along rows and columns goes into the cloud, [1, 64].
  int pixel_stride = 1;
  /// The mapping thread is modelled (frames dropped while busy); off: every frame is taken.
  bool mapping_thread = true;
  /// Deterministic runs' update cost: per frame plus per point, [0, 10] s and [0, 1e-3] s.
  double modelled_cost_per_frame_s = 0.005;
  double modelled_cost_per_point_s = 1.0e-6;
  void validate() const;
  /// Parses `key` (one of keys(), without prefix) into this config; false if unknown. Throws
  /// InvalidArgument for a bad value, naming `who`.
  bool parse(const std::string& who, const std::string& key, const std::string& value);
  static const char* keys();
};

enum class OctoCell : std::uint8_t { kUnknown, kFree, kOccupied };

struct OctomapMappingStats {
  std::size_t offered = 0;        ///< frames offered
  std::size_t taken = 0;          ///< frames inserted
  std::size_t dropped_busy = 0;   ///< dropped: the previous update had not ended
  std::size_t dropped_locked = 0; ///< dropped: a planner was reading the map
  std::size_t points = 0;         ///< points inserted
  double update_s = 0.0;          ///< sum of the update costs (measured or modelled)
  double max_update_s = 0.0;
  double droppedShare() const { return offered ? static_cast<double>(dropped_busy + dropped_locked) / static_cast<double>(offered) : 0.0; }
  /// The figures by name, for a planner's statistics(): octomap_frames_offered, _taken,
  /// _dropped, octomap_dropped_share, octomap_mean_update_s, octomap_max_update_s.
  std::vector<std::pair<std::string, double>> named() const;
};

class OctomapView {
 public:
  /// Validates the config (throws InvalidArgument).
  explicit OctomapView(const OctomapViewConfig& config = {});
  ~OctomapView();
  OctomapView(const OctomapView&) = delete;
  OctomapView& operator=(const OctomapView&) = delete;

  const OctomapViewConfig& config() const { return config_; }
  double resolution() const { return config_.resolution_m; }

  /// A depth frame (z-depth per pixel, metres) seen from T_WC at simulated time t_s: taken or
  /// dropped by the mapping-thread model. Returns true when taken. Never throws; a frame
  /// whose size differs from the camera's, or a non-finite pose, is dropped (counted busy).
  bool offer(const DepthImage& depth_m, const PinholeCamera& camera, const Transform& T_WC, double t_s, bool deterministic);
  /// Read from the thread that offers the frames (the simulator's loop, or after a run).
  const OctomapMappingStats& stats() const { return stats_; }
  /// Increments whenever the map changes.
  std::uint64_t version() const { return version_; }

  /// The planner's lock for a whole iteration (see the header comment).
  std::mutex& mutex() { return mutex_; }

  /// State of the voxel holding p_W (outside OctoMap's key range: unknown).
  OctoCell cell(const Vec3& p_W) const;
  /// Log-odds of the voxel holding p_W, or 0 when unknown; `known` says which.
  float logOdds(const Vec3& p_W, bool* known = nullptr) const;
  /// Whether the voxel holding p_W is known (free or occupied).
  bool known(const Vec3& p_W) const { return cell(p_W) != OctoCell::kUnknown; }
  /// The voxels a ray from a to b passes (OctoMap's ray keys, a's voxel included, b's
  /// excluded): the worst state met (occupied over unknown over free).
  OctoCell lineStatus(const Vec3& a_W, const Vec3& b_W) const;
  /// lineStatus of the segment a→b swept by an axis-aligned box of full size box_m (a grid
  /// of parallel rays at most one voxel apart spanning the box, each ray's end voxel
  /// included): kFree only if every voxel met is free.
  OctoCell boxLineStatus(const Vec3& a_W, const Vec3& b_W, const Vec3& box_m) const;
  /// Whether an occupied voxel lies between origin and target (unknown ones do not block;
  /// the target's own voxel is not counted).
  bool occluded(const Vec3& origin_W, const Vec3& target_W) const;
  /// Calls f(centre, size, log_odds) for every leaf in the box [lo, hi] whose log-odds
  /// exceeds `min_log_odds`.
  void forEachLeafAbove(const Vec3& lo_W, const Vec3& hi_W, float min_log_odds,
                        const std::function<void(const Vec3&, double, float)>& f) const;
  /// Centre of the voxel holding p_W.
  Vec3 voxelCentre(const Vec3& p_W) const;

  /// The unknown voxels the axis-aligned box centre ± half_m overlaps become free (known
  /// ones keep their state): the vehicle's own volume, which it occupies.
  void setBoxFree(const Vec3& centre_W, const Vec3& half_m);
  /// Hand-built maps (tests): the voxel holding p_W becomes free or occupied (clamped).
  void setCell(const Vec3& p_W, OctoCell state);

 private:
  struct Impl;
  OctomapViewConfig config_;
  std::unique_ptr<Impl> impl_;
  std::mutex mutex_;
  OctomapMappingStats stats_;
  double busy_until_s_ = -1e300;
  std::uint64_t version_ = 0;
};

/// Whether the segment a→b keeps radius_m from the faces of `map`'s box, sampled every half
/// voxel after a (the floor and ceiling of most scenes lie on them, with no voxel layer in any
/// map): what NBVP and AEP check of voxplore's own map. Their own OctoMap keeps them off
/// obstacles, and the mission's safety stop off what voxplore's map saw and theirs has not
/// (decisions.md, "NBVP", "AEP").
inline bool segmentClearOfBoxFaces(const OccupancyMap& map, const Vec3& a, const Vec3& b, double radius_m) {
  const int n = std::max(1, static_cast<int>(std::ceil((b - a).norm() / (0.5 * map.resolution()))));
  for (int i = 1; i <= n; ++i)
    if (map.boxClearance(a + (b - a) * (static_cast<double>(i) / n)) < radius_m) return false;
  return true;
}

}  // namespace voxplore
