#include "sim/box_scenes.hpp"

#include <cmath>

namespace voxplore::sim {
namespace {
constexpr double kPi = 3.14159265358979323846;
Aabb box(double x0, double y0, double z0, double x1, double y1, double z1) {
  return Aabb{Vec3(x0, y0, z0), Vec3(x1, y1, z1)};
}
}  // namespace

BoxWorld furnishedRoom() {
  BoxWorld w(box(-6.0, -4.5, 0.0, 6.0, 4.5, 3.0));
  w.addSolid(box(-0.3, -0.3, 0.0, 0.3, 0.3, 3.0));     // pillar
  w.addSolid(box(-4.5, 2.0, 0.0, -2.5, 3.0, 0.75));    // desk
  w.addSolid(box(2.5, 2.2, 0.0, 4.5, 3.2, 0.75));      // desk
  w.addSolid(box(2.0, -3.2, 0.0, 3.6, -2.4, 0.75));    // desk
  w.addSolid(box(-5.9, -4.0, 0.0, -5.5, 1.0, 2.0));    // shelves on the west wall
  w.addSolid(box(1.0, 4.1, 0.0, 4.0, 4.45, 1.8));      // shelves on the north wall
  w.addSolid(box(4.6, -4.3, 0.0, 5.8, -3.3, 1.4));     // cabinet
  w.addSolid(box(-3.0, -3.0, 2.6, 3.0, -2.7, 3.0));    // ceiling beam
  return w;
}

Aabb furnishedRoomMapBox(double margin_m) {
  const Aabb r = furnishedRoom().room();
  return Aabb{r.min_W - Vec3::Constant(margin_m), r.max_W + Vec3::Constant(margin_m)};
}

std::vector<Transform> furnishedRoomTour(int n) {
  std::vector<Transform> poses;
  poses.reserve(n);
  for (int k = 0; k < n; ++k) {
    const double s = static_cast<double>(k) / n;  // one loop
    const double a = 2.0 * kPi * s;
    const Vec3 p(3.0 * std::cos(a) - 0.5, 2.2 * std::sin(a), 1.2 + 0.2 * std::sin(3.0 * a));
    // Look ahead along the loop, sweeping ±60° around it, elevation within ±0.25 rad.
    const double heading = a + kPi / 2.0;
    const double yaw = heading + (kPi / 3.0) * std::sin(5.0 * a);
    const double elevation = 0.25 * std::sin(7.0 * a);
    poses.push_back(cameraPose(p, yaw, elevation));
  }
  return poses;
}

}  // namespace voxplore::sim
