// Box-constrained linear-quadratic optimal control: the QP of every real-time iteration of the
// NMPC (include/voxplore/control/nmpc.hpp), solved without condensing by a Riccati recursion
// inside a primal-dual active-set loop on the input bounds (docs/decisions.md, "NMPC QP").
//
//   min  Σ_{k<N} ½ x_kᵀ Q_k x_k + q_kᵀ x_k + ½ u_kᵀ R_k u_k + r_kᵀ u_k  +  ½ x_Nᵀ Q_N x_N + q_Nᵀ x_N
//   s.t. x_{k+1} = A_k x_k + B_k u_k + c_k,   x_0 given,   lb_k ≤ u_k ≤ ub_k.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

namespace voxplore {

struct BoxLqProblem {
  int nx = 0, nu = 0, horizon = 0;  ///< state and input sizes, stages N
  std::vector<Eigen::MatrixXd> A, B, Q, R;  ///< A, B, R: N each; Q: N + 1 (the last is Q_N)
  std::vector<Eigen::VectorXd> c, q, r;     ///< c, r: N each; q: N + 1
  std::vector<Eigen::VectorXd> lb, ub;      ///< N each; ±infinity for an unbounded component
  Eigen::VectorXd x0;
  /// Empty if the sizes agree, Q_k and Q_N are symmetric, R_k symmetric positive definite,
  /// every number finite (bounds may be infinite) and lb ≤ ub; else what is wrong.
  std::string check() const;
};

/// Active-set state of one input component.
enum class BoundState : signed char { kFree = 0, kLower = -1, kUpper = 1 };

struct BoxLqSolution {
  std::vector<Eigen::VectorXd> x;       ///< N + 1 states
  std::vector<Eigen::VectorXd> u;       ///< N inputs
  std::vector<Eigen::VectorXd> lambda;  ///< N + 1 costates: ∂cost/∂x_k along the dynamics
  /// N gradients of the Lagrangian in u_k without the bound multipliers (R u + r + Bᵀ λ_{k+1}):
  /// zero on free components, ≤ 0 at an upper bound, ≥ 0 at a lower bound at a KKT point.
  std::vector<Eigen::VectorXd> gradient_u;
  std::vector<std::vector<BoundState>> active;  ///< N × nu; pass back in as a warm start
  int iterations = 0;                   ///< active-set iterations (one Riccati solve each)
  bool converged = false;
  double kkt_residual = 0.0;            ///< max over stationarity, sign and bound violations
};

/// Solves `problem`. `solution->active`, if sized N × nu, is the starting active set (warm
/// start); otherwise every input starts free. Never throws; returns false (and says why in
/// `error`, if given) for a problem that fails check(), a singular reduced Hessian, or an active
/// set that has not settled within `max_iterations` (the solution then holds the last iterate).
bool solveBoxLq(const BoxLqProblem& problem, BoxLqSolution* solution, int max_iterations = 50,
                std::string* error = nullptr);

}  // namespace voxplore
