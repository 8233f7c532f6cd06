// Closed-loop SITL run: a short deterministic exploration of a small furnished room, its
// replays, its outputs, the observable volume and the run settings.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <cstdio>
#include <string>

#include "sim/world/box_world.hpp"
#include "sim/world/scene.hpp"
#include "sim/world/triangle_grid.hpp"
#include "sim/sitl/exploration_run.hpp"
#include "sim/eval/ground_truth.hpp"
#include "voxplore/core/error.hpp"
#include "voxplore/core/map_io.hpp"

using namespace voxplore;
using namespace voxplore::sim;
namespace fs = std::filesystem;

namespace {

/// 7 × 5 × 2.5 m room with a pillar, a desk and a low cabinet: scenes/test_room.yaml, which
/// the command line can fly too.
struct Room {
  Scene scene;
  TriangleMesh mesh;
};

/// The same room built in code: the scene file must keep describing it.
TriangleMesh roomInCode() {
  BoxWorld w(Aabb{Vec3(-3.5, -2.5, 0.0), Vec3(3.5, 2.5, 2.5)});
  w.addSolid(Aabb{Vec3(0.8, -0.3, 0.0), Vec3(1.3, 0.2, 2.5)});    // pillar
  w.addSolid(Aabb{Vec3(-3.0, 1.4, 0.0), Vec3(-1.6, 2.2, 0.8)});   // desk
  w.addSolid(Aabb{Vec3(2.2, -2.2, 0.0), Vec3(3.2, -1.4, 1.1)});   // cabinet
  return w.toMesh();
}

Room smallRoom() {
  Room r;
  r.scene = loadScene(std::string(VOXPLORE_SCENE_DIR) + "/test_room.yaml", &r.mesh);
  return r;
}

ExplorationRunConfig deterministicConfig(std::uint64_t seed) {
  ExplorationRunConfig c;
  c.seed = seed;
  c.deterministic = true;
  c.render_threads = 2;
  return c;
}

std::string readFile(const fs::path& p) {
  std::ifstream f(p);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

std::size_t csvRows(const fs::path& p, std::size_t columns) {
  std::ifstream f(p);
  std::string line;
  std::size_t rows = 0;
  bool header = true;
  while (std::getline(f, line)) {
    // Quoted fields (the planner's reason) contain no commas of their own to count here:
    // count the separators outside quotes.
    std::size_t commas = 0;
    bool quoted = false;
    for (char c : line) {
      if (c == '"') quoted = !quoted;
      if (c == ',' && !quoted) ++commas;
    }
    EXPECT_EQ(commas + 1, columns) << p << ": " << line;
    if (!header) ++rows;
    header = false;
  }
  return rows;
}

struct RunOutcome {
  ExplorationRunResult result;
  std::string summary;
  std::string map_bytes;
};

RunOutcome runRoom(std::uint64_t seed, const fs::path& out) {
  const Room room = smallRoom();
  const ObservableVolume obs = computeObservableVolume(room.scene, room.mesh, room.scene.resolution_m);
  static const GroundTruth gt = computeGroundTruth(room.scene, room.mesh, room.scene.cameraConfig());
  ExplorationRun run(room.scene, room.mesh, deterministicConfig(seed), obs, &gt);
  RunOutcome o;
  o.result = run.run();
  writeRunOutputs(o.result, run.map(), out.string(), &run.reconstruction());
  o.summary = readFile(out / "summary.json");
  o.map_bytes = readFile(out / "map.vxm");
  return o;
}

fs::path tempDir(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("voxplore_test_run_" + name);
  fs::remove_all(p);
  return p;
}

}  // namespace

// The scene's settings of the run's planner, with the run's own over them key by key.
TEST(ExplorationRun, PlannerSettingsAreTheScenesUnderTheRunsOwn) {
  Scene sc;
  sc.planner_params["aep"] = {{"gain_zero", "5"}, {"frontier_gain", "3"}};
  sc.planner_params["nbvp"] = {{"gain_range_m", "2.5"}};
  ExplorationRunConfig cfg;
  cfg.planner = "aep";
  cfg.planner_params = {{"gain_zero", "7"}, {"lambda", "0.5"}};
  EXPECT_EQ(plannerParamsFor(sc, cfg), (PlannerParams{{"frontier_gain", "3"}, {"gain_zero", "7"}, {"lambda", "0.5"}}));
  cfg.planner = "splat";
  EXPECT_EQ(plannerParamsFor(sc, cfg), (PlannerParams{{"gain_zero", "7"}, {"lambda", "0.5"}}));
  cfg.planner = "nbvp";
  cfg.planner_params.clear();
  EXPECT_EQ(plannerParamsFor(sc, cfg), (PlannerParams{{"gain_range_m", "2.5"}}));
}

TEST(ObservableVolume, EmptyBoxRoomIsTheWholeBox) {
  BoxWorld w(Aabb{Vec3(0, 0, 0), Vec3(4, 3, 2)});
  Scene s;
  s.name = "empty";
  s.box = w.room();
  s.start.p_W = Vec3(2, 1.5, 1);
  const TriangleMesh mesh = w.toMesh();
  const ObservableVolume v = computeObservableVolume(s, mesh, 0.1);
  // The walls lie on the box faces, so the outer voxel layer is occupied. Poses keep 0.48 m
  // (radius, planning and tracking margins) from the wall voxels' centres and the faces: the
  // 30 × 20 × 10 voxels from index 5 on. A camera at them sees every voxel but the 344 of the
  // box's edges and corners (12 edges of 38, 28 or 18 voxels, 8 corners), whose neighbours
  // towards the room are all wall: no line of sight meets one first.
  EXPECT_NEAR(v.reachable_m3, 30 * 20 * 10 * 1e-3, 1e-9);
  EXPECT_EQ(v.count, 40u * 30u * 20u - 344u);
  EXPECT_NEAR(v.total_m3, (40 * 30 * 20 - 344) * 1e-3, 1e-9);
  EXPECT_EQ(v.dims, (std::array<int, 3>{40, 30, 20}));
  EXPECT_FALSE(v.from_cache);
}

TEST(TestRoom, TheSceneFileIsTheRoomBuiltInCode) {
  const Room room = smallRoom();
  const TriangleMesh code = roomInCode();
  EXPECT_EQ(room.scene.name, "test_room");
  EXPECT_EQ(room.scene.box.min_W, Vec3(-3.5, -2.5, 0.0));
  EXPECT_EQ(room.scene.box.max_W, Vec3(3.5, 2.5, 2.5));
  EXPECT_EQ(room.scene.start.p_W, Vec3(-1.5, -0.5, 1.2));
  EXPECT_EQ(room.scene.time_budget_s, 60.0);
  ASSERT_EQ(room.mesh.vertices.size(), code.vertices.size());
  ASSERT_EQ(room.mesh.triangles.size(), code.triangles.size());
  for (std::size_t i = 0; i < code.vertices.size(); ++i) EXPECT_EQ(room.mesh.vertices[i], code.vertices[i]) << i;
  for (std::size_t i = 0; i < code.triangles.size(); ++i) EXPECT_EQ(room.mesh.triangles[i], code.triangles[i]) << i;
}

TEST(ObservableVolume, SolidsAreNotObservableInsideAndTheCacheReplays) {
  const Room room = smallRoom();
  const fs::path cache = tempDir("cache");
  const ObservableVolume a = computeObservableVolume(room.scene, room.mesh, 0.1, cache.string());
  const ObservableVolume b = computeObservableVolume(room.scene, room.mesh, 0.1, cache.string());
  EXPECT_FALSE(a.from_cache);
  EXPECT_TRUE(b.from_cache);
  EXPECT_EQ(a.mask, b.mask);
  EXPECT_EQ(a.total_m3, b.total_m3);
  // Nothing inside the solids is observable; edges and corners that no line of sight from a
  // pose meets first are not either (the empty box above counts them exactly): at most 2 %.
  const double solids = 0.5 * 0.5 * 2.5 + 1.4 * 0.8 * 0.8 + 1.0 * 0.8 * 1.1;
  EXPECT_LT(a.total_m3, 7.0 * 5.0 * 2.5 - solids);
  EXPECT_GT(a.total_m3, 0.98 * (7.0 * 5.0 * 2.5 - solids));
  std::size_t inside_solids = 0;
  for (std::size_t i = 0; i < a.mask.size(); ++i) {
    const int x = static_cast<int>(i % 70), y = static_cast<int>((i / 70) % 50), z = static_cast<int>(i / 3500);
    const Vec3 p(-3.5 + 0.1 * (x + 0.5), -2.5 + 0.1 * (y + 0.5), 0.1 * (z + 0.5));
    const bool in_pillar = p.x() > 0.8 + 0.1 && p.x() < 1.3 - 0.1 && p.y() > -0.3 + 0.1 && p.y() < 0.2 - 0.1;
    if (a.mask[i] && in_pillar) ++inside_solids;
  }
  EXPECT_EQ(inside_solids, 0u);  // the pillar's voxels one layer in from its faces
  // A corrupt cache file is ignored and rewritten.
  for (const auto& e : fs::directory_iterator(cache)) {
    std::ofstream f(e.path(), std::ios::binary | std::ios::trunc);
    f << "garbage";
  }
  const ObservableVolume c = computeObservableVolume(room.scene, room.mesh, 0.1, cache.string());
  EXPECT_FALSE(c.from_cache);
  EXPECT_EQ(c.mask, a.mask);
  EXPECT_TRUE(computeObservableVolume(room.scene, room.mesh, 0.1, cache.string()).from_cache);
  fs::remove_all(cache);
}

TEST(ExplorationRun, ShortDeterministicRunReplaysExploresTheRoomAndWritesItsOutputs) {
  const fs::path out_a = tempDir("a"), out_b = tempDir("b"), out_c = tempDir("c");
  const RunOutcome a = runRoom(1, out_a);
  const RunOutcome b = runRoom(1, out_b);
  const RunOutcome c = runRoom(2, out_c);

  // Same seed: identical summary and final map, bit for bit. Another seed: another flight.
  EXPECT_EQ(a.summary, b.summary);
  EXPECT_EQ(a.map_bytes, b.map_bytes);
  EXPECT_EQ(readFile(out_a / "trajectory.csv"), readFile(out_b / "trajectory.csv"));
  EXPECT_NE(readFile(out_a / "trajectory.csv"), readFile(out_c / "trajectory.csv"));

  for (const RunOutcome* o : {&a, &c}) {
    const ExplorationRunResult& r = o->result;
    EXPECT_EQ(r.collisions, 0u) << "at " << r.collision_p_W.transpose() << ", t = " << r.collision_t_s;
    EXPECT_GE(r.coverage, 0.90) << r.end_reason;
    EXPECT_LE(r.coverage, 1.0);
    EXPECT_LE(r.sim_duration_s, 60.0 + 1e-9);
    EXPECT_GT(r.iterations, 0u);
    EXPECT_GT(r.distance_flown_m, 1.0);
    EXPECT_LE(r.t90_s, r.t95_s);
    EXPECT_LE(r.t95_s, r.t99_s);
    EXPECT_LE(r.t99_s, r.sim_duration_s);
    // The reconstruction of a small room seen from close is good (thesis Table 4.2 range).
    ASSERT_TRUE(r.scored);
    EXPECT_GE(r.reconstruction.fscore, 0.8);
    EXPECT_LT(r.reconstruction.rmse_m, 0.03);
    EXPECT_GE(r.recall.size(), 3u);  // t = 0, 20, 40 s and the end
    for (std::size_t i = 1; i < r.recall.size(); ++i) EXPECT_GT(r.recall[i].t_s, r.recall[i - 1].t_s);
  }
  std::printf("small room, seed 1: coverage %.3f in %.1f s (%s), %zu iterations, %.1f m flown, RTF %.2f, "
              "P %.3f R %.3f F %.3f RMSE %.1f mm\n",
              a.result.coverage, a.result.sim_duration_s, a.result.end_reason.c_str(), a.result.iterations,
              a.result.distance_flown_m, a.result.real_time_factor, a.result.reconstruction.precision,
              a.result.reconstruction.recall, a.result.reconstruction.fscore, 1e3 * a.result.reconstruction.rmse_m);

  // The files exist and parse.
  for (const char* f : {"volume.csv", "recall.csv", "iterations.csv", "trajectory.csv", "summary.json", "timing.json",
                        "map.vxm", "occupied.ply", "reconstruction.ply"})
    EXPECT_TRUE(fs::exists(out_a / f)) << f;
  const std::size_t volume_rows = csvRows(out_a / "volume.csv", 4);
  EXPECT_GE(volume_rows, static_cast<std::size_t>(a.result.sim_duration_s / 0.1));
  EXPECT_EQ(csvRows(out_a / "iterations.csv", 11), a.result.iterations);
  EXPECT_EQ(csvRows(out_a / "recall.csv", 3), a.result.recall.size());
  EXPECT_EQ(csvRows(out_a / "trajectory.csv", 11), a.result.poses.size());
  const YAML::Node s = YAML::LoadFile((out_a / "summary.json").string());  // JSON is YAML
  EXPECT_EQ(s["scene"].as<std::string>(), "test_room");
  EXPECT_EQ(s["planner"].as<std::string>(), "splat");
  EXPECT_EQ(s["seed"].as<int>(), 1);
  EXPECT_TRUE(s["deterministic"].as<bool>());
  EXPECT_NEAR(s["coverage"].as<double>(), a.result.coverage, 1e-8);
  EXPECT_EQ(s["collisions"].as<int>(), 0);
  EXPECT_NEAR(s["reconstruction"]["fscore"].as<double>(), a.result.reconstruction.fscore, 1e-8);
  EXPECT_FALSE(s["wall_time_s"]);  // wall clock only in timing.json for deterministic runs
  const YAML::Node t = YAML::LoadFile((out_a / "timing.json").string());
  EXPECT_GT(t["real_time_factor"].as<double>(), 0.0);
  // Where the wall time went: every stage the run has took some, and they add up to it.
  for (const char* stage : {"render", "noise", "map_integration", "distance_field", "planning", "mission", "control",
                            "dynamics", "reconstruction", "recall_scoring", "volume_scoring", "final_scoring"})
    EXPECT_GT(t["stages_s"][stage].as<double>(), 0.0) << stage;
  // splat reads voxplore's map: its observe() returns at once; no onboard binary.
  EXPECT_LT(t["stages_s"]["planner_map"].as<double>(), 0.01 * t["wall_time_s"].as<double>());
  EXPECT_EQ(t["stages_s"]["link"].as<double>(), 0.0);
  double staged = 0.0;
  for (const auto& kv : t["stages_s"]) staged += kv.second.as<double>();
  EXPECT_EQ(t["stages_s"].size(), 15u);
  EXPECT_NEAR(staged, t["wall_time_s"].as<double>(), 1e-6 * t["wall_time_s"].as<double>() + 1e-6);
  EXPECT_NEAR(t["planning_compute_s"].as<double>(), t["stages_s"]["planning"].as<double>(),
              0.01 * t["planning_compute_s"].as<double>() + 1e-3);
  EXPECT_GT(t["peak_resident_bytes"].as<double>(), 1e6);
  std::uint64_t on_disk = 0;
  for (const char* f : {"volume.csv", "iterations.csv", "trajectory.csv", "recall.csv", "summary.json",
                        "reconstruction.ply", "map.vxm", "occupied.ply"}) {
    EXPECT_EQ(t["files_bytes"][f].as<std::uint64_t>(), fs::file_size(out_a / f)) << f;
    on_disk += fs::file_size(out_a / f);
  }
  EXPECT_EQ(t["output_bytes"].as<std::uint64_t>(), on_disk);
  const OccupancyMap m = loadMap((out_a / "map.vxm").string());
  EXPECT_NEAR(m.exploredVolume_m3(), a.result.explored_m3, 1e-6);
  for (const fs::path& p : {out_a, out_b, out_c}) fs::remove_all(p);
}

// The NMPC flies the room through the simulated flight controller's attitude loop, on the
// mission's trajectories seen over its 2 s horizon.
TEST(ExplorationRun, TheNmpcFliesTheRoomThroughTheAttitudeLoop) {
  const Room room = smallRoom();
  const ObservableVolume obs = computeObservableVolume(room.scene, room.mesh, room.scene.resolution_m);
  ExplorationRunConfig cfg = deterministicConfig(1);
  cfg.controller = "nmpc";
  cfg.reconstruction = false;
  ExplorationRun run(room.scene, room.mesh, cfg, obs, nullptr);
  const ExplorationRunResult& r = run.run();
  std::printf("small room with the NMPC: coverage %.4f in %.1f s (%s), %zu iterations, %llu fallbacks\n", r.coverage,
              r.sim_duration_s, r.end_reason.c_str(), r.iterations,
              static_cast<unsigned long long>(r.controller_fallbacks));
  EXPECT_EQ(r.collisions, 0u) << "at " << r.collision_p_W.transpose() << ", t = " << r.collision_t_s;
  EXPECT_EQ(r.end_reason, "exploration complete");
  EXPECT_GE(r.coverage, 0.99);
  EXPECT_EQ(r.controller_fallbacks, 0u);
}

// The frontier baselines explore the room: Classic (plan when idle, nearest cluster) and Rapid
// (velocity references replanned while flying, Classic when nothing is in view), each to 90 %
// of the observable volume without a collision.
namespace {

/// A deterministic run of `planner` in the small room (no reconstruction), with its figures
/// printed and the room's common expectations checked: no collision, min_coverage.
ExplorationRunResult flyTheRoom(const char* planner, double min_coverage = 0.90, const PlannerParams& params = {}) {
  const Room room = smallRoom();
  const ObservableVolume obs = computeObservableVolume(room.scene, room.mesh, room.scene.resolution_m);
  ExplorationRunConfig cfg = deterministicConfig(1);
  cfg.planner = planner;
  cfg.planner_params = params;
  cfg.reconstruction = false;
  ExplorationRun run(room.scene, room.mesh, cfg, obs, nullptr);
  const ExplorationRunResult r = run.run();
  std::printf("small room, %s: coverage %.4f in %.1f s (%s), %zu iterations, %llu requests in flight, %llu taken over, "
              "%llu late\n",
              planner, r.coverage, r.sim_duration_s, r.end_reason.c_str(), r.iterations,
              static_cast<unsigned long long>(r.requests_in_flight), static_cast<unsigned long long>(r.handovers),
              static_cast<unsigned long long>(r.late_plans));
  EXPECT_EQ(r.collisions, 0u) << "at " << r.collision_p_W.transpose() << ", t = " << r.collision_t_s;
  EXPECT_GE(r.coverage, min_coverage);
  return r;
}

}  // namespace

TEST(ExplorationRun, ClassicAndRapidExploreTheRoomWithoutCollision) {
  for (const char* planner : {"classic", "rapid"}) {
    SCOPED_TRACE(planner);
    const ExplorationRunResult r = flyTheRoom(planner);
    EXPECT_EQ(r.refused_handovers, 0u);
    if (std::string(planner) == "rapid") {
      // It asks again every 0.2 s while flying (in this small room it mostly flies Classic's
      // paths: the frontiers in view are too near a wall to fly at; its velocity steering is
      // RapidPlanner.AWallAppearingInFrontStopsItBeforeContact's).
      EXPECT_GT(r.requests_in_flight, 10u);
    } else {
      EXPECT_EQ(r.requests_in_flight, 0u);  // Classic plans when idle
    }
  }
}

// Both fly the room's whole budget: like the original, neither ends while some node of its
// tree still sees a few unknown voxels (ESM_IPP's end when none does is
// EsmPlanner.AnswersGrowthInFlightAndASegmentWhenIdleAndEndsWhenNothingIsLeft).
TEST(ExplorationRun, EsmIppAndEsmReconExploreTheRoomWithoutCollision) {
  for (const char* planner : {"esm_ipp", "esm_recon"}) {
    SCOPED_TRACE(planner);
    const ExplorationRunResult r = flyTheRoom(planner);
    EXPECT_GT(r.requests_in_flight, 10u);  // the tree grows while each segment is flown
    EXPECT_GE(r.iterations, 30u);
  }
}

/// The figures of the planner's OctoMap thread: every depth frame offered, taken or dropped;
/// with `drops`, some dropped (a modelled update longer than the 0.05 s between frames).
void expectTheOctomapThreadRan(const ExplorationRunResult& r, bool drops) {
  double offered = -1, taken = -1, dropped = -1;
  for (const auto& kv : r.planner_stats) {
    if (kv.first == "octomap_frames_offered") offered = kv.second;
    if (kv.first == "octomap_frames_taken") taken = kv.second;
    if (kv.first == "octomap_frames_dropped") dropped = kv.second;
  }
  EXPECT_EQ(offered, static_cast<double>(r.depth_frames));
  EXPECT_EQ(taken + dropped, offered);
  EXPECT_GT(taken, 0.0);
  if (drops) EXPECT_GT(dropped, 0.0);
  else EXPECT_EQ(dropped, 0.0);
}

double plannerStat(const ExplorationRunResult& r, const std::string& key) {
  for (const auto& kv : r.planner_stats)
    if (kv.first == key) return kv.second;
  return -1.0;
}

// NBVP and AEP on their OctoMaps, fed beside the flight by the modelled mapping thread (the
// issue's 80 % for these baselines, whose own ends come early by design). AEP with its
// defaults ends after its first iteration here: what the spin left unknown in this small
// room is below its gain thresholds (25 and 16 m³, set for large scenes); with thresholds
// for the room's scale it flies on, local edges and global paths over its cache.
TEST(ExplorationRun, NbvpAndAepExploreTheRoomWithoutCollision) {
  {
    SCOPED_TRACE("nbvp");
    const ExplorationRunResult r = flyTheRoom("nbvp", 0.80);
    EXPECT_EQ(r.requests_in_flight, 0u);  // it plans when idle, one edge at a time
    EXPECT_GE(r.iterations, 2u);          // an edge of at most 1 m and a turn to its random yaw each
    EXPECT_EQ(r.end_reason, "exploration complete");  // its own end: 200 nodes without gain
    expectTheOctomapThreadRan(r, false);  // its modelled update at 0.4 m: 0.027 s a frame
  }
  {
    SCOPED_TRACE("aep");
    const ExplorationRunResult r = flyTheRoom("aep", 0.80);
    EXPECT_EQ(r.end_reason, "exploration complete");
    expectTheOctomapThreadRan(r, true);  // at 0.2 m: 0.051 s a frame
  }
  {
    SCOPED_TRACE("aep, the room's thresholds");
    const ExplorationRunResult r = flyTheRoom("aep", 0.95, {{"gain_zero", "2"}, {"frontier_gain", "1"}});
    EXPECT_EQ(r.requests_in_flight, 0u);
    EXPECT_GE(r.iterations, 5u);
    EXPECT_GE(plannerStat(r, "aep_global_plans"), 1.0);
    EXPECT_GT(plannerStat(r, "aep_estimated_gains"), 0.0);  // the GP answered for nodes near cached ones
    expectTheOctomapThreadRan(r, true);
  }
}

TEST(ExplorationRun, TheFullMissionTakesOffExploresReturnsAndLands) {
  // The flight's mission (FlightSupervisor) in the lockstep run: from the spawn point up to
  // the start pose, the exploration, the way back and the landing under the start.
  const Room room = smallRoom();
  const ObservableVolume obs = computeObservableVolume(room.scene, room.mesh, room.scene.resolution_m);
  ExplorationRunConfig cfg = deterministicConfig(1);
  cfg.reconstruction = false;
  cfg.full_mission = true;
  ExplorationRun run(room.scene, room.mesh, cfg, obs, nullptr);
  const ExplorationRunResult& r = run.run();
  std::printf("small room, full mission: coverage %.4f in %.1f s (%s), %zu iterations\n", r.coverage, r.sim_duration_s,
              r.end_reason.c_str(), r.iterations);
  EXPECT_EQ(r.collisions, 0u) << "at " << r.collision_p_W.transpose() << ", t = " << r.collision_t_s;
  EXPECT_EQ(r.end_reason, "landed: landed");
  EXPECT_GE(r.coverage, 0.99);
  const Vec3 end = r.poses.back().p_W;
  EXPECT_LT((end.head<2>() - room.scene.start.p_W.head<2>()).norm(), 0.3) << end.transpose();
  EXPECT_LT(end.z(), room.scene.box.min_W.z() + 0.4) << end.transpose();
}

TEST(ExplorationRun, ACameraMountedForwardAndTiltedDownStillExploresTheRoom) {
  // A real drone's mount: 10 cm forward and 3 cm up of the centre of mass, pitched 0.2 rad
  // down. The camera renders and maps from T_WB · T_BC; the view gain casts from the mount's
  // height along its tilt.
  const Room room = smallRoom();
  const ObservableVolume obs = computeObservableVolume(room.scene, room.mesh, room.scene.resolution_m);
  ExplorationRunConfig cfg = deterministicConfig(1);
  cfg.reconstruction = false;
  cfg.time_budget_s = 120.0;  // the room's 60 s is tight for the default mount (complete at 54 s)
  cfg.camera_mount_m = Vec3(0.1, 0.0, 0.03);
  cfg.camera_tilt_rad = 0.2;
  ExplorationRun run(room.scene, room.mesh, cfg, obs, nullptr);
  const ExplorationRunResult& r = run.run();
  std::printf("small room, camera 0.1 m forward and tilted 0.2 rad down: coverage %.4f in %.1f s (%s)\n", r.coverage,
              r.sim_duration_s, r.end_reason.c_str());
  EXPECT_EQ(r.collisions, 0u);
  EXPECT_EQ(r.end_reason, "exploration complete");
  EXPECT_GE(r.coverage, 0.99);
  // Occupied voxels lie on the room's surfaces (under 1 % off by more than two voxels, the
  // noise's share: 0.5 % with the default mount): the mount is applied where the frames are
  // rendered and where they are integrated alike (a 0.2 rad mismatch would put a wall 2 m
  // away 0.4 m off).
  const OccupancyMap& map = run.map();
  const TriangleGrid surfaces(room.mesh, 0.25);
  std::size_t occupied = 0, off = 0;
  for (std::size_t i = 0; i < map.numVoxels(); ++i)
    if (map.voxel(i).state == VoxelState::kOccupied) {
      ++occupied;
      const Vec3 c = map.voxelCenter_W(map.indexOf(i));
      off += !(surfaces.nearest(c, 1.0).distance <= 2.0 * map.resolution());
    }
  EXPECT_GT(occupied, 1000u);
  EXPECT_LT(off, occupied / 100) << off << " of " << occupied << " occupied voxels lie off the surfaces";
}

TEST(ExplorationRun, TheNmpcExploresTheMazeWithoutCollision) {
  // The NMPC issue's closed loop: the whole MAZE (the thesis' first scene, 1860 s budget),
  // the NMPC's roll, pitch, yaw rate and thrust flown through the simulated attitude loop,
  // deterministic (modelled planning time, RRT* bounded by iterations) so the run replays.
  TriangleMesh mesh;
  const Scene scene = loadScene(std::string(VOXPLORE_SCENE_DIR) + "/maze.yaml", &mesh);
  const ObservableVolume obs = computeObservableVolume(scene, mesh, scene.resolution_m);
  ExplorationRunConfig cfg = deterministicConfig(1);
  cfg.controller = "nmpc";
  cfg.reconstruction = false;
  ExplorationRun run(scene, mesh, cfg, obs, nullptr);
  const ExplorationRunResult& r = run.run();
  std::printf("MAZE with the NMPC: coverage %.5f in %.1f s (%s), %zu iterations, %llu fallbacks, %llu holds\n",
              r.coverage, r.sim_duration_s, r.end_reason.c_str(), r.iterations,
              static_cast<unsigned long long>(r.controller_fallbacks),
              static_cast<unsigned long long>(r.controller_holds));
  EXPECT_EQ(r.collisions, 0u) << "at " << r.collision_p_W.transpose() << ", t = " << r.collision_t_s;
  EXPECT_EQ(r.end_reason, "exploration complete");
  EXPECT_GE(r.coverage, 0.999);
  EXPECT_EQ(r.reachable_frontiers_at_end, 0);
  EXPECT_EQ(r.controller_holds, 0u);
}

TEST(ExplorationRun, CoverageCountsOnlyWhatASensorObservedNotTheBodySphere) {
  // The first seconds: take-off from the floor and the start of the turn. The body-sphere
  // step marks the voxels around the vehicle free (under it, where the camera never looks):
  // they are explored, not observed. Coverage and the observed column count only voxels a
  // depth frame updated.
  const Room room = smallRoom();
  const ObservableVolume obs = computeObservableVolume(room.scene, room.mesh, room.scene.resolution_m);
  ExplorationRunConfig c = deterministicConfig(1);
  c.time_budget_s = 6.0;
  c.reconstruction = false;
  ExplorationRun run(room.scene, room.mesh, c, obs);
  const ExplorationRunResult& r = run.run();
  const OccupancyMap& map = run.map();
  std::size_t known_observable = 0, sensed_observable = 0;
  for (std::size_t i = 0; i < map.numVoxels(); ++i) {
    if (!obs.mask[i] || map.voxel(i).state == VoxelState::kUnknown) continue;
    ++known_observable;
    sensed_observable += map.voxel(i).weight > 1 || map.voxel(i).state != VoxelState::kFree;
  }
  const double v = std::pow(map.resolution(), 3);
  EXPECT_LT(r.observed_m3, static_cast<double>(known_observable) * v - 10 * v);  // the body's voxels are out
  EXPECT_GE(r.observed_m3, static_cast<double>(sensed_observable) * v - 1e-9);  // what was seen is in
  EXPECT_NEAR(r.coverage, r.observed_m3 / (static_cast<double>(obs.count) * v), 1e-12);
  ASSERT_FALSE(r.volume.empty());
  EXPECT_DOUBLE_EQ(r.volume.back().observed_m3, r.observed_m3);
  EXPECT_GT(r.explored_m3, r.observed_m3);
  // 90 % coverage is not reached in 6 s: no time to it.
  EXPECT_LT(r.coverage, 0.9);
  EXPECT_EQ(r.t90_s, -1.0);
  EXPECT_NE(summaryJson(r).find("\"time_to_90_s\": null"), std::string::npos);
}

TEST(ExplorationRunConfig, OutOfRangeSettingsNameTheFieldAndTheRange) {
  auto error = [](auto edit) {
    ExplorationRunConfig c;
    edit(c);
    try {
      c.validate();
    } catch (const InvalidArgument& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(error([](ExplorationRunConfig& c) { c.time_budget_s = -5; }).find("time_budget_s"), std::string::npos);
  EXPECT_NE(error([](ExplorationRunConfig& c) { c.odometry_rate_hz = 30; }).find("not a whole number"),
            std::string::npos);
  EXPECT_NE(error([](ExplorationRunConfig& c) { c.render_threads = 0; }).find("allowed: [1, 256]"), std::string::npos);
  EXPECT_NE(error([](ExplorationRunConfig& c) { c.dynamics_rate_hz = 100; }).find("dynamics_rate_hz"),
            std::string::npos);
  EXPECT_EQ(error([](ExplorationRunConfig&) {}), "");
}

TEST(ExplorationRunConfig, YamlOverridesAndErrorsNameFileLineAndKey) {
  const fs::path dir = tempDir("yaml");
  fs::create_directories(dir);
  auto write = [&](const std::string& name, const std::string& text) {
    std::ofstream(dir / name) << text;
    return (dir / name).string();
  };
  const ExplorationRunConfig c = loadRunConfig(
      write("ok.yaml", "seed: 7\ndepth_rate_hz: 10\nodometry_noise: false\nplanner_params:\n  n_uniform: 5\n"));
  EXPECT_EQ(c.seed, 7u);
  EXPECT_EQ(c.depth_rate_hz, 10.0);
  EXPECT_FALSE(c.odometry_noise);
  EXPECT_EQ(c.planner_params.at("n_uniform"), "5");
  const ExplorationRunConfig r = loadRunConfig(write(
      "recon.yaml", "reconstruction_voxel_m: 0.02\nreconstruction_truncation_m: 0.08\nground_truth_min_z_m: 0.4\n"
                    "ground_truth_max_z_m: 2\n"));
  EXPECT_EQ(r.reconstruction_tsdf.voxel_m, 0.02);
  EXPECT_EQ(r.reconstruction_tsdf.truncation_m, 0.08);
  EXPECT_EQ(r.ground_truth_min_z_m, 0.4);
  EXPECT_EQ(r.ground_truth_max_z_m, 2.0);
  const ExplorationRunConfig m = loadRunConfig(write("mount.yaml", "camera_mount_m: [0.1, -0.02, 0.03]\ncamera_tilt_rad: 0.25\n"));
  EXPECT_EQ(m.camera_mount_m, Vec3(0.1, -0.02, 0.03));
  EXPECT_EQ(m.camera_tilt_rad, 0.25);
  EXPECT_TRUE(loadRunConfig(write("full.yaml", "mission: full\n")).full_mission);
  EXPECT_FALSE(loadRunConfig(write("bench.yaml", "mission: benchmark\n")).full_mission);
  try {
    loadRunConfig(write("badmission.yaml", "seed: 2\nmission: partial\n"));
    ADD_FAILURE() << "mission: partial was accepted";
  } catch (const FormatError& e) {
    EXPECT_NE(std::string(e.what()).find("badmission.yaml:2: "), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("mission 'partial' is unknown; known: full, benchmark"), std::string::npos) << e.what();
  }
  {
    // A settings file is read only up to 1 MiB: a larger one is refused before it is read.
    const std::string big = write("big.yaml", "seed: 1\n");
    fs::resize_file(big, (1u << 20) + 1);
    try {
      loadRunConfig(big);
      ADD_FAILURE() << "a 1 MiB + 1 byte run config was read";
    } catch (const FormatError& e) {
      EXPECT_NE(std::string(e.what()).find("the run config file is 1048577 bytes; run config files are at most 1048576"),
                std::string::npos)
          << e.what();
    }
    const std::string scene = write("big_scene.yaml", "name: x\n");
    fs::resize_file(scene, (1u << 20) + 1);
    try {
      loadScene(scene);
      ADD_FAILURE() << "a 1 MiB + 1 byte scene file was read";
    } catch (const FormatError& e) {
      EXPECT_NE(std::string(e.what()).find("the scene file is 1048577 bytes; scene files are at most 1048576"),
                std::string::npos)
          << e.what();
    }
  }
  auto message = [&](const std::string& text) {
    try {
      loadRunConfig(write("bad.yaml", text));
    } catch (const FormatError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message("seed: 1\ndepth_rat_hz: 10\n").find("bad.yaml:2: unknown key 'depth_rat_hz'"), std::string::npos);
  EXPECT_NE(message("depth_noise: maybe\n").find("depth_noise must be true or false"), std::string::npos);
  EXPECT_NE(message("seed: [1, 2\n").find("YAML syntax error"), std::string::npos);
  EXPECT_NE(message("odometry_rate_hz: 33\n").find("not a whole number"), std::string::npos);
  EXPECT_NE(message("depth_rate_hz: 12\n").find("must divide depth_rate_hz"), std::string::npos);
  EXPECT_NE(message("ground_truth_min_z_m: 2\nground_truth_max_z_m: 1\n").find("must be below ground_truth_max_z_m"),
            std::string::npos);
  EXPECT_NE(message("reconstruction_voxel_m: 0.2\n").find("truncation_m"), std::string::npos);
  EXPECT_NE(message("render_threads: 0\n").find("render_threads"), std::string::npos);
  EXPECT_NE(message("camera_mount_m: [0.1, 0]\n").find("bad.yaml:1: camera_mount_m must be [x, y, z] in metres"),
            std::string::npos);
  EXPECT_NE(message("camera_mount_m: [0.1, 0, x]\n").find("camera_mount_m must be [x, y, z]"), std::string::npos);
  EXPECT_NE(message("camera_mount_m: [3, 0, 0]\n").find("camera_mount_m[x] = 3 is out of range"), std::string::npos);
  EXPECT_NE(message("camera_tilt_rad: 2\n").find("camera_tilt_rad = 2 is out of range"), std::string::npos);
  fs::remove_all(dir);
}

// ---------------------------------------------------------------------------------------------
// Every reachable frontier is visited (DESIGN §4.5): scenes/two_storey.yaml, a corridor with two
// rooms behind 1.1 m doors on each storey, a stairwell, and a ground-floor closet behind a 0.5 m
// slit the vehicle cannot pass. RRT* gets 100 iterations per goal (a fifth of what 5 ms allow on
// one core: the building is small, so the budget is cut to make its far rooms "far"); with the
// global search the run still enters every room and ends complete, without it (the thesis'
// planner, the three switches off) it declares completion early.

namespace {

struct BuildingRun {
  ExplorationRunResult result;
  std::vector<std::string> rooms_entered;
  bool closet_entered = false;
};

BuildingRun flyTwoStorey(bool global_search) {
  TriangleMesh mesh;
  const Scene scene = loadScene(std::string(VOXPLORE_SCENE_DIR) + "/two_storey.yaml", &mesh);
  const ObservableVolume obs = computeObservableVolume(scene, mesh, scene.resolution_m);
  ExplorationRunConfig cfg = deterministicConfig(1);
  cfg.planner_params["rrt_max_iterations"] = "100";
  if (!global_search)
    for (const char* s : {"reachable_goals", "global_paths", "global_completion"}) cfg.planner_params[s] = "false";
  ExplorationRun run(scene, mesh, cfg, obs, nullptr);
  BuildingRun b;
  b.result = run.run();
  // Rooms as boxes a flown pose must enter by 0.5 m (x0, y0, z0, x1, y1, z1); the closet
  // behind the slit is x < -1.05, y > 1.1 on the ground floor.
  struct Room {
    const char* name;
    double x0, y0, z0, x1, y1, z1;
  };
  const Room rooms[] = {{"ground A", -4.5, -1.5, 0.0, -1.05, 1.0, 2.5},
                        {"ground B", -0.95, -1.5, 0.0, 2.5, 3.0, 2.5},
                        {"upper C", -4.5, -1.5, 2.7, -1.05, 3.0, 5.2},
                        {"upper D", -0.95, -1.5, 2.7, 2.5, 3.0, 5.2}};
  for (const Room& r : rooms) {
    const bool in = std::any_of(b.result.poses.begin(), b.result.poses.end(), [&](const PoseSample& s) {
      return s.p_W.x() > r.x0 && s.p_W.x() < r.x1 && s.p_W.y() > r.y0 + 0.5 && s.p_W.y() < r.y1 &&
             s.p_W.z() > r.z0 && s.p_W.z() < r.z1;
    });
    if (in) b.rooms_entered.emplace_back(r.name);
  }
  b.closet_entered = std::any_of(b.result.poses.begin(), b.result.poses.end(), [](const PoseSample& s) {
    return s.p_W.x() < -1.05 && s.p_W.y() > 1.1 && s.p_W.z() < 2.5;
  });
  std::printf("two storeys, global search %s: coverage %.4f at %.1f s (%s), rooms entered %zu, %lld of %lld "
              "frontier voxels reachable at the end, %zu iterations\n",
              global_search ? "on" : "off", b.result.coverage, b.result.sim_duration_s, b.result.end_reason.c_str(),
              b.rooms_entered.size(), b.result.reachable_frontiers_at_end, b.result.frontiers_at_end,
              b.result.iterations);
  return b;
}

}  // namespace

TEST(ExplorationRun, EveryRoomOfATwoStoreyBuildingIsEnteredAndTheThesisPlannerStopsEarly) {
  const BuildingRun on = flyTwoStorey(true);
  EXPECT_EQ(on.result.end_reason, "exploration complete");
  EXPECT_EQ(on.result.collisions, 0u) << "at " << on.result.collision_p_W.transpose();
  EXPECT_EQ(on.rooms_entered.size(), 4u);
  EXPECT_FALSE(on.closet_entered);  // seen through the slit, never flown into
  // What stays unseen (under 1 %) is mostly the far end of the closet, visible from outside
  // only through the slit at a grazing angle: its frontiers are set aside as not observable
  // from their access poses.
  EXPECT_GE(on.result.coverage, 0.99);
  EXPECT_EQ(on.result.reachable_frontiers_at_end, 0);
  EXPECT_LT(on.result.sim_duration_s, 600.0);  // the scene's budget

  const BuildingRun off = flyTwoStorey(false);
  EXPECT_EQ(off.result.end_reason, "exploration complete");  // declared, though it is not
  // It leaves rooms it never entered (seen only through their doors) and a share of the
  // building unseen: 2.4 points below the global search here.
  EXPECT_LT(off.rooms_entered.size(), 4u);
  EXPECT_LT(off.result.coverage, on.result.coverage - 0.01);
  EXPECT_LT(off.result.sim_duration_s, on.result.sim_duration_s);
  EXPECT_EQ(off.result.reachable_frontiers_at_end, -1);  // the thesis planner does not know
  EXPECT_FALSE(off.closet_entered);
}

TEST(ExplorationRun, TheEstimatedStateIsTheTrueOneThroughTheOdometryErrorWithItsRates) {
  // A vehicle moving and turning, an error that drifts and turns: the reported velocity and
  // body rates are the derivatives of the reported pose (central differences over ±1 µs).
  const auto truthAt = [](double t) {
    MultirotorState x;
    x.p_W = Vec3(1.0 + 0.8 * t, -2.0 + 0.3 * t * t, 1.5 + 0.1 * std::sin(t));
    x.v_W = Vec3(0.8, 0.6 * t, 0.1 * std::cos(t));
    const Vec3 w_B(0.2, -0.1, 0.7);
    x.R_WB = Eigen::AngleAxisd(t * w_B.norm(), w_B.normalized()).toRotationMatrix();
    x.omega_B = w_B;
    return x;
  };
  const Vec3 e_rate(0.01, -0.02, 0.005), w_E(0.0, 0.003, -0.004);
  const auto errorAt = [&](double t) {
    OdometryError e;
    e.R_E = Eigen::AngleAxisd(t * w_E.norm(), w_E.normalized()).toRotationMatrix() *
            Eigen::AngleAxisd(0.02, Vec3::UnitZ()).toRotationMatrix();
    e.e_W = Vec3(0.02, 0.01, -0.01) + e_rate * t;
    e.e_rate_W = e_rate;
    e.omega_E_W = w_E;
    return e;
  };
  const double t = 2.0, h = 1e-6;
  const MultirotorState est = estimatedState(truthAt(t), errorAt(t));
  const MultirotorState a = estimatedState(truthAt(t - h), errorAt(t - h));
  const MultirotorState b = estimatedState(truthAt(t + h), errorAt(t + h));
  const Vec3 v_fd = (b.p_W - a.p_W) / (2 * h);
  EXPECT_LT((est.v_W - v_fd).norm(), 1e-6) << est.v_W.transpose() << " vs " << v_fd.transpose();
  // Body rates: R^T Ṙ = [ω_B]×.
  const Mat3 dR = (b.R_WB - a.R_WB) / (2 * h);
  const Mat3 W = est.R_WB.transpose() * dR;
  const Vec3 w_fd(W(2, 1), W(0, 2), W(1, 0));
  EXPECT_LT((est.omega_B - w_fd).norm(), 1e-6) << est.omega_B.transpose() << " vs " << w_fd.transpose();
  // The error is felt: not the true velocity.
  EXPECT_GT((est.v_W - truthAt(t).v_W).norm(), 0.01);
}
