// The POWERPLANT generator (outdoor, one level).
#include "sim/world/generators/families.hpp"

#include <algorithm>
#include <cmath>

#include "sim/world/generators/props.hpp"

namespace voxplore::sim::generators {

// POWERPLANT (Table 3.1: outdoor, 1 level, low complexity, 33 × 31 × 26; the FLYBO mesh has
// ~2000 triangles): boiler house and turbine hall, chimney, storage tanks, a tall open steel
// structure with grating floors and bracing, a pipe bridge, a conveyor, a transformer yard.

void buildPowerplant(Builder& b, Rng& rng, const ParamValues& p) {
  const double clutter = p.at("clutter"), H = 26.0;
  const double bx0 = rng.uniform(1.0, 3.0), hb = rng.uniform(14.0, 18.0), ht = rng.uniform(7.0, 8.0);
  b.solid(Vec3(bx0, -14.0, 0.0), Vec3(bx0 + 12.0, -2.0, hb));
  b.solid(Vec3(bx0, -2.0, 0.0), Vec3(bx0 + 12.0, 4.0, ht));
  for (int i = 0; i < count(3, clutter); ++i) {
    const double x = bx0 + rng.uniform(1.5, 10.5), y = rng.uniform(-12.5, -3.5);
    b.solid(Vec3(x - 0.8, y - 0.6, hb), Vec3(x + 0.8, y + 0.6, hb + rng.uniform(1.0, 2.5)));
  }
  const double chx = rng.uniform(10.0, 13.0), chy = rng.uniform(6.0, 11.0);
  b.cylinder(Vec3(chx, chy, 0.0), Vec3(chx, chy, 2.0), 2.2, 16);
  b.cylinder(Vec3(chx, chy, 2.0), Vec3(chx, chy, 25.0), 1.5, 16);
  // Open steel structure: columns on a 5 m grid, beams every 5 m, gratings on some bays.
  const double sx[3] = {-15.0, -10.0, -5.0}, sy[3] = {-14.0, -9.5, -5.0};
  for (double x : sx)
    for (double y : sy) b.solid(Vec3(x - 0.2, y - 0.2, 0.0), Vec3(x + 0.2, y + 0.2, 20.0));
  for (double z = 5.0; z <= 20.0; z += 5.0) {
    for (double y : sy) b.solid(Vec3(sx[0], y - 0.15, z - 0.3), Vec3(sx[2], y + 0.15, z));
    for (double x : sx) b.solid(Vec3(x - 0.15, sy[0], z - 0.3), Vec3(x + 0.15, sy[2], z));
  }
  Placer pl;
  for (double z : {10.0, 15.0, 20.0})
    for (int i = 0; i < 2; ++i)
      for (int j = 0; j < 2; ++j) {
        if (!(z == 10.0 && i == 1 && j == 0) && !rng.chance(0.6)) continue;  // one bay always floored
        b.solid(Vec3(sx[i], sy[j], z), Vec3(sx[i + 1], sy[j + 1], z + 0.08));
        if (z < 20.0 && rng.chance(0.6 * std::min(clutter, 1.0))) {
          const double x = 0.5 * (sx[i] + sx[i + 1]) + rng.uniform(-1.0, 1.0), y = sy[j] + 1.2;
          tankV(b, rng, x, y, z + 0.08, 0.7, 1.8);
        }
      }
  for (int i = 0; i < 2; ++i) {  // X bracing on the outer faces
    const double y = sy[0] + 0.25, x0 = sx[i], x1 = sx[i + 1];
    for (double z = 0.0; z < 20.0; z += 5.0) {
      b.cylinder(Vec3(x0, y, z + 0.15), Vec3(x1, y, z + 4.7), 0.1, 6);
      b.cylinder(Vec3(x1, y, z + 0.15), Vec3(x0, y, z + 4.7), 0.1, 6);
    }
  }
  pl.block(zone(-15.5, -14.5, -4.5, -4.5, 0.0, H));
  // Pipe bridge from the steel structure to the boiler house.
  const double yb = rng.uniform(-12.5, -7.0), zb = 8.0;
  for (double dy : {-0.45, 0.0, 0.45}) b.cylinder(Vec3(-5.0, yb + dy, zb), Vec3(bx0, yb + dy, zb), 0.2, 10);
  const double xm = 0.5 * (-5.0 + bx0);
  b.solid(Vec3(xm - 0.2, yb - 0.8, 0.0), Vec3(xm + 0.2, yb - 0.5, zb - 0.2));
  b.solid(Vec3(xm - 0.2, yb + 0.5, 0.0), Vec3(xm + 0.2, yb + 0.8, zb - 0.2));
  b.solid(Vec3(xm - 0.2, yb - 0.8, zb - 0.35), Vec3(xm + 0.2, yb + 0.8, zb - 0.2));
  pl.block(zone(-5.0, yb - 1.0, bx0, yb + 1.0, 0.0, H));
  pl.block(zone(bx0 - 0.5, -14.5, bx0 + 12.5, 4.5, 0.0, H));
  pl.block(zoneAround(Vec3(chx, chy, 0.0), 2.4, 0.0, H));
  // Conveyor from the coal yard up to the boiler house roof, on trestles.
  const Vec3 c0(-2.0, 13.0, 1.5), c1(bx0 + 4.0, -3.0, hb - 1.0);
  b.cylinder(c0, c1, 0.7, 10);
  for (double f : {0.25, 0.5}) {
    const Vec3 q = c0 + f * (c1 - c0);
    b.solid(Vec3(q.x() - 0.2, q.y() - 0.2, 0.0), Vec3(q.x() + 0.2, q.y() + 0.2, q.z() - 0.6));
  }
  for (int i = 0; i < 8; ++i) {  // reserve the conveyor segment by segment, not its bounding box
    const Vec3 q0 = c0 + (i / 8.0) * (c1 - c0), q1 = c0 + ((i + 1) / 8.0) * (c1 - c0);
    pl.block(zone(std::min(q0.x(), q1.x()) - 1.0, std::min(q0.y(), q1.y()) - 1.0, std::max(q0.x(), q1.x()) + 1.0,
                  std::max(q0.y(), q1.y()) + 1.0, 0.0, H));
  }

  const Vec3 start(-8.0, 8.0, 1.2);
  pl.block(zoneAround(start, 2.0, 0.0, H));
  for (const Vec3& q : {Vec3(-7.5, -7.25, 1.2), Vec3(-12.5, -11.75, 13.5), Vec3(-14.0, 14.0, 1.2), Vec3(14.5, 14.0, 1.2),
                        Vec3(6.0, 14.5, 1.2), Vec3(bx0 + 6.0, -8.0, hb + 3.5), Vec3(-3.0, -3.0, 22.0)}) {
    b.probe(q);
    pl.block(zoneAround(q, 0.8, 0.0, H));
  }
  const Rect site{-16.3, -15.3, 16.3, 15.3};
  for (int i = 0; i < count(3, clutter); ++i) {
    const double r0 = rng.uniform(1.6, 2.6), h = rng.uniform(5.0, 9.0);
    for (double r = r0; r >= 1.4; r -= 0.4)  // the yard is crowded: a smaller tank where a big one does not fit
      if (auto f = placeFree(rng, pl, site, 0.0, 2.0 * r + 0.4, 2.0 * r + 0.4, H, 1.0)) {
        tankV(b, rng, f->x, f->y, 0.0, r, h);
        break;
      }
  }
  for (int i = 0; i < count(4, clutter); ++i)
    if (auto f = placeFree(rng, pl, site, 0.0, 2.0, 1.6, H, 1.0)) {
      b.localBox(*f, -1.0, 1.0, -0.8, 0.8, 0.0, 2.2);
      for (double a : {-0.6, 0.0, 0.6}) b.localCylinderZ(*f, a, 0.0, 0.1, 2.2, 3.0, 6);
    }
}

}  // namespace voxplore::sim::generators
