// Reconstruction TSDF (DESIGN §6, thesis §3.5): a fine signed distance field, separate from the
// occupancy map, fed by the same depth frames and poses, from which the reconstructed surface is
// extracted (mesh and point cloud). The onboard binary and the simulator both use it; the
// simulator scores it against a ground truth (sim/eval).
//
// Sparse: 8³-voxel blocks (3 cm voxels: 24 cm blocks) are allocated where depth readings
// fall, in a hash map, since the scene boxes are far too large for a dense 3 cm grid.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

#include "voxplore/recon/triangle_mesh.hpp"
#include "voxplore/core/camera.hpp"
#include "voxplore/core/depth_image.hpp"
#include "voxplore/core/occupancy_map.hpp"

namespace voxplore {

struct ReconstructionConfig {
  double voxel_m = 0.03;       ///< voxel edge (DESIGN §6: 3 cm)
  double truncation_m = 0.09;  ///< truncation distance (DESIGN §6: 9 cm)
  double max_weight = 100.0;   ///< cap of the running-average weight (keeps it adaptive)
  int pixel_stride = 4;        ///< pixels sampled in u and v to allocate blocks (every voxel is updated)
  int threads = 2;             ///< threads updating blocks (results do not depend on it)
  /// Throws InvalidArgument naming the field, its value and the allowed range.
  void validate() const;
};

class ReconstructionTsdf {
 public:
  static constexpr int kBlockEdge = 8;

  explicit ReconstructionTsdf(const ReconstructionConfig& config = {});
  ~ReconstructionTsdf();
  ReconstructionTsdf(ReconstructionTsdf&&) noexcept;
  ReconstructionTsdf& operator=(ReconstructionTsdf&&) noexcept;

  const ReconstructionConfig& config() const;

  /// Projective TSDF update with one frame taken at camera pose T_WC (optical frame): blocks
  /// around the readings are allocated, then every voxel of those blocks in front of its
  /// pixel's reading (or up to the truncation behind it) fuses d = reading − z, clipped to the
  /// truncation, with weight 1. No-return and invalid (NaN, negative) pixels add nothing.
  /// Throws InvalidArgument if the image size differs from the camera's or T_WC is not rigid
  /// (a measured rotation within kMeasuredPoseTolerance is re-orthonormalised).
  void integrate(const DepthImage& depth, const PinholeCamera& camera, const Transform& T_WC);

  /// Sets voxel ijk (centre (ijk + ½)·voxel_m) as if measured: signed distance in metres and
  /// weight (> 0). For tests and priors.
  void setVoxel(const Index3& ijk, float sdf_m, float weight);
  /// False if the voxel was never observed.
  bool voxel(const Index3& ijk, float* sdf_m, float* weight) const;

  /// Zero-level surface by marching tetrahedra (each cube of 8 observed voxel centres split
  /// into the 6 tetrahedra of its main diagonal, which tile space conformingly: the mesh has
  /// no cracks and no ambiguous cases), vertices shared along edges, normals pointing out of
  /// the negative (inside) region. Degenerate triangles are skipped.
  TriangleMesh extractMesh() const;

  /// The reconstructed point cloud: the vertices of extractMesh() (zero crossings on the edges
  /// of its tetrahedra in cubes with every corner observed), computed without the mesh. This
  /// is the cloud the FLYBO metrics score (thesis §3.5: points on the reconstructed surface).
  std::vector<Vec3> surfacePoints() const;

  std::size_t numBlocks() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace voxplore
