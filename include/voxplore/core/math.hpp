// Angle constants and wrapping shared by every component.
#pragma once

#include <cmath>

namespace voxplore {

inline constexpr double kPi = 3.14159265358979323846;
inline constexpr double kTwoPi = 2.0 * kPi;

/// The angle a (rad) wrapped to [-π, π] (π itself maps to -π; π comes out only by rounding
/// of angles just below it). A function of a alone, so wrapped yaws replay exactly.
inline double wrapPi(double a) {
  a = std::fmod(a + kPi, kTwoPi);
  if (a < 0) a += kTwoPi;
  return a - kPi;
}

}  // namespace voxplore
