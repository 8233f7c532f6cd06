// The geofence: no reference the vehicle is commanded to lies outside the map box minus the
// vehicle's radius (docs/onboard.md). Outside the box the map knows nothing, so the planner
// cannot keep the vehicle clear there; a reference is clamped into the fence whatever
// produced it (a planner, a return path, an operator, a defect).
#pragma once

#include "voxplore/control/flat_reference.hpp"

namespace voxplore {

class Geofence {
 public:
  /// The map box [box_min_W, box_max_W] and the vehicle's radius: the fence is the box
  /// shrunk by the radius on every side. Throws InvalidArgument when a bound is not finite
  /// or the box is not at least 2 radii + 0.1 m wide on every axis.
  Geofence(const Vec3& box_min_W, const Vec3& box_max_W, double radius_m);

  /// True when p_W lies inside the fence (its faces included).
  bool contains(const Vec3& p_W) const;
  /// Same, with the floor lowered to the box's own floor: landing and take-off reach the
  /// ground, which is closer to the box floor than a radius.
  bool containsNearGround(const Vec3& p_W) const;

  /// Clamps `reference` into the fence (with the floor lowered to the box floor when
  /// near_ground): a position outside is moved to the nearest point inside, and on each
  /// clamped axis the velocity, acceleration and jerk are zeroed (the clamped reference is a
  /// stop at the fence, not a motion along it). A non-finite reference becomes a hover at
  /// `fallback` (clamped too). Returns true when anything changed.
  bool clamp(FlatReference* reference, const FlatReference& fallback, bool near_ground = false) const;

  const Vec3& min_W() const { return min_W_; }  ///< the fence (box minus radius)
  const Vec3& max_W() const { return max_W_; }
  double floor_z() const { return floor_z_; }   ///< the box floor

 private:
  Vec3 min_W_, max_W_;
  double floor_z_;
};

}  // namespace voxplore
