// The mapper facade (nvblox's Mapper is the model): the occupancy map, the depth integrator
// that writes it and the distance field derived from it, wired once for every caller — the
// simulator's lockstep run and the onboard binary. Like its parts it owns no thread and no
// clock: the caller passes the time of each call.
#pragma once

#include <vector>

#include "voxplore/core/camera.hpp"
#include "voxplore/core/depth_image.hpp"
#include "voxplore/core/depth_integrator.hpp"
#include "voxplore/core/distance_field.hpp"
#include "voxplore/core/map_config.hpp"
#include "voxplore/core/occupancy_map.hpp"
#include "voxplore/core/time.hpp"

namespace voxplore {

struct MapperConfig {
  MapConfig map;
  double edf_clip_m = 1.0;     ///< distance field clip, [0.05, 10] m (DESIGN §4.1: 1–2 m)
  /// Periodic distance-field refresh: at every multiple of the period on the caller's clock
  /// (DESIGN §4: every ~0.5 s), [1e-3, 60] s. A planner call refreshes it too (refreshNow).
  double edf_period_s = 0.5;
  /// Throws InvalidArgument naming the field, its value and the allowed range.
  void validate() const;
};

class Mapper {
 public:
  /// Validates `config` (throws InvalidArgument); all voxels start unknown.
  Mapper(const MapperConfig& config, const PinholeCamera& camera);

  /// One depth frame taken at camera pose T_WC (thesis Algorithm 1). Throws InvalidArgument
  /// and leaves the map untouched for a frame of the wrong size or a non-rigid pose.
  IntegrationStats integrate(const DepthImage& depth, const Transform& T_WC);

  /// The vehicle's own sphere is free space: it is flying there. Marks the unknown voxels
  /// whose centres lie within radius_m of p_W free, at the lowest weight, so that any later
  /// measurement overrides them, and commits. The camera never sees right above or under
  /// the vehicle; only the body, not the planner's margin, is cleared, so that cleared space
  /// never lets a later plan go lower (decision "space around the vehicle"). A non-finite
  /// position clears nothing. Returns how many voxels it marked; their indices are appended
  /// to `cleared` when given (they are known but were not seen: coverage must not count them).
  std::size_t clearSphere(const Vec3& p_W, double radius_m, std::vector<std::size_t>* cleared = nullptr);

  /// Refreshes the distance field if t has reached the next multiple of the period since
  /// the previous periodic refresh (the first call always refreshes). Returns whether it did.
  bool refreshIfDue(TimeNs t);
  /// Refreshes the distance field now (before a planner call), leaving the period as it is.
  void refreshNow();

  const OccupancyMap& map() const { return map_; }
  /// Writable map: priors, loading a saved map.
  OccupancyMap& mutableMap() { return map_; }
  const DistanceField& distanceField() const { return edf_; }
  const DepthIntegrator& integrator() const { return integrator_; }
  const MapperConfig& config() const { return config_; }

 private:
  MapperConfig config_;
  OccupancyMap map_;
  DistanceField edf_;
  DepthIntegrator integrator_;
  TimeNs period_ns_;
  bool refreshed_once_ = false;
  TimeNs next_refresh_ = 0;
};

}  // namespace voxplore
