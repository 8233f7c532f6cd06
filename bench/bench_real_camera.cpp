// Real-camera mapping cost, and voxplore-map's throughput.
//
//   bench_real_camera [--frames N] [--repeats R] [--sequence-frames S]
//
// 1. Per-frame DepthIntegrator time at 640 × 480 over the furnished-room tour (0.1 m voxels),
//    three cameras on the same frames and poses: the field-of-view preset of eq. 3.1 (square
//    pixels, centred principal point: the FLYBO path), a real camera given by its intrinsics
//    (fx ≠ fy, off-centre principal point, 0.3 m minimum range: the same arithmetic with two
//    focal lengths), and that camera with a Kinect-like lens (the per-pixel ray table). Runs
//    alternate between the cameras; per frame the fastest of R runs is kept.
//    Prints ms_per_frame_median_preset, _real, _distorted and the ratios real/preset and
//    distorted/preset.
// 2. voxplore-map on an S-frame TUM-layout sequence rendered here (default 300): frames per
//    second of the whole tool (PNG decoding, mapping and the 3 cm reconstruction), and of the
//    tool without the reconstruction.
#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "map_tool.hpp"
#include "sim/world/box_scenes.hpp"
#include "voxplore/core/depth_integrator.hpp"

using namespace voxplore;
using Clock = std::chrono::steady_clock;
namespace fs = std::filesystem;

namespace {

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

CameraConfig realCamera(bool lens) {
  CameraConfig c = CameraConfig::flybo();
  c.width_px = 640;
  c.height_px = 480;
  c.fx_px = 393.1;
  c.fy_px = 391.4;
  c.cx_px = 322.6;
  c.cy_px = 236.2;
  c.d_min_m = 0.3;
  c.d_max_m = 5.0;
  if (lens) c.distortion = BrownConrady{-0.28, 0.09, 0.0012, -0.0007, -0.012};
  return c;
}

struct Path {
  const char* name;
  PinholeCamera camera;
  std::vector<DepthImage> frames;
  std::vector<double> best;  // per frame, fastest run
  std::size_t valid = 0;
};

}  // namespace

int main(int argc, char** argv) {
  int n_frames = 60, repeats = 3, seq_frames = 300;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--frames") && i + 1 < argc) n_frames = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--repeats") && i + 1 < argc) repeats = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--sequence-frames") && i + 1 < argc) seq_frames = std::atoi(argv[++i]);
    else {
      std::fprintf(stderr, "usage: %s [--frames N] [--repeats R] [--sequence-frames S]\n", argv[0]);
      return 2;
    }
  }
  if (n_frames < 1 || repeats < 1 || seq_frames < 1) {
    std::fprintf(stderr, "--frames, --repeats and --sequence-frames must be at least 1\n");
    return 2;
  }
  const sim::BoxWorld world = sim::furnishedRoom();
  const std::vector<Transform> poses = sim::furnishedRoomTour(n_frames);
  // The preset with the real camera's fields of view, so that both see the same scene.
  const PinholeCamera real(realCamera(false));
  std::vector<Path> paths;
  paths.push_back({"preset", PinholeCamera(CameraConfig::fromFieldOfView(640, real.config().fovHorizontalRad(),
                                                                          real.config().fovVerticalRad(), 5.0)),
                   {}, {}, 0});
  paths.push_back({"real", real, {}, {}, 0});
  paths.push_back({"distorted", PinholeCamera(realCamera(true)), {}, {}, 0});
  for (Path& p : paths)
    for (const Transform& T : poses) p.frames.push_back(world.render(p.camera, T));

  const sim::Aabb box = sim::furnishedRoomMapBox(0.5);
  MapConfig cfg;
  cfg.box_min_W = box.min_W;
  cfg.box_max_W = box.max_W;
  cfg.resolution_m = 0.1;
  OccupancyMap map(cfg);
  DepthImage arrived;
  for (int rep = 0; rep < repeats; ++rep)
    for (Path& p : paths) {
      DepthIntegrator integrator(p.camera);
      map.reset();
      std::vector<double> run;
      p.valid = 0;
      for (std::size_t k = 0; k < poses.size(); ++k) {
        arrived = p.frames[k];  // the frame arrives (untimed)
        const auto t0 = Clock::now();
        const IntegrationStats st = integrator.integrate(arrived, poses[k], map);
        run.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
        p.valid += st.pixels_valid;
      }
      if (p.best.empty()) p.best = run;
      for (std::size_t k = 0; k < run.size(); ++k) p.best[k] = std::min(p.best[k], run[k]);
    }
  const double m0 = median(paths[0].best), m1 = median(paths[1].best), m2 = median(paths[2].best);
  std::printf("ms_per_frame_median_preset: %.3f\n", m0);
  std::printf("ms_per_frame_median_real: %.3f\n", m1);
  std::printf("ms_per_frame_median_distorted: %.3f\n", m2);
  std::printf("ratio_real_vs_preset: %.3f\n", m1 / m0);
  std::printf("ratio_distorted_vs_preset: %.3f\n", m2 / m0);
  for (const Path& p : paths)
    std::printf("%s: %dx%d, fx %.1f fy %.1f, valid pixels per frame %.0f\n", p.name, p.camera.width(),
                p.camera.height(), p.camera.fx(), p.camera.fy(), static_cast<double>(p.valid) / poses.size());
  std::printf("(%d frames of the furnished-room tour, 0.1 m voxels, fastest of %d runs per frame)\n", n_frames, repeats);

  // 2. voxplore-map on a rendered TUM-layout sequence.
  const fs::path dir = fs::temp_directory_path() / "voxplore_bench_tum";
  fs::remove_all(dir);
  fs::create_directories(dir / "depth");
  const PinholeCamera tum(maptool::cameraPreset("tum"));
  const std::vector<Transform> tour = sim::furnishedRoomTour(seq_frames);
  {
    std::ofstream depth(dir / "depth.txt"), gt(dir / "groundtruth.txt");
    cv::Mat m(tum.height(), tum.width(), CV_16UC1);
    for (int k = 0; k < seq_frames; ++k) {
      const DepthImage d = world.render(tum, tour[k]);
      for (int v = 0; v < tum.height(); ++v)
        for (int u = 0; u < tum.width(); ++u) {
          const float z = d.at(u, v);
          m.at<std::uint16_t>(v, u) = z > 0.0f ? static_cast<std::uint16_t>(std::lround(z * 5000.0)) : 0;
        }
      char name[32], stamp[32];
      std::snprintf(name, sizeof name, "depth/%05d.png", k);
      std::snprintf(stamp, sizeof stamp, "%.6f", 1000.0 + k / 30.0);
      cv::imwrite((dir / name).string(), m);
      depth << stamp << ' ' << name << '\n';
      const Eigen::Quaterniond q(tour[k].linear());
      const Vec3 t = tour[k].translation();
      gt << stamp << ' ' << t.x() << ' ' << t.y() << ' ' << t.z() << ' ' << q.x() << ' ' << q.y() << ' ' << q.z() << ' '
         << q.w() << '\n';
    }
  }
  for (const bool recon : {true, false}) {
    maptool::MapToolConfig c;
    c.layout = maptool::DatasetLayout::kTum;
    c.dataset_dir = dir.string();
    c.out_dir = (dir / "out").string();
    c.camera = maptool::cameraPreset("tum");
    c.map.resolution_m = 0.05;
    c.reconstruction = recon;
    c.progress = false;
    const maptool::MapToolResult r = maptool::runMapTool(c, nullptr);
    std::printf("map_tool_frames_per_s%s: %.1f\n", recon ? "" : "_no_reconstruction", r.frames.integrated / r.wall_s);
    std::printf("  %zu frames in %.2f s: decode %.2f ms, mapping %.2f ms (p90 %.2f), reconstruction %.2f ms per frame "
                "(medians); %zu occupied voxels of 5 cm, %zu mesh triangles\n",
                r.frames.integrated, r.wall_s, r.decode_ms_median, r.mapping_ms_median, r.mapping_ms_p90,
                r.recon_ms_median, r.occupied_voxels, r.mesh_triangles);
  }
  fs::remove_all(dir);
  return 0;
}
