// Map update speed: voxplore's DepthIntegrator vs OctoMap 1.9 insertPointCloud on the same
// sequence of synthetic 600 × 450 depth frames (0.1 m voxels, 5 m range), single thread.
//
//   bench_map_update [--frames N] [--repeats R] [--no-octomap]
//
// Prints, one per line: ms_per_frame_median, octomap_ms_per_frame_median,
// octomap_discretized_ms_per_frame_median, ratio_vs_octomap, ratio_vs_octomap_discretized,
// then informative lines. Frames are rendered beforehand; each is copied into the input buffer
// just before its timed update (for both libraries), as a frame arrives from a driver.
#include <octomap/octomap.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "sim/world/box_scenes.hpp"
#include "voxplore/core/depth_integrator.hpp"

using namespace voxplore;
using Clock = std::chrono::steady_clock;

namespace {

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

double msSince(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

// Per frame, the fastest of `repeats` runs of the whole sequence, each on a fresh map: this
// machine is a shared VM whose wall time jitters; the minimum is the repeatable figure.
void keepMin(std::vector<double>& best, const std::vector<double>& run) {
  if (best.empty()) best = run;
  for (std::size_t k = 0; k < run.size(); ++k) best[k] = std::min(best[k], run[k]);
}

std::vector<double> runOctomap(const std::vector<octomap::Pointcloud>& clouds, const std::vector<Transform>& poses,
                               bool discretize, std::size_t* leaves) {
  octomap::OcTree tree(0.1);
  std::vector<double> ms;
  for (std::size_t k = 0; k < clouds.size(); ++k) {
    const Vec3 o = poses[k].translation();
    const octomap::Pointcloud cloud = clouds[k];  // the frame arrives (untimed), as for voxplore
    const auto t0 = Clock::now();
    tree.insertPointCloud(cloud, octomap::point3d(o.x(), o.y(), o.z()), 5.0, false, discretize);
    ms.push_back(msSince(t0));
  }
  *leaves = tree.getNumLeafNodes();
  return ms;
}

}  // namespace

int main(int argc, char** argv) {
  int n_frames = 60;
  int repeats = 3;
  bool with_octomap = true;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--frames") && i + 1 < argc) {
      n_frames = std::atoi(argv[++i]);
    } else if (!std::strcmp(argv[i], "--repeats") && i + 1 < argc) {
      repeats = std::max(1, std::atoi(argv[++i]));
    } else if (!std::strcmp(argv[i], "--no-octomap")) {
      with_octomap = false;  // voxplore figures only (quick profiling)
    } else {
      std::fprintf(stderr, "usage: %s [--frames N] [--repeats R] [--no-octomap]   (N >= 1, default 60; R default 3)\n", argv[0]);
      return 2;
    }
  }
  if (n_frames < 1) {
    std::fprintf(stderr, "--frames must be at least 1\n");
    return 2;
  }

  const sim::BoxWorld world = sim::furnishedRoom();
  const PinholeCamera camera(CameraConfig::flybo());
  const std::vector<Transform> poses = sim::furnishedRoomTour(n_frames);
  std::vector<DepthImage> frames;
  std::vector<octomap::Pointcloud> clouds(poses.size());
  std::size_t n_points = 0;
  for (std::size_t k = 0; k < poses.size(); ++k) {
    frames.push_back(world.render(camera, poses[k]));
    // OctoMap gets the same valid pixels as world points (prepared outside the timing).
    const DepthImage& img = frames.back();
    for (int v = 0; v < img.height(); ++v)
      for (int u = 0; u < img.width(); ++u) {
        const float d = img.at(u, v);
        if (d <= 0.0f) continue;
        const Vec3 p = poses[k] * camera.backProject(u, v, d);
        clouds[k].push_back(static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z()));
      }
    n_points += clouds[k].size();
  }

  const sim::Aabb box = sim::furnishedRoomMapBox(0.5);
  MapConfig cfg;
  cfg.box_min_W = box.min_W;
  cfg.box_max_W = box.max_W;
  cfg.resolution_m = 0.1;
  DepthIntegrator integrator(camera);
  std::vector<double> ms, t_pixel, t_band, t_proj, t_front;
  std::size_t band = 0, proj = 0, hits = 0;
  OccupancyMap map(cfg);
  DepthImage arrived;
  for (int rep = 0; rep < repeats; ++rep) {
    map.reset();
    std::vector<double> run, r_pixel, r_band, r_proj, r_front;
    band = proj = hits = 0;
    for (std::size_t k = 0; k < frames.size(); ++k) {
      // The frame arrives in memory (untimed), as it does from a sensor driver or a renderer
      // just before integration; OctoMap's clouds get the same treatment.
      arrived = frames[k];
      const auto t0 = Clock::now();
      const IntegrationStats st = integrator.integrate(arrived, poses[k], map);
      run.push_back(msSince(t0));
      band += st.band_updates;
      proj += st.projection_updates;
      hits += st.hit_voxels;
      r_pixel.push_back(st.pixel_ms);
      r_band.push_back(st.band_ms);
      r_proj.push_back(st.projection_ms);
      r_front.push_back(st.frontier_ms);
    }
    keepMin(ms, run);
    keepMin(t_pixel, r_pixel);
    keepMin(t_band, r_band);
    keepMin(t_proj, r_proj);
    keepMin(t_front, r_front);
  }

  std::size_t leaves = 0, leaves_disc = 0;
  std::vector<double> oct{0.0}, oct_disc{0.0};
  if (with_octomap) {
    oct.clear();
    oct_disc.clear();
    for (int rep = 0; rep < repeats; ++rep) {
      keepMin(oct, runOctomap(clouds, poses, false, &leaves));
      keepMin(oct_disc, runOctomap(clouds, poses, true, &leaves_disc));
    }
  }

  const double x = median(ms), y = median(oct), z = median(oct_disc);
  std::printf("ms_per_frame_median: %.3f\n", x);
  std::printf("octomap_ms_per_frame_median: %.3f\n", y);
  std::printf("octomap_discretized_ms_per_frame_median: %.3f\n", z);
  std::printf("ratio_vs_octomap: %.1f\n", y / x);
  std::printf("ratio_vs_octomap_discretized: %.1f\n", z / x);
  std::printf("frames: %zu of %dx%d, valid points per frame (mean): %.0f; per-frame time = fastest of %d runs\n",
              frames.size(), camera.width(), camera.height(), static_cast<double>(n_points) / frames.size(), repeats);
  std::printf("voxplore: ms_per_frame_max %.3f, explored %.2f m3, occupied %zu, frontiers %zu, per frame: hit voxels "
              "%.0f, band updates %.0f, projection updates %.0f\n",
              *std::max_element(ms.begin(), ms.end()), map.exploredVolume_m3(), map.numOccupied(), map.numFrontiers(),
              static_cast<double>(hits) / frames.size(), static_cast<double>(band) / frames.size(),
              static_cast<double>(proj) / frames.size());
  std::printf("voxplore steps, median ms: pixels %.3f, band (a) %.3f, projection (b) %.3f, frontiers (c) %.3f\n",
              median(t_pixel), median(t_band), median(t_proj), median(t_front));
  std::printf("octomap: leaves %zu (discretized: %zu)\n", leaves, leaves_disc);
  return 0;
}
