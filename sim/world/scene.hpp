// Scene description of a simulated exploration run (thesis §3.3–3.4, DESIGN §5 and §8): the
// mesh, the exploration box, the start pose and the run settings, read from a YAML file.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "sim/world/box_world.hpp"
#include "voxplore/recon/triangle_mesh.hpp"
#include "voxplore/core/camera.hpp"

namespace voxplore::sim {

/// Named numeric parameters of a procedural scene generator.
using GeneratorParameters = std::map<std::string, double>;

/// Camera presets of the FLYBO experiments (DESIGN §8).
enum class CameraPreset {
  kFlybo,      ///< 600 px, 90° × 73.74°, 5 m
  kFlyboWide,  ///< 600 px, 115° × 99.3°, 7 m (large scenes)
};

/// "flybo" or "flybo_wide", the spelling of scene files.
const char* cameraPresetName(CameraPreset preset);
CameraConfig cameraConfigOf(CameraPreset preset);

/// Dynamic limits the trajectory generator must respect (DESIGN §4.6 and §8).
struct VehicleLimits {
  double v_max_mps = 1.5;
  double a_max_mps2 = 2.5;
  double yaw_rate_max_radps = 1.5707963267948966;  ///< π/2
};

/// Where the mesh comes from: OBJ files, or a procedural generator (sim/world/scene_generators.hpp).
struct MeshSource {
  std::vector<std::string> obj_paths;  ///< resolved paths (the YAML file gives them relative to itself)
  std::string generator;               ///< generator name; empty for OBJ scenes
  GeneratorParameters parameters;      ///< generator parameters given in the file (others take defaults)
  std::uint64_t seed = 0;              ///< generator seed
  bool isGenerated() const { return !generator.empty(); }
};

/// Two horizontal planes closing a mesh that has no floor or ceiling of its own (shared scene
/// README): the floor plane faces up, the ceiling plane faces down, both span the box in x, y.
struct CapPlanes {
  double z_floor_m = 0.0;
  double z_ceiling_m = 0.0;
};

struct StartPose {
  Vec3 p_W = Vec3::Zero();  ///< position of the body, world frame
  double yaw_rad = 0.0;     ///< heading, from x_W towards y_W, in [-π, π]
};

struct Scene {
  std::string name;         ///< identifier, [A-Za-z0-9_-]+
  std::string description;  ///< one line
  std::string file;         ///< YAML file the scene was read from (empty if built in code)
  MeshSource mesh;
  Aabb box;                 ///< exploration box, world metres: the map covers it, flight stays in it
  std::optional<CapPlanes> caps;
  StartPose start;
  double resolution_m = 0.1;  ///< map voxel size: 0.1 or 0.2 (DESIGN §8)
  CameraPreset camera = CameraPreset::kFlybo;
  VehicleLimits limits;
  double time_budget_s = 1860.0;     ///< 31 min (DESIGN §8)
  double collision_radius_m = 0.3;   ///< mav radius (DESIGN §8)
  bool sealed = true;                ///< false for open scenes (POWERPLANT): the box bounds flight, not sight
  /// The benchmark's settings of a planner on this scene, by planner name (as FLYBO set each
  /// method up for each scene, thesis §4.1): applied under the run's own planner_params, which
  /// win key by key. The planner checks the keys and values when it is created.
  std::map<std::string, std::map<std::string, std::string>> planner_params;

  CameraConfig cameraConfig() const { return cameraConfigOf(camera); }
};

/// Largest scene or run-config file read (1 MiB): settings, not data.
constexpr std::uintmax_t kMaxSettingsFileBytes = 1u << 20;

/// Reads and validates a scene file, then builds its mesh and rejects a start pose inside
/// geometry or closer to it than collision_radius (sim/scene_checks.hpp). Every error is a
/// FormatError naming the file, the key (e.g. "box.max[2]") and the reason or the allowed
/// values; YAML syntax errors name the line; unknown keys are errors (they are typos).
/// OBJ errors propagate from loadObj() and name the OBJ file and line.
/// If `mesh_out` is given it receives the built mesh (saves building it twice).
Scene loadScene(const std::string& yaml_path, TriangleMesh* mesh_out = nullptr);

/// Reads and validates the text of a scene file named `yaml_path` (for messages and for mesh
/// paths relative to it) without building its mesh: the checks of loadScene() before the mesh.
Scene parseSceneText(const std::string& text, const std::string& yaml_path);

/// Loads the OBJ files or runs the generator, then adds the cap planes.
/// Throws FormatError (OBJ) or InvalidArgument (generator parameters).
TriangleMesh buildSceneMesh(const Scene& scene);

/// Names of the scene files shipped in scenes/: the 11 generated FLYBO scenes, the four
/// scenes built on real meshes, then the test suite's small room (test_room).
std::vector<std::string> builtinSceneNames();

/// Loads `<scene_dir>/<name>.yaml` for a built-in name, or `name_or_path` itself when it is a
/// path (contains '/' or ends in ".yaml"). Throws InvalidArgument listing the known names for
/// an unknown name; FormatError if the file's `name` is not the requested one.
Scene builtinScene(const std::string& name_or_path, const std::string& scene_dir,
                   TriangleMesh* mesh_out = nullptr);

}  // namespace voxplore::sim
