#include "voxplore/planning/esm_gain.hpp"

#include <algorithm>
#include <cmath>

#include "voxplore/core/math.hpp"
#include "voxplore/core/validation.hpp"
#include "voxplore/core/voxel_ray_walk.hpp"

namespace voxplore {

namespace {

constexpr const char* kWho = "esm gain";

Mat3 yawRotation(double yaw) {
  Mat3 R;
  const double c = std::cos(yaw), s = std::sin(yaw);
  R << c, -s, 0, s, c, 0, 0, 0, 1;
  return R;
}

}  // namespace

void EsmGainConfig::validate() const {
  requireInRange(kWho, "n_directions", n_directions, 3, 360, "");
  requireInRange(kWho, "n_sections_fov", n_sections_fov, 1, n_directions, "(at most n_directions)");
  requireInRange(kWho, "downsampling", downsampling, 0.1, 100.0, "");
  if (ray_length_m != 0.0) requireInRange(kWho, "ray_length_m", ray_length_m, 1e-3, 100.0, "m (0: the camera's d_max)");
  requireInRange(kWho, "frontier_voxel_weight", frontier_voxel_weight, 0.0, 1e6, "");
  requireInRange(kWho, "new_voxel_weight", new_voxel_weight, 0.0, 1e6, "");
  requireInRange(kWho, "min_impact_factor", min_impact_factor, 0.0, 1.0, "");
  requireInRange(kWho, "checking_distance_voxels", checking_distance_voxels, 1, 10, "voxels");
  requireInRange(kWho, "impact_reference_m", impact_reference_m, 1e-3, 100.0, "m");
}

EsmGain::EsmGain(const EsmGainConfig& config) : config_(config) { config_.validate(); }

void EsmGain::prepare(const OccupancyMap& map, const CameraConfig& camera) {
  if (prepared_ && resolution_m_ == map.resolution() && camera_.sameGeometry(camera)) return;
  camera.validate();
  const PinholeCamera cam(camera);
  camera_ = camera;
  resolution_m_ = map.resolution();
  ray_length_m_ = config_.ray_length_m > 0.0 ? config_.ray_length_m : cam.dMax();
  const int n = config_.n_directions;
  const double width = kTwoPi / n;  // of a section
  const double fov_v = cam.rayYMax() > cam.rayYMin() ? std::atan(cam.rayYMax()) - std::atan(cam.rayYMin()) : 0.0;
  // The original's ray grid: the pixels of the section over the downsampling factor at the
  // range, at most the pixels themselves.
  const int px_x = std::max(1, camera.width_px / config_.n_sections_fov);
  const int cx = std::clamp(static_cast<int>(std::ceil(ray_length_m_ * width / (resolution_m_ * config_.downsampling) - 1e-9)), 1, px_x);
  const int cy = std::clamp(static_cast<int>(std::ceil(ray_length_m_ * fov_v / (resolution_m_ * config_.downsampling) - 1e-9)), 1,
                            std::max(1, camera.height_px));
  const double half_w = std::tan(0.5 * width);
  const Mat3 R_BC = camera.T_BC.linear();
  // The camera's optical axis in the body frame, and its own yaw: a section is where the
  // body faces, and the camera then looks its mount's yaw further.
  std::vector<Vec3> base;
  base.reserve(static_cast<std::size_t>(cx) * cy);
  for (int j = 0; j < cy; ++j) {
    const double yn = cam.rayYMin() + (cam.rayYMax() - cam.rayYMin()) * (j + 0.5) / cy;
    for (int i = 0; i < cx; ++i) {
      const double xn = half_w * (2.0 * (i + 0.5) / cx - 1.0);
      base.push_back((R_BC * Vec3(xn, yn, 1.0)).normalized());
    }
  }
  rays_B_.assign(static_cast<std::size_t>(n), {});
  origin_B_.assign(static_cast<std::size_t>(n), Vec3::Zero());
  for (int s = 0; s < n; ++s) {
    const Mat3 R = yawRotation(s * width);
    auto& rays = rays_B_[static_cast<std::size_t>(s)];
    rays.reserve(base.size());
    for (const Vec3& d : base) rays.push_back(R * d);
    origin_B_[static_cast<std::size_t>(s)] = R * camera.T_BC.translation();
  }
  prepared_ = true;
}

const std::vector<Vec3>& EsmGain::sectionRays(const OccupancyMap& map, const CameraConfig& camera, int section,
                                              Vec3* origin_B) {
  prepare(map, camera);
  const std::size_t s = static_cast<std::size_t>(((section % config_.n_directions) + config_.n_directions) % config_.n_directions);
  if (origin_B) *origin_B = origin_B_[s];
  return rays_B_[s];
}

double EsmGain::contribution(const OccupancyMap& map, std::size_t linear, const Index3& v, double z_m) const {
  const Voxel& vx = map.voxel(linear);
  if (config_.kind == EsmGainKind::kVolumetric) return vx.state == VoxelState::kUnknown ? 1.0 : 0.0;
  if (vx.state == VoxelState::kOccupied) {
    // One more frame at z against the weight gathered so far (the original's w / (w + W)).
    const double q = std::pow(config_.impact_reference_m / std::max(z_m, 0.5 * map.resolution()), 4.0);
    const double impact = q / (q + static_cast<double>(vx.weight));
    return impact > config_.min_impact_factor ? impact : 0.0;
  }
  if (vx.state != VoxelState::kUnknown) return 0.0;
  const int k = config_.checking_distance_voxels;
  for (int dz = -1; dz <= 1; ++dz)
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) {
        if (dx == 0 && dy == 0 && dz == 0) continue;
        const Index3 w = v + k * Index3(dx, dy, dz);
        if (map.contains(w) && map.state(w) == VoxelState::kOccupied) return config_.frontier_voxel_weight;
      }
  return config_.new_voxel_weight;
}

double EsmGain::sectionGain(const OccupancyMap& map, const CameraConfig& camera, const Vec3& p_W, int section,
                            std::vector<std::size_t>* counted) {
  Vec3 o_B;
  const std::vector<Vec3>& rays = sectionRays(map, camera, section, &o_B);
  const double r = map.resolution();
  const Vec3 o_W = p_W + o_B;
  const Vec3 q0 = (o_W - map.origin_W()) / r;
  visited_.clear();
  for (const Vec3& d : rays) {
    const Vec3 q1 = q0 + d * (ray_length_m_ / r);
    walkSegmentVoxels(q0, q1, SupercoverTies{1e-9}, [&](const Index3& v, double) {
      if (!map.contains(v)) return false;  // the map box
      const std::size_t l = map.linearIndex(v);
      const VoxelState st = map.state(v);
      if (st == VoxelState::kFree) return true;
      const double z = (map.voxelCenter_W(v) - o_W).norm();
      if (z > ray_length_m_ + 0.5 * r) return true;  // touched at the range's end, centre beyond it
      const double c = contribution(map, l, v, z);
      if (c > 0.0) visited_.emplace_back(l, c);
      return st != VoxelState::kOccupied;  // the first occupied voxel ends the ray
    });
  }
  // Once per voxel, however many rays passed it (the first ray's contribution).
  std::stable_sort(visited_.begin(), visited_.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  double gain = 0.0;
  if (counted) counted->clear();
  for (std::size_t i = 0; i < visited_.size(); ++i) {
    if (i > 0 && visited_[i].first == visited_[i - 1].first) continue;
    gain += visited_[i].second;
    if (counted) counted->push_back(visited_[i].first);
  }
  return gain;
}

void EsmGain::chooseView(EsmView* view, int n_sections_fov, int n_directions, double yaw_hint_rad) {
  const int n = n_directions;
  double best = -1.0;
  int best_i = 0;
  for (int i = 0; i < n; ++i) {
    double s = 0.0;
    for (int j = 0; j < n_sections_fov; ++j) s += view->sections[static_cast<std::size_t>((i + j) % n)];
    if (s > best) {
      best = s;
      best_i = i;
    }
  }
  view->gain = std::max(best, 0.0);
  view->yaw_rad = view->gain > 0.0 ? wrapPi((best_i + 0.5 * (n_sections_fov - 1)) * kTwoPi / n) : wrapPi(yaw_hint_rad);
}

EsmView EsmGain::evaluate(const OccupancyMap& map, const CameraConfig& camera, const Vec3& p_W, double yaw_hint_rad) {
  EsmView view;
  view.sections.resize(static_cast<std::size_t>(config_.n_directions));
  for (int s = 0; s < config_.n_directions; ++s) view.sections[static_cast<std::size_t>(s)] = sectionGain(map, camera, p_W, s);
  chooseView(&view, config_.n_sections_fov, config_.n_directions, yaw_hint_rad);
  return view;
}

}  // namespace voxplore
