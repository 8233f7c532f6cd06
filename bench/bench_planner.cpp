// Planner speed.
//
//   bench_planner [ITERATIONS_CSV]
//
// Prints iteration_ms_median (one full SplatPlanner iteration, default settings, on map
// snapshots of a 20 × 20 × 2.5 m maze explored early / mid / late, planned with the
// closed loop's clearance: collision radius 0.3 m plus the mission's planning margin of 1.5
// voxels and 3 cm of tracking margin) and
// trajectory_ms_median_10seg (a feasible minimum-snap trajectory through 10 waypoints of an
// RRT*-like path: segments of 0.5–2.5 m with turns, yaws changing, limits v 1.5 m/s,
// a 2.5 m/s², yaw rate π/2), then informative lines.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>
#include <sstream>
#include <random>
#include <string>
#include <vector>

#include "maze_snapshot.hpp"
#include "voxplore/mission/mission.hpp"
#include "voxplore/planning/min_snap_trajectory.hpp"
#include "voxplore/planning/planners/splat_planner.hpp"

using namespace voxplore;
using Clock = std::chrono::steady_clock;

namespace {
double iterationMedian(double fraction, std::size_t* evaluated, double* explored, bool closed_loop_clearance = true) {
  Vec3 p_W;
  const std::unique_ptr<OccupancyMap> snapshot = bench::mazeSnapshot(fraction, &p_W);
  const OccupancyMap& map = *snapshot;
  DistanceField edf(1.0);
  edf.computeFull(map);
  PlanningContext ctx;
  ctx.map = &map;
  ctx.distance_field = &edf;
  ctx.p_W = p_W;
  // The clearance the closed loop plans with (MissionConfig defaults: 0.3 m radius, 1.5 voxels
  // of planning margin, 3 cm of tracking margin).
  const MissionConfig mission;
  ctx.collision_radius_m =
      mission.collision_radius_m + (closed_loop_clearance ? mission.planningMargin(map.resolution()) : 0.0);
  SplatPlanner planner;  // default settings: 20 goals, 5 ms RRT* per goal, global search
  std::vector<double> ms;
  for (int rep = 0; rep < 5; ++rep) {
    ctx.seed = static_cast<std::uint64_t>(rep);
    const auto t0 = Clock::now();
    const PlanResult r = planner.plan(ctx);
    ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
    *evaluated = r.evaluations.size();
  }
  *explored = map.exploredVolume_m3();
  std::sort(ms.begin(), ms.end());
  return ms[ms.size() / 2];
}

/// compute_ms of every row of an iterations.csv (empty if unreadable).
std::vector<double> computeMs(const std::string& path) {
  std::ifstream f(path);
  std::string line;
  std::vector<double> ms;
  if (!std::getline(f, line) || line.rfind("t_s,compute_ms,", 0) != 0) return ms;
  while (std::getline(f, line)) {
    std::stringstream ss(line);
    std::string t, c;
    if (std::getline(ss, t, ',') && std::getline(ss, c, ',')) ms.push_back(std::stod(c));
  }
  return ms;
}
}  // namespace

int main(int argc, char** argv) {
  std::vector<double> closed_loop;
  if (argc > 1) {
    closed_loop = computeMs(argv[1]);
    if (closed_loop.empty() || closed_loop.back() <= 0.0) {
      std::fprintf(stderr, "bench_planner: %s is not the iterations.csv of a measured run (deterministic runs "
                           "leave compute_ms at 0)\n", argv[1]);
      return 2;
    }
    std::sort(closed_loop.begin(), closed_loop.end());
  }
  std::vector<double> iteration, bare_radius;
  std::vector<std::string> notes;
  for (double f : {0.1, 0.4, 0.8}) {
    std::size_t goals = 0;
    double explored = 0.0;
    iteration.push_back(iterationMedian(f, &goals, &explored));
    std::size_t bare_goals = 0;
    const double bare = iterationMedian(f, &bare_goals, &explored, false);
    bare_radius.push_back(bare);
    char line[240];
    std::snprintf(line, sizeof line,
                  "snapshot %.0f %% of the tour: explored %.0f m3, %zu goals, iteration %.1f ms (median of 5); "
                  "with the bare 0.3 m radius (no margins): %zu goals, %.1f ms",
                  100 * f, explored, goals, iteration.back(), bare_goals, bare);
    notes.push_back(line);
  }
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> len(0.5, 2.5), turn(-1.2, 1.2), climb(-0.2, 0.2), yaw(-1.5, 1.5);
  const TrajectoryLimits limits;
  std::vector<double> ms;
  double total_time = 0.0, total_bound = 0.0;
  std::size_t segments = 0;
  for (int trial = 0; trial < 200; ++trial) {
    std::vector<Vec3> w{Vec3(0, 0, 1.2)};
    std::vector<double> y{0.0};
    double heading = 0.0;
    for (int i = 1; i < 11; ++i) {  // 11 waypoints, 10 segments
      heading += turn(rng);
      const double L = len(rng);
      w.push_back(w.back() + Vec3(L * std::cos(heading), L * std::sin(heading), climb(rng)));
      y.push_back(y.back() + yaw(rng));
    }
    const auto t0 = Clock::now();
    const MinSnapTrajectory tr = MinSnapTrajectory::plan(w, y, limits);
    ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
    double bound = 0.0;
    for (std::size_t i = 1; i < w.size(); ++i) bound += (w[i] - w[i - 1]).norm();
    total_bound += trapezoidalTime(bound, limits.v_max, limits.a_max);
    total_time += tr.duration();
    segments += tr.numSegments();
    if (tr.maxSpeed() > limits.v_max * (1 + 1e-6) || tr.maxAcceleration() > limits.a_max * (1 + 1e-6) ||
        tr.maxYawRate() > limits.yaw_rate_max * (1 + 1e-6)) {
      std::printf("limit violated in trial %d\n", trial);
      return 1;
    }
  }
  std::sort(ms.begin(), ms.end());
  std::sort(iteration.begin(), iteration.end());
  std::sort(bare_radius.begin(), bare_radius.end());
  std::printf("iteration_ms_median: %.1f\n", iteration[iteration.size() / 2]);
  std::printf("iteration_ms_median_bare_radius: %.1f (the setting of the earlier figures)\n",
              bare_radius[bare_radius.size() / 2]);
  std::printf("trajectory_ms_median_10seg: %.3f\n", ms[ms.size() / 2]);
  std::printf("trajectories: 200 of 10 waypoint segments (%.1f polynomial segments on average after splitting), "
              "p90 %.3f ms, duration / straight-line trapezoidal bound %.2f\n",
              static_cast<double>(segments) / 200, ms[ms.size() * 9 / 10], total_time / total_bound);
  if (!closed_loop.empty()) {
    std::printf("closed_loop_iteration_ms_median: %.1f\n", closed_loop[closed_loop.size() / 2]);
    std::printf("closed_loop_iteration_ms_p90: %.1f\n", closed_loop[closed_loop.size() * 9 / 10]);
    std::printf("closed_loop_iterations: %zu, max %.1f ms\n", closed_loop.size(), closed_loop.back());
  }
  for (const std::string& n : notes) std::printf("%s\n", n.c_str());
  return 0;
}
