// The mapper facade: frames written through it, the distance-field refresh schedule, the
// vehicle's own sphere cleared, and its settings; and the grid geometry it shares.
#include <gtest/gtest.h>

#include <cmath>

#include "sim/world/box_world.hpp"
#include "voxplore/core/error.hpp"
#include "voxplore/core/grid_geometry.hpp"
#include "voxplore/core/mapper.hpp"

using namespace voxplore;

namespace {

MapperConfig roomConfig() {
  MapperConfig c;
  c.map.box_min_W = Vec3(-2.0, -2.0, 0.0);
  c.map.box_max_W = Vec3(2.0, 2.0, 2.0);
  c.map.resolution_m = 0.1;
  c.edf_clip_m = 1.0;
  c.edf_period_s = 0.5;
  return c;
}

constexpr TimeNs kMs = 1000000;

}  // namespace

TEST(GridGeometry, CoversTheBoxAndAgreesWithTheMap) {
  MapConfig mc;
  mc.box_min_W = Vec3(-1.0, 0.0, 0.0);
  mc.box_max_W = Vec3(1.05, 1.0, 0.5);  // 20.5 voxels in x: rounded up
  mc.resolution_m = 0.1;
  const GridGeometry g = GridGeometry::covering(mc);
  EXPECT_EQ(g.dims(), Index3(21, 10, 5));
  EXPECT_EQ(g.numVoxels(), 21u * 10u * 5u);
  const OccupancyMap map(mc);
  EXPECT_EQ(map.grid(), g);
  EXPECT_EQ(g.voxelAt(Vec3(-1.0, 0.0, 0.0)), Index3(0, 0, 0));
  EXPECT_EQ(g.voxelAt(Vec3(-1.0001, 0.0, 0.0)), Index3(-1, 0, 0));
  EXPECT_FALSE(g.contains(Index3(-1, 0, 0)));
  EXPECT_TRUE(g.contains(Index3(20, 9, 4)));
  EXPECT_FALSE(g.contains(Index3(21, 9, 4)));
  const Index3 ijk(3, 7, 2);
  EXPECT_EQ(g.indexOf(g.linearIndex(ijk)), ijk);
  EXPECT_EQ(g.linearIndex(ijk), static_cast<std::size_t>((2 * 10 + 7) * 21 + 3));
  EXPECT_NEAR((g.voxelCenter_W(ijk) - Vec3(-0.65, 0.75, 0.25)).norm(), 0.0, 1e-12);
  mc.resolution_m = -1.0;
  EXPECT_THROW(GridGeometry::covering(mc), InvalidArgument);
}

TEST(Mapper, RefreshesTheDistanceFieldOnThePeriodsOfTheCallersClock) {
  Mapper m(roomConfig(), PinholeCamera(CameraConfig::flybo()));
  EXPECT_TRUE(m.distanceField().empty());
  EXPECT_TRUE(m.refreshIfDue(3 * kMs));  // the first call always refreshes
  EXPECT_FALSE(m.distanceField().empty());
  EXPECT_FALSE(m.refreshIfDue(4 * kMs));
  EXPECT_FALSE(m.refreshIfDue(499 * kMs));
  m.refreshNow();  // a planner call does not move the schedule
  EXPECT_TRUE(m.refreshIfDue(500 * kMs));
  EXPECT_FALSE(m.refreshIfDue(999 * kMs));
  EXPECT_TRUE(m.refreshIfDue(1700 * kMs));  // late: refreshed, next due at 2.0 s
  EXPECT_FALSE(m.refreshIfDue(1999 * kMs));
  EXPECT_TRUE(m.refreshIfDue(2000 * kMs));
}

TEST(Mapper, ClearsOnlyTheUnknownVoxelsOfTheVehiclesSphere) {
  Mapper m(roomConfig(), PinholeCamera(CameraConfig::flybo()));
  OccupancyMap& map = m.mutableMap();
  const Vec3 p(0.05, 0.05, 1.05);  // a voxel centre
  const Index3 occupied = map.voxelAt(p + Vec3(0.2, 0.0, 0.0));
  map.setState(occupied, VoxelState::kOccupied);
  map.commitUpdate();
  m.clearSphere(p, 0.31);
  std::size_t inside = 0;
  for (int z = 0; z < map.dims().z(); ++z)
    for (int y = 0; y < map.dims().y(); ++y)
      for (int x = 0; x < map.dims().x(); ++x) {
        const Index3 c(x, y, z);
        const bool in = (map.voxelCenter_W(c) - p).norm() <= 0.31;
        if (c == occupied) {
          EXPECT_EQ(map.state(c), VoxelState::kOccupied);  // a measurement is never overridden
          continue;
        }
        EXPECT_EQ(map.state(c), in ? VoxelState::kFree : VoxelState::kUnknown) << c.transpose();
        inside += in;
        if (in) {
          EXPECT_EQ(map.voxel(c).weight, 1);  // the lowest weight: any reading overrides it
        }
      }
  EXPECT_EQ(inside + 1, 123u);  // voxel centres within 3 voxels of a centre: 123 (the occupied one included)
  // A non-finite position or radius clears nothing.
  const std::size_t free_before = map.numFree();
  m.clearSphere(Vec3(NAN, 0, 1), 0.3);
  m.clearSphere(Vec3(-1, -1, 1), NAN);
  EXPECT_EQ(map.numFree(), free_before);
}

TEST(Mapper, IntegratesFramesLikeTheIntegratorAlone) {
  const CameraConfig cam_cfg = CameraConfig::flybo();
  const PinholeCamera cam(cam_cfg);
  sim::BoxWorld world(sim::Aabb{Vec3(-2.0, -2.0, 0.0), Vec3(2.0, 2.0, 2.0)});
  world.addSolid(sim::Aabb{Vec3(1.0, -0.5, 0.0), Vec3(1.5, 0.5, 2.0)});
  const Transform T_WC = bodyPose(Vec3(-1.0, 0.0, 1.0), 0.0) * [] {
    Transform T = Transform::Identity();
    T.linear() = R_BC_optical();
    return T;
  }();
  const DepthImage depth = world.render(cam, T_WC);
  Mapper m(roomConfig(), cam);
  const IntegrationStats s = m.integrate(depth, T_WC);
  OccupancyMap alone(roomConfig().map);
  DepthIntegrator(cam).integrate(depth, T_WC, alone);
  EXPECT_GT(s.pixels_valid, 0u);
  EXPECT_GT(m.map().numOccupied(), 0u);
  EXPECT_EQ(m.map().numFree(), alone.numFree());
  EXPECT_EQ(m.map().numOccupied(), alone.numOccupied());
  EXPECT_EQ(m.map().numFrontiers(), alone.numFrontiers());
  // A frame of the wrong size is refused and leaves the map as it was.
  DepthImage small(10, 10);
  EXPECT_THROW(m.integrate(small, T_WC), InvalidArgument);
  EXPECT_EQ(m.map().numFree(), alone.numFree());
}

TEST(Mapper, SettingsOutOfRangeAreNamed) {
  MapperConfig c = roomConfig();
  c.edf_clip_m = 0.0;
  try {
    Mapper m(c, PinholeCamera(CameraConfig::flybo()));
    FAIL() << "accepted edf_clip_m = 0";
  } catch (const InvalidArgument& e) {
    EXPECT_STREQ(e.what(), "mapper.edf_clip_m = 0 is out of range; allowed: [0.05, 10] m");
  }
  c = roomConfig();
  c.edf_period_s = 100.0;
  EXPECT_THROW(Mapper(c, PinholeCamera(CameraConfig::flybo())), InvalidArgument);
}
