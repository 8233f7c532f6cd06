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

Mission::Mission(const MissionConfig& config) : config_(validated(config)) {}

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

FlatReference Mission::reference(TimeNs t) const {
  if (!trajectory_) return hold_;
  return flatOf(trajectory_->sample(secondsBetween(trajectory_t0_, t)));
}

FlatReference Mission::previewAt(TimeNs t) const {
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
  if (!trajectory_) return false;
  const FlatReference now = reference(t);
  hold_ = FlatReference::hover(now.p_W, now.yaw_rad);
  trajectory_.reset();
  queued_.clear();
  ++holds_;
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
  if (trajectory_) {
    if (secondsBetween(trajectory_t0_, t) < trajectory_->duration()) {
      out.reference = reference(t);
      return out;
    }
    const TrajectoryPoint end = trajectory_->sample(trajectory_->duration());
    hold_ = FlatReference::hover(end.p, end.yaw);
    trajectory_.reset();
    if (!queued_.empty()) {
      startTrajectory(std::move(queued_.front()), t);
      queued_.erase(queued_.begin());
      out.reference = reference(t);
      return out;
    }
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
      PlanningRequest req;
      req.iteration = iterations_;
      req.t_ns = t;
      req.p_W = p_W;
      req.yaw_rad = yaw;
      req.seed = subSeed(config_.seed, 1000 + iterations_);
      req.flown_W = std::move(flown_W_);
      flown_W_.assign(1, p_W);  // the next track starts where this one ends
      ++iterations_;
      phase_ = MissionPhase::kPlanning;
      out.planning = req;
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
  if (phase_ != MissionPhase::kPlanning) return false;
  phase_ = MissionPhase::kExplore;
  if (result.status == PlanResult::Status::kPlanned && !result.trajectory.empty()) {
    failures_ = 0;
    startTrajectory(result.trajectory.front(), t);
    queued_.assign(result.trajectory.begin() + 1, result.trajectory.end());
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
  if (phase_ != MissionPhase::kExplore || !trajectory_ || !p_est_W.allFinite()) return false;
  const double clearance = config_.collision_radius_m + config_.tracking_margin_m;
  const double r = map.resolution();
  const int reach = static_cast<int>(std::ceil(clearance / r)) + 1;
  auto tooClose = [&](const Vec3& p) {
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
  ++safety_stops_;
  if (why)
    *why = "the committed flight passes within " + std::to_string(clearance) + " m of an occupied voxel at (" +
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
  ctx.camera = config_.camera;
  ctx.seed = request.seed;
  ctx.budget = config_.planner_budget;
  ctx.flown_W = request.flown_W;
  return ctx;
}

}  // namespace voxplore
