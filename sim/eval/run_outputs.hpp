// What one simulated exploration run records (its samples, iterations and scores) and the
// files it writes: volume.csv, recall.csv, iterations.csv, trajectory.csv, summary.json,
// timing.json, map.vxm, occupied.ply, reconstruction.ply.
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "sim/eval/recon_metrics.hpp"
#include "voxplore/core/occupancy_map.hpp"
#include "voxplore/core/pose.hpp"
#include "voxplore/recon/reconstruction_tsdf.hpp"

namespace voxplore::sim {

/// One explored-volume sample (volume.csv).
struct VolumeSample {
  double t_s = 0.0;
  double explored_m3 = 0.0;       ///< known volume of the map
  double observed_m3 = 0.0;       ///< known and observable (coverage × observable volume)
  double distance_flown_m = 0.0;
};

/// One recall sample (recall.csv).
struct RecallSample {
  double t_s = 0.0;
  double recall = 0.0;                   ///< R(M, G, 2τ), eq. 3.6
  std::size_t reconstructed_points = 0;  ///< after τ downsampling
};

/// One planner iteration (iterations.csv).
struct IterationRecord {
  double t_s = 0.0;           ///< sim time when the planner started
  double compute_ms = 0.0;    ///< measured wall time of plan()
  double charged_s = 0.0;     ///< sim time charged (measured, or modelled in deterministic mode)
  std::size_t goals = 0;
  std::string status;         ///< planned, complete or failed
  double gain_m3 = 0.0;       ///< U of the chosen view
  double gain_per_s = 0.0;    ///< g = U / T of the chosen path
  double trajectory_s = 0.0;  ///< duration of the trajectory flown next
  std::string reason;         ///< the planner's explanation
  /// Frontier voxels of the map, and those the planner's global search still reaches (not
  /// set aside); -1 when the planner does not search globally.
  long long frontiers = -1;
  long long reachable_frontiers = -1;
};

/// One flown pose (trajectory.csv), at the odometry rate.
struct PoseSample {
  double t_s = 0.0;
  Vec3 p_W = Vec3::Zero();
  Eigen::Quaterniond q_WB = Eigen::Quaterniond::Identity();
  Vec3 v_W = Vec3::Zero();
};

struct ExplorationRunResult {
  std::string scene;
  std::string planner;
  std::uint64_t seed = 0;
  bool deterministic = false;
  double time_budget_s = 0.0;
  double sim_duration_s = 0.0;
  double explored_m3 = 0.0;        ///< known (free + occupied) volume of the final map
  double observable_m3 = 0.0;      ///< see ObservableVolume
  double observed_m3 = 0.0;        ///< observable voxels of the final map a sensor observed (not only the body-sphere step)
  double coverage = 0.0;           ///< observed / observable, in [0, 1]
  double distance_flown_m = 0.0;
  /// Sim time at which the coverage (observed / observable) first reached 90 / 95 / 99 %;
  /// -1 if it never did.
  double t90_s = -1.0, t95_s = -1.0, t99_s = -1.0;
  std::size_t depth_frames = 0;
  /// Depth readings the noise model pushed to or past the range (or to zero or below):
  /// invalid, dropped by the integrator (DepthNoise::lastOutOfRange), over every frame.
  std::size_t depth_pixels_out_of_range = 0;
  std::uint64_t controller_fallbacks = 0;  ///< MultirotorController::fallbacks() at the end
  std::uint64_t controller_holds = 0;      ///< holds asked of the mission after 10 fallbacks in a row
  /// Replanning while flying (Mission): requests sent in flight, answers taken over, answers
  /// dropped as late, trajectories refused for not starting at the hand-over state.
  std::uint64_t requests_in_flight = 0, handovers = 0, late_plans = 0, refused_handovers = 0;
  std::size_t collisions = 0;
  Vec3 collision_p_W = Vec3::Zero();  ///< first contact, if any
  double collision_t_s = 0.0;
  /// Why the run ended: "exploration complete", "time budget", "collision" or "planner failed".
  std::string end_reason;
  std::size_t iterations = 0;
  /// Frontiers at the last planner iteration (IterationRecord; -1: not known).
  long long frontiers_at_end = -1;
  long long reachable_frontiers_at_end = -1;
  double planning_compute_s = 0.0;   ///< measured wall time of every plan() call
  /// The planner's own figures (ExplorationPlanner::statistics()), e.g. its map's dropped frames.
  std::vector<std::pair<std::string, double>> planner_stats;
  double wall_time_s = 0.0;
  double real_time_factor = 0.0;     ///< sim_duration / wall_time
  /// Wall time of the loop per stage, s: timing.json's "stages_s" (docs/outputs.md).
  struct StageTimes {
    double render = 0, noise = 0, map_integration = 0, planner_map = 0, distance_field = 0, planning = 0,
           mission = 0, control = 0, dynamics = 0, reconstruction = 0, recall_scoring = 0, volume_scoring = 0,
           final_scoring = 0, link = 0;
    double other = 0;  ///< wall_time_s less the others
    /// (name, seconds) in the documented order.
    std::vector<std::pair<const char*, double>> named() const;
  } stages;
  /// Before the loop: loading the scene, the observable volume and the ground truth, s (the
  /// application measures it; 0 if not).
  double preparation_s = 0.0;

  /// Reconstruction scores at the end (thesis eq. 3.5–3.11); `scored` false without a ground
  /// truth or with the reconstruction off.
  bool scored = false;
  ReconstructionScore reconstruction;
  double ground_truth_saturation = 0.0;  ///< GroundTruth::last_batch_new_fraction
  std::size_t ground_truth_points = 0;

  std::vector<VolumeSample> volume;
  std::vector<RecallSample> recall;
  std::vector<IterationRecord> iteration_log;
  std::vector<PoseSample> poses;
};


/// Writes volume.csv, recall.csv, iterations.csv, trajectory.csv, summary.json and
/// timing.json into `out_dir` (created if missing), plus map.vxm and occupied.ply from `map`
/// and reconstruction.ply from `reconstruction` (if given; its vertices clustered in cubes of
/// mesh_cluster_m when that is above 0, clusterVertices). In deterministic
/// runs summary.json holds no wall-clock figure (they are in timing.json), so that two runs
/// with one seed write identical summaries. Throws Error naming the file that failed.
void writeRunOutputs(const ExplorationRunResult& result, const voxplore::OccupancyMap& map,
                     const std::string& out_dir, const ReconstructionTsdf* reconstruction = nullptr,
                     double mesh_cluster_m = 0.0);

/// summary.json's text.
std::string summaryJson(const ExplorationRunResult& result);

}  // namespace voxplore::sim
