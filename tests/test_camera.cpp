#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "voxplore/core/camera.hpp"
#include "voxplore/core/error.hpp"

using namespace voxplore;

namespace {
constexpr double kPi = 3.14159265358979323846;
}

TEST(Camera, FlyboPresetFollowsEquation31) {
  const PinholeCamera cam(CameraConfig::flybo());
  EXPECT_EQ(cam.width(), 600);
  EXPECT_EQ(cam.height(), 450);  // 600 · tan(36.87°) / tan(45°)
  EXPECT_NEAR(cam.focalPx(), 300.0, 1e-9);  // 600 / (2 tan 45°)
  EXPECT_DOUBLE_EQ(cam.cxPx(), 300.0);
  EXPECT_DOUBLE_EQ(cam.cyPx(), 225.0);
  EXPECT_DOUBLE_EQ(cam.dMax(), 5.0);
}

TEST(Camera, WidePresetFollowsEquation31) {
  const PinholeCamera cam(CameraConfig::flyboWide());
  const double rows = 600.0 * std::tan(99.3 * kPi / 360.0) / std::tan(115.0 * kPi / 360.0);
  EXPECT_EQ(cam.height(), static_cast<int>(std::lround(rows)));
  EXPECT_EQ(cam.height(), 450);
  EXPECT_NEAR(cam.focalPx(), 300.0 / std::tan(57.5 * kPi / 180.0), 1e-9);
  EXPECT_DOUBLE_EQ(cam.dMax(), 7.0);
}

TEST(Camera, ProjectionInvertsBackProjection) {
  const PinholeCamera cam(CameraConfig::flybo());
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> U(0.0, 599.0), V(0.0, 449.0), D(0.05, 5.0);
  for (int n = 0; n < 2000; ++n) {
    const double u = U(rng), v = V(rng), d = D(rng);
    const Vec3 p_C = cam.backProject(u, v, d);
    EXPECT_DOUBLE_EQ(p_C.z(), d);  // eq. 3.2: z = d
    double u2, v2;
    ASSERT_TRUE(cam.project(p_C, &u2, &v2));
    EXPECT_NEAR(u2, u, 1e-9);
    EXPECT_NEAR(v2, v, 1e-9);
    // and back again
    const Vec3 q_C = cam.backProject(u2, v2, p_C.z());
    EXPECT_NEAR((q_C - p_C).norm(), 0.0, 1e-12);
  }
}

TEST(Camera, BackProjectionFollowsEquation32) {
  const PinholeCamera cam(CameraConfig::flybo());
  const Vec3 p = cam.backProject(450.0, 75.0, 2.0);
  EXPECT_DOUBLE_EQ(p.x(), (450.0 - 300.0) * 2.0 / 300.0);
  EXPECT_DOUBLE_EQ(p.y(), (75.0 - 225.0) * 2.0 / 300.0);
  EXPECT_DOUBLE_EQ(p.z(), 2.0);
}

TEST(Camera, PixelOfRejectsPointsBehindOrOutside) {
  const PinholeCamera cam(CameraConfig::flybo());
  int u = -1, v = -1;
  EXPECT_FALSE(cam.pixelOf(Vec3(0, 0, -1), &u, &v));
  EXPECT_FALSE(cam.pixelOf(Vec3(0, 0, 0), &u, &v));
  EXPECT_FALSE(cam.pixelOf(Vec3(2.0, 0, 1.0), &u, &v));  // 63° off axis, beyond 45°
  ASSERT_TRUE(cam.pixelOf(Vec3(0, 0, 1.0), &u, &v));
  EXPECT_EQ(u, 300);
  EXPECT_EQ(v, 225);
  ASSERT_TRUE(cam.pixelOf(cam.backProject(599.0, 0.0, 3.0), &u, &v));
  EXPECT_EQ(u, 599);
  EXPECT_EQ(v, 0);
}

TEST(Camera, InvalidSettingsAreRefusedWithTheirName) {
  auto expect_error = [](CameraConfig c, const std::string& field) {
    try {
      PinholeCamera cam(c);
      ADD_FAILURE() << "accepted invalid " << field;
    } catch (const InvalidArgument& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
  };
  CameraConfig c = CameraConfig::flybo();
  c.width_px = 0;
  expect_error(c, "width_px");
  c = CameraConfig::flybo();
  c.fov_h_rad = kPi;
  expect_error(c, "fov_h_rad");
  c = CameraConfig::flybo();
  c.fov_v_rad = std::nan("");
  expect_error(c, "fov_v_rad");
  c = CameraConfig::flybo();
  c.d_max_m = -1.0;
  expect_error(c, "d_max_m");
}
