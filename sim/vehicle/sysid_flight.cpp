#include "sim/vehicle/sysid_flight.hpp"

#include <algorithm>
#include <cmath>
#include <random>

#include "sim/vehicle/quadrotor.hpp"
#include "voxplore/control/nmpc_controller.hpp"
#include "voxplore/core/validation.hpp"

namespace voxplore::sim {

void SysidFlightConfig::validate() const {
  requireInRange("sysid_flight", "duration_s", duration_s, kMinLogSeconds, 3600.0, "s");
  requireInRange("sysid_flight", "log_rate_hz", log_rate_hz, 100.0, 1000.0, "Hz");
  requireInRangeOpenLow("sysid_flight", "max_tilt_rad", max_tilt_rad, 0.0, 0.6, "rad");
  requireInRangeOpenLow("sysid_flight", "hold_min_s", hold_min_s, 0.0, 10.0, "s");
  requireInRange("sysid_flight", "hold_max_s", hold_max_s, hold_min_s, 10.0, "s");
  requireInRange("sysid_flight", "attitude_noise_rad", attitude_noise_rad, 0.0, 0.1, "rad");
}

AttitudeLog flySysidPattern(const SysidFlightConfig& cfg, const QuadrotorParams& params, const AttitudeLoopConfig& loop_cfg) {
  cfg.validate();
  AttitudeLoop loop(params, loop_cfg);
  QuadrotorSimConfig qc;
  Quadrotor quad(params, qc);  // no scene: free space
  QuadrotorState s0;
  s0.p_W = Vec3(0, 0, 10);
  s0.rotor_speeds_radps.fill(params.hoverRotorSpeedRadps());
  quad.reset(s0);
  std::mt19937_64 rng(cfg.seed);
  std::uniform_real_distribution<double> amp(-cfg.max_tilt_rad, cfg.max_tilt_rad), hold(cfg.hold_min_s, cfg.hold_max_s);
  std::normal_distribution<double> noise(0.0, cfg.attitude_noise_rad);
  const double dt = 1e-3, g = 9.81, m = params.massKg();
  const int log_every = static_cast<int>(std::lround(1.0 / (cfg.log_rate_hz * dt)));
  const int n = static_cast<int>(std::lround(cfg.duration_s / dt));
  double roll_cmd = 0.0, pitch_cmd = 0.0, next_roll = 0.5, next_pitch = 0.5 + 0.5 * cfg.hold_min_s;
  AttitudeLog log;
  for (int k = 0; k <= n; ++k) {
    const double t = k * dt;
    if (t >= next_roll) {
      roll_cmd = amp(rng);
      next_roll = t + hold(rng);
    }
    if (t >= next_pitch) {
      pitch_cmd = amp(rng);
      next_pitch = t + hold(rng);
    }
    const QuadrotorState s = quad.state();
    const NmpcState euler = NmpcController::modelState(s.multirotor());  // ZYX angles, as the log holds
    const double roll = euler[6], pitch = euler[7], yaw = euler[8];
    // Height held by the thrust (a PD on z over the tilt), the rest left to the steps.
    const double a_z = g + 2.0 * (s0.p_W.z() - s.p_W.z()) - 2.5 * s.v_W.z();
    const double thrust_mps2 = a_z / std::max(std::cos(roll) * std::cos(pitch), 0.5);
    MultirotorSetpoint sp;
    sp.kind = MultirotorSetpoint::Kind::kAttitudeThrust;
    sp.R_WB_des = (Eigen::AngleAxisd(yaw, Vec3::UnitZ()) * Eigen::AngleAxisd(pitch_cmd, Vec3::UnitY()) *
                   Eigen::AngleAxisd(roll_cmd, Vec3::UnitX()))
                      .toRotationMatrix();
    sp.thrust_N = m * thrust_mps2;
    if (k % log_every == 0) {
      AttitudeLogSample ls;
      ls.t_s = t;
      ls.roll_cmd_rad = roll_cmd;
      ls.pitch_cmd_rad = pitch_cmd;
      ls.thrust_cmd_mps2 = thrust_mps2;
      ls.roll_rad = roll + noise(rng);
      ls.pitch_rad = pitch + noise(rng);
      log.samples.push_back(ls);
    }
    quad.commandRotorSpeeds(loop.update(sp, s.multirotor(), dt));
    quad.step(dt);
  }
  return log;
}

}  // namespace voxplore::sim
