// Rapid frontier exploration (RapidPlanner) on hand-built maps: the velocity towards a
// frontier in view at the distance-scaled speed, the least change of velocity, the fallback to
// Classic and the brake, and, flown through the mission, a wall appearing ahead stops it short
// of contact.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <optional>
#include <random>
#include <string>

#include "voxplore/core/distance_field.hpp"
#include "voxplore/core/error.hpp"
#include "voxplore/core/math.hpp"
#include "voxplore/core/occupancy_map.hpp"
#include "voxplore/core/random.hpp"
#include "hand_built_maps.hpp"
#include "voxplore/mission/mission.hpp"
#include "voxplore/planning/builtin_planners.hpp"
#include "voxplore/planning/planners/rapid_planner.hpp"

namespace voxplore {
namespace {

using testing::fillBox;

/// A 20 × 8 × 3 m hall known free up to x = free_to_x, unknown beyond.
struct Hall {
  OccupancyMap map;
  DistanceField edf{2.0};
  explicit Hall(double free_to_x) : map(config()) {
    fillBox(map, Vec3(0, 0, 0), Vec3(free_to_x, 8, 3), VoxelState::kFree);
    map.commitUpdate();
    edf.computeFull(map);
  }
  static MapConfig config() { return testing::boxMapConfig(Vec3(0, 0, 0), Vec3(20, 8, 3)); }
  void refresh() {
    map.commitUpdate();
    edf.computeFull(map);
  }
};

PlanningContext contextAt(const Hall& h, const Vec3& p, double yaw) {
  PlanningContext ctx;
  ctx.map = &h.map;
  ctx.distance_field = &h.edf;
  ctx.p_W = p;
  ctx.yaw_rad = yaw;
  ctx.collision_radius_m = 0.3;
  return ctx;
}

TEST(RapidPlanner, FliesTowardsAFrontierAheadAtTheDistanceScaledSpeed) {
  const Hall hall(4.0);  // the frontier sheet 3 m ahead of the vehicle (at a voxel centre)
  RapidPlanner planner;
  const Vec3 p(1.05, 4.05, 1.55);
  const PlanningContext ctx = contextAt(hall, p, 0.0);
  const PlanResult r = planner.plan(ctx);
  ASSERT_EQ(r.status, PlanResult::Status::kPlanned) << r.reason;
  ASSERT_TRUE(r.velocity.has_value());
  EXPECT_TRUE(r.trajectory.empty());
  EXPECT_EQ(r.replan_period_s, RapidPlannerConfig{}.replan_period_s);
  const Vec3 goal = r.path_W.back();
  EXPECT_TRUE(hall.map.isFrontier(hall.map.voxelAt(goal)));
  // At rest the least change of velocity is from full speed along the heading: the frontier
  // straight ahead, at v_max · d / d_max (the stop within the free length does not bind here).
  const double d = (goal - p).norm();
  EXPECT_NEAR(d, 4.05 - 1.05, 1e-9);
  const double speed = ctx.limits.v_max * d / ctx.camera.d_max_m;
  EXPECT_NEAR(r.velocity->v_W.norm(), speed, 1e-9);
  EXPECT_LT((r.velocity->v_W.normalized() - (goal - p).normalized()).norm(), 1e-9);
  EXPECT_NEAR(r.velocity->yaw_rad, 0.0, 1e-9);
  // Moving sideways at 1 m/s, it keeps most of that velocity: a frontier ahead-left, not the
  // one straight ahead.
  PlanningContext moving = ctx;
  moving.in_flight = true;
  moving.start.p = p;
  moving.start.v = Vec3(0.0, 1.0, 0.0);
  const PlanResult m = planner.plan(moving);
  ASSERT_TRUE(m.velocity.has_value()) << m.reason;
  EXPECT_GT(m.velocity->v_W.y(), 0.3);
  EXPECT_LT((m.velocity->v_W - moving.start.v).norm(), (r.velocity->v_W - moving.start.v).norm());
}

TEST(RapidPlanner, FarFrontiersAreFlownAtFullSpeedOnlyWhereItCanStop) {
  // Frontier 5.5 m ahead (beyond the range: not in view) and 4.6 m ahead: full speed scaled
  // by 4.6 / 5; a wall 1.5 m ahead leaves only what can be stopped in before it.
  Hall open(5.6);
  RapidPlanner planner;
  const Vec3 p(1.0, 4.0, 1.5);
  const PlanningContext ctx = contextAt(open, p, 0.0);
  const PlanResult r = planner.plan(ctx);
  ASSERT_TRUE(r.velocity.has_value()) << r.reason;
  const double d = (r.path_W.back() - p).norm();
  EXPECT_NEAR(r.velocity->v_W.norm(), ctx.limits.v_max * std::min(1.0, d / ctx.camera.d_max_m), 1e-9);
  // A pillar wall in front, with a gap the camera sees the frontier through.
  Hall walled(5.6);
  fillBox(walled.map, Vec3(2.4, 0, 0), Vec3(2.6, 3.9, 3), VoxelState::kOccupied);
  fillBox(walled.map, Vec3(2.4, 4.1, 0), Vec3(2.6, 8, 3), VoxelState::kOccupied);
  walled.refresh();
  RapidPlanner p2;
  const PlanResult w = p2.plan(contextAt(walled, p, 0.0));
  // It flies at the frontier seen through the gap only as fast as it can stop in before the
  // wall (within 1.5 m − 0.3 m of free line).
  ASSERT_TRUE(w.velocity.has_value()) << w.reason;
  {
    const double a = ctx.limits.a_max, T = RapidPlannerConfig{}.reaction_s, v = w.velocity->v_W.norm();
    EXPECT_GT(v, RapidPlannerConfig{}.min_speed_mps) << w.reason;
    EXPECT_LE(v * T + v * v / (2 * a), 1.5 - 0.3 + 1e-9) << w.reason;
  }
  // A pillar 1.5 m ahead: the velocity goes past it or stops before it.
  Hall pillar(5.6);
  fillBox(pillar.map, Vec3(2.5, 3.5, 0), Vec3(2.9, 4.5, 3), VoxelState::kOccupied);
  pillar.refresh();
  RapidPlanner p3;
  const PlanResult q = p3.plan(contextAt(pillar, p, 0.0));
  ASSERT_TRUE(q.velocity.has_value()) << q.reason;
  const double a = ctx.limits.a_max, T = RapidPlannerConfig{}.reaction_s, v = q.velocity->v_W.norm();
  EXPECT_GT(v, RapidPlannerConfig{}.min_speed_mps);
  const Vec3 dir = q.velocity->v_W / v;
  double free = 0.0;
  while (free < 6.0 && pillar.edf.distanceAt(pillar.map, p + (free + 0.05) * dir) >= 0.3 &&
         pillar.map.state(pillar.map.voxelAt(p + (free + 0.05) * dir)) == VoxelState::kFree)
    free += 0.05;
  EXPECT_LE(v * T + v * v / (2 * a), free + 0.05) << q.reason;
}

// Whatever state the hand-over finds the vehicle in (random positions, velocities and
// accelerations, seeded), a velocity Rapid answers with, flown by the mission's follower with
// the context's settings, held for the reaction time and then braked to rest, keeps the
// collision radius in known free space all the way (within the check's sampling: a quarter
// voxel of motion).
TEST(RapidPlanner, TheFollowersWayToEveryChosenFrontierKeepsTheClearance) {
  Hall hall(7.0);
  fillBox(hall.map, Vec3(3.0, 2.0, 0), Vec3(3.4, 3.0, 3), VoxelState::kOccupied);
  fillBox(hall.map, Vec3(4.5, 5.0, 0), Vec3(5.0, 5.6, 3), VoxelState::kOccupied);
  fillBox(hall.map, Vec3(0, 0, 0), Vec3(7.0, 8, 0.2), VoxelState::kOccupied);  // floor
  fillBox(hall.map, Vec3(0, 0, 2.8), Vec3(7.0, 8, 3), VoxelState::kOccupied);  // ceiling
  hall.refresh();
  std::mt19937_64 rng(20261224);
  const double clearance = 0.3, r = hall.map.resolution();
  std::size_t flown = 0, checked = 0;
  for (int i = 0; i < 300; ++i) {
    PlanningContext ctx = contextAt(hall, Vec3::Zero(), 0.0);
    TrajectoryPoint s;
    do {
      s.p = Vec3(0.5 + 6.0 * uniform01(rng), 0.5 + 7.0 * uniform01(rng), 0.6 + 1.8 * uniform01(rng));
    } while (hall.edf.distanceAt(hall.map, s.p) < clearance + 0.2);
    const Vec3 dv(uniform01(rng) - 0.5, uniform01(rng) - 0.5, 0.5 * (uniform01(rng) - 0.5));
    s.v = dv.normalized() * (1.5 * uniform01(rng));
    s.a = Vec3(uniform01(rng) - 0.5, uniform01(rng) - 0.5, uniform01(rng) - 0.5);
    s.yaw = wrapPi(2.0 * kPi * uniform01(rng));
    ctx.p_W = s.p;
    ctx.yaw_rad = s.yaw;
    ctx.in_flight = true;
    ctx.start = s;
    RapidPlanner planner;
    const PlanResult res = planner.plan(ctx);
    if (!res.velocity || res.velocity->v_W.norm() == 0.0) continue;
    ++flown;
    VelocityReference ref = *res.velocity;
    ref.valid_s = RapidPlannerConfig{}.reaction_s;
    VelocityFollower f(ctx.follower, 0, s, ref);
    for (TimeNs t = 1000000; t < 30000000000LL && !f.stoppedAt(t); t += 1000000) {
      f.advance(t);
      const Vec3 q = f.at(t).p;
      if ((q - s.p).norm() <= r) continue;
      ++checked;
      ASSERT_EQ(hall.map.state(hall.map.voxelAt(q)), VoxelState::kFree) << "case " << i << " at " << q.transpose();
      ASSERT_GE(hall.edf.distanceAt(hall.map, q), clearance - 0.25 * r) << "case " << i << " at " << q.transpose();
    }
  }
  std::printf("%zu of 300 random states answered with a velocity, %zu points of their ways checked\n", flown, checked);
  EXPECT_GE(flown, 100u);
}

// A floor lying on the map box's bottom face has no voxel layer of its own (it is seen only
// from inside the box): the map says free down to z = 0. Descending towards frontiers ahead
// and below, the follower's way keeps the clearance from the box faces as from obstacles.
TEST(RapidPlanner, TheFollowersWayKeepsTheClearanceFromTheMapBoxFaces) {
  Hall hall(7.0);  // free from z = 0 to 3 m: no floor or ceiling voxel
  std::mt19937_64 rng(20261225);
  const double clearance = 0.3, r = hall.map.resolution();
  std::size_t flown = 0, checked = 0;
  double lowest = 10.0;
  for (int i = 0; i < 300; ++i) {
    PlanningContext ctx = contextAt(hall, Vec3::Zero(), 0.0);
    TrajectoryPoint s;
    const bool low = i % 2 == 0;
    s.p = Vec3(0.5 + 3.0 * uniform01(rng), 0.6 + 6.8 * uniform01(rng), low ? 0.35 + 0.5 * uniform01(rng) : 2.15 + 0.5 * uniform01(rng));
    const Vec3 dv(1.0, uniform01(rng) - 0.5, (low ? -1.0 : 1.0) * uniform01(rng));
    s.v = dv.normalized() * (1.5 * uniform01(rng));
    s.yaw = 0.3 * (uniform01(rng) - 0.5);
    ctx.p_W = s.p;
    ctx.yaw_rad = s.yaw;
    ctx.in_flight = true;
    ctx.start = s;
    RapidPlanner planner;
    const PlanResult res = planner.plan(ctx);
    if (!res.velocity || res.velocity->v_W.norm() == 0.0) continue;
    ++flown;
    VelocityReference ref = *res.velocity;
    ref.valid_s = RapidPlannerConfig{}.reaction_s;
    VelocityFollower f(ctx.follower, 0, s, ref);
    for (TimeNs t = 1000000; t < 30000000000LL && !f.stoppedAt(t); t += 1000000) {
      f.advance(t);
      const Vec3 q = f.at(t).p;
      if ((q - s.p).norm() <= r) continue;
      ++checked;
      lowest = std::min(lowest, q.z());
      ASSERT_GE(hall.map.boxClearance(q), clearance - 0.25 * r) << "case " << i << " at " << q.transpose() << ": " << res.reason;
    }
  }
  std::printf("%zu of 300 states near the floor or the ceiling answered with a velocity, %zu points checked, lowest z %.3f m\n",
              flown, checked, lowest);
  EXPECT_GE(flown, 100u);
}

TEST(RapidPlanner, WithNoFrontierInViewItFallsBackToClassicAndBrakesFirstWhenMoving) {
  const Hall hall(4.0);
  RapidPlanner planner;
  const Vec3 p(1.0, 4.0, 1.5);
  // Facing away: nothing in view; at rest, Classic's trajectory (and Rapid keeps looking).
  const PlanResult r = planner.plan(contextAt(hall, p, kPi));
  ASSERT_EQ(r.status, PlanResult::Status::kPlanned) << r.reason;
  EXPECT_FALSE(r.velocity.has_value());
  EXPECT_FALSE(r.trajectory.empty());
  EXPECT_NE(r.reason.find("Classic"), std::string::npos) << r.reason;
  EXPECT_GT(r.replan_period_s, 0.0);
  // Asked again while flying that trajectory, still nothing in view: fly on.
  PlanningContext flying = contextAt(hall, p, kPi);
  flying.in_flight = true;
  flying.start.p = p;
  flying.start.yaw = kPi;
  flying.start.v = Vec3(0.2, 0, 0);
  EXPECT_EQ(planner.plan(flying).status, PlanResult::Status::kContinue);
  // A fresh Rapid flying a velocity reference with nothing in view brakes.
  RapidPlanner other;
  const PlanResult b = other.plan(flying);
  ASSERT_TRUE(b.velocity.has_value()) << b.reason;
  EXPECT_EQ(b.velocity->v_W.norm(), 0.0);
  // Nothing left at all: complete.
  Hall done(20.0);
  RapidPlanner last;
  EXPECT_EQ(last.plan(contextAt(done, p, 0.0)).status, PlanResult::Status::kExplorationComplete);
}

// Flown through the mission (the reference followed exactly, the answers 20 ms after each
// request): Rapid steers at the frontier 5 m ahead; a wall appears 1.5 m ahead of the
// vehicle; the reference stops short of it by more than the collision radius.
TEST(RapidPlanner, AWallAppearingInFrontStopsItBeforeContact) {
  Hall hall(12.0);
  RapidPlanner planner;
  MissionConfig mc;
  Mission mission(mc);
  constexpr TimeNs kMs = 1000000;
  const Vec3 p0(7.0, 4.0, 1.5);
  mission.start(0, p0, p0, 0.0);
  FlatReference ref = FlatReference::hover(p0, 0.0);
  std::optional<std::pair<TimeNs, PlanResult>> answer;
  const double wall_x = 9.5;
  bool wall = false, steered = false;
  double top_speed = 0.0, closest = 1e9;
  for (TimeNs t = 0; t < 60000 * kMs; t += kMs) {
    if (!wall && ref.p_W.x() > wall_x - 1.5) {
      fillBox(hall.map, Vec3(wall_x, 0, 0), Vec3(wall_x + 0.2, 8, 3), VoxelState::kOccupied);
      hall.refresh();
      wall = true;
    }
    if (t % (100 * kMs) == 0) mission.stopIfUnsafe(t, hall.map, ref.p_W);
    if (answer && t >= answer->first) {
      mission.onPlan(answer->second, t);
      answer.reset();
    }
    const MissionOutput out = mission.update(t, bodyPose(ref.p_W, ref.yaw_rad));
    ref = out.reference;
    top_speed = std::max(top_speed, ref.v_W.norm());
    if (wall) closest = std::min(closest, wall_x - ref.p_W.x());
    steered = steered || mission.followingVelocity();
    if (out.planning) {
      PlanningContext ctx = contextAt(hall, out.planning->p_W, out.planning->yaw_rad);
      ctx.in_flight = out.planning->in_flight;
      ctx.start = out.planning->start;
      ctx.handover_s = secondsBetween(out.planning->t_ns, out.planning->handover_t_ns);
      answer = std::make_pair(t + 20 * kMs, planner.plan(ctx));
    }
    if (out.done) break;
  }
  EXPECT_TRUE(steered);
  EXPECT_TRUE(wall);
  EXPECT_GT(top_speed, 0.8);
  EXPECT_GT(closest, mc.collision_radius_m) << "the reference came within the collision radius of the wall";
  EXPECT_TRUE(mission.done());
  EXPECT_EQ(mission.endReason(), "exploration complete");  // the frontier behind the wall is unreachable
  std::printf("top speed %.2f m/s, stopped %.2f m short of the wall, %zu requests in flight, %zu hand-overs\n",
              top_speed, closest, mission.requestsInFlight(), mission.handovers());
}

TEST(RapidPlanner, IsRegisteredAndItsSettingsAreChecked) {
  registerBuiltinPlanners();
  EXPECT_EQ(PlannerRegistry::instance().create("rapid")->name(), "rapid");
  const RapidPlannerConfig c = RapidPlannerConfig::fromParams({{"replan_period_s", "0.1"}, {"cluster_cell_m", "2"}});
  EXPECT_EQ(c.replan_period_s, 0.1);
  EXPECT_EQ(c.classic.cluster_cell_m, 2.0);  // the fallback's keys pass through
  try {
    RapidPlannerConfig::fromParams({{"speed", "2"}});
    FAIL();
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("speed"), std::string::npos) << e.what();
  }
  EXPECT_THROW(RapidPlannerConfig::fromParams({{"replan_period_s", "0"}}), InvalidArgument);
}

}  // namespace
}  // namespace voxplore
