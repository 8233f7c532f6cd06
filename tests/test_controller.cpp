// Mixer and geometric controller (voxplore/control), alone and flying the simulated
// quadrotor (sim/vehicle/quadrotor.hpp) in closed loop at 1 kHz.
#include "voxplore/control/geometric_controller.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <random>
#include <string>

#include "sim/vehicle/quadrotor.hpp"
#include "voxplore/control/mixer.hpp"
#include "voxplore/core/error.hpp"
#include "voxplore/planning/min_snap_trajectory.hpp"

namespace voxplore {
namespace {

constexpr double kG = 9.81;

std::string messageOf(const std::function<void()>& fn) {
  try {
    fn();
  } catch (const InvalidArgument& e) {
    return e.what();
  }
  return "(no InvalidArgument thrown)";
}

// ------------------------------------------------------------------------------------------
// Mixer.

TEST(Mixer, WrenchToSpeedsToWrenchIsTheIdentityWhenUnsaturated) {
  const QuadrotorParams p;
  const Mixer mixer(p);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> thrust(3.0, 15.0), torque(-0.05, 0.05), yaw(-0.02, 0.02);
  for (int k = 0; k < 1000; ++k) {
    Wrench w;
    w.thrust_N = thrust(rng);
    w.torque_B_Nm = Vec3(torque(rng), torque(rng), yaw(rng));
    const MixerResult r = mixer.speedsFromWrench(w);
    ASSERT_FALSE(r.saturated) << "T = " << w.thrust_N << " tau = " << w.torque_B_Nm.transpose();
    const Wrench back = mixer.wrenchFromSpeeds(r.rotor_speeds_radps);
    EXPECT_NEAR(back.thrust_N, w.thrust_N, 1e-12 * w.thrust_N);
    EXPECT_LT((back.torque_B_Nm - w.torque_B_Nm).norm(), 1e-14);
    EXPECT_LT((r.achieved.torque_B_Nm - w.torque_B_Nm).norm(), 1e-14);
  }
}

TEST(Mixer, KnownAllocations) {
  const QuadrotorParams p;
  const Mixer mixer(p);
  Wrench hover;
  hover.thrust_N = p.massKg() * kG;
  const MixerResult h = mixer.speedsFromWrench(hover);
  for (double w : h.rotor_speeds_radps) EXPECT_NEAR(w, p.hoverRotorSpeedRadps(), 1e-9);

  // +z torque: the cw pair (front 0, back 2) speeds up, since a cw rotor's drag torque is +z.
  Wrench yaw = hover;
  yaw.torque_B_Nm.z() = 0.01;
  const MixerResult y = mixer.speedsFromWrench(yaw);
  EXPECT_GT(y.rotor_speeds_radps[0], h.rotor_speeds_radps[0]);
  EXPECT_GT(y.rotor_speeds_radps[2], h.rotor_speeds_radps[2]);
  EXPECT_LT(y.rotor_speeds_radps[1], h.rotor_speeds_radps[1]);
  EXPECT_LT(y.rotor_speeds_radps[3], h.rotor_speeds_radps[3]);
  // Squared speeds move by τ_z / (4 k_m k_f) each.
  EXPECT_NEAR(y.squared_unclamped[0] - h.squared_unclamped[0], 0.01 / (4 * p.moment_constant_m * p.motor_constant),
              1e-6);

  // +x torque (roll, left side up): left rotor faster, right slower, front/back unchanged.
  Wrench roll = hover;
  roll.torque_B_Nm.x() = 0.05;
  const MixerResult r = mixer.speedsFromWrench(roll);
  EXPECT_GT(r.rotor_speeds_radps[1], h.rotor_speeds_radps[1]);
  EXPECT_LT(r.rotor_speeds_radps[3], h.rotor_speeds_radps[3]);
  EXPECT_NEAR(r.rotor_speeds_radps[0], h.rotor_speeds_radps[0], 1e-9);
}

TEST(Mixer, SaturationIsReportedAndClamps) {
  const QuadrotorParams p;
  const Mixer mixer(p);
  Wrench big;
  big.thrust_N = 1.5 * p.maxThrustN();
  MixerResult r = mixer.speedsFromWrench(big);
  EXPECT_TRUE(r.saturated);
  for (int i = 0; i < 4; ++i) {
    EXPECT_TRUE(r.rotor_saturated[i]);
    EXPECT_EQ(r.rotor_speeds_radps[i], p.max_rotor_speed_radps);
  }
  EXPECT_NEAR(r.achieved.thrust_N, p.maxThrustN(), 1e-9);

  // A roll torque too large for hover thrust: the right rotor would need negative thrust.
  Wrench roll;
  roll.thrust_N = p.massKg() * kG;
  roll.torque_B_Nm.x() = 1.0;
  r = mixer.speedsFromWrench(roll);
  EXPECT_TRUE(r.saturated);
  EXPECT_TRUE(r.rotor_saturated[3]);
  EXPECT_FALSE(r.rotor_saturated[0]);
  EXPECT_LT(r.squared_unclamped[3], 0.0);
  EXPECT_EQ(r.rotor_speeds_radps[3], 0.0);
  EXPECT_LT(r.achieved.torque_B_Nm.x(), 1.0);  // the delivered torque is what the clamp allows

  Wrench zero;
  r = mixer.speedsFromWrench(zero);
  EXPECT_FALSE(r.saturated);  // zero thrust is reachable

  Wrench nan;
  nan.thrust_N = std::nan("");
  r = mixer.speedsFromWrench(nan);
  EXPECT_TRUE(r.saturated);
  for (double w : r.rotor_speeds_radps) EXPECT_EQ(w, 0.0);
}

// ------------------------------------------------------------------------------------------
// Controller alone.

TEST(GeometricController, HoverOnTheReferenceCommandsTheHoverSpeeds) {
  const QuadrotorParams p;
  const GeometricController ctrl(p);
  MultirotorState s;
  s.p_W = Vec3(1, 2, 1.2);
  s.R_WB = bodyPose(Vec3::Zero(), 0.7).linear();
  const ControlOutput out = ctrl.compute(FlatReference::hover(s.p_W, 0.7), s);
  EXPECT_EQ(out.status, ControlOutput::Status::kOk);
  EXPECT_NEAR(out.thrust_N, p.massKg() * kG, 1e-12);
  EXPECT_LT((out.R_WB_des - s.R_WB).norm(), 1e-12);
  EXPECT_LT(out.torque_B_Nm.norm(), 1e-12);
  for (double w : out.rotor_speeds_radps) EXPECT_NEAR(w, p.hoverRotorSpeedRadps(), 1e-9);
  EXPECT_FALSE(out.saturated);
  EXPECT_FALSE(out.tilt_limited);
}

TEST(GeometricController, PositionErrorTiltsTowardsTheReference) {
  const QuadrotorParams p;
  const GeometricController ctrl(p);
  MultirotorState s;
  const ControlOutput out = ctrl.compute(FlatReference::hover(Vec3(0.1, 0, 0)), s);
  // Ahead along +x: the thrust tilts forward (nose down, positive pitch in FLU).
  EXPECT_GT(out.R_WB_des.col(2).x(), 0.0);
  EXPECT_LT(out.R_WB_des.col(0).z(), 0.0);
  EXPECT_GT(out.omega_B_des.y(), 0.0);
  EXPECT_GT(out.torque_B_Nm.y(), 0.0);
  const ControlOutput far = ctrl.compute(FlatReference::hover(Vec3(100, 0, 0)), s);
  EXPECT_TRUE(far.tilt_limited);
  EXPECT_NEAR(std::acos(far.R_WB_des(2, 2)), ctrl.config().max_tilt_rad, 1e-9);
}

// A smooth flat trajectory for the feed-forward check: a helix with varying yaw.
FlatReference helix(double t) {
  const double w = 0.9, r = 1.5;
  FlatReference ref;
  ref.p_W = Vec3(r * std::cos(w * t), r * std::sin(w * t), 1.0 + 0.3 * t);
  ref.v_W = Vec3(-r * w * std::sin(w * t), r * w * std::cos(w * t), 0.3);
  ref.a_W = Vec3(-r * w * w * std::cos(w * t), -r * w * w * std::sin(w * t), 0.0);
  ref.j_W = Vec3(r * w * w * w * std::sin(w * t), -r * w * w * w * std::cos(w * t), 0.0);
  ref.yaw_rad = 0.8 * std::sin(0.7 * t);
  ref.yaw_rate_radps = 0.56 * std::cos(0.7 * t);
  return ref;
}

TEST(GeometricController, FeedForwardRatesAreTheDerivativeOfTheDesiredAttitude) {
  // On the reference (no feedback) the flatness body rates must satisfy Ṙ_des = R_des [ω]×;
  // compared with a central difference of R_des along the trajectory.
  const QuadrotorParams p;
  GeometricControllerConfig cfg;
  cfg.compensate_rotor_drag = false;  // the drag term depends on v and R, not on the jerk
  const GeometricController ctrl(p, cfg);
  auto desired = [&](double t) {
    const FlatReference ref = helix(t);
    MultirotorState s;
    s.p_W = ref.p_W;
    s.v_W = ref.v_W;
    return ctrl.compute(ref, s);
  };
  const double dt = 1e-5;
  for (double t : {0.0, 0.4, 1.3, 2.9, 5.0}) {
    const ControlOutput o = desired(t);
    const Mat3 Rm = desired(t - dt).R_WB_des, Rp = desired(t + dt).R_WB_des;
    const Mat3 dR = (Rp - Rm) / (2 * dt);
    const Mat3 W = o.R_WB_des.transpose() * dR;  // = [ω]×
    const Vec3 w_num(W(2, 1), W(0, 2), W(1, 0));
    EXPECT_LT((o.omega_B_ff - w_num).norm(), 1e-6) << "t = " << t << ": ff " << o.omega_B_ff.transpose()
                                                   << " numeric " << w_num.transpose();
    EXPECT_GT(w_num.norm(), 0.1);  // the check is not vacuous
  }
}

TEST(GeometricController, InvalidInputsDegradeToLevelHoverWithoutThrowing) {
  const QuadrotorParams p;
  const GeometricController ctrl(p);
  MultirotorState s;
  s.v_W.x() = std::nan("");
  ControlOutput out = ctrl.compute(FlatReference::hover(Vec3::Zero(), 0.3), s);
  EXPECT_EQ(out.status, ControlOutput::Status::kInvalidState);
  EXPECT_NEAR(out.thrust_N, p.massKg() * kG, 1e-12);
  EXPECT_NEAR(out.R_WB_des(2, 2), 1.0, 1e-12);
  FlatReference bad_ref;
  bad_ref.j_W.y() = INFINITY;
  out = ctrl.compute(bad_ref, MultirotorState{});
  EXPECT_EQ(out.status, ControlOutput::Status::kInvalidReference);
  for (double w : out.rotor_speeds_radps) EXPECT_NEAR(w, p.hoverRotorSpeedRadps(), 1e-9);
}

TEST(GeometricController, BadParametersAndGainsAreRejectedByName) {
  struct Case {
    std::function<void(QuadrotorParams&)> edit;
    const char* field;
  };
  const Case cases[] = {
      {[](QuadrotorParams& q) { q.body_mass_kg = -1.0; }, "body_mass_kg"},
      {[](QuadrotorParams& q) { q.body_inertia_kgm2 = Vec3(0.001, 0.001, 0.012); }, "body_inertia_kgm2"},
      {[](QuadrotorParams& q) { q.arm_length_m = 0.0; }, "arm_length_m"},
      {[](QuadrotorParams& q) { q.motor_constant = std::nan(""); }, "motor_constant"},
      {[](QuadrotorParams& q) { q.moment_constant_m = -0.016; }, "moment_constant_m"},
      {[](QuadrotorParams& q) { q.time_constant_up_s = 0.0; }, "time_constant_up_s"},
      {[](QuadrotorParams& q) { q.max_rotor_speed_radps = 300.0; }, "max_rotor_speed_radps"},  // T/W < 1
      {[](QuadrotorParams& q) { q.rotor_drag_coefficient = -1e-5; }, "rotor_drag_coefficient"},
      {[](QuadrotorParams& q) { q.collision_radius_m = 0.0; }, "collision_radius_m"},
      {[](QuadrotorParams& q) { q.linear_drag_coefficient = INFINITY; }, "linear_drag_coefficient"},
  };
  for (const Case& c : cases) {
    QuadrotorParams q;
    c.edit(q);
    const std::string msg = messageOf([&] { GeometricController ctrl(q); });
    EXPECT_NE(msg.find(c.field), std::string::npos) << "expected the field " << c.field << " in: " << msg;
    EXPECT_NE(msg.find("allowed"), std::string::npos) << msg;
  }
  GeometricControllerConfig cfg;
  cfg.kp_position.y() = -2.0;
  std::string msg = messageOf([&] { GeometricController ctrl(QuadrotorParams{}, cfg); });
  EXPECT_NE(msg.find("kp_position"), std::string::npos) << msg;
  EXPECT_NE(msg.find("-2"), std::string::npos) << msg;
  cfg = GeometricControllerConfig{};
  cfg.max_tilt_rad = 1.6;
  msg = messageOf([&] { GeometricController ctrl(QuadrotorParams{}, cfg); });
  EXPECT_NE(msg.find("max_tilt_rad"), std::string::npos) << msg;
  EXPECT_NO_THROW(QuadrotorParams{}.validate());
  EXPECT_NO_THROW(GeometricControllerConfig{}.validate());
}

// ------------------------------------------------------------------------------------------
// Closed loop with the simulated quadrotor.

// Figure-eight of Gerono, x = A sin θ, y = B sin θ cos θ, at 1.2 m, with the phase θ(t)
// driven by a quintic smoothstep ramp of θ̇ (0 → Ω in T_r, one loop at Ω, Ω → 0 in T_r):
// θ̇, θ̈, θ⃛ are continuous, so p, v, a and jerk are. Peak speed Ω √(A² + B²) = 1.5 m/s at
// the crossing point.
class FigureEight {
 public:
  static constexpr double kA = 2.0, kB = 2.0, kRamp = 3.0, kHeight = 1.2;
  const double omega = 1.5 / std::sqrt(kA * kA + kB * kB);
  const double cruise = 2.0 * M_PI / omega;

  double duration() const { return 2.0 * kRamp + cruise; }

  FlatReference operator()(double t) const {
    double th, th1, th2, th3;
    phase(t, &th, &th1, &th2, &th3);
    const double s = std::sin(th), c = std::cos(th), s2 = std::sin(2 * th), c2 = std::cos(2 * th);
    const Vec3 f(kA * s, 0.5 * kB * s2, kHeight), f1(kA * c, kB * c2, 0), f2(-kA * s, -2 * kB * s2, 0),
        f3(-kA * c, -4 * kB * c2, 0);
    FlatReference r;
    r.p_W = f;
    r.v_W = f1 * th1;
    r.a_W = f2 * th1 * th1 + f1 * th2;
    r.j_W = f3 * th1 * th1 * th1 + 3.0 * f2 * th1 * th2 + f1 * th3;
    r.yaw_rad = 0.6 * s;
    r.yaw_rate_radps = 0.6 * c * th1;
    return r;
  }

 private:
  // S(u) = 10u³ - 15u⁴ + 6u⁵ and its integral I(u) = 2.5u⁴ - 3u⁵ + u⁶ (I(1) = 1/2).
  static double S(double u) { return u * u * u * (10 - 15 * u + 6 * u * u); }
  static double S1(double u) { return 30 * u * u * (1 - u) * (1 - u); }
  static double S2(double u) { return 60 * u * (1 - u) * (1 - 2 * u); }
  static double I(double u) { return u * u * u * u * (2.5 - 3 * u + u * u); }

  void phase(double t, double* th, double* th1, double* th2, double* th3) const {
    const double T = kRamp, W = omega;
    if (t <= 0) {
      *th = *th1 = *th2 = *th3 = 0;
    } else if (t < T) {
      const double u = t / T;
      *th = W * T * I(u), *th1 = W * S(u), *th2 = W * S1(u) / T, *th3 = W * S2(u) / (T * T);
    } else if (t < T + cruise) {
      *th = W * T / 2 + W * (t - T), *th1 = W, *th2 = *th3 = 0;
    } else if (t < 2 * T + cruise) {
      const double u = (t - T - cruise) / T;
      *th = W * T / 2 + W * cruise + W * T * (u - I(u));
      *th1 = W * (1 - S(u)), *th2 = -W * S1(u) / T, *th3 = -W * S2(u) / (T * T);
    } else {
      *th = W * T + W * cruise, *th1 = *th2 = *th3 = 0;
    }
  }
};

sim::QuadrotorState hoverAt(const QuadrotorParams& p, const Vec3& p_W, double yaw = 0.0) {
  sim::QuadrotorState s;
  s.p_W = p_W;
  s.R_WB = bodyPose(Vec3::Zero(), yaw).linear();
  s.rotor_speeds_radps.fill(p.hoverRotorSpeedRadps());
  return s;
}

TEST(ClosedLoop, FigureEightIsTrackedWithinFiveCentimetresRmseWithoutSaturation) {
  const QuadrotorParams p;
  const GeometricController ctrl(p);
  sim::Quadrotor quad(p);  // rotor drag, rolling moment, motor lag on
  const FigureEight ref;
  quad.reset(hoverAt(p, ref(0).p_W));
  const double dt = 1e-3;
  const int n = static_cast<int>(std::lround(ref.duration() / dt));
  double sum2 = 0.0, max_err = 0.0, peak_speed = 0.0, max_speed_cmd = 0.0;
  int saturated = 0;
  for (int k = 0; k < n; ++k) {
    const double t = k * dt;
    const FlatReference r = ref(t);
    const sim::QuadrotorState s = quad.state();
    const double e = (s.p_W - r.p_W).norm();
    sum2 += e * e;
    max_err = std::max(max_err, e);
    peak_speed = std::max(peak_speed, r.v_W.norm());
    const ControlOutput out = ctrl.compute(r, s.multirotor());
    saturated += out.saturated ? 1 : 0;
    for (double w : out.rotor_speeds_radps) max_speed_cmd = std::max(max_speed_cmd, w);
    quad.commandRotorSpeeds(out.rotor_speeds_radps);
    ASSERT_TRUE(quad.step(dt));
  }
  const double rmse = std::sqrt(sum2 / n);
  RecordProperty("rmse_m", std::to_string(rmse));
  std::printf("figure-eight: %.1f s, peak ref speed %.3f m/s, RMSE %.4f m, max error %.4f m, max rotor cmd %.0f rad/s\n",
              ref.duration(), peak_speed, rmse, max_err, max_speed_cmd);
  EXPECT_NEAR(peak_speed, 1.5, 1e-3);
  EXPECT_LT(rmse, 0.05);
  EXPECT_EQ(saturated, 0);
  // Ends hovering at the crossing point, facing yaw 0.
  EXPECT_LT((quad.state().p_W - ref(ref.duration()).p_W).norm(), 0.05);
}

// The same figure-eight as a minimum-snap trajectory through 16 of its points (the way the
// planner's trajectories reach the controller), at the 1.5 m/s and 2.5 m/s² limits.
TEST(ClosedLoop, MinimumSnapFigureEightIsTrackedWithinFiveCentimetresRmseWithoutSaturation) {
  std::vector<Vec3> w;
  std::vector<double> yaw;
  for (int k = 0; k <= 16; ++k) {
    const double th = 2.0 * M_PI * k / 16;
    w.push_back(Vec3(2.0 * std::sin(th), std::sin(th) * std::cos(th) * 2.0, 1.2));
    yaw.push_back(0.6 * std::sin(th));
  }
  const MinSnapTrajectory traj = MinSnapTrajectory::plan(w, yaw, TrajectoryLimits{});
  const QuadrotorParams p;
  const GeometricController ctrl(p);
  sim::Quadrotor quad(p);
  quad.reset(hoverAt(p, w.front()));
  const double dt = 1e-3;
  const int n = static_cast<int>(std::lround(traj.duration() / dt));
  double sum2 = 0.0;
  int saturated = 0;
  for (int k = 0; k < n; ++k) {
    const TrajectoryPoint tp = traj.sample(k * dt);
    FlatReference r;
    r.p_W = tp.p;
    r.v_W = tp.v;
    r.a_W = tp.a;
    r.j_W = tp.jerk;
    r.yaw_rad = tp.yaw;
    r.yaw_rate_radps = tp.yaw_rate;
    const sim::QuadrotorState s = quad.state();
    sum2 += (s.p_W - r.p_W).squaredNorm();
    const ControlOutput out = ctrl.compute(r, s.multirotor());
    saturated += out.saturated ? 1 : 0;
    quad.commandRotorSpeeds(out.rotor_speeds_radps);
    ASSERT_TRUE(quad.step(dt));
  }
  const double rmse = std::sqrt(sum2 / n);
  std::printf("minimum-snap figure-eight: %.1f s, peak speed %.3f m/s, peak acceleration %.3f m/s², RMSE %.4f m\n",
              traj.duration(), traj.maxSpeed(), traj.maxAcceleration(), rmse);
  EXPECT_GT(traj.maxSpeed(), 1.0);  // a fast figure, limited by speed or acceleration
  EXPECT_LE(traj.maxSpeed(), 1.5 * (1 + 1e-6));
  EXPECT_LT(rmse, 0.05);
  EXPECT_EQ(saturated, 0);
}

TEST(ClosedLoop, FigureEightWithoutFeedForwardIsWorse) {
  // The same flight with only the position reference (no v, a, jerk, yaw rate): the
  // feed-forward is what makes the 5 cm possible, so this must be clearly worse.
  const QuadrotorParams p;
  const GeometricController ctrl(p);
  sim::Quadrotor quad(p);
  const FigureEight ref;
  quad.reset(hoverAt(p, ref(0).p_W));
  const int n = static_cast<int>(std::lround(ref.duration() / 1e-3));
  double sum2 = 0.0;
  for (int k = 0; k < n; ++k) {
    const FlatReference full = ref(k * 1e-3);
    const FlatReference r = FlatReference::hover(full.p_W, full.yaw_rad);
    const sim::QuadrotorState s = quad.state();
    sum2 += (s.p_W - r.p_W).squaredNorm();
    quad.commandRotorSpeeds(ctrl.compute(r, s.multirotor()).rotor_speeds_radps);
    quad.step(1e-3);
  }
  EXPECT_GT(std::sqrt(sum2 / n), 0.10);
}

TEST(ClosedLoop, HalfMetreStepSettlesWithinTwoCentimetresInUnderTwoSeconds) {
  const QuadrotorParams p;
  const GeometricController ctrl(p);
  const Vec3 dirs[] = {Vec3::UnitX(), Vec3::UnitY(), Vec3::UnitZ(), Vec3(-1, 1, -1).normalized()};
  for (const Vec3& dir : dirs) {
    sim::Quadrotor quad(p);
    const Vec3 start(0.0, 0.0, 1.2);
    quad.reset(hoverAt(p, start, 0.3));
    const FlatReference target = FlatReference::hover(start + 0.5 * dir, 0.3);
    double last_outside = 0.0, max_overshoot = 0.0;
    for (int k = 1; k <= 4000; ++k) {
      const sim::QuadrotorState s = quad.state();
      quad.commandRotorSpeeds(ctrl.compute(target, s.multirotor()).rotor_speeds_radps);
      quad.step(1e-3);
      const Vec3 e = quad.state().p_W - target.p_W;
      if (e.norm() > 0.02) last_outside = k * 1e-3;
      max_overshoot = std::max(max_overshoot, e.dot(dir));
    }
    std::printf("step along (%.2f %.2f %.2f): settled (2 cm) at %.3f s, overshoot %.3f m\n", dir.x(), dir.y(), dir.z(),
                last_outside, max_overshoot);
    EXPECT_LT(last_outside, 2.0) << "direction " << dir.transpose();
    EXPECT_GT(last_outside, 0.3) << "a 0.5 m step cannot settle instantly";
    EXPECT_LT((quad.state().p_W - target.p_W).norm(), 0.005);
  }
}

TEST(ClosedLoop, YawStepIsTrackedTheShortWay) {
  const QuadrotorParams p;
  const GeometricController ctrl(p);
  sim::Quadrotor quad(p);
  quad.reset(hoverAt(p, Vec3(0, 0, 1), 3.0));
  const FlatReference target = FlatReference::hover(Vec3(0, 0, 1), -3.0);  // 0.28 rad away through ±π
  double max_dev = 0.0;
  for (int k = 0; k < 3000; ++k) {
    quad.commandRotorSpeeds(ctrl.compute(target, quad.state().multirotor()).rotor_speeds_radps);
    quad.step(1e-3);
    const Mat3 R = quad.state().R_WB;
    const double yaw = std::atan2(R(1, 0), R(0, 0));
    max_dev = std::max(max_dev, std::abs(std::remainder(yaw - 3.0, 2 * M_PI)));
  }
  const Mat3 R = quad.state().R_WB;
  EXPECT_NEAR(std::remainder(std::atan2(R(1, 0), R(0, 0)) + 3.0, 2 * M_PI), 0.0, 0.01);
  EXPECT_LT(max_dev, 0.35);  // never swung the long way round
}

}  // namespace
}  // namespace voxplore
