// Benchmark of DistanceField::computeFull (thesis §2.4.2) on partly explored building maps,
// r = 0.1 m, clip 1 m. Prints, in this order:
//   mvox_per_s_small: X      203x203x26 grid (one storey), median of 15 full recomputes
//   mvox_per_s_large: Y      160x165x130 grid (five storeys), median of 7
// then info lines: ms per recompute, a straightforward exact EDT on the large grid for
// reference, region-recompute timings, and "check: ok" when the field equals a brute-force
// search on a small random map and the straightforward EDT on the large map.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <random>
#include <vector>

#include "voxplore/core/distance_field.hpp"

using namespace voxplore;

namespace {

using Clock = std::chrono::steady_clock;

double secondsSince(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
}

MapConfig gridConfig(const Index3& n, double r) {
  MapConfig c;
  c.resolution_m = r;
  c.box_min_W = Vec3::Zero();
  c.box_max_W = n.cast<double>() * r;
  return c;
}

/// A partly explored building, deterministic from `seed`: storeys of 26 voxels (2.6 m) with
/// floor and ceiling slabs, rooms 3-6 m wide separated by 2-voxel walls with doors, some
/// furniture boxes. The drone has seen everything within 3.5 m of a few viewpoints on each
/// storey: seen solid voxels are occupied, seen empty ones free, the rest unknown.
OccupancyMap buildingMap(const Index3& n, std::uint32_t seed) {
  std::mt19937 rng(seed);
  auto uni = [&](int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(rng); };
  const std::size_t nx = n.x(), nxy = nx * n.y();
  std::vector<std::uint8_t> solid(nxy * n.z(), 0);
  auto at = [&](int x, int y, int z) -> std::uint8_t& { return solid[z * nxy + y * nx + x]; };
  auto fillBox = [&](Index3 a, Index3 b, std::uint8_t v) {
    a = a.cwiseMax(Index3::Zero());
    b = b.cwiseMin(n);
    for (int z = a.z(); z < b.z(); ++z)
      for (int y = a.y(); y < b.y(); ++y)
        for (int x = a.x(); x < b.x(); ++x) at(x, y, z) = v;
  };
  constexpr int kStorey = 26;
  std::vector<Index3> viewpoints;
  for (int z0 = 0; z0 < n.z(); z0 += kStorey) {
    const int z1 = std::min(z0 + kStorey, n.z());
    fillBox(Index3(0, 0, z0), Index3(n.x(), n.y(), z0 + 1), 1);    // floor
    fillBox(Index3(0, 0, z1 - 1), Index3(n.x(), n.y(), z1), 1);    // ceiling
    // Walls along x and y at random spacing, each segment between crossings with a door.
    std::vector<int> wx{0}, wy{0};
    while (wx.back() < n.x() - 35) wx.push_back(wx.back() + uni(30, 60));
    while (wy.back() < n.y() - 35) wy.push_back(wy.back() + uni(30, 60));
    wx.push_back(n.x() - 2);
    wy.push_back(n.y() - 2);
    for (const int x : wx) fillBox(Index3(x, 0, z0), Index3(x + 2, n.y(), z1), 1);
    for (const int y : wy) fillBox(Index3(0, y, z0), Index3(n.x(), y + 2, z1), 1);
    for (std::size_t i = 0; i + 1 < wx.size(); ++i)
      for (std::size_t j = 0; j + 1 < wy.size(); ++j) {
        const int x0 = wx[i] + 2, x1 = wx[i + 1], y0 = wy[j] + 2, y1 = wy[j + 1];
        // doors in the room's west and south walls
        if (i > 0 && y1 - y0 > 12) {
          const int d = uni(y0 + 1, y1 - 10);
          fillBox(Index3(wx[i], d, z0 + 1), Index3(wx[i] + 2, d + 9, std::min(z0 + 22, z1 - 1)), 0);
        }
        if (j > 0 && x1 - x0 > 12) {
          const int d = uni(x0 + 1, x1 - 10);
          fillBox(Index3(d, wy[j], z0 + 1), Index3(d + 9, wy[j] + 2, std::min(z0 + 22, z1 - 1)), 0);
        }
        for (int k = uni(0, 3); k > 0; --k) {  // furniture
          const int sx = uni(4, 15), sy = uni(4, 15), sz = uni(4, 10);
          if (x1 - x0 <= sx + 2 || y1 - y0 <= sy + 2) continue;
          const int fx = uni(x0 + 1, x1 - sx - 1), fy = uni(y0 + 1, y1 - sy - 1);
          fillBox(Index3(fx, fy, z0 + 1), Index3(fx + sx, fy + sy, z0 + 1 + sz), 1);
        }
        if (uni(0, 99) < 45)  // about half of the rooms have been visited
          viewpoints.push_back(Index3((x0 + x1) / 2, (y0 + y1) / 2, std::min(z0 + 14, z1 - 2)));
      }
  }
  constexpr int kSeen = 35;  // 3.5 m
  std::vector<std::uint8_t> seen(solid.size(), 0);
  for (const Index3& v : viewpoints)
    for (int z = std::max(0, v.z() - kSeen); z < std::min(n.z(), v.z() + kSeen); ++z)
      for (int y = std::max(0, v.y() - kSeen); y < std::min(n.y(), v.y() + kSeen); ++y)
        for (int x = std::max(0, v.x() - kSeen); x < std::min(n.x(), v.x() + kSeen); ++x) {
          const Index3 d = Index3(x, y, z) - v;
          if (d.squaredNorm() <= kSeen * kSeen && z / kStorey == v.z() / kStorey) seen[z * nxy + y * nx + x] = 1;
        }
  std::vector<Voxel> voxels(solid.size());
  for (std::size_t i = 0; i < voxels.size(); ++i) {
    if (!seen[i]) continue;  // unknown
    voxels[i].weight = 100;
    voxels[i].tsdf = solid[i] ? 0.0f : 1.0f;
  }
  OccupancyMap map(gridConfig(n, 0.1));
  map.assignVoxels(std::move(voxels));
  return map;
}

/// Random map: obstacle with probability `density`.
OccupancyMap randomMap(const Index3& n, double density, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Voxel> voxels(static_cast<std::size_t>(n.x()) * n.y() * n.z());
  for (Voxel& v : voxels) {
    const double a = u(rng);
    v.weight = a < 0.5 * density ? 0 : 100;
    v.tsdf = a < density ? 0.0f : 1.0f;
  }
  OccupancyMap map(gridConfig(n, 0.1));
  map.assignVoxels(std::move(voxels));
  return map;
}

/// Brute-force nearest obstacle in metres (min over all obstacles of the squared distance).
std::vector<float> bruteForce(const OccupancyMap& map, double clip) {
  std::vector<Index3> obstacles;
  for (std::size_t i = 0; i < map.numVoxels(); ++i)
    if (map.voxel(i).state != VoxelState::kFree) obstacles.push_back(map.indexOf(i));
  std::vector<float> out(map.numVoxels());
  for (std::size_t i = 0; i < map.numVoxels(); ++i) {
    const Index3 p = map.indexOf(i);
    std::int64_t best = std::numeric_limits<std::int64_t>::max();
    for (const Index3& o : obstacles) best = std::min<std::int64_t>(best, (p - o).squaredNorm());
    out[i] = best == std::numeric_limits<std::int64_t>::max()
                 ? static_cast<float>(clip)
                 : static_cast<float>(std::min(std::sqrt(static_cast<double>(best)) * map.resolution(), clip));
  }
  return out;
}

/// A straightforward exact EDT for reference: F&H 2012 as printed (doubles, +inf for free
/// voxels, no cap), each line copied out and back with its stride, then sqrt and clip.
void naiveEdt(const OccupancyMap& map, double clip, std::vector<float>& out) {
  const Index3 n = map.dims();
  const std::size_t N = map.numVoxels();
  const double kInf = 1e20;
  std::vector<double> g(N);
  for (std::size_t i = 0; i < N; ++i) g[i] = map.voxel(i).state != VoxelState::kFree ? 0.0 : kInf;
  const int len_max = std::max({n.x(), n.y(), n.z()});
  std::vector<double> f(len_max), d(len_max), z(len_max + 1);
  std::vector<int> v(len_max);
  auto dt = [&](int len) {
    int k = 0;
    v[0] = 0;
    z[0] = -kInf;
    z[1] = kInf;
    for (int q = 1; q < len; ++q) {
      double s = ((f[q] + double(q) * q) - (f[v[k]] + double(v[k]) * v[k])) / (2.0 * q - 2.0 * v[k]);
      while (s <= z[k]) {
        --k;
        s = ((f[q] + double(q) * q) - (f[v[k]] + double(v[k]) * v[k])) / (2.0 * q - 2.0 * v[k]);
      }
      ++k;
      v[k] = q;
      z[k] = s;
      z[k + 1] = kInf;
    }
    k = 0;
    for (int q = 0; q < len; ++q) {
      while (z[k + 1] < q) ++k;
      d[q] = double(q - v[k]) * (q - v[k]) + f[v[k]];
    }
  };
  const std::size_t stride[3] = {1, static_cast<std::size_t>(n.x()), static_cast<std::size_t>(n.x()) * n.y()};
  for (int axis = 0; axis < 3; ++axis) {
    const int a1 = (axis + 1) % 3, a2 = (axis + 2) % 3;
    for (int j = 0; j < n[a2]; ++j)
      for (int i = 0; i < n[a1]; ++i) {
        const std::size_t base = i * stride[a1] + j * stride[a2];
        for (int q = 0; q < n[axis]; ++q) f[q] = g[base + q * stride[axis]];
        dt(n[axis]);
        for (int q = 0; q < n[axis]; ++q) g[base + q * stride[axis]] = d[q];
      }
  }
  out.resize(N);
  const double r = map.resolution();
  for (std::size_t i = 0; i < N; ++i)
    out[i] = g[i] >= kInf ? static_cast<float>(clip) : static_cast<float>(std::min(std::sqrt(g[i]) * r, clip));
}

struct Timing {
  double median_s;
  double mvox_per_s;
};

Timing timeFull(const OccupancyMap& map, DistanceField& df, int runs) {
  std::vector<double> t;
  df.computeFull(map);  // warm-up: allocates scratch
  for (int i = 0; i < runs; ++i) {
    const auto t0 = Clock::now();
    df.computeFull(map);
    t.push_back(secondsSince(t0));
  }
  const double m = median(t);
  return {m, static_cast<double>(map.numVoxels()) / m / 1e6};
}

std::size_t mismatches(const std::vector<float>& a, const std::vector<float>& b) {
  if (a.size() != b.size()) return std::max(a.size(), b.size());
  std::size_t bad = 0;
  for (std::size_t i = 0; i < a.size(); ++i) bad += a[i] != b[i];
  return bad;
}

}  // namespace

int main() {
  const double clip = 1.0;
  const OccupancyMap small = buildingMap(Index3(203, 203, 26), 2024);
  const OccupancyMap large = buildingMap(Index3(160, 165, 130), 2025);
  DistanceField df_small(clip), df_large(clip);
  const Timing ts = timeFull(small, df_small, 15);
  const Timing tl = timeFull(large, df_large, 7);
  std::printf("mvox_per_s_small: %.1f\n", ts.mvox_per_s);
  std::printf("mvox_per_s_large: %.1f\n", tl.mvox_per_s);
  std::printf("ms_per_full_small: %.2f\n", ts.median_s * 1e3);
  std::printf("ms_per_full_large: %.2f\n", tl.median_s * 1e3);
  for (const OccupancyMap* m : {&small, &large}) {
    const double n = static_cast<double>(m->numVoxels());
    const double free = static_cast<double>(m->numFree()), occ = static_cast<double>(m->numOccupied());
    std::printf("map %dx%dx%d: free %.1f%%, occupied %.1f%%, unknown %.1f%%\n", m->dims().x(), m->dims().y(),
                m->dims().z(), 100.0 * free / n, 100.0 * occ / n, 100.0 * (n - free - occ) / n);
  }

  std::vector<float> naive;
  std::vector<double> tn;
  for (int i = 0; i < 3; ++i) {
    const auto t0 = Clock::now();
    naiveEdt(large, clip, naive);
    tn.push_back(secondsSince(t0));
  }
  std::printf("mvox_per_s_naive_large: %.1f\n", static_cast<double>(large.numVoxels()) / median(tn) / 1e6);

  // Region recompute of a 16^3 changed box (two map blocks per axis) in the large map.
  {
    DistanceField df(clip);
    df.computeFull(large);
    const IndexBox changed{Index3(64, 64, 56), Index3(80, 80, 72)};
    std::vector<double> t;
    for (int i = 0; i < 15; ++i) {
      const auto t0 = Clock::now();
      df.computeRegion(large, changed);
      t.push_back(secondsSince(t0));
    }
    std::printf("ms_per_region_16cube_large: %.3f\n", median(t) * 1e3);
  }

  // Correctness: brute force on a small random map, and the straightforward EDT on the large one.
  std::size_t bad = 0;
  for (const double density : {0.02, 0.2}) {
    const OccupancyMap m = randomMap(Index3(31, 27, 19), density, density > 0.1 ? 7u : 8u);
    DistanceField df(clip);
    df.computeFull(m);
    bad += mismatches(df.data(), bruteForce(m, clip));
  }
  bad += mismatches(df_large.data(), naive);
  if (bad == 0) {
    std::printf("check: ok\n");
    return 0;
  }
  std::printf("check: FAILED (%zu voxels differ)\n", bad);
  return 1;
}
