// Keys of the simulator's cache files (observable volume, ground truth): FNV-1a over what a
// scene's geometry caches depend on.
#pragma once

#include <cstddef>
#include <cstdint>

#include "sim/world/scene.hpp"
#include "voxplore/core/cell_key.hpp"

namespace voxplore::sim {

/// FNV-1a, 64 bits: the keys of cache files.
struct Fnv1a {
  std::uint64_t h = 0xcbf29ce484222325ull;
  void bytes(const void* p, std::size_t n) {
    const auto* b = static_cast<const unsigned char*>(p);
    for (std::size_t i = 0; i < n; ++i) h = (h ^ b[i]) * 0x100000001b3ull;
  }
  template <typename T>
  void value(const T& v) {
    bytes(&v, sizeof v);
  }
};

/// Adds what a scene's geometry caches depend on: the mesh, the box and the start.
inline void addSceneGeometry(Fnv1a* key, const Scene& scene, const TriangleMesh& mesh) {
  if (!mesh.vertices.empty()) key->bytes(mesh.vertices.data(), mesh.vertices.size() * sizeof(Vec3f));
  if (!mesh.triangles.empty()) key->bytes(mesh.triangles.data(), mesh.triangles.size() * sizeof(mesh.triangles[0]));
  for (int a = 0; a < 3; ++a) {
    key->value(scene.box.min_W[a]);
    key->value(scene.box.max_W[a]);
    key->value(scene.start.p_W[a]);
  }
}


}  // namespace voxplore::sim
