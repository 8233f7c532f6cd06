// voxplore-map: maps and reconstructs a recorded depth sequence with known camera poses
// (rgbd_dataset.hpp) into the occupancy map and the reconstruction TSDF, and writes map.vxm,
// occupied.ply, reconstruction.ply, frames.csv and summary.json (docs/outputs.md).
#pragma once

#include <cstdio>
#include <string>

#include "rgbd_dataset.hpp"
#include "voxplore/core/map_config.hpp"
#include "voxplore/recon/reconstruction_tsdf.hpp"

namespace voxplore::maptool {

struct MapToolConfig {
  DatasetLayout layout = DatasetLayout::kTum;
  std::string dataset_dir;
  std::string out_dir = "out/map";
  CameraConfig camera;  ///< the depth camera's intrinsics (see cameraPreset())
  DepthDecoding decoding;
  TumAssociation association;
  int frame_step = 1;   ///< every frame_step-th listed frame is used
  int max_frames = 0;   ///< at most this many frames are integrated (0: all)
  /// The map: resolution and truncation; the box from `box_min_W`/`box_max_W`, or (auto_box)
  /// the camera centres' bounding box grown by the camera's range.
  MapConfig map;
  bool auto_box = true;
  bool reconstruction = true;
  ReconstructionConfig reconstruction_tsdf;
  bool progress = true;  ///< a progress bar on stderr

  /// Throws InvalidArgument naming the setting.
  void validate() const;
};

/// Intrinsics presets: "tum" (ROS default of the TUM recordings: 640 × 480, f 525, (319.5,
/// 239.5)), "tum_fr1", "tum_fr2", "tum_fr3" (the per-sensor calibrations TUM publishes),
/// "7scenes" (640 × 480, f 585, (320, 240)). Range 0.3–6 m (Kinect's working range; d_min 0.3
/// drops what it cannot measure). Throws InvalidArgument for another name, listing the names.
CameraConfig cameraPreset(const std::string& name);

/// Reads a tool config (YAML): layout, camera (a preset name or a map of intrinsics), depth
/// scale, invalid raw codes, association, frame step, map box and resolution, reconstruction.
/// Unknown keys and bad values are refused with the line. Settings absent keep `base`'s.
MapToolConfig parseMapToolConfig(const std::string& yaml_text, const std::string& name, MapToolConfig base = {});

struct FrameCounts {
  std::size_t listed = 0;       ///< frames in the sequence
  std::size_t selected = 0;     ///< after frame_step and max_frames
  std::size_t integrated = 0;
  std::size_t missing = 0;      ///< depth image absent
  std::size_t unreadable = 0;   ///< not a 16-bit grey PNG, or corrupt
  std::size_t wrong_size = 0;   ///< another size than the camera's
  std::size_t no_pose = 0;      ///< no pose for its stamp, or a malformed pose file
  std::size_t non_rigid_pose = 0;  ///< a pose that is not a rotation within 1e-3
  std::size_t trajectory_lines_skipped = 0;  ///< TUM: damaged groundtruth.txt lines left out
};

struct MapToolResult {
  FrameCounts frames;
  std::size_t pixels_valid = 0, pixels_invalid = 0, pixels_no_return = 0;
  double wall_s = 0.0;
  double mapping_ms_median = 0.0, mapping_ms_p90 = 0.0;  ///< DepthIntegrator::integrate per frame
  double decode_ms_median = 0.0;
  double recon_ms_median = 0.0;
  std::size_t occupied_voxels = 0, free_voxels = 0;
  double explored_m3 = 0.0;
  std::size_t mesh_vertices = 0, mesh_triangles = 0;
};

/// Runs the tool: lists the sequence, sizes the map (checked against the memory limit before
/// anything is allocated), integrates every selected frame (frames that are missing,
/// unreadable, of the wrong size or with a non-rigid pose are skipped and counted) and writes
/// the outputs atomically. Throws Error for what stops the whole run (no sequence, a bad
/// config, no frame with a pose, an output folder it cannot write).
MapToolResult runMapTool(const MapToolConfig& config, std::FILE* progress = stderr);

}  // namespace voxplore::maptool
