// Observable volume of a scene (DESIGN §5): what a perfect explorer could see from the start,
// on the map's grid; coverage is the known part of it.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "sim/world/scene.hpp"
#include "voxplore/recon/triangle_mesh.hpp"

namespace voxplore::sim {

/// Observable volume of a scene: voxels of the box 6-connected to the start through free
/// space, plus the surface voxels bounding them (touching one of them by a face, an edge or a
/// corner), on the map's grid (DESIGN §5).
struct ObservableVolume {
  double reachable_m3 = 0.0;
  double surface_m3 = 0.0;
  double total_m3 = 0.0;
  bool from_cache = false;
  std::array<int, 3> dims{};        ///< grid of the map (x fastest, then y, then z)
  std::vector<std::uint8_t> mask;   ///< 1 for an observable voxel, per map voxel
  std::size_t count = 0;            ///< observable voxels
};


/// Computes it at `resolution_m`, or reads it from `cache_dir` (empty: no cache) where an
/// earlier call stored it under a hash of the mesh, box, start and resolution. A cache file
/// that cannot be read, or is corrupt, is ignored (the volume is recomputed and stored again).
ObservableVolume computeObservableVolume(const Scene& scene, const TriangleMesh& mesh, double resolution_m,
                                         const std::string& cache_dir = "");

/// Default cache folder: $VOXPLORE_CACHE_DIR, else $XDG_CACHE_HOME/voxplore, else
/// $HOME/.cache/voxplore, else empty (no cache).
std::string defaultCacheDir();

}  // namespace voxplore::sim
