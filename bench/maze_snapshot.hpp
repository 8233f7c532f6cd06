// The map the benchmarks plan on: sim::mazeWorld(1) seen along `fraction` of its depth-first
// tour (FLYBO camera, 0.1 m voxels); the vehicle at the tour's last pose.
#pragma once

#include <memory>

#include "sim/sensors/depth_camera.hpp"
#include "sim/world/box_scenes.hpp"
#include "voxplore/core/depth_integrator.hpp"
#include "voxplore/core/occupancy_map.hpp"
#include "voxplore/recon/triangle_mesh.hpp"

namespace voxplore::bench {

inline std::unique_ptr<OccupancyMap> mazeSnapshot(double fraction, Vec3* p_W) {
  const sim::BoxWorld maze = sim::mazeWorld(1);
  const PinholeCamera cam(CameraConfig::flybo());
  const sim::DepthCamera camera(maze.toMesh(), cam);
  MapConfig cfg;
  cfg.box_min_W = Vec3(-10.1, -10.1, 0.0);
  cfg.box_max_W = Vec3(10.1, 10.1, 2.5);
  cfg.resolution_m = 0.1;
  auto map = std::make_unique<OccupancyMap>(cfg);
  DepthIntegrator integrator(cam);
  const auto tour = sim::mazeTour(1, fraction);
  for (const Transform& T : tour) integrator.integrate(camera.render(T), T, *map);
  *p_W = tour.back().translation();
  return map;
}

}  // namespace voxplore::bench
