#include "voxplore/mission/geofence.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "voxplore/core/error.hpp"
#include "voxplore/core/validation.hpp"

namespace voxplore {

Geofence::Geofence(const Vec3& box_min_W, const Vec3& box_max_W, double radius_m) {
  requireInRange("geofence", "radius_m", radius_m, 0.0, 5.0, "m");
  if (!box_min_W.allFinite() || !box_max_W.allFinite()) throw InvalidArgument("geofence: the map box is not finite");
  const char* axes = "xyz";
  for (int i = 0; i < 3; ++i) {
    if (!(box_max_W[i] - box_min_W[i] >= 2.0 * radius_m + 0.1)) {
      std::ostringstream os;
      os << "geofence: the map box is " << box_max_W[i] - box_min_W[i] << " m along " << axes[i]
         << ", less than twice the radius " << radius_m << " m plus 0.1 m: there is no room to fly";
      throw InvalidArgument(os.str());
    }
  }
  min_W_ = box_min_W + Vec3::Constant(radius_m);
  max_W_ = box_max_W - Vec3::Constant(radius_m);
  floor_z_ = box_min_W.z();
}

bool Geofence::contains(const Vec3& p) const {
  return p.allFinite() && (p.array() >= min_W_.array()).all() && (p.array() <= max_W_.array()).all();
}

bool Geofence::containsNearGround(const Vec3& p) const {
  Vec3 lo = min_W_;
  lo.z() = floor_z_;
  return p.allFinite() && (p.array() >= lo.array()).all() && (p.array() <= max_W_.array()).all();
}

bool Geofence::clamp(FlatReference* r, const FlatReference& fallback, bool near_ground) const {
  bool changed = false;
  if (!r->allFinite()) {
    *r = fallback.allFinite() ? FlatReference::hover(fallback.p_W, fallback.yaw_rad)
                              : FlatReference::hover(0.5 * (min_W_ + max_W_), 0.0);
    changed = true;
  }
  Vec3 lo = min_W_;
  if (near_ground) lo.z() = floor_z_;
  for (int i = 0; i < 3; ++i) {
    const double c = std::clamp(r->p_W[i], lo[i], max_W_[i]);
    if (c != r->p_W[i]) {
      r->p_W[i] = c;
      r->v_W[i] = r->a_W[i] = r->j_W[i] = 0.0;
      changed = true;
    }
  }
  return changed;
}

}  // namespace voxplore
