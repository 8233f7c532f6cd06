#include "sim/vehicle/attitude_loop.hpp"

#include <algorithm>
#include <cmath>

#include "voxplore/core/validation.hpp"

namespace voxplore::sim {

void AttitudeLoopConfig::validate() const {
  for (int a = 0; a < 3; ++a) {
    const std::string axis(1, "xyz"[a]);
    requireInRangeOpenLow("attitude_loop", "k_attitude_per_s." + axis, k_attitude_per_s[a], 0.0, 100.0, "1/s");
    requireInRangeOpenLow("attitude_loop", "k_rate_per_s." + axis, k_rate_per_s[a], 0.0, 1000.0, "1/s");
    requireInRange("attitude_loop", "ki_rate_per_s2." + axis, ki_rate_per_s2[a], 0.0, 10000.0, "1/s²");
    requireInRangeOpenLow("attitude_loop", "max_rate_radps." + axis, max_rate_radps[a], 0.0, 50.0, "rad/s");
  }
  requireInRange("attitude_loop", "max_integral_radps", max_integral_radps, 0.0, 50.0, "rad/s");
}

AttitudeLoop::AttitudeLoop(const QuadrotorParams& params, const AttitudeLoopConfig& config)
    : params_(params), config_(config), mixer_(params), J_(params.inertiaKgm2()) {
  config_.validate();
}

void AttitudeLoop::reset() {
  integral_.setZero();
  omega_sp_B_.setZero();
}

RotorSpeeds AttitudeLoop::update(const MultirotorSetpoint& sp, const MultirotorState& s, double dt_s) {
  const double hover_N = params_.massKg() * 9.81;
  const bool ok = sp.R_WB_des.allFinite() && sp.omega_B_des.allFinite() && std::isfinite(sp.thrust_N) &&
                  s.R_WB.allFinite() && s.omega_B.allFinite() && std::isfinite(dt_s) && dt_s > 0.0;
  if (!ok) {
    reset();
    return mixer_.speedsFromWrench(Wrench{hover_N, Vec3::Zero()}).rotor_speeds_radps;
  }
  // e_R = ½ vee(R_desᵀ R − Rᵀ R_des) (Lee et al. 2010): the rotation from the setpoint to now.
  const Mat3 E = sp.R_WB_des.transpose() * s.R_WB - s.R_WB.transpose() * sp.R_WB_des;
  const Vec3 e_R(0.5 * E(2, 1), 0.5 * E(0, 2), 0.5 * E(1, 0));
  const Vec3 ff_B = s.R_WB.transpose() * sp.R_WB_des * sp.omega_B_des;
  omega_sp_B_ = (-config_.k_attitude_per_s.cwiseProduct(e_R) + ff_B)
                    .cwiseMax(-config_.max_rate_radps)
                    .cwiseMin(config_.max_rate_radps);
  const Vec3 e_w = omega_sp_B_ - s.omega_B;
  integral_ = (integral_ + config_.ki_rate_per_s2.cwiseProduct(e_w) * dt_s)
                  .cwiseMax(Vec3::Constant(-config_.max_integral_radps))
                  .cwiseMin(Vec3::Constant(config_.max_integral_radps));
  const Vec3 alpha = config_.k_rate_per_s.cwiseProduct(e_w) + integral_;
  Wrench w;
  w.thrust_N = std::max(sp.thrust_N, 0.0);
  w.torque_B_Nm = J_ * alpha + s.omega_B.cross(J_ * s.omega_B);
  return mixer_.speedsFromWrench(w).rotor_speeds_radps;
}

}  // namespace voxplore::sim
