// Nonlinear model predictive control of a multirotor through its flight controller's attitude
// loop, as on the thesis' real flights (§4.3.1: mav_control_rw's NMPC, horizon 20 × 0.1 s,
// roll, pitch, yaw rate and thrust out). The model and the real-time iteration (RTI) SQP:
// multiple shooting with one RK4 step per interval (Jacobians by forward-mode automatic
// differentiation), Gauss–Newton Hessian, and the box-constrained LQ solver of box_lq.hpp.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "voxplore/control/box_lq.hpp"
#include "voxplore/core/pose.hpp"

namespace voxplore {

/// State: position p_W (m), velocity v_W (m/s), roll, pitch, yaw (rad; ZYX Euler angles of
/// R_WB = Rz(yaw) Ry(pitch) Rx(roll)). W is z-up.
using NmpcState = Eigen::Matrix<double, 9, 1>;
/// Input: roll and pitch references (rad), yaw rate (rad/s), thrust as an acceleration along
/// z_B (m/s², thrust / mass).
using NmpcInput = Eigen::Matrix<double, 4, 1>;

/// The attitude loop as a first-order response to the references (mav_control_rw's model):
/// roll' = (gain_roll · roll_ref − roll) / tau_roll, the same for pitch, yaw' = yaw rate;
/// v' = thrust · z_B − g e_z − drag ∘ v + d_W with d_W an estimated disturbance acceleration.
struct NmpcModel {
  double tau_roll_s = 0.2;
  double tau_pitch_s = 0.2;
  double gain_roll = 1.0;
  double gain_pitch = 1.0;
  Vec3 drag_per_s = Vec3(0.01, 0.01, 0.0);  ///< linear drag per axis of W, 1/s
  double gravity_mps2 = 9.81;
  /// Throws InvalidArgument naming the field and its allowed range.
  void validate() const;
  /// ẋ = f(x, u) with the disturbance acceleration d_W.
  NmpcState derivative(const NmpcState& x, const NmpcInput& u, const Vec3& d_W) const;
  /// One RK4 step of `dt_s`; with the Jacobians ∂/∂x (9 × 9) and ∂/∂u (9 × 4) if asked.
  NmpcState step(const NmpcState& x, const NmpcInput& u, const Vec3& d_W, double dt_s,
                 Eigen::Matrix<double, 9, 9>* A = nullptr, Eigen::Matrix<double, 9, 4>* B = nullptr) const;
};

struct NmpcConfig {
  int horizon = 20;       ///< shooting intervals (thesis: 20)
  double step_s = 0.1;    ///< interval length, s (thesis: 0.1 s)
  /// Stage weights on the state error (p, v, roll, pitch, yaw) and on the input's deviation
  /// from the reference input; the terminal weight is `terminal_factor` × the state weight.
  NmpcState q_diag = (NmpcState() << 60, 60, 60, 8, 8, 8, 1, 1, 10).finished();
  NmpcInput r_diag = (NmpcInput() << 30, 30, 2, 0.5).finished();
  double terminal_factor = 10.0;
  double roll_max_rad = 0.6;     ///< |roll_ref|, |pitch_ref| ≤ this
  double pitch_max_rad = 0.6;
  double yaw_rate_max_radps = 1.5;
  double thrust_min_mps2 = 2.0;
  double thrust_max_mps2 = 20.0;
  int max_qp_iterations = 30;    ///< active-set iterations per QP
  /// Throws InvalidArgument naming the field and its allowed range.
  void validate() const;
};

/// What the controller is asked to follow over the horizon: horizon + 1 states and horizon
/// inputs (the flat trajectory's states and its feed-forward attitude and thrust).
struct NmpcReference {
  std::vector<NmpcState> x;
  std::vector<NmpcInput> u;
};

class NmpcSolver {
 public:
  enum class Status { kOk, kInvalidInput, kQpFailed };
  struct Result {
    Status status = Status::kOk;
    NmpcInput u0 = NmpcInput::Zero();  ///< the input to apply now (valid for kOk)
    int qp_iterations = 0;
    double kkt_residual = 0.0;  ///< of the last QP
    double step_norm = 0.0;     ///< max |Δ| of the last SQP step
    std::string reason;         ///< why, if not kOk
  };

  /// Throws InvalidArgument for a bad model or configuration.
  NmpcSolver(const NmpcModel& model, const NmpcConfig& config);

  /// One real-time iteration from the measured state x0: linearise at the current guess, solve
  /// the QP, take the full step. Never throws: NaN states or references, a reference of the
  /// wrong length, or a QP that fails give a status other than kOk and leave the guess as it
  /// was. The first call (or after reset()) starts from the reference.
  Result step(const NmpcState& x0, const NmpcReference& reference, const Vec3& d_W = Vec3::Zero());
  /// Real-time iterations until the step is below `tolerance` (or `max_iterations`): the
  /// converged SQP solution, for tests and for a first solve.
  Result solve(const NmpcState& x0, const NmpcReference& reference, const Vec3& d_W = Vec3::Zero(),
               int max_iterations = 30, double tolerance = 1e-8);
  /// Warm start for the next control period: the guess moved one interval ahead.
  void shift();
  void reset();

  const std::vector<NmpcState>& states() const { return x_; }
  const std::vector<NmpcInput>& inputs() const { return u_; }
  const NmpcModel& model() const { return model_; }
  const NmpcConfig& config() const { return config_; }

 private:
  NmpcModel model_;
  NmpcConfig config_;
  std::vector<NmpcState> x_;
  std::vector<NmpcInput> u_;
  bool initialised_ = false;
  BoxLqProblem qp_;
  BoxLqSolution qp_solution_;
};

/// Wraps an angle to (−π, π].
double wrapAngle(double a_rad);

}  // namespace voxplore
