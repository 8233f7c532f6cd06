// Ground-truth surface of a scene for the reconstruction metrics (thesis §3.5, DESIGN §6): the
// part of the mesh a camera can actually see from free space. FLYBO flew it by hand; here it is
// rendered noise-free from viewpoints sampled in the free space a drone can reach, until new
// viewpoints stop adding surface, accumulated on a 1 cm grid, then downsampled on the τ grid.
#pragma once

#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "sim/world/scene.hpp"

namespace voxplore::sim {

struct GroundTruthConfig {
  double cell_m = 0.01;           ///< accumulation grid (DESIGN §6: 1 cm)
  double tau_m = 0.02;            ///< output grid: mean of the occupied 1 cm cells per τ cell
  double viewpoint_voxel_m = 0.2; ///< grid of the reachable free space viewpoints are drawn from
  int viewpoints_per_batch = 16;
  int max_batches = 64;
  /// Sampling stops when a batch adds fewer new 1 cm cells than this fraction of those seen.
  double saturation_fraction = 0.005;
  int yaw_steps = 8;              ///< camera headings per viewpoint (elevation 0, as flown)
  int pixel_stride = 2;           ///< pixels used in u and v
  int render_threads = 2;
  std::uint64_t seed = 1;
  /// Viewpoints only at these heights (world z, m): the surface seen from the heights a drone
  /// flew. The default takes every reachable height.
  double viewpoint_min_z_m = -std::numeric_limits<double>::infinity();
  double viewpoint_max_z_m = std::numeric_limits<double>::infinity();
  /// Throws InvalidArgument naming the field, its value and the allowed range.
  void validate() const;
};

struct GroundTruth {
  std::vector<Vec3> points;        ///< τ-grid means of the seen 1 cm cells
  std::size_t viewpoints = 0;
  std::size_t cells_1cm = 0;
  /// New cells added by the last batch / cells seen: how far from saturation the sampling
  /// stopped (the coverage of the sampling is about 1 minus this per further batch).
  double last_batch_new_fraction = 1.0;
  bool saturated = false;          ///< stopped by saturation_fraction, not by max_batches
  bool from_cache = false;
};

/// Computes the ground truth of `scene` seen by `camera` (noise free), or reads it from
/// `cache_dir` (empty: no cache), keyed by a hash of the mesh, box, start, camera and config.
/// A corrupt cache file is recomputed. Throws InvalidArgument if no viewpoint is reachable.
/// Decodes the payload of a ground-truth cache file: false for a truncated or oversized
/// payload, a point count that does not match the bytes, or a non-finite coordinate. Exposed
/// for the fuzzing harness and the tests.
bool parseGroundTruthCachePayload(const unsigned char* data, std::size_t size, GroundTruth* gt);

GroundTruth computeGroundTruth(const Scene& scene, const TriangleMesh& mesh, const CameraConfig& camera,
                               const GroundTruthConfig& config = {}, const std::string& cache_dir = "");

}  // namespace voxplore::sim
