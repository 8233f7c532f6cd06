#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "voxplore/core/error.hpp"
#include "voxplore/core/pose.hpp"

using namespace voxplore;

TEST(Pose, RigidTransformsAreAccepted) {
  EXPECT_EQ(rigidTransformError(Transform::Identity()), "");
  EXPECT_EQ(rigidTransformError(bodyPose(Vec3(1, 2, 3), 0.3, -0.2, 0.1)), "");
  EXPECT_NO_THROW(requireRigidTransform(cameraPose(Vec3(0, 0, 1), 2.0, 0.5), "T"));
}

TEST(Pose, NanScaledAndReflectedTransformsAreRefused) {
  Transform T = Transform::Identity();
  T.translation().x() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_NE(rigidTransformError(T).find("NaN"), std::string::npos);
  EXPECT_THROW(requireRigidTransform(T, "T_WC"), InvalidArgument);

  Transform S = Transform::Identity();
  S.linear() *= 1.01;
  EXPECT_NE(rigidTransformError(S).find("orthonormal"), std::string::npos);

  Transform M = Transform::Identity();
  M.linear()(2, 2) = -1.0;
  EXPECT_NE(rigidTransformError(M).find("reflection"), std::string::npos);

  try {
    requireRigidTransform(S, "camera pose T_WC");
    FAIL();
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("camera pose T_WC"), std::string::npos);
  }
}

TEST(Pose, OpticalFrameLooksAlongBodyX) {
  const Mat3 R = R_BC_optical();
  EXPECT_NEAR(R.determinant(), 1.0, 1e-12);
  EXPECT_TRUE((R * Vec3::UnitZ()).isApprox(Vec3::UnitX()));   // optical axis = forward
  EXPECT_TRUE((R * Vec3::UnitX()).isApprox(-Vec3::UnitY()));  // image right = body right
  EXPECT_TRUE((R * Vec3::UnitY()).isApprox(-Vec3::UnitZ()));  // image down = body down
}

TEST(Pose, CameraPoseYawAndElevation) {
  const double kHalfPi = 1.5707963267948966;
  const Transform T = cameraPose(Vec3(1, 2, 3), kHalfPi, 0.0);
  EXPECT_TRUE((T.linear() * Vec3::UnitZ()).isApprox(Vec3::UnitY(), 1e-12));  // looks along +y_W
  EXPECT_TRUE(T.translation().isApprox(Vec3(1, 2, 3)));
  const Transform Up = cameraPose(Vec3::Zero(), 0.0, 0.5);
  const Vec3 axis = Up.linear() * Vec3::UnitZ();
  EXPECT_NEAR(axis.z(), std::sin(0.5), 1e-12);  // positive elevation looks up
  EXPECT_NEAR(axis.x(), std::cos(0.5), 1e-12);
  EXPECT_NEAR((Up.linear() * Vec3::UnitX()).z(), 0.0, 1e-12);  // image rows stay horizontal
}
