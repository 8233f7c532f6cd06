#include "sim/world/scene.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "sim/world/obj_loader.hpp"
#include "sim/world/scene_checks.hpp"
#include "sim/world/scene_generators.hpp"
#include "voxplore/core/error.hpp"
#include "voxplore/core/math.hpp"

namespace voxplore::sim {
namespace {


std::string join(const std::vector<std::string>& items) {
  std::string s;
  for (const std::string& item : items) s += (s.empty() ? "" : ", ") + item;
  return s;
}

std::string num(double v) {
  std::ostringstream os;
  os << v;
  return os.str();
}

/// Reads one scene file. Every failure names the file, the line of the offending node and
/// its key path, because a scene file is edited by hand (STYLE: configuration is data,
/// validated on load with an error naming the key, the value and the allowed range).
class SceneReader {
 public:
  explicit SceneReader(std::string file) : file_(std::move(file)) {}

  [[noreturn]] void fail(const YAML::Node& node, const std::string& key, const std::string& reason) const {
    std::string where = file_;
    if (node.IsDefined() && !node.Mark().is_null()) where += ":" + std::to_string(node.Mark().line + 1);
    throw FormatError(where + ": " + key + ": " + reason);
  }

  /// A map whose keys are all in `allowed` (an unknown key is a typo), each given once.
  void requireMap(const YAML::Node& node, const std::string& key, const std::vector<std::string>& allowed) const {
    if (!node.IsMap()) fail(node, key, "expected a map with keys " + join(allowed) + ", got " + kindOf(node));
    std::set<std::string> seen;
    for (const auto& kv : node) {
      const std::string sub = kv.first.IsScalar() ? kv.first.Scalar() : "?";
      const std::string path = key.empty() ? sub : key + "." + sub;
      if (!kv.first.IsScalar()) fail(kv.first, key.empty() ? "(top level)" : key, "keys must be plain names");
      if (std::find(allowed.begin(), allowed.end(), sub) == allowed.end())
        fail(kv.first, path, "unknown key (allowed: " + join(allowed) + ")");
      if (!seen.insert(sub).second) fail(kv.first, path, "given twice");
    }
  }

  YAML::Node required(const YAML::Node& map, const std::string& prefix, const std::string& key) const {
    const YAML::Node node = map[key];
    if (!node.IsDefined() || node.IsNull()) fail(map, path(prefix, key), "required key is missing");
    return node;
  }

  double number(const YAML::Node& node, const std::string& key) const {
    // A quoted "1.5" is a string in YAML; accepting it would hide a wrong type.
    if (!node.IsScalar() || node.Tag() == "!") fail(node, key, "expected a number, got " + kindOf(node));
    std::string_view s = node.Scalar();
    if (!s.empty() && s.front() == '+') s.remove_prefix(1);
    double v = 0.0;
    const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
    if (s.empty() || r.ec != std::errc() || r.ptr != s.data() + s.size())
      fail(node, key, "expected a number, got \"" + node.Scalar() + "\"");
    if (!std::isfinite(v)) fail(node, key, "must be finite, got " + node.Scalar());
    return v;
  }

  double numberIn(const YAML::Node& node, const std::string& key, double lo, double hi, const char* unit) const {
    const double v = number(node, key);
    if (!(v >= lo && v <= hi))
      fail(node, key, num(v) + " is out of range; allowed: [" + num(lo) + ", " + num(hi) + "] " + unit);
    return v;
  }

  double positiveAtMost(const YAML::Node& node, const std::string& key, double hi, const char* unit) const {
    const double v = number(node, key);
    if (!(v > 0.0 && v <= hi)) fail(node, key, num(v) + " is out of range; allowed: (0, " + num(hi) + "] " + unit);
    return v;
  }

  std::uint64_t unsignedInteger(const YAML::Node& node, const std::string& key) const {
    if (!node.IsScalar() || node.Tag() == "!") fail(node, key, "expected a non-negative integer, got " + kindOf(node));
    const std::string& s = node.Scalar();
    std::uint64_t v = 0;
    const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
    if (s.empty() || r.ec != std::errc() || r.ptr != s.data() + s.size())
      fail(node, key, "expected a non-negative integer (0 .. 2^64-1), got \"" + s + "\"");
    return v;
  }

  std::string string(const YAML::Node& node, const std::string& key) const {
    if (!node.IsScalar()) fail(node, key, "expected a string, got " + kindOf(node));
    return node.Scalar();
  }

  bool boolean(const YAML::Node& node, const std::string& key) const {
    if (node.IsScalar() && node.Tag() != "!") {
      if (node.Scalar() == "true") return true;
      if (node.Scalar() == "false") return false;
    }
    fail(node, key, "expected true or false, got " + kindOf(node));
  }

  Vec3 vec3(const YAML::Node& node, const std::string& key) const {
    if (!node.IsSequence() || node.size() != 3) fail(node, key, "expected a sequence of 3 numbers [x, y, z], got " + kindOf(node));
    Vec3 v;
    for (std::size_t i = 0; i < 3; ++i) v[static_cast<int>(i)] = number(node[i], key + "[" + std::to_string(i) + "]");
    return v;
  }

  static std::string path(const std::string& prefix, const std::string& key) {
    return prefix.empty() ? key : prefix + "." + key;
  }

 public:
  static std::string kindOf(const YAML::Node& node) {
    if (!node.IsDefined() || node.IsNull()) return "nothing";
    if (node.IsSequence()) return "a sequence of " + std::to_string(node.size()) + " items";
    if (node.IsMap()) return "a map";
    if (node.Tag() == "!") return "the string \"" + node.Scalar() + "\"";
    return "\"" + node.Scalar() + "\"";
  }

  const std::string& file() const { return file_; }

 private:
  std::string file_;
};

bool validName(const std::string& s) {
  if (s.empty()) return false;
  return std::all_of(s.begin(), s.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' || c == '-';
  });
}

void readMeshSource(const SceneReader& rd, const YAML::Node& node, const std::string& yaml_path, MeshSource* out) {
  rd.requireMap(node, "mesh", {"obj", "generator", "seed", "parameters"});
  const bool has_obj = node["obj"].IsDefined(), has_gen = node["generator"].IsDefined();
  if (has_obj == has_gen) rd.fail(node, "mesh", "give exactly one of mesh.obj (OBJ files) or mesh.generator");
  if (has_obj) {
    for (const char* k : {"seed", "parameters"})
      if (node[k].IsDefined()) rd.fail(node[k], std::string("mesh.") + k, "only for generated scenes (mesh.generator)");
    const YAML::Node obj = node["obj"];
    std::vector<std::string> rel;
    if (obj.IsScalar()) {
      rel.push_back(rd.string(obj, "mesh.obj"));
    } else if (obj.IsSequence() && obj.size() > 0) {
      for (std::size_t i = 0; i < obj.size(); ++i) rel.push_back(rd.string(obj[i], "mesh.obj[" + std::to_string(i) + "]"));
    } else {
      rd.fail(obj, "mesh.obj", "expected an OBJ path or a non-empty list of them, got " + SceneReader::kindOf(obj));
    }
    // Paths are relative to the scene file, so a scene folder can be moved as a whole.
    const std::filesystem::path dir = std::filesystem::path(yaml_path).parent_path();
    for (const std::string& r : rel) {
      if (r.empty()) rd.fail(obj, "mesh.obj", "empty path");
      const std::filesystem::path p(r);
      out->obj_paths.push_back((p.is_absolute() ? p : dir / p).lexically_normal().string());
    }
    return;
  }
  const YAML::Node gen = node["generator"];
  out->generator = rd.string(gen, "mesh.generator");
  std::vector<std::string> names;
  const SceneGeneratorInfo* info = nullptr;
  for (const SceneGeneratorInfo& g : sceneGenerators()) {
    names.push_back(g.name);
    if (g.name == out->generator) info = &g;
  }
  if (!info) rd.fail(gen, "mesh.generator", "unknown generator \"" + out->generator + "\" (known: " + join(names) + ")");
  out->seed = rd.unsignedInteger(rd.required(node, "mesh", "seed"), "mesh.seed");
  const YAML::Node params = node["parameters"];
  if (!params.IsDefined()) return;
  std::vector<std::string> allowed;
  for (const GeneratorParameterSpec& p : info->parameters) allowed.push_back(p.name);
  if (allowed.empty() && params.IsMap() && params.size() > 0)
    rd.fail(params, "mesh.parameters", "generator \"" + info->name + "\" takes no parameters");
  rd.requireMap(params, "mesh.parameters", allowed);
  for (const GeneratorParameterSpec& p : info->parameters) {
    const YAML::Node v = params[p.name];
    if (!v.IsDefined()) continue;
    const std::string key = "mesh.parameters." + p.name;
    const double value = rd.numberIn(v, key, p.min_value, p.max_value, p.integer ? "(integer)" : "");
    if (p.integer && value != std::floor(value)) rd.fail(v, key, "must be an integer, got " + num(value));
    out->parameters[p.name] = value;
  }
}

}  // namespace

Scene parseSceneText(const std::string& text, const std::string& yaml_path) {
  SceneReader rd(yaml_path);
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw FormatError(yaml_path + ":" + std::to_string(e.mark.line + 1) + ":" + std::to_string(e.mark.column + 1) +
                      ": YAML syntax error: " + e.msg);
  }
  const std::vector<std::string> top = {"name",   "description", "mesh",       "box",         "caps",
                                        "start",  "resolution",  "camera",     "limits",      "time_budget",
                                        "collision_radius", "sealed", "planner_params"};
  if (!root.IsDefined() || root.IsNull()) throw FormatError(yaml_path + ": empty scene file (expected a map with keys " + join(top) + ")");
  rd.requireMap(root, "", top);

  Scene sc;
  sc.file = yaml_path;
  sc.name = rd.string(rd.required(root, "", "name"), "name");
  if (!validName(sc.name)) rd.fail(root["name"], "name", "\"" + sc.name + "\" must be non-empty and use only A-Z a-z 0-9 _ -");
  sc.description = rd.string(rd.required(root, "", "description"), "description");
  if (sc.description.empty() || sc.description.find('\n') != std::string::npos)
    rd.fail(root["description"], "description", "must be one non-empty line");

  readMeshSource(rd, rd.required(root, "", "mesh"), yaml_path, &sc.mesh);

  const YAML::Node box = rd.required(root, "", "box");
  rd.requireMap(box, "box", {"min", "max"});
  sc.box.min_W = rd.vec3(rd.required(box, "box", "min"), "box.min");
  sc.box.max_W = rd.vec3(rd.required(box, "box", "max"), "box.max");
  for (int a = 0; a < 3; ++a) {
    const std::string key = "box.max[" + std::to_string(a) + "]";
    if (!(sc.box.max_W[a] > sc.box.min_W[a]))
      rd.fail(box["max"][a], key, num(sc.box.max_W[a]) + " must be greater than box.min[" + std::to_string(a) + "] = " + num(sc.box.min_W[a]));
    if (sc.box.max_W[a] - sc.box.min_W[a] > 1000.0)
      rd.fail(box["max"][a], key, "box extent " + num(sc.box.max_W[a] - sc.box.min_W[a]) + " m exceeds 1000 m");
  }

  if (root["caps"].IsDefined()) {
    const YAML::Node caps = root["caps"];
    rd.requireMap(caps, "caps", {"floor", "ceiling"});
    CapPlanes c;
    c.z_floor_m = rd.numberIn(rd.required(caps, "caps", "floor"), "caps.floor", sc.box.min_W.z(), sc.box.max_W.z(), "m (box.min[2] .. box.max[2])");
    c.z_ceiling_m = rd.numberIn(rd.required(caps, "caps", "ceiling"), "caps.ceiling", sc.box.min_W.z(), sc.box.max_W.z(), "m (box.min[2] .. box.max[2])");
    if (!(c.z_ceiling_m > c.z_floor_m))
      rd.fail(caps["ceiling"], "caps.ceiling", num(c.z_ceiling_m) + " must be above caps.floor = " + num(c.z_floor_m));
    sc.caps = c;
  }

  const YAML::Node start = rd.required(root, "", "start");
  rd.requireMap(start, "start", {"x", "y", "z", "yaw"});
  const char* axes[3] = {"x", "y", "z"};
  for (int a = 0; a < 3; ++a) {
    const std::string key = std::string("start.") + axes[a];
    const YAML::Node v = rd.required(start, "start", axes[a]);
    sc.start.p_W[a] = rd.number(v, key);
    if (!(sc.start.p_W[a] > sc.box.min_W[a] && sc.start.p_W[a] < sc.box.max_W[a]))
      rd.fail(v, key, num(sc.start.p_W[a]) + " is outside the box; allowed: (" + num(sc.box.min_W[a]) + ", " + num(sc.box.max_W[a]) + ") m");
  }
  if (start["yaw"].IsDefined()) sc.start.yaw_rad = rd.numberIn(start["yaw"], "start.yaw", -kPi, kPi, "rad");

  const YAML::Node res = rd.required(root, "", "resolution");
  sc.resolution_m = rd.number(res, "resolution");
  // DESIGN §8: 0.1 m, 0.2 m for the large scenes; other sizes are not part of the benchmark.
  if (std::fabs(sc.resolution_m - 0.1) > 1e-9 && std::fabs(sc.resolution_m - 0.2) > 1e-9)
    rd.fail(res, "resolution", num(sc.resolution_m) + " m is not allowed; allowed: 0.1 or 0.2 (m)");
  sc.resolution_m = std::fabs(sc.resolution_m - 0.1) <= 1e-9 ? 0.1 : 0.2;

  const YAML::Node cam = rd.required(root, "", "camera");
  const std::string cam_name = rd.string(cam, "camera");
  if (cam_name == "flybo") sc.camera = CameraPreset::kFlybo;
  else if (cam_name == "flybo_wide") sc.camera = CameraPreset::kFlyboWide;
  else rd.fail(cam, "camera", "unknown preset \"" + cam_name + "\" (allowed: flybo, flybo_wide)");

  if (root["limits"].IsDefined()) {
    const YAML::Node lim = root["limits"];
    rd.requireMap(lim, "limits", {"v_max", "a_max", "yaw_rate"});
    if (lim["v_max"].IsDefined()) sc.limits.v_max_mps = rd.positiveAtMost(lim["v_max"], "limits.v_max", 20.0, "m/s");
    if (lim["a_max"].IsDefined()) sc.limits.a_max_mps2 = rd.positiveAtMost(lim["a_max"], "limits.a_max", 50.0, "m/s^2");
    if (lim["yaw_rate"].IsDefined()) sc.limits.yaw_rate_max_radps = rd.positiveAtMost(lim["yaw_rate"], "limits.yaw_rate", 2.0 * kPi, "rad/s");
  }
  if (root["time_budget"].IsDefined()) sc.time_budget_s = rd.positiveAtMost(root["time_budget"], "time_budget", 86400.0, "s");
  if (root["collision_radius"].IsDefined())
    sc.collision_radius_m = rd.numberIn(root["collision_radius"], "collision_radius", 0.05, 2.0, "m");
  if (root["sealed"].IsDefined()) sc.sealed = rd.boolean(root["sealed"], "sealed");
  if (const YAML::Node pp = root["planner_params"]; pp.IsDefined()) {
    if (!pp.IsMap()) rd.fail(pp, "planner_params", "expected a map of planner name to its settings, got " + SceneReader::kindOf(pp));
    for (const auto& planner : pp) {
      const std::string name = rd.string(planner.first, "planner_params");
      const std::string key = "planner_params." + name;
      if (!validName(name)) rd.fail(planner.first, key, "a planner name uses only A-Z a-z 0-9 _ -");
      if (sc.planner_params.count(name)) rd.fail(planner.first, key, "given twice");
      if (!planner.second.IsMap()) rd.fail(planner.second, key, "expected a map of settings, got " + SceneReader::kindOf(planner.second));
      std::map<std::string, std::string>& out = sc.planner_params[name];
      for (const auto& kv : planner.second) {
        const std::string k = rd.string(kv.first, key);
        if (!kv.second.IsScalar()) rd.fail(kv.second, key + "." + k, "expected a scalar setting, got " + SceneReader::kindOf(kv.second));
        if (!out.emplace(k, kv.second.Scalar()).second) rd.fail(kv.first, key + "." + k, "given twice");
      }
    }
  }

  if (sc.mesh.isGenerated()) {
    // The generator closes its mesh with its own box; a different box in the file would
    // leave explorable space outside the walls or walls outside the map.
    const SceneGeneratorInfo& g = sceneGenerator(sc.mesh.generator);
    if ((sc.box.min_W - g.box.min_W).cwiseAbs().maxCoeff() > 1e-3 || (sc.box.max_W - g.box.max_W).cwiseAbs().maxCoeff() > 1e-3) {
      std::ostringstream os;
      os << "generator \"" << g.name << "\" builds the box min [" << g.box.min_W.transpose() << "] max ["
         << g.box.max_W.transpose() << "] (DESIGN §8); the file says min [" << sc.box.min_W.transpose() << "] max ["
         << sc.box.max_W.transpose() << "]";
      rd.fail(box, "box", os.str());
    }
    if (sc.caps) rd.fail(root["caps"], "caps", "generated scenes are closed by their box; caps are for OBJ meshes");
  }
  return sc;
}

namespace {

Scene parseScene(const std::string& yaml_path) {
  std::ifstream in(yaml_path, std::ios::binary);
  if (!in) throw FormatError(yaml_path + ": cannot open the scene file for reading (missing or unreadable)");
  // A scene file is a page of settings: its size is checked before it is read.
  std::error_code ec;
  const std::uintmax_t size = std::filesystem::file_size(yaml_path, ec);
  if (!ec && size > kMaxSettingsFileBytes)
    throw FormatError(yaml_path + ": the scene file is " + std::to_string(size) + " bytes; scene files are at most " +
                      std::to_string(kMaxSettingsFileBytes) + " bytes (meshes go in OBJ files)");
  std::stringstream text;
  text << in.rdbuf();
  return parseSceneText(text.str(), yaml_path);
}

}  // namespace

const char* cameraPresetName(CameraPreset preset) {
  return preset == CameraPreset::kFlyboWide ? "flybo_wide" : "flybo";
}

CameraConfig cameraConfigOf(CameraPreset preset) {
  return preset == CameraPreset::kFlyboWide ? CameraConfig::flyboWide() : CameraConfig::flybo();
}

TriangleMesh buildSceneMesh(const Scene& scene) {
  TriangleMesh mesh;
  if (scene.mesh.isGenerated()) {
    mesh = generateScene(scene.mesh.generator, scene.mesh.parameters, scene.mesh.seed).mesh;
  } else {
    for (const std::string& path : scene.mesh.obj_paths) mesh.append(loadObj(path));
  }
  if (scene.caps) {
    // Shared scene README: the real meshes have no floor or ceiling of their own; two planes
    // over the box close them. Floor faces up, ceiling faces down (seen from the inside).
    const Vec3 lo = scene.box.min_W, hi = scene.box.max_W;
    const Vec3 ex(hi.x() - lo.x(), 0, 0), ey(0, hi.y() - lo.y(), 0);
    mesh.addQuad(Vec3(lo.x(), lo.y(), scene.caps->z_floor_m), ex, ey);
    mesh.addQuad(Vec3(lo.x(), lo.y(), scene.caps->z_ceiling_m), ey, ex);
  }
  return mesh;
}

Scene loadScene(const std::string& yaml_path, TriangleMesh* mesh_out) {
  Scene scene = parseScene(yaml_path);
  TriangleMesh mesh;
  try {
    mesh = buildSceneMesh(scene);
  } catch (const InvalidArgument& e) {
    // Only a generator throws this (a constraint beyond the ranges checked above, such as an
    // odd maze size); it is still an error of the file, so it names the file and the key.
    throw FormatError(yaml_path + ": mesh.parameters: " + e.what());
  } catch (const FormatError& e) {
    // An OBJ error names the OBJ file and line; say which scene file asked for it too.
    throw FormatError(yaml_path + ": mesh.obj: " + e.what());
  }
  // The start must be flyable: in free space and at least the mav radius from any surface
  // (the shared README asks every loader for this check).
  const StartCheck start = checkStart(mesh, scene.box, scene.start.p_W, scene.collision_radius_m);
  if (!start.problem.empty()) throw FormatError(yaml_path + ": start: " + start.problem);
  if (mesh_out) *mesh_out = std::move(mesh);
  return scene;
}

std::vector<std::string> builtinSceneNames() {
  std::vector<std::string> names;
  for (const SceneGeneratorInfo& g : sceneGenerators()) names.push_back(g.name);
  for (const char* real : {"aws_small_warehouse", "aws_bookstore", "aws_hospital_1f", "powerplant_gazebo"})
    names.emplace_back(real);
  names.emplace_back("test_room");  // the suite's small room (tests/test_exploration_run.cpp)
  names.emplace_back("two_storey");  // the suite's two-storey building (tests/test_exploration_run.cpp)
  return names;
}

Scene builtinScene(const std::string& name_or_path, const std::string& scene_dir, TriangleMesh* mesh_out) {
  const bool is_path = name_or_path.find('/') != std::string::npos ||
                       (name_or_path.size() > 5 && name_or_path.compare(name_or_path.size() - 5, 5, ".yaml") == 0);
  if (is_path) return loadScene(name_or_path, mesh_out);
  const std::vector<std::string> names = builtinSceneNames();
  if (std::find(names.begin(), names.end(), name_or_path) == names.end())
    throw InvalidArgument("unknown scene \"" + name_or_path + "\" (known: " + join(names) + "; or give a path to a .yaml file)");
  const std::string path = (std::filesystem::path(scene_dir) / (name_or_path + ".yaml")).string();
  Scene scene = loadScene(path, mesh_out);
  if (scene.name != name_or_path)
    throw FormatError(path + ": name: \"" + scene.name + "\" differs from the file's built-in name \"" + name_or_path + "\"");
  return scene;
}

}  // namespace voxplore::sim
