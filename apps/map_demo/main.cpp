// voxplore-map-demo: flies a camera through a synthetic furnished room, builds the occupancy
// map and distance field, writes them out and prints volume and timing.
#include <CLI/CLI.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "sim/world/box_scenes.hpp"
#include "voxplore/core/depth_integrator.hpp"
#include "voxplore/core/distance_field.hpp"
#include "voxplore/core/error.hpp"
#include "voxplore/core/map_io.hpp"

using namespace voxplore;
using Clock = std::chrono::steady_clock;

namespace {
double msSince(Clock::time_point t0) { return std::chrono::duration<double, std::milli>(Clock::now() - t0).count(); }
double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[v.size() / 2];
}
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"voxplore map demo: integrate synthetic depth frames of a furnished room into the occupancy map"};
  std::string out_dir = "out/map_demo";
  int n_frames = 120;
  double resolution = 0.1;
  double edf_clip = 1.0;
  app.add_option("--out", out_dir, "output folder (created if missing)");
  app.add_option("--frames", n_frames, "number of depth frames along the tour")->check(CLI::Range(1, 100000));
  app.add_option("--resolution", resolution, "voxel edge in metres")->check(CLI::Range(0.02, 1.0));
  app.add_option("--edf-clip", edf_clip, "distance field clip in metres")->check(CLI::Range(0.1, 10.0));
  CLI11_PARSE(app, argc, argv);

  try {
    std::error_code ec;
    std::filesystem::create_directories(out_dir, ec);
    if (ec || !std::filesystem::is_directory(out_dir)) {
      std::fprintf(stderr, "error: cannot create output folder '%s': %s\n", out_dir.c_str(), ec.message().c_str());
      return 1;
    }
    const sim::BoxWorld world = sim::furnishedRoom();
    const PinholeCamera camera(CameraConfig::flybo());
    const sim::Aabb box = sim::furnishedRoomMapBox(0.5);
    MapConfig cfg;
    cfg.box_min_W = box.min_W;
    cfg.box_max_W = box.max_W;
    cfg.resolution_m = resolution;
    OccupancyMap map(cfg);
    DepthIntegrator integrator(camera);
    DistanceField edf(edf_clip);

    std::printf("map: %d x %d x %d voxels of %.2f m (%.1f MB), camera %dx%d, fx = %.1f px, d_max %.1f m\n",
                map.dims().x(), map.dims().y(), map.dims().z(), resolution,
                map.numVoxels() * sizeof(Voxel) / 1e6, camera.width(), camera.height(), camera.fx(),
                camera.dMax());
    const std::vector<Transform> tour = sim::furnishedRoomTour(n_frames);
    std::vector<double> ms_integrate, ms_edf;
    std::ofstream csv(out_dir + "/frames.csv");
    csv << "frame,integrate_ms,explored_m3,occupied,frontiers,hit_voxels,band_updates,projection_updates\n";
    for (int k = 0; k < n_frames; ++k) {
      const DepthImage depth = world.render(camera, tour[k]);
      const auto t0 = Clock::now();
      const IntegrationStats st = integrator.integrate(depth, tour[k], map);
      ms_integrate.push_back(msSince(t0));
      if (k % 10 == 9 || k == n_frames - 1) {  // 20 Hz frames: a distance field every 0.5 s
        const auto t1 = Clock::now();
        edf.update(map);
        ms_edf.push_back(msSince(t1));
      }
      csv << k << ',' << ms_integrate.back() << ',' << map.exploredVolume_m3() << ',' << map.numOccupied() << ','
          << map.numFrontiers() << ',' << st.hit_voxels << ',' << st.band_updates << ',' << st.projection_updates
          << '\n';
      if (k % 20 == 0 || k == n_frames - 1)
        std::printf("frame %4d  explored %7.2f m3  occupied %7zu  frontiers %6zu  %.2f ms\n", k,
                    map.exploredVolume_m3(), map.numOccupied(), map.numFrontiers(), ms_integrate.back());
    }
    const std::size_t n_occ = writeVoxelsPly(map, VoxelSelection::kOccupied, out_dir + "/occupied.ply");
    const std::size_t n_front = writeVoxelsPly(map, VoxelSelection::kFrontier, out_dir + "/frontiers.ply");
    saveMap(map, out_dir + "/map.vxm");
    const auto t2 = Clock::now();
    edf.computeFull(map);
    const double ms_full = msSince(t2);
    std::size_t near = 0;
    for (std::size_t i = 0; i < map.numVoxels(); ++i)
      near += map.voxel(i).state == VoxelState::kFree && edf.distance(i) < 0.3f;

    const sim::Aabb room = world.room();
    const double room_m3 = (room.max_W - room.min_W).prod();
    std::printf("\nexplored volume: %.2f m3 (room %.1f m3), occupied %zu, free %zu, frontiers %zu\n",
                map.exploredVolume_m3(), room_m3, map.numOccupied(), map.numFree(), map.numFrontiers());
    std::printf("integration: median %.2f ms/frame, max %.2f ms (%d frames, one thread)\n", median(ms_integrate),
                *std::max_element(ms_integrate.begin(), ms_integrate.end()), n_frames);
    std::printf("distance field: incremental median %.2f ms, full %.2f ms; %zu free voxels closer than 0.3 m to "
                "an obstacle\n", median(ms_edf), ms_full, near);
    std::printf("wrote %s/occupied.ply (%zu points), %s/frontiers.ply (%zu points), %s/map.vxm, %s/frames.csv\n",
                out_dir.c_str(), n_occ, out_dir.c_str(), n_front, out_dir.c_str(), out_dir.c_str());
  } catch (const Error& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
  return 0;
}
