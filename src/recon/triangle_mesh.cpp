#include "voxplore/recon/triangle_mesh.hpp"

#include <algorithm>
#include <cmath>
#include <unordered_map>
#include <limits>
#include <string>

#include "voxplore/core/error.hpp"

namespace voxplore {

void TriangleMesh::bounds(Vec3* min_W, Vec3* max_W) const {
  Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity());
  Vec3 hi = -lo;
  for (const Vec3f& v : vertices) {
    lo = lo.cwiseMin(v.cast<double>());
    hi = hi.cwiseMax(v.cast<double>());
  }
  *min_W = lo;
  *max_W = hi;
}

void TriangleMesh::append(const TriangleMesh& other) {
  const auto base = static_cast<std::uint32_t>(vertices.size());
  vertices.insert(vertices.end(), other.vertices.begin(), other.vertices.end());
  for (const auto& t : other.triangles) triangles.push_back({t[0] + base, t[1] + base, t[2] + base});
}

void TriangleMesh::addQuad(const Vec3& p0, const Vec3& e1, const Vec3& e2) {
  const auto b = static_cast<std::uint32_t>(vertices.size());
  vertices.push_back(p0.cast<float>());
  vertices.push_back((p0 + e1).cast<float>());
  vertices.push_back((p0 + e1 + e2).cast<float>());
  vertices.push_back((p0 + e2).cast<float>());
  triangles.push_back({b, b + 1, b + 2});
  triangles.push_back({b, b + 2, b + 3});
}

void TriangleMesh::addBox(const Vec3& lo, const Vec3& hi, bool inward) {
  const Vec3 d = hi - lo;
  const Vec3 ex(d.x(), 0, 0), ey(0, d.y(), 0), ez(0, 0, d.z());
  // Outward-facing faces: normal = e1 × e2.
  struct Face {
    Vec3 p0, e1, e2;
  };
  const Face faces[6] = {
      {lo, ey, ex},       // bottom, normal -z
      {lo + ez, ex, ey},  // top, +z
      {lo, ex, ez},       // front y = lo, normal -y
      {lo + ey, ez, ex},  // back, +y
      {lo, ez, ey},       // left x = lo, normal -x
      {lo + ex, ey, ez},  // right, +x
  };
  for (const Face& f : faces) {
    if (inward) addQuad(f.p0, f.e2, f.e1);
    else addQuad(f.p0, f.e1, f.e2);
  }
}

void TriangleMesh::transform(const Transform& T) {
  for (Vec3f& v : vertices) v = (T * v.cast<double>()).cast<float>();
}

void TriangleMesh::validate() const {
  const std::size_t n = vertices.size();
  for (std::size_t i = 0; i < n; ++i)
    if (!vertices[i].allFinite()) throw InvalidArgument("mesh vertex " + std::to_string(i) + " is not finite");
  for (std::size_t t = 0; t < triangles.size(); ++t) {
    const auto& tri = triangles[t];
    for (int k = 0; k < 3; ++k)
      if (tri[k] >= n)
        throw InvalidArgument("mesh triangle " + std::to_string(t) + " uses vertex " + std::to_string(tri[k]) +
                              " but the mesh has " + std::to_string(n) + " vertices");
    const Vec3f a = vertices[tri[0]], b = vertices[tri[1]], c = vertices[tri[2]];
    if ((b - a).cross(c - a).norm() <= 0.0f)
      throw InvalidArgument("mesh triangle " + std::to_string(t) + " is degenerate (zero area)");
  }
}

namespace {

Vec3 closestPointOnSegment(const Vec3& p, const Vec3& a, const Vec3& b) {
  const Vec3 ab = b - a;
  const double len2 = ab.squaredNorm();
  if (len2 <= 0.0) return a;
  const double t = std::clamp((p - a).dot(ab) / len2, 0.0, 1.0);
  return a + t * ab;
}

}  // namespace

Vec3 closestPointOnTriangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  // Project p on the triangle's plane; if the projection is inside (same side of all three
  // edges), it is the answer. Otherwise the closest point lies on the boundary.
  const Vec3 n = (b - a).cross(c - a);
  const double n2 = n.squaredNorm();
  if (n2 > 0.0) {
    const Vec3 q = p - ((p - a).dot(n) / n2) * n;
    const bool inside = (b - a).cross(q - a).dot(n) >= 0.0 && (c - b).cross(q - b).dot(n) >= 0.0 &&
                        (a - c).cross(q - c).dot(n) >= 0.0;
    if (inside) return q;
  }
  const Vec3 e[3] = {closestPointOnSegment(p, a, b), closestPointOnSegment(p, b, c), closestPointOnSegment(p, c, a)};
  int best = 0;
  double best2 = (p - e[0]).squaredNorm();
  for (int k = 1; k < 3; ++k) {
    const double d2 = (p - e[k]).squaredNorm();
    if (d2 < best2) {
      best2 = d2;
      best = k;
    }
  }
  return e[best];
}

double meshArea(const TriangleMesh& mesh) {
  double a = 0.0;
  for (const auto& t : mesh.triangles) {
    const Vec3 p0 = mesh.vertices[t[0]].cast<double>(), p1 = mesh.vertices[t[1]].cast<double>(),
               p2 = mesh.vertices[t[2]].cast<double>();
    a += 0.5 * (p1 - p0).cross(p2 - p0).norm();
  }
  return a;
}

double meshVolume(const TriangleMesh& mesh) {
  double v = 0.0;
  for (const auto& t : mesh.triangles) {
    const Vec3 p0 = mesh.vertices[t[0]].cast<double>(), p1 = mesh.vertices[t[1]].cast<double>(),
               p2 = mesh.vertices[t[2]].cast<double>();
    v += p0.dot(p1.cross(p2)) / 6.0;
  }
  return v;
}

TriangleMesh clusterVertices(const TriangleMesh& mesh, double cell_m) {
  if (!(cell_m > 0.0 && cell_m <= 1e3))
    throw InvalidArgument("clusterVertices: cell_m = " + std::to_string(cell_m) + " is out of range; allowed: (0, 1000] m");
  struct CellHash {
    std::size_t operator()(const std::array<std::int64_t, 3>& c) const {
      std::uint64_t h = static_cast<std::uint64_t>(c[0]) * 0x9E3779B97F4A7C15ull;
      h ^= static_cast<std::uint64_t>(c[1]) * 0xC2B2AE3D27D4EB4Full + (h << 6) + (h >> 2);
      h ^= static_cast<std::uint64_t>(c[2]) * 0x165667B19E3779F9ull + (h << 6) + (h >> 2);
      return static_cast<std::size_t>(h);
    }
  };
  std::unordered_map<std::array<std::int64_t, 3>, std::uint32_t, CellHash> cluster_of_cell;
  cluster_of_cell.reserve(mesh.vertices.size() / 2 + 1);
  std::vector<std::uint32_t> cluster(mesh.vertices.size());
  std::vector<Vec3> sum;
  std::vector<std::uint32_t> count;
  for (std::size_t i = 0; i < mesh.vertices.size(); ++i) {
    const Vec3 v = mesh.vertices[i].cast<double>();
    std::array<std::int64_t, 3> c{};
    for (int a = 0; a < 3; ++a) {
      const double q = std::floor(v[a] / cell_m);
      // A vertex too far out for the grid's integers (or not finite) keeps a cell of its own.
      c[static_cast<std::size_t>(a)] = std::isfinite(q) && std::abs(q) < 4e18 ? static_cast<std::int64_t>(q) : 0;
    }
    if (!v.allFinite()) c = {std::numeric_limits<std::int64_t>::min(), static_cast<std::int64_t>(i), 0};
    const auto [it, fresh] = cluster_of_cell.emplace(c, static_cast<std::uint32_t>(sum.size()));
    if (fresh) {
      sum.push_back(Vec3::Zero());
      count.push_back(0);
    }
    cluster[i] = it->second;
    sum[it->second] += v;
    ++count[it->second];
  }
  TriangleMesh out;
  out.vertices.reserve(sum.size());
  for (std::size_t k = 0; k < sum.size(); ++k) out.vertices.push_back((sum[k] / count[k]).cast<float>());
  // Triangles over three distinct clusters, each vertex set once (sorted keys, stable order).
  std::vector<std::pair<std::array<std::uint32_t, 3>, std::size_t>> keyed;
  keyed.reserve(mesh.triangles.size());
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    const auto& tri = mesh.triangles[t];
    if (tri[0] >= cluster.size() || tri[1] >= cluster.size() || tri[2] >= cluster.size()) continue;
    std::array<std::uint32_t, 3> c{cluster[tri[0]], cluster[tri[1]], cluster[tri[2]]};
    if (c[0] == c[1] || c[1] == c[2] || c[0] == c[2]) continue;
    std::array<std::uint32_t, 3> key = c;
    std::sort(key.begin(), key.end());
    keyed.emplace_back(key, t);
  }
  std::stable_sort(keyed.begin(), keyed.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  std::vector<std::size_t> kept;
  kept.reserve(keyed.size());
  for (std::size_t i = 0; i < keyed.size(); ++i)
    if (i == 0 || keyed[i].first != keyed[i - 1].first) kept.push_back(keyed[i].second);
  std::sort(kept.begin(), kept.end());  // the input's order
  out.triangles.reserve(kept.size());
  for (const std::size_t t : kept) {
    const auto& tri = mesh.triangles[t];
    out.triangles.push_back({cluster[tri[0]], cluster[tri[1]], cluster[tri[2]]});
  }
  return out;
}

}  // namespace voxplore
