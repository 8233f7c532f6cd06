#include "voxplore/planning/path_to_trajectory.hpp"

#include <algorithm>
#include <cmath>
#include <exception>

#include "voxplore/core/error.hpp"
#include "voxplore/core/math.hpp"

namespace voxplore {

double pathFlightTime(const std::vector<Vec3>& path, double yaw_from, double yaw_to, const TrajectoryLimits& lim) {
  double length = 0.0;
  for (std::size_t i = 1; i < path.size(); ++i) length += (path[i] - path[i - 1]).norm();
  return std::max(trapezoidalTime(length, lim.v_max, lim.a_max), std::abs(wrapPi(yaw_to - yaw_from)) / lim.yaw_rate_max);
}

namespace {

/// The minimum-snap polynomial does not follow the straight segments of the path: it bulges
/// out at corners. Sampled every half voxel of arc, a trajectory point must keep the
/// clearance its straight segment has (the collision radius, or less on the segment leaving
/// a start that was already too close). Where it does not, the segment's midpoint becomes a
/// waypoint and the trajectory is solved again (Richter, Bry & Roy 2016, §5), at most 12 times.
MinSnapTrajectory clearTrajectory(std::vector<Vec3> knots, std::vector<double> yaws, const PlanningContext& ctx,
                                  const MinSnapOptions& options, std::string* problem) {
  const OccupancyMap& map = *ctx.map;
  const DistanceField& edf = *ctx.distance_field;
  const double step_s = 0.5 * map.resolution() / std::max(ctx.limits.v_max, 1e-3);
  // What flying the straight path rest to rest would take: a smooth trajectory many times
  // slower has had its time allocation diverge (knots a few centimetres apart with a turn
  // between them); it is not checked sample by sample (that alone can cost seconds).
  double rest_to_rest_s = 0.0;
  for (std::size_t i = 1; i < knots.size(); ++i)
    rest_to_rest_s += std::max(trapezoidalTime((knots[i] - knots[i - 1]).norm(), ctx.limits.v_max, ctx.limits.a_max),
                               std::abs(wrapPi(yaws[i] - yaws[i - 1])) / ctx.limits.yaw_rate_max);
  const double slowest_s = 3.0 * rest_to_rest_s + 2.0;
  for (int attempt = 0;; ++attempt) {
    MinSnapTrajectory traj = MinSnapTrajectory::plan(knots, yaws, ctx.limits, options);
    if (!(traj.duration() <= slowest_s)) {
      *problem = "the smooth trajectory takes " + std::to_string(traj.duration()) + " s, more than three times the " +
                 std::to_string(rest_to_rest_s) + " s of the path flown rest to rest";
      return traj;
    }
    const std::vector<Vec3>& kn = traj.knots();
    const std::vector<double>& T = traj.segmentTimes();
    double t0 = 0.0;
    int bad_segment = -1;
    for (std::size_t sgi = 0; sgi < T.size() && bad_segment < 0; ++sgi) {
      // The clearance of the straight piece (sampled every quarter voxel): the collision
      // radius on RRT* segments, less on the piece leaving a recovered start.
      double need = ctx.collision_radius_m;
      const double len = (kn[sgi + 1] - kn[sgi]).norm();
      const int n = 1 + static_cast<int>(std::ceil(4.0 * len / map.resolution()));
      for (int i = 0; i <= n; ++i)
        need = std::min<double>(need, edf.distanceAt(map, kn[sgi] + (kn[sgi + 1] - kn[sgi]) * (double(i) / n)));
      for (double t = 0.0; t <= T[sgi]; t += step_s) {
        const Vec3 p = traj.sample(t0 + t).p;
        const double box = map.boxClearance(p);
        if (edf.distanceAt(map, p) < need - 1e-6 || box < std::min<double>(need, ctx.collision_radius_m) - 1e-6) {
          bad_segment = static_cast<int>(sgi);
          break;
        }
      }
      t0 += T[sgi];
    }
    if (bad_segment < 0) return traj;
    if (attempt == 12) {
      *problem = "the trajectory leaves the path's clearance after 12 added waypoints";
      return traj;
    }
    // Add the midpoint of the bad piece to the waypoints, in the waypoint segment w holding
    // it (the knots are the waypoints plus split points on the straight segments between
    // them), with the yaw the trajectory had there.
    const std::size_t b = static_cast<std::size_t>(bad_segment);
    std::size_t w = 0;
    for (std::size_t i = 1; i <= b; ++i)
      if (w + 1 < knots.size() && (kn[i] - knots[w + 1]).norm() < 1e-9) ++w;
    double t_mid = 0.5 * T[b];
    for (std::size_t i = 0; i < b; ++i) t_mid += T[i];
    knots.insert(knots.begin() + static_cast<std::ptrdiff_t>(w) + 1, 0.5 * (kn[b] + kn[b + 1]));
    yaws.insert(yaws.begin() + static_cast<std::ptrdiff_t>(w) + 1, traj.sample(t_mid).yaw);
  }
}

}  // namespace

PathTrajectory pathToTrajectory(const std::vector<Vec3>& path, std::vector<double> yaws, double final_yaw,
                                const PlanningContext& ctx, const MinSnapOptions& options) {
  PathTrajectory out;
  if (path.empty() || yaws.size() != path.size() || ctx.map == nullptr || ctx.distance_field == nullptr) {
    out.error = "path to trajectory: a non-empty path, one yaw per waypoint, a map and a distance field are needed";
    return out;
  }
  for (std::size_t i = 1; i < path.size(); ++i) {
    const double seg_s = trapezoidalTime((path[i] - path[i - 1]).norm(), ctx.limits.v_max, ctx.limits.a_max);
    const double allowed = 0.5 * ctx.limits.yaw_rate_max * seg_s;
    const double want = wrapPi(yaws[i] - yaws[i - 1]);
    yaws[i] = yaws[i - 1] + std::clamp(want, -allowed, allowed);
  }
  try {
    if (path.size() > 1) {
      std::string problem;
      MinSnapTrajectory traj = clearTrajectory(path, yaws, ctx, options, &problem);
      if (problem.empty()) {
        out.trajectories.push_back(std::move(traj));
      } else {
        // A rest-to-rest single segment is a straight line (its position polynomial is one
        // scalar profile along the segment): stopping at every waypoint flies the path itself.
        for (std::size_t i = 1; i < path.size(); ++i)
          out.trajectories.push_back(
              MinSnapTrajectory::plan({path[i - 1], path[i]}, {yaws[i - 1], yaws[i]}, ctx.limits, options));
      }
    }
    const double turn = wrapPi(final_yaw - yaws.back());
    if (std::abs(turn) > 1e-3) {
      const Vec3 end = path.back();
      out.trajectories.push_back(MinSnapTrajectory::plan({end, end}, {yaws.back(), yaws.back() + turn}, ctx.limits, options));
    }
  } catch (const std::exception& e) {
    out.trajectories.clear();
    out.yaw_rad = std::move(yaws);
    out.error = std::string("trajectory failed: ") + e.what();
    return out;
  }
  out.yaw_rad = std::move(yaws);
  out.ok = true;
  return out;
}

}  // namespace voxplore
