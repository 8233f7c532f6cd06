// Triangle meshes as binary PLY files (MeshLab, CloudCompare).
#pragma once

#include <string>

#include "voxplore/recon/triangle_mesh.hpp"

namespace voxplore {

/// Writes a triangle mesh as a binary little-endian PLY file. Throws Error naming the file.
void writeMeshPly(const TriangleMesh& mesh, const std::string& path);

}  // namespace voxplore
