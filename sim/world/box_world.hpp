// Analytic world of axis-aligned boxes with an exact z-depth renderer (ray–box slabs).
// The camera flies inside a room box (its inner faces are the walls); solid boxes stand
// inside it. Used by the map demo, the map tests and benchmarks before the mesh renderer.
#pragma once

#include <vector>

#include "voxplore/core/camera.hpp"
#include "voxplore/core/depth_image.hpp"
#include "voxplore/recon/triangle_mesh.hpp"

namespace voxplore::sim {

struct Aabb {
  Vec3 min_W;
  Vec3 max_W;
  bool contains(const Vec3& p_W) const {
    return (p_W.array() >= min_W.array()).all() && (p_W.array() <= max_W.array()).all();
  }
};

class BoxWorld {
 public:
  /// Throws InvalidArgument if the room is empty or not finite.
  explicit BoxWorld(const Aabb& room);

  /// Adds a solid box (clipped to the room when rendering). Throws InvalidArgument if empty.
  void addSolid(const Aabb& box);

  const Aabb& room() const { return room_; }
  const std::vector<Aabb>& solids() const { return solids_; }

  /// Exact z-depth image seen from T_WC; surfaces at z-depth ≥ d_max read 0 (no return).
  DepthImage render(const PinholeCamera& camera, const Transform& T_WC) const;

  /// Distance from p_W to the nearest surface (room faces and solid faces).
  double distanceToSurface(const Vec3& p_W) const;

  /// The same world as a triangle mesh (room faces pointing inwards), for the mesh renderer.
  TriangleMesh toMesh() const;

  /// True if p_W is inside the room and outside every solid.
  bool isFreeSpace(const Vec3& p_W) const;

 private:
  Aabb room_;
  std::vector<Aabb> solids_;
};

}  // namespace voxplore::sim
