// The NMPC's box-constrained LQ solver (Riccati + primal-dual active set) and the RTI-SQP.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/LU>

#include "voxplore/control/box_lq.hpp"
#include "voxplore/control/nmpc.hpp"
#include "voxplore/control/nmpc_controller.hpp"
#include "voxplore/planning/min_snap_trajectory.hpp"
#include "sim/vehicle/attitude_loop.hpp"
#include "sim/vehicle/quadrotor.hpp"
#include "sim/vehicle/sysid_flight.hpp"
#include "voxplore/sysid/attitude_sysid.hpp"
#include "voxplore/core/error.hpp"

using namespace voxplore;

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

/// A 4-state, 2-input discretised double integrator in the plane with a little coupling,
/// horizon N, unbounded unless the bounds are set afterwards.
BoxLqProblem planarProblem(int N, const Eigen::MatrixXd& QN) {
  BoxLqProblem p;
  p.nx = 4;
  p.nu = 2;
  p.horizon = N;
  const double h = 0.1;
  Eigen::MatrixXd A = Eigen::MatrixXd::Identity(4, 4);
  A(0, 2) = h;
  A(1, 3) = h;
  A(2, 3) = 0.02;
  Eigen::MatrixXd B(4, 2);
  B << 0.5 * h * h, 0.0, 0.0, 0.5 * h * h, h, 0.0, 0.01, h;
  Eigen::MatrixXd Q = Eigen::Vector4d(10, 10, 1, 1).asDiagonal();
  Eigen::MatrixXd R = Eigen::Vector2d(0.1, 0.2).asDiagonal();
  R(0, 1) = R(1, 0) = 0.02;
  for (int k = 0; k < N; ++k) {
    p.A.push_back(A);
    p.B.push_back(B);
    p.c.push_back(Eigen::VectorXd::Zero(4));
    p.Q.push_back(Q);
    p.q.push_back(Eigen::VectorXd::Zero(4));
    p.R.push_back(R);
    p.r.push_back(Eigen::VectorXd::Zero(2));
    p.lb.push_back(Eigen::VectorXd::Constant(2, -kInf));
    p.ub.push_back(Eigen::VectorXd::Constant(2, kInf));
  }
  p.Q.push_back(QN);
  p.q.push_back(Eigen::VectorXd::Zero(4));
  p.x0 = Eigen::Vector4d(1.0, -0.5, 0.3, 0.2);
  return p;
}

/// The infinite-horizon LQR of the planar problem by the textbook fixed-point iteration of the
/// discrete algebraic Riccati equation.
void dare(const BoxLqProblem& p, Eigen::MatrixXd* P, Eigen::MatrixXd* K) {
  const Eigen::MatrixXd &A = p.A[0], &B = p.B[0], &Q = p.Q[0], &R = p.R[0];
  Eigen::MatrixXd X = Q;
  for (int i = 0; i < 100000; ++i) {
    const Eigen::MatrixXd Kx = (R + B.transpose() * X * B).ldlt().solve(B.transpose() * X * A);
    const Eigen::MatrixXd Xn = Q + A.transpose() * X * (A - B * Kx);
    if ((Xn - X).cwiseAbs().maxCoeff() < 1e-13) {
      X = Xn;
      break;
    }
    X = Xn;
  }
  *P = 0.5 * (X + X.transpose());
  *K = (R + B.transpose() * X * B).ldlt().solve(B.transpose() * X * A);
}

/// KKT conditions of a solution, recomputed here from the problem data (not the solver's own
/// gradients): dynamics, bounds, stationarity on free inputs, multiplier signs at bounds.
struct Kkt {
  double dynamics = 0, bounds = 0, stationarity = 0, sign = 0;
  int active = 0;
};
Kkt kktOf(const BoxLqProblem& p, const BoxLqSolution& s) {
  Kkt r;
  const auto N = static_cast<std::size_t>(p.horizon);
  std::vector<Eigen::VectorXd> lambda(N + 1);
  lambda[N] = p.Q[N] * s.x[N] + p.q[N];
  for (std::size_t k = N; k-- > 0;) lambda[k] = p.Q[k] * s.x[k] + p.q[k] + p.A[k].transpose() * lambda[k + 1];
  r.dynamics = (s.x[0] - p.x0).cwiseAbs().maxCoeff();
  for (std::size_t k = 0; k < N; ++k) {
    r.dynamics = std::max(r.dynamics, (s.x[k + 1] - p.A[k] * s.x[k] - p.B[k] * s.u[k] - p.c[k]).cwiseAbs().maxCoeff());
    const Eigen::VectorXd g = p.R[k] * s.u[k] + p.r[k] + p.B[k].transpose() * lambda[k + 1];
    for (int i = 0; i < p.nu; ++i) {
      const double u = s.u[k][i], lo = p.lb[k][i], hi = p.ub[k][i];
      r.bounds = std::max({r.bounds, u - hi, lo - u});
      const double tol = 1e-9 * (1.0 + std::abs(u));
      if (u >= hi - tol) {  // at the upper bound: −g ≥ 0
        ++r.active;
        r.sign = std::max(r.sign, g[i]);
      } else if (u <= lo + tol) {
        ++r.active;
        r.sign = std::max(r.sign, -g[i]);
      } else {
        r.stationarity = std::max(r.stationarity, std::abs(g[i]));
      }
    }
  }
  return r;
}

}  // namespace

// --- box-constrained LQ ------------------------------------------------------------------------

TEST(BoxLq, UnconstrainedWithTheRiccatiTerminalCostIsTheLqr) {
  BoxLqProblem p0 = planarProblem(20, Eigen::MatrixXd::Identity(4, 4));
  Eigen::MatrixXd P, K;
  dare(p0, &P, &K);
  const BoxLqProblem p = planarProblem(20, P);
  BoxLqSolution s;
  std::string why;
  ASSERT_TRUE(solveBoxLq(p, &s, 50, &why)) << why;
  EXPECT_TRUE(s.converged);
  EXPECT_EQ(s.iterations, 1);
  // With the DARE solution as terminal cost, every stage of the finite horizon is the LQR.
  for (std::size_t k = 0; k < 20; ++k) {
    const Eigen::VectorXd u_lqr = -K * s.x[k];
    EXPECT_LT((s.u[k] - u_lqr).cwiseAbs().maxCoeff(), 1e-9) << "stage " << k;
  }
  const Kkt kkt = kktOf(p, s);
  EXPECT_LT(kkt.dynamics, 1e-12);
  EXPECT_LT(kkt.stationarity, 1e-9);
  EXPECT_EQ(kkt.active, 0);
}

TEST(BoxLq, ActiveBoundsMeetTheKktConditions) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  int total_active = 0;
  for (int trial = 0; trial < 20; ++trial) {
    BoxLqProblem p = planarProblem(25, 5.0 * Eigen::MatrixXd::Identity(4, 4));
    p.x0 = Eigen::Vector4d(3 * U(rng), 3 * U(rng), U(rng), U(rng));
    for (int k = 0; k < p.horizon; ++k) {
      p.c[static_cast<std::size_t>(k)] = 0.01 * Eigen::Vector4d(U(rng), U(rng), U(rng), U(rng));
      p.q[static_cast<std::size_t>(k)] = Eigen::Vector4d(U(rng), U(rng), 0, 0);
      p.lb[static_cast<std::size_t>(k)] = Eigen::Vector2d(-2.0, -1.5 - 0.5 * U(rng) * U(rng));
      p.ub[static_cast<std::size_t>(k)] = Eigen::Vector2d(1.0 + 0.3 * U(rng), kInf);
    }
    BoxLqSolution s;
    std::string why;
    ASSERT_TRUE(solveBoxLq(p, &s, 50, &why)) << "trial " << trial << ": " << why;
    const Kkt kkt = kktOf(p, s);
    EXPECT_LT(kkt.dynamics, 1e-9) << trial;
    EXPECT_LT(kkt.bounds, 1e-9) << trial;
    EXPECT_LT(kkt.stationarity, 1e-6) << trial;
    EXPECT_LT(kkt.sign, 1e-6) << trial;
    EXPECT_LT(s.kkt_residual, 1e-6) << trial;
    total_active += kkt.active;
    // Warm started from its own active set, the solution is found in one Riccati pass.
    BoxLqSolution again;
    again.active = s.active;
    ASSERT_TRUE(solveBoxLq(p, &again, 50, &why)) << why;
    EXPECT_EQ(again.iterations, 1);
    EXPECT_LT((again.u[0] - s.u[0]).cwiseAbs().maxCoeff(), 1e-12);
  }
  std::printf("%d active input bounds over 20 problems\n", total_active);
  EXPECT_GT(total_active, 100);  // the bounds bite: the test means something
}

TEST(BoxLq, BadProblemsAreRefusedWithTheReason) {
  auto why = [](const BoxLqProblem& p) {
    BoxLqSolution s;
    std::string e;
    EXPECT_FALSE(solveBoxLq(p, &s, 50, &e));
    return e;
  };
  const BoxLqProblem good = planarProblem(5, Eigen::MatrixXd::Identity(4, 4));
  BoxLqProblem p = good;
  p.A[2](1, 1) = std::nan("");
  EXPECT_NE(why(p).find("A at stage 2"), std::string::npos) << why(p);
  p = good;
  p.R[1] = -p.R[1];
  EXPECT_NE(why(p).find("R at stage 1 must be a finite symmetric positive definite"), std::string::npos);
  p = good;
  p.lb[0][1] = 2.0;
  p.ub[0][1] = 1.0;
  EXPECT_NE(why(p).find("bounds at stage 0, input 1"), std::string::npos);
  p = good;
  p.Q.pop_back();
  EXPECT_NE(why(p).find("Q has 5 entries; the horizon needs 6"), std::string::npos);
  p = good;
  p.x0[0] = std::nan("");
  EXPECT_NE(why(p).find("x0"), std::string::npos);
}

// --- NMPC model and RTI ---------------------------------------------------------------------

TEST(NmpcModel, JacobiansMatchFiniteDifferences) {
  NmpcModel m;
  m.tau_roll_s = 0.18;
  m.gain_pitch = 1.1;
  m.drag_per_s = Vec3(0.05, 0.08, 0.02);
  NmpcState x;
  x << 0.3, -0.2, 1.1, 0.7, -0.4, 0.1, 0.12, -0.2, 2.9;
  const NmpcInput u(0.2, -0.1, 0.4, 10.3);
  const Vec3 d(0.1, -0.2, 0.05);
  Eigen::Matrix<double, 9, 9> A;
  Eigen::Matrix<double, 9, 4> B;
  const NmpcState y = m.step(x, u, d, 0.1, &A, &B);
  EXPECT_LT((y - m.step(x, u, d, 0.1)).cwiseAbs().maxCoeff(), 1e-14);
  const double h = 1e-6;
  for (int i = 0; i < 9; ++i) {
    NmpcState xp = x, xm = x;
    xp[i] += h;
    xm[i] -= h;
    const NmpcState fd = (m.step(xp, u, d, 0.1) - m.step(xm, u, d, 0.1)) / (2 * h);
    EXPECT_LT((fd - A.col(i)).cwiseAbs().maxCoeff(), 1e-7) << "state " << i;
  }
  for (int j = 0; j < 4; ++j) {
    NmpcInput up = u, um = u;
    up[j] += h;
    um[j] -= h;
    const NmpcState fd = (m.step(x, up, d, 0.1) - m.step(x, um, d, 0.1)) / (2 * h);
    EXPECT_LT((fd - B.col(j)).cwiseAbs().maxCoeff(), 1e-7) << "input " << j;
  }
  // Level hover at thrust g holds still.
  NmpcState hover = NmpcState::Zero();
  hover[2] = 1.0;
  EXPECT_LT((m.step(hover, NmpcInput(0, 0, 0, m.gravity_mps2), Vec3::Zero(), 0.1) - hover).cwiseAbs().maxCoeff(), 1e-12);
}

namespace {

NmpcReference hoverReference(const NmpcConfig& c, const NmpcModel& m, const Vec3& p_W, double yaw) {
  NmpcReference r;
  NmpcState x = NmpcState::Zero();
  x.head<3>() = p_W;
  x[8] = yaw;
  r.x.assign(static_cast<std::size_t>(c.horizon + 1), x);
  r.u.assign(static_cast<std::size_t>(c.horizon), NmpcInput(0, 0, 0, m.gravity_mps2));
  return r;
}

}  // namespace

TEST(NmpcSolver, ConvergesToAKktPointAndFromAPerturbedWarmStart) {
  const NmpcModel m;
  const NmpcConfig c;
  NmpcSolver solver(m, c);
  const NmpcReference ref = hoverReference(c, m, Vec3(0, 0, 1.5), 0.3);
  NmpcState x0 = NmpcState::Zero();
  x0 << 1.2, -0.8, 1.0, 0.0, 0.5, 0.0, 0.05, 0.0, -0.2;
  const NmpcSolver::Result r = solver.solve(x0, ref, Vec3::Zero(), 30, 1e-10);
  ASSERT_EQ(r.status, NmpcSolver::Status::kOk) << r.reason;
  EXPECT_LT(r.step_norm, 1e-10);
  EXPECT_LT(r.kkt_residual, 1e-6);
  // The converged guess is a trajectory of the model: the shooting gaps are closed.
  for (int k = 0; k < c.horizon; ++k) {
    const auto uk = static_cast<std::size_t>(k);
    EXPECT_LT((m.step(solver.states()[uk], solver.inputs()[uk], Vec3::Zero(), c.step_s) - solver.states()[uk + 1])
                  .cwiseAbs()
                  .maxCoeff(),
              1e-9)
        << k;
  }
  // From this solution, a perturbed state converges to what a cold start finds (Gauss–Newton
  // SQP converges linearly: about a decade per iteration here), and the first real-time
  // iteration from the warm guess is the closer one to the optimum.
  NmpcState x1 = x0;
  x1[0] += 0.2;
  x1[4] -= 0.3;
  x1[6] += 0.05;
  auto iterate = [&](NmpcSolver& s, NmpcSolver::Result* last, NmpcInput* first_u0) {
    int it = 0;
    while (it < 60) {
      *last = s.step(x1, ref);
      if (it == 0) *first_u0 = last->u0;
      ++it;
      if (last->status != NmpcSolver::Status::kOk || last->step_norm < 1e-10) break;
    }
    return it;
  };
  NmpcSolver::Result warm, cold_result;
  NmpcInput warm_first, cold_first;
  const int warm_iterations = iterate(solver, &warm, &warm_first);
  NmpcSolver cold(m, c);
  const int cold_iterations = iterate(cold, &cold_result, &cold_first);
  ASSERT_EQ(warm.status, NmpcSolver::Status::kOk) << warm.reason;
  ASSERT_EQ(cold_result.status, NmpcSolver::Status::kOk) << cold_result.reason;
  EXPECT_LT(warm.step_norm, 1e-10);
  EXPECT_LT((warm.u0 - cold_result.u0).cwiseAbs().maxCoeff(), 1e-8);
  EXPECT_LT((warm_first - warm.u0).norm(), (cold_first - warm.u0).norm());
  std::printf("perturbed warm start: %d iterations (cold: %d); first-iteration input error %.4f (cold %.4f)\n",
              warm_iterations, cold_iterations, (warm_first - warm.u0).norm(), (cold_first - warm.u0).norm());
}

TEST(NmpcSolver, FarFromTheReferenceTheInputsStayWithinTheirBounds) {
  const NmpcModel m;
  NmpcConfig c;
  c.roll_max_rad = 0.3;
  c.pitch_max_rad = 0.3;
  NmpcSolver solver(m, c);
  const NmpcReference ref = hoverReference(c, m, Vec3(6, -5, 3), 0.0);
  NmpcState x0 = NmpcState::Zero();
  x0[2] = 1.0;
  const NmpcSolver::Result r = solver.solve(x0, ref, Vec3::Zero(), 40, 1e-9);
  ASSERT_EQ(r.status, NmpcSolver::Status::kOk) << r.reason;
  EXPECT_LT(r.kkt_residual, 1e-6);
  int at_bound = 0;
  for (const NmpcInput& u : solver.inputs()) {
    EXPECT_LE(std::abs(u[0]), c.roll_max_rad + 1e-12);
    EXPECT_LE(std::abs(u[1]), c.pitch_max_rad + 1e-12);
    EXPECT_LE(std::abs(u[2]), c.yaw_rate_max_radps + 1e-12);
    EXPECT_GE(u[3], c.thrust_min_mps2 - 1e-12);
    EXPECT_LE(u[3], c.thrust_max_mps2 + 1e-12);
    at_bound += std::abs(u[0]) > c.roll_max_rad - 1e-9 || std::abs(u[1]) > c.pitch_max_rad - 1e-9;
  }
  EXPECT_GT(at_bound, 3);  // 6 m and 5 m away the tilt limits bind
  // Towards +x is a pitch forward (positive pitch tilts z_B to +x), towards −y a positive roll.
  EXPECT_GT(r.u0[1], 0.0);
  EXPECT_GT(r.u0[0], 0.0);
}

TEST(NmpcSolver, BadInputsAreRefusedAndNothingThrows) {
  const NmpcModel m;
  const NmpcConfig c;
  NmpcSolver solver(m, c);
  NmpcReference ref = hoverReference(c, m, Vec3(0, 0, 1), 0.0);
  NmpcState x0 = NmpcState::Zero();
  x0[0] = std::nan("");
  EXPECT_EQ(solver.step(x0, ref).status, NmpcSolver::Status::kInvalidInput);
  x0[0] = 0.0;
  NmpcReference nan_ref = ref;
  nan_ref.x[7][2] = std::numeric_limits<double>::infinity();
  const NmpcSolver::Result r = solver.step(x0, nan_ref);
  EXPECT_EQ(r.status, NmpcSolver::Status::kInvalidInput);
  EXPECT_EQ(r.reason, "the reference is not finite");
  NmpcReference short_ref = ref;
  short_ref.u.pop_back();
  EXPECT_NE(solver.step(x0, short_ref).reason.find("the horizon needs 21 and 20"), std::string::npos);
  EXPECT_EQ(solver.step(x0, ref).status, NmpcSolver::Status::kOk);
  NmpcConfig bad = c;
  bad.thrust_min_mps2 = 25.0;
  EXPECT_THROW(NmpcSolver(m, bad), InvalidArgument);
  NmpcModel bad_model = m;
  bad_model.tau_roll_s = 0.0;
  EXPECT_THROW(NmpcSolver(bad_model, c), InvalidArgument);
  EXPECT_NEAR(wrapAngle(3.5), 3.5 - 2 * 3.14159265358979323846, 1e-15);
  EXPECT_NEAR(wrapAngle(-3.5), -3.5 + 2 * 3.14159265358979323846, 1e-15);
}

// --- closed loop through the simulated flight controller's attitude loop ------------------------

namespace {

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

struct Flight {
  double rmse_m = 0.0, max_error_m = 0.0, final_error_m = 0.0;
  std::uint64_t failures = 0;
  Vec3 disturbance_W = Vec3::Zero();
};

/// Flies `traj` (then holds its end for `hold_s`) with the NMPC through the attitude loop at
/// 1 kHz on the simulated quadrotor `vehicle`; the controller believes the vehicle is `nominal`.
Flight flyNmpc(const MinSnapTrajectory& traj, const QuadrotorParams& nominal, const QuadrotorParams& vehicle,
               double hold_s, const Vec3& wind_W = Vec3::Zero()) {
  NmpcController ctrl(nominal);
  sim::AttitudeLoop loop(vehicle);
  sim::QuadrotorSimConfig qc;
  qc.wind_W = wind_W;
  sim::Quadrotor quad(vehicle, qc);
  sim::QuadrotorState s0;
  s0.p_W = traj.sample(0.0).p;
  s0.R_WB = bodyPose(Vec3::Zero(), traj.sample(0.0).yaw).linear();
  s0.rotor_speeds_radps.fill(vehicle.hoverRotorSpeedRadps());
  quad.reset(s0);
  auto at = [&](TimeNs t) { return flatOf(traj.sample(std::min(secondsBetween(0, t), traj.duration()))); };
  ctrl.setReferencePreview(at);
  const double dt = 1e-3;
  const int n = static_cast<int>(std::lround((traj.duration() + hold_s) / dt));
  Flight f;
  double sum2 = 0.0;
  int scored = 0;
  for (int k = 0; k < n; ++k) {
    const TimeNs t = nanoseconds(k * dt);
    const FlatReference r = at(t);
    const sim::QuadrotorState s = quad.state();
    const double e = (s.p_W - r.p_W).norm();
    if (k * dt <= traj.duration()) {
      sum2 += e * e;
      ++scored;
      f.max_error_m = std::max(f.max_error_m, e);
    }
    const MultirotorSetpoint sp = ctrl.update(r, s.multirotor(), t);
    EXPECT_EQ(sp.kind, MultirotorSetpoint::Kind::kAttitudeThrust);
    quad.commandRotorSpeeds(loop.update(sp, s.multirotor(), dt));
    if (!quad.step(dt)) break;
  }
  f.rmse_m = std::sqrt(sum2 / std::max(scored, 1));
  f.final_error_m = (quad.state().p_W - at(nanoseconds(traj.duration())).p_W).norm();
  f.failures = ctrl.failures();
  f.disturbance_W = ctrl.disturbanceEstimate();
  return f;
}

MinSnapTrajectory figureEight() {
  std::vector<Vec3> w;
  std::vector<double> yaw;
  for (int k = 0; k <= 16; ++k) {
    const double th = 2.0 * 3.14159265358979323846 * k / 16;
    w.push_back(Vec3(2.0 * std::sin(th), std::sin(th) * std::cos(th) * 2.0, 1.2));
    yaw.push_back(0.6 * std::sin(th));
  }
  return MinSnapTrajectory::plan(w, yaw, TrajectoryLimits{});  // 1.5 m/s, 2.5 m/s²
}

}  // namespace

TEST(NmpcClosedLoop, MinimumSnapFigureEightThroughTheAttitudeLoopWithinFiveCentimetres) {
  const MinSnapTrajectory traj = figureEight();
  const QuadrotorParams p;
  const Flight f = flyNmpc(traj, p, p, 2.0);
  std::printf("NMPC figure-eight: %.1f s at up to %.2f m/s and %.2f m/s²: RMSE %.4f m, max %.4f m, end %.4f m, %llu "
              "solver failures\n",
              traj.duration(), traj.maxSpeed(), traj.maxAcceleration(), f.rmse_m, f.max_error_m, f.final_error_m,
              static_cast<unsigned long long>(f.failures));
  EXPECT_GT(traj.maxSpeed(), 1.0);
  EXPECT_LT(f.rmse_m, 0.05);
  EXPECT_LT(f.final_error_m, 0.05);
  EXPECT_EQ(f.failures, 0u);
}

TEST(NmpcClosedLoop, AHeavierVehicleIsCompensatedByTheDisturbanceEstimate) {
  const MinSnapTrajectory traj = figureEight();
  const QuadrotorParams nominal;
  QuadrotorParams heavy = nominal;
  heavy.body_mass_kg += 0.5;  // 70 % heavier than the controller believes
  const Flight f = flyNmpc(traj, nominal, heavy, 3.0);
  std::printf("NMPC with +0.5 kg: RMSE %.4f m, end error %.4f m after 3 s of hold, d_z %.3f m/s²\n", f.rmse_m,
              f.final_error_m, f.disturbance_W.z());
  EXPECT_LT(f.final_error_m, 0.05);
  // At rest the thrust believed to give u·m_nominal gives (m_nominal / m) of it: d = g (1 − m / m_nominal).
  EXPECT_NEAR(f.disturbance_W.z(), 9.81 * (1.0 - heavy.massKg() / nominal.massKg()), 0.1);
  EXPECT_EQ(f.failures, 0u);
}

TEST(NmpcClosedLoop, ASteadyWindIsCompensatedByTheDisturbanceEstimate) {
  const MinSnapTrajectory traj = figureEight();
  const QuadrotorParams p;
  const Vec3 wind(2.0, -0.5, 0.0);  // 2.06 m/s
  const Flight f = flyNmpc(traj, p, p, 3.0, wind);
  const Flight calm = flyNmpc(traj, p, p, 3.0);
  std::printf("NMPC in a %.2f m/s wind: RMSE %.4f m (calm %.4f m), end error %.4f m after 3 s of hold, d = %.3f %.3f "
              "%.3f m/s²\n",
              wind.norm(), f.rmse_m, calm.rmse_m, f.final_error_m, f.disturbance_W.x(), f.disturbance_W.y(),
              f.disturbance_W.z());
  EXPECT_LT(f.final_error_m, 0.05);
  EXPECT_LT(f.rmse_m, 0.1);
  EXPECT_GT(f.disturbance_W.x(), 0.05);  // the wind pushes along +x: the estimate says so
  EXPECT_EQ(f.failures, 0u);
}

TEST(NmpcController, ASolverFailureFliesTheGeometricAttitudeAndIsCounted) {
  const QuadrotorParams p;
  NmpcControllerConfig c = NmpcControllerConfig::forVehicle(p);
  c.solver.max_qp_iterations = 1;  // a QP whose bounds bind cannot finish in one Riccati pass
  NmpcController ctrl(p, c);
  MultirotorState s;
  s.p_W = Vec3(0, 0, 1);
  const FlatReference far = FlatReference::hover(Vec3(8, -6, 2), 0.5);
  const MultirotorSetpoint sp = ctrl.update(far, s, 0);
  EXPECT_EQ(ctrl.failures(), 1u);
  EXPECT_EQ(ctrl.consecutiveFailures(), 1);
  EXPECT_EQ(ctrl.lastResult().status, NmpcSolver::Status::kQpFailed);
  const ControlOutput g = GeometricController(p).compute(far, s);
  EXPECT_EQ(sp.status, MultirotorSetpoint::Status::kOk);
  EXPECT_TRUE(sp.R_WB_des.isApprox(g.R_WB_des));
  EXPECT_DOUBLE_EQ(sp.thrust_N, g.thrust_N);
  // Between solves (100 Hz) the setpoint holds; at the next solve the count goes on.
  ctrl.update(far, s, nanoseconds(0.005));
  EXPECT_EQ(ctrl.failures(), 1u);
  ctrl.update(far, s, nanoseconds(0.010));
  EXPECT_EQ(ctrl.failures(), 2u);
  // Bad input gives a level hover, flagged, and never throws.
  MultirotorState bad = s;
  bad.v_W.x() = std::nan("");
  const MultirotorSetpoint h = ctrl.update(far, bad, nanoseconds(0.02));
  EXPECT_EQ(h.status, MultirotorSetpoint::Status::kInvalidState);
  EXPECT_NEAR(h.thrust_N, p.massKg() * 9.81, 1e-9);
}

// The identification flight through the simulated attitude loop gives the NMPC its model: the
// loop answers like a first-order lag of about 1 / k_attitude, and the NMPC flown with the
// identified model tracks the figure-eight within 5 cm.
TEST(NmpcClosedLoop, TheIdentifiedAttitudeLoopFliesTheFigureEight) {
  sim::SysidFlightConfig fc;
  fc.seed = 3;
  const AttitudeLog log = sim::flySysidPattern(fc);
  const AttitudeFit fit = identifyAttitudeLoop(log);
  std::printf("%s", fit.report.c_str());
  ASSERT_TRUE(fit.converged);
  EXPECT_GT(fit.roll.tau_s, 0.1);
  EXPECT_LT(fit.roll.tau_s, 0.3);
  EXPECT_NEAR(fit.roll.gain, 1.0, 0.1);
  EXPECT_NEAR(fit.pitch.tau_s, fit.roll.tau_s, 0.02);  // the vehicle is symmetric
  EXPECT_LT(fit.roll.rms_residual_rad, 0.01);
  const QuadrotorParams p;
  NmpcControllerConfig c = NmpcControllerConfig::forVehicle(p);
  c.model.tau_roll_s = fit.roll.tau_s;
  c.model.gain_roll = fit.roll.gain;
  c.model.tau_pitch_s = fit.pitch.tau_s;
  c.model.gain_pitch = fit.pitch.gain;
  NmpcController ctrl(p, c);
  const MinSnapTrajectory traj = figureEight();
  sim::AttitudeLoop loop(p);
  sim::Quadrotor quad(p);
  sim::QuadrotorState s0;
  s0.p_W = traj.sample(0.0).p;
  s0.rotor_speeds_radps.fill(p.hoverRotorSpeedRadps());
  quad.reset(s0);
  auto at = [&](TimeNs t) { return flatOf(traj.sample(std::min(secondsBetween(0, t), traj.duration()))); };
  ctrl.setReferencePreview(at);
  double sum2 = 0.0;
  const int n = static_cast<int>(traj.duration() / 1e-3);
  for (int k = 0; k < n; ++k) {
    const TimeNs t = nanoseconds(k * 1e-3);
    const sim::QuadrotorState s = quad.state();
    sum2 += (s.p_W - at(t).p_W).squaredNorm();
    quad.commandRotorSpeeds(loop.update(ctrl.update(at(t), s.multirotor(), t), s.multirotor(), 1e-3));
    ASSERT_TRUE(quad.step(1e-3));
  }
  const double rmse = std::sqrt(sum2 / n);
  std::printf("figure-eight with the identified model: RMSE %.4f m\n", rmse);
  EXPECT_LT(rmse, 0.05);
  EXPECT_EQ(ctrl.failures(), 0u);
}

TEST(NmpcController, SettingsFromTheRunConfigAreReadAndBadOnesNamed) {
  const QuadrotorParams p;
  const NmpcControllerConfig c =
      NmpcControllerConfig::fromParams(p, {{"tau_roll_s", "0.15"}, {"horizon", "25"}, {"q_position", "80"}});
  EXPECT_EQ(c.model.tau_roll_s, 0.15);
  EXPECT_EQ(c.solver.horizon, 25);
  EXPECT_EQ(c.solver.q_diag[1], 80.0);
  EXPECT_EQ(c.model.drag_per_s.x(), NmpcControllerConfig::forVehicle(p).model.drag_per_s.x());
  auto message = [&](const std::map<std::string, std::string>& m) {
    try {
      NmpcControllerConfig::fromParams(p, m);
    } catch (const InvalidArgument& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message({{"tau_rol_s", "0.1"}}).find("unknown setting 'tau_rol_s'; known: tau_roll_s"), std::string::npos);
  EXPECT_NE(message({{"gain_roll", "fast"}}).find("gain_roll = 'fast' is not a number"), std::string::npos);
  EXPECT_NE(message({{"horizon", "2.5"}}).find("must be a whole number"), std::string::npos);
  EXPECT_NE(message({{"tau_pitch_s", "0"}}).find("tau_pitch_s"), std::string::npos);
  EXPECT_EQ(createController("nmpc", p, {{"rate_hz", "50"}})->outputKind(), MultirotorSetpoint::Kind::kAttitudeThrust);
  EXPECT_THROW(createController("geometric", p, {{"rate_hz", "50"}}), InvalidArgument);
}
