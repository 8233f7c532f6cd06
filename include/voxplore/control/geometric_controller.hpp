// Geometric tracking controller for a quadrotor on SE(3) with differential-flatness
// feed-forward (DESIGN §4.7).
//
// Cascade, evaluated once per control tick:
//  1. position PD + reference acceleration + gravity (+ rotor-drag compensation) → desired
//     thrust vector (Lee, Leok & McClamroch 2010, eq. 12; Faessler, Franchi & Scaramuzza 2018,
//     eq. 8 and §IV for the drag term);
//  2. thrust vector + reference yaw → desired attitude R_des (Lee 2010, eq. 14: b3d along the
//     thrust, b2d = b3d × b1c normalised, b1d = b2d × b3d);
//  3. reference jerk and yaw rate → feed-forward body rates (Faessler 2018, §IV-B: the
//     derivative of the thrust direction gives ω_x, ω_y; the heading constraint gives ω_z);
//  4. attitude error e_R (Lee 2010, eq. 10) → commanded body rates; body-rate P loop with
//     gyroscopic compensation → torques;
//  5. thrust + torques → rotor speeds through the Mixer.
//
// The controller has no clock and no thread: the caller passes the state and the reference
// sampled at the same instant. It never throws once constructed; invalid inputs give a level
// hover command flagged in ControlOutput::status.
#pragma once

#include "voxplore/control/controller.hpp"
#include "voxplore/control/flat_reference.hpp"
#include "voxplore/control/mixer.hpp"
#include "voxplore/control/quadrotor_params.hpp"

namespace voxplore {

struct GeometricControllerConfig {
  /// Position gain per axis of W (mass-normalised: m/s² per m). ω_n = 4 rad/s.
  Vec3 kp_position = Vec3(16.0, 16.0, 16.0);
  /// Velocity gain per axis of W (m/s² per m/s). ζ ≈ 0.9 in x, y; 1 in z.
  Vec3 kd_velocity = Vec3(7.2, 7.2, 8.0);
  /// Attitude gain per axis of B: commanded body rate per unit of Lee's e_R (≈ rad), 1/s.
  Vec3 k_attitude = Vec3(10.0, 10.0, 4.0);
  /// Body-rate gain per axis of B: angular acceleration per rate error, 1/s. Together with
  /// k_attitude it sets the attitude loop (ω_n² = k_att·k_rate, 2ζω_n = k_rate); kept below
  /// the motor bandwidth (1/τ_up = 80 rad/s, 1/τ_down = 40 rad/s).
  Vec3 k_rate = Vec3(40.0, 40.0, 12.0);
  /// Largest tilt of the commanded thrust from +z_W; the horizontal part is scaled down first
  /// so altitude is kept (a tilted vehicle that cannot hold altitude falls).
  double max_tilt_rad = 0.7;
  /// Smallest commanded thrust along z_W per unit mass, as a fraction of g: keeps the thrust
  /// direction defined when the reference asks for free fall or less.
  double min_vertical_thrust_fraction = 0.2;
  /// Cancel the rotor drag -m R D Rᵀ v (Faessler 2018, eq. 3 with D from the hover rotor
  /// speed, see GeometricController::rotorDragPerMass).
  bool compensate_rotor_drag = true;

  /// Throws InvalidArgument naming the field, its value and the allowed range.
  void validate() const;
};

struct ControlOutput {
  enum class Status { kOk, kInvalidState, kInvalidReference };
  Status status = Status::kOk;
  Vec3 thrust_vector_W_N = Vec3::Zero();  ///< desired force of the rotors in W (after the tilt limit)
  double thrust_N = 0.0;                  ///< collective thrust command along the current z_B
  Mat3 R_WB_des = Mat3::Identity();       ///< desired attitude
  Vec3 omega_B_ff = Vec3::Zero();         ///< flatness feed-forward body rates (in the desired frame)
  Vec3 omega_B_des = Vec3::Zero();        ///< commanded body rates (in the current frame): a rate setpoint
  Vec3 torque_B_Nm = Vec3::Zero();        ///< commanded body torques
  RotorSpeeds rotor_speeds_radps{};       ///< mixer output (clamped)
  bool tilt_limited = false;              ///< max_tilt_rad or the minimum vertical thrust was applied
  bool saturated = false;                 ///< the mixer clamped a rotor
};

class GeometricController : public MultirotorController {
 public:
  /// Validates both (throws InvalidArgument).
  explicit GeometricController(const QuadrotorParams& params, const GeometricControllerConfig& config = {});

  /// One control tick, with every intermediate of the cascade. Never throws.
  ControlOutput compute(const FlatReference& ref, const MultirotorState& state) const;

  // MultirotorController: rotor speeds from compute().
  std::string name() const override { return "geometric"; }
  MultirotorSetpoint::Kind outputKind() const override { return MultirotorSetpoint::Kind::kRotorSpeeds; }
  MultirotorSetpoint update(const FlatReference& reference, const MultirotorState& state, TimeNs t) override;

  const QuadrotorParams& params() const { return params_; }
  const GeometricControllerConfig& config() const { return config_; }
  const Mixer& mixer() const { return mixer_; }

  /// Rotor-drag matrix per unit mass in B, diag(d, d, 0) with d = 4 c_d ω_hover / m (1/s): the
  /// drag of the four rotors at hover speed (Faessler 2018, eq. 3 summed over the rotors).
  static Vec3 rotorDragPerMass(const QuadrotorParams& params);

 private:
  QuadrotorParams params_;
  GeometricControllerConfig config_;
  Mixer mixer_;
  Mat3 J_;
  Vec3 drag_per_mass_B_;
};

}  // namespace voxplore
