// View gain (thesis eq. 2.3–2.4) on maps with known unknown regions.
#include <gtest/gtest.h>

#include <cmath>

#include "voxplore/core/error.hpp"
#include "voxplore/planning/view_gain.hpp"

using namespace voxplore;

namespace {
constexpr double kPi = 3.14159265358979323846;

// 12 × 12 × 8 m map at 0.05 m, all free except an unknown spherical shell sector around
// `c`: 3 m ≤ r ≤ 4.8 m, azimuth in [20°, 100°], elevation within ±30°.
OccupancyMap shellSectorMap(const Vec3& c, bool wall) {
  MapConfig cfg;
  cfg.box_min_W = Vec3(-6, -6, -4);
  cfg.box_max_W = Vec3(6, 6, 4);
  cfg.resolution_m = 0.05;
  OccupancyMap m(cfg);
  for (int z = 0; z < m.dims().z(); ++z)
    for (int y = 0; y < m.dims().y(); ++y)
      for (int x = 0; x < m.dims().x(); ++x) {
        const Index3 i(x, y, z);
        const Vec3 d = m.voxelCenter_W(i) - c;
        const double r = d.norm();
        const double az = std::atan2(d.y(), d.x()), el = std::asin(d.z() / std::max(r, 1e-9));
        const bool unknown = r >= 3.0 && r <= 4.8 && az >= kPi / 9 && az <= 5 * kPi / 9 && std::abs(el) <= kPi / 6;
        // A wall at 1 m in the middle of the sector's directions (azimuth 50°..70°), taller
        // than the camera's vertical field of view.
        const bool is_wall = wall && r >= 1.0 && r <= 1.1 && az >= 5 * kPi / 18 && az <= 7 * kPi / 18 && std::abs(el) <= 2 * kPi / 9;
        m.setState(i, is_wall ? VoxelState::kOccupied : unknown ? VoxelState::kUnknown : VoxelState::kFree);
      }
  m.commitUpdate();
  return m;
}
}  // namespace

TEST(ViewGain, ShellSectorVolumeAndYaw) {
  const Vec3 c(0.02, -0.03, 0.01);
  const OccupancyMap m = shellSectorMap(c, false);
  const ViewGainConfig cfg;  // 1° steps, 90° × 73.74°, 5 m
  const ViewGain g = computeViewGain(m, c, cfg);
  // ∫ r² dr dΩ = (4.8³ − 3³)/3 · (4π/9) · 2 sin 30°. (Rays grazing the sector's angular
  // border see a broken first unknown run: that is the discretisation error of eq. 2.3.)
  const double analytic = (4.8 * 4.8 * 4.8 - 27.0) / 3.0 * (4.0 * kPi / 9.0) * 2.0 * std::sin(kPi / 6);
  std::printf("shell sector: U = %.3f m3, analytic %.3f m3 (%.2f %%), best yaw %.1f deg\n", g.gain_m3, analytic,
              100.0 * (g.gain_m3 / analytic - 1.0), g.best_yaw_rad * 180.0 / kPi);
  EXPECT_NEAR(g.gain_m3, analytic, 0.05 * analytic);
  // Any 90° window holding the whole 20°..100° sector is optimal: its centre lies in 55°..65°.
  EXPECT_GE(g.best_yaw_rad, 55 * kPi / 180 - 0.02);
  EXPECT_LE(g.best_yaw_rad, 65 * kPi / 180 + 0.02);
  // Columns outside the sector see nothing.
  EXPECT_EQ(g.column_m3[200], 0.0);
  EXPECT_GT(g.column_m3[60], 0.0);
}

TEST(ViewGain, OccupiedWallInFrontHidesTheUnknown) {
  const Vec3 c(0.02, -0.03, 0.01);
  const OccupancyMap m = shellSectorMap(c, true);
  const ViewGain g = computeViewGain(m, c, ViewGainConfig{});
  for (int az = 52; az <= 68; ++az) EXPECT_EQ(g.column_m3[az], 0.0) << az;  // behind the wall: 0
  EXPECT_GT(g.column_m3[35], 0.0);                                           // beside it: seen
  const ViewGain open = computeViewGain(shellSectorMap(c, false), c, ViewGainConfig{});
  EXPECT_LT(g.gain_m3, 0.8 * open.gain_m3);
}

TEST(ViewGain, FullyKnownMapHasNoGainAndBadInputIsRefused) {
  MapConfig cfg;
  cfg.box_min_W = Vec3(-2, -2, -1);
  cfg.box_max_W = Vec3(2, 2, 1);
  OccupancyMap m(cfg);
  for (std::size_t i = 0; i < m.numVoxels(); ++i) m.setState(m.indexOf(i), VoxelState::kFree);
  m.commitUpdate();
  EXPECT_EQ(computeViewGain(m, Vec3::Zero(), ViewGainConfig{}).gain_m3, 0.0);
  EXPECT_THROW(computeViewGain(m, Vec3(std::nan(""), 0, 0), ViewGainConfig{}), InvalidArgument);
  ViewGainConfig bad;
  bad.d_max_m = -1;
  EXPECT_THROW(computeViewGain(m, Vec3::Zero(), bad), InvalidArgument);
}
