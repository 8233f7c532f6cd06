// Reference of a differentially flat quadrotor: position and its first three derivatives plus
// yaw and yaw rate, all in the world frame W (x forward, y left, z up), SI units.
//
// Position, velocity and acceleration determine the thrust direction; jerk and yaw rate
// determine the feed-forward body rates (Faessler, Franchi & Scaramuzza 2018, §IV). A
// trajectory generator (minimum snap, DESIGN §4.6) samples one of these per control tick.
#pragma once

#include <cmath>

#include "voxplore/core/pose.hpp"

namespace voxplore {

struct FlatReference {
  Vec3 p_W = Vec3::Zero();  ///< position of the centre of mass, m
  Vec3 v_W = Vec3::Zero();  ///< velocity, m/s
  Vec3 a_W = Vec3::Zero();  ///< acceleration, m/s² (gravity not included)
  Vec3 j_W = Vec3::Zero();  ///< jerk, m/s³
  double yaw_rad = 0.0;        ///< heading of x_B projected on the horizontal plane, from x_W towards y_W
  double yaw_rate_radps = 0.0; ///< time derivative of yaw_rad

  /// Standing still at p_W with heading yaw_rad.
  static FlatReference hover(const Vec3& p_W, double yaw_rad = 0.0) {
    FlatReference r;
    r.p_W = p_W;
    r.yaw_rad = yaw_rad;
    return r;
  }

  bool allFinite() const {
    return p_W.allFinite() && v_W.allFinite() && a_W.allFinite() && j_W.allFinite() && std::isfinite(yaw_rad) &&
           std::isfinite(yaw_rate_radps);
  }
};

}  // namespace voxplore
