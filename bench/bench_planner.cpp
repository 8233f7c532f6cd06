// Planner speed. For now the trajectory part of the SplatPlanner iteration:
//
//   bench_planner
//
// Prints trajectory_ms_median_10seg (a feasible minimum-snap trajectory through 10 waypoints
// of an RRT*-like path: segments of 0.5–2.5 m with turns, yaws changing, limits
// v 1.5 m/s, a 2.5 m/s², yaw rate π/2), then informative lines.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "voxplore/planning/min_snap_trajectory.hpp"

using namespace voxplore;
using Clock = std::chrono::steady_clock;

int main() {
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
  std::printf("trajectory_ms_median_10seg: %.3f\n", ms[ms.size() / 2]);
  std::printf("trajectories: 200 of 10 waypoint segments (%.1f polynomial segments on average after splitting), "
              "p90 %.3f ms, duration / straight-line trapezoidal bound %.2f\n",
              static_cast<double>(segments) / 200, ms[ms.size() * 9 / 10], total_time / total_bound);
  return 0;
}
