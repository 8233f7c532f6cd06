// Ready-made box worlds and camera paths for the map demo and the map benchmarks.
#pragma once

#include <vector>

#include "sim/box_world.hpp"

namespace voxplore::sim {

/// A furnished 12 × 9 × 3 m room centred on the origin (floor at z = 0): a pillar, desks,
/// shelves along the walls and a cabinet. Deterministic.
BoxWorld furnishedRoom();

/// Map box enclosing furnishedRoom() with a margin of `margin_m` on every side.
Aabb furnishedRoomMapBox(double margin_m = 0.5);

/// `n` camera poses T_WC along a loop through furnishedRoom() at 1.2 m height, turning
/// slowly and looking around (yaw sweeps, gentle elevation changes), as a drone exploring it.
std::vector<Transform> furnishedRoomTour(int n);

}  // namespace voxplore::sim
