// Observable volume of a scene (DESIGN §5): what a perfect explorer flying this vehicle with
// this camera could see from the start, on the map's grid; coverage is the known part of it.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "sim/world/scene.hpp"
#include "voxplore/recon/triangle_mesh.hpp"

namespace voxplore::sim {

/// What bounds the observable volume: where the vehicle can be and what its camera sees from
/// there. The camera yaws freely but does not pitch, so it sees every azimuth and the
/// elevations within half its vertical field of view.
struct ObservabilityModel {
  /// Clearance a pose keeps from the ground-truth occupied voxels and from the box faces,
  /// measured from the voxel centre, [0, 10] m. The planner's own clearance (collision radius
  /// plus planning margin) is the honest value.
  double vehicle_radius_m = 0.48;
  double d_max_m = 5.0;                     ///< camera range, (0, 1000] m
  double fov_v_rad = 1.2869724218144875;    ///< vertical field of view, (0, π] (π: no elevation limit)

  /// The scene's camera (range and vertical field of view) and the given radius.
  static ObservabilityModel of(const Scene& scene, double vehicle_radius_m);
  /// The scene's camera and defaultVehicleRadius().
  static ObservabilityModel defaultFor(const Scene& scene, double resolution_m);
  /// Throws InvalidArgument naming the field, its value and the allowed range.
  void validate() const;
};

/// The simulator's default planning clearance at `resolution_m`: the scene's collision radius,
/// plus planning_margin_voxels (1.5) map voxels, plus tracking_margin_m (0.03 m), as
/// sim/sitl/run_config.hpp and MissionConfig::planningMargin() give it.
double defaultVehicleRadius(const Scene& scene, double resolution_m);

/// Most rays the visibility pass considers (sampled boundary poses × directions); the
/// angular step and then the pose lattice grow until the count fits.
constexpr std::size_t kMaxObservabilityRays = std::size_t{1} << 25;

/// Observable volume of a scene, on the map's grid (x fastest, then y, then z):
///  * reachable poses: ground-truth free voxels whose centre lies at least vehicle_radius_m
///    from every occupied voxel centre and from every box face, 6-connected to the start
///    through such voxels (when the start voxel itself lacks the clearance: to the ones within
///    1 m of the start that free space joins to it);
///  * plus what a camera at one of them sees: every voxel a straight line of sight of length
///    <= d_max_m and elevation within ±fov_v_rad/2 enters, up to and including the first
///    occupied voxel (surfaces count, nothing behind them does).
/// Ground truth is the mesh voxelised on the grid (SurfaceVoxels). Lines of sight are cast
/// from a lattice of the region's boundary poses over a grid of directions, so the visible
/// part is a sampled estimate (observable_volume.cpp explains the sampling and its bounds).
struct ObservableVolume {
  double reachable_m3 = 0.0;        ///< reachable poses, volume inside the box
  double visible_m3 = 0.0;          ///< the rest of the mask: seen from the poses, not a pose
  double total_m3 = 0.0;            ///< reachable_m3 + visible_m3
  bool from_cache = false;
  std::array<int, 3> dims{};        ///< grid of the map (x fastest, then y, then z)
  std::vector<std::uint8_t> mask;   ///< 1 for an observable voxel, per map voxel
  std::vector<std::uint8_t> poses;  ///< 1 for a reachable pose (a subset of mask), per map voxel
  std::size_t count = 0;            ///< observable voxels
  std::size_t pose_count = 0;       ///< reachable poses

  /// How the visibility pass sampled (zero when read from the cache).
  struct Sampling {
    std::size_t boundary_poses = 0;  ///< reachable poses with a 6-neighbour that is not one
    std::size_t sampled_poses = 0;   ///< the boundary poses rays were cast from
    int lattice_voxels = 0;          ///< one sampled pose per lattice_voxels³ block
    double angular_step_rad = 0.0;   ///< between adjacent rays, in azimuth and elevation
    std::size_t directions = 0;      ///< directions per sampled pose (before the outward cut)
    std::size_t rays = 0;            ///< rays walked (the outward ones)
  } sampling;
};

/// Computes it at `resolution_m` with `model`, or reads it from `cache_dir` (empty: no cache)
/// where an earlier call stored it under a hash of the mesh, box, start, resolution and model.
/// A cache file that cannot be read, or is corrupt, is ignored (the volume is recomputed and
/// stored again). Throws InvalidArgument for a bad model, a start outside the grid or in an
/// occupied voxel, or no reachable pose within 1 m of the start.
ObservableVolume computeObservableVolume(const Scene& scene, const TriangleMesh& mesh, double resolution_m,
                                         const ObservabilityModel& model, const std::string& cache_dir = "");

/// The same with ObservabilityModel::defaultFor(scene, resolution_m).
ObservableVolume computeObservableVolume(const Scene& scene, const TriangleMesh& mesh, double resolution_m,
                                         const std::string& cache_dir = "");

/// Decodes the payload of an observable-volume cache file for a grid of `expected_dims`:
/// false for another grid, a truncated or oversized payload, runs that do not add up to the
/// grid, or a pose outside the mask. Exposed for the fuzzing harness and the tests.
bool parseObservableCachePayload(const unsigned char* data, std::size_t size, const std::array<int, 3>& expected_dims,
                                 ObservableVolume* v);

/// Default cache folder: $VOXPLORE_CACHE_DIR, else $XDG_CACHE_HOME/voxplore, else
/// $HOME/.cache/voxplore, else empty (no cache).
std::string defaultCacheDir();

}  // namespace voxplore::sim
