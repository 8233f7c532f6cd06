// The full mission and its failsafes (FlightSupervisor, docs/onboard.md): the flight from
// PREFLIGHT to LANDED, every failsafe injected and reaching its documented state within its
// documented time, the operator's commands, and the geofence over random references.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "voxplore/core/error.hpp"
#include "voxplore/mission/flight_supervisor.hpp"

using namespace voxplore;

namespace {

constexpr TimeNs kMs = 1000000;


/// A vehicle that follows the commanded reference exactly (its centre never below the
/// ground at z = 0.1), odometry at 100 Hz, depth at 20 Hz, the link's state at 100 Hz, and a
/// planner answering each request `plan_delay_ms` later: `planned` trajectories of 1 m
/// each, then "exploration complete". Each stream can be cut.
struct Flight {
  FlightSupervisorConfig cfg;
  std::optional<FlightSupervisor> sup;
  TimeNs t = 0;
  Vec3 p_W = Vec3(0, 0, 0.1);  // on the ground
  double yaw = 0.0;
  bool odometry = true, depth = true, link = true, link_ok = true, armed = true, in_control = true;
  std::string mode = "OFFBOARD";
  double battery = 0.9;
  int planned = 2;
  int plan_delay_ms = 100;
  bool return_paths = true;
  std::optional<PlanningRequest> plan_req;
  TimeNs plan_at = 0;
  std::optional<ReturnRequest> return_req;
  TimeNs return_at = 0;
  int returns_asked = 0;
  FlightOutput last;
  bool outside_fence = false;   // a commanded reference left the fence
  std::function<PlanResult(const PlanningRequest&)> planner;

  Flight() {
    cfg.box_min_W = Vec3(-5, -5, 0);
    cfg.box_max_W = Vec3(5, 5, 3);
    cfg.exploration.max_failed_iterations = 3;
  }
  FlightSupervisor& s() { return *sup; }
  void make() { sup.emplace(cfg); }

  PlanResult answer(const PlanningRequest& r) {
    if (planner) return planner(r);
    PlanResult res;
    if (planned-- > 0) {
      res.status = PlanResult::Status::kPlanned;
      res.trajectory.push_back(MinSnapTrajectory::plan({r.p_W, r.p_W + Vec3(1, 0, 0)}, {r.yaw_rad, r.yaw_rad}, cfg.exploration.limits));
    } else {
      res.status = PlanResult::Status::kExplorationComplete;
    }
    return res;
  }

  /// One 10 ms tick.
  void tick() {
    t += 10 * kMs;
    if (odometry) s().onOdometry(t, bodyPose(p_W, yaw));
    if (depth && (t / kMs) % 50 == 0) s().onDepth(t);
    if (link) {
      VehicleStatus v;
      v.link_ok = link_ok;
      v.armed = armed;
      v.battery_fraction = battery;
      v.in_control = in_control;
      v.mode = mode;
      s().onVehicle(t, v);
    }
    if (plan_req && t >= plan_at) {
      const PlanningRequest r = *plan_req;
      plan_req.reset();
      s().onPlan(answer(r), t);
    }
    if (return_req && t >= return_at) {
      const ReturnRequest r = *return_req;
      return_req.reset();
      std::vector<MinSnapTrajectory> path;
      if (return_paths) path.push_back(MinSnapTrajectory::plan({r.p_W, r.to_W}, {r.yaw_rad, r.yaw_rad}, cfg.exploration.limits));
      s().onReturnPath(return_paths, path, return_paths ? "" : "no path in the test", t);
    }
    last = s().update(t);
    if (last.planning) {
      plan_req = last.planning;
      plan_at = t + plan_delay_ms * kMs;
    }
    if (last.return_path) {
      return_req = last.return_path;
      return_at = t + 50 * kMs;
      ++returns_asked;
    }
    if (last.command && s().state() != FlightState::kPreflight) {  // on the ground until take-off
      const bool near_ground = s().state() == FlightState::kTakeoff || s().state() == FlightState::kLand ||
                               s().state() == FlightState::kPreflight;
      const Geofence& f = s().geofence();
      if (!(near_ground ? f.containsNearGround(last.reference.p_W) : f.contains(last.reference.p_W)))
        outside_fence = true;
      p_W = last.reference.p_W;
      p_W.z() = std::max(p_W.z(), 0.1);
      yaw = last.reference.yaw_rad;
    }
  }
  /// Ticks until the state is `want` (true) or `limit_s` pass (false).
  bool until(FlightState want, double limit_s) {
    const TimeNs end = t + nanoseconds(limit_s);
    while (t < end) {
      tick();
      if (s().state() == want) return true;
    }
    return s().state() == want;
  }
  /// Explores until the vehicle is more than 1.5 m from the start pose.
  void flyAway() {
    for (int i = 0; i < 10000 && (p_W - s().start_W()).norm() <= 1.5; ++i) tick();
    ASSERT_GT((p_W - s().start_W()).norm(), 1.5);
    ASSERT_EQ(s().state(), FlightState::kExplore);
  }
  /// Streams for a second, then START.
  void startAndReach(FlightState want, double limit_s = 120.0) {
    for (int i = 0; i < 100; ++i) tick();
    const CommandAck ack = s().onCommand(t, OperatorCommand::kStart);
    ASSERT_TRUE(ack.accepted) << ack.result;
    ASSERT_TRUE(until(want, limit_s)) << "reached " << s().stateName() << ": " << s().reason();
  }
};

/// When the supervisor last entered `state` (-1: never).
TimeNs enteredAt(const FlightSupervisor& s, FlightState state) {
  TimeNs t = -1;
  for (const FlightTransition& tr : s.transitions())
    if (tr.to == state) t = tr.t_ns;
  return t;
}

std::vector<FlightState> statesOf(const FlightSupervisor& s) {
  std::vector<FlightState> v;
  for (const FlightTransition& tr : s.transitions()) v.push_back(tr.to);
  return v;
}

}  // namespace

TEST(FlightSupervisor, FliesTheWholeMissionFromPreflightToLanded) {
  Flight f;
  f.make();
  // Nothing has arrived: every check fails, and START is refused with the reasons.
  const std::vector<std::string> p0 = f.s().preflightProblems(0);
  ASSERT_EQ(p0.size(), 3u);
  EXPECT_EQ(p0[0], "no state from the flight controller yet");
  const CommandAck early = f.s().onCommand(0, OperatorCommand::kStart);
  EXPECT_FALSE(early.accepted);
  EXPECT_NE(early.result.find("no odometry yet"), std::string::npos) << early.result;
  // Streaming for half a second: the rates are still below the minimum.
  for (int i = 0; i < 50; ++i) f.tick();
  EXPECT_EQ(f.s().state(), FlightState::kPreflight);
  EXPECT_TRUE(f.last.command);  // a setpoint stream at the vehicle's pose (offboard needs one)
  EXPECT_NEAR((f.last.reference.p_W - Vec3(0, 0, 0.1)).norm(), 0.0, 1e-12);
  f.startAndReach(FlightState::kLanded, 300.0);
  EXPECT_EQ(statesOf(f.s()), (std::vector<FlightState>{FlightState::kTakeoff, FlightState::kInitSpin, FlightState::kExplore,
                                                       FlightState::kReturn, FlightState::kLand, FlightState::kLanded}));
  EXPECT_EQ(f.s().transitions()[3].reason, "exploration complete: returning");
  EXPECT_EQ(f.s().transitions()[4].reason, "back at the start: landing");
  EXPECT_EQ(f.s().transitions()[5].reason, "landed");
  EXPECT_EQ(f.s().exploration().iterations(), 3u);  // two flights, then "complete"
  EXPECT_EQ(f.returns_asked, 1);
  // It went up to the start pose 1 m above the ground and came back down where it started.
  EXPECT_NEAR((f.s().start_W() - Vec3(0, 0, 1.1)).norm(), 0.0, 1e-12);
  EXPECT_NEAR(f.p_W.x(), 0.0, 1e-6);
  EXPECT_NEAR(f.p_W.y(), 0.0, 1e-6);
  EXPECT_DOUBLE_EQ(f.p_W.z(), 0.1);
  EXPECT_FALSE(f.last.command);
  EXPECT_TRUE(f.last.disarm);
  EXPECT_FALSE(f.outside_fence);
  EXPECT_EQ(f.s().geofenceClamps(), 0u);
}

TEST(FlightSupervisor, AutoStartWaitsForArming) {
  Flight f;
  f.cfg.auto_start = true;
  f.armed = false;
  f.make();
  for (int i = 0; i < 300; ++i) f.tick();
  EXPECT_EQ(f.s().state(), FlightState::kPreflight);
  f.armed = true;
  f.tick();
  EXPECT_EQ(f.s().state(), FlightState::kTakeoff);
  EXPECT_EQ(f.s().transitions().back().reason, "auto start");
}

TEST(FlightSupervisor, PreflightRefusesAVehicleOutsideTheGeofence) {
  Flight f;
  f.p_W = Vec3(4.9, 0, 0.1);  // inside the box, not inside the box minus the 0.3 m radius
  f.make();
  for (int i = 0; i < 100; ++i) f.tick();
  const std::vector<std::string> p = f.s().preflightProblems(f.t);
  ASSERT_EQ(p.size(), 1u);
  EXPECT_EQ(p[0].rfind("the vehicle at (4.90, 0.00, 0.10) is outside the geofence", 0), 0u) << p[0];
  EXPECT_FALSE(f.s().onCommand(f.t, OperatorCommand::kStart).accepted);
}

TEST(FlightSupervisor, LinkLostStopsCommandingAtOnce) {
  Flight f;
  f.make();
  f.startAndReach(FlightState::kExplore);
  f.link_ok = false;  // the link reports its heartbeats lost
  f.tick();
  EXPECT_EQ(f.s().state(), FlightState::kAborted);
  EXPECT_EQ(f.s().reason(), "flight-controller link lost: commanding nothing");
  EXPECT_FALSE(f.last.command);
}

TEST(FlightSupervisor, TakeOffWaitsForCompanionControlAndLeavingItStopsCommanding) {
  Flight f;
  f.cfg.auto_start = true;
  f.in_control = false;  // armed, but not yet in OFFBOARD
  f.mode = "POSCTL";
  f.make();
  for (int i = 0; i < 300; ++i) f.tick();
  EXPECT_EQ(f.s().state(), FlightState::kPreflight);
  EXPECT_TRUE(f.last.command);  // the hover setpoint streams meanwhile (PX4 needs it first)
  f.in_control = true;
  f.mode = "OFFBOARD";
  f.tick();
  EXPECT_EQ(f.s().state(), FlightState::kTakeoff);
  ASSERT_TRUE(f.until(FlightState::kExplore, 60.0));
  f.in_control = false;  // the pilot switches to position control
  f.mode = "POSCTL";
  f.tick();
  EXPECT_EQ(f.s().state(), FlightState::kAborted);
  EXPECT_EQ(f.s().reason(), "the flight controller left companion control for POSCTL (the pilot or its failsafe took over): commanding nothing");
  EXPECT_FALSE(f.last.command);
}

TEST(FlightSupervisor, ArmingIsAskedForOnlyBetweenTheStartAndTheTakeOff) {
  Flight f;
  f.armed = false;
  f.make();
  for (int i = 0; i < 100; ++i) f.tick();
  EXPECT_FALSE(f.last.arm);  // no START yet
  ASSERT_TRUE(f.s().onCommand(f.t, OperatorCommand::kStart).accepted);
  f.tick();
  EXPECT_EQ(f.s().state(), FlightState::kPreflight);
  EXPECT_TRUE(f.last.arm);
  f.depth = false;  // a preflight check fails: no arming
  for (int i = 0; i < 150; ++i) f.tick();
  EXPECT_FALSE(f.last.arm);
  f.depth = true;
  for (int i = 0; i < 100; ++i) f.tick();
  EXPECT_TRUE(f.last.arm);
  f.armed = true;
  f.tick();
  EXPECT_EQ(f.s().state(), FlightState::kTakeoff);
  EXPECT_FALSE(f.last.arm);
  ASSERT_TRUE(f.until(FlightState::kLanded, 300.0)) << f.s().reason();
  EXPECT_FALSE(f.last.arm);
}

TEST(FlightSupervisor, ASilentLinkAbortsAfterItsTimeout) {
  Flight f;
  f.make();
  f.startAndReach(FlightState::kExplore);
  f.link = false;
  const TimeNs cut = f.t;
  ASSERT_TRUE(f.until(FlightState::kAborted, 2.0));
  const double after = secondsBetween(cut, f.t);
  EXPECT_GT(after, f.cfg.link_timeout_s);
  EXPECT_LE(after, f.cfg.link_timeout_s + 0.011);
  EXPECT_FALSE(f.last.command);
}

TEST(FlightSupervisor, StaleOdometryHoldsThenLands) {
  Flight f;
  f.make();
  f.startAndReach(FlightState::kExplore);
  f.odometry = false;
  const TimeNs cut = f.t;
  ASSERT_TRUE(f.until(FlightState::kHold, 1.0));
  EXPECT_GT(secondsBetween(cut, f.t), f.cfg.odometry_timeout_s);
  EXPECT_LE(secondsBetween(cut, f.t), f.cfg.odometry_timeout_s + 0.011);
  EXPECT_NE(f.s().reason().find("odometry stale"), std::string::npos) << f.s().reason();
  const Vec3 held = f.last.reference.p_W;
  const TimeNs hold_t = f.t;
  ASSERT_TRUE(f.until(FlightState::kLand, 10.0));
  EXPECT_NEAR(secondsBetween(hold_t, f.t), f.cfg.odometry_land_s, 0.011);
  EXPECT_NEAR((f.last.reference.p_W.head<2>() - held.head<2>()).norm(), 0.0, 1e-9);  // straight down
  // Without odometry the landing ends after the descent and a margin.
  ASSERT_TRUE(f.until(FlightState::kLanded, 30.0)) << f.s().reason();
  EXPECT_FALSE(f.outside_fence);
}

TEST(FlightSupervisor, OdometryThatComesBackInTimeResumesTheExploration) {
  Flight f;
  f.make();
  f.startAndReach(FlightState::kExplore);
  f.odometry = false;
  ASSERT_TRUE(f.until(FlightState::kHold, 1.0));
  for (int i = 0; i < 50; ++i) f.tick();  // 0.5 s of hold
  f.odometry = true;
  const TimeNs back = f.t;
  ASSERT_TRUE(f.until(FlightState::kExplore, 5.0)) << f.s().reason();
  EXPECT_NEAR(secondsBetween(back, f.t), f.cfg.recover_s, 0.021);
  EXPECT_EQ(f.s().reason(), "the hold's causes cleared: resuming");
}

TEST(FlightSupervisor, AJumpingEstimateHolds) {
  Flight f;
  f.make();
  f.startAndReach(FlightState::kExplore);
  f.s().onOdometry(f.t + 5 * kMs, bodyPose(f.p_W + Vec3(0.8, 0, 0), f.yaw));  // 0.8 m in 5 ms
  f.tick();
  EXPECT_EQ(f.s().state(), FlightState::kHold);
  EXPECT_NE(f.s().reason().find("odometry jumped more than 0.50 m"), std::string::npos) << f.s().reason();
  // The estimate jumped back as well; healthy after recover_s, then clear for recover_s.
  ASSERT_TRUE(f.until(FlightState::kExplore, 5.0)) << f.s().reason();
}

TEST(FlightSupervisor, StaleDepthHoldsAndResumesOrReturns) {
  Flight f;
  f.make();
  f.startAndReach(FlightState::kExplore);
  f.depth = false;
  const TimeNs cut = f.t;  // the last frame is at most 50 ms older
  ASSERT_TRUE(f.until(FlightState::kHold, 3.0));
  EXPECT_GT(secondsBetween(cut, f.t), f.cfg.depth_timeout_s - 0.05);
  EXPECT_LE(secondsBetween(cut, f.t), f.cfg.depth_timeout_s + 0.011);
  f.depth = true;
  ASSERT_TRUE(f.until(FlightState::kExplore, 3.0));
  // Cut for good: HOLD, then RETURN after depth_return_s.
  f.depth = false;
  ASSERT_TRUE(f.until(FlightState::kHold, 3.0));
  const TimeNs hold_t = f.t;
  ASSERT_TRUE(f.until(FlightState::kReturn, 10.0));
  EXPECT_NEAR(secondsBetween(hold_t, f.t), f.cfg.depth_return_s, 0.011);
  EXPECT_NE(f.s().reason().find("returning through the known map"), std::string::npos);
  // Returning and landing need no depth.
  ASSERT_TRUE(f.until(FlightState::kLanded, 60.0)) << f.s().reason();
}

TEST(FlightSupervisor, TheTimeBudgetReturns) {
  Flight f;
  f.cfg.time_budget_s = 20.0;
  f.planned = 1000;  // never complete
  f.make();
  f.startAndReach(FlightState::kExplore);
  const TimeNs takeoff = f.s().transitions().front().t_ns;
  ASSERT_TRUE(f.until(FlightState::kReturn, 60.0));
  EXPECT_NEAR(secondsBetween(takeoff, f.t), 20.0, 0.011);
  EXPECT_EQ(f.s().reason(), "time budget of 20 s spent: returning");
  ASSERT_TRUE(f.until(FlightState::kLanded, 60.0));
  EXPECT_FALSE(f.outside_fence);
}

TEST(FlightSupervisor, ALowBatteryReturnsAndAnEmptyOneLands) {
  Flight f;
  f.planned = 1000;
  f.make();
  f.startAndReach(FlightState::kExplore);
  f.flyAway();
  f.battery = 0.25;
  f.tick();
  EXPECT_EQ(f.s().state(), FlightState::kReturn);
  EXPECT_EQ(f.s().reason(), "battery at 25 %, below 30 %: returning");
  f.battery = 0.1;
  f.tick();
  EXPECT_EQ(f.s().state(), FlightState::kLand);
  EXPECT_EQ(f.s().reason(), "battery at 10 %, below 15 %: landing here");
}

TEST(FlightSupervisor, APlannerFaultHoldsThenReturns) {
  Flight f;
  f.planned = 1000;
  f.make();
  f.startAndReach(FlightState::kExplore);
  f.flyAway();
  f.s().onPlannerFault(f.t, "std::bad_alloc");
  f.tick();
  EXPECT_EQ(f.s().state(), FlightState::kHold);
  EXPECT_EQ(f.s().reason(), "planner fault (std::bad_alloc): holding, then returning");
  const TimeNs hold_t = f.t;
  ASSERT_TRUE(f.until(FlightState::kReturn, 5.0)) << f.s().stateName() << ": " << f.s().reason();
  EXPECT_NEAR(secondsBetween(hold_t, f.t), f.cfg.planner_hold_s, 0.011);
}

TEST(FlightSupervisor, RepeatedNoPlanHoldsThenReturns) {
  Flight f;
  f.planner = [](const PlanningRequest&) { return PlanResult{}; };  // kFailed, every time
  f.make();
  f.startAndReach(FlightState::kHold, 120.0);
  EXPECT_EQ(f.s().reason(), "the exploration ended (planner failed): holding, then returning");
  EXPECT_EQ(f.s().exploration().iterations(), 3u);  // max_failed_iterations
  const TimeNs hold_t = f.t;
  // It never left the start pose: RETURN finds it there and lands at once.
  ASSERT_TRUE(f.until(FlightState::kLand, 5.0));
  EXPECT_NEAR(secondsBetween(hold_t, enteredAt(f.s(), FlightState::kReturn)), f.cfg.planner_hold_s, 0.011);
  EXPECT_EQ(f.s().reason(), "back at the start: landing");
  EXPECT_EQ(f.returns_asked, 0);
}

TEST(FlightSupervisor, AStuckThreadHoldsThenLands) {
  Flight f;
  f.planned = 1000;
  f.make();
  f.startAndReach(FlightState::kExplore);
  f.s().onWatchdog(f.t, "mapping", true);
  f.tick();
  EXPECT_EQ(f.s().state(), FlightState::kHold);
  EXPECT_EQ(f.s().reason(), "thread 'mapping' is stuck: holding");
  for (int i = 0; i < 100; ++i) f.tick();
  f.s().onWatchdog(f.t, "mapping", false);  // alive again after 1 s
  ASSERT_TRUE(f.until(FlightState::kExplore, 3.0));
  f.s().onWatchdog(f.t, "planning", true);
  f.tick();
  const TimeNs hold_t = f.t;
  ASSERT_TRUE(f.until(FlightState::kLand, 10.0));
  EXPECT_NEAR(secondsBetween(hold_t, f.t), f.cfg.watchdog_land_s, 0.011);
  EXPECT_EQ(f.s().reason(), "thread 'planning' is stuck for over 5.0 s: landing");
}

TEST(FlightSupervisor, NoReturnPathLandsWhereItIs) {
  Flight f;
  f.return_paths = false;
  f.make();
  f.startAndReach(FlightState::kReturn, 120.0);
  ASSERT_TRUE(f.until(FlightState::kLand, 10.0));
  EXPECT_EQ(f.returns_asked, 3);
  EXPECT_EQ(f.s().reason(), "no return path after 3 attempts (no path in the test): landing here");
}

TEST(FlightSupervisor, OperatorCommandsAreObeyedAndAcknowledged) {
  Flight f;
  f.planned = 1000;
  f.make();
  EXPECT_EQ(f.s().onCommand(0, OperatorCommand::kPause).result, "nothing to pause (preflight)");
  EXPECT_FALSE(f.s().onCommand(0, OperatorCommand::kResume).accepted);
  f.startAndReach(FlightState::kExplore);
  EXPECT_EQ(f.s().onCommand(f.t, OperatorCommand::kStart).result, "already started (explore)");
  CommandAck a = f.s().onCommand(f.t, OperatorCommand::kPause);
  EXPECT_TRUE(a.accepted);
  EXPECT_EQ(f.s().state(), FlightState::kHold);
  const Vec3 held = f.s().transitions().back().reason == "operator pause" ? f.last.reference.p_W : Vec3::Constant(NAN);
  for (int i = 0; i < 500; ++i) f.tick();  // paused for 5 s: it stays
  EXPECT_EQ(f.s().state(), FlightState::kHold);
  EXPECT_NEAR((f.last.reference.p_W - held).norm(), 0.0, 0.1);
  a = f.s().onCommand(f.t, OperatorCommand::kResume);
  EXPECT_TRUE(a.accepted);
  EXPECT_EQ(a.result, "resuming explore");
  f.tick();
  EXPECT_EQ(f.s().state(), FlightState::kExplore);
  a = f.s().onCommand(f.t, OperatorCommand::kReturn);
  EXPECT_TRUE(a.accepted);
  EXPECT_EQ(f.s().state(), FlightState::kReturn);
  EXPECT_EQ(f.s().reason(), "operator return");
  a = f.s().onCommand(f.t, OperatorCommand::kLand);
  EXPECT_TRUE(a.accepted);
  EXPECT_EQ(f.s().state(), FlightState::kLand);
  EXPECT_EQ(f.s().onCommand(f.t, OperatorCommand::kReturn).result, "landing");
  a = f.s().onCommand(f.t, OperatorCommand::kAbort);
  EXPECT_TRUE(a.accepted);
  EXPECT_EQ(f.s().state(), FlightState::kAborted);
  f.tick();
  EXPECT_FALSE(f.last.command);
  EXPECT_EQ(f.s().onCommand(f.t, OperatorCommand::kAbort).result, "already aborted");
}

TEST(FlightSupervisor, NoCommandedReferenceLeavesTheGeofence) {
  // A planner gone wrong: 10 000 random references, most of them far outside the box, some
  // not finite, flown as trajectories.
  Flight f;
  std::mt19937_64 rng(12345);
  std::uniform_real_distribution<double> u(-20.0, 20.0);
  f.planner = [&](const PlanningRequest& r) {
    PlanResult res;
    res.status = PlanResult::Status::kPlanned;
    const Vec3 to(u(rng), u(rng), u(rng));
    res.trajectory.push_back(MinSnapTrajectory::plan({r.p_W, to}, {r.yaw_rad, r.yaw_rad}, f.cfg.exploration.limits));
    return res;
  };
  f.plan_delay_ms = 10;
  f.make();
  f.startAndReach(FlightState::kExplore);
  for (int i = 0; i < 10000; ++i) f.tick();
  EXPECT_FALSE(f.outside_fence);
  EXPECT_GT(f.s().geofenceClamps(), 1000u);  // it was tried
  // The fence itself over random references, with non-finite ones among them.
  const Geofence fence(Vec3(-5, -5, 0), Vec3(5, 5, 3), 0.3);
  std::uniform_int_distribution<int> pick(0, 9);
  const FlatReference fallback = FlatReference::hover(Vec3(0, 0, 1));
  int clamped = 0;
  for (int i = 0; i < 10000; ++i) {
    FlatReference r;
    r.p_W = Vec3(u(rng), u(rng), u(rng));
    r.v_W = Vec3(u(rng), u(rng), u(rng));
    if (pick(rng) == 0) r.p_W[pick(rng) % 3] = NAN;
    const bool ground = pick(rng) < 3;
    clamped += fence.clamp(&r, fallback, ground);
    ASSERT_TRUE(ground ? fence.containsNearGround(r.p_W) : fence.contains(r.p_W)) << r.p_W.transpose();
    ASSERT_TRUE(r.allFinite());
  }
  EXPECT_GT(clamped, 9000);
}

TEST(FlightSupervisor, TheGeofenceStopsAtTheFenceOnClampedAxes) {
  const Geofence fence(Vec3(-5, -5, 0), Vec3(5, 5, 3), 0.3);
  FlatReference r;
  r.p_W = Vec3(6, 1, 1);
  r.v_W = Vec3(1, 1, 0);
  EXPECT_TRUE(fence.clamp(&r, r));
  EXPECT_EQ(r.p_W, Vec3(4.7, 1, 1));
  EXPECT_EQ(r.v_W, Vec3(0, 1, 0));
  r.p_W = Vec3(0, 0, 0.1);
  EXPECT_FALSE(fence.clamp(&r, r, true));  // the ground is inside while landing
  EXPECT_TRUE(fence.clamp(&r, r, false));
  EXPECT_DOUBLE_EQ(r.p_W.z(), 0.3);
  EXPECT_THROW(Geofence(Vec3(0, 0, 0), Vec3(0.5, 5, 5), 0.3), InvalidArgument);
}

TEST(FlightSupervisor, BadSettingsAreRefusedByName) {
  const auto message = [](const std::function<void(FlightSupervisorConfig&)>& edit) {
    FlightSupervisorConfig c;
    edit(c);
    try {
      c.validate();
    } catch (const InvalidArgument& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_NE(message([](auto& c) { c.odometry_timeout_s = 0; }).find("odometry_timeout_s"), std::string::npos);
  EXPECT_NE(message([](auto& c) { c.battery_land_fraction = 0.5; }).find("battery_land_fraction"), std::string::npos);
  EXPECT_NE(message([](auto& c) { c.takeoff_height_m = 5; }).find("takeoff_height_m"), std::string::npos);
  EXPECT_NE(message([](auto& c) { c.box_max_W.x() = NAN; }).find("not finite"), std::string::npos);
  EXPECT_EQ(message([](auto&) {}), "accepted");
}
