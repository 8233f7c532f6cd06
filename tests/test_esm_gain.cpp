// The ESM gains (EsmGain) on hand-built maps: the volumetric gain of a section equals a
// brute-force count over the same rays (every voxel box intersected by a ray, ordered along
// it, up to the first occupied one), occluded unknown space counts nothing, a view's yaw is the
// centre of its best window, and the reconstruction gain prefers a poorly observed surface.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <set>
#include <vector>

#include "hand_built_maps.hpp"
#include "voxplore/core/camera.hpp"
#include "voxplore/core/error.hpp"
#include "voxplore/core/math.hpp"
#include "voxplore/planning/esm_gain.hpp"

namespace voxplore {
namespace {

using testing::fillBox;

/// Ray-box slab test against a closed voxel box: the entry parameter in [0, t_end], or none.
bool slab(const Vec3& o, const Vec3& d, const Vec3& lo, const Vec3& hi, double t_end, double* t_in) {
  double t0 = 0.0, t1 = t_end;
  for (int a = 0; a < 3; ++a) {
    if (std::abs(d[a]) < 1e-15) {
      if (o[a] < lo[a] || o[a] > hi[a]) return false;
      continue;
    }
    double ta = (lo[a] - o[a]) / d[a], tb = (hi[a] - o[a]) / d[a];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
    if (t0 > t1) return false;
  }
  *t_in = t0;
  return true;
}

/// The unknown voxels one section's rays pass, by brute force: per ray every voxel of the map
/// whose closed box it meets within the range, in order of entry, up to and excluding the
/// first occupied one.
std::set<std::size_t> bruteForceUnknown(const OccupancyMap& map, const Vec3& o_W, const std::vector<Vec3>& rays, double L) {
  std::set<std::size_t> out;
  const double r = map.resolution();
  for (const Vec3& d : rays) {
    std::vector<std::pair<double, std::size_t>> hit;
    for (int z = 0; z < map.dims().z(); ++z)
      for (int y = 0; y < map.dims().y(); ++y)
        for (int x = 0; x < map.dims().x(); ++x) {
          const Index3 v(x, y, z);
          const Vec3 lo = map.origin_W() + v.cast<double>() * r, hi = lo + Vec3::Constant(r);
          double t = 0.0;
          if (slab(o_W, d, lo, hi, L, &t)) {
            // Within the range of the voxel's centre, as the walk counts (voxel centre ≤ L + r/2).
            if ((map.voxelCenter_W(v) - o_W).norm() > L + 0.5 * r) continue;
            hit.emplace_back(t, map.linearIndex(v));
          }
        }
    std::sort(hit.begin(), hit.end());
    for (const auto& [t, l] : hit) {
      const VoxelState s = map.voxel(l).state;
      if (s == VoxelState::kOccupied) break;
      if (s == VoxelState::kUnknown) out.insert(l);
    }
  }
  return out;
}

/// A 6 × 6 × 3 m room at 0.2 m voxels: free around the vehicle, an unknown block, a wall in
/// front of a second unknown block.
OccupancyMap room() {
  OccupancyMap map(testing::boxMapConfig(Vec3(0, 0, 0), Vec3(6, 6, 3), 0.2));
  fillBox(map, Vec3(0, 0, 0), Vec3(6, 6, 3), VoxelState::kFree);
  fillBox(map, Vec3(4.5, 2.0, 0.6), Vec3(5.5, 4.0, 2.4), VoxelState::kUnknown);  // ahead (+x)
  fillBox(map, Vec3(1.0, 4.6, 0.0), Vec3(5.0, 4.7, 3.0), VoxelState::kOccupied);  // a wall at +y …
  fillBox(map, Vec3(1.0, 5.0, 0.0), Vec3(5.0, 6.0, 3.0), VoxelState::kUnknown);   // … hiding this
  map.commitUpdate();
  return map;
}

TEST(EsmGain, AVolumetricSectionCountsWhatABruteForceCountOfItsRaysFinds) {
  const OccupancyMap map = room();
  const CameraConfig camera = CameraConfig::fromFieldOfView(600, kPi / 2, 73.74 * kPi / 180, 3.0);
  EsmGainConfig c;
  c.kind = EsmGainKind::kVolumetric;
  c.downsampling = 1.0;  // a ray per voxel at the range: 8 × 20 rays per section
  EsmGain gain(c);
  std::size_t nonzero = 0, compared = 0, rays_cast = 0;
  for (const Vec3& p : {Vec3(3.05, 3.03, 1.47), Vec3(2.13, 1.91, 1.22), Vec3(3.71, 2.44, 1.83)})
    for (int s = 0; s < c.n_directions; ++s) {
      Vec3 o_B;
      const std::vector<Vec3> rays = gain.sectionRays(map, camera, s, &o_B);
      rays_cast += rays.size();
      std::vector<std::size_t> counted;
      const double g = gain.sectionGain(map, camera, p, s, &counted);
      const std::set<std::size_t> brute = bruteForceUnknown(map, p + o_B, rays, camera.d_max_m);
      EXPECT_EQ(std::set<std::size_t>(counted.begin(), counted.end()), brute) << "section " << s << " from " << p.transpose();
      EXPECT_EQ(g, static_cast<double>(brute.size()));
      nonzero += g > 0.0;
      ++compared;
    }
  std::printf("%zu sections compared (%zu rays), %zu of them see unknown voxels\n", compared, rays_cast, nonzero);
  EXPECT_GE(nonzero, 6u);
}

TEST(EsmGain, OccludedUnknownSpaceCountsNothingAndTheViewFacesTheBestWindow) {
  OccupancyMap map = room();
  const CameraConfig camera = CameraConfig::fromFieldOfView(600, kPi / 2, 73.74 * kPi / 180, 3.0);
  EsmGain gain;
  const Vec3 p(3.0, 3.0, 1.5);
  const EsmView v = gain.evaluate(map, camera, p);
  // Behind the wall at +y (sections around 90°): nothing; ahead at +x: the block.
  const int n = gain.config().n_directions;
  EXPECT_EQ(v.sections[static_cast<std::size_t>(n / 4)], 0.0);
  EXPECT_GT(v.sections[0], 0.0);
  EXPECT_NEAR(std::abs(wrapPi(v.yaw_rad)), 0.0, kTwoPi / n / 2 + 1e-9);  // facing +x, within half a section
  double best = 0.0;
  for (int i = 0; i < n; ++i) {
    double s = 0.0;
    for (int j = 0; j < gain.config().n_sections_fov; ++j) s += v.sections[static_cast<std::size_t>((i + j) % n)];
    best = std::max(best, s);
  }
  EXPECT_EQ(v.gain, best);
  // Without the wall the hidden block counts.
  fillBox(map, Vec3(1.0, 4.6, 0.0), Vec3(5.0, 4.7, 3.0), VoxelState::kFree);
  map.commitUpdate();
  EXPECT_GT(gain.evaluate(map, camera, p).sections[static_cast<std::size_t>(n / 4)], 0.0);
  // Nothing unknown in view: no gain, and the yaw is the hint.
  OccupancyMap known(testing::boxMapConfig(Vec3(0, 0, 0), Vec3(6, 6, 3), 0.2));
  fillBox(known, Vec3(0, 0, 0), Vec3(6, 6, 3), VoxelState::kFree);
  known.commitUpdate();
  const EsmView none = gain.evaluate(known, camera, p, 1.25);
  EXPECT_EQ(none.gain, 0.0);
  EXPECT_DOUBLE_EQ(none.yaw_rad, 1.25);
}

TEST(EsmGain, TheReconstructionGainPrefersAPoorlyObservedSurface) {
  OccupancyMap map(testing::boxMapConfig(Vec3(0, 0, 0), Vec3(8, 6, 3), 0.1));
  fillBox(map, Vec3(0, 0, 0), Vec3(8, 6, 3), VoxelState::kFree);
  // Two walls 2 m from the vehicle: at +x seen once (weight 1), at −x seen for long (the cap).
  for (int z = 0; z < map.dims().z(); ++z)
    for (int y = 0; y < map.dims().y(); ++y) {
      const Index3 a = map.voxelAt(Vec3(6.05, 0.05 + 0.1 * y, 0.05 + 0.1 * z));
      const Index3 b = map.voxelAt(Vec3(1.95, 0.05 + 0.1 * y, 0.05 + 0.1 * z));
      map.setState(a, VoxelState::kUnknown);
      map.fuse(map.linearIndex(a), 0.0f, 1);  // occupied, weight 1
      map.setState(b, VoxelState::kOccupied);  // weight at the cap
    }
  map.commitUpdate();
  ASSERT_EQ(map.voxel(map.linearIndex(map.voxelAt(Vec3(6.05, 3.05, 1.55)))).weight, 1);
  ASSERT_EQ(map.state(map.voxelAt(Vec3(6.05, 3.05, 1.55))), VoxelState::kOccupied);
  const CameraConfig camera = CameraConfig::flybo();
  EsmGainConfig c;
  c.kind = EsmGainKind::kReconstruction;
  EsmGain gain(c);
  const Vec3 p(4.0, 3.0, 1.5);
  const EsmView v = gain.evaluate(map, camera, p, 0.5);
  const int n = c.n_directions;
  EXPECT_GT(v.sections[0], 10.0 * v.sections[static_cast<std::size_t>(n / 2)]);
  EXPECT_NEAR(wrapPi(v.yaw_rad), 0.0, 1e-9);  // faces the poorly observed wall
  // An unknown voxel next to a surface counts as its frontier; other unknown space nothing (new_voxel_weight 0).
  OccupancyMap f(testing::boxMapConfig(Vec3(0, 0, 0), Vec3(8, 6, 3), 0.1));
  fillBox(f, Vec3(0, 0, 0), Vec3(8, 6, 3), VoxelState::kFree);
  fillBox(f, Vec3(6.0, 2.0, 1.0), Vec3(6.5, 4.0, 2.0), VoxelState::kUnknown);
  f.commitUpdate();
  EXPECT_EQ(gain.evaluate(f, camera, p).gain, 0.0);
  fillBox(f, Vec3(6.5, 2.0, 1.0), Vec3(6.6, 4.0, 2.0), VoxelState::kOccupied);
  f.commitUpdate();
  EXPECT_GT(gain.evaluate(f, camera, p).gain, 0.0);
}

TEST(EsmGain, SettingsOutOfRangeNameTheField) {
  EsmGainConfig c;
  c.n_sections_fov = 20;
  try {
    EsmGain g(c);
    FAIL() << "accepted";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("n_sections_fov"), std::string::npos) << e.what();
  }
  c = EsmGainConfig{};
  c.downsampling = 0.0;
  EXPECT_THROW(EsmGain{c}, InvalidArgument);
}

}  // namespace
}  // namespace voxplore
