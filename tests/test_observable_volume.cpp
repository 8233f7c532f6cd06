// Observable volume: reachable poses (clearance and connectivity) and what a camera at one of
// them sees (range, elevation limit, occlusion), on box worlds whose answers follow from their
// geometry; the cache and the argument checks.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <string>

#include "sim/eval/observable_volume.hpp"
#include "sim/world/cache_file.hpp"
#include "sim/world/box_world.hpp"
#include "sim/world/scene.hpp"
#include "sim/world/scene_checks.hpp"
#include "voxplore/core/error.hpp"

using namespace voxplore;
using namespace voxplore::sim;
namespace fs = std::filesystem;

namespace {

const double kFlyboFovV = CameraConfig::flybo().fovVerticalRad();  // 73.74°: elevations within ±36.87°

struct World {
  Scene scene;
  TriangleMesh mesh;
};

World worldOf(const BoxWorld& w, const std::string& name, const Vec3& start_W) {
  World out;
  out.scene.name = name;
  out.scene.box = w.room();
  out.scene.start.p_W = start_W;
  out.mesh = w.toMesh();
  return out;
}

/// Index of voxel (i, j, k) in the masks (x fastest, then y, then z).
struct Grid {
  std::array<int, 3> n;
  std::size_t at(int i, int j, int k) const {
    return static_cast<std::size_t>(i) +
           static_cast<std::size_t>(n[0]) * (static_cast<std::size_t>(j) + static_cast<std::size_t>(n[1]) * k);
  }
};

ObservabilityModel model(double radius_m, double d_max_m = 5.0, double fov_v_rad = kFlyboFovV) {
  ObservabilityModel m;
  m.vehicle_radius_m = radius_m;
  m.d_max_m = d_max_m;
  m.fov_v_rad = fov_v_rad;
  return m;
}

fs::path tempDir(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("voxplore_test_obs_" + name);
  fs::remove_all(p);
  return p;
}

/// 4 × 3 × 2 m empty room at 0.1 m: 40 × 30 × 20 voxels. Its walls lie on the box faces, so
/// the outer voxel layer is occupied and the 38 × 28 × 18 voxels inside are free.
World boxRoom(const Vec3& start_W = Vec3(2, 1.5, 1)) {
  return worldOf(BoxWorld(Aabb{Vec3(0, 0, 0), Vec3(4, 3, 2)}), "box_room", start_W);
}

/// How many outer faces of the grid voxel (i, j, k) lies on.
int outerFaces(const std::array<int, 3>& n, int i, int j, int k) {
  const int ijk[3] = {i, j, k};
  int faces = 0;
  for (int a = 0; a < 3; ++a) faces += (ijk[a] == 0) + (ijk[a] == n[a] - 1);
  return faces;
}

}  // namespace

TEST(ObservableVolume, ClosedBoxRoomIsEverythingButItsEdgeLines) {
  const World room = boxRoom();
  const ObservableVolume v = computeObservableVolume(room.scene, room.mesh, 0.1);
  ASSERT_EQ(v.dims, (std::array<int, 3>{40, 30, 20}));
  const Grid g{v.dims};
  // Default radius: 0.3 + 1.5 × 0.1 + 0.03 = 0.48 m = 4.8 voxels. Voxel i is i voxels from the
  // occupied layer 0 and 39 - i from layer 39, so the poses are i in [5, 34], j in [5, 24],
  // k in [5, 14]: 30 × 20 × 10.
  EXPECT_EQ(v.pose_count, 6000u);
  EXPECT_NEAR(v.reachable_m3, 6.0, 1e-9);
  // Everything is in range and within ±36.87° of some pose, except the voxels on a room edge:
  // a line of sight walks face to face, and the face neighbours of an edge voxel are all wall
  // voxels, so it is never the first occupied voxel of a line. 12 edges: 4 × (40 + 30 + 20)
  // voxels, the 8 corners counted three times.
  const std::size_t edges = 4 * (40 + 30 + 20) - 2 * 8;
  EXPECT_EQ(v.count, 40u * 30u * 20u - edges);
  EXPECT_NEAR(v.total_m3, 24.0 - edges * 1e-3, 1e-9);
  EXPECT_NEAR(v.visible_m3, v.total_m3 - 6.0, 1e-9);
  std::size_t wrong = 0;
  for (int k = 0; k < 20; ++k)
    for (int j = 0; j < 30; ++j)
      for (int i = 0; i < 40; ++i) {
        const bool pose = i >= 5 && i <= 34 && j >= 5 && j <= 24 && k >= 5 && k <= 14;
        wrong += v.poses[g.at(i, j, k)] != pose;
        wrong += v.mask[g.at(i, j, k)] != (outerFaces(v.dims, i, j, k) < 2);
      }
  EXPECT_EQ(wrong, 0u);
  EXPECT_FALSE(v.from_cache);
  EXPECT_LE(v.sampling.sampled_poses * v.sampling.directions, kMaxObservabilityRays);
  EXPECT_LE(v.sampling.rays, kMaxObservabilityRays);
}

TEST(ObservableVolume, ClearanceIsExactEuclideanDistanceToOccupiedCentresAndBoxFaces) {
  const World room = boxRoom();
  // A pose may sit exactly at the radius: at 0.5 m (5 voxels) the poses are those of 0.48 m.
  EXPECT_EQ(computeObservableVolume(room.scene, room.mesh, 0.1, model(0.5)).pose_count, 30u * 20u * 10u);
  // Just beyond, one layer less on every side: 28 × 18 × 8.
  EXPECT_EQ(computeObservableVolume(room.scene, room.mesh, 0.1, model(0.51)).pose_count, 28u * 18u * 8u);
  // Radius 0: every free voxel is a pose.
  const ObservableVolume zero = computeObservableVolume(room.scene, room.mesh, 0.1, model(0.0));
  EXPECT_EQ(zero.pose_count, 38u * 28u * 18u);
  EXPECT_NEAR(zero.reachable_m3, 38 * 28 * 18 * 1e-3, 1e-9);

  // The furnished test room (pillar, desk, cabinet) at 0.2 m: every pose has the clearance by
  // brute force, and every free voxel next to a pose that is not one lacks it.
  BoxWorld w(Aabb{Vec3(-3.5, -2.5, 0.0), Vec3(3.5, 2.5, 2.5)});
  w.addSolid(Aabb{Vec3(0.8, -0.3, 0.0), Vec3(1.3, 0.2, 2.5)});
  w.addSolid(Aabb{Vec3(-3.0, 1.4, 0.0), Vec3(-1.6, 2.2, 0.8)});
  w.addSolid(Aabb{Vec3(2.2, -2.2, 0.0), Vec3(3.2, -1.4, 1.1)});
  const World furnished = worldOf(w, "furnished", Vec3(-1.5, -0.5, 1.2));
  const double r = 0.2, radius = 0.63;
  const ObservableVolume v = computeObservableVolume(furnished.scene, furnished.mesh, r, model(radius));
  SurfaceVoxels vox(furnished.scene.box, r);
  vox.addMesh(furnished.mesh);
  const auto& n = vox.dims();
  ASSERT_EQ(v.dims, n);
  const Grid g{n};
  const int reach = static_cast<int>(std::ceil(radius / r)) + 1;
  const auto clearance = [&](int i, int j, int k) {  // metres, brute force
    double best = std::numeric_limits<double>::infinity();
    for (int z = k - reach; z <= k + reach; ++z)
      for (int y = j - reach; y <= j + reach; ++y)
        for (int x = i - reach; x <= i + reach; ++x)
          if (x >= 0 && y >= 0 && z >= 0 && x < n[0] && y < n[1] && z < n[2] && vox.occupied(x, y, z))
            best = std::min(best, r * std::sqrt(double((x - i) * (x - i) + (y - j) * (y - j) + (z - k) * (z - k))));
    const Vec3 c = vox.centre(i, j, k);
    for (int a = 0; a < 3; ++a)
      best = std::min(best, std::min(c[a] - furnished.scene.box.min_W[a], furnished.scene.box.max_W[a] - c[a]));
    return best;
  };
  std::size_t poses = 0, rims = 0;
  for (int k = 0; k < n[2]; ++k)
    for (int j = 0; j < n[1]; ++j)
      for (int i = 0; i < n[0]; ++i) {
        if (!v.poses[g.at(i, j, k)]) continue;
        ++poses;
        EXPECT_GE(clearance(i, j, k), radius - 1e-9) << i << " " << j << " " << k;
        const int nb[6][3] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
        for (const auto& o : nb) {
          const int x = i + o[0], y = j + o[1], z = k + o[2];
          if (x < 0 || y < 0 || z < 0 || x >= n[0] || y >= n[1] || z >= n[2]) continue;
          if (v.poses[g.at(x, y, z)] || vox.occupied(x, y, z)) continue;
          ++rims;
          EXPECT_LT(clearance(x, y, z), radius) << x << " " << y << " " << z;
        }
      }
  EXPECT_EQ(poses, v.pose_count);
  EXPECT_GT(rims, 0u);
}

TEST(ObservableVolume, NarrowDoorShowsTheFarRoomWithinRangeAndNothingAroundTheCorner) {
  // Room A x in [0, 4], a 0.2 m wall, room B x in [4.2, 10]; a door 0.6 m wide (y in
  // [2.2, 2.8]) and 2 m high, narrower than 2 × 0.48 m.
  BoxWorld w(Aabb{Vec3(0, 0, 0), Vec3(10, 5, 2.5)});
  w.addSolid(Aabb{Vec3(4.0, 0.0, 0.0), Vec3(4.2, 2.2, 2.5)});
  w.addSolid(Aabb{Vec3(4.0, 2.8, 0.0), Vec3(4.2, 5.0, 2.5)});
  w.addSolid(Aabb{Vec3(4.0, 2.2, 2.0), Vec3(4.2, 2.8, 2.5)});
  const World two = worldOf(w, "two_rooms", Vec3(2, 2.5, 1.2));
  const ObservableVolume v = computeObservableVolume(two.scene, two.mesh, 0.1, model(0.48));
  ASSERT_EQ(v.dims, (std::array<int, 3>{100, 50, 25}));
  const Grid g{v.dims};

  // The poses are room A's eroded box: i in [5, 34] (voxels 39 and 40 hold the wall face at
  // x = 4; the door's jamb voxels keep i = 35 .. 38 closer than 4.8 voxels), j in [5, 44], k in
  // [5, 19]. None passes the door.
  EXPECT_EQ(v.pose_count, 30u * 40u * 15u);
  std::size_t poses_beyond = 0;
  for (int k = 0; k < 25; ++k)
    for (int j = 0; j < 50; ++j)
      for (int i = 35; i < 100; ++i) poses_beyond += v.poses[g.at(i, j, k)];
  EXPECT_EQ(poses_beyond, 0u);

  // Through the wall (voxel columns 39 .. 42) the free door voxels are y in [2.3, 2.7), so a
  // line of sight into room B changes y by at most 0.4 m over those 0.4 m of x: at
  // D = x - 4.3 beyond the wall it lies within y in [2.3 - D, 2.7 + D]. Nothing outside that
  // wedge is observable (the room's corners behind the door wall, in particular).
  std::size_t outside_wedge = 0, in_room_b = 0;
  for (int k = 0; k < 25; ++k)
    for (int j = 0; j < 50; ++j)
      for (int i = 43; i < 100; ++i) {
        if (!v.mask[g.at(i, j, k)]) continue;
        ++in_room_b;
        const double d = (i + 1) * 0.1 - 4.3;  // farthest x of the voxel past the wall
        outside_wedge += (j + 1) * 0.1 < 2.3 - d - 1e-9 || j * 0.1 > 2.7 + d + 1e-9;
      }
  EXPECT_EQ(outside_wedge, 0u);
  EXPECT_GT(in_room_b, 0u);
  // E.g. the corner behind the door wall: (4.3 .. 5, 0 .. 1.5) is hidden.
  for (int i = 43; i < 50; ++i)
    for (int j = 0; j < 15; ++j) EXPECT_FALSE(v.mask[g.at(i, j, 10)]) << i << " " << j;

  // Range: every pose centre has x <= 3.45, so a voxel entered at x >= 8.5 (i >= 85) is more
  // than 5 m away along any line; voxels up to i = 84 (entered at x = 8.4, 4.95 m) straight
  // through the door are seen.
  std::size_t beyond_range = 0;
  for (int k = 0; k < 25; ++k)
    for (int j = 0; j < 50; ++j)
      for (int i = 85; i < 100; ++i) beyond_range += v.mask[g.at(i, j, k)];
  EXPECT_EQ(beyond_range, 0u);
  for (int i = 43; i <= 84; ++i)
    for (int j = 24; j <= 25; ++j)
      for (int k = 8; k <= 12; ++k) EXPECT_TRUE(v.mask[g.at(i, j, k)]) << i << " " << j << " " << k;
}

TEST(ObservableVolume, ThePitBottomNeedsASteeperLineOfSightThanTheCameraHas) {
  // 4 × 4 × 3 m room whose floor is raised to 1 m except for a 0.4 × 0.4 m pit at
  // x, y in [2.0, 2.4]; the pit's free voxels are the 2 × 2 column i, j in {21, 22}, k <= 10.
  BoxWorld w(Aabb{Vec3(0, 0, 0), Vec3(4, 4, 3)});
  w.addSolid(Aabb{Vec3(0.0, 0.0, 0.0), Vec3(2.0, 4.0, 1.0)});
  w.addSolid(Aabb{Vec3(2.4, 0.0, 0.0), Vec3(4.0, 4.0, 1.0)});
  w.addSolid(Aabb{Vec3(2.0, 0.0, 0.0), Vec3(2.4, 2.0, 1.0)});
  w.addSolid(Aabb{Vec3(2.0, 2.4, 0.0), Vec3(2.4, 4.0, 1.0)});
  const World pit = worldOf(w, "pit", Vec3(1, 1, 2));
  const ObservableVolume flybo = computeObservableVolume(pit.scene, pit.mesh, 0.1, model(0.48));
  const ObservableVolume any = computeObservableVolume(pit.scene, pit.mesh, 0.1, model(0.48, 5.0, M_PI));
  const Grid g{flybo.dims};
  // A line into the pit's voxel at level k runs inside the 0.2 m column from its mouth (z =
  // 1.1, above the occupied rim at level 10) down to z <= (k + 1) × 0.1, over at most
  // 0.2·√2 m horizontally; within ±36.87° it drops at most 0.75 × 0.283 = 0.212 m, so it
  // never enters below z = 0.888: levels k <= 7 (the bottom and the walls there too) are not
  // observable. With no elevation limit, the whole column down to the bottom is.
  std::size_t deep_seen = 0;
  for (int k = 0; k <= 7; ++k)
    for (int j = 20; j <= 23; ++j)
      for (int i = 20; i <= 23; ++i) deep_seen += flybo.mask[g.at(i, j, k)];
  EXPECT_EQ(deep_seen, 0u);
  for (int k = 0; k <= 10; ++k)
    for (int j = 21; j <= 22; ++j)
      for (int i = 21; i <= 22; ++i) {
        EXPECT_TRUE(any.mask[g.at(i, j, k)]) << i << " " << j << " " << k;
        EXPECT_FALSE(any.poses[g.at(i, j, k)]);
        if (k == 10) {
          EXPECT_TRUE(flybo.mask[g.at(i, j, k)]) << "pit mouth " << i << " " << j;
        }
      }
  EXPECT_EQ(flybo.pose_count, any.pose_count);
  EXPECT_GT(any.count, flybo.count);
}

TEST(ObservableVolume, ShortRangeSeesOnlyFreeSpaceNearThePoses) {
  // With a 0.3 m range the walls (0.45 m or more from every pose centre) are out of reach, and
  // every observable voxel has its centre within 0.3 m plus half a voxel diagonal of a pose.
  const World room = boxRoom();
  const ObservableVolume v = computeObservableVolume(room.scene, room.mesh, 0.1, model(0.48, 0.3));
  const Grid g{v.dims};
  std::size_t walls = 0, far = 0, extra = 0;
  for (int k = 0; k < 20; ++k)
    for (int j = 0; j < 30; ++j)
      for (int i = 0; i < 40; ++i) {
        if (!v.mask[g.at(i, j, k)]) continue;
        walls += outerFaces(v.dims, i, j, k) > 0;
        extra += !v.poses[g.at(i, j, k)];
        // The poses are the box [5, 34] × [5, 24] × [5, 14]: distance to it, in voxels.
        const double dx = std::max({5 - i, i - 34, 0}), dy = std::max({5 - j, j - 24, 0});
        const double dz = std::max({5 - k, k - 14, 0});
        far += std::sqrt(dx * dx + dy * dy + dz * dz) > 3.0 + std::sqrt(3.0) / 2.0;
      }
  EXPECT_EQ(walls, 0u);
  EXPECT_EQ(far, 0u);
  EXPECT_GT(extra, 0u);  // the layers next to the poses are seen
  EXPECT_EQ(v.pose_count, 6000u);
}

TEST(ObservableVolume, AStartTooCloseToTheFloorSeedsFromThePosesNearIt) {
  // 0.25 m above the floor the start voxel has 2 voxels of clearance; the poses 0.3 m above it
  // seed the same region as a start in the middle of the room.
  const World low = boxRoom(Vec3(2, 1.5, 0.25));
  const ObservableVolume v = computeObservableVolume(low.scene, low.mesh, 0.1);
  const World mid = boxRoom();
  const ObservableVolume m = computeObservableVolume(mid.scene, mid.mesh, 0.1);
  EXPECT_EQ(v.pose_count, 6000u);
  EXPECT_EQ(v.poses, m.poses);
  EXPECT_EQ(v.mask, m.mask);

  // A room 0.8 m high has no pose with 0.48 m of clearance: the error says so.
  const World flat = worldOf(BoxWorld(Aabb{Vec3(0, 0, 0), Vec3(4, 3, 0.8)}), "crawlspace", Vec3(2, 1.5, 0.4));
  try {
    computeObservableVolume(flat.scene, flat.mesh, 0.1);
    FAIL() << "no pose, no error";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("scene 'crawlspace': no reachable pose within 1 m of the start with "
                                         "clearance 0.48 m"),
              std::string::npos)
        << e.what();
  }
  // A start inside a wall voxel is an error too.
  const World in_wall = boxRoom(Vec3(0.05, 1.5, 1));
  EXPECT_THROW(computeObservableVolume(in_wall.scene, in_wall.mesh, 0.1), InvalidArgument);
}

TEST(ObservableVolume, TheModelComesFromTheSceneAndIsValidated) {
  Scene s = boxRoom().scene;
  s.camera = CameraPreset::kFlyboWide;
  s.collision_radius_m = 0.4;
  EXPECT_DOUBLE_EQ(defaultVehicleRadius(s, 0.2), 0.4 + 1.5 * 0.2 + 0.03);
  const ObservabilityModel m = ObservabilityModel::of(s, 0.7);
  EXPECT_EQ(m.vehicle_radius_m, 0.7);
  EXPECT_EQ(m.d_max_m, CameraConfig::flyboWide().d_max_m);
  EXPECT_EQ(m.fov_v_rad, CameraConfig::flyboWide().fovVerticalRad());
  EXPECT_DOUBLE_EQ(ObservabilityModel::defaultFor(s, 0.1).vehicle_radius_m, 0.4 + 0.15 + 0.03);
  EXPECT_NO_THROW(m.validate());

  const auto message = [](const ObservabilityModel& bad) {
    try {
      bad.validate();
    } catch (const InvalidArgument& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(message(model(-0.1)), "observability_model.vehicle_radius_m = -0.1 is out of range; allowed: [0, 10] m");
  EXPECT_EQ(message(model(0.48, 0.0)), "observability_model.d_max_m = 0 is out of range; allowed: (0, 1000] m");
  EXPECT_NE(message(model(0.48, 5.0, 4.0)).find("observability_model.fov_v_rad = 4 is out of range"), std::string::npos);
  EXPECT_NE(message(model(std::nan(""))).find("vehicle_radius_m"), std::string::npos);
  const World room = boxRoom();
  EXPECT_THROW(computeObservableVolume(room.scene, room.mesh, 0.1, model(0.48, -1.0)), InvalidArgument);
}

TEST(ObservableVolume, TheCacheReplaysAndBadFilesAreRecomputed) {
  const World room = boxRoom();
  const fs::path cache = tempDir("cache");
  const ObservabilityModel m = model(0.48);
  const ObservableVolume a = computeObservableVolume(room.scene, room.mesh, 0.2, m, cache.string());
  const ObservableVolume b = computeObservableVolume(room.scene, room.mesh, 0.2, m, cache.string());
  EXPECT_FALSE(a.from_cache);
  EXPECT_TRUE(b.from_cache);
  EXPECT_EQ(a.mask, b.mask);
  EXPECT_EQ(a.poses, b.poses);
  EXPECT_EQ(a.count, b.count);
  EXPECT_EQ(a.pose_count, b.pose_count);
  EXPECT_DOUBLE_EQ(a.reachable_m3, b.reachable_m3);
  EXPECT_DOUBLE_EQ(a.visible_m3, b.visible_m3);
  EXPECT_EQ(a.dims, b.dims);
  // At 0.2 m: 20 × 15 × 10 voxels, 2.4 voxels of clearance, so poses i in [3, 16], j in
  // [3, 11], k in [3, 6].
  EXPECT_EQ(a.pose_count, 14u * 9u * 4u);

  fs::path file;
  for (const auto& e : fs::directory_iterator(cache)) file = e.path();
  ASSERT_EQ(file.extension(), ".bin");
  std::string good;
  {
    std::ifstream f(file, std::ios::binary);
    good.assign((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  }

  // Another model is another file.
  const ObservableVolume c = computeObservableVolume(room.scene, room.mesh, 0.2, model(0.61), cache.string());
  EXPECT_FALSE(c.from_cache);
  EXPECT_EQ(c.pose_count, 12u * 7u * 2u);  // 3.05 voxels: one layer less on every side
  std::size_t files = 0;
  for (const auto& e : fs::directory_iterator(cache)) files += e.path().extension() == ".bin";
  EXPECT_EQ(files, 2u);

  // The file is the envelope of sim/world/cache_file.hpp around the payload.
  const char kMagic[8] = {'V', 'X', 'P', 'L', 'O', 'B', 'S', 'V'};
  const std::uint32_t kFormat = 3;
  std::vector<unsigned char> payload;
  ASSERT_TRUE(decodeCacheFile(reinterpret_cast<const unsigned char*>(good.data()), good.size(), kMagic, kFormat,
                              good.size(), &payload));
  const std::string p(payload.begin(), payload.end());
  const auto wrap = [&](const std::string& body, std::uint32_t version = 3) {
    const std::vector<unsigned char> f =
        encodeCacheFile(kMagic, version, std::vector<unsigned char>(body.begin(), body.end()));
    return std::string(f.begin(), f.end());
  };
  ASSERT_EQ(wrap(p), good);

  // Payloads in a valid envelope: a run count of 2^40 with no lengths after it (rejected on
  // the bytes left, before anything is allocated), a pose that is not observable, trailing
  // bytes.
  std::string huge_runs = p.substr(0, 12);
  const std::uint64_t runs = std::uint64_t{1} << 40;
  huge_runs.append(reinterpret_cast<const char*>(&runs), sizeof runs);
  // The first mask's runs, then the pose mask's first run shortened by one: a pose appears
  // just before the first observable voxel.
  std::string stray_pose;
  {
    std::uint64_t mask_runs = 0;
    std::memcpy(&mask_runs, p.data() + 12, sizeof mask_runs);
    const std::size_t poses_at = 12 + 8 + 4 * mask_runs;
    std::uint32_t first_mask_zeros = 0, first_pose_zeros = 0;
    std::memcpy(&first_mask_zeros, p.data() + 20, 4);
    std::memcpy(&first_pose_zeros, p.data() + poses_at + 8, 4);
    ASSERT_GT(first_pose_zeros, first_mask_zeros);
    std::uint32_t shorter = first_mask_zeros - 1;
    std::uint32_t one = 1, rest = first_pose_zeros - first_mask_zeros;
    // Zero run shortened, then a one-run of 1, then zeros up to the original run's end: the
    // total length stays, the run count grows by two.
    std::string pose_runs;
    std::uint64_t pose_count_runs = 0;
    std::memcpy(&pose_count_runs, p.data() + poses_at, 8);
    pose_count_runs += 2;
    pose_runs.append(reinterpret_cast<const char*>(&pose_count_runs), 8);
    pose_runs.append(reinterpret_cast<const char*>(&shorter), 4);
    pose_runs.append(reinterpret_cast<const char*>(&one), 4);
    pose_runs.append(reinterpret_cast<const char*>(&rest), 4);
    pose_runs.append(p.substr(poses_at + 12));
    stray_pose = p.substr(0, poses_at) + pose_runs;
  }
  // The parser alone says no to each, without the envelope's help.
  for (const std::string& bad : {huge_runs, stray_pose, p + "x", p.substr(0, p.size() - 4)}) {
    ObservableVolume v;
    EXPECT_FALSE(parseObservableCachePayload(reinterpret_cast<const unsigned char*>(bad.data()), bad.size(), a.dims, &v))
        << bad.size();
  }
  // The first 0-run one longer and the next 1-run one shorter: the runs still add up to the
  // grid and the parser accepts it (one voxel less observable); only the checksum, left as
  // it was, tells the file is not what was written.
  std::string flipped = good;
  {
    std::string traded = p;
    std::uint32_t r0 = 0, r1 = 0;
    std::memcpy(&r0, traded.data() + 20, 4);
    std::memcpy(&r1, traded.data() + 24, 4);
    ASSERT_GT(r1, 1u);
    ++r0;
    --r1;
    std::memcpy(&traded[20], &r0, 4);
    std::memcpy(&traded[24], &r1, 4);
    ObservableVolume v;
    ASSERT_TRUE(parseObservableCachePayload(reinterpret_cast<const unsigned char*>(traded.data()), traded.size(),
                                            a.dims, &v));
    flipped.replace(20, traded.size(), traded);
  }
  std::string other_version = wrap(p, 2);

  // Garbage, a truncated file, a flipped bit, another format version, the bad payloads,
  // trailing bytes after the checksum: each is ignored, recomputed and rewritten.
  for (const std::string& bad : {std::string("garbage"), good.substr(0, good.size() / 2), flipped, other_version,
                                 wrap(huge_runs), wrap(stray_pose), wrap(p + "x"), good + "x"}) {
    {
      std::ofstream f(file, std::ios::binary | std::ios::trunc);
      f << bad;
    }
    const ObservableVolume r = computeObservableVolume(room.scene, room.mesh, 0.2, m, cache.string());
    EXPECT_FALSE(r.from_cache) << bad.size();
    EXPECT_EQ(r.mask, a.mask);
    EXPECT_EQ(r.poses, a.poses);
    const ObservableVolume again = computeObservableVolume(room.scene, room.mesh, 0.2, m, cache.string());
    EXPECT_TRUE(again.from_cache);
    EXPECT_EQ(again.mask, a.mask);
  }
  fs::remove_all(cache);
}
