// voxplore-map: maps and reconstructs a recorded depth sequence with known camera poses.
//
//   voxplore-map --tum DIR [--config MAP.yaml] [--out DIR] [flags]
//   voxplore-map --7scenes DIR ...
//
// Writes map.vxm, occupied.ply, reconstruction.ply, frames.csv and summary.json
// (docs/outputs.md). Exit codes: 0 done, 2 bad input or a failed run (the message says why).
#include <CLI/CLI.hpp>

#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>

#include "map_tool.hpp"
#include "voxplore/core/error.hpp"

using namespace voxplore;
using namespace voxplore::maptool;

int main(int argc, char** argv) {
  CLI::App app{"voxplore-map: map and reconstruct a recorded depth sequence (TUM RGB-D or 7-Scenes layout)"};
  std::string tum_dir, scenes_dir, config_path, camera_preset;
  MapToolConfig cli;
  double resolution = 0.0, depth_scale = 0.0;
  int frame_step = 0, max_frames = -1;
  bool no_recon = false, quiet = false;
  auto* tum = app.add_option("--tum", tum_dir, "a TUM RGB-D sequence folder (depth.txt, groundtruth.txt, depth/)");
  auto* seven = app.add_option("--7scenes", scenes_dir, "a 7-Scenes sequence folder (frame-NNNNNN.depth.png, .pose.txt)");
  tum->excludes(seven);
  app.add_option("--config", config_path, "a YAML file of settings (docs/outputs.md, voxplore-map)");
  app.add_option("--out", cli.out_dir, "output folder (created if missing)");
  app.add_option("--camera", camera_preset, "intrinsics preset: tum, tum_fr1, tum_fr2, tum_fr3, 7scenes");
  app.add_option("--depth-scale", depth_scale, "raw depth units per metre (TUM 5000, 7-Scenes 1000)");
  app.add_option("--resolution", resolution, "occupancy voxel edge in metres");
  app.add_option("--frame-step", frame_step, "use every N-th frame");
  app.add_option("--max-frames", max_frames, "integrate at most N frames (0: all)");
  app.add_flag("--no-reconstruction", no_recon, "skip the reconstruction TSDF and its mesh");
  app.add_flag("--quiet", quiet, "no progress bar");
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return 2;
  }
  try {
    if (tum_dir.empty() && scenes_dir.empty()) throw InvalidArgument("give a sequence: --tum DIR or --7scenes DIR");
    MapToolConfig cfg;
    cfg.out_dir = cli.out_dir;
    if (!scenes_dir.empty()) {
      // 7-Scenes defaults: its intrinsics, depth in millimetres, 65535 where there is no reading.
      cfg.layout = DatasetLayout::kSevenScenes;
      cfg.camera = cameraPreset("7scenes");
      cfg.decoding.depth_scale = 1000.0;
      cfg.decoding.invalid_raw = {0, 65535};
      cfg.dataset_dir = scenes_dir;
    } else {
      cfg.layout = DatasetLayout::kTum;
      cfg.camera = cameraPreset("tum");
      cfg.decoding.depth_scale = 5000.0;
      cfg.dataset_dir = tum_dir;
    }
    if (!config_path.empty()) {
      std::ifstream f(config_path);
      if (!f) throw Error("cannot read the config '" + config_path + "'");
      std::ostringstream s;
      s << f.rdbuf();
      const DatasetLayout given = cfg.layout;
      cfg = parseMapToolConfig(s.str(), config_path, cfg);
      if (cfg.layout != given) throw InvalidArgument(config_path + " says layout " + layoutName(cfg.layout) +
                                                     " but the sequence was given with --" + (given == DatasetLayout::kTum ? "tum" : "7scenes"));
    }
    if (!camera_preset.empty()) cfg.camera = cameraPreset(camera_preset);
    if (depth_scale != 0.0) cfg.decoding.depth_scale = depth_scale;
    if (resolution != 0.0) cfg.map.resolution_m = resolution;
    if (frame_step != 0) cfg.frame_step = frame_step;
    if (max_frames >= 0) cfg.max_frames = max_frames;
    if (no_recon) cfg.reconstruction = false;
    cfg.progress = !quiet;
    const MapToolResult r = runMapTool(cfg, stderr);
    const FrameCounts& c = r.frames;
    std::printf("%zu of %zu frames integrated (%zu missing, %zu unreadable, %zu of the wrong size, %zu without a pose, "
                "%zu with a non-rigid pose); %zu occupied voxels, %.2f m3 explored; mapping %.2f ms per frame "
                "(median), %.1f frames/s; outputs in %s\n",
                c.integrated, c.selected, c.missing, c.unreadable, c.wrong_size, c.no_pose, c.non_rigid_pose,
                r.occupied_voxels, r.explored_m3, r.mapping_ms_median, r.wall_s > 0 ? c.integrated / r.wall_s : 0.0,
                cfg.out_dir.c_str());
    return 0;
  } catch (const std::bad_alloc&) {
    std::fprintf(stderr, "voxplore-map: error: out of memory\n");
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "voxplore-map: error: %s\n", e.what());
    return 2;
  }
}
