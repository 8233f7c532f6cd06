#include "voxplore/planning/octomap_view.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

#include <octomap/OcTree.h>

#include "voxplore/core/error.hpp"
#include "voxplore/core/validation.hpp"

namespace voxplore {

namespace {

octomap::point3d pt(const Vec3& p) {
  return octomap::point3d(static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z()));
}
Vec3 vec(const octomap::point3d& p) { return Vec3(p.x(), p.y(), p.z()); }

OctoCell worse(OctoCell a, OctoCell b) {
  auto rank = [](OctoCell c) { return c == OctoCell::kOccupied ? 2 : c == OctoCell::kUnknown ? 1 : 0; };
  return rank(a) >= rank(b) ? a : b;
}

}  // namespace

void OctomapViewConfig::validate() const {
  const std::string c = "octomap";
  requireInRangeOpenLow(c, "resolution_m", resolution_m, 0.01, 5.0, "m");
  requireInRangeOpenLow(c, "max_range_m", max_range_m, 0.0, 100.0, "m");
  requireInOpenRange(c, "probability_hit", probability_hit, 0.5, 1.0);
  requireInOpenRange(c, "probability_miss", probability_miss, 0.0, 0.5);
  requireInOpenRange(c, "clamping_min", clamping_min, 0.0, 0.5);
  requireInOpenRange(c, "clamping_max", clamping_max, 0.5, 1.0);
  requireInRange(c, "occupancy_threshold", occupancy_threshold, clamping_min, clamping_max);
  requireInRange(c, "pixel_stride", pixel_stride, 1, 64);
  requireInRange(c, "modelled_cost_per_frame_s", modelled_cost_per_frame_s, 0.0, 10.0, "s");
  requireInRange(c, "modelled_cost_per_point_s", modelled_cost_per_point_s, 0.0, 1e-3, "s");
}

bool OctomapViewConfig::parse(const std::string& who, const std::string& key, const std::string& value) {
  auto num = [&] { return parseSettingNumber(who, key, value); };
  if (key == "resolution_m") resolution_m = num();
  else if (key == "max_range_m") max_range_m = num();
  else if (key == "probability_hit") probability_hit = num();
  else if (key == "probability_miss") probability_miss = num();
  else if (key == "clamping_min") clamping_min = num();
  else if (key == "clamping_max") clamping_max = num();
  else if (key == "occupancy_threshold") occupancy_threshold = num();
  else if (key == "pixel_stride") {
    const std::size_t s = parseSettingCount(who, key, value);
    if (s < 1 || s > 64) throw InvalidArgument(who + ": octomap_pixel_stride = " + value + " is out of [1, 64]");
    pixel_stride = static_cast<int>(s);
  } else if (key == "mapping_thread") mapping_thread = parseSettingSwitch(who, key, value);
  else if (key == "modelled_cost_per_frame_s") modelled_cost_per_frame_s = num();
  else if (key == "modelled_cost_per_point_s") modelled_cost_per_point_s = num();
  else return false;
  return true;
}

const char* OctomapViewConfig::keys() {
  return "octomap_resolution_m, octomap_max_range_m, octomap_probability_hit, octomap_probability_miss, "
         "octomap_clamping_min, octomap_clamping_max, octomap_occupancy_threshold, octomap_pixel_stride, "
         "octomap_mapping_thread, octomap_modelled_cost_per_frame_s, octomap_modelled_cost_per_point_s";
}

std::vector<std::pair<std::string, double>> OctomapMappingStats::named() const {
  return {{"octomap_frames_offered", static_cast<double>(offered)},
          {"octomap_frames_taken", static_cast<double>(taken)},
          {"octomap_frames_dropped", static_cast<double>(dropped_busy + dropped_locked)},
          {"octomap_dropped_share", droppedShare()},
          {"octomap_mean_update_s", taken ? update_s / static_cast<double>(taken) : 0.0},
          {"octomap_max_update_s", max_update_s}};
}

struct OctomapView::Impl {
  explicit Impl(const OctomapViewConfig& c) : tree(c.resolution_m) {
    tree.setProbHit(c.probability_hit);
    tree.setProbMiss(c.probability_miss);
    tree.setClampingThresMin(c.clamping_min);
    tree.setClampingThresMax(c.clamping_max);
    tree.setOccupancyThres(c.occupancy_threshold);
  }
  octomap::OcTree tree;
  octomap::Pointcloud cloud;
  mutable octomap::KeyRay ray;

  OctoCell state(const octomap::OcTreeKey& key) const {
    const octomap::OcTreeNode* n = tree.search(key);
    if (!n) return OctoCell::kUnknown;
    return tree.isNodeOccupied(n) ? OctoCell::kOccupied : OctoCell::kFree;
  }
};

OctomapView::OctomapView(const OctomapViewConfig& config) : config_(config) {
  config_.validate();
  impl_ = std::make_unique<Impl>(config_);
}

OctomapView::~OctomapView() = default;

bool OctomapView::offer(const DepthImage& depth_m, const PinholeCamera& camera, const Transform& T_WC, double t_s,
                        bool deterministic) {
  ++stats_.offered;
  std::unique_lock<std::mutex> lk(mutex_, std::try_to_lock);
  if (!lk.owns_lock()) {
    ++stats_.dropped_locked;
    return false;
  }
  if (!std::isfinite(t_s) || !T_WC.matrix().allFinite() || depth_m.width() != camera.width() ||
      depth_m.height() != camera.height()) {
    ++stats_.dropped_busy;
    return false;
  }
  if (config_.mapping_thread && t_s < busy_until_s_) {
    ++stats_.dropped_busy;
    return false;
  }
  const auto wall0 = std::chrono::steady_clock::now();
  octomap::Pointcloud& cloud = impl_->cloud;
  cloud.clear();
  const double d_min = camera.dMin(), d_max = camera.dMax();
  const int s = config_.pixel_stride;
  const Mat3 R = T_WC.linear();
  const Vec3 o = T_WC.translation();
  for (int v = 0; v < camera.height(); v += s) {
    const float* row = depth_m.row(v);
    for (int u = 0; u < camera.width(); u += s) {
      const double d = row[u];
      if (!(d > 0.0) || !(d >= d_min) || !(d < d_max)) continue;  // no return or invalid: nothing
      const Vec2 r = camera.pixelRay(u, v);
      cloud.push_back(pt(o + R * Vec3(r.x() * d, r.y() * d, d)));
    }
  }
  impl_->tree.insertPointCloud(cloud, pt(o), config_.max_range_m, /*lazy_eval=*/false, /*discretize=*/false);
  const double measured = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  const double cost = deterministic ? config_.modelled_cost_per_frame_s +
                                          config_.modelled_cost_per_point_s * static_cast<double>(cloud.size())
                                    : measured;
  busy_until_s_ = t_s + cost;
  ++stats_.taken;
  stats_.points += cloud.size();
  stats_.update_s += cost;
  stats_.max_update_s = std::max(stats_.max_update_s, cost);
  ++version_;
  return true;
}

OctoCell OctomapView::cell(const Vec3& p_W) const {
  octomap::OcTreeKey key;
  if (!impl_->tree.coordToKeyChecked(pt(p_W), key)) return OctoCell::kUnknown;
  return impl_->state(key);
}

float OctomapView::logOdds(const Vec3& p_W, bool* known) const {
  octomap::OcTreeKey key;
  const octomap::OcTreeNode* n = impl_->tree.coordToKeyChecked(pt(p_W), key) ? impl_->tree.search(key) : nullptr;
  if (known) *known = n != nullptr;
  return n ? n->getLogOdds() : 0.0f;
}

OctoCell OctomapView::lineStatus(const Vec3& a_W, const Vec3& b_W) const {
  if (!impl_->tree.computeRayKeys(pt(a_W), pt(b_W), impl_->ray)) return OctoCell::kUnknown;
  OctoCell worst = OctoCell::kFree;
  for (const octomap::OcTreeKey& k : impl_->ray) {
    worst = worse(worst, impl_->state(k));
    if (worst == OctoCell::kOccupied) break;
  }
  return worst;
}

OctoCell OctomapView::boxLineStatus(const Vec3& a_W, const Vec3& b_W, const Vec3& box_m) const {
  const double res = config_.resolution_m;
  int n[3];
  for (int i = 0; i < 3; ++i) n[i] = std::max(1, static_cast<int>(std::ceil(box_m[i] / res)));
  OctoCell worst = OctoCell::kFree;
  for (int ix = 0; ix <= n[0]; ++ix)
    for (int iy = 0; iy <= n[1]; ++iy)
      for (int iz = 0; iz <= n[2]; ++iz) {
        const Vec3 off(box_m.x() * (static_cast<double>(ix) / n[0] - 0.5), box_m.y() * (static_cast<double>(iy) / n[1] - 0.5),
                       box_m.z() * (static_cast<double>(iz) / n[2] - 0.5));
        worst = worse(worst, lineStatus(a_W + off, b_W + off));
        worst = worse(worst, cell(b_W + off));
        if (worst == OctoCell::kOccupied) return worst;
      }
  return worst;
}

bool OctomapView::occluded(const Vec3& origin_W, const Vec3& target_W) const {
  if (!impl_->tree.computeRayKeys(pt(origin_W), pt(target_W), impl_->ray)) return false;
  for (const octomap::OcTreeKey& k : impl_->ray)
    if (impl_->state(k) == OctoCell::kOccupied) return true;
  return false;
}

void OctomapView::forEachLeafAbove(const Vec3& lo_W, const Vec3& hi_W, float min_log_odds,
                                   const std::function<void(const Vec3&, double, float)>& f) const {
  octomap::OcTreeKey klo, khi;
  if (!impl_->tree.coordToKeyChecked(pt(lo_W), klo) || !impl_->tree.coordToKeyChecked(pt(hi_W), khi)) return;
  for (auto it = impl_->tree.begin_leafs_bbx(klo, khi), end = impl_->tree.end_leafs_bbx(); it != end; ++it)
    if (it->getLogOdds() > min_log_odds) f(vec(it.getCoordinate()), it.getSize(), it->getLogOdds());
}

Vec3 OctomapView::voxelCentre(const Vec3& p_W) const {
  octomap::OcTreeKey key;
  if (!impl_->tree.coordToKeyChecked(pt(p_W), key)) return p_W;
  return vec(impl_->tree.keyToCoord(key));
}

void OctomapView::setBoxFree(const Vec3& centre_W, const Vec3& half_m) {
  const double res = config_.resolution_m;
  const Vec3 first = voxelCentre(centre_W - half_m), last = voxelCentre(centre_W + half_m);
  const float free_lo = impl_->tree.getClampingThresMinLog();
  bool changed = false;
  // Every voxel the box overlaps, from the one holding its low corner to the one holding its
  // high corner.
  for (double x = first.x(); x <= last.x() + 0.5 * res; x += res)
    for (double y = first.y(); y <= last.y() + 0.5 * res; y += res)
      for (double z = first.z(); z <= last.z() + 0.5 * res; z += res) {
        octomap::OcTreeKey key;
        if (!impl_->tree.coordToKeyChecked(pt(Vec3(x, y, z)), key) || impl_->state(key) != OctoCell::kUnknown) continue;
        impl_->tree.setNodeValue(key, free_lo);
        changed = true;
      }
  if (changed) ++version_;
}

void OctomapView::setCell(const Vec3& p_W, OctoCell state) {
  octomap::OcTreeKey key;
  if (!impl_->tree.coordToKeyChecked(pt(p_W), key)) return;
  if (state == OctoCell::kUnknown) impl_->tree.deleteNode(key);
  else impl_->tree.setNodeValue(key, state == OctoCell::kOccupied ? impl_->tree.getClampingThresMaxLog()
                                                                  : impl_->tree.getClampingThresMinLog());
  ++version_;
}

}  // namespace voxplore
