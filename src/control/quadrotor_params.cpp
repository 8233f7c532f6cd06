#include "voxplore/control/quadrotor_params.hpp"

#include <cmath>
#include <sstream>

#include "voxplore/core/error.hpp"
#include "voxplore/core/validation.hpp"

namespace voxplore {
namespace {

template <typename T>
[[noreturn]] void bad(const char* field, const T& value, const char* allowed) {
  std::ostringstream os;
  os << "quadrotor." << field << " = " << value << " is out of range; allowed: " << allowed;
  throw InvalidArgument(os.str());
}

}  // namespace

Mat3 QuadrotorParams::inertiaKgm2() const {
  const double r = rotor_mass_kg * arm_length_m * arm_length_m;
  return Vec3(body_inertia_kgm2.x() + 2.0 * r, body_inertia_kgm2.y() + 2.0 * r, body_inertia_kgm2.z() + 4.0 * r)
      .asDiagonal();
}

Vec3 QuadrotorParams::rotorPosition_B(int i) const {
  switch (i) {
    case 0: return Vec3(arm_length_m, 0.0, 0.0);
    case 1: return Vec3(0.0, arm_length_m, 0.0);
    case 2: return Vec3(-arm_length_m, 0.0, 0.0);
    case 3: return Vec3(0.0, -arm_length_m, 0.0);
    default: bad("rotor index", i, "0 .. 3");
  }
}

double QuadrotorParams::hoverRotorSpeedRadps() const {
  return std::sqrt(massKg() * gravity_mps2 / (kNumRotors * motor_constant));
}

double QuadrotorParams::maxThrustN() const {
  return kNumRotors * motor_constant * max_rotor_speed_radps * max_rotor_speed_radps;
}

void QuadrotorParams::validate() const {
  const char* q = "quadrotor";
  requireInRangeOpenLow(q, "body_mass_kg", body_mass_kg, 0.0, 1000.0, "kg");
  requireInRange(q, "rotor_mass_kg", rotor_mass_kg, 0.0, 100.0, "kg");
  for (int a = 0; a < 3; ++a)
    if (!(body_inertia_kgm2[a] > 0.0 && body_inertia_kgm2[a] <= 1000.0))
      bad("body_inertia_kgm2", body_inertia_kgm2.transpose(), "each diagonal entry in (0, 1000] kg m^2");
  {
    // A real mass distribution has I_a + I_b ≥ I_c for every permutation.
    const Vec3 I = body_inertia_kgm2;
    const double slack = 1e-9 * I.sum();
    if (I.x() + I.y() < I.z() - slack || I.y() + I.z() < I.x() - slack || I.z() + I.x() < I.y() - slack)
      bad("body_inertia_kgm2", I.transpose(), "principal moments satisfying the triangle inequality");
  }
  requireInRangeOpenLow(q, "arm_length_m", arm_length_m, 0.0, 10.0, "m");
  requireInRangeOpenLow(q, "motor_constant", motor_constant, 0.0, 1.0, "N/(rad/s)^2");
  requireInRangeOpenLow(q, "moment_constant_m", moment_constant_m, 0.0, 1.0, "m");
  requireInRangeOpenLow(q, "time_constant_up_s", time_constant_up_s, 0.0, 1.0, "s");
  requireInRangeOpenLow(q, "time_constant_down_s", time_constant_down_s, 0.0, 1.0, "s");
  requireInRangeOpenLow(q, "max_rotor_speed_radps", max_rotor_speed_radps, 0.0, 1.0e5, "rad/s");
  requireInRange(q, "rotor_drag_coefficient", rotor_drag_coefficient, 0.0, 1.0, "N/((rad/s)(m/s))");
  requireInRange(q, "rolling_moment_coefficient", rolling_moment_coefficient, 0.0, 1.0, "N m/((rad/s)(m/s))");
  requireInRange(q, "linear_drag_coefficient", linear_drag_coefficient, 0.0, 1000.0, "N/(m/s)");
  requireInRangeOpenLow(q, "collision_radius_m", collision_radius_m, 0.0, 10.0, "m");
  requireInRangeOpenLow(q, "gravity_mps2", gravity_mps2, 0.0, 100.0, "m/s^2");
  const double thrust_to_weight = maxThrustN() / (massKg() * gravity_mps2);
  if (!(thrust_to_weight > 1.0)) {
    std::ostringstream os;
    os << "quadrotor.max_rotor_speed_radps = " << max_rotor_speed_radps << " gives a thrust-to-weight ratio of "
       << thrust_to_weight << "; allowed: a speed with thrust-to-weight > 1 (above "
       << hoverRotorSpeedRadps() << " rad/s)";
    throw InvalidArgument(os.str());
  }
}

}  // namespace voxplore
