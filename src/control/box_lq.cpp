#include "voxplore/control/box_lq.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/Cholesky>

namespace voxplore {

namespace {

bool finite(const Eigen::MatrixXd& m) { return m.allFinite(); }

bool symmetric(const Eigen::MatrixXd& m) {
  return (m - m.transpose()).cwiseAbs().maxCoeff() <= 1e-9 * (1.0 + m.cwiseAbs().maxCoeff());
}

std::string sizeError(const char* what, std::size_t got, int want) {
  return std::string(what) + " has " + std::to_string(got) + " entries; the horizon needs " + std::to_string(want);
}

}  // namespace

std::string BoxLqProblem::check() const {
  if (nx < 1 || nu < 1 || horizon < 1)
    return "sizes nx = " + std::to_string(nx) + ", nu = " + std::to_string(nu) + ", horizon = " +
           std::to_string(horizon) + " must all be at least 1";
  const auto N = static_cast<std::size_t>(horizon);
  if (A.size() != N) return sizeError("A", A.size(), horizon);
  if (B.size() != N) return sizeError("B", B.size(), horizon);
  if (R.size() != N) return sizeError("R", R.size(), horizon);
  if (c.size() != N) return sizeError("c", c.size(), horizon);
  if (r.size() != N) return sizeError("r", r.size(), horizon);
  if (lb.size() != N) return sizeError("lb", lb.size(), horizon);
  if (ub.size() != N) return sizeError("ub", ub.size(), horizon);
  if (Q.size() != N + 1) return sizeError("Q", Q.size(), horizon + 1);
  if (q.size() != N + 1) return sizeError("q", q.size(), horizon + 1);
  if (x0.size() != nx || !x0.allFinite()) return "x0 must hold " + std::to_string(nx) + " finite numbers";
  for (std::size_t k = 0; k <= N; ++k) {
    const std::string at = " at stage " + std::to_string(k);
    if (Q[k].rows() != nx || Q[k].cols() != nx || !finite(Q[k]) || !symmetric(Q[k]))
      return "Q" + at + " must be a finite symmetric " + std::to_string(nx) + " x " + std::to_string(nx) + " matrix";
    if (q[k].size() != nx || !q[k].allFinite()) return "q" + at + " must hold " + std::to_string(nx) + " finite numbers";
    if (k == N) break;
    if (A[k].rows() != nx || A[k].cols() != nx || !finite(A[k])) return "A" + at + " must be a finite nx x nx matrix";
    if (B[k].rows() != nx || B[k].cols() != nu || !finite(B[k])) return "B" + at + " must be a finite nx x nu matrix";
    if (c[k].size() != nx || !c[k].allFinite()) return "c" + at + " must hold nx finite numbers";
    if (r[k].size() != nu || !r[k].allFinite()) return "r" + at + " must hold nu finite numbers";
    if (R[k].rows() != nu || R[k].cols() != nu || !finite(R[k]) || !symmetric(R[k]) ||
        Eigen::LLT<Eigen::MatrixXd>(R[k]).info() != Eigen::Success)
      return "R" + at + " must be a finite symmetric positive definite nu x nu matrix";
    if (lb[k].size() != nu || ub[k].size() != nu) return "lb and ub" + at + " must hold nu numbers";
    for (int i = 0; i < nu; ++i)
      if (std::isnan(lb[k][i]) || std::isnan(ub[k][i]) || !(lb[k][i] <= ub[k][i]) || lb[k][i] == HUGE_VAL ||
          ub[k][i] == -HUGE_VAL)
        return "bounds" + at + ", input " + std::to_string(i) + ": [" + std::to_string(lb[k][i]) + ", " +
               std::to_string(ub[k][i]) + "] is not an interval";
  }
  return {};
}

namespace {

/// The inputs minimising the cost with the components marked in `fixed` held at the values in
/// `u_fixed` (Riccati recursion over the free components), written to `u`; false if a reduced
/// Hessian is not positive definite (its stage in `bad_stage`).
bool riccatiWithFixed(const BoxLqProblem& P, const std::vector<std::vector<bool>>& fixed,
                      const std::vector<Eigen::VectorXd>& u_fixed, std::vector<Eigen::VectorXd>* u, int* bad_stage) {
  const int N = P.horizon, nx = P.nx, nu = P.nu;
  const auto uN = static_cast<std::size_t>(N);
  std::vector<Eigen::MatrixXd> K(uN);
  std::vector<Eigen::VectorXd> kff(uN), u_hold(uN);
  std::vector<std::vector<int>> free_of(uN);
  Eigen::MatrixXd Pm = P.Q[uN];
  Eigen::VectorXd pv = P.q[uN];
  for (int k = N - 1; k >= 0; --k) {
    const auto uk = static_cast<std::size_t>(k);
    std::vector<int>& F = free_of[uk];
    u_hold[uk] = Eigen::VectorXd::Zero(nu);
    for (int i = 0; i < nu; ++i) {
      if (fixed[uk][static_cast<std::size_t>(i)]) u_hold[uk][i] = u_fixed[uk][i];
      else F.push_back(i);
    }
    const int nf = static_cast<int>(F.size());
    const Eigen::VectorXd Pc_p = Pm * (P.c[uk] + P.B[uk] * u_hold[uk]) + pv;
    const Eigen::MatrixXd PA = Pm * P.A[uk];
    Eigen::MatrixXd Pnew = P.Q[uk] + P.A[uk].transpose() * PA;
    Eigen::VectorXd pnew = P.q[uk] + P.A[uk].transpose() * Pc_p;
    if (nf > 0) {
      Eigen::MatrixXd BF(nx, nf), RFF(nf, nf);
      Eigen::VectorXd rF(nf);
      const Eigen::VectorXd Ru = P.R[uk] * u_hold[uk];
      for (int a = 0; a < nf; ++a) {
        const int fa = F[static_cast<std::size_t>(a)];
        BF.col(a) = P.B[uk].col(fa);
        rF[a] = P.r[uk][fa] + Ru[fa];
        for (int b = 0; b < nf; ++b) RFF(a, b) = P.R[uk](fa, F[static_cast<std::size_t>(b)]);
      }
      const Eigen::MatrixXd PBF = Pm * BF;
      const Eigen::LLT<Eigen::MatrixXd> llt(RFF + BF.transpose() * PBF);
      if (llt.info() != Eigen::Success) {
        *bad_stage = k;
        return false;
      }
      const Eigen::MatrixXd G = PBF.transpose() * P.A[uk];
      K[uk] = -llt.solve(G);
      kff[uk] = -llt.solve(rF + BF.transpose() * Pc_p);
      Pnew.noalias() += G.transpose() * K[uk];
      pnew.noalias() += G.transpose() * kff[uk];
    }
    Pm = 0.5 * (Pnew + Pnew.transpose());
    pv = pnew;
  }
  Eigen::VectorXd x = P.x0;
  u->resize(uN);
  for (std::size_t k = 0; k < uN; ++k) {
    Eigen::VectorXd& uk = (*u)[k];
    uk = u_hold[k];
    if (!free_of[k].empty()) {
      const Eigen::VectorXd uF = K[k] * x + kff[k];
      for (std::size_t a = 0; a < free_of[k].size(); ++a) uk[free_of[k][a]] = uF[static_cast<Eigen::Index>(a)];
    }
    x = P.A[k] * x + P.B[k] * uk + P.c[k];
  }
  return true;
}

/// States, costates and input gradients of the inputs `u`; returns the cost.
double evaluate(const BoxLqProblem& P, BoxLqSolution* S) {
  const auto uN = static_cast<std::size_t>(P.horizon);
  S->x[0] = P.x0;
  double J = 0.0;
  for (std::size_t k = 0; k < uN; ++k) {
    J += 0.5 * S->x[k].dot(P.Q[k] * S->x[k]) + P.q[k].dot(S->x[k]) + 0.5 * S->u[k].dot(P.R[k] * S->u[k]) +
         P.r[k].dot(S->u[k]);
    S->x[k + 1] = P.A[k] * S->x[k] + P.B[k] * S->u[k] + P.c[k];
  }
  J += 0.5 * S->x[uN].dot(P.Q[uN] * S->x[uN]) + P.q[uN].dot(S->x[uN]);
  S->lambda[uN] = P.Q[uN] * S->x[uN] + P.q[uN];
  for (std::size_t k = uN; k-- > 0;) {
    S->gradient_u[k] = P.R[k] * S->u[k] + P.r[k] + P.B[k].transpose() * S->lambda[k + 1];
    S->lambda[k] = P.Q[k] * S->x[k] + P.q[k] + P.A[k].transpose() * S->lambda[k + 1];
  }
  return J;
}

double cost(const BoxLqProblem& P, const std::vector<Eigen::VectorXd>& u) {
  const auto uN = static_cast<std::size_t>(P.horizon);
  Eigen::VectorXd x = P.x0;
  double J = 0.0;
  for (std::size_t k = 0; k < uN; ++k) {
    J += 0.5 * x.dot(P.Q[k] * x) + P.q[k].dot(x) + 0.5 * u[k].dot(P.R[k] * u[k]) + P.r[k].dot(u[k]);
    x = P.A[k] * x + P.B[k] * u[k] + P.c[k];
  }
  return J + 0.5 * x.dot(P.Q[uN] * x) + P.q[uN].dot(x);
}

}  // namespace

bool solveBoxLq(const BoxLqProblem& P, BoxLqSolution* S, int max_iterations, std::string* error) {
  auto fail = [&](const std::string& why) {
    if (error) *error = why;
    return false;
  };
  if (S == nullptr) return fail("no solution to write to");
  S->converged = false;
  S->iterations = 0;
  const std::string bad = P.check();
  if (!bad.empty()) return fail("LQ problem: " + bad);
  if (max_iterations < 1) return fail("LQ problem: max_iterations must be at least 1");
  const int N = P.horizon, nx = P.nx, nu = P.nu;
  const auto uN = static_cast<std::size_t>(N);
  const auto unu = static_cast<std::size_t>(nu);
  bool warm = S->active.size() == uN;
  for (std::size_t k = 0; warm && k < uN; ++k) warm = S->active[k].size() == unu;
  if (!warm) S->active.assign(uN, std::vector<BoundState>(unu, BoundState::kFree));
  S->x.assign(uN + 1, Eigen::VectorXd::Zero(nx));
  S->lambda.assign(uN + 1, Eigen::VectorXd::Zero(nx));
  S->gradient_u.assign(uN, Eigen::VectorXd::Zero(nu));
  auto project = [&](std::vector<Eigen::VectorXd>* u) {
    for (std::size_t k = 0; k < uN; ++k) (*u)[k] = (*u)[k].cwiseMax(P.lb[k]).cwiseMin(P.ub[k]);
  };
  // Projected Newton (Bertsekas 1982) on the inputs: the Newton step of the components that
  // are not binding is one Riccati pass with the binding ones held; an Armijo search along the
  // projected arc keeps every iterate feasible and makes each iteration decrease the cost.
  std::vector<std::vector<bool>> fixed(uN, std::vector<bool>(unu, false));
  std::vector<Eigen::VectorXd> u_bound(uN, Eigen::VectorXd::Zero(nu)), u_newton, u_try;
  for (std::size_t k = 0; k < uN; ++k)  // the start: the warm active set held at its bounds
    for (std::size_t i = 0; i < unu; ++i) {
      const BoundState a = S->active[k][i];
      const double b = a == BoundState::kUpper ? P.ub[k][static_cast<Eigen::Index>(i)] : P.lb[k][static_cast<Eigen::Index>(i)];
      fixed[k][i] = a != BoundState::kFree && std::isfinite(b);
      u_bound[k][static_cast<Eigen::Index>(i)] = fixed[k][i] ? b : 0.0;
    }
  int bad_stage = -1;
  if (!riccatiWithFixed(P, fixed, u_bound, &S->u, &bad_stage))
    return fail("LQ problem: the reduced Hessian at stage " + std::to_string(bad_stage) + " is not positive definite");
  S->iterations = 1;
  project(&S->u);
  constexpr double kTolerance = 1e-10;  // on the KKT residual, in the units of the gradient
  for (;;) {
    const double J = evaluate(P, S);
    // Binding: at (within eps of) a bound with the gradient pushing out of the box.
    double residual = 0.0, g_max = 0.0;
    for (std::size_t k = 0; k < uN; ++k) g_max = std::max(g_max, S->gradient_u[k].cwiseAbs().maxCoeff());
    const double eps = 1e-9 * (1.0 + g_max);
    for (std::size_t k = 0; k < uN; ++k)
      for (std::size_t i = 0; i < unu; ++i) {
        const auto ii = static_cast<Eigen::Index>(i);
        const double u = S->u[k][ii], g = S->gradient_u[k][ii], lo = P.lb[k][ii], hi = P.ub[k][ii];
        const double width = std::min(eps, 0.5 * (hi - lo));
        BoundState& a = S->active[k][i];
        a = BoundState::kFree;
        if (u <= lo + width && g > 0.0) a = BoundState::kLower;
        else if (u >= hi - width && g < 0.0) a = BoundState::kUpper;
        fixed[k][i] = a != BoundState::kFree;
        u_bound[k][ii] = a == BoundState::kUpper ? hi : lo;
        // KKT residual: stationarity off the bounds, the projected gradient on them.
        if (a == BoundState::kFree) residual = std::max(residual, std::abs(u - std::clamp(u - g, lo, hi)));
        else residual = std::max(residual, std::abs(u - (a == BoundState::kUpper ? hi : lo)));
      }
    S->kkt_residual = residual;
    if (residual <= kTolerance * (1.0 + g_max)) {
      S->converged = true;
      return true;
    }
    if (S->iterations >= max_iterations)
      return fail("LQ problem: the projected Newton iteration did not converge within " + std::to_string(max_iterations) +
                  " Riccati passes (KKT residual " + std::to_string(residual) + ")");
    if (!riccatiWithFixed(P, fixed, u_bound, &u_newton, &bad_stage))
      return fail("LQ problem: the reduced Hessian at stage " + std::to_string(bad_stage) + " is not positive definite");
    ++S->iterations;
    // Armijo along the projected arc u(α) = P[u + α (u_newton − u)].
    double alpha = 1.0;
    bool accepted = false;
    for (int h = 0; h < 40 && !accepted; ++h, alpha *= 0.5) {
      u_try.resize(uN);
      double decrease = 0.0;  // gᵀ (u(α) − u), ≤ 0
      for (std::size_t k = 0; k < uN; ++k) {
        u_try[k] = (S->u[k] + alpha * (u_newton[k] - S->u[k])).cwiseMax(P.lb[k]).cwiseMin(P.ub[k]);
        decrease += S->gradient_u[k].dot(u_try[k] - S->u[k]);
      }
      if (cost(P, u_try) <= J + 1e-4 * std::min(decrease, 0.0) + 1e-14 * (1.0 + std::abs(J))) accepted = true;
    }
    if (!accepted) return fail("LQ problem: no decrease along the projected Newton direction");
    S->u = u_try;
  }
}

}  // namespace voxplore
