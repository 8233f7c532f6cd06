// SplatPlanner (thesis §2.5): frontier scores on the permutohedral lattice → goals
// (Algorithm 2) → RRT* paths to the goals → view gain and best yaw at each path end →
// gain per time (eq. 2.5) → the best path (eq. 2.6) → yaw per waypoint → minimum-snap
// trajectory. Registered as "splat" (builtin_planners.hpp).
#pragma once

#include <cstdint>
#include <map>
#include <memory>

#include "voxplore/lattice/frontier_scorer.hpp"
#include "voxplore/lattice/goal_extractor.hpp"
#include "voxplore/planning/exploration_planner.hpp"
#include "voxplore/planning/frontier_reachability.hpp"
#include "voxplore/planning/rrt_star_paths.hpp"
#include "voxplore/planning/view_gain.hpp"

namespace voxplore {

struct SplatPlannerConfig {
  FrontierScorerConfig scorer;
  GoalExtractorConfig goals;
  RrtStarConfig paths;
  double panorama_step_rad = 0.017453292519943295;  ///< 1° (thesis §2.5.5)
  /// Panorama step at intermediate waypoints, where only a heading is wanted (its yaw is
  /// then limited by the segment's time anyway): 3°, a ninth of the rays.
  double waypoint_panorama_step_rad = 0.05235987755982988;
  /// Budget multiplier of the second RRT* round when no goal yields unknown volume.
  double retry_budget_factor = 4.0;
  MinSnapOptions trajectory;

  // Additions to the thesis (DESIGN §4.5, docs/decisions.md "Every reachable frontier is
  // visited"), each a switch so that the thesis' RRT*-only planner can still be flown:
  /// Goals are drawn only among frontiers the global search reaches (FrontierReachability).
  bool reachable_goals = true;
  /// A reachable goal whose RRT* path is not exact flies the global path to its access pose
  /// instead; the second, longer RRT* round is then not needed and not run.
  bool global_paths = true;
  /// With global paths, a goal whose global path is longer than this (its cost bound, m)
  /// flies the global path without an RRT* query first: 5 ms of RRT* do not reach that far,
  /// and 20 such queries are a third of an iteration in a large building. 0: RRT* for every
  /// goal (the thesis). [0, 1000] m.
  double rrt_reach_m = 10.0;
  /// Completion means no reachable frontier is left (not "no goal yields gain"): when no goal
  /// yields gain, the access poses of the nearest reachable frontiers are tried, and frontiers
  /// whose access pose sees no unknown volume are set aside as not observable.
  bool global_completion = true;
  /// A frontier is reachable when a pose lies within this of it through known free space;
  /// 0: half the camera range (the thesis' goal region, §2.5.4). [0, 50] m.
  double access_radius_m = 0.0;
  /// Access poses whose view gain is computed per iteration when no goal yields gain, [1, 1000].
  std::size_t global_views = 40;
  /// An access pose chosen this many times while its frontiers stay reachable is set aside
  /// (its frontiers cannot be seen from it), [1, 100].
  std::size_t max_pose_visits = 3;
  /// A global path is flown at most this many waypoints at a time (the vehicle's position
  /// first), then planned again, [2, 1000].
  std::size_t max_global_waypoints = 8;
  /// Threads sharing the goals' paths and view gains, [1, 64]. The result does not depend on
  /// it: every goal has its own seed and the best is chosen in goal order.
  int threads = 2;
  /// Voxels the vehicle flew through stay poses of the global search while they keep this
  /// clearance (FrontierReachabilityConfig::traversed_clearance_m); 0: the passage clearance
  /// below. [0, 10] m.
  double traversed_clearance_m = 0.0;
  /// Clearance of the global search's poses; 0: the collision radius less one map voxel (the
  /// part of the planning margin that covers a surface lying up to a voxel nearer than the
  /// field says: a 1 m door mapped with 8 free voxels then still joins the rooms, while the
  /// paths keep the full clearance wherever there is room). [0, 10] m.
  double passage_clearance_m = 0.0;

  /// Settings from key → value text: lambda_m, reach_lambdas, sample_cell_m, r_thresh_m,
  /// max_candidates, n_scores, n_uniform, rrt_budget_s, rrt_range_m, rrt_max_iterations,
  /// rrt_goal_elevation_max_rad, panorama_step_deg, waypoint_panorama_step_deg,
  /// retry_budget_factor, rrt_start_recovery_m, reachable_goals, global_paths,
  /// global_completion (true/false), access_radius_m, global_views, max_pose_visits,
  /// max_global_waypoints, threads, traversed_clearance_m, passage_clearance_m, rrt_reach_m.
  /// Throws InvalidArgument naming an unknown key or a bad value.
  static SplatPlannerConfig fromParams(const PlannerParams& params);
  void validate() const;
};

class SplatPlanner : public ExplorationPlanner {
 public:
  explicit SplatPlanner(const SplatPlannerConfig& config = {});
  std::string name() const override { return "splat"; }
  PlanResult plan(const PlanningContext& context) override;
  const SplatPlannerConfig& config() const { return config_; }

 private:
  /// Frontiers the global search still reaches, counted for the result.
  void countFrontiers(PlanResult* result) const;

  SplatPlannerConfig config_;
  FrontierScorer scorer_;
  FrontierReachability reach_;
  /// Frontier voxel → the access pose from which it was found not observable. An entry
  /// lapses when the voxel stops being a frontier or its access pose changes.
  std::map<std::size_t, std::uint32_t> set_aside_;
  /// Access pose → times chosen in a row as a global goal without any of its frontiers
  /// going, and how many it had then.
  struct PoseVisits {
    std::size_t visits = 0;
    std::size_t frontiers = 0;
  };
  std::map<std::uint32_t, PoseVisits> pose_visits_;
};

}  // namespace voxplore
