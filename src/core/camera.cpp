#include "voxplore/core/camera.hpp"

#include <cmath>
#include <sstream>

#include "voxplore/core/error.hpp"
#include "voxplore/core/math.hpp"

namespace voxplore {
namespace {
[[noreturn]] void bad(const char* field, double value, const char* allowed) {
  std::ostringstream os;
  os << "camera." << field << " = " << value << " is out of range; allowed: " << allowed;
  throw InvalidArgument(os.str());
}
}  // namespace

void CameraConfig::validate() const {
  if (width_px < 2 || width_px > 16384) bad("width_px", width_px, "2 .. 16384");
  if (!(fov_h_rad > 0.0 && fov_h_rad < kPi)) bad("fov_h_rad", fov_h_rad, "(0, pi)");
  if (!(fov_v_rad > 0.0 && fov_v_rad < kPi)) bad("fov_v_rad", fov_v_rad, "(0, pi)");
  if (!(d_max_m > 0.0 && d_max_m <= 1000.0)) bad("d_max_m", d_max_m, "(0, 1000] m");
  const double rows = width_px * std::tan(fov_v_rad * 0.5) / std::tan(fov_h_rad * 0.5);
  if (!(rows >= 2.0 && rows <= 16384.0)) bad("fov_v_rad", fov_v_rad, "a value giving 2 .. 16384 image rows by eq. 3.1");
}

CameraConfig CameraConfig::flybo() {
  CameraConfig c;
  c.width_px = 600;
  c.fov_h_rad = 90.0 * kPi / 180.0;
  c.fov_v_rad = 73.74 * kPi / 180.0;
  c.d_max_m = 5.0;
  return c;
}

CameraConfig CameraConfig::flyboWide() {
  CameraConfig c;
  c.width_px = 600;
  c.fov_h_rad = 115.0 * kPi / 180.0;
  c.fov_v_rad = 99.3 * kPi / 180.0;
  c.d_max_m = 7.0;
  return c;
}

PinholeCamera::PinholeCamera(const CameraConfig& config) : config_(config) {
  config_.validate();
  // Thesis eq. 3.1: r_v = r_h / (tan(fov_h/2) / tan(fov_v/2)), f = r_v / (2 tan(fov_v/2)),
  // p_h = r_h / 2, p_v = r_v / 2 (r_v rounded to whole rows).
  const double r_h = config_.width_px;
  const double r_v = r_h / (std::tan(config_.fov_h_rad * 0.5) / std::tan(config_.fov_v_rad * 0.5));
  width_ = config_.width_px;
  height_ = static_cast<int>(std::lround(r_v));
  f_px_ = r_v / (2.0 * std::tan(config_.fov_v_rad * 0.5));
  cx_px_ = r_h * 0.5;
  cy_px_ = height_ * 0.5;
}

bool PinholeCamera::pixelOf(const Vec3& p_C, int* u, int* v) const {
  double uf, vf;
  if (!project(p_C, &uf, &vf)) return false;
  const double ur = std::floor(uf + 0.5), vr = std::floor(vf + 0.5);
  if (!(ur >= 0.0 && ur < width_ && vr >= 0.0 && vr < height_)) return false;
  *u = static_cast<int>(ur);
  *v = static_cast<int>(vr);
  return true;
}

}  // namespace voxplore
