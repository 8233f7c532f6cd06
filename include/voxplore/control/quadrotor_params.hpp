// Physical parameters of a "+"-layout quadrotor, shared by the controller, the mixer and the
// simulator so that the model the controller inverts is the model the simulator integrates.
//
// Defaults are the RotorS "hummingbird" (AscTec Hummingbird model of ETH Zurich's RotorS
// simulator, rotors_description/urdf/hummingbird.xacro), the vehicle FLYBO flew (DESIGN §5).
//
// Frames (DESIGN §3): body B is FLU (x forward, y left, z up) at the centre of mass.
// Rotor layout, seen from above:
//
//              0 (front, +x_B, cw)
//   1 (left, +y_B, ccw)     3 (right, -y_B, ccw)
//              2 (back, -x_B, cw)
//
// Sign conventions (used everywhere in voxplore):
//  * rotor i produces thrust f_i = k_f ω_i² along +z_B, ω_i ≥ 0 is the unsigned speed;
//  * spin direction s_i = +1 for a rotor spinning counter-clockwise seen from above (its
//    angular velocity points along +z_B), -1 for clockwise;
//  * the aerodynamic drag torque a rotor exerts on the body opposes its spin:
//    τ_z,i = -s_i · k_m · f_i. A ccw rotor therefore yaws the body clockwise (-z_B); speeding
//    up the ccw pair (left, right) makes the yaw angle decrease.
#pragma once

#include <array>

#include "voxplore/core/pose.hpp"

namespace voxplore {

struct QuadrotorParams {
  static constexpr int kNumRotors = 4;

  double body_mass_kg = 0.68;              ///< airframe without rotors (RotorS base_link)
  double rotor_mass_kg = 0.009;            ///< each of the four rotors
  Vec3 body_inertia_kgm2 = Vec3(0.007, 0.007, 0.012);  ///< principal inertia of the airframe about the CoM (diagonal)
  double arm_length_m = 0.17;              ///< CoM to rotor hub
  double motor_constant = 8.54858e-06;     ///< k_f: thrust per squared speed, N/(rad/s)²
  double moment_constant_m = 0.016;        ///< k_m: |drag torque| = k_m · thrust, m
  double time_constant_up_s = 0.0125;      ///< first-order motor lag when speeding up
  double time_constant_down_s = 0.025;     ///< first-order motor lag when slowing down
  double max_rotor_speed_radps = 838.0;    ///< speed limit of every rotor
  /// Rotor drag (blade flapping / induced drag, Faessler 2018 eq. 3): force on a rotor hub
  /// -c_d · ω_i · v_⊥, v_⊥ = hub velocity in the rotor plane; N/((rad/s)·(m/s)).
  double rotor_drag_coefficient = 8.06428e-05;
  /// Rolling moment of a rotor moving edgewise: -s_i · c_r · ω_i · v_⊥ (RotorS motor model),
  /// N·m/((rad/s)·(m/s)).
  double rolling_moment_coefficient = 1e-6;
  /// Fuselage drag -c · v_W, N/(m/s). RotorS models none (rotor drag already damps the
  /// horizontal motion), hence 0; set it for a draggier airframe.
  double linear_drag_coefficient = 0.0;
  double collision_radius_m = 0.3;         ///< sphere used for collisions (DESIGN §8: mav radius)
  double gravity_mps2 = 9.81;              ///< magnitude of gravity along -z_W

  /// The RotorS hummingbird (the defaults above).
  static QuadrotorParams hummingbird() { return QuadrotorParams{}; }

  /// Total mass: airframe plus rotors.
  double massKg() const { return body_mass_kg + kNumRotors * rotor_mass_kg; }

  /// Inertia of the whole vehicle about the CoM: the airframe plus the rotors as point masses
  /// at the hubs (they add 2 m_r l² about x and y, 4 m_r l² about z).
  Mat3 inertiaKgm2() const;

  /// Hub position of rotor i in B (the "+" layout above).
  Vec3 rotorPosition_B(int i) const;

  /// s_i: +1 counter-clockwise seen from above (left, right), -1 clockwise (front, back).
  static int rotorSpinDirection(int i) { return (i % 2 == 0) ? -1 : +1; }

  /// Per-rotor speed that holds the vehicle in hover: sqrt(m g / (4 k_f)) (≈ 450 rad/s).
  double hoverRotorSpeedRadps() const;

  /// Largest collective thrust, all rotors at max speed, N.
  double maxThrustN() const;

  /// Throws InvalidArgument naming the field, its value and the allowed range; also rejects
  /// an inertia violating the triangle inequality and a thrust-to-weight ratio ≤ 1.
  void validate() const;
};

}  // namespace voxplore
