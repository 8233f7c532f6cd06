#include "sim/world/box_world.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "voxplore/core/error.hpp"

namespace voxplore::sim {
namespace {

bool validBox(const Aabb& b) {
  return b.min_W.allFinite() && b.max_W.allFinite() && (b.max_W.array() > b.min_W.array()).all();
}

// Distance from p to the boundary of box b (inside or outside).
double distanceToBoxSurface(const Aabb& b, const Vec3& p) {
  if (b.contains(p)) {
    const Vec3 d_lo = p - b.min_W, d_hi = b.max_W - p;
    return std::min(d_lo.minCoeff(), d_hi.minCoeff());
  }
  const Vec3 q = p.cwiseMax(b.min_W).cwiseMin(b.max_W);
  return (p - q).norm();
}

}  // namespace

BoxWorld::BoxWorld(const Aabb& room) : room_(room) {
  if (!validBox(room)) throw InvalidArgument("BoxWorld: the room box must be finite with max > min on every axis");
}

void BoxWorld::addSolid(const Aabb& box) {
  if (!validBox(box)) throw InvalidArgument("BoxWorld: a solid box must be finite with max > min on every axis");
  solids_.push_back(box);
}

DepthImage BoxWorld::render(const PinholeCamera& camera, const Transform& T_WC) const {
  requireRigidTransform(T_WC, "BoxWorld::render T_WC");
  const int W = camera.width(), H = camera.height();
  DepthImage img(W, H, 0.0f);
  const Mat3 R = T_WC.linear();
  const Vec3 o = T_WC.translation();
  const double inf = std::numeric_limits<double>::infinity();
  for (int v = 0; v < H; ++v) {
    for (int u = 0; u < W; ++u) {
      // Ray with unit z-depth per unit parameter: t is the z-depth of the hit (eq. 3.2).
      const Vec3 dir = R * camera.backProject(u, v, 1.0);
      double t_hit = inf;
      // Room: the ray leaves through the far slab face of each axis.
      double t_exit = inf, t_enter = -inf;
      for (int a = 0; a < 3; ++a) {
        if (dir[a] == 0.0) continue;
        double ta = (room_.min_W[a] - o[a]) / dir[a], tb = (room_.max_W[a] - o[a]) / dir[a];
        if (ta > tb) std::swap(ta, tb);
        t_enter = std::max(t_enter, ta);
        t_exit = std::min(t_exit, tb);
      }
      if (t_enter <= t_exit && t_exit > 0.0) t_hit = t_enter > 0.0 ? t_enter : t_exit;
      for (const Aabb& b : solids_) {
        double t0 = -inf, t1 = inf;
        bool miss = false;
        for (int a = 0; a < 3 && !miss; ++a) {
          if (dir[a] == 0.0) {
            miss = o[a] < b.min_W[a] || o[a] > b.max_W[a];
            continue;
          }
          double ta = (b.min_W[a] - o[a]) / dir[a], tb = (b.max_W[a] - o[a]) / dir[a];
          if (ta > tb) std::swap(ta, tb);
          t0 = std::max(t0, ta);
          t1 = std::min(t1, tb);
        }
        if (!miss && t0 <= t1 && t0 > 0.0) t_hit = std::min(t_hit, t0);
      }
      if (t_hit < camera.dMax()) img.at(u, v) = static_cast<float>(t_hit);
    }
  }
  return img;
}

double BoxWorld::distanceToSurface(const Vec3& p_W) const {
  double d = distanceToBoxSurface(room_, p_W);
  for (const Aabb& b : solids_) d = std::min(d, distanceToBoxSurface(b, p_W));
  return d;
}

TriangleMesh BoxWorld::toMesh() const {
  TriangleMesh m;
  m.addBox(room_.min_W, room_.max_W, true);
  for (const Aabb& b : solids_) m.addBox(b.min_W, b.max_W, false);
  return m;
}

bool BoxWorld::isFreeSpace(const Vec3& p_W) const {
  if (!room_.contains(p_W)) return false;
  for (const Aabb& b : solids_)
    if (b.contains(p_W)) return false;
  return true;
}

}  // namespace voxplore::sim
