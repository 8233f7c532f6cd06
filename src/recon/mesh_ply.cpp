#include "voxplore/recon/mesh_ply.hpp"

#include <cstdint>
#include <fstream>

#include "voxplore/core/atomic_file.hpp"

namespace voxplore {

void writeMeshPly(const TriangleMesh& mesh, const std::string& path) {
  writeFileAtomically(path, [&](std::ostream& f) {
  f << "ply\nformat binary_little_endian 1.0\ncomment voxplore reconstruction\nelement vertex " << mesh.vertices.size()
    << "\nproperty float x\nproperty float y\nproperty float z\nelement face " << mesh.triangles.size()
    << "\nproperty list uchar int vertex_indices\nend_header\n";
  for (const Vec3f& v : mesh.vertices) f.write(reinterpret_cast<const char*>(v.data()), 3 * sizeof(float));
  for (const auto& t : mesh.triangles) {
    const unsigned char n = 3;
    const std::int32_t idx[3] = {static_cast<std::int32_t>(t[0]), static_cast<std::int32_t>(t[1]),
                                 static_cast<std::int32_t>(t[2])};
    f.write(reinterpret_cast<const char*>(&n), 1);
    f.write(reinterpret_cast<const char*>(idx), sizeof idx);
  }
  });
}

}  // namespace voxplore
