// Euclidean distance field to the nearest obstacle (occupied or unknown voxel), thesis §2.4.2.
//
// Algorithm: P. Felzenszwalb and D. Huttenlocher, "Distance transforms of sampled functions",
// Theory of Computing 8 (2012). The squared Euclidean distance transform is separable: one 1D
// transform per axis, D(x,y,z) = min_z' [ (z-z')^2 + min_y' [ (y-y')^2 + min_x' [ (x-x')^2 +
// f(x',y',z') ] ] ], with f = 0 at obstacles and +inf elsewhere. Each 1D transform is the lower
// envelope of the parabolas rooted at every sample (their §2.1, Algorithm "DT(f)"), linear time.
//
// Exactness. Everything is computed in integer voxel units, so squared distances are exact
// integers and the result equals a brute-force nearest-obstacle search bit for bit:
//  * Values are capped at CAP (computed in prepare()). min(·, CAP) commutes with every step of
//    the transform, because min(min(a, CAP) + d, CAP) = min(a + d, CAP) for d >= 0: a value
//    that is >= CAP ends up clipped anyway, and a value below CAP is never obtained through a
//    capped term. Hence all stored values are <= CAP < 2^31 and fit int32.
//  * CAP is the smallest integer k with sqrt(k)·r >= clip_m in the very floating-point
//    expression used for the output (so every capped value reads exactly clip_m), but never
//    more than the largest squared distance the grid can hold plus one (so a huge clip still
//    fits int32: then only "no obstacle at all" reaches CAP, and it reads clip_m too).
//  * Parabolas with f >= CAP are left out of the envelopes (their values are >= CAP
//    everywhere). Envelope boundaries are exact rationals compared by int64 cross
//    multiplication (no rounding at all, unlike the paper's floating-point z[]).
//  * A parabola rooted at v is >= CAP at every p with |p - v| >= W = ceil(sqrt(CAP)). So
//    when two consecutive envelope parabolas are >= 2W apart, no sample sees both below CAP:
//    the envelope is emitted and restarted there. That keeps every number in the intersection
//    arithmetic below ~5·CAP·4W < 2^52 whatever the line length.
//
// Speed. The x pass (contiguous) is the classic two-sweep 1D distance: for f in {0, inf} the
// envelope is not needed. The y pass runs on one z-slice at a time while it is in cache, and
// the z pass gathers a batch of adjacent x-columns into a contiguous buffer, so strided
// memory is read in whole cache lines. Lines are also cut at every zero (an obstacle
// dominates every farther parabola on its side), which keeps envelopes short in maps that are
// mostly obstacle (unknown space) and makes obstacle runs almost free.
#include "voxplore/core/distance_field.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstring>
#include <limits>
#include <sstream>
#include <string>

#include "voxplore/core/error.hpp"

namespace voxplore {
namespace {

/// Number of adjacent x-columns gathered per z-pass batch: 32 int32 = two whole 64-byte cache
/// lines per z-level, and the batch (32 x nz x 4 bytes) stays in L1. 16..64 measured alike.
constexpr int kBatch = 32;

/// Largest squared distance kept as a float lookup table (larger caps compute sqrt per voxel).
constexpr std::int32_t kMaxTable = 1 << 22;

/// The exact output expression for a squared distance `sq` (voxel units²). The tests' brute
/// force uses the same expression, so equality is exact.
inline float metresOf(std::int64_t sq, double r, double clip) {
  return static_cast<float>(std::min(std::sqrt(static_cast<double>(sq)) * r, clip));
}

}  // namespace

DistanceField::DistanceField(double clip_m) : clip_m_(clip_m) {
  if (!(clip_m > 0.0) || !std::isfinite(clip_m)) {
    std::ostringstream os;
    os << "DistanceField: clip_m = " << clip_m << " is out of range; allowed: finite and > 0 m";
    throw InvalidArgument(os.str());
  }
}

void DistanceField::prepare(const OccupancyMap& map) {
  const double r = map.resolution();
  const Index3& n = map.dims();
  // Largest squared distance between two voxels of the grid, plus one: no exact value can
  // reach it, so capping there loses nothing even when the clip is larger than the grid.
  double grid_cap = 1.0;
  for (int a = 0; a < 3; ++a) grid_cap += static_cast<double>(n[a] - 1) * static_cast<double>(n[a] - 1);
  const double ratio = clip_m_ / r;
  double cap = std::ceil(ratio * ratio);
  if (cap < grid_cap) {
    // ceil((clip/r)^2) may be off by one through rounding; settle on the smallest k whose
    // output expression reads clip_m (sqrt and * are correctly rounded, hence monotonic).
    while (cap > 1.0 && std::sqrt(cap - 1.0) * r >= clip_m_) cap -= 1.0;
    while (std::sqrt(cap) * r < clip_m_) cap += 1.0;
  }
  cap = std::min(cap, grid_cap);
  if (!(cap <= static_cast<double>(std::numeric_limits<std::int32_t>::max()))) {
    std::ostringstream os;
    os << "DistanceField: clip_m = " << clip_m_ << " is out of range for a grid of " << n.x() << "x" << n.y()
       << "x" << n.z() << " voxels of " << r << " m; allowed: (clip_m/r)^2 < 2^31 or a grid diagonal below 46340 voxels";
    throw InvalidArgument(os.str());
  }
  const std::int32_t new_cap = static_cast<std::int32_t>(cap);
  if (new_cap == cap_ && r == lut_resolution_ && !metres_of_sq_.empty()) return;
  cap_ = new_cap;
  std::int64_t w = static_cast<std::int64_t>(std::sqrt(cap));
  while (w * w < cap_) ++w;
  while (w > 1 && (w - 1) * (w - 1) >= cap_) --w;
  w_ = static_cast<std::int32_t>(w);
  sq_of_dx_.resize(static_cast<std::size_t>(w_) + 1);
  for (std::int64_t d = 0; d <= w_; ++d)
    sq_of_dx_[static_cast<std::size_t>(d)] = d < w_ ? static_cast<std::int32_t>(d * d) : cap_;
  const std::int32_t table = std::min(cap_, kMaxTable);
  metres_of_sq_.resize(static_cast<std::size_t>(table) + 1);
  for (std::int32_t s = 0; s <= table; ++s) metres_of_sq_[static_cast<std::size_t>(s)] = metresOf(s, r, clip_m_);
  // Values >= CAP mean "at least clip": read exactly clip_m (also when CAP came from grid_cap).
  if (table == cap_) metres_of_sq_[static_cast<std::size_t>(cap_)] = static_cast<float>(clip_m_);
  lut_resolution_ = r;
}

namespace {

/// In-place 1D transform of one line of n samples at f[0], f[stride], ...:
///   f(p) <- min(cap, min_q f(q) + (p - q)^2)
/// F&H 2012 lower envelope of parabolas with exact rational boundaries (see file comment).
/// `env` needs room for n parabolas. kStride > 0 fixes the stride at compile time.
template <int kStride, typename Parabola>
void transformLine(std::int32_t* f, std::ptrdiff_t stride_rt, int n, std::int32_t cap, std::int32_t w,
                   Parabola* env) {
  const std::ptrdiff_t stride = kStride > 0 ? kStride : stride_rt;
  int top = -1;   // last parabola of the envelope (F&H: k)
  int next = 0;   // first sample not yet written back
  // Writes samples next..last from the envelope env[0..top] (F&H's second loop). Only called
  // when no later parabola can matter for these samples.
  auto emit = [&](int last) {
    std::int32_t* out = f + next * stride;
    if (top < 0) {
      for (; next <= last; ++next, out += stride) *out = cap;
      return;
    }
    const Parabola* e = env;
    const Parabola* const e_top = env + top;
    for (; next <= last; ++next, out += stride) {
      // Advance while the next parabola's interval starts left of `next`:
      // v + zn/zd < next  <=>  zn < (next - v) * zd   (zd > 0 above the bottom parabola).
      while (e < e_top && e[1].zn < static_cast<std::int64_t>(next - e[1].v) * e[1].zd) ++e;
      const std::int64_t d = next - e->v;
      const std::int64_t val = e->f + d * d;
      *out = val < cap ? static_cast<std::int32_t>(val) : cap;
    }
  };
  const std::int32_t* in = f;
  for (int q = 0; q < n; ++q, in += stride) {
    const std::int32_t fq = *in;
    if (fq >= cap) continue;  // >= cap everywhere: cannot lower any capped value
    if (fq == 0 && next == q) {
      // Obstacle with nothing pending on its left: it reads 0 and dominates every earlier
      // parabola to its right, so it alone starts the new envelope.
      env[0] = Parabola{0, 0, q, 0};
      top = 0;
      next = q + 1;
      continue;
    }
    for (;;) {
      if (top < 0) {
        env[0] = Parabola{0, 0, q, fq};  // interval starts at -infinity
        top = 0;
        break;
      }
      const Parabola& t = env[top];
      const std::int64_t d = q - t.v;  // > 0
      if (d >= 2 * static_cast<std::int64_t>(w)) {
        // Samples <= q - w see only earlier parabolas below cap, samples > q - w only q and
        // later ones (t and all below it are >= cap there): finish the old envelope.
        emit(q - w);
        top = -1;
        continue;
      }
      // Intersection of q's and t's parabolas: s = t.v + num/den (F&H eq. for s, shifted by
      // t.v so all numbers stay small).
      const std::int64_t num = static_cast<std::int64_t>(fq) - t.f + d * d;
      const std::int64_t den = 2 * d;
      // F&H: pop t while s <= z[k]; exact: num/den <= zn/zd  <=>  num*zd <= zn*den.
      if (t.zd != 0 && num * t.zd <= t.zn * den) {
        --top;
        continue;
      }
      // Push q; its interval starts at s, stored relative to q: s - q = (num - d*den)/den.
      env[++top] = Parabola{num - d * den, static_cast<std::int32_t>(den), q, fq};
      break;
    }
    if (fq == 0) {
      // An obstacle: samples up to q are final (later parabolas are farther than q on this
      // side), and for the rest of the line q dominates every earlier parabola.
      emit(q);
      env[0] = Parabola{0, 0, q, 0};
      top = 0;
    }
  }
  emit(n - 1);
}

/// One step of the x-pass sweep: distance to the last obstacle seen, saturated at w.
/// Branch-free: obstacles are scattered, a branch on them mispredicts often.
inline std::int32_t sweepStep(std::int32_t d, const Voxel& v, std::int32_t w) {
  return std::min(d + 1, w) & -static_cast<std::int32_t>(v.state == VoxelState::kFree);
}

/// x pass for one row of n voxels: out = min(dx^2, cap) via sq_of_dx, dx = distance along x
/// to the nearest obstacle in the row (forward then backward sweep), saturated at w.
inline void xPassRow(const Voxel* row, std::int32_t* out, int n, std::int32_t w, const std::int32_t* sq_of_dx) {
  std::int32_t d = w;
  for (int x = 0; x < n; ++x) out[x] = d = sweepStep(d, row[x], w);
  d = w;
  for (int x = n - 1; x >= 0; --x) {
    d = sweepStep(d, row[x], w);
    out[x] = sq_of_dx[std::min(d, out[x])];
  }
}

/// The same for four rows at once (voxel rows `rs` apart, output rows `os` apart): each sweep
/// is a serial dependency chain, interleaving four independent ones hides its latency.
/// Written out by hand so that it does not depend on the optimiser unrolling.
inline void xPassRows4(const Voxel* row, std::size_t rs, std::int32_t* out, std::size_t os, int n, std::int32_t w,
                       const std::int32_t* sq_of_dx) {
  const Voxel *r0 = row, *r1 = row + rs, *r2 = row + 2 * rs, *r3 = row + 3 * rs;
  std::int32_t *o0 = out, *o1 = out + os, *o2 = out + 2 * os, *o3 = out + 3 * os;
  std::int32_t d0 = w, d1 = w, d2 = w, d3 = w;
  for (int x = 0; x < n; ++x) {
    o0[x] = d0 = sweepStep(d0, r0[x], w);
    o1[x] = d1 = sweepStep(d1, r1[x], w);
    o2[x] = d2 = sweepStep(d2, r2[x], w);
    o3[x] = d3 = sweepStep(d3, r3[x], w);
  }
  d0 = d1 = d2 = d3 = w;
  for (int x = n - 1; x >= 0; --x) {
    d0 = sweepStep(d0, r0[x], w);
    d1 = sweepStep(d1, r1[x], w);
    d2 = sweepStep(d2, r2[x], w);
    d3 = sweepStep(d3, r3[x], w);
    o0[x] = sq_of_dx[std::min(d0, o0[x])];
    o1[x] = sq_of_dx[std::min(d1, o1[x])];
    o2[x] = sq_of_dx[std::min(d2, o2[x])];
    o3[x] = sq_of_dx[std::min(d3, o3[x])];
  }
}

}  // namespace

void DistanceField::solveBox(const OccupancyMap& map, const IndexBox& solve, const IndexBox& write) {
  const Index3& dims = map.dims();
  const std::vector<Voxel>& vox = map.voxels();
  const int sx = solve.max.x() - solve.min.x();
  const int sy = solve.max.y() - solve.min.y();
  const int sz = solve.max.z() - solve.min.z();
  // Only columns inside the write box need the y and z passes; the x pass needs the whole
  // solve box (it is where distant obstacles enter).
  const int wx = write.max.x() - write.min.x();
  const int wy = write.max.y() - write.min.y();
  const int ox = write.min.x() - solve.min.x();  // write box offset inside the solve box
  const int oy = write.min.y() - solve.min.y();
  const int oz = write.min.z() - solve.min.z();
  const int wz = write.max.z() - write.min.z();

  const std::size_t nx = static_cast<std::size_t>(dims.x());
  const std::size_t nxy = nx * static_cast<std::size_t>(dims.y());
  const std::int32_t cap = cap_;
  const std::int32_t w = w_;
  const std::int32_t* sq_of_dx = sq_of_dx_.data();

  slice_.resize(static_cast<std::size_t>(sx) * sy);
  sq_.resize(static_cast<std::size_t>(wx) * wy * sz);
  envelope_.resize(static_cast<std::size_t>(std::max({sx, sy, sz})));
  lines_.resize(static_cast<std::size_t>(kBatch) * sz);
  Parabola* env = envelope_.data();

  for (int zl = 0; zl < sz; ++zl) {
    const int z = solve.min.z() + zl;
    std::int32_t* plane = sq_.data() + static_cast<std::size_t>(zl) * wx * wy;
    // When the solve and write boxes coincide in x and y (a full recompute) the slice is
    // worked on in place in sq_; otherwise in slice_, and its write part is copied out.
    const bool in_place = sx == wx && sy == wy;
    std::int32_t* slice = in_place ? plane : slice_.data();
    // --- x pass: distance along x to the nearest obstacle in the row, by a forward and a
    // backward sweep (f is 0 or infinite here, so no envelope is needed). Counts saturate at
    // w: anything >= w squares to >= cap. Rows go four at a time.
    const Voxel* rows = vox.data() + static_cast<std::size_t>(z) * nxy +
                        static_cast<std::size_t>(solve.min.y()) * nx + solve.min.x();
    int row = 0;
    for (; row + 4 <= sy; row += 4)
      xPassRows4(rows + static_cast<std::size_t>(row) * nx, nx, slice + static_cast<std::size_t>(row) * sx, sx, sx, w,
                 sq_of_dx);
    for (; row < sy; ++row)
      xPassRow(rows + static_cast<std::size_t>(row) * nx, slice + static_cast<std::size_t>(row) * sx, sx, w, sq_of_dx);
    // --- y pass on this slice while it is in cache. Consecutive lines x, x+1 share the same
    // cache lines, so the strided access costs little here.
    for (int xl = 0; xl < wx; ++xl) transformLine<0>(slice + ox + xl, sx, sy, cap, w, env);
    if (!in_place)
      for (int yl = 0; yl < wy; ++yl) {
        const std::int32_t* src = slice + static_cast<std::size_t>(oy + yl) * sx + ox;
        std::copy(src, src + wx, plane + static_cast<std::size_t>(yl) * wx);
      }
  }

  // --- z pass: gather kBatch adjacent columns into an interleaved buffer (lines_[z*kBatch+b]),
  // transform each, and convert the write range to metres.
  const std::size_t plane_size = static_cast<std::size_t>(wx) * wy;
  const bool table = cap_ <= kMaxTable;
  const float* metres = metres_of_sq_.data();
  const double r = map.resolution();
  for (int yl = 0; yl < wy; ++yl) {
    for (int x0 = 0; x0 < wx; x0 += kBatch) {
      const int nb = std::min(kBatch, wx - x0);
      const std::int32_t* src = sq_.data() + static_cast<std::size_t>(yl) * wx + x0;
      std::int32_t* buf = lines_.data();
      if (nb == kBatch) {  // fixed-size copies: inlined vector moves at any optimisation level
        for (int zl = 0; zl < sz; ++zl) std::memcpy(buf + zl * kBatch, src + zl * plane_size, sizeof(std::int32_t) * kBatch);
      } else {
        for (int zl = 0; zl < sz; ++zl) std::copy(src + zl * plane_size, src + zl * plane_size + nb, buf + zl * kBatch);
      }
      for (int b = 0; b < nb; ++b) transformLine<kBatch>(buf + b, kBatch, sz, cap, w, env);
      float* dst = distance_m_.data() + static_cast<std::size_t>(write.min.z()) * nxy +
                   static_cast<std::size_t>(write.min.y() + yl) * nx + write.min.x() + x0;
      for (int zl = 0; zl < wz; ++zl) {
        const std::int32_t* v = buf + static_cast<std::size_t>(oz + zl) * kBatch;
        float* o = dst + static_cast<std::size_t>(zl) * nxy;
        if (table) {
          for (int b = 0; b < nb; ++b) o[b] = metres[v[b]];
        } else {
          for (int b = 0; b < nb; ++b) o[b] = v[b] >= cap ? static_cast<float>(clip_m_) : metresOf(v[b], r, clip_m_);
        }
      }
    }
  }
}

void DistanceField::computeFull(const OccupancyMap& map) {
  prepare(map);
  grid_ = map.grid();
  distance_m_.resize(map.numVoxels());
  IndexBox all;
  all.max = grid_.dims();
  solveBox(map, all, all);
  map_version_ = map.version();
}

void DistanceField::computeRegion(const OccupancyMap& map, const IndexBox& changed) {
  if (empty() || map.grid() != grid_ || map.resolution() != lut_resolution_) {
    computeFull(map);
    return;
  }
  prepare(map);
  // A voxel's value depends only on obstacles closer than W = ceil(sqrt(CAP)) voxels along
  // every axis (anything farther is >= CAP, i.e. clipped). So a change can only alter voxels
  // within W of it (the write box), and those only need obstacles within W of the write box
  // (the solve box) to come out exact.
  map_version_ = map.version();
  // Clip to the grid first (also keeps the growing below from overflowing on wild boxes).
  const IndexBox inside{changed.min.cwiseMax(Index3::Zero()), changed.max.cwiseMin(grid_.dims())};
  if (inside.empty()) return;
  IndexBox write;
  write.min = (inside.min.array() - w_).matrix().cwiseMax(Index3::Zero());
  write.max = (inside.max.array() + w_).matrix().cwiseMin(grid_.dims());
  IndexBox solve;
  solve.min = (write.min.array() - w_).matrix().cwiseMax(Index3::Zero());
  solve.max = (write.max.array() + w_).matrix().cwiseMin(grid_.dims());
  solveBox(map, solve, write);
}

void DistanceField::update(const OccupancyMap& map) {
  if (empty() || map.grid() != grid_) {
    computeFull(map);
    return;
  }
  computeRegion(map, map.changedRegionSince(map_version_));
}

float DistanceField::distanceAt(const OccupancyMap& map, const Vec3& p_W) const {
  if (empty()) return 0.0f;
  // Same arithmetic as OccupancyMap::voxelAt, but range-checked before converting to int.
  const Vec3 q = (p_W - map.origin_W()) / map.resolution();
  for (int a = 0; a < 3; ++a)
    if (!(q[a] >= 0.0 && q[a] < static_cast<double>(grid_.dims()[a]))) return 0.0f;  // also NaN
  return distance(Index3(static_cast<int>(std::floor(q.x())), static_cast<int>(std::floor(q.y())),
                         static_cast<int>(std::floor(q.z()))));
}

}  // namespace voxplore
