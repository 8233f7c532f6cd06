// Writes depth frames into an OccupancyMap (thesis Algorithm 1, DESIGN §4.1).
#pragma once

#include <cstddef>
#include <memory>

#include "voxplore/core/camera.hpp"
#include "voxplore/core/depth_image.hpp"
#include "voxplore/core/occupancy_map.hpp"

namespace voxplore {

/// What one integrate() call did. Pixel counts add up to width × height.
struct IntegrationStats {
  std::size_t pixels_valid = 0;       ///< d_min ≤ d < d_max, d > 0
  std::size_t pixels_no_return = 0;   ///< no return by the map's DepthPixelPolicy: clear their ray
  std::size_t pixels_invalid = 0;     ///< every other pixel: ignored
  // The readings that are not valid, by kind (each is no return or invalid by the policy).
  std::size_t pixels_zero = 0;          ///< d == 0
  std::size_t pixels_beyond_range = 0;  ///< finite d ≥ d_max
  std::size_t pixels_below_range = 0;   ///< 0 < d < d_min
  std::size_t pixels_faulty = 0;        ///< NaN, ±inf or negative
  std::size_t hit_voxels = 0;         ///< distinct voxels holding surface hits
  std::size_t band_updates = 0;       ///< voxel updates by band ray casting (step a)
  std::size_t projection_updates = 0; ///< voxel updates by projection (step b)
  std::size_t state_changes = 0;      ///< voxels whose state changed (step c input)
  // Wall time of each step, milliseconds (steady clock).
  double pixel_ms = 0.0;       ///< back-projection and grouping of the pixels by hit voxel
  double band_ms = 0.0;        ///< step (a)
  double projection_ms = 0.0;  ///< step (b)
  double frontier_ms = 0.0;    ///< step (c) and commit
};

class DepthIntegrator {
 public:
  /// The camera the frames come from (its d_max bounds integration).
  explicit DepthIntegrator(const PinholeCamera& camera);
  ~DepthIntegrator();
  DepthIntegrator(DepthIntegrator&&) noexcept;
  DepthIntegrator& operator=(DepthIntegrator&&) noexcept;

  const PinholeCamera& camera() const;

  /// Integrates one frame taken at camera pose T_WC and commits the map update.
  /// Throws InvalidArgument (and leaves the map untouched) if the image size does not match
  /// the camera or T_WC is not a finite rigid transform; a measured rotation within
  /// kMeasuredPoseTolerance of orthonormal is re-orthonormalised (orthonormalisedPose). Bad
  /// pixels are ignored and counted by kind; the map's DepthPixelPolicy says which clear.
  /// A camera partly or wholly outside the map box is fine: everything is clipped to the box.
  IntegrationStats integrate(const DepthImage& depth, const Transform& T_WC, OccupancyMap& map);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace voxplore
