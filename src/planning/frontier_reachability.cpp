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
  const Vec3 c = map_->voxelCenter_W(map_->indexOf(linear));
  const Vec3 lo = c - map_->config().box_min_W, hi = map_->config().box_max_W - c;
  return std::min(lo.minCoeff(), hi.minCoeff()) >= radius;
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
  access_pose_.assign(n, kUnreached);
  access_steps_.assign(n, kUnreached);
  frontier_access_.clear();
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

  // Wave 2: from every reached pose at once, through known-free voxels, 26 neighbours, up to
  // the access radius in Chebyshev steps. Poses are reached at step 0 from themselves.
  const auto max_steps = static_cast<std::uint32_t>(std::floor(config_.access_radius_m / r + 1e-9));
  // Its sources are the reached poses with the full clearance (or flown through; without
  // passages, every reached pose): a voxel of a narrow passage is crossed on the way, never
  // a place to stop and look from. Only
  // sources with a non-source neighbour can spread: the wave starts from those (same result,
  // less work). A pose's face neighbour that is a pose is reached too, so a non-source
  // neighbour is one that is not an access pose. Sources are marked in cls_ (bit 2).
  std::vector<std::uint32_t> wave;
  wave.reserve(queue.size() / 4 + 16);
  for (std::uint32_t p : queue) {
    if (cls_[p] != 2) continue;
    access_pose_[p] = p;
    access_steps_[p] = 0;
    cls_[p] |= kSourceBit;
    const Index3 c = map.indexOf(p);
    bool border = false;
    for (int a = 0; a < 3 && !border; ++a)
      for (int sgn = -1; sgn <= 1 && !border; sgn += 2) {
        const int nc = c[a] + sgn;
        if (nc < 0 || nc >= dims[a]) continue;
        const std::ptrdiff_t s = a == 0 ? sx : (a == 1 ? sy : sz);
        border = (cls_[static_cast<std::size_t>(static_cast<std::ptrdiff_t>(p) + sgn * s)] & 3) != 2;
      }
    if (border) wave.push_back(p);
  }
  // A voxel reached at step s <= max_steps on the way to a frontier's neighbour lies within
  // Chebyshev distance max_steps + 1 of the frontier, and so does every voxel before it on
  // its way from the pose: the wave runs only there (the result is the same, the work is
  // proportional to the space near frontiers, not to all the free space).
  markNearFrontiers(static_cast<int>(std::min<std::uint32_t>(max_steps, 1u << 20)) + 1);
  // The 26 neighbour offsets, for voxels off the grid faces (no bounds to check).
  std::ptrdiff_t around[26];
  {
    int k = 0;
    for (int dz = -1; dz <= 1; ++dz)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx)
          if (dx || dy || dz) around[k++] = dx * sx + dy * sy + dz * sz;
  }
  std::uint8_t* open = open_.data();
  for (std::size_t h = 0; h < wave.size(); ++h) {
    const std::uint32_t cur = wave[h];
    const std::uint32_t step = access_steps_[cur] + 1;
    if (step > max_steps) continue;
    const std::uint32_t pose = access_pose_[cur];
    auto enter = [&](std::size_t j) {
      if (!open[j]) return;
      open[j] = 0;
      access_pose_[j] = pose;
      access_steps_[j] = step;
      wave.push_back(static_cast<std::uint32_t>(j));
    };
    const Index3 c = map.indexOf(cur);
    if (c.x() > 0 && c.y() > 0 && c.z() > 0 && c.x() + 1 < dims.x() && c.y() + 1 < dims.y() && c.z() + 1 < dims.z()) {
      for (std::ptrdiff_t o : around) enter(static_cast<std::size_t>(static_cast<std::ptrdiff_t>(cur) + o));
      continue;
    }
    for (int dz = -1; dz <= 1; ++dz) {
      if (c.z() + dz < 0 || c.z() + dz >= dims.z()) continue;
      for (int dy = -1; dy <= 1; ++dy) {
        if (c.y() + dy < 0 || c.y() + dy >= dims.y()) continue;
        for (int dx = -1; dx <= 1; ++dx) {
          if (c.x() + dx < 0 || c.x() + dx >= dims.x()) continue;
          enter(static_cast<std::size_t>(static_cast<std::ptrdiff_t>(cur) + dx * sx + dy * sy + dz * sz));
        }
      }
    }
  }
  // Every frontier's access pose, once: the queries that follow read this list.
  for (std::size_t f : map.frontierIndices()) {
    const std::uint32_t pose = accessPoseOf(f);
    frontier_access_.emplace_back(f, pose);
    if (pose != kUnreached) ++stats_.reachable_frontiers;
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

void FrontierReachability::markNearFrontiers(int radius) {
  const OccupancyMap& map = *map_;
  const std::size_t n = map.numVoxels();
  const Index3 d = map.dims();
  const std::size_t dx = static_cast<std::size_t>(d.x()), dy = static_cast<std::size_t>(d.y()),
                    dz = static_cast<std::size_t>(d.z());
  open_.assign(n, 0);
  scratch_.assign(n, 0);
  // The Chebyshev ball is a cube: dilate along x, then y, then z. Along x (contiguous rows),
  // each frontier voxel marks its run of 2·radius + 1 voxels (frontiers are sparse: most rows
  // have none).
  std::vector<std::size_t> frontiers = map.frontierIndices();
  const std::size_t rad = static_cast<std::size_t>(radius);
  for (std::size_t f : frontiers) {
    const std::size_t x = f % dx, row = f - x;
    const std::size_t lo = x >= rad ? x - rad : 0, hi = std::min(dx - 1, x + rad);
    std::fill(scratch_.begin() + static_cast<std::ptrdiff_t>(row + lo), scratch_.begin() + static_cast<std::ptrdiff_t>(row + hi + 1),
              std::uint8_t{1});
  }
  // Along y and z: a pass sweeps its lines forwards and backwards, keeping per line the last
  // marked position; lines are processed a block of `inner` contiguous voxels at a time, so
  // every sweep streams through memory.
  auto pass = [&](const std::vector<std::uint8_t>& src, std::vector<std::uint8_t>& dst, std::size_t stride,
                  std::size_t length, std::size_t inner, std::size_t outer, std::size_t outer_stride) {
    last_.resize(inner);
    std::int32_t* __restrict last = last_.data();  // distinct from the bytes: the loops vectorise
    for (std::size_t o = 0; o < outer; ++o) {
      const std::size_t base = o * outer_stride;
      std::fill(last_.begin(), last_.end(), -radius - 1);
      for (std::size_t k = 0; k < length; ++k) {
        const std::uint8_t* __restrict in = src.data() + base + k * stride;
        std::uint8_t* __restrict out = dst.data() + base + k * stride;
        const auto kk = static_cast<std::int32_t>(k);
        for (std::size_t i = 0; i < inner; ++i) {
          last[i] = in[i] ? kk : last[i];
          out[i] = kk - last[i] <= radius;
        }
      }
      std::fill(last_.begin(), last_.end(), static_cast<std::int32_t>(length) + radius + 1);
      for (std::size_t k = length; k-- > 0;) {
        const std::uint8_t* __restrict in = src.data() + base + k * stride;
        std::uint8_t* __restrict out = dst.data() + base + k * stride;
        const auto kk = static_cast<std::int32_t>(k);
        for (std::size_t i = 0; i < inner; ++i) {
          last[i] = in[i] ? kk : last[i];
          out[i] = static_cast<std::uint8_t>(out[i] | (last[i] - kk <= radius));
        }
      }
    }
  };
  pass(scratch_, open_, dx, dy, dx, dz, dx * dy);
  pass(open_, scratch_, dx * dy, dz, dx * dy, 1, 0);
  // Open: near a frontier, known free, not a source of the wave.
  const Voxel* voxels = map.voxels().data();
  for (std::size_t i = 0; i < n; ++i)
    open_[i] = scratch_[i] && !(cls_[i] & kSourceBit) && voxels[i].state == VoxelState::kFree;
}

std::uint32_t FrontierReachability::accessPose(std::size_t linear) const {
  const auto it = std::lower_bound(frontier_access_.begin(), frontier_access_.end(), linear,
                                   [](const std::pair<std::size_t, std::uint32_t>& e, std::size_t v) { return e.first < v; });
  return it != frontier_access_.end() && it->first == linear ? it->second : kUnreached;
}

std::uint32_t FrontierReachability::accessPoseOf(std::size_t linear) const {
  // The neighbour the access wave reached first (fewest steps, then the lowest pose cost).
  const OccupancyMap& map = *map_;
  const Index3 c = map.indexOf(linear);
  std::uint32_t best = kUnreached;
  std::uint64_t best_key = std::numeric_limits<std::uint64_t>::max();
  for (int a = 0; a < 3; ++a)
    for (int sgn = -1; sgn <= 1; sgn += 2) {
      Index3 nb = c;
      nb[a] += sgn;
      if (!map.contains(nb)) continue;
      const std::size_t j = map.linearIndex(nb);
      if (access_pose_[j] == kUnreached) continue;
      const std::uint64_t key = (static_cast<std::uint64_t>(access_steps_[j]) << 32) | pose_steps_[access_pose_[j]];
      if (key < best_key) {
        best_key = key;
        best = access_pose_[j];
      }
    }
  return best;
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
  for (const auto& [f, pose] : frontier_access_)
    if (pose != kUnreached) out.push_back(f);
  return out;
}

std::vector<std::size_t> FrontierReachability::frontiersAccessedFrom(std::uint32_t pose) const {
  std::vector<std::size_t> out;
  if (pose == kUnreached) return out;
  for (const auto& [f, p] : frontier_access_)
    if (p == pose) out.push_back(f);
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
