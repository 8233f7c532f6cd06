// Geometric checks of a scene mesh: surface voxelisation, seal flood fill, start clearance.
// The thesis made every FLYBO scene closed ("absence de trou ou de passage indésirable",
// §3.3); these checks make that a tested property of every scene we ship.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "sim/world/scene.hpp"

namespace voxplore::sim {

/// Exact test of a triangle against a closed axis-aligned box given by centre and half
/// size (Akenine-Möller's separating axis test: 3 box axes, the triangle normal, 9 edge
/// cross products). Touching counts as overlapping.
bool triangleOverlapsBox(const Vec3& centre, const Vec3& half, const Vec3& a, const Vec3& b, const Vec3& c);

/// Triangles whose closed voxel cube they touch, on a grid anchored at box.min_W with
/// ceil(size / voxel) voxels per axis (the last layer may stick out of the box).
class SurfaceVoxels {
 public:
  /// Throws InvalidArgument for a non-positive voxel size, an empty box or more than 2^31 voxels.
  SurfaceVoxels(const Aabb& box, double voxel_m);

  /// Marks every voxel whose closed cube, grown by `tolerance_m`, overlaps a triangle.
  /// The tolerance absorbs the float rounding of vertices so that a wall lying exactly on
  /// a voxel face (a box face, usually) marks the voxels on both sides.
  void addMesh(const TriangleMesh& mesh, double tolerance_m = 1e-5);

  const Aabb& box() const { return box_; }
  double voxelSize() const { return voxel_m_; }
  const std::array<int, 3>& dims() const { return dims_; }
  std::size_t size() const { return occupied_.size(); }
  std::size_t index(int i, int j, int k) const {
    return static_cast<std::size_t>(i) + static_cast<std::size_t>(dims_[0]) *
                                             (static_cast<std::size_t>(j) + static_cast<std::size_t>(dims_[1]) * k);
  }
  bool occupied(int i, int j, int k) const { return occupied_[index(i, j, k)] != 0; }
  std::size_t numOccupied() const;
  Vec3 centre(int i, int j, int k) const;
  /// Voxel holding p_W; false if p_W is outside the grid.
  bool voxelOf(const Vec3& p_W, std::array<int, 3>* ijk) const;
  /// Volume of voxel (i, j, k) inside the box (smaller than voxel³ for a protruding last layer).
  double volumeInBox(int i, int j, int k) const;

 private:
  Aabb box_;
  double voxel_m_;
  std::array<int, 3> dims_{};
  std::vector<std::uint8_t> occupied_;
};

/// Result of a 6-connected flood fill of the free voxels from a seed point.
struct FloodFill {
  bool seed_in_grid = false;
  bool seed_free = false;          ///< the seed voxel (after inflation) is free
  bool sealed = false;             ///< the fill never stepped out of the box (the outside is a sink)
  Vec3 leak_W = Vec3::Zero();      ///< centre of the first boundary voxel the fill left the box through
  std::size_t reached_voxels = 0;
  double reached_volume_m3 = 0.0;  ///< volume of the reached voxels inside the box
  std::vector<std::uint8_t> reached;  ///< per voxel (SurfaceVoxels::index), 1 if reached

  bool reachedPoint(const SurfaceVoxels& voxels, const Vec3& p_W) const;
};

/// Fills the free voxels 6-connected to the voxel of `seed_W`. With `inflate_voxels` = n > 0
/// a voxel also counts as blocked when an occupied voxel lies within n voxels of it (Chebyshev
/// distance): a coarse erosion of free space by the vehicle size, used to test that a drone,
/// not only a voxel, can pass doors and stairwells.
FloodFill floodFillFree(const SurfaceVoxels& voxels, const Vec3& seed_W, int inflate_voxels = 0);

/// Nearest triangle to a point (exact point–triangle distance, brute force).
struct NearestSurface {
  double distance_m = 0.0;  ///< +inf for an empty mesh
  std::size_t triangle = 0;
  Vec3 closest_W = Vec3::Zero();
};
NearestSurface nearestSurface(const TriangleMesh& mesh, const Vec3& p_W);

/// True if p_W lies inside a solid: along most of a fixed set of 13 unaligned ray directions,
/// the first surface hit is seen from its back (the side opposite its CCW normal). Meshes
/// are outward oriented (room shells face inwards), so from free space the first hit is a
/// front face. Rays that hit nothing (open scenes) do not vote.
bool insideGeometry(const TriangleMesh& mesh, const Vec3& p_W);

/// The start pose checks the loader runs (cheap: no voxels).
struct StartCheck {
  bool inside_box = false;
  bool inside_geometry = false;
  NearestSurface nearest;
  /// Empty if the start is usable with `collision_radius_m`; otherwise the reason.
  std::string problem;
};
StartCheck checkStart(const TriangleMesh& mesh, const Aabb& box, const Vec3& p_W, double collision_radius_m);

/// Everything checkScene() found.
struct SceneReport {
  bool start_inside_box = false;
  bool start_inside_geometry = false;
  double start_clearance_m = 0.0;   ///< distance from the start to the nearest triangle
  std::size_t nearest_triangle = 0;
  bool sealed = false;              ///< the free space of the start does not reach outside the box
  Vec3 leak_W = Vec3::Zero();       ///< where it does, if not sealed
  double reachable_volume_m3 = 0.0; ///< free volume 6-connected to the start (observable volume bound)
  double voxel_m = 0.0;
  std::array<int, 3> dims{};
  std::size_t occupied_voxels = 0;
};

/// Voxelises the mesh over the scene box at `voxel_m` (0.2 m by default, as the shared scene
/// README's seal checks), flood fills from the start and measures the start clearance.
SceneReport checkScene(const Scene& scene, const TriangleMesh& mesh, double voxel_m = 0.2);

}  // namespace voxplore::sim
