#include "voxplore/recon/reconstruction_tsdf.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>
#include <unordered_map>
#include <thread>

#include "voxplore/core/cell_key.hpp"
#include "voxplore/core/error.hpp"
#include "voxplore/core/parallel.hpp"
#include "voxplore/core/validation.hpp"

namespace voxplore {

namespace {

constexpr int kB = ReconstructionTsdf::kBlockEdge;
constexpr int kBlockVoxels = kB * kB * kB;

std::int64_t floorDiv(std::int64_t a, std::int64_t b) { return a >= 0 ? a / b : -((-a + b - 1) / b); }

struct Block {
  Index3 origin;  ///< voxel index of its first voxel (a multiple of kB)
  std::array<float, kBlockVoxels> sdf;
  std::array<float, kBlockVoxels> weight;
};


}  // namespace

void ReconstructionConfig::validate() const {
  requireInRange("reconstruction", "voxel_m", voxel_m, 1e-3, 1.0);
  requireInRange("reconstruction", "truncation_m", truncation_m, voxel_m, 100.0 * voxel_m);
  requireInRange("reconstruction", "max_weight", max_weight, 1.0, 1e6);
  requireInRange("reconstruction", "pixel_stride", pixel_stride, 1, 64);
  requireInRange("reconstruction", "threads", threads, 1, 256);
}

struct ReconstructionTsdf::Impl {
  ReconstructionConfig cfg;
  std::vector<Block> blocks;
  std::unordered_map<std::uint64_t, std::uint32_t> index;  // block key → blocks[]

  std::uint32_t blockAt(const Index3& b, bool create) {
    const std::uint64_t k = packCell(b.x(), b.y(), b.z());
    const auto it = index.find(k);
    if (it != index.end()) return it->second;
    if (!create) return UINT32_MAX;
    Block blk;
    blk.origin = b * kB;
    blk.sdf.fill(0.0f);
    blk.weight.fill(0.0f);
    blocks.push_back(blk);
    const auto id = static_cast<std::uint32_t>(blocks.size() - 1);
    index.emplace(k, id);
    return id;
  }
  std::uint32_t findBlock(const Index3& b) const {
    const auto it = index.find(packCell(b.x(), b.y(), b.z()));
    return it == index.end() ? UINT32_MAX : it->second;
  }
  static Index3 blockOf(const Index3& v) {
    return Index3(static_cast<int>(floorDiv(v.x(), kB)), static_cast<int>(floorDiv(v.y(), kB)),
                  static_cast<int>(floorDiv(v.z(), kB)));
  }
  static int offsetIn(const Index3& v, const Index3& origin) {
    const Index3 l = v - origin;
    return l.x() + kB * (l.y() + kB * l.z());
  }
  Index3 voxelOf(const Vec3& p_W) const {
    const Vec3 q = p_W / cfg.voxel_m;
    return Index3(static_cast<int>(std::floor(q.x())), static_cast<int>(std::floor(q.y())),
                  static_cast<int>(std::floor(q.z())));
  }
  Vec3 centre(const Index3& v) const { return (v.cast<double>() + Vec3::Constant(0.5)) * cfg.voxel_m; }

  /// Observed voxel value; false if unobserved.
  bool lookup(const Index3& v, float* sdf) const {
    const std::uint32_t b = findBlock(blockOf(v));
    if (b == UINT32_MAX) return false;
    const Block& blk = blocks[b];
    const int o = offsetIn(v, blk.origin);
    if (!(blk.weight[o] > 0.0f)) return false;
    *sdf = blk.sdf[o];
    return true;
  }
};

ReconstructionTsdf::ReconstructionTsdf(const ReconstructionConfig& config) : impl_(std::make_unique<Impl>()) {
  config.validate();
  impl_->cfg = config;
}
ReconstructionTsdf::~ReconstructionTsdf() = default;
ReconstructionTsdf::ReconstructionTsdf(ReconstructionTsdf&&) noexcept = default;
ReconstructionTsdf& ReconstructionTsdf::operator=(ReconstructionTsdf&&) noexcept = default;

const ReconstructionConfig& ReconstructionTsdf::config() const { return impl_->cfg; }
std::size_t ReconstructionTsdf::numBlocks() const { return impl_->blocks.size(); }

void ReconstructionTsdf::integrate(const DepthImage& depth, const PinholeCamera& camera,
                                   const Transform& T_WC_measured) {
  if (depth.width() != camera.width() || depth.height() != camera.height())
    throw InvalidArgument("reconstruction: depth image " + std::to_string(depth.width()) + "x" +
                          std::to_string(depth.height()) + " does not match the camera's " +
                          std::to_string(camera.width()) + "x" + std::to_string(camera.height()));
  const Transform T_WC = orthonormalisedPose(T_WC_measured, "reconstruction: camera pose T_WC");
  Impl& m = *impl_;
  const double trunc = m.cfg.truncation_m, d_max = camera.dMax(), d_min = camera.dMin();
  // 1. Blocks around the readings: points at -trunc, 0 and +trunc along each sampled ray.
  std::vector<std::uint32_t> order;
  const int stride = m.cfg.pixel_stride;
  for (int v = 0; v < depth.height(); v += stride)
    for (int u = 0; u < depth.width(); u += stride) {
      const double d = depth.at(u, v);
      if (!(d > 0.0 && d >= d_min && d < d_max)) continue;
      for (double z : {d - trunc, d, d + trunc}) {
        if (!(z > 0.0)) continue;
        const Vec3 p_W = T_WC * camera.backProject(u, v, z);
        order.push_back(m.blockAt(Impl::blockOf(m.voxelOf(p_W)), true));
      }
    }
  std::sort(order.begin(), order.end());  // a fixed order: results do not depend on hashing
  order.erase(std::unique(order.begin(), order.end()), order.end());
  // 2. Every voxel of those blocks: projective distance to its pixel's reading (the pixel
  // rounding of PinholeCamera::pixelOf, with the camera coordinates stepped per voxel).
  const Transform T_CW = T_WC.inverse();
  const Mat3& R = T_CW.linear();
  const Vec3 step_x = R.col(0) * m.cfg.voxel_m, step_y = R.col(1) * m.cfg.voxel_m, step_z = R.col(2) * m.cfg.voxel_m;
  const double fx = camera.fx(), fy = camera.fy(), cx = camera.cx(), cy = camera.cy();
  const bool distorted = camera.distorted();
  const int W = depth.width(), H = depth.height();
  const float trunc_f = static_cast<float>(trunc), w_max = static_cast<float>(m.cfg.max_weight);
  auto updateBlocks = [&](std::size_t begin, std::size_t end) {
    for (std::size_t n = begin; n < end; ++n) {
      Block& blk = m.blocks[order[n]];
      const Vec3 base = T_CW * m.centre(blk.origin);
      for (int z = 0; z < kB; ++z)
        for (int y = 0; y < kB; ++y) {
          Vec3 p_C = base + step_z * z + step_y * y;
          for (int x = 0; x < kB; ++x, p_C += step_x) {
            if (!(p_C.z() > 0.0)) continue;
            double ur, vr;
            if (!distorted) {
              ur = std::floor(fx * p_C.x() / p_C.z() + cx + 0.5);
              vr = std::floor(fy * p_C.y() / p_C.z() + cy + 0.5);
            } else {
              // Beyond the image's widest ray the lens polynomial may fold back into it.
              const double xn = p_C.x() / p_C.z(), yn = p_C.y() / p_C.z();
              if (!(xn >= camera.rayXMin() && xn <= camera.rayXMax() && yn >= camera.rayYMin() && yn <= camera.rayYMax()))
                continue;
              camera.project(p_C, &ur, &vr);
              ur = std::floor(ur + 0.5);
              vr = std::floor(vr + 0.5);
            }
            if (!(ur >= 0.0 && ur < W && vr >= 0.0 && vr < H)) continue;
            const double d = depth.at(static_cast<int>(ur), static_cast<int>(vr));
            if (!(d > 0.0 && d >= d_min && d < d_max)) continue;
            const double sdf = d - p_C.z();
            if (sdf < -trunc) continue;  // hidden behind the surface
            const float s = std::min(static_cast<float>(sdf), trunc_f);
            const int o = x + kB * (y + kB * z);
            float& w = blk.weight[o];
            blk.sdf[o] = (blk.sdf[o] * w + s) / (w + 1.0f);
            w = std::min(w + 1.0f, w_max);
          }
        }
    }
  };
  // Blocks are disjoint: split between threads, the result does not depend on their number.
  const std::size_t threads = std::min<std::size_t>(static_cast<std::size_t>(m.cfg.threads), 1 + order.size() / 64);
  runWorkers(static_cast<int>(threads), [&](int w) {
    const auto t = static_cast<std::size_t>(w);
    updateBlocks(order.size() * t / threads, order.size() * (t + 1) / threads);
  });
}

void ReconstructionTsdf::setVoxel(const Index3& ijk, float sdf_m, float weight) {
  if (!std::isfinite(sdf_m) || !(weight > 0.0f))
    throw InvalidArgument("reconstruction: setVoxel needs a finite distance and a positive weight");
  Impl& m = *impl_;
  Block& blk = m.blocks[m.blockAt(Impl::blockOf(ijk), true)];
  const int o = Impl::offsetIn(ijk, blk.origin);
  blk.sdf[o] = sdf_m;
  blk.weight[o] = weight;
}

bool ReconstructionTsdf::voxel(const Index3& ijk, float* sdf_m, float* weight) const {
  const std::uint32_t b = impl_->findBlock(Impl::blockOf(ijk));
  if (b == UINT32_MAX) return false;
  const Block& blk = impl_->blocks[b];
  const int o = Impl::offsetIn(ijk, blk.origin);
  if (!(blk.weight[o] > 0.0f)) return false;
  *sdf_m = blk.sdf[o];
  *weight = blk.weight[o];
  return true;
}

namespace {

struct EdgeKey {
  std::uint64_t a, b;
  bool operator==(const EdgeKey& o) const { return a == o.a && b == o.b; }
};
struct EdgeHash {
  std::size_t operator()(const EdgeKey& k) const { return std::hash<std::uint64_t>()(k.a * 0x9E3779B97F4A7C15ull ^ k.b); }
};

// The 6 tetrahedra of a cube around its diagonal 0–7 (corner c = x + 2y + 4z): one per order
// in which the axes are stepped from corner 0 to corner 7 (Kuhn's triangulation).
constexpr int kTets[6][4] = {{0, 1, 3, 7}, {0, 1, 5, 7}, {0, 2, 3, 7}, {0, 2, 6, 7}, {0, 4, 5, 7}, {0, 4, 6, 7}};

}  // namespace

TriangleMesh ReconstructionTsdf::extractMesh() const {
  const Impl& m = *impl_;
  TriangleMesh mesh;
  std::unordered_map<EdgeKey, std::uint32_t, EdgeHash> vertex_of_edge;
  auto vertexOn = [&](const Index3& va, float sa, const Index3& vb, float sb) {
    std::uint64_t ka = packCell(va.x(), va.y(), va.z()), kb = packCell(vb.x(), vb.y(), vb.z());
    Index3 a = va, b = vb;
    float fa = sa, fb = sb;
    if (ka > kb) {  // one vertex per edge whichever cube asks
      std::swap(ka, kb);
      std::swap(a, b);
      std::swap(fa, fb);
    }
    const auto it = vertex_of_edge.find({ka, kb});
    if (it != vertex_of_edge.end()) return it->second;
    const double t = fa / (fa - fb);  // linear interpolation of the zero crossing
    const Vec3 p = m.centre(a) + t * (m.centre(b) - m.centre(a));
    mesh.vertices.push_back(p.cast<float>());
    const auto id = static_cast<std::uint32_t>(mesh.vertices.size() - 1);
    vertex_of_edge.emplace(EdgeKey{ka, kb}, id);
    return id;
  };
  auto addTriangle = [&](std::uint32_t i0, std::uint32_t i1, std::uint32_t i2, const Vec3& outward) {
    if (i0 == i1 || i1 == i2 || i0 == i2) return;
    const Vec3 p0 = mesh.vertices[i0].cast<double>(), p1 = mesh.vertices[i1].cast<double>(),
               p2 = mesh.vertices[i2].cast<double>();
    const Vec3 n = (p1 - p0).cross(p2 - p0);
    if (n.squaredNorm() < 1e-24) return;
    if (n.dot(outward) < 0.0) std::swap(i1, i2);
    mesh.triangles.push_back({i0, i1, i2});
  };
  for (const Block& blk : m.blocks)
    for (int z = 0; z < kB; ++z)
      for (int y = 0; y < kB; ++y)
        for (int x = 0; x < kB; ++x) {
          const Index3 v0 = blk.origin + Index3(x, y, z);
          Index3 c[8];
          float s[8];
          bool all = true, neg = false, pos = false;
          for (int k = 0; k < 8 && all; ++k) {
            c[k] = v0 + Index3(k & 1, (k >> 1) & 1, (k >> 2) & 1);
            all = m.lookup(c[k], &s[k]);
            if (all) (s[k] < 0.0f ? neg : pos) = true;
          }
          if (!all || !neg || !pos) continue;
          for (const auto& tet : kTets) {
            int in[4], out[4], ni = 0, no = 0;
            for (int q = 0; q < 4; ++q) (s[tet[q]] < 0.0f ? in[ni++] : out[no++]) = tet[q];
            if (ni == 0 || no == 0) continue;
            Vec3 ci = Vec3::Zero(), co = Vec3::Zero();
            for (int q = 0; q < ni; ++q) ci += m.centre(c[in[q]]);
            for (int q = 0; q < no; ++q) co += m.centre(c[out[q]]);
            const Vec3 outward = co / no - ci / ni;
            auto edge = [&](int a, int b) { return vertexOn(c[a], s[a], c[b], s[b]); };
            if (ni == 1 || no == 1) {
              const int apex = ni == 1 ? in[0] : out[0];
              const int* others = ni == 1 ? out : in;
              addTriangle(edge(apex, others[0]), edge(apex, others[1]), edge(apex, others[2]), outward);
            } else {  // 2 + 2: the quad in0-out0, in0-out1, in1-out1, in1-out0
              const std::uint32_t e00 = edge(in[0], out[0]), e01 = edge(in[0], out[1]), e11 = edge(in[1], out[1]),
                                  e10 = edge(in[1], out[0]);
              addTriangle(e00, e01, e11, outward);
              addTriangle(e00, e11, e10, outward);
            }
          }
        }
  return mesh;
}

std::vector<Vec3> ReconstructionTsdf::surfacePoints() const {
  // The vertices of extractMesh() without building the mesh. Kuhn's triangulation is the same
  // in every cube, so its edges from a voxel are the three axes, the three face diagonals and
  // the body diagonal; a tetrahedron with both signs has a vertex on each of its edges with a
  // sign change, so the mesh has a vertex on such an edge exactly when a cube containing the
  // edge has all eight corners observed. No bound on |s|: the distance is projective, and
  // next to a surface seen at a grazing angle it is several voxels on both sides.
  const Impl& m = *impl_;
  static const Index3 kEdge[7] = {Index3(1, 0, 0), Index3(0, 1, 0), Index3(0, 0, 1), Index3(1, 1, 0),
                                  Index3(1, 0, 1), Index3(0, 1, 1), Index3(1, 1, 1)};
  auto complete = [&](const Index3& c0) {  // every corner of the cube at c0 observed
    float s = 0.0f;
    for (int k = 0; k < 8; ++k)
      if (!m.lookup(c0 + Index3(k & 1, (k >> 1) & 1, (k >> 2) & 1), &s)) return false;
    return true;
  };
  auto inACompleteCube = [&](const Index3& v0, const Index3& d) {
    // The cubes holding the edge v0 → v0 + d: their lowest corner is v0 - o, o_a = 0 where the
    // edge steps along axis a and 0 or 1 where it does not.
    for (int k = 0; k < 8; ++k) {
      const Index3 o(k & 1, (k >> 1) & 1, (k >> 2) & 1);
      if ((o.array() * d.array()).any()) continue;
      if (complete(v0 - o)) return true;
    }
    return false;
  };
  std::vector<Vec3> pts;
  for (const Block& blk : m.blocks)
    for (int z = 0; z < kB; ++z)
      for (int y = 0; y < kB; ++y)
        for (int x = 0; x < kB; ++x) {
          const int o = x + kB * (y + kB * z);
          if (!(blk.weight[o] > 0.0f)) continue;
          const float s0 = blk.sdf[o];
          const Index3 v0 = blk.origin + Index3(x, y, z);
          for (const Index3& d : kEdge) {
            const Index3 v1 = v0 + d;
            float s1 = 0.0f;
            if (!m.lookup(v1, &s1) || (s0 < 0.0f) == (s1 < 0.0f) || !inACompleteCube(v0, d)) continue;
            const double t = s0 / (s0 - s1);
            pts.push_back(m.centre(v0) + t * (m.centre(v1) - m.centre(v0)));
          }
        }
  return pts;
}

}  // namespace voxplore
