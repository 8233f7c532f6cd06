#include "sim/world/scene_checks.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "voxplore/core/error.hpp"

namespace voxplore::sim {
namespace {

std::string fmtPoint(const Vec3& p) {
  std::ostringstream os;
  os << "(" << p.x() << ", " << p.y() << ", " << p.z() << ")";
  return os.str();
}

Vec3 vertex(const TriangleMesh& mesh, std::uint32_t i) { return mesh.vertices[i].cast<double>(); }

}  // namespace

bool triangleOverlapsBox(const Vec3& centre, const Vec3& half, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 v0 = a - centre, v1 = b - centre, v2 = c - centre;
  // Box face normals: the triangle's bounds against the box (cheapest, rejects most).
  for (int i = 0; i < 3; ++i) {
    const double lo = std::min({v0[i], v1[i], v2[i]});
    const double hi = std::max({v0[i], v1[i], v2[i]});
    if (lo > half[i] || hi < -half[i]) return false;
  }
  const Vec3 e[3] = {v1 - v0, v2 - v1, v0 - v2};
  // Triangle plane against the box: the box's projection radius on the normal.
  const Vec3 n = e[0].cross(e[1]);
  if (std::fabs(n.dot(v0)) > half.dot(n.cwiseAbs())) return false;
  // The nine cross products of box axes and triangle edges. An edge parallel to a box axis
  // gives a zero axis, on which nothing separates (0 > 0 is false), as it should.
  for (const Vec3& edge : e) {
    for (int i = 0; i < 3; ++i) {
      const Vec3 axis = Vec3::Unit(i).cross(edge);
      const double p0 = axis.dot(v0), p1 = axis.dot(v1), p2 = axis.dot(v2);
      const double r = half.dot(axis.cwiseAbs());
      if (std::min({p0, p1, p2}) > r || std::max({p0, p1, p2}) < -r) return false;
    }
  }
  return true;
}

// ---------------------------------------------------------------------------------------------
// SurfaceVoxels

SurfaceVoxels::SurfaceVoxels(const Aabb& box, double voxel_m) : box_(box), voxel_m_(voxel_m) {
  if (!(voxel_m > 0.0) || !std::isfinite(voxel_m))
    throw InvalidArgument("voxel size " + std::to_string(voxel_m) + " m must be positive and finite");
  const Vec3 size = box.max_W - box.min_W;
  if (!box.min_W.allFinite() || !box.max_W.allFinite() || !(size.array() > 0.0).all())
    throw InvalidArgument("voxel grid box " + fmtPoint(box.min_W) + " .. " + fmtPoint(box.max_W) +
                          " must be finite with max > min on every axis");
  double total = 1.0;
  for (int a = 0; a < 3; ++a) {
    // The 1e-6 keeps 20.2 / 0.2 = 101.00000000000001 from becoming 102 voxels.
    dims_[a] = static_cast<int>(std::max(1.0, std::ceil(size[a] / voxel_m - 1e-6)));
    total *= dims_[a];
  }
  if (total > 2147483647.0)
    throw InvalidArgument("voxel grid of " + std::to_string(total) + " voxels is too large (at most 2^31)");
  occupied_.assign(static_cast<std::size_t>(total), 0);
}

std::size_t SurfaceVoxels::numOccupied() const {
  return static_cast<std::size_t>(std::count(occupied_.begin(), occupied_.end(), std::uint8_t{1}));
}

Vec3 SurfaceVoxels::centre(int i, int j, int k) const {
  return box_.min_W + voxel_m_ * Vec3(i + 0.5, j + 0.5, k + 0.5);
}

bool SurfaceVoxels::voxelOf(const Vec3& p_W, std::array<int, 3>* ijk) const {
  for (int a = 0; a < 3; ++a) {
    const double f = std::floor((p_W[a] - box_.min_W[a]) / voxel_m_);
    if (!(f >= 0.0 && f < dims_[a])) return false;
    (*ijk)[a] = static_cast<int>(f);
  }
  return true;
}

double SurfaceVoxels::volumeInBox(int i, int j, int k) const {
  const int idx[3] = {i, j, k};
  double v = 1.0;
  for (int a = 0; a < 3; ++a) {
    const double lo = box_.min_W[a] + voxel_m_ * idx[a];
    v *= std::max(0.0, std::min(box_.max_W[a], lo + voxel_m_) - lo);
  }
  return v;
}

void SurfaceVoxels::addMesh(const TriangleMesh& mesh, double tolerance_m) {
  const double s = voxel_m_, tol = tolerance_m;
  const Vec3 half = Vec3::Constant(0.5 * s + tol);
  const Vec3& o = box_.min_W;
  // Voxel index interval of [lo, hi] (grown by the tolerance) on one axis, clipped to the
  // grid; false if empty. Computed in double first: far-away vertices must not overflow int.
  auto range = [&](int axis, double lo, double hi, int* i0, int* i1) {
    const double f0 = std::floor((lo - tol - o[axis]) / s), f1 = std::floor((hi + tol - o[axis]) / s);
    if (!(f0 <= dims_[axis] - 1.0 && f1 >= 0.0 && f0 <= f1)) return false;
    *i0 = static_cast<int>(std::max(0.0, f0));
    *i1 = static_cast<int>(std::min(dims_[axis] - 1.0, f1));
    return true;
  };
  for (const auto& t : mesh.triangles) {
    const Vec3 a = vertex(mesh, t[0]), b = vertex(mesh, t[1]), c = vertex(mesh, t[2]);
    const Vec3 lo = a.cwiseMin(b).cwiseMin(c), hi = a.cwiseMax(b).cwiseMax(c);
    const Vec3 n = (b - a).cross(c - a);
    if (!(n.squaredNorm() > 0.0)) continue;  // zero area: touches nothing a camera could see
    // Walk the columns along the normal's dominant axis d: in each column the triangle's
    // plane spans a short interval of d, so the work is proportional to the triangle's
    // area in voxels, not to the volume of its bounding box (large slanted triangles).
    int d = 0;
    n.cwiseAbs().maxCoeff(&d);
    const int u = (d + 1) % 3, v = (d + 2) % 3;
    int u0, u1, v0, v1, d0, d1;
    if (!range(u, lo[u], hi[u], &u0, &u1) || !range(v, lo[v], hi[v], &v0, &v1) || !range(d, lo[d], hi[d], &d0, &d1))
      continue;
    const double plane = n.dot(a);
    for (int iu = u0; iu <= u1; ++iu) {
      const double cu0 = o[u] + s * iu - tol, cu1 = o[u] + s * (iu + 1) + tol;
      for (int iv = v0; iv <= v1; ++iv) {
        const double cv0 = o[v] + s * iv - tol, cv1 = o[v] + s * (iv + 1) + tol;
        double zlo = std::numeric_limits<double>::infinity(), zhi = -zlo;
        for (double pu : {cu0, cu1})
          for (double pv : {cv0, cv1}) {
            const double z = (plane - n[u] * pu - n[v] * pv) / n[d];
            zlo = std::min(zlo, z);
            zhi = std::max(zhi, z);
          }
        int k0, k1;
        if (!range(d, std::max(zlo, lo[d]), std::min(zhi, hi[d]), &k0, &k1)) continue;
        k0 = std::max(k0, d0);
        k1 = std::min(k1, d1);
        for (int kd = k0; kd <= k1; ++kd) {
          int ijk[3];
          ijk[u] = iu;
          ijk[v] = iv;
          ijk[d] = kd;
          const std::size_t idx = index(ijk[0], ijk[1], ijk[2]);
          if (occupied_[idx]) continue;
          if (triangleOverlapsBox(centre(ijk[0], ijk[1], ijk[2]), half, a, b, c)) occupied_[idx] = 1;
        }
      }
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Flood fill

bool FloodFill::reachedPoint(const SurfaceVoxels& voxels, const Vec3& p_W) const {
  std::array<int, 3> ijk;
  if (!voxels.voxelOf(p_W, &ijk)) return false;
  return reached[voxels.index(ijk[0], ijk[1], ijk[2])] != 0;
}

FloodFill floodFillFree(const SurfaceVoxels& voxels, const Vec3& seed_W, int inflate_voxels) {
  FloodFill out;
  const auto& dims = voxels.dims();
  const std::size_t n = voxels.size();
  out.reached.assign(n, 0);
  std::array<int, 3> seed;
  if (!voxels.voxelOf(seed_W, &seed)) return out;
  out.seed_in_grid = true;

  std::vector<std::uint8_t> blocked(n);
  for (int k = 0; k < dims[2]; ++k)
    for (int j = 0; j < dims[1]; ++j)
      for (int i = 0; i < dims[0]; ++i) blocked[voxels.index(i, j, k)] = voxels.occupied(i, j, k) ? 1 : 0;
  if (inflate_voxels > 0) {
    // Chebyshev dilation is separable: a running max along x, then y, then z.
    const std::size_t stride[3] = {1, static_cast<std::size_t>(dims[0]),
                                   static_cast<std::size_t>(dims[0]) * static_cast<std::size_t>(dims[1])};
    std::vector<std::uint8_t> tmp(n);
    for (int axis = 0; axis < 3; ++axis) {
      tmp = blocked;
      for (int k = 0; k < dims[2]; ++k)
        for (int j = 0; j < dims[1]; ++j)
          for (int i = 0; i < dims[0]; ++i) {
            const std::size_t idx = voxels.index(i, j, k);
            if (!tmp[idx]) continue;
            const int c = axis == 0 ? i : (axis == 1 ? j : k);
            const int lo = std::max(0, c - inflate_voxels), hi = std::min(dims[axis] - 1, c + inflate_voxels);
            for (int q = lo; q <= hi; ++q)
              blocked[idx + static_cast<std::ptrdiff_t>(q - c) * static_cast<std::ptrdiff_t>(stride[axis])] = 1;
          }
    }
  }

  const std::size_t seed_idx = voxels.index(seed[0], seed[1], seed[2]);
  if (blocked[seed_idx]) return out;
  out.seed_free = true;
  out.sealed = true;
  std::vector<std::uint32_t> stack;
  stack.push_back(static_cast<std::uint32_t>(seed_idx));
  out.reached[seed_idx] = 1;
  const int nx = dims[0], ny = dims[1];
  while (!stack.empty()) {
    const std::uint32_t idx = stack.back();
    stack.pop_back();
    const int i = static_cast<int>(idx % nx);
    const int j = static_cast<int>((idx / nx) % ny);
    const int k = static_cast<int>(idx / (static_cast<std::size_t>(nx) * ny));
    ++out.reached_voxels;
    out.reached_volume_m3 += voxels.volumeInBox(i, j, k);
    const int nb[6][3] = {{i - 1, j, k}, {i + 1, j, k}, {i, j - 1, k}, {i, j + 1, k}, {i, j, k - 1}, {i, j, k + 1}};
    for (const auto& q : nb) {
      if (q[0] < 0 || q[1] < 0 || q[2] < 0 || q[0] >= dims[0] || q[1] >= dims[1] || q[2] >= dims[2]) {
        // The outside of the box is a sink: free space touching it means the scene leaks.
        if (out.sealed) out.leak_W = voxels.centre(i, j, k);
        out.sealed = false;
        continue;
      }
      const std::size_t qi = voxels.index(q[0], q[1], q[2]);
      if (blocked[qi] || out.reached[qi]) continue;
      out.reached[qi] = 1;
      stack.push_back(static_cast<std::uint32_t>(qi));
    }
  }
  return out;
}

// ---------------------------------------------------------------------------------------------
// Start pose

NearestSurface nearestSurface(const TriangleMesh& mesh, const Vec3& p_W) {
  NearestSurface best;
  double best_d2 = std::numeric_limits<double>::infinity();
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    const auto& tri = mesh.triangles[t];
    const Vec3 q = closestPointOnTriangle(p_W, vertex(mesh, tri[0]), vertex(mesh, tri[1]), vertex(mesh, tri[2]));
    const double d2 = (q - p_W).squaredNorm();
    if (d2 < best_d2) {
      best_d2 = d2;
      best.triangle = t;
      best.closest_W = q;
    }
  }
  best.distance_m = std::sqrt(best_d2);
  return best;
}

bool insideGeometry(const TriangleMesh& mesh, const Vec3& p_W) {
  // 13 directions of a Fibonacci sphere: none is parallel to an axis or to the axis-aligned
  // faces that dominate built scenes, so no ray grazes a face or runs along an edge.
  constexpr int kRays = 13;
  int back = 0, front = 0;
  for (int r = 0; r < kRays; ++r) {
    const double z = 1.0 - (2.0 * r + 1.0) / kRays;
    const double phi = 2.399963229728653 * r + 0.3;  // golden angle, offset off the axes
    const double rho = std::sqrt(1.0 - z * z);
    const Vec3 dir(rho * std::cos(phi), rho * std::sin(phi), z);
    double best_t = std::numeric_limits<double>::infinity();
    double best_facing = 0.0;
    for (const auto& tri : mesh.triangles) {
      // Möller–Trumbore.
      const Vec3 a = vertex(mesh, tri[0]);
      const Vec3 e1 = vertex(mesh, tri[1]) - a, e2 = vertex(mesh, tri[2]) - a;
      const Vec3 pv = dir.cross(e2);
      const double det = e1.dot(pv);
      if (std::fabs(det) < 1e-15) continue;
      const double inv = 1.0 / det;
      const Vec3 tv = p_W - a;
      const double u = tv.dot(pv) * inv;
      if (u < 0.0 || u > 1.0) continue;
      const Vec3 qv = tv.cross(e1);
      const double v = dir.dot(qv) * inv;
      if (v < 0.0 || u + v > 1.0) continue;
      const double t = e2.dot(qv) * inv;
      const double facing = dir.dot(e1.cross(e2));
      // Coincident faces (a solid standing on the floor of a room shell, a wall up to its
      // ceiling) tie; a ray from free space can only reach such a face through the solid, so
      // the tie goes to the back face.
      if (t > 1e-9 && (t < best_t - 1e-9 || (t <= best_t + 1e-9 && facing > 0.0))) {
        best_t = std::min(best_t, t);
        best_facing = facing;
      }
    }
    if (std::isfinite(best_t)) (best_facing > 0.0 ? back : front) += 1;
  }
  return back > front;
}

StartCheck checkStart(const TriangleMesh& mesh, const Aabb& box, const Vec3& p_W, double collision_radius_m) {
  StartCheck c;
  c.inside_box = box.contains(p_W);
  c.nearest = nearestSurface(mesh, p_W);
  c.inside_geometry = insideGeometry(mesh, p_W);
  std::ostringstream os;
  if (!c.inside_box) {
    os << "start " << fmtPoint(p_W) << " is outside the box " << fmtPoint(box.min_W) << " .. " << fmtPoint(box.max_W);
  } else if (c.inside_geometry) {
    os << "start " << fmtPoint(p_W) << " is inside geometry (seen from behind; nearest surface: triangle "
       << c.nearest.triangle << " at " << c.nearest.distance_m << " m)";
  } else if (c.nearest.distance_m < collision_radius_m) {
    os << "start " << fmtPoint(p_W) << " is " << c.nearest.distance_m << " m from the nearest surface (triangle "
       << c.nearest.triangle << " at " << fmtPoint(c.nearest.closest_W) << "), closer than collision_radius "
       << collision_radius_m << " m";
  }
  c.problem = os.str();
  return c;
}

SceneReport checkScene(const Scene& scene, const TriangleMesh& mesh, double voxel_m) {
  SceneReport r;
  const StartCheck start = checkStart(mesh, scene.box, scene.start.p_W, scene.collision_radius_m);
  r.start_inside_box = start.inside_box;
  r.start_inside_geometry = start.inside_geometry;
  r.start_clearance_m = start.nearest.distance_m;
  r.nearest_triangle = start.nearest.triangle;
  SurfaceVoxels voxels(scene.box, voxel_m);
  voxels.addMesh(mesh);
  const FloodFill fill = floodFillFree(voxels, scene.start.p_W);
  r.sealed = fill.seed_free && fill.sealed;
  r.leak_W = fill.leak_W;
  r.reachable_volume_m3 = fill.reached_volume_m3;
  r.voxel_m = voxel_m;
  r.dims = voxels.dims();
  r.occupied_voxels = voxels.numOccupied();
  return r;
}

}  // namespace voxplore::sim
