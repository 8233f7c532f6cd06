// NBVP on hand-built OctoMaps: a node's gain counts the unknown voxels of a brute-force
// frustum count and not those an occupied wall hides; only the first edge of the best branch
// is flown and the tree is grown again from its end, with the rest of the branch kept; with
// nothing unknown in reach it ends after cutoff_iterations nodes, as the original does.
#include <gtest/gtest.h>

#include <cmath>

#include "hand_built_maps.hpp"
#include "hand_built_octomaps.hpp"
#include "voxplore/core/distance_field.hpp"
#include "voxplore/core/error.hpp"
#include "voxplore/core/math.hpp"
#include "voxplore/core/occupancy_map.hpp"
#include "voxplore/planning/builtin_planners.hpp"
#include "voxplore/planning/planners/nbvp_planner.hpp"

namespace voxplore {
namespace {

using testing::fillBox;
using testing::fillOcto;

/// A 10 × 10 × 3 m hall, free in voxplore's map (the vehicle's own clearance check passes).
struct Hall {
  OccupancyMap map;
  DistanceField edf{2.0};
  Hall() : map(testing::boxMapConfig(Vec3(0, 0, 0), Vec3(10, 10, 3))) {
    fillBox(map, Vec3(0, 0, 0), Vec3(10, 10, 3), VoxelState::kFree);
    map.commitUpdate();
    edf.computeFull(map);
  }
};

PlanningContext contextIn(const Hall& h, const Vec3& p, double yaw = 0.0) {
  PlanningContext ctx;
  ctx.map = &h.map;
  ctx.distance_field = &h.edf;
  ctx.p_W = p;
  ctx.yaw_rad = yaw;
  ctx.collision_radius_m = 0.3;
  ctx.budget.max_iterations = 1;
  ctx.seed = 5;
  return ctx;
}

/// Brute force: the original's grid points around p (steps of one voxel from p − range,
/// within [lo, hi)), inside the sphere and at least √2 voxels inside each of the camera's four
/// side planes, each plane built from the camera's y (x) axis and its edge ray by a cross
/// product; `counts` says whether a point counts.
template <class Counts>
std::size_t bruteForceCount(const Vec3& p, double yaw, double range, double res, const CameraConfig& cam, const Vec3& lo,
                            const Vec3& hi, Counts counts) {
  const double h = 0.5 * cam.fovHorizontalRad(), v = 0.5 * cam.fovVerticalRad();
  const Vec3 axis_y(0, 1, 0), axis_x(1, 0, 0);
  // Edge rays in the camera frame, and the side each plane keeps (the optical axis's).
  const Vec3 left(-std::sin(h), 0, std::cos(h)), right(std::sin(h), 0, std::cos(h));
  const Vec3 top(0, -std::sin(v), std::cos(v)), bottom(0, std::sin(v), std::cos(v));
  auto inward = [](const Vec3& a, const Vec3& b) {
    Vec3 n = a.cross(b).normalized();
    return n.z() > 0 ? n : Vec3(-n);
  };
  const Vec3 planes[4] = {inward(axis_y, left), inward(axis_y, right), inward(axis_x, top), inward(axis_x, bottom)};
  const Mat3 R_WC = Eigen::AngleAxisd(yaw, Vec3::UnitZ()).toRotationMatrix() * cam.T_BC.linear();
  std::size_t n = 0;
  Vec3 g;
  for (g.x() = std::max(p.x() - range, lo.x()); g.x() < std::min(p.x() + range, hi.x()); g.x() += res)
    for (g.y() = std::max(p.y() - range, lo.y()); g.y() < std::min(p.y() + range, hi.y()); g.y() += res)
      for (g.z() = std::max(p.z() - range, lo.z()); g.z() < std::min(p.z() + range, hi.z()); g.z() += res) {
        const Vec3 d = g - p;
        if (d.norm() > range) continue;
        const Vec3 c = R_WC.transpose() * d;
        bool in = true;
        for (const Vec3& pl : planes) in = in && c.dot(pl) >= std::sqrt(2.0) * res;
        if (in && counts(g)) ++n;
      }
  return n;
}

TEST(Nbvp, ANodesGainCountsTheVisibleUnknownVoxelsOfABruteForceFrustumCount) {
  NbvpPlannerConfig c;
  c.gain_range_m = 3.0;
  NbvpPlanner planner(c);
  const CameraConfig cam = CameraConfig::flybo();
  const Vec3 lo(-10, -10, -10), hi(10, 10, 10);
  const Vec3 p(0.25, 0.3, 0.1);
  const double yaw = 0.4, res = 0.4, voxel_m3 = res * res * res;
  // Everything unknown: every grid point in view counts.
  const std::size_t all = bruteForceCount(p, yaw, 3.0, res, cam, lo, hi, [](const Vec3&) { return true; });
  ASSERT_GT(all, 50u);
  EXPECT_NEAR(planner.viewGain(p, yaw, cam, lo, hi), static_cast<double>(all) * voxel_m3, 1e-9);
  // An occupied wall (the voxel layer x in [2.0, 2.4)) hides everything behind it; its own
  // voxels weigh gain_occupied = 0.
  fillOcto(planner.map(), Vec3(2.0, -4, -4), Vec3(2.4, 4, 4), OctoCell::kOccupied);
  const std::size_t front = bruteForceCount(p, yaw, 3.0, res, cam, lo, hi, [](const Vec3& g) { return g.x() < 2.0; });
  ASSERT_GT(front, 5u);
  ASSERT_LT(front, all);
  EXPECT_NEAR(planner.viewGain(p, yaw, cam, lo, hi), static_cast<double>(front) * voxel_m3, 1e-9);
  // Free voxels weigh gain_free = 0: with the air in front mapped, nothing is left.
  fillOcto(planner.map(), Vec3(-4, -4, -4), Vec3(2.0, 4, 4), OctoCell::kFree);
  EXPECT_EQ(planner.viewGain(p, yaw, cam, lo, hi), 0.0);
}

TEST(Nbvp, OnlyTheFirstEdgeOfTheBestBranchIsFlownAndTheTreeIsGrownAgainFromItsEnd) {
  Hall h;
  NbvpPlanner planner;
  // Mapped free up to x = 6 m; unknown beyond.
  fillOcto(planner.map(), Vec3(0, 0, 0), Vec3(6, 10, 3), OctoCell::kFree);
  const Vec3 p(3.0, 5.0, 1.5);
  const PlanResult r = planner.plan(contextIn(h, p));
  ASSERT_EQ(r.status, PlanResult::Status::kPlanned) << r.reason;
  ASSERT_EQ(r.path_W.size(), 2u);
  EXPECT_EQ(r.path_W[0], p);
  const Vec3 end = r.path_W[1];
  EXPECT_LE((end - p).norm(), 1.0 + 1e-9);
  ASSERT_FALSE(r.trajectory.empty());
  EXPECT_NEAR((r.trajectory.back().sample(r.trajectory.back().duration()).p - end).norm(), 0.0, 1e-6);
  // The end is the best branch's first node: a child of the root, on the way to the best node.
  const auto& tree = planner.tree();
  ASSERT_GE(planner.bestNode(), 1);
  EXPECT_GT(tree[static_cast<std::size_t>(planner.bestNode())].gain, 0.0);
  std::vector<int> branch;
  for (int i = planner.bestNode(); i > 0; i = tree[static_cast<std::size_t>(i)].parent) branch.push_back(i);
  const int first = branch.back();
  EXPECT_EQ(tree[static_cast<std::size_t>(first)].parent, 0);
  EXPECT_EQ(tree[static_cast<std::size_t>(first)].p_W, end);
  // The rest of the branch, leaf first, is kept for the next iteration.
  ASSERT_EQ(planner.branchMemory().size(), branch.size() - 1);
  for (std::size_t k = 0; k + 1 < branch.size(); ++k)
    EXPECT_EQ(planner.branchMemory()[k].p_W, tree[static_cast<std::size_t>(branch[k])].p_W);
  // Every node's gain is its parent's plus a non-negative discounted view gain.
  for (std::size_t i = 1; i < tree.size(); ++i) EXPECT_GE(tree[i].gain, tree[static_cast<std::size_t>(tree[i].parent)].gain);

  // Flown to its end, the next iteration grows a new tree from there.
  PlanningContext next = contextIn(h, end, tree[static_cast<std::size_t>(first)].yaw_rad);
  next.seed = 6;
  const PlanResult r2 = planner.plan(next);
  ASSERT_EQ(r2.status, PlanResult::Status::kPlanned) << r2.reason;
  EXPECT_EQ(planner.tree()[0].p_W, end);
  EXPECT_GE(planner.tree().size(), planner.config().initial_iterations + 1);
  EXPECT_EQ(r2.path_W[0], end);
  EXPECT_LE((r2.path_W[1] - end).norm(), 1.0 + 1e-9);
}

TEST(Nbvp, WithNothingUnknownInReachItEndsAfterCutoffIterationsNodesLikeTheOriginal) {
  Hall h;
  NbvpPlannerConfig c;
  c.cutoff_iterations = 30;
  NbvpPlanner planner(c);
  fillOcto(planner.map(), Vec3(-2, -2, -2), Vec3(12, 12, 5), OctoCell::kFree);
  const PlanResult r = planner.plan(contextIn(h, Vec3(2.0, 5.0, 1.5)));
  EXPECT_EQ(r.status, PlanResult::Status::kExplorationComplete) << r.reason;
  EXPECT_EQ(planner.tree().size(), c.cutoff_iterations + 2);  // the root and cutoff + 1 nodes
  EXPECT_NE(r.reason.find("no gain found"), std::string::npos) << r.reason;
}

TEST(Nbvp, SettingsAreParsedAndBadOnesNamed) {
  registerBuiltinPlanners();
  const auto p = PlannerRegistry::instance().create("nbvp", {{"gain_range_m", "2.5"}, {"octomap_resolution_m", "0.2"}});
  const auto* n = dynamic_cast<const NbvpPlanner*>(p.get());
  ASSERT_NE(n, nullptr);
  EXPECT_EQ(n->config().gain_range_m, 2.5);
  EXPECT_EQ(n->config().map.resolution_m, 0.2);
  for (const PlannerParams& bad : {PlannerParams{{"colour", "red"}}, PlannerParams{{"gain_range_m", "-1"}},
                                   PlannerParams{{"octomap_probability_hit", "0.3"}}}) {
    try {
      PlannerRegistry::instance().create("nbvp", bad);
      FAIL() << "accepted " << bad.begin()->first;
    } catch (const InvalidArgument& e) {
      const std::string key = bad.begin()->first.rfind("octomap_", 0) == 0 ? bad.begin()->first.substr(8) : bad.begin()->first;
      EXPECT_NE(std::string(e.what()).find(key), std::string::npos) << e.what();
    }
  }
}

}  // namespace
}  // namespace voxplore
