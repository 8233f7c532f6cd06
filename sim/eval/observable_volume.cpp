// Observable volume: reachable poses (an exact Euclidean clearance test and a flood fill),
// then what a camera at one of them sees (lines of sight walked voxel by voxel).
//
// Reachable poses. The clearance of a free voxel is the Euclidean distance from its centre to
// the nearest occupied voxel centre, from the exact squared distance transform of the ground
// truth (Felzenszwalb & Huttenlocher, "Distance transforms of sampled functions", Theory of
// Computing 8, 2012, §2.1: the 3D transform is three 1D passes, each the lower envelope of the
// parabolas rooted at the samples). Values are clipped at cap = (radius in voxels)² + 1:
// min(·, cap) commutes with every pass (a term that is >= cap stays >= cap after adding a
// square), so starting free voxels at cap instead of +inf gives min(d², cap) exactly, and
// the test d² >= radius² only needs values below the cap.
//
// Visibility. A line of sight from an interior pose to a voxel that is not a pose leaves the
// pose region through a last pose B, whose next voxel along the line is a face neighbour that
// is not a pose; the rest of the line is a line of sight from B, pointing out of the region
// through that face. So rays are cast only from boundary poses, and only in the directions
// that point out through one of their non-pose faces. Two samplings make it affordable, and
// make the visible part an estimate that can miss voxels seen only through narrow gaps:
//  * poses: one boundary pose per lattice_voxels³ block (the first in scan order), 2 voxels
//    per axis unless that gives more than kMaxObservabilityRays / kMinDirections poses, when
//    the block grows until it does not. A boundary is a surface, so a 2³ block keeps about one
//    pose in four of it;
//  * directions: rings of constant elevation from -fov_v/2 to +fov_v/2 (both included), each
//    ring ceil(2π cos(el) / step) azimuths, at the step resolution / d_max_m: adjacent rays are
//    at most one voxel apart at the camera's range. If sampled poses × directions exceeds
//    kMaxObservabilityRays, the step grows by 2 % at a time until it does not (so the rays cast
//    never exceed that bound). Each pose turns its azimuths by its own offset (a golden-ratio
//    sequence), so that nearby poses interleave their rays instead of repeating them.
// The range is the Euclidean length of the line, d_max_m (the camera's z-depth limit would
// allow d_max_m / cos(elevation) at the image centre column: the Euclidean range is the
// conservative reading).
#include "sim/eval/observable_volume.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>

#include "sim/world/cache_file.hpp"
#include "sim/world/cache_key.hpp"
#include "sim/world/scene_checks.hpp"
#include "voxplore/core/error.hpp"
#include "voxplore/core/grid_geometry.hpp"
#include "voxplore/core/memory_budget.hpp"
#include "voxplore/core/validation.hpp"
#include "voxplore/core/voxel_ray_walk.hpp"

namespace voxplore::sim {

std::string defaultCacheDir() {
  if (const char* d = std::getenv("VOXPLORE_CACHE_DIR"); d && *d) return d;
  if (const char* d = std::getenv("XDG_CACHE_HOME"); d && *d) return std::string(d) + "/voxplore";
  if (const char* d = std::getenv("HOME"); d && *d) return std::string(d) + "/.cache/voxplore";
  return "";
}

namespace {

constexpr double kPi = 3.14159265358979323846;

// The simulator's default planning clearance beyond the collision radius
// (sim/sitl/run_config.hpp: planning_margin_voxels, tracking_margin_m).
constexpr double kDefaultPlanningMarginVoxels = 1.5;
constexpr double kDefaultTrackingMarginM = 0.03;

/// Where the seeds of the pose fill are searched when the start voxel is not a pose itself.
constexpr double kSeedSearchRadiusM = 1.0;

/// Fewest directions per sampled pose before the pose lattice coarsens instead of the step.
constexpr std::size_t kMinDirections = 1024;

/// Tolerance of the clearance comparisons (voxel units), so that a centre lying exactly at the
/// radius (0.45 m at 0.1 m voxels) qualifies whatever the rounding of radius / resolution.
constexpr double kClearanceEps = 1e-9;

using Dims = std::array<int, 3>;

std::size_t numVoxels(const Dims& n) {
  return static_cast<std::size_t>(n[0]) * static_cast<std::size_t>(n[1]) * static_cast<std::size_t>(n[2]);
}

// ---------------------------------------------------------------------------------------------
// Cache payload (in the envelope of sim/world/cache_file.hpp): dims (3 × int32), then the
// observable mask and the pose mask, each as the number of runs (uint64) and the run lengths
// (uint32) alternating 0-runs and 1-runs, starting with 0s. Volumes are recomputed from the
// masks on reading.

constexpr char kObservableMagic[8] = {'V', 'X', 'P', 'L', 'O', 'B', 'S', 'V'};
constexpr std::uint32_t kObservableFormat = 3;

/// Largest payload for a grid of `total` voxels: two masks of at most total + 1 runs.
std::uint64_t maxObservablePayload(std::size_t total) { return 12 + 2 * (8 + 4 * (static_cast<std::uint64_t>(total) + 1)); }

bool readRuns(PayloadReader* in, std::size_t total, std::vector<std::uint8_t>* mask) {
  std::uint64_t runs = 0;
  // The run count is checked against the bytes left before the lengths are read.
  if (!in->get(&runs) || runs > total + 1 || runs > in->remaining() / 4) return false;
  mask->clear();
  mask->reserve(total);
  for (std::uint64_t r = 0; r < runs; ++r) {
    std::uint32_t len = 0;
    in->get(&len);
    if (len > total - mask->size()) return false;
    mask->insert(mask->end(), len, static_cast<std::uint8_t>(r & 1));
  }
  return mask->size() == total;
}

void writeRuns(PayloadWriter* out, const std::vector<std::uint8_t>& mask) {
  std::vector<std::uint32_t> len;
  std::uint8_t cur = 0;
  std::uint32_t run = 0;
  for (std::uint8_t m : mask) {
    if (m != cur) {
      len.push_back(run);
      run = 0;
      cur = m;
    }
    ++run;
  }
  len.push_back(run);
  out->put(static_cast<std::uint64_t>(len.size()));
  out->putBytes(len.data(), len.size() * sizeof(std::uint32_t));
}

bool readObservableCache(const std::string& path, const Dims& expected_dims, ObservableVolume* v) {
  std::vector<unsigned char> payload;
  if (!readCacheFile(path, kObservableMagic, kObservableFormat, maxObservablePayload(numVoxels(expected_dims)), &payload))
    return false;
  return parseObservableCachePayload(payload.data(), payload.size(), expected_dims, v);
}

void writeObservableCache(const std::string& cache_dir, const std::string& path, const ObservableVolume& v) {
  PayloadWriter w;
  for (int a = 0; a < 3; ++a) w.put(static_cast<std::int32_t>(v.dims[static_cast<std::size_t>(a)]));
  writeRuns(&w, v.mask);
  writeRuns(&w, v.poses);
  writeCacheFile(cache_dir, path, kObservableMagic, kObservableFormat, w.bytes);
}

/// Counts and volumes (inside the box: a protruding last layer counts its part in the box).
void measure(const Aabb& box, double r, ObservableVolume* v) {
  const Dims& n = v->dims;
  std::array<std::vector<double>, 3> len;  // per axis, the length of each voxel inside the box
  for (int a = 0; a < 3; ++a) {
    len[a].resize(static_cast<std::size_t>(n[a]));
    for (int i = 0; i < n[a]; ++i) {
      const double lo = box.min_W[a] + r * i;
      len[a][static_cast<std::size_t>(i)] = std::max(0.0, std::min(box.max_W[a], lo + r) - lo);
    }
  }
  v->reachable_m3 = v->visible_m3 = 0.0;
  v->count = v->pose_count = 0;
  std::size_t idx = 0;
  for (int k = 0; k < n[2]; ++k)
    for (int j = 0; j < n[1]; ++j)
      for (int i = 0; i < n[0]; ++i, ++idx) {
        if (!v->mask[idx]) continue;
        const double vol = len[0][static_cast<std::size_t>(i)] * len[1][static_cast<std::size_t>(j)] *
                           len[2][static_cast<std::size_t>(k)];
        ++v->count;
        if (v->poses[idx]) {
          ++v->pose_count;
          v->reachable_m3 += vol;
        } else {
          v->visible_m3 += vol;
        }
      }
  v->total_m3 = v->reachable_m3 + v->visible_m3;
}

// ---------------------------------------------------------------------------------------------
// Clearance: clipped squared Euclidean distance transform (file comment).

/// One 1D pass over n samples: out[q] = min_p (q - p)² + f[p] (F&H Algorithm DT(f)). f holds
/// small integers (<= cap), so the envelope boundaries are ratios of small integers and their
/// rounding cannot move them across an integer sample position; the output is exact.
void distance1d(const double* f, int n, double* out, int* v, double* z) {
  int k = 0;
  v[0] = 0;
  z[0] = -std::numeric_limits<double>::infinity();
  z[1] = std::numeric_limits<double>::infinity();
  const auto meet = [&](int q, int p) {  // where the parabolas rooted at q > p cross
    return ((f[q] + static_cast<double>(q) * q) - (f[p] + static_cast<double>(p) * p)) / (2.0 * (q - p));
  };
  for (int q = 1; q < n; ++q) {
    double s = meet(q, v[k]);
    while (s <= z[k]) s = meet(q, v[--k]);  // z[0] = -inf ends the loop
    ++k;
    v[k] = q;
    z[k] = s;
    z[k + 1] = std::numeric_limits<double>::infinity();
  }
  k = 0;
  for (int q = 0; q < n; ++q) {
    while (z[k + 1] < q) ++k;
    const double d = q - v[k];
    out[q] = d * d + f[v[k]];
  }
}

/// min(squared distance in voxel units from each voxel centre to the nearest occupied voxel
/// centre, cap), per voxel.
std::vector<double> clippedSquaredClearance(const std::vector<std::uint8_t>& occupied, const Dims& n, double cap) {
  std::vector<double> d(occupied.size());
  for (std::size_t i = 0; i < d.size(); ++i) d[i] = occupied[i] ? 0.0 : cap;
  const std::size_t longest = static_cast<std::size_t>(std::max(1, std::max(n[0], std::max(n[1], n[2]))));
  std::vector<double> f(longest), out(longest), z(longest + 1);
  std::vector<int> v(f.size());
  const std::size_t stride[3] = {1, static_cast<std::size_t>(n[0]),
                                 static_cast<std::size_t>(n[0]) * static_cast<std::size_t>(n[1])};
  for (int a = 0; a < 3; ++a) {
    const int b = (a + 1) % 3, c = (a + 2) % 3;  // the two other axes index the lines
    for (int jc = 0; jc < n[c]; ++jc)
      for (int jb = 0; jb < n[b]; ++jb) {
        const std::size_t base = jb * stride[b] + jc * stride[c];
        for (int q = 0; q < n[a]; ++q) f[static_cast<std::size_t>(q)] = d[base + q * stride[a]];
        distance1d(f.data(), n[a], out.data(), v.data(), z.data());
        for (int q = 0; q < n[a]; ++q) d[base + q * stride[a]] = out[static_cast<std::size_t>(q)];
      }
  }
  return d;
}

// ---------------------------------------------------------------------------------------------
// Directions.

struct Ring {
  double cos_el = 0.0, sin_el = 0.0;
  std::size_t azimuths = 0;
};

std::vector<Ring> directionRings(double fov_v_rad, double step_rad) {
  const int n_el = static_cast<int>(std::ceil(fov_v_rad / step_rad - 1e-9)) + 1;
  std::vector<Ring> rings(static_cast<std::size_t>(n_el));
  for (int r = 0; r < n_el; ++r) {
    const double el = -0.5 * fov_v_rad + fov_v_rad * r / (n_el - 1);
    Ring& g = rings[static_cast<std::size_t>(r)];
    g.cos_el = std::cos(el);
    g.sin_el = std::sin(el);
    if (std::abs(g.sin_el) > 1.0 - 1e-15) g.cos_el = 0.0;  // straight up or down
    g.azimuths = static_cast<std::size_t>(std::max(1.0, std::ceil(2.0 * kPi * g.cos_el / step_rad - 1e-9)));
  }
  return rings;
}

std::size_t directionCount(const std::vector<Ring>& rings) {
  std::size_t n = 0;
  for (const Ring& g : rings) n += g.azimuths;
  return n;
}

// Outward faces of a boundary pose, one bit each.
enum : std::uint8_t { kPosX = 1, kNegX = 2, kPosY = 4, kNegY = 8, kPosZ = 16, kNegZ = 32 };

struct BoundaryPose {
  std::array<int, 3> ijk;
  std::uint8_t outward;
};

std::string fmt(double x) {
  char b[32];
  std::snprintf(b, sizeof b, "%g", x);
  return b;
}

}  // namespace

// ---------------------------------------------------------------------------------------------

ObservabilityModel ObservabilityModel::of(const Scene& scene, double vehicle_radius_m) {
  const CameraConfig cam = scene.cameraConfig();
  ObservabilityModel m;
  m.vehicle_radius_m = vehicle_radius_m;
  m.d_max_m = cam.d_max_m;
  m.fov_v_rad = cam.fovVerticalRad();
  return m;
}

ObservabilityModel ObservabilityModel::defaultFor(const Scene& scene, double resolution_m) {
  return of(scene, defaultVehicleRadius(scene, resolution_m));
}

void ObservabilityModel::validate() const {
  requireInRange("observability_model", "vehicle_radius_m", vehicle_radius_m, 0.0, 10.0, "m");
  requireInRangeOpenLow("observability_model", "d_max_m", d_max_m, 0.0, 1000.0, "m");
  requireInRangeOpenLow("observability_model", "fov_v_rad", fov_v_rad, 0.0, kPi, "rad");
}

double defaultVehicleRadius(const Scene& scene, double resolution_m) {
  return scene.collision_radius_m + kDefaultPlanningMarginVoxels * resolution_m + kDefaultTrackingMarginM;
}

bool parseObservableCachePayload(const unsigned char* data, std::size_t size, const std::array<int, 3>& expected_dims,
                                 ObservableVolume* v) {
  PayloadReader in(data, size);
  std::int32_t dims[3];
  for (std::int32_t& d : dims)
    if (!in.get(&d)) return false;
  if (dims[0] != expected_dims[0] || dims[1] != expected_dims[1] || dims[2] != expected_dims[2]) return false;
  const std::size_t total = numVoxels(expected_dims);
  std::vector<std::uint8_t> mask, poses;
  if (!readRuns(&in, total, &mask) || !readRuns(&in, total, &poses)) return false;
  if (in.remaining() != 0) return false;  // trailing bytes: not ours
  for (std::size_t i = 0; i < total; ++i)
    if (poses[i] > mask[i]) return false;  // every pose is observable
  v->dims = expected_dims;
  v->mask = std::move(mask);
  v->poses = std::move(poses);
  return true;
}

ObservableVolume computeObservableVolume(const Scene& scene, const TriangleMesh& mesh, double resolution_m,
                                         const std::string& cache_dir) {
  return computeObservableVolume(scene, mesh, resolution_m, ObservabilityModel::defaultFor(scene, resolution_m),
                                 cache_dir);
}

ObservableVolume computeObservableVolume(const Scene& scene, const TriangleMesh& mesh, double resolution_m,
                                         const ObservabilityModel& model, const std::string& cache_dir) {
  model.validate();
  Fnv1a key;
  const std::uint32_t kVersion = 4;  // bump when the computation changes
  key.bytes(&kVersion, sizeof kVersion);
  addSceneGeometry(&key, scene, mesh);
  key.value(resolution_m);
  key.value(model.vehicle_radius_m);
  key.value(model.d_max_m);
  key.value(model.fov_v_rad);
  char name[64];
  std::snprintf(name, sizeof name, "observable-%016llx.bin", static_cast<unsigned long long>(key.h));
  const std::string path = cache_dir.empty() ? "" : (std::filesystem::path(cache_dir) / name).string();

  // The map's grid (OccupancyMap): origin at the box minimum, ceil(size / r) voxels per axis.
  MapConfig mc;
  mc.box_min_W = scene.box.min_W;
  mc.box_max_W = scene.box.max_W;
  mc.resolution_m = resolution_m;
  const GridGeometry grid = GridGeometry::covering(mc);
  const Dims n = {grid.dims().x(), grid.dims().y(), grid.dims().z()};

  ObservableVolume v;
  if (!path.empty() && readObservableCache(path, n, &v)) {
    measure(scene.box, resolution_m, &v);
    v.from_cache = true;
    return v;
  }
  v = ObservableVolume{};
  // The computation's own grids: surface, occupied, clearance (double), clear, poses, seen,
  // the fill stack (uint32) and the observable mask, per voxel.
  requireMemory("the observable volume of scene '" + scene.name + "' (" + std::to_string(numVoxels(n)) + " voxels)",
                numVoxels(n) * (2 + 1 + sizeof(double) + 1 + 1 + 1 + sizeof(std::uint32_t) + 1));

  SurfaceVoxels vox(scene.box, resolution_m);
  if (vox.dims() != n)
    throw InvalidArgument("scene '" + scene.name + "': the voxel grids of the map and of the observable volume differ");
  vox.addMesh(mesh);
  const std::size_t total = numVoxels(n);
  std::vector<std::uint8_t> occupied(total);
  for (int k = 0; k < n[2]; ++k)
    for (int j = 0; j < n[1]; ++j)
      for (int i = 0; i < n[0]; ++i) occupied[vox.index(i, j, k)] = vox.occupied(i, j, k) ? 1 : 0;
  const auto index = [&](int i, int j, int k) { return vox.index(i, j, k); };
  const auto inGrid = [&](int i, int j, int k) {
    return i >= 0 && j >= 0 && k >= 0 && i < n[0] && j < n[1] && k < n[2];
  };

  // 1. Voxels with the clearance of a pose.
  const double r = resolution_m;
  const double radius_vox = model.vehicle_radius_m / r;
  const double r2 = radius_vox * radius_vox;
  const std::vector<double> d2 = clippedSquaredClearance(occupied, n, r2 + 1.0);
  std::vector<std::uint8_t> clear(total, 0);
  for (int k = 0; k < n[2]; ++k)
    for (int j = 0; j < n[1]; ++j)
      for (int i = 0; i < n[0]; ++i) {
        const std::size_t idx = index(i, j, k);
        if (occupied[idx] || d2[idx] < r2 - kClearanceEps) continue;
        // Clearance from the box faces (voxel units), the flight limit; negative for a centre
        // outside the box (a protruding last layer).
        const int ijk[3] = {i, j, k};
        double to_box = std::numeric_limits<double>::infinity();
        for (int a = 0; a < 3; ++a) {
          const double c = ijk[a] + 0.5;
          to_box = std::min(to_box, std::min(c, (scene.box.max_W[a] - scene.box.min_W[a]) / r - c));
        }
        if (to_box >= radius_vox - kClearanceEps) clear[idx] = 1;
      }

  // 2. Seeds. The start voxel is often too close to the floor or a wall at coarse resolution
  // to be a pose itself; then the fill starts from the poses within kSeedSearchRadiusM of the
  // start that free space joins to it without leaving that ball.
  std::array<int, 3> s{};
  if (!vox.voxelOf(scene.start.p_W, &s))
    throw InvalidArgument("scene '" + scene.name + "': the start lies outside the voxel grid of the box");
  const std::size_t start_idx = index(s[0], s[1], s[2]);
  if (occupied[start_idx])
    throw InvalidArgument("scene '" + scene.name + "': the start voxel is not free at " +
                          std::to_string(resolution_m) + " m voxels");
  std::vector<std::uint32_t> stack;
  v.poses.assign(total, 0);
  if (clear[start_idx]) {
    v.poses[start_idx] = 1;
    stack.push_back(static_cast<std::uint32_t>(start_idx));
  } else {
    std::vector<std::uint8_t> seen(total, 0);
    std::vector<std::array<int, 3>> todo = {s};
    seen[start_idx] = 1;
    while (!todo.empty()) {
      const std::array<int, 3> c = todo.back();
      todo.pop_back();
      const std::size_t ci = index(c[0], c[1], c[2]);
      if (clear[ci] && !v.poses[ci]) {
        v.poses[ci] = 1;
        stack.push_back(static_cast<std::uint32_t>(ci));
      }
      const int nb[6][3] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
      for (const auto& o : nb) {
        const int x = c[0] + o[0], y = c[1] + o[1], z = c[2] + o[2];
        if (!inGrid(x, y, z)) continue;
        const std::size_t q = index(x, y, z);
        if (seen[q] || occupied[q]) continue;
        if ((vox.centre(x, y, z) - scene.start.p_W).norm() > kSeedSearchRadiusM) continue;
        seen[q] = 1;
        todo.push_back({x, y, z});
      }
    }
    if (stack.empty())
      throw InvalidArgument("scene '" + scene.name + "': no reachable pose within " + fmt(kSeedSearchRadiusM) +
                            " m of the start with clearance " + fmt(model.vehicle_radius_m) + " m");
  }

  // 3. Reachable poses: 6-connected fill of the clear voxels from the seeds.
  const std::ptrdiff_t step[3] = {1, n[0], static_cast<std::ptrdiff_t>(n[0]) * n[1]};
  while (!stack.empty()) {
    const std::size_t c = stack.back();
    stack.pop_back();
    const int i = static_cast<int>(c % static_cast<std::size_t>(n[0]));
    const int j = static_cast<int>((c / static_cast<std::size_t>(n[0])) % static_cast<std::size_t>(n[1]));
    const int k = static_cast<int>(c / (static_cast<std::size_t>(n[0]) * static_cast<std::size_t>(n[1])));
    const int ijk[3] = {i, j, k};
    for (int a = 0; a < 3; ++a)
      for (int sgn = -1; sgn <= 1; sgn += 2) {
        const int x = ijk[a] + sgn;
        if (x < 0 || x >= n[a]) continue;
        const std::size_t q = static_cast<std::size_t>(static_cast<std::ptrdiff_t>(c) + sgn * step[a]);
        if (!clear[q] || v.poses[q]) continue;
        v.poses[q] = 1;
        stack.push_back(static_cast<std::uint32_t>(q));
      }
  }

  // 4. Boundary poses and their outward faces.
  std::vector<BoundaryPose> boundary;
  for (int k = 0; k < n[2]; ++k)
    for (int j = 0; j < n[1]; ++j)
      for (int i = 0; i < n[0]; ++i) {
        if (!v.poses[index(i, j, k)]) continue;
        const auto notPose = [&](int x, int y, int z) { return !inGrid(x, y, z) || !v.poses[index(x, y, z)]; };
        std::uint8_t out = 0;
        if (notPose(i + 1, j, k)) out |= kPosX;
        if (notPose(i - 1, j, k)) out |= kNegX;
        if (notPose(i, j + 1, k)) out |= kPosY;
        if (notPose(i, j - 1, k)) out |= kNegY;
        if (notPose(i, j, k + 1)) out |= kPosZ;
        if (notPose(i, j, k - 1)) out |= kNegZ;
        if (out) boundary.push_back({{i, j, k}, out});
      }
  v.sampling.boundary_poses = boundary.size();

  // 5. Sampled boundary poses: the first of each lattice³ block (file comment).
  std::vector<BoundaryPose> samples;
  int lattice = 2;
  for (;; ++lattice) {
    samples.clear();
    const int bx = (n[0] + lattice - 1) / lattice, by = (n[1] + lattice - 1) / lattice;
    const int bz = (n[2] + lattice - 1) / lattice;
    std::vector<std::uint8_t> taken(static_cast<std::size_t>(bx) * by * bz, 0);
    for (const BoundaryPose& b : boundary) {
      const std::size_t blk = static_cast<std::size_t>(b.ijk[0] / lattice) +
                              static_cast<std::size_t>(bx) * (static_cast<std::size_t>(b.ijk[1] / lattice) +
                                                              static_cast<std::size_t>(by) * (b.ijk[2] / lattice));
      if (taken[blk]) continue;
      taken[blk] = 1;
      samples.push_back(b);
    }
    if (samples.size() * kMinDirections <= kMaxObservabilityRays) break;
  }
  v.sampling.sampled_poses = samples.size();
  v.sampling.lattice_voxels = lattice;

  // 6. Directions: one voxel apart at the range, unless the ray bound asks for a coarser step.
  double step_rad = r / model.d_max_m;
  std::vector<Ring> rings = directionRings(model.fov_v_rad, step_rad);
  while (samples.size() * directionCount(rings) > kMaxObservabilityRays) {
    step_rad *= 1.02;
    rings = directionRings(model.fov_v_rad, step_rad);
  }
  v.sampling.angular_step_rad = step_rad;
  v.sampling.directions = directionCount(rings);

  // 7. Lines of sight, in voxel units from the grid origin. Everything a ray enters up to and
  // including its first occupied voxel is observable.
  v.mask = v.poses;
  const double t_end = model.d_max_m / r;
  const Eigen::Vector3i dims_v(n[0], n[1], n[2]);
  LinearCells cells(dims_v);
  const auto visit = [&](std::ptrdiff_t c, double) {
    v.mask[static_cast<std::size_t>(c)] = 1;
    return occupied[static_cast<std::size_t>(c)] == 0;
  };
  // Azimuths of each ring, unturned; a pose turns them by its offset with one rotation.
  std::vector<std::size_t> ring_first(rings.size() + 1, 0);
  for (std::size_t ri = 0; ri < rings.size(); ++ri) ring_first[ri + 1] = ring_first[ri] + rings[ri].azimuths;
  std::vector<double> cos_az(ring_first.back()), sin_az(ring_first.back());
  for (std::size_t ri = 0; ri < rings.size(); ++ri)
    for (std::size_t ai = 0; ai < rings[ri].azimuths; ++ai) {
      const double az = 2.0 * kPi * static_cast<double>(ai) / static_cast<double>(rings[ri].azimuths);
      cos_az[ring_first[ri] + ai] = std::cos(az);
      sin_az[ring_first[ri] + ai] = std::sin(az);
    }
  const double kGolden = 0.6180339887498949, kPlastic = 0.7548776662466927;  // low-discrepancy offsets
  std::size_t rays = 0;
  for (std::size_t si = 0; si < samples.size(); ++si) {
    const BoundaryPose& b = samples[si];
    const Eigen::Vector3d q0(b.ijk[0] + 0.5, b.ijk[1] + 0.5, b.ijk[2] + 0.5);
    const std::uint8_t o = b.outward;
    for (std::size_t ri = 0; ri < rings.size(); ++ri) {
      const Ring& g = rings[ri];
      const bool up = (o & kPosZ) && g.sin_el > 1e-12, down = (o & kNegZ) && g.sin_el < -1e-12;
      const double turn = std::fmod((si + 1) * kGolden + ri * kPlastic, 1.0) * 2.0 * kPi / static_cast<double>(g.azimuths);
      const double ct = std::cos(turn), st = std::sin(turn);
      for (std::size_t ai = ring_first[ri]; ai < ring_first[ri + 1]; ++ai) {
        const double ca = cos_az[ai] * ct - sin_az[ai] * st, sa = sin_az[ai] * ct + cos_az[ai] * st;
        const Eigen::Vector3d d(g.cos_el * ca, g.cos_el * sa, g.sin_el);
        const bool outward = up || down || ((o & kPosX) && d.x() > 0.0) || ((o & kNegX) && d.x() < 0.0) ||
                             ((o & kPosY) && d.y() > 0.0) || ((o & kNegY) && d.y() < 0.0);
        if (!outward) continue;
        ++rays;
        walkVoxels(q0, d, t_end, OneAxisTies{}, cells, visit);
      }
    }
  }
  v.sampling.rays = rays;

  v.dims = n;
  measure(scene.box, resolution_m, &v);
  if (!path.empty()) writeObservableCache(cache_dir, path, v);
  return v;
}

}  // namespace voxplore::sim
