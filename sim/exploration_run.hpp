// Closed-loop software-in-the-loop exploration run (DESIGN §5, thesis §3.4): the quadrotor
// (ODE) flies a scene under the geometric controller, the Embree depth camera and the noise
// models feed the occupancy map, and an exploration planner picks where to go next.
//
// Lockstep, on one integer clock of dynamics steps (default 1 kHz): control every step,
// odometry at 100 Hz, depth at 20 Hz, distance field refresh every 0.5 s, explored volume
// sampled every 100 ms. The planner runs when the drone is idle, as SplatPlanner's original
// loop did; its compute time is charged to simulated time while the drone hovers (measured,
// or a fixed modelled time in deterministic mode so a run replays bit for bit).
//
// Mission: take off from just above the floor to the scene's start pose, turn 360° on the
// spot, explore until the planner reports completion or the time budget ends, then hover
// (2 s after completion). A contact of the collision sphere with the scene ends the run as failed.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "sim/ground_truth.hpp"
#include "sim/reconstruction.hpp"
#include "sim/scene.hpp"
#include "sim/recon_metrics.hpp"
#include "voxplore/planning/exploration_planner.hpp"

namespace voxplore::sim {

struct ExplorationRunConfig {
  std::uint64_t seed = 1;            ///< noise, planner and every other random choice derive from it
  double time_budget_s = 0.0;        ///< simulated seconds; 0 takes the scene's time budget
  std::string planner = "splat";     ///< name in PlannerRegistry
  PlannerParams planner_params;      ///< planner settings (validated by the planner)

  /// Deterministic mode: each planner iteration is charged `modelled_planning_time_s` instead
  /// of its measured compute time, and RRT* stops on an iteration count
  /// (`deterministic_rrt_iterations`, unless planner_params sets rrt_max_iterations).
  bool deterministic = false;
  double modelled_planning_time_s = 0.25;  ///< (0, 10] s; about the thesis' 236 ms per iteration
  int deterministic_rrt_iterations = 1000;  ///< [1, 1e6]; about what 5 ms allow on one core

  double dynamics_rate_hz = 1000.0;  ///< fixed step of dynamics and control, [500, 10000] Hz
  double odometry_rate_hz = 100.0;   ///< must divide the dynamics rate
  double depth_rate_hz = 20.0;       ///< must divide the dynamics rate
  double edf_period_s = 0.5;         ///< distance field refresh, a multiple of the dynamics step
  double volume_period_s = 0.1;      ///< explored-volume samples (volume.csv), a multiple of the step

  bool depth_noise = true;           ///< thesis §3.4.2 jitter + axial noise
  bool odometry_noise = true;        ///< bounded random walk (2.5 cm, 0.5°)
  /// The controller flies on the noisy odometry (position and attitude; velocity and body
  /// rates stay true) instead of ground truth. FLYBO flew on ground truth. Mapping and
  /// planning always use the noisy odometry.
  bool control_on_odometry = false;

  /// Clearance the planner keeps beyond the scene's collision radius: planning_margin_voxels
  /// map voxels plus tracking_margin_m. The field is measured between voxel centres; a voxel
  /// is occupied when the surface passes within one voxel of its centre, so a surface can be
  /// up to one voxel closer than the field says, plus half a voxel for where the vehicle sits
  /// in its own voxel (decision "planner clearance").
  double planning_margin_voxels = 1.5;  ///< [0, 5]
  double tracking_margin_m = 0.03;      ///< [0, 0.5] m
  double planningMargin(double resolution_m) const { return planning_margin_voxels * resolution_m + tracking_margin_m; }
  double edf_clip_m = 1.0;           ///< distance field clip, (0, 10] m
  double planner_time_budget_s = 0.5;
  int render_threads = 2;            ///< depth camera threads, [1, 256]
  /// Consecutive planner failures that end the run, [1, 1000]; after each one the vehicle
  /// turns once on the spot before planning again.
  int max_failed_iterations = 8;
  bool realtime = false;             ///< pace simulated time to the wall clock

  /// Reconstruction TSDF (3 cm, 9 cm truncation) fed with the same noisy frames and poses,
  /// at `reconstruction_rate_hz` (a divisor of the depth rate); scored against the scene's
  /// ground truth every `recall_period_s` of simulated time and at the end.
  bool reconstruction = true;
  double reconstruction_rate_hz = 5.0;  ///< every 0.3 m of flight at 1.5 m/s
  double recall_period_s = 20.0;
  ReconstructionConfig reconstruction_tsdf;

  /// Throws InvalidArgument naming the field, its value and the allowed range.
  void validate() const;
};

/// Reads overrides of `base` from a YAML file whose top-level keys are the field names above
/// (seed, time_budget_s, planner, deterministic, ..., render_threads) plus `planner_params`,
/// a map of planner settings. Throws FormatError naming the file, the line and the key for a
/// syntax error, an unknown key or a value of the wrong type; the result is validated.
ExplorationRunConfig loadRunConfig(const std::string& yaml_path, const ExplorationRunConfig& base = {});

/// Observable volume of a scene: voxels of the box 6-connected to the start through free
/// space, plus the surface voxels bounding them (touching one of them by a face, an edge or a
/// corner), on the map's grid (DESIGN §5).
struct ObservableVolume {
  double reachable_m3 = 0.0;
  double surface_m3 = 0.0;
  double total_m3 = 0.0;
  bool from_cache = false;
  std::array<int, 3> dims{};        ///< grid of the map (x fastest, then y, then z)
  std::vector<std::uint8_t> mask;   ///< 1 for an observable voxel, per map voxel
  std::size_t count = 0;            ///< observable voxels
};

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
  double observed_m3 = 0.0;        ///< known voxels of the final map that are observable
  double coverage = 0.0;           ///< observed / observable, in [0, 1]
  double distance_flown_m = 0.0;
  /// Sim time at which explored volume first reached 90 / 95 / 99 % of its final value.
  double t90_s = 0.0, t95_s = 0.0, t99_s = 0.0;
  std::size_t collisions = 0;
  Vec3 collision_p_W = Vec3::Zero();  ///< first contact, if any
  double collision_t_s = 0.0;
  /// Why the run ended: "exploration complete", "time budget", "collision" or "planner failed".
  std::string end_reason;
  std::size_t iterations = 0;
  double planning_compute_s = 0.0;   ///< measured wall time of every plan() call
  double wall_time_s = 0.0;
  double real_time_factor = 0.0;     ///< sim_duration / wall_time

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

/// Progress report, called about once per wall second (and once at the end).
struct RunProgress {
  double t_s = 0.0;
  double explored_m3 = 0.0;
  double coverage = 0.0;           ///< observed / observable
  double real_time_factor = 0.0;
  std::string phase;
};
using ProgressCallback = std::function<void(const RunProgress&)>;

/// One run. Construct, call run() once, then read the result and the final map.
class ExplorationRun {
 public:
  /// Validates the config, the scene and the planner name (InvalidArgument listing the known
  /// planners). `observable` is the scene's observable volume (computeObservableVolume) on
  /// the map grid of the scene (InvalidArgument if its grid differs). `ground_truth` (may be
  /// null: no reconstruction scores) must outlive the run.
  ExplorationRun(const Scene& scene, const TriangleMesh& mesh, const ExplorationRunConfig& config,
                 const ObservableVolume& observable, const GroundTruth* ground_truth = nullptr);
  ~ExplorationRun();
  ExplorationRun(const ExplorationRun&) = delete;
  ExplorationRun& operator=(const ExplorationRun&) = delete;

  const ExplorationRunResult& run(const ProgressCallback& progress = {});
  const ExplorationRunResult& result() const;
  const voxplore::OccupancyMap& map() const;
  const ReconstructionTsdf& reconstruction() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Computes it at `resolution_m`, or reads it from `cache_dir` (empty: no cache) where an
/// earlier call stored it under a hash of the mesh, box, start and resolution. A cache file
/// that cannot be read, or is corrupt, is ignored (the volume is recomputed and stored again).
ObservableVolume computeObservableVolume(const Scene& scene, const TriangleMesh& mesh, double resolution_m,
                                         const std::string& cache_dir = "");

/// Default cache folder: $VOXPLORE_CACHE_DIR, else $XDG_CACHE_HOME/voxplore, else
/// $HOME/.cache/voxplore, else empty (no cache).
std::string defaultCacheDir();

/// Writes volume.csv, recall.csv, iterations.csv, trajectory.csv, summary.json and
/// timing.json into `out_dir` (created if missing), plus map.vxm and occupied.ply from `map`
/// and reconstruction.ply from `reconstruction` (if given). In deterministic
/// runs summary.json holds no wall-clock figure (they are in timing.json), so that two runs
/// with one seed write identical summaries. Throws Error naming the file that failed.
void writeRunOutputs(const ExplorationRunResult& result, const voxplore::OccupancyMap& map,
                     const std::string& out_dir, const ReconstructionTsdf* reconstruction = nullptr);

/// summary.json's text.
std::string summaryJson(const ExplorationRunResult& result);

}  // namespace voxplore::sim
