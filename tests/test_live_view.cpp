// The live view on hand-built maps, recorded to MCAP and read back (mcap_read.hpp): the map
// sent block by block (only changed blocks, deletions of emptied ones), the rates, the
// decimated depth image, the plan's goals, path and trajectory, the status, the frontiers
// with their lattice scores, and a recording that fails without the view throwing.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <set>
#include <nlohmann/json.hpp>

#include "base64_decode.hpp"
#include "hand_built_maps.hpp"
#include "mcap_read.hpp"
#include "voxplore/core/error.hpp"
#include "voxplore/planning/min_snap_trajectory.hpp"
#include "voxplore/viz/live_view.hpp"
#include "voxplore/viz/foxglove_server.hpp"
#include "voxplore/viz/mcap_writer.hpp"
#include "ws_test_client.hpp"

namespace fs = std::filesystem;
using namespace voxplore;
using namespace voxplore::viz;
using nlohmann::json;

namespace {

std::string tempPath(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("voxplore_live_view_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  return (dir / name).string();
}

MapConfig smallBox() {
  MapConfig c;
  c.box_min_W = Vec3(0, 0, 0);
  c.box_max_W = Vec3(3.2, 3.2, 1.6);  // 32 × 32 × 16 voxels, 4 × 4 × 2 blocks of 8
  c.resolution_m = 0.1;
  return c;
}

/// A wall at x = 0.55 m: voxel column 5, all of y and z: blocks bx = 0, by 0..3, bz 0..1.
void addWall(OccupancyMap& map) {
  for (int y = 0; y < 32; ++y)
    for (int z = 0; z < 16; ++z) map.setState(Index3(5, y, z), VoxelState::kOccupied);
  map.commitUpdate();
}

std::vector<json> messagesOf(const test::McapFile& f, const std::string& topic) {
  std::vector<json> out;
  for (const auto& m : f.messages)
    if (f.channels.at(m.channel).topic == topic) out.push_back(json::parse(m.data));
  return out;
}


std::size_t cubes(const json& update) {
  std::size_t n = 0;
  for (const json& e : update["entities"]) n += e["cubes"].size();
  return n;
}

LiveViewConfig allOn() {
  LiveViewConfig c;
  c.map_hz = 1.0;
  c.frontiers_hz = 1.0;
  return c;
}

}  // namespace

TEST(LiveView, TheMapGoesOutBlockByBlockAndOnlyWhatChanged) {
  const std::string path = tempPath("map.mcap");
  OccupancyMap map(smallBox());
  addWall(map);
  {
    McapWriter rec(path);
    LiveView view(allOn(), nullptr, &rec);
    view.onMap(0, map);                      // everything
    view.onMap(nanoseconds(1.0), map);       // nothing changed: no message
    map.setState(Index3(20, 3, 2), VoxelState::kOccupied);  // block (2, 0, 0)
    map.commitUpdate();
    view.onMap(nanoseconds(1.5), map);       // not due yet
    view.onMap(nanoseconds(2.0), map);       // that block only
    map.setState(Index3(20, 3, 2), VoxelState::kFree);
    map.commitUpdate();
    view.onMap(nanoseconds(3.0), map);       // its deletion
    rec.close();
  }
  const test::McapFile f = test::readMcap(path);
  ASSERT_TRUE(f.ok);
  const std::vector<json> occ = messagesOf(f, "/map/occupied");
  ASSERT_EQ(occ.size(), 3u);
  EXPECT_EQ(occ[0]["entities"].size(), 8u);
  EXPECT_EQ(cubes(occ[0]), 32u * 16u);
  EXPECT_TRUE(occ[0]["deletions"].empty());
  ASSERT_EQ(occ[1]["entities"].size(), 1u);
  const std::string id = occ[1]["entities"][0]["id"];
  EXPECT_EQ(id, "b" + std::to_string(map.blockOf(Index3(20, 3, 2))));
  ASSERT_EQ(cubes(occ[1]), 1u);
  const json& cube = occ[1]["entities"][0]["cubes"][0];
  EXPECT_NEAR(cube["pose"]["position"]["x"].get<double>(), 2.05, 1e-12);
  EXPECT_NEAR(cube["pose"]["position"]["z"].get<double>(), 0.25, 1e-12);
  EXPECT_NEAR(cube["size"]["x"].get<double>(), 0.1, 1e-12);
  EXPECT_TRUE(occ[2]["entities"].empty());
  ASSERT_EQ(occ[2]["deletions"].size(), 1u);
  EXPECT_EQ(occ[2]["deletions"][0]["id"], id);
  EXPECT_EQ(f.messages.front().log_time, 0u);
}

TEST(LiveView, RatesDepthPlanAndStatus) {
  const std::string path = tempPath("rates.mcap");
  LiveViewConfig cfg;
  cfg.tf_hz = 20.0;
  cfg.depth_hz = 5.0;
  cfg.status_hz = 2.0;
  cfg.depth_decimation = 2;
  PlanResult plan;
  plan.status = PlanResult::Status::kPlanned;
  plan.path_W = {Vec3(0, 0, 1), Vec3(1, 0, 1), Vec3(1, 1, 1)};
  plan.yaw_rad = {0, 0, 0};
  for (int i = 0; i < 3; ++i) {
    GoalEvaluation g;
    g.goal_W = Vec3(i, 2, 1);
    g.path_found = true;
    g.gain_per_s = 1.0 + i;
    plan.evaluations.push_back(g);
  }
  plan.chosen = 1;
  plan.trajectory.push_back(MinSnapTrajectory::withTimes(plan.path_W, plan.yaw_rad, {1.0, 1.05}));
  DepthImage depth(8, 6);
  for (int v = 0; v < 6; ++v)
    for (int u = 0; u < 8; ++u) depth.at(u, v) = static_cast<float>(10 * v + u);
  {
    McapWriter rec(path);
    LiveView view(cfg, nullptr, &rec);
    Transform T_WB = Transform::Identity(), T_BC = Transform::Identity();
    for (int k = 0; k < 100; ++k) {  // 1 s at 100 Hz
      const TimeNs t = nanoseconds(0.01 * k);
      T_WB.translation() = Vec3(0.01 * k, 0, 1);
      view.onPose(t, T_WB, T_BC);
      if (k % 5 == 0) view.onDepth(t, depth);
      LiveViewStatus st;
      st.state = "explore";
      st.t_s = 0.01 * k;
      st.explored_m3 = 2.5;
      view.onStatus(t, st);
    }
    view.onPlan(nanoseconds(1.0), plan);
    PlanResult failed;
    view.onPlan(nanoseconds(1.1), failed);  // nothing to show
    const auto stats = view.stats();
    EXPECT_EQ(stats[0].topic, "/tf");
    EXPECT_EQ(stats[0].messages, 20u);
    rec.close();
  }
  const test::McapFile f = test::readMcap(path);
  ASSERT_TRUE(f.ok);
  const auto tf = messagesOf(f, "/tf");
  ASSERT_EQ(tf.size(), 20u);
  EXPECT_EQ(tf[1]["transforms"][0]["timestamp"]["nsec"], 50'000'000);
  EXPECT_DOUBLE_EQ(tf[1]["transforms"][0]["translation"]["x"].get<double>(), 0.05);
  EXPECT_EQ(tf[1]["transforms"][1]["parent_frame_id"], "body");
  EXPECT_EQ(tf[1]["transforms"][1]["child_frame_id"], "camera");
  const auto d = messagesOf(f, "/depth");
  ASSERT_EQ(d.size(), 5u);
  EXPECT_EQ(d[0]["width"], 4);
  EXPECT_EQ(d[0]["height"], 3);
  EXPECT_EQ(d[0]["step"], 8);
  EXPECT_EQ(d[0]["encoding"], "16UC1");
  const std::string px = voxplore::test::decode64(d[0]["data"].get<std::string>());
  ASSERT_EQ(px.size(), 4u * 3u * 2u);
  // Decimated pixel (u, v) is the image's (2u, 2v): 10 · 2v + 2u metres, in millimetres.
  for (int v = 0; v < 3; ++v)
    for (int u = 0; u < 4; ++u) {
      const std::size_t i = 2 * (static_cast<std::size_t>(v) * 4 + u);
      const int mm = static_cast<unsigned char>(px[i]) | (static_cast<unsigned char>(px[i + 1]) << 8);
      EXPECT_EQ(mm, 1000 * (20 * v + 2 * u)) << u << ", " << v;
    }
  const auto st = messagesOf(f, "/status");
  ASSERT_EQ(st.size(), 2u);
  EXPECT_EQ(st[1]["state"], "explore");
  EXPECT_DOUBLE_EQ(st[1]["t_s"].get<double>(), 0.5);
  EXPECT_TRUE(st[1]["coverage"].is_null());
  const auto goals = messagesOf(f, "/goals");
  ASSERT_EQ(goals.size(), 1u);
  const json& spheres = goals[0]["entities"][0]["spheres"];
  ASSERT_EQ(spheres.size(), 3u);
  EXPECT_GT(spheres[1]["size"]["x"].get<double>(), spheres[0]["size"]["x"].get<double>()) << "the chosen goal is larger";
  const auto pathMsg = messagesOf(f, "/path");
  ASSERT_EQ(pathMsg.size(), 1u);
  EXPECT_EQ(pathMsg[0]["entities"][0]["lines"][0]["points"].size(), 3u);
  const auto traj = messagesOf(f, "/trajectory");
  ASSERT_EQ(traj.size(), 1u);
  const double T = plan.trajectory[0].duration();
  EXPECT_EQ(traj[0]["entities"][0]["lines"][0]["points"].size(), static_cast<std::size_t>(std::ceil(T / 0.1)) + 1u);
}

TEST(LiveView, FrontiersCarryTheLatticeScoreOverItsMaximum) {
  const std::string path = tempPath("frontiers.mcap");
  OccupancyMap map(smallBox());
  voxplore::testing::fillBox(map, Vec3(0.0, 0.0, 0.0), Vec3(1.5, 3.2, 1.6), VoxelState::kFree);
  map.commitUpdate();
  ASSERT_GT(map.numFrontiers(), 0u);
  {
    McapWriter rec(path);
    LiveViewConfig cfg = allOn();
    cfg.map_hz = 0.0;
    LiveView view(cfg, nullptr, &rec);
    view.onMap(0, map);
    rec.close();
  }
  const test::McapFile f = test::readMcap(path);
  ASSERT_TRUE(f.ok);
  EXPECT_TRUE(messagesOf(f, "/map/occupied").empty()) << "map_hz 0: off";
  const auto fr = messagesOf(f, "/map/frontiers");
  ASSERT_EQ(fr.size(), 1u);
  EXPECT_EQ(fr[0]["fields"][3]["name"], "score");
  const std::string b64 = fr[0]["data"];
  EXPECT_EQ(b64.size(), (map.numFrontiers() * 16 + 2) / 3 * 4);
}

TEST(LiveView, ARecordingThatFailsStopsAndSaysWhyWithoutThrowing) {
  McapWriter rec(tempPath("fails.mcap"));
  LiveView view(LiveViewConfig{}, nullptr, &rec);
  rec.close();
  LiveViewStatus st;
  EXPECT_NO_THROW(view.onStatus(0, st));
  EXPECT_NE(view.recorderError().find("closed"), std::string::npos) << view.recorderError();
}

TEST(LiveView, SettingsAreCheckedByName) {
  LiveViewConfig c;
  c.set("map", "0.5");
  EXPECT_EQ(c.map_hz, 0.5);
  c.set("depth_decimation", "4");
  EXPECT_EQ(c.depth_decimation, 4);
  EXPECT_THROW(c.set("maps", "1"), InvalidArgument);
  EXPECT_THROW(c.set("tf", "fast"), InvalidArgument);
  EXPECT_THROW(c.set("tf", "-1"), InvalidArgument);
  EXPECT_THROW(c.set("depth_decimation", "2.5"), InvalidArgument);
  c.tf_hz = std::nan("");
  EXPECT_THROW(c.validate(), InvalidArgument);
  EXPECT_THROW(LiveView(c, nullptr, nullptr), InvalidArgument);
}

TEST(LiveView, TheCommittedLayoutShowsTheViewsChannels) {
  // docs/foxglove_layout.json names topics in its 3D panel, its image panel and its plots
  // ("/status.explored_m3"): each must be one the view advertises, with the field it plots.
  std::ifstream f(std::string(VOXPLORE_DOCS_DIR) + "/foxglove_layout.json");
  ASSERT_TRUE(f.good());
  const json layout = json::parse(f);
  const LiveView view(LiveViewConfig{}, nullptr, nullptr);
  std::set<std::string> topics;
  for (const auto& s : view.stats()) topics.insert(s.topic);
  std::vector<std::string> named;
  for (const auto& [id, panel] : layout["configById"].items()) {
    if (panel.contains("topics"))
      for (const auto& [topic, cfg] : panel["topics"].items()) named.push_back(topic);
    if (panel.contains("imageMode") && panel["imageMode"].contains("imageTopic")) named.push_back(panel["imageMode"]["imageTopic"]);
    if (panel.contains("topicPath")) named.push_back(panel["topicPath"]);
    if (panel.contains("paths"))
      for (const json& p : panel["paths"]) {
        const std::string v = p["value"];
        const std::size_t dot = v.find('.');
        named.push_back(v.substr(0, dot));
        EXPECT_TRUE(v.substr(dot + 1) == "explored_m3" || v.substr(dot + 1) == "coverage") << v;
      }
  }
  EXPECT_GE(named.size(), 8u);
  for (const std::string& t : named) EXPECT_TRUE(topics.count(t)) << t << " is not a channel of the view";
  const json& frontiers = layout["configById"]["3D!voxplore"]["topics"]["/map/frontiers"];
  EXPECT_EQ(frontiers["colorField"], "score");
}

TEST(LiveView, AClientThatLostMapBlocksGetsTheWholeMapAgainAtMostEvery10s) {
  viz::FoxgloveServerOptions so;
  so.port = 0;
  so.client_buffer_bytes = 64 * 1024;  // the whole map below is larger: it is dropped
  viz::FoxgloveServer server(so);
  const std::string path = tempPath("lost_blocks.mcap");
  McapWriter rec(path);
  LiveViewConfig cfg;
  cfg.frontiers_hz = 0.0;
  LiveView view(cfg, &server, &rec);
  OccupancyMap map(smallBox());
  addWall(map);
  // A client that subscribes to the map and never reads.
  test::WsClient stalled(server.port(), "foxglove.websocket.v1", 4096);
  ASSERT_NE(stalled.response().find(" 101 "), std::string::npos);
  stalled.readJson();  // serverInfo
  const json adv = stalled.readJson();
  std::uint32_t occupied = 0;
  for (const json& c : adv["channels"])
    if (c["topic"] == "/map/occupied") occupied = c["id"];
  ASSERT_GT(occupied, 0u);
  stalled.sendJson({{"op", "subscribe"}, {"subscriptions", {{{"id", 1}, {"channelId", occupied}}}}});
  ASSERT_TRUE(test::eventually([&] { return server.hasSubscribers(occupied); }));
  auto droppedOnMap = [&] { return server.stats().channels[occupied - 1].dropped; };
  view.onMap(0, map);  // the whole map: too large for the client's queue, dropped
  ASSERT_TRUE(test::eventually([&] { return droppedOnMap() >= 1; }));
  for (int s = 1; s <= 12; ++s) {
    map.setState(Index3(20, s, 2), VoxelState::kOccupied);  // one block changes each second
    map.commitUpdate();
    view.onMap(nanoseconds(s), map);
  }
  rec.close();
  const test::McapFile f = test::readMcap(path);
  ASSERT_TRUE(f.ok);
  const std::vector<json> occ = messagesOf(f, "/map/occupied");
  ASSERT_EQ(occ.size(), 13u);
  EXPECT_EQ(occ[0]["entities"].size(), 8u);
  for (int s = 1; s <= 12; ++s) {
    // The whole map again at 10 s (the first second 10 s after the last whole map); one
    // block otherwise. Blocks (2, 0, 0) and (2, 1, 0) are the changed ones: 9 or 10 in all.
    if (s == 10)
      EXPECT_GE(occ[s]["entities"].size(), 9u) << "at " << s << " s";
    else
      EXPECT_EQ(occ[s]["entities"].size(), 1u) << "at " << s << " s";
  }
}
