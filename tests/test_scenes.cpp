// Scenes: OBJ loading, scene files, procedural FLYBO scenes and their geometric checks.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <random>
#include <string>
#include <vector>

#include "sim/world/obj_loader.hpp"
#include "sim/world/scene.hpp"
#include "sim/world/scene_checks.hpp"
#include "sim/world/scene_generators.hpp"
#include "voxplore/core/error.hpp"

#ifndef VOXPLORE_SCENE_DIR
#error "compile with -DVOXPLORE_SCENE_DIR=\"<repository>/scenes\" (the folder holding the scene files)"
#endif

using namespace voxplore;
using namespace voxplore::sim;

namespace {

const std::string kSceneDir = VOXPLORE_SCENE_DIR;

std::string tempPath(const std::string& name) { return ::testing::TempDir() + "voxplore_scenes_" + name; }

std::string writeFile(const std::string& name, const std::string& text) {
  const std::string path = tempPath(name);
  std::ofstream out(path, std::ios::binary);
  out << text;
  return path;
}

bool contains(const std::string& haystack, const std::string& needle) {
  return haystack.find(needle) != std::string::npos;
}

template <typename Error, typename F>
std::string errorOf(F&& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  } catch (const std::exception& e) {
    ADD_FAILURE() << "wrong exception type: " << e.what();
    return {};
  }
  ADD_FAILURE() << "no exception thrown";
  return {};
}

const char* kCubeObj =
    "# unit cube, outward quads, every corner form of the OBJ specification\n"
    "o cube\n"
    "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\nv 1 0 1\nv 1 1 1\nv 0 1 1\n"
    "vt 0 0\nvt 1 0\nvt 1 1\nvn 0 0 1\n"
    "usemtl grey\ns off\n"
    "f 1 4 3 2\n"
    "f 5/1 6/2 7/3 8/1\n"
    "f 1//1 2//1 6//1 5//1\n"
    "f 2/1/1 3/2/1 7/3/1 6/1/1\n"
    "f 3 4 8 7\n"
    "f 4 1 5 8\n";

/// Closed axis-aligned box, as a mesh with inward (room) or outward (solid) faces.
TriangleMesh boxMesh(const Vec3& lo, const Vec3& hi, bool inward) {
  TriangleMesh m;
  m.addBox(lo, hi, inward);
  return m;
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// OBJ loader

TEST(ObjLoader, CubeOfQuadsGivesTwelveOutwardTriangles) {
  ObjStats st;
  const TriangleMesh m = loadObj(writeFile("cube.obj", kCubeObj), &st);
  EXPECT_EQ(m.vertices.size(), 8u);
  ASSERT_EQ(m.numTriangles(), 12u);
  EXPECT_EQ(st.faces, 6u);
  EXPECT_EQ(st.triangles, 12u);
  EXPECT_EQ(st.degenerate_dropped, 0u);
  EXPECT_EQ(st.ignored_statements, 7u);  // o, 3 vt, vn, usemtl, s
  EXPECT_NO_THROW(m.validate());
  Vec3 lo, hi;
  m.bounds(&lo, &hi);
  EXPECT_EQ(lo, Vec3(0, 0, 0));
  EXPECT_EQ(hi, Vec3(1, 1, 1));
  // Every triangle faces away from the centre: the winding survived fan triangulation.
  for (const auto& t : m.triangles) {
    const Vec3 a = m.vertices[t[0]].cast<double>(), b = m.vertices[t[1]].cast<double>(),
               c = m.vertices[t[2]].cast<double>();
    EXPECT_GT((b - a).cross(c - a).dot((a + b + c) / 3.0 - Vec3(0.5, 0.5, 0.5)), 0.0);
  }
}

TEST(ObjLoader, NegativeIndicesPolygonsAndDegenerateTriangles) {
  const std::string path = writeFile("neg.obj",
                                     "v 0 0 0\nv 2 0 0\nv 2 2 0\nv 0 2 0\n"
                                     "f -4 -3 -2 -1\n"               // quad by relative indices
                                     "v 5 0 0\nv 6 0 0\nv 6.5 1 0\nv 5.5 2 0\nv 4.5 1 0\n"
                                     "f -5 -4 -3 -2 -1\r\n"          // pentagon, CRLF line end
                                     "v 9 0 0\nv 9 0 0\nv 10 1 0\n"
                                     "f 10 11 12\n"                  // repeated corner: zero area
                                     "f 1 2 \\\n 3\n");              // continued line
  ObjStats st;
  const TriangleMesh m = loadObj(path, &st);
  EXPECT_EQ(st.faces, 4u);
  EXPECT_EQ(st.degenerate_dropped, 1u);
  ASSERT_EQ(m.numTriangles(), 2u + 3u + 1u);
  EXPECT_EQ(m.triangles[0], (std::array<std::uint32_t, 3>{0, 1, 2}));
  EXPECT_EQ(m.triangles[1], (std::array<std::uint32_t, 3>{0, 2, 3}));
  EXPECT_EQ(m.triangles[2], (std::array<std::uint32_t, 3>{4, 5, 6}));
  EXPECT_EQ(m.triangles[4], (std::array<std::uint32_t, 3>{4, 7, 8}));
  EXPECT_EQ(m.triangles[5], (std::array<std::uint32_t, 3>{0, 1, 2}));
  EXPECT_NO_THROW(m.validate());
}

TEST(ObjLoader, MalformedInputNamesFileLineAndReason) {
  const std::string bad_number = writeFile("bad_number.obj", "v 0 0 0\nv 1 0 0\nv 1 1,5 0\nf 1 2 3\n");
  std::string msg = errorOf<FormatError>([&] { loadObj(bad_number); });
  EXPECT_TRUE(contains(msg, bad_number + ":3:")) << msg;
  EXPECT_TRUE(contains(msg, "bad number \"1,5\"")) << msg;

  const std::string out_of_range = writeFile("range.obj", "v 0 0 0\nv 1 0 0\nv 1 1 0\n# faces\nf 1 2 4\n");
  msg = errorOf<FormatError>([&] { loadObj(out_of_range); });
  EXPECT_TRUE(contains(msg, out_of_range + ":5:")) << msg;
  EXPECT_TRUE(contains(msg, "out of range")) << msg;

  const std::string negative = writeFile("negative.obj", "v 0 0 0\nv 1 0 0\nf -1 -2 -3\n");
  msg = errorOf<FormatError>([&] { loadObj(negative); });
  EXPECT_TRUE(contains(msg, negative + ":3:")) << msg;
  EXPECT_TRUE(contains(msg, "out of range")) << msg;

  const std::string zero = writeFile("zero.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n");
  msg = errorOf<FormatError>([&] { loadObj(zero); });
  EXPECT_TRUE(contains(msg, zero + ":4:")) << msg;

  const std::string bad_index = writeFile("bad_index.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 x3\n");
  msg = errorOf<FormatError>([&] { loadObj(bad_index); });
  EXPECT_TRUE(contains(msg, bad_index + ":4:")) << msg;
  EXPECT_TRUE(contains(msg, "bad number")) << msg;

  const std::string two_corners = writeFile("two.obj", "v 0 0 0\nv 1 0 0\nf 1 2\n");
  msg = errorOf<FormatError>([&] { loadObj(two_corners); });
  EXPECT_TRUE(contains(msg, two_corners + ":3:")) << msg;

  const std::string no_faces = writeFile("nofaces.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\n");
  msg = errorOf<FormatError>([&] { loadObj(no_faces); });
  EXPECT_TRUE(contains(msg, no_faces)) << msg;
  EXPECT_TRUE(contains(msg, "no faces")) << msg;

  const std::string missing = tempPath("does_not_exist.obj");
  std::remove(missing.c_str());
  msg = errorOf<FormatError>([&] { loadObj(missing); });
  EXPECT_TRUE(contains(msg, missing)) << msg;
  EXPECT_TRUE(contains(msg, "cannot open")) << msg;
}

// ---------------------------------------------------------------------------------------------
// Scene files

namespace {

/// A valid scene file (the maze), one line per key so that tests can break one of them.
std::string mazeYaml() {
  return "name: test_maze\n"
         "description: \"a maze for the loader tests\"\n"
         "mesh:\n"
         "  generator: maze\n"
         "  seed: 3\n"
         "  parameters: {cells: 7, loops: 2}\n"
         "box:\n"
         "  min: [-10.1, -10.1, 0.0]\n"
         "  max: [10.1, 10.1, 2.5]\n"
         "start: {x: 0.0, y: 0.0, z: 1.2, yaw: 0.5}\n"
         "resolution: 0.1\n"
         "camera: flybo\n";
}

std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const std::size_t at = text.find(from);
  if (at == std::string::npos) ADD_FAILURE() << "test setup: \"" << from << "\" not in the scene text";
  else text.replace(at, from.size(), to);
  return text;
}

/// Loads `text` as a scene file and returns the FormatError message (empty + failure if none).
std::string sceneError(const std::string& name, const std::string& text) {
  const std::string path = writeFile(name + ".yaml", text);
  const std::string msg = errorOf<FormatError>([&] { loadScene(path); });
  EXPECT_TRUE(contains(msg, path)) << "the message must name the file: " << msg;
  return msg;
}

}  // namespace

TEST(SceneFile, ValidFileLoadsWithDefaults) {
  TriangleMesh mesh;
  const Scene sc = loadScene(writeFile("valid.yaml", mazeYaml()), &mesh);
  EXPECT_EQ(sc.name, "test_maze");
  EXPECT_EQ(sc.description, "a maze for the loader tests");
  EXPECT_TRUE(sc.mesh.isGenerated());
  EXPECT_EQ(sc.mesh.generator, "maze");
  EXPECT_EQ(sc.mesh.seed, 3u);
  EXPECT_EQ(sc.mesh.parameters.at("cells"), 7.0);
  EXPECT_EQ(sc.box.min_W, Vec3(-10.1, -10.1, 0.0));
  EXPECT_EQ(sc.box.max_W, Vec3(10.1, 10.1, 2.5));
  EXPECT_EQ(sc.start.p_W, Vec3(0.0, 0.0, 1.2));
  EXPECT_EQ(sc.start.yaw_rad, 0.5);
  EXPECT_EQ(sc.resolution_m, 0.1);
  EXPECT_EQ(sc.camera, CameraPreset::kFlybo);
  EXPECT_EQ(sc.cameraConfig().fovHorizontalRad(), CameraConfig::flybo().fovHorizontalRad());
  EXPECT_EQ(sc.limits.v_max_mps, 1.5);  // DESIGN §8 defaults when `limits` is absent
  EXPECT_EQ(sc.limits.a_max_mps2, 2.5);
  EXPECT_DOUBLE_EQ(sc.limits.yaw_rate_max_radps, M_PI / 2.0);
  EXPECT_EQ(sc.time_budget_s, 1860.0);  // 31 min
  EXPECT_EQ(sc.collision_radius_m, 0.3);
  EXPECT_FALSE(sc.caps.has_value());
  // The mesh handed back is the generator's for these parameters and seed.
  const GeneratedScene g = generateScene("maze", {{"cells", 7}, {"loops", 2}}, 3);
  EXPECT_EQ(mesh.vertices, g.mesh.vertices);
  EXPECT_EQ(mesh.triangles, g.mesh.triangles);
}

TEST(SceneFile, WideCameraLimitsAndBudget) {
  std::string text = replaced(mazeYaml(), "camera: flybo\n",
                              "camera: flybo_wide\nlimits: {v_max: 1.0, yaw_rate: 1.0}\ntime_budget: 600\n");
  const Scene sc = loadScene(writeFile("wide.yaml", text));
  EXPECT_EQ(sc.camera, CameraPreset::kFlyboWide);
  EXPECT_EQ(sc.cameraConfig().d_max_m, CameraConfig::flyboWide().d_max_m);
  EXPECT_EQ(sc.limits.v_max_mps, 1.0);
  EXPECT_EQ(sc.limits.a_max_mps2, 2.5);
  EXPECT_EQ(sc.limits.yaw_rate_max_radps, 1.0);
  EXPECT_EQ(sc.time_budget_s, 600.0);
}

// A scene may carry the benchmark's settings of some planners (ExplorationRun applies them).
TEST(SceneFile, PlannerSettingsPerPlannerAndTheirErrors) {
  const Scene sc = loadScene(writeFile("planner_params.yaml", mazeYaml() +
                                           "planner_params:\n  aep: {gain_zero: 5, frontier_gain: 3}\n"
                                           "  nbvp: {gain_range_m: 2.5}\n"));
  ASSERT_EQ(sc.planner_params.size(), 2u);
  EXPECT_EQ(sc.planner_params.at("aep").at("gain_zero"), "5");
  EXPECT_EQ(sc.planner_params.at("aep").at("frontier_gain"), "3");
  EXPECT_EQ(sc.planner_params.at("nbvp").at("gain_range_m"), "2.5");
  EXPECT_TRUE(loadScene(writeFile("no_planner_params.yaml", mazeYaml())).planner_params.empty());

  std::string msg = sceneError("pp_seq", mazeYaml() + "planner_params: [aep]\n");
  EXPECT_TRUE(contains(msg, "planner_params: expected a map of planner name to its settings")) << msg;
  msg = sceneError("pp_value", mazeYaml() + "planner_params:\n  aep: 5\n");
  EXPECT_TRUE(contains(msg, "planner_params.aep: expected a map of settings")) << msg;
  msg = sceneError("pp_nested", mazeYaml() + "planner_params:\n  aep: {gain_zero: [1, 2]}\n");
  EXPECT_TRUE(contains(msg, "planner_params.aep.gain_zero: expected a scalar setting")) << msg;
  msg = sceneError("pp_name", mazeYaml() + "planner_params:\n  \"a ep\": {gain_zero: 1}\n");
  EXPECT_TRUE(contains(msg, "planner_params.a ep: a planner name uses only")) << msg;
}

TEST(SceneFile, SyntaxErrorNamesFileAndLine) {
  const std::string msg = sceneError("syntax", replaced(mazeYaml(), "  max: [10.1, 10.1, 2.5]\n", "  max: [10.1, 10.1, 2.5\n"));
  EXPECT_TRUE(contains(msg, "YAML syntax error")) << msg;
}

TEST(SceneFile, MissingRequiredKey) {
  std::string msg = sceneError("missing", replaced(mazeYaml(), "resolution: 0.1\n", ""));
  EXPECT_TRUE(contains(msg, "resolution: required key is missing")) << msg;
  msg = sceneError("missing_seed", replaced(mazeYaml(), "  seed: 3\n", ""));
  EXPECT_TRUE(contains(msg, "mesh.seed: required key is missing")) << msg;
  msg = sceneError("missing_z", replaced(mazeYaml(), " z: 1.2,", ""));
  EXPECT_TRUE(contains(msg, "start.z: required key is missing")) << msg;
}

TEST(SceneFile, WrongType) {
  std::string msg = sceneError("type_word", replaced(mazeYaml(), "resolution: 0.1", "resolution: fine"));
  EXPECT_TRUE(contains(msg, "resolution: expected a number, got \"fine\"")) << msg;
  msg = sceneError("type_quoted", replaced(mazeYaml(), "resolution: 0.1", "resolution: \"0.1\""));
  EXPECT_TRUE(contains(msg, "resolution: expected a number")) << msg;
  msg = sceneError("type_seq", replaced(mazeYaml(), "  min: [-10.1, -10.1, 0.0]", "  min: [-10.1, -10.1]"));
  EXPECT_TRUE(contains(msg, "box.min: expected a sequence of 3 numbers")) << msg;
  msg = sceneError("type_elem", replaced(mazeYaml(), "  max: [10.1, 10.1, 2.5]", "  max: [10.1, ten, 2.5]"));
  EXPECT_TRUE(contains(msg, "box.max[1]: expected a number")) << msg;
  msg = sceneError("type_seed", replaced(mazeYaml(), "seed: 3", "seed: -3"));
  EXPECT_TRUE(contains(msg, "mesh.seed: expected a non-negative integer")) << msg;
  msg = sceneError("type_map", replaced(mazeYaml(), "start: {x: 0.0, y: 0.0, z: 1.2, yaw: 0.5}", "start: [0, 0, 1.2]"));
  EXPECT_TRUE(contains(msg, "start: expected a map")) << msg;
}

TEST(SceneFile, OutOfRangeValues) {
  std::string msg = sceneError("res0", replaced(mazeYaml(), "resolution: 0.1", "resolution: 0"));
  EXPECT_TRUE(contains(msg, "resolution: 0 m is not allowed; allowed: 0.1 or 0.2")) << msg;
  msg = sceneError("boxmax", replaced(mazeYaml(), "  max: [10.1, 10.1, 2.5]", "  max: [10.1, 10.1, -1.0]"));
  EXPECT_TRUE(contains(msg, "box.max[2]: -1 must be greater than box.min[2] = 0")) << msg;
  msg = sceneError("startout", replaced(mazeYaml(), "x: 0.0,", "x: 11.0,"));
  EXPECT_TRUE(contains(msg, "start.x: 11 is outside the box")) << msg;
  msg = sceneError("yaw", replaced(mazeYaml(), "yaw: 0.5", "yaw: 4.0"));
  EXPECT_TRUE(contains(msg, "start.yaw: 4 is out of range")) << msg;
  msg = sceneError("cells", replaced(mazeYaml(), "cells: 7", "cells: 41"));
  EXPECT_TRUE(contains(msg, "mesh.parameters.cells: 41 is out of range; allowed: [5, 15]")) << msg;
  msg = sceneError("cells_even", replaced(mazeYaml(), "cells: 7", "cells: 8"));
  EXPECT_TRUE(contains(msg, "mesh.parameters")) << msg;
  EXPECT_TRUE(contains(msg, "must be odd")) << msg;
  msg = sceneError("vmax", replaced(mazeYaml(), "camera: flybo\n", "camera: flybo\nlimits: {v_max: 0}\n"));
  EXPECT_TRUE(contains(msg, "limits.v_max: 0 is out of range")) << msg;
  msg = sceneError("camera", replaced(mazeYaml(), "camera: flybo", "camera: kinect"));
  EXPECT_TRUE(contains(msg, "camera: unknown preset \"kinect\" (allowed: flybo, flybo_wide)")) << msg;
  msg = sceneError("generator", replaced(mazeYaml(), "generator: maze", "generator: mase"));
  EXPECT_TRUE(contains(msg, "mesh.generator: unknown generator \"mase\"")) << msg;
  // A generated scene's box is the generator's (DESIGN §8): another box would not be closed.
  msg = sceneError("genbox", replaced(mazeYaml(), "  max: [10.1, 10.1, 2.5]", "  max: [10.1, 10.1, 3.0]"));
  EXPECT_TRUE(contains(msg, "box: generator \"maze\" builds the box")) << msg;
}

TEST(SceneFile, UnknownKeysAreErrors) {
  std::string msg = sceneError("typo_top", replaced(mazeYaml(), "resolution: 0.1", "resolutoin: 0.1\nresolution: 0.1"));
  EXPECT_TRUE(contains(msg, "resolutoin: unknown key (allowed: name, description, mesh")) << msg;
  msg = sceneError("typo_start", replaced(mazeYaml(), "yaw: 0.5", "yaww: 0.5"));
  EXPECT_TRUE(contains(msg, "start.yaww: unknown key (allowed: x, y, z, yaw)")) << msg;
  msg = sceneError("typo_param", replaced(mazeYaml(), "loops: 2", "loop: 2"));
  EXPECT_TRUE(contains(msg, "mesh.parameters.loop: unknown key (allowed: cells, loops)")) << msg;
}

TEST(SceneFile, StartMustBeClearOfGeometry) {
  // Inside the outer wall of the maze (it spans x in [-10.1, -9.9]).
  std::string msg = sceneError("in_wall", replaced(mazeYaml(), "x: 0.0,", "x: -10.0,"));
  EXPECT_TRUE(contains(msg, "start: start (-10, 0, 1.2)")) << msg;
  // 0.2 m above the floor: free, but closer than the 0.3 m mav radius.
  msg = sceneError("low", replaced(mazeYaml(), "z: 1.2", "z: 0.2"));
  EXPECT_TRUE(contains(msg, "closer than collision_radius 0.3 m")) << msg;
}

TEST(SceneFile, ObjMeshesRelativeToTheFileWithCaps) {
  // Four walls of a 4 × 3 m room, no floor or ceiling: sealed only with caps.
  TriangleMesh walls;
  walls.addQuad(Vec3(0, 0, -1), Vec3(0, 0, 4), Vec3(4, 0, 0));  // y = 0, facing +y
  walls.addQuad(Vec3(0, 3, -1), Vec3(4, 0, 0), Vec3(0, 0, 4));  // y = 3, facing -y
  walls.addQuad(Vec3(0, 0, -1), Vec3(0, 3, 0), Vec3(0, 0, 4));  // x = 0, facing +x
  walls.addQuad(Vec3(4, 0, -1), Vec3(0, 0, 4), Vec3(0, 3, 0));  // x = 4, facing -x
  std::string obj;
  for (const Vec3f& v : walls.vertices) obj += "v " + std::to_string(v.x()) + " " + std::to_string(v.y()) + " " + std::to_string(v.z()) + "\n";
  for (const auto& t : walls.triangles)
    obj += "f " + std::to_string(t[0] + 1) + " " + std::to_string(t[1] + 1) + " " + std::to_string(t[2] + 1) + "\n";
  writeFile("walls.obj", obj);
  const std::string base =
      "name: walls\ndescription: four walls\nmesh: {obj: [voxplore_scenes_walls.obj]}\n"
      "box: {min: [0, 0, 0], max: [4, 3, 2.6]}\nstart: {x: 2, y: 1.5, z: 1.2}\nresolution: 0.2\ncamera: flybo\n";
  TriangleMesh open_mesh, capped_mesh;
  const Scene open = loadScene(writeFile("walls_open.yaml", base), &open_mesh);
  const Scene capped = loadScene(writeFile("walls_capped.yaml", base + "caps: {floor: 0.0, ceiling: 2.6}\n"), &capped_mesh);
  EXPECT_EQ(open.mesh.obj_paths, std::vector<std::string>{tempPath("walls.obj")});
  EXPECT_EQ(open_mesh.numTriangles(), 8u);
  EXPECT_EQ(capped_mesh.numTriangles(), 12u);
  ASSERT_TRUE(capped.caps.has_value());
  EXPECT_EQ(capped.caps->z_ceiling_m, 2.6);
  EXPECT_FALSE(checkScene(open, open_mesh).sealed);
  const SceneReport r = checkScene(capped, capped_mesh);
  EXPECT_TRUE(r.sealed);
  // Caps on the box faces: every voxel of the 20 × 15 × 13 grid except the wall layers.
  EXPECT_NEAR(r.reachable_volume_m3, 18 * 13 * 11 * 0.008, 1e-9);
  EXPECT_NEAR(r.start_clearance_m, 1.2, 1e-6);

  // OBJ errors propagate with the OBJ file's name.
  const std::string msg =
      sceneError("walls_missing", replaced(base, "voxplore_scenes_walls.obj", "voxplore_scenes_nothing.obj"));
  EXPECT_TRUE(contains(msg, "voxplore_scenes_nothing.obj")) << msg;
  EXPECT_TRUE(contains(sceneError("walls_caps", base + "caps: {floor: 0.0, ceiling: 3.0}\n"), "caps.ceiling: 3 is out of range"));
}

TEST(SceneRegistry, NamesAndLookup) {
  const std::vector<std::string> names = builtinSceneNames();
  ASSERT_EQ(names.size(), 17u);
  EXPECT_EQ(names.front(), "maze");
  EXPECT_EQ(names[10], "powerplant");
  EXPECT_EQ(names[14], "powerplant_gazebo");
  EXPECT_EQ(names[15], "test_room");
  EXPECT_EQ(names.back(), "two_storey");
  EXPECT_EQ(builtinScene("test_room", kSceneDir).time_budget_s, 60.0);
  EXPECT_EQ(builtinScene("two_storey", kSceneDir).time_budget_s, 600.0);
  const std::string msg = errorOf<InvalidArgument>([] { builtinScene("mazee", kSceneDir); });
  EXPECT_TRUE(contains(msg, "unknown scene \"mazee\"")) << msg;
  EXPECT_TRUE(contains(msg, "maze, offices_a")) << msg;
  EXPECT_TRUE(contains(msg, "powerplant_gazebo")) << msg;
  // A full path is taken as a file.
  EXPECT_EQ(builtinScene(kSceneDir + "/maze.yaml", "/nonexistent").name, "maze");
  EXPECT_EQ(builtinScene("maze", kSceneDir).name, "maze");
}

// ---------------------------------------------------------------------------------------------
// Geometric checks

TEST(SceneChecks, TriangleBoxOverlapSeparatingAxes) {
  const Vec3 c(0, 0, 0), h(1, 1, 1);
  EXPECT_TRUE(triangleOverlapsBox(c, h, Vec3(-5, -5, 0), Vec3(5, -5, 0), Vec3(0, 5, 0)));    // cuts through
  EXPECT_TRUE(triangleOverlapsBox(c, h, Vec3(1, -3, -3), Vec3(1, 3, -3), Vec3(1, 0, 3)));    // touches a face
  EXPECT_FALSE(triangleOverlapsBox(c, h, Vec3(1.01, -3, -3), Vec3(1.01, 3, -3), Vec3(1.01, 0, 3)));
  EXPECT_FALSE(triangleOverlapsBox(c, h, Vec3(-5, -5, 2), Vec3(5, -5, 2), Vec3(0, 5, 2)));   // above
  // Bounds and plane overlap the box; only the edge × z axis separates it (corner cut).
  EXPECT_FALSE(triangleOverlapsBox(c, h, Vec3(2, 0.9, 0), Vec3(0.9, 2, 0), Vec3(2, 2, 0)));
  EXPECT_TRUE(triangleOverlapsBox(c, h, Vec3(2, 0.0, 0), Vec3(0.0, 2, 0), Vec3(2, 2, 0)));
  // Slanted plane missing the box corner: separated by the triangle normal.
  EXPECT_FALSE(triangleOverlapsBox(c, h, Vec3(3.2, 0, 0), Vec3(0, 3.2, 0), Vec3(0, 0, 3.2)));
  EXPECT_TRUE(triangleOverlapsBox(c, h, Vec3(2.9, 0, 0), Vec3(0, 2.9, 0), Vec3(0, 0, 2.9)));

  // Agreement with point sampling: a sampled triangle point inside the box implies overlap;
  // a clear miss of every sample by more than the sampling step implies no overlap.
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  int overlaps = 0, misses = 0;
  for (int n = 0; n < 2000; ++n) {
    const Vec3 a(u(rng), u(rng), u(rng)), b(u(rng), u(rng), u(rng)), d(u(rng), u(rng), u(rng));
    const bool sat = triangleOverlapsBox(c, h, a, b, d);
    double min_out = 1e9;
    bool inside = false;
    for (int i = 0; i <= 40; ++i)
      for (int j = 0; i + j <= 40; ++j) {
        const Vec3 p = a + (b - a) * (i / 40.0) + (d - a) * (j / 40.0);
        const Vec3 out = (p.cwiseAbs() - h).cwiseMax(0.0);
        inside = inside || out.maxCoeff() == 0.0;
        min_out = std::min(min_out, out.norm());
      }
    if (inside) {
      EXPECT_TRUE(sat);
    }
    const double step = std::max({(b - a).norm(), (d - a).norm(), (d - b).norm()}) / 40.0;
    if (min_out > step) {
      EXPECT_FALSE(sat);
    }
    (sat ? overlaps : misses) += 1;
  }
  EXPECT_GT(overlaps, 200);
  EXPECT_GT(misses, 200);
}

TEST(SceneChecks, ClosestPointOnTriangleRegions) {
  const Vec3 a(0, 0, 0), b(2, 0, 0), c(0, 2, 0);
  EXPECT_EQ(closestPointOnTriangle(Vec3(0.5, 0.5, 3), a, b, c), Vec3(0.5, 0.5, 0));  // face
  EXPECT_EQ(closestPointOnTriangle(Vec3(-1, -1, 1), a, b, c), a);                    // vertex
  EXPECT_EQ(closestPointOnTriangle(Vec3(5, -1, 0), a, b, c), b);
  EXPECT_EQ(closestPointOnTriangle(Vec3(1, -2, 0), a, b, c), Vec3(1, 0, 0));         // edge ab
  EXPECT_TRUE(closestPointOnTriangle(Vec3(2, 2, 1), a, b, c).isApprox(Vec3(1, 1, 0)));  // edge bc
  TriangleMesh m = boxMesh(Vec3(0, 0, 0), Vec3(1, 1, 1), false);
  EXPECT_NEAR(nearestSurface(m, Vec3(0.5, 0.5, 3.0)).distance_m, 2.0, 1e-12);
  EXPECT_NEAR(nearestSurface(m, Vec3(2.0, 2.0, 0.5)).distance_m, std::sqrt(2.0), 1e-12);
  EXPECT_NEAR(nearestSurface(m, Vec3(0.5, 0.4, 0.5)).distance_m, 0.4, 1e-7);
  EXPECT_TRUE(insideGeometry(m, Vec3(0.5, 0.4, 0.5)));
  EXPECT_FALSE(insideGeometry(m, Vec3(2.0, 0.4, 0.5)));
  const StartCheck inside = checkStart(m, {Vec3(-2, -2, -2), Vec3(3, 3, 3)}, Vec3(0.5, 0.4, 0.5), 0.3);
  EXPECT_TRUE(inside.inside_geometry);
  EXPECT_TRUE(contains(inside.problem, "inside geometry")) << inside.problem;
  const StartCheck near = checkStart(m, {Vec3(-2, -2, -2), Vec3(3, 3, 3)}, Vec3(1.2, 0.4, 0.5), 0.3);
  EXPECT_FALSE(near.inside_geometry);
  EXPECT_TRUE(contains(near.problem, "closer than collision_radius")) << near.problem;
  EXPECT_TRUE(checkStart(m, {Vec3(-2, -2, -2), Vec3(3, 3, 3)}, Vec3(1.4, 0.4, 0.5), 0.3).problem.empty());
}

TEST(SceneChecks, VoxelisedBoxHasExactVoxelCount) {
  const Aabb grid{Vec3(0, 0, 0), Vec3(2, 2, 2)};
  // Faces inside voxels 1 and 5 (x), 1 and 4 (y), 1 and 3 (z): the shell of a 5 × 4 × 3 block.
  SurfaceVoxels v1(grid, 0.2);
  ASSERT_EQ(v1.dims(), (std::array<int, 3>{10, 10, 10}));
  v1.addMesh(boxMesh(Vec3(0.3, 0.3, 0.3), Vec3(1.1, 0.9, 0.7), false));
  EXPECT_EQ(v1.numOccupied(), 5u * 4u * 3u - 3u * 2u * 1u);
  EXPECT_TRUE(v1.occupied(1, 1, 1));
  EXPECT_FALSE(v1.occupied(2, 2, 2));  // interior
  EXPECT_FALSE(v1.occupied(0, 1, 1));
  // Faces on voxel boundaries mark the voxels on both sides: all of the 6³ block [0, 5]³ whose
  // index has a coordinate in {0, 1, 4, 5}.
  SurfaceVoxels v2(grid, 0.2);
  v2.addMesh(boxMesh(Vec3(0.2, 0.2, 0.2), Vec3(1.0, 1.0, 1.0), false));
  EXPECT_EQ(v2.numOccupied(), 6u * 6u * 6u - 2u * 2u * 2u);
  EXPECT_FALSE(v2.occupied(2, 3, 2));
  EXPECT_TRUE(v2.occupied(1, 3, 2));
  EXPECT_FALSE(v2.occupied(6, 3, 2));
}

TEST(SceneChecks, ColumnWalkMatchesBruteForce) {
  // addMesh visits only the voxels near each triangle's plane; it must find exactly what a
  // test of every voxel finds, for small, large and slanted triangles.
  const Aabb grid{Vec3(-1.0, -0.5, 0.0), Vec3(2.1, 1.7, 1.3)};
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-1.5, 2.5);
  TriangleMesh m;
  for (int t = 0; t < 60; ++t) {
    const Vec3 a(u(rng), u(rng), u(rng));
    const double s = t < 30 ? 0.3 : 3.0;
    std::uniform_real_distribution<double> e(-s, s);
    const Vec3 b = a + Vec3(e(rng), e(rng), e(rng)), c = a + Vec3(e(rng), e(rng), e(rng));
    const auto k = static_cast<std::uint32_t>(m.vertices.size());
    m.vertices.push_back(a.cast<float>());
    m.vertices.push_back(b.cast<float>());
    m.vertices.push_back(c.cast<float>());
    m.triangles.push_back({k, k + 1, k + 2});
  }
  SurfaceVoxels fast(grid, 0.1);
  fast.addMesh(m, 1e-5);
  std::size_t brute = 0, mismatches = 0;
  const Vec3 half = Vec3::Constant(0.05 + 1e-5);
  for (int k = 0; k < fast.dims()[2]; ++k)
    for (int j = 0; j < fast.dims()[1]; ++j)
      for (int i = 0; i < fast.dims()[0]; ++i) {
        bool hit = false;
        for (const auto& t : m.triangles)
          hit = hit || triangleOverlapsBox(fast.centre(i, j, k), half, m.vertices[t[0]].cast<double>(),
                                           m.vertices[t[1]].cast<double>(), m.vertices[t[2]].cast<double>());
        brute += hit;
        mismatches += hit != fast.occupied(i, j, k);
      }
  EXPECT_GT(brute, 500u);
  EXPECT_EQ(mismatches, 0u);
}

TEST(SceneChecks, FloodFillSealedRoomAndLeakingRoom) {
  const Aabb room{Vec3(0, 0, 0), Vec3(4, 4, 4)};
  Scene sc;
  sc.box = room;
  sc.start.p_W = Vec3(2.1, 2.1, 2.1);
  const TriangleMesh closed = boxMesh(room.min_W, room.max_W, true);
  const SceneReport r = checkScene(sc, closed, 0.2);
  EXPECT_TRUE(r.sealed);
  EXPECT_TRUE(r.start_inside_box);
  EXPECT_FALSE(r.start_inside_geometry);
  EXPECT_NEAR(r.start_clearance_m, 1.9, 1e-6);
  EXPECT_EQ(r.occupied_voxels, 20u * 20u * 20u - 18u * 18u * 18u);
  EXPECT_NEAR(r.reachable_volume_m3, 18 * 18 * 18 * 0.008, 1e-9);  // 46.656 m³

  // The same room with a 1 × 1 m hole in the wall x = 0 (the wall rebuilt from 4 quads).
  TriangleMesh holed;
  holed.addBox(room.min_W, room.max_W, true);
  holed.triangles.erase(holed.triangles.begin() + 8, holed.triangles.begin() + 10);  // the x = 0 face
  holed.addQuad(Vec3(0, 0, 0), Vec3(0, 0, 1.5), Vec3(0, 4, 0));
  holed.addQuad(Vec3(0, 0, 2.5), Vec3(0, 0, 1.5), Vec3(0, 4, 0));
  holed.addQuad(Vec3(0, 0, 1.5), Vec3(0, 0, 1.0), Vec3(0, 1.5, 0));
  holed.addQuad(Vec3(0, 2.5, 1.5), Vec3(0, 0, 1.0), Vec3(0, 1.5, 0));
  const SceneReport leak = checkScene(sc, holed, 0.2);
  EXPECT_FALSE(leak.sealed);
  EXPECT_NEAR(leak.leak_W.x(), 0.1, 1e-9);
  EXPECT_GT(leak.leak_W.y(), 1.5);
  EXPECT_LT(leak.leak_W.y(), 2.5);
  EXPECT_GT(leak.leak_W.z(), 1.5);
  EXPECT_LT(leak.leak_W.z(), 2.5);
  // Voxels of the hole itself (y, z in [1.6, 2.4]) are free and reached: 4 × 4 more.
  EXPECT_NEAR(leak.reachable_volume_m3, (18 * 18 * 18 + 16) * 0.008, 1e-9);
}

TEST(SceneChecks, InflatedFillNeedsADroneSizedDoor) {
  // Two 2 m rooms joined by a 0.4 m slot: a voxel passes, a 0.3 m-radius drone does not.
  const Aabb box{Vec3(0, 0, 0), Vec3(4.2, 2, 2)};
  TriangleMesh m = boxMesh(box.min_W, box.max_W, true);
  m.addBox(Vec3(2.0, 0.0, 0.0), Vec3(2.2, 0.8, 2.0));
  m.addBox(Vec3(2.0, 1.2, 0.0), Vec3(2.2, 2.0, 2.0));
  SurfaceVoxels v(box, 0.1);
  v.addMesh(m);
  const Vec3 a(1.0, 1.0, 1.0), b(3.2, 1.0, 1.0);
  EXPECT_TRUE(floodFillFree(v, a, 0).reachedPoint(v, b));
  EXPECT_FALSE(floodFillFree(v, a, 3).reachedPoint(v, b));
  EXPECT_TRUE(floodFillFree(v, a, 3).reachedPoint(v, Vec3(1.0, 0.5, 1.5)));
}

// ---------------------------------------------------------------------------------------------
// Procedural FLYBO scenes (one instance per generator)

namespace {

struct Expected {
  double resolution;
  CameraPreset camera;
  std::size_t triangles_seed1;  ///< regression pin: a changed count changes the benchmark scene
};

/// DESIGN §8: 0.2 m maps for WAREHOUSE, PLATFORM B and POWERPLANT, the wide camera for PLATFORM A.
const std::map<std::string, Expected>& expectations() {
  static const std::map<std::string, Expected> e = {
      {"maze", {0.1, CameraPreset::kFlybo, 456}},          {"offices_a", {0.1, CameraPreset::kFlybo, 6152}},
      {"offices_b", {0.1, CameraPreset::kFlybo, 5052}},     {"offices_c", {0.1, CameraPreset::kFlybo, 10552}},
      {"facility_a", {0.1, CameraPreset::kFlybo, 2316}},    {"facility_b", {0.1, CameraPreset::kFlybo, 2872}},
      {"facility_c", {0.1, CameraPreset::kFlybo, 7492}},    {"warehouse", {0.2, CameraPreset::kFlybo, 10728}},
      {"platform_a", {0.1, CameraPreset::kFlyboWide, 3776}}, {"platform_b", {0.2, CameraPreset::kFlybo, 7564}},
      {"powerplant", {0.2, CameraPreset::kFlybo, 2836}},
  };
  return e;
}

std::vector<std::string> generatorNames() {
  std::vector<std::string> names;
  for (const SceneGeneratorInfo& g : sceneGenerators()) names.push_back(g.name);
  return names;
}

}  // namespace

TEST(SceneGenerators, RegistryHoldsTheElevenFlyboScenes) {
  const std::vector<std::string> expected = {"maze",       "offices_a",  "offices_b",  "offices_c",
                                             "facility_a", "facility_b", "facility_c", "warehouse",
                                             "platform_a", "platform_b", "powerplant"};
  EXPECT_EQ(generatorNames(), expected);
  // DESIGN §8 boxes (x × y × z, centred in x, y, floor at 0) and starts.
  const SceneGeneratorInfo& oc = sceneGenerator("offices_c");
  EXPECT_EQ(oc.box.max_W - oc.box.min_W, Vec3(30, 16, 7.4));
  EXPECT_EQ(oc.start_W, Vec3(4, -3, 1.2));
  const SceneGeneratorInfo& pp = sceneGenerator("powerplant");
  EXPECT_EQ(pp.box.min_W, Vec3(-16.5, -15.5, 0.0));
  EXPECT_EQ(pp.start_W, Vec3(-8, 8, 1.2));
  EXPECT_TRUE(contains(errorOf<InvalidArgument>([] { sceneGenerator("office_a"); }), "known: maze, offices_a"));
  EXPECT_TRUE(contains(errorOf<InvalidArgument>([] { generateScene("maze", {{"size", 3}}, 1); }),
                       "has no parameter \"size\" (parameters: cells, loops)"));
  EXPECT_TRUE(contains(errorOf<InvalidArgument>([] { generateScene("offices_a", {{"clutter", 2.5}}, 1); }),
                       "clutter = 2.5 is out of range; allowed: [0, 2]"));
  EXPECT_TRUE(contains(errorOf<InvalidArgument>([] { generateScene("maze", {{"cells", 9.5}}, 1); }),
                       "must be an integer"));
}

class GeneratedSceneTest : public ::testing::TestWithParam<std::string> {};

TEST_P(GeneratedSceneTest, SealedInsideDeterministicAndFlyable) {
  const std::string name = GetParam();
  const SceneGeneratorInfo& info = sceneGenerator(name);
  const Expected& expected = expectations().at(name);

  // The shipped scene file is this generator with the DESIGN §8 settings.
  TriangleMesh mesh;
  const Scene sc = builtinScene(name, kSceneDir, &mesh);
  EXPECT_EQ(sc.mesh.generator, name);
  EXPECT_EQ(sc.box.min_W, info.box.min_W);
  EXPECT_EQ(sc.box.max_W, info.box.max_W);
  EXPECT_EQ(sc.start.p_W, info.start_W);
  EXPECT_EQ(sc.resolution_m, expected.resolution);
  EXPECT_EQ(sc.camera, expected.camera);
  EXPECT_EQ(sc.time_budget_s, 1860.0);
  EXPECT_EQ(info.box.min_W.z(), 0.0);
  EXPECT_EQ(info.start_W.z(), 1.2);
  EXPECT_EQ(info.box.min_W.x(), -info.box.max_W.x());
  EXPECT_EQ(info.box.min_W.y(), -info.box.max_W.y());

  const GeneratedScene g1 = generateScene(name, {}, 1);
  const GeneratedScene again = generateScene(name, {}, 1);
  const GeneratedScene g2 = generateScene(name, {}, 2);
  EXPECT_EQ(mesh.vertices, g1.mesh.vertices);  // the file's seed is 1 with default parameters
  // Bit-identical for a seed, different for another seed.
  EXPECT_EQ(g1.mesh.vertices, again.mesh.vertices);
  EXPECT_EQ(g1.mesh.triangles, again.mesh.triangles);
  EXPECT_EQ(g1.probes_W, again.probes_W);
  EXPECT_NE(g1.mesh.vertices, g2.mesh.vertices);
  EXPECT_EQ(g1.mesh.numTriangles(), expected.triangles_seed1);

  for (const GeneratedScene* g : {&g1, &g2}) {
    const TriangleMesh& m = g->mesh;
    EXPECT_NO_THROW(m.validate());
    EXPECT_GT(m.numTriangles(), 12u * 20u);
    EXPECT_LE(m.numTriangles(), 50000u);
    Vec3 lo, hi;
    m.bounds(&lo, &hi);
    EXPECT_GE((lo - info.box.min_W).minCoeff(), -1e-3) << lo.transpose();
    EXPECT_LE((hi - info.box.max_W).maxCoeff(), 1e-3) << hi.transpose();

    Scene s = sc;
    const SceneReport r = checkScene(s, m, 0.2);
    EXPECT_TRUE(r.sealed) << "leaks at " << r.leak_W.transpose();
    EXPECT_TRUE(r.start_inside_box);
    EXPECT_FALSE(r.start_inside_geometry);
    EXPECT_GE(r.start_clearance_m, 0.5);
    // Worth exploring: most of the box is reachable free space, none of it is outside.
    const Vec3 size = info.box.max_W - info.box.min_W;
    const double box_volume = size.prod();
    EXPECT_GT(r.reachable_volume_m3, 0.5 * box_volume);
    EXPECT_LT(r.reachable_volume_m3, box_volume);

    // Every room, level and area the generator lists is reachable by a drone, not only by a
    // voxel: free space eroded by one 0.2 m voxel (Chebyshev) still connects them.
    SurfaceVoxels vox(info.box, 0.2);
    vox.addMesh(m);
    const FloodFill fill = floodFillFree(vox, info.start_W, 1);
    ASSERT_TRUE(fill.seed_free);
    EXPECT_GE(g->probes_W.size(), 4u);
    for (const Vec3& q : g->probes_W) EXPECT_TRUE(fill.reachedPoint(vox, q)) << "probe " << q.transpose();
  }
}

INSTANTIATE_TEST_SUITE_P(Flybo, GeneratedSceneTest, ::testing::ValuesIn(generatorNames()),
                         [](const ::testing::TestParamInfo<std::string>& p) { return p.param; });

TEST(SceneGenerators, ParametersChangeTheScene) {
  const GeneratedScene small = generateScene("maze", {{"cells", 5}, {"loops", 0}}, 1);
  const GeneratedScene big = generateScene("maze", {{"cells", 15}, {"loops", 20}}, 1);
  EXPECT_LT(small.mesh.numTriangles(), big.mesh.numTriangles());
  Scene sc;
  sc.box = sceneGenerator("maze").box;
  sc.start.p_W = Vec3(0, 0, 1.2);
  EXPECT_TRUE(checkScene(sc, small.mesh).sealed);
  EXPECT_TRUE(checkScene(sc, big.mesh).sealed);
  // A perfect maze (no loops) of 5 × 5 cells is a spanning tree: 25 cells, 24 openings, so
  // 2·5·6 − 24 = 36 wall pieces remain, drawn as merged runs of at most 5 pieces each.
  EXPECT_GE(small.mesh.numTriangles(), 12u + 12u * 36u / 5u);
  for (const std::string& name : generatorNames()) {
    if (name == "maze") continue;
    const GeneratedScene bare = generateScene(name, {{"clutter", 0.0}}, 1);
    const GeneratedScene full = generateScene(name, {{"clutter", 2.0}}, 1);
    EXPECT_LT(bare.mesh.numTriangles(), generateScene(name, {}, 1).mesh.numTriangles()) << name;
    EXPECT_LE(full.mesh.numTriangles(), 50000u) << name;
    sc.box = sceneGenerator(name).box;
    sc.start.p_W = sceneGenerator(name).start_W;
    EXPECT_TRUE(checkScene(sc, full.mesh).sealed) << name;
    EXPECT_TRUE(checkStart(full.mesh, sc.box, sc.start.p_W, 0.5).problem.empty()) << name;
  }
}

// ---------------------------------------------------------------------------------------------
// Real meshes (shared scene README)

TEST(RealMeshScenes, LoadAndAreSealedWithTheirCaps) {
  struct Case {
    const char* name;
    std::size_t faces;  // triangles in the OBJ (shared README)
    bool capped;
    bool sealed;
  };
  for (const Case& c : {Case{"aws_small_warehouse", 1612, false, true}, Case{"aws_bookstore", 6270, true, true},
                        Case{"aws_hospital_1f", 27617, true, true}, Case{"powerplant_gazebo", 2179, true, false}}) {
    SCOPED_TRACE(c.name);
    TriangleMesh mesh;
    const Scene sc = builtinScene(c.name, kSceneDir, &mesh);
    ASSERT_FALSE(sc.mesh.isGenerated());
    ASSERT_EQ(sc.mesh.obj_paths.size(), 1u);
    ObjStats st;
    loadObj(sc.mesh.obj_paths[0], &st);
    EXPECT_EQ(st.triangles + st.degenerate_dropped, c.faces);
    EXPECT_EQ(mesh.numTriangles(), st.triangles + (c.capped ? 4u : 0u));
    EXPECT_EQ(sc.caps.has_value(), c.capped);
    EXPECT_EQ(sc.sealed, c.sealed);
    const SceneReport r = checkScene(sc, mesh, 0.2);
    EXPECT_EQ(r.sealed, c.sealed);
    EXPECT_TRUE(r.start_inside_box);
    EXPECT_FALSE(r.start_inside_geometry);
    EXPECT_GE(r.start_clearance_m, 0.5);
    EXPECT_GT(r.reachable_volume_m3, 400.0);
  }
}
