#include "voxplore/control/mixer.hpp"

#include <algorithm>
#include <cmath>

namespace voxplore {

Mixer::Mixer(const QuadrotorParams& params) : params_(params) {
  params_.validate();
  max_speed_sq_ = params_.max_rotor_speed_radps * params_.max_rotor_speed_radps;
}

MixerResult Mixer::speedsFromWrench(const Wrench& w) const {
  MixerResult out;
  if (!std::isfinite(w.thrust_N) || !w.torque_B_Nm.allFinite()) {
    // The flight path never throws: command the rotors off and flag it (caller decides).
    out.saturated = true;
    out.rotor_saturated.fill(true);
    out.achieved = wrenchFromSpeeds(out.rotor_speeds_radps);
    return out;
  }
  const double l = params_.arm_length_m;
  const double km = params_.moment_constant_m;
  // Closed-form inverse of the allocation in mixer.hpp.
  const double t4 = 0.25 * w.thrust_N;
  const double rx = 0.5 * w.torque_B_Nm.x() / l;
  const double ry = 0.5 * w.torque_B_Nm.y() / l;
  const double yz = 0.25 * w.torque_B_Nm.z() / km;
  const double f[4] = {t4 - ry + yz, t4 + rx - yz, t4 + ry + yz, t4 - rx - yz};
  for (int i = 0; i < QuadrotorParams::kNumRotors; ++i) {
    const double sq = f[i] / params_.motor_constant;
    out.squared_unclamped[i] = sq;
    const double clamped = std::clamp(sq, 0.0, max_speed_sq_);
    // Zero thrust requested exactly is reachable, not a saturation.
    out.rotor_saturated[i] = (sq < 0.0 || sq > max_speed_sq_);
    out.saturated = out.saturated || out.rotor_saturated[i];
    out.rotor_speeds_radps[i] = std::sqrt(clamped);
  }
  out.achieved = wrenchFromSpeeds(out.rotor_speeds_radps);
  return out;
}

Wrench Mixer::wrenchFromSpeeds(const RotorSpeeds& s) const {
  double f[4];
  for (int i = 0; i < QuadrotorParams::kNumRotors; ++i) f[i] = params_.motor_constant * s[i] * s[i];
  const double l = params_.arm_length_m;
  Wrench w;
  w.thrust_N = f[0] + f[1] + f[2] + f[3];
  w.torque_B_Nm = Vec3(l * (f[1] - f[3]), l * (f[2] - f[0]), params_.moment_constant_m * (f[0] - f[1] + f[2] - f[3]));
  return w;
}

}  // namespace voxplore
