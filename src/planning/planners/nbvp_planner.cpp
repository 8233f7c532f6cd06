#include "voxplore/planning/planners/nbvp_planner.hpp"

#include <cmath>
#include <sstream>

#include "voxplore/core/error.hpp"
#include "voxplore/core/math.hpp"
#include "voxplore/core/random.hpp"
#include "voxplore/core/validation.hpp"
#include "voxplore/planning/path_to_trajectory.hpp"

namespace voxplore {

namespace {

constexpr const char* kWho = "nbvp planner";

}  // namespace

NbvpPlannerConfig::NbvpPlannerConfig() {
  map.resolution_m = 0.4;  // the nbvplanner launch files' resolution
  // Deterministic runs' update cost: what a MAZE frame (270 000 points) measured at 0.4 m on
  // the 2-core EPYC, 0.026 s on average (docs/BENCHMARKS.md, "NBVP and AEP").
  map.modelled_cost_per_frame_s = 0.005;
  map.modelled_cost_per_point_s = 0.08e-6;
}

void NbvpPlannerConfig::validate() const {
  map.validate();
  requireInRange(kWho, "gain_free", gain_free, -1e6, 1e6);
  requireInRange(kWho, "gain_occupied", gain_occupied, -1e6, 1e6);
  requireInRange(kWho, "gain_unmapped", gain_unmapped, -1e6, 1e6);
  requireInRangeOpenLow(kWho, "gain_range_m", gain_range_m, 0.0, 50.0, "m");
  requireInRange(kWho, "gain_zero", gain_zero, -1e9, 1e9);
  requireInRange(kWho, "degressive_coeff", degressive_coeff, 0.0, 100.0, "1/m");
  requireInRangeOpenLow(kWho, "extension_range_m", extension_range_m, 0.0, 50.0, "m");
  requireInRange(kWho, "initial_iterations", static_cast<double>(initial_iterations), 1.0, 1e6);
  requireInRange(kWho, "cutoff_iterations", static_cast<double>(cutoff_iterations), 1.0, 1e6);
  requireInRange(kWho, "overshoot_m", overshoot_m, 0.0, 10.0, "m");
  requireInRange(kWho, "robot_box_x_m", robot_box_m.x(), 0.0, 10.0, "m");
  requireInRange(kWho, "robot_box_y_m", robot_box_m.y(), 0.0, 10.0, "m");
  requireInRange(kWho, "robot_box_z_m", robot_box_m.z(), 0.0, 10.0, "m");
}

const char* NbvpPlannerConfig::keys() {
  return "gain_free, gain_occupied, gain_unmapped, gain_range_m, gain_zero, degressive_coeff, extension_range_m, "
         "initial_iterations, cutoff_iterations, overshoot_m, robot_box_x_m, robot_box_y_m, robot_box_z_m, and the map's "
         "octomap_*";
}

NbvpPlannerConfig NbvpPlannerConfig::fromParams(const PlannerParams& params) {
  NbvpPlannerConfig c;
  for (const auto& kv : params) {
    const std::string& k = kv.first;
    auto num = [&] { return parseSettingNumber(kWho, k, kv.second); };
    if (k.rfind("octomap_", 0) == 0 && c.map.parse(kWho, k.substr(8), kv.second)) continue;
    if (k == "gain_free") c.gain_free = num();
    else if (k == "gain_occupied") c.gain_occupied = num();
    else if (k == "gain_unmapped") c.gain_unmapped = num();
    else if (k == "gain_range_m") c.gain_range_m = num();
    else if (k == "gain_zero") c.gain_zero = num();
    else if (k == "degressive_coeff") c.degressive_coeff = num();
    else if (k == "extension_range_m") c.extension_range_m = num();
    else if (k == "initial_iterations") c.initial_iterations = parseSettingCount(kWho, k, kv.second);
    else if (k == "cutoff_iterations") c.cutoff_iterations = parseSettingCount(kWho, k, kv.second);
    else if (k == "overshoot_m") c.overshoot_m = num();
    else if (k == "robot_box_x_m") c.robot_box_m.x() = num();
    else if (k == "robot_box_y_m") c.robot_box_m.y() = num();
    else if (k == "robot_box_z_m") c.robot_box_m.z() = num();
    else throw InvalidArgument(std::string(kWho) + ": unknown setting '" + k + "'; known: " + keys() + " (" +
                               OctomapViewConfig::keys() + ")");
  }
  c.validate();
  return c;
}

NbvpPlanner::NbvpPlanner(const NbvpPlannerConfig& config) : config_(config), map_((config.validate(), config.map)) {}

void NbvpPlanner::observe(const DepthObservation& f) {
  if (!f.depth_m || !f.camera) return;
  map_.offer(*f.depth_m, *f.camera, f.T_WC, f.t_s, f.deterministic);
}

std::vector<std::pair<std::string, double>> NbvpPlanner::statistics() const { return map_.stats().named(); }

void NbvpPlanner::setCamera(const CameraConfig& camera) {
  if (camera_ && camera_->sameGeometry(camera)) return;
  camera_ = camera;
  // The original's frustum: the horizontal and vertical fields of view, symmetric about the
  // optical axis (its camera/horizontal, vertical; the mount's rotation in place of its pitch).
  // Inward unit normals of the four side planes (camera frame: x right, y down, z forward): a
  // point is inside a plane when its dot product with the normal is positive.
  const double h = 0.5 * camera.fovHorizontalRad(), v = 0.5 * camera.fovVerticalRad();
  const Vec3 n_C[4] = {Vec3(std::cos(h), 0.0, std::sin(h)), Vec3(-std::cos(h), 0.0, std::sin(h)),
                       Vec3(0.0, std::cos(v), std::sin(v)), Vec3(0.0, -std::cos(v), std::sin(v))};
  normals_B_.clear();
  for (const Vec3& n : n_C) normals_B_.push_back(camera.T_BC.linear() * n);
}

double NbvpPlanner::viewGain(const Vec3& p, double yaw, const CameraConfig& camera, const Vec3& lo, const Vec3& hi) {
  setCamera(camera);
  const double disc = map_.resolution();
  const double range = config_.gain_range_m;
  const double range_sq = range * range;
  const Mat3 R_WB = Eigen::AngleAxisd(yaw, Vec3::UnitZ()).toRotationMatrix();
  Vec3 normals_W[4];
  for (int i = 0; i < 4; ++i) normals_W[i] = R_WB * normals_B_[static_cast<std::size_t>(i)];
  const double margin = std::sqrt(2.0) * disc;
  double g = 0.0;
  // The original's grid: from the node minus the range, in steps of one voxel, within the box.
  Vec3 v;
  for (v.x() = std::max(p.x() - range, lo.x()); v.x() < std::min(p.x() + range, hi.x()); v.x() += disc)
    for (v.y() = std::max(p.y() - range, lo.y()); v.y() < std::min(p.y() + range, hi.y()); v.y() += disc)
      for (v.z() = std::max(p.z() - range, lo.z()); v.z() < std::min(p.z() + range, hi.z()); v.z() += disc) {
        const Vec3 dir = v - p;
        if (dir.squaredNorm() > range_sq) continue;
        bool in_view = true;
        for (const Vec3& n : normals_W)
          if (dir.dot(n) < margin) {
            in_view = false;
            break;
          }
        if (!in_view) continue;
        const OctoCell c = map_.cell(v);
        const double w = c == OctoCell::kUnknown ? config_.gain_unmapped
                         : c == OctoCell::kOccupied ? config_.gain_occupied
                                                    : config_.gain_free;
        if (w == 0.0) continue;  // the original casts the ray and adds 0
        if (!map_.occluded(p, v)) g += w;
      }
  return g * disc * disc * disc;
}

PlanResult NbvpPlanner::plan(const PlanningContext& ctx) {
  ctx.validate();
  std::lock_guard<std::mutex> lock(map_.mutex());
  const OccupancyMap& vmap = *ctx.map;
  const Vec3 lo = vmap.config().box_min_W, hi = vmap.config().box_max_W;
  // The vehicle's own size, without the mission's planning margin (see docs/decisions.md).
  const Vec3 box = config_.robot_box_m.isZero()
                       ? Vec3::Constant(2.0 * std::min(ctx.vehicle_radius_m, ctx.collision_radius_m))
                       : config_.robot_box_m;
  std::mt19937_64 rng(subSeed(ctx.seed, 20));
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  setCamera(ctx.camera);
  const Vec3 p0 = ctx.p_W;
  const double yaw0 = ctx.yaw_rad;
  // The vehicle occupies its own box: free in its map (as voxplore's mapper clears its sphere).
  map_.setBoxFree(p0, 0.5 * box);

  std::size_t rejected_unknown = 0, rejected_occupied = 0, rejected_box = 0;
  auto edgeOk = [&](const Vec3& from, const Vec3& to) {
    const Vec3 d = to - from;
    const double len = d.norm();
    if (len < 1e-9) return false;
    const OctoCell line = map_.boxLineStatus(from, to + d / len * config_.overshoot_m, box);
    if (line != OctoCell::kFree) {
      ++(line == OctoCell::kUnknown ? rejected_unknown : rejected_occupied);
      return false;
    }
    if (!segmentClearOfBoxFaces(*ctx.map, from, to, ctx.collision_radius_m)) {
      ++rejected_box;
      return false;
    }
    return true;
  };
  auto rejections = [&] {
    return " (edges refused: " + std::to_string(rejected_unknown) + " through unknown voxels, " +
           std::to_string(rejected_occupied) + " through occupied ones, " + std::to_string(rejected_box) +
           " too near the map box)";
  };
  auto nearest = [&](const Vec3& q) {
    int best = 0;
    double bd = 1e300;
    for (std::size_t i = 0; i < tree_.size(); ++i) {
      const double d = (tree_[i].p_W - q).squaredNorm();
      if (d < bd) {
        bd = d;
        best = static_cast<int>(i);
      }
    }
    return best;
  };
  std::size_t counter = 0;
  auto insert = [&](const Vec3& q, double yaw) {
    const int parent = nearest(q);
    const Vec3 from = tree_[static_cast<std::size_t>(parent)].p_W;
    Vec3 d = q - from;
    if (d.norm() > config_.extension_range_m) d = config_.extension_range_m * d.normalized();
    const Vec3 p = from + d;
    if (!edgeOk(from, p)) return;
    Node n;
    n.p_W = p;
    n.yaw_rad = yaw;
    n.parent = parent;
    n.distance_m = tree_[static_cast<std::size_t>(parent)].distance_m + d.norm();
    n.gain = tree_[static_cast<std::size_t>(parent)].gain +
             viewGain(p, yaw, ctx.camera, lo, hi) * std::exp(-config_.degressive_coeff * n.distance_m);  // paper eq. 3
    tree_.push_back(n);
    ++counter;
    if (n.gain > best_gain_) {
      best_gain_ = n.gain;
      best_ = static_cast<int>(tree_.size()) - 1;
    }
  };

  tree_.clear();
  Node root;
  root.p_W = p0;
  root.yaw_rad = yaw0;
  root.gain = config_.gain_zero;
  tree_.push_back(root);
  best_ = -1;
  best_gain_ = config_.gain_zero;
  for (auto it = branch_memory_.rbegin(); it != branch_memory_.rend(); ++it) insert(it->p_W, it->yaw_rad);
  const std::size_t reinserted = counter;

  const double radius = (hi - lo).norm();  // the original samples in the ball of the box's diagonal
  const Vec3 half = 0.5 * box;
  std::size_t samples = 0;
  PlanResult result;
  while (!(best_gain_ > config_.gain_zero) || counter < config_.initial_iterations) {
    if (counter > config_.cutoff_iterations) {
      result.status = PlanResult::Status::kExplorationComplete;
      result.goals_considered = tree_.size();
      result.reason = "no gain found in " + std::to_string(counter) +
                      " nodes (NBVP's own termination, premature where unknown space lies beyond its gain range)";
      branch_memory_.clear();
      return result;
    }
    if (samples > 1000 * (counter + 1)) {
      // The original's way out: back to the previous root.
      branch_memory_.clear();
      if (history_.empty()) {
        result.status = PlanResult::Status::kFailed;
        result.goals_considered = tree_.size();
        result.reason = "no free edge after " + std::to_string(samples) + " samples and no previous root to go back to" + rejections();
        return result;
      }
      const Vec3 back = history_.back();
      history_.pop_back();
      const double yaw = std::atan2(back.y() - p0.y(), back.x() - p0.x());
      PathTrajectory pt = pathToTrajectory({p0, back}, {yaw0, yaw}, yaw, ctx, config_.trajectory);
      if (!pt.ok) {
        result.status = PlanResult::Status::kFailed;
        result.reason = "no free edge, and no trajectory back to the previous root: " + pt.error;
        return result;
      }
      result.status = PlanResult::Status::kPlanned;
      result.trajectory = std::move(pt.trajectories);
      result.path_W = {p0, back};
      result.yaw_rad = pt.yaw_rad;
      result.goals_considered = tree_.size();
      result.reason = "no free edge after " + std::to_string(samples) + " samples: back to the previous root" + rejections();
      return result;
    }
    ++samples;
    // As the original's iterate(): drawn again until the sample lies in the ball and in the box
    // by half the robot box (only such samples count towards the way back).
    Vec3 q = p0;
    bool inside = false;
    for (int draw = 0; draw < 1000000 && !inside; ++draw) {
      const Vec3 off = Vec3(unit(rng), unit(rng), unit(rng)) * radius;
      q = p0 + off;
      inside = off.squaredNorm() <= radius * radius && (q.array() >= (lo + half).array()).all() &&
               (q.array() <= (hi - half).array()).all();
    }
    if (!inside) {
      result.status = PlanResult::Status::kFailed;
      result.reason = "no sample fits the map box with the robot box";
      return result;
    }
    const double yaw = kPi * unit(rng);
    insert(q, yaw);
  }

  // The first edge of the best branch; the rest is kept.
  int first = best_;
  while (tree_[static_cast<std::size_t>(first)].parent != 0) first = tree_[static_cast<std::size_t>(first)].parent;
  branch_memory_.clear();
  for (int c = best_; c != first && c > 0; c = tree_[static_cast<std::size_t>(c)].parent)
    branch_memory_.push_back(tree_[static_cast<std::size_t>(c)]);
  const Node& e = tree_[static_cast<std::size_t>(first)];
  PathTrajectory pt = pathToTrajectory({p0, e.p_W}, {yaw0, e.yaw_rad}, e.yaw_rad, ctx, config_.trajectory);
  result.goals_considered = tree_.size();
  if (!pt.ok) {
    branch_memory_.clear();
    result.status = PlanResult::Status::kFailed;
    result.reason = "no trajectory along the best first edge: " + pt.error;
    return result;
  }
  history_.push_back(p0);
  result.status = PlanResult::Status::kPlanned;
  result.trajectory = std::move(pt.trajectories);
  result.path_W = {p0, e.p_W};
  result.yaw_rad = pt.yaw_rad;
  result.predicted_gain_m3 = best_gain_;
  double duration = 0.0;
  for (const MinSnapTrajectory& t : result.trajectory) duration += t.duration();
  result.gain_per_s = duration > 0.0 ? best_gain_ / duration : 0.0;
  GoalEvaluation ev;
  ev.goal_W = tree_[static_cast<std::size_t>(best_)].p_W;
  ev.path_found = true;
  ev.exact = true;
  ev.view_W = e.p_W;
  ev.gain_m3 = best_gain_;
  ev.time_s = duration;
  ev.gain_per_s = result.gain_per_s;
  result.evaluations.push_back(ev);
  std::ostringstream os;
  os << "first edge of " << (e.p_W - p0).norm() << " m of the best branch (gain " << best_gain_ << " m³, "
     << tree_.size() << " nodes, " << reinserted << " put back, " << samples << " samples)";
  result.reason = os.str();
  return result;
}

}  // namespace voxplore
