// AEP on hand-built OctoMaps: the cubature gain sums the spherical volume elements of the
// unknown samples and turns away from an occupied wall; the GP estimates a gain near cached
// nodes and is unsure far from them; the cache keeps a high-gain node seen earlier and, once
// the local gain is low, the global fallback flies over the cache graph to it; with nothing
// of high gain cached the exploration ends.
#include <gtest/gtest.h>

#include <cmath>

#include "hand_built_maps.hpp"
#include "hand_built_octomaps.hpp"
#include "voxplore/core/distance_field.hpp"
#include "voxplore/core/error.hpp"
#include "voxplore/core/math.hpp"
#include "voxplore/core/occupancy_map.hpp"
#include "voxplore/planning/builtin_planners.hpp"
#include "voxplore/planning/planners/aep_planner.hpp"

namespace voxplore {
namespace {

using testing::fillBox;
using testing::fillOcto;

/// A 30 × 10 × 3 m hall, free in voxplore's map.
struct Hall {
  OccupancyMap map;
  DistanceField edf{2.0};
  Hall() : map(testing::boxMapConfig(Vec3(0, 0, 0), Vec3(30, 10, 3))) {
    fillBox(map, Vec3(0, 0, 0), Vec3(30, 10, 3), VoxelState::kFree);
    map.commitUpdate();
    edf.computeFull(map);
  }
};

PlanningContext contextIn(const Hall& h, const Vec3& p, std::uint64_t seed = 3) {
  PlanningContext ctx;
  ctx.map = &h.map;
  ctx.distance_field = &h.edf;
  ctx.p_W = p;
  ctx.collision_radius_m = 0.3;
  ctx.budget.max_iterations = 1;
  ctx.seed = seed;
  return ctx;
}

// Mapped free for x < 4 m (unknown beyond) and, far away, the hall x in [14, 30); a first
// iteration at x = 2 m caches nodes facing the unknown space (the fallbacks' goals).
::testing::AssertionResult cacheGoalsNearTheStart(const Hall& h, AepPlanner* planner) {
  fillOcto(planner->map(), Vec3(0, 0, 0), Vec3(4, 10, 3), OctoCell::kFree);
  fillOcto(planner->map(), Vec3(14, 0, 0), Vec3(30, 10, 3), OctoCell::kFree);
  const PlanResult first = planner->plan(contextIn(h, Vec3(2.0, 5.0, 1.5)));
  if (first.status != PlanResult::Status::kPlanned) return ::testing::AssertionFailure() << first.reason;
  return ::testing::AssertionSuccess();
}

// The vehicle at x = 22 m in the far hall; flown since the last iteration: y = 5 m from
// x = from_x to to_x.
PlanningContext inTheFarHallWithTrack(const Hall& h, double from_x, double to_x = 22.0, std::uint64_t seed = 4) {
  PlanningContext far = contextIn(h, Vec3(22.0, 5.0, 1.5), seed);
  for (double x = from_x; x <= to_x; x += 0.05) far.flown_W.push_back(Vec3(x, 5.0, 1.5));
  return far;
}

// The fallback's answer: a global plan to one of the goals cached near the start (x < 4 m).
::testing::AssertionResult wentBackToACachedGoal(const PlanResult& back, const AepPlanner& planner) {
  if (back.status != PlanResult::Status::kPlanned) return ::testing::AssertionFailure() << back.reason;
  if (!planner.lastWasGlobal()) return ::testing::AssertionFailure() << "not a global plan: " << back.reason;
  if (back.evaluations.size() != 1u)
    return ::testing::AssertionFailure() << back.evaluations.size() << " evaluations, not 1";
  if (!(back.evaluations[0].goal_W.x() < 4.0))
    return ::testing::AssertionFailure() << "goal at x = " << back.evaluations[0].goal_W.x() << ", not below 4 m";
  return ::testing::AssertionSuccess();
}

TEST(Aep, TheCubatureGainSumsTheUnknownVolumeElementsAndTurnsAwayFromAWall) {
  AepPlannerConfig c;
  c.r_max_m = 3.0;
  AepPlanner planner(c);
  const CameraConfig cam = CameraConfig::flybo();  // 90° × 73.74°
  const Vec3 lo(-20, -20, -20), hi(20, 20, 20), p(0.1, 0.1, 0.1);
  // All unknown: each azimuth bin holds the same volume, the window of 90° holds 9 bins.
  double bin = 0.0;
  const double vfov = cam.fovVerticalRad() * 180.0 / kPi;
  for (double phi = 90.0 - vfov / 2; phi < 90.0 + vfov / 2; phi += 10.0)
    for (double r = 0.0; r < 3.0; r += 0.1)
      bin += 2 * r * r * 0.1 * (10.0 * kPi / 180) * std::sin(phi * kPi / 180) * std::sin(5.0 * kPi / 180);
  const AepPlanner::Gain all = planner.cubatureGain(p, cam, lo, hi);
  EXPECT_NEAR(all.gain, 9 * bin, 1e-9);
  // An occupied wall 1 m ahead along +x, across the whole view: the best yaw looks away from
  // it and still sees as much.
  fillOcto(planner.map(), Vec3(1.0, -20, -20), Vec3(1.2, 20, 20), OctoCell::kOccupied);
  const AepPlanner::Gain walled = planner.cubatureGain(p, cam, lo, hi);
  EXPECT_NEAR(walled.gain, 9 * bin, 1e-9);
  EXPECT_GT(std::abs(walled.yaw_rad), kPi / 2) << walled.yaw_rad;
  // The map box ends the rays: a box 1 m around the node leaves less.
  EXPECT_LT(planner.cubatureGain(p, cam, Vec3(-1, -1, -1), Vec3(1, 1, 1)).gain, 0.5 * all.gain);
}

TEST(Aep, TheGaussianProcessEstimatesNearCachedNodesAndIsUnsureFarFromThem) {
  AepCache cache;
  for (int i = 0; i < 5; ++i)
    for (int j = 0; j < 5; ++j) cache.add({Vec3(0.5 * i, 0.5 * j, 1.0), 10.0, 0.3});
  const AepCache::Estimate near = cache.estimate(Vec3(1.0, 1.0, 1.0), 2.0, 1.0, 1.0, 0.1, 200);
  EXPECT_EQ(near.points, 25u);
  EXPECT_NEAR(near.mu, 10.0, 0.5);
  EXPECT_LT(near.variance, 0.01);
  EXPECT_EQ(near.yaw_rad, 0.3);
  const AepCache::Estimate far = cache.estimate(Vec3(9.0, 9.0, 1.0), 2.0, 1.0, 1.0, 0.1, 200);
  EXPECT_EQ(far.points, 0u);
  EXPECT_EQ(far.mu, 0.0);
  EXPECT_EQ(far.variance, 1.0);
  // Just inside the training box but 1.9 m from every node: unsure (above sigma_thresh 0.2).
  const AepCache::Estimate edge = cache.estimate(Vec3(3.9, 1.0, 1.0), 2.0, 1.0, 1.0, 0.1, 200);
  EXPECT_GT(edge.points, 0u);
  EXPECT_GT(edge.variance, 0.2);
  EXPECT_EQ(cache.inBox(Vec3(0, 0, 1), 0.6).size(), 4u);  // (0,0), (0.5,0), (0,0.5), (0.5,0.5)
}

TEST(Aep, TheCacheKeepsAHighGainNodeAndTheFallbackFliesToItOnceTheLocalGainIsLow) {
  Hall h;
  AepPlannerConfig c;
  c.max_sampling_radius_m = 2.0;  // the local trees stay within 2 m of the vehicle
  AepPlanner planner(c);
  // Mapped free for x < 4 m (unknown beyond) and, far away, the hall x in [14, 30).
  fillOcto(planner.map(), Vec3(0, 0, 0), Vec3(4, 10, 3), OctoCell::kFree);
  fillOcto(planner.map(), Vec3(14, 0, 0), Vec3(30, 10, 3), OctoCell::kFree);
  const PlanResult first = planner.plan(contextIn(h, Vec3(2.0, 5.0, 1.5)));
  ASSERT_EQ(first.status, PlanResult::Status::kPlanned) << first.reason;
  EXPECT_FALSE(planner.lastWasGlobal());
  std::size_t high = 0;
  for (std::size_t i = 0; i < planner.cache().size(); ++i) high += planner.cache().node(i).gain > 16.0 ? 1 : 0;
  ASSERT_GT(high, 0u) << "nodes facing the unknown space are cached with their gain";

  // The vehicle has flown to the far hall, where everything within r_max is mapped: the local
  // gain is low, and it goes back over the cache graph (the cached nodes and its track).
  const PlanningContext far = inTheFarHallWithTrack(h, 2.0);
  const PlanResult back = planner.plan(far);
  ASSERT_TRUE(wentBackToACachedGoal(back, planner));
  EXPECT_TRUE(back.evaluations[0].global);
  EXPECT_GT(back.predicted_gain_m3, 16.0);
  EXPECT_EQ(back.path_W.front(), far.p_W);
  EXPECT_NEAR((back.path_W.back() - back.evaluations[0].goal_W).norm(), 0.0, 1e-9);
  for (std::size_t i = 1; i < back.path_W.size(); ++i) EXPECT_LE((back.path_W[i] - back.path_W[i - 1]).norm(), 1.5 + 1e-9);
}

// The cache graph's track is the whole flight, not only what was flown since the last
// iteration: a way back flown over two iterations is still there.
TEST(Aep, TheFallbackFliesBackOverTheTrackOfEveryEarlierIteration) {
  Hall h;
  AepPlannerConfig c;
  c.max_sampling_radius_m = 2.0;
  AepPlanner planner(c);
  ASSERT_TRUE(cacheGoalsNearTheStart(h, &planner));
  // Two iterations in the far hall: the flight there came in two parts, 2 → 12 m before the
  // first, 12 → 22 m before the second.
  planner.plan(inTheFarHallWithTrack(h, 2.0, 12.0, 3));
  const PlanningContext far = inTheFarHallWithTrack(h, 12.0);
  const PlanResult back = planner.plan(far);
  ASSERT_TRUE(wentBackToACachedGoal(back, planner));
  EXPECT_GT(back.path_W.size(), 14u);  // over the track, a link of at most 1.5 m at a time
}

// The flown track's own segments are links even where a wall lies within the planning radius
// of them (the vehicle flew there).
TEST(Aep, TheFallbackFollowsTheFlownTrackPastAWallWithinThePlanningRadius) {
  Hall h;
  AepPlannerConfig c;
  c.max_sampling_radius_m = 2.0;
  c.robot_radius_m = 0.5;
  AepPlanner planner(c);
  ASSERT_TRUE(cacheGoalsNearTheStart(h, &planner));
  // A wall 0.3 m beside the track (centres of its voxels), for x from 6 to 18 m.
  fillOcto(planner.map(), Vec3(6, 5.2, 0), Vec3(18, 5.4, 3), OctoCell::kOccupied);
  const PlanningContext far = inTheFarHallWithTrack(h, 2.0);
  const PlanResult back = planner.plan(far);
  ASSERT_TRUE(wentBackToACachedGoal(back, planner));
}

// A cached goal the cache graph never reaches is given up after three searches; with none
// left the exploration ends, saying so.
TEST(Aep, AGoalNotReachedInThreeSearchesIsGivenUp) {
  Hall h;
  AepPlannerConfig c;
  c.max_sampling_radius_m = 2.0;
  AepPlanner planner(c);
  ASSERT_TRUE(cacheGoalsNearTheStart(h, &planner));
  // In the far hall with no track back: nothing links it to the goals.
  for (int k = 0; k < 3; ++k) {
    const PlanResult r = planner.plan(contextIn(h, Vec3(22.0, 5.0, 1.5), 10 + k));
    ASSERT_EQ(r.status, PlanResult::Status::kFailed) << r.reason;
    EXPECT_NE(r.reason.find("reachable over the cache graph"), std::string::npos) << r.reason;
  }
  const PlanResult end = planner.plan(contextIn(h, Vec3(22.0, 5.0, 1.5), 20));
  EXPECT_EQ(end.status, PlanResult::Status::kExplorationComplete) << end.reason;
  EXPECT_NE(end.reason.find("not reached over the cache graph in 3 tries, left out"), std::string::npos) << end.reason;
  double given_up = 0.0;
  for (const auto& [k, v] : planner.statistics())
    if (k == "aep_goals_given_up") given_up = v;
  EXPECT_GT(given_up, 0.0);
}

TEST(Aep, WithNoCachedNodeOfHighGainTheExplorationEnds) {
  Hall h;
  AepPlanner planner;
  fillOcto(planner.map(), Vec3(-1, -1, -1), Vec3(31, 11, 4), OctoCell::kFree);  // everything mapped
  const PlanResult r = planner.plan(contextIn(h, Vec3(10.0, 5.0, 1.5)));
  EXPECT_EQ(r.status, PlanResult::Status::kExplorationComplete) << r.reason;
  EXPECT_EQ(planner.tree().size(), planner.config().cutoff_iterations + 1);  // grew to the cutoff first
}

TEST(Aep, SettingsAreParsedAndBadOnesNamed) {
  registerBuiltinPlanners();
  const auto p = PlannerRegistry::instance().create("aep", {{"gain_zero", "10"}, {"octomap_resolution_m", "0.1"}});
  const auto* a = dynamic_cast<const AepPlanner*>(p.get());
  ASSERT_NE(a, nullptr);
  EXPECT_EQ(a->config().gain_zero, 10.0);
  EXPECT_EQ(a->config().map.resolution_m, 0.1);
  for (const PlannerParams& bad : {PlannerParams{{"colour", "red"}}, PlannerParams{{"r_max_m", "0"}},
                                   PlannerParams{{"octomap_resolution_m", "-1"}}}) {
    try {
      PlannerRegistry::instance().create("aep", bad);
      FAIL() << "accepted " << bad.begin()->first;
    } catch (const InvalidArgument& e) {
      const std::string key = bad.begin()->first.rfind("octomap_", 0) == 0 ? bad.begin()->first.substr(8) : bad.begin()->first;
      EXPECT_NE(std::string(e.what()).find(key), std::string::npos) << e.what();
    }
  }
}

}  // namespace
}  // namespace voxplore
