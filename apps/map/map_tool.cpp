#include "map_tool.hpp"

#include <yaml-cpp/yaml.h>

#include "text_out.hpp"
#include "yaml_fields.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <set>
#include <sstream>
#include <unistd.h>

#include "voxplore/core/depth_integrator.hpp"
#include "voxplore/core/error.hpp"
#include "voxplore/core/grid_geometry.hpp"
#include "voxplore/core/atomic_file.hpp"
#include "voxplore/core/map_io.hpp"
#include "voxplore/core/memory_budget.hpp"
#include "voxplore/core/validation.hpp"
#include "voxplore/recon/mesh_ply.hpp"

namespace voxplore::maptool {
namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
using namespace voxplore::yaml_fields;
using namespace voxplore::text_out;

namespace {

CameraConfig intrinsics(int w, int h, double fx, double fy, double cx, double cy) {
  CameraConfig c = CameraConfig::flybo();
  c.width_px = w;
  c.height_px = h;
  c.fx_px = fx;
  c.fy_px = fy;
  c.cx_px = cx;
  c.cy_px = cy;
  c.d_min_m = 0.3;
  c.d_max_m = 6.0;
  return c;
}

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

}  // namespace

CameraConfig cameraPreset(const std::string& name) {
  // TUM RGB-D: the depth images are registered to the colour camera with ROS's default
  // intrinsics, which TUM recommends for them; its per-sensor calibrations are offered too
  // (without their lens terms: a registered depth image cannot be undistorted pixel by pixel).
  if (name == "tum") return intrinsics(640, 480, 525.0, 525.0, 319.5, 239.5);
  if (name == "tum_fr1") return intrinsics(640, 480, 517.3, 516.5, 318.6, 255.3);
  if (name == "tum_fr2") return intrinsics(640, 480, 520.9, 521.0, 325.1, 249.7);
  if (name == "tum_fr3") return intrinsics(640, 480, 535.4, 539.2, 320.1, 247.6);
  if (name == "7scenes") return intrinsics(640, 480, 585.0, 585.0, 320.0, 240.0);
  throw InvalidArgument("camera preset '" + name + "' is unknown; known: tum, tum_fr1, tum_fr2, tum_fr3, 7scenes");
}

void MapToolConfig::validate() const {
  camera.validate();
  requireInRangeOpenLow("map_tool", "depth_scale", decoding.depth_scale, 0.0, 1e6, "raw units per metre");
  requireInRange("map_tool", "frame_step", frame_step, 1, 1e6);
  requireInRange("map_tool", "max_frames", max_frames, 0, 1e9);
  requireInRange("map_tool", "association.max_dt_s", association.max_dt_s, 0.0, 10.0, "s");
  requireInRange("map_tool", "association.max_gap_s", association.max_gap_s, 0.0, 10.0, "s");
  MapConfig m = map;
  if (auto_box) {  // the box comes later; check the rest
    m.box_min_W = Vec3::Zero();
    m.box_max_W = Vec3::Constant(1.0);
  }
  m.validate();
  reconstruction_tsdf.validate();
  if (dataset_dir.empty()) throw InvalidArgument("map_tool: the dataset folder is not set");
}

MapToolConfig parseMapToolConfig(const std::string& yaml_text, const std::string& name, MapToolConfig c) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::Exception& e) {
    throw FormatError(name + ": not valid YAML: " + e.what());
  }
  if (root.IsNull()) return c;
  requireMap(name, root, "the config");
  for (auto it = root.begin(); it != root.end(); ++it) {
    const std::string key = keyOf(name, it);
    const YAML::Node v = it->second;
    if (key == "layout") {
      const std::string s = text(name, v, key);
      if (s == "tum") c.layout = DatasetLayout::kTum;
      else if (s == "7scenes") c.layout = DatasetLayout::kSevenScenes;
      else fail(name, v, "layout '" + s + "' is unknown; known: tum, 7scenes");
    } else if (key == "camera") {
      if (v.IsScalar()) {
        try {
          c.camera = cameraPreset(v.Scalar());
        } catch (const InvalidArgument& e) {
          fail(name, v, e.what());
        }
        continue;
      }
      requireMap(name, v, "camera");
      for (auto ci = v.begin(); ci != v.end(); ++ci) {
        const std::string k = keyOf(name, ci);
        const YAML::Node x = ci->second;
        if (k == "preset") {
          try {
            c.camera = cameraPreset(text(name, x, k));
          } catch (const InvalidArgument& e) {
            fail(name, x, e.what());
          }
        } else if (k == "width") c.camera.width_px = integer(name, x, k);
        else if (k == "height") c.camera.height_px = integer(name, x, k);
        else if (k == "fx") c.camera.fx_px = number(name, x, k);
        else if (k == "fy") c.camera.fy_px = number(name, x, k);
        else if (k == "cx") c.camera.cx_px = number(name, x, k);
        else if (k == "cy") c.camera.cy_px = number(name, x, k);
        else if (k == "d_min") c.camera.d_min_m = number(name, x, k);
        else if (k == "d_max") c.camera.d_max_m = number(name, x, k);
        else if (k == "distortion") {
          if (!x.IsSequence() || x.size() != 5) fail(name, x, "distortion must be [k1, k2, p1, p2, k3]");
          c.camera.distortion = BrownConrady{number(name, x[0], k), number(name, x[1], k), number(name, x[2], k),
                                             number(name, x[3], k), number(name, x[4], k)};
        } else fail(name, ci->first, "unknown camera setting '" + k + "' (known: preset, width, height, fx, fy, cx, cy, d_min, d_max, distortion)");
      }
    } else if (key == "depth_scale") {
      c.decoding.depth_scale = number(name, v, key);
    } else if (key == "invalid_raw") {
      if (!v.IsSequence() || v.size() > 64) fail(name, v, "invalid_raw must be a list of at most 64 raw codes");
      c.decoding.invalid_raw.clear();
      for (std::size_t i = 0; i < v.size(); ++i) {
        const int code = integer(name, v[i], key);
        if (code < 0 || code > 65535) fail(name, v[i], "a raw code is in 0 .. 65535");
        c.decoding.invalid_raw.push_back(static_cast<std::uint16_t>(code));
      }
    } else if (key == "frame_step") {
      c.frame_step = integer(name, v, key);
    } else if (key == "max_frames") {
      c.max_frames = integer(name, v, key);
    } else if (key == "association") {
      requireMap(name, v, key);
      for (auto ai = v.begin(); ai != v.end(); ++ai) {
        const std::string k = keyOf(name, ai);
        if (k == "max_dt_s") c.association.max_dt_s = number(name, ai->second, k);
        else if (k == "max_gap_s") c.association.max_gap_s = number(name, ai->second, k);
        else fail(name, ai->first, "unknown association setting '" + k + "' (known: max_dt_s, max_gap_s)");
      }
    } else if (key == "map") {
      requireMap(name, v, key);
      bool has_min = false, has_max = false;
      for (auto mi = v.begin(); mi != v.end(); ++mi) {
        const std::string k = keyOf(name, mi);
        const YAML::Node x = mi->second;
        if (k == "resolution_m") c.map.resolution_m = number(name, x, k);
        else if (k == "truncation_voxels") c.map.truncation_voxels = number(name, x, k);
        else if (k == "box_min") c.map.box_min_W = vec3(name, x, k), has_min = true;
        else if (k == "box_max") c.map.box_max_W = vec3(name, x, k), has_max = true;
        else fail(name, mi->first, "unknown map setting '" + k + "' (known: resolution_m, truncation_voxels, box_min, box_max)");
      }
      if (has_min != has_max) fail(name, v, "box_min and box_max go together (neither: a box from the poses)");
      if (has_min) c.auto_box = false;
    } else if (key == "reconstruction") {
      if (v.IsScalar()) {
        c.reconstruction = boolean(name, v, key);
        continue;
      }
      requireMap(name, v, key);
      c.reconstruction = true;
      for (auto ri = v.begin(); ri != v.end(); ++ri) {
        const std::string k = keyOf(name, ri);
        if (k == "voxel_m") c.reconstruction_tsdf.voxel_m = number(name, ri->second, k);
        else if (k == "truncation_m") c.reconstruction_tsdf.truncation_m = number(name, ri->second, k);
        else fail(name, ri->first, "unknown reconstruction setting '" + k + "' (known: voxel_m, truncation_m)");
      }
    } else {
      fail(name, it->first,
           "unknown setting '" + key +
               "' (known: layout, camera, depth_scale, invalid_raw, frame_step, max_frames, association, map, reconstruction)");
    }
  }
  return c;
}

MapToolResult runMapTool(const MapToolConfig& cfg, std::FILE* progress) {
  const auto t_start = Clock::now();
  cfg.validate();
  const PinholeCamera camera(cfg.camera);

  // 1. The frames and their poses (cheap: no image is read yet).
  std::vector<std::string> bad_lines;
  std::vector<DatasetFrame> frames = cfg.layout == DatasetLayout::kTum
                                         ? listTumFrames(cfg.dataset_dir, cfg.association, &bad_lines)
                                         : listSevenScenesFrames(cfg.dataset_dir);
  MapToolResult res;
  res.frames.trajectory_lines_skipped = bad_lines.size();
  if (progress != nullptr)
    for (std::size_t i = 0; i < std::min<std::size_t>(bad_lines.size(), 5); ++i)
      std::fprintf(progress, "voxplore-map: skipped %s\n", bad_lines[i].c_str());
  res.frames.listed = frames.size();
  std::vector<DatasetFrame> selected;
  for (std::size_t i = 0; i < frames.size(); i += static_cast<std::size_t>(cfg.frame_step)) {
    if (cfg.max_frames > 0 && selected.size() >= static_cast<std::size_t>(cfg.max_frames)) break;
    selected.push_back(std::move(frames[i]));
  }
  res.frames.selected = selected.size();
  // Poses made rigid up front; a non-rigid one only costs its frame.
  std::vector<std::string> skip_reason(selected.size()), skip_status(selected.size(), "no_pose");
  for (std::size_t i = 0; i < selected.size(); ++i) {
    DatasetFrame& f = selected[i];
    if (!f.has_pose) {
      skip_reason[i] = "no pose: " + f.no_pose_reason;
      ++res.frames.no_pose;
      continue;
    }
    try {
      f.T_WC = orthonormalisedPose(f.T_WC, "camera pose T_WC");
    } catch (const InvalidArgument& e) {
      skip_reason[i] = e.what();
      skip_status[i] = "non_rigid_pose";
      f.has_pose = false;
      ++res.frames.non_rigid_pose;
    }
  }

  // 2. The map box, from the config or the camera centres grown by the range; its memory is
  // checked before anything is allocated.
  MapConfig mc = cfg.map;
  mc.depth_pixels = DepthPixelPolicy::realSensor();  // a recording's 0 is "no reading"
  if (cfg.auto_box) {
    Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
    for (const DatasetFrame& f : selected)
      if (f.has_pose) {
        lo = lo.cwiseMin(f.T_WC.translation());
        hi = hi.cwiseMax(f.T_WC.translation());
      }
    if (!(lo.x() <= hi.x())) throw Error("no frame of the sequence has a usable pose: nothing to map");
    const double reach = camera.dMax() * std::sqrt(1.0 + std::max(camera.rayXMax() * camera.rayXMax(), camera.rayXMin() * camera.rayXMin()) +
                                                   std::max(camera.rayYMax() * camera.rayYMax(), camera.rayYMin() * camera.rayYMin()));
    mc.box_min_W = lo - Vec3::Constant(reach);
    mc.box_max_W = hi + Vec3::Constant(reach);
  }
  mc.validate();
  const GridGeometry grid = GridGeometry::covering(mc);
  requireMemory("the map of " + std::to_string(grid.numVoxels()) + " voxels (" + num(mc.resolution_m) + " m)",
                2 * grid.numVoxels() * sizeof(Voxel));
  std::error_code ec;
  fs::create_directories(cfg.out_dir, ec);
  if (ec || !fs::is_directory(cfg.out_dir)) throw Error("cannot create the output folder '" + cfg.out_dir + "'");
  const fs::path out(cfg.out_dir);

  OccupancyMap map(mc);
  DepthIntegrator integrator(camera);
  ReconstructionTsdf recon(cfg.reconstruction_tsdf);
  DepthImage depth(camera.width(), camera.height());

  // 3. The frames.
  std::ostringstream csv;
  csv << "frame,id,status,decode_ms,mapping_ms,reconstruction_ms,pixels_valid,pixels_invalid,pixels_no_return,"
         "pixels_zero,pixels_beyond_range,pixels_below_range,pixels_faulty,reason\n";
  std::vector<double> decode_ms, map_ms, recon_ms;
  const bool tty = progress != nullptr && isatty(fileno(progress));
  const auto bar = [&](std::size_t done) {
    if (!cfg.progress || progress == nullptr) return;
    const double s = std::chrono::duration<double>(Clock::now() - t_start).count();
    const int width = 30, filled = selected.empty() ? width : static_cast<int>(width * done / selected.size());
    std::fprintf(progress, "%s[%s%s] %zu/%zu frames, %.1f frames/s, %zu skipped%s", tty ? "\r" : "",
                 std::string(filled, '#').c_str(), std::string(width - filled, ' ').c_str(), done, selected.size(),
                 s > 0 ? done / s : 0.0, done - res.frames.integrated, tty ? "" : "\n");
    std::fflush(progress);
  };
  const std::size_t bar_every = std::max<std::size_t>(1, selected.size() / (tty ? 200 : 10));
  for (std::size_t i = 0; i < selected.size(); ++i) {
    const DatasetFrame& f = selected[i];
    std::string status = "integrated", reason = skip_reason[i];
    double t_dec = 0.0, t_map = 0.0, t_rec = 0.0;
    IntegrationStats st;
    if (f.has_pose) {
      const auto t0 = Clock::now();
      std::string why;
      const DecodeStatus ds = decodeDepthPng(f.depth_path, cfg.decoding, camera, &depth, &why);
      t_dec = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
      if (ds != DecodeStatus::kOk) {
        reason = why;
        status = ds == DecodeStatus::kMissing ? "missing" : ds == DecodeStatus::kWrongSize ? "wrong_size" : "unreadable";
        ++(ds == DecodeStatus::kMissing ? res.frames.missing
                                         : ds == DecodeStatus::kWrongSize ? res.frames.wrong_size : res.frames.unreadable);
      } else {
        const auto t1 = Clock::now();
        st = integrator.integrate(depth, f.T_WC, map);
        const auto t2 = Clock::now();
        if (cfg.reconstruction) recon.integrate(depth, camera, f.T_WC);
        const auto t3 = Clock::now();
        t_map = std::chrono::duration<double, std::milli>(t2 - t1).count();
        t_rec = std::chrono::duration<double, std::milli>(t3 - t2).count();
        decode_ms.push_back(t_dec);
        map_ms.push_back(t_map);
        if (cfg.reconstruction) recon_ms.push_back(t_rec);
        ++res.frames.integrated;
        res.pixels_valid += st.pixels_valid;
        res.pixels_invalid += st.pixels_invalid;
        res.pixels_no_return += st.pixels_no_return;
      }
    } else {
      status = skip_status[i];
    }
    std::replace(reason.begin(), reason.end(), ',', ';');
    std::replace(reason.begin(), reason.end(), '\n', ' ');
    csv << i << ',' << f.id << ',' << status << ',' << num(t_dec) << ',' << num(t_map) << ',' << num(t_rec) << ','
        << st.pixels_valid << ',' << st.pixels_invalid << ',' << st.pixels_no_return << ',' << st.pixels_zero << ','
        << st.pixels_beyond_range << ',' << st.pixels_below_range << ',' << st.pixels_faulty << ',' << reason << '\n';
    if ((i + 1) % bar_every == 0 || i + 1 == selected.size()) bar(i + 1);
  }
  if (cfg.progress && progress != nullptr && tty) std::fputc('\n', progress);
  if (res.frames.integrated == 0) throw Error("none of the " + std::to_string(selected.size()) + " selected frames could be integrated (frames.csv says why)");

  // 4. Outputs, each written whole or not at all.
  writeFileAtomically((out / "frames.csv").string(), csv.str());
  saveMap(map, (out / "map.vxm").string());
  writeVoxelsPly(map, VoxelSelection::kOccupied, (out / "occupied.ply").string());
  if (cfg.reconstruction) {
    const TriangleMesh mesh = recon.extractMesh();
    res.mesh_vertices = mesh.vertices.size();
    res.mesh_triangles = mesh.triangles.size();
    writeMeshPly(mesh, (out / "reconstruction.ply").string());
  }
  res.occupied_voxels = map.numOccupied();
  res.free_voxels = map.numFree();
  res.explored_m3 = map.exploredVolume_m3();
  res.decode_ms_median = median(decode_ms);
  res.mapping_ms_median = median(map_ms);
  res.mapping_ms_p90 = quantile(map_ms, 0.9);
  res.recon_ms_median = median(recon_ms);
  res.wall_s = std::chrono::duration<double>(Clock::now() - t_start).count();

  std::ostringstream js;
  const FrameCounts& fc = res.frames;
  js << "{\n"
     << "  \"layout\": " << jsonString(layoutName(cfg.layout)) << ",\n"
     << "  \"dataset\": " << jsonString(cfg.dataset_dir) << ",\n"
     << "  \"camera\": {\"width_px\": " << camera.width() << ", \"height_px\": " << camera.height() << ", \"fx_px\": " << num(camera.fx())
     << ", \"fy_px\": " << num(camera.fy()) << ", \"cx_px\": " << num(camera.cx()) << ", \"cy_px\": " << num(camera.cy())
     << ", \"d_min_m\": " << num(camera.dMin()) << ", \"d_max_m\": " << num(camera.dMax())
     << ", \"distorted\": " << (camera.distorted() ? "true" : "false") << "},\n"
     << "  \"depth_scale\": " << num(cfg.decoding.depth_scale) << ",\n"
     << "  \"frames_listed\": " << fc.listed << ",\n"
     << "  \"frames_selected\": " << fc.selected << ",\n"
     << "  \"frames_integrated\": " << fc.integrated << ",\n"
     << "  \"frames_missing\": " << fc.missing << ",\n"
     << "  \"frames_unreadable\": " << fc.unreadable << ",\n"
     << "  \"frames_wrong_size\": " << fc.wrong_size << ",\n"
     << "  \"frames_no_pose\": " << fc.no_pose << ",\n"
     << "  \"frames_non_rigid_pose\": " << fc.non_rigid_pose << ",\n"
     << "  \"trajectory_lines_skipped\": " << fc.trajectory_lines_skipped << ",\n"
     << "  \"pixels_valid\": " << res.pixels_valid << ",\n"
     << "  \"pixels_invalid\": " << res.pixels_invalid << ",\n"
     << "  \"pixels_no_return\": " << res.pixels_no_return << ",\n"
     << "  \"map_resolution_m\": " << num(mc.resolution_m) << ",\n"
     << "  \"map_box_min_m\": [" << num(mc.box_min_W.x()) << ", " << num(mc.box_min_W.y()) << ", " << num(mc.box_min_W.z()) << "],\n"
     << "  \"map_box_max_m\": [" << num(mc.box_max_W.x()) << ", " << num(mc.box_max_W.y()) << ", " << num(mc.box_max_W.z()) << "],\n"
     << "  \"map_voxels\": " << map.numVoxels() << ",\n"
     << "  \"occupied_voxels\": " << res.occupied_voxels << ",\n"
     << "  \"free_voxels\": " << res.free_voxels << ",\n"
     << "  \"explored_m3\": " << num(res.explored_m3) << ",\n"
     << "  \"reconstruction\": " << (cfg.reconstruction ? "true" : "false") << ",\n"
     << "  \"mesh_vertices\": " << res.mesh_vertices << ",\n"
     << "  \"mesh_triangles\": " << res.mesh_triangles << ",\n"
     << "  \"decode_ms_median\": " << num(res.decode_ms_median) << ",\n"
     << "  \"mapping_ms_median\": " << num(res.mapping_ms_median) << ",\n"
     << "  \"mapping_ms_p90\": " << num(res.mapping_ms_p90) << ",\n"
     << "  \"reconstruction_ms_median\": " << num(res.recon_ms_median) << ",\n"
     << "  \"wall_s\": " << num(res.wall_s) << ",\n"
     << "  \"frames_per_s\": " << num(res.wall_s > 0 ? fc.integrated / res.wall_s : 0.0) << "\n"
     << "}\n";
  writeFileAtomically((out / "summary.json").string(), js.str());
  return res;
}

}  // namespace voxplore::maptool
