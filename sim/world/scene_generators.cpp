#include "sim/world/scene_generators.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <optional>
#include <random>
#include <sstream>
#include <utility>

#include "voxplore/core/error.hpp"

namespace voxplore::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Stair geometry shared by every scene: 0.28 m treads, risers of at most 0.18 m (usual
// building-code values), so a flight climbing h metres is ceil(h / 0.18) · 0.28 m long.
constexpr double kTread = 0.28;
constexpr double kMaxRise = 0.18;
int stairSteps(double rise) { return static_cast<int>(std::ceil(rise / kMaxRise - 1e-9)); }
double stairLength(double rise) { return stairSteps(rise) * kTread; }

using ParamValues = std::map<std::string, double>;

// ---------------------------------------------------------------------------------------------
// Randomness. Raw 64-bit draws of std::mt19937_64 only: its output sequence is fixed by the
// standard, std::uniform_real_distribution's algorithm is not, and a seed must replay bit for
// bit (STYLE: determinism).

class Rng {
 public:
  explicit Rng(std::uint64_t seed) : engine_(seed) {}
  double uniform(double lo, double hi) {
    return lo + (hi - lo) * (static_cast<double>(engine_() >> 11) * 0x1.0p-53);
  }
  /// Integer in [lo, hi] (the modulo bias is irrelevant for scene layout).
  int integer(int lo, int hi) {
    return lo + static_cast<int>(engine_() % static_cast<std::uint64_t>(hi - lo + 1));
  }
  bool chance(double p) { return uniform(0.0, 1.0) < p; }

 private:
  std::mt19937_64 engine_;
};

/// How many of an item a scene gets for a clutter factor (parameter "clutter").
int count(double base, double clutter) { return static_cast<int>(std::lround(base * clutter)); }

// ---------------------------------------------------------------------------------------------
// Geometry helpers.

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

Box3 zone(double x0, double y0, double x1, double y1, double z0, double z1) {
  return {Vec3(std::min(x0, x1), std::min(y0, y1), std::min(z0, z1)),
          Vec3(std::max(x0, x1), std::max(y0, y1), std::max(z0, z1))};
}
Box3 zone(const Rect& r, double z0, double z1) { return zone(r.x0, r.y0, r.x1, r.y1, z0, z1); }
Box3 zoneAround(const Vec3& p, double r_xy, double z0, double z1) {
  return zone(p.x() - r_xy, p.y() - r_xy, p.x() + r_xy, p.y() + r_xy, z0, z1);
}

/// Horizontal unit vector of a heading index: 0 = +x, 1 = +y, 2 = -x, 3 = -y.
Vec3 headingVec(int dir) {
  switch (((dir % 4) + 4) % 4) {
    case 0: return Vec3::UnitX();
    case 1: return Vec3::UnitY();
    case 2: return -Vec3::UnitX();
    default: return -Vec3::UnitY();
  }
}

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
  void cylinder(const Vec3& p0, const Vec3& p1, double r, int sides) {
    const Vec3 axis = p1 - p0;
    const double len = axis.norm();
    if (len < 1e-4 || r < 1e-4 || sides < 3) return;
    const Vec3 a = axis / len;
    const Vec3 u = (std::fabs(a.z()) < 0.9 ? a.cross(Vec3::UnitZ()) : a.cross(Vec3::UnitX())).normalized();
    const Vec3 v = a.cross(u);  // (u, v, a) right-handed: the ring runs counter-clockwise about a
    const auto base = static_cast<std::uint32_t>(mesh.vertices.size());
    const auto n = static_cast<std::uint32_t>(sides);
    for (std::uint32_t k = 0; k < n; ++k) {
      const double th = 2.0 * kPi * (k + 0.5) / n;
      const Vec3 off = r * (std::cos(th) * u + std::sin(th) * v);
      mesh.vertices.push_back((p0 + off).cast<float>());
      mesh.vertices.push_back((p1 + off).cast<float>());
    }
    auto B = [&](std::uint32_t k) { return base + 2 * (k % n); };
    auto T = [&](std::uint32_t k) { return base + 2 * (k % n) + 1; };
    for (std::uint32_t k = 0; k < n; ++k) {
      mesh.triangles.push_back({B(k), B(k + 1), T(k + 1)});
      mesh.triangles.push_back({B(k), T(k + 1), T(k)});
    }
    for (std::uint32_t k = 1; k + 1 < n; ++k) {
      mesh.triangles.push_back({B(0), B(k + 1), B(k)});
      mesh.triangles.push_back({T(0), T(k), T(k + 1)});
    }
  }

  /// Pipe through the given points; segments overlap by r at inner corners so elbows close.
  void pipeRun(const std::vector<Vec3>& pts, double r, int sides = 10) {
    for (std::size_t i = 0; i + 1 < pts.size(); ++i) {
      const Vec3 d = (pts[i + 1] - pts[i]).normalized();
      const Vec3 p0 = i == 0 ? pts[i] : Vec3(pts[i] - r * d);
      const Vec3 p1 = i + 2 == pts.size() ? pts[i + 1] : Vec3(pts[i + 1] + r * d);
      cylinder(p0, p1, r, sides);
    }
  }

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
            std::vector<Opening> openings) {
    std::sort(openings.begin(), openings.end(), [](const Opening& a, const Opening& b) { return a.c0 < b.c0; });
    const double w0 = at - 0.5 * t, w1 = at + 0.5 * t;
    double c = from;
    for (const Opening& o : openings) {
      axisBox(axis, c, o.c0, w0, w1, z0, z1);
      axisBox(axis, o.c0, o.c1, w0, w1, z0, o.z0);
      axisBox(axis, o.c0, o.c1, w0, w1, o.z1, z1);
      c = o.c1;
    }
    axisBox(axis, c, to, w0, w1, z0, z1);
  }

  /// Horizontal slab over `r` between z0 and z1 with rectangular holes (stairwells, voids),
  /// decomposed into the strips of the grid that the hole edges define.
  void slab(const Rect& r, double z0, double z1, const std::vector<Rect>& holes) {
    std::vector<double> xs = {r.x0, r.x1}, ys = {r.y0, r.y1};
    for (const Rect& h : holes) {
      for (double x : {h.x0, h.x1}) xs.push_back(std::clamp(x, r.x0, r.x1));
      for (double y : {h.y0, h.y1}) ys.push_back(std::clamp(y, r.y0, r.y1));
    }
    auto tidy = [](std::vector<double>* v) {
      std::sort(v->begin(), v->end());
      v->erase(std::unique(v->begin(), v->end(), [](double a, double b) { return b - a < 1e-6; }), v->end());
    };
    tidy(&xs);
    tidy(&ys);
    auto covered = [&](std::size_t i, std::size_t j) {
      const double x = 0.5 * (xs[i] + xs[i + 1]), y = 0.5 * (ys[j] + ys[j + 1]);
      for (const Rect& h : holes)
        if (x > h.x0 && x < h.x1 && y > h.y0 && y < h.y1) return false;
      return true;
    };
    for (std::size_t j = 0; j + 1 < ys.size(); ++j) {
      std::size_t i = 0;
      while (i + 1 < xs.size()) {
        if (!covered(i, j)) {
          ++i;
          continue;
        }
        const std::size_t start = i;
        while (i + 1 < xs.size() && covered(i, j)) ++i;
        solid(Vec3(xs[start], ys[j], z0), Vec3(xs[i], ys[j + 1], z1));
      }
    }
  }

  /// Straight flight of solid steps climbing from z0 to z1 along `axis`, from the line
  /// `foot` towards `sign`, across [w0, w1]; each step is a block down to `base`. Returns the
  /// coordinate where the top step ends (the landing edge).
  double stairs(int axis, double foot, int sign, double w0, double w1, double z0, double z1, double base) {
    const int n = stairSteps(z1 - z0);
    const double rise = (z1 - z0) / n;
    for (int i = 0; i < n; ++i) {
      const double c0 = foot + sign * i * kTread, c1 = foot + sign * (i + 1) * kTread;
      axisBox(axis, std::min(c0, c1), std::max(c0, c1), w0, w1, base, z0 + (i + 1) * rise);
    }
    return foot + sign * n * kTread;
  }

  /// 1 m guard rail (posts at most 1.5 m apart, top and knee rails) along an axis-aligned
  /// segment on the floor at z.
  void railing(double x0, double y0, double x1, double y1, double z) {
    const double len = std::hypot(x1 - x0, y1 - y0);
    if (len < 0.1) return;
    const int posts = std::max(1, static_cast<int>(std::ceil(len / 1.5)));
    const double s = 0.025;
    for (int i = 0; i <= posts; ++i) {
      const double t = static_cast<double>(i) / posts;
      const double x = x0 + t * (x1 - x0), y = y0 + t * (y1 - y0);
      solid(Vec3(x - s, y - s, z), Vec3(x + s, y + s, z + 1.0));
    }
    for (double h : {0.5, 0.97})
      solid(Vec3(std::min(x0, x1) - s, std::min(y0, y1) - s, z + h - s),
            Vec3(std::max(x0, x1) + s, std::max(y0, y1) + s, z + h + s));
  }

  void railingAround(const Rect& r, double z) {
    railing(r.x0, r.y0, r.x1, r.y0, z);
    railing(r.x1, r.y0, r.x1, r.y1, z);
    railing(r.x1, r.y1, r.x0, r.y1, z);
    railing(r.x0, r.y1, r.x0, r.y0, z);
  }

  void probe(const Vec3& p) { probes.push_back(p); }

  TriangleMesh mesh;
  std::vector<Vec3> probes;

 private:
  Aabb box_;
};

/// Footprints already used (furniture, equipment) or kept free (the start, probes, door
/// approaches, stairs), so random placement never blocks what must stay reachable.
class Placer {
 public:
  void block(const Box3& b) { taken_.push_back(b); }
  bool isFree(const Box3& b, double gap) const {
    for (const Box3& t : taken_)
      if (b.lo.x() - gap < t.hi.x() && b.hi.x() + gap > t.lo.x() && b.lo.y() - gap < t.hi.y() &&
          b.hi.y() + gap > t.lo.y() && b.lo.z() < t.hi.z() && b.hi.z() > t.lo.z())
        return false;
    return true;
  }
  bool take(const Box3& b, double gap) {
    if (!isFree(b, gap)) return false;
    taken_.push_back(b);
    return true;
  }

 private:
  std::vector<Box3> taken_;
};

/// World half extents of an item `w` wide and `d` deep facing `dir`.
void halfExtents(int dir, double w, double d, double* hx, double* hy) {
  if (dir % 2 == 0) {
    *hx = 0.5 * d;
    *hy = 0.5 * w;
  } else {
    *hx = 0.5 * w;
    *hy = 0.5 * d;
  }
}

/// Random free spot for an item `w` × `d` (× `height` above z) inside `area`, `gap` away from
/// everything taken.
std::optional<Frame2> placeFree(Rng& rng, Placer& pl, const Rect& area, double z, double w, double d, double height,
                                double gap, int tries = 40) {
  for (int t = 0; t < tries; ++t) {
    const int dir = rng.integer(0, 3);
    double hx, hy;
    halfExtents(dir, w, d, &hx, &hy);
    if (area.w() < 2.0 * hx || area.d() < 2.0 * hy) continue;
    const double x = rng.uniform(area.x0 + hx, area.x1 - hx), y = rng.uniform(area.y0 + hy, area.y1 - hy);
    if (pl.take(zone(x - hx, y - hy, x + hx, y + hy, z, z + height), gap)) return Frame2{x, y, z, dir};
  }
  return std::nullopt;
}

/// Random spot with the item's back against one of the walls of `area`, facing into it.
std::optional<Frame2> placeAtWall(Rng& rng, Placer& pl, const Rect& area, double z, double w, double d, double height,
                                  double gap, int tries = 40) {
  for (int t = 0; t < tries; ++t) {
    const int side = rng.integer(0, 3);
    const int dir = side == 0 ? 1 : side == 1 ? 3 : side == 2 ? 0 : 2;
    double hx, hy;
    halfExtents(dir, w, d, &hx, &hy);
    if (area.w() < 2.0 * hx || area.d() < 2.0 * hy) continue;
    double x = rng.uniform(area.x0 + hx, area.x1 - hx), y = rng.uniform(area.y0 + hy, area.y1 - hy);
    if (side == 0) y = area.y0 + hy;
    else if (side == 1) y = area.y1 - hy;
    else if (side == 2) x = area.x0 + hx;
    else x = area.x1 - hx;
    if (pl.take(zone(x - hx, y - hy, x + hx, y + hy, z, z + height), gap)) return Frame2{x, y, z, dir};
  }
  return std::nullopt;
}

// ---------------------------------------------------------------------------------------------
// Office furniture (thesis §3.3: OFFICES A–C hold desks, chairs, computers, lockers, a printer,
// meeting tables, kitchens, changing rooms and showers). Local frames, back at -b.

void chair(Builder& b, const Frame2& f) {  // 0.56 × 0.56
  b.localBox(f, -0.28, 0.28, -0.28, 0.28, 0.0, 0.06);
  b.localBox(f, -0.03, 0.03, -0.03, 0.03, 0.06, 0.42);
  b.localBox(f, -0.25, 0.25, -0.22, 0.24, 0.42, 0.48);
  b.localBox(f, -0.23, 0.23, -0.28, -0.22, 0.48, 0.95);
}

void workstation(Builder& b, Rng& rng, const Frame2& f) {  // 1.4 × 1.5: desk at +b, chair at -b
  b.localBox(f, -0.7, 0.7, 0.05, 0.75, 0.70, 0.74);
  for (double a : {-0.7, 0.65})
    for (double bb : {0.05, 0.70}) b.localBox(f, a, a + 0.05, bb, bb + 0.05, 0.0, 0.70);
  const double m = rng.uniform(-0.3, 0.3);
  b.localBox(f, m - 0.28, m + 0.28, 0.55, 0.58, 0.86, 1.20);  // monitor
  b.localBox(f, m - 0.04, m + 0.04, 0.58, 0.64, 0.74, 0.86);
  if (rng.chance(0.6)) b.localBox(f, 0.40, 0.60, 0.20, 0.65, 0.0, 0.45);  // computer under the desk
  chair(b, f.sub(rng.uniform(-0.25, 0.25), -rng.uniform(0.35, 0.45), 0));
}

void deskIsland(Builder& b, Rng& rng, const Frame2& f) {  // 2.8 × 3.0: four desks face to face
  workstation(b, rng, f.sub(-0.7, -0.75, 0));
  workstation(b, rng, f.sub(0.7, -0.75, 0));
  workstation(b, rng, f.sub(-0.7, 0.75, 2));
  workstation(b, rng, f.sub(0.7, 0.75, 2));
  b.localBox(f, -1.4, 1.4, -0.02, 0.02, 0.74, 1.25);  // privacy screen
}

void lockers(Builder& b, const Frame2& f, double w) {  // w × 0.5
  const int n = std::max(1, static_cast<int>(std::lround(w / 0.4)));
  for (int i = 0; i < n; ++i) {
    const double a0 = -0.5 * w + i * w / n;
    b.localBox(f, a0 + 0.005, a0 + w / n - 0.005, -0.25, 0.25, 0.0, 1.9);
  }
}

void printer(Builder& b, const Frame2& f) {  // 0.6 × 0.5
  b.localBox(f, -0.3, 0.3, -0.25, 0.25, 0.0, 0.55);
  b.localBox(f, -0.28, 0.28, -0.23, 0.23, 0.55, 0.95);
  b.localBox(f, -0.2, 0.2, 0.0, 0.25, 0.95, 1.0);
}

void bookcase(Builder& b, Rng& rng, const Frame2& f, double w, double h) {  // w × 0.36
  b.localBox(f, -0.5 * w, -0.5 * w + 0.03, -0.18, 0.18, 0.0, h);
  b.localBox(f, 0.5 * w - 0.03, 0.5 * w, -0.18, 0.18, 0.0, h);
  b.localBox(f, -0.5 * w + 0.03, 0.5 * w - 0.03, -0.18, -0.16, 0.0, h);
  const int shelves = std::max(2, static_cast<int>(h / 0.4));
  const double step = (h - 0.03) / shelves;
  for (int i = 0; i <= shelves; ++i) {
    const double z = i * step;
    b.localBox(f, -0.5 * w + 0.03, 0.5 * w - 0.03, -0.16, 0.18, z, z + 0.03);
    if (i < shelves && rng.chance(0.75)) {
      const double a0 = rng.uniform(-0.5 * w + 0.04, 0.0);
      const double a1 = std::min(0.5 * w - 0.04, a0 + rng.uniform(0.15, 0.5 * w));
      b.localBox(f, a0, a1, -0.15, rng.uniform(0.05, 0.15), z + 0.03, z + 0.03 + rng.uniform(0.15, step - 0.08));
    }
  }
}

void meetingTable(Builder& b, Rng& rng, const Frame2& f, double w) {  // w × 2.6 with chairs
  b.localBox(f, -0.5 * w, 0.5 * w, -0.6, 0.6, 0.72, 0.76);
  for (double a : {-0.25 * w, 0.25 * w}) b.localBox(f, a - 0.05, a + 0.05, -0.3, 0.3, 0.0, 0.72);
  const int n = std::max(1, static_cast<int>(w / 0.75));
  for (int i = 0; i < n; ++i) {
    const double a = -0.5 * w + (i + 0.5) * w / n;
    if (rng.chance(0.85)) chair(b, f.sub(a, -0.95, 0));
    if (rng.chance(0.85)) chair(b, f.sub(-a, 0.95, 2));
  }
}

void kitchen(Builder& b, const Frame2& f, double w) {  // w × 0.65, counter, wall units, fridge
  b.localBox(f, -0.5 * w, 0.5 * w - 0.75, -0.32, 0.28, 0.0, 0.88);
  b.localBox(f, -0.5 * w, 0.5 * w - 0.75, -0.32, 0.32, 0.88, 0.92);
  b.localBox(f, -0.5 * w, 0.5 * w - 0.75, -0.32, 0.03, 1.45, 2.15);
  b.localBox(f, 0.5 * w - 0.72, 0.5 * w, -0.32, 0.32, 0.0, 1.85);
}

void showers(Builder& b, const Frame2& f, int n) {  // n × 1.0 wide, 1.0 deep: stalls
  for (int i = 0; i <= n; ++i) {
    const double a = -0.5 * n + i;
    b.localBox(f, a - 0.025, a + 0.025, -0.5, 0.5, 0.0, 2.0);
  }
}

void sofa(Builder& b, const Frame2& f, double w) {  // w × 0.85
  b.localBox(f, -0.5 * w, 0.5 * w, -0.42, 0.42, 0.0, 0.42);
  b.localBox(f, -0.5 * w, 0.5 * w, -0.42, -0.2, 0.42, 0.85);
  b.localBox(f, -0.5 * w, -0.5 * w + 0.15, -0.2, 0.42, 0.42, 0.62);
  b.localBox(f, 0.5 * w - 0.15, 0.5 * w, -0.2, 0.42, 0.42, 0.62);
}

void plant(Builder& b, Rng& rng, const Frame2& f) {  // 0.7 × 0.7
  b.localCylinderZ(f, 0.0, 0.0, 0.18, 0.0, 0.4, 8);
  b.localCylinderZ(f, 0.0, 0.0, 0.33, 0.4, 0.4 + rng.uniform(0.6, 1.1), 8);
}

void bench(Builder& b, const Frame2& f, double w) {  // w × 0.4
  b.localBox(f, -0.5 * w, 0.5 * w, -0.2, 0.2, 0.4, 0.45);
  for (double a : {-0.5 * w + 0.1, 0.5 * w - 0.1}) b.localBox(f, a - 0.04, a + 0.04, -0.15, 0.15, 0.0, 0.4);
}

// ---------------------------------------------------------------------------------------------
// Industrial equipment (thesis §3.3: FACILITY A–C, WAREHOUSE, PLATFORM A/B hold pipes, ducts,
// cable trays, tanks, pumps).

/// Vertical tank at (x, y) standing on z0; returns the height of its top nozzle.
double tankV(Builder& b, Rng& rng, double x, double y, double z0, double r, double h) {
  double zb = z0;
  if (rng.chance(0.4)) {  // on legs
    for (double sx : {-0.7, 0.7})
      for (double sy : {-0.7, 0.7}) {
        const double px = x + sx * r, py = y + sy * r;
        b.solid(Vec3(px - 0.06, py - 0.06, z0), Vec3(px + 0.06, py + 0.06, z0 + 0.5));
      }
    zb += 0.5;
  }
  b.cylinder(Vec3(x, y, zb), Vec3(x, y, zb + h), r, 16);
  b.cylinder(Vec3(x, y, zb + h), Vec3(x, y, zb + h + 0.15), 0.8 * r, 16);
  b.cylinder(Vec3(x, y, zb + h + 0.15), Vec3(x, y, zb + h + 0.45), 0.18, 8);
  return zb + h + 0.45;
}
constexpr double kTankExtra = 0.95;  // legs + shoulder + nozzle above the body height

void tankH(Builder& b, const Frame2& f, double l, double r) {  // l × 2r, height 0.3 + 2r
  for (double a : {-l / 3.0, l / 3.0}) b.localBox(f, a - 0.15, a + 0.15, -0.8 * r, 0.8 * r, 0.0, 0.3 + 0.6 * r);
  b.localCylinder(f, Vec3(-0.5 * l, 0.0, 0.3 + r), Vec3(0.5 * l, 0.0, 0.3 + r), r, 16);
}

/// Pump skid, 1.2 × 0.7 × 0.8; returns the top of its outlet.
Vec3 pumpSkid(Builder& b, const Frame2& f) {
  b.localBox(f, -0.6, 0.6, -0.35, 0.35, 0.0, 0.2);
  b.localCylinder(f, Vec3(-0.55, 0.0, 0.45), Vec3(0.05, 0.0, 0.45), 0.22, 10);  // motor
  b.localCylinderZ(f, 0.32, 0.0, 0.25, 0.2, 0.8, 10);                            // casing
  return f.world(0.32, 0.0, 0.8);
}

void cabinetRow(Builder& b, const Frame2& f, double w) {  // w × 0.6, electrical cabinets
  const int n = std::max(1, static_cast<int>(std::lround(w / 0.8)));
  for (int i = 0; i < n; ++i) {
    const double a0 = -0.5 * w + i * w / n;
    b.localBox(f, a0 + 0.01, a0 + w / n - 0.01, -0.3, 0.3, 0.0, 2.1);
  }
  b.localBox(f, -0.5 * w, 0.5 * w, -0.3, -0.05, 2.1, 2.3);  // cable duct on top
}

void machine(Builder& b, Rng& rng, const Frame2& f, double w, double d, double h) {
  b.localBox(f, -0.5 * w, 0.5 * w, -0.5 * d, 0.5 * d, 0.0, h);
  if (rng.chance(0.5)) b.localCylinderZ(f, 0.25 * w, 0.0, std::min(w, d) / 5.0, h, h + 0.4, 10);
  if (rng.chance(0.5)) b.localBox(f, -0.45 * w, -0.1 * w, -0.5 * d - 0.15, -0.5 * d, 0.6, 1.4);  // control panel
}

void palletStack(Builder& b, Rng& rng, const Frame2& f, double h_max) {  // 1.2 × 0.8
  b.localBox(f, -0.6, 0.6, -0.4, 0.4, 0.0, 0.15);
  b.localBox(f, -0.57, 0.57, -0.38, 0.38, 0.15, 0.15 + rng.uniform(std::min(0.4, h_max), h_max));
}

void container(Builder& b, const Frame2& f) {  // 20 ft ISO container, 2.44 × 6.06 × 2.59
  b.localBox(f, -1.22, 1.22, -3.03, 3.03, 0.0, 2.59);
}

/// Cable tray (U channel) along `axis` at height z, hung from the ceiling every 2.4 m.
void cableTray(Builder& b, int axis, double at, double c0, double c1, double z, double width, double ceiling) {
  const double w0 = at - 0.5 * width, w1 = at + 0.5 * width;
  b.axisBox(axis, c0, c1, w0, w1, z, z + 0.03);
  b.axisBox(axis, c0, c1, w0, w0 + 0.03, z, z + 0.1);
  b.axisBox(axis, c0, c1, w1 - 0.03, w1, z, z + 0.1);
  for (double c = c0 + 0.4; c < c1 - 0.1; c += 2.4)
    for (double w : {w0 - 0.03, w1 + 0.01}) b.axisBox(axis, c, c + 0.03, w, w + 0.02, z, ceiling);
}

/// Parallel pipes along `axis` at height z (spaced 0.4 m across around `at`) from c0 to c1,
/// on trapeze hangers from the ceiling every 3 m. Returns the across positions.
std::vector<double> pipeHeader(Builder& b, Rng& rng, int axis, double at, double c0, double c1, double z, int n,
                               double ceiling) {
  static const double kRadii[] = {0.06, 0.09, 0.12, 0.15};
  std::vector<double> across;
  for (int i = 0; i < n; ++i) {
    const double w = at + 0.4 * (i - 0.5 * (n - 1));
    const double r = kRadii[rng.integer(0, 3)];
    across.push_back(w);
    if (axis == 0) b.cylinder(Vec3(c0, w, z), Vec3(c1, w, z), r, 10);
    else b.cylinder(Vec3(w, c0, z), Vec3(w, c1, z), r, 10);
  }
  const double half = 0.2 * n + 0.1;
  for (double c = c0 + 1.0; c < c1 - 0.5; c += 3.0) {
    b.axisBox(axis, c, c + 0.08, at - half, at + half, z - 0.25, z - 0.17);
    for (double w : {at - half, at + half - 0.04}) b.axisBox(axis, c + 0.02, c + 0.06, w, w + 0.04, z - 0.25, ceiling);
  }
  return across;
}

/// Pipe from `from` straight up to z_run, then horizontally to the header line (header along
/// `header_axis` at `header_at`), then up into the header at z_header.
void connectToHeader(Builder& b, const Vec3& from, double z_run, int header_axis, double header_at, double z_header,
                     double r) {
  const Vec3 up(from.x(), from.y(), z_run);
  const Vec3 at = header_axis == 1 ? Vec3(header_at, from.y(), z_run) : Vec3(from.x(), header_at, z_run);
  b.pipeRun({from, up, at, Vec3(at.x(), at.y(), z_header)}, r, 8);
}

// ---------------------------------------------------------------------------------------------
// MAZE (thesis §3.3, Table 3.1): one level, flat floor, vertical walls only, several branches
// and loops. A grid of n × n cells (n odd, so that the DESIGN §8 start (0, 0) is the centre of a
// cell), a random spanning tree opened by a depth-first walk (every cell reachable), plus
// `loops` extra openings so that several paths exist.

void buildMaze(Builder& b, Rng& rng, const ParamValues& p) {
  const int n = static_cast<int>(p.at("cells"));
  const int loops = static_cast<int>(p.at("loops"));
  const double half = 10.0, t = 0.2, H = b.box().max_W.z(), pitch = 2.0 * half / n;
  const auto N = static_cast<std::size_t>(n);
  // hwall[line * n + cell]: wall on y = -half + line·pitch between cells (cell, line-1) and (cell, line);
  // vwall the same on x lines.
  std::vector<char> hwall((N + 1) * N, 1), vwall((N + 1) * N, 1), seen(N * N, 0);
  auto at = [N](int line, int cell) { return static_cast<std::size_t>(line) * N + static_cast<std::size_t>(cell); };
  std::vector<std::pair<int, int>> stack = {{n / 2, n / 2}};
  seen[at(n / 2, n / 2)] = 1;
  while (!stack.empty()) {
    const auto [i, j] = stack.back();
    int options[4], m = 0;
    if (i > 0 && !seen[at(j, i - 1)]) options[m++] = 0;
    if (i < n - 1 && !seen[at(j, i + 1)]) options[m++] = 1;
    if (j > 0 && !seen[at(j - 1, i)]) options[m++] = 2;
    if (j < n - 1 && !seen[at(j + 1, i)]) options[m++] = 3;
    if (m == 0) {
      stack.pop_back();
      continue;
    }
    int ni = i, nj = j;
    switch (options[rng.integer(0, m - 1)]) {
      case 0: vwall[at(i, j)] = 0; ni = i - 1; break;
      case 1: vwall[at(i + 1, j)] = 0; ni = i + 1; break;
      case 2: hwall[at(j, i)] = 0; nj = j - 1; break;
      default: hwall[at(j + 1, i)] = 0; nj = j + 1; break;
    }
    seen[at(nj, ni)] = 1;
    stack.push_back({ni, nj});
  }
  std::vector<char*> standing;
  for (int line = 1; line < n; ++line)
    for (int cell = 0; cell < n; ++cell) {
      if (hwall[at(line, cell)]) standing.push_back(&hwall[at(line, cell)]);
      if (vwall[at(line, cell)]) standing.push_back(&vwall[at(line, cell)]);
    }
  for (int k = 0; k < loops && !standing.empty(); ++k) {
    const auto pick = static_cast<std::size_t>(rng.integer(0, static_cast<int>(standing.size()) - 1));
    *standing[pick] = 0;
    standing[pick] = standing.back();
    standing.pop_back();
  }
  // Collinear wall pieces merge into one box each (fewer triangles, no seams).
  for (int line = 0; line <= n; ++line) {
    const double c = -half + line * pitch;
    for (const bool horizontal : {true, false}) {
      const std::vector<char>& walls = horizontal ? hwall : vwall;
      for (int cell = 0; cell < n;) {
        if (!walls[at(line, cell)]) {
          ++cell;
          continue;
        }
        int end = cell;
        while (end < n && walls[at(line, end)]) ++end;
        b.axisBox(horizontal ? 0 : 1, -half + cell * pitch - 0.5 * t, -half + end * pitch + 0.5 * t, c - 0.5 * t,
                  c + 0.5 * t, 0.0, H);
        cell = end;
      }
    }
  }
  const double q = half - 0.5 * pitch;
  for (const Vec3& probe : {Vec3(-q, -q, 1.2), Vec3(q, -q, 1.2), Vec3(-q, q, 1.2), Vec3(q, q, 1.2),
                            Vec3(0.0, q, 1.2), Vec3(0.0, -q, 1.2), Vec3(q, 0.0, 1.2), Vec3(-q, 0.0, 1.2)})
    b.probe(probe);
}

// ---------------------------------------------------------------------------------------------
// OFFICES A (Table 3.1: 2 rooms, 1 level, 22 × 28 × 3.4): a furnished open-plan office and a
// second room (meeting table, shelves, kitchenette) joined by a corridor; the space beside
// the corridor is closed off. The corridor's position along x is random.

void furnishRoom(Builder& b, Rng& rng, Placer& pl, const Rect& room, double zf, double zc, const std::string& kind,
                 double clutter);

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

// ---------------------------------------------------------------------------------------------
// Shared industrial fit-out of one room (FACILITY A–C): vertical tanks piped up into a
// header, pumps piped into it too, electrical cabinets, machines, horizontal tanks.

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

// ---------------------------------------------------------------------------------------------
// WAREHOUSE (Table 3.1: 1 room, 2 levels, "a large central empty space surrounded by many
// industrial equipments", 40 × 20 × 12): pallet racks along both long walls and back-to-back
// rows around the central void (each row with a cross aisle), a mezzanine (the second level)
// at the east end over two offices, a loading area at the west end, roof trusses and lamps.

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

// ---------------------------------------------------------------------------------------------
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

/// Two flights with a landing between z0 and z1, first climbing +x from x0 at [y0, y0 + 1.1],
/// then back towards x0 at [y0 + 1.1, y0 + 2.2]. Returns its footprint.
Rect switchback(Builder& b, double x0, double y0, double z0, double z1) {
  const double zm = 0.5 * (z0 + z1), len = stairLength(zm - z0);
  b.stairs(0, x0, 1, y0, y0 + 1.1, z0, zm, z0);
  b.solid(Vec3(x0 + len, y0, z0), Vec3(x0 + len + 1.2, y0 + 2.2, zm));
  b.stairs(0, x0 + len, -1, y0 + 1.1, y0 + 2.2, zm, z1, z0);
  return {x0, y0, x0 + len + 1.2, y0 + 2.2};
}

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

// ---------------------------------------------------------------------------------------------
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

// ---------------------------------------------------------------------------------------------
// Registry.

using BuildFn = void (*)(Builder&, Rng&, const ParamValues&);

struct Entry {
  SceneGeneratorInfo info;
  BuildFn build;
};

Aabb centredBox(double sx, double sy, double sz) {
  return {Vec3(-0.5 * sx, -0.5 * sy, 0.0), Vec3(0.5 * sx, 0.5 * sy, sz)};
}

const std::vector<Entry>& entries() {
  static const std::vector<Entry> table = [] {
    const GeneratorParameterSpec clutter{"clutter", 1.0, 0.0, 2.0, false,
                                         "scales the number of furniture or equipment items (0 = structure only)"};
    const std::vector<GeneratorParameterSpec> maze_params = {
        {"cells", 9.0, 5.0, 15.0, true, "cells per side (odd, so that the start (0, 0) is a cell centre)"},
        {"loops", 6.0, 0.0, 40.0, true, "walls removed beyond the spanning tree (alternative paths)"}};
    // Boxes and starts: DESIGN §8 (thesis Table 3.1); start = (x, y) of §8, 1.2 m above the floor.
    std::vector<Entry> t = {
        {{"maze", "MAZE", centredBox(20.2, 20.2, 2.5), Vec3(0.0, 0.0, 1.2), maze_params}, buildMaze},
        {{"offices_a", "OFFICES A", centredBox(22, 28, 3.4), Vec3(0.0, 10.0, 1.2), {clutter}}, buildOfficesA},
        {{"offices_b", "OFFICES B", centredBox(8, 20, 12), Vec3(-2.0, 0.0, 1.2), {clutter}}, buildOfficesB},
        {{"offices_c", "OFFICES C", centredBox(30, 16, 7.4), Vec3(4.0, -3.0, 1.2), {clutter}}, buildOfficesC},
        {{"facility_a", "FACILITY A", centredBox(12, 14, 6), Vec3(-3.0, 5.5, 1.2), {clutter}}, buildFacilityA},
        {{"facility_b", "FACILITY B", centredBox(19, 17, 4.6), Vec3(-7.5, 5.5, 1.2), {clutter}}, buildFacilityB},
        {{"facility_c", "FACILITY C", centredBox(38, 22, 6), Vec3(-14.0, 0.0, 1.2), {clutter}}, buildFacilityC},
        {{"warehouse", "WAREHOUSE", centredBox(40, 20, 12), Vec3(0.0, 0.0, 1.2), {clutter}}, buildWarehouse},
        {{"platform_a", "PLATFORM A", centredBox(16, 24, 9), Vec3(0.0, 5.0, 1.2), {clutter}}, buildPlatformA},
        {{"platform_b", "PLATFORM B", centredBox(24, 20, 25), Vec3(7.0, -7.0, 1.2), {clutter}}, buildPlatformB},
        {{"powerplant", "POWERPLANT", centredBox(33, 31, 26), Vec3(-8.0, 8.0, 1.2), {clutter}}, buildPowerplant},
    };
    return t;
  }();
  return table;
}

const Entry& entry(const std::string& name) {
  for (const Entry& e : entries())
    if (e.info.name == name) return e;
  std::string known;
  for (const Entry& e : entries()) known += (known.empty() ? "" : ", ") + e.info.name;
  throw InvalidArgument("unknown scene generator \"" + name + "\" (known: " + known + ")");
}

std::string fmt(double v) {
  std::ostringstream os;
  os << v;
  return os.str();
}

}  // namespace

const std::vector<SceneGeneratorInfo>& sceneGenerators() {
  static const std::vector<SceneGeneratorInfo> infos = [] {
    std::vector<SceneGeneratorInfo> v;
    for (const Entry& e : entries()) v.push_back(e.info);
    return v;
  }();
  return infos;
}

const SceneGeneratorInfo& sceneGenerator(const std::string& name) {
  const Entry& e = entry(name);
  for (const SceneGeneratorInfo& info : sceneGenerators())
    if (info.name == e.info.name) return info;
  return e.info;  // unreachable: both tables hold the same names
}

GeneratedScene generateScene(const std::string& name, const GeneratorParameters& parameters, std::uint64_t seed) {
  const Entry& e = entry(name);
  ParamValues values;
  for (const GeneratorParameterSpec& s : e.info.parameters) values[s.name] = s.default_value;
  for (const auto& [key, value] : parameters) {
    const auto it = std::find_if(e.info.parameters.begin(), e.info.parameters.end(),
                                 [&](const GeneratorParameterSpec& s) { return s.name == key; });
    if (it == e.info.parameters.end()) {
      std::string known;
      for (const GeneratorParameterSpec& s : e.info.parameters) known += (known.empty() ? "" : ", ") + s.name;
      throw InvalidArgument("scene generator \"" + name + "\" has no parameter \"" + key + "\" (parameters: " +
                            (known.empty() ? "none" : known) + ")");
    }
    if (!(value >= it->min_value && value <= it->max_value))
      throw InvalidArgument("scene generator \"" + name + "\" parameter " + key + " = " + fmt(value) +
                            " is out of range; allowed: [" + fmt(it->min_value) + ", " + fmt(it->max_value) + "]");
    if (it->integer && value != std::floor(value))
      throw InvalidArgument("scene generator \"" + name + "\" parameter " + key + " = " + fmt(value) +
                            " must be an integer");
    values[key] = value;
  }
  if (name == "maze" && static_cast<int>(values["cells"]) % 2 == 0)
    throw InvalidArgument("scene generator \"maze\" parameter cells = " + fmt(values["cells"]) +
                          " must be odd (the start (0, 0) must be a cell centre); allowed: 5, 7, 9, 11, 13, 15");
  Rng rng(seed);
  Builder builder(e.info.box);
  e.build(builder, rng, values);
  return {std::move(builder.mesh), std::move(builder.probes)};
}

}  // namespace voxplore::sim
