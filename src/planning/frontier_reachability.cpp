#include "voxplore/planning/frontier_reachability.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "voxplore/core/error.hpp"
#include "voxplore/core/validation.hpp"
#include "voxplore/core/voxel_ray_walk.hpp"

namespace voxplore {

void FrontierReachabilityConfig::validate() const {
  requireInRangeOpenLow("frontier_reachability", "collision_radius_m", collision_radius_m, 0.0, 10.0, "m");
  requireInRangeOpenLow("frontier_reachability", "access_radius_m", access_radius_m, 0.0, 50.0, "m");
  requireInRange("frontier_reachability", "start_recovery_radius_m", start_recovery_radius_m, 0.0, 5.0, "m");
  requireInRange("frontier_reachability", "traversed_clearance_m", traversed_clearance_m, 0.0, 10.0, "m");
  requireInRange("frontier_reachability", "passage_clearance_m", passage_clearance_m, 0.0, 10.0, "m");
}

FrontierReachability::FrontierReachability(const FrontierReachabilityConfig& config) : config_(config) {
  config_.validate();
}

FrontierReachabilityConfig FrontierReachabilityConfig::forPlanner(double collision_radius_m, double resolution_m,
                                                                  double d_max_m, double access_radius_m,
                                                                  double passage_clearance_m, double traversed_clearance_m,
                                                                  double start_recovery_radius_m,
                                                                  bool box_faces_are_obstacles) {
  FrontierReachabilityConfig rc;
  rc.collision_radius_m = collision_radius_m;
  rc.passage_clearance_m = passage_clearance_m > 0.0 ? passage_clearance_m
                                                      : std::max(collision_radius_m - resolution_m, 0.5 * collision_radius_m);
  rc.access_radius_m = access_radius_m > 0.0 ? access_radius_m : 0.5 * d_max_m;
  rc.start_recovery_radius_m = start_recovery_radius_m;
  rc.box_faces_are_obstacles = box_faces_are_obstacles;
  rc.traversed_clearance_m = traversed_clearance_m > 0.0 ? traversed_clearance_m : rc.passage_clearance_m;
  return rc;
}

void FrontierReachability::setConfig(const FrontierReachabilityConfig& config) {
  config.validate();
  config_ = config;
  valid_ = false;
}

double FrontierReachability::passageRadius() const {
  return config_.passage_clearance_m > 0.0 ? std::min(config_.passage_clearance_m, config_.collision_radius_m)
                                           : config_.collision_radius_m;
}

bool FrontierReachability::clearOf(std::size_t linear, double radius) const {
  if (!(field_->distance(linear) >= radius)) return false;
  if (!config_.box_faces_are_obstacles) return true;
  return map_->boxClearance(map_->voxelCenter_W(map_->indexOf(linear))) >= radius;
}

bool FrontierReachability::traversedPose(std::size_t linear) const {
  return !traversed_.empty() && traversed_[linear] && map_->voxel(linear).state == VoxelState::kFree &&
         field_->distance(linear) >= config_.traversed_clearance_m;
}

bool FrontierReachability::isPose(std::size_t linear) const {
  return clearOf(linear, passageRadius()) || traversedPose(linear);
}
bool FrontierReachability::isAccessPose(std::size_t linear) const { return isClearPose(linear) || traversedPose(linear); }
bool FrontierReachability::isClearPose(std::size_t linear) const { return clearOf(linear, config_.collision_radius_m); }

const ReachabilityStats& FrontierReachability::update(const OccupancyMap& map, const DistanceField& field,
                                                      const Vec3& p_W) {
  if (!p_W.allFinite()) throw InvalidArgument("frontier reachability: the vehicle position is not finite");
  if (field.empty() || field.dims() != map.dims() || field.mapVersion() != map.version()) {
    std::ostringstream os;
    os << "frontier reachability: the distance field (map version " << field.mapVersion() << ", "
       << field.dims().transpose() << " voxels) is not up to date with the map (version " << map.version() << ", "
       << map.dims().transpose() << " voxels)";
    throw InvalidArgument(os.str());
  }
  if (traversed_dims_ != map.dims()) {
    traversed_.clear();
    traversed_dims_ = map.dims();
    traversed_count_ = 0;
  }
  const Index3 sv = map.voxelAt(p_W);
  const std::size_t start_voxel = map.contains(sv) ? map.linearIndex(sv) : std::numeric_limits<std::size_t>::max();
  map_ = &map;
  field_ = &field;
  start_W_ = p_W;
  if (valid_ && cached_map_ == &map && map_version_ == map.version() && field_version_ == field.mapVersion() &&
      start_voxel_ == start_voxel) {
    stats_.recomputed = false;
    return stats_;
  }
  cached_map_ = &map;
  map_version_ = map.version();
  field_version_ = field.mapVersion();
  start_voxel_ = start_voxel;
  search();
  valid_ = true;
  stats_.recomputed = true;
  return stats_;
}

void FrontierReachability::search() {
  const OccupancyMap& map = *map_;
  const std::size_t n = map.numVoxels();
  const Index3 dims = map.dims();
  const double r = map.resolution();
  const std::ptrdiff_t sx = 1, sy = dims.x(), sz = static_cast<std::ptrdiff_t>(dims.x()) * dims.y();
  pose_steps_.assign(n, kUnreached);
  access_steps_.assign(n, kUnreached);
  frontier_steps_.clear();
  seeds_.clear();
  stats_ = ReachabilityStats{};
  stats_.frontiers = map.numFrontiers();

  // Seeds: the vehicle's voxel, or the poses near it a straight line reaches (recovery).
  // A start voxel that is a pose only because it was flown through may lead nowhere (its
  // neighbours too close to unknown space): the recovery seeds join it.
  const Index3 sv = map.voxelAt(start_W_);
  const bool start_pose = map.contains(sv) && isPose(map.linearIndex(sv));
  if (start_pose) seeds_.emplace_back(map.linearIndex(sv), 0.0);
  if (!(start_pose && isClearPose(map.linearIndex(sv))) && config_.start_recovery_radius_m > 0.0) {
    const double R = config_.start_recovery_radius_m;
    Index3 lo = map.voxelAt(start_W_ - Vec3::Constant(R)), hi = map.voxelAt(start_W_ + Vec3::Constant(R));
    for (int a = 0; a < 3; ++a) {
      lo[a] = std::max(lo[a], 0);
      hi[a] = std::min(hi[a], dims[a] - 1);
    }
    const Vec3 q0 = (start_W_ - map.origin_W()) / r;
    // The straight line to a seed never comes closer to an occupied voxel than the vehicle
    // already is (nor than a passage allows): it leaves the unseen space right above or under
    // a hovering camera (unknown voxels do not count), it does not thread a door diagonally
    // past a jamb. Near-occupied voxels of the search cube are marked once.
    const double keep = passageRadius();
    const int grow = static_cast<int>(std::ceil(keep / r));
    Index3 glo = lo - Index3::Constant(grow), ghi = hi + Index3::Constant(grow);
    for (int a = 0; a < 3; ++a) {
      glo[a] = std::max(glo[a], 0);
      ghi[a] = std::min(ghi[a], dims[a] - 1);
    }
    // The vehicle outside the grid: an empty cube, no seeds.
    const bool inside = (hi.array() >= lo.array()).all();
    const Index3 gd = inside ? Index3(ghi - glo + Index3::Ones()) : Index3::Zero();
    auto local = [&](const Index3& v) {
      return static_cast<std::size_t>(v.x() - glo.x()) +
             static_cast<std::size_t>(gd.x()) * (static_cast<std::size_t>(v.y() - glo.y()) +
                                                 static_cast<std::size_t>(gd.y()) * static_cast<std::size_t>(v.z() - glo.z()));
    };
    // Squared distance (voxel units) to the nearest occupied voxel within `grow`, per voxel.
    std::vector<int> occ_d2(static_cast<std::size_t>(gd.x()) * gd.y() * gd.z(), std::numeric_limits<int>::max());
    for (int z = glo.z(); inside && z <= ghi.z(); ++z)
      for (int y = glo.y(); y <= ghi.y(); ++y)
        for (int x = glo.x(); x <= ghi.x(); ++x) {
          if (map.state(Index3(x, y, z)) != VoxelState::kOccupied) continue;
          for (int dz = -grow; dz <= grow; ++dz)
            for (int dy = -grow; dy <= grow; ++dy)
              for (int dx = -grow; dx <= grow; ++dx) {
                const Index3 v(x + dx, y + dy, z + dz);
                if ((v.array() < glo.array()).any() || (v.array() > ghi.array()).any()) continue;
                int& d2 = occ_d2[local(v)];
                d2 = std::min(d2, dx * dx + dy * dy + dz * dz);
              }
        }
    auto occupiedDistance = [&](const Index3& v) {  // metres, capped at `keep` + one voxel
      const int d2 = occ_d2[local(v)];
      return d2 == std::numeric_limits<int>::max() ? keep + r : std::sqrt(static_cast<double>(d2)) * r;
    };
    const double line_clearance = std::min(inside && map.contains(sv) ? occupiedDistance(sv) : 0.0, keep);
    for (int z = lo.z(); z <= hi.z(); ++z)
      for (int y = lo.y(); y <= hi.y(); ++y)
        for (int x = lo.x(); x <= hi.x(); ++x) {
          const Index3 c(x, y, z);
          const std::size_t i = map.linearIndex(c);
          const double d = (map.voxelCenter_W(c) - start_W_).norm();
          if (!(d <= R) || !isPose(i) || (start_pose && c == sv)) continue;
          const Vec3 q1 = c.cast<double>() + Vec3::Constant(0.5);
          const bool clear = walkSegmentVoxels(q0, q1, SupercoverTies{1e-9}, [&](const Index3& v, double) {
            if (v == sv) return true;
            if (!map.contains(v) || map.state(v) == VoxelState::kOccupied) return false;
            if ((v.array() < glo.array()).any() || (v.array() > ghi.array()).any()) return true;
            return !(occupiedDistance(v) < line_clearance - 1e-6);
          });
          if (clear) seeds_.emplace_back(i, d);
        }
  }
  stats_.start_found = !seeds_.empty();
  if (seeds_.empty()) return;
  // Per axis, the voxel coordinates whose centres keep the passage radius (in_box) and the
  // full radius (in_box_full) from both box faces (the same arithmetic as clearOf()).
  const DistanceField& field = *field_;
  const double R = passageRadius();
  const double R_full = config_.collision_radius_m;
  const double Rt = config_.traversed_clearance_m;
  const bool passages = R < R_full;
  const std::uint8_t* traversed = traversed_.empty() ? nullptr : traversed_.data();
  std::vector<std::uint8_t> in_box[3], in_box_full[3];
  for (int a = 0; a < 3; ++a) {
    in_box[a].assign(static_cast<std::size_t>(dims[a]), 1);
    in_box_full[a].assign(static_cast<std::size_t>(dims[a]), 1);
    if (!config_.box_faces_are_obstacles) continue;
    for (int i = 0; i < dims[a]; ++i) {
      Index3 v = Index3::Zero();
      v[a] = i;
      const double c = map.voxelCenter_W(v)[a];
      const double to_box = std::min(c - map.config().box_min_W[a], map.config().box_max_W[a] - c);
      in_box[a][static_cast<std::size_t>(i)] = to_box >= R;
      in_box_full[a][static_cast<std::size_t>(i)] = to_box >= R_full;
    }
  }

  // Every voxel's class, in one sweep through memory: 0 not a pose, 1 a passage voxel
  // (isPose() only), 2 an access pose (isAccessPose(): the full clearance or flown through).
  // The waves then read one byte per neighbour.
  cls_.resize(n);
  {
    const float* dist = field.data().data();
    std::size_t i = 0;
    for (int z = 0; z < dims.z(); ++z)
      for (int y = 0; y < dims.y(); ++y) {
        const bool yz = in_box[1][static_cast<std::size_t>(y)] && in_box[2][static_cast<std::size_t>(z)];
        const bool yz_full = in_box_full[1][static_cast<std::size_t>(y)] && in_box_full[2][static_cast<std::size_t>(z)];
        for (int x = 0; x < dims.x(); ++x, ++i) {
          const float d = dist[i];
          const bool flown = traversed && traversed[i] && d >= Rt && map.voxel(i).state == VoxelState::kFree;
          if (flown || (d >= R_full && yz_full && in_box_full[0][static_cast<std::size_t>(x)])) cls_[i] = 2;
          else cls_[i] = d >= R && yz && in_box[0][static_cast<std::size_t>(x)] ? 1 : 0;
        }
      }
  }

  // Wave 1: shortest paths over poses, face neighbours, by Dial's bucket queue. Entering a
  // voxel with the full clearance (or flown through) costs one step, a passage voxel
  // kPassageStepCost: a narrow way is taken only when the wide one is that much longer. A
  // seed enters at the step of its recovery distance (ceil(d / r)), so costs stay an upper
  // bound of the path length in voxels. Without passages this is a breadth-first wave.
  std::stable_sort(seeds_.begin(), seeds_.end(),
                   [](const auto& a, const auto& b) { return a.second < b.second; });
  auto seedStep = [r](double d) { return static_cast<std::uint32_t>(std::ceil(d / r - 1e-9)); };
  passage_step_cost_ = passages ? kPassageStepCost : 1;
  const std::uint32_t K = passage_step_cost_;
  std::vector<std::vector<std::uint32_t>> bucket(K + 1);
  std::size_t pending = 0, next_seed = 0;
  auto relax = [&](std::size_t j, std::uint32_t d) {
    if (d >= pose_steps_[j]) return;
    pose_steps_[j] = d;
    bucket[d % (K + 1)].push_back(static_cast<std::uint32_t>(j));
    ++pending;
  };
  std::vector<std::uint32_t> queue;  // reached poses, in the order they were settled
  queue.reserve(1024);
  const std::uint8_t* cls = cls_.data();
  for (std::uint32_t d = 0; pending > 0 || next_seed < seeds_.size(); ++d) {
    if (pending == 0) d = std::max(d, seedStep(seeds_[next_seed].second));
    while (next_seed < seeds_.size() && seedStep(seeds_[next_seed].second) <= d) {
      relax(seeds_[next_seed].first, seedStep(seeds_[next_seed].second));
      ++next_seed;
    }
    // Entries pushed while this bucket is read cost d + 1 .. d + K: other buckets.
    std::vector<std::uint32_t>& level = bucket[d % (K + 1)];
    for (std::size_t h = 0; h < level.size(); ++h) {
      const std::uint32_t cur = level[h];
      --pending;
      if (pose_steps_[cur] != d) continue;  // settled earlier at a lower cost
      queue.push_back(cur);
      const Index3 c = map.indexOf(cur);
      for (int a = 0; a < 3; ++a) {
        const std::ptrdiff_t s = a == 0 ? sx : (a == 1 ? sy : sz);
        for (int sgn = -1; sgn <= 1; sgn += 2) {
          const int nc = c[a] + sgn;
          if (nc < 0 || nc >= dims[a]) continue;
          const std::size_t j = static_cast<std::size_t>(static_cast<std::ptrdiff_t>(cur) + sgn * s);
          if (pose_steps_[j] <= d + 1 || cls[j] == 0) continue;
          relax(j, d + (cls[j] == 2 ? 1 : K));
        }
      }
    }
    level.clear();
  }
  stats_.poses = queue.size();

  // Wave 2: from every reached access pose at once, through known-free voxels, 26 neighbours,
  // up to the access radius in Chebyshev steps; a voxel's steps are its breadth-first
  // distance from the nearest such pose. Its sources are the reached poses with the full
  // clearance (or flown through; without passages, every reached pose): a voxel of a narrow
  // passage is crossed on the way, never a place to stop and look from. The wave runs on bit
  // sets of the whole grid, one bit per voxel: the voxels reached after s steps are those
  // after s − 1, dilated by the 3 × 3 × 3 cube (three one-voxel shifts per axis) and kept
  // where known free. A step costs a few passes over n / 64 words, whatever the number of
  // voxels it reaches.
  const auto max_steps = static_cast<std::uint32_t>(std::floor(config_.access_radius_m / r + 1e-9));
  max_steps_ = max_steps;
  const std::size_t W = (n + 63) / 64;
  prepareMasks();
  reached_.assign(W, 0);
  free_.assign(W, 0);
  dil_a_.resize(W);
  dil_b_.resize(W);
  {
    const Voxel* voxels = map.voxels().data();
    for (std::size_t i = 0; i < n; ++i)
      if (voxels[i].state == VoxelState::kFree) free_[i >> 6] |= std::uint64_t{1} << (i & 63);
  }
  for (std::uint32_t p : queue) {
    if (cls_[p] != 2) continue;
    access_steps_[p] = 0;
    reached_[p >> 6] |= std::uint64_t{1} << (p & 63);
  }
  // out |= (in shifted by k voxels: bit i − k to bit i) & mask (nullptr: no mask).
  auto orShifted = [W](const std::uint64_t* in, std::uint64_t* out, std::ptrdiff_t k, const std::uint64_t* mask) {
    const std::size_t m = static_cast<std::size_t>(k < 0 ? -k : k), q = m >> 6, rb = m & 63;
    for (std::size_t w = 0; w < W; ++w) {
      std::uint64_t v = 0;
      if (k > 0) {
        if (w >= q) v = in[w - q] << rb;
        if (rb && w >= q + 1) v |= in[w - q - 1] >> (64 - rb);
      } else {
        if (w + q < W) v = in[w + q] >> rb;
        if (rb && w + q + 1 < W) v |= in[w + q + 1] << (64 - rb);
      }
      out[w] |= mask ? v & mask[w] : v;
    }
  };
  const std::ptrdiff_t X = dims.x(), XY = static_cast<std::ptrdiff_t>(dims.x()) * dims.y();
  for (std::uint32_t step = 1; step <= max_steps; ++step) {
    std::copy(reached_.begin(), reached_.end(), dil_a_.begin());
    orShifted(reached_.data(), dil_a_.data(), 1, not_x_first_.data());
    orShifted(reached_.data(), dil_a_.data(), -1, not_x_last_.data());
    std::copy(dil_a_.begin(), dil_a_.end(), dil_b_.begin());
    orShifted(dil_a_.data(), dil_b_.data(), X, not_y_first_.data());
    orShifted(dil_a_.data(), dil_b_.data(), -X, not_y_last_.data());
    std::copy(dil_b_.begin(), dil_b_.end(), dil_a_.begin());
    orShifted(dil_b_.data(), dil_a_.data(), XY, nullptr);
    orShifted(dil_b_.data(), dil_a_.data(), -XY, nullptr);
    bool grew = false;
    for (std::size_t w = 0; w < W; ++w) {
      std::uint64_t fresh = dil_a_[w] & free_[w] & ~reached_[w];
      if (!fresh) continue;
      grew = true;
      reached_[w] |= fresh;
      for (; fresh; fresh &= fresh - 1) access_steps_[(w << 6) + static_cast<std::size_t>(__builtin_ctzll(fresh))] = step;
    }
    if (!grew) break;
  }
  // Every frontier's fewest access steps (of its face neighbours), once: the queries that
  // follow read this list; access poses are found when asked for.
  for (std::size_t f : map.frontierIndices()) {
    const std::uint32_t steps = frontierSteps(f);
    frontier_steps_.emplace_back(f, steps);
    if (steps != kUnreached) ++stats_.reachable_frontiers;
  }
}

void FrontierReachability::prepareMasks() {
  const Index3 d = map_->dims();
  if (mask_dims_ == d && !not_x_first_.empty()) return;
  mask_dims_ = d;
  const std::size_t n = map_->numVoxels(), W = (n + 63) / 64;
  for (auto* m : {&not_x_first_, &not_x_last_, &not_y_first_, &not_y_last_}) m->assign(W, 0);
  std::size_t i = 0;
  for (int z = 0; z < d.z(); ++z)
    for (int y = 0; y < d.y(); ++y)
      for (int x = 0; x < d.x(); ++x, ++i) {
        const std::uint64_t bit = std::uint64_t{1} << (i & 63);
        if (x != 0) not_x_first_[i >> 6] |= bit;
        if (x != d.x() - 1) not_x_last_[i >> 6] |= bit;
        if (y != 0) not_y_first_[i >> 6] |= bit;
        if (y != d.y() - 1) not_y_last_[i >> 6] |= bit;
      }
}

void FrontierReachability::addTraversed(const OccupancyMap& map, const std::vector<Vec3>& track_W) {
  if (traversed_dims_ != map.dims()) {
    traversed_.clear();
    traversed_dims_ = map.dims();
    traversed_count_ = 0;
  }
  if (traversed_.empty()) traversed_.assign(map.numVoxels(), 0);
  const std::size_t before = traversed_count_;
  auto mark = [&](const Index3& v) {
    if (!map.contains(v)) return;
    std::uint8_t& t = traversed_[map.linearIndex(v)];
    if (!t) ++traversed_count_;
    t = 1;
  };
  const Vec3* prev = nullptr;
  const Vec3 grid_hi = map.dims().cast<double>() + Vec3::Ones();
  for (const Vec3& p : track_W) {
    const Vec3 q = (p - map.origin_W()) / map.resolution();
    // Outside the grid (or not finite): not a flown voxel of this map.
    if (!q.allFinite() || (q.array() < -1.0).any() || (q.array() > grid_hi.array()).any()) continue;
    mark(map.voxelAt(p));
    if (prev && (p - *prev).norm() <= 2.0) {
      const Vec3 qa = (*prev - map.origin_W()) / map.resolution(), qb = (p - map.origin_W()) / map.resolution();
      walkSegmentVoxels(qa, qb, SupercoverTies{1e-9}, [&](const Index3& v, double) {
        mark(v);
        return true;
      });
    }
    prev = &p;
  }
  if (traversed_count_ != before) valid_ = false;
}

std::uint32_t FrontierReachability::frontierSteps(std::size_t frontier) const {
  const Index3 d = map_->dims();
  const Index3 c = map_->indexOf(frontier);
  const std::ptrdiff_t stride[3] = {1, d.x(), static_cast<std::ptrdiff_t>(d.x()) * d.y()};
  std::uint32_t best = kUnreached;
  for (int a = 0; a < 3; ++a)
    for (int sgn = -1; sgn <= 1; sgn += 2) {
      const int nc = c[a] + sgn;
      if (nc < 0 || nc >= d[a]) continue;
      best = std::min(best, access_steps_[static_cast<std::size_t>(static_cast<std::ptrdiff_t>(frontier) + sgn * stride[a])]);
    }
  return best;
}

std::uint32_t FrontierReachability::sourceOf(std::size_t voxel) const {
  // Down the steps one voxel at a time, to the neighbour one step lower that is nearest the
  // vehicle (then the lowest index); the last step goes to the adjacent source with the
  // lowest pose cost (then the lowest index). A few hundred operations, whatever the map.
  const OccupancyMap& map = *map_;
  const Index3 d = map.dims();
  const std::ptrdiff_t sy = d.x(), sz = static_cast<std::ptrdiff_t>(d.x()) * d.y();
  const Vec3 q = (start_W_ - map.origin_W()) / map.resolution() - Vec3::Constant(0.5);  // in voxel units
  std::size_t v = voxel;
  std::uint32_t s = access_steps_[v];
  if (s == kUnreached) return kUnreached;
  while (s > 0) {
    const Index3 c = map.indexOf(v);
    std::size_t best = v;
    double best_key = std::numeric_limits<double>::infinity();
    for (int dz = -1; dz <= 1; ++dz) {
      if (c.z() + dz < 0 || c.z() + dz >= d.z()) continue;
      for (int dy = -1; dy <= 1; ++dy) {
        if (c.y() + dy < 0 || c.y() + dy >= d.y()) continue;
        for (int dx = -1; dx <= 1; ++dx) {
          if (c.x() + dx < 0 || c.x() + dx >= d.x()) continue;
          const auto j = static_cast<std::size_t>(static_cast<std::ptrdiff_t>(v) + dx + dy * sy + dz * sz);
          if (access_steps_[j] != s - 1) continue;
          const double key = s == 1 ? static_cast<double>(pose_steps_[j])
                                    : (Vec3(c.x() + dx, c.y() + dy, c.z() + dz) - q).squaredNorm();
          if (key < best_key || (key == best_key && j < best)) {
            best_key = key;
            best = j;
          }
        }
      }
    }
    if (best == v) return kUnreached;  // cannot happen on settled steps
    v = best;
    --s;
  }
  return static_cast<std::uint32_t>(v);
}

std::uint32_t FrontierReachability::accessPoseOf(std::size_t frontier) const {
  // Of the face neighbours with the fewest access steps, the one whose source costs least.
  const OccupancyMap& map = *map_;
  const Index3 d = map.dims();
  const Index3 c = map.indexOf(frontier);
  const std::ptrdiff_t stride[3] = {1, d.x(), static_cast<std::ptrdiff_t>(d.x()) * d.y()};
  const std::uint32_t fewest = frontierSteps(frontier);
  if (fewest == kUnreached) return kUnreached;
  std::uint32_t best = kUnreached;
  for (int a = 0; a < 3; ++a)
    for (int sgn = -1; sgn <= 1; sgn += 2) {
      const int nc = c[a] + sgn;
      if (nc < 0 || nc >= d[a]) continue;
      const auto j = static_cast<std::size_t>(static_cast<std::ptrdiff_t>(frontier) + sgn * stride[a]);
      if (access_steps_[j] != fewest) continue;
      const std::uint32_t src = sourceOf(j);
      if (src != kUnreached && (best == kUnreached || pose_steps_[src] < pose_steps_[best] ||
                                (pose_steps_[src] == pose_steps_[best] && src < best)))
        best = src;
    }
  return best;
}

std::uint32_t FrontierReachability::accessPose(std::size_t linear) const {
  const auto it = std::lower_bound(frontier_steps_.begin(), frontier_steps_.end(), linear,
                                   [](const std::pair<std::size_t, std::uint32_t>& e, std::size_t v) { return e.first < v; });
  if (it == frontier_steps_.end() || it->first != linear || it->second == kUnreached) return kUnreached;
  return accessPoseOf(linear);
}

double FrontierReachability::poseCost_m(std::size_t linear) const {
  if (!poseReached(linear)) return std::numeric_limits<double>::infinity();
  return pose_steps_[linear] * map_->resolution();
}

double FrontierReachability::frontierCost_m(std::size_t linear) const {
  const std::uint32_t pose = accessPose(linear);
  if (pose == kUnreached) return std::numeric_limits<double>::infinity();
  return poseCost_m(pose) + (map_->voxelCenter_W(map_->indexOf(linear)) - map_->voxelCenter_W(map_->indexOf(pose))).norm();
}

std::vector<std::size_t> FrontierReachability::reachableFrontiers() const {
  std::vector<std::size_t> out;
  if (!map_) return out;
  for (const auto& [f, steps] : frontier_steps_)
    if (steps != kUnreached) out.push_back(f);
  return out;
}

std::vector<std::size_t> FrontierReachability::frontiersAccessedFrom(std::uint32_t pose) const {
  std::vector<std::size_t> out;
  if (!map_ || pose == kUnreached || pose >= pose_steps_.size()) return out;
  // A frontier accessed from `pose` lies within Chebyshev distance max_steps + 1 of it.
  const Index3 c = map_->indexOf(pose);
  const int reach = static_cast<int>(std::min<std::uint32_t>(max_steps_, 1u << 20)) + 1;
  for (const auto& [f, steps] : frontier_steps_) {
    if (steps == kUnreached) continue;
    if ((map_->indexOf(f) - c).cwiseAbs().maxCoeff() > reach) continue;
    if (accessPoseOf(f) == pose) out.push_back(f);
  }
  return out;
}

std::vector<Vec3> FrontierReachability::pathTo(std::size_t pose,
                                               const std::function<bool(const Vec3&, const Vec3&)>& motion_valid) const {
  std::vector<Vec3> out;
  if (!poseReached(pose)) return out;
  const OccupancyMap& map = *map_;
  // Down the steps to a seed that entered the wave at its own step.
  std::vector<std::size_t> voxels{pose};
  std::vector<std::pair<std::size_t, double>> by_voxel = seeds_;
  std::sort(by_voxel.begin(), by_voxel.end());
  auto seedStepOf = [&](std::size_t v) -> std::uint32_t {
    const auto it = std::lower_bound(by_voxel.begin(), by_voxel.end(), std::make_pair(v, -1.0));
    if (it == by_voxel.end() || it->first != v) return kUnreached;
    return static_cast<std::uint32_t>(std::ceil(it->second / map.resolution() - 1e-9));
  };
  while (true) {
    const std::size_t v = voxels.back();
    const std::uint32_t s = pose_steps_[v];
    if (seedStepOf(v) == s) break;
    const Index3 c = map.indexOf(v);
    const std::uint32_t enter = passage_step_cost_ > 1 && !isAccessPose(v) ? passage_step_cost_ : 1;  // cost of entering v
    std::size_t down = v;
    for (int a = 0; a < 3 && down == v; ++a)
      for (int sgn = -1; sgn <= 1 && down == v; sgn += 2) {
        Index3 nb = c;
        nb[a] += sgn;
        if (!map.contains(nb)) continue;
        const std::size_t j = map.linearIndex(nb);
        if (pose_steps_[j] != kUnreached && pose_steps_[j] + enter == s) down = j;
      }
    if (down == v) return {};  // cannot happen on settled costs; no path rather than a jump
    voxels.push_back(down);
  }
  std::reverse(voxels.begin(), voxels.end());
  std::vector<Vec3> raw;
  raw.reserve(voxels.size() + 1);
  raw.push_back(start_W_);
  const bool recovered = map.voxelAt(start_W_) != map.indexOf(voxels.front());
  for (std::size_t i = 0; i < voxels.size(); ++i) {
    if (i == 0 && !recovered) continue;  // the vehicle is in the first voxel: start from where it is
    raw.push_back(map.voxelCenter_W(map.indexOf(voxels[i])));
  }
  // Greedy shortening from the first point the wave guarantees (the recovered seed, if any).
  const std::size_t anchor = recovered ? 1 : 0;
  out.assign(raw.begin(), raw.begin() + static_cast<std::ptrdiff_t>(anchor) + 1);
  // A shortened path runs along the clearance limit wherever it cuts a corner, and the
  // smooth trajectory through it bulges further out: where the room allows, the segments
  // keep one voxel more (checked on the field), else the caller's check alone.
  const double wide = config_.collision_radius_m + map.resolution();
  auto wideValid = [&](const Vec3& a, const Vec3& b) {
    const Vec3 qa = (a - map.origin_W()) / map.resolution(), qb = (b - map.origin_W()) / map.resolution();
    return walkSegmentVoxels(qa, qb, SupercoverTies{1e-9}, [&](const Index3& c, double) {
      return map.contains(c) && field_->distance(map.linearIndex(c)) >= wide;
    });
  };
  // Where neither holds (a flown passage narrower than the clearance), the segment stays on
  // reached poses.
  auto graphValid = [&](const Vec3& a, const Vec3& b) {
    const Vec3 qa = (a - map.origin_W()) / map.resolution(), qb = (b - map.origin_W()) / map.resolution();
    return walkSegmentVoxels(qa, qb, SupercoverTies{1e-9}, [&](const Index3& c, double) {
      return map.contains(c) && poseReached(map.linearIndex(c));
    });
  };
  std::size_t i = anchor;
  while (i + 1 < raw.size()) {
    std::size_t j = i + 1;
    if (wideValid(raw[i], raw[j])) {
      while (j + 1 < raw.size() && wideValid(raw[i], raw[j + 1])) ++j;
    } else if (motion_valid(raw[i], raw[j])) {
      while (j + 1 < raw.size() && motion_valid(raw[i], raw[j + 1])) ++j;
    } else {
      while (j + 1 < raw.size() && graphValid(raw[i], raw[j + 1])) ++j;
    }
    out.push_back(raw[j]);
    i = j;
  }
  return out;
}

}  // namespace voxplore
