// End to end in one process over memq://: voxplore-onboard's runtime (its threads, on the
// monotonic clock) flies the simulated quadrotor of a real-time SITL run through the LCM
// contract. It takes off, explores the small room, returns and lands; when the sensors'
// stream dies it holds, then lands; when the onboard binary dies the simulated flight
// controller holds position. (Between two processes over udpm: tests/onboard/two_process.cmake.)
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <string>
#include <thread>

#include <lcm/lcm-cpp.hpp>

#include "onboard_config.hpp"
#include "onboard_runtime.hpp"
#include "sim/eval/observable_volume.hpp"
#include "sim/sitl/exploration_run.hpp"
#include "sim/sitl/lcm_onboard_link.hpp"
#include "sim/world/scene.hpp"

using namespace voxplore;
using namespace voxplore::sim;
using namespace voxplore::onboard;

namespace {

struct Sitl {
  Scene scene;
  TriangleMesh mesh;
  ObservableVolume obs;
  ExplorationRunConfig cfg;
  OnboardConfig onboard;
  lcm::LCM lcm{"memq://"};
  std::atomic<bool> dispatching{true};
  std::thread dispatcher;

  explicit Sitl(double budget_s) {
    scene = loadScene(std::string(VOXPLORE_SCENE_DIR) + "/test_room.yaml", &mesh);
    obs = computeObservableVolume(scene, mesh, scene.resolution_m);
    cfg.seed = 1;
    cfg.reconstruction = false;
    cfg.time_budget_s = budget_s;
    onboard = parseOnboardConfig(onboardConfigText(scene, cfg), "sitl");
    onboard.mission.time_budget_s = 120.0;
  }
  void dispatch() {
    dispatcher = std::thread([this] {
      while (dispatching) lcm.handleTimeout(5);
    });
  }
  /// Before the link and the runtime go: no handler runs while they unsubscribe.
  void stopDispatch() {
    dispatching = false;
    if (dispatcher.joinable()) dispatcher.join();
  }
  ~Sitl() { stopDispatch(); }
};

std::vector<FlightState> statesOf(const std::string& csv) {
  std::vector<FlightState> v;
  std::size_t at = csv.find('\n');
  while (at != std::string::npos && at + 1 < csv.size()) {
    const std::size_t end = csv.find('\n', at + 1);
    const std::string line = csv.substr(at + 1, end - at - 1);
    const std::size_t c1 = line.find(','), c2 = line.find(',', c1 + 1), c3 = line.find(',', c2 + 1);
    const std::string to = line.substr(c2 + 1, c3 - c2 - 1);
    for (int s = 0; s <= 8; ++s)
      if (to == flightStateName(static_cast<FlightState>(s))) v.push_back(static_cast<FlightState>(s));
    at = end;
  }
  return v;
}

}  // namespace

TEST(OnboardSitl, TakesOffExploresTheRoomReturnsAndLands) {
  ASSERT_TRUE(Sitl(1).lcm.good());
  Sitl s(200.0);
  ExplorationRun run(s.scene, s.mesh, s.cfg, s.obs);
  LcmOnboardLink link(s.lcm, false);
  run.setOnboardLink(&link);
  OnboardRuntime rt(s.onboard, s.lcm, false);
  s.dispatch();
  rt.start();
  const ExplorationRunResult& r = run.run();
  rt.stop();
  s.stopDispatch();
  EXPECT_EQ(r.end_reason, "onboard landed: landed");
  EXPECT_EQ(r.collisions, 0u);
  EXPECT_GE(r.coverage, 0.90);
  EXPECT_EQ(rt.core().state(), FlightState::kLanded);
  EXPECT_EQ(statesOf(rt.core().transitionsCsv()),
            (std::vector<FlightState>{FlightState::kTakeoff, FlightState::kInitSpin, FlightState::kExplore,
                                      FlightState::kReturn, FlightState::kLand, FlightState::kLanded}))
      << rt.core().transitionsCsv();
  const OnboardCounters c = rt.core().counters();
  EXPECT_GT(c.depth_integrated, 200u);
  EXPECT_EQ(c.messages_refused, 0u);
  EXPECT_GT(c.plans, 2u);
  // Landed where it took off: within 0.3 m of the spawn point, under the start pose.
  const Vec3 end = r.poses.back().p_W;
  EXPECT_LT((end.head<2>() - s.scene.start.p_W.head<2>()).norm(), 0.3) << end.transpose();
  EXPECT_LT(end.z(), s.scene.box.min_W.z() + 0.4) << end.transpose();
}

TEST(OnboardSitl, WhenTheSensorsDieItHoldsThenLands) {
  Sitl s(120.0);
  ExplorationRun run(s.scene, s.mesh, s.cfg, s.obs);
  LcmOnboardLinkConfig lc;
  lc.cut_sensors_after_s = 22.0;  // exploring by then
  LcmOnboardLink link(s.lcm, false, lc);
  run.setOnboardLink(&link);
  OnboardRuntime rt(s.onboard, s.lcm, false);
  s.dispatch();
  rt.start();
  const ExplorationRunResult& r = run.run();
  rt.stop();
  s.stopDispatch();
  EXPECT_EQ(r.end_reason, "onboard landed: landed");
  EXPECT_EQ(r.collisions, 0u);
  const std::string csv = rt.core().transitionsCsv();
  const std::vector<FlightState> states = statesOf(csv);
  ASSERT_GE(states.size(), 3u) << csv;
  EXPECT_EQ(std::vector<FlightState>(states.end() - 3, states.end()),
            (std::vector<FlightState>{FlightState::kHold, FlightState::kLand, FlightState::kLanded}))
      << csv;
  EXPECT_NE(csv.find("odometry stale for 0.2"), std::string::npos) << csv;
  EXPECT_NE(csv.find("for over 2.0 s: landing"), std::string::npos) << csv;
}

TEST(OnboardSitl, WhenTheOnboardBinaryDiesTheFlightControllerHolds) {
  Sitl s(32.0);
  ExplorationRun run(s.scene, s.mesh, s.cfg, s.obs);
  LcmOnboardLink link(s.lcm, false);
  run.setOnboardLink(&link);
  OnboardRuntime rt(s.onboard, s.lcm, false);
  s.dispatch();
  rt.start();
  const auto t0 = std::chrono::steady_clock::now();
  double stop_s = -1.0;
  std::thread killer([&] {
    // A few seconds into the exploration, the onboard binary goes away.
    while (rt.core().state() != FlightState::kExplore && std::chrono::steady_clock::now() - t0 < std::chrono::seconds(35))
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    std::this_thread::sleep_for(std::chrono::seconds(5));
    stop_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    rt.stop();
  });
  const ExplorationRunResult& r = run.run();
  killer.join();
  s.stopDispatch();
  ASSERT_GT(stop_s, 0.0);
  ASSERT_LT(stop_s, 34.0);
  EXPECT_EQ(r.collisions, 0u);
  // From 1 s after the last reference (the stand-in waits 0.5 s, then holds where it is and
  // settles) to the end of the run: within 10 cm of one point.
  Vec3 held = Vec3::Constant(NAN);
  double worst = 0.0, last_t = 0.0;
  for (const PoseSample& p : r.poses) {
    if (p.t_s < stop_s + 1.0) continue;
    if (!held.allFinite()) held = p.p_W;
    worst = std::max(worst, (p.p_W - held).norm());
    last_t = p.t_s;
  }
  ASSERT_TRUE(held.allFinite());
  EXPECT_GT(last_t, stop_s + 4.0);
  EXPECT_LT(worst, 0.10);
}
