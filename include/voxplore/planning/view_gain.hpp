// Expected unknown volume seen from a viewpoint and the yaw that sees most of it (thesis
// §2.5.5, eq. 2.3–2.4).
#pragma once

#include <vector>

#include "voxplore/core/occupancy_map.hpp"

namespace voxplore {

struct ViewGainConfig {
  double step_rad = 0.017453292519943295;   ///< panorama resolution in azimuth and elevation (1°)
  double fov_h_rad = 1.5707963267948966;    ///< camera horizontal field of view (window width)
  double fov_v_rad = 1.2869724218144875;    ///< camera vertical field of view (elevations cast)
  double d_max_m = 5.0;                     ///< ray length (camera range)
  /// The camera's mount (CameraConfig::T_BC): its height above the body origin, and the
  /// elevation of its optical axis (the cast elevations are centred on it). Its horizontal
  /// offset turns with the yaw the gain is choosing and is neglected (decisions.md).
  double camera_height_m = 0.0;
  double camera_elevation_rad = 0.0;
  /// Throws InvalidArgument naming the field, its value and the allowed range.
  void validate() const;
};

struct ViewGain {
  double best_yaw_rad = 0.0;       ///< centre of the best fov_h-wide window (eq. 2.4)
  double gain_m3 = 0.0;            ///< U: unknown volume in that window
  std::vector<double> column_m3;   ///< unknown volume per azimuth column, column i at i·step
};

/// Casts the panorama from p_W: per ray, the first unknown segment [d_a, d_b) (an occupied
/// voxel before any unknown one gives 0) counts the volume of its truncated pyramid
/// (4/3)·tan(α/2)·tan(β/2)·(d_b³ − d_a³) (eq. 2.3, not squared as in the original code). Rays
/// stop at the map box.
ViewGain computeViewGain(const OccupancyMap& map, const Vec3& p_W, const ViewGainConfig& config);

}  // namespace voxplore
