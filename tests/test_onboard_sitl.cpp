// End to end in one process over memq://: voxplore-onboard's runtime (its threads, on the
// monotonic clock) flies the simulated quadrotor of a real-time SITL run through the LCM
// contract. It takes off, explores the small room, returns and lands; when the sensors'
// stream dies it holds, then lands; when the onboard binary dies the simulated flight
// controller holds position. (Between two processes over udpm: tests/onboard/two_process.cmake.)
// With link: mavlink, the runtime takes the emulated PX4 into OFFBOARD over UDP.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <mutex>
#include <cmath>
#include <string>
#include <thread>

#include <lcm/lcm-cpp.hpp>

#include "onboard_config.hpp"
#include "onboard_runtime.hpp"
#include "sim/eval/observable_volume.hpp"
#include "sim/sitl/exploration_run.hpp"
#include "sim/sitl/lcm_onboard_link.hpp"
#include "sim/vehicle/fc_emulator.hpp"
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

// link: mavlink between the runtime and the emulated PX4 over UDP on loopback, in real time:
// the hover setpoint of PREFLIGHT streams and the link asks for OFFBOARD; it does not arm,
// because the mission (no depth, so its preflight checks fail) has not asked to take off; the
// state the link reports reaches the mission and VOXPLORE_VEHICLE; when the binary stops, the
// emulated flight controller's offboard-loss failsafe takes it out of OFFBOARD into its hold.
TEST(OnboardMavlink, ThePx4EmulatorIsTakenIntoOffboardNotArmedBeforeTheStartAndHoldsWhenTheBinaryStops) {
  Sitl s(1.0);
  ASSERT_TRUE(s.lcm.good());
  links::UdpTransport fc_port(links::UdpSettings{"127.0.0.1", 0, "127.0.0.1", 0});  // answers the companion
  s.onboard.link = "mavlink";
  s.onboard.mavlink.transport = "udp";
  s.onboard.mavlink.udp = links::UdpSettings{"127.0.0.1", 0, "127.0.0.1", fc_port.boundPort()};
  ASSERT_NO_THROW(s.onboard.validate());

  std::mutex fc_mutex;
  FcEmulator fc{FcEmulatorConfig{}};
  FcVehicle vehicle;
  const Vec3 lo = s.onboard.mapper.map.box_min_W, hi = s.onboard.mapper.map.box_max_W;
  vehicle.p_W = Vec3(0.5 * (lo.x() + hi.x()), 0.5 * (lo.y() + hi.y()), lo.z() + 0.15);  // on the floor
  std::atomic<bool> running{true};
  std::thread fc_thread([&] {
    TimeNs next_step = monotonicNow();
    std::uint8_t buf[2048];
    while (running) {
      const std::size_t n = fc_port.read(buf, sizeof(buf), 0.005);
      const TimeNs t = monotonicNow();
      std::vector<std::uint8_t> out;
      {
        std::lock_guard<std::mutex> lk(fc_mutex);
        if (n > 0) fc.receive(t, buf, n);
        if (t >= next_step) {
          out = fc.step(t, vehicle);
          next_step += 10'000'000;
        }
      }
      if (!out.empty()) fc_port.write(out.data(), out.size());  // refused until the companion has spoken
    }
  });
  // The odometry of a vehicle standing still, at 100 Hz.
  std::thread odometry([&] {
    std::int64_t seq = 0;
    while (running) {
      msgs::Odometry o;
      o.stamp_ns = monotonicNow();
      o.seq = seq++;
      o.T_WB = bodyPose(vehicle.p_W, 0.0);
      const voxplore_msgs::odometry_t m = msgs::toMessage(o);
      std::vector<std::uint8_t> b(static_cast<std::size_t>(m.getEncodedSize()));
      m.encode(b.data(), 0, static_cast<int>(b.size()));
      s.lcm.publish(msgs::kOdometryChannel, b.data(), static_cast<unsigned>(b.size()));
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
  });
  std::mutex seen_mutex;
  voxplore_msgs::vehicle_state_t seen;
  int seen_count = 0;
  struct Listener {
    std::mutex* mu;
    voxplore_msgs::vehicle_state_t* last;
    int* count;
    void on(const lcm::ReceiveBuffer* rb, const std::string&, const voxplore_msgs::vehicle_state_t* m) {
      std::lock_guard<std::mutex> lk(*mu);
      *last = *m;
      ++*count;
      (void)rb;
    }
  } listener{&seen_mutex, &seen, &seen_count};
  lcm::Subscription* sub = s.lcm.subscribe(msgs::kVehicleChannel, &Listener::on, &listener);

  OnboardRuntime rt(s.onboard, s.lcm, false);
  ASSERT_NE(rt.mavlinkLink(), nullptr);
  s.dispatch();
  rt.start();
  bool in_offboard = false;
  for (int i = 0; i < 1000 && !in_offboard; ++i) {  // up to 10 s
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
    std::lock_guard<std::mutex> lk(fc_mutex);
    in_offboard = fc.inCompanionMode();
  }
  EXPECT_TRUE(in_offboard) << "flight controller in " << fc.modeName() << "; link: " << rt.mavlinkLink()->state().problem;
  std::this_thread::sleep_for(std::chrono::milliseconds(2500));  // heartbeats show it to the link
  const links::FcState link = rt.mavlinkLink()->state();
  EXPECT_TRUE(link.link_ok);
  EXPECT_TRUE(link.in_control);
  EXPECT_FALSE(link.armed);
  EXPECT_EQ(link.problem, "disarmed: the mission has not asked to take off");
  EXPECT_EQ(link.mode, "OFFBOARD");
  EXPECT_GT(link.setpoints_sent, 20u);
  EXPECT_TRUE(link.timesync_valid);
  EXPECT_NEAR(link.clock_offset_s, 5.0, 0.05);  // the emulator's clock runs 5 s ahead
  {
    std::lock_guard<std::mutex> lk(seen_mutex);
    EXPECT_GT(seen_count, 10);
    EXPECT_TRUE(seen.offboard);
    EXPECT_FALSE(seen.armed);
    EXPECT_TRUE(seen.link_ok);
    EXPECT_EQ(seen.link, "mavlink");
    EXPECT_EQ(seen.mode, "OFFBOARD");
  }
  // Without depth the mission stays in PREFLIGHT: it never takes off by itself.
  EXPECT_EQ(rt.core().state(), FlightState::kPreflight);

  rt.stop();  // the binary goes away: PX4's offboard-loss failsafe holds
  bool left = false;
  for (int i = 0; i < 500 && !left; ++i) {  // up to 5 s
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
    std::lock_guard<std::mutex> lk(fc_mutex);
    left = !fc.inCompanionMode();
  }
  running = false;
  fc_thread.join();
  odometry.join();
  s.stopDispatch();
  s.lcm.unsubscribe(sub);
  EXPECT_TRUE(left);
  EXPECT_EQ(fc.modeName(), "AUTO.LOITER");
  EXPECT_EQ(fc.offboardLosses(), 1u);
  EXPECT_FALSE(fc.armed());
  for (const auto& c : fc.commands()) EXPECT_NE(c.command, voxplore::mavlink::mav_cmd::kComponentArmDisarm);
}
