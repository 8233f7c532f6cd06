// SITL with the real onboard binary (voxplore-sim --onboard, docs/onboard.md): what the
// simulator exchanges with a separate voxplore-onboard, behind an interface so that the
// lockstep run does not depend on the transport (LCM: sim/sitl/lcm_onboard_link).
//
// The simulator publishes what the drone's drivers and flight controller would: odometry,
// depth frames and the vehicle's state, stamped on the clock now() reads; it flies the
// references it receives with its stand-in for the flight controller (the controller of the
// run), and holds where the vehicle is when they stop.
#pragma once

#include <string>

#include "voxplore/control/flat_reference.hpp"
#include "voxplore/core/camera.hpp"
#include "voxplore/core/depth_image.hpp"
#include "voxplore/core/time.hpp"

namespace voxplore::sim {

struct LinkReference {
  bool received = false;   ///< any reference so far
  bool command = false;    ///< false: the onboard commands nothing (KIND_NONE)
  FlatReference flat;
  TimeNs received_ns = 0;  ///< on now()'s clock
};

class OnboardLink {
 public:
  virtual ~OnboardLink() = default;
  /// The stamps' clock: the monotonic clock, which the two processes share; or, at a rate
  /// factor other than 1, simulated time as the last sendClock() set it.
  virtual TimeNs now() = 0;
  /// Simulated time `stamp` at `rate_factor` simulated seconds per wall second: published for
  /// an onboard binary on the simulator's clock (clock: sim).
  virtual void sendClock(TimeNs stamp, double rate_factor) = 0;
  virtual void sendOdometry(TimeNs stamp, const Transform& T_WB, const Vec3& v_W, const Vec3& omega_B) = 0;
  virtual void sendDepth(TimeNs stamp, const DepthImage& depth_m, const CameraConfig& camera) = 0;
  virtual void sendVehicle(TimeNs stamp, bool armed, bool landed) = 0;
  /// The newest reference received.
  virtual LinkReference reference() = 0;
  /// The onboard's mission state as it last reported it ("" before the first report).
  virtual std::string missionState() = 0;
  virtual std::string missionReason() = 0;
};

}  // namespace voxplore::sim
