#include "voxplore/planning/esm_tree.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <deque>
#include <limits>
#include <map>
#include <sstream>
#include <unordered_map>

#include "voxplore/core/error.hpp"
#include "voxplore/core/math.hpp"
#include "voxplore/core/random.hpp"
#include "voxplore/core/validation.hpp"
#include "voxplore/planning/path_to_trajectory.hpp"

namespace voxplore {

namespace {

constexpr const char* kTreeWho = "esm tree";

/// Uniform direction on the unit sphere.
Vec3 randomDirection(std::mt19937_64& rng) {
  const double z = 2.0 * uniform01(rng) - 1.0;
  const double phi = kTwoPi * uniform01(rng);
  const double s = std::sqrt(std::max(0.0, 1.0 - z * z));
  return Vec3(s * std::cos(phi), s * std::sin(phi), z);
}

/// Where the vehicle may be (EsmTree::Traversable): known free with the collision radius in
/// the distance field (which counts unknown space as an obstacle) and from the map box; within
/// clearing_radius_m of the vehicle, unknown space counts as free and only occupied voxels
/// (and the box) must keep the radius (the original's clearing_radius: the camera never saw
/// the space right under and over the vehicle, and the tree could not leave it otherwise).
class Clearance {
 public:
  Clearance(const PlanningContext& ctx, double clearing_radius_m)
      : map_(*ctx.map), field_(*ctx.distance_field), R_(ctx.collision_radius_m), p_W_(ctx.p_W), clearing_(clearing_radius_m) {}
  bool operator()(const Vec3& p) {
    const Index3 v = map_.voxelAt(p);
    if (!map_.contains(v) || map_.boxClearance(p) < R_) return false;
    const VoxelState st = map_.state(v);
    if (st == VoxelState::kFree && field_.distanceAt(map_, p) >= R_) return true;
    if (st == VoxelState::kOccupied || (p - p_W_).norm() > clearing_) return false;
    const std::size_t l = map_.linearIndex(v);
    const auto it = memo_.find(l);
    if (it != memo_.end()) return it->second;
    const double r = map_.resolution();
    const int k = static_cast<int>(std::ceil(R_ / r)) + 1;
    bool clear = true;
    for (int dz = -k; dz <= k && clear; ++dz)
      for (int dy = -k; dy <= k && clear; ++dy)
        for (int dx = -k; dx <= k && clear; ++dx) {
          const Index3 w = v + Index3(dx, dy, dz);
          if (map_.contains(w) && map_.state(w) == VoxelState::kOccupied && (map_.voxelCenter_W(w) - p).norm() < R_ + 0.5 * r)
            clear = false;
        }
    memo_.emplace(l, clear);
    return clear;
  }

 private:
  const OccupancyMap& map_;
  const DistanceField& field_;
  double R_;
  Vec3 p_W_;
  double clearing_;
  std::unordered_map<std::size_t, bool> memo_;
};

}  // namespace

// ---- the tree ----------------------------------------------------------------------------------

void EsmTreeConfig::validate() const {
  requireInRange(kTreeWho, "max_extension_range_m", max_extension_range_m, 1e-3, 50.0, "m");
  requireInRange(kTreeWho, "min_path_length_m", min_path_length_m, 0.0, 50.0, "m");
  requireInRange(kTreeWho, "crop_margin_m", crop_margin_m, 0.0, 10.0, "m");
  requireInRange(kTreeWho, "crop_min_length_m", crop_min_length_m, 0.0, 50.0, "m");
  requireInRange(kTreeWho, "max_density_range_m", max_density_range_m, 0.0, 50.0, "m");
  requireInRange(kTreeWho, "n_neighbors", static_cast<double>(n_neighbors), 1.0, 1000.0, "");
  requireInRange(kTreeWho, "max_rewire_range_m", max_rewire_range_m, 0.0, 50.0, "m");
  requireInRange(kTreeWho, "semilocal_count", static_cast<double>(semilocal_count), 0.0, 1000.0, "");
  requireInRange(kTreeWho, "semilocal_radius_m", semilocal_radius_m, 1e-3, 50.0, "m");
  requireInRange(kTreeWho, "check_step_m", check_step_m, 1e-4, 1.0, "m");
}

EsmTree::EsmTree(const EsmTreeConfig& config) : config_(config) { config_.validate(); }

void EsmTree::reset(const Vec3& root_W, double yaw_rad) {
  check_local_ = true;
  nodes_.clear();
  EsmNode root;
  root.p_W = root_W;
  root.yaw_rad = yaw_rad;
  nodes_.push_back(root);
}

bool EsmTree::segmentClear(const Vec3& a, const Vec3& b, const Traversable& ok, bool skip_start) const {
  const double L = (b - a).norm();
  const double step = config_.check_step_m;
  const double skip = skip_start ? 2.0 * step : 0.0;
  const int n = static_cast<int>(std::ceil(L / step));
  for (int i = 1; i <= n; ++i) {
    const double t = std::min(L, i * step);
    if (t <= skip) continue;
    if (!ok(a + (b - a) * (t / L))) return false;
  }
  return true;
}

bool EsmTree::isAncestor(int a, int of) const {
  for (int i = nodes_[static_cast<std::size_t>(of)].parent; i >= 0; i = nodes_[static_cast<std::size_t>(i)].parent)
    if (i == a) return true;
  return false;
}

void EsmTree::attach(int child, int parent, double segment_cost_s) {
  EsmNode& c = nodes_[static_cast<std::size_t>(child)];
  c.parent = parent;
  c.segment_cost_s = segment_cost_s;
  nodes_[static_cast<std::size_t>(parent)].children.push_back(child);
  const EsmNode& p = nodes_[static_cast<std::size_t>(parent)];
  c.cost_s = p.cost_s + segment_cost_s;
  c.gain_sum = p.gain_sum + c.gain;
}

void EsmTree::updateSubtree(int i) {
  std::vector<int> todo{i};
  while (!todo.empty()) {
    const int k = todo.back();
    todo.pop_back();
    const EsmNode& n = nodes_[static_cast<std::size_t>(k)];
    for (int c : n.children) {
      EsmNode& ch = nodes_[static_cast<std::size_t>(c)];
      ch.cost_s = n.cost_s + ch.segment_cost_s;
      ch.gain_sum = n.gain_sum + ch.gain;
      todo.push_back(c);
    }
  }
}

int EsmTree::expand(std::mt19937_64& rng, const Vec3& box_min_W, const Vec3& box_max_W, double v_max,
                    const Traversable& ok, const Evaluate& evaluate) {
  if (nodes_.empty()) return -1;
  const Vec3 root = nodes_.front().p_W;
  // Semilocal sampling: after the root changed, when fewer than semilocal_count nodes lie
  // within semilocal_radius_m of it, the next semilocal_count samples lie on that sphere.
  if (check_local_) {
    check_local_ = false;
    std::size_t near_root = 0;
    for (std::size_t i = 1; i < nodes_.size() && near_root < config_.semilocal_count; ++i)
      if ((nodes_[i].p_W - root).norm() <= config_.semilocal_radius_m + 1e-6) ++near_root;  // on the sphere counts
    local_left_ = near_root < config_.semilocal_count ? config_.semilocal_count : 0;
  }
  Vec3 s;
  if (local_left_ > 0) {
    --local_left_;
    s = root + config_.semilocal_radius_m * randomDirection(rng);
  } else {
    const double D = (box_max_W - box_min_W).norm();
    s = root + D * Vec3(2.0 * uniform01(rng) - 1.0, 2.0 * uniform01(rng) - 1.0, 2.0 * uniform01(rng) - 1.0);
  }
  // Joined to its nearest node, shortened, cropped before the first point not traversable.
  int nearest = 0;
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < nodes_.size(); ++i) {
    const double d = (nodes_[i].p_W - s).squaredNorm();
    if (d < best) {
      best = d;
      nearest = static_cast<int>(i);
    }
  }
  const Vec3 a = nodes_[static_cast<std::size_t>(nearest)].p_W;
  double L = (s - a).norm();
  if (!(L >= config_.min_path_length_m) || L < 1e-9) return -1;
  const Vec3 dir = (s - a) / L;
  L = std::min(L, config_.max_extension_range_m);
  const bool skip_start = nearest == 0 && !ok(a);
  const double step = config_.check_step_m;
  const int n = static_cast<int>(std::ceil(L / step));
  for (int i = 1; i <= n; ++i) {
    const double t = std::min(L, i * step);
    if (skip_start && t <= 2.0 * step) continue;
    if (!ok(a + t * dir)) {
      L = t - config_.crop_margin_m;
      if (L <= config_.crop_min_length_m) return -1;
      break;
    }
  }
  if (L <= config_.crop_min_length_m) return -1;
  s = a + L * dir;
  for (const EsmNode& m : nodes_)
    if ((m.p_W - s).norm() < config_.max_density_range_m) return -1;
  // The neighbours: the n_neighbors nearest within the rewire range.
  std::vector<std::pair<double, int>> near;
  for (std::size_t i = 0; i < nodes_.size(); ++i) {
    const double d = (nodes_[i].p_W - s).norm();
    if (d <= config_.max_rewire_range_m || static_cast<int>(i) == nearest) near.emplace_back(d, static_cast<int>(i));
  }
  std::sort(near.begin(), near.end());
  if (near.size() > config_.n_neighbors) near.resize(config_.n_neighbors);
  const double inv_v = 1.0 / std::max(v_max, 1e-3);
  // The parent of least cost from the root (the nearest node's segment is clear: just cropped).
  int parent = nearest;
  double parent_cost = nodes_[static_cast<std::size_t>(nearest)].cost_s + L * inv_v;
  for (const auto& [d, m] : near) {
    if (m == nearest) continue;
    const double c = nodes_[static_cast<std::size_t>(m)].cost_s + d * inv_v;
    if (c < parent_cost && segmentClear(nodes_[static_cast<std::size_t>(m)].p_W, s, ok, m == 0 && !ok(nodes_[0].p_W))) {
      parent = m;
      parent_cost = c;
    }
  }
  EsmNode fresh;
  fresh.p_W = s;
  fresh.yaw_rad = std::atan2(dir.y(), dir.x());
  evaluate(fresh);
  nodes_.push_back(fresh);
  const int idx = static_cast<int>(nodes_.size()) - 1;
  attach(idx, parent, (s - nodes_[static_cast<std::size_t>(parent)].p_W).norm() * inv_v);
  // Rewiring: a neighbour cheaper through the new node moves under it (its cost only drops).
  for (const auto& [d, m] : near) {
    if (m == 0 || m == parent) continue;
    EsmNode& nm = nodes_[static_cast<std::size_t>(m)];
    const double c = nodes_[static_cast<std::size_t>(idx)].cost_s + d * inv_v;
    if (!(c < nm.cost_s - 1e-12) || isAncestor(m, idx) || !segmentClear(s, nm.p_W, ok)) continue;
    auto& siblings = nodes_[static_cast<std::size_t>(nm.parent)].children;
    siblings.erase(std::remove(siblings.begin(), siblings.end(), m), siblings.end());
    attach(m, idx, d * inv_v);
    updateSubtree(m);
  }
  return idx;
}

void EsmTree::compact(const std::vector<char>& keep, int new_root) {
  // Breadth first from the new root: the new root is 0, parents before children.
  std::vector<int> order{new_root};
  for (std::size_t k = 0; k < order.size(); ++k)
    for (int c : nodes_[static_cast<std::size_t>(order[k])].children)
      if (keep[static_cast<std::size_t>(c)]) order.push_back(c);
  std::vector<int> index(nodes_.size(), -1);
  for (std::size_t k = 0; k < order.size(); ++k) index[static_cast<std::size_t>(order[k])] = static_cast<int>(k);
  std::vector<EsmNode> out;
  out.reserve(order.size());
  for (int old : order) {
    EsmNode n = std::move(nodes_[static_cast<std::size_t>(old)]);
    n.parent = n.parent >= 0 ? index[static_cast<std::size_t>(n.parent)] : -1;
    std::vector<int> ch;
    for (int c : n.children)
      if (keep[static_cast<std::size_t>(c)]) ch.push_back(index[static_cast<std::size_t>(c)]);
    n.children = std::move(ch);
    out.push_back(std::move(n));
  }
  nodes_ = std::move(out);
  nodes_.front().parent = -1;
}

void EsmTree::remove(int i) {
  if (i <= 0 || static_cast<std::size_t>(i) >= nodes_.size()) return;
  std::vector<char> keep(nodes_.size(), 1);
  std::vector<int> todo{i};
  while (!todo.empty()) {
    const int k = todo.back();
    todo.pop_back();
    keep[static_cast<std::size_t>(k)] = 0;
    for (int c : nodes_[static_cast<std::size_t>(k)].children) todo.push_back(c);
  }
  compact(keep, 0);
}

std::size_t EsmTree::recheck(const Traversable& ok) {
  if (nodes_.size() <= 1) return 0;
  std::vector<char> keep(nodes_.size(), 1);
  const bool root_ok = ok(nodes_.front().p_W);
  std::size_t dropped = 0;
  // Parents before children (the storage order after compact; a rewired node may sit before
  // its new parent, so walk the tree itself).
  std::vector<int> todo{0};
  while (!todo.empty()) {
    const int k = todo.back();
    todo.pop_back();
    for (int c : nodes_[static_cast<std::size_t>(k)].children) {
      if (!segmentClear(nodes_[static_cast<std::size_t>(k)].p_W, nodes_[static_cast<std::size_t>(c)].p_W, ok, k == 0 && !root_ok)) {
        std::vector<int> sub{c};
        while (!sub.empty()) {
          const int q = sub.back();
          sub.pop_back();
          keep[static_cast<std::size_t>(q)] = 0;
          ++dropped;
          for (int g : nodes_[static_cast<std::size_t>(q)].children) sub.push_back(g);
        }
      } else {
        todo.push_back(c);
      }
    }
  }
  if (dropped) compact(keep, 0);
  return dropped;
}

void EsmTree::computeValues() {
  // Children after parents in a breadth-first order; values from the leaves up.
  std::vector<int> order{0};
  for (std::size_t k = 0; k < order.size(); ++k)
    for (int c : nodes_[static_cast<std::size_t>(order[k])].children) order.push_back(c);
  for (auto it = order.rbegin(); it != order.rend(); ++it) {
    EsmNode& n = nodes_[static_cast<std::size_t>(*it)];
    n.value = *it != 0 && n.cost_s > 0.0 ? n.gain_sum / n.cost_s : 0.0;
    for (int c : n.children) n.value = std::max(n.value, nodes_[static_cast<std::size_t>(c)].value);
  }
}

int EsmTree::selectNext(std::mt19937_64& rng) const {
  const std::vector<int>& ch = nodes_.front().children;
  if (ch.empty()) return -1;
  double best = -1.0;
  for (int c : ch) best = std::max(best, nodes_[static_cast<std::size_t>(c)].value);
  std::vector<int> ties;
  for (int c : ch)
    if (nodes_[static_cast<std::size_t>(c)].value >= best - 1e-12 * std::max(1.0, best)) ties.push_back(c);
  return ties[static_cast<std::size_t>(uniformBelow(rng, ties.size()))];
}

void EsmTree::commit(int child, const Traversable& ok, double v_max) {
  if (child <= 0 || static_cast<std::size_t>(child) >= nodes_.size() || nodes_[static_cast<std::size_t>(child)].parent != 0)
    throw InvalidArgument("esm tree: commit of a node that is not a child of the root");
  const double inv_v = 1.0 / std::max(v_max, 1e-3);
  std::vector<char> keep(nodes_.size(), 0);
  auto mark = [&](int from) {
    std::vector<int> todo{from};
    while (!todo.empty()) {
      const int k = todo.back();
      todo.pop_back();
      keep[static_cast<std::size_t>(k)] = 1;
      for (int c : nodes_[static_cast<std::size_t>(k)].children) todo.push_back(c);
    }
  };
  // The committed node is the root from now on: costs and gain sums from it (it counts none).
  auto& root_children = nodes_.front().children;
  root_children.erase(std::remove(root_children.begin(), root_children.end(), child), root_children.end());
  {
    EsmNode& r = nodes_[static_cast<std::size_t>(child)];
    r.parent = -1;
    r.gain = 0.0;
    r.segment_cost_s = 0.0;
    r.cost_s = 0.0;
    r.gain_sum = 0.0;
    r.value = 0.0;
  }
  updateSubtree(child);
  mark(child);
  if (config_.rewire_root) {
    std::vector<int> pending = nodes_.front().children;
    for (bool moved = true; moved && !pending.empty();) {
      moved = false;
      for (auto it = pending.begin(); it != pending.end();) {
        const Vec3 c = nodes_[static_cast<std::size_t>(*it)].p_W;
        std::vector<std::pair<double, int>> near;
        for (std::size_t i = 0; i < nodes_.size(); ++i) {
          if (!keep[i]) continue;
          const double d = (nodes_[i].p_W - c).norm();
          if (d <= config_.max_rewire_range_m) near.emplace_back(d, static_cast<int>(i));
        }
        std::sort(near.begin(), near.end());
        if (near.size() > config_.n_neighbors) near.resize(config_.n_neighbors);
        int best = -1;
        double best_cost = std::numeric_limits<double>::infinity();
        for (const auto& [d, m] : near) {
          const double cost = nodes_[static_cast<std::size_t>(m)].cost_s + d * inv_v;
          if (cost < best_cost && segmentClear(nodes_[static_cast<std::size_t>(m)].p_W, c, ok)) {
            best = m;
            best_cost = cost;
          }
        }
        if (best < 0) {
          ++it;
          continue;
        }
        attach(*it, best, (c - nodes_[static_cast<std::size_t>(best)].p_W).norm() * inv_v);
        updateSubtree(*it);
        mark(*it);
        it = pending.erase(it);
        moved = true;
      }
    }
    if (!pending.empty()) {
      // The rest hangs under the old root, put back as a child of the new one (the segment
      // just flown, backwards).
      EsmNode back;
      back.p_W = nodes_.front().p_W;
      back.yaw_rad = nodes_.front().yaw_rad;
      back.evaluated_version = nodes_.front().evaluated_version;
      nodes_.push_back(back);
      keep.push_back(1);
      const int b = static_cast<int>(nodes_.size()) - 1;
      attach(b, child, (back.p_W - nodes_[static_cast<std::size_t>(child)].p_W).norm() * inv_v);
      for (int q : pending) {
        attach(q, b, (nodes_[static_cast<std::size_t>(q)].p_W - back.p_W).norm() * inv_v);
        mark(q);
      }
      updateSubtree(b);
    }
  }
  keep[0] = 0;  // the old root
  compact(keep, child);
  check_local_ = true;
}

// ---- the planner loop --------------------------------------------------------------------------

void EsmPlannerConfig::validate() const {
  tree.validate();
  gain.validate();
  const char* who = "esm planner";
  requireInRange(who, "expand_batch", static_cast<double>(expand_batch), 1.0, 10000.0, "");
  requireInRange(who, "maximum_tries", static_cast<double>(maximum_tries), 1.0, 1e6, "");
  requireInRange(who, "grow_period_s", grow_period_s, 1e-3, 10.0, "s");
  requireInRange(who, "update_range_m", update_range_m, 0.0, 100.0, "m (0: everywhere)");
  requireInRange(who, "max_reevaluations", static_cast<double>(max_reevaluations), 0.0, 1e6, "");
  requireInRange(who, "termination_iterations", static_cast<double>(termination_iterations), 1.0, 1e6, "");
  requireInRange(who, "stack_size", static_cast<double>(stack_size), 0.0, 1000.0, "");
  requireInRange(who, "rotate_rad", rotate_rad, 1e-3, kTwoPi, "rad");
  requireInRange(who, "clearing_radius_m", clearing_radius_m, 0.0, 10.0, "m");
}

const char* EsmPlannerConfig::keys() {
  return "max_extension_range_m, min_path_length_m, crop_margin_m, crop_min_length_m, max_density_range_m, n_neighbors, "
         "max_rewire_range_m, semilocal_count, semilocal_radius_m, n_directions, n_sections_fov, downsampling, ray_length_m, "
         "frontier_voxel_weight, new_voxel_weight, min_impact_factor, checking_distance_voxels, impact_reference_m, "
         "expand_batch, maximum_tries, grow_period_s, update_range_m, max_reevaluations, termination_iterations, rewire_root, stack_size, "
         "rotate_rad, clearing_radius_m";
}

bool EsmPlannerConfig::parse(const std::string& who, const std::string& key, const std::string& value) {
  auto num = [&] { return parseSettingNumber(who, key, value); };
  auto count = [&] { return parseSettingCount(who, key, value); };
  auto integer = [&] {
    const std::size_t c = count();
    if (c > 1000000) throw InvalidArgument(who + ": " + key + " = " + value + " is too large");
    return static_cast<int>(c);
  };
  if (key == "max_extension_range_m") tree.max_extension_range_m = num();
  else if (key == "min_path_length_m") tree.min_path_length_m = num();
  else if (key == "crop_margin_m") tree.crop_margin_m = num();
  else if (key == "crop_min_length_m") tree.crop_min_length_m = num();
  else if (key == "max_density_range_m") tree.max_density_range_m = num();
  else if (key == "n_neighbors") tree.n_neighbors = count();
  else if (key == "max_rewire_range_m") tree.max_rewire_range_m = num();
  else if (key == "semilocal_count") tree.semilocal_count = count();
  else if (key == "semilocal_radius_m") tree.semilocal_radius_m = num();
  else if (key == "n_directions") gain.n_directions = integer();
  else if (key == "n_sections_fov") gain.n_sections_fov = integer();
  else if (key == "downsampling") gain.downsampling = num();
  else if (key == "ray_length_m") gain.ray_length_m = num();
  else if (key == "frontier_voxel_weight") gain.frontier_voxel_weight = num();
  else if (key == "new_voxel_weight") gain.new_voxel_weight = num();
  else if (key == "min_impact_factor") gain.min_impact_factor = num();
  else if (key == "checking_distance_voxels") gain.checking_distance_voxels = integer();
  else if (key == "impact_reference_m") gain.impact_reference_m = num();
  else if (key == "expand_batch") expand_batch = count();
  else if (key == "maximum_tries") maximum_tries = count();
  else if (key == "grow_period_s") grow_period_s = num();
  else if (key == "update_range_m") update_range_m = num();
  else if (key == "max_reevaluations") max_reevaluations = count();
  else if (key == "termination_iterations") termination_iterations = count();
  else if (key == "rewire_root") tree.rewire_root = parseSettingSwitch(who, key, value);
  else if (key == "stack_size") stack_size = count();
  else if (key == "rotate_rad") rotate_rad = num();
  else if (key == "clearing_radius_m") clearing_radius_m = num();
  else return false;
  return true;
}

EsmPlanner::EsmPlanner(std::string name, const EsmPlannerConfig& config)
    : name_(std::move(name)), config_(config), tree_(config.tree), gain_(config.gain) {
  config_.validate();
}

std::size_t EsmPlanner::grow(const PlanningContext& ctx, std::mt19937_64& rng) {
  const OccupancyMap& map = *ctx.map;
  Clearance clearance(ctx, config_.clearing_radius_m);
  const EsmTree::Traversable ok = [&](const Vec3& p) { return clearance(p); };
  const bool timed = !ctx.budget.deterministic();
  const auto t0 = std::chrono::steady_clock::now();
  auto spent = [&] {
    return timed && std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() >= ctx.budget.time_s;
  };
  const std::uint64_t version = map.version();
  const EsmTree::Evaluate evaluate = [&](EsmNode& n) {
    const EsmView v = gain_.evaluate(map, ctx.camera, n.p_W, n.yaw_rad);
    n.gain = v.gain;
    n.yaw_rad = v.yaw_rad;
    n.evaluated_version = version;
  };
  // Stale gains near the vehicle: the map changed within a ray's length of the node since its
  // gain was computed (one region per version, shared by the nodes of that version). When
  // nothing near has gain any more, the stale gains farther out too (decisions.md, "ESM").
  const double reach = (gain_.config().ray_length_m > 0.0 ? gain_.config().ray_length_m : ctx.camera.d_max_m) + map.resolution();
  std::map<std::uint64_t, IndexBox> changed;
  auto staleWithin = [&](double range) {
    std::vector<std::pair<double, int>> stale;
    for (std::size_t i = 1; i < tree_.size(); ++i) {
      const EsmNode& n = tree_.node(static_cast<int>(i));
      if (n.evaluated_version >= version) continue;
      const double d = (n.p_W - ctx.p_W).norm();
      if (range > 0.0 && d > range) continue;
      auto it = changed.find(n.evaluated_version);
      if (it == changed.end()) it = changed.emplace(n.evaluated_version, map.changedRegionSince(n.evaluated_version)).first;
      const IndexBox& box = it->second;
      if (box.empty()) continue;
      const Vec3 lo = map.origin_W() + box.min.cast<double>() * map.resolution();
      const Vec3 hi = map.origin_W() + box.max.cast<double>() * map.resolution();
      if ((n.p_W.cwiseMax(lo).cwiseMin(hi) - n.p_W).norm() > reach) continue;
      stale.emplace_back(d, static_cast<int>(i));
    }
    std::sort(stale.begin(), stale.end());
    return stale;
  };
  std::size_t redone = 0;
  auto redo = [&](const std::vector<std::pair<double, int>>& stale) {
    for (const auto& [d, i] : stale) {
      if (redone >= config_.max_reevaluations || spent()) break;
      evaluate(tree_.mutableNode(i));
      ++redone;
    }
  };
  redo(staleWithin(config_.update_range_m));
  if (config_.update_range_m > 0.0) {
    bool near_gain = false;
    for (std::size_t i = 1; i < tree_.size() && !near_gain; ++i) {
      const EsmNode& n = tree_.node(static_cast<int>(i));
      near_gain = n.gain > 0.0 && (n.p_W - ctx.p_W).norm() <= config_.update_range_m;
    }
    if (!near_gain) redo(staleWithin(0.0));
  }
  if (redone) tree_.updateSubtree(0);  // gains changed: the sums along the paths follow
  std::size_t added = 0;
  for (std::size_t b = 0; b < config_.expand_batch && !spent(); ++b) {
    for (std::size_t t = 0; t < config_.maximum_tries; ++t) {
      const int idx = tree_.expand(rng, map.config().box_min_W, map.config().box_max_W, ctx.limits.v_max, ok, evaluate);
      if (idx >= 0) {
        ++added;
        break;
      }
      if (spent()) break;
    }
  }
  return added;
}

PlanResult EsmPlanner::backtrack(const PlanningContext& ctx, const Vec3& p0, double yaw0) {
  PlanResult result;
  std::ostringstream why;
  if (!stack_.empty()) {
    // RotateReverse: the last segment flown, backwards, turned round.
    const Vec3 back = stack_.back();
    stack_.pop_back();
    const double yaw = wrapPi(yaw0 + kPi);
    PathTrajectory pt = pathToTrajectory({p0, back}, {yaw0, yaw}, yaw, ctx, config_.trajectory);
    if (pt.ok) {
      result.status = PlanResult::Status::kPlanned;
      result.trajectory = std::move(pt.trajectories);
      result.path_W = {p0, back};
      result.yaw_rad = pt.yaw_rad;
      result.replan_period_s = config_.grow_period_s;
      result.reason = "no segment to fly from here: back along the last one, turned round";
      tree_.reset(back, yaw);
      return result;
    }
    why << " (back along the last segment: " << pt.error << ")";
  }
  // Else a turn on the spot, in two legs.
  const double y0 = yaw0, y1 = yaw0 + 0.5 * config_.rotate_rad, y2 = yaw0 + config_.rotate_rad;
  try {
    result.trajectory.push_back(MinSnapTrajectory::plan({p0, p0, p0}, {y0, y1, y2}, ctx.limits, config_.trajectory));
  } catch (const std::exception& e) {
    result.status = PlanResult::Status::kFailed;
    result.reason = std::string("no segment to fly from here and no turn on the spot: ") + e.what();
    return result;
  }
  result.status = PlanResult::Status::kPlanned;
  result.path_W = {p0};
  result.yaw_rad = {wrapPi(y2)};
  result.replan_period_s = config_.grow_period_s;
  result.reason = "no segment to fly from here: a turn on the spot" + why.str();
  tree_.reset(p0, wrapPi(y2));
  return result;
}

PlanResult EsmPlanner::plan(const PlanningContext& ctx) {
  ctx.validate();
  const OccupancyMap& map = *ctx.map;
  std::mt19937_64 rng(subSeed(ctx.seed, 21));
  Clearance clearance(ctx, config_.clearing_radius_m);
  const EsmTree::Traversable ok = [&](const Vec3& p) { return clearance(p); };
  PlanResult result;
  if (ctx.in_flight) {
    // Flying the committed segment: the tree (rooted at its end) grows meanwhile.
    std::size_t dropped = 0, added = 0;
    if (!tree_.empty()) {
      dropped = tree_.recheck(ok);
      added = grow(ctx, rng);
    }
    result.status = PlanResult::Status::kContinue;
    result.replan_period_s = config_.grow_period_s;
    result.goals_considered = tree_.size();
    result.reason = "growing the tree while flying: " + std::to_string(tree_.size()) + " nodes (" + std::to_string(added) +
                    " added, " + std::to_string(dropped) + " dropped)";
    return result;
  }
  const Vec3 p0 = ctx.p_W;
  const double yaw0 = ctx.yaw_rad;
  // The root is where the vehicle waits: the committed segment's end, unless it was stopped
  // elsewhere (a safety stop, a hold) or this is the first iteration.
  if (tree_.empty() || (tree_.root().p_W - p0).norm() > 0.25) {
    tree_.reset(p0, yaw0);
    stack_.clear();
  } else {
    tree_.mutableNode(0).p_W = p0;  // within a few centimetres of it
  }
  const std::size_t dropped = tree_.recheck(ok);
  const std::size_t added = grow(ctx, rng);
  tree_.computeValues();
  bool any_gain = false;
  for (std::size_t i = 1; i < tree_.size() && !any_gain; ++i) any_gain = tree_.node(static_cast<int>(i)).gain > 0.0;
  quiet_iterations_ = any_gain ? 0 : quiet_iterations_ + 1;
  if (quiet_iterations_ >= config_.termination_iterations) {
    result.status = PlanResult::Status::kExplorationComplete;
    result.goals_considered = tree_.size();
    result.reason = "no node of the tree (" + std::to_string(tree_.size()) + ") has seen anything for " +
                    std::to_string(quiet_iterations_) + " iterations in a row";
    return result;
  }
  for (int attempt = 0; attempt < 4; ++attempt) {
    const int child = tree_.selectNext(rng);
    if (child < 0) return backtrack(ctx, p0, yaw0);
    const EsmNode n = tree_.node(child);
    PathTrajectory pt = pathToTrajectory({p0, n.p_W}, {yaw0, n.yaw_rad}, n.yaw_rad, ctx, config_.trajectory);
    if (!pt.ok) {
      tree_.remove(child);
      tree_.computeValues();
      continue;
    }
    result.status = PlanResult::Status::kPlanned;
    result.trajectory = std::move(pt.trajectories);
    result.path_W = {p0, n.p_W};
    result.yaw_rad = pt.yaw_rad;
    result.replan_period_s = config_.grow_period_s;
    result.predicted_gain_m3 = n.gain * std::pow(map.resolution(), 3);
    result.gain_per_s = n.value;
    result.goals_considered = tree_.size();
    GoalEvaluation ev;
    ev.goal_W = n.p_W;
    ev.path_found = true;
    ev.exact = true;
    ev.view_W = n.p_W;
    ev.gain_m3 = result.predicted_gain_m3;
    for (const MinSnapTrajectory& t : result.trajectory) ev.time_s += t.duration();
    ev.gain_per_s = n.value;
    result.evaluations.push_back(ev);
    std::ostringstream os;
    os << "segment of " << (n.p_W - p0).norm() << " m to a node of gain " << n.gain << ", value " << n.value << " (tree of "
       << tree_.size() << " nodes, " << added << " added, " << dropped << " dropped)";
    result.reason = os.str();
    stack_.push_back(p0);
    if (stack_.size() > config_.stack_size) stack_.erase(stack_.begin());
    tree_.commit(child, ok, ctx.limits.v_max);
    return result;
  }
  result.status = PlanResult::Status::kFailed;
  result.goals_considered = tree_.size();
  result.reason = "no trajectory along the best segments of the tree (" + std::to_string(tree_.size()) + " nodes)";
  return result;
}

}  // namespace voxplore
