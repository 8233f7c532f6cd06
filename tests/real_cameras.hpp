// The real depth cameras the suites test with: a RealSense D455-like depth stream and a
// Kinect-like lens.
#pragma once

#include "voxplore/core/camera.hpp"

namespace voxplore::testing {

/// 640 × 480, fx ≠ fy, principal point off the centre, 0.4–6 m, mounted as the thesis' camera.
inline CameraConfig realSenseLike() {
  CameraConfig c = CameraConfig::flybo();
  c.width_px = 640;
  c.height_px = 480;
  c.fx_px = 390.7;
  c.fy_px = 389.1;
  c.cx_px = 321.4;
  c.cy_px = 236.8;
  c.d_min_m = 0.4;
  c.d_max_m = 6.0;
  return c;
}

/// A Kinect-like barrel lens (k1, k2, p1, p2, k3).
inline BrownConrady kinectLikeLens() { return BrownConrady{-0.28, 0.09, 0.0012, -0.0007, -0.012}; }

}  // namespace voxplore::testing
