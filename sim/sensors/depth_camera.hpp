// Simulated depth camera: Embree 3 ray casting of a triangle mesh (thesis §3.4.1).
//
// The image is the ideal z-depth of the pinhole camera of thesis eq. 3.1 / 3.2; noise is
// added separately (sim/sensors/sensor_noise.hpp). Embree stays behind a pimpl so that including this
// header does not pull in <embree3/rtcore.h>.
#pragma once

#include <memory>

#include "voxplore/recon/triangle_mesh.hpp"
#include "voxplore/core/camera.hpp"
#include "voxplore/core/depth_image.hpp"

namespace voxplore::sim {

/// Renders z-depth images of a static triangle mesh.
///
/// The Embree device and scene (BVH) are built once, in the constructor; render() and
/// castRay() are const and may be called concurrently from several threads.
class DepthCamera {
 public:
  /// Builds the acceleration structure of `mesh` (copied; the mesh may be destroyed after).
  /// `num_threads` (1 .. 256) is used both for the BVH build and by every render() call,
  /// which splits the image rows between that many threads (the calling thread is one of
  /// them). Throws InvalidArgument for an empty or invalid mesh (TriangleMesh::validate) or a
  /// thread count out of range, and Error with Embree's message if Embree fails.
  DepthCamera(const TriangleMesh& mesh, const PinholeCamera& camera, int num_threads = 1);
  ~DepthCamera();
  /// Movable (a moved-from camera may only be destroyed or assigned to), not copyable.
  DepthCamera(DepthCamera&&) noexcept;
  DepthCamera& operator=(DepthCamera&&) noexcept;
  DepthCamera(const DepthCamera&) = delete;
  DepthCamera& operator=(const DepthCamera&) = delete;

  const PinholeCamera& camera() const;
  int numThreads() const;

  /// z-depth image (metres) seen by a camera at T_WC, which maps optical-frame points
  /// (z forward, x right, y down) to world. Pixel (u, v) is the ray through image coordinate
  /// (u, v) (eq. 3.2, no half-pixel offset; through the lens model of a distorted camera).
  /// 0 = no return: nothing hit, or a hit at z-depth ≥ d_max; NaN = a hit closer than d_min
  /// (no reading). The result does not depend on the thread count, bit for bit.
  /// Throws InvalidArgument if T_WC is not a finite rigid transform.
  DepthImage render(const Transform& T_WC) const;

  /// Same as render(T_WC), writing into `*image` (reallocated only if its size differs from
  /// the camera's), so a simulation loop renders without allocating.
  void render(const Transform& T_WC, DepthImage* image) const;

  /// Distance (metres along the normalised direction) from origin_W to the first surface hit
  /// within t_max, or +infinity if there is none. For collision and visibility checks.
  /// Throws InvalidArgument for a non-finite origin, a zero or non-finite direction or a
  /// t_max that is not positive (t_max may be +infinity).
  float castRay(const Vec3& origin_W, const Vec3& dir_W, float t_max) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace voxplore::sim
