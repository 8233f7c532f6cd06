// The inner loop a flight controller (PX4, ArduPilot) runs under an attitude + thrust setpoint
// (MAVLink SET_ATTITUDE_TARGET): attitude error → body-rate setpoint (proportional, limited
// rates), body-rate error → torque (PI on the rate, scaled by the inertia, gyroscopic term
// cancelled), mixer → rotor speeds. In SITL it turns the output of a controller whose inner
// loop is not ours (the NMPC) into the rotor speeds the simulated vehicle takes.
#pragma once

#include "voxplore/control/controller.hpp"
#include "voxplore/control/mixer.hpp"

namespace voxplore::sim {

struct AttitudeLoopConfig {
  /// Attitude gains, rad/s per rad (PX4's MC_ROLL_P, MC_PITCH_P, MC_YAW_P defaults). With a
  /// fast rate loop, roll and pitch answer a step as a first-order lag of 1 / k (0.15 s).
  Vec3 k_attitude_per_s = Vec3(6.5, 6.5, 2.8);
  /// Rate loop: angular acceleration per rate error (1/s) and its integral (1/s²).
  Vec3 k_rate_per_s = Vec3(40.0, 40.0, 12.0);
  Vec3 ki_rate_per_s2 = Vec3(20.0, 20.0, 5.0);
  /// Body-rate setpoint limits (PX4's MC_ROLLRATE_MAX etc.: 220°/s, 220°/s, 200°/s).
  Vec3 max_rate_radps = Vec3(3.84, 3.84, 3.49);
  double max_integral_radps = 1.0;  ///< clamp of each rate integrator, rad/s
  /// Throws InvalidArgument naming the field and its allowed range.
  void validate() const;
};

class AttitudeLoop {
 public:
  /// Throws InvalidArgument for bad parameters or configuration.
  explicit AttitudeLoop(const QuadrotorParams& params, const AttitudeLoopConfig& config = {});

  /// One tick of dt_s with a kAttitudeThrust setpoint: R_WB_des (its yaw is held), the
  /// feed-forward body rates omega_B_des (a yaw rate in yaw-rate mode) and the collective
  /// thrust. Never throws: a non-finite setpoint or state commands a level hover thrust.
  RotorSpeeds update(const MultirotorSetpoint& setpoint, const MultirotorState& state, double dt_s);
  void reset();
  /// The body-rate setpoint of the last update.
  const Vec3& rateSetpoint() const { return omega_sp_B_; }

 private:
  QuadrotorParams params_;
  AttitudeLoopConfig config_;
  Mixer mixer_;
  Mat3 J_;
  Vec3 integral_ = Vec3::Zero();
  Vec3 omega_sp_B_ = Vec3::Zero();
};

}  // namespace voxplore::sim
