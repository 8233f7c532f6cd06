// The PLATFORM A and B generators (outdoor, three levels).
#include "sim/world/generators/families.hpp"

#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

#include "sim/world/generators/props.hpp"
#include "voxplore/core/math.hpp"

namespace voxplore::sim::generators {

// PLATFORM A (Table 3.1: outdoor, 3 levels, 16 × 24 × 9): ground, a deck at 3 m and a deck at
// 6 m on columns, stairs, grating openings with guard rails, tanks, pumps, a container and
// pipes. Outdoors the box is the sky and the site boundary; it still closes the mesh.

void buildPlatformA(Builder& b, Rng& rng, const ParamValues& p) {
  const double clutter = p.at("clutter"), z1 = 3.0, z2 = 6.0, t = 0.25;
  const double d1y = 1.5, x2 = rng.uniform(-1.0, 2.5);
  const Rect deck1{-8.0, -12.0, 8.0, d1y}, deck2{-8.0, -12.0, x2, -3.0};
  const double len = stairLength(z1);
  const double xa = rng.uniform(3.0, 6.5), yb = rng.uniform(-11.0, -5.0);
  b.stairs(1, d1y + len, -1, xa, xa + 1.0, 0.0, z1, 0.0);
  b.stairs(0, x2 + len, -1, yb, yb + 1.0, z1, z2, z1);
  const Rect stairs1{xa, d1y, xa + 1.0, d1y + len}, stairs2{x2, yb, x2 + len, yb + 1.0};

  std::vector<Rect> holes;
  for (int i = 0; i < 2; ++i) {
    const double w = rng.uniform(1.5, 2.5), d = rng.uniform(1.5, 2.5);
    const double cx = rng.uniform(-6.5, 5.5), cy = rng.uniform(-10.5, -0.5);
    const Rect h{cx - 0.5 * w, cy - 0.5 * d, cx + 0.5 * w, cy + 0.5 * d};
    const Rect keep = stairs2.inset(-1.0);
    if (h.x1 > keep.x0 && h.x0 < keep.x1 && h.y1 > keep.y0 && h.y0 < keep.y1) continue;
    if (h.x1 > 3.5 && h.x0 < 6.5 && h.y1 > -2.5 && h.y0 < 0.5) continue;  // keep the deck-1 probe clear
    if (!holes.empty() && h.x1 > holes[0].x0 - 1.0 && h.x0 < holes[0].x1 + 1.0 && h.y1 > holes[0].y0 - 1.0 &&
        h.y0 < holes[0].y1 + 1.0)
      continue;
    holes.push_back(h);
  }
  b.slab(deck1, z1 - t, z1, holes);
  b.slab(deck2, z2 - t, z2, {});
  for (const Rect& h : holes) b.railingAround(h, z1);
  b.railing(-7.95, d1y - 0.05, xa, d1y - 0.05, z1);
  b.railing(xa + 1.0, d1y - 0.05, 7.95, d1y - 0.05, z1);
  b.railing(-7.95, -11.95, 7.95, -11.95, z1);
  b.railing(-7.95, -11.95, -7.95, d1y - 0.05, z1);
  b.railing(7.95, -11.95, 7.95, d1y - 0.05, z1);
  b.railing(-7.95, -3.05, x2 - 0.05, -3.05, z2);
  b.railing(x2 - 0.05, -11.95, x2 - 0.05, yb, z2);
  b.railing(x2 - 0.05, yb + 1.0, x2 - 0.05, -3.05, z2);
  b.railing(-7.95, -11.95, x2 - 0.05, -11.95, z2);
  b.railing(-7.95, -11.95, -7.95, -3.05, z2);

  Placer ground, level1, level2;
  auto inHole = [&](double x, double y) {
    for (const Rect& h : holes)
      if (x > h.x0 - 0.3 && x < h.x1 + 0.3 && y > h.y0 - 0.3 && y < h.y1 + 0.3) return true;
    return false;
  };
  for (double x : {-7.65, -2.6, 2.6, 7.65})
    for (double y : {-11.65, -7.5, -3.3, 1.15}) {
      if (inHole(x, y)) continue;
      b.solid(Vec3(x - 0.175, y - 0.175, 0.0), Vec3(x + 0.175, y + 0.175, z1 - t));
      ground.block(zoneAround(Vec3(x, y, 0.0), 0.175, 0.0, z1));
    }
  for (double x : {-7.65, 0.5 * (x2 - 7.65), x2 - 0.2})
    for (double y : {-11.65, -7.3, -3.2}) {
      if (inHole(x, y) || (x > stairs2.x0 - 0.5 && y > stairs2.y0 - 0.5 && y < stairs2.y1 + 0.5)) continue;
      b.solid(Vec3(x - 0.15, y - 0.15, z1), Vec3(x + 0.15, y + 0.15, z2 - t));
      level1.block(zoneAround(Vec3(x, y, 0.0), 0.15, z1, z2));
    }
  ground.block(zone(stairs1.inset(-0.5), 0.0, z1 + 1.0));
  level1.block(zone(stairs1.x0 - 0.5, d1y - 1.5, stairs1.x1 + 0.5, d1y, z1, z2));
  level1.block(zone(stairs2.inset(-0.5), z1, z2));
  level1.block(zone(stairs2.x0 - 1.5, stairs2.y0 - 0.5, stairs2.x0, stairs2.y1 + 0.5, z2, z2 + 3.0));
  level2.block(zone(stairs2.x0 - 1.5, stairs2.y0 - 0.5, stairs2.x0, stairs2.y1 + 0.5, z2, 9.0));
  for (const Rect& h : holes) level1.block(zone(h.inset(-0.3), z1, 9.0));
  const Vec3 start(0.0, 5.0, 1.2);
  ground.block(zoneAround(start, 1.3, 0.0, 9.0));
  for (const Vec3& q : {Vec3(-5.0, 9.0, 1.2), Vec3(-4.0, -6.0, 1.2), Vec3(4.0, -9.0, 1.2), Vec3(0.0, 9.0, 7.0)}) {
    b.probe(q);
    ground.block(zoneAround(q, 0.6, 0.0, 9.0));
  }
  for (const Vec3& q : {Vec3(5.0, -1.0, z1 + 1.2)}) {
    b.probe(q);
    level1.block(zoneAround(q, 0.6, z1, 9.0));
  }
  for (const Vec3& q : {Vec3(-5.0, -8.0, z2 + 1.2)}) {
    b.probe(q);
    level2.block(zoneAround(q, 0.6, z2, 9.0));
  }
  // Ground: tall tanks and a container in the open part, short equipment under the decks.
  const Rect open{-7.9, d1y + 0.1, 7.9, 11.9}, under{-7.9, -11.9, 7.9, d1y - 0.1};
  for (int i = 0; i < count(2, clutter); ++i) {
    const double r = rng.uniform(0.9, 1.4), h = rng.uniform(3.0, 6.0);
    if (auto f = placeFree(rng, ground, open, 0.0, 2.0 * r + 0.2, 2.0 * r + 0.2, h + kTankExtra, 1.0))
      tankV(b, rng, f->x, f->y, 0.0, r, h);
  }
  if (rng.chance(0.6 * std::min(clutter, 1.0)))
    if (auto f = placeFree(rng, ground, open, 0.0, 2.44, 6.06, 2.6, 1.0)) container(b, *f);
  for (int i = 0; i < count(1, clutter); ++i)
    if (auto f = placeFree(rng, ground, open, 0.0, 3.0, 1.4, 1.8, 1.0)) tankH(b, *f, 3.0, 0.7);
  for (int i = 0; i < count(3, clutter); ++i)
    if (auto f = placeFree(rng, ground, under, 0.0, 1.2, 0.7, 1.0, 0.8)) pumpSkid(b, *f);
  for (int i = 0; i < count(2, clutter); ++i)
    if (auto f = placeFree(rng, ground, under, 0.0, 1.4, 1.4, 2.4, 0.8)) tankV(b, rng, f->x, f->y, 0.0, 0.6, 1.3);
  for (int i = 0; i < count(1, clutter); ++i)
    if (auto f = placeAtWall(rng, ground, under, 0.0, 2.0, 0.6, 2.3, 0.6)) cabinetRow(b, *f, 2.0);
  // Deck 1: pumps, skids and a pipe run; deck 2: tanks and cabinets.
  const Rect l1{x2 + 0.2, -11.8, 7.8, d1y - 0.2};
  for (int i = 0; i < count(3, clutter); ++i)
    if (auto f = placeFree(rng, level1, l1, z1, 1.2, 0.7, 1.0, 0.8)) pumpSkid(b, *f);
  for (int i = 0; i < count(1, clutter); ++i)
    if (auto f = placeFree(rng, level1, l1, z1, 1.6, 1.6, 3.0, 0.8)) tankV(b, rng, f->x, f->y, z1, 0.7, 2.0);
  for (int i = 0; i < count(1, clutter); ++i) {
    const double w = rng.uniform(1.0, 2.0), d = rng.uniform(0.8, 1.4), h = rng.uniform(0.8, 1.6);
    if (auto f = placeFree(rng, level1, {-7.8, -11.8, 7.8, d1y - 0.2}, z1, w, d + 0.3, h + 0.4, 0.8))
      machine(b, rng, *f, w, d, h);
  }
  const Rect l2{-7.8, -11.8, x2 - 0.2, -3.2};
  for (int i = 0; i < count(2, clutter); ++i)
    if (auto f = placeFree(rng, level2, l2, z2, 1.6, 1.6, 2.6, 0.8)) tankV(b, rng, f->x, f->y, z2, 0.7, 1.5);
  for (int i = 0; i < count(1, clutter); ++i)
    if (auto f = placeAtWall(rng, level2, l2, z2, 1.6, 0.6, 2.3, 0.6)) cabinetRow(b, *f, 1.6);
  // Pipe rack along the east edge of deck 1 and risers from the ground to deck 2.
  const double xp = 7.3;
  for (double y = -11.0; y <= 0.0; y += 2.75) b.solid(Vec3(xp - 0.3, y - 0.05, z1), Vec3(xp + 0.3, y + 0.05, z1 + 0.5));
  for (double dx : {-0.2, 0.1}) b.cylinder(Vec3(xp + dx, -12.0, z1 + 0.62), Vec3(xp + dx, d1y, z1 + 0.62), 0.12, 10);
  level1.block(zone(xp - 0.4, -12.0, 8.0, d1y, z1, z1 + 1.0));
  for (int i = 0; i < count(3, clutter); ++i)
    if (auto f = placeFree(rng, ground, {-7.8, -11.8, x2 - 0.3, -3.2}, 0.0, 0.3, 0.3, z2 + 1.0, 0.4)) {
      if (!level1.take(zoneAround(Vec3(f->x, f->y, 0.0), 0.15, z1, z2), 0.3)) continue;
      if (!level2.take(zoneAround(Vec3(f->x, f->y, 0.0), 0.15, z2, z2 + 1.0), 0.3)) continue;
      b.cylinder(Vec3(f->x, f->y, 0.0), Vec3(f->x, f->y, z2 + 0.8), 0.12, 8);
    }
}

// ---------------------------------------------------------------------------------------------
// PLATFORM B (Table 3.1: outdoor, 3 levels, high complexity, 24 × 20 × 25): an offshore-like
// platform on four legs, two full decks at 8 m and 16 m with switchback stair towers and a
// moonpool void through both, a derrick, a crane and a living-quarters block with a helideck
// on the top deck, equipment on every level.

namespace {

/// Two flights with a landing between z0 and z1, first climbing +x from x0 at [y0, y0 + 1.1],
/// then back towards x0 at [y0 + 1.1, y0 + 2.2]. Returns its footprint.
Rect switchback(Builder& b, double x0, double y0, double z0, double z1) {
  const double zm = 0.5 * (z0 + z1), len = stairLength(zm - z0);
  b.stairs(0, x0, 1, y0, y0 + 1.1, z0, zm, z0);
  b.solid(Vec3(x0 + len, y0, z0), Vec3(x0 + len + 1.2, y0 + 2.2, zm));
  b.stairs(0, x0 + len, -1, y0 + 1.1, y0 + 2.2, zm, z1, z0);
  return {x0, y0, x0 + len + 1.2, y0 + 2.2};
}

}  // namespace

void buildPlatformB(Builder& b, Rng& rng, const ParamValues& p) {
  const double clutter = p.at("clutter"), H = 25.0, t = 0.3;
  const double zd[3] = {0.0, 8.0, 16.0};
  const double mcx = rng.uniform(2.0, 6.0), mcy = rng.uniform(-0.5, 0.5);
  const Rect moonpool{mcx - 2.0, mcy - 1.6, mcx + 2.0, mcy + 1.6};
  const Rect tower1 = switchback(b, rng.uniform(-7.0, -2.0), rng.uniform(-6.5, -4.5), zd[0], zd[1]);
  const Rect tower2 = switchback(b, rng.uniform(-7.0, -2.0), rng.uniform(4.5, 6.0), zd[1], zd[2]);
  const Rect shaft1{tower1.x0, tower1.y0 - 1.5, tower1.x1, tower1.y1}, shaft2{tower2.x0, tower2.y0 - 1.5, tower2.x1, tower2.y1};
  const Rect full{-12.0, -10.0, 12.0, 10.0};
  b.slab(full, zd[1] - t, zd[1], {moonpool, shaft1});
  b.slab(full, zd[2] - t, zd[2], {moonpool, shaft2});
  for (double x : {-9.5, 9.5})
    for (double y : {-7.5, 7.5}) b.cylinder(Vec3(x, y, 0.0), Vec3(x, y, zd[2]), 0.9, 16);
  for (int l = 1; l < 3; ++l) {
    b.railingAround(moonpool, zd[l]);
    b.railingAround({-11.95, -9.95, 11.95, 9.95}, zd[l]);
    const Rect& s = l == 1 ? shaft1 : shaft2;
    b.railing(s.x0, s.y0, s.x1, s.y0, zd[l]);
    b.railing(s.x1, s.y0, s.x1, s.y1, zd[l]);
    b.railing(s.x0, s.y1, s.x1, s.y1, zd[l]);
  }
  // Top deck: derrick over the moonpool, crane, living quarters with a helideck.
  const double dz0 = zd[2], dz1 = 24.4;
  const Vec3 c(mcx, mcy, 0.0);
  std::vector<std::pair<Vec3, Vec3>> legs;
  for (double sx : {-1.0, 1.0})
    for (double sy : {-1.0, 1.0}) {
      const Vec3 lo = c + Vec3(2.5 * sx, 2.5 * sy, dz0), hi = c + Vec3(0.6 * sx, 0.6 * sy, dz1);
      legs.push_back({lo, hi});
      b.cylinder(lo, hi, 0.15, 8);
    }
  for (double z : {18.5, 21.0, 23.0}) {
    const double f = (z - dz0) / (dz1 - dz0);
    const int order[4] = {0, 1, 3, 2};
    for (int k = 0; k < 4; ++k) {
      const auto& a = legs[static_cast<std::size_t>(order[k])];
      const auto& n = legs[static_cast<std::size_t>(order[(k + 1) % 4])];
      b.cylinder(a.first + f * (a.second - a.first), n.first + f * (n.second - n.first), 0.08, 6);
    }
  }
  b.solid(Vec3(mcx - 1.0, mcy - 1.0, dz1), Vec3(mcx + 1.0, mcy + 1.0, dz1 + 0.5));
  b.solid(Vec3(-11.8, -9.8, zd[2]), Vec3(-7.0, -3.0, 21.5));
  b.solid(Vec3(-12.0, -10.0, 21.5), Vec3(-5.5, -1.5, 21.8));
  const Vec3 ped(9.0, 5.5, 0.0);
  b.cylinder(ped + Vec3(0, 0, zd[2]), ped + Vec3(0, 0, 19.5), 0.9, 12);
  b.solid(ped + Vec3(-1.0, -1.2, 19.5), ped + Vec3(1.0, 1.2, 21.3));
  const double ang = rng.uniform(160.0, 200.0) * kPi / 180.0;
  b.cylinder(ped + Vec3(0, 0, 20.5), ped + Vec3(8.0 * std::cos(ang), 8.0 * std::sin(ang), 23.5), 0.3, 8);

  std::vector<Placer> pl(3);
  for (int l = 0; l < 3; ++l) {
    const double z0 = zd[l], z1 = l < 2 ? zd[l + 1] - t : H;
    for (double x : {-9.5, 9.5})
      for (double y : {-7.5, 7.5}) pl[static_cast<std::size_t>(l)].block(zoneAround(Vec3(x, y, 0), 1.0, z0, z1));
    if (l > 0) pl[static_cast<std::size_t>(l)].block(zone(moonpool.inset(-0.6), z0, z1));
  }
  pl[0].block(zone(shaft1.inset(-0.6), 0.0, zd[1]));
  pl[1].block(zone(shaft1.inset(-0.6), zd[1], zd[2]));
  pl[1].block(zone(shaft2.inset(-0.6), zd[1], zd[2]));
  pl[2].block(zone(shaft2.inset(-0.6), zd[2], H));
  pl[2].block(zone(moonpool.inset(-1.4), zd[2], H));
  pl[2].block(zone(-12.0, -10.0, -6.5, -1.5, zd[2], H));
  pl[2].block(zoneAround(ped, 1.8, zd[2], H));
  const Vec3 start(7.0, -7.0, 1.2);
  pl[0].block(zoneAround(start, 1.3, 0.0, zd[1]));
  const Vec3 probes[] = {Vec3(-5.0, 5.0, 1.2),  Vec3(4.0, 0.0, 1.2),         Vec3(-5.0, 0.0, zd[1] + 1.2),
                         Vec3(7.5, -5.0, zd[1] + 1.2), Vec3(-3.0, 0.0, zd[2] + 1.2), Vec3(mcx, mcy, 12.0),
                         Vec3(-3.0, 5.0, 22.5)};
  for (const Vec3& q : probes) {
    b.probe(q);
    const int l = q.z() >= zd[2] ? 2 : q.z() >= zd[1] ? 1 : 0;
    pl[static_cast<std::size_t>(l)].block(zoneAround(q, 0.6, zd[l], H));
  }
  for (int l = 0; l < 3; ++l) {
    Placer& P = pl[static_cast<std::size_t>(l)];
    const double z = zd[l], room = (l < 2 ? zd[l + 1] - t : H) - z;
    const Rect area{-11.7, -9.7, 11.7, 9.7};
    for (int i = 0; i < count(l == 2 ? 1 : 2, clutter); ++i)
      if (auto f = placeFree(rng, P, area, z, 2.44, 6.06, 2.6, 1.0)) container(b, *f);
    for (int i = 0; i < count(2, clutter); ++i) {
      const double r = rng.uniform(0.7, 1.3), h = rng.uniform(2.0, std::min(5.0, room - 1.5));
      if (auto f = placeFree(rng, P, area, z, 2.0 * r + 0.2, 2.0 * r + 0.2, h + kTankExtra, 1.0))
        tankV(b, rng, f->x, f->y, z, r, h);
    }
    for (int i = 0; i < count(3, clutter); ++i)
      if (auto f = placeFree(rng, P, area, z, 1.2, 0.7, 1.0, 0.8)) pumpSkid(b, *f);
    for (int i = 0; i < count(1, clutter); ++i)
      if (auto f = placeFree(rng, P, area, z, 3.0, 1.4, 1.8, 1.0)) tankH(b, *f, 3.0, 0.7);
    if (l < 2) {  // a pipe header under each deck, clear of the stair tower standing on it
      const Rect& s = l == 0 ? shaft1 : shaft2;
      for (int tries = 0; tries < 10; ++tries) {
        const double yh = rng.uniform(-8.0, 8.0);
        if (yh > s.y0 - 1.0 && yh < s.y1 + 1.0) continue;
        pipeHeader(b, rng, 0, yh, -12.0, 12.0, zd[l + 1] - t - 0.6, 3, zd[l + 1] - t);
        break;
      }
    }
  }
}

}  // namespace voxplore::sim::generators
