// DepthCamera (Embree) against analytic depth: planes, the exact ray–box renderer, castRay.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <functional>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "real_cameras.hpp"
#include "sim/world/box_world.hpp"
#include "sim/sensors/depth_camera.hpp"
#include "voxplore/core/error.hpp"

using namespace voxplore;
using namespace voxplore::sim;

namespace {
constexpr double kPi = 3.14159265358979323846;

// A square of side `size_m` in the plane through c_C with normal n_C (camera frame), moved to
// the world by T_WC.
TriangleMesh planeInCamera(const Transform& T_WC, const Vec3& c_C, const Vec3& n_C, double size_m) {
  const Vec3 n = n_C.normalized();
  const Vec3 a = n.unitOrthogonal() * size_m;
  const Vec3 b = n.cross(a.normalized()) * size_m;
  TriangleMesh mesh;
  mesh.addQuad(c_C - 0.5 * a - 0.5 * b, a, b);
  mesh.transform(T_WC);
  return mesh;
}

// Analytic z-depth of pixel (u, v) on the plane (c_C, n_C): the eq. 3.2 ray (x, y, 1) meets
// n · p = n · c at t = n·c / n·(x, y, 1), and t is the z-depth.
double planeDepth(const PinholeCamera& cam, int u, int v, const Vec3& c_C, const Vec3& n_C) {
  const Vec3 d = cam.backProject(u, v, 1.0);
  return n_C.dot(c_C) / n_C.dot(d);
}

// The FLYBO camera with a longer range, so that every pixel of the test planes returns.
CameraConfig longRange(double d_max_m) {
  CameraConfig c = CameraConfig::flybo();
  c.d_max_m = d_max_m;
  return c;
}

// A camera whose size is not a multiple of the 8 × 2 packet tile (partial packets on both
// the right column of tiles and the last row of tiles).
CameraConfig oddCamera() {
  return CameraConfig::fromFieldOfView(301, 70.0 * kPi / 180.0, 50.2 * kPi / 180.0, 5.0);
}

Aabb box(double x0, double y0, double z0, double x1, double y1, double z1) {
  return Aabb{Vec3(x0, y0, z0), Vec3(x1, y1, z1)};
}

// An 8 × 6 × 2.8 m room with a block, a floor-to-ceiling pillar and a floating shelf, both as
// the analytic BoxWorld and as a triangle mesh (the room seen from inside).
struct BoxScene {
  BoxWorld world{box(-4.0, -3.0, 0.0, 4.0, 3.0, 2.8)};
  TriangleMesh mesh;
  BoxScene() {
    world.addSolid(box(1.0, -0.5, 0.0, 2.0, 0.7, 1.5));
    world.addSolid(box(-2.5, 1.0, 0.0, -1.5, 2.5, 2.8));
    world.addSolid(box(-1.0, -2.2, 0.8, 0.5, -1.6, 1.0));
    mesh.addBox(world.room().min_W, world.room().max_W, /*inward=*/true);
    for (const Aabb& s : world.solids()) mesh.addBox(s.min_W, s.max_W);
  }
};

std::vector<Transform> boxScenePoses() {
  return {cameraPose(Vec3(-3.0, -2.0, 1.237), 0.5, 0.0), cameraPose(Vec3(3.2, 2.1, 1.6), -2.6, -0.2),
          cameraPose(Vec3(0.0, 0.3, 1.0), 1.7, 0.3), cameraPose(Vec3(-0.5, -1.0, 2.2), -0.9, -0.6)};
}

// True if pixel (u, v) of a reference image lies on a silhouette or a crease: its 3 × 3
// neighbourhood mixes returns and no-returns, or is not one plane. On a plane the inverse
// depth 1/z is affine in (u, v), so its second differences vanish (up to float rounding).
bool onSilhouetteOrCrease(const DepthImage& ref, int u, int v) {
  if (u < 1 || v < 1 || u + 1 >= ref.width() || v + 1 >= ref.height()) return false;
  int zeros = 0;
  for (int dv = -1; dv <= 1; ++dv)
    for (int du = -1; du <= 1; ++du) zeros += ref.at(u + du, v + dv) == 0.0f;
  if (zeros == 9) return false;
  if (zeros > 0) return true;
  auto w = [&](int du, int dv) { return 1.0 / ref.at(u + du, v + dv); };
  const double tol = 1e-5;  // 1/m; float z-depths give ~1e-7
  const double second[4] = {w(-1, 0) - 2 * w(0, 0) + w(1, 0), w(0, -1) - 2 * w(0, 0) + w(0, 1),
                            w(-1, -1) - 2 * w(0, 0) + w(1, 1), w(-1, 1) - 2 * w(0, 0) + w(1, -1)};
  for (double s : second)
    if (std::abs(s) > tol) return true;
  return false;
}

void expectMatchesBoxWorld(const PinholeCamera& cam) {
  const BoxScene scene;
  const DepthCamera camera(scene.mesh, cam);
  for (const Transform& T_WC : boxScenePoses()) {
    const DepthImage ref = scene.world.render(cam, T_WC);
    const DepthImage img = camera.render(T_WC);
    ASSERT_EQ(img.width(), ref.width());
    ASSERT_EQ(img.height(), ref.height());
    long mismatches = 0, off_silhouette = 0, valid = 0, silhouettes = 0;
    for (int v = 0; v < ref.height(); ++v)
      for (int u = 0; u < ref.width(); ++u) {
        valid += ref.at(u, v) > 0.0f;
        const bool edge = onSilhouetteOrCrease(ref, u, v);
        silhouettes += edge;
        if (std::abs(img.at(u, v) - ref.at(u, v)) <= 1e-4f) continue;
        ++mismatches;
        if (!edge) {
          if (off_silhouette == 0)
            ADD_FAILURE() << "pixel (" << u << ", " << v << ") is " << img.at(u, v) << " m, BoxWorld says " << ref.at(u, v)
                          << " m, away from any silhouette";
          ++off_silhouette;
        }
      }
    const double n = static_cast<double>(ref.size());
    EXPECT_EQ(off_silhouette, 0);
    EXPECT_LT(mismatches / n, 0.005) << mismatches << " mismatching pixels";
    EXPECT_GT(valid / n, 0.5);     // the view is mostly surfaces within d_max...
    EXPECT_GT(silhouettes, 100);   // ...with edges in it, so the comparison means something
  }
}

template <class E>
void expectThrowsMentioning(const std::function<void()>& f, const std::vector<std::string>& words) {
  try {
    f();
    ADD_FAILURE() << "no exception thrown";
  } catch (const E& e) {
    const std::string what = e.what();
    for (const std::string& w : words) EXPECT_NE(what.find(w), std::string::npos) << "'" << what << "' lacks '" << w << "'";
  } catch (const std::exception& e) {
    ADD_FAILURE() << "wrong exception type: " << e.what();
  }
}

}  // namespace

TEST(DepthCamera, TiltedPlaneMatchesAnalyticZDepth) {
  const PinholeCamera cam(longRange(10.0));
  const Transform T_WC = cameraPose(Vec3(1.0, -2.0, 1.5), 0.4, 0.1);
  // A plane 2 m ahead on the optical axis, tilted 30° about an axis oblique to the image
  // rows, so the depth varies along both u and v.
  const Vec3 c_C(0.0, 0.0, 2.0);
  const Vec3 n_C = Eigen::AngleAxisd(30.0 * kPi / 180.0, Vec3(0.6, 0.8, 0.0)) * Vec3(0.0, 0.0, 1.0);
  const DepthCamera camera(planeInCamera(T_WC, c_C, n_C, 40.0), cam);
  const DepthImage img = camera.render(T_WC);
  ASSERT_EQ(img.width(), 600);
  ASSERT_EQ(img.height(), 450);
  long bad = 0;
  double z_min = 1e9, z_max = 0.0;
  for (int v = 0; v < img.height(); ++v)
    for (int u = 0; u < img.width(); ++u) {
      const double z = planeDepth(cam, u, v, c_C, n_C);
      z_min = std::min(z_min, z);
      z_max = std::max(z_max, z);
      if (std::abs(img.at(u, v) - z) <= 1e-4) continue;
      if (bad++ == 0) ADD_FAILURE() << "pixel (" << u << ", " << v << "): " << img.at(u, v) << " m, analytic " << z << " m";
    }
  EXPECT_EQ(bad, 0);
  // The tilt makes depths span a wide range (a half-pixel offset would be ~1 cm off here).
  EXPECT_LT(z_min, 1.4);
  EXPECT_GT(z_max, 6.5);
}

TEST(DepthCamera, SurfacesAtOrBeyondDMaxAreNoReturn) {
  const Transform T_WC = cameraPose(Vec3(0.5, 0.5, 1.0), -0.3, 0.05);
  const Vec3 n_C = Eigen::AngleAxisd(30.0 * kPi / 180.0, Vec3(0.6, 0.8, 0.0)) * Vec3(0.0, 0.0, 1.0);
  const Vec3 c_C(0.0, 0.0, 2.0);
  // d_max = 5 m cuts the tilted plane (depths 1.27 .. 7.15 m): near part kept, far part 0.
  const PinholeCamera cam(CameraConfig::flybo());
  const DepthImage img = DepthCamera(planeInCamera(T_WC, c_C, n_C, 40.0), cam).render(T_WC);
  long near = 0, far = 0, bad = 0;
  for (int v = 0; v < img.height(); ++v)
    for (int u = 0; u < img.width(); ++u) {
      const double z = planeDepth(cam, u, v, c_C, n_C);
      if (z < 5.0 - 1e-4) {
        ++near;
        bad += !(std::abs(img.at(u, v) - z) <= 1e-4);
      } else if (z > 5.0 + 1e-4) {
        ++far;
        bad += img.at(u, v) != 0.0f;
      }
    }
  EXPECT_EQ(bad, 0);
  EXPECT_GT(near, 10000);
  EXPECT_GT(far, 2000);

  // A wall facing the camera just beyond d_max: nothing at all; just inside: everything.
  const Vec3 axis_C(0.0, 0.0, 1.0);
  const DepthImage beyond = DepthCamera(planeInCamera(T_WC, Vec3(0, 0, 5.02), axis_C, 40.0), cam).render(T_WC);
  const DepthImage inside = DepthCamera(planeInCamera(T_WC, Vec3(0, 0, 4.98), axis_C, 40.0), cam).render(T_WC);
  long beyond_nonzero = 0, inside_wrong = 0;
  for (std::size_t i = 0; i < beyond.size(); ++i) {
    beyond_nonzero += beyond.data()[i] != 0.0f;
    inside_wrong += !(std::abs(inside.data()[i] - 4.98f) <= 1e-4f);
  }
  EXPECT_EQ(beyond_nonzero, 0);
  EXPECT_EQ(inside_wrong, 0);
}

TEST(DepthCamera, NothingInViewIsNoReturn) {
  TriangleMesh mesh;
  mesh.addBox(Vec3(10, 10, 10), Vec3(11, 11, 11));
  const PinholeCamera cam(CameraConfig::flybo());
  const DepthImage img = DepthCamera(mesh, cam).render(cameraPose(Vec3::Zero(), kPi, 0.0));  // looking away
  long nonzero = 0;
  for (std::size_t i = 0; i < img.size(); ++i) nonzero += img.data()[i] != 0.0f;
  EXPECT_EQ(nonzero, 0);
}

TEST(DepthCamera, MatchesAnalyticBoxWorldExceptOnSilhouettes) {
  expectMatchesBoxWorld(PinholeCamera(CameraConfig::flybo()));
}

// Rays do not slip through the edge between two faces: a hit is on a face the camera sees
// from outside the solids, never on a face seen from within a solid. Cameras on a 0.2 m grid
// looking level at a block whose edges lie on that grid are the worst case: rays through the
// block's top edge at z = 0.8 m (Embree's fast intersection is not watertight there).
TEST(DepthCamera, NoRayLeaksThroughAnEdgeIntoASolid) {
  BoxWorld world(box(0.0, 0.0, 0.0, 5.0, 4.0, 2.4));
  world.addSolid(box(2.0, 1.5, 0.0, 3.0, 2.5, 0.8));
  const PinholeCamera cam(CameraConfig::flybo());
  const DepthCamera camera(world.toMesh(), cam, 2);
  auto inSolid = [&](const Vec3& q) {
    for (const Aabb& b : world.solids())
      if (b.contains(q)) return true;
    return !world.room().contains(q);
  };
  std::mt19937_64 rng(11);
  long rays = 0, leaks = 0;
  DepthImage img;
  for (int k = 0; k < 40; ++k) {
    const Vec3 c(0.1 + 0.2 * static_cast<double>(rng() % 25), 0.1 + 0.2 * static_cast<double>(rng() % 20),
                 0.1 + 0.2 * static_cast<double>(rng() % 3));
    if (inSolid(c)) continue;
    for (int y = 0; y < 8; ++y) {
      const Transform T_WC = cameraPose(c, 2.0 * kPi * y / 8, 0.0);
      camera.render(T_WC, &img);
      for (int v = 0; v < img.height(); ++v)
        for (int u = 0; u < img.width(); ++u) {
          const float d = img.at(u, v);
          if (!(d > 0.0f)) continue;
          ++rays;
          const Vec3 p_W = T_WC * cam.backProject(u, v, d);
          leaks += inSolid(p_W - 1e-3 * (p_W - c).normalized());  // just before the hit
        }
    }
  }
  std::printf("%ld returns, %ld through an edge\n", rays, leaks);
  EXPECT_GT(rays, 25000000);
  EXPECT_EQ(leaks, 0);
}

TEST(DepthCamera, PartialPacketsAtImageBordersAreCorrect) {
  const PinholeCamera cam(oddCamera());
  ASSERT_NE(cam.width() % 8, 0);
  ASSERT_NE(cam.height() % 2, 0);
  expectMatchesBoxWorld(cam);
}

TEST(DepthCamera, ARealCameraMatchesTheBoxWorldThroughItsIntrinsicsAndItsLens) {
  // 640 × 480, fx ≠ fy, principal point off the centre; then with a barrel lens, whose rays
  // the simulated camera takes from the undistortion table and BoxWorld by back-projection.
  CameraConfig c = voxplore::testing::realSenseLike();
  c.d_min_m = 0.0;  // BoxWorld has no minimum range
  expectMatchesBoxWorld(PinholeCamera(c));
  c.distortion = voxplore::testing::kinectLikeLens();
  expectMatchesBoxWorld(PinholeCamera(c));
}

TEST(DepthCamera, HitsCloserThanTheMinimumRangeHaveNoReading) {
  const BoxScene scene;
  const DepthImage ref = scene.world.render(PinholeCamera(CameraConfig::flybo()), boxScenePoses()[0]);
  // The minimum range at the median depth of the view: half its hits are too close.
  std::vector<float> depths;
  for (std::size_t i = 0; i < ref.size(); ++i)
    if (ref.data()[i] > 0.0f) depths.push_back(ref.data()[i]);
  ASSERT_GT(depths.size(), 1000u);
  std::nth_element(depths.begin(), depths.begin() + depths.size() / 2, depths.end());
  const float d_min = depths[depths.size() / 2];
  CameraConfig c = CameraConfig::flybo();
  c.d_min_m = d_min;
  const DepthCamera camera(scene.mesh, PinholeCamera(c));
  const DepthImage img = camera.render(boxScenePoses()[0]);
  long close = 0, far = 0;
  for (int v = 0; v < ref.height(); ++v)
    for (int u = 0; u < ref.width(); ++u) {
      const float d = ref.at(u, v);
      if (d > 0.0f && d < d_min - 1e-3f && !onSilhouetteOrCrease(ref, u, v)) {
        ++close;
        EXPECT_TRUE(std::isnan(img.at(u, v))) << u << ", " << v;
      } else if (d > d_min + 1e-3f && !onSilhouetteOrCrease(ref, u, v)) {
        ++far;
        EXPECT_NEAR(img.at(u, v), d, 1e-4f) << u << ", " << v;
      }
    }
  EXPECT_GT(close, 10000);
  EXPECT_GT(far, 10000);
}

TEST(DepthCamera, ImageSizeFollowsEquation31) {
  const BoxScene scene;
  const DepthImage flybo = DepthCamera(scene.mesh, PinholeCamera(CameraConfig::flybo())).render(boxScenePoses()[0]);
  EXPECT_EQ(flybo.width(), 600);
  EXPECT_EQ(flybo.height(), 450);  // 600 · tan(73.74°/2) / tan(90°/2)

  const CameraConfig c = CameraConfig::fromFieldOfView(320, 60.0 * kPi / 180.0, 45.0 * kPi / 180.0, 5.0);
  const DepthCamera camera(scene.mesh, PinholeCamera(c));
  DepthImage img(5, 5);  // wrong size: render() must resize it
  camera.render(boxScenePoses()[1], &img);
  EXPECT_EQ(img.width(), 320);
  EXPECT_EQ(img.height(), static_cast<int>(std::lround(320.0 * std::tan(22.5 * kPi / 180.0) / std::tan(30.0 * kPi / 180.0))));
  EXPECT_EQ(img.height(), 230);
}

TEST(DepthCamera, ThreadCountDoesNotChangeTheImage) {
  const BoxScene scene;
  for (const CameraConfig& config : {CameraConfig::flybo(), oddCamera()}) {
    const PinholeCamera cam(config);
    const DepthCamera one(scene.mesh, cam, 1), two(scene.mesh, cam, 2), three(scene.mesh, cam, 3);
    EXPECT_EQ(three.numThreads(), 3);
    for (const Transform& T_WC : boxScenePoses()) {
      const DepthImage a = one.render(T_WC), b = two.render(T_WC), c = three.render(T_WC);
      const std::size_t bytes = a.size() * sizeof(float);
      EXPECT_EQ(std::memcmp(a.data(), b.data(), bytes), 0);
      EXPECT_EQ(std::memcmp(a.data(), c.data(), bytes), 0);
      long valid = 0;
      for (std::size_t i = 0; i < a.size(); ++i) valid += a.data()[i] > 0.0f;
      EXPECT_GT(valid, static_cast<long>(a.size() / 2));
    }
  }
}

TEST(DepthCamera, CastRayAgreesWithRender) {
  const BoxScene scene;
  const PinholeCamera cam(CameraConfig::flybo());
  const DepthCamera camera(scene.mesh, cam);
  const float inf = std::numeric_limits<float>::infinity();
  int centre_hits = 0;
  for (const Transform& T_WC : boxScenePoses()) {
    const DepthImage img = camera.render(T_WC);
    const Vec3 o = T_WC.translation();
    // Centre pixel (p_h, p_v): the optical axis, where distance = z-depth.
    const float z_centre = img.at(300, 225);
    if (z_centre == 0.0f) {  // no return: nothing within d_max along the axis either
      EXPECT_GE(camera.castRay(o, T_WC.linear().col(2), 100.0f), 5.0f);
      continue;
    }
    ++centre_hits;
    EXPECT_NEAR(camera.castRay(o, T_WC.linear().col(2), 100.0f), z_centre, 1e-4);
    // Off-axis pixels: distance = z-depth · |(x, y, 1)| (eq. 3.2).
    for (const auto& [u, v] : {std::pair<int, int>{37, 402}, {550, 20}, {123, 300}}) {
      const float z = img.at(u, v);
      if (z == 0.0f) continue;
      const Vec3 d_W = T_WC.linear() * cam.backProject(u, v, 1.0);
      EXPECT_NEAR(camera.castRay(o, d_W * 3.7, 100.0f), z * d_W.norm(), 2e-4);  // direction length is irrelevant
    }
    // Nothing within t_max: +inf.
    EXPECT_EQ(camera.castRay(o, T_WC.linear().col(2), 0.5f * z_centre), inf);
  }
  EXPECT_GE(centre_hits, 3);
  // Rays leaving a closed room from outside hit nothing.
  EXPECT_EQ(camera.castRay(Vec3(0, 0, 10), Vec3(0, 0, 1), inf), inf);
  EXPECT_NEAR(camera.castRay(Vec3(0, 0, 10), Vec3(0, 0, -1), inf), 10.0 - 2.8, 1e-5);  // roof seen from above
}

TEST(DepthCamera, MovedCameraStillRenders) {
  const BoxScene scene;
  const PinholeCamera cam(CameraConfig::flybo());
  DepthCamera a(scene.mesh, cam);
  const DepthImage before = a.render(boxScenePoses()[0]);
  DepthCamera b(std::move(a));
  const DepthImage after = b.render(boxScenePoses()[0]);
  EXPECT_EQ(std::memcmp(before.data(), after.data(), before.size() * sizeof(float)), 0);
}

TEST(DepthCamera, RejectsBadInput) {
  const PinholeCamera cam(CameraConfig::flybo());
  const BoxScene scene;
  expectThrowsMentioning<InvalidArgument>([&] { const DepthCamera c(TriangleMesh{}, cam); }, {"empty"});

  TriangleMesh degenerate = scene.mesh;
  degenerate.vertices.push_back(Vec3f(1, 1, 1));
  degenerate.vertices.push_back(Vec3f(2, 2, 2));
  degenerate.vertices.push_back(Vec3f(3, 3, 3));  // collinear
  const auto n = static_cast<std::uint32_t>(degenerate.vertices.size());
  degenerate.triangles.push_back({n - 3, n - 2, n - 1});
  expectThrowsMentioning<InvalidArgument>([&] { const DepthCamera c(degenerate, cam); }, {"degenerate"});

  TriangleMesh bad_index = scene.mesh;
  bad_index.triangles.push_back({0, 1, 999});
  expectThrowsMentioning<InvalidArgument>([&] { const DepthCamera c(bad_index, cam); }, {"999"});

  TriangleMesh nan_vertex = scene.mesh;
  nan_vertex.vertices[3].y() = std::numeric_limits<float>::quiet_NaN();
  expectThrowsMentioning<InvalidArgument>([&] { const DepthCamera c(nan_vertex, cam); }, {"not finite"});

  expectThrowsMentioning<InvalidArgument>([&] { const DepthCamera c(scene.mesh, cam, 0); }, {"num_threads", "0"});
  expectThrowsMentioning<InvalidArgument>([&] { const DepthCamera c(scene.mesh, cam, -2); }, {"num_threads", "-2"});

  const DepthCamera camera(scene.mesh, cam);
  Transform nan_pose = cameraPose(Vec3(0, 0, 1), 0.0);
  nan_pose.translation().x() = std::numeric_limits<double>::quiet_NaN();
  expectThrowsMentioning<InvalidArgument>([&] { camera.render(nan_pose); }, {"T_WC", "NaN"});
  Transform scaled = cameraPose(Vec3(0, 0, 1), 0.0);
  scaled.linear() *= 1.5;
  expectThrowsMentioning<InvalidArgument>([&] { camera.render(scaled); }, {"T_WC", "orthonormal"});

  expectThrowsMentioning<InvalidArgument>([&] { camera.castRay(Vec3(0, 0, 1), Vec3::Zero(), 1.0f); }, {"dir_W"});
  expectThrowsMentioning<InvalidArgument>(
      [&] { camera.castRay(Vec3(0, 0, std::numeric_limits<double>::infinity()), Vec3::UnitX(), 1.0f); }, {"origin_W"});
  expectThrowsMentioning<InvalidArgument>([&] { camera.castRay(Vec3(0, 0, 1), Vec3::UnitX(), 0.0f); }, {"t_max"});
  expectThrowsMentioning<InvalidArgument>(
      [&] { camera.castRay(Vec3(0, 0, 1), Vec3::UnitX(), std::numeric_limits<float>::quiet_NaN()); }, {"t_max"});
}
