// An outside program using the installed voxplore: a small map through the mapper, the
// frontier scorer, the built-in planners, the mission and the reconstruction TSDF.
#include <voxplore/core/camera.hpp>
#include <voxplore/core/mapper.hpp>
#include <voxplore/lattice/frontier_scorer.hpp>
#include <voxplore/mission/mission.hpp>
#include <voxplore/planning/builtin_planners.hpp>
#include <voxplore/recon/reconstruction_tsdf.hpp>

#include <iostream>

int main() {
  voxplore::MapperConfig cfg;
  cfg.map.box_min_W = voxplore::Vec3(0, 0, 0);
  cfg.map.box_max_W = voxplore::Vec3(1, 1, 1);
  cfg.map.resolution_m = 0.25;
  const voxplore::PinholeCamera cam(voxplore::CameraConfig::flybo());
  voxplore::Mapper mapper(cfg, cam);
  voxplore::OccupancyMap& map = mapper.mutableMap();
  map.setState(voxplore::Index3(1, 1, 1), voxplore::VoxelState::kFree);
  map.commitUpdate();
  const auto scores = voxplore::FrontierScorer().score(map);

  voxplore::registerBuiltinPlanners();
  const bool has_splat = voxplore::PlannerRegistry::instance().contains("splat");

  voxplore::Mission mission{voxplore::MissionConfig{}};
  const voxplore::Vec3 p(0.5, 0.5, 0.5);
  mission.start(0, p, p, 0.0);
  const voxplore::MissionOutput out = mission.update(0, voxplore::Transform::Identity());

  voxplore::ReconstructionTsdf tsdf;
  tsdf.setVoxel(voxplore::Index3(0, 0, 0), 0.01f, 1.0f);

  const bool ok = map.numVoxels() == 64 && map.numFrontiers() == 6 && cam.height() == 450 && scores.size() == 6 &&
                  scores[0].score > 0.0f && has_splat && mission.phase() == voxplore::MissionPhase::kSpin &&
                  !out.done && tsdf.numBlocks() == 1;
  std::cout << "consumer: voxels " << map.numVoxels() << ", frontiers " << map.numFrontiers() << ", camera rows "
            << cam.height() << ", mission " << mission.phaseName() << (ok ? " -> ok" : " -> WRONG") << std::endl;
  return ok ? 0 : 1;
}
