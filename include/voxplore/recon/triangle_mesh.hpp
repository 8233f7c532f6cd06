// Triangle meshes (world frame, metres, z up): scene meshes of the simulator and the surfaces
// the reconstruction extracts.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "voxplore/core/pose.hpp"

namespace voxplore {

struct TriangleMesh {
  std::vector<Vec3f> vertices;
  std::vector<std::array<std::uint32_t, 3>> triangles;  ///< indices into vertices, CCW seen from outside

  std::size_t numTriangles() const { return triangles.size(); }
  bool empty() const { return triangles.empty(); }

  /// Axis-aligned bounds of the vertices; min > max (componentwise) when empty.
  void bounds(Vec3* min_W, Vec3* max_W) const;

  /// Appends `other` (indices shifted).
  void append(const TriangleMesh& other);

  /// Appends the 12 triangles of an axis-aligned box. `inward` turns the normals inside
  /// (a room seen from within); otherwise they face out (a solid).
  void addBox(const Vec3& min_W, const Vec3& max_W, bool inward = false);

  /// Appends a rectangle with corners p0, p0+e1, p0+e1+e2, p0+e2 (normal e1 × e2).
  void addQuad(const Vec3& p0, const Vec3& e1, const Vec3& e2);

  /// Applies T to every vertex.
  void transform(const Transform& T);

  /// Throws InvalidArgument if an index is out of range, a vertex is not finite or a triangle
  /// is degenerate (zero area); the message names the triangle.
  void validate() const;
};

/// Vertex clustering (Rossignac and Borrel, 1993): the vertices in each cube of a grid of
/// `cell_m` (aligned with the origin) become one, at their mean; triangles whose corners fall
/// in fewer than three cubes are dropped, as are repeated ones (whatever their corners'
/// order). Orientation is kept. A surface sampled much finer than `cell_m` keeps its shape to
/// within about a cell with about (spacing / cell_m)² of its vertices. Throws InvalidArgument
/// unless cell_m is in (0, 1e3] m.
TriangleMesh clusterVertices(const TriangleMesh& mesh, double cell_m);

/// Surface area and enclosed volume (divergence theorem; the mesh's normals must point out).
double meshArea(const TriangleMesh& mesh);
double meshVolume(const TriangleMesh& mesh);

/// Closest point of the triangle (a, b, c) to p (exact; degenerate triangles handled as segments).
Vec3 closestPointOnTriangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c);

}  // namespace voxplore
