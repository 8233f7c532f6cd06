// The ESM tree (EsmTree) and the loop the ESM planners share (EsmPlanner), on hand-built
// maps: rewiring never raises a node's cost, values are the best gain over cost of each
// subtree and the best child is chosen, committing keeps exactly the committed segment's
// subtree, segments the map has since blocked are dropped, stale gains are computed again.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <set>
#include <tuple>

#include "hand_built_maps.hpp"
#include "voxplore/core/distance_field.hpp"
#include "voxplore/core/error.hpp"
#include "voxplore/core/occupancy_map.hpp"
#include "voxplore/core/random.hpp"
#include "voxplore/planning/builtin_planners.hpp"
#include "voxplore/planning/esm_tree.hpp"
#include "voxplore/planning/planners/esm_ipp_planner.hpp"
#include "voxplore/planning/planners/esm_recon_planner.hpp"

namespace voxplore {
namespace {

using testing::fillBox;

/// A 10 × 10 × 3 m hall, free where `free` says, unknown elsewhere.
struct Hall {
  OccupancyMap map;
  DistanceField edf{2.0};
  Hall() : map(testing::boxMapConfig(Vec3(0, 0, 0), Vec3(10, 10, 3))) {}
  void refresh() {
    map.commitUpdate();
    edf.computeFull(map);
  }
};

/// Known free with 0.3 m of the distance field and the box.
EsmTree::Traversable clearIn(const Hall& h) {
  return [&h](const Vec3& p) {
    const Index3 v = h.map.voxelAt(p);
    return h.map.contains(v) && h.map.state(v) == VoxelState::kFree && h.edf.distanceAt(h.map, p) >= 0.3 &&
           h.map.boxClearance(p) >= 0.3;
  };
}

using Key = std::tuple<double, double, double>;
Key keyOf(const Vec3& p) { return {p.x(), p.y(), p.z()}; }

/// Every node's cost and gain sum are those of its path from the root; parent links form a
/// tree (children lists agree).
void expectConsistent(const EsmTree& t) {
  for (std::size_t i = 1; i < t.size(); ++i) {
    const EsmNode& n = t.node(static_cast<int>(i));
    ASSERT_GE(n.parent, 0);
    const EsmNode& p = t.node(n.parent);
    EXPECT_NEAR(n.cost_s, p.cost_s + n.segment_cost_s, 1e-9);
    EXPECT_NEAR(n.gain_sum, p.gain_sum + n.gain, 1e-9);
    EXPECT_EQ(std::count(p.children.begin(), p.children.end(), static_cast<int>(i)), 1);
    int steps = 0;
    for (int k = n.parent; k > 0; k = t.node(k).parent) ASSERT_LT(++steps, static_cast<int>(t.size())) << "a cycle";
  }
  EXPECT_EQ(t.root().parent, -1);
}

TEST(EsmTree, RewiringNeverRaisesANodesCostAndSegmentsStayClear) {
  Hall h;
  fillBox(h.map, Vec3(0, 0, 0), Vec3(10, 10, 3), VoxelState::kFree);
  fillBox(h.map, Vec3(4.0, 0, 0), Vec3(4.4, 7.0, 3), VoxelState::kOccupied);  // a wall with a way round
  h.refresh();
  const auto ok = clearIn(h);
  EsmTree tree;
  tree.reset(Vec3(2, 2, 1.5), 0.0);
  std::mt19937_64 rng(20261225);
  const auto evaluate = [](EsmNode& n) { n.gain = 1.0; };
  std::size_t rewired = 0, added = 0;
  for (int i = 0; i < 4000 && tree.size() < 150; ++i) {
    std::vector<std::pair<Key, std::pair<double, int>>> before;  // position → (cost, parent position index)
    std::vector<Key> parent_of;
    for (std::size_t k = 0; k < tree.size(); ++k) {
      const EsmNode& n = tree.node(static_cast<int>(k));
      before.push_back({keyOf(n.p_W), {n.cost_s, n.parent}});
      parent_of.push_back(n.parent >= 0 ? keyOf(tree.node(n.parent).p_W) : Key{});
    }
    const int idx = tree.expand(rng, h.map.config().box_min_W, h.map.config().box_max_W, 1.5, ok, evaluate);
    if (idx < 0) continue;
    ++added;
    for (std::size_t k = 0; k < before.size(); ++k) {
      const EsmNode& n = tree.node(static_cast<int>(k));  // expand only appends: indices kept
      ASSERT_EQ(keyOf(n.p_W), before[k].first);
      ASSERT_LE(n.cost_s, before[k].second.first + 1e-12) << "node " << k << " after adding " << idx;
      if (k > 0 && keyOf(tree.node(n.parent).p_W) != parent_of[k]) ++rewired;
    }
    expectConsistent(tree);
    const EsmNode& fresh = tree.node(idx);
    EXPECT_TRUE(tree.segmentClear(tree.node(fresh.parent).p_W, fresh.p_W, ok));
    EXPECT_LE((fresh.p_W - tree.node(fresh.parent).p_W).norm(), tree.config().max_rewire_range_m + 1e-9);
  }
  std::printf("%zu nodes added, %zu re-parented by rewiring\n", added, rewired);
  EXPECT_GE(added, 50u);
  EXPECT_GT(rewired, 0u);  // the property was put to the test
  for (std::size_t k = 1; k < tree.size(); ++k)
    for (std::size_t m = k + 1; m < tree.size(); ++m)
      EXPECT_GE((tree.node(static_cast<int>(k)).p_W - tree.node(static_cast<int>(m)).p_W).norm(), tree.config().max_density_range_m - 1e-9);
}

TEST(EsmTree, ValuesAreTheBestGainOverCostOfEachSubtreeAndTheBestChildIsNext) {
  Hall h;
  fillBox(h.map, Vec3(0, 0, 0), Vec3(10, 10, 3), VoxelState::kFree);
  h.refresh();
  EsmTree tree;
  tree.reset(Vec3(5, 5, 1.5), 0.0);
  std::mt19937_64 rng(7);
  std::mt19937_64 gains(11);
  const auto evaluate = [&](EsmNode& n) { n.gain = std::floor(10.0 * uniform01(gains)); };
  for (int i = 0; i < 3000 && tree.size() < 60; ++i) tree.expand(rng, h.map.config().box_min_W, h.map.config().box_max_W, 1.5, clearIn(h), evaluate);
  ASSERT_GE(tree.size(), 40u);
  tree.computeValues();
  // Brute force: the best ratio over each subtree.
  for (std::size_t i = 1; i < tree.size(); ++i) {
    double best = 0.0;
    for (std::size_t j = 1; j < tree.size(); ++j) {
      bool below = false;
      for (int k = static_cast<int>(j); k >= 0 && !below; k = tree.node(k).parent) below = k == static_cast<int>(i);
      if (below) best = std::max(best, tree.node(static_cast<int>(j)).gain_sum / tree.node(static_cast<int>(j)).cost_s);
    }
    EXPECT_DOUBLE_EQ(tree.node(static_cast<int>(i)).value, best) << "node " << i;
  }
  const int next = tree.selectNext(rng);
  ASSERT_GT(next, 0);
  EXPECT_EQ(tree.node(next).parent, 0);
  for (int c : tree.root().children) EXPECT_LE(tree.node(c).value, tree.node(next).value * (1.0 + 1e-12));
}

TEST(EsmTree, CommittingKeepsExactlyTheSubtreeOfTheCommittedSegment) {
  Hall h;
  fillBox(h.map, Vec3(0, 0, 0), Vec3(10, 10, 3), VoxelState::kFree);
  h.refresh();
  EsmTreeConfig tc;
  tc.rewire_root = false;
  EsmTree tree(tc);
  tree.reset(Vec3(5, 5, 1.5), 0.0);
  std::mt19937_64 rng(3);
  const auto evaluate = [](EsmNode& n) { n.gain = 2.0; };
  for (int i = 0; i < 3000 && tree.size() < 80; ++i) tree.expand(rng, h.map.config().box_min_W, h.map.config().box_max_W, 1.5, clearIn(h), evaluate);
  ASSERT_GE(tree.root().children.size(), 2u);
  // The child with the largest subtree.
  auto subtree = [&](int c) {
    std::set<Key> s;
    std::vector<int> todo{c};
    while (!todo.empty()) {
      const int k = todo.back();
      todo.pop_back();
      s.insert(keyOf(tree.node(k).p_W));
      for (int g : tree.node(k).children) todo.push_back(g);
    }
    return s;
  };
  int child = tree.root().children.front();
  for (int c : tree.root().children)
    if (subtree(c).size() > subtree(child).size()) child = c;
  const std::set<Key> kept = subtree(child);
  const Vec3 new_root = tree.node(child).p_W;
  ASSERT_GT(kept.size(), 1u);
  ASSERT_LT(kept.size(), tree.size() - 1);
  tree.commit(child, clearIn(h), 1.5);
  std::set<Key> now;
  for (std::size_t i = 0; i < tree.size(); ++i) now.insert(keyOf(tree.node(static_cast<int>(i)).p_W));
  EXPECT_EQ(now, kept);
  EXPECT_EQ(tree.size(), kept.size());
  EXPECT_EQ(tree.root().p_W, new_root);
  EXPECT_EQ(tree.root().cost_s, 0.0);
  EXPECT_EQ(tree.root().gain, 0.0);  // the root counts no gain
  expectConsistent(tree);
  EXPECT_THROW(tree.commit(0, clearIn(h), 1.5), InvalidArgument);
}

// With rewire_root (the default, as the original) the rest of the tree first moves under the
// committed segment, the part that cannot under a copy of the old root: no node is lost.
TEST(EsmTree, CommittingWithRootRewiringKeepsEveryNode) {
  Hall h;
  fillBox(h.map, Vec3(0, 0, 0), Vec3(10, 10, 3), VoxelState::kFree);
  fillBox(h.map, Vec3(5.6, 0, 0), Vec3(6.0, 6.5, 3), VoxelState::kOccupied);
  h.refresh();
  EsmTree tree;
  tree.reset(Vec3(5, 5, 1.5), 0.0);
  std::mt19937_64 rng(4);
  const auto evaluate = [](EsmNode& n) { n.gain = 1.0; };
  for (int i = 0; i < 3000 && tree.size() < 80; ++i) tree.expand(rng, h.map.config().box_min_W, h.map.config().box_max_W, 1.5, clearIn(h), evaluate);
  ASSERT_GE(tree.root().children.size(), 3u);
  std::set<Key> before;
  for (std::size_t i = 1; i < tree.size(); ++i) before.insert(keyOf(tree.node(static_cast<int>(i)).p_W));
  const Vec3 old_root = tree.root().p_W;
  const int child = tree.root().children.front();
  const Vec3 new_root = tree.node(child).p_W;
  tree.commit(child, clearIn(h), 1.5);
  std::set<Key> after;
  for (std::size_t i = 0; i < tree.size(); ++i) after.insert(keyOf(tree.node(static_cast<int>(i)).p_W));
  after.erase(keyOf(old_root));  // the copy of the old root, if some could not move
  EXPECT_EQ(after, before);
  EXPECT_EQ(tree.root().p_W, new_root);
  EXPECT_EQ(tree.root().gain, 0.0);
  expectConsistent(tree);
  for (std::size_t i = 1; i < tree.size(); ++i) {
    const EsmNode& n = tree.node(static_cast<int>(i));
    if (n.p_W == old_root) continue;  // the segment just flown, backwards
    EXPECT_TRUE(tree.segmentClear(tree.node(n.parent).p_W, n.p_W, clearIn(h)));
  }
}

TEST(EsmTree, SegmentsTheMapHasSinceBlockedAreDroppedWithTheirSubtrees) {
  Hall h;
  fillBox(h.map, Vec3(0, 0, 0), Vec3(10, 10, 3), VoxelState::kFree);
  h.refresh();
  EsmTree tree;
  tree.reset(Vec3(2, 5, 1.5), 0.0);
  std::mt19937_64 rng(5);
  const auto evaluate = [](EsmNode& n) { n.gain = 1.0; };
  for (int i = 0; i < 4000 && tree.size() < 120; ++i) tree.expand(rng, h.map.config().box_min_W, h.map.config().box_max_W, 1.5, clearIn(h), evaluate);
  std::size_t beyond = 0;
  for (std::size_t i = 0; i < tree.size(); ++i) beyond += tree.node(static_cast<int>(i)).p_W.x() > 5.5;
  ASSERT_GT(beyond, 5u);
  // A wall across the hall at x = 5: nothing beyond it is reachable any more.
  fillBox(h.map, Vec3(4.9, 0, 0), Vec3(5.1, 10, 3), VoxelState::kOccupied);
  h.refresh();
  const std::size_t dropped = tree.recheck(clearIn(h));
  EXPECT_GE(dropped, beyond);
  for (std::size_t i = 1; i < tree.size(); ++i) {
    const EsmNode& n = tree.node(static_cast<int>(i));
    EXPECT_LT(n.p_W.x(), 4.9) << "a node beyond the wall survived";
    EXPECT_TRUE(tree.segmentClear(tree.node(n.parent).p_W, n.p_W, clearIn(h)));
  }
  expectConsistent(tree);
}

PlanningContext contextIn(const Hall& h, const Vec3& p) {
  PlanningContext ctx;
  ctx.map = &h.map;
  ctx.distance_field = &h.edf;
  ctx.p_W = p;
  ctx.collision_radius_m = 0.3;
  ctx.budget.max_iterations = 1;  // deterministic: counts only
  ctx.seed = 9;
  return ctx;
}

TEST(EsmPlanner, StaleGainsAreComputedAgainAfterTheMapChanged) {
  Hall h;
  fillBox(h.map, Vec3(0, 0, 0), Vec3(6, 10, 3), VoxelState::kFree);  // unknown beyond x = 6
  h.refresh();
  EsmIppPlannerConfig cfg;
  cfg.esm.expand_batch = 30;
  EsmIppPlanner planner(cfg);
  const Vec3 p(3, 5, 1.5);
  PlanningContext ctx = contextIn(h, p);
  const PlanResult first = planner.plan(ctx);
  ASSERT_EQ(first.status, PlanResult::Status::kPlanned) << first.reason;
  // Flying the segment: the tree (rooted at its end) grows.
  PlanningContext flying = contextIn(h, planner.tree().root().p_W);
  flying.in_flight = true;
  flying.start.p = flying.p_W;
  for (int i = 0; i < 3; ++i) {
    flying.seed = 100 + i;
    ASSERT_EQ(planner.plan(flying).status, PlanResult::Status::kContinue);
  }
  ASSERT_GE(planner.tree().size(), 20u);
  std::vector<std::pair<Vec3, double>> before;
  for (std::size_t i = 1; i < planner.tree().size(); ++i)
    before.emplace_back(planner.tree().node(static_cast<int>(i)).p_W, planner.tree().node(static_cast<int>(i)).gain);
  // The unknown beyond x = 6 is seen free now: the gains there drop.
  fillBox(h.map, Vec3(6, 0, 0), Vec3(10, 10, 3), VoxelState::kFree);
  h.refresh();
  const std::uint64_t old_version = planner.tree().node(1).evaluated_version;
  EXPECT_LT(old_version, h.map.version());
  EsmGain fresh(cfg.esm.gain);
  const PlanResult grown = planner.plan(flying);
  EXPECT_EQ(grown.status, PlanResult::Status::kContinue);
  std::size_t redone = 0, near = 0;
  for (std::size_t i = 1; i < planner.tree().size(); ++i) {
    const EsmNode& n = planner.tree().node(static_cast<int>(i));
    if ((n.p_W - flying.p_W).norm() > cfg.esm.update_range_m) continue;
    ++near;
    const EsmView v = fresh.evaluate(h.map, flying.camera, n.p_W, n.yaw_rad);
    EXPECT_DOUBLE_EQ(n.gain, v.gain) << "node at " << n.p_W.transpose();
    EXPECT_EQ(n.evaluated_version, h.map.version());
    for (const auto& [q, g] : before)
      if (q == n.p_W && g != n.gain) ++redone;
  }
  std::printf("%zu nodes near the vehicle, %zu of the earlier ones with a new gain\n", near, redone);
  EXPECT_GT(redone, 0u);
}

TEST(EsmPlanner, AnswersGrowthInFlightAndASegmentWhenIdleAndEndsWhenNothingIsLeft) {
  Hall h;
  fillBox(h.map, Vec3(0, 0, 0), Vec3(10, 10, 3), VoxelState::kFree);
  fillBox(h.map, Vec3(8, 8, 0), Vec3(10, 10, 3), VoxelState::kUnknown);
  h.refresh();
  EsmIppPlannerConfig cfg;
  cfg.esm.termination_iterations = 5;
  EsmIppPlanner planner(cfg);
  PlanningContext ctx = contextIn(h, Vec3(2, 2, 1.5));
  const PlanResult r = planner.plan(ctx);
  ASSERT_EQ(r.status, PlanResult::Status::kPlanned) << r.reason;
  ASSERT_FALSE(r.trajectory.empty());
  EXPECT_LT((r.trajectory.front().sample(0.0).p - ctx.p_W).norm(), 1e-9);
  EXPECT_LE((r.path_W.back() - ctx.p_W).norm(), cfg.esm.tree.max_extension_range_m + 1e-9);  // one segment
  EXPECT_GT(r.replan_period_s, 0.0);
  // Everything known: no node sees anything, and after enough samples it ends.
  fillBox(h.map, Vec3(8, 8, 0), Vec3(10, 10, 3), VoxelState::kFree);
  h.refresh();
  PlanResult last;
  Vec3 at = r.path_W.back();
  for (int i = 0; i < 40; ++i) {
    last = planner.plan(contextIn(h, at));
    if (last.status != PlanResult::Status::kPlanned) break;
    at = last.path_W.back();
  }
  EXPECT_EQ(last.status, PlanResult::Status::kExplorationComplete) << last.reason;
}

TEST(EsmPlanner, BothAreRegisteredAndTheirSettingsAreChecked) {
  registerBuiltinPlanners();
  EXPECT_EQ(PlannerRegistry::instance().create("esm_ipp")->name(), "esm_ipp");
  EXPECT_EQ(PlannerRegistry::instance().create("esm_recon")->name(), "esm_recon");
  EXPECT_EQ(EsmReconPlannerConfig{}.esm.gain.kind, EsmGainKind::kReconstruction);
  EXPECT_EQ(EsmIppPlannerConfig{}.esm.gain.kind, EsmGainKind::kVolumetric);
  const EsmIppPlannerConfig c = EsmIppPlannerConfig::fromParams({{"max_extension_range_m", "2.0"}, {"n_neighbors", "12"}});
  EXPECT_EQ(c.esm.tree.max_extension_range_m, 2.0);
  EXPECT_EQ(c.esm.tree.n_neighbors, 12u);
  try {
    EsmIppPlannerConfig::fromParams({{"max_extension", "2"}});
    FAIL() << "an unknown key was accepted";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("max_extension_range_m"), std::string::npos) << e.what();
  }
  try {
    EsmReconPlannerConfig::fromParams({{"min_impact_factor", "2"}});
    FAIL() << "an out-of-range value was accepted";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("min_impact_factor"), std::string::npos) << e.what();
  }
  EXPECT_THROW(EsmIppPlannerConfig::fromParams({{"n_sections_fov", "13"}}), InvalidArgument);
}

}  // namespace
}  // namespace voxplore
