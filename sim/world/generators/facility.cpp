// The FACILITY A, B and C generators and the industrial fit-out of their plant rooms.
#include "sim/world/generators/families.hpp"

#include <algorithm>

#include "sim/world/generators/props.hpp"

namespace voxplore::sim::generators {

// Shared industrial fit-out of one room (FACILITY A–C): vertical tanks piped up into a
// header, pumps piped into it too, electrical cabinets, machines, horizontal tanks.

namespace {

struct Header {
  int axis;    ///< the header runs along x (0) or y (1)
  double at;   ///< its across coordinate
  double z;    ///< its height
};

void equipRoom(Builder& b, Rng& rng, Placer& pl, const Rect& room, double zf, double z_max, const Header* header,
               double clutter, double tanks, double pumps) {
  const double z_run = header ? header->z - 0.45 : z_max;  // connection runs pass under the header
  const double tank_top = (header ? z_run - 0.15 : z_max) - zf;
  for (int i = 0; i < count(tanks, clutter); ++i) {
    const double r = rng.uniform(0.6, 1.1);
    const double h = rng.uniform(0.5, 1.0) * (tank_top - kTankExtra);
    if (h < 1.0) break;
    if (auto f = placeFree(rng, pl, room.inset(0.1), zf, 2.0 * r + 0.2, 2.0 * r + 0.2, h + kTankExtra, 0.9)) {
      const double top = tankV(b, rng, f->x, f->y, zf, r, h);
      if (header) connectToHeader(b, Vec3(f->x, f->y, top), z_run, header->axis, header->at, header->z, 0.08);
    }
  }
  for (int i = 0; i < count(pumps, clutter); ++i)
    if (auto f = placeFree(rng, pl, room.inset(0.1), zf, 1.2, 0.7, 1.0, 0.7)) {
      const Vec3 out = pumpSkid(b, *f);
      if (header) connectToHeader(b, out, z_run, header->axis, header->at, header->z, 0.07);
    }
  for (int i = 0; i < count(1, clutter); ++i) {
    const double w = rng.uniform(1.2, 2.8);
    if (auto f = placeAtWall(rng, pl, room, zf, w, 0.6, 2.3, 0.5)) cabinetRow(b, *f, w);
  }
  for (int i = 0; i < count(1, clutter); ++i) {
    const double w = rng.uniform(0.8, 2.0), d = rng.uniform(0.6, 1.4), h = rng.uniform(0.8, 1.8);
    if (auto f = placeFree(rng, pl, room.inset(0.1), zf, w, d + 0.3, h + 0.4, 0.7)) machine(b, rng, *f, w, d, h);
  }
  if (rng.chance(0.5 * std::min(clutter, 1.0))) {
    const double l = rng.uniform(2.0, 3.5), r = rng.uniform(0.4, 0.7);
    if (0.3 + 2.0 * r < z_run - zf - 0.3)
      if (auto f = placeFree(rng, pl, room.inset(0.1), zf, l, 2.0 * r, 0.3 + 2.0 * r, 0.8)) tankH(b, *f, l, r);
  }
}

}  // namespace

// FACILITY A (Table 3.1: 1 room, high complexity, 12 × 14 × 6): tanks, pumps, a pipe header
// on trapezes, cable trays and a ventilation duct under the ceiling, pipes along a wall,
// risers from floor to ceiling.
void buildFacilityA(Builder& b, Rng& rng, const ParamValues& p) {
  const double H = 6.0, clutter = p.at("clutter");
  const Rect room{-6.0, -7.0, 6.0, 7.0};
  Placer pl;
  const Vec3 start(-3.0, 5.5, 1.2);
  pl.block(zoneAround(start, 1.2, 0.0, 3.2));
  for (const Vec3& q : {Vec3(3.5, 5.0, 1.2), Vec3(-3.5, -4.5, 1.2), Vec3(3.5, -5.0, 1.2), Vec3(0.0, 0.5, 1.2)}) {
    b.probe(q);
    pl.block(zoneAround(q, 0.6, 0.0, 3.2));
  }
  const Header header{1, rng.uniform(-2.5, 2.5), 4.9};
  pipeHeader(b, rng, header.axis, header.at, -7.0, 7.0, header.z, 3, H);
  // Low pipes on supports along the west wall.
  for (double c = -6.0; c <= 6.0; c += 2.0) b.solid(Vec3(-6.0, c - 0.05, 0.0), Vec3(-5.2, c + 0.05, 0.45));
  b.cylinder(Vec3(-5.75, -7.0, 0.6), Vec3(-5.75, 7.0, 0.6), 0.15, 10);
  b.cylinder(Vec3(-5.4, -7.0, 0.57), Vec3(-5.4, 7.0, 0.57), 0.12, 10);
  pl.block(zone(-6.0, -7.0, -5.1, 7.0, 0.0, 1.0));
  // Ventilation duct along the east wall with a drop into an air handler.
  b.solid(Vec3(4.9, -7.0, 5.0), Vec3(5.6, 7.0, 5.5));
  const double yd = rng.uniform(-5.0, 3.0);
  if (pl.take(zone(4.6, yd - 0.8, 6.0, yd + 0.8, 0.0, 5.0), 0.0)) {
    b.solid(Vec3(4.7, yd - 0.8, 0.0), Vec3(6.0, yd + 0.8, 1.8));
    b.solid(Vec3(5.0, yd - 0.3, 1.8), Vec3(5.5, yd + 0.3, 5.0));
  }
  for (int i = 0; i < 2; ++i) cableTray(b, 0, rng.uniform(-6.0, 6.0), -6.0, 6.0, 5.7, 0.4, H);
  equipRoom(b, rng, pl, room, 0.0, H, &header, clutter, 3.0, 3.0);
  for (int i = 0; i < count(3, clutter); ++i)
    if (auto f = placeFree(rng, pl, room.inset(0.2), 0.0, 0.3, 0.3, H, 0.6))
      b.cylinder(Vec3(f->x, f->y, 0.0), Vec3(f->x, f->y, H), 0.1, 8);
}

// FACILITY B (Table 3.1: 2 rooms joined by a door, 19 × 17 × 4.6): two plant rooms with
// tanks, pumps and pipes; the header crosses both rooms through the dividing wall.
void buildFacilityB(Builder& b, Rng& rng, const ParamValues& p) {
  const double H = 4.6, clutter = p.at("clutter"), t = 0.25;
  const double xw = rng.uniform(-1.0, 1.5), yd = rng.uniform(-5.0, 5.0);
  b.wall(1, xw, -8.5, 8.5, 0.0, H, t, {{yd - 0.8, yd + 0.8, 0.0, 2.5}});
  Placer pl;
  pl.block(zone(xw - 1.8, yd - 1.1, xw + 1.8, yd + 1.1, 0.0, H));
  const Vec3 start(-7.5, 5.5, 1.2);
  pl.block(zoneAround(start, 1.2, 0.0, 3.0));
  for (const Vec3& q : {Vec3(-7.5, -5.5, 1.2), Vec3(-3.5, 0.0, 1.2), Vec3(6.5, 5.5, 1.2), Vec3(6.5, -5.5, 1.2),
                        Vec3(xw - 1.0, yd, 1.2), Vec3(xw + 1.0, yd, 1.2)}) {
    b.probe(q);
    pl.block(zoneAround(q, 0.6, 0.0, 3.0));
  }
  const double yh = (rng.chance(0.5) ? 1.0 : -1.0) * rng.uniform(2.5, 6.0);
  const Header header{0, yh, 3.8};
  pipeHeader(b, rng, header.axis, header.at, -9.5, 9.5, header.z, 3, H);
  const Rect west{-9.5, -8.5, xw - 0.5 * t, 8.5}, east{xw + 0.5 * t, -8.5, 9.5, 8.5};
  cableTray(b, 1, rng.uniform(west.x0 + 1.0, west.x1 - 1.0), -8.5, 8.5, 4.3, 0.4, H);
  cableTray(b, 1, rng.uniform(east.x0 + 1.0, east.x1 - 1.0), -8.5, 8.5, 4.3, 0.4, H);
  equipRoom(b, rng, pl, west, 0.0, H, &header, clutter, 2.0, 3.0);
  equipRoom(b, rng, pl, east, 0.0, H, &header, clutter, 2.0, 3.0);
}

// FACILITY C (Table 3.1: 5 connected rooms, 2 levels, 38 × 22 × 6): a west plant room (the
// start), a control room, a main hall with a mezzanine (the second level) reached by stairs,
// and two east rooms; a closed-off service void in the south-west corner.
void buildFacilityC(Builder& b, Rng& rng, const ParamValues& p) {
  const double H = 6.0, t = 0.25, clutter = p.at("clutter"), deck_z = 3.2;
  const double yd12 = rng.uniform(-3.5, 3.5), xd15 = rng.uniform(-17.0, -11.0);
  const double yd23 = rng.uniform(5.0, 9.5), yd24 = rng.uniform(-9.5, -0.5), xd34 = rng.uniform(9.0, 17.0);
  b.wall(1, -9.0, -11.0, 11.0, 0.0, H, t, {{yd12 - 1.0, yd12 + 1.0, 0.0, 3.0}});
  b.wall(0, -6.0, -19.0, -9.0, 0.0, H, t, {});
  b.wall(0, 6.0, -19.0, -9.0, 0.0, H, t, {{xd15 - 0.6, xd15 + 0.6, 0.0, 2.2}});
  b.wall(1, 7.0, -11.0, 11.0, 0.0, H, t, {{yd24 - 0.7, yd24 + 0.7, 0.0, 2.4}, {yd23 - 0.7, yd23 + 0.7, 0.0, 2.4}});
  b.wall(0, 2.0, 7.0, 19.0, 0.0, H, t, {{xd34 - 0.7, xd34 + 0.7, 0.0, 2.4}});

  const double hx0 = -9.0 + 0.5 * t, hx1 = 7.0 - 0.5 * t;
  // Mezzanine over the north part of the hall, on columns, with a stair flight from the south.
  Placer ground, deck;
  const double xs = rng.uniform(-7.0, 4.5), edge = 4.0;
  b.slab({hx0, edge, hx1, 11.0}, deck_z - 0.2, deck_z, {});
  const double foot = edge - stairLength(deck_z);
  b.stairs(1, foot, 1, xs, xs + 1.2, 0.0, deck_z, 0.0);
  for (double x = -7.0; x <= 6.0; x += 4.0) {
    const double cxc = (x > xs - 0.6 && x < xs + 1.8) ? xs - 0.7 : x;
    b.solid(Vec3(cxc - 0.15, edge, 0.0), Vec3(cxc + 0.15, edge + 0.3, deck_z - 0.2));
    ground.block(zone(cxc - 0.15, edge, cxc + 0.15, edge + 0.3, 0.0, deck_z));
  }
  b.railing(hx0, edge + 0.05, xs, edge + 0.05, deck_z);
  b.railing(xs + 1.2, edge + 0.05, hx1, edge + 0.05, deck_z);

  const Vec3 start(-14.0, 0.0, 1.2);
  ground.block(zoneAround(start, 1.2, 0.0, 3.0));
  ground.block(zone(xs - 0.5, foot - 1.2, xs + 1.7, edge + 0.3, 0.0, H));
  deck.block(zone(xs - 0.5, edge, xs + 1.7, edge + 1.5, deck_z, H));
  for (const Box3& z : {zone(-10.6, yd12 - 1.3, -7.4, yd12 + 1.3, 0.0, H), zone(xd15 - 1.0, 4.5, xd15 + 1.0, 7.5, 0.0, H),
                        zone(5.4, yd23 - 1.0, 8.6, yd23 + 1.0, 0.0, H), zone(5.4, yd24 - 1.0, 8.6, yd24 + 1.0, 0.0, H),
                        zone(xd34 - 1.0, 0.4, xd34 + 1.0, 3.6, 0.0, H)})
    ground.block(z);
  for (const Vec3& q : {Vec3(-16.0, 3.5, 1.2), Vec3(-12.0, -4.0, 1.2), Vec3(-14.0, 8.5, 1.2), Vec3(-1.0, -7.0, 1.2),
                        Vec3(-1.0, -3.5, 1.2), Vec3(1.0, 7.5, 1.2), Vec3(13.0, 7.0, 1.2), Vec3(13.0, -6.0, 1.2)}) {
    b.probe(q);
    ground.block(zoneAround(q, 0.6, 0.0, 3.0));
  }
  for (const Vec3& q : {Vec3(-4.0, 8.0, deck_z + 1.2), Vec3(4.0, 8.0, deck_z + 1.2)}) {
    b.probe(q);
    deck.block(zoneAround(q, 0.6, deck_z, H));
  }

  // West plant room (start) and control room.
  const Header west_header{0, (rng.chance(0.5) ? 1.0 : -1.0) * 4.5, 4.6};
  pipeHeader(b, rng, west_header.axis, west_header.at, -19.0, -9.0 - 0.5 * t, west_header.z, 3, H);
  equipRoom(b, rng, ground, {-19.0, -6.0 + 0.5 * t, -9.0 - 0.5 * t, 6.0 - 0.5 * t}, 0.0, H, &west_header, clutter, 2.0,
            2.0);
  const Rect control{-19.0, 6.0 + 0.5 * t, -9.0 - 0.5 * t, 11.0};
  for (int i = 0; i < count(3, clutter); ++i)
    if (auto f = placeAtWall(rng, ground, control, 0.0, 1.4, 1.5, 1.3, 0.5)) workstation(b, rng, *f);
  for (int i = 0; i < count(2, clutter); ++i) {
    const double w = rng.uniform(1.6, 3.2);
    if (auto f = placeAtWall(rng, ground, control, 0.0, w, 0.6, 2.3, 0.5)) cabinetRow(b, *f, w);
  }
  // Main hall: tall tanks in the south part, short equipment under the mezzanine, more on it.
  const Header hall_header{0, rng.uniform(-9.0, -2.0), 5.1};
  pipeHeader(b, rng, hall_header.axis, hall_header.at, hx0, hx1, hall_header.z, 4, H);
  equipRoom(b, rng, ground, {hx0, -11.0, hx1, edge - 0.3}, 0.0, H, &hall_header, clutter, 3.0, 3.0);
  equipRoom(b, rng, ground, {hx0, edge + 0.3, hx1, 11.0}, 0.0, deck_z - 0.4, nullptr, clutter, 0.0, 2.0);
  equipRoom(b, rng, deck, {hx0, edge + 0.1, hx1, 11.0}, deck_z, H - 0.3, nullptr, clutter, 1.0, 2.0);
  cableTray(b, 0, 10.4, hx0, hx1, 5.6, 0.45, H);
  // East rooms.
  const Header east_header{1, rng.uniform(10.0, 16.0), 4.8};
  pipeHeader(b, rng, east_header.axis, east_header.at, -11.0, 11.0, east_header.z, 3, H);
  equipRoom(b, rng, ground, {7.0 + 0.5 * t, 2.0 + 0.5 * t, 19.0, 11.0}, 0.0, H, &east_header, clutter, 2.0, 2.0);
  equipRoom(b, rng, ground, {7.0 + 0.5 * t, -11.0, 19.0, 2.0 - 0.5 * t}, 0.0, H, &east_header, clutter, 2.0, 3.0);
  cableTray(b, 0, rng.uniform(-10.0, -3.0), 7.0 + 0.5 * t, 19.0, 5.6, 0.45, H);
}

}  // namespace voxplore::sim::generators
