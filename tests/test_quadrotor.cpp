// Quadrotor dynamics (sim/vehicle/quadrotor.hpp): hover, free fall, axis and sign conventions, motor
// lag, fixed-step integration, collisions against a box-room mesh.
#include "sim/vehicle/quadrotor.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "sim/world/box_world.hpp"
#include "voxplore/control/mixer.hpp"
#include "voxplore/core/error.hpp"

namespace voxplore::sim {
namespace {

constexpr double kG = 9.81;

QuadrotorState hoverState(const QuadrotorParams& p, const Vec3& p_W) {
  QuadrotorState s;
  s.p_W = p_W;
  s.rotor_speeds_radps.fill(p.hoverRotorSpeedRadps());
  return s;
}

// Steps in 1 ms calls, the rate a controller would run at.
void run(Quadrotor& q, double duration_s, double dt_s = 1e-3) {
  const int n = static_cast<int>(std::lround(duration_s / dt_s));
  for (int k = 0; k < n; ++k) q.step(dt_s);
}

std::string messageOf(const std::function<void()>& fn) {
  try {
    fn();
  } catch (const InvalidArgument& e) {
    return e.what();
  }
  return "(no InvalidArgument thrown)";
}

TEST(QuadrotorParams, HummingbirdHoverSpeedIsAnalytic) {
  const QuadrotorParams p = QuadrotorParams::hummingbird();
  EXPECT_DOUBLE_EQ(p.massKg(), 0.716);
  // sqrt(0.716 · 9.81 / (4 · 8.54858e-6)) = 453.22 rad/s; thrust/weight at 838 rad/s = 3.42.
  EXPECT_NEAR(p.hoverRotorSpeedRadps(), 453.22, 0.01);
  EXPECT_NEAR(p.maxThrustN() / (p.massKg() * kG), 3.42, 0.01);
}

TEST(QuadrotorDynamics, HoverAtAnalyticRotorSpeedStaysWithinOneMillimetre) {
  const QuadrotorParams p;
  Quadrotor q(p);  // defaults: motor lag, rotor drag, rolling moment all on
  const Vec3 start(1.0, -2.0, 1.5);
  q.reset(hoverState(p, start));
  double max_dev = 0.0;
  for (int k = 0; k < 2000; ++k) {
    q.step(1e-3);
    max_dev = std::max(max_dev, (q.state().p_W - start).norm());
  }
  EXPECT_NEAR(q.timeS(), 2.0, 1e-9);
  EXPECT_LT(max_dev, 1e-3);
  EXPECT_LT(q.state().omega_B.norm(), 1e-9);
}

TEST(QuadrotorDynamics, HoverNeedsTheAnalyticSpeedNotLess) {
  // 1 % below the hover speed the vehicle sinks: 2 % less thrust, 0.196 m/s² for 2 s ≈ 0.39 m.
  const QuadrotorParams p;
  QuadrotorSimConfig c;
  c.rotor_drag = false;
  Quadrotor q(p, c);
  QuadrotorState s = hoverState(p, Vec3(0, 0, 2));
  s.rotor_speeds_radps.fill(0.99 * p.hoverRotorSpeedRadps());
  q.reset(s);
  run(q, 2.0);
  const double a = kG * (1.0 - 0.99 * 0.99);
  EXPECT_NEAR(q.state().p_W.z(), 2.0 - 0.5 * a * 4.0, 1e-3);
}

TEST(QuadrotorDynamics, FreeFallDropsHalfGInOneSecond) {
  QuadrotorParams p;
  p.linear_drag_coefficient = 0.1;  // present but switched off below
  QuadrotorSimConfig c;
  c.linear_drag = false;
  Quadrotor q(p, c);
  QuadrotorState s;
  s.p_W = Vec3(0.5, 0.5, 10.0);
  q.reset(s);  // rotors stopped
  run(q, 1.0);
  EXPECT_NEAR(q.state().p_W.z(), 10.0 - 0.5 * kG, 1e-3);
  EXPECT_NEAR(q.state().v_W.z(), -kG, 1e-9);
  EXPECT_NEAR(q.state().p_W.x(), 0.5, 1e-12);
}

TEST(QuadrotorDynamics, LinearDragSlowsTheFallAsTheAnalyticSolution) {
  QuadrotorParams p;
  p.linear_drag_coefficient = 0.5;  // N/(m/s)
  Quadrotor q(p);
  QuadrotorState s;
  s.p_W = Vec3(0, 0, 10.0);
  q.reset(s);
  run(q, 1.0);
  // z'' = -g - k z', k = c/m: z(t) = z0 - (g/k)(t - (1 - e^{-kt})/k).
  const double k = 0.5 / p.massKg();
  const double drop = (kG / k) * (1.0 - (1.0 - std::exp(-k)) / k);
  // A velocity-dependent force is integrated to first order (explicit in v): ≈ 1 mm over the
  // 3.9 m drop at 1 kHz, against 0.97 m of drag effect.
  EXPECT_NEAR(q.state().p_W.z(), 10.0 - drop, 2e-3);
  EXPECT_GT(q.state().p_W.z(), 10.0 - 0.5 * kG + 0.5);  // noticeably slower than vacuum
}

TEST(QuadrotorDynamics, ThrustPointsAlongPlusZBody) {
  const QuadrotorParams p;
  QuadrotorSimConfig c;
  c.rotor_drag = false;
  c.rolling_moment = false;
  Quadrotor q(p, c);
  QuadrotorState s;
  s.R_WB = bodyPose(Vec3::Zero(), 0.4, 0.0, 0.5236).linear();  // yawed, rolled 30° (left side up)
  s.rotor_speeds_radps.fill(1.2 * p.hoverRotorSpeedRadps());
  q.reset(s);
  run(q, 0.2);
  const double thrust = 4.0 * p.motor_constant * std::pow(1.2 * p.hoverRotorSpeedRadps(), 2);
  const Vec3 a = s.R_WB.col(2) * thrust / p.massKg() - kG * Vec3::UnitZ();
  EXPECT_LT((q.state().v_W - 0.2 * a).norm(), 1e-9);
  EXPECT_LT((q.state().p_W - 0.5 * 0.04 * a).norm(), 1e-9);
  // Left side up pushes the vehicle to its right: -y_B.
  EXPECT_LT(q.state().v_W.dot(s.R_WB.col(1)), -0.1);
  EXPECT_LT(q.state().omega_B.norm(), 1e-12);  // equal speeds: no torque
}

TEST(QuadrotorDynamics, SpeedingUpTheCcwPairYawsClockwise) {
  // Left and right (1, 3) spin ccw: their drag torque on the body is -z_B, so the yaw angle
  // decreases. The cw pair is slowed to keep the thrust equal to the weight.
  const QuadrotorParams p;
  QuadrotorSimConfig c;
  c.rotor_drag = false;  // the hub velocity of a yawing vehicle would add a small drag torque
  c.rolling_moment = false;
  Quadrotor q(p, c);
  const double wh = p.hoverRotorSpeedRadps();
  const double w_ccw = 1.05 * wh, w_cw = std::sqrt(2.0 * wh * wh - w_ccw * w_ccw);
  QuadrotorState s = hoverState(p, Vec3(0, 0, 1));
  s.rotor_speeds_radps = {w_cw, w_ccw, w_cw, w_ccw};
  q.reset(s);
  run(q, 0.5);
  const QuadrotorState e = q.state();
  const double tau_z = p.moment_constant_m * p.motor_constant * 2.0 * (w_cw * w_cw - w_ccw * w_ccw);
  ASSERT_LT(tau_z, 0.0);
  EXPECT_NEAR(e.omega_B.z(), tau_z / p.inertiaKgm2()(2, 2) * 0.5, 1e-9);
  const double yaw = std::atan2(e.R_WB(1, 0), e.R_WB(0, 0));
  EXPECT_NEAR(yaw, 0.5 * tau_z / p.inertiaKgm2()(2, 2) * 0.25, 1e-6);
  EXPECT_LT(yaw, -0.01);
  EXPECT_NEAR(e.p_W.z(), 1.0, 1e-9);
}

TEST(QuadrotorDynamics, PositivePitchTorqueLowersTheNoseAndFliesForward) {
  const QuadrotorParams p;
  Quadrotor q(p);
  Mixer mixer(p);
  Wrench w;
  w.thrust_N = p.massKg() * kG;
  w.torque_B_Nm = Vec3(0.0, 0.002, 0.0);  // +y_B in FLU
  const MixerResult mix = mixer.speedsFromWrench(w);
  ASSERT_FALSE(mix.saturated);
  EXPECT_GT(mix.rotor_speeds_radps[2], mix.rotor_speeds_radps[0]);  // back rotor faster
  QuadrotorState s = hoverState(p, Vec3(0, 0, 1));
  s.rotor_speeds_radps = mix.rotor_speeds_radps;
  q.reset(s);
  run(q, 0.3);
  const QuadrotorState e = q.state();
  EXPECT_NEAR(e.omega_B.y(), 0.002 / p.inertiaKgm2()(1, 1) * 0.3, 0.005);
  EXPECT_LT(e.R_WB.col(0).z(), -0.01);  // x_B points below the horizon
  EXPECT_GT(e.v_W.x(), 0.005);          // thrust tilted forward
  EXPECT_NEAR(e.omega_B.x(), 0.0, 1e-9);
}

TEST(QuadrotorDynamics, LeftRotorFasterRollsLeftSideUp) {
  const QuadrotorParams p;
  Quadrotor q(p);
  QuadrotorState s = hoverState(p, Vec3(0, 0, 1));
  s.rotor_speeds_radps[1] *= 1.02;
  q.reset(s);
  run(q, 0.2);
  EXPECT_GT(q.state().omega_B.x(), 0.1);
  EXPECT_GT(q.state().R_WB.col(1).z(), 0.001);  // y_B (left) rises
}

TEST(QuadrotorDynamics, MotorLagReaches63PercentInItsTimeConstant) {
  const QuadrotorParams p;
  const double f = 1.0 - std::exp(-1.0);
  {
    Quadrotor q(p);
    QuadrotorState s;
    s.rotor_speeds_radps.fill(300.0);
    q.reset(s);
    q.commandRotorSpeeds({600.0, 600.0, 600.0, 600.0});
    q.step(p.time_constant_up_s);  // 12.5 ms: not a multiple of the 1 ms step
    EXPECT_NEAR(q.timeS(), 0.0125, 1e-15);
    EXPECT_NEAR(q.state().rotor_speeds_radps[0], 300.0 + 300.0 * f, 1e-9);
  }
  {
    Quadrotor q(p);
    QuadrotorState s;
    s.rotor_speeds_radps.fill(600.0);
    q.reset(s);
    q.commandRotorSpeeds({300.0, 300.0, 300.0, 300.0});
    for (int k = 0; k < 50; ++k) q.step(0.0005);  // 25 ms = τ_down in half-millisecond calls
    EXPECT_NEAR(q.state().rotor_speeds_radps[3], 600.0 - 300.0 * f, 1e-9);
    // With the up constant it would be at 600 - 300 (1 - e^-2) = 340.6: clearly distinct.
    EXPECT_GT(q.state().rotor_speeds_radps[3], 400.0);
  }
}

TEST(QuadrotorDynamics, RotorCommandsAreClampedToTheSpeedLimit) {
  const QuadrotorParams p;
  QuadrotorSimConfig c;
  c.motor_lag = false;
  Quadrotor q(p, c);
  q.reset(QuadrotorState{});
  q.commandRotorSpeeds({2000.0, -5.0, 100.0, 838.0});
  q.step(1e-3);
  const RotorSpeeds w = q.state().rotor_speeds_radps;
  EXPECT_EQ(w[0], 838.0);
  EXPECT_EQ(w[1], 0.0);
  EXPECT_EQ(w[2], 100.0);
  EXPECT_THROW(q.commandRotorSpeeds({NAN, 0.0, 0.0, 0.0}), InvalidArgument);
}

TEST(QuadrotorDynamics, StepAdvancesExactlyAndIsDeterministic) {
  const QuadrotorParams p;
  auto fly = [&](Quadrotor& q) {
    q.reset(hoverState(p, Vec3(0, 0, 1)));
    double t = 0.0;
    for (int k = 0; k < 300; ++k) {
      const double dt = 0.0007 + 0.0031 * ((k * 7) % 5);  // irregular call sizes, some > 1 ms
      const double w = p.hoverRotorSpeedRadps();
      q.commandRotorSpeeds({w * (1.0 + 0.01 * std::sin(0.1 * k)), w, w * 1.001, w * (1.0 - 0.005 * std::cos(0.2 * k))});
      q.step(dt);
      t += dt;
    }
    return t;
  };
  Quadrotor a(p), b(p);
  const double t = fly(a);
  fly(b);
  EXPECT_NEAR(a.timeS(), t, 1e-12);
  const QuadrotorState sa = a.state(), sb = b.state();
  EXPECT_EQ(sa.p_W, sb.p_W);  // bit-identical
  EXPECT_EQ(sa.R_WB, sb.R_WB);
  EXPECT_EQ(sa.omega_B, sb.omega_B);
  EXPECT_GT((sa.p_W - Vec3(0, 0, 1)).norm(), 1e-3);  // it did move

  Quadrotor r(p);
  r.step(0.0125);
  EXPECT_EQ(r.numSubsteps(), 13u);  // ceil(12.5): equal sub-steps ≤ 1 ms
  r.step(0.002);
  EXPECT_EQ(r.numSubsteps(), 15u);
}

TEST(QuadrotorDynamics, TorqueFreeTumbleConservesAngularMomentum) {
  // Euler's equations: with no torque ω_B precesses (J is not isotropic) while the angular
  // momentum in W stays fixed. Without the gyroscopic term ω_B would stay constant and L_W
  // would turn with the body.
  const QuadrotorParams p;
  Quadrotor q(p);
  QuadrotorState s;
  s.omega_B = Vec3(0.3, 4.0, 2.0);
  q.reset(s);
  const Mat3 J = p.inertiaKgm2();
  const Vec3 L0 = J * s.omega_B;
  run(q, 1.0);
  const QuadrotorState e = q.state();
  const Vec3 L1 = e.R_WB * J * e.omega_B;
  EXPECT_LT((L1 - L0).norm() / L0.norm(), 2e-3);
  EXPECT_GT((e.omega_B - s.omega_B).norm(), 0.3);  // it did precess
}

TEST(QuadrotorDynamics, IndependentInstancesRunInParallelThreads) {
  // ODE is initialised once for the process and each thread allocates its own ODE data; the
  // results must not depend on the thread or on what runs next to it.
  const QuadrotorParams p;
  auto fly = [&p]() {
    Quadrotor q(p);
    q.setScene(TriangleMesh{});
    q.reset(hoverState(p, Vec3(0, 0, 1)));
    const double w = p.hoverRotorSpeedRadps();
    for (int k = 0; k < 2000; ++k) {
      q.commandRotorSpeeds({w * 1.01, w, w * (1.0 + 0.002 * std::sin(0.01 * k)), w});
      q.step(1e-3);
    }
    return q.state();
  };
  const QuadrotorState reference = fly();
  std::vector<QuadrotorState> results(4);
  std::vector<std::thread> threads;
  for (int i = 0; i < 4; ++i) threads.emplace_back([&, i] { results[i] = fly(); });
  for (std::thread& t : threads) t.join();
  for (const QuadrotorState& r : results) {
    EXPECT_EQ(r.p_W, reference.p_W);
    EXPECT_EQ(r.R_WB, reference.R_WB);
  }
  EXPECT_GT((reference.p_W - Vec3(0, 0, 1)).norm(), 0.01);
}

TEST(QuadrotorDynamics, FiveHundredHertzIsAllowedBelowIsNot) {
  QuadrotorSimConfig c;
  c.step_rate_hz = 500.0;
  EXPECT_NO_THROW(Quadrotor(QuadrotorParams{}, c));
  c.step_rate_hz = 400.0;
  const std::string msg = messageOf([&] { Quadrotor q(QuadrotorParams{}, c); });
  EXPECT_NE(msg.find("step_rate_hz"), std::string::npos) << msg;
  EXPECT_NE(msg.find("400"), std::string::npos) << msg;
}

TEST(QuadrotorDynamics, BadParametersAreRejectedByName) {
  QuadrotorParams p;
  p.time_constant_down_s = -0.1;
  const std::string msg = messageOf([&] { Quadrotor q(p); });
  EXPECT_NE(msg.find("time_constant_down_s"), std::string::npos) << msg;
  QuadrotorState s;
  s.rotor_speeds_radps[2] = 900.0;
  Quadrotor q;
  const std::string m2 = messageOf([&] { q.reset(s); });
  EXPECT_NE(m2.find("rotor_speeds_radps[2]"), std::string::npos) << m2;
  s = QuadrotorState{};
  s.R_WB(0, 0) = 2.0;
  EXPECT_THROW(q.reset(s), InvalidArgument);
  EXPECT_THROW(q.step(0.0), InvalidArgument);
}

// ------------------------------------------------------------------------------------------
// Collisions.

TriangleMesh boxRoom() {
  TriangleMesh m;
  m.addBox(Vec3(-5, -5, 0), Vec3(5, 5, 3), /*inward=*/true);
  return m;
}

QuadrotorSimConfig noAeroDrag() {
  QuadrotorSimConfig c;
  c.rotor_drag = false;
  c.rolling_moment = false;
  return c;
}

TEST(QuadrotorCollision, FlyingIntoAWallReportsContactAtTheRightTimeAndPlace) {
  const QuadrotorParams p;
  Quadrotor q(p, noAeroDrag());
  q.setScene(boxRoom());
  QuadrotorState s = hoverState(p, Vec3(3.0, 0.5, 1.5));
  s.v_W = Vec3(2.0, 0.0, 0.0);  // coasting at 2 m/s towards the wall x = 5
  q.reset(s);
  int calls = 0;
  while (q.step(1e-3) && calls < 2000) ++calls;
  ASSERT_TRUE(q.stopped());
  ASSERT_EQ(q.contacts().size(), 1u);
  const ContactEvent& e = q.contacts()[0];
  // The sphere (r = 0.3) touches when x = 4.7, i.e. t = 0.85 s; reported at the first 1 ms
  // sub-step past it.
  EXPECT_GT(e.t_s, 0.85);
  EXPECT_LE(e.t_s, 0.851 + 1e-9);
  EXPECT_NEAR(e.p_W.x(), 3.0 + 2.0 * e.t_s, 1e-9);
  EXPECT_GT(e.penetration_m, 0.0);
  EXPECT_LE(e.penetration_m, 0.002 + 1e-9);
  EXPECT_NEAR((e.point_W - Vec3(5.0, 0.5, 1.5)).norm(), 0.0, 1e-6);
  EXPECT_NEAR((e.normal_W - Vec3(-1, 0, 0)).norm(), 0.0, 1e-9);
  EXPECT_NEAR(e.v_W.x(), 2.0, 1e-9);
  // The run has ended: time stopped at the contact and stays there.
  EXPECT_DOUBLE_EQ(q.timeS(), e.t_s);
  EXPECT_FALSE(q.step(1e-3));
  EXPECT_DOUBLE_EQ(q.timeS(), e.t_s);
}

TEST(QuadrotorCollision, CornerContactPointIsTheNearestSurface) {
  // Diagonal flight into the floor-wall edge region: the nearest point is on the floor.
  const QuadrotorParams p;
  Quadrotor q(p, noAeroDrag());
  q.setScene(boxRoom());
  QuadrotorState s = hoverState(p, Vec3(0.0, 0.0, 1.0));
  s.v_W = Vec3(1.0, 0.0, -1.0);
  q.reset(s);
  while (q.step(1e-3)) {
  }
  ASSERT_EQ(q.contacts().size(), 1u);
  const ContactEvent& e = q.contacts()[0];
  EXPECT_NEAR(e.t_s, 0.7, 0.0011);  // z = 1 - t reaches 0.3
  EXPECT_NEAR(e.point_W.z(), 0.0, 1e-6);
  EXPECT_NEAR(e.point_W.x(), e.p_W.x(), 1e-6);
  EXPECT_NEAR((e.normal_W - Vec3::UnitZ()).norm(), 0.0, 1e-9);
}

TEST(QuadrotorCollision, NoContactWhenClear) {
  const QuadrotorParams p;
  Quadrotor q(p, noAeroDrag());
  q.setScene(boxRoom());
  // Coasting along the wall 0.35 m from it (5 cm more than the radius), 3 s at 2 m/s.
  QuadrotorState s = hoverState(p, Vec3(4.65, -3.0, 1.5));
  s.v_W = Vec3(0.0, 2.0, 0.0);
  q.reset(s);
  double min_clearance = 1e9;
  for (int k = 0; k < 3000; ++k) {
    ASSERT_TRUE(q.step(1e-3)) << "stopped at t = " << q.timeS();
    min_clearance = std::min(min_clearance, q.distanceToScene(q.state().p_W, 1.0));
  }
  EXPECT_TRUE(q.contacts().empty());
  EXPECT_FALSE(q.inContact());
  EXPECT_NEAR(min_clearance, 0.35, 1e-6);
}

TEST(QuadrotorCollision, WithoutStopEveryEntryIsOneEvent) {
  const QuadrotorParams p;
  QuadrotorSimConfig c = noAeroDrag();
  c.stop_on_contact = false;
  Quadrotor q(p, c);
  q.setScene(boxRoom());
  QuadrotorState s = hoverState(p, Vec3(4.6, 0.0, 1.5));
  s.v_W = Vec3(0.5, 0.0, 0.0);  // enters at t = 0.2 s and keeps going (no contact response)
  q.reset(s);
  run(q, 0.5);
  EXPECT_FALSE(q.stopped());
  ASSERT_EQ(q.contacts().size(), 1u);
  EXPECT_NEAR(q.contacts()[0].t_s, 0.2, 0.0011);
  EXPECT_TRUE(q.inContact());
}

TEST(QuadrotorCollision, DistanceToSceneMatchesTheAnalyticBoxWorld) {
  // Room with solid boxes: the grid query over the mesh must agree with BoxWorld's exact
  // distance at random free points (capped at the query range).
  Aabb room{Vec3(-6, -4, 0), Vec3(6, 4, 3)};
  BoxWorld world(room);
  TriangleMesh mesh;
  mesh.addBox(room.min_W, room.max_W, true);
  const Aabb solids[] = {{Vec3(-2, -1, 0), Vec3(-1, 1, 2)}, {Vec3(2, 1, 0), Vec3(3.5, 2.5, 3)},
                         {Vec3(0, -3, 1), Vec3(0.5, -2, 1.4)}};
  for (const Aabb& b : solids) {
    world.addSolid(b);
    mesh.addBox(b.min_W, b.max_W, false);
  }
  Quadrotor q;
  q.setScene(mesh);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> ux(-6.5, 6.5), uy(-4.5, 4.5), uz(-0.5, 3.5);
  int checked = 0;
  for (int k = 0; k < 4000; ++k) {
    const Vec3 pt(ux(rng), uy(rng), uz(rng));
    if (!world.isFreeSpace(pt)) continue;
    const double expect = std::min(world.distanceToSurface(pt), 0.8);
    ASSERT_NEAR(q.distanceToScene(pt, 0.8), expect, 1e-5) << pt.transpose();
    ++checked;
  }
  EXPECT_GT(checked, 2000);
  // Far outside the mesh bounds nothing is within range.
  EXPECT_EQ(q.distanceToScene(Vec3(100, 0, 0), 0.5), 0.5);
}

TEST(QuadrotorCollision, ClosestPointOnTriangleBeatsEverySample) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0), b(0.0, 1.0);
  for (int trial = 0; trial < 200; ++trial) {
    const Vec3 A(u(rng), u(rng), u(rng)), B(u(rng), u(rng), u(rng)), C(u(rng), u(rng), u(rng));
    const Vec3 P = 2.0 * Vec3(u(rng), u(rng), u(rng));
    const Vec3 Q = closestPointOnTriangle(P, A, B, C);
    // Q lies in the triangle: its barycentric coordinates are within [0, 1].
    Eigen::Matrix<double, 3, 2> M;
    M << B - A, C - A;
    const Eigen::Vector2d bc = M.colPivHouseholderQr().solve(Q - A);
    EXPECT_LT((M * bc + A - Q).norm(), 1e-9);
    EXPECT_GE(bc.x(), -1e-9);
    EXPECT_GE(bc.y(), -1e-9);
    EXPECT_LE(bc.sum(), 1.0 + 1e-9);
    const double dq = (P - Q).norm();
    for (int k = 0; k < 300; ++k) {
      double s = b(rng), t = b(rng);
      if (s + t > 1.0) s = 1.0 - s, t = 1.0 - t;
      ASSERT_LE(dq, (P - (A + s * (B - A) + t * (C - A))).norm() + 1e-12);
    }
  }
}

}  // namespace
}  // namespace voxplore::sim
