#include "sim/eval/recon_metrics.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "sim/world/cache_key.hpp"
#include "sim/world/triangle_grid.hpp"
#include "voxplore/core/error.hpp"

namespace voxplore::sim {

namespace {

}  // namespace

std::vector<Vec3> downsampleMean(const std::vector<Vec3>& points, double cell_m) {
  if (!(cell_m > 0.0) || !std::isfinite(cell_m))
    throw InvalidArgument("downsampling cell " + std::to_string(cell_m) + " m must be positive and finite");
  struct Sum {
    Vec3 s = Vec3::Zero();
    std::size_t n = 0;
  };
  std::unordered_map<std::uint64_t, std::size_t> slot;
  std::vector<Sum> sums;
  slot.reserve(points.size());
  for (const Vec3& p : points) {
    if (!p.allFinite()) continue;
    const std::uint64_t k = packCell(static_cast<std::int64_t>(std::floor(p.x() / cell_m)),
                                     static_cast<std::int64_t>(std::floor(p.y() / cell_m)),
                                     static_cast<std::int64_t>(std::floor(p.z() / cell_m)));
    auto [it, inserted] = slot.try_emplace(k, sums.size());
    if (inserted) sums.emplace_back();
    Sum& s = sums[it->second];
    s.s += p;
    ++s.n;
  }
  std::vector<Vec3> out;
  out.reserve(sums.size());
  for (const Sum& s : sums) out.push_back(s.s / static_cast<double>(s.n));
  return out;
}

PointIndex::PointIndex(const std::vector<Vec3>& points, double radius_m) : radius_(radius_m) {
  if (!(radius_m > 0.0) || !std::isfinite(radius_m))
    throw InvalidArgument("point index radius " + std::to_string(radius_m) + " m must be positive and finite");
  std::vector<std::pair<std::uint64_t, std::uint32_t>> keyed;
  keyed.reserve(points.size());
  for (std::size_t i = 0; i < points.size(); ++i)
    if (points[i].allFinite()) keyed.emplace_back(key(points[i]), static_cast<std::uint32_t>(i));
  std::sort(keyed.begin(), keyed.end());
  points_.reserve(keyed.size());
  cells_.reserve(keyed.size() / 2 + 1);
  for (std::size_t i = 0; i < keyed.size();) {
    std::size_t j = i;
    while (j < keyed.size() && keyed[j].first == keyed[i].first) points_.push_back(points[keyed[j++].second].cast<float>());
    cells_.emplace(keyed[i].first, std::make_pair(static_cast<std::uint32_t>(i), static_cast<std::uint32_t>(j)));
    i = j;
  }
}

std::uint64_t PointIndex::key(const Vec3& p) const {
  return packCell(static_cast<std::int64_t>(std::floor(p.x() / radius_)),
                  static_cast<std::int64_t>(std::floor(p.y() / radius_)),
                  static_cast<std::int64_t>(std::floor(p.z() / radius_)));
}

template <typename F>
void PointIndex::forEachNear(const Vec3& p, F&& fn) const {
  const std::int64_t cx = static_cast<std::int64_t>(std::floor(p.x() / radius_));
  const std::int64_t cy = static_cast<std::int64_t>(std::floor(p.y() / radius_));
  const std::int64_t cz = static_cast<std::int64_t>(std::floor(p.z() / radius_));
  const double r2 = radius_ * radius_;
  for (std::int64_t dz = -1; dz <= 1; ++dz)
    for (std::int64_t dy = -1; dy <= 1; ++dy)
      for (std::int64_t dx = -1; dx <= 1; ++dx) {
        const auto it = cells_.find(packCell(cx + dx, cy + dy, cz + dz));
        if (it == cells_.end()) continue;
        for (std::uint32_t i = it->second.first; i < it->second.second; ++i)
          if ((points_[i].cast<double>() - p).squaredNorm() < r2 && !fn(i)) return;
      }
}

bool PointIndex::anyWithin(const Vec3& p) const {
  if (!p.allFinite()) return false;
  bool found = false;
  forEachNear(p, [&](std::uint32_t) { return !(found = true); });
  return found;
}

std::size_t PointIndex::markWithin(const Vec3& p, std::vector<std::uint8_t>* marks) const {
  if (!p.allFinite()) return 0;
  std::size_t marked = 0;
  forEachNear(p, [&](std::uint32_t i) {
    if (!(*marks)[i]) {
      (*marks)[i] = 1;
      ++marked;
    }
    return true;
  });
  return marked;
}

double recallOf(const PointIndex& ground_truth, const std::vector<Vec3>& reconstruction) {
  if (ground_truth.size() == 0) return 0.0;
  std::vector<std::uint8_t> marks(ground_truth.size(), 0);
  std::size_t matched = 0;
  for (const Vec3& p : reconstruction) matched += ground_truth.markWithin(p, &marks);  // thesis eq. 3.5
  return static_cast<double>(matched) / static_cast<double>(ground_truth.size());  // eq. 3.6
}

double precisionOf(const PointIndex& ground_truth, const std::vector<Vec3>& reconstruction) {
  if (reconstruction.empty()) return 0.0;
  std::size_t matched = 0;
  for (const Vec3& p : reconstruction) matched += ground_truth.anyWithin(p) ? 1 : 0;  // thesis eq. 3.7
  return static_cast<double>(matched) / static_cast<double>(reconstruction.size());  // eq. 3.8
}

double fractionMatched(const std::vector<Vec3>& reference, const std::vector<Vec3>& query, double eps_m) {
  return recallOf(PointIndex(reference, eps_m), query);
}

double fScore(double precision, double recall) {
  const double s = precision + recall;
  return s > 0.0 ? 2.0 * precision * recall / s : 0.0;  // thesis eq. 3.9
}

double rmseToMesh(const std::vector<Vec3>& points, const TriangleMesh& mesh) {
  if (points.empty()) return 0.0;
  if (mesh.empty()) throw Error("RMSE to an empty mesh");
  Vec3 lo, hi;
  mesh.bounds(&lo, &hi);
  const double extent = (hi - lo).norm() + 1.0;
  const TriangleGrid grid(mesh, 0.25);
  double sum2 = 0.0;
  for (const Vec3& p : points) {
    // Grow the search radius until a triangle is found (reconstructed points lie near
    // surfaces, so the first radius almost always suffices).
    double r = 0.5;
    NearestHit hit = grid.nearest(p, r);
    while (!std::isfinite(hit.distance) && r < extent + (p - lo).norm()) {
      r *= 4.0;
      hit = grid.nearest(p, r);
    }
    sum2 += hit.distance * hit.distance;  // thesis eq. 3.10
  }
  return std::sqrt(sum2 / static_cast<double>(points.size()));  // eq. 3.11 (as an RMSE)
}

ReconstructionScore scoreReconstruction(const std::vector<Vec3>& reconstruction, const PointIndex& ground_truth,
                                        const TriangleMesh& mesh, double tau_m) {
  ReconstructionScore s;
  const std::vector<Vec3> m = downsampleMean(reconstruction, tau_m);
  s.reconstructed_points = m.size();
  s.ground_truth_points = ground_truth.size();
  s.recall = recallOf(ground_truth, m);
  s.precision = precisionOf(ground_truth, m);
  s.fscore = fScore(s.precision, s.recall);
  s.rmse_m = m.empty() ? 0.0 : rmseToMesh(m, mesh);
  return s;
}

ReconstructionScore scoreReconstruction(const std::vector<Vec3>& reconstruction, const std::vector<Vec3>& ground_truth,
                                        const TriangleMesh& mesh, double tau_m) {
  return scoreReconstruction(reconstruction, PointIndex(downsampleMean(ground_truth, tau_m), 2.0 * tau_m), mesh, tau_m);
}

}  // namespace voxplore::sim
