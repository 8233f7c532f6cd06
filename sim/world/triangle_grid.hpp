// Uniform grid of triangle lists over a mesh: exact nearest-triangle queries within a radius
// (the quadrotor's collision sphere, the reconstruction metrics' point-to-mesh distance).
//
// A triangle is listed in every cell its bounding box overlaps and whose box its plane cuts
// (a conservative test: any cell holding a point of the triangle passes it). The cell count is
// capped (about 4 bytes per cell) by growing the cells for huge scenes.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "voxplore/recon/triangle_mesh.hpp"

namespace voxplore::sim {

struct Triangle {
  Vec3 a, b, c;
};

struct NearestHit {
  double distance = std::numeric_limits<double>::infinity();
  Vec3 point = Vec3::Zero();
  std::size_t triangle = 0;
};

class TriangleGrid {
 public:
  TriangleGrid() = default;
  TriangleGrid(const TriangleMesh& mesh, double cell_m) { build(mesh, cell_m); }

  void build(const TriangleMesh& mesh, double cell_m) {
    tris_.clear();
    cell_start_.clear();
    items_.clear();
    if (mesh.empty()) return;
    tris_.reserve(mesh.numTriangles());
    for (const auto& t : mesh.triangles)
      tris_.push_back({mesh.vertices[t[0]].cast<double>(), mesh.vertices[t[1]].cast<double>(),
                       mesh.vertices[t[2]].cast<double>()});
    Vec3 lo, hi;
    mesh.bounds(&lo, &hi);
    // Cap the cell count (memory ~ 4 bytes per cell) by growing the cells for huge scenes.
    constexpr double kMaxCells = double(1 << 22);
    cell_ = cell_m;
    for (;;) {
      const Vec3 n = ((hi - lo) / cell_).array().floor() + 1.0;
      if (n.prod() <= kMaxCells) {
        dims_ = n.cast<int>();
        break;
      }
      cell_ *= 1.5;
    }
    origin_ = lo;
    const std::size_t num_cells = std::size_t(dims_.x()) * dims_.y() * dims_.z();

    // Two passes (count, fill) give a compact CSR layout: cell_start_[c] .. cell_start_[c+1].
    std::vector<std::uint32_t> counts(num_cells + 1, 0);
    auto forEachCell = [&](std::size_t ti, auto&& fn) {
      const Triangle& t = tris_[ti];
      const Vec3 tlo = t.a.cwiseMin(t.b).cwiseMin(t.c), thi = t.a.cwiseMax(t.b).cwiseMax(t.c);
      const Eigen::Vector3i c0 = cellOf(tlo), c1 = cellOf(thi);
      Vec3 normal = (t.b - t.a).cross(t.c - t.a);
      const double nn = normal.norm();
      normal = nn > 0.0 ? Vec3(normal / nn) : Vec3::Zero();
      // Padding absorbs rounding so that the test stays conservative.
      const double half = 0.5 * cell_ * (1.0 + 1e-6) + 1e-9;
      const double reach = half * normal.cwiseAbs().sum();
      for (int z = c0.z(); z <= c1.z(); ++z)
        for (int y = c0.y(); y <= c1.y(); ++y)
          for (int x = c0.x(); x <= c1.x(); ++x) {
            const Vec3 centre = origin_ + cell_ * (Vec3(x, y, z) + Vec3::Constant(0.5));
            if (std::abs(normal.dot(centre - t.a)) <= reach) fn(index(x, y, z));
          }
    };
    for (std::size_t ti = 0; ti < tris_.size(); ++ti) forEachCell(ti, [&](std::size_t c) { ++counts[c + 1]; });
    for (std::size_t c = 0; c < num_cells; ++c) counts[c + 1] += counts[c];
    cell_start_ = counts;
    items_.resize(cell_start_.back());
    std::vector<std::uint32_t> fill(cell_start_.begin(), cell_start_.end() - 1);
    for (std::size_t ti = 0; ti < tris_.size(); ++ti)
      forEachCell(ti, [&](std::size_t c) { items_[fill[c]++] = static_cast<std::uint32_t>(ti); });
  }

  bool empty() const { return tris_.empty(); }
  std::size_t numTriangles() const { return tris_.size(); }

  // Nearest triangle within max_d of p (hit.distance = ∞ if none). A triangle listed in several
  // visited cells is evaluated more than once; the minimum is unaffected, and skipping the
  // bookkeeping keeps the query const and allocation-free.
  NearestHit nearest(const Vec3& p, double max_d) const {
    NearestHit hit;
    if (tris_.empty()) return hit;
    const Vec3 qlo = p.array() - max_d, qhi = p.array() + max_d;
    const Vec3 glo = origin_, ghi = origin_ + cell_ * dims_.cast<double>();
    if ((qhi.array() < glo.array()).any() || (qlo.array() > ghi.array()).any()) return hit;
    const Eigen::Vector3i c0 = cellOf(qlo), c1 = cellOf(qhi);
    double best2 = max_d * max_d;
    for (int z = c0.z(); z <= c1.z(); ++z)
      for (int y = c0.y(); y <= c1.y(); ++y)
        for (int x = c0.x(); x <= c1.x(); ++x) {
          const std::size_t c = index(x, y, z);
          for (std::uint32_t k = cell_start_[c]; k < cell_start_[c + 1]; ++k) {
            const std::uint32_t ti = items_[k];
            const Triangle& t = tris_[ti];
            const Vec3 q = closestPointOnTriangle(p, t.a, t.b, t.c);
            const double d2 = (p - q).squaredNorm();
            if (d2 < best2) {  // ties keep the first found: the visiting order is fixed
              best2 = d2;
              hit.distance = std::sqrt(d2);
              hit.point = q;
              hit.triangle = ti;
            }
          }
        }
    return hit;
  }

  Vec3 triangleNormal(std::size_t ti) const {
    const Triangle& t = tris_[ti];
    return (t.b - t.a).cross(t.c - t.a).normalized();
  }

 private:
  Eigen::Vector3i cellOf(const Vec3& p) const {
    Eigen::Vector3i c;
    for (int a = 0; a < 3; ++a)
      c[a] = std::clamp(static_cast<int>(std::floor((p[a] - origin_[a]) / cell_)), 0, dims_[a] - 1);
    return c;
  }
  std::size_t index(int x, int y, int z) const {
    return (std::size_t(z) * dims_.y() + std::size_t(y)) * dims_.x() + std::size_t(x);
  }

  std::vector<Triangle> tris_;
  Vec3 origin_ = Vec3::Zero();
  double cell_ = 1.0;
  Eigen::Vector3i dims_ = Eigen::Vector3i::Ones();
  std::vector<std::uint32_t> cell_start_;
  std::vector<std::uint32_t> items_;
};

}  // namespace voxplore::sim
