// Control allocation of a "+" quadrotor: collective thrust and body torques ↔ rotor speeds.
//
// With f_i = k_f ω_i², arm l, moment constant k_m and the layout and sign conventions of
// quadrotor_params.hpp (0 front, 1 left, 2 back, 3 right; front/back cw, left/right ccw):
//
//   T   =  f0 + f1 + f2 + f3
//   τ_x =  l (f1 - f3)              (left rotor up rolls the left side up: +x in FLU)
//   τ_y =  l (f2 - f0)              (front rotor up raises the nose: -y in FLU)
//   τ_z =  k_m (f0 - f1 + f2 - f3)  (each rotor's drag torque is -s_i k_m f_i)
//
// This 4×4 map is invertible in closed form; the inverse gives squared speeds, which are
// clamped to [0, ω_max²] when the wrench is out of reach, and the clamp is reported.
#pragma once

#include <array>

#include "voxplore/control/quadrotor_params.hpp"

namespace voxplore {

using RotorSpeeds = std::array<double, QuadrotorParams::kNumRotors>;  ///< rad/s, unsigned, rotor order 0..3

/// Collective thrust along +z_B and torque about the CoM in B.
struct Wrench {
  double thrust_N = 0.0;
  Vec3 torque_B_Nm = Vec3::Zero();
};

struct MixerResult {
  RotorSpeeds rotor_speeds_radps{};  ///< clamped to [0, ω_max], what to command
  RotorSpeeds squared_unclamped{};   ///< ω_i² before clamping ((rad/s)²; negative = impossible thrust)
  std::array<bool, QuadrotorParams::kNumRotors> rotor_saturated{};  ///< this rotor was clamped
  bool saturated = false;            ///< any rotor was clamped: the delivered wrench differs
  Wrench achieved;                   ///< the wrench the clamped speeds produce
};

class Mixer {
 public:
  /// Validates params (throws InvalidArgument).
  explicit Mixer(const QuadrotorParams& params);

  /// Inverse allocation; never throws. Non-finite inputs give all rotors 0 and saturated.
  MixerResult speedsFromWrench(const Wrench& wrench) const;

  /// Forward allocation: the wrench produced by the given (unsigned) rotor speeds.
  Wrench wrenchFromSpeeds(const RotorSpeeds& speeds_radps) const;

  const QuadrotorParams& params() const { return params_; }

 private:
  QuadrotorParams params_;
  double max_speed_sq_ = 0.0;
};

}  // namespace voxplore
