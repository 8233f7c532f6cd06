// The WAREHOUSE generator and its pallet racks.
#include "sim/world/generators/families.hpp"

#include <algorithm>
#include <vector>

#include "sim/world/generators/props.hpp"

namespace voxplore::sim::generators {

// WAREHOUSE (Table 3.1: 1 room, 2 levels, "a large central empty space surrounded by many
// industrial equipments", 40 × 20 × 12): pallet racks along both long walls and back-to-back
// rows around the central void (each row with a cross aisle), a mezzanine (the second level)
// at the east end over two offices, a loading area at the west end, roof trusses and lamps.

namespace {

void rackRow(Builder& b, Rng& rng, double x0, int bays, double bay, double y0, double y1, bool double_deep,
             double clutter) {
  const double hr = rng.uniform(6.5, 8.5);
  const int levels = rng.integer(4, 5);
  const double spacing = hr / levels;
  const int gap_bay = double_deep ? rng.integer(2, bays - 3) : -1;
  std::vector<double> faces = {y0, y1};
  if (double_deep) faces.push_back(0.5 * (y0 + y1));
  for (int i = 0; i <= bays; ++i) {
    const double x = x0 + i * bay;
    for (double y : faces) {
      const double ylo = std::clamp(y - 0.05, y0, y1 - 0.1);
      b.solid(Vec3(x - 0.05, ylo, 0.0), Vec3(x + 0.05, ylo + 0.1, hr));
    }
  }
  const double fill = std::min(1.0, 0.75 * clutter);
  for (int i = 0; i < bays; ++i) {
    if (i == gap_bay) continue;
    const double bx0 = x0 + i * bay + 0.05, bx1 = x0 + (i + 1) * bay - 0.05;
    for (int l = 0; l <= levels; ++l) {
      const double z = l * spacing;
      if (l > 0) b.solid(Vec3(bx0, y0, z - 0.12), Vec3(bx1, y1, z));
      if (l == levels) break;
      const int sections = double_deep ? 2 : 1;
      for (int s = 0; s < sections; ++s) {
        const double sy0 = double_deep ? (s == 0 ? y0 : 0.5 * (y0 + y1)) : y0;
        const double sy1 = double_deep ? (s == 0 ? 0.5 * (y0 + y1) : y1) : y1;
        for (int k = 0; k < 2; ++k) {
          if (!rng.chance(fill)) continue;
          const double px0 = bx0 + 0.1 + k * 1.2, h = rng.uniform(0.4, spacing - 0.4);
          b.solid(Vec3(px0, sy0 + 0.08, z), Vec3(px0 + 1.05, sy1 - 0.08, z + h));
        }
      }
    }
  }
}

}  // namespace

void buildWarehouse(Builder& b, Rng& rng, const ParamValues& p) {
  const double H = 12.0, clutter = p.at("clutter");
  const int bays = 10;
  const double bay = 2.6, xr0 = -13.0;
  for (const double s : {-1.0, 1.0}) {
    rackRow(b, rng, xr0, bays, bay, s > 0 ? 8.6 : -9.7, s > 0 ? 9.7 : -8.6, false, clutter);
    rackRow(b, rng, xr0, bays, bay, s > 0 ? 4.3 : -6.5, s > 0 ? 6.5 : -4.3, true, clutter);
  }
  // Roof trusses and hanging lamps.
  for (double x = -17.5; x <= 17.5; x += 5.0) {
    b.solid(Vec3(x - 0.15, -10.0, 11.2), Vec3(x + 0.15, 10.0, 11.6));
    b.solid(Vec3(x - 0.05, -10.0, 11.6), Vec3(x + 0.05, 10.0, 12.0));
    for (double y : {-2.5, 2.5}) {
      b.solid(Vec3(x - 0.02, y - 0.02, 10.8), Vec3(x + 0.02, y + 0.02, 11.2));
      b.solid(Vec3(x - 0.3, y - 0.15, 10.65), Vec3(x + 0.3, y + 0.15, 10.8));
    }
  }
  // Mezzanine at the east end (level 2), stairs from the central void, offices below.
  const double mx = 14.0, deck_z = 4.0;
  b.slab({mx, -10.0, 20.0, 10.0}, deck_z - 0.2, deck_z, {});
  const double ys = rng.uniform(-3.5, 2.3);
  b.stairs(0, mx - stairLength(deck_z), 1, ys, ys + 1.2, 0.0, deck_z, 0.0);
  for (double y = -8.0; y <= 8.0; y += 4.0) {
    const double yc = (y > ys - 0.5 && y < ys + 1.7) ? ys + 1.7 : y;
    b.solid(Vec3(mx, yc - 0.15, 0.0), Vec3(mx + 0.3, yc + 0.15, deck_z - 0.2));
  }
  b.railing(mx + 0.05, -9.95, mx + 0.05, ys, deck_z);
  b.railing(mx + 0.05, ys + 1.2, mx + 0.05, 9.95, deck_z);
  const double d1 = rng.uniform(-8.0, -2.5), d2 = rng.uniform(2.5, 8.0);
  b.wall(1, 16.5, -10.0, 10.0, 0.0, deck_z - 0.2, 0.15, {{d1 - 0.5, d1 + 0.5, 0.0, 2.1}, {d2 - 0.5, d2 + 0.5, 0.0, 2.1}});
  b.wall(0, 0.0, 16.5, 20.0, 0.0, deck_z - 0.2, 0.15, {});

  Placer pl;
  const Vec3 start(0.0, 0.0, 1.2);
  pl.block(zoneAround(start, 1.5, 0.0, H));
  pl.block(zone(mx - stairLength(deck_z) - 0.5, ys - 0.5, mx + 0.3, ys + 1.7, 0.0, H));
  pl.block(zone(mx, ys - 0.5, mx + 1.8, ys + 1.7, deck_z, H));
  for (const Vec3& q : {Vec3(0.0, 7.55, 1.2), Vec3(0.0, -7.55, 1.2), Vec3(0.0, 0.0, 10.0), Vec3(18.3, d1, 1.2),
                        Vec3(18.3, d2, 1.2), Vec3(17.0, 0.0, deck_z + 1.2), Vec3(-16.5, 0.0, 1.2)}) {
    b.probe(q);
    pl.block(zoneAround(q, 0.6, 0.0, H));
  }
  for (double d : {d1, d2}) pl.block(zone(15.3, d - 0.8, 17.7, d + 0.8, 0.0, deck_z));
  // Offices under the mezzanine, storage on it.
  for (const Rect& office : {Rect{16.6, -10.0, 20.0, -0.1}, Rect{16.6, 0.1, 20.0, 10.0}}) {
    for (int i = 0; i < count(2, clutter); ++i)
      if (auto f = placeAtWall(rng, pl, office, 0.0, 1.4, 1.5, 1.3, 0.5)) workstation(b, rng, *f);
    if (rng.chance(0.7 * std::min(clutter, 1.0)))
      if (auto f = placeAtWall(rng, pl, office, 0.0, 0.9, 0.36, 2.0, 0.4)) bookcase(b, rng, *f, 0.9, 2.0);
  }
  const Rect top{mx + 0.4, -9.9, 19.9, 9.9};
  for (int i = 0; i < count(6, clutter); ++i)
    if (auto f = placeFree(rng, pl, top, deck_z, 1.2, 0.8, 2.0, 0.6)) palletStack(b, rng, *f, 1.6);
  for (int i = 0; i < count(2, clutter); ++i)
    if (auto f = placeAtWall(rng, pl, top, deck_z, 0.9, 0.36, 2.2, 0.4)) bookcase(b, rng, *f, 0.9, 2.2);
  // Loading area at the west end: dock doors, a container, pallet stacks, a forklift.
  for (double y : {-6.0, 0.0, 6.0}) b.solid(Vec3(-20.0, y - 1.5, 0.0), Vec3(-19.95, y + 1.5, 3.5));
  const Rect dock{-19.9, -9.9, xr0 - 0.5, 9.9};
  if (rng.chance(0.7 * std::min(clutter, 1.0)))
    if (auto f = placeFree(rng, pl, dock, 0.0, 2.44, 6.06, 2.6, 0.8)) container(b, *f);
  for (int i = 0; i < count(8, clutter); ++i)
    if (auto f = placeFree(rng, pl, dock, 0.0, 1.2, 0.8, 2.0, 0.5)) palletStack(b, rng, *f, 1.6);
  if (clutter > 0.0)
    if (auto f = placeFree(rng, pl, dock, 0.0, 1.2, 3.0, 2.6, 0.8)) {
      b.localBox(*f, -0.6, 0.6, -1.1, 0.9, 0.0, 1.2);
      b.localBox(*f, -0.4, 0.4, 0.9, 1.0, 0.0, 2.5);
      b.localBox(*f, -0.5, 0.5, 1.0, 1.5, 0.1, 0.15);
    }
  // A few pallets at the edges of the central void.
  for (int i = 0; i < count(4, clutter); ++i)
    if (auto f = placeFree(rng, pl, {xr0, -4.2, 13.0, 4.2}, 0.0, 1.2, 0.8, 2.0, 1.0)) palletStack(b, rng, *f, 1.4);
}

}  // namespace voxplore::sim::generators
