// Reconstruction TSDF, marching-tetrahedra surface and the FLYBO reconstruction metrics.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <random>
#include <unordered_map>
#include <vector>

#include "sim/eval/ground_truth.hpp"
#include "sim/eval/recon_metrics.hpp"
#include "sim/world/box_world.hpp"
#include "voxplore/recon/reconstruction_tsdf.hpp"
#include "sim/sensors/sensor_noise.hpp"
#include "voxplore/core/error.hpp"

using namespace voxplore;
using namespace voxplore::sim;

namespace {

constexpr double kPi = 3.14159265358979323846;

/// Points every `step` metres on the rectangle p0 + [0, 1]·e1 + [0, 1]·e2.
std::vector<Vec3> gridOnRectangle(const Vec3& p0, const Vec3& e1, const Vec3& e2, double step) {
  std::vector<Vec3> pts;
  const int n1 = static_cast<int>(std::round(e1.norm() / step)), n2 = static_cast<int>(std::round(e2.norm() / step));
  for (int i = 0; i <= n1; ++i)
    for (int j = 0; j <= n2; ++j) pts.push_back(p0 + e1 * (double(i) / n1) + e2 * (double(j) / n2));
  return pts;
}

/// The plane x = 0, 4 m × 2 m, as a mesh.
TriangleMesh planeMesh() {
  TriangleMesh m;
  m.addQuad(Vec3(0, -2, 0), Vec3(0, 4, 0), Vec3(0, 0, 2));
  return m;
}

std::vector<Vec3> planePoints(double step) { return gridOnRectangle(Vec3(0, -2, 0), Vec3(0, 4, 0), Vec3(0, 0, 2), step); }

}  // namespace

// --- metrics -------------------------------------------------------------------------------

TEST(ReconMetrics, DownsampleTakesTheMeanPerCell) {
  const std::vector<Vec3> pts = {Vec3(0.001, 0.001, 0.001), Vec3(0.011, 0.003, 0.019), Vec3(0.025, 0.0, 0.0),
                                 Vec3(std::nan(""), 0, 0)};
  const std::vector<Vec3> d = downsampleMean(pts, 0.02);
  ASSERT_EQ(d.size(), 2u);
  EXPECT_TRUE(d[0].isApprox(Vec3(0.006, 0.002, 0.010)));
  EXPECT_TRUE(d[1].isApprox(Vec3(0.025, 0.0, 0.0)));
  EXPECT_THROW(downsampleMean(pts, 0.0), InvalidArgument);
}

TEST(ReconMetrics, GroundTruthAgainstItselfIsPerfect) {
  const std::vector<Vec3> gt = planePoints(0.005);
  const ReconstructionScore s = scoreReconstruction(gt, gt, planeMesh());
  EXPECT_EQ(s.recall, 1.0);
  EXPECT_EQ(s.precision, 1.0);
  EXPECT_EQ(s.fscore, 1.0);
  EXPECT_NEAR(s.rmse_m, 0.0, 1e-7);
  EXPECT_GT(s.ground_truth_points, 19000u);  // 200 × 100 cells of 2 cm
}

TEST(ReconMetrics, GroundTruthShiftedFiveCentimetresIsNotRecalledAtFour) {
  const std::vector<Vec3> gt = planePoints(0.005);
  std::vector<Vec3> shifted = gt;
  for (Vec3& p : shifted) p.x() += 0.05;  // along the plane's normal
  const ReconstructionScore s = scoreReconstruction(shifted, gt, planeMesh());
  EXPECT_EQ(s.recall, 0.0);
  EXPECT_EQ(s.precision, 0.0);
  EXPECT_EQ(s.fscore, 0.0);
  EXPECT_NEAR(s.rmse_m, 0.05, 1e-6);
  // At 6 cm everything matches again.
  EXPECT_EQ(fractionMatched(downsampleMean(gt, 0.02), downsampleMean(shifted, 0.02), 0.06), 1.0);
}

TEST(ReconMetrics, HalfOfTheGroundTruthHasHalfTheRecallAndFullPrecision) {
  const std::vector<Vec3> gt = planePoints(0.005);
  std::vector<Vec3> half;
  for (const Vec3& p : gt)
    if (p.y() < 0.0) half.push_back(p);
  const ReconstructionScore s = scoreReconstruction(half, gt, planeMesh());
  EXPECT_NEAR(s.recall, 0.5, 0.02);
  EXPECT_EQ(s.precision, 1.0);
  EXPECT_NEAR(s.fscore, 2 * s.recall / (1 + s.recall), 1e-12);
}

TEST(ReconMetrics, RmseOfPointsWithOneCentimetreNoiseIsOneCentimetre) {
  std::mt19937_64 rng(5);
  std::vector<Vec3> noisy;
  for (const Vec3& p : planePoints(0.01)) noisy.push_back(p + 0.01 * Vec3(standardNormal(rng), 0.3 * standardNormal(rng), 0.3 * standardNormal(rng)));
  // Only the normal component counts (the others slide along the plane): N(0, 1 cm).
  const double rmse = rmseToMesh(noisy, planeMesh());
  EXPECT_NEAR(rmse, 0.01, 0.001);
  // A point far from every triangle still gets its exact distance.
  EXPECT_NEAR(rmseToMesh({Vec3(7.0, 0.0, 1.0)}, planeMesh()), 7.0, 1e-9);
  EXPECT_THROW(rmseToMesh({Vec3::Zero()}, TriangleMesh{}), Error);
}

// --- surface extraction ----------------------------------------------------------------------

TEST(Reconstruction, MarchingTetrahedraOfASphereHaveItsAreaAndVolumeWithinOnePercent) {
  ReconstructionConfig cfg;
  ReconstructionTsdf tsdf(cfg);
  const double R = 0.5, h = cfg.voxel_m;
  const Vec3 c(0.013, -0.021, 0.007);  // off the voxel lattice
  const int n = static_cast<int>(std::ceil((R + cfg.truncation_m) / h)) + 1;
  for (int z = -n; z <= n; ++z)
    for (int y = -n; y <= n; ++y)
      for (int x = -n; x <= n; ++x) {
        const Vec3 p = (Vec3(x, y, z) + Vec3::Constant(0.5)) * h;
        const double d = (p - c).norm() - R;
        if (std::abs(d) <= cfg.truncation_m) tsdf.setVoxel(Index3(x, y, z), static_cast<float>(d), 1.0f);
      }
  const TriangleMesh mesh = tsdf.extractMesh();
  ASSERT_GT(mesh.numTriangles(), 1000u);
  EXPECT_NO_THROW(mesh.validate());
  const double area = meshArea(mesh), volume = meshVolume(mesh);
  std::printf("sphere R = %.2f m at %.0f mm voxels: area error %.3f %%, volume error %.3f %%, %zu triangles\n", R,
              h * 1e3, 100 * (area / (4 * kPi * R * R) - 1), 100 * (volume / (4.0 / 3.0 * kPi * R * R * R) - 1),
              mesh.numTriangles());
  EXPECT_NEAR(area / (4 * kPi * R * R), 1.0, 0.01);
  EXPECT_NEAR(volume / (4.0 / 3.0 * kPi * R * R * R), 1.0, 0.01);  // > 0: normals point out
  // Surface points lie on the sphere within the interpolation error.
  for (const Vec3& p : tsdf.surfacePoints()) ASSERT_NEAR((p - c).norm(), R, 0.2 * h);
  // The run's output mesh, clustered at two voxels: a quarter of the vertices or fewer, the
  // same sphere within 3 % of area and volume, every vertex within a cell of it.
  const TriangleMesh small = clusterVertices(mesh, 2.0 * h);
  std::printf("clustered at %.0f mm: %zu of %zu vertices, %zu triangles, area error %.3f %%, volume error %.3f %%\n",
              2e3 * h, small.vertices.size(), mesh.vertices.size(), small.numTriangles(),
              100 * (meshArea(small) / (4 * kPi * R * R) - 1), 100 * (meshVolume(small) / (4.0 / 3.0 * kPi * R * R * R) - 1));
  EXPECT_LE(small.vertices.size(), mesh.vertices.size() / 4 + 1);
  EXPECT_NEAR(meshArea(small) / (4 * kPi * R * R), 1.0, 0.03);
  EXPECT_NEAR(meshVolume(small) / (4.0 / 3.0 * kPi * R * R * R), 1.0, 0.03);
  for (const Vec3f& v : small.vertices) ASSERT_NEAR((v.cast<double>() - c).norm(), R, 2.0 * h);
}

// Vertex clustering of a 1 cm grid at 5 cm: one vertex per 5 × 5 block at its centre, two
// triangles at each corner where four blocks meet, orientation kept.
TEST(Reconstruction, VertexClusteringOfAGridKeepsOneVertexPerCellAndTheCornerTriangles) {
  TriangleMesh grid;
  const int n = 100;  // vertices per side, at 0.005 + 0.01 i: never on a 5 cm cell face
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) grid.vertices.push_back(Vec3f(0.005f + 0.01f * i, 0.005f + 0.01f * j, 0.25f));
  for (int j = 0; j + 1 < n; ++j)
    for (int i = 0; i + 1 < n; ++i) {
      const std::uint32_t a = j * n + i, b = a + 1, c = a + n + 1, d = a + n;
      grid.triangles.push_back({a, b, c});
      grid.triangles.push_back({a, c, d});
    }
  const TriangleMesh m = clusterVertices(grid, 0.05);
  ASSERT_EQ(m.vertices.size(), 400u);      // 20 × 20 cells
  ASSERT_EQ(m.numTriangles(), 19u * 19u * 2u);  // the quads over the 19 × 19 inner corners
  EXPECT_NO_THROW(m.validate());
  for (const Vec3f& v : m.vertices) {
    // Each at the mean of its block: 0.025 + 0.05 k.
    const double kx = (v.x() - 0.025) / 0.05, ky = (v.y() - 0.025) / 0.05;
    EXPECT_NEAR(kx, std::round(kx), 1e-4);
    EXPECT_NEAR(ky, std::round(ky), 1e-4);
    EXPECT_FLOAT_EQ(v.z(), 0.25f);
  }
  for (const auto& t : m.triangles) {
    const Vec3 p0 = m.vertices[t[0]].cast<double>(), p1 = m.vertices[t[1]].cast<double>(), p2 = m.vertices[t[2]].cast<double>();
    EXPECT_GT((p1 - p0).cross(p2 - p0).z(), 0.0);  // still facing +z
  }
  // The clustered square spans the block centres: 0.95 m on a side.
  EXPECT_NEAR(meshArea(m), 0.95 * 0.95, 1e-6);
  // Repeated triangles are kept once, a cell finer than the grid changes nothing.
  TriangleMesh twice = grid;
  twice.append(grid);
  EXPECT_EQ(clusterVertices(twice, 0.05).numTriangles(), m.numTriangles());
  const TriangleMesh fine = clusterVertices(grid, 0.001);
  EXPECT_EQ(fine.vertices.size(), grid.vertices.size());
  EXPECT_EQ(fine.numTriangles(), grid.numTriangles());
  EXPECT_THROW(clusterVertices(grid, 0.0), InvalidArgument);
  EXPECT_THROW(clusterVertices(grid, std::nan("")), InvalidArgument);
}

// --- integration -------------------------------------------------------------------------------

namespace {

struct WallView {
  BoxWorld world{Aabb{Vec3(-3, -3, 0), Vec3(3, 3, 2.5)}};
  PinholeCamera camera{CameraConfig::flybo()};
  /// 1.5 m from the x = 3 wall, looking at it, slightly turned per frame k.
  Transform pose(int k) const { return cameraPose(Vec3(1.5, 0.02 * k, 1.25), 0.01 * k, -0.05); }
};

}  // namespace

TEST(Reconstruction, NoiseFreeFramesOfAWallGiveAMillimetreSurface) {
  const WallView view;
  ReconstructionTsdf tsdf;
  for (int k = 0; k < 8; ++k) tsdf.integrate(view.world.render(view.camera, view.pose(k)), view.camera, view.pose(k));
  const std::vector<Vec3> pts = tsdf.surfacePoints();
  ASSERT_GT(pts.size(), 5000u);  // about one per 3 cm voxel column of the 6.7 m² of wall in view
  const double rmse = rmseToMesh(pts, view.world.toMesh());
  std::printf("noise-free wall: %zu surface points, RMSE %.2f mm, %zu blocks\n", pts.size(), rmse * 1e3, tsdf.numBlocks());
  EXPECT_LT(rmse, 0.003);
}

// The integrator's distance is projective (along the optical axis): where a surface is seen at
// a grazing angle, the voxels next to it hold values of several voxels, and a zero crossing
// between them is as real as one between small values. A floor seen from 1 m up, 1.5–5 m
// ahead (56°–79° from its normal), must be reconstructed where it was seen.
TEST(Reconstruction, AFloorSeenAtAGrazingAngleIsReconstructedWhereItWasSeen) {
  const BoxWorld world{Aabb{Vec3(-6, -6, 0), Vec3(6, 6, 3)}};
  const PinholeCamera camera{CameraConfig::flybo()};
  ReconstructionTsdf tsdf;
  std::vector<Vec3> floor_seen;
  for (int k = 0; k < 8; ++k) {
    const Transform T_WC = cameraPose(Vec3(-1.0 + 0.05 * k, 0.03 * k, 1.0), 0.02 * k, -0.1);
    const DepthImage depth = world.render(camera, T_WC);
    tsdf.integrate(depth, camera, T_WC);
    for (int v = 0; v < depth.height(); ++v)
      for (int u = 0; u < depth.width(); ++u) {
        if (!(depth.at(u, v) > 0.0f)) continue;
        const Vec3 p_W = T_WC * camera.backProject(u, v, depth.at(u, v));
        if (p_W.z() < 1e-3 && p_W.x() < 4.5) floor_seen.push_back(p_W);  // the floor, not where it meets the wall
      }
  }
  ASSERT_GT(floor_seen.size(), 100000u);
  const ReconstructionScore s = scoreReconstruction(tsdf.surfacePoints(), floor_seen, world.toMesh());
  std::printf("grazing floor: recall %.4f of %zu floor points, RMSE %.2f mm\n", s.recall, s.ground_truth_points,
              s.rmse_m * 1e3);
  EXPECT_GT(s.recall, 0.99);
  EXPECT_LT(s.rmse_m, 0.005);
}

// The scored cloud is the written mesh's vertex set, also at the ragged edges of what was seen.
TEST(Reconstruction, SurfacePointsAreTheMeshVertices) {
  const WallView view;
  DepthNoise noise(DepthNoiseConfig{}, 5);
  ReconstructionTsdf tsdf;
  for (int k = 0; k < 6; ++k) tsdf.integrate(noise.apply(view.world.render(view.camera, view.pose(k))), view.camera, view.pose(k));
  const std::vector<Vec3> points = tsdf.surfacePoints();
  const TriangleMesh mesh = tsdf.extractMesh();
  ASSERT_GT(points.size(), 10000u);
  ASSERT_EQ(points.size(), mesh.vertices.size());
  // Each point has a mesh vertex within 10 µm (the mesh stores floats): a 1 mm cell hash.
  auto cellOf = [](const Vec3& p) { return (p / 1e-3).array().floor().cast<std::int64_t>().matrix().eval(); };
  auto keyOf = [](const Eigen::Matrix<std::int64_t, 3, 1>& c) {
    return static_cast<std::uint64_t>(((c.x() + (1 << 20)) << 42) | ((c.y() + (1 << 20)) << 21) | (c.z() + (1 << 20)));
  };
  std::unordered_multimap<std::uint64_t, Vec3> cells;
  for (const auto& q : mesh.vertices) cells.emplace(keyOf(cellOf(q.cast<double>())), q.cast<double>());
  std::size_t unmatched = 0;
  for (const Vec3& p : points) {
    bool found = false;
    const auto c = cellOf(p);
    for (int k = 0; k < 27 && !found; ++k) {
      const Eigen::Matrix<std::int64_t, 3, 1> n = c + Eigen::Matrix<std::int64_t, 3, 1>(k % 3 - 1, (k / 3) % 3 - 1, k / 9 - 1);
      const auto range = cells.equal_range(keyOf(n));
      for (auto it = range.first; it != range.second && !found; ++it) found = (it->second - p).norm() < 1e-5;
    }
    unmatched += !found;
  }
  EXPECT_EQ(unmatched, 0u);
}

TEST(Reconstruction, NoisyRepeatedCloseViewScoresAnFScoreOfAtLeastPointNine) {
  const WallView view;
  DepthNoiseConfig nc;  // thesis §3.4.2: jitter 0.5 px, axial 0.0024 z²
  DepthNoise noise(nc, 3);
  ReconstructionTsdf tsdf;
  for (int k = 0; k < 20; ++k) {
    const Transform T = view.pose(0);
    tsdf.integrate(noise.apply(view.world.render(view.camera, T)), view.camera, T);
  }
  // Ground truth: what this view sees, noise free, every pixel back-projected.
  const DepthImage ideal = view.world.render(view.camera, view.pose(0));
  std::vector<Vec3> gt;
  for (int v = 0; v < ideal.height(); ++v)
    for (int u = 0; u < ideal.width(); ++u)
      if (ideal.at(u, v) > 0.0f) gt.push_back(view.pose(0) * view.camera.backProject(u, v, ideal.at(u, v)));
  const ReconstructionScore s = scoreReconstruction(tsdf.surfacePoints(), gt, view.world.toMesh());
  std::printf("noisy wall: P %.3f R %.3f F %.3f RMSE %.2f mm (%zu / %zu points)\n", s.precision, s.recall, s.fscore,
              s.rmse_m * 1e3, s.reconstructed_points, s.ground_truth_points);
  EXPECT_GE(s.fscore, 0.9);
}

TEST(Reconstruction, BadInputIsRefused) {
  ReconstructionConfig bad;
  bad.voxel_m = 0.0;
  EXPECT_THROW(ReconstructionTsdf{bad}, InvalidArgument);
  ReconstructionTsdf tsdf;
  const PinholeCamera cam(CameraConfig::flybo());
  EXPECT_THROW(tsdf.integrate(DepthImage(10, 10), cam, Transform::Identity()), InvalidArgument);
  Transform skew = Transform::Identity();
  skew.linear()(0, 1) = 0.5;
  EXPECT_THROW(tsdf.integrate(DepthImage(cam.width(), cam.height()), cam, skew), InvalidArgument);
  EXPECT_THROW(tsdf.setVoxel(Index3(0, 0, 0), std::nanf(""), 1.0f), InvalidArgument);
  // NaN and negative readings add nothing.
  DepthImage junk(cam.width(), cam.height(), std::nanf(""));
  junk.at(5, 5) = -1.0f;
  tsdf.integrate(junk, cam, Transform::Identity());
  EXPECT_EQ(tsdf.numBlocks(), 0u);
}

// --- ground-truth cache ---------------------------------------------------------------------

// Restricted to the heights a drone flew, the ground truth holds only what is seen from there:
// the top of a 0.8 m block is seen from viewpoints above it, not from a band below it.
TEST(GroundTruth, ViewpointHeightsRestrictTheSurface) {
  namespace fs = std::filesystem;
  Scene scene;
  scene.name = "gt_block";
  BoxWorld world(Aabb{Vec3(0, 0, 0), Vec3(5, 4, 2.4)});
  world.addSolid(Aabb{Vec3(2, 1.5, 0), Vec3(3, 2.5, 0.8)});
  scene.box = world.room();
  scene.start.p_W = Vec3(1, 1, 0.5);
  const TriangleMesh mesh = world.toMesh();
  GroundTruthConfig cfg;
  cfg.viewpoints_per_batch = 16;
  cfg.max_batches = 4;
  const fs::path cache = fs::temp_directory_path() / "voxplore_test_gt_heights";
  fs::remove_all(cache);
  auto onTop = [](const GroundTruth& gt) {
    std::size_t n = 0;
    for (const Vec3& p : gt.points)
      n += std::abs(p.z() - 0.8) < 0.01 && p.x() > 2.05 && p.x() < 2.95 && p.y() > 1.55 && p.y() < 2.45;
    return n;
  };
  const GroundTruth all = computeGroundTruth(scene, mesh, scene.cameraConfig(), cfg, cache.string());
  cfg.viewpoint_min_z_m = 0.2;
  cfg.viewpoint_max_z_m = 0.6;
  const GroundTruth low = computeGroundTruth(scene, mesh, scene.cameraConfig(), cfg, cache.string());
  EXPECT_FALSE(low.from_cache);  // the band is part of the cache key
  std::printf("block top: %zu points seen from every height, %zu from 0.2-0.6 m (%zu / %zu in all)\n", onTop(all),
              onTop(low), all.points.size(), low.points.size());
  EXPECT_GT(onTop(all), 1000u);
  EXPECT_EQ(onTop(low), 0u);
  EXPECT_GT(low.points.size(), 10000u);
  cfg.viewpoint_min_z_m = 3.0;  // above the room: no viewpoint
  cfg.viewpoint_max_z_m = 4.0;
  try {
    computeGroundTruth(scene, mesh, scene.cameraConfig(), cfg, cache.string());
    ADD_FAILURE() << "a band without a viewpoint gave a ground truth";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("no viewpoint reachable from the start between z = 3"), std::string::npos)
        << e.what();
  }
  cfg.viewpoint_max_z_m = 3.0;
  EXPECT_THROW(cfg.validate(), InvalidArgument);
  fs::remove_all(cache);
}


TEST(GroundTruthCache, ReplaysAndEveryDamagedFileIsRecomputed) {
  namespace fs = std::filesystem;
  Scene scene;
  scene.name = "gt_room";
  const BoxWorld world(Aabb{Vec3(0, 0, 0), Vec3(4, 3, 2)});
  scene.box = world.room();
  scene.start.p_W = Vec3(2, 1.5, 1);
  const TriangleMesh mesh = world.toMesh();
  GroundTruthConfig cfg;
  cfg.viewpoints_per_batch = 4;
  cfg.max_batches = 2;
  const fs::path cache = fs::temp_directory_path() / "voxplore_test_gt_cache";
  fs::remove_all(cache);
  const GroundTruth a = computeGroundTruth(scene, mesh, scene.cameraConfig(), cfg, cache.string());
  const GroundTruth b = computeGroundTruth(scene, mesh, scene.cameraConfig(), cfg, cache.string());
  ASSERT_FALSE(a.from_cache);
  ASSERT_TRUE(b.from_cache);
  ASSERT_GT(a.points.size(), 1000u);
  ASSERT_EQ(a.points.size(), b.points.size());
  for (std::size_t i = 0; i < a.points.size(); ++i) ASSERT_EQ(a.points[i].cast<float>(), b.points[i].cast<float>());
  EXPECT_EQ(a.viewpoints, b.viewpoints);
  EXPECT_EQ(a.cells_1cm, b.cells_1cm);

  fs::path file;
  for (const auto& e : fs::directory_iterator(cache)) file = e.path();
  std::string good;
  {
    std::ifstream f(file, std::ios::binary);
    good.assign((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  }
  // Envelope (20 bytes), then n, viewpoints, cells (uint64), fraction (double), saturated
  // (uint8), then the coordinates.
  const std::size_t coords_at = 20 + 33;
  std::string moved = good;  // the first point's x one float step further: still a valid file but for the checksum
  {
    float x = 0.0f;
    std::memcpy(&x, moved.data() + coords_at, 4);
    x = std::nextafter(x, 100.0f);
    std::memcpy(&moved[coords_at], &x, 4);
  }
  for (const std::string& bad : {std::string("garbage"), good.substr(0, good.size() - 1), moved, good + "x"}) {
    {
      std::ofstream f(file, std::ios::binary | std::ios::trunc);
      f << bad;
    }
    const GroundTruth r = computeGroundTruth(scene, mesh, scene.cameraConfig(), cfg, cache.string());
    EXPECT_FALSE(r.from_cache) << bad.size();
    ASSERT_EQ(r.points.size(), a.points.size());
    EXPECT_EQ(r.points[0].cast<float>(), a.points[0].cast<float>());
    EXPECT_TRUE(computeGroundTruth(scene, mesh, scene.cameraConfig(), cfg, cache.string()).from_cache);
  }
  fs::remove_all(cache);

  // The payload parser: a header announcing 2^32 points over no coordinates, a count one
  // above the bytes, a NaN coordinate, a saturated flag of 2 are refused before allocating.
  const std::string p = good.substr(20, good.size() - 24);
  GroundTruth g;
  ASSERT_TRUE(parseGroundTruthCachePayload(reinterpret_cast<const unsigned char*>(p.data()), p.size(), &g));
  EXPECT_EQ(g.points.size(), a.points.size());
  const auto withU64 = [&](std::size_t at, std::uint64_t v) {
    std::string q = p;
    std::memcpy(&q[at], &v, 8);
    return q;
  };
  std::string nan_coord = p, saturated2 = p;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  std::memcpy(&nan_coord[33 + 4], &nan, 4);
  saturated2[32] = 2;
  for (const std::string& bad : {withU64(0, std::uint64_t{1} << 32).substr(0, 33), withU64(0, a.points.size() + 1),
                                 nan_coord, saturated2, p.substr(0, 20)})
    EXPECT_FALSE(parseGroundTruthCachePayload(reinterpret_cast<const unsigned char*>(bad.data()), bad.size(), &g))
        << bad.size();
}
