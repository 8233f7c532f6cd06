#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "real_cameras.hpp"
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
  EXPECT_NEAR(cam.fx(), 300.0, 1e-9);  // 600 / (2 tan 45°)
  // Bit for bit the arithmetic of eq. 3.1 (what every FLYBO run was computed with).
  const double r_v = 600.0 / (std::tan(0.5 * 90.0 * kPi / 180.0) / std::tan(0.5 * 73.74 * kPi / 180.0));
  EXPECT_EQ(cam.fx(), r_v / (2.0 * std::tan(0.5 * 73.74 * kPi / 180.0)));
  EXPECT_EQ(cam.fy(), cam.fx());
  EXPECT_DOUBLE_EQ(cam.cx(), 300.0);
  EXPECT_DOUBLE_EQ(cam.cy(), 225.0);
  EXPECT_DOUBLE_EQ(cam.dMax(), 5.0);
  EXPECT_EQ(cam.dMin(), 0.0);
  EXPECT_FALSE(cam.distorted());
  // The field of view the preset was made from, as given (the view gain uses it).
  EXPECT_EQ(cam.config().fovHorizontalRad(), 90.0 * kPi / 180.0);
  EXPECT_EQ(cam.config().fovVerticalRad(), 73.74 * kPi / 180.0);
  EXPECT_TRUE(cam.config().isFieldOfViewPreset());
  // The default mount: looking along x_B from the centre of mass.
  EXPECT_TRUE(cam.T_BC().linear().isApprox(R_BC_optical(), 0.0));
  EXPECT_EQ(cam.T_BC().translation(), Vec3::Zero());
  // A default-constructed configuration is the FLYBO camera.
  const CameraConfig d;
  EXPECT_EQ(d.width_px, 600);
  EXPECT_EQ(d.height_px, 450);
  EXPECT_EQ(d.fx_px, cam.fx());
  EXPECT_TRUE(d.isFieldOfViewPreset());
}

TEST(Camera, WidePresetFollowsEquation31) {
  const PinholeCamera cam(CameraConfig::flyboWide());
  const double rows = 600.0 * std::tan(99.3 * kPi / 360.0) / std::tan(115.0 * kPi / 360.0);
  EXPECT_EQ(cam.height(), static_cast<int>(std::lround(rows)));
  EXPECT_EQ(cam.height(), 450);
  EXPECT_NEAR(cam.fx(), 300.0 / std::tan(57.5 * kPi / 180.0), 1e-9);
  EXPECT_EQ(cam.config().fovVerticalRad(), 99.3 * kPi / 180.0);  // nominal, not from the rounded rows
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
  auto expect_error = [](const auto& make, const std::string& field) {
    try {
      const CameraConfig c = make();
      PinholeCamera cam(c);
      ADD_FAILURE() << "accepted invalid " << field;
    } catch (const InvalidArgument& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
  };
  const auto with = [](auto edit) {
    return [edit] {
      CameraConfig c = CameraConfig::flybo();
      edit(c);
      return c;
    };
  };
  expect_error(with([](CameraConfig& c) { c.width_px = 0; }), "camera.width_px = 0");
  expect_error(with([](CameraConfig& c) { c.height_px = 20000; }), "camera.height_px = 20000");
  expect_error(with([](CameraConfig& c) { c.width_px = c.height_px = 8192; }), "16777216 pixels");
  expect_error(with([](CameraConfig& c) { c.fx_px = std::nan(""); }), "camera.fx_px = nan");
  expect_error(with([](CameraConfig& c) { c.fy_px = -1.0; }), "camera.fy_px = -1");
  expect_error(with([](CameraConfig& c) { c.cx_px = 700.0; }), "camera.cx_px = 700");
  expect_error(with([](CameraConfig& c) { c.cy_px = -3.0; }), "camera.cy_px = -3");
  expect_error(with([](CameraConfig& c) { c.d_max_m = -1.0; }), "camera.d_max_m = -1");
  expect_error(with([](CameraConfig& c) { c.d_min_m = 6.0; }), "camera.d_min_m = 6");
  expect_error(with([](CameraConfig& c) { c.distortion.k2 = std::nan(""); }), "camera.distortion.k2 = nan");
  expect_error(with([](CameraConfig& c) { c.T_BC.linear() *= 1.1; }), "camera.T_BC is not a rigid transform");
  expect_error(with([](CameraConfig& c) { c.T_BC.translation() = Vec3(100, 0, 0); }), "camera.T_BC translation");
  // A strong barrel term turns the lens model back inside the image: refused, not wrapped.
  expect_error(with([](CameraConfig& c) { c.distortion.k1 = -2.0; }), "cannot be inverted");
  expect_error([] { return CameraConfig::fromFieldOfView(600, kPi, 1.0, 5.0); }, "camera.fov_h_rad");
  expect_error([] { return CameraConfig::fromFieldOfView(600, 1.0, std::nan(""), 5.0); }, "camera.fov_v_rad");
  expect_error([] { return CameraConfig::fromFieldOfView(1, 1.0, 1.0, 5.0); }, "camera.width_px");
}

namespace {

// The D455-like stream with a mount 10 cm forward of the centre of mass.
CameraConfig realSenseLike() {
  CameraConfig c = voxplore::testing::realSenseLike();
  c.T_BC.translation() = Vec3(0.1, 0.0, 0.02);
  return c;
}

}  // namespace

TEST(Camera, FullIntrinsicsRoundTripWithUnequalFocalLengthsAndAnOffCentrePrincipalPoint) {
  const PinholeCamera cam(realSenseLike());
  EXPECT_FALSE(cam.config().isFieldOfViewPreset());
  EXPECT_FALSE(cam.distorted());
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> U(-0.5, 639.5), V(-0.5, 479.5), D(0.4, 6.0);
  for (int n = 0; n < 2000; ++n) {
    const double u = U(rng), v = V(rng), d = D(rng);
    const Vec3 p_C = cam.backProject(u, v, d);
    EXPECT_EQ(p_C.z(), d);
    EXPECT_NEAR(p_C.x(), (u - 321.4) * d / 390.7, 1e-12);
    EXPECT_NEAR(p_C.y(), (v - 236.8) * d / 389.1, 1e-12);
    double u2, v2;
    ASSERT_TRUE(cam.project(p_C, &u2, &v2));
    EXPECT_NEAR(u2, u, 1e-9);
    EXPECT_NEAR(v2, v, 1e-9);
  }
  // The principal point projects to itself, the optical axis through it.
  double u, v;
  ASSERT_TRUE(cam.project(Vec3(0, 0, 2), &u, &v));
  EXPECT_DOUBLE_EQ(u, 321.4);
  EXPECT_DOUBLE_EQ(v, 236.8);
  // Field of view from the outer pixel edges: atan(321.9/390.7) + atan(318.1/390.7).
  EXPECT_NEAR(cam.config().fovHorizontalRad(), std::atan(321.9 / 390.7) + std::atan(318.1 / 390.7), 1e-12);
  EXPECT_NEAR(cam.config().fovVerticalRad(), std::atan(237.3 / 389.1) + std::atan(242.7 / 389.1), 1e-12);
  EXPECT_NEAR(cam.rayXMin(), -321.9 / 390.7, 1e-15);
  EXPECT_NEAR(cam.rayYMax(), 242.7 / 389.1, 1e-15);
}

TEST(Camera, BrownConradyDistortionRoundTripsThroughTheRayTable) {
  CameraConfig c = realSenseLike();
  c.distortion = voxplore::testing::kinectLikeLens();
  const PinholeCamera cam(c);
  ASSERT_TRUE(cam.distorted());
  ASSERT_EQ(cam.rayTable().size(), 2u * 640 * 480);
  // Every pixel's ray, through the forward model, lands back on the pixel.
  double worst = 0.0;
  for (int v = 0; v < 480; ++v)
    for (int u = 0; u < 640; ++u) {
      const Vec2 x_n = cam.pixelRay(u, v);
      double uu, vv;
      ASSERT_TRUE(cam.project(Vec3(x_n.x(), x_n.y(), 1.0), &uu, &vv));
      worst = std::max({worst, std::abs(uu - u), std::abs(vv - v)});
      // and the closed form of the forward model
      const Vec2 x_d = c.distortion.distort(x_n);
      EXPECT_NEAR(c.fx_px * x_d.x() + c.cx_px, u, 1e-6);
    }
  EXPECT_LT(worst, 1e-8);
  // Points in the camera frame: project, then back-project at the same depth.
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> X(-0.7, 0.7), Y(-0.55, 0.55), Z(0.5, 6.0);
  int inside = 0;
  for (int n = 0; n < 3000; ++n) {
    const Vec3 p_C(X(rng) * 3.0, Y(rng) * 3.0, 3.0);
    double u, v;
    ASSERT_TRUE(cam.project(p_C, &u, &v));
    if (u < -0.5 || u > 639.5 || v < -0.5 || v > 479.5) continue;
    ++inside;
    EXPECT_NEAR((cam.backProject(u, v, p_C.z()) - p_C).norm(), 0.0, 1e-9);
  }
  EXPECT_GT(inside, 2000);
  // Barrel distortion: the image sees wider than the undistorted pinhole with the same fx.
  const PinholeCamera undistorted(realSenseLike());
  EXPECT_GT(cam.config().fovHorizontalRad(), undistorted.config().fovHorizontalRad() + 0.05);
  EXPECT_LT(cam.rayXMin(), undistorted.rayXMin());
  // The pixel centre of a ray: pixelOf agrees with the table.
  int pu, pv;
  ASSERT_TRUE(cam.pixelOf(Vec3(cam.pixelRay(17, 401).x() * 2.0, cam.pixelRay(17, 401).y() * 2.0, 2.0), &pu, &pv));
  EXPECT_EQ(pu, 17);
  EXPECT_EQ(pv, 401);
}
