#include "voxplore/planning/view_gain.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "voxplore/core/error.hpp"
#include "voxplore/core/math.hpp"
#include "voxplore/core/voxel_ray_walk.hpp"

namespace voxplore {
namespace {

template <typename T>
[[noreturn]] void bad(const char* field, const T& value, const char* allowed) {
  std::ostringstream os;
  os << "view_gain." << field << " = " << value << " is out of range; allowed: " << allowed;
  throw InvalidArgument(os.str());
}

// Distance along the unit ray (voxel units, from o_v) to the first unknown voxel and to the
// end of that unknown run; returns false when the ray sees no unknown voxel, or meets an
// occupied one first. Amanatides & Woo traversal on the linear index (one add per step),
// stopping at the grid or at `len`.
bool unknownSegment(const Voxel* voxels, const Index3& dims, const Vec3& o_v, const Vec3& dir, double len, double* da,
                    double* db) {
  bool in_unknown = false, run_closed = false;
  LinearCells cells(dims);
  const VoxelWalkEnd end = walkVoxels(o_v, dir, len, OneAxisTies{}, cells, [&](std::ptrdiff_t idx, double t) {
    const VoxelState s = voxels[idx].state;
    if (in_unknown) {  // tested first: inside a run is the most frequent case
      if (s == VoxelState::kUnknown) return true;
      *db = t;
      run_closed = true;
      return false;
    }
    if (s == VoxelState::kOccupied) return false;
    if (s == VoxelState::kUnknown) {
      in_unknown = true;
      *da = t;
    }
    return true;
  });
  if (end.stopped()) return run_closed;  // an occupied voxel first, or the end of the run
  if (in_unknown) *db = std::min(end.t, len);  // the run reaches the end of the ray or the grid
  return in_unknown;
}
}  // namespace

void ViewGainConfig::validate() const {
  if (!(step_rad >= 1e-3 && step_rad <= 0.5)) bad("step_rad", step_rad, "[0.001, 0.5] rad");
  if (!(fov_h_rad > 0.0 && fov_h_rad <= 2.0 * kPi)) bad("fov_h_rad", fov_h_rad, "(0, 2 pi]");
  if (!(fov_v_rad > 0.0 && fov_v_rad < kPi)) bad("fov_v_rad", fov_v_rad, "(0, pi)");
  if (!(d_max_m > 0.0 && d_max_m <= 1000.0)) bad("d_max_m", d_max_m, "(0, 1000] m");
  if (!(std::abs(camera_height_m) <= 10.0)) bad("camera_height_m", camera_height_m, "[-10, 10] m");
  if (!(std::abs(camera_elevation_rad) < 0.5 * kPi)) bad("camera_elevation_rad", camera_elevation_rad, "(-pi/2, pi/2)");
}

ViewGain computeViewGain(const OccupancyMap& map, const Vec3& p_W, const ViewGainConfig& config) {
  config.validate();
  if (!p_W.allFinite()) throw InvalidArgument("view gain: the viewpoint is not finite");
  const int n_az = std::max(1, static_cast<int>(std::lround(2.0 * kPi / config.step_rad)));
  const double d_az = 2.0 * kPi / n_az;
  const int n_el = std::max(1, static_cast<int>(std::lround(config.fov_v_rad / config.step_rad)));
  const double d_el = config.fov_v_rad / n_el;
  // Thesis eq. 2.3: a ray of angular size α × β covers (4/3) tan(α/2) tan(β/2) (d_b³ − d_a³).
  const double k = (4.0 / 3.0) * std::tan(0.5 * d_az) * std::tan(0.5 * d_el);
  const double r = map.resolution();
  const Vec3 o_v = (p_W + Vec3(0.0, 0.0, config.camera_height_m) - map.origin_W()) / r;
  const double len_v = config.d_max_m / r;
  ViewGain out;
  out.column_m3.assign(n_az, 0.0);
  for (int i = 0; i < n_az; ++i) {
    const double az = (i + 0.5) * d_az;
    double col = 0.0;
    for (int j = 0; j < n_el; ++j) {
      const double el = config.camera_elevation_rad + (-0.5 * config.fov_v_rad + (j + 0.5) * d_el);
      // On an azimuth × elevation grid a ray at elevation el spans α·cos(el) horizontally, so
      // eq. 2.3's pyramid is scaled by cos(el): the panorama then sums to the true volume
      // (the thesis' form, without it, overcounts rays far from the horizon).
      const Vec3 dir(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
      double da = 0.0, db = 0.0;
      if (!unknownSegment(map.voxels().data(), map.dims(), o_v, dir, len_v, &da, &db)) continue;
      const double a_m = da * r, b_m = db * r;
      col += k * std::cos(el) * (b_m * b_m * b_m - a_m * a_m * a_m);
    }
    out.column_m3[i] = col;
  }
  // Best yaw: the circular window of fov_h with the largest sum (eq. 2.4), by a running sum.
  const int w = std::clamp(static_cast<int>(std::lround(config.fov_h_rad / d_az)), 1, n_az);
  double sum = 0.0;
  for (int i = 0; i < w; ++i) sum += out.column_m3[i];
  double best = sum;
  int best_start = 0;
  for (int s = 1; s < n_az; ++s) {
    sum += out.column_m3[(s + w - 1) % n_az] - out.column_m3[s - 1];
    if (sum > best + 1e-12) {
      best = sum;
      best_start = s;
    }
  }
  out.gain_m3 = std::max(0.0, best);
  out.best_yaw_rad = wrapPi((best_start + 0.5 * w) * d_az);
  return out;
}

}  // namespace voxplore
