#include "sim/world/generators/kit.hpp"

#include <algorithm>

#include "voxplore/core/math.hpp"

namespace voxplore::sim::generators {

Box3 zone(double x0, double y0, double x1, double y1, double z0, double z1) {
  return {Vec3(std::min(x0, x1), std::min(y0, y1), std::min(z0, z1)),
          Vec3(std::max(x0, x1), std::max(y0, y1), std::max(z0, z1))};
}
Box3 zone(const Rect& r, double z0, double z1) { return zone(r.x0, r.y0, r.x1, r.y1, z0, z1); }
Box3 zoneAround(const Vec3& p, double r_xy, double z0, double z1) {
  return zone(p.x() - r_xy, p.y() - r_xy, p.x() + r_xy, p.y() + r_xy, z0, z1);
}

Vec3 headingVec(int dir) {
  switch (((dir % 4) + 4) % 4) {
    case 0: return Vec3::UnitX();
    case 1: return Vec3::UnitY();
    case 2: return -Vec3::UnitX();
    default: return -Vec3::UnitY();
  }
}

void Builder::cylinder(const Vec3& p0, const Vec3& p1, double r, int sides) {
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

void Builder::pipeRun(const std::vector<Vec3>& pts, double r, int sides) {
  for (std::size_t i = 0; i + 1 < pts.size(); ++i) {
    const Vec3 d = (pts[i + 1] - pts[i]).normalized();
    const Vec3 p0 = i == 0 ? pts[i] : Vec3(pts[i] - r * d);
    const Vec3 p1 = i + 2 == pts.size() ? pts[i + 1] : Vec3(pts[i + 1] + r * d);
    cylinder(p0, p1, r, sides);
  }
}

void Builder::wall(int axis, double at, double from, double to, double z0, double z1, double t,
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

void Builder::slab(const Rect& r, double z0, double z1, const std::vector<Rect>& holes) {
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

double Builder::stairs(int axis, double foot, int sign, double w0, double w1, double z0, double z1, double base) {
  const int n = stairSteps(z1 - z0);
  const double rise = (z1 - z0) / n;
  for (int i = 0; i < n; ++i) {
    const double c0 = foot + sign * i * kTread, c1 = foot + sign * (i + 1) * kTread;
    axisBox(axis, std::min(c0, c1), std::max(c0, c1), w0, w1, base, z0 + (i + 1) * rise);
  }
  return foot + sign * n * kTread;
}

void Builder::railing(double x0, double y0, double x1, double y1, double z) {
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

void Builder::railingAround(const Rect& r, double z) {
  railing(r.x0, r.y0, r.x1, r.y0, z);
  railing(r.x1, r.y0, r.x1, r.y1, z);
  railing(r.x1, r.y1, r.x0, r.y1, z);
  railing(r.x0, r.y1, r.x0, r.y0, z);
}

bool Placer::isFree(const Box3& b, double gap) const {
  for (const Box3& t : taken_)
    if (b.lo.x() - gap < t.hi.x() && b.hi.x() + gap > t.lo.x() && b.lo.y() - gap < t.hi.y() &&
        b.hi.y() + gap > t.lo.y() && b.lo.z() < t.hi.z() && b.hi.z() > t.lo.z())
      return false;
  return true;
}

void halfExtents(int dir, double w, double d, double* hx, double* hy) {
  if (dir % 2 == 0) {
    *hx = 0.5 * d;
    *hy = 0.5 * w;
  } else {
    *hx = 0.5 * w;
    *hy = 0.5 * d;
  }
}

std::optional<Frame2> placeFree(Rng& rng, Placer& pl, const Rect& area, double z, double w, double d, double height,
                                double gap, int tries) {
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

std::optional<Frame2> placeAtWall(Rng& rng, Placer& pl, const Rect& area, double z, double w, double d, double height,
                                  double gap, int tries) {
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

}  // namespace voxplore::sim::generators
