// The registry of the scene generators: each FLYBO scene's name, box, start and parameters,
// the parameter checks, and the call into the scene's family (sim/world/generators/).
#include "sim/world/scene_generators.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <utility>

#include "sim/world/generators/families.hpp"
#include "voxplore/core/error.hpp"

namespace voxplore::sim {
namespace {

using generators::BuildFn;
using generators::ParamValues;

struct Entry {
  SceneGeneratorInfo info;
  BuildFn build;
};

Aabb centredBox(double sx, double sy, double sz) {
  return {Vec3(-0.5 * sx, -0.5 * sy, 0.0), Vec3(0.5 * sx, 0.5 * sy, sz)};
}

const std::vector<Entry>& entries() {
  static const std::vector<Entry> table = [] {
    const GeneratorParameterSpec clutter{"clutter", 1.0, 0.0, 2.0, false,
                                         "scales the number of furniture or equipment items (0 = structure only)"};
    const std::vector<GeneratorParameterSpec> maze_params = {
        {"cells", 9.0, 5.0, 15.0, true, "cells per side (odd, so that the start (0, 0) is a cell centre)"},
        {"loops", 6.0, 0.0, 40.0, true, "walls removed beyond the spanning tree (alternative paths)"}};
    // Boxes and starts: DESIGN §8 (thesis Table 3.1); start = (x, y) of §8, 1.2 m above the floor.
    std::vector<Entry> t = {
        {{"maze", "MAZE", centredBox(20.2, 20.2, 2.5), Vec3(0.0, 0.0, 1.2), maze_params}, generators::buildMaze},
        {{"offices_a", "OFFICES A", centredBox(22, 28, 3.4), Vec3(0.0, 10.0, 1.2), {clutter}}, generators::buildOfficesA},
        {{"offices_b", "OFFICES B", centredBox(8, 20, 12), Vec3(-2.0, 0.0, 1.2), {clutter}}, generators::buildOfficesB},
        {{"offices_c", "OFFICES C", centredBox(30, 16, 7.4), Vec3(4.0, -3.0, 1.2), {clutter}}, generators::buildOfficesC},
        {{"facility_a", "FACILITY A", centredBox(12, 14, 6), Vec3(-3.0, 5.5, 1.2), {clutter}}, generators::buildFacilityA},
        {{"facility_b", "FACILITY B", centredBox(19, 17, 4.6), Vec3(-7.5, 5.5, 1.2), {clutter}}, generators::buildFacilityB},
        {{"facility_c", "FACILITY C", centredBox(38, 22, 6), Vec3(-14.0, 0.0, 1.2), {clutter}}, generators::buildFacilityC},
        {{"warehouse", "WAREHOUSE", centredBox(40, 20, 12), Vec3(0.0, 0.0, 1.2), {clutter}}, generators::buildWarehouse},
        {{"platform_a", "PLATFORM A", centredBox(16, 24, 9), Vec3(0.0, 5.0, 1.2), {clutter}}, generators::buildPlatformA},
        {{"platform_b", "PLATFORM B", centredBox(24, 20, 25), Vec3(7.0, -7.0, 1.2), {clutter}}, generators::buildPlatformB},
        {{"powerplant", "POWERPLANT", centredBox(33, 31, 26), Vec3(-8.0, 8.0, 1.2), {clutter}}, generators::buildPowerplant},
    };
    return t;
  }();
  return table;
}

const Entry& entry(const std::string& name) {
  for (const Entry& e : entries())
    if (e.info.name == name) return e;
  std::string known;
  for (const Entry& e : entries()) known += (known.empty() ? "" : ", ") + e.info.name;
  throw InvalidArgument("unknown scene generator \"" + name + "\" (known: " + known + ")");
}

std::string fmt(double v) {
  std::ostringstream os;
  os << v;
  return os.str();
}

}  // namespace

const std::vector<SceneGeneratorInfo>& sceneGenerators() {
  static const std::vector<SceneGeneratorInfo> infos = [] {
    std::vector<SceneGeneratorInfo> v;
    for (const Entry& e : entries()) v.push_back(e.info);
    return v;
  }();
  return infos;
}

const SceneGeneratorInfo& sceneGenerator(const std::string& name) {
  const Entry& e = entry(name);
  for (const SceneGeneratorInfo& info : sceneGenerators())
    if (info.name == e.info.name) return info;
  return e.info;  // unreachable: both tables hold the same names
}

GeneratedScene generateScene(const std::string& name, const GeneratorParameters& parameters, std::uint64_t seed) {
  const Entry& e = entry(name);
  ParamValues values;
  for (const GeneratorParameterSpec& s : e.info.parameters) values[s.name] = s.default_value;
  for (const auto& [key, value] : parameters) {
    // A structured binding is not captured by a lambda in C++17: compare through a reference.
    const std::string& wanted = key;
    const auto it = std::find_if(e.info.parameters.begin(), e.info.parameters.end(),
                                 [&](const GeneratorParameterSpec& s) { return s.name == wanted; });
    if (it == e.info.parameters.end()) {
      std::string known;
      for (const GeneratorParameterSpec& s : e.info.parameters) known += (known.empty() ? "" : ", ") + s.name;
      throw InvalidArgument("scene generator \"" + name + "\" has no parameter \"" + key + "\" (parameters: " +
                            (known.empty() ? "none" : known) + ")");
    }
    if (!(value >= it->min_value && value <= it->max_value))
      throw InvalidArgument("scene generator \"" + name + "\" parameter " + key + " = " + fmt(value) +
                            " is out of range; allowed: [" + fmt(it->min_value) + ", " + fmt(it->max_value) + "]");
    if (it->integer && value != std::floor(value))
      throw InvalidArgument("scene generator \"" + name + "\" parameter " + key + " = " + fmt(value) +
                            " must be an integer");
    values[key] = value;
  }
  if (name == "maze" && static_cast<int>(values["cells"]) % 2 == 0)
    throw InvalidArgument("scene generator \"maze\" parameter cells = " + fmt(values["cells"]) +
                          " must be odd (the start (0, 0) must be a cell centre); allowed: 5, 7, 9, 11, 13, 15");
  generators::Rng rng(seed);
  generators::Builder builder(e.info.box);
  e.build(builder, rng, values);
  return {std::move(builder.mesh), std::move(builder.probes)};
}

}  // namespace voxplore::sim
