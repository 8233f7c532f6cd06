#include "sim/world/generators/props.hpp"

#include <algorithm>
#include <cmath>

namespace voxplore::sim::generators {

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

void tankH(Builder& b, const Frame2& f, double l, double r) {  // l × 2r, height 0.3 + 2r
  for (double a : {-l / 3.0, l / 3.0}) b.localBox(f, a - 0.15, a + 0.15, -0.8 * r, 0.8 * r, 0.0, 0.3 + 0.6 * r);
  b.localCylinder(f, Vec3(-0.5 * l, 0.0, 0.3 + r), Vec3(0.5 * l, 0.0, 0.3 + r), r, 16);
}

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

void cableTray(Builder& b, int axis, double at, double c0, double c1, double z, double width, double ceiling) {
  const double w0 = at - 0.5 * width, w1 = at + 0.5 * width;
  b.axisBox(axis, c0, c1, w0, w1, z, z + 0.03);
  b.axisBox(axis, c0, c1, w0, w0 + 0.03, z, z + 0.1);
  b.axisBox(axis, c0, c1, w1 - 0.03, w1, z, z + 0.1);
  for (double c = c0 + 0.4; c < c1 - 0.1; c += 2.4)
    for (double w : {w0 - 0.03, w1 + 0.01}) b.axisBox(axis, c, c + 0.03, w, w + 0.02, z, ceiling);
}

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

void connectToHeader(Builder& b, const Vec3& from, double z_run, int header_axis, double header_at, double z_header,
                     double r) {
  const Vec3 up(from.x(), from.y(), z_run);
  const Vec3 at = header_axis == 1 ? Vec3(header_at, from.y(), z_run) : Vec3(from.x(), header_at, z_run);
  b.pipeRun({from, up, at, Vec3(at.x(), at.y(), z_header)}, r, 8);
}

}  // namespace voxplore::sim::generators
