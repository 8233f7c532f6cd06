#include "voxplore/control/nmpc_controller.hpp"

#include <algorithm>
#include <cmath>

#include "voxplore/core/error.hpp"
#include "voxplore/core/validation.hpp"

namespace voxplore {

namespace {

Mat3 zyx(double roll, double pitch, double yaw) {
  return (Eigen::AngleAxisd(yaw, Vec3::UnitZ()) * Eigen::AngleAxisd(pitch, Vec3::UnitY()) *
          Eigen::AngleAxisd(roll, Vec3::UnitX()))
      .toRotationMatrix();
}

}  // namespace

void NmpcControllerConfig::validate() const {
  model.validate();
  solver.validate();
  requireInRange("nmpc_controller", "rate_hz", rate_hz, 1.0, 1000.0, "Hz");
  requireInRangeOpenLow("nmpc_controller", "observer_gain_v_per_s", observer_gain_v_per_s, 0.0, 100.0, "1/s");
  requireInRange("nmpc_controller", "observer_gain_d_per_s2", observer_gain_d_per_s2, 0.0, 1000.0, "1/s²");
  requireInRange("nmpc_controller", "max_disturbance_mps2", max_disturbance_mps2, 0.0, 50.0, "m/s²");
}

NmpcControllerConfig NmpcControllerConfig::forVehicle(const QuadrotorParams& params) {
  NmpcControllerConfig c;
  const Vec3 d = GeometricController::rotorDragPerMass(params);
  c.model.drag_per_s = Vec3(d.x(), d.y(), 0.0);
  return c;
}

NmpcControllerConfig NmpcControllerConfig::fromParams(const QuadrotorParams& params,
                                                      const std::map<std::string, std::string>& settings) {
  NmpcControllerConfig c = forVehicle(params);
  auto number = [](const std::string& key, const std::string& text) {
    return parseSettingNumber("nmpc controller", key, text);
  };
  auto count = [&](const std::string& key, const std::string& text) {
    const double v = number(key, text);
    if (v != std::floor(v) || v < 0.0 || v > 1e6)
      throw InvalidArgument("nmpc controller: " + key + " = '" + text + "' must be a whole number in [0, 1e6]");
    return static_cast<int>(v);
  };
  for (const auto& [key, value] : settings) {
    if (key == "tau_roll_s") c.model.tau_roll_s = number(key, value);
    else if (key == "tau_pitch_s") c.model.tau_pitch_s = number(key, value);
    else if (key == "gain_roll") c.model.gain_roll = number(key, value);
    else if (key == "gain_pitch") c.model.gain_pitch = number(key, value);
    else if (key == "drag_x_per_s") c.model.drag_per_s.x() = number(key, value);
    else if (key == "drag_y_per_s") c.model.drag_per_s.y() = number(key, value);
    else if (key == "drag_z_per_s") c.model.drag_per_s.z() = number(key, value);
    else if (key == "horizon") c.solver.horizon = count(key, value);
    else if (key == "step_s") c.solver.step_s = number(key, value);
    else if (key == "q_position") c.solver.q_diag.head<3>().setConstant(number(key, value));
    else if (key == "q_velocity") c.solver.q_diag.segment<3>(3).setConstant(number(key, value));
    else if (key == "q_tilt") c.solver.q_diag.segment<2>(6).setConstant(number(key, value));
    else if (key == "q_yaw") c.solver.q_diag[8] = number(key, value);
    else if (key == "r_tilt") c.solver.r_diag.head<2>().setConstant(number(key, value));
    else if (key == "r_yaw_rate") c.solver.r_diag[2] = number(key, value);
    else if (key == "r_thrust") c.solver.r_diag[3] = number(key, value);
    else if (key == "terminal_factor") c.solver.terminal_factor = number(key, value);
    else if (key == "roll_max_rad") c.solver.roll_max_rad = number(key, value);
    else if (key == "pitch_max_rad") c.solver.pitch_max_rad = number(key, value);
    else if (key == "yaw_rate_max_radps") c.solver.yaw_rate_max_radps = number(key, value);
    else if (key == "thrust_min_mps2") c.solver.thrust_min_mps2 = number(key, value);
    else if (key == "thrust_max_mps2") c.solver.thrust_max_mps2 = number(key, value);
    else if (key == "max_qp_iterations") c.solver.max_qp_iterations = count(key, value);
    else if (key == "rate_hz") c.rate_hz = number(key, value);
    else if (key == "observer_gain_v_per_s") c.observer_gain_v_per_s = number(key, value);
    else if (key == "observer_gain_d_per_s2") c.observer_gain_d_per_s2 = number(key, value);
    else if (key == "max_disturbance_mps2") c.max_disturbance_mps2 = number(key, value);
    else
      throw InvalidArgument("nmpc controller: unknown setting '" + key +
                            "'; known: tau_roll_s, tau_pitch_s, gain_roll, gain_pitch, drag_x_per_s, drag_y_per_s, "
                            "drag_z_per_s, horizon, step_s, q_position, q_velocity, q_tilt, q_yaw, r_tilt, r_yaw_rate, "
                            "r_thrust, terminal_factor, roll_max_rad, pitch_max_rad, yaw_rate_max_radps, "
                            "thrust_min_mps2, thrust_max_mps2, max_qp_iterations, rate_hz, observer_gain_v_per_s, "
                            "observer_gain_d_per_s2, max_disturbance_mps2");
  }
  c.validate();
  return c;
}

NmpcController::NmpcController(const QuadrotorParams& params, const NmpcControllerConfig& config)
    : params_(params), config_(config), solver_(config.model, config.solver), fallback_(params) {
  config_.validate();
}

NmpcController::NmpcController(const QuadrotorParams& params)
    : NmpcController(params, NmpcControllerConfig::forVehicle(params)) {}

void NmpcController::reset() {
  solver_.reset();
  have_last_ = false;
  v_hat_W_.setZero();
  d_hat_W_.setZero();
  failures_ = 0;
  consecutive_failures_ = 0;
  last_result_ = NmpcSolver::Result{};
}

NmpcState NmpcController::modelState(const MultirotorState& s) {
  const Mat3& R = s.R_WB;
  NmpcState x;
  x.head<3>() = s.p_W;
  x.segment<3>(3) = s.v_W;
  x[6] = std::atan2(R(2, 1), R(2, 2));
  x[7] = std::asin(std::clamp(-R(2, 0), -1.0, 1.0));
  x[8] = std::atan2(R(1, 0), R(0, 0));
  return x;
}

NmpcState NmpcController::referenceState(const FlatReference& r, const Vec3& d_W, NmpcInput* u) const {
  const NmpcModel& m = config_.model;
  const Vec3 a_T = r.a_W + Vec3(0, 0, m.gravity_mps2) + m.drag_per_s.cwiseProduct(r.v_W) - d_W;
  const double thrust = std::max(a_T.norm(), 1e-6);
  const Vec3 z = a_T / thrust;
  const double cy = std::cos(r.yaw_rad), sy = std::sin(r.yaw_rad);
  const Vec3 zy(cy * z.x() + sy * z.y(), -sy * z.x() + cy * z.y(), z.z());  // in the yaw frame
  const double roll = std::asin(std::clamp(-zy.y(), -1.0, 1.0)), pitch = std::atan2(zy.x(), zy.z());
  NmpcState x;
  x << r.p_W, r.v_W, roll, pitch, r.yaw_rad;
  if (u) *u = NmpcInput(roll / m.gain_roll, pitch / m.gain_pitch, r.yaw_rate_radps, thrust);
  return x;
}

MultirotorSetpoint NmpcController::update(const FlatReference& reference, const MultirotorState& s, TimeNs t) {
  MultirotorSetpoint sp;
  sp.kind = MultirotorSetpoint::Kind::kAttitudeThrust;
  const double g = config_.model.gravity_mps2, mass = params_.massKg();
  const bool state_ok = s.p_W.allFinite() && s.v_W.allFinite() && s.R_WB.allFinite() && s.omega_B.allFinite();
  if (!state_ok || !reference.allFinite()) {
    sp.status = state_ok ? MultirotorSetpoint::Status::kInvalidReference : MultirotorSetpoint::Status::kInvalidState;
    if (state_ok) sp.R_WB_des = zyx(0.0, 0.0, modelState(s)[8]);
    sp.thrust_N = mass * g;  // level hover
    have_last_ = false;
    return sp;
  }
  const double period = 1.0 / config_.rate_hz;
  const double since = have_last_ ? secondsBetween(last_solve_t_, t) : 0.0;
  if (have_last_ && since >= 0.0 && since < period - 1e-9) return last_;
  // Disturbance observer on the velocity with the thrust flown since the last solve.
  if (have_last_ && since > 0.0 && since < 1.0) {
    const Vec3 z_B = s.R_WB.col(2);
    const Vec3 e = s.v_W - v_hat_W_;
    const Vec3 v_dot = last_thrust_mps2_ * z_B - Vec3(0, 0, g) - config_.model.drag_per_s.cwiseProduct(v_hat_W_) + d_hat_W_;
    v_hat_W_ += since * (v_dot + config_.observer_gain_v_per_s * e);
    d_hat_W_ = (d_hat_W_ + since * config_.observer_gain_d_per_s2 * e)
                   .cwiseMax(Vec3::Constant(-config_.max_disturbance_mps2))
                   .cwiseMin(Vec3::Constant(config_.max_disturbance_mps2));
  } else {
    v_hat_W_ = s.v_W;
  }
  // The reference over the horizon, its yaw unwrapped along the horizon from the vehicle's.
  const NmpcConfig& sc = config_.solver;
  const NmpcState x0 = modelState(s);
  NmpcReference ref;
  ref.x.resize(static_cast<std::size_t>(sc.horizon + 1));
  ref.u.resize(static_cast<std::size_t>(sc.horizon));
  double prev_yaw_ref = 0.0, yaw = 0.0;
  for (int k = 0; k <= sc.horizon; ++k) {
    FlatReference r = reference;
    if (k > 0 && preview_) {
      r = preview_(t + nanoseconds(k * sc.step_s));
      if (!r.allFinite()) r = reference;
    }
    NmpcInput u;
    NmpcState xr = referenceState(r, d_hat_W_, &u);
    yaw = k == 0 ? x0[8] + wrapAngle(r.yaw_rad - x0[8]) : yaw + wrapAngle(r.yaw_rad - prev_yaw_ref);
    prev_yaw_ref = r.yaw_rad;
    xr[8] = yaw;
    ref.x[static_cast<std::size_t>(k)] = xr;
    if (k < sc.horizon) ref.u[static_cast<std::size_t>(k)] = u;
  }
  if (!have_last_ || secondsBetween(last_shift_t_, t) > sc.horizon * sc.step_s || secondsBetween(last_shift_t_, t) < 0.0) {
    if (have_last_) solver_.reset();  // a gap longer than the horizon, or time going back
    last_shift_t_ = t;
  }
  while (secondsBetween(last_shift_t_, t) >= sc.step_s - 1e-9) {  // keep the guess on the time grid
    solver_.shift();
    last_shift_t_ += nanoseconds(sc.step_s);
  }
  last_result_ = solver_.step(x0, ref, d_hat_W_);
  if (last_result_.status == NmpcSolver::Status::kOk) {
    const NmpcInput& u0 = last_result_.u0;
    sp.R_WB_des = zyx(u0[0], u0[1], x0[8]);
    sp.omega_B_des = Vec3(0.0, 0.0, u0[2]);
    sp.thrust_N = mass * u0[3];
    last_thrust_mps2_ = u0[3];
    consecutive_failures_ = 0;
  } else {
    // This tick flies the geometric controller's attitude and thrust; the solver starts over.
    ++failures_;
    ++consecutive_failures_;
    solver_.reset();
    const ControlOutput out = fallback_.compute(reference, s);
    sp.R_WB_des = out.R_WB_des;
    sp.omega_B_des = out.omega_B_ff;
    sp.thrust_N = out.thrust_N;
    last_thrust_mps2_ = out.thrust_N / mass;
  }
  have_last_ = true;
  last_solve_t_ = t;
  last_ = sp;
  return sp;
}

}  // namespace voxplore
