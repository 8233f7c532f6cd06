// Simulated quadrotor: rigid-body dynamics integrated with ODE (Open Dynamics Engine), four
// rotors with first-order motor lag, rotor drag and rolling moments, gravity, linear drag, and
// a collision sphere tested against the scene's triangle mesh (DESIGN §5).
//
// Frames and units (DESIGN §3): world W x forward, y left, z up; body B FLU at the centre of
// mass; SI units. Rotor order, layout and sign conventions: voxplore/control/quadrotor_params.hpp.
//
// The simulator advances in fixed internal steps (default 1 kHz); step(dt) advances by exactly
// dt, splitting it into equal sub-steps no longer than the internal step. Rotor commands are
// held constant over a call (zero-order hold, as a flight controller's ESC output is). The
// same inputs give bit-identical trajectories.
//
// Not thread-safe per instance; separate instances may run in separate threads (ODE is
// initialised once per process, each instance steps its own ODE world). A moved-from instance
// may only be destroyed or assigned to.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "voxplore/recon/triangle_mesh.hpp"
#include "voxplore/control/geometric_controller.hpp"
#include "voxplore/control/mixer.hpp"
#include "voxplore/control/quadrotor_params.hpp"

namespace voxplore::sim {

struct QuadrotorSimConfig {
  double step_rate_hz = 1000.0;  ///< internal fixed step rate, [500, 1e6] Hz
  bool motor_lag = true;         ///< first-order lag (τ_up / τ_down); off: rotors follow commands instantly
  bool rotor_drag = true;        ///< per-rotor drag -c_d ω v_⊥ at each hub (Faessler 2018 eq. 3)
  bool rolling_moment = true;    ///< per-rotor rolling moment -s_i c_r ω v_⊥ (RotorS motor model)
  bool linear_drag = true;       ///< fuselage drag -c v_W (params.linear_drag_coefficient)
  bool gravity = true;
  /// Steady wind, m/s in W: the rotor and fuselage drag act on the velocity relative to the air.
  Vec3 wind_W = Vec3::Zero();
  bool stop_on_contact = true;   ///< a contact ends the run: step() stops at the contact sub-step
  /// Edge of the collision grid's cells, m; 0 picks max(1 m, 2 × collision radius).
  double collision_cell_m = 0.0;

  /// Throws InvalidArgument naming the field, its value and the allowed range.
  void validate() const;
};

struct QuadrotorState {
  Vec3 p_W = Vec3::Zero();        ///< centre of mass, m
  Vec3 v_W = Vec3::Zero();        ///< m/s
  Mat3 R_WB = Mat3::Identity();   ///< attitude
  Vec3 omega_B = Vec3::Zero();    ///< body angular velocity in B, rad/s
  RotorSpeeds rotor_speeds_radps{};  ///< actual (lagged) rotor speeds

  Eigen::Quaterniond q_WB() const { return Eigen::Quaterniond(R_WB); }
  /// The part a controller tracks from.
  MultirotorState multirotor() const { return MultirotorState{p_W, v_W, R_WB, omega_B}; }
};

/// The collision sphere started touching the scene.
struct ContactEvent {
  double t_s = 0.0;                ///< sim time of the first sub-step with penetration
  Vec3 p_W = Vec3::Zero();         ///< vehicle centre at that time
  Vec3 v_W = Vec3::Zero();         ///< vehicle velocity at that time
  Vec3 point_W = Vec3::Zero();     ///< closest point of the mesh to the centre
  Vec3 normal_W = Vec3::Zero();    ///< unit vector from point_W towards the centre
  double penetration_m = 0.0;      ///< collision radius minus centre-to-mesh distance (> 0)
  std::size_t triangle = 0;        ///< index of the mesh triangle holding point_W
};

class Quadrotor {
 public:
  /// Validates params and config (throws InvalidArgument). Starts at rest at the origin,
  /// level, rotors stopped, t = 0, no scene.
  explicit Quadrotor(const QuadrotorParams& params = QuadrotorParams::hummingbird(),
                     const QuadrotorSimConfig& config = {});
  ~Quadrotor();
  Quadrotor(Quadrotor&&) noexcept;
  Quadrotor& operator=(Quadrotor&&) noexcept;
  Quadrotor(const Quadrotor&) = delete;
  Quadrotor& operator=(const Quadrotor&) = delete;

  /// Scene for collisions (a copy is indexed in a uniform grid). Validates the mesh. An empty
  /// mesh means no collisions.
  void setScene(const TriangleMesh& scene_W);

  /// Sets the full state (rotor commands := the given rotor speeds) and the clock; clears the
  /// contact history and the stop flag. Throws InvalidArgument on a non-finite value, a
  /// rotation that is not orthonormal or a rotor speed outside [0, max].
  void reset(const QuadrotorState& state, double t_s = 0.0);

  /// Rotor speed commands, rad/s; clamped to [0, max_rotor_speed] (the ESC limit). Throws
  /// InvalidArgument on a non-finite command.
  void commandRotorSpeeds(const RotorSpeeds& command_radps);
  const RotorSpeeds& rotorCommands() const;

  /// Advances by exactly dt_s (> 0, finite; else InvalidArgument). Returns false when the run
  /// is stopped: a contact happened with stop_on_contact (time stops at that sub-step), or it
  /// had already stopped (then nothing advances).
  bool step(double dt_s);

  QuadrotorState state() const;
  double timeS() const;
  std::uint64_t numSubsteps() const;  ///< since the last reset

  /// Contacts since the last reset, in time order; one event per entry into contact.
  const std::vector<ContactEvent>& contacts() const;
  bool inContact() const;  ///< the sphere penetrates the scene now
  bool stopped() const;

  /// Distance from p_W to the scene mesh, capped at max_distance_m (> 0): exact when below it.
  double distanceToScene(const Vec3& p_W, double max_distance_m) const;

  const QuadrotorParams& params() const;
  const QuadrotorSimConfig& config() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace voxplore::sim
