#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <set>
#include <tuple>

#include "voxplore/core/error.hpp"
#include "voxplore/core/occupancy_map.hpp"

using namespace voxplore;

namespace {

MapConfig gridConfig(int nx, int ny, int nz, double r = 0.1) {
  MapConfig c;
  c.box_min_W = Vec3(-1.0, 2.0, 0.5);
  c.box_max_W = c.box_min_W + Vec3(nx, ny, nz) * r;
  c.resolution_m = r;
  return c;
}

std::set<std::tuple<int, int, int>> frontierSet(const OccupancyMap& m) {
  std::set<std::tuple<int, int, int>> s;
  for (std::size_t i : m.frontierIndices()) {
    const Index3 c = m.indexOf(i);
    s.insert({c.x(), c.y(), c.z()});
  }
  return s;
}

// Frontier by its definition (thesis §2.4.1), evaluated from scratch.
bool bruteFrontier(const OccupancyMap& m, const Index3& c, bool no_occupied) {
  if (m.state(c) != VoxelState::kUnknown) return false;
  bool any_free = false, any_occ = false;
  for (int a = 0; a < 3; ++a)
    for (int s = -1; s <= 1; s += 2) {
      Index3 n = c;
      n[a] += s;
      if (!m.contains(n)) continue;
      any_free |= m.state(n) == VoxelState::kFree;
      any_occ |= m.state(n) == VoxelState::kOccupied;
    }
  return any_free && !(no_occupied && any_occ);
}

}  // namespace

TEST(OccupancyMap, GeometryAndIndexing) {
  OccupancyMap m(gridConfig(7, 5, 3, 0.2));
  EXPECT_EQ(m.dims(), Index3(7, 5, 3));
  EXPECT_EQ(m.numVoxels(), 105u);
  const Index3 c(6, 2, 1);
  EXPECT_EQ(m.indexOf(m.linearIndex(c)), c);
  EXPECT_EQ(m.voxelAt(m.voxelCenter_W(c)), c);
  EXPECT_EQ(m.voxelAt(Vec3(-1.0 + 1e-9, 2.0 + 1e-9, 0.5 + 1e-9)), Index3(0, 0, 0));
  EXPECT_FALSE(m.contains(m.voxelAt(Vec3(-1.01, 2.1, 0.6))));
  EXPECT_EQ(m.stateAt(Vec3(100, 100, 100)), VoxelState::kUnknown);
  EXPECT_EQ(m.numFree() + m.numOccupied(), 0u);
  EXPECT_DOUBLE_EQ(m.exploredVolume_m3(), 0.0);
}

TEST(OccupancyMap, StateThresholdsFollowTheThesis) {
  EXPECT_EQ(stateFromTsdf(1.0f), VoxelState::kFree);
  EXPECT_EQ(stateFromTsdf(0.34f), VoxelState::kFree);
  EXPECT_EQ(stateFromTsdf(1.0f / 3.0f), VoxelState::kOccupied);
  EXPECT_EQ(stateFromTsdf(0.0f), VoxelState::kOccupied);
  EXPECT_EQ(stateFromTsdf(-1.0f / 3.0f), VoxelState::kOccupied);
  EXPECT_EQ(stateFromTsdf(-0.34f), VoxelState::kUnknown);
  EXPECT_EQ(stateFromTsdf(-1.0f), VoxelState::kUnknown);
}

TEST(OccupancyMap, FuseIsAWeightedRunningAverageWithCap) {
  MapConfig c = gridConfig(2, 2, 2);
  c.weight_cap = 3;
  OccupancyMap m(c);
  m.fuse(0, 1.0f, 1);
  EXPECT_FLOAT_EQ(m.voxel(0).tsdf, 1.0f);
  EXPECT_EQ(m.voxel(0).state, VoxelState::kFree);
  m.fuse(0, 0.0f, 1);  // (1·1 + 0·1) / 2
  EXPECT_FLOAT_EQ(m.voxel(0).tsdf, 0.5f);
  m.fuse(0, -1.0f, 1);  // (0.5·2 − 1) / 3 = 0
  EXPECT_FLOAT_EQ(m.voxel(0).tsdf, 0.0f);
  EXPECT_EQ(m.voxel(0).state, VoxelState::kOccupied);
  EXPECT_EQ(m.voxel(0).weight, 3);
  m.fuse(0, -1.0f, 1);  // weight capped at 3: (0·3 − 1) / 4
  EXPECT_FLOAT_EQ(m.voxel(0).tsdf, -0.25f);
  EXPECT_EQ(m.voxel(0).weight, 3);
  EXPECT_EQ(m.numOccupied(), 1u);
  EXPECT_EQ(m.commitUpdate(), 1u);  // net change of the one voxel: unknown → occupied
}

TEST(OccupancyMap, HandBuiltFrontiersAreExactlyTheExpectedSet) {
  for (bool variant : {false, true}) {
    MapConfig c = gridConfig(5, 5, 1);
    c.frontier_requires_no_occupied_neighbour = variant;
    OccupancyMap m(c);
    m.setState(Index3(2, 2, 0), VoxelState::kFree);
    m.setState(Index3(3, 2, 0), VoxelState::kOccupied);
    m.setState(Index3(1, 3, 0), VoxelState::kOccupied);
    EXPECT_EQ(m.commitUpdate(), 3u);
    using S = std::set<std::tuple<int, int, int>>;
    if (!variant) {
      EXPECT_EQ(frontierSet(m), (S{{1, 2, 0}, {2, 1, 0}, {2, 3, 0}}));
    } else {
      // (1, 2) and (2, 3) touch the occupied (1, 3): not frontiers in the original code's variant.
      EXPECT_EQ(frontierSet(m), (S{{2, 1, 0}}));
    }
    EXPECT_EQ(m.numFrontiers(), variant ? 1u : 3u);

    m.setState(Index3(2, 2, 0), VoxelState::kUnknown);
    m.setState(Index3(2, 1, 0), VoxelState::kFree);
    m.commitUpdate();
    if (!variant) {
      EXPECT_EQ(frontierSet(m), (S{{1, 1, 0}, {3, 1, 0}, {2, 0, 0}, {2, 2, 0}}));
    } else {
      EXPECT_EQ(frontierSet(m), (S{{1, 1, 0}, {2, 0, 0}}));  // (2,2) and (3,1) touch (3,2)
    }
    EXPECT_EQ(m.numFree(), 1u);
    EXPECT_EQ(m.numOccupied(), 2u);
    EXPECT_DOUBLE_EQ(m.exploredVolume_m3(), 3 * 0.001);
  }
}

TEST(OccupancyMap, IncrementalFlagsAndCountsMatchADefinitionScan) {
  for (bool variant : {false, true}) {
    MapConfig c = gridConfig(19, 13, 10);
    c.frontier_requires_no_occupied_neighbour = variant;
    OccupancyMap m(c);
    std::mt19937 rng(variant ? 11 : 5);
    std::uniform_int_distribution<int> X(0, 18), Y(0, 12), Z(0, 9), S(0, 2);
    std::uint64_t last_version = m.version();
    for (int round = 0; round < 30; ++round) {
      Index3 lo(X(rng), Y(rng), Z(rng));
      Index3 touched_min = m.dims(), touched_max = Index3::Zero();
      for (int n = 0; n < 80; ++n) {
        const Index3 p = (lo + Index3(X(rng) % 5, Y(rng) % 5, Z(rng) % 5)).cwiseMin(m.dims() - Index3::Ones());
        m.setState(p, static_cast<VoxelState>(S(rng)));
        touched_min = touched_min.cwiseMin(p);
        touched_max = touched_max.cwiseMax(p);
      }
      m.commitUpdate();
      std::size_t n_free = 0, n_occ = 0, n_front = 0;
      for (int z = 0; z < 10; ++z)
        for (int y = 0; y < 13; ++y)
          for (int x = 0; x < 19; ++x) {
            const Index3 p(x, y, z);
            ASSERT_EQ(m.isFrontier(p), bruteFrontier(m, p, variant)) << x << " " << y << " " << z;
            n_free += m.state(p) == VoxelState::kFree;
            n_occ += m.state(p) == VoxelState::kOccupied;
            n_front += m.isFrontier(p);
          }
      EXPECT_EQ(m.numFree(), n_free);
      EXPECT_EQ(m.numOccupied(), n_occ);
      EXPECT_EQ(m.numFrontiers(), n_front);
      EXPECT_EQ(m.frontierIndices().size(), n_front);
      std::uint64_t block_front = 0, block_known = 0;
      for (std::size_t b = 0; b < m.numBlocks(); ++b) {
        block_front += m.blockFrontierCount(b);
        block_known += m.blockKnownCount(b);
      }
      EXPECT_EQ(block_front, n_front);
      EXPECT_EQ(block_known, n_free + n_occ);
      // The changed region covers every voxel set in this round (if any state changed).
      if (m.version() != last_version) {
        const IndexBox r = m.changedRegionSince(last_version);
        ASSERT_FALSE(r.empty());
        EXPECT_TRUE((r.min.array() <= touched_min.array()).all());
        EXPECT_TRUE((r.max.array() > touched_max.array()).all());
        EXPECT_TRUE(m.changedRegionSince(m.version()).empty());
        last_version = m.version();
      }
    }
  }
}

TEST(OccupancyMap, InvalidSettingsNameTheField) {
  auto expect_error = [](MapConfig c, const std::string& field) {
    try {
      OccupancyMap m(c);
      ADD_FAILURE() << "accepted invalid " << field;
    } catch (const InvalidArgument& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
  };
  MapConfig c = gridConfig(4, 4, 4);
  c.resolution_m = 0.0;
  expect_error(c, "resolution_m");
  c = gridConfig(4, 4, 4);
  c.box_max_W.x() = c.box_min_W.x();
  expect_error(c, "box_max_W");
  c = gridConfig(4, 4, 4);
  c.box_min_W.y() = std::nan("");
  expect_error(c, "box_min_W");
  c = gridConfig(4, 4, 4);
  c.truncation_voxels = 0.5;
  expect_error(c, "truncation_voxels");
  c = gridConfig(4, 4, 4);
  c.weight_cap = 70000;
  expect_error(c, "weight_cap");
  c = gridConfig(4, 4, 4);
  c.box_max_W = Vec3(1e4, 1e4, 1e4);
  c.resolution_m = 0.01;
  expect_error(c, "resolution_m");  // far too many voxels
  EXPECT_THROW(OccupancyMap(gridConfig(4, 4, 4)).setState(Index3(4, 0, 0), VoxelState::kFree), InvalidArgument);
}
