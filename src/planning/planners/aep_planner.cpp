#include "voxplore/planning/planners/aep_planner.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <queue>
#include <sstream>

#include "voxplore/core/error.hpp"
#include "voxplore/core/math.hpp"
#include "voxplore/core/random.hpp"
#include "voxplore/core/validation.hpp"
#include "voxplore/planning/path_to_trajectory.hpp"

namespace voxplore {

namespace {

constexpr const char* kWho = "aep planner";
constexpr double kDeg = kPi / 180.0;

double distanceToSegment(const Vec3& p, const Vec3& a, const Vec3& b) {
  const Vec3 d = b - a;
  const double l2 = d.squaredNorm();
  const double t = l2 > 0.0 ? std::clamp((p - a).dot(d) / l2, 0.0, 1.0) : 0.0;
  return (p - (a + t * d)).norm();
}

bool insideBox(const Vec3& p, const Vec3& lo, const Vec3& hi) {
  return (p.array() >= lo.array()).all() && (p.array() <= hi.array()).all();
}

}  // namespace

// ---- settings ---------------------------------------------------------------------------

AepPlannerConfig::AepPlannerConfig() {
  // rpl_exploration's octomap_server launch: 0.2 m, its default hit/miss; AEP reads log-odds > 0
  // as occupied.
  map.resolution_m = 0.2;
  map.probability_hit = 0.7;
  map.probability_miss = 0.4;
  map.occupancy_threshold = 0.5;
  // Deterministic runs' update cost: a MAZE frame measured at 0.2 m, 0.051 s on average.
  map.modelled_cost_per_frame_s = 0.005;
  map.modelled_cost_per_point_s = 0.17e-6;
}

void AepPlannerConfig::validate() const {
  map.validate();
  requireInRangeOpenLow(kWho, "dr_m", dr_m, 0.0, 5.0, "m");
  requireInRangeOpenLow(kWho, "dphi_deg", dphi_deg, 0.0, 90.0, "deg");
  requireInRangeOpenLow(kWho, "dtheta_deg", dtheta_deg, 0.0, 90.0, "deg");
  requireInRangeOpenLow(kWho, "r_max_m", r_max_m, 0.0, 50.0, "m");
  requireInRangeOpenHigh(kWho, "r_min_m", r_min_m, 0.0, r_max_m, "m");
  requireInRange(kWho, "gain_zero", gain_zero, -1e9, 1e9);
  requireInRange(kWho, "lambda", lambda, 0.0, 100.0, "1/m");
  requireInRange(kWho, "sigma_thresh", sigma_thresh, 0.0, 10.0);
  requireInRangeOpenLow(kWho, "extension_range_m", extension_range_m, 0.0, 50.0, "m");
  requireInRangeOpenLow(kWho, "max_sampling_radius_m", max_sampling_radius_m, 0.0, 1000.0, "m");
  requireInRange(kWho, "initial_iterations", static_cast<double>(initial_iterations), 1.0, 1e5);
  requireInRange(kWho, "cutoff_iterations", static_cast<double>(cutoff_iterations), 1.0, 1e5);
  requireInRange(kWho, "robot_radius_m", robot_radius_m, 0.0, 10.0, "m");
  requireInRange(kWho, "overshoot_m", overshoot_m, 0.0, 10.0, "m");
  requireInRange(kWho, "frontier_gain", frontier_gain, -1e9, 1e9);
  requireInRangeOpenLow(kWho, "gp_box_m", gp_box_m, 0.0, 50.0, "m");
  requireInRangeOpenLow(kWho, "gp_length_m", gp_length_m, 0.0, 100.0, "m");
  requireInRangeOpenLow(kWho, "gp_sigma_f", gp_sigma_f, 0.0, 1e3);
  requireInRangeOpenLow(kWho, "gp_sigma_n", gp_sigma_n, 0.0, 1e3);
  requireInRange(kWho, "gp_max_points", static_cast<double>(gp_max_points), 1.0, 5000.0);
  requireInRangeOpenLow(kWho, "reevaluation_period_s", reevaluation_period_s, 0.0, 600.0, "s");
  requireInRange(kWho, "reevaluation_min_gain", reevaluation_min_gain, -1e9, 1e9);
  requireInRange(kWho, "max_reevaluations", static_cast<double>(max_reevaluations), 0.0, 1e5);
  requireInRange(kWho, "max_sample_tries", static_cast<double>(max_sample_tries), 1.0, 1e6);
}

const char* AepPlannerConfig::keys() {
  return "dr_m, dphi_deg, dtheta_deg, r_min_m, r_max_m, gain_zero, lambda, sigma_thresh, extension_range_m, "
         "max_sampling_radius_m, initial_iterations, cutoff_iterations, robot_radius_m, overshoot_m, frontier_gain, "
         "gp_box_m, gp_length_m, gp_sigma_f, gp_sigma_n, gp_max_points, reevaluation_period_s, reevaluation_min_gain, "
         "max_reevaluations, max_sample_tries, and the map's octomap_*";
}

AepPlannerConfig AepPlannerConfig::fromParams(const PlannerParams& params) {
  AepPlannerConfig c;
  for (const auto& kv : params) {
    const std::string& k = kv.first;
    auto num = [&] { return parseSettingNumber(kWho, k, kv.second); };
    auto count = [&] { return parseSettingCount(kWho, k, kv.second); };
    if (k.rfind("octomap_", 0) == 0 && c.map.parse(kWho, k.substr(8), kv.second)) continue;
    if (k == "dr_m") c.dr_m = num();
    else if (k == "dphi_deg") c.dphi_deg = num();
    else if (k == "dtheta_deg") c.dtheta_deg = num();
    else if (k == "r_min_m") c.r_min_m = num();
    else if (k == "r_max_m") c.r_max_m = num();
    else if (k == "gain_zero") c.gain_zero = num();
    else if (k == "lambda") c.lambda = num();
    else if (k == "sigma_thresh") c.sigma_thresh = num();
    else if (k == "extension_range_m") c.extension_range_m = num();
    else if (k == "max_sampling_radius_m") c.max_sampling_radius_m = num();
    else if (k == "initial_iterations") c.initial_iterations = count();
    else if (k == "cutoff_iterations") c.cutoff_iterations = count();
    else if (k == "robot_radius_m") c.robot_radius_m = num();
    else if (k == "overshoot_m") c.overshoot_m = num();
    else if (k == "frontier_gain") c.frontier_gain = num();
    else if (k == "gp_box_m") c.gp_box_m = num();
    else if (k == "gp_length_m") c.gp_length_m = num();
    else if (k == "gp_sigma_f") c.gp_sigma_f = num();
    else if (k == "gp_sigma_n") c.gp_sigma_n = num();
    else if (k == "gp_max_points") c.gp_max_points = count();
    else if (k == "reevaluation_period_s") c.reevaluation_period_s = num();
    else if (k == "reevaluation_min_gain") c.reevaluation_min_gain = num();
    else if (k == "max_reevaluations") c.max_reevaluations = count();
    else if (k == "max_sample_tries") c.max_sample_tries = count();
    else throw InvalidArgument(std::string(kWho) + ": unknown setting '" + k + "'; known: " + keys() + " (" +
                               OctomapViewConfig::keys() + ")");
  }
  c.validate();
  return c;
}

// ---- the cache --------------------------------------------------------------------------

AepCache::AepCache(double cell_m) : cell_m_(cell_m) {}

AepCache::Cell AepCache::cellOf(const Vec3& p) const {
  auto c = [&](double v) { return static_cast<std::uint64_t>(static_cast<std::int64_t>(std::floor(v / cell_m_)) + (1 << 20)) & 0x1FFFFF; };
  return (c(p.x()) << 42) | (c(p.y()) << 21) | c(p.z());
}

std::size_t AepCache::add(const AepCachedNode& n) {
  nodes_.push_back(n);
  grid_[cellOf(n.p_W)].push_back(nodes_.size() - 1);
  return nodes_.size() - 1;
}

std::vector<std::size_t> AepCache::inBox(const Vec3& p, double half) const {
  std::vector<std::size_t> out;
  const int lo[3] = {static_cast<int>(std::floor((p.x() - half) / cell_m_)), static_cast<int>(std::floor((p.y() - half) / cell_m_)),
                     static_cast<int>(std::floor((p.z() - half) / cell_m_))};
  const int hi[3] = {static_cast<int>(std::floor((p.x() + half) / cell_m_)), static_cast<int>(std::floor((p.y() + half) / cell_m_)),
                     static_cast<int>(std::floor((p.z() + half) / cell_m_))};
  for (int x = lo[0]; x <= hi[0]; ++x)
    for (int y = lo[1]; y <= hi[1]; ++y)
      for (int z = lo[2]; z <= hi[2]; ++z) {
        const auto it = grid_.find(cellOf(Vec3((x + 0.5) * cell_m_, (y + 0.5) * cell_m_, (z + 0.5) * cell_m_)));
        if (it == grid_.end()) continue;
        for (const std::size_t i : it->second)
          if (((nodes_[i].p_W - p).cwiseAbs().array() <= half).all()) out.push_back(i);
      }
  std::sort(out.begin(), out.end());
  return out;
}

AepCache::Estimate AepCache::estimate(const Vec3& p, double box_m, double length_m, double sigma_f, double sigma_n,
                                      std::size_t max_points) const {
  Estimate e;
  std::vector<std::size_t> idx = inBox(p, box_m);
  if (idx.empty()) return e;
  if (idx.size() > max_points) {
    std::stable_sort(idx.begin(), idx.end(), [&](std::size_t a, std::size_t b) {
      return (nodes_[a].p_W - p).squaredNorm() < (nodes_[b].p_W - p).squaredNorm();
    });
    idx.resize(max_points);
  }
  const std::size_t n = idx.size();
  const double sf2 = sigma_f * sigma_f, inv2l2 = 0.5 / (length_m * length_m);
  auto kernel = [&](const Vec3& a, const Vec3& b) { return sf2 * std::exp(-(a - b).squaredNorm() * inv2l2); };
  Eigen::MatrixXd K(n, n);
  Eigen::VectorXd y(n), ks(n);
  std::size_t nearest = idx.front();
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3& xi = nodes_[idx[i]].p_W;
    y(static_cast<Eigen::Index>(i)) = nodes_[idx[i]].gain;
    ks(static_cast<Eigen::Index>(i)) = kernel(xi, p);
    if ((xi - p).squaredNorm() < (nodes_[nearest].p_W - p).squaredNorm()) nearest = idx[i];
    for (std::size_t j = 0; j <= i; ++j) {
      const double k = kernel(xi, nodes_[idx[j]].p_W);
      K(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)) = k;
      K(static_cast<Eigen::Index>(j), static_cast<Eigen::Index>(i)) = k;
    }
  }
  K.diagonal().array() += sigma_n * sigma_n;
  // Rasmussen & Williams, Algorithm 2.1.
  const Eigen::LLT<Eigen::MatrixXd> llt(K);
  if (llt.info() != Eigen::Success) return e;
  const Eigen::VectorXd alpha = llt.solve(y);
  const Eigen::VectorXd v = llt.matrixL().solve(ks);
  e.mu = ks.dot(alpha);
  e.variance = sf2 - v.squaredNorm();
  e.yaw_rad = nodes_[nearest].yaw_rad;
  e.points = n;
  return e;
}

// ---- the planner ------------------------------------------------------------------------

AepPlanner::AepPlanner(const AepPlannerConfig& config) : config_(config), map_((config.validate(), config.map)) {}

void AepPlanner::observe(const DepthObservation& f) {
  if (!f.depth_m || !f.camera) return;
  if (std::isfinite(f.t_s) && f.t_s > last_frame_s_.load()) last_frame_s_.store(f.t_s);
  map_.offer(*f.depth_m, *f.camera, f.T_WC, f.t_s, f.deterministic);
}

std::vector<std::pair<std::string, double>> AepPlanner::statistics() const {
  std::vector<std::pair<std::string, double>> s = map_.stats().named();
  s.insert(s.end(), {{"aep_cached_nodes", static_cast<double>(cache_.size())},
                     {"aep_explicit_gains", static_cast<double>(explicit_gains_)},
                     {"aep_estimated_gains", static_cast<double>(estimated_gains_)},
                     {"aep_reevaluations", static_cast<double>(reevaluations_)},
                     {"aep_global_plans", static_cast<double>(global_plans_)},
                     {"aep_goals_given_up", static_cast<double>(std::count_if(
                                                unreached_.begin(), unreached_.end(),
                                                [](std::uint8_t n) { return n >= kMaxUnreached; }))}});
  return s;
}

AepPlanner::Gain AepPlanner::cubatureGain(const Vec3& origin, const CameraConfig& camera, const Vec3& lo, const Vec3& hi) const {
  const double hfov = camera.fovHorizontalRad() / kDeg, vfov = camera.fovVerticalRad() / kDeg;
  const double dr = config_.dr_m, dphi = config_.dphi_deg * kDeg, dtheta = config_.dtheta_deg * kDeg;
  std::vector<std::pair<double, double>> bins;  // (azimuth in degrees, gain)
  for (double theta = -180.0; theta < 180.0; theta += config_.dtheta_deg) {
    double bin = 0.0;
    for (double phi = 90.0 - vfov / 2.0; phi < 90.0 + vfov / 2.0; phi += config_.dphi_deg) {
      const double t = theta * kDeg, ph = phi * kDeg;
      const Vec3 dir(std::cos(t) * std::sin(ph), std::sin(t) * std::sin(ph), std::cos(ph));
      for (double r = config_.r_min_m; r < config_.r_max_m; r += dr) {
        const Vec3 q = origin + r * dir;
        if (!insideBox(q, lo, hi)) break;
        bool known = false;
        const float l = map_.logOdds(q, &known);
        if (known && l > 0.0f) break;
        // The volume element; the original's dr³/6 term is 0 (integer division 1/6).
        if (!known) bin += 2.0 * r * r * dr * dtheta * std::sin(ph) * std::sin(dphi / 2.0);
      }
    }
    bins.emplace_back(theta, bin);
  }
  Gain best;
  best.gain = -1.0;
  for (int yaw = -180; yaw < 180; ++yaw) {
    double s = 0.0;
    for (const auto& b : bins) {
      double d = b.first - yaw;
      while (d < -180.0) d += 360.0;
      while (d >= 180.0) d -= 360.0;
      if (d >= -hfov / 2.0 && d < hfov / 2.0) s += b.second;
    }
    if (s > best.gain) {
      best.gain = s;
      best.yaw_rad = yaw * kDeg;
    }
  }
  return best;
}

bool AepPlanner::collisionLine(const Vec3& a, const Vec3& b, double r, bool from_vehicle) const {
  // Every voxel of positive log-odds within r of the segment collides (the original's capsule
  // over the leaves of its bounding box). Leaving the vehicle's own pose, a voxel whose nearest
  // point of the segment is its start does not: the segment moves away from it (a vehicle
  // stopped nearer a wall than r may still back off; decisions.md, "AEP").
  const Vec3 lo = a.cwiseMin(b) - Vec3::Constant(r), hi = a.cwiseMax(b) + Vec3::Constant(r);
  const Vec3 d = b - a;
  const double l2 = d.squaredNorm();
  bool hit = false;
  map_.forEachLeafAbove(lo, hi, 0.0f, [&](const Vec3& c, double, float) {
    if (hit || distanceToSegment(c, a, b) >= r) return;
    if (from_vehicle && (l2 <= 0.0 || (c - a).dot(d) <= 0.0)) return;
    hit = true;
  });
  return hit;
}

double AepPlanner::score(int i) const {
  if (i <= 0) return 0.0;
  const Node& n = tree_[static_cast<std::size_t>(i)];
  const Node& p = tree_[static_cast<std::size_t>(n.parent)];
  return score(n.parent) + n.gain * std::exp(-config_.lambda * (n.p_W - p.p_W).norm());
}

PlanResult AepPlanner::plan(const PlanningContext& ctx) {
  ctx.validate();
  std::lock_guard<std::mutex> lock(map_.mutex());
  const OccupancyMap& vmap = *ctx.map;
  const Vec3 lo = vmap.config().box_min_W, hi = vmap.config().box_max_W;
  const double r = config_.robot_radius_m > 0.0 ? config_.robot_radius_m : ctx.collision_radius_m;
  std::mt19937_64 rng(subSeed(ctx.seed, 22));
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  const Vec3 p0 = ctx.p_W;
  const double yaw0 = ctx.yaw_rad;
  map_.setBoxFree(p0, Vec3::Constant(r));  // the vehicle's own volume
  last_global_ = false;
  // The flown track, every metre (ctx.flown_W holds what was flown since the last iteration).
  for (const Vec3& f : ctx.flown_W) {
    if (track_W_.size() >= kMaxTrackPoints) break;  // 20 km of flight: the cached nodes still link
    if (!f.allFinite() || (!track_W_.empty() && (f - track_W_.back()).norm() < 1.0)) continue;
    track_W_.push_back(f);
  }

  // 5. The re-evaluation timer.
  const double now_s = last_frame_s_.load();
  if (!last_reevaluation_s_ || now_s - *last_reevaluation_s_ >= config_.reevaluation_period_s) {
    last_reevaluation_s_ = now_s;
    std::vector<std::size_t> near = cache_.inBox(p0, 2.0 * config_.r_max_m);
    near.erase(std::remove_if(near.begin(), near.end(),
                              [&](std::size_t i) { return !(cache_.node(i).gain > config_.reevaluation_min_gain); }),
               near.end());
    std::stable_sort(near.begin(), near.end(), [&](std::size_t a, std::size_t b) {
      return (cache_.node(a).p_W - p0).squaredNorm() < (cache_.node(b).p_W - p0).squaredNorm();
    });
    if (near.size() > config_.max_reevaluations) near.resize(config_.max_reevaluations);
    for (const std::size_t i : near) {
      const Gain g = cubatureGain(cache_.node(i).p_W, ctx.camera, lo, hi);
      cache_.mutableNode(i).gain = g.gain;
      cache_.mutableNode(i).yaw_rad = g.yaw_rad;
      ++reevaluations_;
    }
  }

  std::vector<AepCachedNode> to_cache;
  // gainCubature, the node cached after the iteration.
  auto computeGain = [&](Node& n) {
    const Gain g = cubatureGain(n.p_W, ctx.camera, lo, hi);
    n.gain = g.gain;
    n.yaw_rad = g.yaw_rad;
    n.explicit_gain = true;
    ++explicit_gains_;
    to_cache.push_back({n.p_W, n.gain, n.yaw_rad});
  };
  auto gainOf = [&](Node& n) {
    const AepCache::Estimate e =
        cache_.estimate(n.p_W, config_.gp_box_m, config_.gp_length_m, config_.gp_sigma_f, config_.gp_sigma_n, config_.gp_max_points);
    if (e.points > 0 && e.variance < config_.sigma_thresh) {
      n.gain = e.mu;
      n.yaw_rad = e.yaw_rad;
      n.explicit_gain = false;
      ++estimated_gains_;
      return;
    }
    computeGain(n);
  };

  // 1. The root and the rest of the last best branch, each gain computed again.
  tree_.clear();
  Node root;
  root.p_W = p0;
  root.yaw_rad = yaw0;
  tree_.push_back(root);
  for (std::size_t k = 2; k < branch_.size(); ++k) {
    Node n = branch_[k];
    n.parent = static_cast<int>(tree_.size()) - 1;
    const Node& par = tree_[static_cast<std::size_t>(n.parent)];
    if (collisionLine(par.p_W, n.p_W, r, n.parent == 0) || !segmentClearOfBoxFaces(*ctx.map, par.p_W, n.p_W, ctx.collision_radius_m)) break;
    n.cost_m = par.cost_m + (n.p_W - par.p_W).norm();
    computeGain(n);
    tree_.push_back(n);
  }
  const std::size_t put_back = tree_.size() - 1;
  int best = 0;
  double best_score = 0.0;
  for (std::size_t i = 1; i < tree_.size(); ++i)
    if (score(static_cast<int>(i)) > best_score) {
      best_score = score(static_cast<int>(i));
      best = static_cast<int>(i);
    }

  // 2. Grow.
  const double near_r = config_.extension_range_m + 0.5;
  std::size_t samples = 0, rejected_box = 0, rejected_unknown = 0, rejected_octomap = 0, rejected_vehicle = 0;
  bool starved = false;
  for (std::size_t n = 0; n < config_.initial_iterations || (n < config_.cutoff_iterations && best_score < config_.gain_zero);
       ++n) {
    bool added = false;
    for (std::size_t tries = 0; tries < config_.max_sample_tries && !added; ++tries) {
      ++samples;
      Vec3 off;
      do off = Vec3(unit(rng), unit(rng), unit(rng)) * config_.max_sampling_radius_m;
      while (off.squaredNorm() > config_.max_sampling_radius_m * config_.max_sampling_radius_m);
      const Vec3 q = p0 + off;
      // The cheapest node within near_r, else the nearest.
      int parent = -1;
      double best_cost = 1e300, nearest_d = 1e300;
      int nearest = 0;
      for (std::size_t i = 0; i < tree_.size(); ++i) {
        const double d = (tree_[i].p_W - q).norm();
        if (d < nearest_d) {
          nearest_d = d;
          nearest = static_cast<int>(i);
        }
        if (d <= near_r && tree_[i].cost_m < best_cost) {
          best_cost = tree_[i].cost_m;
          parent = static_cast<int>(i);
        }
      }
      if (parent < 0) parent = nearest;
      const Vec3 from = tree_[static_cast<std::size_t>(parent)].p_W;
      Vec3 d = q - from;
      if (d.norm() > config_.extension_range_m) d = config_.extension_range_m * d.normalized();
      const Vec3 p = from + d;
      if (d.norm() < 1e-6 || !insideBox(p, lo, hi)) {
        ++rejected_box;
        continue;
      }
      if (!map_.known(p)) {
        ++rejected_unknown;
        continue;
      }
      if (collisionLine(from, p, r, parent == 0)) {
        ++rejected_octomap;
        continue;
      }
      if (!segmentClearOfBoxFaces(*ctx.map, from, p, ctx.collision_radius_m)) {
        ++rejected_vehicle;
        continue;
      }
      Node node;
      node.p_W = p;
      node.parent = parent;
      node.cost_m = tree_[static_cast<std::size_t>(parent)].cost_m + d.norm();
      gainOf(node);
      tree_.push_back(node);
      const int id = static_cast<int>(tree_.size()) - 1;
      // RRT* rewiring within near_r.
      for (std::size_t i = 1; i + 1 < tree_.size(); ++i) {
        Node& other = tree_[i];
        const double dd = (other.p_W - p).norm();
        if (dd > near_r || node.cost_m + dd >= other.cost_m) continue;
        bool ancestor = false;  // never under its own subtree
        for (int a = id; a > 0 && !ancestor; a = tree_[static_cast<std::size_t>(a)].parent) ancestor = a == static_cast<int>(i);
        if (ancestor || collisionLine(p, other.p_W, r, false) || !segmentClearOfBoxFaces(*ctx.map, p, other.p_W, ctx.collision_radius_m)) continue;
        const double delta = other.cost_m - (node.cost_m + dd);
        other.parent = id;
        other.cost_m = node.cost_m + dd;
        for (std::size_t j = 1; j < tree_.size(); ++j) {  // the subtree's costs
          bool below = false;
          for (int a = tree_[j].parent; a > 0 && !below; a = tree_[static_cast<std::size_t>(a)].parent) below = a == static_cast<int>(i);
          if (below) tree_[j].cost_m -= delta;
        }
      }
      if (score(id) > best_score) {
        best_score = score(id);
        best = id;
      }
      added = true;
    }
    if (!added) {
      starved = true;
      break;
    }
  }
  for (const AepCachedNode& c : to_cache) cache_.add(c);

  PlanResult result;
  result.goals_considered = tree_.size();
  if (best > 0 && best_score > config_.gain_zero) {
    std::vector<int> chain;
    for (int c = best; c > 0; c = tree_[static_cast<std::size_t>(c)].parent) chain.push_back(c);
    chain.push_back(0);
    std::reverse(chain.begin(), chain.end());
    branch_.clear();
    for (const int c : chain) branch_.push_back(tree_[static_cast<std::size_t>(c)]);
    const Node& e = tree_[static_cast<std::size_t>(chain[1])];
    PathTrajectory pt = pathToTrajectory({p0, e.p_W}, {yaw0, e.yaw_rad}, e.yaw_rad, ctx, config_.trajectory);
    if (pt.ok) {
      result.status = PlanResult::Status::kPlanned;
      result.trajectory = std::move(pt.trajectories);
      result.path_W = {p0, e.p_W};
      result.yaw_rad = pt.yaw_rad;
      result.predicted_gain_m3 = e.gain;
      double duration = 0.0;
      for (const MinSnapTrajectory& t : result.trajectory) duration += t.duration();
      result.gain_per_s = duration > 0.0 ? e.gain / duration : 0.0;
      std::ostringstream os;
      os << "first edge of " << (e.p_W - p0).norm() << " m of the best branch (score " << best_score << ", " << tree_.size()
         << " nodes, " << put_back << " put back, " << samples << " samples, cache " << cache_.size() << ")";
      result.reason = os.str();
      return result;
    }
  }
  branch_.clear();
  PlanResult global = globalFallback(ctx, r, lo, hi);
  global.goals_considered = tree_.size();
  if (starved)
    global.reason += " (the local tree found no free sample in " + std::to_string(config_.max_sample_tries) + " tries: of " +
                     std::to_string(samples) + " samples, " + std::to_string(rejected_box) + " outside the box, " +
                     std::to_string(rejected_unknown) + " in unknown voxels, " + std::to_string(rejected_octomap) +
                     " too near an occupied voxel, " + std::to_string(rejected_vehicle) + " too near the map box)";
  return global;
}

PlanResult AepPlanner::globalFallback(const PlanningContext& ctx, double r, const Vec3& lo, const Vec3& hi) {
  PlanResult result;
  last_global_ = true;
  std::vector<std::size_t> goals;
  unreached_.resize(cache_.size(), 0);
  std::size_t given_up = 0;
  for (std::size_t i = 0; i < cache_.size(); ++i)
    if (cache_.node(i).gain > config_.frontier_gain) {
      if (unreached_[i] < kMaxUnreached) goals.push_back(i);
      else ++given_up;
    }
  if (goals.empty()) {
    result.status = PlanResult::Status::kExplorationComplete;
    result.reason = "the local gain is low and no cached node has gain above " + std::to_string(config_.frontier_gain) +
                    " m³ (" + std::to_string(cache_.size()) + " cached";
    if (given_up > 0)
      result.reason += "; " + std::to_string(given_up) + " more not reached over the cache graph in " +
                       std::to_string(kMaxUnreached) + " tries, left out";
    result.reason += "): exploration complete";
    return result;
  }
  ++global_plans_;
  // Dijkstra over the cache graph: the cached nodes and the flown track (every metre), linked
  // within extension_range + 0.5 m by segments that keep the robot radius (checked when met).
  std::vector<Vec3> pts;
  pts.push_back(ctx.p_W);
  const std::size_t n_cache = cache_.size();
  for (std::size_t i = 0; i < n_cache; ++i) pts.push_back(cache_.node(i).p_W);
  const std::size_t track0 = pts.size();
  for (const Vec3& f : track_W_) pts.push_back(f);
  // The flown track's own segments (and the vehicle to its newest point) were flown: they
  // are links without a check (at the planning radius a track that passed near a wall, as the
  // vehicle may, would cut the graph in two).
  auto flown = [&](std::size_t u, std::size_t v) {
    if (u > v) std::swap(u, v);
    if (u >= track0) return v == u + 1;
    return u == 0 && pts.size() > track0 && v == pts.size() - 1;
  };
  AepCache index(2.0);
  for (std::size_t i = 0; i < pts.size(); ++i) index.add({pts[i], 0.0, 0.0});
  std::vector<char> is_goal(pts.size(), 0);
  for (const std::size_t g : goals) is_goal[g + 1] = 1;
  const double link = config_.extension_range_m + 0.5;
  std::vector<double> dist(pts.size(), 1e300);
  std::vector<int> prev(pts.size(), -1);
  using Item = std::pair<double, std::size_t>;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> open;
  dist[0] = 0.0;
  open.push({0.0, 0});
  int reached = -1;
  std::size_t checks = 0;
  while (!open.empty()) {
    const auto [d, u] = open.top();
    open.pop();
    if (d > dist[u]) continue;
    if (is_goal[u]) {
      reached = static_cast<int>(u);
      break;
    }
    for (const std::size_t v : index.inBox(pts[u], link)) {
      const double w = (pts[v] - pts[u]).norm();
      if (v == u || w > link || dist[u] + w >= dist[v]) continue;
      if (!insideBox(pts[v], lo, hi)) continue;
      ++checks;
      // The segments the original's RRT checks: the robot radius, overshoot past the end.
      const Vec3 dir = w > 1e-9 ? Vec3((pts[v] - pts[u]) / w) : Vec3::Zero();
      if (!flown(u, v) && (collisionLine(pts[u], pts[v] + dir * config_.overshoot_m, r, u == 0) ||
                           !segmentClearOfBoxFaces(*ctx.map, pts[u], pts[v], ctx.collision_radius_m)))
        continue;
      dist[v] = dist[u] + w;
      prev[v] = static_cast<int>(u);
      open.push({dist[v], v});
    }
  }
  if (reached < 0) {
    for (const std::size_t g : goals) ++unreached_[g];
    result.status = PlanResult::Status::kFailed;
    result.reason = "the local gain is low and none of the " + std::to_string(goals.size()) +
                    " cached nodes of high gain is reachable over the cache graph (" + std::to_string(checks) + " links checked)";
    return result;
  }
  std::vector<Vec3> path;
  for (int v = reached; v >= 0; v = prev[static_cast<std::size_t>(v)]) path.push_back(pts[static_cast<std::size_t>(v)]);
  std::reverse(path.begin(), path.end());
  path.front() = ctx.p_W;
  // Yaw along the direction of travel (the original's global paths).
  std::vector<double> yaw{ctx.yaw_rad};
  for (std::size_t i = 1; i < path.size(); ++i)
    yaw.push_back(std::atan2(path[i].y() - path[i - 1].y(), path[i].x() - path[i - 1].x()));
  if (path.size() < 2) {
    result.status = PlanResult::Status::kFailed;
    result.reason = "the cached node of high gain is where the vehicle is";
    return result;
  }
  PathTrajectory pt = pathToTrajectory(path, yaw, yaw.back(), ctx, config_.trajectory);
  if (!pt.ok) {
    result.status = PlanResult::Status::kFailed;
    result.reason = "no trajectory along the path to a cached node of high gain: " + pt.error;
    return result;
  }
  const AepCachedNode& g = cache_.node(static_cast<std::size_t>(reached - 1));
  result.status = PlanResult::Status::kPlanned;
  result.trajectory = std::move(pt.trajectories);
  result.path_W = path;
  result.yaw_rad = pt.yaw_rad;
  result.predicted_gain_m3 = g.gain;
  GoalEvaluation ev;
  ev.goal_W = g.p_W;
  ev.path_found = true;
  ev.exact = true;
  ev.view_W = g.p_W;
  ev.gain_m3 = g.gain;
  for (const MinSnapTrajectory& t : result.trajectory) ev.time_s += t.duration();
  ev.gain_per_s = ev.time_s > 0.0 ? g.gain / ev.time_s : 0.0;
  ev.global = true;
  result.gain_per_s = ev.gain_per_s;
  result.evaluations.push_back(ev);
  std::ostringstream os;
  os << "local gain low: to a cached node of gain " << g.gain << " m³ over the cache graph, " << path.size() - 1
     << " segments, " << dist[static_cast<std::size_t>(reached)] << " m (" << goals.size() << " goals, " << checks
     << " links checked)";
  result.reason = os.str();
  return result;
}

}  // namespace voxplore
