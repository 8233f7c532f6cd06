// Simulated-quadrotor throughput: 1 kHz dynamics steps with the geometric controller in the
// loop, flying a figure-eight inside a furnished room mesh, the collision sphere checked
// against the mesh at every step. First line: `dynamics_steps_per_s: Z`; then the pieces
// (controller, dynamics alone, collision query with the grid vs brute force) and the flight.
//
// Usage: bench_sim_dynamics [sim_seconds]   (default 60)
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <vector>

#include "sim/mesh.hpp"
#include "sim/quadrotor.hpp"
#include "voxplore/control/geometric_controller.hpp"

namespace {

using voxplore::FlatReference;
using voxplore::Vec3;
using Clock = std::chrono::steady_clock;

double secondsSince(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// Rectangle split into n1 × n2 quads (two triangles each), normal e1 × e2.
void addTiledQuad(voxplore::sim::TriangleMesh* m, const Vec3& p0, const Vec3& e1, const Vec3& e2, int n1, int n2) {
  for (int i = 0; i < n1; ++i)
    for (int j = 0; j < n2; ++j) m->addQuad(p0 + e1 * (double(i) / n1) + e2 * (double(j) / n2), e1 / n1, e2 / n2);
}

// A 12 × 10 × 3 m room (inward faces tiled in ~1.5 m quads) with eight pillars and a table.
voxplore::sim::TriangleMesh furnishedRoom() {
  voxplore::sim::TriangleMesh m;
  const Vec3 lo(-6, -5, 0), hi(6, 5, 3);
  const Vec3 ex(12, 0, 0), ey(0, 10, 0), ez(0, 0, 3);
  addTiledQuad(&m, lo, ex, ey, 8, 7);            // floor, normal +z
  addTiledQuad(&m, lo + ez, ey, ex, 7, 8);       // ceiling, -z
  addTiledQuad(&m, lo, ez, ex, 2, 8);            // wall y = -5, +y
  addTiledQuad(&m, lo + ey, ex, ez, 8, 2);       // wall y = 5, -y
  addTiledQuad(&m, lo, ey, ez, 7, 2);            // wall x = -6, +x
  addTiledQuad(&m, lo + ex, ez, ey, 2, 7);       // wall x = 6, -x
  for (int i = 0; i < 8; ++i) {
    const double a = 2.0 * M_PI * i / 8.0;
    const Vec3 c(4.6 * std::cos(a), 3.8 * std::sin(a), 0.0);
    m.addBox(c - Vec3(0.25, 0.25, 0.0), c + Vec3(0.25, 0.25, 3.0));
  }
  m.addBox(Vec3(-0.6, -0.4, 0.0), Vec3(0.6, 0.4, 0.75));  // table under the crossing point
  return m;
}

// Gerono figure-eight (x = A sin θ, y = B sin θ cos θ, z = 1.2 m) flown periodically after a
// smooth start: θ̇ = Ω s(t/T) with the quintic smoothstep s for t < T, then Ω.
struct Lemniscate {
  double A = 2.0, B = 2.0, T = 3.0, z = 1.2;
  double omega = 1.5 / std::sqrt(8.0);  // 1.5 m/s peak speed

  FlatReference operator()(double t) const {
    double th, th1, th2, th3;
    if (t < T) {
      const double u = t / T;
      th = omega * T * u * u * u * u * (2.5 - 3.0 * u + u * u);
      th1 = omega * u * u * u * (10.0 - 15.0 * u + 6.0 * u * u);
      th2 = omega * 30.0 * u * u * (1 - u) * (1 - u) / T;
      th3 = omega * 60.0 * u * (1 - u) * (1 - 2 * u) / (T * T);
    } else {
      th = omega * (0.5 * T + (t - T));
      th1 = omega;
      th2 = th3 = 0.0;
    }
    const double s = std::sin(th), c = std::cos(th), s2 = std::sin(2 * th), c2 = std::cos(2 * th);
    const Vec3 f1(A * c, B * c2, 0), f2(-A * s, -2 * B * s2, 0), f3(-A * c, -4 * B * c2, 0);
    FlatReference r;
    r.p_W = Vec3(A * s, 0.5 * B * s2, z);
    r.v_W = f1 * th1;
    r.a_W = f2 * th1 * th1 + f1 * th2;
    r.j_W = f3 * th1 * th1 * th1 + 3.0 * f2 * th1 * th2 + f1 * th3;
    r.yaw_rad = 0.6 * s;
    r.yaw_rate_radps = 0.6 * c * th1;
    return r;
  }
};

voxplore::sim::QuadrotorState hoverAt(const voxplore::QuadrotorParams& p, const Vec3& p_W) {
  voxplore::sim::QuadrotorState s;
  s.p_W = p_W;
  s.rotor_speeds_radps.fill(p.hoverRotorSpeedRadps());
  return s;
}

}  // namespace

int main(int argc, char** argv) {
  const double sim_seconds = argc > 1 ? std::atof(argv[1]) : 60.0;
  if (!(sim_seconds > 0.0)) {
    std::fprintf(stderr, "usage: %s [sim_seconds > 0]\n", argv[0]);
    return 2;
  }
  const double dt = 1e-3;
  const long steps = std::lround(sim_seconds / dt);
  const voxplore::QuadrotorParams params = voxplore::QuadrotorParams::hummingbird();
  const voxplore::GeometricController ctrl(params);
  const voxplore::sim::TriangleMesh scene = furnishedRoom();
  const Lemniscate ref;

  // 1. Full loop: reference, controller, dynamics, collision check — the SITL inner loop.
  voxplore::sim::Quadrotor quad(params);
  quad.setScene(scene);
  quad.reset(hoverAt(params, ref(0).p_W));
  double sum2 = 0.0, min_clearance = 1e9;
  long saturated = 0, done = 0;
  const auto t0 = Clock::now();
  for (long k = 0; k < steps; ++k) {
    const FlatReference r = ref(k * dt);
    const voxplore::sim::QuadrotorState s = quad.state();
    sum2 += (s.p_W - r.p_W).squaredNorm();
    const voxplore::ControlOutput out = ctrl.compute(r, s.multirotor());
    saturated += out.saturated ? 1 : 0;
    quad.commandRotorSpeeds(out.rotor_speeds_radps);
    if (!quad.step(dt)) break;
    ++done;
  }
  const double loop_s = secondsSince(t0);
  // Clearance sampled afterwards so that it does not count in the timed loop.
  {
    voxplore::sim::Quadrotor replay(params);
    replay.setScene(scene);
    replay.reset(hoverAt(params, ref(0).p_W));
    for (long k = 0; k < done; k += 10) {
      for (int j = 0; j < 10 && k + j < done; ++j) {
        const voxplore::sim::QuadrotorState s = replay.state();
        replay.commandRotorSpeeds(ctrl.compute(ref((k + j) * dt), s.multirotor()).rotor_speeds_radps);
        replay.step(dt);
      }
      min_clearance = std::min(min_clearance, replay.distanceToScene(replay.state().p_W, 2.0));
    }
  }

  // 2. The pieces, each timed alone.
  const int reps = 200000;
  double sink = 0.0;
  auto t1 = Clock::now();
  {
    voxplore::MultirotorState s;
    s.p_W = Vec3(0.01, -0.02, 1.19);
    for (int k = 0; k < reps; ++k) sink += ctrl.compute(ref(4.0 + k * 1e-4), s).thrust_N;
  }
  const double ctrl_us = secondsSince(t1) / reps * 1e6;

  voxplore::sim::Quadrotor bare(params);  // no scene: dynamics only
  bare.reset(hoverAt(params, Vec3(0, 0, 1.2)));
  t1 = Clock::now();
  for (int k = 0; k < reps; ++k) bare.step(dt);
  const double dyn_us = secondsSince(t1) / reps * 1e6;
  sink += bare.state().p_W.z();

  std::mt19937 rng(1);
  std::uniform_real_distribution<double> ux(-5.5, 5.5), uy(-4.5, 4.5), uz(0.3, 2.7);
  std::vector<Vec3> pts(20000);
  for (Vec3& p : pts) p = Vec3(ux(rng), uy(rng), uz(rng));
  t1 = Clock::now();
  for (const Vec3& p : pts) sink += quad.distanceToScene(p, params.collision_radius_m);
  const double grid_us = secondsSince(t1) / pts.size() * 1e6;
  double brute_mismatch = 0.0;
  std::vector<Vec3> a(scene.numTriangles()), b(a.size()), c(a.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    a[i] = scene.vertices[scene.triangles[i][0]].cast<double>();
    b[i] = scene.vertices[scene.triangles[i][1]].cast<double>();
    c[i] = scene.vertices[scene.triangles[i][2]].cast<double>();
  }
  t1 = Clock::now();
  std::vector<double> brute(pts.size());
  for (std::size_t k = 0; k < pts.size(); ++k) {
    double best = params.collision_radius_m;
    for (std::size_t i = 0; i < a.size(); ++i)
      best = std::min(best, (pts[k] - voxplore::sim::closestPointOnTriangle(pts[k], a[i], b[i], c[i])).norm());
    brute[k] = best;
  }
  const double brute_us = secondsSince(t1) / pts.size() * 1e6;
  for (std::size_t k = 0; k < pts.size(); ++k)
    brute_mismatch = std::max(brute_mismatch, std::abs(brute[k] - quad.distanceToScene(pts[k], params.collision_radius_m)));

  const double steps_per_s = done / loop_s;
  std::printf("dynamics_steps_per_s: %.0f\n", steps_per_s);
  std::printf("real_time_factor: %.1f  (1 kHz steps, controller + dynamics + collision, one core)\n", steps_per_s * dt);
  std::printf("us_per_step_full_loop: %.3f\n", loop_s / done * 1e6);
  std::printf("us_per_controller_call: %.3f\n", ctrl_us);
  std::printf("us_per_dynamics_step_no_scene: %.3f\n", dyn_us);
  std::printf("scene_triangles: %zu\n", scene.numTriangles());
  std::printf("us_per_collision_query_grid: %.3f\n", grid_us);
  std::printf("us_per_collision_query_brute_force: %.3f  (grid speed-up %.1fx, max |difference| %.2e m)\n", brute_us,
              brute_us / grid_us, brute_mismatch);
  std::printf("sim_time_s: %.1f  steps: %ld  contacts: %zu\n", done * dt, done, quad.contacts().size());
  std::printf("figure_eight_rmse_m: %.4f  saturated_steps: %ld  min_clearance_m: %.3f\n", std::sqrt(sum2 / done),
              saturated, min_clearance);
  if (sink == 42.0) std::printf(" \n");  // keeps the timed work observable
  return 0;
}
