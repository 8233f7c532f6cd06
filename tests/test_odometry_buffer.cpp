// Time matching of depth frames to odometry (OdometryBuffer): interpolation between the
// samples around a stamp, the bounded skew, reordered, duplicate, late and missing samples,
// and the bounds of the window.
#include <gtest/gtest.h>

#include <cmath>

#include "voxplore/core/error.hpp"
#include "voxplore/core/odometry_buffer.hpp"

using namespace voxplore;

namespace {
constexpr TimeNs kMs = 1000000;

/// A body moving along x at 1 m/s and turning at 1 rad/s about z.
Transform motion(TimeNs t) {
  const double s = secondsBetween(0, t);
  return bodyPose(Vec3(s, 0.5, 1.0), s);
}
}  // namespace

TEST(OdometryBuffer, InterpolatesBetweenTheSamplesAroundAStamp) {
  OdometryBuffer b;
  for (TimeNs t = 0; t <= 100 * kMs; t += 10 * kMs) b.add(t, motion(t));
  Transform T;
  ASSERT_EQ(b.poseAt(34 * kMs, &T), PoseMatch::kInterpolated);
  EXPECT_NEAR((T.translation() - Vec3(0.034, 0.5, 1.0)).norm(), 0.0, 1e-12);
  // Slerp of a turn about z at a constant rate is exact.
  EXPECT_NEAR((T.linear() - motion(34 * kMs).linear()).norm(), 0.0, 1e-12);
  ASSERT_EQ(b.poseAt(40 * kMs, &T), PoseMatch::kInterpolated);  // on a sample: that sample
  EXPECT_TRUE(T.isApprox(motion(40 * kMs), 0.0));
}

TEST(OdometryBuffer, ReorderedSamplesGoWhereTheirStampsSay) {
  OdometryBuffer b;
  const TimeNs order[] = {0, 20, 10, 40, 30, 50};
  for (TimeNs t : order) b.add(t * kMs, motion(t * kMs));
  EXPECT_EQ(b.reordered(), 2u);
  EXPECT_EQ(b.size(), 6u);
  Transform T;
  ASSERT_EQ(b.poseAt(15 * kMs, &T), PoseMatch::kInterpolated);
  EXPECT_NEAR(T.translation().x(), 0.015, 1e-12);
  ASSERT_EQ(b.poseAt(35 * kMs, &T), PoseMatch::kInterpolated);
  EXPECT_NEAR(T.translation().x(), 0.035, 1e-12);
  b.add(30 * kMs, motion(0));  // the same stamp again: kept once, the first one
  EXPECT_EQ(b.duplicates(), 1u);
  ASSERT_EQ(b.poseAt(30 * kMs, &T), PoseMatch::kInterpolated);
  EXPECT_NEAR(T.translation().x(), 0.030, 1e-12);
}

TEST(OdometryBuffer, SkewedStampsTakeTheNearestSampleOnlyWithinTheBound) {
  OdometryBufferConfig c;
  c.max_skew_s = 0.01;
  OdometryBuffer b(c);
  for (TimeNs t = 0; t <= 100 * kMs; t += 10 * kMs) b.add(t, motion(t));
  Transform T;
  // A depth stamp 8 ms after the newest odometry (the depth arrived first): the newest.
  ASSERT_EQ(b.poseAt(108 * kMs, &T), PoseMatch::kNearest);
  EXPECT_TRUE(T.isApprox(motion(100 * kMs), 0.0));
  // 12 ms after: not yet; the caller waits for the next odometry or drops the frame.
  EXPECT_EQ(b.poseAt(112 * kMs, &T), PoseMatch::kNotYet);
  b.add(110 * kMs, motion(110 * kMs));
  b.add(120 * kMs, motion(120 * kMs));
  ASSERT_EQ(b.poseAt(112 * kMs, &T), PoseMatch::kInterpolated);
  EXPECT_NEAR(T.translation().x(), 0.112, 1e-12);
  // Before the oldest sample: within the skew the oldest, beyond it too old.
  EXPECT_EQ(b.poseAt(-5 * kMs, &T), PoseMatch::kNearest);
  EXPECT_EQ(b.poseAt(-15 * kMs, &T), PoseMatch::kTooOld);
}

TEST(OdometryBuffer, MissingOdometryLeavesAGapThatIsNotInterpolated) {
  OdometryBuffer b;
  for (TimeNs t = 0; t <= 100 * kMs; t += 10 * kMs) b.add(t, motion(t));
  for (TimeNs t = 300 * kMs; t <= 400 * kMs; t += 10 * kMs) b.add(t, motion(t));  // 200 ms lost
  Transform T;
  EXPECT_EQ(b.poseAt(200 * kMs, &T), PoseMatch::kGap);
  EXPECT_EQ(b.poseAt(105 * kMs, &T), PoseMatch::kNearest);  // 5 ms from a sample
  EXPECT_EQ(b.poseAt(295 * kMs, &T), PoseMatch::kNearest);
  EXPECT_EQ(b.poseAt(305 * kMs, &T), PoseMatch::kInterpolated);
  OdometryBuffer empty;
  EXPECT_EQ(empty.poseAt(0, &T), PoseMatch::kEmpty);
  EXPECT_STREQ(poseMatchName(PoseMatch::kGap), "gap");
}

TEST(OdometryBuffer, TheWindowAndTheCapacityBoundWhatIsKept) {
  OdometryBufferConfig c;
  c.window_s = 1.0;
  c.capacity = 50;
  OdometryBuffer b(c);
  for (TimeNs t = 0; t <= 2000 * kMs; t += 10 * kMs) b.add(t, motion(t));
  EXPECT_EQ(b.size(), 50u);  // the capacity binds before the window (101 samples)
  EXPECT_EQ(b.newest(), 2000 * kMs);
  EXPECT_EQ(b.oldest(), 1510 * kMs);
  b.add(900 * kMs, motion(0));  // older than the window: late
  EXPECT_EQ(b.late(), 1u);
  EXPECT_EQ(b.size(), 50u);
  c.capacity = 1000;
  OdometryBuffer w(c);
  for (TimeNs t = 0; t <= 2000 * kMs; t += 10 * kMs) w.add(t, motion(t));
  EXPECT_EQ(w.oldest(), 1000 * kMs);  // the window binds
  EXPECT_EQ(w.size(), 101u);
}

TEST(OdometryBuffer, BadSettingsAreRefusedByName) {
  OdometryBufferConfig c;
  c.max_gap_s = 0;
  try {
    OdometryBuffer b(c);
    FAIL() << "accepted";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("max_gap_s"), std::string::npos) << e.what();
  }
  c = OdometryBufferConfig{};
  c.capacity = 1;
  EXPECT_THROW(OdometryBuffer{c}, InvalidArgument);
}
