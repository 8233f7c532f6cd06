// Depth camera model: pinhole intrinsics (fx, fy, cx, cy), optional Brown–Conrady lens
// distortion, the range the sensor measures in, and its mount on the body (T_BC). The FLYBO
// benchmark's idealised camera (thesis §3.4.1, eq. 3.1 / 3.2: square pixels, principal point
// at the image centre, size from two fields of view) is one preset of it.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "voxplore/core/pose.hpp"

namespace voxplore {

/// Brown–Conrady lens distortion of normalised image coordinates (x, y) = (X/Z, Y/Z), in the
/// order OpenCV and ROS write the coefficients (k1, k2, p1, p2, k3):
///   r² = x² + y², radial = 1 + k1 r² + k2 r⁴ + k3 r⁶
///   x_d = x · radial + 2 p1 x y + p2 (r² + 2 x²)
///   y_d = y · radial + p1 (r² + 2 y²) + 2 p2 x y
/// The pixel is then (fx x_d + cx, fy y_d + cy). A depth image whose driver already removed
/// the distortion (RealSense, the TUM and 7-Scenes recordings) has all five at zero.
struct BrownConrady {
  double k1 = 0.0, k2 = 0.0, p1 = 0.0, p2 = 0.0, k3 = 0.0;

  bool isZero() const { return k1 == 0.0 && k2 == 0.0 && p1 == 0.0 && p2 == 0.0 && k3 == 0.0; }
  /// The distorted normalised point of an undistorted one.
  Vec2 distort(const Vec2& x_n) const;
  /// The undistorted normalised point whose distortion is x_d (Newton's method from x_d, or
  /// from `start`, e.g. a neighbouring pixel's solution). Returns false if it does not
  /// converge to 1e-12 within 30 steps.
  bool undistort(const Vec2& x_d, Vec2* x_n) const { return undistort(x_d, x_n, x_d); }
  bool undistort(const Vec2& x_d, Vec2* x_n, const Vec2& start) const;
};

/// Settings of a depth camera. Pixel (u, v) with integer u in [0, width) is the sample at
/// image coordinate u (no half-pixel offset), as in the thesis; depth is the z-depth along
/// the optical axis, in metres.
struct CameraConfig {
  /// The FLYBO camera (flybo()).
  CameraConfig();

  int width_px = 0;       ///< image columns
  int height_px = 0;      ///< image rows
  double fx_px = 0.0;     ///< focal length along x (columns), pixels
  double fy_px = 0.0;     ///< focal length along y (rows), pixels
  double cx_px = 0.0;     ///< principal point, column coordinate
  double cy_px = 0.0;     ///< principal point, row coordinate
  double d_min_m = 0.0;   ///< readings below this are invalid (the sensor's minimum range)
  double d_max_m = 0.0;   ///< z-depth at and beyond which the sensor returns nothing
  BrownConrady distortion;  ///< all zero: an undistorted (rectified) image
  /// Pose of the camera's optical frame in the body frame (FLU): by default looking along x_B
  /// from the centre of mass (R_BC_optical()); a real mount sits some centimetres forward.
  Transform T_BC;

  /// Throws InvalidArgument naming the field, its value and the allowed range; also when the
  /// distortion cannot be inverted over the image (a pixel whose ray does not converge).
  void validate() const;

  /// Horizontal and vertical field of view. For a camera made by fromFieldOfView these are
  /// the values it was given (the view gain and the observable volume use them, thesis
  /// §3.4.1); otherwise the angle between the rays through the outer pixel edges on the
  /// principal point's row and column.
  double fovHorizontalRad() const;
  double fovVerticalRad() const;
  /// True for a camera made by fromFieldOfView whose intrinsics are still those of eq. 3.1.
  bool isFieldOfViewPreset() const;
  /// Same image, intrinsics, range, distortion and mount: what a ray table made for one
  /// serves the other (planners cache theirs on it).
  bool sameGeometry(const CameraConfig& o) const {
    return width_px == o.width_px && height_px == o.height_px && fx_px == o.fx_px && fy_px == o.fy_px && cx_px == o.cx_px &&
           cy_px == o.cy_px && d_min_m == o.d_min_m && d_max_m == o.d_max_m && distortion.k1 == o.distortion.k1 &&
           distortion.k2 == o.distortion.k2 && distortion.p1 == o.distortion.p1 && distortion.p2 == o.distortion.p2 &&
           distortion.k3 == o.distortion.k3 && T_BC.matrix() == o.T_BC.matrix();
  }

  /// Thesis eq. 3.1: r_v = r_h tan(fov_v/2) / tan(fov_h/2) rounded to whole rows,
  /// f = r_v / (2 tan(fov_v/2)), principal point at (r_h/2, r_v/2), square pixels. Throws
  /// InvalidArgument for a width or angles out of range.
  static CameraConfig fromFieldOfView(int width_px, double fov_h_rad, double fov_v_rad, double d_max_m);
  /// FLYBO default: 600 px, 90° × 73.74°, 5 m (thesis §3.4.1).
  static CameraConfig flybo();
  /// FLYBO large scenes: 600 px, 115° × 99.3°, 7 m.
  static CameraConfig flyboWide();

 private:
  // The angles a fromFieldOfView camera was made from, with the intrinsics they gave (the
  // preset stays a preset only while those are unchanged); zero for any other camera.
  double nominal_fov_h_rad_ = 0.0, nominal_fov_v_rad_ = 0.0;
  int nominal_width_px_ = 0, nominal_height_px_ = 0;
  double nominal_f_px_ = 0.0;
  struct Uninitialised {};
  explicit CameraConfig(Uninitialised);
};

/// Pixel ⇄ camera-frame geometry of a CameraConfig (thesis eq. 3.1 / 3.2 for an undistorted
/// camera). A distorted camera keeps a table of every pixel's undistorted ray, computed once.
class PinholeCamera {
 public:
  /// Validates the settings (throws InvalidArgument).
  explicit PinholeCamera(const CameraConfig& config);

  const CameraConfig& config() const { return config_; }
  int width() const { return config_.width_px; }
  int height() const { return config_.height_px; }
  double fx() const { return config_.fx_px; }
  double fy() const { return config_.fy_px; }
  double cx() const { return config_.cx_px; }
  double cy() const { return config_.cy_px; }
  double dMin() const { return config_.d_min_m; }
  double dMax() const { return config_.d_max_m; }
  bool distorted() const { return !rays_.empty(); }
  const Transform& T_BC() const { return config_.T_BC; }

  /// Thesis eq. 3.2: camera-frame point of pixel coordinate (u, v) at z-depth `depth_m`
  /// (through the lens model when the camera is distorted).
  Vec3 backProject(double u_px, double v_px, double depth_m) const {
    if (rays_.empty()) return Vec3((u_px - config_.cx_px) * depth_m / config_.fx_px,
                                   (v_px - config_.cy_px) * depth_m / config_.fy_px, depth_m);
    const Vec2 x_n = undistortedRay(u_px, v_px);
    return Vec3(x_n.x() * depth_m, x_n.y() * depth_m, depth_m);
  }

  /// Undistorted normalised ray (X/Z, Y/Z) of integer pixel (u, v): from the table for a
  /// distorted camera, else ((u - cx)/fx, (v - cy)/fy).
  Vec2 pixelRay(int u, int v) const {
    if (rays_.empty()) return Vec2((u - config_.cx_px) / config_.fx_px, (v - config_.cy_px) / config_.fy_px);
    const std::size_t i = 2 * (static_cast<std::size_t>(v) * config_.width_px + u);
    return Vec2(rays_[i], rays_[i + 1]);
  }
  /// The per-pixel table of a distorted camera, (x, y) per pixel in raster order; empty for
  /// an undistorted one.
  const std::vector<double>& rayTable() const { return rays_; }
  /// Bounds of the normalised rays through the image's outer pixel edges (-0.5 and
  /// width - 0.5, height - 0.5): every pixel's ray lies within them.
  double rayXMin() const { return ray_x_min_; }
  double rayXMax() const { return ray_x_max_; }
  double rayYMin() const { return ray_y_min_; }
  double rayYMax() const { return ray_y_max_; }

  /// Inverse of eq. 3.2 (and of the lens model). Returns false for points at or behind the
  /// optical centre.
  bool project(const Vec3& p_C, double* u_px, double* v_px) const {
    if (!(p_C.z() > 0.0)) return false;
    if (config_.distortion.isZero()) {
      *u_px = config_.fx_px * p_C.x() / p_C.z() + config_.cx_px;
      *v_px = config_.fy_px * p_C.y() / p_C.z() + config_.cy_px;
      return true;
    }
    const Vec2 x_d = config_.distortion.distort(Vec2(p_C.x() / p_C.z(), p_C.y() / p_C.z()));
    *u_px = config_.fx_px * x_d.x() + config_.cx_px;
    *v_px = config_.fy_px * x_d.y() + config_.cy_px;
    return true;
  }

  /// Nearest pixel of a camera-frame point; false if behind the camera or outside the image.
  bool pixelOf(const Vec3& p_C, int* u, int* v) const;

 private:
  Vec2 undistortedRay(double u_px, double v_px) const;

  CameraConfig config_;
  std::vector<double> rays_;  // distorted cameras: undistorted (x, y) of every pixel
  double ray_x_min_ = 0.0, ray_x_max_ = 0.0, ray_y_min_ = 0.0, ray_y_max_ = 0.0;
};

}  // namespace voxplore
