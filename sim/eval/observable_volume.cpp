#include "sim/eval/observable_volume.hpp"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "sim/world/cache_key.hpp"
#include "sim/world/scene_checks.hpp"
#include "voxplore/core/error.hpp"
#include "voxplore/core/grid_geometry.hpp"

namespace voxplore::sim {

std::string defaultCacheDir() {
  if (const char* d = std::getenv("VOXPLORE_CACHE_DIR"); d && *d) return d;
  if (const char* d = std::getenv("XDG_CACHE_HOME"); d && *d) return std::string(d) + "/voxplore";
  if (const char* d = std::getenv("HOME"); d && *d) return std::string(d) + "/.cache/voxplore";
  return "";
}

namespace {

constexpr char kObservableMagic[8] = {'V', 'X', 'P', 'L', 'O', 'B', 'S', '1'};

/// Cache file: magic, dims (3 × int32), reachable and surface m³ (2 × double), the number of
/// runs (uint64), then run lengths (uint32) alternating 0-runs and 1-runs, starting with 0s.
bool readObservableCache(const std::string& path, ObservableVolume* v) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return false;
  char magic[8];
  std::int32_t dims[3];
  double rm3 = 0.0, sm3 = 0.0;
  std::uint64_t runs = 0;
  in.read(magic, 8);
  in.read(reinterpret_cast<char*>(dims), sizeof dims);
  in.read(reinterpret_cast<char*>(&rm3), sizeof rm3);
  in.read(reinterpret_cast<char*>(&sm3), sizeof sm3);
  in.read(reinterpret_cast<char*>(&runs), sizeof runs);
  if (!in || std::memcmp(magic, kObservableMagic, 8) != 0) return false;
  const double total = static_cast<double>(dims[0]) * dims[1] * dims[2];
  if (dims[0] <= 0 || dims[1] <= 0 || dims[2] <= 0 || total > 2147483647.0 || runs > total + 1) return false;
  std::vector<std::uint32_t> len(static_cast<std::size_t>(runs));
  in.read(reinterpret_cast<char*>(len.data()), static_cast<std::streamsize>(len.size() * sizeof(std::uint32_t)));
  if (!in) return false;
  std::vector<std::uint8_t> mask;
  mask.reserve(static_cast<std::size_t>(total));
  std::size_t count = 0;
  for (std::size_t r = 0; r < len.size(); ++r) {
    if (mask.size() + len[r] > total) return false;
    mask.insert(mask.end(), len[r], static_cast<std::uint8_t>(r & 1));
    if (r & 1) count += len[r];
  }
  if (mask.size() != total) return false;
  v->dims = {dims[0], dims[1], dims[2]};
  v->mask = std::move(mask);
  v->count = count;
  v->reachable_m3 = rm3;
  v->surface_m3 = sm3;
  v->total_m3 = rm3 + sm3;
  return true;
}

void writeObservableCache(const std::string& cache_dir, const std::string& path, const ObservableVolume& v) {
  std::error_code ec;
  std::filesystem::create_directories(cache_dir, ec);
  std::vector<std::uint32_t> len;
  std::uint8_t cur = 0;
  std::uint32_t run = 0;
  for (std::uint8_t m : v.mask) {
    if (m != cur) {
      len.push_back(run);
      run = 0;
      cur = m;
    }
    ++run;
  }
  len.push_back(run);
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary);
    const std::int32_t dims[3] = {v.dims[0], v.dims[1], v.dims[2]};
    const std::uint64_t runs = len.size();
    out.write(kObservableMagic, 8);
    out.write(reinterpret_cast<const char*>(dims), sizeof dims);
    out.write(reinterpret_cast<const char*>(&v.reachable_m3), sizeof v.reachable_m3);
    out.write(reinterpret_cast<const char*>(&v.surface_m3), sizeof v.surface_m3);
    out.write(reinterpret_cast<const char*>(&runs), sizeof runs);
    out.write(reinterpret_cast<const char*>(len.data()), static_cast<std::streamsize>(len.size() * sizeof(std::uint32_t)));
    if (!out) return;
  }
  std::filesystem::rename(tmp, path, ec);  // atomic: a concurrent run reads all or nothing
}

}  // namespace

ObservableVolume computeObservableVolume(const Scene& scene, const TriangleMesh& mesh, double resolution_m,
                                         const std::string& cache_dir) {
  Fnv1a key;
  const std::uint32_t kVersion = 3;  // bump when the computation changes
  key.bytes(&kVersion, sizeof kVersion);
  addSceneGeometry(&key, scene, mesh);
  key.value(resolution_m);
  char name[64];
  std::snprintf(name, sizeof name, "observable-%016llx.bin", static_cast<unsigned long long>(key.h));
  const std::string path = cache_dir.empty() ? "" : (std::filesystem::path(cache_dir) / name).string();

  // The map's grid (OccupancyMap): origin at the box minimum, ceil(size / r) voxels per axis.
  MapConfig mc;
  mc.box_min_W = scene.box.min_W;
  mc.box_max_W = scene.box.max_W;
  mc.resolution_m = resolution_m;
  const GridGeometry grid = GridGeometry::covering(mc);
  const std::array<int, 3> map_dims = {grid.dims().x(), grid.dims().y(), grid.dims().z()};

  ObservableVolume v;
  if (!path.empty() && readObservableCache(path, &v) && v.dims == map_dims) {
    v.from_cache = true;
    return v;
  }
  v = ObservableVolume{};

  SurfaceVoxels vox(scene.box, resolution_m);
  if (vox.dims() != map_dims)
    throw InvalidArgument("scene '" + scene.name + "': the voxel grids of the map and of the observable volume differ");
  vox.addMesh(mesh);
  const FloodFill fill = floodFillFree(vox, scene.start.p_W, 0);
  if (!fill.seed_free)
    throw InvalidArgument("scene '" + scene.name + "': the start voxel is not free at " +
                          std::to_string(resolution_m) + " m voxels");
  const auto& d = vox.dims();
  v.dims = d;
  v.mask.assign(vox.size(), 0);
  for (int k = 0; k < d[2]; ++k)
    for (int j = 0; j < d[1]; ++j)
      for (int i = 0; i < d[0]; ++i) {
        const std::size_t idx = vox.index(i, j, k);
        if (fill.reached[idx]) {
          v.reachable_m3 += vox.volumeInBox(i, j, k);
          v.mask[idx] = 1;
          continue;
        }
        if (!vox.occupied(i, j, k)) continue;
        // A surface voxel touches reached free space by a face, an edge or a corner (room
        // edges and corners bound it too).
        bool touches = false;
        for (int dz = -1; dz <= 1 && !touches; ++dz)
          for (int dy = -1; dy <= 1 && !touches; ++dy)
            for (int dx = -1; dx <= 1 && !touches; ++dx) {
              const int x = i + dx, y = j + dy, z = k + dz;
              if (x < 0 || y < 0 || z < 0 || x >= d[0] || y >= d[1] || z >= d[2]) continue;
              touches = fill.reached[vox.index(x, y, z)] != 0;
            }
        if (touches) {
          v.surface_m3 += vox.volumeInBox(i, j, k);
          v.mask[idx] = 1;
        }
      }
  v.total_m3 = v.reachable_m3 + v.surface_m3;
  v.count = static_cast<std::size_t>(std::count(v.mask.begin(), v.mask.end(), std::uint8_t{1}));
  if (!path.empty()) writeObservableCache(cache_dir, path, v);
  return v;
}

}  // namespace voxplore::sim
