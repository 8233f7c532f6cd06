// SplatPlanner (thesis §2.5): frontier scores on the permutohedral lattice → goals
// (Algorithm 2) → RRT* paths to the goals → view gain and best yaw at each path end →
// gain per time (eq. 2.5) → the best path (eq. 2.6) → yaw per waypoint → minimum-snap
// trajectory. Registered as "splat" (builtin_planners.hpp).
#pragma once

#include <memory>

#include "voxplore/lattice/frontier_scorer.hpp"
#include "voxplore/lattice/goal_extractor.hpp"
#include "voxplore/planning/exploration_planner.hpp"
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

  /// Settings from key → value text: lambda_m, reach_lambdas, sample_cell_m, r_thresh_m,
  /// max_candidates, n_scores, n_uniform, rrt_budget_s, rrt_range_m, rrt_max_iterations,
  /// rrt_goal_elevation_max_rad, panorama_step_deg, waypoint_panorama_step_deg,
  /// retry_budget_factor, rrt_start_recovery_m. Throws InvalidArgument naming an unknown key
  /// or a bad value.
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
  SplatPlannerConfig config_;
  FrontierScorer scorer_;
};

}  // namespace voxplore
