// DepthIntegrator on an analytic closed room rendered exactly (sim/box_world).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "real_cameras.hpp"
#include "sim/world/box_world.hpp"
#include "voxplore/core/depth_integrator.hpp"
#include "voxplore/core/error.hpp"

using namespace voxplore;
using sim::Aabb;
using sim::BoxWorld;

namespace {

constexpr double kR = 0.1;

// A 4 × 3 × 2.5 m room whose walls are not on voxel boundaries, with a table standing in it.
BoxWorld makeRoom() {
  BoxWorld w(Aabb{Vec3(-2.03, -1.46, 0.02), Vec3(1.97, 1.54, 2.52)});
  w.addSolid(Aabb{Vec3(0.55, -0.42, 0.02), Vec3(1.23, 0.31, 0.81)});
  return w;
}

MapConfig roomMapConfig() {
  MapConfig c;
  c.box_min_W = Vec3(-3.0, -2.5, -0.8);
  c.box_max_W = Vec3(3.0, 2.5, 3.4);
  c.resolution_m = kR;
  return c;
}

const std::vector<Vec3>& cameraPositions() {
  static const std::vector<Vec3> p = {Vec3(-0.3, 0.0, 1.25), Vec3(0.3, 0.2, 1.1), Vec3(-0.1, -0.3, 1.45)};
  return p;
}

// Views covering the whole sphere from each position: 12 yaws × 3 elevations.
std::vector<Transform> roomViews() {
  std::vector<Transform> v;
  for (const Vec3& p : cameraPositions())
    for (int y = 0; y < 12; ++y)
      for (double el : {-1.0, 0.0, 1.0}) v.push_back(cameraPose(p, y * 0.5235987755982988, el));
  return v;
}

// Segment p→q clears box b grown by `margin` (slab test on the segment).
bool segmentClears(const Vec3& p, const Vec3& q, const Aabb& b, double margin) {
  double t0 = 0.0, t1 = 1.0;
  const Vec3 d = q - p;
  for (int a = 0; a < 3; ++a) {
    const double lo = b.min_W[a] - margin, hi = b.max_W[a] + margin;
    if (std::abs(d[a]) < 1e-12) {
      if (p[a] < lo || p[a] > hi) return true;
      continue;
    }
    double ta = (lo - p[a]) / d[a], tb = (hi - p[a]) / d[a];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
    if (t0 > t1) return true;
  }
  return false;
}

// Distance from the cube of voxel centre c (edge r) to the nearest surface, sampled on the
// cube's corners, edge middles, face centres and centre (an upper bound of the exact value).
double voxelToSurface(const BoxWorld& w, const Vec3& c, double r) {
  double best = 1e9;
  for (int dz = -1; dz <= 1; ++dz)
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) best = std::min(best, w.distanceToSurface(c + Vec3(dx, dy, dz) * (0.5 * r)));
  return best;
}

bool outsideRoomBy(const Aabb& room, const Vec3& p, double margin) {
  for (int a = 0; a < 3; ++a)
    if (p[a] < room.min_W[a] - margin || p[a] > room.max_W[a] + margin) return true;
  return false;
}

struct RoomFixture : ::testing::Test {
  static void SetUpTestSuite() {
    world = new BoxWorld(makeRoom());
    camera = new PinholeCamera(CameraConfig::flybo());
    map = new OccupancyMap(roomMapConfig());
    DepthIntegrator integrator(*camera);
    for (const Transform& T : roomViews()) {
      frames.push_back(world->render(*camera, T));
      poses.push_back(T);
      const IntegrationStats st = integrator.integrate(frames.back(), T, *map);
      total_invalid += st.pixels_invalid;
    }
  }
  static void TearDownTestSuite() {
    delete world;
    delete camera;
    delete map;
    frames.clear();
    poses.clear();
  }
  static BoxWorld* world;
  static PinholeCamera* camera;
  static OccupancyMap* map;
  static std::vector<DepthImage> frames;
  static std::vector<Transform> poses;
  static std::size_t total_invalid;
};
BoxWorld* RoomFixture::world = nullptr;
PinholeCamera* RoomFixture::camera = nullptr;
OccupancyMap* RoomFixture::map = nullptr;
std::vector<DepthImage> RoomFixture::frames;
std::vector<Transform> RoomFixture::poses;
std::size_t RoomFixture::total_invalid = 0;

}  // namespace

TEST_F(RoomFixture, OccupiedVoxelsLieWithinOneVoxelOfTheSurfaces) {
  std::size_t n_occ = 0;
  for (std::size_t i = 0; i < map->numVoxels(); ++i) {
    if (map->voxel(i).state != VoxelState::kOccupied) continue;
    ++n_occ;
    const Vec3 c = map->voxelCenter_W(map->indexOf(i));
    // Within one voxel: some point of the voxel is at most r from a surface.
    ASSERT_LE(voxelToSurface(*world, c, kR), kR + 1e-9) << "occupied voxel at " << c.transpose();
  }
  EXPECT_GT(n_occ, 3000u);
  EXPECT_EQ(total_invalid, 0u);
}

TEST_F(RoomFixture, EverySurfaceHitHasAnOccupiedVoxelWithinOneVoxel) {
  std::size_t checked = 0;
  for (std::size_t f = 0; f < frames.size(); f += 5) {
    for (int v = 0; v < camera->height(); v += 9)
      for (int u = 0; u < camera->width(); u += 9) {
        const float d = frames[f].at(u, v);
        if (d <= 0.0f) continue;
        const Vec3 p_W = poses[f] * camera->backProject(u, v, d);
        const Index3 c = map->voxelAt(p_W);
        bool found = false;
        for (int dz = -1; dz <= 1 && !found; ++dz)
          for (int dy = -1; dy <= 1 && !found; ++dy)
            for (int dx = -1; dx <= 1 && !found; ++dx) {
              const Index3 n = c + Index3(dx, dy, dz);
              found = map->contains(n) && map->state(n) == VoxelState::kOccupied;
            }
        ASSERT_TRUE(found) << "no occupied voxel near the hit at " << p_W.transpose();
        ++checked;
      }
  }
  EXPECT_GT(checked, 10000u);
}

TEST_F(RoomFixture, VisibleAirIsFreeAndSpaceBehindWallsStaysUnknown) {
  const double trunc = map->config().truncationM();
  const Aabb& table = world->solids()[0];
  std::size_t n_air = 0, n_behind = 0;
  for (std::size_t i = 0; i < map->numVoxels(); ++i) {
    const Vec3 c = map->voxelCenter_W(map->indexOf(i));
    const VoxelState s = map->voxel(i).state;
    if (outsideRoomBy(world->room(), c, 2.0 * kR)) {
      ASSERT_EQ(s, VoxelState::kUnknown) << "voxel behind a wall at " << c.transpose();
      ++n_behind;
      continue;
    }
    if (!world->isFreeSpace(c) || world->distanceToSurface(c) < trunc + kR) continue;
    bool visible = false;
    for (const Vec3& p : cameraPositions()) visible |= segmentClears(p, c, table, 0.15);
    if (!visible) continue;
    ASSERT_EQ(s, VoxelState::kFree) << "visible air voxel at " << c.transpose();
    ++n_air;
  }
  EXPECT_GT(n_air, 10000u);
  EXPECT_GT(n_behind, 50000u);
}

TEST_F(RoomFixture, ExploredVolumeIsObservedVoxelsTimesCubedResolution) {
  std::size_t observed = 0;
  for (const Voxel& v : map->voxels()) observed += v.state != VoxelState::kUnknown;
  EXPECT_EQ(observed, map->numFree() + map->numOccupied());
  EXPECT_DOUBLE_EQ(map->exploredVolume_m3(), observed * kR * kR * kR);
  // The room holds 30 m³ less the table (0.39 m³); nearly all of it is observed, and the
  // occupied shell reaches at most 1.5 voxels behind the walls.
  const Vec3 ext = world->room().max_W - world->room().min_W;
  EXPECT_GT(map->exploredVolume_m3(), 0.9 * ext.prod());
  EXPECT_LT(map->exploredVolume_m3(), (ext + Vec3::Constant(3.0 * kR)).prod());
}

TEST_F(RoomFixture, FrontiersBorderTheUnobservedPocketsOnly) {
  // In a closed room fully looked around, the only frontiers are at the edges of the
  // unobserved pockets (behind the table) and at the walls' band edges: all lie in the room
  // or within the wall band, and each has a free neighbour.
  for (std::size_t i : map->frontierIndices()) {
    const Index3 c = map->indexOf(i);
    ASSERT_EQ(map->state(c), VoxelState::kUnknown);
    EXPECT_FALSE(outsideRoomBy(world->room(), map->voxelCenter_W(c), 2.0 * kR));
  }
}

TEST(DepthIntegrator, SameFrameTwiceChangesNoState) {
  const BoxWorld world = makeRoom();
  const PinholeCamera cam(CameraConfig::flybo());
  DepthIntegrator integrator(cam);
  const auto views = roomViews();
  for (std::size_t n = 0; n < views.size(); n += 7) {
    OccupancyMap map(roomMapConfig());
    const DepthImage img = world.render(cam, views[n]);
    integrator.integrate(img, views[n], map);
    std::vector<VoxelState> before;
    before.reserve(map.numVoxels());
    for (const Voxel& v : map.voxels()) before.push_back(v.state);
    const std::size_t frontiers = map.numFrontiers();
    const IntegrationStats st = integrator.integrate(img, views[n], map);
    EXPECT_EQ(st.state_changes, 0u) << "view " << n;
    for (std::size_t i = 0; i < map.numVoxels(); ++i) ASSERT_EQ(map.voxel(i).state, before[i]) << "voxel " << i;
    EXPECT_EQ(map.numFrontiers(), frontiers);
  }
}

TEST(DepthIntegrator, BadPixelsAreIgnoredAndCounted) {
  const BoxWorld world = makeRoom();
  const PinholeCamera cam(CameraConfig::flybo());
  const Transform T = cameraPose(Vec3(0, 0, 1.2), 0.3, 0.0);
  DepthImage clean = world.render(cam, T);
  DepthImage bad = clean;
  const float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
  std::size_t n_bad = 0;
  for (int v = 0; v < cam.height(); v += 3)
    for (int u = (v % 2); u < cam.width(); u += 4) {
      bad.at(u, v) = (n_bad % 3 == 0) ? nan : (n_bad % 3 == 1) ? inf : -bad.at(u, v) - 0.5f;
      ++n_bad;
    }
  OccupancyMap map_bad(roomMapConfig()), map_ref(roomMapConfig());
  DepthIntegrator integrator(cam);
  const IntegrationStats st = integrator.integrate(bad, T, map_bad);
  EXPECT_EQ(st.pixels_invalid, n_bad);
  EXPECT_EQ(st.pixels_valid + st.pixels_no_return + st.pixels_invalid, static_cast<std::size_t>(cam.width() * cam.height()));
  // The remaining pixels still build the map: close to what the clean frame gives.
  integrator.integrate(clean, T, map_ref);
  EXPECT_GT(map_bad.numFree(), map_ref.numFree() * 95 / 100);
  EXPECT_GT(map_bad.numOccupied(), map_ref.numOccupied() * 80 / 100);
  for (std::size_t i = 0; i < map_bad.numVoxels(); ++i)
    if (map_bad.voxel(i).state == VoxelState::kOccupied) {
      ASSERT_LE(voxelToSurface(world, map_bad.voxelCenter_W(map_bad.indexOf(i)), kR), kR + 1e-9);
    }
}

TEST(DepthIntegrator, NanOrNonRigidPoseAndWrongImageSizeAreRefusedAndMapUntouched) {
  const PinholeCamera cam(CameraConfig::flybo());
  OccupancyMap map(roomMapConfig());
  DepthIntegrator integrator(cam);
  const DepthImage img(cam.width(), cam.height(), 2.0f);
  Transform T = cameraPose(Vec3(0, 0, 1.2), 0.0);
  Transform T_nan = T;
  T_nan.translation().y() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(integrator.integrate(img, T_nan, map), InvalidArgument);
  Transform T_scaled = T;
  T_scaled.linear() *= 1.1;
  try {
    integrator.integrate(img, T_scaled, map);
    FAIL() << "a scaled rotation was accepted";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("T_WC"), std::string::npos) << e.what();
  }
  EXPECT_THROW(integrator.integrate(DepthImage(320, 240, 2.0f), T, map), InvalidArgument);
  EXPECT_EQ(map.numFree() + map.numOccupied(), 0u);
  EXPECT_EQ(map.version(), 0u);
}

TEST(DepthIntegrator, NoReturnPolicyDecidesWhetherEmptyPixelsClearSpace) {
  const PinholeCamera cam(CameraConfig::flybo());
  const DepthImage empty(cam.width(), cam.height(), 0.0f);
  const Transform T = cameraPose(Vec3(0, 0, 1.2), 0.0);
  MapConfig c = roomMapConfig();
  c.box_min_W = Vec3(-1, -6, -3);
  c.box_max_W = Vec3(7, 6, 5);
  OccupancyMap far_map(c);
  DepthIntegrator integrator(cam);
  const IntegrationStats st = integrator.integrate(empty, T, far_map);
  EXPECT_EQ(st.pixels_no_return, empty.size());
  EXPECT_EQ(far_map.numOccupied(), 0u);
  // The whole frustum up to d_max is cleared: (1/3)·(2·5·tan 45°)(2·5·tan 36.87°)·5 = 125 m³.
  EXPECT_NEAR(far_map.exploredVolume_m3(), 125.0, 4.0);
  EXPECT_EQ(far_map.stateAt(Vec3(4.9, 0, 1.2)), VoxelState::kFree);
  EXPECT_EQ(far_map.stateAt(Vec3(5.2, 0, 1.2)), VoxelState::kUnknown);

  c.depth_pixels = DepthPixelPolicy::realSensor();
  OccupancyMap cautious(c);
  integrator.integrate(empty, T, cautious);
  EXPECT_EQ(cautious.numFree() + cautious.numOccupied(), 0u);
}

TEST(DepthIntegrator, CameraPartlyOrWhollyOutsideTheMapBox) {
  const BoxWorld world = makeRoom();
  const PinholeCamera cam(CameraConfig::flybo());
  DepthIntegrator integrator(cam);
  // Map box covering only the far half of the room; the camera looks into it from outside.
  MapConfig c;
  c.box_min_W = Vec3(0.0, -1.0, 0.5);
  c.box_max_W = Vec3(2.5, 1.0, 2.0);
  c.resolution_m = kR;
  OccupancyMap map(c);
  const Transform T = cameraPose(Vec3(-1.5, 0.0, 1.3), 0.0, -0.2);
  const IntegrationStats st = integrator.integrate(world.render(cam, T), T, map);
  EXPECT_GT(st.projection_updates, 1000u);
  EXPECT_GT(map.numFree(), 1000u);
  for (std::size_t i = 0; i < map.numVoxels(); ++i) {
    const Vec3 p = map.voxelCenter_W(map.indexOf(i));
    if (map.voxel(i).state == VoxelState::kOccupied) {
      ASSERT_LE(voxelToSurface(world, p, kR), kR + 1e-9);
    }
    if (p.x() > 1.97 + 2 * kR) {
      ASSERT_EQ(map.voxel(i).state, VoxelState::kUnknown);
    }
  }
  // The wall at x = 1.97 is seen through the box.
  EXPECT_EQ(map.stateAt(Vec3(1.95, 0.0, 1.3)), VoxelState::kOccupied);
  // Camera partly inside: a pose in the box looking out of it.
  const Transform T2 = cameraPose(Vec3(1.0, 0.0, 1.0), 3.14159, 0.0);
  EXPECT_NO_THROW(integrator.integrate(world.render(cam, T2), T2, map));
  // Camera far away looking away from the box: nothing to do, nothing breaks.
  const Transform T3 = cameraPose(Vec3(-30.0, 0.0, 1.0), 3.14159, 0.0);
  const std::size_t free_before = map.numFree();
  EXPECT_NO_THROW(integrator.integrate(DepthImage(cam.width(), cam.height(), 0.0f), T3, map));
  EXPECT_EQ(map.numFree(), free_before);
}

using voxplore::testing::realSenseLike;

TEST(DepthIntegrator, ARealCameraWithUnequalFocalLengthsMapsTheRoomOnItsSurfaces) {
  const BoxWorld world = makeRoom();
  const PinholeCamera cam(realSenseLike());
  DepthIntegrator integrator(cam);
  OccupancyMap map(roomMapConfig());
  for (const Transform& T : roomViews()) integrator.integrate(world.render(cam, T), T, map);
  std::size_t occupied = 0;
  for (std::size_t i = 0; i < map.numVoxels(); ++i)
    if (map.voxel(i).state == VoxelState::kOccupied) {
      ++occupied;
      ASSERT_LE(voxelToSurface(world, map.voxelCenter_W(map.indexOf(i)), kR), kR + 1e-9);
    }
  EXPECT_GT(occupied, 3000u);
  // The air of the room is free where it is seen.
  EXPECT_EQ(map.stateAt(Vec3(-1.0, 0.8, 1.3)), VoxelState::kFree);
  EXPECT_EQ(map.stateAt(Vec3(1.0, -1.0, 1.8)), VoxelState::kFree);
  // Behind the walls stays unknown.
  EXPECT_EQ(map.stateAt(Vec3(2.3, 0.0, 1.3)), VoxelState::kUnknown);
}

TEST(DepthIntegrator, ReadingsBelowTheMinimumRangeAreInvalidAndCounted) {
  const PinholeCamera cam(realSenseLike());
  DepthIntegrator integrator(cam);
  // Half the image at 0.3 m (under d_min = 0.4 m), half at 2 m.
  DepthImage img(cam.width(), cam.height(), 2.0f);
  for (int v = 0; v < cam.height() / 2; ++v)
    for (int u = 0; u < cam.width(); ++u) img.at(u, v) = 0.3f;
  MapConfig c = roomMapConfig();
  OccupancyMap map(c);
  const IntegrationStats st = integrator.integrate(img, cameraPose(Vec3(-1.5, 0, 1.2), 0.0), map);
  const std::size_t half = static_cast<std::size_t>(cam.width()) * (cam.height() / 2);
  EXPECT_EQ(st.pixels_invalid, half);
  EXPECT_EQ(st.pixels_valid, cam.width() * static_cast<std::size_t>(cam.height()) - half);
  // Nothing is written at 0.3 m in front of the camera, up the upper half of the image.
  EXPECT_EQ(map.stateAt(Vec3(-1.2, 0.0, 1.3)), VoxelState::kUnknown);
  EXPECT_EQ(map.stateAt(Vec3(0.5, 0.0, 1.0)), VoxelState::kOccupied);  // 2 m ahead, lower half
}

TEST(DepthIntegrator, ADistortedCameraMapsAWallOnTheWallThroughItsRayTable) {
  // The room's corner seen obliquely (35° off the wall's normal) through a Kinect-like barrel
  // lens; the image is rendered through the lens (BoxWorld back-projects every pixel with the
  // camera's model). Mapped with the lens model, every occupied voxel lies on a surface;
  // mapped as if the image were undistorted, the edges of the view land off the walls.
  CameraConfig c = realSenseLike();
  c.d_min_m = 0.0;
  c.distortion = voxplore::testing::kinectLikeLens();
  const PinholeCamera lens(c);
  c.distortion = BrownConrady{};
  const PinholeCamera pinhole(c);
  const BoxWorld world = makeRoom();
  MapConfig mc = roomMapConfig();
  mc.resolution_m = 0.05;
  const Transform T = cameraPose(Vec3(-1.2, 0.6, 1.2), -0.61, -0.15);
  const DepthImage img = world.render(lens, T);
  // Through the lens the image's edge sees farther off axis than the pinhole would.
  EXPECT_LT(lens.rayXMin(), pinhole.rayXMin() - 0.05);
  const auto offSurface = [&](const PinholeCamera& model, std::size_t* occupied) {
    OccupancyMap map(mc);
    DepthIntegrator(model).integrate(img, T, map);
    std::size_t off = 0;
    *occupied = 0;
    for (std::size_t i = 0; i < map.numVoxels(); ++i)
      if (map.voxel(i).state == VoxelState::kOccupied) {
        ++*occupied;
        off += voxelToSurface(world, map.voxelCenter_W(map.indexOf(i)), mc.resolution_m) > mc.resolution_m + 1e-9;
      }
    return off;
  };
  std::size_t n_lens = 0, n_pinhole = 0;
  const std::size_t off_lens = offSurface(lens, &n_lens);
  const std::size_t off_pinhole = offSurface(pinhole, &n_pinhole);
  std::printf("through the lens: %zu occupied voxels, %zu off the surfaces; as a pinhole %zu of %zu\n", n_lens, off_lens,
              off_pinhole, n_pinhole);
  EXPECT_GT(n_lens, 5000u);
  EXPECT_EQ(off_lens, 0u);
  EXPECT_GT(off_pinhole, n_pinhole / 10);
}

TEST(DepthIntegrator, AZeroFromARealSensorNeverClearsAKnownWallAGenuineNoReturnDoes) {
  // The room's +x wall (x = 1.97) mapped from 1.5 m; then frames whose middle third reads 0.
  const BoxWorld world = makeRoom();
  const PinholeCamera cam(CameraConfig::flybo());
  const Transform T = cameraPose(Vec3(0.4, 0.9, 1.6), 0.0, 0.0);  // above the table, facing the wall
  const DepthImage wall = world.render(cam, T);
  DepthImage holed = wall;
  for (int v = 0; v < cam.height(); ++v)
    for (int u = cam.width() / 3; u < 2 * cam.width() / 3; ++u) holed.at(u, v) = 0.0f;
  const Vec3 on_wall(1.95, 0.9, 1.6), behind(2.25, 0.9, 1.6);
  for (const bool real : {true, false}) {
    MapConfig c = roomMapConfig();
    c.depth_pixels = real ? DepthPixelPolicy::realSensor() : DepthPixelPolicy::simulator();
    OccupancyMap map(c);
    DepthIntegrator integrator(cam);
    for (int n = 0; n < 3; ++n) integrator.integrate(wall, T, map);
    ASSERT_EQ(map.stateAt(on_wall), VoxelState::kOccupied);
    ASSERT_EQ(map.stateAt(behind), VoxelState::kUnknown);
    std::size_t free_before = map.numFree();
    std::vector<VoxelState> before;
    for (const Voxel& v : map.voxels()) before.push_back(v.state);
    IntegrationStats st;
    for (int n = 0; n < 20; ++n) st = integrator.integrate(holed, T, map);
    const std::size_t zeros = static_cast<std::size_t>(cam.height()) * (2 * cam.width() / 3 - cam.width() / 3);
    EXPECT_EQ(st.pixels_zero, zeros);
    if (real) {
      // Invalid: the wall stays, nothing behind it becomes free, no voxel is cleared.
      EXPECT_EQ(st.pixels_invalid, zeros);
      EXPECT_EQ(st.pixels_no_return, 0u);
      EXPECT_EQ(map.stateAt(on_wall), VoxelState::kOccupied);
      EXPECT_EQ(map.stateAt(behind), VoxelState::kUnknown);
      std::size_t newly_free = 0;
      for (std::size_t i = 0; i < map.numVoxels(); ++i)
        newly_free += before[i] != VoxelState::kFree && map.voxel(i).state == VoxelState::kFree;
      EXPECT_EQ(newly_free, 0u);
    } else {
      // The simulator's 0 is a genuine "nothing within 5 m": it clears through the wall.
      EXPECT_EQ(st.pixels_no_return, zeros);
      EXPECT_EQ(map.stateAt(on_wall), VoxelState::kFree);
      EXPECT_EQ(map.stateAt(behind), VoxelState::kFree);
      EXPECT_GT(map.numFree(), free_before);
    }
  }
}

TEST(DepthIntegrator, ReadingsBeyondTheRangeAreNoReturnOnlyWhereThePolicySaysSo) {
  const PinholeCamera cam(CameraConfig::flybo());
  DepthImage img(cam.width(), cam.height(), 7.0f);  // beyond d_max = 5 m, e.g. a decoded saturation code
  const Transform T = cameraPose(Vec3(-1.0, 0, 1.2), 0.0);
  for (const DepthPixelPolicy policy : {DepthPixelPolicy{true, false}, DepthPixelPolicy{false, true}}) {
    MapConfig c = roomMapConfig();
    c.depth_pixels = policy;
    OccupancyMap map(c);
    const IntegrationStats st = DepthIntegrator(cam).integrate(img, T, map);
    EXPECT_EQ(st.pixels_beyond_range, img.size());
    EXPECT_EQ(st.pixels_no_return, policy.beyond_range_is_no_return ? img.size() : 0u);
    EXPECT_EQ(map.numFree() > 0, policy.beyond_range_is_no_return);
  }
}

TEST(DepthIntegrator, AMeasuredPoseOffByOneInTenThousandIsIntegratedLikeTheExactOne) {
  // A camera-to-world rotation as a dataset stores it (7 significant digits) or a float
  // quaternion gives it: RᵀR − I of about 1e-4. Re-orthonormalised, it maps as the exact
  // pose; a scaled or sheared matrix is refused with its figure.
  const BoxWorld world = makeRoom();
  const PinholeCamera cam(CameraConfig::flybo());
  const Transform T = cameraPose(Vec3(-0.3, 0.1, 1.3), 0.7, -0.2);
  const DepthImage img = world.render(cam, T);
  Transform T_noisy = T;
  Mat3 E;
  E << 0.6, -0.3, 0.8, 0.1, -0.9, 0.4, -0.7, 0.2, 0.5;  // a full perturbation: scale, shear and turn
  T_noisy.linear() += 1e-4 * E;
  const std::string err = rigidTransformError(T_noisy);
  ASSERT_NE(err.find("not orthonormal"), std::string::npos);  // refused before this change
  OccupancyMap exact(roomMapConfig()), noisy(roomMapConfig());
  DepthIntegrator integrator(cam);
  integrator.integrate(img, T, exact);
  EXPECT_NO_THROW(integrator.integrate(img, T_noisy, noisy));
  std::size_t differ = 0;
  for (std::size_t i = 0; i < exact.numVoxels(); ++i) differ += exact.voxel(i).state != noisy.voxel(i).state;
  EXPECT_LE(differ, exact.numFree() / 1000) << differ << " voxels differ";
  const Transform T_clean = orthonormalisedPose(T_noisy, "T");
  EXPECT_TRUE(rigidTransformError(T_clean, 1e-12).empty());
  EXPECT_LT((T_clean.linear() - T.linear()).cwiseAbs().maxCoeff(), 1e-4);
  // An exact pose is used as given, bit for bit.
  EXPECT_TRUE(orthonormalisedPose(T, "T").matrix() == T.matrix());

  for (const double s : {1.01, 0.995}) {
    Transform T_scaled = T;
    T_scaled.linear() *= s;
    try {
      integrator.integrate(img, T_scaled, exact);
      ADD_FAILURE() << "a rotation scaled by " << s << " was accepted";
    } catch (const InvalidArgument& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find("camera pose T_WC is not a rigid transform"), std::string::npos) << what;
      EXPECT_NE(what.find("allowed 0.001"), std::string::npos) << what;
    }
  }
  Transform T_sheared = T;
  T_sheared.linear() = T.linear() * (Mat3() << 1, 0.01, 0, 0, 1, 0, 0, 0, 1).finished();
  EXPECT_THROW(integrator.integrate(img, T_sheared, exact), InvalidArgument);
}
