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

#include "sim/eval/ground_truth.hpp"
#include "sim/eval/observable_volume.hpp"
#include "sim/eval/run_outputs.hpp"
#include "sim/sitl/onboard_link.hpp"
#include "sim/sitl/run_config.hpp"
#include "sim/vehicle/fc_sitl.hpp"
#include "sim/world/scene.hpp"
#include "voxplore/control/controller.hpp"
#include "voxplore/core/occupancy_map.hpp"
#include "voxplore/recon/reconstruction_tsdf.hpp"
#include "voxplore/viz/live_view.hpp"

namespace voxplore::sim {

/// Progress report, called about once per wall second (and once at the end).
struct RunProgress {
  double t_s = 0.0;
  double explored_m3 = 0.0;
  double coverage = 0.0;           ///< observed / observable
  double real_time_factor = 0.0;
  std::string phase;
};
using ProgressCallback = std::function<void(const RunProgress&)>;

/// The odometry's error as a world-frame transform E: T_WB_est = E · T_WB_true, with
/// E = (R_E, e_W), and its rates (ė, and ω_E, the angular velocity of R_E in W).
struct OdometryError {
  Mat3 R_E = Mat3::Identity();
  Vec3 e_W = Vec3::Zero();
  Vec3 e_rate_W = Vec3::Zero();
  Vec3 omega_E_W = Vec3::Zero();
};

/// The state an estimator with that error reports (`--control-on-odometry`): position and
/// attitude through E, and their exact time derivatives, velocity and body rates.
MultirotorState estimatedState(const MultirotorState& truth, const OdometryError& err);

/// The planner settings of a run: the scene's for its planner (Scene::planner_params), with
/// the run config's planner_params over them key by key.
PlannerParams plannerParamsFor(const Scene& scene, const ExplorationRunConfig& config);

/// What a run of a scene needs in memory, estimated before anything is allocated.
struct RunMemoryEstimate {
  std::array<std::int64_t, 3> dims{};  ///< voxels per axis of the map grid
  std::uint64_t voxels = 0;
  std::uint64_t bytes_per_voxel = 0;   ///< of every grid the run holds over the map's voxels
  std::uint64_t log_bytes = 0;         ///< the time series the run keeps (volume, poses, recall)
  std::uint64_t bytes = 0;             ///< grids + logs + mesh + fixed overhead
};

/// The grids of a run over the map's voxels: the occupancy map, the distance field and its
/// solve box, the planner's reachability (steps, classes, bit sets) and the observable
/// volume's masks; plus the scene mesh and its ray-tracing structure, plus a fixed overhead
/// (libraries, thread stacks). The reconstruction, which grows with the surface seen rather
/// than the box, is not included. The logs grow with the budget (the scene's, or the
/// config's) over their periods: a million-second budget at 100 Hz odometry is 10⁸ poses.
RunMemoryEstimate estimateRunMemory(const Scene& scene, const TriangleMesh& mesh,
                                    const ExplorationRunConfig& config = {});

/// Throws ResourceError naming the box, the resolution, the voxel count, the bytes needed
/// and the limit (memoryLimit()) when the run would not fit; InvalidArgument when the grid
/// exceeds the map's per-axis or total voxel limits.
void checkRunMemory(const Scene& scene, const TriangleMesh& mesh, const ExplorationRunConfig& config = {});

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

  /// SITL with the onboard binary: the run publishes the sensors and the vehicle's state on
  /// `link` (which must outlive run()) in real time, and flies the references it receives
  /// instead of running the mission and the planner itself; it scores the flight as always
  /// (its own map of the same frames). It ends when the onboard reports "landed" or "aborted"
  /// (and 1 s more), at the time budget, or on a collision. Call before run().
  void setOnboardLink(OnboardLink* link);
  /// SITL over MAVLink (with an onboard link): the emulated flight controller `fc` (which must
  /// outlive run()) flies the vehicle instead of the LCM references, and the vehicle's state
  /// goes to the onboard binary through it, not over LCM. Call before run().
  void setFlightController(FcSitl* fc);
  /// Shows the run as it flies (a live server, a recording): the estimated pose, the depth
  /// frames, the map, the plans and the status go to `view` (which must outlive run()). It
  /// only reads: a run with a view flies exactly as one without. Call before run().
  void setLiveView(viz::LiveView* view);
  /// What preparing the run took before it was constructed (loading the scene, the observable
  /// volume, the ground truth), s: reported in timing.json.
  void setPreparationTime(double seconds);
  const ExplorationRunResult& run(const ProgressCallback& progress = {});
  const ExplorationRunResult& result() const;
  const voxplore::OccupancyMap& map() const;
  const ReconstructionTsdf& reconstruction() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};


}  // namespace voxplore::sim
