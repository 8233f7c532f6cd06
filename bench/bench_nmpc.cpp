// NMPC figures (issue "NMPC trajectory tracking"): the solve time per control period at horizon
// 20 on one core in closed loop, the box-LQ solver against a textbook dense KKT solve of the
// same QP, tracking of the minimum-snap figure-eight by the NMPC (through the simulated
// attitude loop) and by the geometric controller (rotor level) on the same trajectory, and the
// identification time of a 60 s log.
//
//   bench_nmpc [--repeats R]
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "sim/vehicle/attitude_loop.hpp"
#include "sim/vehicle/quadrotor.hpp"
#include "sim/vehicle/sysid_flight.hpp"
#include "voxplore/control/box_lq.hpp"
#include "voxplore/control/geometric_controller.hpp"
#include "voxplore/control/nmpc_controller.hpp"
#include "voxplore/planning/min_snap_trajectory.hpp"
#include "voxplore/sysid/attitude_sysid.hpp"

using namespace voxplore;
using Clock = std::chrono::steady_clock;

namespace {

double ms(Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double, std::milli>(b - a).count(); }

double percentile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<std::size_t>(q * static_cast<double>(v.size())))];
}

FlatReference flatOf(const TrajectoryPoint& tp) {
  FlatReference r;
  r.p_W = tp.p;
  r.v_W = tp.v;
  r.a_W = tp.a;
  r.j_W = tp.jerk;
  r.yaw_rad = tp.yaw;
  r.yaw_rate_radps = tp.yaw_rate;
  return r;
}

MinSnapTrajectory figureEight() {
  std::vector<Vec3> w;
  std::vector<double> yaw;
  for (int k = 0; k <= 16; ++k) {
    const double th = 2.0 * 3.14159265358979323846 * k / 16;
    w.push_back(Vec3(2.0 * std::sin(th), std::sin(th) * std::cos(th) * 2.0, 1.2));
    yaw.push_back(0.6 * std::sin(th));
  }
  return MinSnapTrajectory::plan(w, yaw, TrajectoryLimits{});
}

struct Tracking {
  double rmse_m = 0.0;
  std::vector<double> solve_ms;  ///< NMPC only: the ticks that solved
  std::uint64_t fallbacks = 0;
};

Tracking fly(const MinSnapTrajectory& traj, MultirotorController& ctrl, bool through_attitude_loop) {
  const QuadrotorParams p;
  sim::AttitudeLoop loop(p);
  sim::Quadrotor quad(p);
  sim::QuadrotorState s0;
  s0.p_W = traj.sample(0.0).p;
  s0.rotor_speeds_radps.fill(p.hoverRotorSpeedRadps());
  quad.reset(s0);
  auto at = [&](TimeNs t) { return flatOf(traj.sample(std::min(secondsBetween(0, t), traj.duration()))); };
  ctrl.setReferencePreview(at);
  Tracking r;
  double sum2 = 0.0;
  const int n = static_cast<int>(traj.duration() / 1e-3);
  for (int k = 0; k < n; ++k) {
    const TimeNs t = nanoseconds(k * 1e-3);
    const sim::QuadrotorState s = quad.state();
    sum2 += (s.p_W - at(t).p_W).squaredNorm();
    const auto a = Clock::now();
    const MultirotorSetpoint sp = ctrl.update(at(t), s.multirotor(), t);
    const auto b = Clock::now();
    if (through_attitude_loop && k % 10 == 0) r.solve_ms.push_back(ms(a, b));
    quad.commandRotorSpeeds(through_attitude_loop ? loop.update(sp, s.multirotor(), 1e-3) : sp.rotor_speeds_radps);
    if (!quad.step(1e-3)) break;
  }
  r.rmse_m = std::sqrt(sum2 / n);
  r.fallbacks = ctrl.fallbacks();
  return r;
}

/// The QP of a real-time iteration at hover, solved by a dense factorisation of its whole KKT
/// system (the textbook method), for comparison with the Riccati recursion. Unbounded inputs.
Eigen::VectorXd denseKkt(const BoxLqProblem& P) {
  const int N = P.horizon, nx = P.nx, nu = P.nu, nz = N * (nx + nu), nc = N * nx;
  Eigen::MatrixXd K = Eigen::MatrixXd::Zero(nz + nc, nz + nc);
  Eigen::VectorXd rhs = Eigen::VectorXd::Zero(nz + nc);
  auto xi = [&](int k) { return (k - 1) * nx; };  // x_1..x_N
  auto ui = [&](int k) { return N * nx + k * nu; };
  for (int k = 0; k < N; ++k) {
    const auto uk = static_cast<std::size_t>(k);
    K.block(ui(k), ui(k), nu, nu) = P.R[uk];
    rhs.segment(ui(k), nu) = -P.r[uk];
    const int row = nz + k * nx;  // x_{k+1} − A x_k − B u_k = c_k
    K.block(row, xi(k + 1), nx, nx) = Eigen::MatrixXd::Identity(nx, nx);
    K.block(row, ui(k), nx, nu) = -P.B[uk];
    Eigen::VectorXd c = P.c[uk];
    if (k > 0) K.block(row, xi(k), nx, nx) = -P.A[uk];
    else c += P.A[0] * P.x0;
    rhs.segment(row, nx) = c;
  }
  for (int k = 1; k <= N; ++k) {
    const auto uk = static_cast<std::size_t>(k);
    K.block(xi(k), xi(k), nx, nx) = P.Q[uk];
    rhs.segment(xi(k), nx) = -P.q[uk];
  }
  K.topRightCorner(nz, nc) = K.bottomLeftCorner(nc, nz).transpose();
  const Eigen::VectorXd z = K.partialPivLu().solve(rhs);
  return z.segment(ui(0), nu);
}

}  // namespace

int main(int argc, char** argv) {
  int repeats = 3;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--repeats" && i + 1 < argc) repeats = std::max(1, std::atoi(argv[++i]));
    else {
      std::fprintf(stderr, "usage: %s [--repeats R]\n", argv[0]);
      return 2;
    }
  }
  const QuadrotorParams p;
  const MinSnapTrajectory traj = figureEight();

  // Identification of a 60 s log of the simulated attitude loop.
  const AttitudeLog log = sim::flySysidPattern(sim::SysidFlightConfig{});
  std::vector<double> fit_ms;
  AttitudeFit fit;
  for (int r = 0; r < repeats; ++r) {
    const auto a = Clock::now();
    fit = identifyAttitudeLoop(log);
    fit_ms.push_back(ms(a, Clock::now()));
  }
  std::printf("sysid_60s_log_ms_median: %.1f\n", percentile(fit_ms, 0.5));
  std::printf("sysid_tau_roll_s: %.4f  gain_roll: %.4f  tau_pitch_s: %.4f  gain_pitch: %.4f\n", fit.roll.tau_s,
              fit.roll.gain, fit.pitch.tau_s, fit.pitch.gain);

  // Closed loop: NMPC (identified model) through the attitude loop, geometric at rotor level.
  NmpcControllerConfig cfg = NmpcControllerConfig::forVehicle(p);
  cfg.model.tau_roll_s = fit.roll.tau_s;
  cfg.model.gain_roll = fit.roll.gain;
  cfg.model.tau_pitch_s = fit.pitch.tau_s;
  cfg.model.gain_pitch = fit.pitch.gain;
  std::vector<double> solve_ms;
  Tracking nmpc, geo;
  for (int r = 0; r < repeats; ++r) {
    NmpcController ctrl(p, cfg);
    nmpc = fly(traj, ctrl, true);
    solve_ms.insert(solve_ms.end(), nmpc.solve_ms.begin(), nmpc.solve_ms.end());
  }
  GeometricController g(p);
  geo = fly(traj, g, false);
  std::printf("nmpc_step_ms_median: %.4f\nnmpc_step_ms_p99: %.4f\nnmpc_step_ms_max: %.4f  (horizon %d x %.2f s, one core, "
              "%zu solves)\n",
              percentile(solve_ms, 0.5), percentile(solve_ms, 0.99), percentile(solve_ms, 1.0), cfg.solver.horizon,
              cfg.solver.step_s, solve_ms.size());
  std::printf("figure_eight_rmse_m_nmpc: %.4f  (through the attitude loop, %llu fallbacks)\n", nmpc.rmse_m,
              static_cast<unsigned long long>(nmpc.fallbacks));
  std::printf("figure_eight_rmse_m_geometric: %.4f  (rotor level)\n", geo.rmse_m);
  std::printf("rmse_ratio_nmpc_vs_geometric: %.2f\n", nmpc.rmse_m / geo.rmse_m);

  // The QP at hover: Riccati (box_lq) against the dense KKT factorisation.
  BoxLqProblem P;
  P.nx = 9;
  P.nu = 4;
  P.horizon = cfg.solver.horizon;
  NmpcState x = NmpcState::Zero();
  const NmpcInput u(0, 0, 0, 9.81);
  Eigen::Matrix<double, 9, 9> A;
  Eigen::Matrix<double, 9, 4> B;
  cfg.model.step(x, u, Vec3::Zero(), cfg.solver.step_s, &A, &B);
  for (int k = 0; k < P.horizon; ++k) {
    P.A.push_back(A);
    P.B.push_back(B);
    P.c.push_back(Eigen::VectorXd::Zero(9));
    P.Q.push_back(Eigen::MatrixXd(cfg.solver.q_diag.asDiagonal()));
    P.q.push_back(Eigen::VectorXd::Zero(9));
    P.R.push_back(Eigen::MatrixXd(cfg.solver.r_diag.asDiagonal()));
    P.r.push_back(Eigen::VectorXd::Zero(4));
    P.lb.push_back(Eigen::VectorXd::Constant(4, -HUGE_VAL));
    P.ub.push_back(Eigen::VectorXd::Constant(4, HUGE_VAL));
  }
  P.Q.push_back(cfg.solver.terminal_factor * Eigen::MatrixXd(cfg.solver.q_diag.asDiagonal()));
  P.q.push_back(Eigen::VectorXd::Zero(9));
  P.x0 = (Eigen::VectorXd(9) << 0.5, -0.3, 0.2, 0.1, 0.0, 0.0, 0.02, -0.01, 0.1).finished();
  std::vector<double> riccati_ms, dense_ms;
  BoxLqSolution sol;
  Eigen::VectorXd u_dense;
  for (int r = 0; r < 50 * repeats; ++r) {
    auto a = Clock::now();
    sol = BoxLqSolution{};
    solveBoxLq(P, &sol);
    riccati_ms.push_back(ms(a, Clock::now()));
    a = Clock::now();
    u_dense = denseKkt(P);
    dense_ms.push_back(ms(a, Clock::now()));
  }
  std::printf("qp_riccati_ms_median: %.4f\nqp_dense_kkt_ms_median: %.4f\nratio_dense_vs_riccati: %.1f  (max |u0 "
              "difference| %.1e)\n",
              percentile(riccati_ms, 0.5), percentile(dense_ms, 0.5), percentile(dense_ms, 0.5) / percentile(riccati_ms, 0.5),
              (sol.u[0] - u_dense).cwiseAbs().maxCoeff());
  return 0;
}
