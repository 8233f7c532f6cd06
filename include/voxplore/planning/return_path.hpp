// The way back to the start pose (the RETURN of the full mission, FlightSupervisor): a path
// through known free space, found by the global search that decides which frontiers are
// reachable (FrontierReachability), so that it exists whenever the map connects the vehicle to
// the start (RRT* with a few milliseconds could not promise that across a building).
#pragma once

#include <string>
#include <vector>

#include "voxplore/planning/exploration_planner.hpp"
#include "voxplore/planning/min_snap_trajectory.hpp"

namespace voxplore {

struct ReturnPath {
  bool ok = false;
  std::vector<Vec3> path_W;                     ///< from the vehicle to the start pose
  std::vector<MinSnapTrajectory> trajectories;  ///< to fly one after the other
  std::string error;                            ///< why not ok
};

/// From ctx.p_W (facing ctx.yaw_rad) to to_W on ctx's map and distance field, keeping
/// ctx.collision_radius_m, through voxels the vehicle has flown (ctx.flown_W, the whole
/// track) as well: the global search's path to the pose nearest to_W within 1 m (to_W's own
/// voxel when it is one), shortened with the RRT* motion check, then the last leg to to_W when
/// that motion is valid. The vehicle faces along each leg (the camera sees where it goes) and
/// arrives facing the way it left. Never throws: a failure is ok == false with the reason.
ReturnPath planReturnPath(const PlanningContext& ctx, const Vec3& to_W);

}  // namespace voxplore
