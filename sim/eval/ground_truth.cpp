#include "sim/eval/ground_truth.hpp"

#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <unordered_map>

#include "sim/sensors/depth_camera.hpp"
#include "sim/world/cache_file.hpp"
#include "sim/world/cache_key.hpp"
#include "sim/world/scene_checks.hpp"
#include "voxplore/core/error.hpp"
#include "voxplore/core/validation.hpp"

namespace voxplore::sim {

namespace {


// Cache payload (in the envelope of sim/world/cache_file.hpp): point count n (uint64),
// viewpoints (uint64), 1 cm cells (uint64), last batch's new fraction (double), saturated
// (uint8), then n × 3 float coordinates (world metres).
constexpr char kMagic[8] = {'V', 'X', 'P', 'L', 'G', 'T', 'P', 'T'};
constexpr std::uint32_t kFormat = 2;
constexpr std::uint64_t kMaxPoints = 1ull << 28;  // 3.2 GB of coordinates
constexpr std::uint64_t kFixedBytes = 8 + 8 + 8 + 8 + 1;

bool readCache(const std::string& path, GroundTruth* gt) {
  std::vector<unsigned char> payload;
  if (!readCacheFile(path, kMagic, kFormat, kFixedBytes + 12 * kMaxPoints, &payload)) return false;
  return parseGroundTruthCachePayload(payload.data(), payload.size(), gt);
}

void writeCache(const std::string& dir, const std::string& path, const GroundTruth& gt) {
  PayloadWriter w;
  w.bytes.reserve(kFixedBytes + 12 * gt.points.size());
  w.put(static_cast<std::uint64_t>(gt.points.size()));
  w.put(static_cast<std::uint64_t>(gt.viewpoints));
  w.put(static_cast<std::uint64_t>(gt.cells_1cm));
  w.put(gt.last_batch_new_fraction);
  w.put(static_cast<std::uint8_t>(gt.saturated ? 1 : 0));
  for (const Vec3& p : gt.points)
    for (int a = 0; a < 3; ++a) w.put(static_cast<float>(p[a]));
  writeCacheFile(dir, path, kMagic, kFormat, w.bytes);
}

}  // namespace

bool parseGroundTruthCachePayload(const unsigned char* data, std::size_t size, GroundTruth* gt) {
  PayloadReader in(data, size);
  std::uint64_t n = 0, viewpoints = 0, cells = 0;
  double frac = 0.0;
  std::uint8_t saturated = 0;
  if (!in.get(&n) || !in.get(&viewpoints) || !in.get(&cells) || !in.get(&frac) || !in.get(&saturated)) return false;
  // The count is checked against the bytes present before anything is allocated.
  if (n > kMaxPoints || in.remaining() != 12 * n || saturated > 1 || !(frac >= 0.0 && frac <= 1.0)) return false;
  GroundTruth out;
  out.points.resize(static_cast<std::size_t>(n));
  for (Vec3& p : out.points)
    for (int a = 0; a < 3; ++a) {
      float c = 0.0f;
      in.get(&c);
      if (!std::isfinite(c)) return false;
      p[a] = c;
    }
  out.viewpoints = static_cast<std::size_t>(viewpoints);
  out.cells_1cm = static_cast<std::size_t>(cells);
  out.last_batch_new_fraction = frac;
  out.saturated = saturated != 0;
  *gt = std::move(out);
  return true;
}

void GroundTruthConfig::validate() const {
  requireInRange("ground_truth", "cell_m", cell_m, 1e-3, 0.5);
  requireInRange("ground_truth", "tau_m", tau_m, cell_m, 1.0);
  if (std::abs(tau_m / cell_m - std::round(tau_m / cell_m)) > 1e-9 || std::round(tau_m / cell_m) != 2.0)
    throw InvalidArgument("ground truth: tau_m must be twice cell_m (each τ cell holds 2 × 2 × 2 accumulation cells)");
  requireInRange("ground_truth", "viewpoint_voxel_m", viewpoint_voxel_m, 0.05, 2.0);
  requireInRange("ground_truth", "viewpoints_per_batch", viewpoints_per_batch, 1, 10000);
  requireInRange("ground_truth", "max_batches", max_batches, 1, 10000);
  requireInRange("ground_truth", "saturation_fraction", saturation_fraction, 0.0, 1.0);
  requireInRange("ground_truth", "yaw_steps", yaw_steps, 1, 360);
  requireInRange("ground_truth", "pixel_stride", pixel_stride, 1, 64);
  requireInRange("ground_truth", "render_threads", render_threads, 1, 256);
  if (std::isnan(viewpoint_min_z_m) || std::isnan(viewpoint_max_z_m) || !(viewpoint_min_z_m < viewpoint_max_z_m))
    throw InvalidArgument("ground truth: viewpoint heights [" + std::to_string(viewpoint_min_z_m) + ", " +
                          std::to_string(viewpoint_max_z_m) + "] m are not an interval (min < max)");
}

GroundTruth computeGroundTruth(const Scene& scene, const TriangleMesh& mesh, const CameraConfig& camera_cfg,
                               const GroundTruthConfig& cfg, const std::string& cache_dir) {
  cfg.validate();
  Fnv1a key;
  const std::uint32_t kVersion = 2;  // bump when the computation changes (2: watertight rays)
  key.value(kVersion);
  addSceneGeometry(&key, scene, mesh);
  key.value(camera_cfg.width_px);
  key.value(camera_cfg.fovHorizontalRad());
  key.value(camera_cfg.fovVerticalRad());
  key.value(camera_cfg.d_max_m);
  if (!camera_cfg.isFieldOfViewPreset() || camera_cfg.d_min_m != 0.0) {
    // A camera given by its intrinsics: all of them (a preset keeps its former key).
    key.value(camera_cfg.height_px);
    for (double v : {camera_cfg.fx_px, camera_cfg.fy_px, camera_cfg.cx_px, camera_cfg.cy_px, camera_cfg.d_min_m,
                     camera_cfg.distortion.k1, camera_cfg.distortion.k2, camera_cfg.distortion.p1,
                     camera_cfg.distortion.p2, camera_cfg.distortion.k3})
      key.value(v);
  }
  key.value(cfg.cell_m);
  key.value(cfg.tau_m);
  key.value(cfg.viewpoint_voxel_m);
  key.value(cfg.viewpoints_per_batch);
  key.value(cfg.max_batches);
  key.value(cfg.saturation_fraction);
  key.value(cfg.yaw_steps);
  key.value(cfg.pixel_stride);
  key.value(cfg.seed);
  // Only a restricted height band enters the key: the unrestricted default keeps its cache.
  if (std::isfinite(cfg.viewpoint_min_z_m)) key.value(cfg.viewpoint_min_z_m);
  if (std::isfinite(cfg.viewpoint_max_z_m)) key.value(cfg.viewpoint_max_z_m + 1e6);
  char name[64];
  std::snprintf(name, sizeof name, "groundtruth-%016llx.bin", static_cast<unsigned long long>(key.h));
  const std::string path = cache_dir.empty() ? "" : (std::filesystem::path(cache_dir) / name).string();
  GroundTruth gt;
  if (!path.empty() && readCache(path, &gt)) {
    gt.from_cache = true;
    return gt;
  }
  gt = GroundTruth{};

  // Viewpoints: centres of the free voxels a drone-sized body reaches from the start.
  SurfaceVoxels vox(scene.box, cfg.viewpoint_voxel_m);
  vox.addMesh(mesh);
  const FloodFill fill = floodFillFree(vox, scene.start.p_W, 1);
  std::vector<Vec3> candidates;
  const auto& d = vox.dims();
  for (int k = 0; k < d[2]; ++k)
    for (int j = 0; j < d[1]; ++j)
      for (int i = 0; i < d[0]; ++i)
        if (fill.reached[vox.index(i, j, k)]) {
          const Vec3 p = vox.centre(i, j, k);
          if (p.z() >= cfg.viewpoint_min_z_m && p.z() <= cfg.viewpoint_max_z_m) candidates.push_back(p);
        }
  if (candidates.empty())
    throw InvalidArgument("ground truth of scene '" + scene.name + "': no viewpoint reachable from the start" +
                          (std::isfinite(cfg.viewpoint_min_z_m) || std::isfinite(cfg.viewpoint_max_z_m)
                               ? " between z = " + std::to_string(cfg.viewpoint_min_z_m) + " and " +
                                     std::to_string(cfg.viewpoint_max_z_m) + " m"
                               : std::string()));

  const PinholeCamera camera(camera_cfg);
  const DepthCamera renderer(mesh, camera, cfg.render_threads);
  std::mt19937_64 rng(cfg.seed);
  // Occupied 1 cm cells, grouped by their τ cell: a bit mask of the 8 children.
  std::unordered_map<std::uint64_t, std::uint8_t> cells;
  std::size_t seen = 0;
  DepthImage depth;
  const double c = cfg.cell_m;
  for (int batch = 0; batch < cfg.max_batches; ++batch) {
    std::size_t added = 0;
    for (int n = 0; n < cfg.viewpoints_per_batch; ++n) {
      const Vec3 p = candidates[rng() % candidates.size()];
      ++gt.viewpoints;
      for (int y = 0; y < cfg.yaw_steps; ++y) {
        const Transform T_WC = cameraPose(p, 2.0 * 3.14159265358979323846 * y / cfg.yaw_steps);
        renderer.render(T_WC, &depth);
        for (int v = 0; v < depth.height(); v += cfg.pixel_stride)
          for (int u = 0; u < depth.width(); u += cfg.pixel_stride) {
            const float z = depth.at(u, v);
            if (!(z > 0.0f)) continue;
            const Vec3 q = T_WC * camera.backProject(u, v, z);
            const std::int64_t x1 = static_cast<std::int64_t>(std::floor(q.x() / c));
            const std::int64_t y1 = static_cast<std::int64_t>(std::floor(q.y() / c));
            const std::int64_t z1 = static_cast<std::int64_t>(std::floor(q.z() / c));
            auto floor2 = [](std::int64_t a) { return a >= 0 ? a / 2 : -((-a + 1) / 2); };
            const std::int64_t px = floor2(x1), py = floor2(y1), pz = floor2(z1);
            const int bit = static_cast<int>((x1 - 2 * px) + 2 * (y1 - 2 * py) + 4 * (z1 - 2 * pz));
            std::uint8_t& mask = cells[packCell(px, py, pz)];
            if (!(mask & (1u << bit))) {
              mask = static_cast<std::uint8_t>(mask | (1u << bit));
              ++added;
            }
          }
      }
    }
    seen += added;
    gt.last_batch_new_fraction = seen > 0 ? static_cast<double>(added) / static_cast<double>(seen) : 1.0;
    if (batch > 0 && gt.last_batch_new_fraction < cfg.saturation_fraction) {
      gt.saturated = true;
      break;
    }
  }
  gt.cells_1cm = seen;
  // Mean of the occupied 1 cm cell centres of every τ cell, in a fixed order.
  std::vector<std::pair<std::uint64_t, std::uint8_t>> sorted(cells.begin(), cells.end());
  std::sort(sorted.begin(), sorted.end());
  gt.points.reserve(sorted.size());
  for (const auto& [k, mask] : sorted) {
    std::int64_t px, py, pz;
    unpackCell(k, &px, &py, &pz);
    Vec3 sum = Vec3::Zero();
    int n = 0;
    for (int b = 0; b < 8; ++b)
      if (mask & (1u << b)) {
        sum += (Vec3(2 * px + (b & 1), 2 * py + ((b >> 1) & 1), 2 * pz + ((b >> 2) & 1)) + Vec3::Constant(0.5)) * c;
        ++n;
      }
    gt.points.push_back(sum / n);
  }
  if (!path.empty()) writeCache(cache_dir, path, gt);
  return gt;
}

}  // namespace voxplore::sim
