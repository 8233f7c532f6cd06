#include "sim/exploration_run.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <thread>

#include <yaml-cpp/yaml.h>

#include "sim/depth_camera.hpp"
#include "sim/grid_keys.hpp"
#include "sim/quadrotor.hpp"
#include "sim/scene_checks.hpp"
#include "sim/sensor_noise.hpp"
#include "voxplore/control/geometric_controller.hpp"
#include "voxplore/core/depth_integrator.hpp"
#include "voxplore/core/distance_field.hpp"
#include "voxplore/core/error.hpp"
#include "voxplore/core/map_io.hpp"
#include "voxplore/core/occupancy_map.hpp"
#include "voxplore/planning/splat_planner.hpp"

namespace voxplore::sim {

namespace {

using Clock = std::chrono::steady_clock;
constexpr double kTwoPi = 6.283185307179586;

double secondsSince(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

double yawOf(const Mat3& R_WB) { return std::atan2(R_WB(1, 0), R_WB(0, 0)); }

void requireRange(const char* field, double value, double lo, double hi) {
  if (!(value >= lo && value <= hi)) {
    std::ostringstream os;
    os << "run config: " << field << " = " << value << " is out of range; allowed: [" << lo << ", " << hi << "]";
    throw InvalidArgument(os.str());
  }
}

/// Steps of the dynamics clock per period; the period must be a whole number of steps.
std::int64_t stepsPer(const char* field, double period_s, double step_s) {
  const double n = period_s / step_s;
  const double rounded = std::round(n);
  if (rounded < 1.0 || std::abs(n - rounded) > 1e-6 * std::max(1.0, rounded)) {
    std::ostringstream os;
    os << "run config: " << field << " gives a period of " << period_s << " s, which is not a whole number of "
       << step_s << " s dynamics steps";
    throw InvalidArgument(os.str());
  }
  return static_cast<std::int64_t>(rounded);
}

}  // namespace

void ExplorationRunConfig::validate() const {
  if (!(time_budget_s == 0.0 || (time_budget_s > 0.0 && time_budget_s <= 1e6)))
    throw InvalidArgument("run config: time_budget_s = " + std::to_string(time_budget_s) +
                          " is out of range; allowed: (0, 1e6] s, or 0 for the scene's budget");
  if (planner.empty()) throw InvalidArgument("run config: planner name is empty");
  requireRange("modelled_planning_time_s", modelled_planning_time_s, 1e-3, 10.0);
  requireRange("deterministic_rrt_iterations", deterministic_rrt_iterations, 1, 1e6);
  requireRange("dynamics_rate_hz", dynamics_rate_hz, 500.0, 10000.0);
  requireRange("odometry_rate_hz", odometry_rate_hz, 1.0, dynamics_rate_hz);
  requireRange("depth_rate_hz", depth_rate_hz, 0.1, 200.0);
  requireRange("edf_period_s", edf_period_s, 1e-3, 60.0);
  requireRange("volume_period_s", volume_period_s, 1e-3, 60.0);
  requireRange("planning_margin_voxels", planning_margin_voxels, 0.0, 5.0);
  requireRange("tracking_margin_m", tracking_margin_m, 0.0, 0.5);
  requireRange("edf_clip_m", edf_clip_m, 0.05, 10.0);
  requireRange("planner_time_budget_s", planner_time_budget_s, 1e-3, 60.0);
  requireRange("render_threads", render_threads, 1, 256);
  requireRange("max_failed_iterations", max_failed_iterations, 1, 1000);
  requireRange("reconstruction_rate_hz", reconstruction_rate_hz, 0.1, depth_rate_hz);
  requireRange("recall_period_s", recall_period_s, 0.1, 1e6);
  reconstruction_tsdf.validate();
  if (reconstruction) {
    const double ratio = depth_rate_hz / reconstruction_rate_hz;
    if (std::abs(ratio - std::round(ratio)) > 1e-9)
      throw InvalidArgument("run config: reconstruction_rate_hz = " + std::to_string(reconstruction_rate_hz) +
                            " must divide depth_rate_hz = " + std::to_string(depth_rate_hz));
  }
  const double step = 1.0 / dynamics_rate_hz;
  stepsPer("odometry_rate_hz", 1.0 / odometry_rate_hz, step);
  stepsPer("depth_rate_hz", 1.0 / depth_rate_hz, step);
  stepsPer("edf_period_s", edf_period_s, step);
  stepsPer("volume_period_s", volume_period_s, step);
  stepsPer("recall_period_s", recall_period_s, step);
}

ExplorationRunConfig loadRunConfig(const std::string& yaml_path, const ExplorationRunConfig& base) {
  std::ifstream in(yaml_path);
  if (!in) throw FormatError(yaml_path + ": cannot open the run config file");
  std::stringstream text;
  text << in.rdbuf();
  YAML::Node root;
  try {
    root = YAML::Load(text.str());
  } catch (const YAML::Exception& e) {
    throw FormatError(yaml_path + ":" + std::to_string(e.mark.line + 1) + ": YAML syntax error: " + e.msg);
  }
  ExplorationRunConfig c = base;
  if (root.IsNull()) return c;
  if (!root.IsMap()) throw FormatError(yaml_path + ": the run config must be a map of settings");
  auto where = [&](const YAML::Node& n) {
    return yaml_path + (n.Mark().is_null() ? std::string() : ":" + std::to_string(n.Mark().line + 1));
  };
  for (const auto& kv : root) {
    const std::string key = kv.first.as<std::string>();
    const YAML::Node& v = kv.second;
    auto as = [&](auto* out, const char* type) {
      using T = std::remove_pointer_t<decltype(out)>;
      try {
        if (!v.IsScalar()) throw YAML::Exception(v.Mark(), "not a scalar");
        *out = v.as<T>();
      } catch (const YAML::Exception&) {
        throw FormatError(where(v) + ": " + key + " must be " + type);
      }
    };
    if (key == "seed") as(&c.seed, "an unsigned integer");
    else if (key == "time_budget_s") as(&c.time_budget_s, "a number (seconds)");
    else if (key == "planner") as(&c.planner, "a planner name");
    else if (key == "deterministic") as(&c.deterministic, "true or false");
    else if (key == "modelled_planning_time_s") as(&c.modelled_planning_time_s, "a number (seconds)");
    else if (key == "deterministic_rrt_iterations") as(&c.deterministic_rrt_iterations, "an integer");
    else if (key == "dynamics_rate_hz") as(&c.dynamics_rate_hz, "a number (Hz)");
    else if (key == "odometry_rate_hz") as(&c.odometry_rate_hz, "a number (Hz)");
    else if (key == "depth_rate_hz") as(&c.depth_rate_hz, "a number (Hz)");
    else if (key == "edf_period_s") as(&c.edf_period_s, "a number (seconds)");
    else if (key == "volume_period_s") as(&c.volume_period_s, "a number (seconds)");
    else if (key == "depth_noise") as(&c.depth_noise, "true or false");
    else if (key == "odometry_noise") as(&c.odometry_noise, "true or false");
    else if (key == "control_on_odometry") as(&c.control_on_odometry, "true or false");
    else if (key == "planning_margin_voxels") as(&c.planning_margin_voxels, "a number (voxels)");
    else if (key == "tracking_margin_m") as(&c.tracking_margin_m, "a number (metres)");
    else if (key == "edf_clip_m") as(&c.edf_clip_m, "a number (metres)");
    else if (key == "planner_time_budget_s") as(&c.planner_time_budget_s, "a number (seconds)");
    else if (key == "render_threads") as(&c.render_threads, "an integer");
    else if (key == "max_failed_iterations") as(&c.max_failed_iterations, "an integer");
    else if (key == "reconstruction") as(&c.reconstruction, "true or false");
    else if (key == "reconstruction_rate_hz") as(&c.reconstruction_rate_hz, "a number (Hz)");
    else if (key == "recall_period_s") as(&c.recall_period_s, "a number (seconds)");
    else if (key == "planner_params") {
      if (!v.IsMap()) throw FormatError(where(v) + ": planner_params must be a map of planner settings");
      for (const auto& p : v) {
        if (!p.second.IsScalar())
          throw FormatError(where(p.second) + ": planner_params." + p.first.as<std::string>() + " must be a scalar");
        c.planner_params[p.first.as<std::string>()] = p.second.as<std::string>();
      }
    } else {
      throw FormatError(where(kv.first) + ": unknown key '" + key +
                        "'; allowed: seed, time_budget_s, planner, planner_params, deterministic, "
                        "modelled_planning_time_s, deterministic_rrt_iterations, dynamics_rate_hz, odometry_rate_hz, "
                        "depth_rate_hz, edf_period_s, volume_period_s, depth_noise, odometry_noise, "
                        "control_on_odometry, planning_margin_voxels, tracking_margin_m, edf_clip_m, planner_time_budget_s, render_threads, "
                        "max_failed_iterations, reconstruction, reconstruction_rate_hz, recall_period_s");
    }
  }
  try {
    c.validate();
  } catch (const InvalidArgument& e) {
    throw FormatError(yaml_path + ": " + e.what());
  }
  return c;
}

// ---------------------------------------------------------------------------------------------
// The run

struct ExplorationRun::Impl {
  enum class Phase { kLowSpin, kTakeoff, kSpin, kExplore, kFinalHover, kDone };

  Scene scene;
  ExplorationRunConfig cfg;
  const ObservableVolume& observable;
  const GroundTruth* ground_truth = nullptr;
  std::unique_ptr<PointIndex> ground_truth_index;  ///< at ε = 2τ = 4 cm
  TriangleMesh scene_mesh;
  ReconstructionTsdf recon;
  double observable_m3 = 0.0;
  PinholeCamera camera;
  Transform T_BC = Transform::Identity();
  OccupancyMap map;
  DistanceField edf;
  DepthIntegrator integrator;
  DepthCamera depth_camera;
  DepthNoise depth_noise;
  OdometryNoise odometry_noise;
  QuadrotorParams params;  ///< hummingbird, with the scene's collision radius
  Quadrotor quad;
  GeometricController controller;
  std::unique_ptr<ExplorationPlanner> planner;
  ExplorationRunResult result;

  // Mission state.
  Phase phase = Phase::kTakeoff;
  std::optional<MinSnapTrajectory> trajectory;  ///< flown now, from step traj_k0
  std::vector<MinSnapTrajectory> queued;        ///< flown after it, in order
  std::int64_t traj_k0 = 0;
  FlatReference hold;                           ///< hover reference when no trajectory runs
  bool thinking = false;
  std::int64_t think_until_k = 0;
  PlanResult pending;
  int failures = 0;
  std::size_t iteration = 0;
  Vec3 spawn_W = Vec3::Zero();
  std::int64_t final_hover_end_k = 0;

  Impl(const Scene& s, const TriangleMesh& mesh, const ExplorationRunConfig& c, const ObservableVolume& obs,
       const GroundTruth* gt)
      : scene(s),
        cfg(c),
        observable(obs),
        ground_truth(gt),
        scene_mesh(mesh),
        recon(reconConfig(c)),
        observable_m3(obs.total_m3),
        camera(s.cameraConfig()),
        map(mapConfigOf(s)),
        edf(c.edf_clip_m),
        integrator(camera),
        depth_camera(mesh, camera, c.render_threads),
        depth_noise(depthNoiseConfig(c, camera), subSeed(c.seed, 1)),
        odometry_noise(odometryNoiseConfig(c), subSeed(c.seed, 2)),
        params(paramsFor(s)),
        quad(params, quadConfig(c)),
        controller(params) {
    T_BC.linear() = R_BC_optical();
    quad.setScene(mesh);
    registerSplatPlanner();
    PlannerParams pp = cfg.planner_params;
    if (cfg.deterministic && cfg.planner == "splat" && !pp.count("rrt_max_iterations"))
      pp["rrt_max_iterations"] = std::to_string(cfg.deterministic_rrt_iterations);
    planner = PlannerRegistry::instance().create(cfg.planner, pp);
    if (observable.dims[0] != map.dims().x() || observable.dims[1] != map.dims().y() ||
        observable.dims[2] != map.dims().z() || observable.mask.size() != map.numVoxels())
      throw InvalidArgument("observable volume of scene '" + scene.name + "' is on another grid than its map");
  }

  /// Recall of the reconstruction now against the ground truth (eq. 3.5–3.6 at ε = 2τ).
  RecallSample recallNow(double t_s) const {
    RecallSample r;
    r.t_s = t_s;
    const std::vector<Vec3> m = downsampleMean(recon.surfacePoints(), 0.02);
    r.reconstructed_points = m.size();
    r.recall = recallOf(*ground_truth_index, m);
    return r;
  }

  /// Known voxels of the map that are observable, m³.
  double observedM3() const {
    std::size_t n = 0;
    const std::vector<Voxel>& v = map.voxels();
    for (std::size_t i = 0; i < v.size(); ++i) n += observable.mask[i] & (v[i].state != VoxelState::kUnknown);
    const double r = map.resolution();
    return static_cast<double>(n) * r * r * r;
  }
  double coverageNow() const {
    const double r = map.resolution();
    return observable.count > 0 ? observedM3() / (static_cast<double>(observable.count) * r * r * r) : 0.0;
  }

  static MapConfig mapConfigOf(const Scene& s) {
    MapConfig m;
    m.box_min_W = s.box.min_W;
    m.box_max_W = s.box.max_W;
    m.resolution_m = s.resolution_m;
    m.validate();
    return m;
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

  TrajectoryLimits limits() const {
    TrajectoryLimits l;
    l.v_max = scene.limits.v_max_mps;
    l.a_max = scene.limits.a_max_mps2;
    l.yaw_rate_max = scene.limits.yaw_rate_max_radps;
    return l;
  }

  void startTrajectory(MinSnapTrajectory traj, std::int64_t k) {
    trajectory = std::move(traj);
    traj_k0 = k;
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
    hold = FlatReference::hover(spawn_W, scene.start.yaw_rad);
    // A turn just above the floor first: the camera cannot look down, so the space under a
    // climbing drone is never seen; seen from low, it is (decision "take-off").
    if ((scene.start.p_W - spawn_W).norm() > 1e-6) {
      phase = Phase::kLowSpin;
      startTrajectory(spinTrajectory(spawn_W, scene.start.yaw_rad), 0);
    } else {
      phase = Phase::kTakeoff;
    }
  }

  MinSnapTrajectory spinTrajectory(const Vec3& p, double y0) const {
    // A full turn in three 120° legs (consecutive yaws must differ by less than π).
    return MinSnapTrajectory::plan({p, p, p, p}, {y0, y0 + kTwoPi / 3.0, y0 + 2.0 * kTwoPi / 3.0, y0 + kTwoPi},
                                   limits());
  }

  void beginClimb(std::int64_t k) {
    phase = Phase::kTakeoff;
    startTrajectory(MinSnapTrajectory::plan({hold.p_W, scene.start.p_W}, {hold.yaw_rad, scene.start.yaw_rad}, limits()),
                    k);
  }

  void beginSpin(std::int64_t k) {
    phase = Phase::kSpin;
    startTrajectory(spinTrajectory(hold.p_W, hold.yaw_rad), k);
  }

  /// The vehicle's own sphere is free space: it is flying there. Marks the unknown voxels
  /// within the collision radius of the estimated position free, at the lowest weight, so
  /// that any later measurement overrides them. The camera never sees right above or under
  /// itself; only the body, not the planner's margin, is cleared, so that cleared space never
  /// lets a later plan go lower (decision "space around the vehicle").
  void clearBody(const Vec3& p_W) {
    const double r = params.collision_radius_m;
    const Index3 lo = map.voxelAt(p_W - Vec3::Constant(r));
    const Index3 hi = map.voxelAt(p_W + Vec3::Constant(r));
    for (int z = std::max(0, lo.z()); z <= std::min(map.dims().z() - 1, hi.z()); ++z)
      for (int y = std::max(0, lo.y()); y <= std::min(map.dims().y() - 1, hi.y()); ++y)
        for (int x = std::max(0, lo.x()); x <= std::min(map.dims().x() - 1, hi.x()); ++x) {
          const Index3 c(x, y, z);
          if ((map.voxelCenter_W(c) - p_W).norm() > r) continue;
          const std::size_t i = map.linearIndex(c);
          if (map.voxel(i).state == VoxelState::kUnknown) map.fuse(i, 1.0f, 1);
        }
    map.commitUpdate();
  }

  /// After completion the vehicle hovers where it is for 2 s and the run ends. (Landing
  /// would need a landing spot chosen on the map: the camera cannot see under the vehicle.)
  void beginFinalHover(std::int64_t k) {
    phase = Phase::kFinalHover;
    final_hover_end_k = k + static_cast<std::int64_t>(std::llround(2.0 * cfg.dynamics_rate_hz));
  }

  /// Runs one planner iteration at step k (the drone hovers at `hold` meanwhile).
  void think(std::int64_t k, const Transform& T_WB_est) {
    edf.update(map);  // the planner sees the map of now
    PlanningContext ctx;
    ctx.map = &map;
    ctx.distance_field = &edf;
    ctx.p_W = T_WB_est.translation();
    ctx.yaw_rad = yawOf(T_WB_est.linear());
    ctx.limits = limits();
    ctx.collision_radius_m = scene.collision_radius_m + cfg.planningMargin(map.resolution());
    ctx.camera = scene.cameraConfig();
    ctx.seed = subSeed(cfg.seed, 1000 + iteration);
    ctx.time_budget_s = cfg.planner_time_budget_s;
    const Clock::time_point t0 = Clock::now();
    pending = planner->plan(ctx);
    const double compute_s = secondsSince(t0);
    const double charged = cfg.deterministic ? cfg.modelled_planning_time_s : compute_s;
    const double dt = 1.0 / cfg.dynamics_rate_hz;
    think_until_k = k + std::max<std::int64_t>(1, static_cast<std::int64_t>(std::ceil(charged / dt - 1e-9)));
    thinking = true;
    ++iteration;

    IterationRecord rec;
    rec.t_s = static_cast<double>(k) * dt;
    rec.compute_ms = compute_s * 1e3;
    rec.charged_s = static_cast<double>(think_until_k - k) * dt;
    rec.goals = pending.goals_considered;
    switch (pending.status) {
      case PlanResult::Status::kPlanned: rec.status = "planned"; break;
      case PlanResult::Status::kExplorationComplete: rec.status = "complete"; break;
      case PlanResult::Status::kFailed: rec.status = "failed"; break;
    }
    rec.gain_m3 = pending.predicted_gain_m3;
    rec.gain_per_s = pending.gain_per_s;
    for (const MinSnapTrajectory& t : pending.trajectory) rec.trajectory_s += t.duration();
    rec.reason = pending.reason;
    result.iteration_log.push_back(rec);
    result.planning_compute_s += compute_s;
  }

  /// Acts on the planner's answer once its compute time has elapsed.
  void decide(std::int64_t k) {
    thinking = false;
    if (pending.status == PlanResult::Status::kPlanned && !pending.trajectory.empty()) {
      failures = 0;
      startTrajectory(pending.trajectory.front(), k);
      queued.assign(pending.trajectory.begin() + 1, pending.trajectory.end());
    } else if (pending.status == PlanResult::Status::kExplorationComplete) {
      result.end_reason = "exploration complete";
      beginFinalHover(k);
    } else if (++failures >= cfg.max_failed_iterations) {
      result.end_reason = "planner failed";
      phase = Phase::kDone;
    } else {
      // Nowhere to go from here: turn on the spot to see more, then plan again.
      startTrajectory(spinTrajectory(hold.p_W, hold.yaw_rad), k);
    }
  }

  /// Mission logic at step k, before the reference is sampled.
  void updateMission(std::int64_t k, const Transform& T_WB_est) {
    const double dt = 1.0 / cfg.dynamics_rate_hz;
    if (trajectory) {
      const double tau = static_cast<double>(k - traj_k0) * dt;
      if (tau < trajectory->duration()) return;
      const TrajectoryPoint end = trajectory->sample(trajectory->duration());
      hold = FlatReference::hover(end.p, end.yaw);
      trajectory.reset();
      if (!queued.empty()) {
        startTrajectory(std::move(queued.front()), k);
        queued.erase(queued.begin());
        return;
      }
    }
    switch (phase) {
      case Phase::kLowSpin: beginClimb(k); break;
      case Phase::kTakeoff: beginSpin(k); break;
      case Phase::kSpin: phase = Phase::kExplore; [[fallthrough]];
      case Phase::kExplore:
        if (thinking) {
          if (k >= think_until_k) decide(k);
        } else {
          think(k, T_WB_est);
        }
        break;
      case Phase::kFinalHover:
        if (k >= final_hover_end_k) phase = Phase::kDone;
        break;
      case Phase::kDone: break;
    }
  }

  FlatReference reference(std::int64_t k) const {
    if (!trajectory) return hold;
    const TrajectoryPoint s = trajectory->sample(static_cast<double>(k - traj_k0) / cfg.dynamics_rate_hz);
    FlatReference r;
    r.p_W = s.p;
    r.v_W = s.v;
    r.a_W = s.a;
    r.j_W = s.jerk;
    r.yaw_rad = s.yaw;
    r.yaw_rate_radps = s.yaw_rate;
    return r;
  }

  const char* phaseName() const {
    switch (phase) {
      case Phase::kLowSpin: return "look-around";
      case Phase::kTakeoff: return "takeoff";
      case Phase::kSpin: return "spin";
      case Phase::kExplore: return thinking ? "planning" : "exploring";
      case Phase::kFinalHover: return "hovering";
      case Phase::kDone: return "done";
    }
    return "";
  }

  void run(const ProgressCallback& progress) {
    const Clock::time_point wall0 = Clock::now();
    const double dt = 1.0 / cfg.dynamics_rate_hz;
    const std::int64_t odo_every = stepsPer("odometry_rate_hz", 1.0 / cfg.odometry_rate_hz, dt);
    const std::int64_t depth_every = stepsPer("depth_rate_hz", 1.0 / cfg.depth_rate_hz, dt);
    const std::int64_t edf_every = stepsPer("edf_period_s", cfg.edf_period_s, dt);
    const std::int64_t vol_every = stepsPer("volume_period_s", cfg.volume_period_s, dt);
    const std::int64_t recon_every = stepsPer("reconstruction_rate_hz", 1.0 / cfg.reconstruction_rate_hz, dt);
    const std::int64_t recall_every = stepsPer("recall_period_s", cfg.recall_period_s, dt);
    const bool scoring = cfg.reconstruction && ground_truth != nullptr;
    // The ground truth is already one point per τ cell (GroundTruth::points).
    if (scoring) ground_truth_index = std::make_unique<PointIndex>(ground_truth->points, 0.04);
    const double budget = cfg.time_budget_s > 0.0 ? cfg.time_budget_s : scene.time_budget_s;
    const std::int64_t k_end = static_cast<std::int64_t>(std::llround(budget / dt));

    result.scene = scene.name;
    result.planner = cfg.planner;
    result.seed = cfg.seed;
    result.deterministic = cfg.deterministic;
    result.time_budget_s = budget;
    result.observable_m3 = observable_m3;

    beginMission();
    DepthImage ideal, noisy;
    Transform T_WB_est = Transform::Identity();
    Vec3 last_p = quad.state().p_W;
    double next_progress_wall = 1.0;
    std::int64_t k = 0;
    for (;; ++k) {
      const QuadrotorState s = quad.state();
      Transform T_WB_true = Transform::Identity();
      T_WB_true.linear() = s.R_WB;
      T_WB_true.translation() = s.p_W;
      if (k % odo_every == 0) {
        T_WB_est = odometry_noise.apply(T_WB_true);
        clearBody(T_WB_est.translation());
        result.distance_flown_m += (s.p_W - last_p).norm();
        last_p = s.p_W;
        PoseSample ps;
        ps.t_s = static_cast<double>(k) * dt;
        ps.p_W = s.p_W;
        ps.q_WB = s.q_WB();
        ps.v_W = s.v_W;
        result.poses.push_back(ps);
      }
      if (k % depth_every == 0) {
        depth_camera.render(T_WB_true * T_BC, &ideal);
        depth_noise.apply(ideal, &noisy);
        integrator.integrate(noisy, T_WB_est * T_BC, map);
        if (cfg.reconstruction && k % recon_every == 0) recon.integrate(noisy, camera, T_WB_est * T_BC);
      }
      if (scoring && k % recall_every == 0) result.recall.push_back(recallNow(static_cast<double>(k) * dt));
      if (k % edf_every == 0) edf.update(map);
      if (k % vol_every == 0)
        result.volume.push_back({static_cast<double>(k) * dt, map.exploredVolume_m3(), observedM3(), result.distance_flown_m});

      if (k >= k_end) {
        if (result.end_reason.empty()) result.end_reason = "time budget";
        break;
      }
      updateMission(k, T_WB_est);
      if (phase == Phase::kDone) break;

      MultirotorState ctrl_state = s.multirotor();
      if (cfg.control_on_odometry) {
        ctrl_state.p_W = T_WB_est.translation();
        ctrl_state.R_WB = T_WB_est.linear();
      }
      const ControlOutput out = controller.compute(reference(k), ctrl_state);
      quad.commandRotorSpeeds(out.rotor_speeds_radps);
      if (!quad.step(dt)) {
        result.end_reason = "collision";
        ++k;
        break;
      }

      if (cfg.realtime && k % odo_every == 0) {
        const double ahead = static_cast<double>(k + 1) * dt - secondsSince(wall0);
        if (ahead > 0.0) std::this_thread::sleep_for(std::chrono::duration<double>(ahead));
      }
      if (progress && k % vol_every == 0) {
        const double wall = secondsSince(wall0);
        if (wall >= next_progress_wall) {
          next_progress_wall = wall + 1.0;
          progress(RunProgress{static_cast<double>(k) * dt, map.exploredVolume_m3(), coverageNow(),
                               static_cast<double>(k) * dt / std::max(wall, 1e-9), phaseName()});
        }
      }
    }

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
    auto timeTo = [&](double fraction) {
      for (const VolumeSample& v : result.volume)
        if (v.explored_m3 >= fraction * result.explored_m3) return v.t_s;
      return t_end;
    };
    result.t90_s = timeTo(0.90);
    result.t95_s = timeTo(0.95);
    result.t99_s = timeTo(0.99);
    result.iterations = iteration;
    if (scoring) {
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
    if (progress)
      progress(RunProgress{t_end, result.explored_m3, result.coverage, result.real_time_factor, "done"});
  }
};

ExplorationRun::ExplorationRun(const Scene& scene, const TriangleMesh& mesh, const ExplorationRunConfig& config,
                               const ObservableVolume& observable, const GroundTruth* ground_truth) {
  config.validate();
  impl_ = std::make_unique<Impl>(scene, mesh, config, observable, ground_truth);
}

ExplorationRun::~ExplorationRun() = default;

const ExplorationRunResult& ExplorationRun::run(const ProgressCallback& progress) {
  if (!impl_->result.end_reason.empty()) throw InvalidArgument("ExplorationRun::run() may be called only once");
  impl_->run(progress);
  return impl_->result;
}

const ExplorationRunResult& ExplorationRun::result() const { return impl_->result; }
const OccupancyMap& ExplorationRun::map() const { return impl_->map; }
const ReconstructionTsdf& ExplorationRun::reconstruction() const { return impl_->recon; }

// ---------------------------------------------------------------------------------------------
// Observable volume

std::string defaultCacheDir() {
  if (const char* d = std::getenv("VOXPLORE_CACHE_DIR"); d && *d) return d;
  if (const char* d = std::getenv("XDG_CACHE_HOME"); d && *d) return std::string(d) + "/voxplore";
  if (const char* d = std::getenv("HOME"); d && *d) return std::string(d) + "/.cache/voxplore";
  return "";
}

namespace {

constexpr char kObservableMagic[8] = {'V', 'X', 'P', 'L', 'O', 'B', 'S', '1'};

/// Cache file: magic, dims (3 × int32), reachable and surface m³ (2 × double), the number of
/// runs (uint64), then run lengths (uint32) alternating 0-runs and 1-runs, starting with 0s.
bool readObservableCache(const std::string& path, ObservableVolume* v) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return false;
  char magic[8];
  std::int32_t dims[3];
  double rm3 = 0.0, sm3 = 0.0;
  std::uint64_t runs = 0;
  in.read(magic, 8);
  in.read(reinterpret_cast<char*>(dims), sizeof dims);
  in.read(reinterpret_cast<char*>(&rm3), sizeof rm3);
  in.read(reinterpret_cast<char*>(&sm3), sizeof sm3);
  in.read(reinterpret_cast<char*>(&runs), sizeof runs);
  if (!in || std::memcmp(magic, kObservableMagic, 8) != 0) return false;
  const double total = static_cast<double>(dims[0]) * dims[1] * dims[2];
  if (dims[0] <= 0 || dims[1] <= 0 || dims[2] <= 0 || total > 2147483647.0 || runs > total + 1) return false;
  std::vector<std::uint32_t> len(static_cast<std::size_t>(runs));
  in.read(reinterpret_cast<char*>(len.data()), static_cast<std::streamsize>(len.size() * sizeof(std::uint32_t)));
  if (!in) return false;
  std::vector<std::uint8_t> mask;
  mask.reserve(static_cast<std::size_t>(total));
  std::size_t count = 0;
  for (std::size_t r = 0; r < len.size(); ++r) {
    if (mask.size() + len[r] > total) return false;
    mask.insert(mask.end(), len[r], static_cast<std::uint8_t>(r & 1));
    if (r & 1) count += len[r];
  }
  if (mask.size() != total) return false;
  v->dims = {dims[0], dims[1], dims[2]};
  v->mask = std::move(mask);
  v->count = count;
  v->reachable_m3 = rm3;
  v->surface_m3 = sm3;
  v->total_m3 = rm3 + sm3;
  return true;
}

void writeObservableCache(const std::string& cache_dir, const std::string& path, const ObservableVolume& v) {
  std::error_code ec;
  std::filesystem::create_directories(cache_dir, ec);
  std::vector<std::uint32_t> len;
  std::uint8_t cur = 0;
  std::uint32_t run = 0;
  for (std::uint8_t m : v.mask) {
    if (m != cur) {
      len.push_back(run);
      run = 0;
      cur = m;
    }
    ++run;
  }
  len.push_back(run);
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary);
    const std::int32_t dims[3] = {v.dims[0], v.dims[1], v.dims[2]};
    const std::uint64_t runs = len.size();
    out.write(kObservableMagic, 8);
    out.write(reinterpret_cast<const char*>(dims), sizeof dims);
    out.write(reinterpret_cast<const char*>(&v.reachable_m3), sizeof v.reachable_m3);
    out.write(reinterpret_cast<const char*>(&v.surface_m3), sizeof v.surface_m3);
    out.write(reinterpret_cast<const char*>(&runs), sizeof runs);
    out.write(reinterpret_cast<const char*>(len.data()), static_cast<std::streamsize>(len.size() * sizeof(std::uint32_t)));
    if (!out) return;
  }
  std::filesystem::rename(tmp, path, ec);  // atomic: a concurrent run reads all or nothing
}

}  // namespace

ObservableVolume computeObservableVolume(const Scene& scene, const TriangleMesh& mesh, double resolution_m,
                                         const std::string& cache_dir) {
  Fnv1a key;
  const std::uint32_t kVersion = 3;  // bump when the computation changes
  key.bytes(&kVersion, sizeof kVersion);
  addSceneGeometry(&key, scene, mesh);
  key.value(resolution_m);
  char name[64];
  std::snprintf(name, sizeof name, "observable-%016llx.bin", static_cast<unsigned long long>(key.h));
  const std::string path = cache_dir.empty() ? "" : (std::filesystem::path(cache_dir) / name).string();

  // The map's grid (OccupancyMap): origin at the box minimum, ceil(size / r) voxels per axis.
  MapConfig mc;
  mc.box_min_W = scene.box.min_W;
  mc.box_max_W = scene.box.max_W;
  mc.resolution_m = resolution_m;
  const OccupancyMap grid(mc);
  const std::array<int, 3> map_dims = {grid.dims().x(), grid.dims().y(), grid.dims().z()};

  ObservableVolume v;
  if (!path.empty() && readObservableCache(path, &v) && v.dims == map_dims) {
    v.from_cache = true;
    return v;
  }
  v = ObservableVolume{};

  SurfaceVoxels vox(scene.box, resolution_m);
  if (vox.dims() != map_dims)
    throw InvalidArgument("scene '" + scene.name + "': the voxel grids of the map and of the observable volume differ");
  vox.addMesh(mesh);
  const FloodFill fill = floodFillFree(vox, scene.start.p_W, 0);
  if (!fill.seed_free)
    throw InvalidArgument("scene '" + scene.name + "': the start voxel is not free at " +
                          std::to_string(resolution_m) + " m voxels");
  const auto& d = vox.dims();
  v.dims = d;
  v.mask.assign(vox.size(), 0);
  for (int k = 0; k < d[2]; ++k)
    for (int j = 0; j < d[1]; ++j)
      for (int i = 0; i < d[0]; ++i) {
        const std::size_t idx = vox.index(i, j, k);
        if (fill.reached[idx]) {
          v.reachable_m3 += vox.volumeInBox(i, j, k);
          v.mask[idx] = 1;
          continue;
        }
        if (!vox.occupied(i, j, k)) continue;
        // A surface voxel touches reached free space by a face, an edge or a corner (room
        // edges and corners bound it too).
        bool touches = false;
        for (int dz = -1; dz <= 1 && !touches; ++dz)
          for (int dy = -1; dy <= 1 && !touches; ++dy)
            for (int dx = -1; dx <= 1 && !touches; ++dx) {
              const int x = i + dx, y = j + dy, z = k + dz;
              if (x < 0 || y < 0 || z < 0 || x >= d[0] || y >= d[1] || z >= d[2]) continue;
              touches = fill.reached[vox.index(x, y, z)] != 0;
            }
        if (touches) {
          v.surface_m3 += vox.volumeInBox(i, j, k);
          v.mask[idx] = 1;
        }
      }
  v.total_m3 = v.reachable_m3 + v.surface_m3;
  v.count = static_cast<std::size_t>(std::count(v.mask.begin(), v.mask.end(), std::uint8_t{1}));
  if (!path.empty()) writeObservableCache(cache_dir, path, v);
  return v;
}

// ---------------------------------------------------------------------------------------------
// Outputs

namespace {

std::string jsonString(const std::string& s) {
  std::string o = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') {
      o += '\\';
      o += c;
    } else if (static_cast<unsigned char>(c) < 0x20) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\u%04x", c);
      o += buf;
    } else {
      o += c;
    }
  }
  return o + "\"";
}

std::string num(double x) {
  if (!std::isfinite(x)) return "null";
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.9g", x);
  return buf;
}

std::ofstream openOut(const std::filesystem::path& p) {
  std::ofstream f(p);
  if (!f) throw Error("cannot write " + p.string());
  return f;
}

void closeOut(std::ofstream& f, const std::filesystem::path& p) {
  f.close();
  if (!f) throw Error("writing " + p.string() + " failed");
}

}  // namespace

std::string summaryJson(const ExplorationRunResult& r) {
  std::ostringstream o;
  o << "{\n";
  o << "  \"scene\": " << jsonString(r.scene) << ",\n";
  o << "  \"planner\": " << jsonString(r.planner) << ",\n";
  o << "  \"seed\": " << r.seed << ",\n";
  o << "  \"deterministic\": " << (r.deterministic ? "true" : "false") << ",\n";
  o << "  \"time_budget_s\": " << num(r.time_budget_s) << ",\n";
  o << "  \"sim_duration_s\": " << num(r.sim_duration_s) << ",\n";
  o << "  \"end_reason\": " << jsonString(r.end_reason) << ",\n";
  o << "  \"explored_m3\": " << num(r.explored_m3) << ",\n";
  o << "  \"observable_m3\": " << num(r.observable_m3) << ",\n";
  o << "  \"observed_m3\": " << num(r.observed_m3) << ",\n";
  o << "  \"coverage\": " << num(r.coverage) << ",\n";
  o << "  \"time_to_90_s\": " << num(r.t90_s) << ",\n";
  o << "  \"time_to_95_s\": " << num(r.t95_s) << ",\n";
  o << "  \"time_to_99_s\": " << num(r.t99_s) << ",\n";
  o << "  \"distance_flown_m\": " << num(r.distance_flown_m) << ",\n";
  o << "  \"planner_iterations\": " << r.iterations << ",\n";
  o << "  \"collisions\": " << r.collisions;
  if (r.collisions > 0) {
    o << ",\n  \"first_collision\": {\"t_s\": " << num(r.collision_t_s) << ", \"p_W\": [" << num(r.collision_p_W.x())
      << ", " << num(r.collision_p_W.y()) << ", " << num(r.collision_p_W.z()) << "]}";
  }
  if (r.scored) {
    const ReconstructionScore& q = r.reconstruction;
    o << ",\n  \"reconstruction\": {\"precision\": " << num(q.precision) << ", \"recall\": " << num(q.recall)
      << ", \"fscore\": " << num(q.fscore) << ", \"rmse_m\": " << num(q.rmse_m)
      << ", \"reconstructed_points\": " << q.reconstructed_points << ", \"ground_truth_points\": " << q.ground_truth_points
      << ", \"ground_truth_last_batch_new_fraction\": " << num(r.ground_truth_saturation) << "}";
    double t90 = r.sim_duration_s;  // time to 90 % recall
    bool reached = false;
    for (const RecallSample& s : r.recall)
      if (s.recall >= 0.9) {
        t90 = s.t_s;
        reached = true;
        break;
      }
    o << ",\n  \"time_to_90_recall_s\": " << (reached ? num(t90) : std::string("null"));
  }
  if (!r.deterministic) {
    o << ",\n  \"planning_compute_s\": " << num(r.planning_compute_s);
    o << ",\n  \"wall_time_s\": " << num(r.wall_time_s);
    o << ",\n  \"real_time_factor\": " << num(r.real_time_factor);
  }
  o << "\n}\n";
  return o.str();
}

void writeRunOutputs(const ExplorationRunResult& r, const OccupancyMap& map, const std::string& out_dir,
                     const ReconstructionTsdf* reconstruction) {
  namespace fs = std::filesystem;
  const fs::path dir(out_dir);
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (!fs::is_directory(dir)) throw Error("cannot create output folder " + out_dir + ": " + ec.message());

  {
    const fs::path p = dir / "volume.csv";
    std::ofstream f = openOut(p);
    f << "t_s,explored_m3,observed_m3,distance_flown_m\n";
    char line[128];
    for (const VolumeSample& v : r.volume) {
      std::snprintf(line, sizeof line, "%.3f,%.6f,%.6f,%.4f\n", v.t_s, v.explored_m3, v.observed_m3, v.distance_flown_m);
      f << line;
    }
    closeOut(f, p);
  }
  {
    const fs::path p = dir / "iterations.csv";
    std::ofstream f = openOut(p);
    f << "t_s,compute_ms,charged_s,goals,status,gain_m3,gain_per_s,trajectory_s,reason\n";
    char line[256];
    for (const IterationRecord& it : r.iteration_log) {
      // Compute time is wall clock: left out of deterministic runs' replayable files.
      std::snprintf(line, sizeof line, "%.3f,%.3f,%.3f,%zu,%s,%.6f,%.6f,%.3f,", it.t_s,
                    r.deterministic ? 0.0 : it.compute_ms, it.charged_s, it.goals, it.status.c_str(), it.gain_m3,
                    it.gain_per_s, it.trajectory_s);
      std::string reason = it.reason;  // CSV-quoted
      for (std::size_t i = 0; (i = reason.find('"', i)) != std::string::npos; i += 2) reason.insert(i, 1, '"');
      f << line << '"' << reason << "\"\n";
    }
    closeOut(f, p);
  }
  {
    const fs::path p = dir / "trajectory.csv";
    std::ofstream f = openOut(p);
    f << "t_s,x_m,y_m,z_m,qw,qx,qy,qz,vx_mps,vy_mps,vz_mps\n";
    char line[256];
    for (const PoseSample& s : r.poses) {
      std::snprintf(line, sizeof line, "%.3f,%.5f,%.5f,%.5f,%.6f,%.6f,%.6f,%.6f,%.4f,%.4f,%.4f\n", s.t_s, s.p_W.x(),
                    s.p_W.y(), s.p_W.z(), s.q_WB.w(), s.q_WB.x(), s.q_WB.y(), s.q_WB.z(), s.v_W.x(), s.v_W.y(),
                    s.v_W.z());
      f << line;
    }
    closeOut(f, p);
  }
  {
    const fs::path p = dir / "summary.json";
    std::ofstream f = openOut(p);
    f << summaryJson(r);
    closeOut(f, p);
  }
  {
    const fs::path p = dir / "timing.json";
    std::ofstream f = openOut(p);
    f << "{\n  \"wall_time_s\": " << num(r.wall_time_s) << ",\n  \"real_time_factor\": " << num(r.real_time_factor)
      << ",\n  \"planning_compute_s\": " << num(r.planning_compute_s) << "\n}\n";
    closeOut(f, p);
  }
  {
    const fs::path p = dir / "recall.csv";
    std::ofstream f = openOut(p);
    f << "t_s,recall,reconstructed_points\n";
    char line[96];
    for (const RecallSample& s : r.recall) {
      std::snprintf(line, sizeof line, "%.3f,%.6f,%zu\n", s.t_s, s.recall, s.reconstructed_points);
      f << line;
    }
    closeOut(f, p);
  }
  if (reconstruction) writeMeshPly(reconstruction->extractMesh(), (dir / "reconstruction.ply").string());
  saveMap(map, (dir / "map.vxm").string());
  writeVoxelsPly(map, VoxelSelection::kOccupied, (dir / "occupied.ply").string());
}

}  // namespace voxplore::sim
