#include "voxplore/planning/planners/splat_planner.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "voxplore/core/error.hpp"
#include "voxplore/core/math.hpp"
#include "voxplore/core/random.hpp"
#include "voxplore/planning/path_to_trajectory.hpp"

namespace voxplore {
namespace {
double parseNumber(const std::string& key, const std::string& text) {
  std::size_t used = 0;
  double v = 0.0;
  try {
    v = std::stod(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || used != text.size() || !std::isfinite(v))
    throw InvalidArgument("splat planner: " + key + " = '" + text + "' is not a number");
  return v;
}

std::size_t parseCount(const std::string& key, const std::string& text) {
  const double v = parseNumber(key, text);
  if (v < 0 || v != std::floor(v)) throw InvalidArgument("splat planner: " + key + " = '" + text + "' must be a whole number >= 0");
  return static_cast<std::size_t>(v);
}

}  // namespace

SplatPlannerConfig SplatPlannerConfig::fromParams(const PlannerParams& params) {
  SplatPlannerConfig c;
  for (const auto& [key, value] : params) {
    if (key == "lambda_m") c.scorer.lambda_m = Vec3::Constant(parseNumber(key, value));
    else if (key == "reach_lambdas") c.scorer.reach_lambdas = parseNumber(key, value);
    else if (key == "sample_cell_m") c.scorer.sample_cell_m = parseNumber(key, value);
    else if (key == "r_thresh_m") c.goals.r_thresh_m = parseNumber(key, value);
    else if (key == "max_candidates") c.goals.max_candidates = parseCount(key, value);
    else if (key == "n_scores") c.goals.n_scores = parseCount(key, value);
    else if (key == "n_uniform") c.goals.n_uniform = parseCount(key, value);
    else if (key == "rrt_budget_s") c.paths.budget_s = parseNumber(key, value);
    else if (key == "rrt_range_m") c.paths.range_m = parseNumber(key, value);
    else if (key == "rrt_max_iterations") c.paths.max_iterations = static_cast<int>(parseCount(key, value));
    else if (key == "rrt_goal_elevation_max_rad") c.paths.goal_elevation_max_rad = parseNumber(key, value);
    else if (key == "panorama_step_deg") c.panorama_step_rad = parseNumber(key, value) * kPi / 180.0;
    else if (key == "waypoint_panorama_step_deg") c.waypoint_panorama_step_rad = parseNumber(key, value) * kPi / 180.0;
    else if (key == "retry_budget_factor") c.retry_budget_factor = parseNumber(key, value);
    else if (key == "rrt_start_recovery_m") c.paths.start_recovery_radius_m = parseNumber(key, value);
    else
      throw InvalidArgument("splat planner: unknown setting '" + key +
                            "'; known: lambda_m, reach_lambdas, sample_cell_m, r_thresh_m, max_candidates, n_scores, "
                            "n_uniform, rrt_budget_s, rrt_range_m, rrt_max_iterations, rrt_goal_elevation_max_rad, "
                            "panorama_step_deg, waypoint_panorama_step_deg, retry_budget_factor, rrt_start_recovery_m");
  }
  c.validate();
  return c;
}

void SplatPlannerConfig::validate() const {
  scorer.validate();
  goals.validate();
  paths.validate();
  if (!(panorama_step_rad >= 1e-3 && panorama_step_rad <= 0.5))
    throw InvalidArgument("splat planner: panorama step " + std::to_string(panorama_step_rad) +
                          " rad is out of range; allowed: [0.001, 0.5] rad");
  if (!(waypoint_panorama_step_rad >= 1e-3 && waypoint_panorama_step_rad <= 0.5))
    throw InvalidArgument("splat planner: waypoint panorama step " + std::to_string(waypoint_panorama_step_rad) +
                          " rad is out of range; allowed: [0.001, 0.5] rad");
  if (!(retry_budget_factor >= 1.0 && retry_budget_factor <= 100.0))
    throw InvalidArgument("splat planner: retry_budget_factor = " + std::to_string(retry_budget_factor) +
                          " is out of range; allowed: [1, 100]");
}

SplatPlanner::SplatPlanner(const SplatPlannerConfig& config) : config_(config), scorer_(config.scorer) {
  config_.validate();
}

PlanResult SplatPlanner::plan(const PlanningContext& ctx) {
  ctx.validate();
  const OccupancyMap& map = *ctx.map;
  PlanResult result;
  // 1. Frontier scores (thesis §2.5.2) and goals (Algorithm 2).
  const std::vector<ScoredFrontier> scores = scorer_.score(map);
  if (scores.empty()) {
    result.status = PlanResult::Status::kExplorationComplete;
    result.reason = "no frontier left";
    return result;
  }
  const GoalSet goals = GoalExtractor(config_.goals).extract(scores, ctx.seed);
  result.goals_considered = goals.goals.size();

  ViewGainConfig vg;
  vg.step_rad = config_.panorama_step_rad;
  vg.fov_h_rad = ctx.camera.fov_h_rad;
  vg.fov_v_rad = ctx.camera.fov_v_rad;
  vg.d_max_m = ctx.camera.d_max_m;
  ViewGainConfig vg_waypoint = vg;
  vg_waypoint.step_rad = config_.waypoint_panorama_step_rad;

  struct Candidate {
    std::vector<Vec3> path;
    ViewGain view;
    double time_s = 0.0;
    double gain_per_s = 0.0;
    std::size_t goal = 0;
    bool exact = false;
  };
  // 2. Paths to every goal, the view gain at their ends and the gain per time (eq. 2.3–2.6);
  // a second round with a larger budget if no goal yields unknown volume.
  Candidate best;
  bool have_best = false;
  for (int round = 0; round < 2 && !have_best; ++round) {
    RrtStarConfig pc = config_.paths;
    // The caller's iteration budget bounds RRT* unless the planner's own setting does.
    if (pc.max_iterations == 0 && ctx.budget.max_iterations > 0) pc.max_iterations = static_cast<int>(ctx.budget.max_iterations);
    pc.goal_radius_m = 0.5 * ctx.camera.d_max_m;  // thesis §2.5.4: within d_max/2 of the goal
    pc.collision_radius_m = ctx.collision_radius_m;
    if (round == 1) {
      pc.budget_s *= config_.retry_budget_factor;
      if (pc.max_iterations > 0) pc.max_iterations = static_cast<int>(pc.max_iterations * config_.retry_budget_factor);
    }
    const RrtStarPaths paths(map, *ctx.distance_field, pc);
    result.evaluations.assign(goals.goals.size(), GoalEvaluation{});
    for (std::size_t g = 0; g < goals.goals.size(); ++g) {
      GoalEvaluation& ev = result.evaluations[g];
      ev.goal_W = goals.goals[g].p_W;
      const PathResult pr = paths.plan(ctx.p_W, goals.goals[g].p_W, subSeed(ctx.seed, 2 * g + static_cast<std::size_t>(round)));
      if (!pr.found || pr.waypoints_W.empty()) continue;
      ev.path_found = true;
      ev.exact = pr.exact;
      Candidate c;
      c.path = pr.waypoints_W;
      // A start moved off an obstacle by the path planner: fly there from where we are.
      if ((c.path.front() - ctx.p_W).norm() > 1e-9) c.path.insert(c.path.begin(), ctx.p_W);
      c.view = computeViewGain(map, c.path.back(), vg);
      ev.view_W = c.path.back();
      ev.gain_m3 = c.view.gain_m3;
      if (c.view.gain_m3 <= 0.0) continue;
      c.time_s = std::max(pathFlightTime(c.path, ctx.yaw_rad, c.view.best_yaw_rad, ctx.limits), 1e-3);
      c.gain_per_s = c.view.gain_m3 / c.time_s;  // thesis eq. 2.5
      ev.time_s = c.time_s;
      ev.gain_per_s = c.gain_per_s;
      c.goal = g;
      c.exact = pr.exact;
      // Ties keep the earlier goal (the better scored): deterministic.
      if (!have_best || c.gain_per_s > best.gain_per_s) {  // thesis eq. 2.6
        best = std::move(c);
        have_best = true;
      }
    }
  }
  const bool any_path = std::any_of(result.evaluations.begin(), result.evaluations.end(),
                                    [](const GoalEvaluation& e) { return e.path_found; });
  if (!have_best && !any_path) {
    // Nowhere to go is not "nothing left to see": the vehicle may be boxed in by unknown
    // space it cannot see from where it is (right above or under it).
    result.status = PlanResult::Status::kFailed;
    result.reason = "no path to any of the " + std::to_string(goals.goals.size()) + " goals (two RRT* rounds)";
    return result;
  }
  if (!have_best) {
    result.status = PlanResult::Status::kExplorationComplete;
    result.reason = "no reachable goal yields unknown volume (" + std::to_string(goals.goals.size()) +
                    " goals, two RRT* rounds)";
    return result;
  }
  // 3. Yaw per waypoint: the best view at every intermediate waypoint, the chosen view at the
  // end, the current heading at the start.
  result.path_W = best.path;
  result.yaw_rad.resize(best.path.size());
  result.yaw_rad.front() = ctx.yaw_rad;
  for (std::size_t i = 1; i + 1 < best.path.size(); ++i)
    result.yaw_rad[i] = computeViewGain(map, best.path[i], vg_waypoint).best_yaw_rad;
  if (best.path.size() > 1) result.yaw_rad.back() = best.view.best_yaw_rad;
  // 4. The trajectory (the shared path → trajectory step): yaw limited per segment, the
  // path's clearance kept, the rest of the turn to the chosen view flown on the spot.
  PathTrajectory flight = pathToTrajectory(best.path, result.yaw_rad, best.view.best_yaw_rad, ctx, config_.trajectory);
  result.yaw_rad = std::move(flight.yaw_rad);
  if (!flight.ok) {
    result.status = PlanResult::Status::kFailed;
    result.reason = flight.error;
    return result;
  }
  result.trajectory = std::move(flight.trajectories);
  if (result.trajectory.empty()) {
    result.status = PlanResult::Status::kFailed;
    result.reason = "the chosen view is where the vehicle already is, facing its best yaw";
    return result;
  }
  result.status = PlanResult::Status::kPlanned;
  result.chosen = best.goal;
  result.predicted_gain_m3 = best.view.gain_m3;
  result.gain_per_s = best.gain_per_s;
  std::ostringstream os;
  os << "goal " << best.goal << (goals.goals[best.goal].random ? " (random)" : " (best scored)") << ": U = "
     << best.view.gain_m3 << " m3 in " << best.time_s << " s, " << (best.exact ? "exact" : "approximate") << " path";
  result.reason = os.str();
  return result;
}

}  // namespace voxplore
