// Settings of one simulated exploration run (rates, noise, planner, mission margins,
// reconstruction), validated, and read from YAML.
#pragma once

#include <cstdint>
#include <limits>
#include <map>
#include <string>

#include "voxplore/planning/exploration_planner.hpp"
#include "voxplore/recon/reconstruction_tsdf.hpp"

namespace voxplore::sim {

struct ExplorationRunConfig {
  std::uint64_t seed = 1;            ///< noise, planner and every other random choice derive from it
  double time_budget_s = 0.0;        ///< simulated seconds; 0 takes the scene's time budget
  std::string planner = "splat";     ///< name in PlannerRegistry
  PlannerParams planner_params;      ///< planner settings (validated by the planner)
  /// The controller's own settings (NmpcControllerConfig::fromParams), as text.
  std::map<std::string, std::string> controller_params;
  std::string controller = "geometric";  ///< builtinControllerNames(): "geometric" or "nmpc" (through the attitude loop)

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

  /// Clearance the planner keeps beyond the scene's collision radius (MissionConfig).
  double planning_margin_voxels = 1.5;  ///< [0, 5]
  double tracking_margin_m = 0.03;      ///< [0, 0.5] m
  double edf_clip_m = 1.0;           ///< distance field clip, (0, 10] m
  double planner_time_budget_s = 0.5;
  int render_threads = 2;            ///< depth camera threads, [1, 256]
  /// Consecutive planner failures that end the run, [1, 1000]; after each one the vehicle
  /// turns once on the spot before planning again.
  int max_failed_iterations = 8;
  bool realtime = false;             ///< pace simulated time to the wall clock
  /// Simulated seconds per wall second when paced (realtime, or SITL with the onboard binary),
  /// [0.01, 100]. Other than 1 with the onboard binary, the simulator publishes its clock and
  /// the onboard runs on it (clock: sim).
  double rate_factor = 1.0;
  /// The full mission of a real flight (FlightSupervisor: take-off from the spawn point,
  /// explore, return to the start pose, land) instead of the benchmark's ending (hover at
  /// completion or at the budget). The time budget then bounds the exploration; the return
  /// and the landing get 300 s more.
  bool full_mission = false;

  /// Reconstruction TSDF (3 cm, 9 cm truncation) fed with the same noisy frames and poses,
  /// at `reconstruction_rate_hz` (a divisor of the depth rate); scored against the scene's
  /// ground truth every `recall_period_s` of simulated time and at the end.
  bool reconstruction = true;
  double reconstruction_rate_hz = 5.0;  ///< every 0.3 m of flight at 1.5 m/s
  double recall_period_s = 20.0;
  ReconstructionConfig reconstruction_tsdf;
  /// reconstruction.ply at the end (mesh: final; none writes no mesh), its vertices clustered
  /// in cubes of mesh_cluster_m (clusterVertices; default the reconstruction voxel, 77 MB for
  /// a MAZE run; 0: the full mesh, a vertex per crossed voxel edge, 297 MB). [0, 1] m; the
  /// scores use the full surface either way.
  bool write_mesh = true;
  double mesh_cluster_m = 0.03;
  /// Heights (world z, m) of the ground truth's viewpoints: restricts the scored surface to
  /// what is seen from the band a drone flies in. Default: every reachable height.
  double ground_truth_min_z_m = -std::numeric_limits<double>::infinity();
  double ground_truth_max_z_m = std::numeric_limits<double>::infinity();
  /// The camera's mount (CameraConfig::T_BC): its optical centre in the body frame (FLU,
  /// metres; a real drone's sits about 0.1 m forward) and its optical axis pitched down by
  /// camera_tilt_rad. Default: at the centre of mass, looking along x_B (the thesis').
  Vec3 camera_mount_m = Vec3::Zero();
  double camera_tilt_rad = 0.0;

  /// Throws InvalidArgument naming the field, its value and the allowed range.
  void validate() const;
};

/// Reads overrides of `base` from a YAML file whose top-level keys are the field names above
/// (seed, time_budget_s, planner, deterministic, ..., render_threads) plus `planner_params`,
/// a map of planner settings. Throws FormatError naming the file, the line and the key for a
/// syntax error, an unknown key or a value of the wrong type; the result is validated.
ExplorationRunConfig loadRunConfig(const std::string& yaml_path, const ExplorationRunConfig& base = {});

/// The same on the text of such a file; `yaml_path` names it in messages.
ExplorationRunConfig parseRunConfigText(const std::string& text, const std::string& yaml_path,
                                        const ExplorationRunConfig& base = {});

/// Steps of the dynamics clock in one period; throws InvalidArgument naming `field` unless the
/// period is a whole number (at least one) of steps.
std::int64_t stepsPerPeriod(const char* field, double period_s, double step_s);

}  // namespace voxplore::sim
