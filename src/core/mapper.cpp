#include "voxplore/core/mapper.hpp"

#include <algorithm>
#include <string>

#include "voxplore/core/error.hpp"
#include "voxplore/core/validation.hpp"

namespace voxplore {

void MapperConfig::validate() const {
  map.validate();
  requireInRange("mapper", "edf_clip_m", edf_clip_m, 0.05, 10.0, "m");
  requireInRange("mapper", "edf_period_s", edf_period_s, 1e-3, 60.0, "s");
}

namespace {
const MapperConfig& validated(const MapperConfig& c) {
  c.validate();
  return c;
}
}  // namespace

Mapper::Mapper(const MapperConfig& config, const PinholeCamera& camera)
    : config_(validated(config)),
      map_(config.map),
      edf_(config.edf_clip_m),
      integrator_(camera),
      period_ns_(std::max<TimeNs>(1, nanoseconds(config.edf_period_s))) {}

IntegrationStats Mapper::integrate(const DepthImage& depth, const Transform& T_WC) {
  return integrator_.integrate(depth, T_WC, map_);
}

std::size_t Mapper::clearSphere(const Vec3& p_W, double radius_m, std::vector<std::size_t>* cleared) {
  if (!p_W.allFinite() || !(radius_m > 0.0)) return 0;
  std::size_t n = 0;
  const double r = radius_m;
  const Index3 lo = map_.voxelAt(p_W - Vec3::Constant(r));
  const Index3 hi = map_.voxelAt(p_W + Vec3::Constant(r));
  for (int z = std::max(0, lo.z()); z <= std::min(map_.dims().z() - 1, hi.z()); ++z)
    for (int y = std::max(0, lo.y()); y <= std::min(map_.dims().y() - 1, hi.y()); ++y)
      for (int x = std::max(0, lo.x()); x <= std::min(map_.dims().x() - 1, hi.x()); ++x) {
        const Index3 c(x, y, z);
        if ((map_.voxelCenter_W(c) - p_W).norm() > r) continue;
        const std::size_t i = map_.linearIndex(c);
        if (map_.voxel(i).state != VoxelState::kUnknown) continue;
        map_.fuse(i, 1.0f, 1);
        ++n;
        if (cleared) cleared->push_back(i);
      }
  map_.commitUpdate();
  return n;
}

bool Mapper::refreshIfDue(TimeNs t) {
  if (refreshed_once_ && t < next_refresh_) return false;
  edf_.update(map_);
  refreshed_once_ = true;
  // The next multiple of the period on the caller's clock (floor division for any sign).
  TimeNs q = t / period_ns_;
  if (q * period_ns_ > t) --q;
  next_refresh_ = (q + 1) * period_ns_;
  return true;
}

void Mapper::refreshNow() { edf_.update(map_); }

}  // namespace voxplore
