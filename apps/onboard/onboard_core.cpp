#include "onboard_core.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <sstream>

#include "text_out.hpp"
#include "voxplore/core/atomic_file.hpp"
#include "voxplore/core/error.hpp"
#include "voxplore/core/map_io.hpp"
#include "voxplore/planning/builtin_planners.hpp"
#include "voxplore/recon/mesh_ply.hpp"

namespace voxplore::onboard {

namespace vm = voxplore_msgs;
using namespace voxplore::text_out;

namespace {

constexpr std::size_t kLatencySamples = 10000;
constexpr std::size_t kMaxPendingInputs = 4096;  ///< odometry samples / stamps waiting for the control tick

template <class M>
std::vector<std::uint8_t> encode(const M& m) {
  std::vector<std::uint8_t> b(static_cast<std::size_t>(m.getEncodedSize()));
  m.encode(b.data(), 0, static_cast<int>(b.size()));
  return b;
}

void pushBounded(std::vector<double>& v, double x) {
  if (v.size() >= kLatencySamples) v.erase(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(kLatencySamples / 2));
  v.push_back(x);
}


bool near(double a, double b) { return std::abs(a - b) <= 1e-6 * std::max(1.0, std::abs(b)); }

/// True when the frame's camera is the configured one: size, intrinsics, range and lens within
/// 1e-6 (relative), mount within 1e-6.
bool sameCamera(const CameraConfig& got, const CameraConfig& want) {
  return got.width_px == want.width_px && got.height_px == want.height_px && near(got.fx_px, want.fx_px) &&
         near(got.fy_px, want.fy_px) && near(got.cx_px, want.cx_px) && near(got.cy_px, want.cy_px) &&
         near(got.d_max_m, want.d_max_m) && near(got.d_min_m, want.d_min_m) &&
         near(got.distortion.k1, want.distortion.k1) && near(got.distortion.k2, want.distortion.k2) &&
         near(got.distortion.p1, want.distortion.p1) && near(got.distortion.p2, want.distortion.p2) &&
         near(got.distortion.k3, want.distortion.k3) &&
         (got.T_BC.matrix() - want.T_BC.matrix()).cwiseAbs().maxCoeff() <= 1e-6;
}



std::unique_ptr<ExplorationPlanner> makePlanner(const OnboardConfig& c) {
  c.validate();
  registerBuiltinPlanners();
  return PlannerRegistry::instance().create(c.planner, c.planner_params);
}

}  // namespace

struct OnboardCore::PlanJob {
  bool is_return = false;
  PlanningContext ctx;  ///< without the map (the snapshot fills it)
  Vec3 to_W = Vec3::Zero();
};

struct OnboardCore::PlanAnswer {
  bool is_return = false;
  PlanResult plan;
  ReturnPath path;
  bool fault = false;
  std::string fault_why;
  TimeNs newest_frame_t = -1;
  double compute_s = 0.0;
};

OnboardCore::OnboardCore(const OnboardConfig& config, Publish publish, Clock clock)
    : config_(config),
      publish_(std::move(publish)),
      clock_(std::move(clock)),
      camera_(config.camera),
      odometry_(config.odometry),
      mapper_(config.mapper, camera_),
      planner_(makePlanner(config)),
      supervisor_(config.mission) {
  if (config_.reconstruction) recon_ = std::make_unique<ReconstructionTsdf>(config_.reconstruction_tsdf);
}

OnboardCore::~OnboardCore() = default;

void OnboardCore::drop(const std::string& reason) { ++counters_.depth_dropped[reason]; }

// ---- inputs -----------------------------------------------------------------------------

void OnboardCore::onMessage(const std::string& channel, const void* data, int size, TimeNs t_rx) {
  std::string why;
  if (channel == msgs::kDepthChannel) {
    vm::depth_image_t m;
    msgs::DepthFrame f;
    const bool ok = msgs::decode(data, size, &m, &why) && msgs::fromMessage(m, &f, &why);
    std::lock_guard<std::mutex> lk(inputs_mutex_);
    ++counters_.depth_received;
    if (!ok) {
      drop("refused: " + why.substr(0, why.find(':')));
      ++counters_.messages_refused;
      return;
    }
    if (depth_queue_.size() >= static_cast<std::size_t>(config_.depth_queue)) {
      depth_queue_.pop_front();
      drop("queue full (mapping behind)");
    }
    depth_queue_.push_back(Pending{std::move(f), t_rx});
  } else if (channel == msgs::kOdometryChannel) {
    vm::odometry_t m;
    msgs::Odometry o;
    const bool ok = msgs::decode(data, size, &m, &why) && msgs::fromMessage(m, &o, &why);
    std::lock_guard<std::mutex> lk(inputs_mutex_);
    ++counters_.odometry_received;
    if (!ok || o.estimator_status != 0) {  // a degraded estimate is no estimate: the odometry goes stale
      ++counters_.odometry_refused;
      if (!ok) ++counters_.messages_refused;
      return;
    }
    odometry_.add(o.stamp_ns, o.T_WB);
    if (odometry_new_.size() < kMaxPendingInputs) odometry_new_.emplace_back(o.stamp_ns, o.T_WB);
  } else if (channel == msgs::kVehicleChannel) {
    vm::vehicle_state_t m;
    const bool ok = msgs::decode(data, size, &m, &why);
    std::lock_guard<std::mutex> lk(inputs_mutex_);
    ++counters_.vehicle_received;
    if (!ok) {
      ++counters_.messages_refused;
      return;
    }
    VehicleStatus v;
    v.link_ok = m.link_ok;
    v.armed = m.armed;
    v.landed = m.landed;
    v.battery_fraction = std::isfinite(m.battery_fraction) && m.battery_fraction <= 1.0 ? m.battery_fraction : -1.0;
    v.in_control = m.offboard;
    v.mode = m.mode;
    vehicle_ = std::make_pair(t_rx, v);
  } else if (channel == msgs::kCommandChannel) {
    vm::operator_command_t m;
    const bool ok = msgs::decode(data, size, &m, &why);
    std::lock_guard<std::mutex> lk(inputs_mutex_);
    ++counters_.commands_received;
    if (!ok) {
      ++counters_.messages_refused;
      return;
    }
    if (commands_.size() < 64) commands_.push_back(m);
  }
}

// ---- mapping ----------------------------------------------------------------------------

bool OnboardCore::depthPending() const {
  std::lock_guard<std::mutex> lk(inputs_mutex_);
  return !depth_queue_.empty();
}

std::size_t OnboardCore::mapStep(TimeNs t) {
  std::size_t taken = 0;
  for (;;) {
    Pending p;
    Transform T_WB = Transform::Identity();
    {
      std::lock_guard<std::mutex> lk(inputs_mutex_);
      if (depth_queue_.empty()) break;
      Pending& f = depth_queue_.front();
      const PoseMatch match = odometry_.poseAt(f.frame.stamp_ns, &T_WB);
      if (match == PoseMatch::kNotYet && secondsBetween(f.t_rx, t) <= config_.depth_wait_s) break;  // wait for it
      p = std::move(f);
      depth_queue_.pop_front();
      ++taken;
      mapping_progress_t_ = t;
      if (match != PoseMatch::kInterpolated && match != PoseMatch::kNearest) {
        drop(std::string("no odometry at its stamp (") + poseMatchName(match) + ")");
        continue;
      }
      if (!sameCamera(p.frame.camera, config_.camera)) {
        drop("camera differs from the configured one");
        continue;
      }
      if (p.frame.no_return_is_far != config_.mapper.map.depth_pixels.zero_is_no_return) {
        drop("its no-return convention differs from the map's depth_pixels");
        continue;
      }
    }
    const TimeNs t0 = clock_();
    bool integrated = false;
    std::string failure;
    const Transform T_WC = T_WB * camera_.T_BC();
    {
      std::lock_guard<std::mutex> lk(map_mutex_);
      try {
        mapper_.integrate(p.frame.depth_m, T_WC);
        mapper_.clearSphere(T_WB.translation(), config_.mission.exploration.collision_radius_m);
        if (recon_ && (!recon_started_ || secondsBetween(last_recon_t_, p.frame.stamp_ns) >= config_.reconstruction_period_s)) {
          recon_->integrate(p.frame.depth_m, camera_, T_WC);
          last_recon_t_ = p.frame.stamp_ns;
          recon_started_ = true;
        }
        newest_integrated_ = std::max(newest_integrated_, p.frame.stamp_ns);
        integrated = true;
        if (view_) {
          std::lock_guard<std::mutex> v(view_mutex_);
          view_->onDepth(p.frame.stamp_ns, p.frame.depth_m);
          view_->onMap(p.frame.stamp_ns, mapper_.map());
        }
      } catch (const std::exception& e) {
        failure = e.what();
      }
    }
    const TimeNs t1 = clock_();
    ++map_version_;
    if (integrated && planner_->observes()) {
      // Planners with a map of their own (NBVP, AEP) take the frame too, on their own thread
      // (plannerMapStep): it is moved there, outside the map's lock (voxplore's map is done
      // with it).
      std::lock_guard<std::mutex> pf(planner_frame_mutex_);
      if (planner_frame_) ++planner_superseded_;
      else planner_frame_.emplace();
      planner_frame_->depth_m = std::move(p.frame.depth_m);
      planner_frame_->T_WC = T_WC;
      planner_frame_->t_s = 1e-9 * static_cast<double>(p.frame.stamp_ns);
      ++planner_frames_;
      planner_frame_cv_.notify_one();
    }
    std::lock_guard<std::mutex> lk(inputs_mutex_);
    if (!integrated) {
      drop("integration refused");
      continue;
    }
    ++counters_.depth_integrated;
    if (depth_integrated_.size() < kMaxPendingInputs) depth_integrated_.push_back(p.frame.stamp_ns);
    pushBounded(map_latency_s_, secondsBetween(p.frame.stamp_ns, t1));
    // Slower than the frames come: an overrun.
    if (previous_frame_t_ >= 0 && t1 - t0 > p.frame.stamp_ns - previous_frame_t_) ++overruns_mapping_;
    previous_frame_t_ = p.frame.stamp_ns;
  }
  return taken;
}

bool OnboardCore::plannerMapStep() {
  PlannerFrame f;
  {
    std::lock_guard<std::mutex> lk(planner_frame_mutex_);
    if (!planner_frame_) return false;
    f = std::move(*planner_frame_);
    planner_frame_.reset();
  }
  try {
    // One that is planning meanwhile drops it (its map is busy: OctomapView's count).
    DepthObservation obs;
    obs.depth_m = &f.depth_m;
    obs.camera = &camera_;
    obs.T_WC = f.T_WC;
    obs.t_s = f.t_s;
    planner_->observe(obs);
  } catch (const std::exception&) {
    // A frame the planner's map refuses is its loss only; voxplore's map has it.
  }
  return true;
}

bool OnboardCore::waitForPlannerFrame(double timeout_s) {
  std::unique_lock<std::mutex> lk(planner_frame_mutex_);
  return planner_frame_cv_.wait_for(lk, std::chrono::duration<double>(timeout_s), [&] { return planner_frame_.has_value(); });
}

bool OnboardCore::fieldStep(TimeNs t) {
  std::lock_guard<std::mutex> lk(map_mutex_);
  return mapper_.refreshIfDue(t);
}

// ---- planning ---------------------------------------------------------------------------

bool OnboardCore::requestPending() const {
  std::lock_guard<std::mutex> lk(plan_mutex_);
  return job_ != nullptr;
}

bool OnboardCore::waitForRequest(double timeout_s) {
  std::unique_lock<std::mutex> lk(plan_mutex_);
  return plan_cv_.wait_for(lk, std::chrono::duration<double>(timeout_s), [&] { return job_ != nullptr; });
}

bool OnboardCore::planStep() {
  std::unique_ptr<PlanJob> job;
  {
    std::lock_guard<std::mutex> lk(plan_mutex_);
    if (!job_) return false;
    job = std::move(job_);
  }
  planning_since_ = clock_();
  PlanAnswer a;
  a.is_return = job->is_return;
  try {
    // The planner works on a snapshot: mapping goes on meanwhile.
    std::unique_ptr<OccupancyMap> map;
    std::unique_ptr<DistanceField> field;
    {
      std::lock_guard<std::mutex> lk(map_mutex_);
      mapper_.refreshNow();
      map = std::make_unique<OccupancyMap>(mapper_.map());
      field = std::make_unique<DistanceField>(mapper_.distanceField());
      a.newest_frame_t = newest_integrated_;
    }
    PlanningContext ctx = job->ctx;
    ctx.map = map.get();
    ctx.distance_field = field.get();
    if (job->is_return) a.path = planReturnPath(ctx, job->to_W);
    else a.plan = planner_->plan(ctx);
  } catch (const std::exception& e) {
    a.fault = true;
    a.fault_why = e.what();
  }
  a.compute_s = secondsBetween(planning_since_.load(), clock_());
  planning_since_ = -1;
  std::lock_guard<std::mutex> lk(plan_mutex_);
  answers_.push_back(std::move(a));
  return true;
}

// ---- control ----------------------------------------------------------------------------

FlightOutput OnboardCore::controlStep(TimeNs t) {
  std::lock_guard<std::mutex> control(control_mutex_);
  // 1. What arrived since the last tick.
  std::vector<std::pair<TimeNs, Transform>> odo;
  std::vector<TimeNs> depth;
  std::optional<std::pair<TimeNs, VehicleStatus>> vehicle;
  std::vector<vm::operator_command_t> commands;
  {
    std::lock_guard<std::mutex> lk(inputs_mutex_);
    odo.swap(odometry_new_);
    depth.swap(depth_integrated_);
    vehicle.swap(vehicle_);
    commands.swap(commands_);
    ++counters_.control_ticks;
  }
  for (const auto& [stamp, T] : odo) supervisor_.onOdometry(stamp, T);
  if (view_ && !odo.empty()) {
    std::lock_guard<std::mutex> v(view_mutex_);
    view_->onPose(odo.back().first, odo.back().second, camera_.T_BC());
  }
  for (const TimeNs stamp : depth) supervisor_.onDepth(stamp);
  if (vehicle) supervisor_.onVehicle(vehicle->first, vehicle->second);
  for (const vm::operator_command_t& c : commands) {
    vm::command_ack_t ack;
    ack.header = msgs::header(t, c.command_id, "");
    ack.command_id = c.command_id;
    ack.command = c.command;
    if (c.command >= vm::operator_command_t::START && c.command <= vm::operator_command_t::ABORT) {
      const CommandAck a = supervisor_.onCommand(t, static_cast<OperatorCommand>(c.command));
      ack.accepted = a.accepted;
      ack.result = a.result;
    } else {
      ack.accepted = false;
      ack.result = "unknown command " + std::to_string(c.command) + " (1 start .. 6 abort)";
    }
    publish_(msgs::kCommandAckChannel, encode(ack));
  }
  // 2. The planner's answers.
  std::vector<PlanAnswer> answers;
  {
    std::lock_guard<std::mutex> lk(plan_mutex_);
    answers.swap(answers_);
  }
  for (PlanAnswer& a : answers) {
    if (a.fault) {
      ++counters_.plan_faults;
      supervisor_.onPlannerFault(t, a.fault_why);
      if (a.is_return) supervisor_.onReturnPath(false, {}, a.fault_why, t);
      continue;
    }
    if (a.is_return) {
      ++counters_.return_paths;
      supervisor_.onReturnPath(a.path.ok, a.path.trajectories, a.path.error, t);
      continue;
    }
    ++counters_.plans;
    vm::planner_status_t ps;
    ps.header = msgs::header(t, static_cast<std::int64_t>(counters_.plans), "world");
    ps.planner = config_.planner;
    ps.iteration = static_cast<std::int64_t>(counters_.plans) - 1;
    ps.goals = static_cast<std::int32_t>(a.plan.goals_considered);
    ps.reachable_frontiers = a.plan.frontiers.known ? static_cast<std::int32_t>(a.plan.frontiers.reachable) : -1;
    ps.chosen_gain = a.plan.status == PlanResult::Status::kPlanned ? a.plan.gain_per_s : std::nan("");
    ps.compute_s = a.compute_s;
    ps.success = a.plan.status == PlanResult::Status::kPlanned;
    ps.exploration_complete = a.plan.status == PlanResult::Status::kExplorationComplete;
    ps.reason = a.plan.reason;
    publish_(msgs::kPlannerChannel, encode(ps));
    const bool taken = supervisor_.onPlan(a.plan, t);
    if (taken && ps.success) pending_plan_frame_t_ = a.newest_frame_t;
    if (taken && view_) {
      std::lock_guard<std::mutex> v(view_mutex_);
      view_->onPlan(t, a.plan);
    }
  }
  // 3. The watchdog: a thread with work and no progress for watchdog_s is stuck.
  {
    const bool mapping_stuck = depthPending() && secondsBetween(mapping_progress_t_.load(), t) > config_.watchdog_s;
    const TimeNs since = planning_since_.load();
    const bool planning_stuck =
        since >= 0 && secondsBetween(since, t) > config_.mission.exploration.planner_budget.time_s + config_.planner_grace_s;
    if (mapping_stuck != mapping_stuck_) {
      supervisor_.onWatchdog(t, "mapping", mapping_stuck);
      if (mapping_stuck) ++counters_.watchdog_trips;
      mapping_stuck_ = mapping_stuck;
    }
    if (planning_stuck != planning_stuck_) {
      supervisor_.onWatchdog(t, "planning", planning_stuck);
      if (planning_stuck) ++counters_.watchdog_trips;
      planning_stuck_ = planning_stuck;
    }
  }
  // 4. The committed flight against the map as it is now (when the map is free this tick).
  const std::uint64_t version = map_version_.load();
  if (version != safety_checked_version_) {
    std::unique_lock<std::mutex> lk(map_mutex_, std::try_to_lock);
    if (lk.owns_lock()) {
      safety_checked_version_ = version;
      if (supervisor_.stopIfUnsafe(t, mapper_.map())) ++counters_.safety_stops;
    }
  }
  // 5. The mission's tick and its requests.
  const FlightOutput out = supervisor_.update(t);
  if (out.planning || out.return_path) {
    auto job = std::make_unique<PlanJob>();
    if (out.planning) {
      job->ctx = supervisor_.exploration().planningContext(*out.planning, mapper_);
    } else {
      job->is_return = true;
      job->ctx = supervisor_.returnContext(*out.return_path, mapper_);
      job->to_W = out.return_path->to_W;
    }
    job->ctx.map = nullptr;
    job->ctx.distance_field = nullptr;
    {
      std::lock_guard<std::mutex> lk(plan_mutex_);
      job_ = std::move(job);  // a request not yet started is replaced by the newer one
    }
    plan_cv_.notify_all();
  }
  // 6. The reference out.
  arm_wanted_ = out.arm;
  msgs::Reference r;
  r.stamp_ns = t;
  r.seq = seq_reference_++;
  r.kind = out.command ? vm::reference_t::KIND_POSITION : vm::reference_t::KIND_NONE;
  r.flat = out.reference;
  r.mission_state = supervisor_.stateName();
  publish_(msgs::kReferenceChannel, encode(msgs::toMessage(r)));
  ++counters_.references_sent;
  if (pending_plan_frame_t_ >= 0 && out.command && supervisor_.state() == FlightState::kExplore) {
    std::lock_guard<std::mutex> lk(inputs_mutex_);
    pushBounded(plan_latency_s_, secondsBetween(pending_plan_frame_t_, t));
    pending_plan_frame_t_ = -1;
  }
  // 7. The status, at its rate and on every transition.
  if (t >= next_status_t_ || supervisor_.transitionCount() != transitions_published_) {
    publishStatus(t);
    if (t >= next_status_t_) next_status_t_ = t + nanoseconds(1.0 / config_.status_rate_hz);
  }
  return out;
}

void OnboardCore::publishStatus(TimeNs t) {
  transitions_published_ = supervisor_.transitionCount();
  vm::mission_state_t s;
  s.header = msgs::header(t, seq_status_, "");
  s.state = static_cast<std::int8_t>(supervisor_.state());
  const auto& tr = supervisor_.transitions();
  s.previous_state = tr.empty() ? s.state : static_cast<std::int8_t>(tr.back().from);
  s.state_name = supervisor_.stateName();
  s.reason = supervisor_.reason();
  s.transitions = static_cast<std::int64_t>(supervisor_.transitionCount());
  s.mission_elapsed_s = supervisor_.config().time_budget_s - supervisor_.timeLeft_s(t);
  s.time_left_s = supervisor_.timeLeft_s(t);
  s.battery_fraction = supervisor_.batteryFraction();
  s.overruns = static_cast<std::int64_t>(overruns_control_.load() + overruns_mapping_.load());
  s.watchdog_trips = static_cast<std::int64_t>(counters_.watchdog_trips);
  publish_(msgs::kMissionChannel, encode(s));

  vm::map_summary_t m;
  m.header = msgs::header(t, seq_status_, "world");
  m.resolution_m = config_.mapper.map.resolution_m;
  for (int i = 0; i < 3; ++i) {
    m.box_min_W_m[i] = config_.mapper.map.box_min_W[i];
    m.box_max_W_m[i] = config_.mapper.map.box_max_W[i];
  }
  {
    // The control thread does not wait for a frame's integration: when the map is busy, the
    // summary repeats the last figures.
    std::unique_lock<std::mutex> lk(map_mutex_, std::try_to_lock);
    if (lk.owns_lock()) {
      summary_explored_m3_ = mapper_.map().exploredVolume_m3();
      summary_occupied_m3_ = static_cast<double>(mapper_.map().numOccupied()) * std::pow(mapper_.map().resolution(), 3);
      summary_frontiers_ = static_cast<std::int64_t>(mapper_.map().numFrontiers());
    }
    m.explored_m3 = summary_explored_m3_;
    m.occupied_m3 = summary_occupied_m3_;
    m.frontier_voxels = summary_frontiers_;
  }
  {
    std::lock_guard<std::mutex> lk(inputs_mutex_);
    m.frames_integrated = static_cast<std::int64_t>(counters_.depth_integrated);
    std::uint64_t dropped = 0;
    for (const auto& [why, n] : counters_.depth_dropped) dropped += n;
    m.frames_dropped = static_cast<std::int64_t>(dropped);
  }
  publish_(msgs::kMapChannel, encode(m));
  ++seq_status_;
  if (view_) {
    viz::LiveViewStatus v;
    v.state = s.state_name;
    v.reason = s.reason;
    v.t_s = s.mission_elapsed_s;
    v.explored_m3 = m.explored_m3;
    std::lock_guard<std::mutex> lk(view_mutex_);
    view_->onStatus(t, v);
  }
}

// ---- reports ----------------------------------------------------------------------------

FlightState OnboardCore::state() const {
  std::lock_guard<std::mutex> lk(control_mutex_);
  return supervisor_.state();
}

std::string OnboardCore::stateReason() const {
  std::lock_guard<std::mutex> lk(control_mutex_);
  return supervisor_.reason();
}

OnboardCounters OnboardCore::counters() const {
  OnboardCounters c;
  {
    std::lock_guard<std::mutex> lk(inputs_mutex_);
    c = counters_;
    c.map_latency_median_s = quantile(map_latency_s_, 0.5);
    c.map_latency_p99_s = quantile(map_latency_s_, 0.99);
    c.plan_latency_median_s = quantile(plan_latency_s_, 0.5);
    c.plan_latency_p99_s = quantile(plan_latency_s_, 0.99);
  }
  c.control_overruns = overruns_control_.load();
  c.mapping_overruns = overruns_mapping_.load();
  {
    std::lock_guard<std::mutex> lk(planner_frame_mutex_);
    c.planner_map_frames = planner_frames_;
    c.planner_map_superseded = planner_superseded_;
  }
  return c;
}

std::string OnboardCore::transitionsCsv() const {
  std::lock_guard<std::mutex> lk(control_mutex_);
  std::string o = "t_s,from,to,reason\n";
  for (const FlightTransition& tr : supervisor_.transitions()) {
    std::string reason = tr.reason;
    for (std::size_t i = 0; (i = reason.find('"', i)) != std::string::npos; i += 2) reason.insert(i, 1, '"');
    o += num(secondsBetween(0, tr.t_ns)) + "," + flightStateName(tr.from) + "," + flightStateName(tr.to) + ",\"" + reason + "\"\n";
  }
  return o;
}

void OnboardCore::writeOutputs(const std::string& dir, const std::string& extra_json) const {
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (!fs::is_directory(dir)) throw Error("cannot create the output folder " + dir);
  const OnboardCounters c = counters();
  double explored = 0.0;
  {
    std::lock_guard<std::mutex> lk(map_mutex_);
    saveMap(mapper_.map(), (fs::path(dir) / "map.vxm").string());
    if (recon_) writeMeshPly(recon_->extractMesh(), (fs::path(dir) / "reconstruction.ply").string());
    explored = mapper_.map().exploredVolume_m3();
  }
  writeFileAtomically((fs::path(dir) / "transitions.csv").string(), transitionsCsv());
  std::ostringstream j;
  std::string final_state, reason;
  std::size_t iterations = 0;
  std::uint64_t clamps = 0;
  {
    std::lock_guard<std::mutex> lk(control_mutex_);
    final_state = supervisor_.stateName();
    reason = supervisor_.reason();
    iterations = supervisor_.exploration().iterations();
    clamps = supervisor_.geofenceClamps();
  }
  j << "{\n  \"final_state\": " << jsonString(final_state) << ",\n  \"reason\": " << jsonString(reason)
    << ",\n  \"planner\": " << jsonString(config_.planner) << ",\n  \"iterations\": " << iterations
    << ",\n  \"explored_m3\": " << num(explored) << ",\n  \"depth_received\": " << c.depth_received
    << ",\n  \"depth_integrated\": " << c.depth_integrated << ",\n  \"depth_dropped\": {";
  bool first = true;
  for (const auto& [why, n] : c.depth_dropped) {
    j << (first ? "" : ", ") << jsonString(why) << ": " << n;
    first = false;
  }
  j << "},\n  \"odometry_received\": " << c.odometry_received << ",\n  \"odometry_refused\": " << c.odometry_refused
    << ",\n  \"messages_refused\": " << c.messages_refused << ",\n  \"plans\": " << c.plans
    << ",\n  \"plan_faults\": " << c.plan_faults << ",\n  \"return_paths\": " << c.return_paths
    << ",\n  \"control_ticks\": " << c.control_ticks << ",\n  \"control_overruns\": " << c.control_overruns
    << ",\n  \"mapping_overruns\": " << c.mapping_overruns << ",\n  \"watchdog_trips\": " << c.watchdog_trips
    << ",\n  \"safety_stops\": " << c.safety_stops << ",\n  \"geofence_clamps\": " << clamps
    << ",\n  \"planner_map_frames\": " << c.planner_map_frames << ",\n  \"planner_map_superseded\": "
    << c.planner_map_superseded
    << ",\n  \"map_latency_median_s\": " << num(c.map_latency_median_s) << ",\n  \"map_latency_p99_s\": "
    << num(c.map_latency_p99_s) << ",\n  \"plan_latency_median_s\": " << num(c.plan_latency_median_s)
    << ",\n  \"plan_latency_p99_s\": " << num(c.plan_latency_p99_s);
  if (!extra_json.empty()) j << ",\n  " << extra_json;
  j << "\n}\n";
  writeFileAtomically((fs::path(dir) / "summary.json").string(), j.str());
}

}  // namespace voxplore::onboard
