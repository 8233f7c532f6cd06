// SplatPlanner end to end on map snapshots of a maze explored by a few depth frames.
#include <gtest/gtest.h>

#include "sim/world/box_scenes.hpp"
#include "sim/sensors/depth_camera.hpp"
#include "voxplore/core/depth_integrator.hpp"
#include "voxplore/core/error.hpp"
#include "voxplore/planning/builtin_planners.hpp"
#include "voxplore/planning/planners/splat_planner.hpp"

using namespace voxplore;

namespace {

struct Snapshot {
  std::unique_ptr<OccupancyMap> map;
  DistanceField edf{1.0};
  Vec3 p_W;
};

// The maze after the frames of its first cells (a tenth of a depth-first walk).
Snapshot mazeSnapshot() {
  Snapshot s;
  MapConfig cfg;
  cfg.box_min_W = Vec3(-10.1, -10.1, 0.0);
  cfg.box_max_W = Vec3(10.1, 10.1, 2.5);
  cfg.resolution_m = 0.1;
  s.map = std::make_unique<OccupancyMap>(cfg);
  const PinholeCamera cam(CameraConfig::flybo());
  const sim::DepthCamera camera(sim::mazeWorld(1).toMesh(), cam);
  DepthIntegrator integrator(cam);
  const auto tour = sim::mazeTour(1, 0.1);
  for (const Transform& T : tour) integrator.integrate(camera.render(T), T, *s.map);
  s.edf.computeFull(*s.map);
  s.p_W = tour.back().translation();
  return s;
}

PlanningContext contextFor(const Snapshot& s, std::uint64_t seed) {
  PlanningContext ctx;
  ctx.map = s.map.get();
  ctx.distance_field = &s.edf;
  ctx.p_W = s.p_W;
  ctx.seed = seed;
  return ctx;
}

SplatPlannerConfig deterministicConfig() {
  SplatPlannerConfig c;
  c.paths.max_iterations = 400;  // iteration-count budget: bit-for-bit replays
  return c;
}

}  // namespace

TEST(SplatPlanner, ChoosesTheGoalWithTheBestGainPerTime) {
  const Snapshot s = mazeSnapshot();
  SplatPlanner planner(deterministicConfig());
  const PlanResult r = planner.plan(contextFor(s, 7));
  ASSERT_EQ(r.status, PlanResult::Status::kPlanned) << r.reason;
  ASSERT_FALSE(r.evaluations.empty());
  EXPECT_GE(r.goals_considered, 2u);  // a choice to make
  double best = 0.0;
  for (const auto& e : r.evaluations) best = std::max(best, e.gain_per_s);
  EXPECT_EQ(r.evaluations[r.chosen].gain_per_s, best);
  EXPECT_EQ(r.gain_per_s, best);
  EXPECT_GT(r.predicted_gain_m3, 0.0);
  // The flight to the view — one smooth trajectory, or one rest-to-rest piece per segment
  // where the smooth one would cut into the clearance — then possibly the rest of the turn
  // to the best yaw on the spot. The pieces join end to end.
  ASSERT_GE(r.trajectory.size(), 1u);
  ASSERT_LE(r.trajectory.size(), r.path_W.size());
  EXPECT_NEAR((r.trajectory.front().sample(0.0).p - s.p_W).norm(), 0.0, 1e-6);
  for (std::size_t i = 1; i < r.trajectory.size(); ++i) {
    const MinSnapTrajectory& prev = r.trajectory[i - 1];
    EXPECT_NEAR((r.trajectory[i].sample(0.0).p - prev.sample(prev.duration()).p).norm(), 0.0, 1e-6);
  }
  const MinSnapTrajectory& last = r.trajectory.back();
  EXPECT_NEAR((last.sample(last.duration()).p - r.path_W.back()).norm(), 0.0, 1e-6);
  for (const MinSnapTrajectory& t : r.trajectory) {
    EXPECT_LE(t.maxSpeed(), 1.5 * (1 + 1e-6));
    EXPECT_LE(t.maxAcceleration(), 2.5 * (1 + 1e-6));
    EXPECT_LE(t.maxYawRate(), 1.5707963267948966 * (1 + 1e-6));
  }
  // The flown polynomials, not only the straight path, keep the clearance (every 1 cm of
  // time at most 1.5 cm of arc) wherever the path itself has it.
  for (const MinSnapTrajectory& tr : r.trajectory)
    for (double t = 0.0; t <= tr.duration(); t += 0.01) {
      const Vec3 p = tr.sample(t).p;
      if ((p - s.p_W).norm() < 1.0) continue;  // the piece leaving a recovered start may have less
      ASSERT_GE(s.edf.distanceAt(*s.map, p), 0.3 - 1e-6) << "t = " << t << " p = " << p.transpose() << " " << r.reason;
    }
  EXPECT_EQ(r.yaw_rad.size(), r.path_W.size());
  // The path keeps its clearance (checked on the field, every 2 cm).
  for (std::size_t i = 1; i < r.path_W.size(); ++i) {
    const Vec3 a = r.path_W[i - 1], b = r.path_W[i];
    const int n = std::max(1, static_cast<int>((b - a).norm() / 0.02));
    for (int k = 0; k <= n; ++k)
      ASSERT_GE(s.edf.distanceAt(*s.map, a + (b - a) * (static_cast<double>(k) / n)), 0.3 - 1e-6);
  }
}

TEST(SplatPlanner, DeterministicForASeed) {
  const Snapshot s = mazeSnapshot();
  SplatPlanner a(deterministicConfig()), b(deterministicConfig());
  const PlanResult ra = a.plan(contextFor(s, 11)), rb = b.plan(contextFor(s, 11));
  ASSERT_EQ(ra.status, PlanResult::Status::kPlanned);
  ASSERT_EQ(ra.path_W.size(), rb.path_W.size());
  for (std::size_t i = 0; i < ra.path_W.size(); ++i) EXPECT_EQ(ra.path_W[i], rb.path_W[i]);
  EXPECT_EQ(ra.trajectory[0].duration(), rb.trajectory[0].duration());
  EXPECT_EQ(ra.predicted_gain_m3, rb.predicted_gain_m3);
}

TEST(SplatPlanner, TheThreadCountDoesNotChangeThePlan) {
  const Snapshot s = mazeSnapshot();
  SplatPlannerConfig one = deterministicConfig(), three = deterministicConfig();
  one.threads = 1;
  three.threads = 3;
  for (std::uint64_t seed : {3u, 11u, 29u}) {
    const PlanResult ra = SplatPlanner(one).plan(contextFor(s, seed)), rb = SplatPlanner(three).plan(contextFor(s, seed));
    ASSERT_EQ(ra.status, rb.status);
    EXPECT_EQ(ra.reason, rb.reason);
    EXPECT_EQ(ra.chosen, rb.chosen);
    ASSERT_EQ(ra.evaluations.size(), rb.evaluations.size());
    for (std::size_t g = 0; g < ra.evaluations.size(); ++g) {
      EXPECT_EQ(ra.evaluations[g].path_found, rb.evaluations[g].path_found);
      EXPECT_EQ(ra.evaluations[g].view_W, rb.evaluations[g].view_W);
      EXPECT_EQ(ra.evaluations[g].gain_per_s, rb.evaluations[g].gain_per_s);
    }
    ASSERT_EQ(ra.path_W.size(), rb.path_W.size());
    for (std::size_t i = 0; i < ra.path_W.size(); ++i) EXPECT_EQ(ra.path_W[i], rb.path_W[i]);
  }
  SplatPlannerConfig bad = deterministicConfig();
  bad.threads = 0;
  EXPECT_THROW(SplatPlanner{bad}, InvalidArgument);
}

TEST(SplatPlanner, FarGoalsFlyTheirGlobalPathWithoutAnRrtStarQuery) {
  // rrt_reach_m below every goal's global path: every path is a global one. 0 (RRT* for every
  // goal, as in the thesis): RRT* reaches some goals itself.
  const Snapshot s = mazeSnapshot();
  SplatPlannerConfig skip = deterministicConfig(), every = deterministicConfig();
  skip.rrt_reach_m = 0.01;
  every.rrt_reach_m = 0.0;
  std::size_t global_paths = 0, rrt_exact = 0;
  for (std::uint64_t seed : {3u, 11u}) {
    const PlanResult a = SplatPlanner(skip).plan(contextFor(s, seed));
    ASSERT_EQ(a.status, PlanResult::Status::kPlanned);
    for (const GoalEvaluation& e : a.evaluations) {
      if (!e.path_found) continue;
      EXPECT_TRUE(e.global) << "seed " << seed;
      ++global_paths;
    }
    const PlanResult b = SplatPlanner(every).plan(contextFor(s, seed));
    ASSERT_EQ(b.status, PlanResult::Status::kPlanned);
    for (const GoalEvaluation& e : b.evaluations) rrt_exact += e.path_found && e.exact && !e.global;
  }
  EXPECT_GE(global_paths, 5u);
  EXPECT_GT(rrt_exact, 0u);
  registerBuiltinPlanners();
  EXPECT_THROW(PlannerRegistry::instance().create("splat", {{"rrt_reach_m", "-1"}}), InvalidArgument);
  EXPECT_NO_THROW(PlannerRegistry::instance().create("splat", {{"rrt_reach_m", "0"}}));
}

TEST(SplatPlanner, ReportsCompletionOnAFullyKnownMap) {
  MapConfig cfg;
  cfg.box_min_W = Vec3(-3, -3, 0);
  cfg.box_max_W = Vec3(3, 3, 2.5);
  OccupancyMap map(cfg);
  for (std::size_t i = 0; i < map.numVoxels(); ++i) map.setState(map.indexOf(i), VoxelState::kFree);
  map.commitUpdate();
  DistanceField edf;
  edf.computeFull(map);
  PlanningContext ctx;
  ctx.map = &map;
  ctx.distance_field = &edf;
  ctx.p_W = Vec3(0, 0, 1.2);
  const PlanResult r = SplatPlanner(deterministicConfig()).plan(ctx);
  EXPECT_EQ(r.status, PlanResult::Status::kExplorationComplete);
  EXPECT_FALSE(r.reason.empty());
}

TEST(SplatPlanner, RegisteredByNameWithValidatedSettings) {
  registerBuiltinPlanners();
  registerBuiltinPlanners();  // idempotent
  auto p = PlannerRegistry::instance().create("splat", {{"n_scores", "5"}, {"r_thresh_m", "2.0"}});
  EXPECT_EQ(p->name(), "splat");
  EXPECT_THROW(PlannerRegistry::instance().create("splat", {{"n_scroes", "5"}}), InvalidArgument);
  EXPECT_THROW(PlannerRegistry::instance().create("splat", {{"n_scores", "five"}}), InvalidArgument);
  EXPECT_THROW(PlannerRegistry::instance().create("splat", {{"lambda_m", "-1"}}), InvalidArgument);
}

TEST(SplatPlanner, TheIterationBudgetStopsRrtStarQueriesOnceSpent) {
  // RRT* on time (no iteration counts), every goal asks RRT* first (rrt_reach_m 0). A budget
  // of 1 µs is spent by the global search: no query starts and every goal takes its global
  // path. 600 s: every query runs. Counted RRT* never reads the clock.
  const Snapshot s = mazeSnapshot();
  SplatPlannerConfig timed;
  timed.rrt_reach_m = 0.0;
  PlanningContext tiny = contextFor(s, 3), ample = contextFor(s, 3);
  tiny.budget.time_s = 1e-6;
  ample.budget.time_s = 600.0;
  const PlanResult a = SplatPlanner(timed).plan(tiny);
  ASSERT_EQ(a.status, PlanResult::Status::kPlanned) << a.reason;
  ASSERT_GE(a.evaluations.size(), 2u);
  EXPECT_EQ(a.queries_skipped_for_budget, a.evaluations.size());
  for (const GoalEvaluation& e : a.evaluations) EXPECT_TRUE(!e.path_found || e.global);
  const PlanResult b = SplatPlanner(timed).plan(ample);
  EXPECT_EQ(b.queries_skipped_for_budget, 0u);
  SplatPlannerConfig counted = deterministicConfig();
  counted.rrt_reach_m = 0.0;
  const PlanResult c = SplatPlanner(counted).plan(tiny);
  EXPECT_EQ(c.queries_skipped_for_budget, 0u);
  std::size_t rrt_paths = 0;
  for (const GoalEvaluation& e : c.evaluations) rrt_paths += e.path_found && !e.global;
  EXPECT_GT(rrt_paths, 0u);
}
