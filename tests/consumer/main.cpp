// An outside program using the installed voxplore: a small map through the mapper, the
// frontier scorer, the built-in planners, the mission, the reconstruction TSDF and the
// attitude-loop identification.
#include <voxplore/core/camera.hpp>
#include <voxplore/core/mapper.hpp>
#include <voxplore/lattice/frontier_scorer.hpp>
#include <voxplore/mission/mission.hpp>
#include <voxplore/planning/builtin_planners.hpp>
#include <voxplore/recon/reconstruction_tsdf.hpp>
#include <voxplore/sysid/attitude_sysid.hpp>
#include <voxplore/viz/foxglove_json.hpp>

#include <cmath>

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

  // A 10 s log of a first-order loop (tau 0.15 s, gain 1.05 in roll; 0.2 s, 0.95 in pitch)
  // under a square-wave command, at 100 Hz, integrated exactly between samples.
  voxplore::AttitudeLog log;
  double roll = 0.0, pitch = 0.0;
  for (int k = 0; k <= 1000; ++k) {
    voxplore::AttitudeLogSample s;
    s.t_s = 0.01 * k;
    s.roll_cmd_rad = (k / 50) % 2 ? 0.2 : -0.1;
    s.pitch_cmd_rad = (k / 70) % 2 ? -0.15 : 0.1;
    s.thrust_cmd_mps2 = 9.81;
    s.roll_rad = roll;
    s.pitch_rad = pitch;
    log.samples.push_back(s);
    roll = 1.05 * s.roll_cmd_rad + (roll - 1.05 * s.roll_cmd_rad) * std::exp(-0.01 / 0.15);
    pitch = 0.95 * s.pitch_cmd_rad + (pitch - 0.95 * s.pitch_cmd_rad) * std::exp(-0.01 / 0.2);
  }
  const voxplore::AttitudeFit fit = voxplore::identifyAttitudeLoop(log);
  const bool fit_ok = std::abs(fit.roll.tau_s - 0.15) < 1e-3 && std::abs(fit.roll.gain - 1.05) < 1e-3 &&
                      std::abs(fit.pitch.tau_s - 0.2) < 1e-3 && std::abs(fit.pitch.gain - 0.95) < 1e-3;

  // The viewer's messages: a frame transform in Foxglove's JSON.
  const std::string tf = voxplore::viz::frameTransformsJson(1500000000, {{"world", "body", voxplore::Transform::Identity()}});
  const bool viz_ok = tf.find("\"sec\":1,\"nsec\":500000000") != std::string::npos;

  const bool ok = fit_ok && viz_ok && map.numVoxels() == 64 && map.numFrontiers() == 6 && cam.height() == 450 && scores.size() == 6 &&
                  scores[0].score > 0.0f && has_splat && mission.phase() == voxplore::MissionPhase::kSpin &&
                  !out.done && tsdf.numBlocks() == 1;
  std::cout << "consumer: voxels " << map.numVoxels() << ", frontiers " << map.numFrontiers() << ", camera rows "
            << cam.height() << ", mission " << mission.phaseName() << ", roll tau " << fit.roll.tau_s << (ok ? " -> ok" : " -> WRONG") << std::endl;
  return ok ? 0 : 1;
}
