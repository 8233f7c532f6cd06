// The voxels a ray or a segment passes through: one traversal (Amanatides & Woo 1987, "A
// fast voxel traversal algorithm for ray tracing") for every component that walks the grid.
//
// Coordinates are in voxel units (voxel (i, j, k) is the unit cube [i, i+1) × [j, j+1) ×
// [k, k+1)); the ray is q(t) = q0 + t·d. The walk steps from face crossing to face crossing,
// t_max[a] being the parameter of the next crossing along axis a and t_delta[a] = 1/|d[a]|
// the parameter between two of them. It calls visit(cell, t_enter) for each voxel in order,
// t_enter being where the ray enters it (0 for the first), and stops as soon as visit
// returns false. Everything is a template resolved at compile time, so the visitor is inlined
// into the loop (no indirect call per voxel).
//
// Two choices, as policies:
//  * what happens where the ray crosses two or three faces at once (an edge or a corner):
//      OneAxisTies   – the classic walk: one face per step, ties taken x first, then y, then z.
//                      It visits the voxels the half-open ray [0, t_end) enters.
//      SupercoverTies – faces crossed within tie_eps of each other are crossed together, and
//                      the voxels the ray only grazes there are visited first, so that no
//                      voxel the closed segment [0, t_end] touches is missed, whatever the
//                      rounding (a supercover).
//  * what a cell is:
//      GridCells   – integer cells (Eigen::Vector3i) of an unbounded grid, the walk bounded
//                    by a step count.
//      LinearCells – linear indices (x fastest) of a box of dims voxels, one add per step;
//                    the walk ends where the ray leaves the box.
// The floating-point operations are the same for every policy, so a caller switching to this
// walk sees the very same voxels and parameters as its own copy gave.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <climits>
#include <cmath>
#include <cstddef>
#include <limits>

namespace voxplore {

/// One face per step; ties x, then y, then z. Visits the voxels entered at t < t_end.
struct OneAxisTies {
  static constexpr bool kSupercover = false;
  bool beforeEnd(double t, double t_end) const { return t < t_end; }
};

/// Crossings within tie_eps (in units of t) count as simultaneous; grazed voxels are visited.
/// Visits the voxels entered at t <= t_end + tie_eps.
struct SupercoverTies {
  static constexpr bool kSupercover = true;
  double tie_eps = 0.0;
  bool beforeEnd(double t, double t_end) const { return t <= t_end + tie_eps; }
};

/// Integer cells of an unbounded grid. max_steps bounds the number of crossings (each one
/// moves one to three axes); a caller that knows the end voxel passes the L1 distance to it
/// plus a margin, which only guards against rounding pathologies.
class GridCells {
 public:
  using Cell = Eigen::Vector3i;
  explicit GridCells(int max_steps = INT_MAX) : max_steps_(max_steps) {}
  bool start(const Cell& c, const int sign[3]) {
    c_ = c;
    for (int a = 0; a < 3; ++a) step_[a] = sign[a];
    return true;
  }
  bool tick() { return steps_++ < max_steps_; }
  bool step(int a) {
    c_[a] += step_[a];
    return true;
  }
  /// The cell one step away along the axes of the bit mask (bit a: axis a).
  Cell neighbour(int axes) const {
    Cell g = c_;
    for (int a = 0; a < 3; ++a)
      if (axes & (1 << a)) g[a] += step_[a];
    return g;
  }
  const Cell& cell() const { return c_; }

 private:
  Cell c_ = Cell::Zero();
  int step_[3] = {0, 0, 0};
  int max_steps_;
  int steps_ = 0;
};

/// Linear indices x + dims.x·(y + dims.y·z) of a box of dims voxels. The walk needs its start
/// inside the box and ends where the ray leaves it. Only with OneAxisTies: a supercover's
/// grazed voxels could lie outside the box.
class LinearCells {
 public:
  using Cell = std::ptrdiff_t;
  explicit LinearCells(const Eigen::Vector3i& dims) : dims_(dims) {}
  bool start(const Eigen::Vector3i& c, const int sign[3]) {
    const std::ptrdiff_t stride[3] = {1, dims_.x(), static_cast<std::ptrdiff_t>(dims_.x()) * dims_.y()};
    for (int a = 0; a < 3; ++a) {
      if (c[a] < 0 || c[a] >= dims_[a]) return false;
      step_[a] = sign[a] * stride[a];
      left_[a] = sign[a] > 0 ? dims_[a] - 1 - c[a] : sign[a] < 0 ? c[a] : 1 << 30;
    }
    idx_ = c.x() * stride[0] + c.y() * stride[1] + c.z() * stride[2];
    return true;
  }
  bool tick() { return true; }  // the box bounds the walk
  bool step(int a) {
    if (left_[a]-- == 0) return false;
    idx_ += step_[a];
    return true;
  }
  Cell cell() const { return idx_; }

 private:
  // left_ first: at offset 0 GCC addresses it from the axis index alone, one instruction
  // less per step of view gain's loop than further down the object.
  int left_[3] = {0, 0, 0};  // steps left before leaving the box along each axis
  std::ptrdiff_t step_[3] = {0, 0, 0};
  std::ptrdiff_t idx_ = 0;
  Eigen::Vector3i dims_;
};

/// How a walk ended, and the parameter t where it did: the first crossing at or past t_end
/// (kEnd), where the ray leaves the box (kLeftGrid), the entry of the voxel the visitor
/// stopped at (kStopped), 0 when the start is outside the box (kStartOutside).
struct VoxelWalkEnd {
  enum class Reason { kEnd, kStopped, kLeftGrid, kStartOutside };
  Reason reason;
  double t;
  bool stopped() const { return reason == Reason::kStopped; }
};

/// Walks q0 + t·d for t from 0 to t_end (see the file comment); cells.cell() is the last voxel
/// visited afterwards (the start voxel if none).
template <class Ties, class Cells, class Visit>
inline VoxelWalkEnd walkVoxels(const Eigen::Vector3d& q0, const Eigen::Vector3d& d, double t_end, const Ties& ties,
                               Cells& cells, Visit&& visit) {
  using Reason = VoxelWalkEnd::Reason;
  Eigen::Vector3i c;
  int sign[3];
  double t_max[3], t_delta[3];
  for (int a = 0; a < 3; ++a) {
    c[a] = static_cast<int>(std::floor(q0[a]));
    if (d[a] > 0.0) {
      sign[a] = 1; t_delta[a] = 1.0 / d[a]; t_max[a] = (c[a] + 1 - q0[a]) / d[a];
    } else if (d[a] < 0.0) {
      sign[a] = -1; t_delta[a] = -1.0 / d[a]; t_max[a] = (c[a] - q0[a]) / d[a];
    } else {
      sign[a] = 0; t_delta[a] = std::numeric_limits<double>::infinity(); t_max[a] = t_delta[a];
    }
  }
  if (!cells.start(c, sign)) return {Reason::kStartOutside, 0.0};
  if (!ties.beforeEnd(0.0, t_end)) return {Reason::kEnd, 0.0};
  if (!visit(cells.cell(), 0.0)) return {Reason::kStopped, 0.0};
  while (cells.tick()) {
    if constexpr (Ties::kSupercover) {
      const double t = std::min(t_max[0], std::min(t_max[1], t_max[2]));
      if (!ties.beforeEnd(t, t_end)) return {Reason::kEnd, t};
      int axes = 0;  // bit a set: axis a crosses a face at t
      for (int a = 0; a < 3; ++a)
        if (t_max[a] <= t + ties.tie_eps) axes |= 1 << a;
      // Through an edge or a corner: first the voxels the ray only grazes there.
      for (int sub = (axes - 1) & axes; sub != 0; sub = (sub - 1) & axes)
        if (!visit(cells.neighbour(sub), t)) return {Reason::kStopped, t};
      for (int a = 0; a < 3; ++a)
        if (axes & (1 << a)) {
          cells.step(a);
          t_max[a] += t_delta[a];
        }
      if (!visit(cells.cell(), t)) return {Reason::kStopped, t};
    } else {
      const bool x_first = (t_max[0] <= t_max[1]) & (t_max[0] <= t_max[2]);
      const int a = x_first ? 0 : (t_max[1] <= t_max[2] ? 1 : 2);
      const double t = t_max[a];
      if (!ties.beforeEnd(t, t_end)) return {Reason::kEnd, t};
      if (!cells.step(a)) return {Reason::kLeftGrid, t};
      t_max[a] += t_delta[a];
      if (!visit(cells.cell(), t)) return {Reason::kStopped, t};
    }
  }
  return {Reason::kEnd, std::min(t_max[0], std::min(t_max[1], t_max[2]))};
}

/// Every voxel the segment qa→qb (voxel units) touches, in order, on an unbounded grid, t
/// being the segment parameter in [0, 1]. The voxel floor(qb) is always visited last, even
/// where rounding leaves the walk one face short of it. Returns false as soon as visit does.
template <class Ties, class Visit>
inline bool walkSegmentVoxels(const Eigen::Vector3d& qa, const Eigen::Vector3d& qb, const Ties& ties, Visit&& visit) {
  const Eigen::Vector3i start(static_cast<int>(std::floor(qa.x())), static_cast<int>(std::floor(qa.y())),
                              static_cast<int>(std::floor(qa.z())));
  const Eigen::Vector3i end(static_cast<int>(std::floor(qb.x())), static_cast<int>(std::floor(qb.y())),
                            static_cast<int>(std::floor(qb.z())));
  // Each crossing moves at least one axis one voxel towards `end`.
  GridCells cells((end - start).cwiseAbs().sum() + 8);
  if (walkVoxels(qa, qb - qa, 1.0, ties, cells, visit).stopped()) return false;
  if (cells.cell() != end && !visit(end, 1.0)) return false;
  return true;
}

}  // namespace voxplore
