#include "voxplore/core/camera.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "voxplore/core/error.hpp"
#include "voxplore/core/math.hpp"
#include "voxplore/core/validation.hpp"

namespace voxplore {
namespace {

constexpr long long kMaxPixels = 1LL << 24;  // 16.8 M: 4096 × 4096; a 640 × 480 sensor is 0.3 M

[[noreturn]] void bad(const char* field, double value, const char* allowed) {
  std::ostringstream os;
  os << "camera." << field << " = " << value << " is out of range; allowed: " << allowed;
  throw InvalidArgument(os.str());
}

// Angle between the rays through two normalised coordinates a < b on one axis.
double spanAngle(double a, double b) { return std::atan(b) - std::atan(a); }

[[noreturn]] void notInvertible(const CameraConfig& c, const char* where, double u, double v) {
  std::ostringstream os;
  os << "camera.distortion (k1 " << c.distortion.k1 << ", k2 " << c.distortion.k2 << ", p1 " << c.distortion.p1
     << ", p2 " << c.distortion.p2 << ", k3 " << c.distortion.k3 << ") cannot be inverted at " << where << " (" << u
     << ", " << v << "): the lens model folds over inside the image";
  throw InvalidArgument(os.str());
}

Vec2 undistortOrThrow(const CameraConfig& c, double u, double v, const char* where) {
  const Vec2 x_d((u - c.cx_px) / c.fx_px, (v - c.cy_px) / c.fy_px);
  Vec2 x_n;
  if (!c.distortion.undistort(x_d, &x_n)) notInvertible(c, where, u, v);
  return x_n;
}

// The same from a neighbouring pixel's solution (a few Newton steps instead of many), and
// from x_d should that fail.
Vec2 undistortNear(const CameraConfig& c, double u, double v, const Vec2& start) {
  const Vec2 x_d((u - c.cx_px) / c.fx_px, (v - c.cy_px) / c.fy_px);
  Vec2 x_n;
  if (c.distortion.undistort(x_d, &x_n, start)) return x_n;
  return undistortOrThrow(c, u, v, "pixel");
}

struct RayBounds {
  double x_min, x_max, y_min, y_max;
};

// Bounds of the undistorted rays through the image's outer pixel edges (-0.5 and W - 0.5,
// H - 0.5); the lens may bend the extremes off the corners, so the whole border is walked.
RayBounds rayBounds(const CameraConfig& c) {
  const int W = c.width_px, H = c.height_px;
  const double u_lo = -0.5, u_hi = W - 0.5, v_lo = -0.5, v_hi = H - 0.5;
  if (c.distortion.isZero())
    return {(u_lo - c.cx_px) / c.fx_px, (u_hi - c.cx_px) / c.fx_px, (v_lo - c.cy_px) / c.fy_px,
            (v_hi - c.cy_px) / c.fy_px};
  constexpr double kInf = std::numeric_limits<double>::infinity();
  RayBounds b{kInf, -kInf, kInf, -kInf};
  const auto extend = [&](double u, double v) {
    const Vec2 x_n = undistortOrThrow(c, u, v, "the image border");
    b.x_min = std::min(b.x_min, x_n.x());
    b.x_max = std::max(b.x_max, x_n.x());
    b.y_min = std::min(b.y_min, x_n.y());
    b.y_max = std::max(b.y_max, x_n.y());
  };
  for (int u = 0; u <= W; ++u) {
    extend(u - 0.5, v_lo);
    extend(u - 0.5, v_hi);
  }
  for (int v = 0; v <= H; ++v) {
    extend(u_lo, v - 0.5);
    extend(u_hi, v - 0.5);
  }
  return b;
}

}  // namespace

Vec2 BrownConrady::distort(const Vec2& x_n) const {
  const double x = x_n.x(), y = x_n.y();
  const double r2 = x * x + y * y;
  const double radial = 1.0 + r2 * (k1 + r2 * (k2 + r2 * k3));
  return Vec2(x * radial + 2.0 * p1 * x * y + p2 * (r2 + 2.0 * x * x),
              y * radial + p1 * (r2 + 2.0 * y * y) + 2.0 * p2 * x * y);
}

bool BrownConrady::undistort(const Vec2& x_d, Vec2* x_n, const Vec2& start) const {
  Vec2 x = start;
  for (int it = 0; it < 30; ++it) {
    const double px = x.x(), py = x.y();
    const double r2 = px * px + py * py;
    const double radial = 1.0 + r2 * (k1 + r2 * (k2 + r2 * k3));
    const double d_radial = k1 + r2 * (2.0 * k2 + 3.0 * k3 * r2);  // d radial / d r²
    const Vec2 e = distort(x) - x_d;
    if (!e.allFinite()) return false;
    if (e.norm() < 1e-12) {
      *x_n = x;
      return true;
    }
    // Jacobian of distort().
    Eigen::Matrix2d J;
    J(0, 0) = radial + 2.0 * px * px * d_radial + 2.0 * p1 * py + 6.0 * p2 * px;
    J(0, 1) = 2.0 * px * py * d_radial + 2.0 * p1 * px + 2.0 * p2 * py;
    J(1, 0) = 2.0 * px * py * d_radial + 2.0 * p1 * px + 2.0 * p2 * py;
    J(1, 1) = radial + 2.0 * py * py * d_radial + 6.0 * p1 * py + 2.0 * p2 * px;
    const double det = J.determinant();
    if (!(std::abs(det) > 1e-12)) return false;  // the lens model folds over here
    x -= J.inverse() * e;
  }
  const Vec2 e = distort(x) - x_d;
  if (e.allFinite() && e.norm() < 1e-12) {
    *x_n = x;
    return true;
  }
  return false;
}

CameraConfig::CameraConfig(Uninitialised) {}

CameraConfig::CameraConfig() : CameraConfig(flybo()) {}

CameraConfig CameraConfig::fromFieldOfView(int width_px, double fov_h_rad, double fov_v_rad, double d_max_m) {
  if (width_px < 2 || width_px > 16384) bad("width_px", width_px, "2 .. 16384");
  if (!(fov_h_rad > 0.0 && fov_h_rad < kPi)) bad("fov_h_rad", fov_h_rad, "(0, pi)");
  if (!(fov_v_rad > 0.0 && fov_v_rad < kPi)) bad("fov_v_rad", fov_v_rad, "(0, pi)");
  // Thesis eq. 3.1: r_v = r_h / (tan(fov_h/2) / tan(fov_v/2)), f = r_v / (2 tan(fov_v/2)),
  // p_h = r_h / 2, p_v = r_v / 2 (r_v rounded to whole rows).
  const double r_h = width_px;
  const double r_v = r_h / (std::tan(fov_h_rad * 0.5) / std::tan(fov_v_rad * 0.5));
  if (!(r_v >= 2.0 && r_v <= 16384.0)) bad("fov_v_rad", fov_v_rad, "a value giving 2 .. 16384 image rows by eq. 3.1");
  CameraConfig c{Uninitialised{}};
  c.width_px = width_px;
  c.height_px = static_cast<int>(std::lround(r_v));
  c.fx_px = c.fy_px = r_v / (2.0 * std::tan(fov_v_rad * 0.5));
  c.cx_px = r_h * 0.5;
  c.cy_px = c.height_px * 0.5;
  c.d_min_m = 0.0;
  c.d_max_m = d_max_m;
  c.T_BC = Transform::Identity();
  c.T_BC.linear() = R_BC_optical();
  c.nominal_fov_h_rad_ = fov_h_rad;
  c.nominal_fov_v_rad_ = fov_v_rad;
  c.nominal_width_px_ = c.width_px;
  c.nominal_height_px_ = c.height_px;
  c.nominal_f_px_ = c.fx_px;
  return c;
}

CameraConfig CameraConfig::flybo() { return fromFieldOfView(600, 90.0 * kPi / 180.0, 73.74 * kPi / 180.0, 5.0); }

CameraConfig CameraConfig::flyboWide() { return fromFieldOfView(600, 115.0 * kPi / 180.0, 99.3 * kPi / 180.0, 7.0); }

bool CameraConfig::isFieldOfViewPreset() const {
  return nominal_width_px_ > 0 && width_px == nominal_width_px_ && height_px == nominal_height_px_ &&
         fx_px == nominal_f_px_ && fy_px == nominal_f_px_ && cx_px == width_px * 0.5 && cy_px == height_px * 0.5 &&
         distortion.isZero();
}

double CameraConfig::fovHorizontalRad() const {
  if (isFieldOfViewPreset()) return nominal_fov_h_rad_;
  validate();
  const RayBounds b = rayBounds(*this);
  return spanAngle(b.x_min, b.x_max);
}

double CameraConfig::fovVerticalRad() const {
  if (isFieldOfViewPreset()) return nominal_fov_v_rad_;
  validate();
  const RayBounds b = rayBounds(*this);
  return spanAngle(b.y_min, b.y_max);
}

void CameraConfig::validate() const {
  if (width_px < 2 || width_px > 16384) bad("width_px", width_px, "2 .. 16384");
  if (height_px < 2 || height_px > 16384) bad("height_px", height_px, "2 .. 16384");
  if (static_cast<long long>(width_px) * height_px > kMaxPixels)
    bad("height_px", height_px, "width_px × height_px ≤ 16777216 pixels");
  requireInRangeOpenLow("camera", "fx_px", fx_px, 0.0, 1e6, "px");
  requireInRangeOpenLow("camera", "fy_px", fy_px, 0.0, 1e6, "px");
  // The principal point inside the image (its border included).
  requireInRange("camera", "cx_px", cx_px, -0.5, width_px - 0.5, "px");
  requireInRange("camera", "cy_px", cy_px, -0.5, height_px - 0.5, "px");
  if (!(d_max_m > 0.0 && d_max_m <= 1000.0)) bad("d_max_m", d_max_m, "(0, 1000] m");
  if (!(d_min_m >= 0.0 && d_min_m < d_max_m)) bad("d_min_m", d_min_m, "[0, d_max_m) m");
  const double k[5] = {distortion.k1, distortion.k2, distortion.p1, distortion.p2, distortion.k3};
  const char* names[5] = {"distortion.k1", "distortion.k2", "distortion.p1", "distortion.p2", "distortion.k3"};
  for (int i = 0; i < 5; ++i) requireInRange("camera", names[i], k[i], -100.0, 100.0);
  const std::string err = rigidTransformError(T_BC);
  if (!err.empty()) throw InvalidArgument("camera.T_BC is not a rigid transform: " + err);
  // The mount within 10 m of the centre of mass (a typo in a unit, not a real mount, beyond).
  if (!(T_BC.translation().norm() <= 10.0))
    bad("T_BC translation norm", T_BC.translation().norm(), "[0, 10] m");
}

PinholeCamera::PinholeCamera(const CameraConfig& config) : config_(config) {
  config_.validate();
  const RayBounds b = rayBounds(config_);
  ray_x_min_ = b.x_min;
  ray_x_max_ = b.x_max;
  ray_y_min_ = b.y_min;
  ray_y_max_ = b.y_max;
  if (config_.distortion.isZero()) return;
  // Undistortion table: every pixel's ray, by Newton's method from its distorted coordinates.
  const int W = config_.width_px, H = config_.height_px;
  rays_.resize(2 * static_cast<std::size_t>(W) * H);
  Vec2 row_start = undistortOrThrow(config_, 0, 0, "pixel");
  for (int v = 0; v < H; ++v)
    for (int u = 0; u < W; ++u) {
      // Started from the left neighbour (the row's first pixel from the one above): the
      // solution moves little from pixel to pixel, so Newton takes two or three steps.
      const std::size_t i = 2 * (static_cast<std::size_t>(v) * W + u);
      const Vec2 start = u > 0 ? Vec2(rays_[i - 2], rays_[i - 1]) : row_start;
      const Vec2 x_n = undistortNear(config_, u, v, start);
      if (u == 0) row_start = x_n;
      rays_[i] = x_n.x();
      rays_[i + 1] = x_n.y();
    }
  // One-to-one over the image: the rays move right along every row and down along every
  // column (a lens model that folds over maps two rays to one pixel).
  for (int v = 0; v < H; ++v)
    for (int u = 0; u < W; ++u) {
      const std::size_t i = 2 * (static_cast<std::size_t>(v) * W + u);
      if (u > 0 && !(rays_[i] > rays_[i - 2])) notInvertible(config_, "pixel", u, v);
      if (v > 0 && !(rays_[i + 1] > rays_[i + 1 - 2 * static_cast<std::size_t>(W)])) notInvertible(config_, "pixel", u, v);
    }
}

Vec2 PinholeCamera::undistortedRay(double u_px, double v_px) const {
  // A pixel centre: its ray from the table (the same Newton solution, computed once).
  if (u_px == std::floor(u_px) && v_px == std::floor(v_px) && u_px >= 0.0 && u_px < config_.width_px && v_px >= 0.0 &&
      v_px < config_.height_px)
    return pixelRay(static_cast<int>(u_px), static_cast<int>(v_px));
  const Vec2 x_d((u_px - config_.cx_px) / config_.fx_px, (v_px - config_.cy_px) / config_.fy_px);
  Vec2 x_n;
  if (config_.distortion.undistort(x_d, &x_n)) return x_n;
  // Outside the region the table was checked over the model may not invert: the nearest
  // pixel's ray (continuous at the image, where every caller asks).
  const int u = std::clamp(static_cast<int>(std::lround(u_px)), 0, config_.width_px - 1);
  const int v = std::clamp(static_cast<int>(std::lround(v_px)), 0, config_.height_px - 1);
  return pixelRay(u, v);
}

bool PinholeCamera::pixelOf(const Vec3& p_C, int* u, int* v) const {
  double uf, vf;
  if (!project(p_C, &uf, &vf)) return false;
  const double ur = std::floor(uf + 0.5), vr = std::floor(vf + 0.5);
  if (!(ur >= 0.0 && ur < width() && vr >= 0.0 && vr < height())) return false;
  *u = static_cast<int>(ur);
  *v = static_cast<int>(vr);
  return true;
}

}  // namespace voxplore
