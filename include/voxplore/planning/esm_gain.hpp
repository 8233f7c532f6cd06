// What a view from a node of the ESM tree would gain (Schmid et al., RA-L 2020, "An efficient
// sampling-based method for online informative path planning in unknown environments"; its
// public code mav_active_3d_planning): the rays of a simulated camera cast through the map,
// section by section around the node, and what they pass counted.
//
// The sensor (the original's IterativeRayCaster inside its ContinuousYawPlanningEvaluator):
// the circle around the node is cut into n_directions yaw sections (12: 30° each), and a view
// spans n_sections_fov consecutive ones (3: the camera's 90°). Each section casts a grid of
// rays over its width and the camera's vertical field of view, c = min(ceil(L·fov /
// (r·downsampling)), pixels) per axis (L the ray length, r the voxel; downsampling 5: 6 × 13
// rays per section for the FLYBO camera on a 0.1 m map), from the camera's mount, stepping
// voxel by voxel (a supercover walk) to the range, the map box or the first occupied voxel,
// whichever comes first. A node's gain is the best sum of n_sections_fov consecutive sections;
// its yaw is their centre.
//
//  - Volumetric (ESM_IPP; the original's NaiveEvaluator): the unknown voxels the rays pass.
//  - Reconstruction (ESM_Recon; the original's VoxelWeightEvaluator): for an occupied voxel
//    at distance z the impact of one more observation, w / (w + W) with W the voxel's TSDF
//    weight and w the weight a frame at z adds relative to one at impact_reference_m
//    ((z_ref / z)⁴: rays per voxel ∝ 1/z², each weighted 1/z² in the original's TSDF),
//    counted where it exceeds min_impact_factor; an unknown voxel with an occupied voxel
//    among its 26 neighbours at checking_distance voxels (a frontier of a surface) counts
//    frontier_voxel_weight, any other unknown voxel new_voxel_weight; free voxels nothing.
//
// A voxel counts once per section, however many of its rays pass it (decisions.md, "ESM").
#pragma once

#include <cstdint>
#include <vector>

#include "voxplore/core/camera.hpp"
#include "voxplore/core/occupancy_map.hpp"

namespace voxplore {

enum class EsmGainKind { kVolumetric, kReconstruction };

struct EsmGainConfig {
  EsmGainKind kind = EsmGainKind::kVolumetric;
  int n_directions = 12;       ///< yaw sections around a node, [3, 360]
  int n_sections_fov = 3;      ///< sections one view spans, [1, n_directions]
  double downsampling = 5.0;   ///< rays per section: pixels over this, at the range, [0.1, 100]
  double ray_length_m = 0.0;   ///< 0: the camera's d_max; else (0, 100] m
  // Reconstruction gain (VoxelWeightEvaluator's defaults in the reconstruction planner).
  double frontier_voxel_weight = 1.0;  ///< [0, 1e6]
  double new_voxel_weight = 0.0;       ///< [0, 1e6]
  double min_impact_factor = 0.01;     ///< [0, 1]
  int checking_distance_voxels = 2;    ///< [1, 10]
  double impact_reference_m = 2.0;     ///< (0, 100] m
  /// Throws InvalidArgument naming the field, its value and the allowed range.
  void validate() const;
};

/// One node's view: the gain per section, the best window's sum and its centre yaw.
struct EsmView {
  std::vector<double> sections;
  double gain = 0.0;
  double yaw_rad = 0.0;
};

class EsmGain {
 public:
  explicit EsmGain(const EsmGainConfig& config = {});
  const EsmGainConfig& config() const { return config_; }

  /// The view from body position p_W (the camera at its mount, turned to each section).
  /// With no section seeing anything, the yaw is `yaw_hint_rad`.
  EsmView evaluate(const OccupancyMap& map, const CameraConfig& camera, const Vec3& p_W, double yaw_hint_rad = 0.0);

  /// What one section's rays pass, in order of visit, for a brute-force check: the voxels
  /// counted (linear indices, each once) and the section's gain.
  double sectionGain(const OccupancyMap& map, const CameraConfig& camera, const Vec3& p_W, int section,
                     std::vector<std::size_t>* counted = nullptr);

  /// The section grid's rays in the body frame of a vehicle at yaw 0 for `section` (unit
  /// vectors), and the camera's origin offset for it; exposed for tests.
  const std::vector<Vec3>& sectionRays(const OccupancyMap& map, const CameraConfig& camera, int section, Vec3* origin_B);

  /// Best window of n_sections_fov consecutive sections (ties: the first from section 0).
  static void chooseView(EsmView* view, int n_sections_fov, int n_directions, double yaw_hint_rad);

 private:
  void prepare(const OccupancyMap& map, const CameraConfig& camera);
  double contribution(const OccupancyMap& map, std::size_t linear, const Index3& v, double z_m) const;

  EsmGainConfig config_;
  // The rays of each section (body frame, yaw 0 = +x) and the camera offsets, for the camera
  // and the map resolution they were made for.
  CameraConfig camera_;
  double resolution_m_ = 0.0;
  bool prepared_ = false;
  std::vector<std::vector<Vec3>> rays_B_;
  std::vector<Vec3> origin_B_;
  double ray_length_m_ = 0.0;
  std::vector<std::pair<std::size_t, double>> visited_;  // scratch: (voxel, contribution)
};

}  // namespace voxplore
