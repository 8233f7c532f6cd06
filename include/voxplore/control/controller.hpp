// The controller interface: what every multirotor controller reads (the flat reference and
// the vehicle state) and what it commands. A controller commands either rotor speeds (the
// simulated vehicle, rotor-level flight controllers) or an attitude with a collective thrust
// (flight controllers whose inner loop is not ours, as on the thesis' real flights), so the
// simulator and the onboard binary hold a MultirotorController and never a specific one.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "voxplore/control/flat_reference.hpp"
#include "voxplore/control/mixer.hpp"
#include "voxplore/control/quadrotor_params.hpp"
#include "voxplore/core/time.hpp"

namespace voxplore {

/// Rigid-body state a controller tracks from (ground truth in SITL, an estimate onboard).
struct MultirotorState {
  Vec3 p_W = Vec3::Zero();            ///< CoM position, m
  Vec3 v_W = Vec3::Zero();            ///< CoM velocity, m/s
  Mat3 R_WB = Mat3::Identity();       ///< attitude: columns are x_B, y_B, z_B in W
  Vec3 omega_B = Vec3::Zero();        ///< body angular velocity in B, rad/s
};

/// One control tick's command.
struct MultirotorSetpoint {
  enum class Kind {
    kRotorSpeeds,     ///< rotor_speeds_radps
    kAttitudeThrust,  ///< R_WB_des, omega_B_des (feed-forward rates), thrust_N
  };
  enum class Status { kOk, kInvalidState, kInvalidReference };
  Kind kind = Kind::kRotorSpeeds;
  /// Not kOk: the inputs were not finite, and the command is a level hover.
  Status status = Status::kOk;
  RotorSpeeds rotor_speeds_radps{};   ///< rad/s, for kRotorSpeeds
  Mat3 R_WB_des = Mat3::Identity();   ///< desired attitude
  Vec3 omega_B_des = Vec3::Zero();    ///< desired body rates, rad/s
  double thrust_N = 0.0;              ///< collective thrust along z_B, N
};

/// The reference at a time ahead of now (the trajectory being flown, then its end held), for
/// controllers that look ahead.
using ReferencePreview = std::function<FlatReference(TimeNs t)>;

class MultirotorController {
 public:
  virtual ~MultirotorController() = default;
  virtual std::string name() const = 0;
  /// What update() commands, the same at every tick.
  virtual MultirotorSetpoint::Kind outputKind() const = 0;
  /// One control tick at time t (the caller's clock) with the reference and the state
  /// sampled then. Never throws: invalid inputs give a level hover flagged in `status`.
  virtual MultirotorSetpoint update(const FlatReference& reference, const MultirotorState& state, TimeNs t) = 0;
  /// Forgets any internal state (integrators, warm starts) before a new flight.
  virtual void reset() {}
  /// Where the reference is going: a controller that looks ahead (the NMPC) samples it over
  /// its horizon; without one it holds the reference of now. The others ignore it.
  virtual void setReferencePreview(ReferencePreview /*preview*/) {}
  /// Control ticks since the last reset that flew a fallback command instead of the
  /// controller's own (the NMPC's solver failed); 0 for a controller without one.
  virtual std::uint64_t fallbacks() const { return 0; }
  /// Fallback ticks in a row up to the last one (0 after a tick of the controller's own).
  virtual int consecutiveFallbacks() const { return 0; }
};

/// The controllers voxplore ships: "geometric" (GeometricController, rotor speeds) and "nmpc"
/// (NmpcController, attitude and thrust).
std::vector<std::string> builtinControllerNames();

/// Creates a built-in controller for the vehicle `params`. Throws InvalidArgument naming
/// `name` and listing the known controllers if it is unknown, or naming a bad parameter.
/// `settings` are the controller's own (the run config's controller_params; see
/// NmpcControllerConfig::fromParams); the geometric controller takes none.
std::unique_ptr<MultirotorController> createController(const std::string& name, const QuadrotorParams& params,
                                                       const std::map<std::string, std::string>& settings = {});

}  // namespace voxplore
