// The interface every exploration planner implements (SplatPlanner and the baselines), and
// the registry that creates them by name from configuration. OMPL's Planner is the model: one
// class per planner, interchangeable behind one interface; adding a planner is one new file
// pair and one registration.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "voxplore/core/camera.hpp"
#include "voxplore/core/depth_image.hpp"
#include "voxplore/core/distance_field.hpp"
#include "voxplore/core/occupancy_map.hpp"
#include "voxplore/planning/min_snap_trajectory.hpp"
#include "voxplore/planning/velocity_follower.hpp"

namespace voxplore {

/// How much a planner may spend on one iteration. The caller decides (OMPL's termination
/// condition is the model): a wall-clock budget, and optionally a count of the planner's own
/// units of work. With max_iterations > 0 the planner stops on counts alone and never reads a
/// clock, so an iteration replays exactly (deterministic runs); each planner documents its
/// unit (SplatPlanner: RRT* iterations per goal query).
struct PlanningBudget {
  /// Compute budget of the whole iteration, (0, 600] s. Planners start no new sampling query
  /// once it is spent (each planner documents which of its steps it bounds); not read with
  /// max_iterations > 0.
  double time_s = 0.5;
  std::size_t max_iterations = 0; ///< 0: bounded by time only; else [1, 1e8]
  bool deterministic() const { return max_iterations > 0; }
};

/// What a planner may read for one iteration. The map and distance field are read-only and
/// must outlive the call; the planner owns no thread and no clock.
struct PlanningContext {
  const OccupancyMap* map = nullptr;
  const DistanceField* distance_field = nullptr;
  Vec3 p_W = Vec3::Zero();         ///< current position
  double yaw_rad = 0.0;            ///< current heading
  TrajectoryLimits limits;         ///< v_max, a_max, yaw-rate limit
  double collision_radius_m = 0.3;  ///< the vehicle's radius plus the mission's planning margin
  double vehicle_radius_m = 0.3;    ///< the vehicle's own radius, without margin (<= collision_radius_m)
  CameraConfig camera = CameraConfig::flybo();
  std::uint64_t seed = 0;          ///< every random choice of the iteration derives from it
  PlanningBudget budget;           ///< what the iteration may spend
  /// Estimated positions of the vehicle since the previous iteration, oldest first (a point
  /// every few centimetres of motion): where it has flown, so it can fly there again.
  std::vector<Vec3> flown_W;
  /// Replanning while flying: the vehicle keeps flying its committed reference while the
  /// planner runs, and the new reference takes over `handover_s` after the request, from
  /// `start` (the committed reference then: position, derivatives, yaw). A trajectory must
  /// start there (MinSnapTrajectory::plan with TrajectoryStart::of(start)); a velocity
  /// reference is joined smoothly by the mission. When the vehicle hovers while the planner
  /// runs (in_flight false), `start` is the hover at p_W, yaw_rad.
  bool in_flight = false;
  double handover_s = 0.0;
  TrajectoryPoint start;
  /// How the mission flies a velocity reference (PlanResult::velocity): a planner that steers
  /// by velocity predicts the way with a VelocityFollower of these settings.
  VelocityFollowerSettings follower;
  /// Throws InvalidArgument naming what is missing or out of range.
  void validate() const;
};

/// How one goal fared in an iteration (why the chosen one was chosen).
struct GoalEvaluation {
  Vec3 goal_W = Vec3::Zero();
  bool path_found = false;
  bool exact = false;        ///< the path reaches the goal region (else: closest approach)
  Vec3 view_W = Vec3::Zero();  ///< path end
  double gain_m3 = 0.0;      ///< U at the path end (eq. 2.4)
  double time_s = 0.0;       ///< T of the path (eq. 2.5)
  double gain_per_s = 0.0;   ///< g = U / T
  bool global = false;       ///< the path comes from the global search, not RRT*
};

/// Frontiers at the time of an iteration, for planners that search the known free space
/// globally (known == false otherwise).
struct FrontierCounts {
  bool known = false;
  std::size_t total = 0;      ///< frontier voxels of the map
  std::size_t reachable = 0;  ///< reachable through known free space, not set aside
  std::size_t set_aside = 0;  ///< reachable, but found not observable from their access pose
};


/// The outcome of one planner iteration.
struct PlanResult {
  /// kContinue (only in answer to a request in flight): keep flying the committed reference.
  enum class Status { kPlanned, kExplorationComplete, kFailed, kContinue };
  Status status = Status::kFailed;
  std::vector<Vec3> path_W;               ///< chosen path, current position first
  std::vector<double> yaw_rad;            ///< yaw per waypoint
  std::vector<MinSnapTrajectory> trajectory;  ///< trajectories to fly one after the other (none if not planned)
  /// Set (with status kPlanned and no trajectory): fly this velocity reference instead.
  std::optional<VelocityReference> velocity;
  /// Replanning while flying: ask to be called again this long after the new reference took
  /// over (or after this answer, for kContinue), and/or this long before the committed
  /// trajectories end; 0 and 0: when the vehicle is idle again (SplatPlanner's loop).
  /// [0, 600] s each.
  double replan_period_s = 0.0;
  double replan_before_end_s = 0.0;
  double predicted_gain_m3 = 0.0;         ///< U of the chosen path's end view
  double gain_per_s = 0.0;                ///< g = U / T (thesis eq. 2.5)
  std::size_t goals_considered = 0;
  /// Sampling queries (SplatPlanner: RRT* per goal) not started because the iteration's
  /// PlanningBudget::time_s was spent; always 0 with a deterministic budget.
  std::size_t queries_skipped_for_budget = 0;
  std::vector<GoalEvaluation> evaluations;  ///< every goal of the deciding round
  std::size_t chosen = 0;                 ///< index into evaluations when planned
  std::string reason;                     ///< why this result (chosen goal, or why none)
  FrontierCounts frontiers;               ///< what is left to explore
};

/// A depth frame as the mapping receives it, for planners that keep a map of their own (NBVP
/// and AEP keep an OctoMap, as their public code does).
struct DepthObservation {
  const DepthImage* depth_m = nullptr;     ///< z-depth per pixel
  const PinholeCamera* camera = nullptr;   ///< the frame's camera
  Transform T_WC = Transform::Identity();  ///< camera pose (the estimate the mapping uses)
  double t_s = 0.0;                        ///< time of the frame (simulated time in the simulator)
  bool deterministic = false;              ///< model compute costs instead of measuring them
};

class ExplorationPlanner {
 public:
  virtual ~ExplorationPlanner() = default;
  virtual std::string name() const = 0;
  /// One iteration. Planning failures are results, not exceptions; only a malformed context
  /// throws (InvalidArgument).
  virtual PlanResult plan(const PlanningContext& context) = 0;
  /// Every depth frame, as it arrives (on the drone from a thread of its own, possibly while
  /// plan() runs). Planners with a map of their own take them; the others ignore them. Never
  /// throws.
  virtual void observe(const DepthObservation& /*frame*/) {}
  /// Whether observe() does anything: the onboard binary copies the frames for it only then.
  virtual bool observes() const { return false; }
  /// Figures of the planner's own by name (summary.json "planner_stats"), e.g. the frames
  /// its mapping dropped.
  virtual std::vector<std::pair<std::string, double>> statistics() const { return {}; }
};

/// Planner settings as key → value text, parsed and validated by each planner (errors name
/// the key, the value and what is allowed). Unknown keys are errors.
using PlannerParams = std::map<std::string, std::string>;

/// Planners by name. Thread-safe: planners may be registered and created from any thread.
class PlannerRegistry {
 public:
  using Factory = std::function<std::unique_ptr<ExplorationPlanner>(const PlannerParams&)>;
  static PlannerRegistry& instance();
  /// Throws InvalidArgument if `name` is taken or empty.
  void add(const std::string& name, Factory factory);
  /// Throws InvalidArgument naming `name` and listing the known planners if it is unknown.
  std::unique_ptr<ExplorationPlanner> create(const std::string& name, const PlannerParams& params = {}) const;
  /// Names in alphabetical order.
  std::vector<std::string> names() const;
  bool contains(const std::string& name) const;

 private:
  mutable std::mutex mutex_;
  std::map<std::string, Factory> factories_;
};

}  // namespace voxplore
