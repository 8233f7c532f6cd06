// The OFFICES A, B and C generators and the furnishing of their rooms by kind.
#include "sim/world/generators/families.hpp"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "sim/world/generators/props.hpp"

namespace voxplore::sim::generators {

namespace {

/// Furniture of one room by its kind (OFFICES B and C, the south room of OFFICES A).
void furnishRoom(Builder& b, Rng& rng, Placer& pl, const Rect& room, double zf, double zc, const std::string& kind,
                 double clutter) {
  const double area = room.w() * room.d();
  const Rect in = room.inset(0.05);
  if (kind == "office") {
    const int desks = count(std::clamp(area / 8.0, 1.0, 4.0), clutter);
    for (int i = 0; i < desks; ++i)
      if (auto f = placeAtWall(rng, pl, in, zf, 1.4, 1.5, 1.3, 0.5)) workstation(b, rng, *f);
    for (int i = 0; i < count(1.5, clutter); ++i)
      if (auto f = placeAtWall(rng, pl, in, zf, 0.5, 0.6, 1.3, 0.3)) machine(b, rng, *f, 0.5, 0.6, 1.3);
    if (rng.chance(0.6 * std::min(clutter, 1.0)))
      if (auto f = placeAtWall(rng, pl, in, zf, 0.9, 0.36, 2.0, 0.4)) bookcase(b, rng, *f, 0.9, 2.0);
    if (rng.chance(0.5 * std::min(clutter, 1.0)))
      if (auto f = placeFree(rng, pl, in, zf, 0.7, 0.7, 1.5, 0.3)) plant(b, rng, *f);
  } else if (kind == "meeting") {
    const double w = std::clamp(std::max(room.w(), room.d()) - 3.0, 1.6, 3.6);
    if (clutter > 0.0)
      if (auto f = placeFree(rng, pl, in, zf, w + 0.2, 2.6, 1.0, 0.6)) meetingTable(b, rng, *f, w);
    for (int i = 0; i < count(1, clutter); ++i)
      if (auto f = placeAtWall(rng, pl, in, zf, 1.6, 0.5, 0.9, 0.4)) machine(b, rng, *f, 1.6, 0.5, 0.9);
    if (rng.chance(0.7 * std::min(clutter, 1.0)))
      if (auto f = placeFree(rng, pl, in, zf, 0.7, 0.7, 1.5, 0.3)) plant(b, rng, *f);
  } else if (kind == "kitchen") {
    const double w = std::clamp(std::max(room.w(), room.d()) - 1.5, 1.8, 3.0);
    if (clutter > 0.0)
      if (auto f = placeAtWall(rng, pl, in, zf, w, 0.65, 2.2, 0.5)) kitchen(b, *f, w);
    for (int i = 0; i < count(1, clutter); ++i)
      if (auto f = placeFree(rng, pl, in, zf, 1.8, 2.6, 1.0, 0.6)) meetingTable(b, rng, *f, 1.6);
  } else if (kind == "lockers") {
    for (int i = 0; i < count(3, clutter); ++i) {
      const double w = 0.4 * rng.integer(3, 6);
      if (auto f = placeAtWall(rng, pl, in, zf, w, 0.5, 1.9, 0.3)) lockers(b, *f, w);
    }
    for (int i = 0; i < count(1, clutter); ++i)
      if (auto f = placeFree(rng, pl, in, zf, 1.6, 0.4, 0.5, 0.6)) bench(b, *f, 1.6);
  } else if (kind == "showers") {
    const int n = std::clamp(static_cast<int>(std::max(room.w(), room.d()) / 1.4), 2, 4);
    if (clutter > 0.0)
      if (auto f = placeAtWall(rng, pl, in, zf, n + 0.05, 1.0, 2.0, 0.5)) showers(b, *f, n);
    for (int i = 0; i < count(1, clutter); ++i)
      if (auto f = placeAtWall(rng, pl, in, zf, 1.6, 0.5, 1.9, 0.3)) lockers(b, *f, 1.6);
    for (int i = 0; i < count(1, clutter); ++i)
      if (auto f = placeFree(rng, pl, in, zf, 1.6, 0.4, 0.5, 0.6)) bench(b, *f, 1.6);
  } else {  // storage
    const double h = std::min(2.2, zc - zf - 0.4);
    for (int i = 0; i < count(std::clamp(area / 6.0, 2.0, 5.0), clutter); ++i)
      if (auto f = placeAtWall(rng, pl, in, zf, 0.9, 0.36, h, 0.2)) bookcase(b, rng, *f, 0.9, h);
    for (int i = 0; i < count(2, clutter); ++i)
      if (auto f = placeFree(rng, pl, in, zf, 1.2, 0.8, 1.2, 0.5)) palletStack(b, rng, *f, 1.0);
  }
}

}  // namespace

// OFFICES A (Table 3.1: 2 rooms, 1 level, 22 × 28 × 3.4): a furnished open-plan office and a
// second room (meeting table, shelves, kitchenette) joined by a corridor; the space beside
// the corridor is closed off. The corridor's position along x is random.

void buildOfficesA(Builder& b, Rng& rng, const ParamValues& p) {
  const double H = 3.4, t = 0.2, hw = 1.2, clutter = p.at("clutter");
  const double cx = std::round(rng.uniform(-5.0, 5.0) * 10.0) / 10.0;
  for (double y : {4.0, -4.0}) b.wall(0, y, -11.0, 11.0, 0.0, H, t, {{cx - hw, cx + hw, 0.0, 2.5}});
  for (double x : {cx - hw - 0.5 * t, cx + hw + 0.5 * t}) b.wall(1, x, -4.1, 4.1, 0.0, H, t, {});

  Placer pl;
  const Vec3 start(0.0, 10.0, 1.2);
  pl.block(zoneAround(start, 1.2, 0.0, H));
  pl.block(zone(cx - hw - 0.3, 4.1, cx + hw + 0.3, 5.8, 0.0, H));
  pl.block(zone(cx - hw - 0.3, -5.8, cx + hw + 0.3, -4.1, 0.0, H));
  for (const Vec3& q : {Vec3(-8.0, 12.0, 1.2), Vec3(8.0, 6.5, 1.2), Vec3(cx, 0.0, 1.2), Vec3(-8.0, -7.0, 1.2),
                        Vec3(8.0, -11.0, 1.2)}) {
    b.probe(q);
    pl.block(zoneAround(q, 0.5, 0.0, H));
  }
  const Rect north{-11.0, 4.1, 11.0, 14.0}, south{-11.0, -14.0, 11.0, -4.1};
  // Open space: islands of four desks, lockers and bookcases along the walls, a printer, plants.
  for (int i = 0; i < count(8, clutter); ++i)
    if (auto f = placeFree(rng, pl, north.inset(0.2), 0.0, 2.8, 3.0, 1.3, 0.8)) deskIsland(b, rng, *f);
  for (int i = 0; i < count(3, clutter); ++i)
    if (auto f = placeAtWall(rng, pl, north, 0.0, 1.4, 1.5, 1.3, 0.5)) workstation(b, rng, *f);
  for (int i = 0; i < count(2, clutter); ++i)
    if (auto f = placeAtWall(rng, pl, north, 0.0, 0.5, 0.6, 1.3, 0.3)) machine(b, rng, *f, 0.5, 0.6, 1.3);
  for (int i = 0; i < count(3, clutter); ++i) {
    const double w = 0.4 * rng.integer(3, 6);
    if (auto f = placeAtWall(rng, pl, north, 0.0, w, 0.5, 1.9, 0.4)) lockers(b, *f, w);
  }
  for (int i = 0; i < count(2, clutter); ++i)
    if (auto f = placeAtWall(rng, pl, north, 0.0, 0.9, 0.36, 2.0, 0.4)) bookcase(b, rng, *f, 0.9, 2.0);
  if (clutter > 0.0)
    if (auto f = placeAtWall(rng, pl, north, 0.0, 0.6, 0.5, 1.0, 0.5)) printer(b, *f);
  for (int i = 0; i < count(3, clutter); ++i)
    if (auto f = placeFree(rng, pl, north.inset(0.1), 0.0, 0.7, 0.7, 1.5, 0.5)) plant(b, rng, *f);
  if (clutter > 0.0)
    if (auto f = placeAtWall(rng, pl, north, 0.0, 2.0, 0.85, 0.9, 0.5)) sofa(b, *f, 2.0);
  furnishRoom(b, rng, pl, south, 0.0, H, "meeting", clutter);
  furnishRoom(b, rng, pl, south, 0.0, H, "storage", clutter);
  furnishRoom(b, rng, pl, south, 0.0, H, "kitchen", clutter);
}

// ---------------------------------------------------------------------------------------------
// OFFICES B (Table 3.1: 4 levels, 4 rooms, 8 × 20 × 12): one office room per 3 m level,
// levels joined by stairwells at alternating ends (a flight beside a clear shaft the drone
// can climb through), and one atrium void through a random slab. Desks, computers and the
// "equipment typical of an industrial installation" (cabinets, machines, small tanks).

void buildOfficesB(Builder& b, Rng& rng, const ParamValues& p) {
  const double clutter = p.at("clutter"), level_h = 3.0, slab_t = 0.3;
  constexpr int kLevels = 4;
  std::vector<std::vector<Rect>> holes(kLevels);  // holes[k]: openings of the slab under level k
  std::vector<Placer> placers(kLevels);
  for (int k = 1; k < kLevels; ++k) {
    const bool north = k % 2 == 1, right = rng.chance(0.5);
    const double zf = (k - 1) * level_h, zt = k * level_h;
    const double sx0 = right ? 2.8 : -4.0, sx1 = right ? 4.0 : -2.8;   // the flight
    const double hx0 = right ? 0.8 : -4.0, hx1 = right ? 4.0 : -0.8;   // flight + shaft
    const double foot = north ? 9.95 : -9.95;
    const double top = b.stairs(1, foot, north ? -1 : 1, sx0, sx1, zf, zt, zf);
    const Rect hole = north ? Rect{hx0, top, hx1, 10.0} : Rect{hx0, -10.0, hx1, top};
    holes[k].push_back(hole);
    placers[k - 1].block(zone(hole.inset(-0.3), zf, zt));
    placers[k].block(zone(hole.inset(-0.3), zt, zt + level_h));
    const double inner = right ? hx0 : hx1, flight_edge = right ? sx0 : sx1;
    b.railing(inner, hole.y0 + (north ? 0.0 : 0.05), inner, hole.y1 - (north ? 0.05 : 0.0), zt);
    b.railing(inner, top, flight_edge, top, zt);
  }
  // The atrium void: opposite side of the probes' centre line, middle third of the building.
  const int ka = rng.integer(1, kLevels - 1);
  const double ay = rng.uniform(-1.5, 1.5);
  const Rect atrium = rng.chance(0.5) ? Rect{1.0, ay - 1.8, 3.4, ay + 1.8} : Rect{-3.4, ay - 1.8, -1.0, ay + 1.8};
  holes[ka].push_back(atrium);
  b.railingAround(atrium, ka * level_h);
  placers[ka].block(zone(atrium.inset(-0.4), ka * level_h, (ka + 1) * level_h));
  for (int k = 1; k < kLevels; ++k) b.slab({-4.0, -10.0, 4.0, 10.0}, k * level_h - slab_t, k * level_h, holes[k]);

  const Vec3 start(-2.0, 0.0, 1.2);
  placers[0].block(zoneAround(start, 1.2, 0.0, level_h));
  for (int k = 0; k < kLevels; ++k) {
    const double zf = k * level_h, zc = zf + level_h - (k + 1 < kLevels ? slab_t : 0.0);
    Placer& pl = placers[k];
    for (double y : {-2.5, 2.5}) {
      const Vec3 q(0.0, y, zf + 1.2);
      b.probe(q);
      pl.block(zoneAround(q, 0.5, zf, zc));
    }
    const Rect in{-3.95, -9.95, 3.95, 9.95};
    for (int i = 0; i < count(3, clutter); ++i)
      if (auto f = placeAtWall(rng, pl, in, zf, 1.4, 1.5, 1.3, 0.6)) workstation(b, rng, *f);
    for (int i = 0; i < count(2, clutter); ++i)
      if (auto f = placeAtWall(rng, pl, in, zf, 0.9, 0.36, 2.0, 0.4)) bookcase(b, rng, *f, 0.9, 2.0);
    for (int i = 0; i < count(1, clutter); ++i) {
      const double w = rng.uniform(1.2, 2.4);
      if (auto f = placeAtWall(rng, pl, in, zf, w, 0.6, 2.3, 0.5)) cabinetRow(b, *f, w);
    }
    for (int i = 0; i < count(1, clutter); ++i) {
      const double w = rng.uniform(0.8, 1.6), d = rng.uniform(0.6, 1.2), h = rng.uniform(0.8, 1.6);
      if (auto f = placeFree(rng, pl, in, zf, w, d, h + 0.4, 0.7)) machine(b, rng, *f, w, d, h);
    }
    if (rng.chance(0.5 * std::min(clutter, 1.0)))
      if (auto f = placeFree(rng, pl, in, zf, 1.1, 1.1, 2.2, 0.7)) tankV(b, rng, f->x, f->y, zf, 0.45, 1.2);
    if (rng.chance(0.6 * std::min(clutter, 1.0)))
      if (auto f = placeFree(rng, pl, in, zf, 0.7, 0.7, 1.5, 0.4)) plant(b, rng, *f);
  }
}

// ---------------------------------------------------------------------------------------------
// OFFICES C (Table 3.1: 2 levels, 23 rooms, 30 × 16 × 7.4): on each level a corridor along x
// with rooms of random widths on both sides (offices, meeting rooms, kitchens, locker rooms,
// showers, storage; each furnished), some rooms connected to their neighbour, and a lobby
// at the east end with the staircase and its open shaft between the levels.

void buildOfficesC(Builder& b, Rng& rng, const ParamValues& p) {
  const double clutter = p.at("clutter");
  const double slab0 = 3.5, slab1 = 3.8, H = 7.4;
  const double cw = 1.1, wt = 0.15, pt = 0.12, lobby_x = 11.0;
  const Vec3 start(4.0, -3.0, 1.2);
  // Staircase in the lobby: the flight along the east wall, a clear shaft beside it.
  const double foot = -3.0;
  const double top = b.stairs(1, foot, 1, 13.7, 15.0, 0.0, slab1, 0.0);
  const Rect hole{11.4, foot, 15.0, top};
  b.slab({-15.0, -8.0, 15.0, 8.0}, slab0, slab1, {hole});
  b.railing(hole.x0, hole.y0, hole.x0, hole.y1, slab1);
  b.railing(hole.x0, hole.y0, hole.x1 - 0.05, hole.y0, slab1);
  b.railing(hole.x0, hole.y1, 13.7, hole.y1, slab1);

  static const char* kKinds[] = {"office", "office", "office", "office", "meeting", "meeting",
                                 "kitchen", "lockers", "showers", "storage", "storage"};
  constexpr int kNumKinds = sizeof(kKinds) / sizeof(kKinds[0]);
  for (int level = 0; level < 2; ++level) {
    const double zf = level == 0 ? 0.0 : slab1, zc = level == 0 ? slab0 : H;
    b.wall(1, lobby_x, -8.0, -cw - wt, zf, zc, wt, {});
    b.wall(1, lobby_x, cw + wt, 8.0, zf, zc, wt, {});
    for (const Vec3& q : {Vec3(-10.0, 0.0, zf + 1.2), Vec3(0.0, 0.0, zf + 1.2), Vec3(12.5, -5.5, zf + 1.2)})
      b.probe(q);
    Placer lobby;
    lobby.block(zone(hole.inset(-0.3), zf, zc));
    lobby.block(zone(lobby_x, -1.5, lobby_x + 1.5, 1.5, zf, zc));
    lobby.block(zoneAround(Vec3(12.5, -5.5, 0.0), 0.5, zf, zc));
    for (int i = 0; i < count(2, clutter); ++i)
      if (auto f = placeFree(rng, lobby, {lobby_x + 0.1, -7.95, 14.95, 7.95}, zf, 0.7, 0.7, 1.5, 0.3)) plant(b, rng, *f);
    if (level == 0 && clutter > 0.0)
      if (auto f = placeAtWall(rng, lobby, {lobby_x + 0.1, -7.95, 14.95, 7.95}, zf, 2.0, 0.85, 0.9, 0.3))
        sofa(b, *f, 2.0);

    for (const int side : {-1, 1}) {
      // Room partitions at random x; on the start's side of level 0 none within 1.3 m of it.
      std::vector<double> xs = {-15.0};
      while (true) {
        double x = xs.back() + rng.uniform(3.4, 5.6);
        if (level == 0 && side < 0 && std::fabs(x - start.x()) < 1.3)
          x = start.x() - 1.3 - xs.back() >= 3.0 ? start.x() - 1.3 : start.x() + 1.3;
        if (lobby_x - x < 3.4) break;
        xs.push_back(x);
      }
      xs.push_back(lobby_x);
      const double y_in = side * (cw + wt), y_out = side * 8.0;  // room extent across
      const double ylo = std::min(y_in, y_out), yhi = std::max(y_in, y_out);
      std::vector<Opening> doors;
      std::vector<Placer> room_placers(xs.size() - 1);
      for (std::size_t r = 0; r + 1 < xs.size(); ++r) {
        const double x0 = xs[r] + (r == 0 ? 0.0 : 0.5 * pt), x1 = xs[r + 1] - 0.5 * wt;
        const double dc = rng.uniform(x0 + 1.0, x1 - 1.0);
        doors.push_back({dc - 0.5, dc + 0.5, zf, zf + 2.1});
        Placer& pl = room_placers[r];
        pl.block(zone(dc - 0.8, y_in, dc + 0.8, y_in + side * 1.4, zf, zc));
        const Vec3 q(dc, y_in + side * 0.8, zf + 1.2);
        b.probe(q);
        if (level == 0 && side < 0 && start.x() > x0 && start.x() < x1) pl.block(zoneAround(start, 1.2, zf, zc));
      }
      b.wall(0, side * (cw + 0.5 * wt), -15.0, lobby_x + 0.5 * wt, zf, zc, wt, doors);
      for (std::size_t r = 1; r + 1 < xs.size(); ++r) {
        std::vector<Opening> inner;
        if (rng.chance(0.35)) {
          const double c = rng.uniform(ylo + 1.8, yhi - 1.0);
          inner.push_back({c - 0.45, c + 0.45, zf, zf + 2.1});
          for (Placer* pl : {&room_placers[r - 1], &room_placers[r]})
            pl->block(zone(xs[r] - 1.3, c - 0.7, xs[r] + 1.3, c + 0.7, zf, zc));
        }
        b.wall(1, xs[r], ylo, yhi, zf, zc, pt, inner);
      }
      for (std::size_t r = 0; r + 1 < xs.size(); ++r) {
        const Rect room{xs[r] + (r == 0 ? 0.0 : 0.5 * pt), ylo, xs[r + 1] - 0.5 * pt, yhi};
        furnishRoom(b, rng, room_placers[r], room, zf, zc, kKinds[rng.integer(0, kNumKinds - 1)], clutter);
      }
    }
  }
}

}  // namespace voxplore::sim::generators
