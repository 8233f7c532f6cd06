// Builds a small map through the installed voxplore::core and checks the result.
#include <voxplore/core/occupancy_map.hpp>
#include <voxplore/core/camera.hpp>
#include <voxplore/lattice/frontier_scorer.hpp>

#include <iostream>

int main() {
  voxplore::MapConfig cfg;
  cfg.box_min_W = voxplore::Vec3(0, 0, 0);
  cfg.box_max_W = voxplore::Vec3(1, 1, 1);
  cfg.resolution_m = 0.25;
  voxplore::OccupancyMap map(cfg);
  map.setState(voxplore::Index3(1, 1, 1), voxplore::VoxelState::kFree);
  map.commitUpdate();
  const voxplore::PinholeCamera cam(voxplore::CameraConfig::flybo());
  const auto scores = voxplore::FrontierScorer().score(map);
  const bool ok = map.numVoxels() == 64 && map.numFrontiers() == 6 && cam.height() == 450 && scores.size() == 6 &&
                  scores[0].score > 0.0f;
  std::cout << "consumer: voxels " << map.numVoxels() << ", frontiers " << map.numFrontiers() << ", camera rows "
            << cam.height() << (ok ? " -> ok" : " -> WRONG") << std::endl;
  return ok ? 0 : 1;
}
