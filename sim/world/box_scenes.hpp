// Ready-made box worlds and camera paths for the map demo and the map benchmarks.
#pragma once

#include <cstdint>
#include <vector>

#include "sim/world/box_world.hpp"

namespace voxplore::sim {

/// A furnished 12 × 9 × 3 m room centred on the origin (floor at z = 0): a pillar, desks,
/// shelves along the walls and a cabinet. Deterministic.
BoxWorld furnishedRoom();

/// Map box enclosing furnishedRoom() with a margin of `margin_m` on every side.
Aabb furnishedRoomMapBox(double margin_m = 0.5);

/// `n` camera poses T_WC along a loop through furnishedRoom() at 1.2 m height, turning
/// slowly and looking around (yaw sweeps, gentle elevation changes), as a drone exploring it.
std::vector<Transform> furnishedRoomTour(int n);

/// A 20.2 × 20.2 × 2.5 m maze of 0.1 m thick walls (the size of FLYBO's MAZE), centred on the
/// origin, floor at z = 0: a grid of 2 m cells whose walls are kept or opened by a seeded
/// spanning tree, so that every cell is reachable. Deterministic per seed.
BoxWorld mazeWorld(std::uint64_t seed = 1);

/// Camera poses along the first `fraction` of a depth-first walk through mazeWorld(seed)'s
/// cells at 1.2 m height, looking around at each cell (8 yaws): a half-explored maze when
/// fraction = 0.5.
std::vector<Transform> mazeTour(std::uint64_t seed, double fraction);

}  // namespace voxplore::sim
