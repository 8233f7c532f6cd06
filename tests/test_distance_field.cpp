// Tests of DistanceField (thesis §2.4.2): every value is compared with a brute-force
// nearest-obstacle search, exactly (same float expression on the same integer squared distance).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "voxplore/core/distance_field.hpp"
#include "voxplore/core/error.hpp"

namespace voxplore {
namespace {

// The origin is 0 by default so that a one-voxel axis is exactly r wide (MapConfig rejects a
// box narrower than one voxel, and -1.0 + 0.1 - (-1.0) < 0.1 in doubles).
MapConfig gridConfig(const Index3& n, double r, const Vec3& origin = Vec3::Zero()) {
  MapConfig c;
  c.resolution_m = r;
  c.box_min_W = origin;
  c.box_max_W = origin + n.cast<double>() * r;
  return c;
}

bool isObstacle(VoxelState s) { return s != VoxelState::kFree; }

/// Map with each voxel an obstacle (half occupied, half left unknown) with probability
/// `density`, free otherwise.
OccupancyMap randomMap(const Index3& n, double r, double density, std::uint32_t seed) {
  OccupancyMap map(gridConfig(n, r));
  EXPECT_EQ(map.dims(), n);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int z = 0; z < n.z(); ++z)
    for (int y = 0; y < n.y(); ++y)
      for (int x = 0; x < n.x(); ++x) {
        const double a = u(rng);
        if (a >= density) map.setState(Index3(x, y, z), VoxelState::kFree);
        else if (a < 0.5 * density) map.setState(Index3(x, y, z), VoxelState::kOccupied);
      }
  map.commitUpdate();
  return map;
}

constexpr std::int64_t kNoObstacle = std::numeric_limits<std::int64_t>::max();

/// O(N·M) reference: for every voxel the min over all obstacle voxels of the squared integer
/// distance (kNoObstacle if there is none).
std::vector<std::int64_t> bruteForceSq(const OccupancyMap& map) {
  // Plain ints rather than Eigen so that it stays fast in unoptimised builds too.
  struct P {
    std::int64_t x, y, z;
  };
  std::vector<P> obstacles;
  for (std::size_t i = 0; i < map.numVoxels(); ++i)
    if (isObstacle(map.voxel(i).state)) {
      const Index3 o = map.indexOf(i);
      obstacles.push_back(P{o.x(), o.y(), o.z()});
    }
  std::vector<std::int64_t> out(map.numVoxels());
  for (std::size_t i = 0; i < map.numVoxels(); ++i) {
    const Index3 q = map.indexOf(i);
    const P p{q.x(), q.y(), q.z()};
    std::int64_t best = kNoObstacle;
    for (const P& o : obstacles)
      best = std::min(best, (p.x - o.x) * (p.x - o.x) + (p.y - o.y) * (p.y - o.y) + (p.z - o.z) * (p.z - o.z));
    out[i] = best;
  }
  return out;
}

/// Brute-force distances in metres, clipped: min(sqrt(sq)·r, clip) as float.
std::vector<float> toMetres(const std::vector<std::int64_t>& sq, double r, double clip) {
  std::vector<float> out(sq.size());
  for (std::size_t i = 0; i < sq.size(); ++i)
    out[i] = sq[i] == kNoObstacle ? static_cast<float>(clip)
                                  : static_cast<float>(std::min(std::sqrt(static_cast<double>(sq[i])) * r, clip));
  return out;
}

std::vector<float> bruteForce(const OccupancyMap& map, double clip) {
  return toMetres(bruteForceSq(map), map.resolution(), clip);
}

/// Number of voxels where the field differs from `expected`; reports the first few.
int countMismatches(const DistanceField& df, const OccupancyMap& map, const std::vector<float>& expected,
                    const std::string& what) {
  EXPECT_EQ(df.dims(), map.dims()) << what;
  EXPECT_EQ(df.data().size(), expected.size()) << what;
  int bad = 0;
  for (std::size_t i = 0; i < expected.size() && i < df.data().size(); ++i) {
    if (df.distance(i) != expected[i]) {
      if (++bad <= 5) {
        const Index3 p = map.indexOf(i);
        ADD_FAILURE() << what << ": voxel (" << p.x() << ", " << p.y() << ", " << p.z() << ") has "
                      << df.distance(i) << ", brute force " << expected[i];
      }
    }
  }
  return bad;
}

struct GridCase {
  Index3 dims;
  double density;
};

TEST(DistanceField, FullMatchesBruteForceOnRandomGrids) {
  const GridCase cases[] = {
      {Index3(23, 17, 11), 0.01}, {Index3(23, 17, 11), 0.10}, {Index3(23, 17, 11), 0.50},
      {Index3(40, 31, 9), 0.01},  {Index3(40, 31, 9), 0.10},  {Index3(40, 31, 9), 0.50},
      {Index3(1, 1, 30), 0.10},   {Index3(30, 1, 1), 0.10},   {Index3(1, 30, 1), 0.10},
      {Index3(1, 1, 1), 0.0},     {Index3(64, 3, 2), 0.003},  {Index3(5, 70, 4), 0.05},
  };
  // Clips smaller than the grid, not a multiple of r, below one voxel, and larger than the
  // whole grid; r = 0.25 is exactly representable, and with r = 0.15, clip 0.45 the naive
  // ceil((clip/r)^2) = 9 is one too small (sqrt(9)·0.15 < 0.45 in doubles).
  const double clips[] = {1.0, 0.37, 0.05, 0.25, 0.45, 100.0};
  std::uint32_t seed = 1;
  for (const GridCase& gc : cases) {
    for (const double r : {0.1, 0.25, 0.15}) {
      const OccupancyMap map = randomMap(gc.dims, r, gc.density, seed++);
      const std::vector<std::int64_t> sq = bruteForceSq(map);
      for (const double clip : clips) {
        DistanceField df(clip);
        df.computeFull(map);
        const std::string what = "grid " + std::to_string(gc.dims.x()) + "x" + std::to_string(gc.dims.y()) + "x" +
                                 std::to_string(gc.dims.z()) + " density " + std::to_string(gc.density) +
                                 " r " + std::to_string(r) + " clip " + std::to_string(clip);
        EXPECT_EQ(countMismatches(df, map, toMetres(sq, r, clip), what), 0) << what;
      }
    }
  }
}

TEST(DistanceField, LongLinesWithSparseObstaclesAreExact) {
  // Obstacles far apart along every axis exercise the envelope restart between parabolas
  // more than 2W apart, and parabolas of free voxels at intermediate heights.
  const Index3 n(90, 70, 60);
  OccupancyMap map(gridConfig(n, 0.1));
  for (int z = 0; z < n.z(); ++z)
    for (int y = 0; y < n.y(); ++y)
      for (int x = 0; x < n.x(); ++x) map.setState(Index3(x, y, z), VoxelState::kFree);
  std::mt19937 rng(77);
  for (int k = 0; k < 40; ++k) {
    const Index3 p(static_cast<int>(rng() % n.x()), static_cast<int>(rng() % n.y()), static_cast<int>(rng() % n.z()));
    map.setState(p, k % 2 ? VoxelState::kOccupied : VoxelState::kUnknown);
  }
  map.commitUpdate();
  const std::vector<std::int64_t> sq = bruteForceSq(map);
  for (const double clip : {0.6, 2.0, 20.0}) {
    DistanceField df(clip);
    df.computeFull(map);
    EXPECT_EQ(countMismatches(df, map, toMetres(sq, 0.1, clip), "sparse clip " + std::to_string(clip)), 0);
  }
}

TEST(DistanceField, AllFreeReadsClipAndAllObstacleReadsZero) {
  const Index3 n(12, 9, 7);
  OccupancyMap map(gridConfig(n, 0.1));  // fresh map: all unknown = all obstacle
  DistanceField df(1.0);
  df.computeFull(map);
  for (std::size_t i = 0; i < map.numVoxels(); ++i) ASSERT_EQ(df.distance(i), 0.0f) << i;
  for (int z = 0; z < n.z(); ++z)
    for (int y = 0; y < n.y(); ++y)
      for (int x = 0; x < n.x(); ++x) map.setState(Index3(x, y, z), VoxelState::kFree);
  map.commitUpdate();
  for (const double clip : {1.0, 0.37, 50.0}) {
    DistanceField dfc(clip);
    dfc.computeFull(map);
    for (std::size_t i = 0; i < map.numVoxels(); ++i) ASSERT_EQ(dfc.distance(i), static_cast<float>(clip)) << i;
  }
  // Only grid voxels are obstacles: a single obstacle in a corner gives the exact distance
  // to it, not to the box boundary.
  map.setState(Index3(0, 0, 0), VoxelState::kOccupied);
  map.commitUpdate();
  df.computeFull(map);
  EXPECT_EQ(df.distance(Index3(0, 0, 0)), 0.0f);
  EXPECT_FLOAT_EQ(df.distance(Index3(3, 4, 0)), 0.5f);
  EXPECT_FLOAT_EQ(df.distance(Index3(2, 0, 0)), 0.2f);
  EXPECT_EQ(df.distance(Index3(11, 8, 6)), 1.0f);
}

/// Changes `count` random voxels inside `box`, alternating free->obstacle and obstacle->free
/// (the latter on voxels that were obstacles).
void scramble(OccupancyMap& map, const IndexBox& box, int count, std::mt19937& rng) {
  const Index3 e = box.max - box.min;
  int to_obstacle = 0, to_free = 0;
  for (int tries = 0; (to_obstacle < count || to_free < count) && tries < 2000 * count; ++tries) {
    const Index3 p = box.min + Index3(static_cast<int>(rng() % e.x()), static_cast<int>(rng() % e.y()),
                                      static_cast<int>(rng() % e.z()));
    const VoxelState s = map.state(p);
    if (s == VoxelState::kFree && to_obstacle < count) {
      map.setState(p, (to_obstacle++ % 2) ? VoxelState::kOccupied : VoxelState::kUnknown);
    } else if (s != VoxelState::kFree && to_free < count) {
      map.setState(p, VoxelState::kFree);
      ++to_free;
    }
  }
  EXPECT_EQ(to_obstacle, count);
  EXPECT_EQ(to_free, count);
  map.commitUpdate();
}

TEST(DistanceField, RegionRecomputeMatchesBruteForce) {
  const double clip = 0.5;
  std::mt19937 rng(5);
  struct RegionCase {
    Index3 dims;
    double density;
    IndexBox box;
  };
  const RegionCase cases[] = {
      {Index3(40, 31, 19), 0.05, IndexBox{Index3(10, 8, 4), Index3(18, 14, 9)}},
      {Index3(40, 31, 19), 0.30, IndexBox{Index3(0, 0, 0), Index3(6, 5, 4)}},     // at the grid corner
      {Index3(40, 31, 19), 0.02, IndexBox{Index3(33, 20, 12), Index3(40, 31, 19)}},  // opposite corner
      {Index3(23, 17, 11), 0.10, IndexBox{Index3(5, 2, 0), Index3(19, 15, 11)}},    // most of the grid
  };
  for (const RegionCase& rc : cases) {
    OccupancyMap map = randomMap(rc.dims, 0.1, rc.density, static_cast<std::uint32_t>(rng()));
    DistanceField df(clip);
    df.computeFull(map);
    const std::vector<float> before = df.data();
    scramble(map, rc.box, 6, rng);
    const std::vector<float> expected = bruteForce(map, clip);
    ASSERT_NE(before, expected) << "the change must alter the field for this test to mean anything";
    df.computeRegion(map, rc.box);
    EXPECT_EQ(countMismatches(df, map, expected, "computeRegion"), 0);
    EXPECT_EQ(df.mapVersion(), map.version());
    // An unchanged map: recomputing any region changes nothing.
    const std::vector<float> after = df.data();
    df.computeRegion(map, rc.box);
    EXPECT_EQ(df.data(), after);
    df.computeRegion(map, IndexBox{Index3(2, 3, 1), Index3(9, 7, 5)});
    EXPECT_EQ(df.data(), after);
    df.computeRegion(map, IndexBox{});
    EXPECT_EQ(df.data(), after);
    // A box reaching beyond the grid where it touches the grid's faces is clipped to it.
    IndexBox wild = rc.box;
    for (int a = 0; a < 3; ++a) {
      if (wild.min[a] == 0) wild.min[a] = -1000;
      if (wild.max[a] == rc.dims[a]) wild.max[a] = 1000000;
    }
    scramble(map, rc.box, 3, rng);
    df.computeRegion(map, wild);
    EXPECT_EQ(countMismatches(df, map, bruteForce(map, clip), "computeRegion, box beyond the grid"), 0);
  }
}

TEST(DistanceField, RegionRecomputeTouchesOnlyTheGrownBox) {
  // The map also changes far from the declared region; those changes must not show up, so
  // the recompute is really local, and inside the grown box values are exact.
  const double clip = 0.4;  // W = 4 voxels at r = 0.1
  OccupancyMap map = randomMap(Index3(60, 40, 20), 0.1, 0.05, 11);
  DistanceField df(clip);
  df.computeFull(map);
  const std::vector<float> before = df.data();
  std::mt19937 rng(3);
  const IndexBox declared{Index3(20, 15, 6), Index3(26, 22, 12)};
  scramble(map, declared, 8, rng);
  scramble(map, IndexBox{Index3(45, 0, 0), Index3(60, 40, 20)}, 30, rng);  // > 2W away in x
  const std::vector<float> expected = bruteForce(map, clip);
  df.computeRegion(map, declared);
  int inside_bad = 0, inside_changed = 0, outside_changed = 0, outside_needing_change = 0;
  for (std::size_t i = 0; i < map.numVoxels(); ++i) {
    const Index3 p = map.indexOf(i);
    const bool in_grown = (p.array() >= declared.min.array() - 4).all() && (p.array() < declared.max.array() + 4).all();
    if (in_grown) {
      inside_bad += df.distance(i) != expected[i];
      inside_changed += df.distance(i) != before[i];
    } else {
      outside_changed += df.distance(i) != before[i];
      if (p.x() >= 40) outside_needing_change += before[i] != expected[i];
    }
  }
  EXPECT_EQ(inside_bad, 0);
  EXPECT_GT(inside_changed, 0);
  EXPECT_EQ(outside_changed, 0);
  EXPECT_GT(outside_needing_change, 0) << "the far change must matter for this test to mean anything";
}

TEST(DistanceField, RegionRecomputeReachesFullClipRange) {
  // A single obstacle appearing (then vanishing) in open space changes voxels up to
  // W - 1 = ceil(clip/r) - 1 voxels away along an axis; all of them must be updated.
  const Index3 n(31, 29, 27);
  OccupancyMap map(gridConfig(n, 0.1));
  for (int z = 0; z < n.z(); ++z)
    for (int y = 0; y < n.y(); ++y)
      for (int x = 0; x < n.x(); ++x) map.setState(Index3(x, y, z), VoxelState::kFree);
  map.setState(Index3(0, 0, 0), VoxelState::kOccupied);
  map.commitUpdate();
  for (const double clip : {0.8, 0.75}) {
    DistanceField df(clip);
    df.computeFull(map);
    const Index3 c(15, 14, 13);
    map.setState(c, VoxelState::kUnknown);
    map.commitUpdate();
    df.computeRegion(map, IndexBox{c, c + Index3::Ones()});
    EXPECT_EQ(countMismatches(df, map, bruteForce(map, clip), "appear clip " + std::to_string(clip)), 0);
    EXPECT_LT(df.distance(Index3(15, 14, 13 - 7)), static_cast<float>(clip));  // 7 voxels away: changed
    map.setState(c, VoxelState::kFree);
    map.commitUpdate();
    df.computeRegion(map, IndexBox{c, c + Index3::Ones()});
    EXPECT_EQ(countMismatches(df, map, bruteForce(map, clip), "vanish clip " + std::to_string(clip)), 0);
  }
}

TEST(DistanceField, UpdateUsesChangedRegion) {
  const double clip = 0.6;
  OccupancyMap map = randomMap(Index3(48, 37, 21), 0.1, 0.04, 21);
  DistanceField df(clip);
  EXPECT_TRUE(df.empty());
  df.update(map);  // first call: full
  EXPECT_EQ(df.mapVersion(), map.version());
  EXPECT_EQ(countMismatches(df, map, bruteForce(map, clip), "first update"), 0);
  std::mt19937 rng(8);
  const IndexBox boxes[] = {IndexBox{Index3(3, 30, 2), Index3(9, 37, 8)}, IndexBox{Index3(20, 10, 10), Index3(30, 20, 21)},
                            IndexBox{Index3(40, 0, 0), Index3(48, 4, 3)}};
  for (const IndexBox& box : boxes) {
    const std::uint64_t v0 = map.version();
    scramble(map, box, 5, rng);
    ASSERT_GT(map.version(), v0);
    const IndexBox changed = map.changedRegionSince(df.mapVersion());
    ASSERT_FALSE(changed.empty());
    EXPECT_LT(changed.count(), map.numVoxels()) << "the changed region should be local";
    df.update(map);
    EXPECT_EQ(df.mapVersion(), map.version());
    EXPECT_EQ(countMismatches(df, map, bruteForce(map, clip), "update"), 0);
  }
  // Nothing changed: update does nothing.
  const std::vector<float> same = df.data();
  df.update(map);
  EXPECT_EQ(df.data(), same);
  EXPECT_EQ(df.mapVersion(), map.version());
}

TEST(DistanceField, RegionFallsBackToFullOnNewDims) {
  const double clip = 0.5;
  const OccupancyMap a = randomMap(Index3(20, 15, 10), 0.1, 0.1, 31);
  const OccupancyMap b = randomMap(Index3(17, 22, 8), 0.1, 0.1, 32);
  DistanceField df(clip);
  df.computeFull(a);
  df.computeRegion(b, IndexBox{Index3(1, 1, 1), Index3(3, 3, 3)});
  EXPECT_EQ(df.dims(), b.dims());
  EXPECT_EQ(countMismatches(df, b, bruteForce(b, clip), "fallback"), 0);
  DistanceField fresh(clip);
  fresh.computeRegion(a, IndexBox{Index3(1, 1, 1), Index3(3, 3, 3)});  // empty field: full
  EXPECT_EQ(countMismatches(fresh, a, bruteForce(a, clip), "fresh"), 0);
  DistanceField upd(clip);
  upd.computeFull(a);
  upd.update(b);
  EXPECT_EQ(countMismatches(upd, b, bruteForce(b, clip), "update on new dims"), 0);
}

TEST(DistanceField, DistanceAt) {
  const Index3 n(10, 8, 6);
  OccupancyMap map(gridConfig(n, 0.1, Vec3(-1.0, 2.0, 0.5)));
  std::mt19937 rng(41);
  for (int k = 0; k < 300; ++k)
    map.setState(Index3(static_cast<int>(rng() % n.x()), static_cast<int>(rng() % n.y()), static_cast<int>(rng() % n.z())),
                 VoxelState::kFree);
  map.commitUpdate();
  DistanceField df(1.0);
  EXPECT_EQ(df.distanceAt(map, map.voxelCenter_W(Index3(1, 1, 1))), 0.0f);  // not computed yet
  df.computeFull(map);
  for (std::size_t i = 0; i < map.numVoxels(); i += 7) {
    const Index3 p = map.indexOf(i);
    EXPECT_EQ(df.distanceAt(map, map.voxelCenter_W(p)), df.distance(p));
    EXPECT_EQ(df.distanceAt(map, map.voxelCenter_W(p) + Vec3(0.049, -0.049, 0.049)), df.distance(p));
  }
  const Vec3 c = map.voxelCenter_W(Index3(4, 4, 3));
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  for (const Vec3& out : {Vec3(map.origin_W() - Vec3(0.01, 0, 0)), Vec3(c + Vec3(0, -0.5, 0)), Vec3(c + Vec3(0, 0, 0.3)),
                          Vec3(c + Vec3(0.6, 0, 0)), Vec3(1e30, 0, 0), Vec3(-1e30, 1e30, 1e30), Vec3(nan, c.y(), c.z()),
                          Vec3(c.x(), inf, c.z())})
    EXPECT_EQ(df.distanceAt(map, out), 0.0f) << out.transpose();
  // At least one inside point with a positive value, so the outside checks mean something.
  bool any_positive = false;
  for (std::size_t i = 0; i < map.numVoxels(); ++i) any_positive |= df.distanceAt(map, map.voxelCenter_W(map.indexOf(i))) > 0.0f;
  EXPECT_TRUE(any_positive);
}

TEST(DistanceField, RejectsBadClip) {
  for (const double bad : {0.0, -1.0, -0.0, std::numeric_limits<double>::quiet_NaN(),
                           std::numeric_limits<double>::infinity()}) {
    try {
      DistanceField df(bad);
      ADD_FAILURE() << "clip " << bad << " accepted";
    } catch (const InvalidArgument& e) {
      const std::string msg = e.what();
      EXPECT_NE(msg.find("clip_m"), std::string::npos) << msg;
      EXPECT_NE(msg.find("> 0"), std::string::npos) << msg;
    }
  }
  EXPECT_NO_THROW(DistanceField(1e-6));
  EXPECT_NO_THROW(DistanceField(2.0));
  EXPECT_EQ(DistanceField(2.0).clip_m(), 2.0);
}

}  // namespace
}  // namespace voxplore
