// Procedural stand-ins for the 11 FLYBO scenes (thesis §3.3, Table 3.1). Only the MAZE mesh
// of FLYBO is public, so each generator rebuilds a scene's exploration box, start pose
// (DESIGN §8) and character (rooms, levels, furniture or industrial equipment) from a seed.
//
// Every generated mesh is closed by its box (floor, ceiling and walls facing inwards), every
// solid inside faces outwards, all vertices lie in the box, and the output is bit-identical
// for a seed on a given platform (std::mt19937_64 raw draws only; no std:: distributions,
// whose algorithms differ between standard libraries).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "sim/world/scene.hpp"

namespace voxplore::sim {

/// A tunable number of a generator, with its allowed closed range.
struct GeneratorParameterSpec {
  std::string name;
  double default_value = 0.0;
  double min_value = 0.0;
  double max_value = 0.0;
  bool integer = false;
  std::string meaning;
};

struct SceneGeneratorInfo {
  std::string name;         ///< generator name used by scene files ("maze", "offices_a", ...)
  std::string flybo_scene;  ///< FLYBO scene it stands for ("MAZE", "OFFICES A", ...)
  Aabb box;                 ///< DESIGN §8 box, centred on the origin in x, y, floor at z = 0
  Vec3 start_W;             ///< DESIGN §8 start, 1.2 m above the floor; kept clear by the generator
  std::vector<GeneratorParameterSpec> parameters;
};

/// The 11 generators in Table 3.1 order.
const std::vector<SceneGeneratorInfo>& sceneGenerators();

/// Throws InvalidArgument listing the known names.
const SceneGeneratorInfo& sceneGenerator(const std::string& name);

struct GeneratedScene {
  TriangleMesh mesh;
  /// Points in free space (one per room, level or area) that a drone starting at start_W
  /// must be able to reach: the thesis made every room of every scene accessible (§3.3).
  std::vector<Vec3> probes_W;
};

/// Builds a scene. Parameters not given take their defaults. Throws InvalidArgument for an
/// unknown generator, an unknown parameter or a value out of range (naming it and the range).
GeneratedScene generateScene(const std::string& name, const GeneratorParameters& parameters, std::uint64_t seed);

}  // namespace voxplore::sim
