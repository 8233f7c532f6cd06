#include "voxplore/mission/flight_supervisor.hpp"

#include <algorithm>
#include <cmath>
#include <exception>
#include <sstream>

#include "voxplore/core/error.hpp"
#include "voxplore/core/validation.hpp"

namespace voxplore {

namespace {

constexpr double kReturnTimeout_s = 30.0;  ///< an unanswered return request counts as a failed attempt
constexpr double kReturnRetry_s = 1.0;     ///< between return attempts
constexpr double kAtStart_m = 0.2;         ///< closer to the start pose than this: land without a return path
constexpr std::size_t kArrivalWindow = 4096;  ///< stamps kept to measure the sensor rates


std::string fmt(double x, int precision = 2) {
  std::ostringstream os;
  os.precision(precision);
  os << std::fixed << x;
  return os.str();
}

std::string at(const Vec3& p) { return "(" + fmt(p.x()) + ", " + fmt(p.y()) + ", " + fmt(p.z()) + ")"; }

bool flying(FlightState s) {
  return s != FlightState::kPreflight && s != FlightState::kLanded && s != FlightState::kAborted;
}

int causeIndex(unsigned cause) {
  int i = 0;
  while ((cause >> i) != 1u) ++i;
  return i;
}

}  // namespace

void FlightSupervisorConfig::validate() const {
  exploration.validate();
  const char* c = "flight_supervisor";
  requireInRange(c, "takeoff_height_m", takeoff_height_m, 0.3, 20.0, "m");
  requireInRange(c, "look_height_m", look_height_m, 0.1, takeoff_height_m, "m");
  requireInRange(c, "land_speed_mps", land_speed_mps, 0.05, 1.0, "m/s");
  requireInRange(c, "odometry_timeout_s", odometry_timeout_s, 0.01, 5.0, "s");
  requireInRange(c, "odometry_jump_m", odometry_jump_m, 0.05, 10.0, "m");
  requireInRange(c, "odometry_land_s", odometry_land_s, 0.0, 60.0, "s");
  requireInRange(c, "depth_timeout_s", depth_timeout_s, 0.05, 10.0, "s");
  requireInRange(c, "depth_return_s", depth_return_s, 0.0, 600.0, "s");
  requireInRange(c, "link_timeout_s", link_timeout_s, 0.05, 10.0, "s");
  requireInRange(c, "time_budget_s", time_budget_s, 1.0, 86400.0, "s");
  requireInRange(c, "battery_return_fraction", battery_return_fraction, 0.0, 1.0, "");
  requireInRange(c, "battery_land_fraction", battery_land_fraction, 0.0, battery_return_fraction, "");
  requireInRange(c, "planner_hold_s", planner_hold_s, 0.0, 60.0, "s");
  requireInRange(c, "watchdog_land_s", watchdog_land_s, 0.0, 600.0, "s");
  requireInRange(c, "recover_s", recover_s, 0.0, 60.0, "s");
  requireInRange(c, "return_attempts", return_attempts, 1, 100, "");
  requireInRange(c, "landed_dwell_s", landed_dwell_s, 0.1, 60.0, "s");
  requireInRange(c, "min_odometry_rate_hz", min_odometry_rate_hz, 0.0, 1000.0, "Hz");
  requireInRange(c, "min_depth_rate_hz", min_depth_rate_hz, 0.0, 1000.0, "Hz");
  const Geofence fence(box_min_W, box_max_W, exploration.collision_radius_m);  // throws for a bad box
  if (fence.max_W().z() - fence.floor_z() < takeoff_height_m)
    throw InvalidArgument("flight_supervisor: the start pose takeoff_height_m = " + fmt(takeoff_height_m) +
                          " m above the box floor lies above the geofence (top " + fmt(fence.max_W().z()) + " m)");
}

const char* flightStateName(FlightState s) {
  switch (s) {
    case FlightState::kPreflight: return "preflight";
    case FlightState::kTakeoff: return "takeoff";
    case FlightState::kInitSpin: return "init-spin";
    case FlightState::kExplore: return "explore";
    case FlightState::kReturn: return "return";
    case FlightState::kLand: return "land";
    case FlightState::kHold: return "hold";
    case FlightState::kLanded: return "landed";
    case FlightState::kAborted: return "aborted";
  }
  return "";
}

const char* operatorCommandName(OperatorCommand c) {
  switch (c) {
    case OperatorCommand::kStart: return "start";
    case OperatorCommand::kPause: return "pause";
    case OperatorCommand::kResume: return "resume";
    case OperatorCommand::kReturn: return "return";
    case OperatorCommand::kLand: return "land";
    case OperatorCommand::kAbort: return "abort";
  }
  return "";
}

namespace {
const FlightSupervisorConfig& validated(const FlightSupervisorConfig& c) {
  c.validate();
  return c;
}
}  // namespace

FlightSupervisor::FlightSupervisor(const FlightSupervisorConfig& config)
    : config_(validated(config)),
      fence_(config.box_min_W, config.box_max_W, config.exploration.collision_radius_m),
      mission_(config.exploration) {
  reason_ = "waiting for the preflight checks";
}

// ---- inputs -----------------------------------------------------------------------------

void FlightSupervisor::onOdometry(TimeNs t_stamp, const Transform& T_WB_est) {
  if (!T_WB_est.matrix().allFinite()) return;  // not an estimate: the odometry goes stale
  if (have_odometry_ && t_stamp <= odometry_stamp_) return;  // older than what we have
  if (have_odometry_ && (T_WB_est.translation() - T_WB_.translation()).norm() > config_.odometry_jump_m)
    last_jump_ = t_stamp;
  T_WB_ = T_WB_est;
  odometry_stamp_ = t_stamp;
  have_odometry_ = true;
  odometry_arrivals_.push_back(t_stamp);
  while (odometry_arrivals_.size() > kArrivalWindow || odometry_arrivals_.front() < t_stamp - nanoseconds(1.0))
    odometry_arrivals_.pop_front();
}

void FlightSupervisor::onDepth(TimeNs t_stamp) {
  if (have_depth_ && t_stamp <= depth_stamp_) return;
  depth_stamp_ = t_stamp;
  have_depth_ = true;
  depth_arrivals_.push_back(t_stamp);
  while (depth_arrivals_.size() > kArrivalWindow || depth_arrivals_.front() < t_stamp - nanoseconds(1.0))
    depth_arrivals_.pop_front();
}

void FlightSupervisor::onVehicle(TimeNs t, const VehicleStatus& status) {
  vehicle_ = status;
  vehicle_t_ = t;
  have_vehicle_ = true;
}

void FlightSupervisor::onPlannerFault(TimeNs, const std::string& why) {
  planner_fault_ = true;
  planner_fault_why_ = why;
}

void FlightSupervisor::onWatchdog(TimeNs, const std::string& thread, bool stuck) {
  const auto it = std::find(stuck_threads_.begin(), stuck_threads_.end(), thread);
  if (stuck && it == stuck_threads_.end() && stuck_threads_.size() < 64) stuck_threads_.push_back(thread);
  if (!stuck && it != stuck_threads_.end()) stuck_threads_.erase(it);
}

bool FlightSupervisor::onPlan(const PlanResult& result, TimeNs t) {
  if (!mission_started_) return false;
  const bool taken = mission_.onPlan(result, t);
  // An answer that arrives while holding, returning or landing is not flown.
  if (taken && state_ != FlightState::kExplore) mission_.hold(t);
  return taken;
}

bool FlightSupervisor::onReturnPath(bool found, const std::vector<MinSnapTrajectory>& trajectories,
                                    const std::string& why, TimeNs t) {
  if (state_ != FlightState::kReturn || !return_pending_) return false;
  return_pending_ = false;
  if (!found) {
    ++return_attempts_;
    if (static_cast<int>(return_attempts_) >= config_.return_attempts) {
      beginLand(t, "no return path after " + std::to_string(return_attempts_) + " attempts (" + why + "): landing here");
    } else {
      return_due_ = true;
      return_retry_at_ = t + nanoseconds(kReturnRetry_s);
      reason_ = "return path not found (" + why + "): asking again";
    }
    return true;
  }
  trajectories_ = trajectories;
  trajectory_t0_ = t;
  return true;
}

PlanningContext FlightSupervisor::returnContext(const ReturnRequest& request, const Mapper& mapper) const {
  PlanningRequest r;
  r.p_W = request.p_W;
  r.yaw_rad = request.yaw_rad;
  r.flown_W = request.flown_W;
  return mission_.planningContext(r, mapper);
}

bool FlightSupervisor::stopIfUnsafe(TimeNs t, const OccupancyMap& map, std::string* why) {
  if (state_ != FlightState::kExplore || !mission_started_) return false;
  return mission_.stopIfUnsafe(t, map, T_WB_.translation(), why);
}

CommandAck FlightSupervisor::onCommand(TimeNs t, OperatorCommand command) {
  CommandAck ack;
  const auto reject = [&](const std::string& why) {
    ack.accepted = false;
    ack.result = why;
    return ack;
  };
  ack.accepted = true;
  switch (command) {
    case OperatorCommand::kStart: {
      if (state_ != FlightState::kPreflight) return reject(std::string("already started (") + stateName() + ")");
      const std::vector<std::string> problems = preflightProblems(t);
      if (!problems.empty()) {
        std::string all = "preflight checks fail: ";
        for (std::size_t i = 0; i < problems.size(); ++i) all += (i ? "; " : "") + problems[i];
        return reject(all);
      }
      start_requested_ = true;
      ack.result = vehicle_.armed ? "taking off" : "taking off once the vehicle is armed";
      return ack;
    }
    case OperatorCommand::kPause:
      if (!flying(state_)) return reject(std::string("nothing to pause (") + stateName() + ")");
      hold(t, kPauseCause, "operator pause");
      ack.result = "holding";
      return ack;
    case OperatorCommand::kResume:
      if (state_ != FlightState::kHold || !(hold_causes_ & kPauseCause)) return reject("not paused");
      hold_causes_ &= ~static_cast<unsigned>(kPauseCause);
      ack.result = hold_causes_ == 0 ? std::string("resuming ") + flightStateName(resume_state_)
                                     : "pause cleared; still holding for another cause (" + reason_ + ")";
      return ack;
    case OperatorCommand::kReturn:
      if (!flying(state_)) return reject(std::string("not flying (") + stateName() + ")");
      if (state_ == FlightState::kLand) return reject("landing");
      if (!odometryFresh(t)) return reject("the odometry is stale or jumping: cannot return");
      if (state_ != FlightState::kReturn) beginReturn(t, "operator return");
      ack.result = "returning";
      return ack;
    case OperatorCommand::kLand:
      if (!flying(state_)) return reject(std::string("not flying (") + stateName() + ")");
      if (state_ != FlightState::kLand) beginLand(t, "operator land");
      ack.result = "landing";
      return ack;
    case OperatorCommand::kAbort:
      if (state_ == FlightState::kAborted || state_ == FlightState::kLanded)
        return reject(std::string("already ") + stateName());
      enter(t, FlightState::kAborted, "operator abort: commanding nothing");
      ack.result = "aborted: commanding nothing";
      return ack;
  }
  return reject("unknown command");
}

// ---- checks -----------------------------------------------------------------------------

bool FlightSupervisor::odometryFresh(TimeNs t) const {
  if (!have_odometry_ || secondsBetween(odometry_stamp_, t) > config_.odometry_timeout_s) return false;
  return last_jump_ < 0 || secondsBetween(last_jump_, t) >= config_.recover_s;
}

bool FlightSupervisor::depthFresh(TimeNs t) const {
  return have_depth_ && secondsBetween(depth_stamp_, t) <= config_.depth_timeout_s;
}

bool FlightSupervisor::linkAlive(TimeNs t) const {
  return have_vehicle_ && vehicle_.link_ok && secondsBetween(vehicle_t_, t) <= config_.link_timeout_s;
}

std::vector<std::string> FlightSupervisor::preflightProblems(TimeNs t) const {
  std::vector<std::string> p;
  if (!have_vehicle_) p.push_back("no state from the flight controller yet");
  else if (!linkAlive(t)) p.push_back("the flight-controller link is down or silent for " + fmt(secondsBetween(vehicle_t_, t)) + " s");
  const auto rate = [t](const std::deque<TimeNs>& a) {
    return static_cast<double>(std::count_if(a.begin(), a.end(), [t](TimeNs s) { return s > t - nanoseconds(1.0) && s <= t; }));
  };
  if (!odometryFresh(t)) p.push_back(have_odometry_ ? "the odometry is stale or jumping" : "no odometry yet");
  else if (rate(odometry_arrivals_) < config_.min_odometry_rate_hz)
    p.push_back("odometry at " + fmt(rate(odometry_arrivals_), 0) + " Hz, at least " + fmt(config_.min_odometry_rate_hz, 0) + " Hz needed");
  if (!depthFresh(t)) p.push_back(have_depth_ ? "the depth is stale" : "no depth frame yet");
  else if (rate(depth_arrivals_) < config_.min_depth_rate_hz)
    p.push_back("depth at " + fmt(rate(depth_arrivals_), 0) + " Hz, at least " + fmt(config_.min_depth_rate_hz, 0) + " Hz needed");
  if (have_odometry_) {
    const Vec3 p_W = T_WB_.translation();
    if (!fence_.containsNearGround(p_W))
      p.push_back("the vehicle at " + at(p_W) + " is outside the geofence " + at(fence_.min_W()) + " .. " + at(fence_.max_W()));
    else if (!fence_.contains(p_W + Vec3(0, 0, config_.takeoff_height_m)))
      p.push_back("the start pose " + fmt(config_.takeoff_height_m) + " m above the vehicle is outside the geofence");
  }
  return p;
}

double FlightSupervisor::timeLeft_s(TimeNs t) const {
  if (takeoff_t_ < 0) return config_.time_budget_s;
  return config_.time_budget_s - secondsBetween(takeoff_t_, t);
}

// ---- transitions ------------------------------------------------------------------------

void FlightSupervisor::enter(TimeNs t, FlightState to, const std::string& reason) {
  reason_ = reason;
  if (to == state_) return;
  transitions_.push_back(FlightTransition{t, state_, to, reason});
  ++transition_count_;
  if (transitions_.size() > 64 + 4096) transitions_.erase(transitions_.begin() + 64);
  state_ = to;
}

void FlightSupervisor::hold(TimeNs t, unsigned cause, const std::string& reason) {
  const int i = causeIndex(cause);
  if (!(hold_causes_ & cause)) cause_since_[i] = t;
  hold_causes_ |= cause;
  if (state_ == FlightState::kHold) {
    reason_ = reason;
    return;
  }
  resume_state_ = state_;
  if (mission_started_) mission_.hold(t);
  trajectories_.clear();
  return_pending_ = false;
  return_due_ = false;
  hover_ = FlatReference::hover(last_reference_.p_W, last_reference_.yaw_rad);
  clear_since_ = -1;
  enter(t, FlightState::kHold, reason);
}

void FlightSupervisor::resume(TimeNs t, const std::string& reason) {
  const Vec3 p = last_reference_.p_W;
  const double yaw = last_reference_.yaw_rad;
  switch (resume_state_) {
    case FlightState::kTakeoff:
    case FlightState::kInitSpin:
      if (mission_started_) {
        mission_.start(t, p, start_W_, yaw);  // looks around again if not at the start pose
      } else {
        const Vec3 low = ground_W_ + Vec3(0, 0, config_.look_height_m);
        try {
          trajectories_ = {MinSnapTrajectory::plan({p, low}, {yaw, yaw}, config_.exploration.limits)};
          trajectory_t0_ = t;
        } catch (const std::exception&) {
          trajectories_.clear();
        }
        hover_ = FlatReference::hover(low, yaw);
      }
      break;
    case FlightState::kReturn:
      return_due_ = true;
      return_retry_at_ = t;
      break;
    case FlightState::kLand:
      land_t0_ = t;
      land_from_ = FlatReference::hover(p, yaw);
      still_since_ = -1;
      break;
    default: break;  // EXPLORE: the Mission plans again from where it holds
  }
  enter(t, resume_state_, reason);
}

void FlightSupervisor::beginTakeoff(TimeNs t) {
  ground_W_ = T_WB_.translation();
  start_yaw_rad_ = yawOf(T_WB_.linear());
  start_W_ = ground_W_ + Vec3(0, 0, config_.takeoff_height_m);
  const Vec3 low = ground_W_ + Vec3(0, 0, config_.look_height_m);
  try {
    trajectories_ = {MinSnapTrajectory::plan({ground_W_, low}, {start_yaw_rad_, start_yaw_rad_}, config_.exploration.limits)};
  } catch (const std::exception& e) {
    reason_ = std::string("take-off trajectory failed: ") + e.what();
    return;
  }
  trajectory_t0_ = t;
  takeoff_t_ = t;
  hover_ = FlatReference::hover(low, start_yaw_rad_);
  last_reference_ = FlatReference::hover(ground_W_, start_yaw_rad_);
  mission_started_ = false;
  enter(t, FlightState::kTakeoff, start_requested_ ? "operator start" : "auto start");
}

void FlightSupervisor::beginReturn(TimeNs t, const std::string& reason) {
  if (mission_started_) mission_.hold(t);
  hold_causes_ = 0;
  trajectories_.clear();
  hover_ = FlatReference::hover(last_reference_.p_W, last_reference_.yaw_rad);
  return_pending_ = false;
  return_attempts_ = 0;
  return_due_ = (last_reference_.p_W - start_W_).norm() > kAtStart_m;
  return_retry_at_ = t;
  enter(t, FlightState::kReturn, reason);
}

void FlightSupervisor::beginLand(TimeNs t, const std::string& reason) {
  if (mission_started_) mission_.hold(t);
  hold_causes_ = 0;
  trajectories_.clear();
  return_pending_ = false;
  return_due_ = false;
  land_t0_ = t;
  land_from_ = FlatReference::hover(last_reference_.p_W, last_reference_.yaw_rad);
  still_since_ = -1;
  enter(t, FlightState::kLand, reason);
}

bool FlightSupervisor::checkFailsafes(TimeNs t) {
  if (!flying(state_)) return false;
  if (!linkAlive(t)) {
    enter(t, FlightState::kAborted,
          have_vehicle_ && !vehicle_.link_ok ? "flight-controller link lost: commanding nothing"
                                             : "no state from the flight controller for " +
                                                   fmt(secondsBetween(vehicle_t_, t)) + " s: commanding nothing");
    return true;
  }
  if (!vehicle_.armed) {
    if (state_ == FlightState::kLand) enter(t, FlightState::kLanded, "disarmed by the flight controller while landing");
    else enter(t, FlightState::kAborted, "the flight controller disarmed the vehicle: commanding nothing");
    return true;
  }
  if (!vehicle_.in_control) {
    enter(t, FlightState::kAborted,
          "the flight controller left companion control" + (vehicle_.mode.empty() ? std::string() : " for " + vehicle_.mode) +
              " (the pilot or its failsafe took over): commanding nothing");
    return true;
  }
  const bool battery_known = vehicle_.battery_fraction >= 0.0;
  if (battery_known && vehicle_.battery_fraction < config_.battery_land_fraction && state_ != FlightState::kLand) {
    beginLand(t, "battery at " + fmt(100 * vehicle_.battery_fraction, 0) + " %, below " +
                     fmt(100 * config_.battery_land_fraction, 0) + " %: landing here");
    return true;
  }
  if (state_ == FlightState::kLand) return false;  // landing goes on whatever else happens

  // Odometry: HOLD, then LAND.
  if (!odometryFresh(t)) {
    const std::string why = !have_odometry_ ? "no odometry"
                            : secondsBetween(odometry_stamp_, t) > config_.odometry_timeout_s
                                ? "odometry stale for " + fmt(secondsBetween(odometry_stamp_, t)) + " s"
                                : "odometry jumped more than " + fmt(config_.odometry_jump_m) + " m between two samples";
    if (state_ != FlightState::kHold || !(hold_causes_ & kOdometryCause)) {
      hold(t, kOdometryCause, why + ": holding");
      return true;
    }
    if (secondsBetween(cause_since_[causeIndex(kOdometryCause)], t) >= config_.odometry_land_s) {
      beginLand(t, why + " for over " + fmt(config_.odometry_land_s, 1) + " s: landing");
      return true;
    }
  }
  // Depth: HOLD while taking off or exploring, then RETURN.
  const FlightState doing = state_ == FlightState::kHold ? resume_state_ : state_;
  const bool needs_depth = doing == FlightState::kTakeoff || doing == FlightState::kInitSpin || doing == FlightState::kExplore;
  if (needs_depth && !depthFresh(t)) {
    const std::string why = have_depth_ ? "depth stale for " + fmt(secondsBetween(depth_stamp_, t)) + " s" : "no depth";
    if (state_ != FlightState::kHold || !(hold_causes_ & kDepthCause)) {
      hold(t, kDepthCause, why + ": holding");
      return true;
    }
    if (secondsBetween(cause_since_[causeIndex(kDepthCause)], t) >= config_.depth_return_s && odometryFresh(t)) {
      beginReturn(t, why + " for over " + fmt(config_.depth_return_s, 1) + " s: returning through the known map");
      return true;
    }
  }
  // A stuck thread: HOLD, then LAND.
  if (!stuck_threads_.empty()) {
    const std::string why = "thread '" + stuck_threads_.front() + "' is stuck";
    if (state_ != FlightState::kHold || !(hold_causes_ & kWatchdogCause)) {
      hold(t, kWatchdogCause, why + ": holding");
      return true;
    }
    if (secondsBetween(cause_since_[causeIndex(kWatchdogCause)], t) >= config_.watchdog_land_s) {
      beginLand(t, why + " for over " + fmt(config_.watchdog_land_s, 1) + " s: landing");
      return true;
    }
  }
  // The planner: HOLD, then RETURN.
  if (planner_fault_) {
    planner_fault_ = false;
    if (doing == FlightState::kExplore) {
      hold(t, kPlannerCause, "planner fault (" + planner_fault_why_ + "): holding, then returning");
      return true;
    }
  }
  if (state_ == FlightState::kHold && (hold_causes_ & kPlannerCause) && !(hold_causes_ & kOdometryCause) &&
      secondsBetween(cause_since_[causeIndex(kPlannerCause)], t) >= config_.planner_hold_s) {
    beginReturn(t, "after the planner failure: returning");
    return true;
  }
  // Budgets: RETURN.
  const bool can_return = state_ != FlightState::kReturn && !(state_ == FlightState::kHold && (hold_causes_ & kOdometryCause));
  if (can_return && timeLeft_s(t) <= 0.0) {
    beginReturn(t, "time budget of " + fmt(config_.time_budget_s, 0) + " s spent: returning");
    return true;
  }
  if (can_return && battery_known && vehicle_.battery_fraction < config_.battery_return_fraction) {
    beginReturn(t, "battery at " + fmt(100 * vehicle_.battery_fraction, 0) + " %, below " +
                       fmt(100 * config_.battery_return_fraction, 0) + " %: returning");
    return true;
  }
  return false;
}

// ---- the tick ---------------------------------------------------------------------------

FlatReference FlightSupervisor::trajectoryReference(TimeNs t) {
  while (!trajectories_.empty() && secondsBetween(trajectory_t0_, t) >= trajectories_.front().duration()) {
    const MinSnapTrajectory& tr = trajectories_.front();
    const TrajectoryPoint end = tr.sample(tr.duration());
    hover_ = FlatReference::hover(end.p, end.yaw);
    trajectory_t0_ += nanoseconds(tr.duration());
    trajectories_.erase(trajectories_.begin());
  }
  if (trajectories_.empty()) return hover_;
  return flatOf(trajectories_.front().sample(secondsBetween(trajectory_t0_, t)));
}

bool FlightSupervisor::landDetected(TimeNs t) {
  if (have_vehicle_ && vehicle_.landed) return true;
  const double tau = std::max(0.0, secondsBetween(land_t0_, t));
  const double ramp_s = std::max(0.0, land_from_.p_W.z() - fence_.floor_z()) / config_.land_speed_mps;
  const bool ramp_done = tau >= ramp_s;
  if (!odometryFresh(t)) return tau >= ramp_s + config_.landed_dwell_s + 2.0;  // blind: the ramp and a margin
  const double z = T_WB_.translation().z();
  if (still_since_ < 0 || std::abs(z - still_z_) > 0.02) {
    still_since_ = t;
    still_z_ = z;
    return false;
  }
  const double z_ref = std::max(land_from_.p_W.z() - config_.land_speed_mps * tau, fence_.floor_z());
  const bool resting = ramp_done || z_ref < z - 0.1;  // the reference is below: something holds it up
  return resting && secondsBetween(still_since_, t) >= config_.landed_dwell_s;
}

FlightOutput FlightSupervisor::update(TimeNs t) {
  FlightOutput out;
  checkFailsafes(t);
  // The flight's track (bounded: past 65536 points every other one is kept).
  if (flying(state_) && have_odometry_) {
    const Vec3 p = T_WB_.translation();
    if (track_W_.empty() || (p - track_W_.back()).norm() >= 0.1) {
      if (track_W_.size() >= (1u << 16)) {
        for (std::size_t i = 0; 2 * i < track_W_.size(); ++i) track_W_[i] = track_W_[2 * i];
        track_W_.resize((track_W_.size() + 1) / 2);
      }
      track_W_.push_back(p);
    }
  }
  FlatReference ref = last_reference_;
  bool near_ground = false;
  switch (state_) {
    case FlightState::kPreflight: {
      if ((start_requested_ || config_.auto_start) && vehicle_.armed && vehicle_.in_control && preflightProblems(t).empty()) {
        beginTakeoff(t);
        if (state_ == FlightState::kTakeoff) {
          ref = trajectoryReference(t);
          near_ground = true;
          break;
        }
      }
      out.command = have_odometry_;
      out.arm = (start_requested_ || config_.auto_start) && preflightProblems(t).empty();
      ref = FlatReference::hover(T_WB_.translation(), yawOf(T_WB_.linear()));
      near_ground = true;
      break;
    }
    case FlightState::kTakeoff:
    case FlightState::kInitSpin:
    case FlightState::kExplore: {
      if (!mission_started_) {
        ref = trajectoryReference(t);
        near_ground = true;
        if (!trajectories_.empty()) break;
        mission_.start(t, hover_.p_W, start_W_, start_yaw_rad_);
        mission_started_ = true;
      }
      const MissionOutput mo = mission_.update(t, T_WB_);
      ref = mo.reference;
      out.planning = mo.planning;
      const MissionPhase ph = mission_.phase();
      if (ph == MissionPhase::kLookAround || ph == MissionPhase::kTakeoff) enter(t, FlightState::kTakeoff, "climbing to the start pose");
      else if (ph == MissionPhase::kSpin) enter(t, FlightState::kInitSpin, "turning once at the start pose");
      else if (ph == MissionPhase::kExplore || ph == MissionPhase::kPlanning) {
        if (state_ != FlightState::kExplore) enter(t, FlightState::kExplore, "exploring");
      } else if (ph == MissionPhase::kFinalHover || (ph == MissionPhase::kDone && mission_.endReason() == "exploration complete")) {
        out.planning.reset();
        last_reference_ = ref;
        beginReturn(t, "exploration complete: returning");
      } else if (ph == MissionPhase::kDone) {
        out.planning.reset();
        last_reference_ = ref;
        hold(t, kPlannerCause, "the exploration ended (" + mission_.endReason() + "): holding, then returning");
      }
      break;
    }
    case FlightState::kReturn: {
      if (return_pending_ && secondsBetween(return_retry_at_, t) > kReturnTimeout_s) {
        return_pending_ = false;
        ++return_attempts_;
        if (static_cast<int>(return_attempts_) >= config_.return_attempts) {
          beginLand(t, "return path not answered " + std::to_string(return_attempts_) + " times: landing here");
          ref = last_reference_;
          near_ground = true;
          break;
        }
        return_due_ = true;
      }
      if (return_due_ && t >= return_retry_at_ && have_odometry_) {
        ReturnRequest req;
        req.attempt = return_attempts_;
        req.t_ns = t;
        req.p_W = last_reference_.p_W;
        req.yaw_rad = last_reference_.yaw_rad;
        req.to_W = start_W_;
        req.flown_W = track_W_;
        out.return_path = req;
        return_due_ = false;
        return_pending_ = true;
        return_retry_at_ = t;
      }
      ref = trajectoryReference(t);
      if (!return_due_ && !return_pending_ && trajectories_.empty()) {
        last_reference_ = ref;
        beginLand(t, "back at the start: landing");
      }
      break;
    }
    case FlightState::kLand: {
      near_ground = true;
      const double tau = std::max(0.0, secondsBetween(land_t0_, t));
      ref = land_from_;
      const double z = land_from_.p_W.z() - config_.land_speed_mps * tau;
      if (z > fence_.floor_z()) {
        ref.p_W.z() = z;
        ref.v_W.z() = -config_.land_speed_mps;
      } else {
        ref.p_W.z() = fence_.floor_z();
      }
      if (landDetected(t)) enter(t, FlightState::kLanded, "landed");
      break;
    }
    case FlightState::kHold: {
      ref = hover_;
      // Causes clear after recover_s of good health (pause: by RESUME; planner: never).
      const auto clearIf = [&](unsigned cause, bool good) {
        if (!(hold_causes_ & cause)) return;
        if (!good) {
          clear_since_ = -1;
          return;
        }
        if (clear_since_ < 0) clear_since_ = t;
        if (secondsBetween(clear_since_, t) >= config_.recover_s) hold_causes_ &= ~cause;
      };
      const unsigned before = hold_causes_;
      clearIf(kOdometryCause, odometryFresh(t));
      clearIf(kDepthCause, depthFresh(t));
      clearIf(kWatchdogCause, stuck_threads_.empty());
      if (hold_causes_ != before) clear_since_ = -1;
      if (hold_causes_ == 0) resume(t, "the hold's causes cleared: resuming");
      break;
    }
    case FlightState::kLanded:
    case FlightState::kAborted: break;
  }
  if (state_ == FlightState::kLanded || state_ == FlightState::kAborted) {
    out.command = false;
    out.disarm = state_ == FlightState::kLanded;
    out.planning.reset();
    out.return_path.reset();
    return out;
  }
  if (state_ != FlightState::kPreflight) out.command = true;
  if (fence_.clamp(&ref, last_reference_, near_ground)) ++geofence_clamps_;
  out.reference = ref;
  last_reference_ = ref;
  return out;
}

}  // namespace voxplore
