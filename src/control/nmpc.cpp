#include "voxplore/control/nmpc.hpp"

#include <algorithm>
#include <cmath>

#include <unsupported/Eigen/AutoDiff>

#include "voxplore/core/error.hpp"
#include "voxplore/core/validation.hpp"

namespace voxplore {

namespace {

constexpr double kPi = 3.14159265358979323846;

/// ẋ = f(x, u): templated on the scalar so that RK4 can run on dual numbers.
template <class T>
Eigen::Matrix<T, 9, 1> dynamics(const Eigen::Matrix<T, 9, 1>& x, const Eigen::Matrix<T, 4, 1>& u, const NmpcModel& m,
                                const Vec3& d_W) {
  using std::cos;
  using std::sin;
  const T cr = cos(x[6]), sr = sin(x[6]), cp = cos(x[7]), sp = sin(x[7]), cy = cos(x[8]), sy = sin(x[8]);
  // z_B = R_WB e_z with R_WB = Rz(yaw) Ry(pitch) Rx(roll).
  const T zx = cy * sp * cr + sy * sr, zy = sy * sp * cr - cy * sr, zz = cp * cr;
  Eigen::Matrix<T, 9, 1> xd;
  xd[0] = x[3];
  xd[1] = x[4];
  xd[2] = x[5];
  xd[3] = u[3] * zx - m.drag_per_s.x() * x[3] + d_W.x();
  xd[4] = u[3] * zy - m.drag_per_s.y() * x[4] + d_W.y();
  xd[5] = u[3] * zz - m.drag_per_s.z() * x[5] + d_W.z() - m.gravity_mps2;
  xd[6] = (m.gain_roll * u[0] - x[6]) / m.tau_roll_s;
  xd[7] = (m.gain_pitch * u[1] - x[7]) / m.tau_pitch_s;
  xd[8] = u[2];
  return xd;
}

template <class T>
Eigen::Matrix<T, 9, 1> rk4(const Eigen::Matrix<T, 9, 1>& x, const Eigen::Matrix<T, 4, 1>& u, const NmpcModel& m,
                           const Vec3& d_W, double h) {
  const Eigen::Matrix<T, 9, 1> k1 = dynamics<T>(x, u, m, d_W);
  const Eigen::Matrix<T, 9, 1> k2 = dynamics<T>((x + k1 * (0.5 * h)).eval(), u, m, d_W);
  const Eigen::Matrix<T, 9, 1> k3 = dynamics<T>((x + k2 * (0.5 * h)).eval(), u, m, d_W);
  const Eigen::Matrix<T, 9, 1> k4 = dynamics<T>((x + k3 * h).eval(), u, m, d_W);
  return x + (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (h / 6.0);
}

bool allFinite(const std::vector<NmpcState>& v) {
  return std::all_of(v.begin(), v.end(), [](const NmpcState& x) { return x.allFinite(); });
}
bool allFinite(const std::vector<NmpcInput>& v) {
  return std::all_of(v.begin(), v.end(), [](const NmpcInput& u) { return u.allFinite(); });
}

}  // namespace

double wrapAngle(double a) {
  if (!std::isfinite(a)) return a;
  a = std::fmod(a + kPi, 2.0 * kPi);
  if (a <= 0.0) a += 2.0 * kPi;
  return a - kPi;
}

void NmpcModel::validate() const {
  requireInRange("nmpc_model", "tau_roll_s", tau_roll_s, 1e-3, 10.0, "s");
  requireInRange("nmpc_model", "tau_pitch_s", tau_pitch_s, 1e-3, 10.0, "s");
  requireInRange("nmpc_model", "gain_roll", gain_roll, 0.1, 10.0, "");
  requireInRange("nmpc_model", "gain_pitch", gain_pitch, 0.1, 10.0, "");
  for (int a = 0; a < 3; ++a)
    requireInRange("nmpc_model", std::string("drag_per_s.") + "xyz"[a], drag_per_s[a], 0.0, 10.0, "1/s");
  requireInRange("nmpc_model", "gravity_mps2", gravity_mps2, 0.1, 100.0, "m/s²");
}

NmpcState NmpcModel::derivative(const NmpcState& x, const NmpcInput& u, const Vec3& d_W) const {
  return dynamics<double>(x, u, *this, d_W);
}

NmpcState NmpcModel::step(const NmpcState& x, const NmpcInput& u, const Vec3& d_W, double dt_s,
                          Eigen::Matrix<double, 9, 9>* A, Eigen::Matrix<double, 9, 4>* B) const {
  if (A == nullptr && B == nullptr) return rk4<double>(x, u, *this, d_W, dt_s);
  // Forward-mode automatic differentiation: 13 directions, one per state and input.
  using Dual = Eigen::AutoDiffScalar<Eigen::Matrix<double, 13, 1>>;
  Eigen::Matrix<Dual, 9, 1> xd;
  Eigen::Matrix<Dual, 4, 1> ud;
  for (int i = 0; i < 9; ++i) xd[i] = Dual(x[i], 13, i);
  for (int j = 0; j < 4; ++j) ud[j] = Dual(u[j], 13, 9 + j);
  const Eigen::Matrix<Dual, 9, 1> y = rk4<Dual>(xd, ud, *this, d_W, dt_s);
  NmpcState out;
  for (int i = 0; i < 9; ++i) {
    out[i] = y[i].value();
    if (A) A->row(i) = y[i].derivatives().head<9>().transpose();
    if (B) B->row(i) = y[i].derivatives().tail<4>().transpose();
  }
  return out;
}

void NmpcConfig::validate() const {
  requireInRange("nmpc", "horizon", horizon, 1, 200, "intervals");
  requireInRange("nmpc", "step_s", step_s, 1e-3, 1.0, "s");
  for (int i = 0; i < 9; ++i) requireInRange("nmpc", "q_diag[" + std::to_string(i) + "]", q_diag[i], 0.0, 1e8, "");
  for (int i = 0; i < 4; ++i) requireInRange("nmpc", "r_diag[" + std::to_string(i) + "]", r_diag[i], 1e-6, 1e8, "");
  requireInRange("nmpc", "terminal_factor", terminal_factor, 0.0, 1e4, "");
  requireInRange("nmpc", "roll_max_rad", roll_max_rad, 0.01, 1.5, "rad");
  requireInRange("nmpc", "pitch_max_rad", pitch_max_rad, 0.01, 1.5, "rad");
  requireInRange("nmpc", "yaw_rate_max_radps", yaw_rate_max_radps, 0.01, 20.0, "rad/s");
  requireInRange("nmpc", "thrust_min_mps2", thrust_min_mps2, 0.0, 100.0, "m/s²");
  requireInRange("nmpc", "thrust_max_mps2", thrust_max_mps2, 1.0, 200.0, "m/s²");
  if (!(thrust_min_mps2 < thrust_max_mps2))
    throw InvalidArgument("nmpc: thrust_min_mps2 = " + std::to_string(thrust_min_mps2) +
                          " must be below thrust_max_mps2 = " + std::to_string(thrust_max_mps2));
  requireInRange("nmpc", "max_qp_iterations", max_qp_iterations, 1, 1000, "");
}

NmpcSolver::NmpcSolver(const NmpcModel& model, const NmpcConfig& config) : model_(model), config_(config) {
  model_.validate();
  config_.validate();
  const int N = config_.horizon;
  const auto uN = static_cast<std::size_t>(N);
  qp_.nx = 9;
  qp_.nu = 4;
  qp_.horizon = N;
  qp_.A.assign(uN, Eigen::MatrixXd::Zero(9, 9));
  qp_.B.assign(uN, Eigen::MatrixXd::Zero(9, 4));
  qp_.c.assign(uN, Eigen::VectorXd::Zero(9));
  qp_.r.assign(uN, Eigen::VectorXd::Zero(4));
  qp_.lb.assign(uN, Eigen::VectorXd::Zero(4));
  qp_.ub.assign(uN, Eigen::VectorXd::Zero(4));
  const Eigen::MatrixXd Q = config_.q_diag.asDiagonal();
  qp_.Q.assign(uN + 1, Q);
  qp_.Q[uN] = config_.terminal_factor * Q;
  qp_.q.assign(uN + 1, Eigen::VectorXd::Zero(9));
  qp_.R.assign(uN, Eigen::MatrixXd(config_.r_diag.asDiagonal()));
  qp_.x0 = Eigen::VectorXd::Zero(9);
}

void NmpcSolver::reset() {
  initialised_ = false;
  x_.clear();
  u_.clear();
  qp_solution_ = BoxLqSolution{};
}

void NmpcSolver::shift() {
  if (!initialised_) return;
  const std::size_t N = u_.size();
  for (std::size_t k = 0; k + 1 < N; ++k) {
    x_[k] = x_[k + 1];
    u_[k] = u_[k + 1];
  }
  x_[N - 1] = x_[N];
  x_[N] = model_.step(x_[N], u_[N - 1], Vec3::Zero(), config_.step_s);
  if (qp_solution_.active.size() == N) {
    std::rotate(qp_solution_.active.begin(), qp_solution_.active.begin() + 1, qp_solution_.active.end());
    if (N >= 2) qp_solution_.active[N - 1] = qp_solution_.active[N - 2];
  }
}

NmpcSolver::Result NmpcSolver::step(const NmpcState& x0, const NmpcReference& ref, const Vec3& d_W) {
  Result res;
  const int N = config_.horizon;
  const auto uN = static_cast<std::size_t>(N);
  if (!x0.allFinite() || !d_W.allFinite()) {
    res.status = Status::kInvalidInput;
    res.reason = "the state or the disturbance estimate is not finite";
    return res;
  }
  if (ref.x.size() != uN + 1 || ref.u.size() != uN) {
    res.status = Status::kInvalidInput;
    res.reason = "the reference has " + std::to_string(ref.x.size()) + " states and " + std::to_string(ref.u.size()) +
                 " inputs; the horizon needs " + std::to_string(N + 1) + " and " + std::to_string(N);
    return res;
  }
  if (!allFinite(ref.x) || !allFinite(ref.u)) {
    res.status = Status::kInvalidInput;
    res.reason = "the reference is not finite";
    return res;
  }
  const NmpcInput lo(-config_.roll_max_rad, -config_.pitch_max_rad, -config_.yaw_rate_max_radps,
                     config_.thrust_min_mps2);
  const NmpcInput hi(config_.roll_max_rad, config_.pitch_max_rad, config_.yaw_rate_max_radps, config_.thrust_max_mps2);
  if (!initialised_) {
    x_ = ref.x;
    x_[0] = x0;
    u_.resize(uN);
    for (std::size_t k = 0; k < uN; ++k) u_[k] = ref.u[k].cwiseMax(lo).cwiseMin(hi);
    qp_solution_ = BoxLqSolution{};
    initialised_ = true;
  }
  // The QP in the deviations (δx, δu) from the guess: dynamics linearised at the guess, with
  // the shooting gaps as the affine terms; Gauss–Newton cost.
  Eigen::Matrix<double, 9, 9> A;
  Eigen::Matrix<double, 9, 4> B;
  auto stateError = [&](const NmpcState& x, const NmpcState& xr) {
    NmpcState e = x - xr;
    e[8] = wrapAngle(e[8]);
    return e;
  };
  for (std::size_t k = 0; k < uN; ++k) {
    const NmpcState next = model_.step(x_[k], u_[k], d_W, config_.step_s, &A, &B);
    qp_.A[k] = A;
    qp_.B[k] = B;
    qp_.c[k] = next - x_[k + 1];
    qp_.q[k] = config_.q_diag.cwiseProduct(stateError(x_[k], ref.x[k]));
    qp_.r[k] = config_.r_diag.cwiseProduct(u_[k] - ref.u[k]);
    qp_.lb[k] = lo - u_[k];
    qp_.ub[k] = hi - u_[k];
  }
  qp_.q[uN] = config_.terminal_factor * config_.q_diag.cwiseProduct(stateError(x_[uN], ref.x[uN]));
  qp_.x0 = stateError(x0, x_[0]);
  if (!qp_.x0.allFinite() || !std::all_of(qp_.c.begin(), qp_.c.end(), [](const Eigen::VectorXd& c) { return c.allFinite(); })) {
    res.status = Status::kQpFailed;
    res.reason = "the linearised model is not finite at the current guess";
    reset();
    return res;
  }
  std::string why;
  BoxLqSolution sol = qp_solution_;
  const bool ok = solveBoxLq(qp_, &sol, config_.max_qp_iterations, &why);
  res.qp_iterations = sol.iterations;
  res.kkt_residual = sol.kkt_residual;
  if (!ok) {
    res.status = Status::kQpFailed;
    res.reason = why;
    return res;
  }
  qp_solution_ = std::move(sol);
  double step = 0.0;
  for (std::size_t k = 0; k <= uN; ++k) {
    x_[k] += qp_solution_.x[k];
    step = std::max(step, qp_solution_.x[k].cwiseAbs().maxCoeff());
    if (k < uN) {
      u_[k] = (u_[k] + qp_solution_.u[k]).cwiseMax(lo).cwiseMin(hi);  // the clamp only trims rounding
      step = std::max(step, qp_solution_.u[k].cwiseAbs().maxCoeff());
    }
  }
  res.step_norm = step;
  res.u0 = u_[0];
  return res;
}

NmpcSolver::Result NmpcSolver::solve(const NmpcState& x0, const NmpcReference& ref, const Vec3& d_W, int max_iterations,
                                     double tolerance) {
  Result r;
  for (int i = 0; i < std::max(1, max_iterations); ++i) {
    r = step(x0, ref, d_W);
    if (r.status != Status::kOk || r.step_norm < tolerance) break;
  }
  return r;
}

}  // namespace voxplore
