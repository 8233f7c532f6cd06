// Pinhole depth camera as defined by the FLYBO benchmark (thesis §3.4.1).
#pragma once

#include <string>

#include "voxplore/core/pose.hpp"

namespace voxplore {

/// Settings of a depth camera. Angles in radians, range in metres.
struct CameraConfig {
  int width_px = 600;            ///< r_h, image columns
  double fov_h_rad = 1.5707963267948966;  ///< horizontal field of view (90°)
  double fov_v_rad = 1.2869724218144875;  ///< vertical field of view (73.74°)
  double d_max_m = 5.0;          ///< z-depth beyond which the sensor returns nothing

  /// Throws InvalidArgument naming the field, its value and the allowed range.
  void validate() const;

  /// FLYBO default: 600 px, 90° × 73.74°, 5 m (thesis §3.4.1).
  static CameraConfig flybo();
  /// FLYBO large scenes: 600 px, 115° × 99.3°, 7 m.
  static CameraConfig flyboWide();
};

/// Pinhole model of thesis eq. 3.1 / 3.2. Pixel (u, v) with integer u in [0, width) is the
/// sample at image coordinate u (no half-pixel offset), as in the thesis; the pixel a
/// projected point falls on is the nearest integer coordinate.
class PinholeCamera {
 public:
  explicit PinholeCamera(const CameraConfig& config);

  const CameraConfig& config() const { return config_; }
  int width() const { return width_; }
  int height() const { return height_; }
  double focalPx() const { return f_px_; }
  double cxPx() const { return cx_px_; }
  double cyPx() const { return cy_px_; }
  double dMax() const { return config_.d_max_m; }

  /// Thesis eq. 3.2: camera-frame point of pixel coordinate (u, v) at z-depth `depth_m`.
  Vec3 backProject(double u_px, double v_px, double depth_m) const {
    return Vec3((u_px - cx_px_) * depth_m / f_px_, (v_px - cy_px_) * depth_m / f_px_, depth_m);
  }

  /// Inverse of eq. 3.2. Returns false for points at or behind the optical centre.
  bool project(const Vec3& p_C, double* u_px, double* v_px) const {
    if (!(p_C.z() > 0.0)) return false;
    *u_px = f_px_ * p_C.x() / p_C.z() + cx_px_;
    *v_px = f_px_ * p_C.y() / p_C.z() + cy_px_;
    return true;
  }

  /// Nearest pixel of a camera-frame point; false if behind the camera or outside the image.
  bool pixelOf(const Vec3& p_C, int* u, int* v) const;

 private:
  CameraConfig config_;
  int width_ = 0;
  int height_ = 0;
  double f_px_ = 0.0;
  double cx_px_ = 0.0;
  double cy_px_ = 0.0;
};

}  // namespace voxplore
