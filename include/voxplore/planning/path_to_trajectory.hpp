// The shared last step of every exploration planner: a collision-free path with a yaw per
// waypoint becomes the minimum-snap trajectories to fly (DESIGN §4.6, thesis §2.5.5 iv), with
// the yaw limited to what each segment allows, the clearance of the straight path kept by the
// polynomial (Richter, Bry & Roy 2016, §5), and the rest of the turn to the final view flown on
// the spot after arrival.
#pragma once

#include <string>
#include <vector>

#include "voxplore/planning/exploration_planner.hpp"
#include "voxplore/planning/min_snap_trajectory.hpp"

namespace voxplore {

/// Time to fly a path (thesis eq. 2.5's T): the trapezoidal v_max/a_max profile along its
/// length, or the turn from yaw_from to yaw_to at the yaw-rate limit if that takes longer.
double pathFlightTime(const std::vector<Vec3>& path_W, double yaw_from_rad, double yaw_to_rad,
                      const TrajectoryLimits& limits);

struct PathTrajectory {
  bool ok = false;
  std::vector<MinSnapTrajectory> trajectories;  ///< to fly one after the other
  std::vector<double> yaw_rad;  ///< the yaw of each waypoint after the per-segment limit
  std::string error;            ///< why not ok
};

/// Turns `path_W` (the current position first) into trajectories. `yaw_rad` holds the wanted
/// yaw at each waypoint (the current heading first); `final_yaw_rad` is the heading wanted at
/// the end. Each waypoint's yaw is limited to the turn its segment allows at half the yaw-rate
/// limit over the segment's trapezoidal time: a large turn on a short segment would stretch the
/// segment's time, and a long segment of a minimum-snap polynomial with free interior
/// velocities swings far off its straight line. The trajectory is sampled every half voxel of
/// arc against the context's distance field; where it leaves the clearance of its straight
/// segment, the segment's midpoint becomes a waypoint and it is solved again, at most 12 times,
/// after which the path is flown rest to rest (a single rest-to-rest segment is a straight
/// line). Whatever turn to final_yaw_rad is left is flown on the spot. Never throws: a
/// trajectory that cannot be built is `ok == false` with the reason.
PathTrajectory pathToTrajectory(const std::vector<Vec3>& path_W, std::vector<double> yaw_rad, double final_yaw_rad,
                                const PlanningContext& context, const MinSnapOptions& options = {});

}  // namespace voxplore
