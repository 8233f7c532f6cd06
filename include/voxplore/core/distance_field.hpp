// Euclidean distance field to the nearest occupied-or-unknown voxel (thesis §2.4.2, DESIGN §4.1).
//
// Felzenszwalb & Huttenlocher (2012) separable squared EDT, one pass per axis, in metres
// between voxel centres, clipped at `clip_m`. Only voxels of the grid are obstacles: space
// outside the map box is not (planners bound their state space by the box).
#pragma once

#include <cstdint>
#include <vector>

#include "voxplore/core/occupancy_map.hpp"

namespace voxplore {

class DistanceField {
 public:
  /// `clip_m` > 0: distances at or beyond it read as clip_m (thesis: 1 m; DESIGN: 1–2 m).
  explicit DistanceField(double clip_m = 1.0);

  double clip_m() const { return clip_m_; }

  /// Full recompute over the whole grid.
  void computeFull(const OccupancyMap& map);

  /// Recomputes only what voxels changed in `changed` can affect: the box grown by the clip
  /// distance, solved on that box grown once more (so values are exact, not approximate).
  /// Falls back to computeFull() when the grid size differs from the last computation.
  void computeRegion(const OccupancyMap& map, const IndexBox& changed);

  /// Brings the field up to date with `map`: full the first time, then only the region that
  /// changed since the map version of the previous call.
  void update(const OccupancyMap& map);

  /// Map version the field was last computed from.
  std::uint64_t mapVersion() const { return map_version_; }

  const Index3& dims() const { return grid_.dims(); }
  /// The grid of the map it was computed from (voxel counts zero before the first computation).
  const GridGeometry& grid() const { return grid_; }
  bool empty() const { return distance_m_.empty(); }
  /// Distance in metres of voxel `linear` (same indexing as the map).
  float distance(std::size_t linear) const { return distance_m_[linear]; }
  float distance(const Index3& ijk) const {
    return distance_m_[(static_cast<std::size_t>(ijk.z()) * grid_.dims().y() + ijk.y()) * grid_.dims().x() + ijk.x()];
  }
  /// Distance of the voxel containing p_W; 0 outside the grid (outside is not navigable).
  float distanceAt(const OccupancyMap& map, const Vec3& p_W) const;
  const std::vector<float>& data() const { return distance_m_; }

 private:
  void solveBox(const OccupancyMap& map, const IndexBox& solve, const IndexBox& write);
  void prepare(const OccupancyMap& map);

  /// One parabola of a 1D lower envelope (F&H 2012 §2.1): apex position v, height f, and the
  /// left end of its envelope interval as the exact rational v + zn/zd (zd == 0: -infinity).
  struct Parabola {
    std::int64_t zn;
    std::int32_t zd;
    std::int32_t v;
    std::int32_t f;
  };

  double clip_m_;
  GridGeometry grid_;  ///< the grid it was computed on
  std::uint64_t map_version_ = 0;
  std::vector<float> distance_m_;
  // Integer limits for the current grid (see distance_field.cpp): squared distances are
  // capped at cap_ (everything >= cap_ reads clip_m); w_ = ceil(sqrt(cap_)) voxels.
  std::int32_t cap_ = 0;
  std::int32_t w_ = 0;
  double lut_resolution_ = 0.0;
  // scratch (kept to avoid reallocation between calls)
  std::vector<std::int32_t> sq_;      ///< squared distances after the x and y passes (solve box)
  std::vector<std::int32_t> slice_;   ///< one z-slice of the solve box after the x pass
  std::vector<std::int32_t> lines_;   ///< a batch of gathered z-lines, interleaved
  std::vector<std::int32_t> sq_of_dx_;  ///< dx -> min(dx^2, cap_) for dx in [0, w_]
  std::vector<float> metres_of_sq_;   ///< squared distance -> metres, for values <= cap_
  std::vector<Parabola> envelope_;
};

}  // namespace voxplore
