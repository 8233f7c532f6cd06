// Geometry of a dense voxel grid: origin, resolution, dimensions and the index arithmetic.
// Shared by the occupancy map, the distance field and the simulator's observable volume, so
// that all of them agree on which voxel a point falls in.
#pragma once

#include <cmath>
#include <cstddef>

#include "voxplore/core/map_config.hpp"
#include "voxplore/core/pose.hpp"

namespace voxplore {

/// Integer voxel coordinates.
using Index3 = Eigen::Vector3i;

/// Inclusive-exclusive box of voxel coordinates [min, max). Empty when any max <= min.
struct IndexBox {
  Index3 min = Index3::Zero();
  Index3 max = Index3::Zero();
  bool empty() const { return (max.array() <= min.array()).any(); }
  std::size_t count() const {
    return empty() ? 0 : static_cast<std::size_t>(max.x() - min.x()) * (max.y() - min.y()) * (max.z() - min.z());
  }
};

/// Voxel (i, j, k) spans origin + [i, i+1) · resolution (and likewise in y, z); linear
/// indices run x fastest, then y, then z.
class GridGeometry {
 public:
  GridGeometry() = default;
  GridGeometry(const Vec3& origin_W, double resolution_m, const Index3& dims)
      : origin_W_(origin_W), resolution_(resolution_m), dims_(dims) {}

  /// The grid covering a map box: origin at the box minimum, ceil(size / resolution) voxels
  /// per axis (a box that is not a whole number of voxels is rounded up). Validates `config`.
  static GridGeometry covering(const MapConfig& config) {
    config.validate();
    Index3 dims;
    for (int a = 0; a < 3; ++a)
      dims[a] = static_cast<int>(std::ceil((config.box_max_W[a] - config.box_min_W[a]) / config.resolution_m - 1e-9));
    return GridGeometry(config.box_min_W, config.resolution_m, dims);
  }

  const Vec3& origin_W() const { return origin_W_; }
  double resolution() const { return resolution_; }
  const Index3& dims() const { return dims_; }
  std::size_t numVoxels() const { return static_cast<std::size_t>(dims_.x()) * dims_.y() * dims_.z(); }

  bool contains(const Index3& ijk) const {
    return ijk.x() >= 0 && ijk.y() >= 0 && ijk.z() >= 0 && ijk.x() < dims_.x() && ijk.y() < dims_.y() &&
           ijk.z() < dims_.z();
  }
  std::size_t linearIndex(const Index3& ijk) const {
    return (static_cast<std::size_t>(ijk.z()) * dims_.y() + ijk.y()) * dims_.x() + ijk.x();
  }
  Index3 indexOf(std::size_t linear) const {
    const std::size_t nx = dims_.x(), ny = dims_.y();
    return Index3(static_cast<int>(linear % nx), static_cast<int>((linear / nx) % ny), static_cast<int>(linear / (nx * ny)));
  }
  /// Voxel containing p_W (may lie outside the grid: check with contains()).
  Index3 voxelAt(const Vec3& p_W) const {
    const Vec3 q = (p_W - origin_W_) / resolution_;
    return Index3(static_cast<int>(std::floor(q.x())), static_cast<int>(std::floor(q.y())),
                  static_cast<int>(std::floor(q.z())));
  }
  Vec3 voxelCenter_W(const Index3& ijk) const {
    return origin_W_ + (ijk.cast<double>() + Vec3::Constant(0.5)) * resolution_;
  }
  bool operator==(const GridGeometry& o) const {
    return origin_W_ == o.origin_W_ && resolution_ == o.resolution_ && dims_ == o.dims_;
  }
  bool operator!=(const GridGeometry& o) const { return !(*this == o); }

 private:
  Vec3 origin_W_ = Vec3::Zero();
  double resolution_ = 0.1;
  Index3 dims_ = Index3::Zero();
};

}  // namespace voxplore
