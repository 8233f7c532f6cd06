#include "voxplore/planning/return_path.hpp"

#include <cmath>
#include <exception>
#include <limits>

#include "voxplore/core/math.hpp"
#include "voxplore/planning/frontier_reachability.hpp"
#include "voxplore/planning/path_to_trajectory.hpp"
#include "voxplore/planning/rrt_star_paths.hpp"

namespace voxplore {

namespace {
constexpr double kNearStart_m = 1.0;  ///< the path may end this far from to_W
}

ReturnPath planReturnPath(const PlanningContext& ctx, const Vec3& to_W) {
  ReturnPath out;
  try {
    ctx.validate();
    if (!to_W.allFinite()) {
      out.error = "the start pose is not finite";
      return out;
    }
    const OccupancyMap& map = *ctx.map;
    FrontierReachabilityConfig rc;
    rc.collision_radius_m = ctx.collision_radius_m;
    FrontierReachability reach(rc);
    reach.addTraversed(map, ctx.flown_W);
    const ReachabilityStats& stats = reach.update(map, *ctx.distance_field, ctx.p_W);
    if (!stats.start_found) {
      out.error = "no free pose at or near the vehicle";
      return out;
    }
    // The reached pose nearest to_W, within kNearStart_m.
    const Index3 c = map.voxelAt(to_W);
    const int k = static_cast<int>(std::ceil(kNearStart_m / map.resolution()));
    std::size_t best = std::numeric_limits<std::size_t>::max();
    double best_d = kNearStart_m;
    for (int dz = -k; dz <= k; ++dz)
      for (int dy = -k; dy <= k; ++dy)
        for (int dx = -k; dx <= k; ++dx) {
          const Index3 v = c + Index3(dx, dy, dz);
          if (!map.contains(v)) continue;
          const std::size_t i = map.linearIndex(v);
          if (!reach.poseReached(i)) continue;
          const double d = (map.voxelCenter_W(v) - to_W).norm();
          if (d < best_d || (d == best_d && i < best)) {
            best_d = d;
            best = i;
          }
        }
    if (best == std::numeric_limits<std::size_t>::max()) {
      out.error = "the start pose is not reachable through known free space (no reached pose within 1 m of it)";
      return out;
    }
    RrtStarConfig pc;
    pc.collision_radius_m = ctx.collision_radius_m;
    const RrtStarPaths paths(map, *ctx.distance_field, pc);
    const auto motionValid = [&](const Vec3& a, const Vec3& b) { return paths.isMotionValid(a, b); };
    out.path_W = reach.pathTo(best, motionValid);
    if (out.path_W.empty()) {
      out.error = "the global search gave no path to the start";
      return out;
    }
    if ((out.path_W.back() - to_W).norm() > 1e-9 && motionValid(out.path_W.back(), to_W)) {
      // Shortcut to to_W from the farthest waypoint that sees it.
      std::size_t from = out.path_W.size() - 1;
      while (from > 0 && motionValid(out.path_W[from - 1], to_W)) --from;
      out.path_W.resize(from + 1);
      out.path_W.push_back(to_W);
    }
    // Yaw: along each leg, unwrapped; the first is the current heading.
    std::vector<double> yaw(out.path_W.size(), ctx.yaw_rad);
    for (std::size_t i = 1; i < out.path_W.size(); ++i) {
      const Vec3 d = out.path_W[i] - out.path_W[i - 1];
      const double along = d.head<2>().norm() > 0.05 ? std::atan2(d.y(), d.x()) : yaw[i - 1];
      yaw[i] = yaw[i - 1] + wrapPi(along - yaw[i - 1]);
    }
    const double final_yaw = yaw.back();
    PathTrajectory flight = pathToTrajectory(out.path_W, yaw, final_yaw, ctx);
    if (!flight.ok) {
      out.error = "the return trajectory failed: " + flight.error;
      return out;
    }
    out.trajectories = std::move(flight.trajectories);
    out.ok = true;
  } catch (const std::exception& e) {
    out.error = std::string("return path: ") + e.what();
  }
  return out;
}

}  // namespace voxplore
