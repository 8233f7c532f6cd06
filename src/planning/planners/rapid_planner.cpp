#include "voxplore/planning/planners/rapid_planner.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "voxplore/core/error.hpp"
#include "voxplore/core/math.hpp"
#include "voxplore/core/validation.hpp"
#include "voxplore/core/voxel_ray_walk.hpp"

namespace voxplore {

namespace {

constexpr const char* kWho = "rapid planner";

}  // namespace

RapidPlannerConfig RapidPlannerConfig::fromParams(const PlannerParams& params) {
  RapidPlannerConfig c;
  PlannerParams classic;
  for (const auto& kv : params) {
    // (Named, not structured bindings: a lambda cannot capture those in C++17.)
    const std::string& key = kv.first;
    const std::string& value = kv.second;
    auto num = [&] { return parseSettingNumber(kWho, key, value); };
    if (key == "replan_period_s") c.replan_period_s = num();
    else if (key == "reaction_s") c.reaction_s = num();
    else if (key == "stop_margin_m") c.stop_margin_m = num();
    else if (key == "valid_s") c.valid_s = num();
    else if (key == "min_speed_mps") c.min_speed_mps = num();
    else if (key == "frontier_range_m") c.frontier_range_m = num();
    else if (key == "max_choices") c.max_choices = parseSettingCount(kWho, key, value);
    else if (key == "occlusion_by_unknown") c.occlusion_by_unknown = parseSettingSwitch(kWho, key, value);
    else classic[key] = value;
  }
  try {
    c.classic = ClassicPlannerConfig::fromParams(classic);
  } catch (const InvalidArgument& e) {
    throw InvalidArgument(std::string(kWho) + " (replan_period_s, reaction_s, stop_margin_m, valid_s, min_speed_mps, "
                                              "frontier_range_m, max_choices, occlusion_by_unknown, or its Classic fallback's): " + e.what());
  }
  c.validate();
  return c;
}

void RapidPlannerConfig::validate() const {
  classic.validate();
  requireInRange(kWho, "replan_period_s", replan_period_s, 1e-3, 10.0, "s");
  requireInRange(kWho, "reaction_s", reaction_s, 0.0, 10.0, "s");
  requireInRange(kWho, "stop_margin_m", stop_margin_m, 0.0, 5.0, "m");
  requireInRange(kWho, "valid_s", valid_s, 1e-3, 60.0, "s");
  requireInRange(kWho, "min_speed_mps", min_speed_mps, 0.0, 10.0, "m/s");
  requireInRange(kWho, "frontier_range_m", frontier_range_m, 0.0, 100.0, "m (0 = the camera's d_max)");
  requireInRange(kWho, "max_choices", static_cast<double>(max_choices), 1.0, 10000.0, "");
}

RapidPlanner::RapidPlanner(const RapidPlannerConfig& config) : config_(config), classic_(config.classic) { config_.validate(); }

std::vector<RapidCandidate> RapidPlanner::candidates(const PlanningContext& ctx, const TrajectoryPoint& start,
                                                     std::size_t max_count) {
  const Vec3& p_W = start.p;
  const Vec3& v_W = start.v;
  const double yaw_rad = start.yaw;
  const OccupancyMap& map = *ctx.map;
  const DistanceField& field = *ctx.distance_field;
  if (!camera_ || !camera_config_.sameGeometry(ctx.camera)) {
    camera_ = std::make_unique<PinholeCamera>(ctx.camera);
    camera_config_ = ctx.camera;
  }
  const PinholeCamera& cam = *camera_;
  counts_ = ViewCounts{};
  const Transform T_WC = bodyPose(p_W, yaw_rad) * cam.T_BC();
  const Transform T_CW = T_WC.inverse();
  const Vec3 c_W = T_WC.translation();
  const double range = config_.frontier_range_m > 0.0 ? config_.frontier_range_m : cam.dMax();
  const double r = map.resolution();
  const double a_max = ctx.limits.a_max, v_max = ctx.limits.v_max;
  const double clearance = ctx.collision_radius_m;
  // Known free, with the clearance from obstacles, unknown space and the map box's faces
  // (a floor on the box's bottom face may have no voxel of its own in the map).
  auto clearAt = [&](const Vec3& q) {
    const Index3 v = map.voxelAt(q);
    return map.contains(v) && map.state(v) == VoxelState::kFree && field.distanceAt(map, q) >= clearance &&
           map.boxClearance(q) >= clearance;
  };
  // The way the mission's follower would fly a candidate: from the hand-over state towards
  // v_to, held for the reaction time, then braked to rest; every point of it, sampled every
  // quarter voxel of motion at most, keeps the clearance in known free space.
  auto predictedPathClear = [&](const Vec3& v_to) {
    VelocityReference ref;
    ref.v_W = v_to;
    ref.yaw_rad = yaw_rad;
    ref.valid_s = std::max(config_.reaction_s, 1e-3);
    VelocityFollower f(ctx.follower, 0, start, ref);
    const TimeNs step = nanoseconds(std::clamp(0.25 * r / std::max(v_max, 1e-3), 1e-3, 0.05));
    for (TimeNs t = step; t < nanoseconds(30.0); t += step) {
      f.advance(t);
      const TrajectoryPoint q = f.at(t);
      if ((q.p - p_W).norm() > r && !clearAt(q.p)) return false;
      if (f.stoppedAt(t)) return true;
    }
    return true;
  };
  // Free length along a line from p_W: where the line leaves known free space with the
  // collision radius (the field counts unknown voxels as obstacles), at most `upto`; the
  // vehicle's own voxel may be unseen.
  auto freeLength = [&](const Vec3& dir, double upto) {
    const double step = 0.5 * r;
    double s = 0.0;
    for (; s <= upto; s += step) {
      const Vec3 q = p_W + s * dir;
      if (!map.contains(map.voxelAt(q))) break;
      if (s > r && !clearAt(q)) break;
    }
    return std::min(s, upto);
  };
  std::vector<RapidCandidate> out;
  const Vec3 q0 = (c_W - map.origin_W()) / r;
  const Vec3 v_ref = v_W.norm() > 0.1 ? v_W : Vec3(v_max * std::cos(yaw_rad), v_max * std::sin(yaw_rad), 0.0);
  for (std::size_t b = 0; b < map.numBlocks(); ++b) {
    if (map.blockFrontierCount(b) == 0) continue;
    const IndexBox box = map.blockBox(b);
    const Vec3 lo = map.origin_W() + box.min.cast<double>() * r, hi = map.origin_W() + box.max.cast<double>() * r;
    if ((c_W.cwiseMax(lo).cwiseMin(hi) - c_W).norm() > range + 2.0 * r) continue;
    for (int z = box.min.z(); z < box.max.z(); ++z)
      for (int y = box.min.y(); y < box.max.y(); ++y)
        for (int x = box.min.x(); x < box.max.x(); ++x) {
          const Index3 f(x, y, z);
          if (!map.isFrontier(f)) continue;
          const std::size_t fl = map.linearIndex(f);
          const auto chosen = choices_.find(fl);
          if (chosen != choices_.end() && chosen->second >= config_.max_choices) continue;
          const Vec3 f_W = map.voxelCenter_W(f);
          const Vec3 f_C = T_CW * f_W;
          // In the field of view and the range (thesis eq. 3.1's frustum).
          // (A voxel's width beyond the range: the frontier a range-limited frame leaves.)
          if (!(f_C.z() > cam.dMin() && f_C.z() < range + 1.75 * r)) continue;
          const double xn = f_C.x() / f_C.z(), yn = f_C.y() / f_C.z();
          if (xn < cam.rayXMin() || xn > cam.rayXMax() || yn < cam.rayYMin() || yn > cam.rayYMax()) continue;
          ++counts_.in_frustum;
          // Not occluded: the ray from the camera crosses no occupied voxel before it
          // (occlusion_by_unknown: nor an unknown one).
          const Vec3 q1 = f.cast<double>() + Vec3::Constant(0.5);
          const bool visible = walkSegmentVoxels(q0, q1, SupercoverTies{1e-9}, [&](const Index3& v, double) {
            if (v == f) return true;
            if (!map.contains(v)) return false;
            const VoxelState st = map.state(v);
            return st == VoxelState::kFree || (st == VoxelState::kUnknown && !config_.occlusion_by_unknown);
          });
          if (!visible) continue;
          ++counts_.visible;
          const Vec3 to = f_W - p_W;
          const double dist = to.norm();
          if (dist < 1e-6) continue;
          const Vec3 dir = to / dist;
          RapidCandidate c;
          c.voxel = fl;
          c.free_length_m = freeLength(dir, dist);
          // Full speed at the sensor range, slower nearer; stoppable within the free length.
          const double want = v_max * std::min(1.0, dist / cam.dMax());
          const double L = std::max(0.0, c.free_length_m - config_.stop_margin_m);
          const double T = config_.reaction_s;
          const double stoppable = a_max * (-T + std::sqrt(T * T + 2.0 * L / a_max));
          c.speed_mps = std::min(want, stoppable);
          if (c.speed_mps < config_.min_speed_mps || c.speed_mps <= 0.0) {
            ++counts_.too_slow;
            continue;
          }
          c.v_W = c.speed_mps * dir;
          // The choice (Cieslewski et al. 2017): the least change from the current velocity
          // to full speed towards the frontier; at rest, from full speed along the heading.
          c.cost = (v_max * dir - v_ref).norm();
          out.push_back(c);
        }
  }
  std::sort(out.begin(), out.end(), [](const RapidCandidate& a, const RapidCandidate& b) {
    return a.cost < b.cost || (a.cost == b.cost && a.voxel < b.voxel);
  });
  // Best first, the way there checked (the costliest test, so only as far as needed).
  std::vector<RapidCandidate> flyable;
  for (const RapidCandidate& c : out) {
    if (flyable.size() >= max_count) break;
    if (predictedPathClear(c.v_W)) flyable.push_back(c);
    else ++counts_.too_slow;
  }
  return flyable;
}

PlanResult RapidPlanner::plan(const PlanningContext& ctx) {
  ctx.validate();
  const OccupancyMap& map = *ctx.map;
  // From the hand-over state: where the new reference will start.
  TrajectoryPoint start;
  if (ctx.in_flight) {
    start = ctx.start;
  } else {
    start.p = ctx.p_W;
    start.yaw = ctx.yaw_rad;
  }
  const Vec3 p0 = start.p;
  const Vec3 v0 = start.v;
  const double yaw0 = start.yaw;
  // Choices lapse with their frontiers.
  for (auto it = choices_.begin(); it != choices_.end();) {
    if (it->first >= map.numVoxels() || !map.isFrontier(map.indexOf(it->first))) it = choices_.erase(it);
    else ++it;
  }
  PlanResult result;
  const std::vector<RapidCandidate> found = candidates(ctx, start, 1);
  result.goals_considered = counts_.visible;
  if (!found.empty()) {
    const RapidCandidate& best = found.front();
    ++choices_[best.voxel];
    VelocityReference vr;
    vr.v_W = best.v_W;
    vr.yaw_rad = std::hypot(best.v_W.x(), best.v_W.y()) > 0.2 * best.speed_mps ? std::atan2(best.v_W.y(), best.v_W.x()) : yaw0;
    vr.valid_s = config_.valid_s;
    result.status = PlanResult::Status::kPlanned;
    result.velocity = vr;
    result.replan_period_s = config_.replan_period_s;
    result.path_W = {p0, map.voxelCenter_W(map.indexOf(best.voxel))};
    result.yaw_rad = {yaw0, vr.yaw_rad};
    GoalEvaluation ev;
    ev.goal_W = result.path_W.back();
    ev.path_found = true;
    ev.exact = true;
    ev.view_W = p0;
    result.evaluations.push_back(ev);
    std::ostringstream os;
    os << "frontier in view " << (ev.goal_W - p0).norm() << " m away, of " << counts_.visible << " not occluded: " << best.speed_mps
       << " m/s (free " << best.free_length_m << " m), velocity change " << best.cost << " m/s";
    result.reason = os.str();
    flying_fallback_ = false;
    return result;
  }
  const std::string seen = " (" + std::to_string(counts_.in_frustum) + " frontier voxels in the frustum, " +
                           std::to_string(counts_.visible) + " not occluded, " + std::to_string(counts_.too_slow) +
                           " of them too near an obstacle or unknown space to fly at)";
  // None in view. Flying Classic's path: go on (and keep looking). Moving otherwise: brake,
  // then, at rest, fall back to Classic.
  if (ctx.in_flight && flying_fallback_) {
    result.status = PlanResult::Status::kContinue;
    result.replan_period_s = config_.replan_period_s;
    result.reason = "no frontier to fly at in view" + seen + ": flying on to the nearest cluster";
    return result;
  }
  if (ctx.in_flight && (v0.norm() > 1e-3 || ctx.start.a.norm() > 1e-2)) {
    VelocityReference stop;
    stop.v_W = Vec3::Zero();
    stop.yaw_rad = yaw0;
    stop.valid_s = 1e-3;
    result.status = PlanResult::Status::kPlanned;
    result.velocity = stop;
    result.reason = "no frontier to fly at in view" + seen + ": braking, then the nearest cluster";
    return result;
  }
  // At rest: Classic from here (its completion is Rapid's: nothing in view, nothing reachable).
  PlanResult flown = classic_.plan(ctx);
  if (flown.status == PlanResult::Status::kExplorationComplete) flown.reason = "no frontier in view and " + flown.reason;
  if (flown.status == PlanResult::Status::kPlanned) {
    flown.replan_period_s = config_.replan_period_s;
    flown.reason = "no frontier to fly at in view" + seen + ": Classic, " + flown.reason;
    flying_fallback_ = true;
  }
  return flown;
}

}  // namespace voxplore
