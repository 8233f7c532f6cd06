// Wavefront OBJ reader for scene meshes (thesis §3.3: the FLYBO scenes are OBJ files).
#pragma once

#include <cstddef>
#include <istream>
#include <string>

#include "voxplore/recon/triangle_mesh.hpp"

namespace voxplore::sim {

/// What loadObj() read, for logs and tests.
struct ObjStats {
  std::size_t lines = 0;               ///< lines in the file
  std::size_t vertices = 0;            ///< `v` statements
  std::size_t faces = 0;               ///< `f` statements (polygons)
  std::size_t triangles = 0;           ///< triangles kept after fan triangulation
  std::size_t degenerate_dropped = 0;  ///< zero-area triangles (repeated or collinear corners) dropped
  std::size_t ignored_statements = 0;  ///< vt, vn, o, g, s, usemtl, mtllib, l, p, ... (not needed for geometry)
};

/// Reads the geometry of an OBJ file: `v x y z [w]` and `f` with the v, v/vt, v//vn and
/// v/vt/vn corner forms, 1-based or negative (relative) indices, polygons fan-triangulated
/// from their first corner (the polygons of exported scenes are convex). Every other
/// statement is ignored. Zero-area triangles are dropped and counted, not fatal, because
/// exporters emit them routinely and they cannot be seen or hit.
///
/// Throws FormatError naming the file, the line number and the reason for: an unreadable
/// file, a bad number, a face with fewer than three corners, an index of 0 or out of range,
/// or a file without any (non-degenerate) face.
TriangleMesh loadObj(const std::string& path, ObjStats* stats = nullptr);

/// Same as loadObj() on an already open stream; `name` is what error messages call it.
TriangleMesh parseObj(std::istream& in, const std::string& name, ObjStats* stats = nullptr);

}  // namespace voxplore::sim
