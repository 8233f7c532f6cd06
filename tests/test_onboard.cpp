// voxplore-onboard's logic without threads or network (OnboardCore, its config and the
// replay): strict settings, depth frames matched to odometry at their stamps (interpolated,
// skewed, reordered, missing), refused frames and bytes, the control tick's messages and
// acknowledgements, and a replay that reproduces the same map twice.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <lcm/lcm-cpp.hpp>

#include "lcm_convert.hpp"
#include "onboard_config.hpp"
#include "onboard_core.hpp"
#include "onboard_runtime.hpp"
#include "output_schema.hpp"
#include "sim/world/box_world.hpp"
#include "voxplore/core/error.hpp"
#include "voxplore/core/map_io.hpp"

using namespace voxplore;
using namespace voxplore::onboard;
namespace vm = voxplore_msgs;
namespace fs = std::filesystem;

namespace {

constexpr TimeNs kMs = 1000000;

const char* kConfig = R"(# a small room, a small camera
planner: splat
camera: {width: 120, height: 90, fx: 60, fy: 60, cx: 60, cy: 45, d_min_m: 0, d_max_m: 5}
map: {box_min_m: [-3, -2, 0], box_max_m: [3, 2, 2.5], resolution_m: 0.1, depth_pixels: simulator}
mission: {takeoff_height_m: 0.8, look_height_m: 0.1, planner_iterations: 300, min_depth_rate_hz: 5}
reconstruction: false
)";

template <class M>
std::vector<std::uint8_t> bytesOf(const M& m) {
  std::vector<std::uint8_t> b(static_cast<std::size_t>(m.getEncodedSize()));
  m.encode(b.data(), 0, static_cast<int>(b.size()));
  return b;
}

std::string configError(const std::string& yaml) {
  try {
    parseOnboardConfig(yaml, "onboard.yaml");
  } catch (const FormatError& e) {
    return e.what();
  }
  return "accepted";
}

/// The body at time t: along x at 0.5 m/s, turning at 0.4 rad/s, 1.2 m up.
Transform motion(TimeNs t) {
  const double s = secondsBetween(0, t);
  return bodyPose(Vec3(-1.0 + 0.5 * s, 0.2, 1.2), 0.4 * s);
}

struct Harness {
  OnboardConfig cfg = parseOnboardConfig(kConfig, "test");
  sim::BoxWorld world{sim::Aabb{Vec3(-3, -2, 0), Vec3(3, 2, 2.5)}};
  PinholeCamera camera{cfg.camera};
  TimeNs now = 0;
  std::map<std::string, std::vector<std::vector<std::uint8_t>>> sent;
  std::unique_ptr<OnboardCore> core;

  Harness() {
    world.addSolid(sim::Aabb{Vec3(1.0, -0.5, 0.0), Vec3(1.6, 0.5, 1.0)});
    make();
  }
  void make() {
    core = std::make_unique<OnboardCore>(
        cfg, [this](const char* ch, const std::vector<std::uint8_t>& b) { sent[ch].push_back(b); }, [this] { return now; });
  }
  void odometry(TimeNs stamp, const Transform& T) {
    msgs::Odometry o;
    o.stamp_ns = stamp;
    o.T_WB = T;
    const auto b = bytesOf(msgs::toMessage(o));
    core->onMessage(msgs::kOdometryChannel, b.data(), static_cast<int>(b.size()), now);
  }
  msgs::DepthFrame frame(TimeNs stamp) const {
    msgs::DepthFrame f;
    f.stamp_ns = stamp;
    f.camera = cfg.camera;
    f.depth_m = world.render(camera, motion(stamp) * camera.T_BC());
    f.no_return_is_far = true;
    return f;
  }
  void depth(const msgs::DepthFrame& f) {
    const auto b = bytesOf(msgs::toMessage(f));
    core->onMessage(msgs::kDepthChannel, b.data(), static_cast<int>(b.size()), now);
  }
  void vehicle() {
    vm::vehicle_state_t v;
    v.header = msgs::header(now, 0, "body");
    v.armed = true;
    v.offboard = true;
    v.landed = false;
    v.battery_voltage_v = 16.0;
    v.battery_fraction = 0.9;
    v.link_ok = true;
    v.link_age_s = 0.0;
    const auto b = bytesOf(v);
    core->onMessage(msgs::kVehicleChannel, b.data(), static_cast<int>(b.size()), now);
  }
  std::uint64_t dropped(const std::string& why) const {
    const auto c = core->counters();
    const auto it = c.depth_dropped.find(why);
    return it == c.depth_dropped.end() ? 0 : it->second;
  }
};

std::string mapBytes(const OccupancyMap& map) {
  std::ostringstream os;
  saveMap(map, os);
  return os.str();
}

}  // namespace

TEST(OnboardConfig, ErrorsNameTheLineAndTheKey) {
  EXPECT_EQ(configError("mission: {takeof_height_m: 1}").rfind("onboard.yaml, line 1: unknown mission setting 'takeof_height_m' (known: ", 0), 0u)
      << configError("mission: {takeof_height_m: 1}");
  EXPECT_NE(configError("planner: splat\nvehicle:\n  radius_m: wide\n").find("line 3: radius_m = 'wide' is not a finite number"),
            std::string::npos);
  EXPECT_NE(configError("mission: {odometry_timeout_s: 0}").find("odometry_timeout_s"), std::string::npos);
  EXPECT_NE(configError("link: canfd").find("link 'canfd' is unknown; known: lcm, mavlink, can"), std::string::npos);
  EXPECT_NE(configError("link: can\ncan: {node_id: 126}").find("can.node_id 126 outside [1, 125]"), std::string::npos);
  EXPECT_NE(configError("link: can\ncan: {serial_id: 16}").find("can.serial_id 16 outside [-16, 15]"), std::string::npos);
  EXPECT_NE(configError("link: can\ncan: {node_id: 10}").find("can.node_id and can.autopilot_node are both 10"),
            std::string::npos);
  EXPECT_NE(configError("can: {bitrate: 1000000}").find("unknown can setting 'bitrate'"), std::string::npos);
  {
    const OnboardConfig c = parseOnboardConfig(
        "link: can\ncan: {interface: can1, node_id: 50, autopilot_node: 11, serial_id: 2, baud: 921600}\n", "onboard.yaml");
    EXPECT_EQ(c.link, "can");
    EXPECT_EQ(c.can.interface, "can1");
    EXPECT_EQ(c.can.node.node_id, 50);
    EXPECT_EQ(c.can.tunnel.peer_node, 11);
    EXPECT_EQ(c.can.tunnel.serial_id, 2);
    EXPECT_EQ(c.can.tunnel.baudrate, 921600u);
  }
  EXPECT_NE(configError("clock: gps").find("clock 'gps' is unknown; known: monotonic, sim"), std::string::npos);
  EXPECT_NE(configError("link: mavlink\nmavlink: {autopilot: inav}").find("mavlink autopilot 'inav' is unknown"), std::string::npos);
  EXPECT_NE(configError("link: mavlink\nmavlink: {baud: 12345}").find("mavlink.baud 12345 is not a standard rate"), std::string::npos);
  EXPECT_NE(configError("link: mavlink\nmavlink: {sysid: 0}").find("mavlink.sysid 0 outside [1, 255]"), std::string::npos);
  EXPECT_NE(configError("link: mavlink\nmavlink: {signing_key: abc}").find("64 hexadecimal digits"), std::string::npos);
  EXPECT_NE(configError("link: mavlink\nmavlink: {require_signed: true}").find("require_signed without a signing key"),
            std::string::npos);
  EXPECT_NE(configError("link: mavlink\nmavlink: {transport: tcp}").find("mavlink.transport 'tcp' is unknown"), std::string::npos);
  EXPECT_NE(configError("mavlink: {parity: even}").find("unknown mavlink setting 'parity'"), std::string::npos);
  {
    const OnboardConfig m = parseOnboardConfig(
        "link: mavlink\nmavlink: {autopilot: ardupilot, transport: udp, bind_port: 14550, remote_port: 0, target_compid: 1,\n"
        "  signing_key: '" + std::string(64, 'a') + "', require_signed: true, arm: false}\n",
        "mavlink.yaml");
    EXPECT_EQ(m.link, "mavlink");
    EXPECT_EQ(m.mavlink.link.autopilot, links::Autopilot::kArduPilot);
    EXPECT_EQ(m.mavlink.transport, "udp");
    EXPECT_EQ(m.mavlink.udp.bind_port, 14550);
    EXPECT_EQ(m.mavlink.udp.remote_port, 0);
    ASSERT_TRUE(m.mavlink.link.signing_key.has_value());
    EXPECT_EQ(m.mavlink.link.signing_key->secret[31], 0xAA);
    EXPECT_TRUE(m.mavlink.link.require_signed);
    EXPECT_FALSE(m.mavlink.link.arm);
  }
  EXPECT_NE(configError("colour: red").find("unknown top-level setting 'colour'"), std::string::npos);
  EXPECT_NE(configError("map: {box_min_m: [0, 0, 0], box_max_m: [0.5, 5, 5]}").find("geofence"), std::string::npos);
  EXPECT_NE(configError("camera: {tilt_rad: 2}").find("camera.tilt_rad"), std::string::npos);
  EXPECT_NE(configError("mission: [1, 2]").find("mission must be a map of settings"), std::string::npos);
  const OnboardConfig c = parseOnboardConfig(kConfig, "ok");
  EXPECT_EQ(c.mapper.map.depth_pixels, DepthPixelPolicy::simulator());
  EXPECT_EQ(c.mission.box_max_W, Vec3(3, 2, 2.5));
  EXPECT_EQ(c.mission.exploration.planner_budget.max_iterations, 300u);
  EXPECT_EQ(parseOnboardConfig("", "empty").mapper.map.depth_pixels, DepthPixelPolicy::realSensor());
  EXPECT_EQ(parseOnboardConfig("", "empty").lcm_url, "udpm://239.255.76.67:7667?ttl=0&recv_buf_size=4194304");
}

TEST(OnboardCore, MapsEachFrameWithThePoseAtItsStamp) {
  // Odometry at 100 Hz, 3 ms off the depth stamps; the map equals the one integrated with the
  // exact poses at the depth stamps.
  Harness h;
  MapperConfig mc = h.cfg.mapper;
  Mapper reference(mc, h.camera);
  for (TimeNs t = 3 * kMs; t <= 1003 * kMs; t += 10 * kMs) h.odometry(t, motion(t));
  for (TimeNs t = 50 * kMs; t <= 950 * kMs; t += 50 * kMs) {
    const msgs::DepthFrame f = h.frame(t);
    h.depth(f);
    h.now = t + 5 * kMs;
    EXPECT_EQ(h.core->mapStep(h.now), 1u);
    reference.integrate(f.depth_m, motion(t) * h.camera.T_BC());
    reference.clearSphere(motion(t).translation(), h.cfg.mission.exploration.collision_radius_m);
  }
  EXPECT_EQ(h.core->counters().depth_integrated, 19u);
  EXPECT_TRUE(h.core->counters().depth_dropped.empty());
  EXPECT_GT(reference.map().numOccupied(), 1000u);
  EXPECT_EQ(mapBytes(h.core->map()), mapBytes(reference.map()));
}

// A planner with a map of its own (NBVP) gets the newest mapped frame on its own thread's
// step; one it had not taken yet is replaced and counted. Others get no copy at all.
TEST(OnboardCore, APlannersOwnMapGetsTheNewestFrameOnItsOwnStep) {
  Harness h;
  h.cfg.planner = "nbvp";
  h.make();
  for (TimeNs t = 0; t <= 400 * kMs; t += 10 * kMs) h.odometry(t, motion(t));
  auto mapFrame = [&](TimeNs t) {
    h.depth(h.frame(t));
    h.now = t + 5 * kMs;
    EXPECT_EQ(h.core->mapStep(h.now), 1u);
  };
  EXPECT_FALSE(h.core->plannerMapStep());  // nothing yet
  mapFrame(50 * kMs);
  mapFrame(100 * kMs);  // replaces the first, not taken
  EXPECT_TRUE(h.core->waitForPlannerFrame(0.0));
  EXPECT_TRUE(h.core->plannerMapStep());
  EXPECT_FALSE(h.core->plannerMapStep());
  EXPECT_FALSE(h.core->waitForPlannerFrame(0.01));
  mapFrame(150 * kMs);
  EXPECT_TRUE(h.core->plannerMapStep());
  EXPECT_EQ(h.core->counters().depth_integrated, 3u);
  EXPECT_EQ(h.core->counters().planner_map_frames, 3u);
  EXPECT_EQ(h.core->counters().planner_map_superseded, 1u);

  Harness splat;  // voxplore's own map only
  for (TimeNs t = 0; t <= 100 * kMs; t += 10 * kMs) splat.odometry(t, motion(t));
  splat.depth(splat.frame(50 * kMs));
  splat.now = 55 * kMs;
  EXPECT_EQ(splat.core->mapStep(splat.now), 1u);
  EXPECT_FALSE(splat.core->plannerMapStep());
  EXPECT_EQ(splat.core->counters().planner_map_frames, 0u);
}

TEST(OnboardCore, FramesWaitForLateOdometryAndAreDroppedWithoutIt) {
  Harness h;
  // Before any odometry: no pose.
  h.depth(h.frame(0));
  EXPECT_EQ(h.core->mapStep(0), 1u);
  EXPECT_EQ(h.dropped("no odometry at its stamp (empty)"), 1u);
  for (TimeNs t = 100 * kMs; t <= 200 * kMs; t += 10 * kMs) h.odometry(t, motion(t));
  // A frame newer than the odometry waits (depth_wait_s = 0.1 s) ...
  h.now = 250 * kMs;
  h.depth(h.frame(250 * kMs));
  EXPECT_EQ(h.core->mapStep(h.now), 0u);
  EXPECT_TRUE(h.core->depthPending());
  // ... and is mapped when its odometry arrives, reordered.
  h.odometry(260 * kMs, motion(260 * kMs));
  h.odometry(230 * kMs, motion(230 * kMs));
  h.odometry(240 * kMs, motion(240 * kMs));
  h.odometry(250 * kMs, motion(250 * kMs));
  h.odometry(220 * kMs, motion(220 * kMs));
  h.odometry(210 * kMs, motion(210 * kMs));
  h.now = 270 * kMs;
  EXPECT_EQ(h.core->mapStep(h.now), 1u);
  EXPECT_EQ(h.core->counters().depth_integrated, 1u);
  // One whose odometry never comes is dropped after the wait.
  h.now = 400 * kMs;
  h.depth(h.frame(400 * kMs));
  h.now = 450 * kMs;
  EXPECT_EQ(h.core->mapStep(h.now), 0u);
  h.now = 501 * kMs;
  EXPECT_EQ(h.core->mapStep(h.now), 1u);
  EXPECT_EQ(h.dropped("no odometry at its stamp (not yet)"), 1u);
  // One in a gap of the odometry (lost samples) and one older than the window.
  for (TimeNs t = 600 * kMs; t <= 2600 * kMs; t += 10 * kMs)
    if (t < 1000 * kMs || t > 1500 * kMs) h.odometry(t, motion(t));
  h.depth(h.frame(1200 * kMs));
  h.depth(h.frame(100 * kMs));
  h.now = 2600 * kMs;
  EXPECT_EQ(h.core->mapStep(h.now), 2u);
  EXPECT_EQ(h.dropped("no odometry at its stamp (gap)"), 1u);
  EXPECT_EQ(h.dropped("no odometry at its stamp (too old)"), 1u);
  EXPECT_EQ(h.core->counters().depth_integrated, 1u);
}

TEST(OnboardCore, RefusesFramesOfAnotherCameraOrConventionAndHostileBytes) {
  Harness h;
  for (TimeNs t = 0; t <= 300 * kMs; t += 10 * kMs) h.odometry(t, motion(t));
  msgs::DepthFrame f = h.frame(100 * kMs);
  f.camera.fx_px = 61.0;
  h.depth(f);
  f = h.frame(150 * kMs);
  f.no_return_is_far = false;
  h.depth(f);
  h.now = 300 * kMs;
  EXPECT_EQ(h.core->mapStep(h.now), 2u);
  EXPECT_EQ(h.dropped("camera differs from the configured one"), 1u);
  EXPECT_EQ(h.dropped("its no-return convention differs from the map's depth_pixels"), 1u);
  // Bytes: a frame whose sample count claims 2 GB, a truncated odometry message.
  std::vector<std::uint8_t> b = bytesOf(msgs::toMessage(h.frame(200 * kMs)));
  const std::size_t at = b.size() - 120 * 90 * 4 - 4;
  b[at] = 0x7f;
  h.core->onMessage(msgs::kDepthChannel, b.data(), static_cast<int>(b.size()), h.now);
  msgs::Odometry o;
  const std::vector<std::uint8_t> ob = bytesOf(msgs::toMessage(o));
  h.core->onMessage(msgs::kOdometryChannel, ob.data(), static_cast<int>(ob.size()) - 9, h.now);
  EXPECT_EQ(h.core->counters().messages_refused, 2u);
  EXPECT_EQ(h.dropped("refused: depth_image_t"), 1u);
  // The queue is bounded: the oldest frames go first.
  for (int i = 0; i < 10; ++i) h.depth(h.frame(200 * kMs));
  EXPECT_EQ(h.dropped("queue full (mapping behind)"), 6u);
}

TEST(OnboardCore, TheControlTickPublishesAndAcknowledges) {
  Harness h;
  for (int i = 0; i <= 150; ++i) {
    h.now = i * 10 * kMs;
    h.odometry(h.now, bodyPose(Vec3(0, 0, 0.4), 0.0));
    if (i % 5 == 0) {
      msgs::DepthFrame f = h.frame(h.now);
      f.depth_m = h.world.render(h.camera, bodyPose(Vec3(0, 0, 0.4), 0.0) * h.camera.T_BC());
      h.depth(f);
    }
    h.vehicle();
    h.core->mapStep(h.now);
    if (i % 2 == 0) h.core->controlStep(h.now);
  }
  EXPECT_EQ(h.core->state(), FlightState::kPreflight);
  vm::operator_command_t c;
  c.header = msgs::header(h.now, 1, "");
  c.command_id = 41;
  c.command = vm::operator_command_t::START;
  c.source = "test";
  auto b = bytesOf(c);
  h.core->onMessage(msgs::kCommandChannel, b.data(), static_cast<int>(b.size()), h.now);
  c.command_id = 42;
  c.command = 99;
  b = bytesOf(c);
  h.core->onMessage(msgs::kCommandChannel, b.data(), static_cast<int>(b.size()), h.now);
  h.now += 20 * kMs;
  h.odometry(h.now, bodyPose(Vec3(0, 0, 0.4), 0.0));
  h.vehicle();
  h.core->controlStep(h.now);
  ASSERT_EQ(h.sent[msgs::kCommandAckChannel].size(), 2u);
  vm::command_ack_t ack;
  std::string why;
  const auto& a0 = h.sent[msgs::kCommandAckChannel][0];
  ASSERT_TRUE(msgs::decode(a0.data(), static_cast<int>(a0.size()), &ack, &why)) << why;
  EXPECT_EQ(ack.command_id, 41);
  EXPECT_TRUE(ack.accepted) << ack.result;
  const auto& a1 = h.sent[msgs::kCommandAckChannel][1];
  ASSERT_TRUE(msgs::decode(a1.data(), static_cast<int>(a1.size()), &ack, &why));
  EXPECT_FALSE(ack.accepted);
  EXPECT_EQ(ack.result, "unknown command 99 (1 start .. 6 abort)");
  EXPECT_EQ(h.core->state(), FlightState::kTakeoff);
  // References at every tick: position references, now from the take-off.
  const auto& refs = h.sent[msgs::kReferenceChannel];
  ASSERT_EQ(refs.size(), 77u);
  vm::reference_t r;
  ASSERT_TRUE(msgs::decode(refs.back().data(), static_cast<int>(refs.back().size()), &r, &why));
  EXPECT_EQ(r.kind, vm::reference_t::KIND_POSITION);
  EXPECT_EQ(r.mission_state, "takeoff");
  // Status once a second and on the transition.
  ASSERT_GE(h.sent[msgs::kMissionChannel].size(), 3u);
  vm::mission_state_t s;
  const auto& last = h.sent[msgs::kMissionChannel].back();
  ASSERT_TRUE(msgs::decode(last.data(), static_cast<int>(last.size()), &s, &why));
  EXPECT_EQ(s.state, vm::mission_state_t::TAKEOFF);
  EXPECT_EQ(s.reason, "operator start");
  ASSERT_FALSE(h.sent[msgs::kMapChannel].empty());
}

TEST(OnboardReplay, ARecordedLogReplaysToTheSameMapTwice) {
  Harness h;
  const fs::path dir = fs::path(::testing::TempDir()) / "voxplore_onboard_replay";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string log_path = (dir / "flight.lcmlog").string();
  {
    lcm::LogFile log(log_path, "w");
    ASSERT_TRUE(log.good());
    std::int64_t n = 0;
    const auto write = [&](const char* ch, const std::vector<std::uint8_t>& b, TimeNs t) {
      lcm::LogEvent ev;
      ev.eventnum = n++;
      ev.timestamp = t / 1000;
      ev.channel = ch;
      ev.datalen = static_cast<std::int32_t>(b.size());
      ev.data = const_cast<std::uint8_t*>(b.data());
      log.writeEvent(&ev);
    };
    for (TimeNs t = 0; t <= 3000 * kMs; t += 10 * kMs) {
      msgs::Odometry o;
      o.stamp_ns = t;
      o.T_WB = motion(t);
      write(msgs::kOdometryChannel, bytesOf(msgs::toMessage(o)), t + 2 * kMs);
      if (t % (50 * kMs) == 0) write(msgs::kDepthChannel, bytesOf(msgs::toMessage(h.frame(t))), t + 8 * kMs);
    }
  }
  const ReplayResult r1 = replayLog(h.cfg, log_path, (dir / "a").string());
  const ReplayResult r2 = replayLog(h.cfg, log_path, (dir / "b").string());
  EXPECT_EQ(r1.events, 301u + 61u);
  EXPECT_EQ(r2.events, r1.events);
  EXPECT_EQ(r1.fed, r1.events);
  const auto read = [](const fs::path& p) {
    std::ifstream f(p, std::ios::binary);
    std::stringstream s;
    s << f.rdbuf();
    return s.str();
  };
  const std::string m1 = read(dir / "a" / "map.vxm"), m2 = read(dir / "b" / "map.vxm");
  ASSERT_GT(m1.size(), 1000u);
  EXPECT_EQ(m1, m2);
  EXPECT_NE(read(dir / "a" / "summary.json").find("\"depth_integrated\": 61"), std::string::npos) << read(dir / "a" / "summary.json");
  // The outputs match docs/outputs.md (the drop reasons are keys of their own).
  const auto docs = voxplore::testing::outputSchema(VOXPLORE_DOCS_DIR);
  std::vector<std::string> keys = voxplore::testing::jsonKeys(dir / "a" / "summary.json");
  keys.erase(std::remove_if(keys.begin(), keys.end(), [](const std::string& k) { return k.rfind("depth_dropped.", 0) == 0; }),
             keys.end());
  EXPECT_EQ(keys, voxplore::testing::expectedFields(docs.at("voxplore-onboard summary.json"), {"always"}));
  EXPECT_EQ(voxplore::testing::csvHeader(dir / "a" / "transitions.csv"),
            voxplore::testing::expectedFields(docs.at("voxplore-onboard transitions.csv"), {"always"}));
  EXPECT_THROW(replayLog(h.cfg, (dir / "missing.lcmlog").string(), (dir / "c").string()), Error);
  fs::remove_all(dir);
}

// The simulator's clock (clock: sim): it reads CLOCK_MONOTONIC until the first message, then
// the message's time advanced by at most 0.1 s while messages come; it refuses a time behind
// the newest and a bad rate factor; it never goes back; when the messages stop for 1 s of wall
// time it runs on by itself at the last rate factor.
TEST(RuntimeClock, FollowsTheSimulatorsClockHoldsAMomentAndRunsOnWhenItIsGone) {
  RuntimeClock mono(false);
  mono.onClock(5, 0.5);  // ignored on the monotonic clock
  EXPECT_EQ(mono.stats().messages, 0u);
  const TimeNs m0 = monotonicNow();
  EXPECT_GE(mono.now(), m0);

  RuntimeClock c(true);
  EXPECT_GE(c.now(), m0);  // monotonic before the first message
  const TimeNs t0 = monotonicNow() + 3'000'000'000;  // the simulator's time, 3 s ahead
  c.onClock(t0, 0.5);
  const TimeNs a = c.now();
  EXPECT_GE(a, t0);
  EXPECT_LE(a, t0 + RuntimeClock::kHoldAhead);
  c.onClock(t0 - 1, 0.5);  // behind: refused
  c.onClock(t0 + 10, std::nan(""));
  c.onClock(t0 + 10, 0.0);
  c.onClock(t0 + 10, 1e9);
  c.countRefused();
  EXPECT_EQ(c.stats().refused, 5u);
  EXPECT_EQ(c.stats().messages, 1u);
  // A simulator stalled for 0.4 s of wall time (0.2 s of its own): this clock stops 0.1 s ahead.
  std::this_thread::sleep_for(std::chrono::milliseconds(400));
  const TimeNs b = c.now();
  EXPECT_EQ(b, t0 + RuntimeClock::kHoldAhead);
  // A message behind what was read: the clock waits for it, it does not go back.
  c.onClock(t0 + 50'000'000, 0.01);  // (slow: 5 s of wall time to reach what was read)
  EXPECT_EQ(c.now(), b);
  c.onClock(t0 + 200'000'000, 0.5);
  EXPECT_GE(c.now(), t0 + 200'000'000);
  EXPECT_EQ(c.stats().messages, 3u);
  // Gone: after 1 s of silence the clock runs on at 0.5, past the hold.
  std::this_thread::sleep_for(std::chrono::milliseconds(1200));
  const TimeNs d = c.now();
  EXPECT_EQ(c.stats().source_lost, 1u);
  EXPECT_GE(d, t0 + 200'000'000 + 600'000'000);  // ≥ 1.2 s × 0.5
  EXPECT_EQ(c.stats().rate_factor, 0.5);
  // sleepUntil on the running clock returns once it is reached, or at once when stopped.
  std::atomic<bool> running{true};
  c.sleepUntil(d + 20'000'000, running);
  EXPECT_GE(c.now(), d + 20'000'000);
  running = false;
  c.sleepUntil(d + 100'000'000'000, running);
  EXPECT_LT(c.now(), d + 100'000'000'000);
  // Messages again: followed again (no longer lost).
  const TimeNs e = c.now() + 1'000'000'000;
  c.onClock(e, 2.0);
  EXPECT_GE(c.now(), e);
  EXPECT_LE(c.now(), e + RuntimeClock::kHoldAhead);
}
