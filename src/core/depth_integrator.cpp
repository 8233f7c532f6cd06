// Thesis Algorithm 1: band ray casting near the surface hits (a), projection of the frustum
// voxels for free space (b), frontier update around changed voxels (c).
//
// Step (a) groups the pixels by the voxel their hit falls in and casts one band ray per hit
// voxel instead of one per pixel: at 0.1 m voxels a close wall puts hundreds of pixels in one
// voxel, and their rays cross the same band voxels. The ray goes through a real measured
// point of that voxel (that of the first pixel, in raster order, whose hit falls in it), not
// through a mean of hits, which at edges and corners lies off every surface. Every surface voxel is still updated (thin structures are not lost, which is why
// the band is ray cast and not projected), at a cost bounded by the number of surface voxels
// seen. See docs/decisions.md.
//
// Behind a surface a measurement is only fused down to D = -1/3 (the far side of the occupied
// shell, one voxel at D_trunc = 3r). Deeper values carry no information the state can use
// (D < -1/3 reads unknown anyway) and, averaged with free readings from other views, they
// create false surfaces behind edges and thin objects.
#include "voxplore/core/depth_integrator.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

#include "voxel_flags.hpp"
#include "voxplore/core/error.hpp"

namespace voxplore {
namespace {

constexpr int kKeyBias = 1 << 20;
constexpr float kShell = 1.0f / 3.0f;  // |D| <= 1/3 is occupied (thesis §2.4.1)  // voxel coordinates packed as 21-bit unsigned fields

inline std::uint64_t packKey(int i, int j, int k) {
  return static_cast<std::uint64_t>(i + kKeyBias) | (static_cast<std::uint64_t>(j + kKeyBias) << 21) |
         (static_cast<std::uint64_t>(k + kKeyBias) << 42);
}

// Open-addressing set of voxel keys (hits off the grid, rare: no per-voxel flag there).
class KeySet {
 public:
  void clear() {
    for (std::uint32_t s : used_) slots_[s] = 0;
    used_.clear();
  }
  // True if `key` was not in the set (and is now).
  bool insert(std::uint64_t key) {
    if ((used_.size() + 1) * 2 > slots_.size()) grow();
    const std::size_t mask = slots_.size() - 1;
    for (std::size_t s = hash(key) & mask;; s = (s + 1) & mask) {
      if (slots_[s] == key) return false;
      if (slots_[s] == 0) {
        slots_[s] = key;
        used_.push_back(static_cast<std::uint32_t>(s));
        return true;
      }
    }
  }

 private:
  static std::size_t hash(std::uint64_t k) { return static_cast<std::size_t>((k * 0x9E3779B97F4A7C15ull) >> 20); }
  void grow() {
    std::vector<std::uint64_t> old_keys;
    for (std::uint32_t s : used_) old_keys.push_back(slots_[s]);
    slots_.assign(std::max<std::size_t>(1024, slots_.size() * 2), 0);
    used_.clear();
    for (std::uint64_t k : old_keys) insert(k);
  }
  std::vector<std::uint64_t> slots_;  // 0 = empty (a real key always has its bias bits set)
  std::vector<std::uint32_t> used_;
};

struct HitPoint {
  float x, y, z;  // map-relative, voxel units
};

struct BandOp {
  std::uint32_t idx;  // voxel
  float d;            // normalised signed distance measured for it
};

constexpr std::uint32_t kOutside = 0xFFFFFFFFu;  // hit off the grid
constexpr std::uint32_t kNone = 0xFFFFFFFEu;     // no valid reading

inline int floorToInt(float x) {
  const int i = static_cast<int>(x);
  return i - (x < static_cast<float>(i));
}

// The row loops below are branch-free so that the compiler vectorises them; on x86-64 they
// are also built for AVX2 and picked at load time (8 lanes and a 32-bit multiply, which
// plain SSE2 lacks). Not under ThreadSanitizer: the load-time resolver runs before its
// runtime is up and crashes the process.
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && !defined(__SANITIZE_THREAD__)
#define VOXPLORE_ROW_LOOP __attribute__((target_clones("avx2", "default")))
#else
#define VOXPLORE_ROW_LOOP
#endif

struct RowCounts {
  std::uint32_t valid = 0;
  std::uint32_t zero = 0;    // d == 0
  std::uint32_t far = 0;     // finite, d ≥ d_max
  std::uint32_t below = 0;   // 0 < d < d_min
  float max_depth = 0.0f;
};

// Classifies a row of depth readings: 0 < d < d_max with d ≥ d_min is valid (copied to dv,
// others -1); zeros, finite readings at or beyond d_max and readings below d_min are counted
// apart (the policy decides which are "no return"); NaN, ±inf and negative readings are faults
// (counted by elimination).
VOXPLORE_ROW_LOOP RowCounts classifyRow(const float* row, int W, float d_min, float d_max, float* dv) {
  // Simple single-purpose loops over a row held in L1, so that each one vectorises. The
  // counts work on the IEEE-754 bit patterns: for non-negative floats they order like the
  // values, negative ones have the sign bit set, 0x7f800000 is +inf, above it NaN.
  std::uint32_t dmax_bits, dmin_bits;
  std::memcpy(&dmax_bits, &d_max, sizeof dmax_bits);
  std::memcpy(&dmin_bits, &d_min, sizeof dmin_bits);
  for (int u = 0; u < W; ++u) dv[u] = (row[u] > 0.0f && row[u] >= d_min && row[u] < d_max) ? row[u] : -1.0f;
  std::uint32_t valid_n = 0, zero_n = 0, far_n = 0, below_n = 0, max_bits = 0;
  for (int u = 0; u < W; ++u) {
    const std::uint32_t b = __builtin_bit_cast(std::uint32_t, row[u]);
    const std::uint32_t valid = ((b - 1u) < (dmax_bits - 1u)) & (b >= dmin_bits) ? 1u : 0u;  // d_min ≤ d < d_max, d > 0
    const std::uint32_t zero = (b & 0x7fffffffu) == 0u ? 1u : 0u;
    const std::uint32_t far = (b >= dmax_bits && b < 0x7f800000u) ? 1u : 0u;  // finite, >= d_max
    const std::uint32_t below = (b != 0u) & (b < dmin_bits) ? 1u : 0u;  // 0 < d < d_min
    valid_n += valid;
    zero_n += zero;
    far_n += far;
    below_n += below;
    const std::uint32_t vb = b & (0u - valid);
    max_bits = max_bits > vb ? max_bits : vb;
  }
  RowCounts rc;
  rc.valid = valid_n;
  rc.zero = zero_n;
  rc.far = far_n;
  rc.below = below_n;
  std::memcpy(&rc.max_depth, &max_bits, sizeof rc.max_depth);
  return rc;
}

// Linear index of the voxel holding each valid pixel's hit (kOutside off the grid, kNone for
// pixels without a valid reading). Hit = o + d · (base + u · du), in voxel units (eq. 3.2).
VOXPLORE_ROW_LOOP void hitVoxelRow(const float* dv, const float* fu, int W, float ox, float oy, float oz, float bx,
                                   float by, float bz, float dx, float dy, float dz, std::uint32_t nx,
                                   std::uint32_t ny, std::uint32_t nz, std::uint32_t* L) {
  for (int u = 0; u < W; ++u) {
    const float d = std::max(dv[u], 0.0f);
    const std::uint32_t i = static_cast<std::uint32_t>(floorToInt(ox + d * (bx + fu[u] * dx)));
    const std::uint32_t j = static_cast<std::uint32_t>(floorToInt(oy + d * (by + fu[u] * dy)));
    const std::uint32_t k = static_cast<std::uint32_t>(floorToInt(oz + d * (bz + fu[u] * dz)));
    const bool inside = (i < nx) & (j < ny) & (k < nz);
    const std::uint32_t idx = inside ? (k * ny + j) * nx + i : kOutside;
    L[u] = dv[u] < 0.0f ? kNone : idx;
  }
}

// The same for a distorted camera: the ray of pixel u is (rx[u], ry[u], rz[u]) in world axes
// and voxel units (its undistorted direction scaled to unit z-depth).
VOXPLORE_ROW_LOOP void hitVoxelRowRays(const float* dv, const float* rx, const float* ry, const float* rz, int W,
                                       float ox, float oy, float oz, std::uint32_t nx, std::uint32_t ny,
                                       std::uint32_t nz, std::uint32_t* L) {
  for (int u = 0; u < W; ++u) {
    const float d = std::max(dv[u], 0.0f);
    const std::uint32_t i = static_cast<std::uint32_t>(floorToInt(ox + d * rx[u]));
    const std::uint32_t j = static_cast<std::uint32_t>(floorToInt(oy + d * ry[u]));
    const std::uint32_t k = static_cast<std::uint32_t>(floorToInt(oz + d * rz[u]));
    const bool inside = (i < nx) & (j < ny) & (k < nz);
    const std::uint32_t idx = inside ? (k * ny + j) * nx + i : kOutside;
    L[u] = dv[u] < 0.0f ? kNone : idx;
  }
}

// Marks the pixels that may be the first (raster order) to hit their voxel: a pixel whose
// voxel is that of its left, upper, upper-left or upper-right neighbour cannot be (voxel
// footprints drift sideways from row to row). Hits off the grid are always marked.
VOXPLORE_ROW_LOOP void markFirstHits(const std::uint32_t* L, const std::uint32_t* Lup, int W, std::uint8_t* keep) {
  keep[0] = L[0] != kNone && (L[0] == kOutside || (L[0] != Lup[0] && (W < 2 || L[0] != Lup[1])));
  for (int u = 1; u < W - 1; ++u) {
    const std::uint32_t idx = L[u];
    keep[u] = (idx != kNone) &
              ((idx == kOutside) | ((idx != L[u - 1]) & (idx != Lup[u]) & (idx != Lup[u - 1]) & (idx != Lup[u + 1])));
  }
  if (W > 1) {
    const int u = W - 1;
    const std::uint32_t idx = L[u];
    keep[u] = (idx != kNone) & ((idx == kOutside) | ((idx != L[u - 1]) & (idx != Lup[u]) & (idx != Lup[u - 1])));
  }
}

// Projection pass, phase 1: the pixel that each voxel centre of a grid row projects to
// (inverse of eq. 3.2), or -1 outside the image or the depth range (kMinZ, far]. The centre
// of voxel i0 + m has camera coordinates a + (i0 + m)·s.
VOXPLORE_ROW_LOOP void projectRow(int i0, int n, float ax, float ay, float az, float sx, float sy, float sz,
                                  float min_z, float far_m, float fx, float fy, float cx, float cy, int W, int H,
                                  std::int32_t* pix) {
  for (int m = 0; m < n; ++m) {
    const float fi = static_cast<float>(i0 + m);
    const float z = az + fi * sz;
    const float x = ax + fi * sx, y = ay + fi * sy;
    const float inv_z = 1.0f / std::max(z, min_z);
    const int u = floorToInt(fx * x * inv_z + cx + 0.5f);
    const int v = floorToInt(fy * y * inv_z + cy + 0.5f);
    // All tests as integer masks so that the loop has no control flow.
    const int ok = static_cast<int>(z > min_z) & static_cast<int>(z <= far_m) &
                   static_cast<int>(static_cast<unsigned>(u) < static_cast<unsigned>(W)) &
                   static_cast<int>(static_cast<unsigned>(v) < static_cast<unsigned>(H));
    pix[m] = ((v * W + u) & -ok) | (ok - 1);
  }
}

// The same through the Brown–Conrady model of a distorted camera (camera.hpp).
VOXPLORE_ROW_LOOP void projectRowDistorted(int i0, int n, float ax, float ay, float az, float sx, float sy, float sz,
                                           float min_z, float far_m, float fx, float fy, float cx, float cy,
                                           const float* k, const float* ray_box, int W, int H,
                                           std::int32_t* pix) {
  const float k1 = k[0], k2 = k[1], p1 = k[2], p2 = k[3], k3 = k[4];
  for (int m = 0; m < n; ++m) {
    const float fi = static_cast<float>(i0 + m);
    const float z = az + fi * sz;
    const float inv_z = 1.0f / std::max(z, min_z);
    const float xr = (ax + fi * sx) * inv_z, yr = (ay + fi * sy) * inv_z;
    // Far off the axis the polynomial can turn back into the image: a point outside the box
    // that bounds the image's rays (x min, x max, y min, y max) is outside it and dropped
    // (and the polynomial is evaluated on the axis instead, where it stays finite).
    const int inside_rays = static_cast<int>(xr >= ray_box[0]) & static_cast<int>(xr <= ray_box[1]) &
                            static_cast<int>(yr >= ray_box[2]) & static_cast<int>(yr <= ray_box[3]);
    const float x = inside_rays ? xr : 0.0f, y = inside_rays ? yr : 0.0f;
    const float r2 = x * x + y * y;
    const float radial = 1.0f + r2 * (k1 + r2 * (k2 + r2 * k3));
    const float xd = x * radial + 2.0f * p1 * x * y + p2 * (r2 + 2.0f * x * x);
    const float yd = y * radial + p1 * (r2 + 2.0f * y * y) + 2.0f * p2 * x * y;
    const int u = floorToInt(std::min(std::max(fx * xd + cx + 0.5f, -1.0f), static_cast<float>(W) + 1.0f));
    const int v = floorToInt(std::min(std::max(fy * yd + cy + 0.5f, -1.0f), static_cast<float>(H) + 1.0f));
    const int ok = static_cast<int>(z > min_z) & static_cast<int>(z <= far_m) & inside_rays &
                   static_cast<int>(static_cast<unsigned>(u) < static_cast<unsigned>(W)) &
                   static_cast<int>(static_cast<unsigned>(v) < static_cast<unsigned>(H));
    pix[m] = ((v * W + u) & -ok) | (ok - 1);
  }
}

}  // namespace

struct DepthIntegrator::Impl {
  explicit Impl(const PinholeCamera& cam) : camera(cam) {
    if (!camera.distorted()) return;
    const BrownConrady& b = camera.config().distortion;
    for (double c : {b.k1, b.k2, b.p1, b.p2, b.k3}) lens.push_back(static_cast<float>(c));
    for (double c : {camera.rayXMin(), camera.rayXMax(), camera.rayYMin(), camera.rayYMax()})
      lens_ray_box.push_back(static_cast<float>(c));
  }
  PinholeCamera camera;
  std::vector<float> lens;  // distorted camera: k1, k2, p1, p2, k3
  std::vector<float> lens_ray_box;  // distorted camera: bounds of the image's rays (x0, x1, y0, y1)
  std::vector<float> ray_x, ray_y, ray_z;  // distorted camera: this row's pixel rays (world, voxel units)
  // One measured point per hit voxel (in-grid voxels first flagged kScratchFlag2).
  std::vector<HitPoint> hit_points;
  std::vector<std::uint32_t> hit_voxels;
  KeySet outside_hits;
  std::unique_ptr<BandOp[]> band_ops;  // step (a) updates, traversal apart from fusion
  std::size_t band_ops_capacity = 0;
  // Per-row scratch: pixel coordinates, valid depth (-1 if none), hit voxel index.
  std::vector<float> pixel_u, row_depth;
  std::vector<std::uint32_t> row_cand;
  std::vector<std::uint32_t> row_index_b, row_index_c;  // hit voxels of this and the previous row
  std::vector<std::uint8_t> row_keep;
  std::vector<std::int32_t> row_pixel;  // projection pass: pixel of each voxel of a grid row
  std::vector<std::size_t> touched;  // Q of Algorithm 1: voxels updated by the band pass

  void pixelPass(const DepthImage& depth, const Mat3& R_WC, const Vec3& o_v, double inv_r, OccupancyMap& map,
                 IntegrationStats& st, float& max_valid_depth, bool& any_no_return);
  void bandPass(const Vec3& o_v, OccupancyMap& map, IntegrationStats& st);
  void projectionPass(const DepthImage& depth, const Mat3& R_WC, const Vec3& o_v, float far_m, OccupancyMap& map,
                      IntegrationStats& st);
};

DepthIntegrator::DepthIntegrator(const PinholeCamera& camera) : impl_(std::make_unique<Impl>(camera)) {}
DepthIntegrator::~DepthIntegrator() = default;
DepthIntegrator::DepthIntegrator(DepthIntegrator&&) noexcept = default;
DepthIntegrator& DepthIntegrator::operator=(DepthIntegrator&&) noexcept = default;
const PinholeCamera& DepthIntegrator::camera() const { return impl_->camera; }

IntegrationStats DepthIntegrator::integrate(const DepthImage& depth, const Transform& T_WC_measured, OccupancyMap& map) {
  const PinholeCamera& cam = impl_->camera;
  if (depth.width() != cam.width() || depth.height() != cam.height())
    throw InvalidArgument("depth image is " + std::to_string(depth.width()) + "x" + std::to_string(depth.height()) +
                          " but the camera is " + std::to_string(cam.width()) + "x" + std::to_string(cam.height()));
  const Transform T_WC = orthonormalisedPose(T_WC_measured, "camera pose T_WC");
  if (map.pendingChanges() != 0) map.commitUpdate();

  IntegrationStats st;
  const double r = map.resolution();
  const double inv_r = 1.0 / r;
  const Mat3 R_WC = T_WC.linear();
  // Camera centre in map-relative voxel units: voxel (i, j, k) spans [i, i+1) × …
  const Vec3 o_v = (T_WC.translation() - map.origin_W()) * inv_r;

  using Clock = std::chrono::steady_clock;
  const auto ms = [](Clock::time_point a, Clock::time_point b) {
    return std::chrono::duration<double, std::milli>(b - a).count();
  };
  const auto t0 = Clock::now();
  float max_valid_depth = 0.0f;
  bool any_no_return = false;
  impl_->hit_points.clear();
  impl_->hit_voxels.clear();
  impl_->outside_hits.clear();
  impl_->pixelPass(depth, R_WC, o_v, inv_r, map, st, max_valid_depth, any_no_return);
  for (const std::uint32_t i : impl_->hit_voxels) MapScratch::clear(map, i, kScratchFlag2);
  st.hit_voxels = impl_->hit_points.size();
  const auto t1 = Clock::now();

  impl_->touched.clear();
  impl_->bandPass(o_v, map, st);
  const auto t2 = Clock::now();

  // Step (b) reaches d_max when some pixel is "no return" by the map's DepthPixelPolicy;
  // otherwise only as deep as the farthest measured surface plus its band.
  const float d_max = static_cast<float>(cam.dMax());
  float far_m = std::min(d_max, max_valid_depth + static_cast<float>(map.config().truncationM()));
  if (any_no_return) far_m = d_max;
  if (far_m > 0.0f) impl_->projectionPass(depth, R_WC, o_v, far_m, map, st);
  const auto t3 = Clock::now();

  for (const std::size_t i : impl_->touched) MapScratch::clear(map, i);
  st.state_changes = map.commitUpdate();
  const auto t4 = Clock::now();
  st.pixel_ms = ms(t0, t1);
  st.band_ms = ms(t1, t2);
  st.projection_ms = ms(t2, t3);
  st.frontier_ms = ms(t3, t4);
  return st;
}

void DepthIntegrator::Impl::pixelPass(const DepthImage& depth, const Mat3& R_WC, const Vec3& o_v, double inv_r,
                                      OccupancyMap& map, IntegrationStats& st, float& max_valid_depth,
                                      bool& any_no_return) {
  const int W = camera.width(), H = camera.height();
  const float d_max = static_cast<float>(camera.dMax()), d_min = static_cast<float>(camera.dMin());
  const double fx = camera.fx(), fy = camera.fy(), cx = camera.cx(), cy = camera.cy();
  const bool distorted = camera.distorted();
  // Ray of pixel (u, v) scaled to unit z-depth, in world axes and voxel units (eq. 3.2):
  // dir(u, v) = R_WC · ((u - cx)/fx, (v - cy)/fy, 1) / r = row_base(v) + u · du. A distorted
  // camera takes each pixel's undistorted ray from its table instead.
  const Vec3 du = R_WC.col(0) * (inv_r / fx);
  const float ox = static_cast<float>(o_v.x()), oy = static_cast<float>(o_v.y()), oz = static_cast<float>(o_v.z());
  const float dx = static_cast<float>(du.x()), dy = static_cast<float>(du.y()), dz = static_cast<float>(du.z());
  if (static_cast<int>(pixel_u.size()) != W) {
    pixel_u.resize(W);
    for (int u = 0; u < W; ++u) pixel_u[u] = static_cast<float>(u);
    row_depth.resize(W);
    row_cand.resize(W);
    row_keep.assign((W + 7) / 8 * 8, 0);
  }
  if (distorted && static_cast<int>(ray_x.size()) != W) {
    ray_x.resize(W);
    ray_y.resize(W);
    ray_z.resize(W);
  }
  row_index_b.assign(W, kNone);
  row_index_c.assign(W, kNone);
  const std::uint32_t nx = map.dims().x(), ny = map.dims().y(), nz = map.dims().z();
  std::size_t n_valid = 0, n_zero = 0, n_far = 0, n_below = 0;
  float max_d = 0.0f;
  for (int v = 0; v < H; ++v) {
    const Vec3 base = (R_WC.col(0) * (-cx / fx) + R_WC.col(1) * ((v - cy) / fy) + R_WC.col(2)) * inv_r;
    const float bx = static_cast<float>(base.x()), by = static_cast<float>(base.y()), bz = static_cast<float>(base.z());
    const float* row = depth.row(v);
    float* dv = row_depth.data();
    // Hit voxel of each pixel for this row and the previous one (two buffers, swapped).
    std::uint32_t* L = (v & 1) ? row_index_b.data() : row_index_c.data();
    const std::uint32_t* Lup = (v & 1) ? row_index_c.data() : row_index_b.data();
    const float* fu = pixel_u.data();
    // Branch-free passes over the row, vectorised by the compiler: classification and the
    // linear index of every pixel's hit voxel (kOutside when the hit is off the grid). 0 and
    // finite readings at or beyond d_max are "no return"; NaN, ±inf and negative readings
    // are faults (counted by elimination).
    RowCounts rc = classifyRow(row, W, d_min, d_max, dv);
    max_d = std::max(max_d, rc.max_depth);
    if (!distorted) {
      hitVoxelRow(dv, fu, W, ox, oy, oz, bx, by, bz, dx, dy, dz, nx, ny, nz, L);
    } else {
      const double* table = camera.rayTable().data() + 2 * static_cast<std::size_t>(v) * W;
      for (int u = 0; u < W; ++u) {
        const Vec3 ray = (R_WC.col(0) * table[2 * u] + R_WC.col(1) * table[2 * u + 1] + R_WC.col(2)) * inv_r;
        ray_x[u] = static_cast<float>(ray.x());
        ray_y[u] = static_cast<float>(ray.y());
        ray_z[u] = static_cast<float>(ray.z());
      }
      hitVoxelRowRays(dv, ray_x.data(), ray_y.data(), ray_z.data(), W, ox, oy, oz, nx, ny, nz, L);
    }
    // Measured point of pixel u at depth d, in voxel units.
    const auto hitOf = [&](int u, float d) {
      if (!distorted) return HitPoint{ox + d * (bx + fu[u] * dx), oy + d * (by + fu[u] * dy), oz + d * (bz + fu[u] * dz)};
      return HitPoint{ox + d * ray_x[u], oy + d * ray_y[u], oz + d * ray_z[u]};
    };
    n_valid += rc.valid;
    n_zero += rc.zero;
    n_far += rc.far;
    n_below += rc.below;
    // The first pixel (raster order) that hits a voxel stands for it: its measured point is
    // where the voxel's band ray goes. Pixels that cannot be first are weeded out
    // (markFirstHits), the rest gathered by scanning the marks eight at a time, and their
    // voxels' flags tested, fetched ahead (scattered loads).
    std::uint8_t* keep = row_keep.data();
    markFirstHits(L, Lup, W, keep);
    std::uint32_t n_cand = 0;
    std::uint32_t* cand = row_cand.data();
    for (int u0 = 0; u0 < W; u0 += 8) {
      std::uint64_t word;
      std::memcpy(&word, keep + u0, 8);  // row_keep is padded to a multiple of 8
      while (word) {
        const int b = __builtin_ctzll(word) >> 3;
        cand[n_cand++] = static_cast<std::uint32_t>(u0 + b);
        word &= ~(0xFFull << (8 * b));
      }
    }
    const Voxel* voxels = map.voxels().data();
    for (std::uint32_t n = 0; n < n_cand; ++n) {
      if (n + 8 < n_cand && L[cand[n + 8]] != kOutside) __builtin_prefetch(voxels + L[cand[n + 8]], 1);
      const int u = static_cast<int>(cand[n]);
      const float d = dv[u];
      const std::uint32_t idx = L[u];
      if (idx != kOutside) {
        if (MapScratch::testAndSet(map, idx, kScratchFlag2)) continue;
        hit_voxels.push_back(idx);
        hit_points.push_back(hitOf(u, d));
      } else {
        // Hits off the grid still have a band that may reach into it.
        const HitPoint h = hitOf(u, d);
        if (outside_hits.insert(packKey(floorToInt(h.x), floorToInt(h.y), floorToInt(h.z)))) hit_points.push_back(h);
      }
    }
  }
  const DepthPixelPolicy& policy = map.config().depth_pixels;
  const std::size_t n_no_return = (policy.zero_is_no_return ? n_zero : 0) + (policy.beyond_range_is_no_return ? n_far : 0);
  st.pixels_valid = n_valid;
  st.pixels_no_return = n_no_return;
  st.pixels_invalid = static_cast<std::size_t>(W) * H - n_valid - n_no_return;
  st.pixels_zero = n_zero;
  st.pixels_beyond_range = n_far;
  st.pixels_below_range = n_below;
  st.pixels_faulty = static_cast<std::size_t>(W) * H - n_valid - n_zero - n_far - n_below;
  max_valid_depth = max_d;
  any_no_return = n_no_return > 0;
}

void DepthIntegrator::Impl::bandPass(const Vec3& o_v, OccupancyMap& map, IntegrationStats& st) {
  const Index3& dims = map.dims();
  const float trunc_v = static_cast<float>(map.config().truncation_voxels);  // D_trunc, voxel units
  const float inv_trunc = 1.0f / trunc_v;
  const std::ptrdiff_t stride[3] = {1, dims.x(), static_cast<std::ptrdiff_t>(dims.x()) * dims.y()};
  const float o[3] = {static_cast<float>(o_v.x()), static_cast<float>(o_v.y()), static_cast<float>(o_v.z())};
  const float extent[3] = {static_cast<float>(dims.x()), static_cast<float>(dims.y()), static_cast<float>(dims.z())};
  constexpr float kInf = std::numeric_limits<float>::infinity();
  std::size_t updates = 0;
  // A segment of length L (voxel units) crosses at most L·√3 + 3 voxels.
  const std::size_t per_ray = static_cast<std::size_t>(std::ceil(trunc_v * (1.0f + kShell) * 1.7320508f)) + 4;
  const std::size_t need = hit_points.size() * per_ray;
  if (band_ops_capacity < need) {  // grown, never shrunk, and not initialised: every slot used is written
    band_ops_capacity = std::max(need, 2 * band_ops_capacity);
    band_ops.reset(new BandOp[band_ops_capacity]);
  }
  BandOp* ops = band_ops.get();
  std::size_t n_ops = 0;
  for (const HitPoint& h : hit_points) {
    const float v[3] = {h.x - o[0], h.y - o[1], h.z - o[2]};
    const float dist2 = v[0] * v[0] + v[1] * v[1] + v[2] * v[2];
    if (!(dist2 > 1e-12f)) continue;
    const float dist = std::sqrt(dist2);
    const float inv_dist = 1.0f / dist;
    // Band [dist - D_trunc, dist + D_trunc/3] along the ray, clipped to the grid (slab test).
    float t0 = std::max(0.0f, dist - trunc_v), t1 = dist + trunc_v * kShell;
    float dir[3], inv_dir[3];
    bool inside = true;
    for (int a = 0; a < 3; ++a) {
      dir[a] = v[a] * inv_dist;
      if (std::abs(dir[a]) < 1e-9f) {
        inv_dir[a] = kInf;
        inside &= o[a] >= 0.0f && o[a] < extent[a];
      } else {
        inv_dir[a] = 1.0f / dir[a];
        const float ta = (0.0f - o[a]) * inv_dir[a], tb = (extent[a] - o[a]) * inv_dir[a];
        t0 = std::max(t0, std::min(ta, tb));
        t1 = std::min(t1, std::max(ta, tb));
      }
    }
    if (!inside || !(t0 < t1)) continue;
    // Amanatides & Woo traversal from the band entry to its exit. The voxels at both ends are
    // known, hence how many boundaries each axis crosses: the loop runs exactly that many
    // steps and picks the axis without branches.
    // Not the shared walk of core/voxel_ray_walk.hpp, on purpose: this pass is specialised
    // (single precision, clipped to the band, step count known in advance, branch-free axis
    // choice, no visitor and no end test) so that the per-pixel loop runs at memory speed,
    // and the fused map depends on its float arithmetic.
    std::ptrdiff_t idx = 0;
    int remaining[3];
    float t_next[3], t_delta[3];
    std::ptrdiff_t step[3];
    for (int a = 0; a < 3; ++a) {
      const int c0 = std::clamp(floorToInt(o[a] + dir[a] * t0), 0, dims[a] - 1);
      const int c1 = std::clamp(floorToInt(o[a] + dir[a] * t1), 0, dims[a] - 1);
      idx += c0 * stride[a];
      remaining[a] = std::abs(c1 - c0);
      step[a] = dir[a] > 0.0f ? stride[a] : -stride[a];
      t_delta[a] = std::abs(inv_dir[a]);
      t_next[a] = remaining[a] == 0 ? kInf : (static_cast<float>(c0 + (dir[a] > 0.0f ? 1 : 0)) - o[a]) * inv_dir[a];
    }
    const int n_steps = remaining[0] + remaining[1] + remaining[2];
    float t_in = t0;
    for (int s = 0;; ++s) {
      const bool x_first = (t_next[0] <= t_next[1]) & (t_next[0] <= t_next[2]);
      const bool y_first = !x_first & (t_next[1] <= t_next[2]);
      const int a = x_first ? 0 : (y_first ? 1 : 2);
      const float t_min = t_next[a];
      // Signed distance along the ray from where it crosses this voxel (the middle of its
      // chord) to the hit, normalised by D_trunc. The chord point, unlike the voxel centre,
      // lies on the ray, so grazing rays do not pull voxels behind a wall in front of it.
      const float t_out = std::min(t_min, t1);
      ops[n_ops++] = BandOp{static_cast<std::uint32_t>(idx), std::min((dist - 0.5f * (t_in + t_out)) * inv_trunc, 1.0f)};
      if (s == n_steps) break;
      idx += step[a];
      t_in = t_min;
      --remaining[a];
      t_next[a] = remaining[a] == 0 ? kInf : t_next[a] + t_delta[a];
    }
  }
  // The updates, apart from the traversal so that the scattered voxels can be fetched ahead
  // (the band pass is bound by memory latency, not arithmetic).
  constexpr std::size_t kAhead = 16;
  const Voxel* voxels = map.voxels().data();
  for (std::size_t n = 0; n < n_ops; ++n) {
    if (n + kAhead < n_ops) __builtin_prefetch(voxels + band_ops[n + kAhead].idx, 1);
    const BandOp op = band_ops[n];
    if (op.d >= -kShell) {
      map.fuse(op.idx, op.d, 1);
      ++updates;
    }
    if (!MapScratch::testAndSet(map, op.idx)) touched.push_back(op.idx);
  }
  st.band_updates = updates;
}

namespace {
// Narrows [lo, hi] to the integers i with alpha + beta·i >= 0.
inline void clipLinear(double alpha, double beta, double& lo, double& hi) {
  if (beta > 0.0) lo = std::max(lo, -alpha / beta);
  else if (beta < 0.0) hi = std::min(hi, -alpha / beta);
  else if (alpha < 0.0) hi = lo - 1.0;
}
}  // namespace

void DepthIntegrator::Impl::projectionPass(const DepthImage& depth, const Mat3& R_WC, const Vec3& o_v, float far_m,
                                           OccupancyMap& map, IntegrationStats& st) {
  const int W = camera.width(), H = camera.height();
  const double fx = camera.fx(), fy = camera.fy(), cx = camera.cx(), cy = camera.cy();
  const bool distorted = camera.distorted();
  const double r = map.resolution();
  const Index3& dims = map.dims();
  const float trunc_m = static_cast<float>(map.config().truncationM());
  const float inv_trunc = 1.0f / trunc_m;
  const bool zero_is_no_return = map.config().depth_pixels.zero_is_no_return;
  const bool beyond_is_no_return = map.config().depth_pixels.beyond_range_is_no_return;
  const float d_max = static_cast<float>(camera.dMax()), d_min = static_cast<float>(camera.dMin());
  constexpr double kMinZ = 1e-3;

  // Frustum bounding box (voxel units) from the optical centre and the far-plane corners.
  const double u_lo = -0.5, u_hi = W - 0.5, v_lo = -0.5, v_hi = H - 0.5;
  Vec3 bmin = o_v, bmax = o_v;
  for (int cu = 0; cu < 2; ++cu)
    for (int cv = 0; cv < 2; ++cv) {
      // A distorted camera: the corners of the box that bounds every pixel's ray.
      const Vec3 p_C = distorted ? Vec3(cu ? camera.rayXMax() : camera.rayXMin(), cv ? camera.rayYMax() : camera.rayYMin(), 1.0) * far_m
                                 : camera.backProject(cu ? u_hi : u_lo, cv ? v_hi : v_lo, far_m);
      const Vec3 p = o_v + R_WC * p_C / r;
      bmin = bmin.cwiseMin(p);
      bmax = bmax.cwiseMax(p);
    }
  Index3 lo, hi;
  for (int a = 0; a < 3; ++a) {
    lo[a] = std::max(0, static_cast<int>(std::floor(bmin[a])));
    hi[a] = std::min(dims[a] - 1, static_cast<int>(std::floor(bmax[a])));
    if (lo[a] > hi[a]) return;
  }

  // Camera-frame coordinates (metres) of voxel centres are affine in the voxel index.
  const Mat3 R_CW = R_WC.transpose();
  const Vec3 step_x = R_CW.col(0) * r;
  // Pixel bounds as slopes: u in [u_lo, u_hi) <=> x - su_lo·z >= 0 and su_hi·z - x > 0 (for
  // a distorted camera the bounds of its rays, a superset of the image).
  const double su_lo = camera.rayXMin(), su_hi = camera.rayXMax();
  const double sv_lo = camera.rayYMin(), sv_hi = camera.rayYMax();
  const float ffx = static_cast<float>(fx), ffy = static_cast<float>(fy), fcx = static_cast<float>(cx),
              fcy = static_cast<float>(cy);
  const float* img = depth.data();
  const std::size_t nx = dims.x(), nxy = nx * dims.y();
  std::size_t updates = 0;
  if (row_pixel.size() < nx) row_pixel.resize(nx);

  for (int k = lo.z(); k <= hi.z(); ++k) {
    for (int j = lo.y(); j <= hi.y(); ++j) {
      const Vec3 a0 = R_CW * (Vec3(lo.x() + 0.5, j + 0.5, k + 0.5) - o_v) * r;  // p_C at i = lo.x()
      double ilo = 0.0, ihi = hi.x() - lo.x();
      clipLinear(a0.z() - kMinZ, step_x.z(), ilo, ihi);
      clipLinear(far_m - a0.z(), -step_x.z(), ilo, ihi);
      clipLinear(a0.x() - su_lo * a0.z(), step_x.x() - su_lo * step_x.z(), ilo, ihi);
      clipLinear(su_hi * a0.z() - a0.x(), su_hi * step_x.z() - step_x.x(), ilo, ihi);
      clipLinear(a0.y() - sv_lo * a0.z(), step_x.y() - sv_lo * step_x.z(), ilo, ihi);
      clipLinear(sv_hi * a0.z() - a0.y(), sv_hi * step_x.z() - step_x.y(), ilo, ihi);
      // One voxel of slack either side; the exact test is done per voxel below. A clip can
      // leave ilo (never below 0) or ihi (never above the span) far out of int's range (a ray
      // almost parallel to the row): they are clamped first, to values that give the same
      // i0 and i1 (an empty row stays empty).
      const double span = hi.x() - lo.x();
      const int i0 = std::max(0, static_cast<int>(std::ceil(std::min(ilo, span + 2.0))) - 1);
      const int i1 = std::min(hi.x() - lo.x(), static_cast<int>(std::floor(std::max(ihi, -3.0))) + 1);
      if (i0 > i1) continue;
      const float ax = static_cast<float>(a0.x()), ay = static_cast<float>(a0.y()), az = static_cast<float>(a0.z());
      const float sx = static_cast<float>(step_x.x()), sy = static_cast<float>(step_x.y()),
                  sz = static_cast<float>(step_x.z());
      const std::size_t row_base = k * nxy + j * nx + lo.x();
      // Phase 1, vectorised: the pixel each voxel centre of the row projects to (eq. 3.1
      // inverse), -1 when it is outside the image or the depth range.
      std::int32_t* pix = row_pixel.data();
      const int n = i1 - i0 + 1;
      if (!distorted)
        projectRow(i0, n, ax, ay, az, sx, sy, sz, static_cast<float>(kMinZ), far_m, ffx, ffy, fcx, fcy, W, H, pix);
      else
        projectRowDistorted(i0, n, ax, ay, az, sx, sy, sz, static_cast<float>(kMinZ), far_m, ffx, ffy, fcx, fcy,
                            lens.data(), lens_ray_box.data(), W, H, pix);
      // Phase 2: classify against the measured depth and fuse; the image reads are
      // scattered, so they are fetched ahead.
      constexpr int kAhead = 8;
      for (int m = 0; m < n; ++m) {
        if (m + kAhead < n && pix[m + kAhead] >= 0) __builtin_prefetch(img + pix[m + kAhead]);
        const std::int32_t p = pix[m];
        if (p < 0) continue;
        const std::size_t idx = row_base + i0 + m;
        const float d = img[p];
        if (MapScratch::test(map, idx)) continue;  // already updated by the band pass (Algorithm 1, l. 9)
        const float fi = static_cast<float>(i0 + m);
        const float z = az + fi * sz;
        if (d > 0.0f && d >= d_min && d < d_max) {
          const float sdf_z = d - z;
          if (sdf_z > trunc_m) {
            map.fuse(idx, 1.0f, 1);
          } else if (sdf_z < -trunc_m * kShell) {
            continue;  // occluded: the along-ray distance is at least the z-distance
          } else {
            // Along-ray signed distance = z-distance · |p_C| / z.
            const float x = ax + fi * sx, y = ay + fi * sy;
            const float ray_scale = std::sqrt(x * x + y * y + z * z) / z;
            const float dn = std::min(sdf_z * ray_scale * inv_trunc, 1.0f);
            if (dn < -kShell) continue;  // occluded by the measured surface
            map.fuse(idx, dn, 1);
          }
        } else if ((zero_is_no_return && d == 0.0f) || (beyond_is_no_return && std::isfinite(d) && d >= d_max)) {
          map.fuse(idx, 1.0f, 1);
        } else {
          continue;
        }
        ++updates;
      }
    }
  }
  st.projection_updates = updates;
}

}  // namespace voxplore
