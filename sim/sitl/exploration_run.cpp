#include "sim/sitl/exploration_run.hpp"

#include <algorithm>
#include <chrono>
#include <sstream>
#include <cmath>
#include <thread>

#include "sim/sensors/depth_camera.hpp"
#include "sim/sensors/sensor_noise.hpp"
#include "sim/vehicle/attitude_loop.hpp"
#include "sim/vehicle/quadrotor.hpp"
#include "voxplore/control/controller.hpp"
#include "voxplore/core/error.hpp"
#include "voxplore/core/mapper.hpp"
#include "voxplore/core/memory_budget.hpp"
#include "voxplore/core/random.hpp"
#include "voxplore/core/time.hpp"
#include "voxplore/mission/flight_supervisor.hpp"
#include "voxplore/mission/mission.hpp"
#include "voxplore/planning/return_path.hpp"
#include "voxplore/planning/builtin_planners.hpp"

namespace voxplore::sim {

namespace {

using Clock = std::chrono::steady_clock;

double secondsSince(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

/// Adds the wall time from its construction to its destruction to `*acc`: one stage's share
/// of a run (timing.json's "stages_s").
class StageTimer {
 public:
  explicit StageTimer(double* acc) : acc_(acc), t0_(Clock::now()) {}
  ~StageTimer() { *acc_ += secondsSince(t0_); }
  StageTimer(const StageTimer&) = delete;
  StageTimer& operator=(const StageTimer&) = delete;

 private:
  double* acc_;
  Clock::time_point t0_;
};

}  // namespace

// ---------------------------------------------------------------------------------------------
// The run: the simulation modules (scene, Embree camera and noise, ODE vehicle) stand in for the
// drone's drivers; the mapper, the mission, the planner and the controller are the flight code.

struct ExplorationRun::Impl {
  Scene scene;
  ExplorationRunConfig cfg;
  const ObservableVolume& observable;
  const GroundTruth* ground_truth = nullptr;
  std::unique_ptr<PointIndex> ground_truth_index;  ///< at ε = 2τ = 4 cm
  TriangleMesh scene_mesh;
  ReconstructionTsdf recon;
  double observable_m3 = 0.0;
  PinholeCamera camera;
  Transform T_BC;  ///< the camera's mount (CameraConfig::T_BC)
  Mapper mapper;
  DepthCamera depth_camera;
  DepthNoise depth_noise;
  OdometryNoise odometry_noise;
  QuadrotorParams params;  ///< hummingbird, with the scene's collision radius
  Quadrotor quad;
  std::unique_ptr<MultirotorController> controller;
  std::unique_ptr<AttitudeLoop> attitude_loop;  ///< for a controller that commands attitude and thrust
  std::unique_ptr<ExplorationPlanner> planner;
  viz::LiveView* view = nullptr;
  Mission mission;
  ExplorationRunResult result;
  ExplorationRunResult::StageTimes& stages = result.stages;  ///< timing.json's "stages_s"
  /// Voxels the body-sphere step marked free before any sensor saw them: known, not
  /// observed, until a depth frame updates them (their weight then exceeds the step's 1).
  std::vector<std::uint8_t> body_cleared;
  std::vector<std::size_t> cleared_now;

  // The planner's answer, delivered to the mission once its charged compute time has elapsed.
  bool thinking = false;
  std::int64_t think_until_k = 0;
  int last_hold_streak = 0;  ///< the controller's fallback streak at the last hold asked
  PlanResult pending;

  // The full mission (ExplorationRunConfig::full_mission).
  std::unique_ptr<FlightSupervisor> supervisor;
  bool thinking_return = false;
  ReturnPath pending_return;

  // SITL with the onboard binary (setOnboardLink).
  OnboardLink* link = nullptr;
  FcSitl* fc_sitl = nullptr;    ///< SITL over MAVLink (setFlightController)
  bool fc_airborne = false;     ///< the emulated flight controller has had the vehicle take off
  Vec3 spawn_W = Vec3::Zero();  ///< the take-off point (beginMission)
  TimeNs link_t0 = 0;           ///< the link's clock at step 0
  FlatReference fc_hold;        ///< the stand-in flight controller's hold
  FlatReference land_hold;      ///< where it touched down
  FlatReference link_reference; ///< the stand-in's reference of this step
  bool fc_holding = true;
  bool landed = false;

  Impl(const Scene& s, const TriangleMesh& mesh, const ExplorationRunConfig& c, const ObservableVolume& obs,
       const GroundTruth* gt)
      : scene(s),
        cfg(c),
        observable(obs),
        ground_truth(gt),
        scene_mesh(mesh),
        recon(reconConfig(c)),
        observable_m3(obs.total_m3),
        camera(cameraOf(s, c)),
        mapper(mapperConfigOf(s, c), camera),
        depth_camera(mesh, camera, c.render_threads),
        depth_noise(depthNoiseConfig(c, camera), subSeed(c.seed, 1)),
        odometry_noise(odometryNoiseConfig(c), subSeed(c.seed, 2)),
        params(paramsFor(s)),
        quad(params, quadConfig(c)),
        controller(createController(c.controller, params, c.controller_params)),
        mission(missionConfigOf(s, c)) {
    T_BC = camera.T_BC();
    quad.setScene(mesh);
    // A controller that commands an attitude and a thrust flies through the simulated flight
    // controller's attitude loop, as it would on a PX4 or ArduPilot vehicle.
    if (controller->outputKind() == MultirotorSetpoint::Kind::kAttitudeThrust)
      attitude_loop = std::make_unique<AttitudeLoop>(params);
    // With the onboard binary, only the newest reference is known: the preview holds it.
    controller->setReferencePreview([this](TimeNs t) { return link || cfg.full_mission ? link_reference : mission.previewAt(t); });
    registerBuiltinPlanners();
    planner = PlannerRegistry::instance().create(cfg.planner, plannerParamsFor(s, cfg));
    const OccupancyMap& map = mapper.map();
    if (observable.dims[0] != map.dims().x() || observable.dims[1] != map.dims().y() ||
        observable.dims[2] != map.dims().z() || observable.mask.size() != map.numVoxels())
      throw InvalidArgument("observable volume of scene '" + scene.name + "' is on another grid than its map");
    body_cleared.assign(map.numVoxels(), 0);
  }

  double dt() const { return 1.0 / cfg.dynamics_rate_hz; }
  /// Simulated time of step k on the mission's clock.
  TimeNs timeOf(std::int64_t k) const { return nanoseconds(static_cast<double>(k) / cfg.dynamics_rate_hz); }

  /// Recall of the reconstruction now against the ground truth (eq. 3.5–3.6 at ε = 2τ).
  RecallSample recallNow(double t_s) const {
    RecallSample r;
    r.t_s = t_s;
    const std::vector<Vec3> m = downsampleMean(recon.surfacePoints(), 0.02);
    r.reconstructed_points = m.size();
    r.recall = recallOf(*ground_truth_index, m);
    return r;
  }

  /// Voxels of the map a sensor observed that are observable, m³: known voxels, less those
  /// only the body-sphere step made known.
  double observedM3() const {
    const OccupancyMap& map = mapper.map();
    std::size_t n = 0;
    const std::vector<Voxel>& v = map.voxels();
    for (std::size_t i = 0; i < v.size(); ++i)
      n += observable.mask[i] & (v[i].state != VoxelState::kUnknown) & (!body_cleared[i] | (v[i].weight > 1));
    const double r = map.resolution();
    return static_cast<double>(n) * r * r * r;
  }
  /// Observed share of the observable volume, for `observed_m3` (observedM3()).
  double coverageOf(double observed_m3) const {
    const double r = mapper.map().resolution();
    return observable.count > 0 ? observed_m3 / (static_cast<double>(observable.count) * r * r * r) : 0.0;
  }
  double coverageNow() const { return coverageOf(observedM3()); }

  static MapperConfig mapperConfigOf(const Scene& s, const ExplorationRunConfig& c) {
    MapperConfig m;
    m.map.box_min_W = s.box.min_W;
    m.map.box_max_W = s.box.max_W;
    m.map.resolution_m = s.resolution_m;
    m.edf_clip_m = c.edf_clip_m;
    m.edf_period_s = c.edf_period_s;
    return m;
  }
  // The scene's camera on the run's mount.
  static CameraConfig cameraOf(const Scene& s, const ExplorationRunConfig& c) {
    CameraConfig cam = s.cameraConfig();
    if (c.camera_tilt_rad != 0.0)  // FLU: a positive pitch lowers the nose
      cam.T_BC.linear() = Eigen::AngleAxisd(c.camera_tilt_rad, Vec3::UnitY()).toRotationMatrix() * R_BC_optical();
    cam.T_BC.translation() = c.camera_mount_m;
    return cam;
  }
  static DepthNoiseConfig depthNoiseConfig(const ExplorationRunConfig& c, const PinholeCamera& cam) {
    DepthNoiseConfig n;
    n.enabled = c.depth_noise;
    n.d_max_m = cam.dMax();
    n.threads = c.render_threads;
    return n;
  }
  static ReconstructionConfig reconConfig(const ExplorationRunConfig& c) {
    ReconstructionConfig r = c.reconstruction_tsdf;
    r.threads = c.render_threads;
    return r;
  }
  static OdometryNoiseConfig odometryNoiseConfig(const ExplorationRunConfig& c) {
    OdometryNoiseConfig n;
    n.enabled = c.odometry_noise;
    return n;
  }
  static QuadrotorParams paramsFor(const Scene& s) {
    QuadrotorParams p = QuadrotorParams::hummingbird();
    p.collision_radius_m = s.collision_radius_m;  // the scene's mav radius (DESIGN §8)
    return p;
  }
  static QuadrotorSimConfig quadConfig(const ExplorationRunConfig& c) {
    QuadrotorSimConfig q;
    q.step_rate_hz = c.dynamics_rate_hz;
    return q;
  }
  static MissionConfig missionConfigOf(const Scene& s, const ExplorationRunConfig& c) {
    MissionConfig m;
    m.limits.v_max = s.limits.v_max_mps;
    m.limits.a_max = s.limits.a_max_mps2;
    m.limits.yaw_rate_max = s.limits.yaw_rate_max_radps;
    m.collision_radius_m = s.collision_radius_m;
    m.planning_margin_voxels = c.planning_margin_voxels;
    m.tracking_margin_m = c.tracking_margin_m;
    m.max_failed_iterations = c.max_failed_iterations;
    m.camera = cameraOf(s, c);
    m.seed = c.seed;
    m.planner_budget.time_s = c.planner_time_budget_s;
    // Deterministic mode: planners stop on counts, never on the clock.
    if (c.deterministic) m.planner_budget.max_iterations = static_cast<std::size_t>(c.deterministic_rrt_iterations);
    return m;
  }

  /// Take-off point: 0.8 m below the start (1.2 m above the floor in every shipped scene),
  /// if the collision sphere is clear there with 5 cm to spare; else the start itself.
  Vec3 spawnPoint() const {
    const Vec3 below = scene.start.p_W - Vec3(0.0, 0.0, 0.8);
    const double r = params.collision_radius_m;
    if (scene.box.contains(below) && quad.distanceToScene(below, r + 1.0) > r + 0.05) return below;
    return scene.start.p_W;
  }

  void beginMission() {
    spawn_W = spawnPoint();
    QuadrotorState s0;
    s0.p_W = spawn_W;
    s0.R_WB = bodyPose(Vec3::Zero(), scene.start.yaw_rad).linear();
    s0.rotor_speeds_radps.fill(params.hoverRotorSpeedRadps());
    quad.reset(s0, 0.0);
    mission.start(timeOf(0), spawn_W, scene.start.p_W, scene.start.yaw_rad);
    if (cfg.full_mission) {
      FlightSupervisorConfig fc;
      fc.exploration = missionConfigOf(scene, cfg);
      fc.box_min_W = scene.box.min_W;
      fc.box_max_W = scene.box.max_W;
      // From the spawn point (the "ground") to the start pose.
      fc.takeoff_height_m = std::max(0.3, scene.start.p_W.z() - spawn_W.z());
      fc.look_height_m = 0.1;
      fc.auto_start = true;
      fc.time_budget_s = cfg.time_budget_s > 0.0 ? cfg.time_budget_s : scene.time_budget_s;
      supervisor = std::make_unique<FlightSupervisor>(fc);
      fc_hold = FlatReference::hover(spawn_W, scene.start.yaw_rad);
    }
  }

  /// A return path for the full mission, charged like a planner iteration.
  void thinkReturn(std::int64_t k, const ReturnRequest& request) {
    const StageTimer stage(&stages.planning);
    const Clock::time_point t0 = Clock::now();
    mapper.refreshNow();
    pending_return = planReturnPath(supervisor->returnContext(request, mapper), request.to_W);
    const double compute_s = secondsSince(t0);
    const double charged = cfg.deterministic ? cfg.modelled_planning_time_s : compute_s;
    think_until_k = k + std::max<std::int64_t>(1, static_cast<std::int64_t>(std::ceil(charged / dt() - 1e-9)));
    thinking = true;
    thinking_return = true;
    result.planning_compute_s += compute_s;
  }

  /// Runs one planner iteration for `request` at step k; the vehicle hovers meanwhile (or,
  /// for a request in flight, keeps flying its committed reference) and the answer reaches
  /// the mission after the charged time (measured, or modelled in deterministic mode).
  void think(std::int64_t k, const PlanningRequest& request) {
    // Charged from here: the distance-field refresh that lets the planner see the map of now
    // is on the planning path (the periodic refreshes in flight belong to the mapping, which
    // runs beside the flight on the vehicle and is not charged).
    const StageTimer stage(&stages.planning);
    const Clock::time_point t0 = Clock::now();
    mapper.refreshNow();
    const PlanningContext ctx = mission.planningContext(request, mapper);
    pending = planner->plan(ctx);
    const double compute_s = secondsSince(t0);
    const double charged = cfg.deterministic ? cfg.modelled_planning_time_s : compute_s;
    think_until_k = k + std::max<std::int64_t>(1, static_cast<std::int64_t>(std::ceil(charged / dt() - 1e-9)));
    thinking = true;

    IterationRecord rec;
    rec.t_s = static_cast<double>(k) * dt();
    rec.compute_ms = compute_s * 1e3;
    rec.charged_s = static_cast<double>(think_until_k - k) * dt();
    rec.goals = pending.goals_considered;
    switch (pending.status) {
      case PlanResult::Status::kPlanned: rec.status = "planned"; break;
      case PlanResult::Status::kExplorationComplete: rec.status = "complete"; break;
      case PlanResult::Status::kFailed: rec.status = "failed"; break;
      case PlanResult::Status::kContinue: rec.status = "continue"; break;
    }
    rec.gain_m3 = pending.predicted_gain_m3;
    rec.gain_per_s = pending.gain_per_s;
    for (const MinSnapTrajectory& t : pending.trajectory) rec.trajectory_s += t.duration();
    rec.reason = pending.reason;
    if (pending.frontiers.known) {
      rec.frontiers = static_cast<long long>(pending.frontiers.total);
      rec.reachable_frontiers = static_cast<long long>(pending.frontiers.reachable);
    }
    result.frontiers_at_end = rec.frontiers;
    result.reachable_frontiers_at_end = rec.reachable_frontiers;
    result.iteration_log.push_back(rec);
    result.planning_compute_s += compute_s;
  }

  /// The stand-in flight controller: the newest reference while they arrive (at most 0.5 s
  /// old); else a hold where the vehicle was when they stopped. Its land detector: a
  /// reference below the vehicle while the collision sphere is within 5 cm of the scene
  /// underneath is a touchdown; it then holds there and reports "landed".
  FlatReference standInReference(const QuadrotorState& s) {
    const LinkReference r = link->reference();
    const bool fresh = r.received && r.command && secondsBetween(r.received_ns, link->now()) <= 0.5;
    return flightControllerReference(fresh, r.flat, s);
  }

  /// The emulated flight controller (SITL over MAVLink): stepped with the vehicle's state, it
  /// says what to fly. Its land detector is the run's (a touchdown under a descending
  /// reference); before the first take-off and after a touchdown the vehicle is on the ground.
  /// Disarmed, the vehicle is held where it is (the simulated quadrotor has no landing gear to
  /// stand on).
  FlatReference emulatedFcReference(const QuadrotorState& s) {
    FcVehicle v;
    v.p_W = s.p_W;
    v.v_W = s.v_W;
    v.q_WB = Eigen::Quaterniond(s.R_WB);
    v.on_ground = !fc_airborne || landed;
    fc_sitl->step(link->now(), v);
    const FcOutput o = fc_sitl->output();
    if (o.motors && !landed && s.p_W.z() > spawn_W.z() + 0.15) fc_airborne = true;
    return flightControllerReference(o.motors && !o.attitude, o.flat, s);
  }

  /// The flight controller's reference: `want` while `fresh`; else a hold where the vehicle
  /// was when the references stopped. Its land detector: a descending reference while the
  /// collision sphere is within 5 cm of the scene underneath is a touchdown; it then holds
  /// there and reports "landed" (the simulated vehicle has no landing gear to stand on).
  FlatReference flightControllerReference(bool fresh, const FlatReference& want, const QuadrotorState& s) {
    const double yaw = yawOf(s.R_WB);
    const double r_m = params.collision_radius_m;
    const bool near_ground = quad.distanceToScene(s.p_W - Vec3(0, 0, 0.05), r_m + 0.1) <= r_m;
    const bool wants_down = want.p_W.z() < s.p_W.z() - 0.02 || want.v_W.z() < -0.05;
    if (!landed && fresh && near_ground && wants_down && s.v_W.norm() < 0.5) {
      landed = true;
      land_hold = FlatReference::hover(s.p_W, yaw);
    }
    if (landed && fresh && want.p_W.z() > s.p_W.z() + 0.1) landed = false;  // taking off again
    if (landed) return land_hold;
    if (fresh) {
      fc_holding = false;
      return want;
    }
    if (!fc_holding) {
      fc_hold = FlatReference::hover(s.p_W, yaw);
      fc_holding = true;
    }
    return fc_hold;
  }

  void run(const ProgressCallback& progress) {
    const Clock::time_point wall0 = Clock::now();
    const double dt = this->dt();
    const std::int64_t odo_every = stepsPerPeriod("odometry_rate_hz", 1.0 / cfg.odometry_rate_hz, dt);
    const std::int64_t depth_every = stepsPerPeriod("depth_rate_hz", 1.0 / cfg.depth_rate_hz, dt);
    const std::int64_t vol_every = stepsPerPeriod("volume_period_s", cfg.volume_period_s, dt);
    const std::int64_t recon_every = stepsPerPeriod("reconstruction_rate_hz", 1.0 / cfg.reconstruction_rate_hz, dt);
    const std::int64_t recall_every = stepsPerPeriod("recall_period_s", cfg.recall_period_s, dt);
    const bool scoring = cfg.reconstruction && ground_truth != nullptr;
    // The ground truth is already one point per τ cell (GroundTruth::points).
    if (scoring) ground_truth_index = std::make_unique<PointIndex>(ground_truth->points, 0.04);
    const double budget = cfg.time_budget_s > 0.0 ? cfg.time_budget_s : scene.time_budget_s;
    // The full mission's budget bounds the exploration; the return and the landing get 300 s more.
    const std::int64_t k_end = static_cast<std::int64_t>(std::llround((budget + (cfg.full_mission ? 300.0 : 0.0)) / dt));
    const OccupancyMap& map = mapper.map();

    result.scene = scene.name;
    result.planner = cfg.planner;
    result.seed = cfg.seed;
    result.deterministic = cfg.deterministic;
    result.time_budget_s = budget;
    result.observable_m3 = observable_m3;

    beginMission();
    // At a rate factor other than 1 the onboard binary runs on the simulator's clock, which
    // starts at the link's clock and follows simulated time (published with the odometry).
    const bool sim_clock = link != nullptr && cfg.rate_factor != 1.0;
    Clock::time_point pace0 = wall0;
    if (link) {
      link_t0 = link->now();
      pace0 = Clock::now();
      if (sim_clock) link->sendClock(link_t0, cfg.rate_factor);
      fc_hold = FlatReference::hover(quad.state().p_W, scene.start.yaw_rad);
    }
    std::int64_t k_onboard_end = -1;  ///< 1 s after the onboard reported the end
    const std::int64_t vehicle_every = stepsPerPeriod("vehicle state", 0.02, dt);
    DepthImage ideal, noisy;
    Transform T_WB_est = Transform::Identity();
    // The odometry's error, T_WB_est = E · T_WB_true with E = (R_E, e_W), and its rates over
    // the last odometry period: the estimated velocity and body rates are the true ones seen
    // through the same error, as an estimator whose pose drifts that way reports them.
    Mat3 R_E = Mat3::Identity();
    Vec3 e_W = Vec3::Zero(), e_rate_W = Vec3::Zero(), omega_E_W = Vec3::Zero();
    bool have_error = false;
    const double odo_period_s = static_cast<double>(odo_every) * dt;
    Vec3 last_p = quad.state().p_W;
    double next_progress_wall = 1.0;
    std::int64_t k = 0;
    for (;; ++k) {
      const TimeNs t = timeOf(k);
      const QuadrotorState s = quad.state();
      Transform T_WB_true = Transform::Identity();
      T_WB_true.linear() = s.R_WB;
      T_WB_true.translation() = s.p_W;
      if (k % odo_every == 0) {
        T_WB_est = odometry_noise.apply(T_WB_true);
        const Mat3 R_E_now = T_WB_est.linear() * s.R_WB.transpose();
        const Vec3 e_now = T_WB_est.translation() - R_E_now * s.p_W;
        if (have_error) {
          e_rate_W = (e_now - e_W) / odo_period_s;
          const Eigen::AngleAxisd d(R_E_now * R_E.transpose());  // rotation of the error over the period
          omega_E_W = d.axis() * (d.angle() / odo_period_s);
        }
        R_E = R_E_now;
        e_W = e_now;
        have_error = true;
        {
          const StageTimer stage(&stages.map_integration);
          cleared_now.clear();
          mapper.clearSphere(T_WB_est.translation(), params.collision_radius_m, &cleared_now);
          for (const std::size_t i : cleared_now) body_cleared[i] = 1;
        }
        result.distance_flown_m += (s.p_W - last_p).norm();
        last_p = s.p_W;
        PoseSample ps;
        ps.t_s = static_cast<double>(k) * dt;
        ps.p_W = s.p_W;
        ps.q_WB = s.q_WB();
        ps.v_W = s.v_W;
        result.poses.push_back(ps);
        if (supervisor) supervisor->onOdometry(t, T_WB_est);
        if (view) view->onPose(t, T_WB_est, T_BC);
        if (sim_clock) {
          // The stamps are simulated time, and so is the onboard's clock: a simulation that
          // falls behind its pace slows both.
          link->sendClock(link_t0 + t, cfg.rate_factor);
          link->sendOdometry(link_t0 + t, T_WB_est, s.v_W, s.omega_B);
        } else if (link) {
          // The stamps follow simulated time on the link's clock; a simulation that falls
          // behind the wall clock (a loaded machine) moves that clock forward, so a stamp is
          // never older than the time it is sent at by more than 50 ms.
          const TimeNs lag = link->now() - (link_t0 + t);
          if (lag > nanoseconds(0.05)) link_t0 += lag;
          link->sendOdometry(link_t0 + t, T_WB_est, s.v_W, s.omega_B);
        }
      }
      if (link && !fc_sitl && k % vehicle_every == 0) link->sendVehicle(link_t0 + t, true, landed);
      if (k % depth_every == 0) {
        {
          const StageTimer stage(&stages.render);
          depth_camera.render(T_WB_true * T_BC, &ideal);
        }
        {
          const StageTimer stage(&stages.noise);
          depth_noise.apply(ideal, &noisy);
        }
        ++result.depth_frames;
        result.depth_pixels_out_of_range += depth_noise.lastOutOfRange();
        {
          const StageTimer stage(&stages.map_integration);
          mapper.integrate(noisy, T_WB_est * T_BC);
        }
        if (!link) {
          const StageTimer stage(&stages.planner_map);
          // Planners with a map of their own (NBVP, AEP) take the same frame.
          DepthObservation obs;
          obs.depth_m = &noisy;
          obs.camera = &camera;
          obs.T_WC = T_WB_est * T_BC;
          obs.t_s = static_cast<double>(k) * dt;
          obs.deterministic = cfg.deterministic;
          planner->observe(obs);
        }
        if (link) {
          const StageTimer stage(&stages.link);
          link->sendDepth(link_t0 + t, noisy, camera.config());
        }
        if (view) view->onDepth(t, noisy);
        if (supervisor) supervisor->onDepth(t);
        if (cfg.reconstruction && k % recon_every == 0) {
          const StageTimer stage(&stages.reconstruction);
          recon.integrate(noisy, camera, T_WB_est * T_BC);
        }
      }
      if (scoring && k % recall_every == 0) {
        const StageTimer stage(&stages.recall_scoring);
        result.recall.push_back(recallNow(static_cast<double>(k) * dt));
      }
      // The committed flight is judged again on every refreshed map: a surface seen since it
      // was planned stops it, and the vehicle plans again from where it is.
      bool refreshed = false;
      {
        const StageTimer stage(&stages.distance_field);
        refreshed = mapper.refreshIfDue(t);
      }
      if (refreshed && !link) {
        const StageTimer stage(&stages.mission);
        if (supervisor) supervisor->stopIfUnsafe(t, mapper.map());
        else mission.stopIfUnsafe(t, mapper.map(), T_WB_est.translation());
      }
      if (k % vol_every == 0) {
        const StageTimer stage(&stages.volume_scoring);
        const double observed_m3 = observedM3();
        result.volume.push_back({static_cast<double>(k) * dt, map.exploredVolume_m3(), observed_m3, result.distance_flown_m});
        if (view) {
          view->onMap(t, map);
          viz::LiveViewStatus st;
          st.state = supervisor ? supervisor->stateName() : link ? link->missionState() : mission.phaseName();
          st.t_s = static_cast<double>(k) * dt;
          st.explored_m3 = map.exploredVolume_m3();
          st.coverage = coverageOf(observed_m3);
          st.real_time_factor = st.t_s / std::max(secondsSince(wall0), 1e-9);
          view->onStatus(t, st);
        }
      }

      if (k >= k_end) {
        mission.abort("time budget");
        if (supervisor) result.end_reason = std::string("time budget (") + supervisor->stateName() + ")";
        break;
      }
      MissionOutput cmd;
      if (supervisor) {
        if (k % vehicle_every == 0) {
          VehicleStatus v;
          v.link_ok = true;
          v.armed = true;
          v.landed = landed;
          supervisor->onVehicle(t, v);
        }
        if (thinking && k >= think_until_k) {
          thinking = false;
          if (thinking_return) supervisor->onReturnPath(pending_return.ok, pending_return.trajectories, pending_return.error, t);
          else supervisor->onPlan(pending, t);
          if (view && !thinking_return) view->onPlan(t, pending);
          thinking_return = false;
        }
        const Clock::time_point mission0 = Clock::now();
        const FlightOutput out = supervisor->update(t);
        stages.mission += secondsSince(mission0);
        if (out.planning) think(k, *out.planning);
        if (out.return_path) thinkReturn(k, *out.return_path);
        cmd.reference = flightControllerReference(out.command, out.reference, s);
        link_reference = cmd.reference;
        const FlightState st = supervisor->state();
        if (k_onboard_end < 0 && (st == FlightState::kLanded || st == FlightState::kAborted))
          k_onboard_end = k + stepsPerPeriod("end", 1.0, dt);
        if (k_onboard_end >= 0 && k >= k_onboard_end) {
          result.end_reason = std::string(supervisor->stateName()) + ": " + supervisor->reason();
          break;
        }
      } else if (link) {
        cmd.reference = fc_sitl ? emulatedFcReference(s) : standInReference(s);
        link_reference = cmd.reference;
        const std::string state = link->missionState();
        if (k_onboard_end < 0 && (state == "landed" || state == "aborted")) k_onboard_end = k + stepsPerPeriod("end", 1.0, dt);
        if (k_onboard_end >= 0 && k >= k_onboard_end) {
          result.end_reason = "onboard " + state + ": " + link->missionReason();
          break;
        }
      } else {
        if (thinking && k >= think_until_k) {
          thinking = false;
          mission.onPlan(pending, t);
          if (view) view->onPlan(t, pending);
        }
        {
          const StageTimer stage(&stages.mission);
          cmd = mission.update(t, T_WB_est);
        }
        if (cmd.planning) think(k, *cmd.planning);
        if (cmd.done) break;
      }

      MultirotorState ctrl_state = s.multirotor();
      if (cfg.control_on_odometry) {
        // The full estimated state: position and attitude of the last odometry sample, the
        // velocity and body rates of now through its error.
        ctrl_state = estimatedState(s.multirotor(), OdometryError{R_E, e_W, e_rate_W, omega_E_W});
        ctrl_state.p_W = T_WB_est.translation();
        ctrl_state.R_WB = T_WB_est.linear();
      }
      const Clock::time_point control0 = Clock::now();
      const MultirotorSetpoint sp = controller->update(cmd.reference, ctrl_state, t);
      // A controller failing solve after solve (10 in a row: 0.1 s of the NMPC) asks the
      // mission to hold; the fallback flies the hold.
      if (controller->consecutiveFallbacks() >= 10 && controller->consecutiveFallbacks() % 10 == 0 &&
          controller->consecutiveFallbacks() != last_hold_streak) {
        last_hold_streak = controller->consecutiveFallbacks();
        if (supervisor ? supervisor->onCommand(t, OperatorCommand::kPause).accepted &&
                             supervisor->onCommand(t, OperatorCommand::kResume).accepted
                       : mission.hold(t))
          ++result.controller_holds;
      } else if (controller->consecutiveFallbacks() == 0) {
        last_hold_streak = 0;
      }
      // The flight controller's inner loop runs on its own attitude and rates (its IMU), not
      // on the odometry.
      quad.commandRotorSpeeds(attitude_loop ? attitude_loop->update(sp, s.multirotor(), dt) : sp.rotor_speeds_radps);
      const Clock::time_point dynamics0 = Clock::now();
      stages.control += std::chrono::duration<double>(dynamics0 - control0).count();
      const bool stepped = quad.step(dt);
      stages.dynamics += secondsSince(dynamics0);
      if (!stepped) {
        mission.abort("collision");
        result.end_reason = "collision";
        ++k;
        break;
      }

      if ((cfg.realtime || link) && k % odo_every == 0) {
        // With the onboard binary at a rate factor of 1, paced on the link's clock from the
        // first step (the stamps' origin): never ahead of the stamps, so no stamp lies in the
        // future. Otherwise on the wall clock, rate_factor simulated seconds per second.
        const double ahead = link && !sim_clock
                                 ? secondsBetween(link->now(), link_t0 + timeOf(k + 1))
                                 : static_cast<double>(k + 1) * dt / cfg.rate_factor - secondsSince(pace0);
        if (ahead > 0.0) std::this_thread::sleep_for(std::chrono::duration<double>(ahead));
      }
      if (progress && k % vol_every == 0) {
        const double wall = secondsSince(wall0);
        if (wall >= next_progress_wall) {
          next_progress_wall = wall + 1.0;
          progress(RunProgress{static_cast<double>(k) * dt, map.exploredVolume_m3(), coverageNow(),
                               static_cast<double>(k) * dt / std::max(wall, 1e-9), supervisor ? supervisor->stateName() : link ? link->missionState() : mission.phaseName()});
        }
      }
    }
    if (result.end_reason.empty()) result.end_reason = mission.endReason();

    const double t_end = static_cast<double>(k) * dt;
    if (result.volume.empty() || result.volume.back().t_s < t_end)
      result.volume.push_back({t_end, map.exploredVolume_m3(), observedM3(), result.distance_flown_m});
    result.sim_duration_s = t_end;
    result.explored_m3 = map.exploredVolume_m3();
    result.observed_m3 = observedM3();
    result.coverage = coverageNow();
    result.collisions = quad.contacts().size();
    if (!quad.contacts().empty()) {
      result.collision_p_W = quad.contacts().front().p_W;
      result.collision_t_s = quad.contacts().front().t_s;
    }
    // Times to a coverage of the observable volume (observed / observable, as `coverage`);
    // -1 (null in summary.json) when the run never reached it.
    const double observable_voxels_m3 = static_cast<double>(observable.count) * std::pow(map.resolution(), 3);
    auto timeTo = [&](double fraction) {
      for (const VolumeSample& v : result.volume)
        if (v.observed_m3 >= fraction * observable_voxels_m3) return v.t_s;
      return -1.0;
    };
    result.t90_s = timeTo(0.90);
    result.t95_s = timeTo(0.95);
    result.t99_s = timeTo(0.99);
    const Mission& explored = supervisor ? supervisor->exploration() : mission;
    result.iterations = explored.iterations();
    result.requests_in_flight = explored.requestsInFlight();
    result.handovers = explored.handovers();
    result.late_plans = explored.latePlans();
    result.refused_handovers = explored.refusedHandovers();
    result.controller_fallbacks = controller->fallbacks();
    if (planner) result.planner_stats = planner->statistics();
    if (scoring) {
      const StageTimer stage(&stages.final_scoring);
      // The map's truth for RMSE is the scene mesh (eq. 3.10); recall etc. use the ground truth.
      result.reconstruction = scoreReconstruction(recon.surfacePoints(), *ground_truth_index, scene_mesh);
      result.scored = true;
      result.ground_truth_saturation = ground_truth->last_batch_new_fraction;
      result.ground_truth_points = ground_truth->points.size();
      if (result.recall.empty() || result.recall.back().t_s < t_end) {
        RecallSample last;
        last.t_s = t_end;
        last.recall = result.reconstruction.recall;
        last.reconstructed_points = result.reconstruction.reconstructed_points;
        result.recall.push_back(last);
      }
    }
    result.wall_time_s = secondsSince(wall0);
    result.real_time_factor = t_end / std::max(result.wall_time_s, 1e-9);
    double staged = 0.0;
    for (const auto& st : stages.named()) staged += st.second;
    stages.other = std::max(0.0, result.wall_time_s - staged);
    if (progress)
      progress(RunProgress{t_end, result.explored_m3, result.coverage, result.real_time_factor, "done"});
  }
};

PlannerParams plannerParamsFor(const Scene& scene, const ExplorationRunConfig& config) {
  PlannerParams p;
  if (const auto it = scene.planner_params.find(config.planner); it != scene.planner_params.end()) p = it->second;
  for (const auto& [k, v] : config.planner_params) p[k] = v;
  return p;
}

MultirotorState estimatedState(const MultirotorState& truth, const OdometryError& err) {
  MultirotorState est;
  est.p_W = err.R_E * truth.p_W + err.e_W;
  est.R_WB = err.R_E * truth.R_WB;
  // d/dt (R_E p + e) = ω_E × (R_E p) + R_E v + ė; ω of R_E R: ω_E + R_E ω.
  est.v_W = err.R_E * truth.v_W + err.e_rate_W + err.omega_E_W.cross(err.R_E * truth.p_W);
  const Vec3 omega_W = err.R_E * (truth.R_WB * truth.omega_B) + err.omega_E_W;
  est.omega_B = est.R_WB.transpose() * omega_W;
  return est;
}

RunMemoryEstimate estimateRunMemory(const Scene& scene, const TriangleMesh& mesh, const ExplorationRunConfig& config) {
  RunMemoryEstimate e;
  e.voxels = 1;
  for (int a = 0; a < 3; ++a) {
    e.dims[static_cast<std::size_t>(a)] = static_cast<std::int64_t>(
        std::ceil((scene.box.max_W[a] - scene.box.min_W[a]) / scene.resolution_m - 1e-9));
    e.voxels *= static_cast<std::uint64_t>(std::max<std::int64_t>(e.dims[static_cast<std::size_t>(a)], 1));
  }
  e.bytes_per_voxel = sizeof(Voxel)                           // occupancy map
                      + 2 * sizeof(float)                     // distance field + its int32 solve box
                      + 2 * sizeof(std::uint32_t) + 2 + 1     // reachability: pose and access steps, class,
                                                              // traversed, six bit sets (6 bits, rounded up)
                      + 2                                     // observable volume: observable and pose masks
                      + 1;                                    // voxels only the body-sphere step made known
  // Vertices and triangles (12 bytes each), about as much again for the ray-tracing
  // structure; 256 MB for the libraries, the thread stacks and the allocator.
  const std::uint64_t mesh_bytes = 2 * (12 * mesh.vertices.size() + 12 * mesh.triangles.size());
  const double budget = config.time_budget_s > 0.0 ? config.time_budget_s : scene.time_budget_s;
  const double samples = budget / config.volume_period_s * sizeof(VolumeSample) +
                         budget * config.odometry_rate_hz * sizeof(PoseSample) +
                         (config.reconstruction ? budget / config.recall_period_s * sizeof(RecallSample) : 0.0);
  e.log_bytes = static_cast<std::uint64_t>(std::min(samples, 1e18));
  e.bytes = e.voxels * e.bytes_per_voxel + e.log_bytes + mesh_bytes + (256ull << 20);
  return e;
}

void checkRunMemory(const Scene& scene, const TriangleMesh& mesh, const ExplorationRunConfig& config) {
  const RunMemoryEstimate e = estimateRunMemory(scene, mesh, config);
  std::ostringstream grid;
  const Vec3 size = scene.box.max_W - scene.box.min_W;
  grid << "scene '" << scene.name << "': box " << size.x() << " x " << size.y() << " x " << size.z() << " m at "
       << scene.resolution_m << " m is " << e.dims[0] << " x " << e.dims[1] << " x " << e.dims[2] << " = " << e.voxels
       << " voxels";
  MapConfig mc;
  mc.box_min_W = scene.box.min_W;
  mc.box_max_W = scene.box.max_W;
  mc.resolution_m = scene.resolution_m;
  try {
    mc.validate();
  } catch (const InvalidArgument& err) {
    throw InvalidArgument(grid.str() + ": " + err.what());
  }
  grid << " (" << e.bytes_per_voxel << " bytes each in the run's grids)";
  if (e.log_bytes > (1ull << 30)) grid << " and " << formatBytes(e.log_bytes) << " of time series";
  requireMemory(grid.str() + "; the run", e.bytes);
}

ExplorationRun::ExplorationRun(const Scene& scene, const TriangleMesh& mesh, const ExplorationRunConfig& config,
                               const ObservableVolume& observable, const GroundTruth* ground_truth) {
  config.validate();
  checkRunMemory(scene, mesh, config);
  impl_ = std::make_unique<Impl>(scene, mesh, config, observable, ground_truth);
}

ExplorationRun::~ExplorationRun() = default;

void ExplorationRun::setFlightController(FcSitl* fc) { impl_->fc_sitl = fc; }

void ExplorationRun::setOnboardLink(OnboardLink* link) {
  if (link && impl_->cfg.full_mission)
    throw InvalidArgument("run config: the onboard binary flies its own full mission; mission: full is for runs without it");
  impl_->link = link;
}

void ExplorationRun::setLiveView(viz::LiveView* view) { impl_->view = view; }

void ExplorationRun::setPreparationTime(double seconds) { impl_->result.preparation_s = seconds; }

const ExplorationRunResult& ExplorationRun::run(const ProgressCallback& progress) {
  if (!impl_->result.end_reason.empty()) throw InvalidArgument("ExplorationRun::run() may be called only once");
  impl_->run(progress);
  return impl_->result;
}

const ExplorationRunResult& ExplorationRun::result() const { return impl_->result; }
const OccupancyMap& ExplorationRun::map() const { return impl_->mapper.map(); }
const ReconstructionTsdf& ExplorationRun::reconstruction() const { return impl_->recon; }

}  // namespace voxplore::sim
