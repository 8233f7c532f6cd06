#include "voxplore/control/geometric_controller.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "voxplore/core/error.hpp"
#include "voxplore/core/validation.hpp"

namespace voxplore {
namespace {

template <typename T>
[[noreturn]] void bad(const char* field, const T& value, const char* allowed) {
  std::ostringstream os;
  os << "geometric_controller." << field << " = " << value << " is out of range; allowed: " << allowed;
  throw InvalidArgument(os.str());
}

// Not a validation.hpp range check: the message shows the whole gain vector, as Eigen prints
// it, and the bounds as 1e3 / 1e4 where those checks would write 1000.
void requireGains(const char* field, const Vec3& k, double hi, const char* allowed) {
  for (int a = 0; a < 3; ++a)
    if (!(k[a] > 0.0 && k[a] <= hi)) bad(field, k.transpose(), allowed);
}

// vee of a skew-symmetric matrix: (S)^∨ = s with S = [s]×.
Vec3 vee(const Mat3& S) { return Vec3(S(2, 1), S(0, 2), S(1, 0)); }

// Desired attitude from the thrust direction and the heading (Lee 2010, eq. 14): z_B along
// the thrust, y_B perpendicular to z_B and to the heading x_C, so that x_B is the heading
// projected onto the plane normal to z_B.
Mat3 attitudeFromThrust(const Vec3& z_B, double yaw) {
  const Vec3 x_C(std::cos(yaw), std::sin(yaw), 0.0);
  Vec3 y_B = z_B.cross(x_C);
  const double n = y_B.norm();
  if (n < 1e-6) {
    // Thrust horizontal and along the heading (a 90° pitch): the heading gives no y_B; take
    // the horizontal perpendicular to it instead, which is continuous with nearby attitudes.
    y_B = Vec3(-std::sin(yaw), std::cos(yaw), 0.0);
  } else {
    y_B /= n;
  }
  Mat3 R;
  R.col(0) = y_B.cross(z_B);
  R.col(1) = y_B;
  R.col(2) = z_B;
  return R;
}

}  // namespace

void GeometricControllerConfig::validate() const {
  requireGains("kp_position", kp_position, 1.0e4, "each in (0, 1e4] 1/s^2");
  requireGains("kd_velocity", kd_velocity, 1.0e3, "each in (0, 1e3] 1/s");
  requireGains("k_attitude", k_attitude, 1.0e3, "each in (0, 1e3] 1/s");
  requireGains("k_rate", k_rate, 1.0e4, "each in (0, 1e4] 1/s");
  requireInOpenRange("geometric_controller", "max_tilt_rad", max_tilt_rad, 0.0, 1.5, "rad");
  requireInRangeOpenLow("geometric_controller", "min_vertical_thrust_fraction", min_vertical_thrust_fraction, 0.0, 1.0);
}

Vec3 GeometricController::rotorDragPerMass(const QuadrotorParams& p) {
  const double d = QuadrotorParams::kNumRotors * p.rotor_drag_coefficient * p.hoverRotorSpeedRadps() / p.massKg();
  return Vec3(d, d, 0.0);
}

GeometricController::GeometricController(const QuadrotorParams& params, const GeometricControllerConfig& config)
    : params_(params), config_(config), mixer_(params) {
  config_.validate();
  J_ = params_.inertiaKgm2();
  drag_per_mass_B_ = config_.compensate_rotor_drag ? rotorDragPerMass(params_) : Vec3::Zero();
}

ControlOutput GeometricController::compute(const FlatReference& ref, const MultirotorState& s) const {
  using Status = ControlOutput::Status;
  const double m = params_.massKg();
  const double g = params_.gravity_mps2;
  const Vec3 e_z = Vec3::UnitZ();
  ControlOutput out;

  const bool state_ok = s.p_W.allFinite() && s.v_W.allFinite() && s.R_WB.allFinite() && s.omega_B.allFinite();
  if (!state_ok || !ref.allFinite()) {
    // Degrade to a level hover thrust with the rotors balanced; the caller sees why.
    out.status = state_ok ? Status::kInvalidReference : Status::kInvalidState;
    const double yaw = std::isfinite(ref.yaw_rad) ? ref.yaw_rad : 0.0;
    out.thrust_vector_W_N = m * g * e_z;
    out.thrust_N = m * g;
    out.R_WB_des = attitudeFromThrust(e_z, yaw);
    Wrench w;
    w.thrust_N = out.thrust_N;
    const MixerResult mix = mixer_.speedsFromWrench(w);
    out.rotor_speeds_radps = mix.rotor_speeds_radps;
    out.saturated = mix.saturated;
    return out;
  }

  const Mat3& R = s.R_WB;
  // 1. Desired acceleration (Lee 2010 eq. 12 in the z-up convention) with the rotor drag
  //    -R D Rᵀ v cancelled (Faessler 2018 eq. 3/8); a_thrust is the thrust per unit mass.
  const Vec3 a_fb = config_.kp_position.cwiseProduct(ref.p_W - s.p_W) +
                    config_.kd_velocity.cwiseProduct(ref.v_W - s.v_W);
  const Vec3 a_drag = R * drag_per_mass_B_.cwiseProduct(R.transpose() * s.v_W);
  Vec3 a_thrust = ref.a_W + a_fb + g * e_z + a_drag;

  // Keep the thrust direction defined and bounded: first a minimum vertical component, then
  // the tilt cone (the horizontal part shrinks, the vertical part is kept).
  const double min_z = config_.min_vertical_thrust_fraction * g;
  if (a_thrust.z() < min_z) {
    a_thrust.z() = min_z;
    out.tilt_limited = true;
  }
  const double max_h = a_thrust.z() * std::tan(config_.max_tilt_rad);
  const double h = a_thrust.head<2>().norm();
  if (h > max_h) {
    a_thrust.head<2>() *= max_h / h;
    out.tilt_limited = true;
  }
  out.thrust_vector_W_N = m * a_thrust;

  // Collective thrust: projection on the current z_B, so a vehicle still turning towards the
  // desired attitude does not push in the wrong direction (Lee 2010, f = -(...)·R e3).
  const Vec3 z_B = R.col(2);
  out.thrust_N = std::max(0.0, m * a_thrust.dot(z_B));

  // 2. Desired attitude.
  const double c = a_thrust.norm();  // > 0: a_thrust.z() ≥ min_z > 0
  const Vec3 z_d = a_thrust / c;
  const Mat3 R_d = attitudeFromThrust(z_d, ref.yaw_rad);
  out.R_WB_des = R_d;
  const Vec3 x_d = R_d.col(0), y_d = R_d.col(1);

  // 3. Feed-forward body rates in the desired frame (Faessler 2018 §IV-B). From
  //    a = c z_B - g e_z: j = ċ z_B + c ż_B and ż_B = ω_y x_B - ω_x y_B.
  const Vec3 zdot = (ref.j_W - ref.j_W.dot(z_d) * z_d) / c;
  Vec3 w_ff;
  w_ff.x() = -zdot.dot(y_d);
  w_ff.y() = zdot.dot(x_d);
  // Heading constraint y_B ⊥ x_C differentiated: with ẏ_B = -ω_z x_B + ω_x z_B and
  // ẋ_C = ψ̇ y_C, ω_z = (ω_x z_B·x_C + ψ̇ y_B·y_C) / (x_B·x_C).
  {
    const Vec3 x_C(std::cos(ref.yaw_rad), std::sin(ref.yaw_rad), 0.0);
    const Vec3 y_C(-std::sin(ref.yaw_rad), std::cos(ref.yaw_rad), 0.0);
    const double den = x_d.dot(x_C);
    w_ff.z() = std::abs(den) > 1e-3 ? (w_ff.x() * z_d.dot(x_C) + ref.yaw_rate_radps * y_d.dot(y_C)) / den : 0.0;
  }
  out.omega_B_ff = w_ff;

  // 4. Attitude error (Lee 2010 eq. 10) → rate command; rate loop → torque. The feed-forward
  //    rate is moved from the desired to the current body frame (Lee's Rᵀ R_d ω_d).
  const Mat3 Rt_Rd = R.transpose() * R_d;
  const Vec3 e_R = 0.5 * vee(Rt_Rd.transpose() - Rt_Rd);
  out.omega_B_des = Rt_Rd * w_ff - config_.k_attitude.cwiseProduct(e_R);
  const Vec3& w = s.omega_B;
  out.torque_B_Nm = J_ * config_.k_rate.cwiseProduct(out.omega_B_des - w) + w.cross(J_ * w);

  // 5. Allocation.
  Wrench wrench;
  wrench.thrust_N = out.thrust_N;
  wrench.torque_B_Nm = out.torque_B_Nm;
  const MixerResult mix = mixer_.speedsFromWrench(wrench);
  out.rotor_speeds_radps = mix.rotor_speeds_radps;
  out.saturated = mix.saturated;
  return out;
}

}  // namespace voxplore
