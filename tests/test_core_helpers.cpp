// Core helpers: angle wrapping, seeded draws and sub-seeds, range checks, the voxel walk.
#include <gtest/gtest.h>

#include <array>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <cmath>
#include <cstdint>
#include <functional>
#include <random>
#include <string>
#include <system_error>
#include <thread>
#include <utility>
#include <vector>

#include "voxplore/core/atomic_file.hpp"
#include "voxplore/core/crc32.hpp"
#include "voxplore/core/error.hpp"
#include "voxplore/core/math.hpp"
#include "voxplore/core/memory_budget.hpp"
#include "voxplore/core/parallel.hpp"
#include "voxplore/core/random.hpp"
#include "voxplore/core/validation.hpp"
#include "voxplore/core/voxel_ray_walk.hpp"

using namespace voxplore;

namespace {

using Cell = Eigen::Vector3i;

std::string messageOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const InvalidArgument& e) {
    return e.what();
  }
  return "(no InvalidArgument thrown)";
}

template <class Ties>
std::vector<Cell> segmentVoxels(const Eigen::Vector3d& qa, const Eigen::Vector3d& qb, const Ties& ties,
                                std::vector<double>* t_enter = nullptr) {
  std::vector<Cell> out;
  walkSegmentVoxels(qa, qb, ties, [&](const Cell& c, double t) {
    out.push_back(c);
    if (t_enter) t_enter->push_back(t);
    return true;
  });
  return out;
}

std::vector<Cell> cells(std::initializer_list<std::array<int, 3>> l) {
  std::vector<Cell> out;
  for (const auto& c : l) out.emplace_back(c[0], c[1], c[2]);
  return out;
}

const SupercoverTies kSupercover{1e-9};

}  // namespace

// --- math.hpp ---------------------------------------------------------------------------

TEST(CoreMath, WrapPiMapsToMinusPiPi) {
  EXPECT_DOUBLE_EQ(kTwoPi, 6.283185307179586);
  EXPECT_EQ(wrapPi(0.0), 0.0);
  EXPECT_EQ(wrapPi(kPi), -kPi);   // π and -π are one angle: the lower end is kept
  EXPECT_EQ(wrapPi(-kPi), -kPi);
  EXPECT_EQ(wrapPi(3.0 * kPi), -kPi);
  EXPECT_EQ(wrapPi(-3.0 * kPi), -kPi);
  EXPECT_EQ(wrapPi(-7.5), -1.2168146928204138);  // -7.5 + 2π
  EXPECT_EQ(wrapPi(7.5), 1.2168146928204138);
  EXPECT_NEAR(wrapPi(0.5 * kPi + 10.0 * kTwoPi), 0.5 * kPi, 1e-13);
  EXPECT_EQ(wrapPi(1.0), 1.0);
  EXPECT_EQ(wrapPi(-1.0), -1.0);
  // Exactly the formula every component used: fmod(a + π, 2π), + 2π if negative, − π.
  for (const double a : {-100.0, -7.5, -3.2, -0.1, 0.1, 2.9, 3.2, 9.42, 1e3}) {
    double w = std::fmod(a + kPi, 2.0 * kPi);
    if (w < 0) w += 2.0 * kPi;
    EXPECT_EQ(wrapPi(a), w - kPi) << a;
    EXPECT_GE(wrapPi(a), -kPi);
    EXPECT_LE(wrapPi(a), kPi);
  }
}

// --- random.hpp -------------------------------------------------------------------------

TEST(CoreRandom, SubSeedIsSplitmix64) {
  // splitmix64's first output for state 0 is the published reference value 0xe220a8397b1dcdaf.
  EXPECT_EQ(subSeed(0, 0), 0xe220a8397b1dcdafull);
  EXPECT_EQ(subSeed(0, 1), 0x6e789e6aa1b965f4ull);
  EXPECT_EQ(subSeed(1, 0), 0x910a2dec89025cc1ull);
  EXPECT_EQ(subSeed(42, 3), 0x581ce1ff0e4ae394ull);
  EXPECT_EQ(subSeed(0xFFFFFFFFFFFFFFFFull, 7), 0x405da438a39e8064ull);
  EXPECT_EQ(subSeed(123456789, 4), 0x1a1d587cd12d2d6bull);
}

TEST(CoreRandom, SubSeed32FoldsTheHalvesOfSubSeed) {
  EXPECT_EQ(subSeed32(0, 0), 0x993d6596u);
  EXPECT_EQ(subSeed32(0, 1), 0xcfc1fb9eu);
  EXPECT_EQ(subSeed32(42, 3), 0x5656026bu);
  EXPECT_EQ(subSeed32(0xFFFFFFFFFFFFFFFFull, 7), 0xe3c3245cu);
  for (std::uint64_t seed : {0ull, 1ull, 7ull, 42ull, 0xDEADBEEFull, 0xFFFFFFFFFFFFFFFFull})
    for (std::uint64_t stream = 0; stream < 8; ++stream) {
      const std::uint64_t z = subSeed(seed, stream);
      EXPECT_EQ(subSeed32(seed, stream), static_cast<std::uint32_t>(z ^ (z >> 32)));
    }
}

TEST(CoreRandom, UniformBelowStaysBelowNAndHitsEveryValue) {
  std::mt19937_64 rng(3);
  for (const std::uint64_t n : {1ull, 2ull, 3ull, 5ull, 7ull, 8ull, 9ull}) {
    std::vector<int> hits(n, 0);
    for (int k = 0; k < 2000; ++k) {
      const std::uint64_t v = uniformBelow(rng, n);
      ASSERT_LT(v, n);
      ++hits[v];
    }
    for (std::uint64_t v = 0; v < n; ++v) EXPECT_GT(hits[v], 0) << "n = " << n << ", value " << v;
  }
  std::mt19937_64 big(5);
  const std::uint64_t n = (1ull << 63) + 1;  // worst case for the rejection: about one in two kept
  for (int k = 0; k < 100; ++k) EXPECT_LT(uniformBelow(big, n), n);
}

TEST(CoreRandom, UniformBelowIsTheMaskedRawOutput) {
  // n = 6: mask 7, draws of 6 or 7 rejected; the kept draws are the raw outputs masked.
  std::mt19937_64 a(11), b(11);
  for (int k = 0; k < 200; ++k) {
    std::uint64_t expect;
    do expect = b() & 7u;
    while (expect >= 6);
    EXPECT_EQ(uniformBelow(a, 6), expect);
  }
}

TEST(CoreRandom, UnitDrawsAreDefinedByTheRawOutput) {
  // std::mt19937_64's first output for the default seed 5489 is fixed by the standard.
  std::mt19937_64 e;
  EXPECT_EQ(e(), 14514284786278117030ull);  // (>> 11) = 7087053118299861
  e.seed();
  EXPECT_EQ(uniform01(e), 0x1.92da3239eded5p-1);  // 7087053118299861 · 2^-53
  e.seed();
  // (7087053118299861 + 0.5) · 2^-53: above 2^52 the half rounds to even, here up.
  EXPECT_EQ(uniformOpen01(e), 0x1.92da3239eded6p-1);
  std::mt19937_64 r(99);
  for (int k = 0; k < 10000; ++k) {
    const double u = uniform01(r), v = uniformOpen01(r);
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
    ASSERT_GT(v, 0.0);
    ASSERT_LE(v, 1.0);
  }
}

// --- validation.hpp ---------------------------------------------------------------------

TEST(CoreValidation, MessagesNameTheFieldTheValueAndTheRange) {
  EXPECT_EQ(messageOf([] { requireInRangeOpenLow("quadrotor", "body_mass_kg", -1.0, 0.0, 1000.0, "kg"); }),
            "quadrotor.body_mass_kg = -1 is out of range; allowed: (0, 1000] kg");
  EXPECT_EQ(messageOf([] { requireInRange("quadrotor", "rotor_drag_coefficient", -1e-5, 0.0, 1.0, "N/((rad/s)(m/s))"); }),
            "quadrotor.rotor_drag_coefficient = -1e-05 is out of range; allowed: [0, 1] N/((rad/s)(m/s))");
  EXPECT_EQ(messageOf([] { requireInOpenRange("geometric_controller", "max_tilt_rad", 1.5, 0.0, 1.5, "rad"); }),
            "geometric_controller.max_tilt_rad = 1.5 is out of range; allowed: (0, 1.5) rad");
  EXPECT_EQ(messageOf([] { requireInRangeOpenHigh("rrt_star", "goal_bias", 1.0, 0.0, 1.0); }),
            "rrt_star.goal_bias = 1 is out of range; allowed: [0, 1)");
  EXPECT_EQ(messageOf([] { requireInRangeOpenLow("quadrotor", "max_rotor_speed_radps", 0.0, 0.0, 1e5, "rad/s"); }),
            "quadrotor.max_rotor_speed_radps = 0 is out of range; allowed: (0, 1e5] rad/s");
  EXPECT_EQ(messageOf([] { requireInRange("a", "b", std::nan(""), 0.0, 1.0); }),
            "a.b = nan is out of range; allowed: [0, 1]");
  EXPECT_EQ(messageOf([] { requireInRange("a", "b", INFINITY, 0.0, 1.0); }),
            "a.b = inf is out of range; allowed: [0, 1]");
}

TEST(CoreValidation, EndsBelongToTheIntervalAsDeclared) {
  EXPECT_NO_THROW(requireInRange("a", "b", 0.0, 0.0, 1.0));
  EXPECT_NO_THROW(requireInRange("a", "b", 1.0, 0.0, 1.0));
  EXPECT_THROW(requireInRange("a", "b", 1.0 + 1e-12, 0.0, 1.0), InvalidArgument);
  EXPECT_THROW(requireInRangeOpenLow("a", "b", 0.0, 0.0, 1.0), InvalidArgument);
  EXPECT_NO_THROW(requireInRangeOpenLow("a", "b", 1.0, 0.0, 1.0));
  EXPECT_NO_THROW(requireInRangeOpenHigh("a", "b", 0.0, 0.0, 1.0));
  EXPECT_THROW(requireInRangeOpenHigh("a", "b", 1.0, 0.0, 1.0), InvalidArgument);
  EXPECT_THROW(requireInOpenRange("a", "b", 0.0, 0.0, 1.0), InvalidArgument);
  EXPECT_NO_THROW(requireInOpenRange("a", "b", 0.5, 0.0, 1.0));
  EXPECT_THROW(requireInOpenRange("a", "b", -INFINITY, -INFINITY, 1.0), InvalidArgument);
}

TEST(CoreValidation, BoundsAreWrittenAsInTheDocs) {
  EXPECT_EQ(intervalText(0.0, 1000.0, IntervalEnds::kOpenLow, "kg"), "(0, 1000] kg");
  EXPECT_EQ(intervalText(0.001, 0.5, IntervalEnds::kClosed, "rad"), "[0.001, 0.5] rad");
  EXPECT_EQ(intervalText(0.0, 1e4, IntervalEnds::kOpenLow), "(0, 1e4]");
  EXPECT_EQ(intervalText(0.0, 1e5, IntervalEnds::kOpenLow, "rad/s"), "(0, 1e5] rad/s");
  EXPECT_EQ(intervalText(0.0, 1e6, IntervalEnds::kOpenLow), "(0, 1e6]");
  EXPECT_EQ(intervalText(0.0, 1e8, IntervalEnds::kClosed), "[0, 1e8]");
  EXPECT_EQ(intervalText(-1e4, 2.5e6, IntervalEnds::kOpen), "(-1e4, 2.5e6)");
  EXPECT_EQ(intervalText(12345.0, 16384.0, IntervalEnds::kClosed), "[12345, 16384]");
  EXPECT_EQ(intervalText(0.0, 1.0, IntervalEnds::kOpenHigh), "[0, 1)");
}

// --- voxel_ray_walk.hpp -----------------------------------------------------------------

TEST(VoxelRayWalk, AxisAlignedSegment) {
  std::vector<double> t;
  const auto v = segmentVoxels({0.5, 0.5, 0.5}, {3.5, 0.5, 0.5}, kSupercover, &t);
  EXPECT_EQ(v, cells({{0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {3, 0, 0}}));
  ASSERT_EQ(t.size(), 4u);
  EXPECT_EQ(t[0], 0.0);
  EXPECT_DOUBLE_EQ(t[1], 1.0 / 6.0);
  EXPECT_DOUBLE_EQ(t[2], 0.5);
  EXPECT_DOUBLE_EQ(t[3], 5.0 / 6.0);
  EXPECT_EQ(segmentVoxels({0.5, 0.5, 0.5}, {3.5, 0.5, 0.5}, OneAxisTies{}), v);
  // Backwards along y.
  EXPECT_EQ(segmentVoxels({0.5, 2.5, 0.5}, {0.5, -0.5, 0.5}, kSupercover),
            cells({{0, 2, 0}, {0, 1, 0}, {0, 0, 0}, {0, -1, 0}}));
}

TEST(VoxelRayWalk, DiagonalThroughAnEdge) {
  // Crosses x = 1 and y = 1 together at t = 0.5.
  const Eigen::Vector3d a(0.5, 0.5, 0.5), b(1.5, 1.5, 0.5);
  EXPECT_EQ(segmentVoxels(a, b, kSupercover), cells({{0, 0, 0}, {0, 1, 0}, {1, 0, 0}, {1, 1, 0}}));
  EXPECT_EQ(segmentVoxels(a, b, SupercoverTies{0.0}), cells({{0, 0, 0}, {0, 1, 0}, {1, 0, 0}, {1, 1, 0}}));
  EXPECT_EQ(segmentVoxels(a, b, OneAxisTies{}), cells({{0, 0, 0}, {1, 0, 0}, {1, 1, 0}}));
  // A near miss of the edge (y crosses 5e-13 earlier): the tolerance still takes both
  // grazed voxels, an exact test only the one the segment really passes through.
  const Eigen::Vector3d b_near(1.5, 1.5 + 1e-12, 0.5);
  EXPECT_EQ(segmentVoxels(a, b_near, kSupercover), cells({{0, 0, 0}, {0, 1, 0}, {1, 0, 0}, {1, 1, 0}}));
  EXPECT_EQ(segmentVoxels(a, b_near, SupercoverTies{0.0}), cells({{0, 0, 0}, {0, 1, 0}, {1, 1, 0}}));
  EXPECT_EQ(segmentVoxels(a, b_near, OneAxisTies{}), cells({{0, 0, 0}, {0, 1, 0}, {1, 1, 0}}));
}

TEST(VoxelRayWalk, DiagonalThroughACorner) {
  const Eigen::Vector3d a(0.5, 0.5, 0.5), b(1.5, 1.5, 1.5);
  std::vector<double> t;
  // The six voxels grazed at the corner, by decreasing axis mask, then the far one.
  EXPECT_EQ(segmentVoxels(a, b, kSupercover, &t), cells({{0, 0, 0},
                                                         {0, 1, 1},
                                                         {1, 0, 1},
                                                         {0, 0, 1},
                                                         {1, 1, 0},
                                                         {0, 1, 0},
                                                         {1, 0, 0},
                                                         {1, 1, 1}}));
  for (std::size_t k = 1; k < t.size(); ++k) EXPECT_EQ(t[k], 0.5);
  EXPECT_EQ(segmentVoxels(a, b, OneAxisTies{}), cells({{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {1, 1, 1}}));
}

TEST(VoxelRayWalk, ZeroLengthSegmentVisitsItsVoxelOnce) {
  const Eigen::Vector3d p(2.25, 3.5, -0.75);
  EXPECT_EQ(segmentVoxels(p, p, kSupercover), cells({{2, 3, -1}}));
  EXPECT_EQ(segmentVoxels(p, p, OneAxisTies{}), cells({{2, 3, -1}}));
  // A ray of length zero enters nothing.
  LinearCells box(Cell(4, 4, 4));
  int n = 0;
  const VoxelWalkEnd end = walkVoxels(Eigen::Vector3d(1.5, 1.5, 1.5), Eigen::Vector3d(1, 0, 0), 0.0, OneAxisTies{},
                                      box, [&](std::ptrdiff_t, double) { return ++n, true; });
  EXPECT_EQ(n, 0);
  EXPECT_EQ(end.reason, VoxelWalkEnd::Reason::kEnd);
}

TEST(VoxelRayWalk, SegmentStartingOnAFace) {
  std::vector<double> t;
  // floor() puts a start on x = 1 in voxel 1; the end on x = 3 is in voxel 3.
  EXPECT_EQ(segmentVoxels({1.0, 0.5, 0.5}, {3.0, 0.5, 0.5}, kSupercover, &t), cells({{1, 0, 0}, {2, 0, 0}, {3, 0, 0}}));
  EXPECT_EQ(t, (std::vector<double>{0.0, 0.5, 1.0}));
  // The classic walk stops short of the face at t = 1; the end voxel is still visited last.
  t.clear();
  EXPECT_EQ(segmentVoxels({1.0, 0.5, 0.5}, {3.0, 0.5, 0.5}, OneAxisTies{}, &t), cells({{1, 0, 0}, {2, 0, 0}, {3, 0, 0}}));
  EXPECT_EQ(t, (std::vector<double>{0.0, 0.5, 1.0}));
  // Leaving a face backwards: the start voxel, then at once the one behind the face.
  t.clear();
  EXPECT_EQ(segmentVoxels({2.0, 0.5, 0.5}, {0.5, 0.5, 0.5}, kSupercover, &t), cells({{2, 0, 0}, {1, 0, 0}, {0, 0, 0}}));
  ASSERT_EQ(t.size(), 3u);
  EXPECT_EQ(t[1], 0.0);
  EXPECT_DOUBLE_EQ(t[2], 2.0 / 3.0);
}

TEST(VoxelRayWalk, VisitorStopsTheWalk) {
  std::vector<Cell> seen;
  const bool done = walkSegmentVoxels(Eigen::Vector3d(0.5, 0.5, 0.5), Eigen::Vector3d(5.5, 0.5, 0.5), kSupercover,
                                      [&](const Cell& c, double) {
                                        seen.push_back(c);
                                        return c.x() < 2;
                                      });
  EXPECT_FALSE(done);
  EXPECT_EQ(seen, cells({{0, 0, 0}, {1, 0, 0}, {2, 0, 0}}));
}

TEST(VoxelRayWalk, LinearIndicesInABox) {
  const Cell dims(4, 3, 2);  // index x + 4 y + 12 z
  auto walk = [&](const Eigen::Vector3d& o, const Eigen::Vector3d& d, double len, std::vector<std::ptrdiff_t>* idx,
                  std::vector<double>* t) {
    LinearCells box(dims);
    return walkVoxels(o, d, len, OneAxisTies{}, box, [&](std::ptrdiff_t i, double te) {
      idx->push_back(i);
      t->push_back(te);
      return true;
    });
  };
  std::vector<std::ptrdiff_t> idx;
  std::vector<double> t;
  VoxelWalkEnd end = walk({0.5, 1.5, 0.5}, {1, 0, 0}, 10.0, &idx, &t);
  EXPECT_EQ(idx, (std::vector<std::ptrdiff_t>{4, 5, 6, 7}));
  EXPECT_EQ(t, (std::vector<double>{0.0, 0.5, 1.5, 2.5}));
  EXPECT_EQ(end.reason, VoxelWalkEnd::Reason::kLeftGrid);
  EXPECT_EQ(end.t, 3.5);
  // Stopped by the length: the voxel entered exactly at len is not entered (half-open ray).
  idx.clear();
  t.clear();
  end = walk({0.5, 1.5, 0.5}, {1, 0, 0}, 1.5, &idx, &t);
  EXPECT_EQ(idx, (std::vector<std::ptrdiff_t>{4, 5}));
  EXPECT_EQ(end.reason, VoxelWalkEnd::Reason::kEnd);
  EXPECT_EQ(end.t, 1.5);
  // Backwards along x, then up through the top.
  idx.clear();
  t.clear();
  end = walk({2.5, 1.5, 1.5}, {-1, 0, 0}, 10.0, &idx, &t);
  EXPECT_EQ(idx, (std::vector<std::ptrdiff_t>{18, 17, 16}));
  EXPECT_EQ(end.t, 2.5);
  idx.clear();
  t.clear();
  end = walk({0.5, 0.5, 0.25}, {0, 0, 1}, 10.0, &idx, &t);
  EXPECT_EQ(idx, (std::vector<std::ptrdiff_t>{0, 12}));
  EXPECT_EQ(end.reason, VoxelWalkEnd::Reason::kLeftGrid);
  EXPECT_EQ(end.t, 1.75);
  // A 45° ray in the xy plane through the (1, 1) edge: x first, then y at the same t.
  idx.clear();
  t.clear();
  const double s = std::sqrt(0.5);
  walk({0.5, 0.5, 0.5}, {s, s, 0}, 1.0, &idx, &t);
  EXPECT_EQ(idx, (std::vector<std::ptrdiff_t>{0, 1, 5}));
  EXPECT_EQ(t[1], t[2]);
  // A start outside the box visits nothing.
  idx.clear();
  t.clear();
  end = walk({-0.5, 0.5, 0.5}, {1, 0, 0}, 10.0, &idx, &t);
  EXPECT_TRUE(idx.empty());
  EXPECT_EQ(end.reason, VoxelWalkEnd::Reason::kStartOutside);
}

// --- checksums, workers, memory limits ----------------------------------------------------

TEST(CoreCrc32, MatchesTheCheckValueAndContinues) {
  EXPECT_EQ(crc32("123456789", 9), 0xCBF43926u);  // the CRC-32/ISO-HDLC check value
  EXPECT_EQ(crc32("", 0), 0u);
  EXPECT_EQ(crc32("56789", 5, crc32("1234", 4)), 0xCBF43926u);
}

TEST(CoreParallel, EveryWorkerRunsOnceWhateverThreadsTheOsRefuses) {
  for (int refuse_after : {0, 1, 2, 100}) {
    int started = 0;
    const ThreadStarter start = [&](std::function<void()> body) {
      if (started == refuse_after) throw std::system_error(std::make_error_code(std::errc::resource_unavailable_try_again));
      ++started;
      return std::thread(std::move(body));
    };
    std::vector<int> runs(5, 0);
    runWorkers(5, [&](int w) { ++runs[static_cast<std::size_t>(w)]; }, start);
    EXPECT_EQ(runs, std::vector<int>(5, 1)) << "refused after " << refuse_after;
    EXPECT_EQ(started, std::min(refuse_after, 4));
  }
  // A worker's exception reaches the caller after every worker has finished.
  std::vector<int> done(4, 0);
  EXPECT_THROW(runWorkers(4,
                          [&](int w) {
                            done[static_cast<std::size_t>(w)] = 1;
                            if (w == 2) throw InvalidArgument("worker 2");
                          }),
               InvalidArgument);
  EXPECT_EQ(done, std::vector<int>(4, 1));
  int single = 0;
  runWorkers(1, [&](int w) { single += w + 1; });
  runWorkers(0, [&](int) { single += 10; });
  EXPECT_EQ(single, 1);
}

TEST(CoreMemoryBudget, TheTightestLimitWinsAndNamesItself) {
  MemoryReadings r;
  EXPECT_EQ(tightestMemoryLimit(r).bytes, kNoMemoryLimit);
  EXPECT_EQ(tightestMemoryLimit(r).source, "no known limit");
  r.available = 20'000'000'000;
  EXPECT_EQ(tightestMemoryLimit(r).bytes, 20'000'000'000u);
  EXPECT_EQ(tightestMemoryLimit(r).source, "the machine's available memory (MemAvailable)");
  r.address_space_limit = 6'000'000'000;
  r.mapped = 250'000'000;
  const MemoryLimit as = tightestMemoryLimit(r);
  EXPECT_EQ(as.bytes, 5'750'000'000u);
  EXPECT_EQ(as.source, "the address-space limit (ulimit -v) of 6 GB, 250 MB of it in use,");
  r.cgroup_max = 4'000'000'000;
  r.cgroup_current = 1'000'000'000;
  EXPECT_EQ(tightestMemoryLimit(r).bytes, 3'000'000'000u);
  EXPECT_EQ(tightestMemoryLimit(r).source, "the cgroup memory limit (memory.max) of 4 GB, 1 GB of it in use,");
  r.mapped = 7'000'000'000;  // more mapped than the limit: nothing left, not a wrapped number
  EXPECT_EQ(tightestMemoryLimit(r).bytes, 0u);
  EXPECT_EQ(formatBytes(3'037'500'000), "3.04 GB");
  EXPECT_EQ(formatBytes(412'000'000), "412 MB");
  // This process: whatever the limit, a request beyond it names what asked.
  try {
    requireMemory("a test grid", kNoMemoryLimit - 1);
    if (memoryLimit().bytes < kNoMemoryLimit - 1) FAIL() << "no ResourceError";
  } catch (const ResourceError& e) {
    EXPECT_EQ(std::string(e.what()).rfind("a test grid needs about ", 0), 0u) << e.what();
  }
  EXPECT_NO_THROW(requireMemory("a small grid", 1000));
}

TEST(AtomicFile, ReplacesTheFileWholeOrLeavesTheOldOne) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::path(::testing::TempDir()) / "voxplore_atomic_file";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string path = (dir / "out.txt").string();
  const auto read = [&] {
    std::ifstream f(path, std::ios::binary);
    std::stringstream s;
    s << f.rdbuf();
    return s.str();
  };
  voxplore::writeFileAtomically(path, std::string("first\n"));
  EXPECT_EQ(read(), "first\n");
  voxplore::writeFileAtomically(path, [](std::ostream& o) { o << "second " << 2 << '\n'; });
  EXPECT_EQ(read(), "second 2\n");
  // A writer that fails half way: the old file stays, no temporary file is left.
  EXPECT_THROW(voxplore::writeFileAtomically(path,
                                            [](std::ostream& o) {
                                              o << "half";
                                              throw voxplore::Error("disk on fire");
                                            }),
               voxplore::Error);
  EXPECT_EQ(read(), "second 2\n");
  EXPECT_FALSE(fs::exists(path + ".tmp"));
  // A folder that does not exist: the error names the file.
  try {
    voxplore::writeFileAtomically((dir / "no" / "such.txt").string(), std::string("x"));
    FAIL() << "accepted";
  } catch (const voxplore::Error& e) {
    EXPECT_NE(std::string(e.what()).find("such.txt"), std::string::npos) << e.what();
  }
  fs::remove_all(dir);
}
