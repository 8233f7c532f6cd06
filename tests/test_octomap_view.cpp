// The OctoMap view of NBVP and AEP: a depth frame maps the wall it sees (occupied), the air
// in front (free) and nothing behind; the mapping-thread model drops the frames that arrive
// while the previous update runs, counts them, and replays exactly in deterministic mode;
// frames arriving while a planner reads the map are dropped; hand-built maps answer the ray
// and box queries the planners ask.
#include <gtest/gtest.h>

#include <future>
#include <limits>
#include <thread>

#include "voxplore/core/camera.hpp"
#include "voxplore/core/error.hpp"
#include "voxplore/planning/octomap_view.hpp"

namespace voxplore {
namespace {

/// The FLYBO camera at the origin looking along +x (body = world), seeing a wall at x = depth.
struct WallFrame {
  CameraConfig config = CameraConfig::flybo();
  PinholeCamera camera{config};
  DepthImage depth;
  Transform T_WC = Transform::Identity();
  explicit WallFrame(float depth_m) : depth(config.width_px, config.height_px, depth_m) { T_WC.linear() = R_BC_optical(); }
};

TEST(OctomapView, AFrameMapsTheWallItSeesTheAirInFrontAndNothingBehind) {
  OctomapViewConfig c;
  c.resolution_m = 0.2;
  c.mapping_thread = false;
  OctomapView view(c);
  const WallFrame f(3.1f);
  ASSERT_TRUE(view.offer(f.depth, f.camera, f.T_WC, 0.0, true));
  ASSERT_TRUE(view.offer(f.depth, f.camera, f.T_WC, 0.05, true));  // two hits: above the 0.7 threshold
  EXPECT_EQ(view.cell(Vec3(3.1, 0.1, 0.1)), OctoCell::kOccupied);
  EXPECT_EQ(view.cell(Vec3(3.1, -1.5, 1.1)), OctoCell::kOccupied);
  EXPECT_EQ(view.cell(Vec3(1.5, 0.1, 0.1)), OctoCell::kFree);
  EXPECT_EQ(view.cell(Vec3(2.5, 1.3, -0.9)), OctoCell::kFree);
  EXPECT_EQ(view.cell(Vec3(3.9, 0.1, 0.1)), OctoCell::kUnknown);
  EXPECT_EQ(view.cell(Vec3(-1.0, 0.1, 0.1)), OctoCell::kUnknown);  // behind the camera
  EXPECT_EQ(view.stats().taken, 2u);
  EXPECT_EQ(view.stats().points, 2u * static_cast<std::size_t>(f.config.width_px * f.config.height_px));

  // No-return pixels (0, NaN, at or beyond d_max) insert nothing.
  OctomapView empty(c);
  WallFrame none(0.0f);
  none.depth.at(10, 10) = std::numeric_limits<float>::quiet_NaN();
  none.depth.at(20, 10) = static_cast<float>(none.config.d_max_m);
  ASSERT_TRUE(empty.offer(none.depth, none.camera, none.T_WC, 0.0, true));
  EXPECT_EQ(empty.stats().points, 0u);
  EXPECT_EQ(empty.cell(Vec3(1.5, 0.1, 0.1)), OctoCell::kUnknown);
}

TEST(OctomapView, TheMappingThreadDropsTheFramesThatArriveWhileItUpdatesAndReplaysExactly) {
  OctomapViewConfig c;
  c.pixel_stride = 3;                  // 200 × 150 points a frame
  c.modelled_cost_per_frame_s = 0.12;  // slower than the 20 Hz frames
  c.modelled_cost_per_point_s = 0.0;
  const WallFrame f(2.9f);
  auto feed = [&](OctomapView& view) {
    std::vector<bool> taken;
    for (int i = 0; i < 10; ++i) taken.push_back(view.offer(f.depth, f.camera, f.T_WC, 0.05 * i, true));
    return taken;
  };
  OctomapView a(c), b(c);
  const std::vector<bool> ta = feed(a), tb = feed(b);
  // Taken at 0, 0.15, 0.30, 0.45 s: each update ends 0.12 s after its frame.
  const std::vector<bool> want = {true, false, false, true, false, false, true, false, false, true};
  EXPECT_EQ(ta, want);
  EXPECT_EQ(tb, want);
  EXPECT_EQ(a.stats().offered, 10u);
  EXPECT_EQ(a.stats().taken, 4u);
  EXPECT_EQ(a.stats().dropped_busy, 6u);
  EXPECT_DOUBLE_EQ(a.stats().droppedShare(), 0.6);
  EXPECT_DOUBLE_EQ(a.stats().update_s, 4 * 0.12);
  EXPECT_EQ(a.version(), b.version());

  // The cost per point: 30 000 points at 10 µs make 0.3 s.
  c.modelled_cost_per_frame_s = 0.0;
  c.modelled_cost_per_point_s = 1e-5;
  OctomapView d(c);
  std::size_t n = 0;
  for (int i = 0; i < 12; ++i) n += d.offer(f.depth, f.camera, f.T_WC, 0.05 * i, true) ? 1 : 0;
  EXPECT_EQ(n, 2u);  // at 0 and 0.30 s (the first update ends at 0.30 s)

  // Without the thread model every frame is taken.
  c.mapping_thread = false;
  OctomapView e(c);
  EXPECT_EQ(feed(e), std::vector<bool>(10, true));
}

TEST(OctomapView, AFrameArrivingWhileAPlannerReadsTheMapIsDroppedAsBusy) {
  OctomapView view;
  const WallFrame f(2.0f);
  std::promise<void> locked, release;
  std::thread planner([&] {
    std::lock_guard<std::mutex> lk(view.mutex());
    locked.set_value();
    release.get_future().wait();
  });
  locked.get_future().wait();
  EXPECT_FALSE(view.offer(f.depth, f.camera, f.T_WC, 0.0, true));
  release.set_value();
  planner.join();
  EXPECT_EQ(view.stats().dropped_locked, 1u);
  EXPECT_TRUE(view.offer(f.depth, f.camera, f.T_WC, 1.0, true));
}

TEST(OctomapView, RaysAndBoxesOnAHandBuiltMap) {
  OctomapViewConfig c;
  c.resolution_m = 0.2;
  OctomapView view(c);
  for (double x = 0.1; x < 4.0; x += 0.2)
    for (double y = -1.9; y < 2.0; y += 0.2)
      for (double z = 0.1; z < 2.0; z += 0.2) view.setCell(Vec3(x, y, z), OctoCell::kFree);
  view.setCell(Vec3(2.1, 0.1, 1.1), OctoCell::kOccupied);
  EXPECT_EQ(view.lineStatus(Vec3(0.3, 0.1, 1.1), Vec3(3.5, 0.1, 1.1)), OctoCell::kOccupied);
  EXPECT_EQ(view.lineStatus(Vec3(0.3, 1.1, 1.1), Vec3(3.5, 1.1, 1.1)), OctoCell::kFree);
  EXPECT_EQ(view.lineStatus(Vec3(0.3, 1.1, 1.1), Vec3(4.5, 1.1, 1.1)), OctoCell::kUnknown);  // leaves the free block
  EXPECT_TRUE(view.occluded(Vec3(0.3, 0.1, 1.1), Vec3(3.5, 0.1, 1.1)));
  EXPECT_FALSE(view.occluded(Vec3(0.3, 0.1, 1.1), Vec3(2.1, 0.1, 1.1)));  // the target's own voxel does not hide it
  // A 0.6 m box swept along y = 0.75 keeps its rays (y = 0.45 … 1.05) off the occupied voxel
  // (y in [0, 0.2)): free; swept along y = 0.35 its edge ray (y = 0.05) runs through it.
  EXPECT_EQ(view.boxLineStatus(Vec3(0.5, 0.75, 1.15), Vec3(3.5, 0.75, 1.15), Vec3(0.6, 0.6, 0.6)), OctoCell::kFree);
  EXPECT_EQ(view.boxLineStatus(Vec3(0.5, 0.35, 1.15), Vec3(3.5, 0.35, 1.15), Vec3(0.6, 0.6, 0.6)), OctoCell::kOccupied);
  // Unknown voxels do not hide.
  view.setCell(Vec3(1.1, 1.1, 1.1), OctoCell::kUnknown);
  EXPECT_FALSE(view.occluded(Vec3(0.3, 1.1, 1.1), Vec3(3.5, 1.1, 1.1)));
  EXPECT_EQ(view.lineStatus(Vec3(0.3, 1.1, 1.1), Vec3(3.5, 1.1, 1.1)), OctoCell::kUnknown);
  std::size_t above = 0;
  view.forEachLeafAbove(Vec3(0, -2, 0), Vec3(4, 2, 2), 0.0f, [&](const Vec3& p, double size, float) {
    ++above;
    EXPECT_NEAR((p - Vec3(2.1, 0.1, 1.1)).norm(), 0.0, 1e-6);
    EXPECT_NEAR(size, 0.2, 1e-9);
  });
  EXPECT_EQ(above, 1u);
  // The vehicle's own box becomes free where unknown; the occupied voxel stays.
  view.setBoxFree(Vec3(2.1, 0.1, 1.1), Vec3(0.25, 0.25, 0.25));
  EXPECT_EQ(view.cell(Vec3(2.1, 0.1, 1.1)), OctoCell::kOccupied);
  // Every voxel the box [5.75, 6.25] × [-0.25, 0.25] × [0.75, 1.25] overlaps: x from the one
  // of [5.6, 5.8) to the one of [6.2, 6.4).
  view.setBoxFree(Vec3(6.0, 0.0, 1.0), Vec3(0.25, 0.25, 0.25));
  EXPECT_EQ(view.cell(Vec3(6.1, 0.1, 1.1)), OctoCell::kFree);
  EXPECT_EQ(view.cell(Vec3(5.7, -0.3, 0.7)), OctoCell::kFree);
  EXPECT_EQ(view.cell(Vec3(6.3, 0.3, 1.3)), OctoCell::kFree);
  EXPECT_EQ(view.cell(Vec3(6.5, 0.1, 1.1)), OctoCell::kUnknown);
  EXPECT_EQ(view.cell(Vec3(5.5, 0.1, 1.1)), OctoCell::kUnknown);
}

TEST(OctomapView, BadSettingsAreRefusedByName) {
  OctomapViewConfig c;
  c.resolution_m = 0.0;
  try {
    OctomapView v(c);
    FAIL() << "accepted";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("resolution_m"), std::string::npos) << e.what();
  }
  OctomapViewConfig d;
  EXPECT_THROW(d.parse("nbvp planner", "pixel_stride", "0"), InvalidArgument);
  EXPECT_THROW(d.parse("nbvp planner", "resolution_m", "fast"), InvalidArgument);
  EXPECT_FALSE(d.parse("nbvp planner", "colour", "red"));
  // A frame whose size is not the camera's is dropped, not read past its end.
  OctomapView v;
  const CameraConfig cam = CameraConfig::flybo();
  EXPECT_FALSE(v.offer(DepthImage(10, 10, 1.0f), PinholeCamera(cam), Transform::Identity(), 0.0, true));
  Transform bad = Transform::Identity();
  bad.translation().x() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(v.offer(DepthImage(cam.width_px, cam.height_px, 1.0f), PinholeCamera(cam), bad, 0.0, true));
  EXPECT_EQ(v.stats().taken, 0u);
}

}  // namespace
}  // namespace voxplore
