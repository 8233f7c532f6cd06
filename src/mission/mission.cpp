#include "voxplore/mission/mission.hpp"

#include <algorithm>

#include <cmath>
#include <exception>
#include <utility>

#include "voxplore/core/error.hpp"
#include "voxplore/core/math.hpp"
#include "voxplore/core/random.hpp"
#include "voxplore/core/validation.hpp"

namespace voxplore {

namespace {

}  // namespace

void MissionConfig::validate() const {
  limits.validate();
  camera.validate();
  requireInRange("mission", "collision_radius_m", collision_radius_m, 1e-3, 5.0, "m");
  requireInRange("mission", "planning_margin_voxels", planning_margin_voxels, 0.0, 5.0, "");
  requireInRange("mission", "tracking_margin_m", tracking_margin_m, 0.0, 0.5, "m");
  requireInRange("mission", "max_failed_iterations", max_failed_iterations, 1, 1000, "");
  requireInRange("mission", "final_hover_s", final_hover_s, 0.0, 600.0, "s");
  requireInRange("mission", "track_spacing_m", track_spacing_m, 0.01, 1.0, "m");
  requireInRange("mission", "velocity_gain_per_s", velocity_gain_per_s, 1e-3, 50.0, "1/s");
  requireInRange("mission", "jerk_max", jerk_max, 0.1, 1000.0, "m/s^3");
  requireInRange("mission", "replan_lead_s", replan_lead_s, 0.01, 2.0, "s");
  requireInRange("mission", "velocity_reaction_s", velocity_reaction_s, 0.0, 5.0, "s");
  requireInRange("mission", "yaw_accel_max", yaw_accel_max, 0.01, 100.0, "rad/s^2");
  requireInRange("mission", "planner_budget.time_s", planner_budget.time_s, 1e-3, 600.0, "s");
  requireInRange("mission", "planner_budget.max_iterations", static_cast<double>(planner_budget.max_iterations), 0.0, 1e8, "");
}

const char* missionPhaseName(MissionPhase phase) {
  switch (phase) {
    case MissionPhase::kIdle: return "idle";
    case MissionPhase::kLookAround: return "look-around";
    case MissionPhase::kTakeoff: return "takeoff";
    case MissionPhase::kSpin: return "spin";
    case MissionPhase::kExplore: return "exploring";
    case MissionPhase::kPlanning: return "planning";
    case MissionPhase::kFinalHover: return "hovering";
    case MissionPhase::kDone: return "done";
  }
  return "";
}

namespace {
const MissionConfig& validated(const MissionConfig& c) {
  c.validate();
  return c;
}
}  // namespace

Mission::Mission(const MissionConfig& config) : config_(validated(config)), lead_s_(config.replan_lead_s) {}

void Mission::startTrajectory(MinSnapTrajectory trajectory, TimeNs t) {
  trajectory_ = std::move(trajectory);
  trajectory_t0_ = t;
}

void Mission::startSpin(const Vec3& p_W, double y0, TimeNs t) {
  // A full turn in three 120° legs (consecutive yaws must differ by less than π).
  try {
    startTrajectory(MinSnapTrajectory::plan({p_W, p_W, p_W, p_W},
                                            {y0, y0 + kTwoPi / 3.0, y0 + 2.0 * kTwoPi / 3.0, y0 + kTwoPi},
                                            config_.limits),
                    t);
  } catch (const std::exception&) {
    // The limits were validated: only a non-finite pose gets here; hover instead.
  }
}

void Mission::start(TimeNs t, const Vec3& spawn_W, const Vec3& start_W, double yaw_rad) {
  trajectory_.reset();
  queued_.clear();
  failures_ = 0;
  iterations_ = 0;
  safety_stops_ = 0;
  flown_W_.clear();
  end_reason_.clear();
  vel_.reset();
  preview_.reset();
  in_flight_pending_ = discard_in_flight_ = complete_when_idle_ = false;
  handover_.reset();
  replan_due_.reset();
  lead_s_ = config_.replan_lead_s;
  requests_in_flight_ = handovers_ = late_plans_ = refused_handovers_ = 0;
  start_W_ = start_W;
  start_yaw_rad_ = yaw_rad;
  hold_ = FlatReference::hover(spawn_W, yaw_rad);
  if (!spawn_W.allFinite() || !start_W.allFinite() || !std::isfinite(yaw_rad)) {
    fail("the start pose is not finite");
    return;
  }
  // A turn just above the floor first: the camera cannot look down, so the space under a
  // climbing drone is never seen; seen from low, it is (decision "take-off").
  if ((start_W - spawn_W).norm() > 1e-6) {
    phase_ = MissionPhase::kLookAround;
    startSpin(spawn_W, yaw_rad, t);
  } else {
    phase_ = MissionPhase::kTakeoff;
  }
}

void Mission::fail(const std::string& why) {
  if (end_reason_.empty()) end_reason_ = why;
  trajectory_.reset();
  queued_.clear();
  vel_.reset();
  cancelReplanning();
  phase_ = MissionPhase::kDone;
}

void Mission::abort(const std::string& reason) { fail(reason); }

FlatReference flatOf(const TrajectoryPoint& s) {
  FlatReference r;
  r.p_W = s.p;
  r.v_W = s.v;
  r.a_W = s.a;
  r.j_W = s.jerk;
  r.yaw_rad = s.yaw;
  r.yaw_rate_radps = s.yaw_rate;
  return r;
}

namespace {

TrajectoryPoint pointOf(const FlatReference& r) {
  TrajectoryPoint s;
  s.p = r.p_W;
  s.v = r.v_W;
  s.a = r.a_W;
  s.jerk = r.j_W;
  s.yaw = r.yaw_rad;
  s.yaw_rate = r.yaw_rate_radps;
  return s;
}

}  // namespace

VelocityFollowerSettings MissionConfig::followerSettings() const {
  VelocityFollowerSettings f;
  f.limits = limits;
  f.gain_per_s = velocity_gain_per_s;
  f.jerk_max = jerk_max;
  f.yaw_accel_max = yaw_accel_max;
  return f;
}

FlatReference Mission::reference(TimeNs t) const {
  if (vel_) return flatOf(vel_->at(t));
  if (!trajectory_) return hold_;
  return flatOf(trajectory_->sample(secondsBetween(trajectory_t0_, t)));
}

void Mission::startFollower(const FlatReference& from, TimeNs t, const VelocityReference& v) {
  vel_.emplace(config_.followerSettings(), t, pointOf(from), v);
  trajectory_.reset();
  queued_.clear();
  preview_.reset();
}

FlatReference Mission::previewAt(TimeNs t) const {
  if (vel_) {
    // The follower predicted on its own step grid: what will then be flown, bit for bit.
    if (!preview_ || preview_->startTime() != vel_->startTime() || preview_->validUntil() != vel_->validUntil() ||
        preview_->steps() < vel_->steps() || t < preview_->stepTime())
      preview_ = vel_;
    preview_->advance(t);
    return flatOf(preview_->at(t));
  }
  if (!trajectory_) return hold_;
  double tau = std::max(secondsBetween(trajectory_t0_, t), 0.0);
  if (tau < trajectory_->duration()) return flatOf(trajectory_->sample(tau));
  tau -= trajectory_->duration();
  const MinSnapTrajectory* last = &*trajectory_;
  for (const MinSnapTrajectory& q : queued_) {
    last = &q;
    if (tau < q.duration()) return flatOf(q.sample(tau));
    tau -= q.duration();
  }
  const TrajectoryPoint end = last->sample(last->duration());
  return FlatReference::hover(end.p, end.yaw);
}

bool Mission::hold(TimeNs t) {
  if (!committed()) return false;
  const FlatReference now = reference(t);
  hold_ = FlatReference::hover(now.p_W, now.yaw_rad);
  trajectory_.reset();
  queued_.clear();
  vel_.reset();
  cancelReplanning();
  ++holds_;
  return true;
}

void Mission::cancelReplanning() {
  handover_.reset();
  replan_due_.reset();
  complete_when_idle_ = false;
  if (in_flight_pending_) discard_in_flight_ = true;
}

void Mission::scheduleReplan(const PlanResult& r, TimeNs t) {
  replan_due_.reset();
  auto earliest = [&](TimeNs due) { replan_due_ = replan_due_ ? std::min(*replan_due_, due) : due; };
  const double period = std::clamp(r.replan_period_s, 0.0, 600.0);
  const double before_end = std::clamp(r.replan_before_end_s, 0.0, 600.0);
  if (period > 0.0) earliest(t + nanoseconds(period));
  if (before_end > 0.0 && trajectory_) {
    double total = trajectory_->duration();
    for (const MinSnapTrajectory& q : queued_) total += q.duration();
    earliest(std::max(t, trajectory_t0_ + nanoseconds(total - before_end)));
  }
  // A velocity reference lapses: ask again before it does (a stop just brakes, then waits).
  if (vel_ && period <= 0.0 && !vel_->targetVelocity().isZero(0.0)) earliest(t + nanoseconds(0.5 * std::clamp(r.velocity ? r.velocity->valid_s : 1.0, 1e-3, 60.0)));
}

PlanningRequest Mission::newRequest(TimeNs t, const Vec3& p_W, double yaw) {
  PlanningRequest req;
  req.iteration = iterations_;
  req.t_ns = t;
  req.p_W = p_W;
  req.yaw_rad = yaw;
  req.seed = subSeed(config_.seed, 1000 + iterations_);
  req.flown_W = std::move(flown_W_);
  flown_W_.assign(1, p_W);  // the next track starts where this one ends
  ++iterations_;
  return req;
}

void Mission::requestInFlight(TimeNs t, const Transform& T_WB_est, MissionOutput* out) {
  if (phase_ != MissionPhase::kExplore || !replan_due_ || t < *replan_due_ || in_flight_pending_ || handover_) return;
  const Vec3 p_W = T_WB_est.translation();
  const double yaw = yawOf(T_WB_est.linear());
  if (!p_W.allFinite() || !std::isfinite(yaw)) return;  // no plan from a broken estimate
  replan_due_.reset();
  PlanningRequest req = newRequest(t, p_W, yaw);
  req.in_flight = true;
  req.handover_t_ns = t + nanoseconds(lead_s_);
  const FlatReference at = previewAt(req.handover_t_ns);
  req.start.t = 0.0;
  req.start.p = at.p_W;
  req.start.v = at.v_W;
  req.start.a = at.a_W;
  req.start.jerk = at.j_W;
  req.start.yaw = at.yaw_rad;
  req.start.yaw_rate = at.yaw_rate_radps;
  in_flight_pending_ = true;
  discard_in_flight_ = false;
  ++requests_in_flight_;
  request_t_ = t;
  handover_t_ = req.handover_t_ns;
  out->planning = std::move(req);
}

void Mission::takeOver() {
  PlanResult r = std::move(*handover_);
  handover_.reset();
  const TimeNs th = handover_t_;
  if (vel_) vel_->advance(th);
  const FlatReference at = vel_ ? flatOf(vel_->at(th)) : previewAt(th);
  if (r.velocity) {
    startFollower(at, th, *r.velocity);
  } else {
    // A trajectory must start from the committed reference at the hand-over.
    const TrajectoryPoint s0 = r.trajectory.front().sample(0.0);
    const bool continuous = (s0.p - at.p_W).norm() <= 1e-4 && (s0.v - at.v_W).norm() <= 1e-4 &&
                            (s0.a - at.a_W).norm() <= 1e-3 && std::abs(wrapPi(s0.yaw - at.yaw_rad)) <= 1e-4;
    if (!continuous) {
      ++refused_handovers_;
      replan_due_ = th;
      return;
    }
    vel_.reset();
    startTrajectory(r.trajectory.front(), th);
    queued_.assign(r.trajectory.begin() + 1, r.trajectory.end());
  }
  ++handovers_;
  failures_ = 0;
  scheduleReplan(r, th);
}

bool Mission::onPlanInFlight(const PlanResult& result, TimeNs t) {
  in_flight_pending_ = false;
  const double compute_s = std::max(0.0, secondsBetween(request_t_, t));
  lead_s_ = std::clamp(std::max(0.8 * lead_s_, 1.5 * compute_s), config_.replan_lead_s, 2.0);
  if (discard_in_flight_ || phase_ != MissionPhase::kExplore) {
    discard_in_flight_ = false;
    return true;
  }
  switch (result.status) {
    case PlanResult::Status::kPlanned:
      if (!result.velocity && result.trajectory.empty()) break;
      if (t > handover_t_) {  // late: the committed reference has already passed the hand-over
        ++late_plans_;
        replan_due_ = t;
        return true;
      }
      handover_ = result;
      return true;
    case PlanResult::Status::kExplorationComplete:
      // Nothing left: the committed flight ends (a velocity reference brakes), then the hover.
      complete_when_idle_ = true;
      replan_due_.reset();
      if (vel_) vel_->brakeFrom(t);
      return true;
    case PlanResult::Status::kContinue:
    case PlanResult::Status::kFailed: break;
  }
  // Keep flying the committed reference; ask again when the answer says (else when idle).
  scheduleReplan(result, t);
  if (vel_ && result.replan_period_s <= 0.0) replan_due_.reset();  // it brakes when it lapses
  return true;
}

MissionOutput Mission::update(TimeNs t, const Transform& T_WB_est) {
  MissionOutput out;
  if (phase_ == MissionPhase::kIdle || phase_ == MissionPhase::kDone) {
    out.reference = hold_;
    out.done = phase_ == MissionPhase::kDone;
    return out;
  }
  // The track since the last request: a point per track_spacing_m of motion. Bounded: a
  // track that grows past 65536 points (hours without a plan) keeps every other one.
  const Vec3 p_est_W = T_WB_est.translation();
  if (p_est_W.allFinite() && (flown_W_.empty() || (p_est_W - flown_W_.back()).norm() >= config_.track_spacing_m)) {
    if (flown_W_.size() >= (1u << 16)) {
      for (std::size_t i = 0; 2 * i < flown_W_.size(); ++i) flown_W_[i] = flown_W_[2 * i];
      flown_W_.resize((flown_W_.size() + 1) / 2);
    }
    flown_W_.push_back(p_est_W);
  }
  // Replanning while flying: the answer waiting for its hand-over time takes over.
  if (handover_ && t >= handover_t_) takeOver();
  if (vel_) {
    vel_->advance(t);
    // Braked to a stop after the target lapsed: a hover there (the last millimetre per
    // second of the approach is dropped).
    if (vel_->stoppedAt(t)) {
      hold_ = FlatReference::hover(vel_->position(), vel_->yaw());
      vel_.reset();
      replan_due_.reset();
    } else {
      out.reference = reference(t);
      requestInFlight(t, T_WB_est, &out);
      return out;
    }
  }
  if (trajectory_) {
    if (secondsBetween(trajectory_t0_, t) < trajectory_->duration()) {
      out.reference = reference(t);
      requestInFlight(t, T_WB_est, &out);
      return out;
    }
    const TrajectoryPoint end = trajectory_->sample(trajectory_->duration());
    hold_ = FlatReference::hover(end.p, end.yaw);
    trajectory_.reset();
    if (!queued_.empty()) {
      startTrajectory(std::move(queued_.front()), t);
      queued_.erase(queued_.begin());
      out.reference = reference(t);
      requestInFlight(t, T_WB_est, &out);
      return out;
    }
  }
  // Idle. An answer still due from a request in flight is waited for (its start, the hover
  // at the end of the committed flight, is where the vehicle now is).
  if (phase_ == MissionPhase::kExplore && (in_flight_pending_ || handover_)) {
    out.reference = reference(t);
    return out;
  }
  if (phase_ == MissionPhase::kExplore && complete_when_idle_) {
    complete_when_idle_ = false;
    end_reason_ = "exploration complete";
    phase_ = MissionPhase::kFinalHover;
    final_hover_end_ = t + nanoseconds(config_.final_hover_s);
  }
  switch (phase_) {
    case MissionPhase::kLookAround:
      phase_ = MissionPhase::kTakeoff;
      try {
        startTrajectory(MinSnapTrajectory::plan({hold_.p_W, start_W_}, {hold_.yaw_rad, start_yaw_rad_}, config_.limits), t);
      } catch (const std::exception& e) {
        fail(std::string("climb to the start failed: ") + e.what());
      }
      break;
    case MissionPhase::kTakeoff:
      phase_ = MissionPhase::kSpin;
      startSpin(hold_.p_W, hold_.yaw_rad, t);
      break;
    case MissionPhase::kSpin:
      phase_ = MissionPhase::kExplore;
      [[fallthrough]];
    case MissionPhase::kExplore: {
      const Vec3 p_W = T_WB_est.translation();
      const double yaw = yawOf(T_WB_est.linear());
      if (!p_W.allFinite() || !std::isfinite(yaw)) break;  // no plan from a broken estimate: hover
      replan_due_.reset();
      PlanningRequest req = newRequest(t, p_W, yaw);
      req.handover_t_ns = t;
      req.start.p = hold_.p_W;
      req.start.yaw = hold_.yaw_rad;
      phase_ = MissionPhase::kPlanning;
      out.planning = std::move(req);
      break;
    }
    case MissionPhase::kFinalHover:
      if (t >= final_hover_end_) phase_ = MissionPhase::kDone;
      break;
    case MissionPhase::kPlanning:
    case MissionPhase::kIdle:
    case MissionPhase::kDone: break;
  }
  out.reference = reference(t);
  out.done = phase_ == MissionPhase::kDone;
  return out;
}

bool Mission::onPlan(const PlanResult& result, TimeNs t) {
  if (in_flight_pending_) return onPlanInFlight(result, t);
  if (phase_ != MissionPhase::kPlanning) return false;
  phase_ = MissionPhase::kExplore;
  if (result.status == PlanResult::Status::kPlanned && result.velocity) {
    failures_ = 0;
    startFollower(hold_, t, *result.velocity);
    scheduleReplan(result, t);
  } else if (result.status == PlanResult::Status::kPlanned && !result.trajectory.empty()) {
    failures_ = 0;
    startTrajectory(result.trajectory.front(), t);
    queued_.assign(result.trajectory.begin() + 1, result.trajectory.end());
    scheduleReplan(result, t);
  } else if (result.status == PlanResult::Status::kExplorationComplete) {
    end_reason_ = "exploration complete";
    // The vehicle hovers where it is, then the mission ends. (Landing would need a landing
    // spot chosen on the map: the camera cannot see under the vehicle.)
    phase_ = MissionPhase::kFinalHover;
    final_hover_end_ = t + nanoseconds(config_.final_hover_s);
  } else if (++failures_ >= config_.max_failed_iterations) {
    fail("planner failed");
  } else {
    // Nowhere to go from here: turn on the spot to see more, then plan again.
    startSpin(hold_.p_W, hold_.yaw_rad, t);
  }
  return true;
}

bool Mission::stopIfUnsafe(TimeNs t, const OccupancyMap& map, const Vec3& p_est_W, std::string* why) {
  if (phase_ != MissionPhase::kExplore || !committed() || !p_est_W.allFinite()) return false;
  const double clearance = config_.collision_radius_m + config_.tracking_margin_m;
  const double r = map.resolution();
  const int reach = static_cast<int>(std::ceil(clearance / r)) + 1;
  // Occupied voxels, and the map box's faces (a floor on the box's bottom face may have no
  // voxel of its own).
  auto tooClose = [&](const Vec3& p) {
    if (map.boxClearance(p) < clearance) return true;
    const Index3 c = map.voxelAt(p);
    for (int dz = -reach; dz <= reach; ++dz)
      for (int dy = -reach; dy <= reach; ++dy)
        for (int dx = -reach; dx <= reach; ++dx) {
          const Index3 v = c + Index3(dx, dy, dz);
          if (!map.contains(v) || map.state(v) != VoxelState::kOccupied) continue;
          if ((map.voxelCenter_W(v) - p).norm() < clearance) return true;
        }
    return false;
  };
  const double step_s = 0.5 * r / std::max(config_.limits.v_max, 1e-3);
  if (vel_) {
    // A velocity reference: its target kept for the reaction time, then braking to a stop.
    // Where that path comes too close, it brakes now.
    if (t >= vel_->validUntil()) return false;  // already braking
    VelocityFollower f = *vel_;
    f.advance(t);
    f.brakeFrom(t + nanoseconds(config_.velocity_reaction_s));
    Vec3 at = Vec3::Zero();
    bool unsafe = false;
    for (double s = 0.0; s < 30.0 && !unsafe; s += step_s) {
      const TimeNs ts = t + nanoseconds(s);
      f.advance(ts);
      const TrajectoryPoint ref = f.at(ts);
      if (tooClose(ref.p)) {
        unsafe = true;
        at = ref.p;
      }
      if (ts >= f.validUntil() && ref.v.norm() < 1e-3) break;
    }
    if (!unsafe) return false;
    vel_->brakeFrom(t);
    cancelReplanning();
    ++safety_stops_;
    if (why)
      *why = "braking: the velocity reference would come within " + std::to_string(clearance) +
             " m of an occupied voxel or the map box at (" + std::to_string(at.x()) + ", " + std::to_string(at.y()) + ", " +
             std::to_string(at.z()) + ")";
    return true;
  }
  bool ahead = false;  // past the first metre
  auto unsafeIn = [&](const MinSnapTrajectory& tr, double from_s, Vec3* at) {
    for (double s = from_s;; s += step_s) {
      const double ts = std::min(s, tr.duration());
      const Vec3 p = tr.sample(ts).p;
      ahead = ahead || (p - p_est_W).norm() > 1.0;
      if (ahead && tooClose(p)) {
        *at = p;
        return true;
      }
      if (ts >= tr.duration()) return false;
    }
  };
  Vec3 at = Vec3::Zero();
  bool unsafe = unsafeIn(*trajectory_, std::max(0.0, secondsBetween(trajectory_t0_, t)), &at);
  for (std::size_t i = 0; i < queued_.size() && !unsafe; ++i) unsafe = unsafeIn(queued_[i], 0.0, &at);
  if (!unsafe) return false;
  const FlatReference now = reference(t);
  hold_ = FlatReference::hover(now.p_W, now.yaw_rad);
  trajectory_.reset();
  queued_.clear();
  cancelReplanning();
  ++safety_stops_;
  if (why)
    *why = "the committed flight passes within " + std::to_string(clearance) + " m of an occupied voxel or the map box at (" +
           std::to_string(at.x()) + ", " + std::to_string(at.y()) + ", " + std::to_string(at.z()) + ")";
  return true;
}

PlanningContext Mission::planningContext(const PlanningRequest& request, const Mapper& mapper) const {
  PlanningContext ctx;
  ctx.map = &mapper.map();
  ctx.distance_field = &mapper.distanceField();
  ctx.p_W = request.p_W;
  ctx.yaw_rad = request.yaw_rad;
  ctx.limits = config_.limits;
  ctx.collision_radius_m = config_.collision_radius_m + config_.planningMargin(mapper.map().resolution());
  ctx.vehicle_radius_m = config_.collision_radius_m;
  ctx.camera = config_.camera;
  ctx.seed = request.seed;
  ctx.budget = config_.planner_budget;
  ctx.flown_W = request.flown_W;
  ctx.in_flight = request.in_flight;
  ctx.handover_s = secondsBetween(request.t_ns, request.handover_t_ns);
  ctx.start = request.start;
  ctx.follower = config_.followerSettings();
  return ctx;
}

}  // namespace voxplore
