// RRT* paths to exploration goals (thesis §2.5.4, DESIGN §4.4), on OMPL.
//
// What OMPL gets from us: a box state space in R³, a state validity checker on the distance
// field, a motion validator walking the voxels of each segment, a goal region per goal, and
// seeded random number generators everywhere OMPL would otherwise draw its own.
//
// Determinism. ompl::RNG instances are seeded from one process-wide seed sequence
// (RNG::setSeed only works before the first RNG exists), so by default every planner,
// sampler or nearest-neighbour structure draws a seed that depends on how many RNGs the
// process has made before — no plan could be replayed. Instead, every RNG that influences a
// plan is re-seeded with RNG::setLocalSeed (available since OMPL 1.1) from the caller's seed,
// one independent sub-seed per stream (splitmix64 of seed and stream index, folded to the
// 32 bits ompl::RNG's std::mt19937 takes: subSeed32 of core/random.hpp):
//   * the box sampler (our subclass of RealVectorStateSampler, installed as RRT*'s sampler_),
//   * RRT*'s own rng_ (goal-bias coin; subclass),
//   * the goal-ball sampler (our GoalSampleableRegion),
//   * the GNAT nearest-neighbour structure's pivot selection (GreedyKCenters::rng_; GNAT is
//     exact, so only exact distance ties could leak its randomness, but seeding it makes the
//     tree bit-identical by construction rather than "almost surely"),
//   * the PathSimplifier's rng_ (subclass).
// With max_iterations > 0, tries stop on RRT*'s iteration counter rather than on a clock and
// simplification runs a fixed sequence of routines without a time limit, so nothing depends
// on wall-clock time either.
#include "voxplore/planning/rrt_star_paths.hpp"

#include <ompl/base/MotionValidator.h>
#include <ompl/base/Planner.h>
#include <ompl/base/PlannerTerminationCondition.h>
#include <ompl/base/ProblemDefinition.h>
#include <ompl/base/SpaceInformation.h>
#include <ompl/base/StateValidityChecker.h>
#include <ompl/base/goals/GoalSampleableRegion.h>
#include <ompl/base/objectives/PathLengthOptimizationObjective.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/datastructures/GreedyKCenters.h>
#include <ompl/datastructures/NearestNeighborsGNATNoThreadSafety.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/geometric/PathSimplifier.h>
#include <ompl/geometric/planners/rrt/RRTstar.h>
#include <ompl/util/Console.h>
#include <ompl/util/RandomNumbers.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <string>
#include <utility>

#include "voxplore/core/error.hpp"
#include "voxplore/core/math.hpp"
#include "voxplore/core/random.hpp"
#include "voxplore/core/voxel_ray_walk.hpp"

namespace voxplore {
namespace ob = ompl::base;
namespace og = ompl::geometric;

namespace {

constexpr double kHalfPi = 0.5 * kPi;
/// Crossings of voxel faces closer than this (in units of the segment parameter t ∈ [0, 1])
/// count as simultaneous, so that a segment through an edge or a corner also visits the
/// voxels it only grazes: sampled points of the segment then never land in a voxel the walk
/// skipped, whatever the rounding.
constexpr double kTieEps = 1e-9;
/// Bounded rounds of (reduceVertices, collapseCloseVertices, shortcutPath): each round is
/// itself bounded by the path size, so simplification needs no clock (deterministic mode).
constexpr int kSimplifyRounds = 3;

template <typename T>
[[noreturn]] void bad(const char* field, const T& value, const char* allowed) {
  std::ostringstream os;
  os << "rrt_star." << field << " = " << value << " is out of range; allowed: " << allowed;
  throw InvalidArgument(os.str());
}

enum Stream : std::uint64_t { kBoxSampler = 0, kPlannerCoin = 1, kGoalSampler = 2, kNearestPivots = 3, kSimplifier = 4 };

Vec3 toVec(const ob::State* s) {
  const double* v = s->as<ob::RealVectorStateSpace::StateType>()->values;
  return Vec3(v[0], v[1], v[2]);
}

void fromVec(const Vec3& p, ob::State* s) {
  double* v = s->as<ob::RealVectorStateSpace::StateType>()->values;
  v[0] = p.x();
  v[1] = p.y();
  v[2] = p.z();
}

/// Calls visit(voxel, t_enter) for every voxel the segment a→b touches, in order, t_enter
/// being the segment parameter where it enters the voxel (the supercover walk of
/// core/voxel_ray_walk.hpp, see kTieEps). Stops and returns false as soon as visit returns
/// false. Voxels outside the grid are visited too (the callback decides).
template <class Visit>
bool forEachVoxelOnSegment(const OccupancyMap& map, const Vec3& a_W, const Vec3& b_W, Visit&& visit) {
  const Vec3 qa = (a_W - map.origin_W()) / map.resolution();
  const Vec3 qb = (b_W - map.origin_W()) / map.resolution();
  return walkSegmentVoxels(qa, qb, SupercoverTies{kTieEps}, visit);
}

}  // namespace

void RrtStarConfig::validate() const {
  if (!(collision_radius_m > 0.0 && collision_radius_m <= 10.0)) bad("collision_radius_m", collision_radius_m, "(0, 10] m");
  if (!(range_m > 0.0 && range_m <= 100.0)) bad("range_m", range_m, "(0, 100] m");
  if (!(budget_s > 0.0 && budget_s <= 60.0)) bad("budget_s", budget_s, "(0, 60] s");
  if (!(retries >= 0 && retries <= 10)) bad("retries", retries, "[0, 10]");
  if (!(goal_radius_m > 0.0 && goal_radius_m <= 100.0)) bad("goal_radius_m", goal_radius_m, "(0, 100] m");
  if (!(goal_elevation_max_rad > 0.0 && goal_elevation_max_rad <= kHalfPi))
    bad("goal_elevation_max_rad", goal_elevation_max_rad, "(0, pi/2] rad");
  if (!(max_iterations >= 0 && max_iterations <= 100000000))
    bad("max_iterations", max_iterations, "[0, 1e8] (0 = use budget_s)");
  if (!(goal_bias >= 0.0 && goal_bias < 1.0)) bad("goal_bias", goal_bias, "[0, 1)");
  if (!(start_recovery_radius_m >= 0.0 && start_recovery_radius_m <= 5.0))
    bad("start_recovery_radius_m", start_recovery_radius_m, "[0, 5] m (0 = no recovery)");
}

const char* pathStatusName(PathStatus status) {
  switch (status) {
    case PathStatus::kExact: return "exact";
    case PathStatus::kApproximate: return "approximate";
    case PathStatus::kNoPath: return "no path: the tree never left the start";
    case PathStatus::kStartBlocked: return "start blocked: no valid state within the recovery radius";
    case PathStatus::kInvalidInput: return "invalid input: non-finite point, start outside the map or stale field";
  }
  return "unknown status";
}

namespace {

/// The geometric tests shared by the OMPL callbacks and the public queries. Immutable.
struct Geometry {
  const OccupancyMap* map;
  const DistanceField* edf;
  RrtStarConfig cfg;

  bool stateValid(const Vec3& p_W) const {
    // Unknown voxels are obstacles of the field, so unexplored space is never entered
    // (thesis §2.5.4: "les voxels inconnus sont assimilés à des voxels occupés").
    return edf->distanceAt(*map, p_W) >= cfg.collision_radius_m && boxClearance(p_W) >= cfg.collision_radius_m;
  }

  /// Distance to the nearest face of the map box (+inf when the faces are not obstacles).
  /// The box bounds the flight; a surface lying on a face (the floor of most scenes) may not
  /// be in the map at all, since its voxels are only seen from inside.
  double boxClearance(const Vec3& p_W) const {
    if (!cfg.box_faces_are_obstacles) return std::numeric_limits<double>::infinity();
    return map->boxClearance(p_W);
  }

  /// Every voxel touched by a→b keeps the clearance. Checking the voxels themselves rather
  /// than samples every r is exact for the piecewise-constant field: no voxel is stepped over.
  /// On failure, *t_invalid (if given) is where the segment enters the first bad voxel.
  bool motionValid(const Vec3& a_W, const Vec3& b_W, double* t_invalid = nullptr) const {
    if (!a_W.allFinite() || !b_W.allFinite()) {
      if (t_invalid) *t_invalid = 0.0;
      return false;
    }
    const OccupancyMap& m = *map;
    const double radius = cfg.collision_radius_m;
    if (!m.contains(m.voxelAt(a_W)) || !m.contains(m.voxelAt(b_W))) {  // also bounds the walk
      if (t_invalid) *t_invalid = 0.0;
      return false;
    }
    // The shrunk box is convex: a segment is inside when both ends are.
    if (boxClearance(a_W) < radius) {
      if (t_invalid) *t_invalid = 0.0;
      return false;
    }
    if (boxClearance(b_W) < radius) {
      if (t_invalid) {  // where a→b leaves the box shrunk by the radius
        double t_exit = 1.0;
        const Vec3 lo = map->config().box_min_W + Vec3::Constant(radius);
        const Vec3 hi = map->config().box_max_W - Vec3::Constant(radius);
        for (int k = 0; k < 3; ++k) {
          const double d = b_W[k] - a_W[k];
          if (d > 0.0 && b_W[k] > hi[k]) t_exit = std::min(t_exit, (hi[k] - a_W[k]) / d);
          if (d < 0.0 && b_W[k] < lo[k]) t_exit = std::min(t_exit, (lo[k] - a_W[k]) / d);
        }
        *t_invalid = std::max(0.0, t_exit);
      }
      return false;
    }
    return forEachVoxelOnSegment(m, a_W, b_W, [&](const Index3& c, double t) {
      if (m.contains(c) && edf->distance(c) >= radius) return true;
      if (t_invalid) *t_invalid = t;
      return false;
    });
  }

  /// No occupied voxel on p→g before g's own voxel (the goal is a frontier, i.e. unknown;
  /// unknown voxels do not block: DESIGN §4.4 "no occupied voxel").
  bool lineOfSight(const Vec3& p_W, const Vec3& g_W) const {
    const OccupancyMap& m = *map;
    const Index3 goal_voxel = m.voxelAt(g_W);
    return forEachVoxelOnSegment(m, p_W, g_W, [&](const Index3& c, double) {
      if (c == goal_voxel) return true;
      return !(m.contains(c) && m.state(c) == VoxelState::kOccupied);
    });
  }

  /// Thesis §2.5.4 conditions 1 (within d_max/2) and 2 (visible), plus the original code's
  /// elevation limit. *distance is the Euclidean distance to g either way: RRT* keeps the
  /// node minimising it as the approximate solution ("minimise la distance L2").
  bool inGoal(const Vec3& p_W, const Vec3& g_W, double* distance) const {
    const Vec3 v = g_W - p_W;
    const double d = v.norm();
    if (distance) *distance = d;
    if (!(d <= cfg.goal_radius_m)) return false;
    const double elevation = std::atan2(std::abs(v.z()), std::hypot(v.x(), v.y()));
    if (elevation > cfg.goal_elevation_max_rad) return false;
    return lineOfSight(p_W, g_W);
  }

  /// Nearest point within the recovery radius of an invalid start that is valid and reached
  /// from the start without crossing an occupied voxel (a wall must not be jumped through).
  /// Candidates are the voxels whose field is ≥ the radius; the point taken in each is the
  /// nearest one of its cube shrunk by r/4 on every side, so that it sits safely inside a
  /// valid voxel rather than on a face where rounding would decide. Ties keep the first voxel
  /// in linear order, which makes the result deterministic.
  bool recoverStart(const Vec3& s_W, Vec3* out_W) const {
    const double R = cfg.start_recovery_radius_m;
    if (!(R > 0.0)) return false;
    const OccupancyMap& m = *map;
    const double r = m.resolution();
    const Vec3 box_min = m.config().box_min_W, box_max = m.config().box_max_W;
    Index3 lo = m.voxelAt(s_W - Vec3::Constant(R));
    Index3 hi = m.voxelAt(s_W + Vec3::Constant(R));
    for (int a = 0; a < 3; ++a) {
      lo[a] = std::max(lo[a], 0);
      hi[a] = std::min(hi[a], m.dims()[a] - 1);
    }
    const Index3 start_voxel = m.voxelAt(s_W);
    double best = std::numeric_limits<double>::infinity();
    for (int z = lo.z(); z <= hi.z(); ++z)
      for (int y = lo.y(); y <= hi.y(); ++y)
        for (int x = lo.x(); x <= hi.x(); ++x) {
          const Index3 c(x, y, z);
          if (!(edf->distance(c) >= cfg.collision_radius_m)) continue;
          const Vec3 cmin = m.origin_W() + c.cast<double>() * r + Vec3::Constant(0.25 * r);
          const Vec3 cmax = m.origin_W() + (c.cast<double>() + Vec3::Ones()) * r - Vec3::Constant(0.25 * r);
          const Vec3 p = s_W.cwiseMax(cmin).cwiseMin(cmax);
          const double d = (p - s_W).norm();
          if (!(d <= R) || !(d < best)) continue;
          if ((p.array() < box_min.array()).any() || (p.array() > box_max.array()).any()) continue;
          if (!stateValid(p)) continue;
          const bool clear = forEachVoxelOnSegment(m, s_W, p, [&](const Index3& v, double) {
            return v == start_voxel || !(m.contains(v) && m.state(v) == VoxelState::kOccupied);
          });
          if (!clear) continue;
          best = d;
          *out_W = p;
        }
    return std::isfinite(best);
  }
};

class FieldValidityChecker : public ob::StateValidityChecker {
 public:
  FieldValidityChecker(ob::SpaceInformation* si, const Geometry* geo) : ob::StateValidityChecker(si), geo_(geo) {
    specs_.clearanceComputationType = ob::StateValidityCheckerSpecs::EXACT;
  }
  bool isValid(const ob::State* state) const override { return geo_->stateValid(toVec(state)); }
  double clearance(const ob::State* state) const override {
    return geo_->edf->distanceAt(*geo_->map, toVec(state)) - geo_->cfg.collision_radius_m;
  }

 private:
  const Geometry* geo_;
};

/// Motions are checked on every voxel they touch (see Geometry::motionValid) instead of
/// OMPL's DiscreteMotionValidator, which samples at a fraction of the space extent and can
/// step over a corner voxel. It keeps no counters, so concurrent plan() calls may share it.
class VoxelMotionValidator : public ob::MotionValidator {
 public:
  VoxelMotionValidator(ob::SpaceInformation* si, const Geometry* geo) : ob::MotionValidator(si), geo_(geo) {}

  bool checkMotion(const ob::State* s1, const ob::State* s2) const override {
    return geo_->motionValid(toVec(s1), toVec(s2));
  }

  bool checkMotion(const ob::State* s1, const ob::State* s2, std::pair<ob::State*, double>& last_valid) const override {
    const Vec3 a = toVec(s1), b = toVec(s2);
    double t_bad = 0.0;
    if (geo_->motionValid(a, b, &t_bad)) return true;
    // Back off half a voxel from the first bad voxel: that point lies in a voxel the walk
    // visited before it, hence a valid one (or it is s1 itself).
    const double len_vox = (b - a).norm() / geo_->map->resolution();
    const double t = len_vox > 0.0 ? std::max(0.0, t_bad - 0.5 / len_vox) : 0.0;
    if (last_valid.first != nullptr) fromVec(a + t * (b - a), last_valid.first);
    last_valid.second = t;
    return false;
  }

 private:
  const Geometry* geo_;
};

/// Goal region of one goal (thesis §2.5.4). Goal-biased samples are drawn uniformly in the
/// ball of radius goal_radius around g: the tree is pulled towards the region, not towards g
/// itself (a frontier, i.e. unknown, hence never a valid state).
class FrontierGoalRegion : public ob::GoalSampleableRegion {
 public:
  FrontierGoalRegion(const ob::SpaceInformationPtr& si, const Geometry* geo, const Vec3& g_W, std::uint32_t seed)
      : ob::GoalSampleableRegion(si), geo_(geo), g_W_(g_W), ball_(3) {
    setThreshold(geo->cfg.goal_radius_m);
    rng_.setLocalSeed(seed);
  }

  double distanceGoal(const ob::State* st) const override { return (toVec(st) - g_W_).norm(); }
  bool isSatisfied(const ob::State* st) const override { return geo_->inGoal(toVec(st), g_W_, nullptr); }
  bool isSatisfied(const ob::State* st, double* distance) const override {
    return geo_->inGoal(toVec(st), g_W_, distance);
  }

  void sampleGoal(ob::State* st) const override {
    rng_.uniformInBall(geo_->cfg.goal_radius_m, ball_);
    fromVec(g_W_ + Vec3(ball_[0], ball_[1], ball_[2]), st);
    si_->enforceBounds(st);
  }
  // Samples are never exhausted: RRT* keeps goal-biasing for as long as it runs.
  unsigned int maxSampleCount() const override { return std::numeric_limits<unsigned int>::max(); }

 private:
  const Geometry* geo_;
  Vec3 g_W_;
  mutable ompl::RNG rng_;  // one goal object per plan() call: never shared between threads
  mutable std::vector<double> ball_;
};

class SeededBoxSampler : public ob::RealVectorStateSampler {
 public:
  SeededBoxSampler(const ob::StateSpace* space, std::uint32_t seed) : ob::RealVectorStateSampler(space) {
    rng_.setLocalSeed(seed);
  }
};

/// GNAT (exact nearest neighbours) whose pivot selection is seeded. GreedyKCenters keeps its
/// RNG protected and GNAT holds it by value, so it is reached through a pointer to member
/// formed in a derived class (standard C++, no layout assumption).
template <typename T>
class SeededGnat : public ompl::NearestNeighborsGNATNoThreadSafety<T> {
  struct Access : ompl::GreedyKCenters<T> {
    static ompl::RNG& rng(ompl::GreedyKCenters<T>& k) { return k.*(&Access::rng_); }
  };

 public:
  explicit SeededGnat(std::uint32_t seed) { Access::rng(this->pivotSelector_).setLocalSeed(seed); }
};

/// RRT* whose every random draw comes from `seed` (see the file comment).
class SeededRrtStar : public og::RRTstar {
 public:
  SeededRrtStar(const ob::SpaceInformationPtr& si, std::uint64_t seed) : og::RRTstar(si) {
    rng_.setLocalSeed(subSeed32(seed, kPlannerCoin));
    nn_ = std::make_shared<SeededGnat<Motion*>>(subSeed32(seed, kNearestPivots));
    sampler_ = std::make_shared<SeededBoxSampler>(si->getStateSpace().get(), subSeed32(seed, kBoxSampler));
  }
  // RRTstar::clear() (called by setNearestNeighbors, never by us) would drop the seeded
  // sampler; solve() only allocates one when none is set, so ours stays in use.
};

class SeededSimplifier : public og::PathSimplifier {
 public:
  SeededSimplifier(const ob::SpaceInformationPtr& si, std::uint32_t seed) : og::PathSimplifier(si) {
    rng_.setLocalSeed(seed);
  }
};

double polylineLength(const std::vector<Vec3>& p) {
  double len = 0.0;
  for (std::size_t i = 1; i < p.size(); ++i) len += (p[i] - p[i - 1]).norm();
  return len;
}

std::vector<Vec3> toPoints(const og::PathGeometric& path) {
  std::vector<Vec3> out;
  out.reserve(path.getStateCount());
  for (std::size_t i = 0; i < path.getStateCount(); ++i) out.push_back(toVec(path.getState(static_cast<unsigned>(i))));
  return out;
}

}  // namespace

struct RrtStarPaths::Impl {
  Geometry geo;
  ob::SpaceInformationPtr si;

  bool pathValid(const std::vector<Vec3>& p) const {
    if (p.empty()) return false;
    for (const Vec3& q : p)
      if (!geo.stateValid(q)) return false;
    for (std::size_t i = 1; i < p.size(); ++i)
      if (!geo.motionValid(p[i - 1], p[i])) return false;
    return true;
  }
};

RrtStarPaths::RrtStarPaths(const OccupancyMap& map, const DistanceField& edf, const RrtStarConfig& config)
    : impl_(std::make_unique<Impl>()) {
  config.validate();
  if (edf.empty() || edf.dims() != map.dims()) {
    std::ostringstream os;
    os << "RrtStarPaths: the distance field (" << edf.dims().transpose() << " voxels) was not computed on this map ("
       << map.dims().transpose() << " voxels); compute it first";
    throw InvalidArgument(os.str());
  }
  impl_->geo = Geometry{&map, &edf, config};

  // OMPL reports every solve at INFO level; 20 goals per planning round would flood the
  // flight logs. Warnings and errors stay visible.
  if (ompl::msg::getLogLevel() < ompl::msg::LOG_WARN) ompl::msg::setLogLevel(ompl::msg::LOG_WARN);

  auto space = std::make_shared<ob::RealVectorStateSpace>(3);
  ob::RealVectorBounds bounds(3);
  for (int a = 0; a < 3; ++a) {
    bounds.setLow(a, map.config().box_min_W[a]);
    bounds.setHigh(a, map.config().box_max_W[a]);
  }
  space->setBounds(bounds);
  impl_->si = std::make_shared<ob::SpaceInformation>(space);
  impl_->si->setStateValidityChecker(std::make_shared<FieldValidityChecker>(impl_->si.get(), &impl_->geo));
  impl_->si->setMotionValidator(std::make_shared<VoxelMotionValidator>(impl_->si.get(), &impl_->geo));
  // Our motion validator walks voxels and ignores this, but OMPL code that interpolates by
  // "valid segment count" (e.g. other validators, path checks) then also steps at r.
  impl_->si->setStateValidityCheckingResolution(std::min(1.0, map.resolution() / space->getMaximumExtent()));
  impl_->si->setup();
}

RrtStarPaths::~RrtStarPaths() = default;
RrtStarPaths::RrtStarPaths(RrtStarPaths&&) noexcept = default;
RrtStarPaths& RrtStarPaths::operator=(RrtStarPaths&&) noexcept = default;

const RrtStarConfig& RrtStarPaths::config() const { return impl_->geo.cfg; }

bool RrtStarPaths::isValid(const Vec3& p_W) const { return p_W.allFinite() && impl_->geo.stateValid(p_W); }

bool RrtStarPaths::isMotionValid(const Vec3& a_W, const Vec3& b_W) const { return impl_->geo.motionValid(a_W, b_W); }

bool RrtStarPaths::inGoalRegion(const Vec3& p_W, const Vec3& goal_W) const {
  return p_W.allFinite() && goal_W.allFinite() && impl_->geo.inGoal(p_W, goal_W, nullptr);
}

PathResult RrtStarPaths::plan(const Vec3& start_W, const Vec3& goal_W, std::uint64_t seed) const {
  const Geometry& geo = impl_->geo;
  const RrtStarConfig& cfg = geo.cfg;
  const OccupancyMap& map = *geo.map;
  PathResult res;
  res.distance_to_goal_m = std::numeric_limits<double>::infinity();
  res.start_used_W = start_W;

  // Planning failures are normal during exploration and plan() runs in the flight loop:
  // report them in the status instead of throwing.
  const bool in_box = (start_W.array() >= map.config().box_min_W.array()).all() &&
                      (start_W.array() <= map.config().box_max_W.array()).all();
  if (!start_W.allFinite() || !goal_W.allFinite() || !in_box || geo.edf->dims() != map.dims()) {
    res.status = PathStatus::kInvalidInput;
    return res;
  }

  Vec3 s_W = start_W;
  if (!geo.stateValid(s_W)) {
    if (!geo.recoverStart(start_W, &s_W)) {
      res.status = PathStatus::kStartBlocked;
      return res;
    }
    res.start_recovered = true;
    res.start_used_W = s_W;
  }

  auto finish = [&](std::vector<Vec3> path, bool exact, PathStatus status) {
    if (res.start_recovered) path.insert(path.begin(), start_W);
    res.waypoints_W = std::move(path);
    res.exact = exact;
    res.found = true;
    res.status = status;
    res.length_m = polylineLength(res.waypoints_W);
    res.distance_to_goal_m = (res.waypoints_W.back() - goal_W).norm();
    return res;
  };

  // Already in the goal region: the viewpoint is here (only a yaw is left to do).
  if (geo.inGoal(s_W, goal_W, nullptr)) return finish({s_W}, true, PathStatus::kExact);

  const ob::SpaceInformationPtr& si = impl_->si;
  auto pdef = std::make_shared<ob::ProblemDefinition>(si);
  {
    ob::ScopedState<> start(si);
    fromVec(s_W, start.get());
    pdef->addStartState(start);
  }
  pdef->setGoal(std::make_shared<FrontierGoalRegion>(si, &geo, goal_W, subSeed32(seed, kGoalSampler)));
  auto objective = std::make_shared<ob::PathLengthOptimizationObjective>(si);
  // Thesis §2.5.4 step 6: the search ends as soon as both goal conditions hold. An infinite
  // cost threshold makes RRT* stop at its first exact solution; otherwise (threshold 0) it
  // keeps rewiring for the whole budget.
  if (cfg.stop_at_first_exact) objective->setCostThreshold(ob::Cost(std::numeric_limits<double>::infinity()));
  pdef->setOptimizationObjective(objective);

  auto planner = std::make_shared<SeededRrtStar>(si, seed);
  planner->setRange(cfg.range_m);
  planner->setGoalBias(cfg.goal_bias);
  planner->setProblemDefinition(pdef);
  planner->setup();

  std::vector<Vec3> best;
  bool best_exact = false;
  double best_dist = std::numeric_limits<double>::infinity();
  for (int attempt = 0; attempt <= cfg.retries; ++attempt) {
    // A retry continues the same tree for one more budget (thesis §2.5.4: the budget is
    // extended when only approximate solutions exist).
    ++res.tries;
    // The outcome is read from the problem definition below (exact / approximate / none).
    if (cfg.max_iterations > 0) {
      const unsigned int limit = static_cast<unsigned int>(cfg.max_iterations) * static_cast<unsigned int>(attempt + 1);
      const SeededRrtStar* p = planner.get();
      planner->solve(ob::PlannerTerminationCondition([p, limit] { return p->numIterations() >= limit; }));
    } else {
      planner->solve(ob::timedPlannerTerminationCondition(cfg.budget_s));
    }
    if (pdef->hasSolution()) {
      const bool exact = pdef->hasExactSolution();
      std::vector<Vec3> pts = toPoints(*pdef->getSolutionPath()->as<og::PathGeometric>());
      const double dist = pts.empty() ? std::numeric_limits<double>::infinity() : (pts.back() - goal_W).norm();
      // RRT* forgets its approximate solution between solve() calls (it only looks at the
      // nodes added by the current call), so the best one over all tries is kept here.
      if (!pts.empty() && ((exact && !best_exact) || (exact == best_exact && dist < best_dist))) {
        best = std::move(pts);
        best_exact = exact;
        best_dist = dist;
      }
    }
    pdef->clearSolutionPaths();
    if (best_exact) break;
  }
  res.iterations = planner->numIterations();
  if (best.empty()) {
    res.status = PathStatus::kNoPath;
    return res;
  }

  if (cfg.simplify && best.size() > 2) {
    og::PathGeometric path(si);
    {
      ob::ScopedState<> st(si);
      for (const Vec3& p : best) {
        fromVec(p, st.get());
        path.append(st.get());
      }
    }
    // reduceVertices / collapseCloseVertices / shortcutPath: OMPL's shortening routines
    // (thesis §2.5.4 "routine de simplification"), without smoothBSpline, which would add
    // many vertices (the minimum-snap trajectory does the smoothing), and without a clock.
    SeededSimplifier simplifier(si, subSeed32(seed, kSimplifier));
    for (int round = 0; round < kSimplifyRounds; ++round) {
      bool changed = simplifier.reduceVertices(path);
      changed = simplifier.collapseCloseVertices(path) || changed;
      changed = simplifier.shortcutPath(path) || changed;
      if (!changed) break;
    }
    std::vector<Vec3> simple = toPoints(path);
    // Keep the simplified path only if it is valid, still starts at the start and still
    // ends in the goal region when the original did.
    if (simple.size() >= 2 && simple.front() == best.front() && impl_->pathValid(simple) &&
        (!best_exact || geo.inGoal(simple.back(), goal_W, nullptr)) &&
        polylineLength(simple) <= polylineLength(best)) {
      best = std::move(simple);
      res.simplified = true;
    }
  }
  return finish(std::move(best), best_exact, best_exact ? PathStatus::kExact : PathStatus::kApproximate);
}

}  // namespace voxplore
