// Speed of the global search (FrontierReachability, DESIGN §4.5) against a textbook
// reference in the same process.
//
//   bench_global_search                          the maze explored to 80 % of its tour
//   bench_global_search MAP.vxm X Y Z [RADIUS]   a run's map snapshot (every run writes
//                                                map.vxm), the vehicle at X Y Z (m)
//
// RADIUS is the planning clearance (default 0.48 m: a 0.3 m vehicle with the mission's
// margins at 0.1 m voxels); narrow passages have RADIUS − 1 voxel, as splat flies it.
// Prints global_search_ms_median (five recomputations), textbook_ms_median (both waves as
// queue-based breadth-first searches over the whole grid) and speedup_vs_textbook. Both
// start from the vehicle's voxel only (no start recovery) and must agree on the number of
// reachable frontiers (exit status 1 otherwise).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <deque>
#include <memory>
#include <string>
#include <vector>

#include "maze_snapshot.hpp"
#include "voxplore/core/distance_field.hpp"
#include "voxplore/core/map_io.hpp"
#include "voxplore/planning/frontier_reachability.hpp"

using namespace voxplore;
using Clock = std::chrono::steady_clock;

namespace {

double msSince(Clock::time_point t0) { return std::chrono::duration<double, std::milli>(Clock::now() - t0).count(); }

/// The textbook method: poses (field and box faces at least `passage`) 6-connected to the
/// vehicle's voxel by a breadth-first search; from those with at least `radius`, a
/// 26-connected breadth-first search through known free voxels up to the access radius; a
/// frontier is reachable when a face neighbour was reached. Returns the number of reachable
/// frontiers (-1: the vehicle's voxel is not a pose).
long textbookReachable(const OccupancyMap& map, const DistanceField& edf, const Vec3& p_W, double radius,
                       double passage, double access_m) {
  const std::size_t n = map.numVoxels();
  auto clear = [&](const Index3& c, double r) {
    const Vec3 p = map.voxelCenter_W(c);
    const double box = std::min((p - map.config().box_min_W).minCoeff(), (map.config().box_max_W - p).minCoeff());
    return edf.distance(c) >= r && box >= r;
  };
  auto isPose = [&](const Index3& c) { return clear(c, passage); };
  const Index3 s = map.voxelAt(p_W);
  if (!map.contains(s) || !isPose(s)) return -1;
  std::vector<int> steps(n, -1);
  std::vector<char> pose(n, 0);
  std::deque<Index3> q{s}, wave;
  pose[map.linearIndex(s)] = 1;
  while (!q.empty()) {
    const Index3 c = q.front();
    q.pop_front();
    if (clear(c, radius)) {
      steps[map.linearIndex(c)] = 0;
      wave.push_back(c);
    }
    for (int a = 0; a < 3; ++a)
      for (int sgn = -1; sgn <= 1; sgn += 2) {
        Index3 nb = c;
        nb[a] += sgn;
        if (!map.contains(nb) || pose[map.linearIndex(nb)] || !isPose(nb)) continue;
        pose[map.linearIndex(nb)] = 1;
        q.push_back(nb);
      }
  }
  const int max_steps = static_cast<int>(std::floor(access_m / map.resolution() + 1e-9));
  while (!wave.empty()) {
    const Index3 c = wave.front();
    wave.pop_front();
    const int st = steps[map.linearIndex(c)] + 1;
    if (st > max_steps) continue;
    for (int dz = -1; dz <= 1; ++dz)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const Index3 nb = c + Index3(dx, dy, dz);
          if (!map.contains(nb) || steps[map.linearIndex(nb)] >= 0 || map.state(nb) != VoxelState::kFree) continue;
          steps[map.linearIndex(nb)] = st;
          wave.push_back(nb);
        }
  }
  long reachable = 0;
  for (std::size_t f : map.frontierIndices()) {
    const Index3 c = map.indexOf(f);
    bool any = false;
    for (int a = 0; a < 3 && !any; ++a)
      for (int sgn = -1; sgn <= 1 && !any; sgn += 2) {
        Index3 nb = c;
        nb[a] += sgn;
        any = map.contains(nb) && steps[map.linearIndex(nb)] >= 0;
      }
    reachable += any;
  }
  return reachable;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 1 && argc != 5 && argc != 6) {
    std::fprintf(stderr, "usage: %s [MAP.vxm X Y Z [RADIUS]]\n", argv[0]);
    return 2;
  }
  std::unique_ptr<OccupancyMap> owned;
  Vec3 p_W;
  double radius = 0.48;
  try {
    if (argc == 1) {
      owned = bench::mazeSnapshot(0.8, &p_W);
    } else {
      owned = std::make_unique<OccupancyMap>(loadMap(argv[1]));
      p_W = Vec3(std::atof(argv[2]), std::atof(argv[3]), std::atof(argv[4]));
      if (argc == 6) radius = std::atof(argv[5]);
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_global_search: %s\n", e.what());
    return 2;
  }
  if (!p_W.allFinite() || !(radius > 0.0 && radius <= 10.0)) {
    std::fprintf(stderr, "bench_global_search: the position must be finite and the radius in (0, 10] m\n");
    return 2;
  }
  const OccupancyMap& map = *owned;
  DistanceField edf(1.0);
  edf.computeFull(map);
  const double access_m = 2.5;  // half the FLYBO camera's range (thesis §2.5.4)

  FrontierReachabilityConfig cfg;
  cfg.collision_radius_m = radius;
  cfg.passage_clearance_m = std::max(radius - map.resolution(), 0.5 * radius);
  cfg.access_radius_m = access_m;
  cfg.start_recovery_radius_m = 0.0;

  FrontierReachability reach(cfg);
  std::vector<double> ms;
  ReachabilityStats stats;
  for (int rep = 0; rep < 5; ++rep) {
    reach.setConfig(cfg);  // forces a recomputation
    const auto t0 = Clock::now();
    stats = reach.update(map, edf, p_W);
    ms.push_back(msSince(t0));
  }
  std::vector<double> ms_ref;
  long ref_reachable = 0;
  for (int rep = 0; rep < 3; ++rep) {
    const auto t0 = Clock::now();
    ref_reachable = textbookReachable(map, edf, p_W, radius, cfg.passage_clearance_m, access_m);
    ms_ref.push_back(msSince(t0));
  }
  const double ms_search = median(ms), ms_textbook = median(ms_ref);

  std::printf("global_search_ms_median: %.1f\n", ms_search);
  std::printf("textbook_ms_median: %.1f\n", ms_textbook);
  std::printf("speedup_vs_textbook: %.2f\n", ms_textbook / ms_search);
  std::printf("map %d x %d x %d voxels (%.2f m), clearance %.2f m (passages %.2f m), access %.1f m: %zu poses, "
              "%zu of %zu frontier voxels reachable; textbook: %ld\n",
              map.dims().x(), map.dims().y(), map.dims().z(), map.resolution(), radius, cfg.passage_clearance_m, access_m,
              stats.poses, stats.reachable_frontiers, stats.frontiers, ref_reachable);
  if (ref_reachable < 0) {
    std::printf("the vehicle's voxel is not a pose: no comparison\n");
    return 1;
  }
  if (static_cast<std::size_t>(ref_reachable) != stats.reachable_frontiers) {
    std::printf("MISMATCH: the two methods disagree on the reachable frontiers\n");
    return 1;
  }
  return 0;
}
