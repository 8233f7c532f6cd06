// The building kit shared by every scene generator: the seeded draws, the mesh builder
// (sealed box, solids, prisms, walls with openings, slabs with holes, stairs, railings), the
// footprint bookkeeping that keeps random placement off what must stay reachable, and the
// small geometry types the generators speak in.
//
// Internal to sim/world: the public entry point is sim/world/scene_generators.hpp.
#pragma once

#include <cmath>
#include <cstdint>
#include <map>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "sim/world/box_world.hpp"
#include "voxplore/core/random.hpp"
#include "voxplore/recon/triangle_mesh.hpp"

namespace voxplore::sim::generators {

/// Generator parameters after defaults and range checks, by name.
using ParamValues = std::map<std::string, double>;

// Stair geometry shared by every scene: 0.28 m treads, risers of at most 0.18 m (usual
// building-code values), so a flight climbing h metres is ceil(h / 0.18) · 0.28 m long.
constexpr double kTread = 0.28;
constexpr double kMaxRise = 0.18;
inline int stairSteps(double rise) { return static_cast<int>(std::ceil(rise / kMaxRise - 1e-9)); }
inline double stairLength(double rise) { return stairSteps(rise) * kTread; }

// ---------------------------------------------------------------------------------------------
// Randomness. Raw 64-bit draws of std::mt19937_64 only: its output sequence is fixed by the
// standard, std::uniform_real_distribution's algorithm is not, and a seed must replay bit for
// bit (STYLE: determinism).

class Rng {
 public:
  explicit Rng(std::uint64_t seed) : engine_(seed) {}
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform01(engine_); }
  /// Integer in [lo, hi] (the modulo bias is irrelevant for scene layout).
  int integer(int lo, int hi) {
    return lo + static_cast<int>(engine_() % static_cast<std::uint64_t>(hi - lo + 1));
  }
  bool chance(double p) { return uniform(0.0, 1.0) < p; }

 private:
  std::mt19937_64 engine_;
};

/// How many of an item a scene gets for a clutter factor (parameter "clutter").
inline int count(double base, double clutter) { return static_cast<int>(std::lround(base * clutter)); }

// ---------------------------------------------------------------------------------------------
// Geometry types.

struct Rect {
  double x0, y0, x1, y1;
  double cx() const { return 0.5 * (x0 + x1); }
  double cy() const { return 0.5 * (y0 + y1); }
  double w() const { return x1 - x0; }
  double d() const { return y1 - y0; }
  Rect inset(double m) const { return {x0 + m, y0 + m, x1 - m, y1 - m}; }
};

struct Box3 {
  Vec3 lo, hi;
};

/// The box between two corners given in any order.
Box3 zone(double x0, double y0, double x1, double y1, double z0, double z1);
Box3 zone(const Rect& r, double z0, double z1);
/// The box of half width r_xy around p in x and y, between z0 and z1.
Box3 zoneAround(const Vec3& p, double r_xy, double z0, double z1);

/// Horizontal unit vector of a heading index: 0 = +x, 1 = +y, 2 = -x, 3 = -y.
Vec3 headingVec(int dir);

/// Local frame of a piece of furniture or equipment: origin at the centre of its footprint on
/// the floor, `a` to its right, `b` forward (away from the wall it stands against), `h` up.
struct Frame2 {
  double x = 0.0, y = 0.0, z = 0.0;
  int dir = 0;
  Vec3 world(double a, double b, double h) const {
    return Vec3(x, y, z) + a * headingVec(dir + 3) + b * headingVec(dir) + Vec3(0.0, 0.0, h);
  }
  Frame2 sub(double a, double b, int turn) const {
    const Vec3 p = world(a, b, 0.0);
    return {p.x(), p.y(), z, (dir + turn) % 4};
  }
};

/// Axis-aligned opening in a wall: [c0, c1] along the wall, [z0, z1] in height.
struct Opening {
  double c0, c1, z0, z1;
};

// ---------------------------------------------------------------------------------------------
// The mesh builder.

/// Appends geometry to the scene mesh. The mesh starts as the scene box seen from inside
/// (floor, ceiling and walls facing in), which is what makes every generated scene sealed;
/// solids face out. Solid boxes are clipped to the scene box (a wall ends at the enclosure);
/// prisms are not, the generators keep them inside.
class Builder {
 public:
  explicit Builder(const Aabb& box) : box_(box) { mesh.addBox(box.min_W, box.max_W, /*inward=*/true); }

  const Aabb& box() const { return box_; }

  void solid(Vec3 lo, Vec3 hi) {
    lo = lo.cwiseMax(box_.min_W);
    hi = hi.cwiseMin(box_.max_W);
    if (((hi - lo).array() < 1e-4).any()) return;  // clipped away or too thin to matter
    mesh.addBox(lo, hi);
  }
  void solid(const Box3& b) { solid(b.lo, b.hi); }

  /// Closed prism with `sides` faces approximating a cylinder of radius r around p0 → p1.
  void cylinder(const Vec3& p0, const Vec3& p1, double r, int sides);

  /// Pipe through the given points; segments overlap by r at inner corners so elbows close.
  void pipeRun(const std::vector<Vec3>& pts, double r, int sides = 10);

  void localBox(const Frame2& f, double a0, double a1, double b0, double b1, double z0, double z1) {
    const Vec3 p = f.world(a0, b0, z0), q = f.world(a1, b1, z1);
    solid(p.cwiseMin(q), p.cwiseMax(q));
  }
  void localCylinder(const Frame2& f, const Vec3& p0_abh, const Vec3& p1_abh, double r, int sides) {
    cylinder(f.world(p0_abh.x(), p0_abh.y(), p0_abh.z()), f.world(p1_abh.x(), p1_abh.y(), p1_abh.z()), r, sides);
  }
  void localCylinderZ(const Frame2& f, double a, double b, double r, double z0, double z1, int sides) {
    localCylinder(f, Vec3(a, b, z0), Vec3(a, b, z1), r, sides);
  }

  /// Box spanning [c0, c1] along `axis` (0 = x, 1 = y) and [w0, w1] across it.
  void axisBox(int axis, double c0, double c1, double w0, double w1, double z0, double z1) {
    if (axis == 0) solid(Vec3(c0, w0, z0), Vec3(c1, w1, z1));
    else solid(Vec3(w0, c0, z0), Vec3(w1, c1, z1));
  }

  /// Wall of thickness t centred on the line {axis-coordinate free, other = at}, running
  /// along `axis` from `from` to `to`, with door or window openings.
  void wall(int axis, double at, double from, double to, double z0, double z1, double t,
            std::vector<Opening> openings);

  /// Horizontal slab over `r` between z0 and z1 with rectangular holes (stairwells, voids),
  /// decomposed into the strips of the grid that the hole edges define.
  void slab(const Rect& r, double z0, double z1, const std::vector<Rect>& holes);

  /// Straight flight of solid steps climbing from z0 to z1 along `axis`, from the line
  /// `foot` towards `sign`, across [w0, w1]; each step is a block down to `base`. Returns the
  /// coordinate where the top step ends (the landing edge).
  double stairs(int axis, double foot, int sign, double w0, double w1, double z0, double z1, double base);

  /// 1 m guard rail (posts at most 1.5 m apart, top and knee rails) along an axis-aligned
  /// segment on the floor at z.
  void railing(double x0, double y0, double x1, double y1, double z);

  void railingAround(const Rect& r, double z);

  void probe(const Vec3& p) { probes.push_back(p); }

  TriangleMesh mesh;
  std::vector<Vec3> probes;

 private:
  Aabb box_;
};

// ---------------------------------------------------------------------------------------------
// Placement.

/// Footprints already used (furniture, equipment) or kept free (the start, probes, door
/// approaches, stairs), so random placement never blocks what must stay reachable.
class Placer {
 public:
  void block(const Box3& b) { taken_.push_back(b); }
  bool isFree(const Box3& b, double gap) const;
  bool take(const Box3& b, double gap) {
    if (!isFree(b, gap)) return false;
    taken_.push_back(b);
    return true;
  }

 private:
  std::vector<Box3> taken_;
};

/// World half extents of an item `w` wide and `d` deep facing `dir`.
void halfExtents(int dir, double w, double d, double* hx, double* hy);

/// Random free spot for an item `w` × `d` (× `height` above z) inside `area`, `gap` away from
/// everything taken.
std::optional<Frame2> placeFree(Rng& rng, Placer& pl, const Rect& area, double z, double w, double d, double height,
                                double gap, int tries = 40);

/// Random spot with the item's back against one of the walls of `area`, facing into it.
std::optional<Frame2> placeAtWall(Rng& rng, Placer& pl, const Rect& area, double z, double w, double d, double height,
                                  double gap, int tries = 40);

}  // namespace voxplore::sim::generators
