// The NMPC as a MultirotorController: the flat reference over the horizon (from the preview)
// turned into model states and inputs by differential flatness, a disturbance observer on the
// velocity for offset-free tracking, the RTI solver at `rate_hz`, and roll, pitch, yaw rate and
// thrust out as an attitude + thrust setpoint (yaw-rate mode: the attitude's yaw is the
// vehicle's). When the solver fails, that tick flies the geometric controller's attitude and
// thrust instead, and the failure is counted.
#pragma once

#include <cstdint>
#include <map>
#include <string>

#include "voxplore/control/controller.hpp"
#include "voxplore/control/geometric_controller.hpp"
#include "voxplore/control/nmpc.hpp"

namespace voxplore {

struct NmpcControllerConfig {
  NmpcModel model;     ///< the attitude loop's response (identified, thesis §4.3.1)
  NmpcConfig solver;
  double rate_hz = 100.0;  ///< solver rate (thesis: 100 Hz); between solves the setpoint holds
  /// Disturbance observer: v̂' = f_v + d̂ + L_v (v − v̂), d̂' = L_d (v − v̂).
  double observer_gain_v_per_s = 6.0;
  double observer_gain_d_per_s2 = 9.0;
  double max_disturbance_mps2 = 8.0;  ///< |d̂| per axis (a 0.5 kg error on the 0.72 kg default vehicle is 6.9)
  /// Throws InvalidArgument naming the field and its allowed range.
  void validate() const;
  /// The model's drag from the vehicle's rotor drag (GeometricController::rotorDragPerMass).
  static NmpcControllerConfig forVehicle(const QuadrotorParams& params);
  /// forVehicle() with the run config's `controller_params` applied (numbers as text; the
  /// keys are listed in the error for an unknown one). Throws InvalidArgument naming the key.
  static NmpcControllerConfig fromParams(const QuadrotorParams& params, const std::map<std::string, std::string>& settings);
};

class NmpcController : public MultirotorController {
 public:
  /// Throws InvalidArgument for bad parameters or configuration.
  NmpcController(const QuadrotorParams& params, const NmpcControllerConfig& config);
  explicit NmpcController(const QuadrotorParams& params);

  std::string name() const override { return "nmpc"; }
  MultirotorSetpoint::Kind outputKind() const override { return MultirotorSetpoint::Kind::kAttitudeThrust; }
  MultirotorSetpoint update(const FlatReference& reference, const MultirotorState& state, TimeNs t) override;
  void reset() override;
  void setReferencePreview(ReferencePreview preview) override { preview_ = std::move(preview); }
  std::uint64_t fallbacks() const override { return failures_; }
  int consecutiveFallbacks() const override { return consecutive_failures_; }

  /// Solver failures (each flown by the geometric fallback) since the last reset, and in a row.
  std::uint64_t failures() const { return failures_; }
  int consecutiveFailures() const { return consecutive_failures_; }
  const NmpcSolver::Result& lastResult() const { return last_result_; }
  const Vec3& disturbanceEstimate() const { return d_hat_W_; }
  /// Model state of a rigid-body state: p, v and the ZYX Euler angles of R_WB.
  static NmpcState modelState(const MultirotorState& state);
  /// Model state and input of a flat reference under the disturbance d_W: the thrust
  /// direction from a + g e_z + drag ∘ v − d_W, roll and pitch from it at the reference yaw.
  NmpcState referenceState(const FlatReference& r, const Vec3& d_W, NmpcInput* u) const;

 private:
  QuadrotorParams params_;
  NmpcControllerConfig config_;
  NmpcSolver solver_;
  GeometricController fallback_;
  ReferencePreview preview_;
  bool have_last_ = false;
  TimeNs last_solve_t_ = 0, last_shift_t_ = 0;
  MultirotorSetpoint last_;
  NmpcSolver::Result last_result_;
  double last_thrust_mps2_ = 0.0;
  Vec3 v_hat_W_ = Vec3::Zero(), d_hat_W_ = Vec3::Zero();
  std::uint64_t failures_ = 0;
  int consecutive_failures_ = 0;
};

}  // namespace voxplore
