#include "sim/vehicle/quadrotor.hpp"
#include "sim/world/triangle_grid.hpp"

#include <ode/ode.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <sstream>
#include <string>

#include "voxplore/core/error.hpp"

namespace voxplore::sim {
namespace {

template <typename T>
[[noreturn]] void bad(const char* field, const T& value, const char* allowed) {
  std::ostringstream os;
  os << field << " = " << value << " is out of range; allowed: " << allowed;
  throw InvalidArgument(os.str());
}

// ---------------------------------------------------------------------------------------------
// ODE library lifetime. dInitODE2 must run once before any ODE call and dCloseODE once after
// the last. A function-local static is initialised exactly once even when several threads
// construct simulators at the same time (C++11 magic statics); every simulator holds a
// shared_ptr to it, so dCloseODE runs after the last simulator is gone, even one destroyed
// during static destruction.
class OdeLibrary {
 public:
  static std::shared_ptr<OdeLibrary> acquire() {
    static const std::shared_ptr<OdeLibrary> library(new OdeLibrary());
    attachThisThread();
    return library;
  }

  // ODE keeps per-thread data (collision caches, allocators); every thread that calls ODE must
  // allocate it first. Cheap after the first call on a thread.
  static void attachThisThread() {
    thread_local bool attached = false;
    if (!attached) {
      if (!dAllocateODEDataForThread(dAllocateMaskAll)) throw Error("ODE: per-thread data allocation failed");
      attached = true;
    }
  }

  ~OdeLibrary() { dCloseODE(); }
  OdeLibrary(const OdeLibrary&) = delete;
  OdeLibrary& operator=(const OdeLibrary&) = delete;

 private:
  OdeLibrary() {
    if (!dInitODE2(0)) throw Error("ODE: dInitODE2 failed");
  }
};

// ---------------------------------------------------------------------------------------------
// Collision: sphere against the scene triangles.
//
// The vehicle is a sphere and a contact ends the run, so no contact response is needed, only
// the exact centre-to-mesh distance. A uniform grid of triangle lists over the mesh bounds
// answers "all triangles within r of p" by visiting the few cells the sphere's box overlaps;
// a triangle is listed in every cell its bounding box overlaps and whose box its plane cuts
// (a conservative test: any cell holding a point of the triangle passes it).


Vec3 toVec3(const dReal* v) { return Vec3(v[0], v[1], v[2]); }

}  // namespace


void QuadrotorSimConfig::validate() const {
  if (!(step_rate_hz >= 500.0 && step_rate_hz <= 1.0e6)) bad("quadrotor_sim.step_rate_hz", step_rate_hz, "[500, 1e6] Hz");
  if (!(collision_cell_m == 0.0 || (collision_cell_m >= 0.01 && collision_cell_m <= 1000.0)))
    bad("quadrotor_sim.collision_cell_m", collision_cell_m, "0 (automatic) or [0.01, 1000] m");
  if (!wind_W.allFinite() || wind_W.norm() > 30.0) bad("quadrotor_sim.wind_W", wind_W.norm(), "a finite wind of at most 30 m/s");
}

// ---------------------------------------------------------------------------------------------
struct Quadrotor::Impl {
  QuadrotorParams params;
  QuadrotorSimConfig config;
  std::shared_ptr<OdeLibrary> ode;
  dWorldID world = nullptr;
  dBodyID body = nullptr;
  dThreadingImplementationID threading = nullptr;
  Mat3 inertia;
  Vec3 rotor_pos_B[QuadrotorParams::kNumRotors];
  RotorSpeeds speeds{};
  RotorSpeeds commands{};
  double t = 0.0;
  std::uint64_t substeps = 0;
  TriangleGrid grid;
  std::vector<ContactEvent> contacts;
  bool in_contact = false;
  bool stopped = false;

  Impl(const QuadrotorParams& p, const QuadrotorSimConfig& c) : params(p), config(c) {
    params.validate();
    config.validate();
    ode = OdeLibrary::acquire();
    inertia = params.inertiaKgm2();
    for (int i = 0; i < QuadrotorParams::kNumRotors; ++i) rotor_pos_B[i] = params.rotorPosition_B(i);
    world = dWorldCreate();
    // Without an implementation of its own, every world steps through ODE's one global
    // self-threaded implementation, which breaks (internal assertion) when two worlds step at
    // the same time in different threads; one per world makes instances independent.
    threading = dThreadingAllocateSelfThreadedImplementation();
    if (threading == nullptr) {
      dWorldDestroy(world);
      throw Error("ODE: could not allocate a threading implementation");
    }
    dWorldSetStepThreadingImplementation(world, dThreadingImplementationGetFunctions(threading), threading);
    dWorldSetGravity(world, 0.0, 0.0, config.gravity ? -params.gravity_mps2 : 0.0);
    // A free-flying body must never be put to sleep or damped by the engine.
    dWorldSetAutoDisableFlag(world, 0);
    dWorldSetLinearDamping(world, 0.0);
    dWorldSetAngularDamping(world, 0.0);
    body = dBodyCreate(world);
    dMass m;
    dMassSetZero(&m);
    // Body frame at the CoM (ODE requires the CoM at the body origin).
    dMassSetParameters(&m, params.massKg(), 0.0, 0.0, 0.0, inertia(0, 0), inertia(1, 1), inertia(2, 2), 0.0, 0.0,
                       0.0);
    dBodySetMass(body, &m);
    dBodySetGyroscopicMode(body, 1);
  }

  ~Impl() {
    if (world != nullptr) {
      dWorldSetStepThreadingImplementation(world, nullptr, nullptr);  // unassign before freeing
      dWorldDestroy(world);  // also destroys the body
    }
    if (threading != nullptr) dThreadingFreeImplementation(threading);
  }

  void setOdeState(const Vec3& p, const Eigen::Quaterniond& q, const Vec3& v, const Vec3& w_W) {
    dBodySetPosition(body, p.x(), p.y(), p.z());
    const dReal qd[4] = {q.w(), q.x(), q.y(), q.z()};  // ODE order: w, x, y, z
    dBodySetQuaternion(body, qd);
    dBodySetLinearVel(body, v.x(), v.y(), v.z());
    dBodySetAngularVel(body, w_W.x(), w_W.y(), w_W.z());
  }

  Eigen::Quaterniond quaternion() const {
    const dReal* q = dBodyGetQuaternion(body);
    return Eigen::Quaterniond(q[0], q[1], q[2], q[3]);
  }

  // First-order motor lag ω̇ = (ω_cmd - ω)/τ with τ_up when speeding up and τ_down when
  // slowing down (RotorS motor model). Integrated exactly over the sub-step for the held
  // command: the branch cannot change within a sub-step because ω approaches ω_cmd
  // monotonically.
  void updateMotors(double h) {
    for (int i = 0; i < QuadrotorParams::kNumRotors; ++i) {
      if (!config.motor_lag) {
        speeds[i] = commands[i];
        continue;
      }
      const double tau = commands[i] > speeds[i] ? params.time_constant_up_s : params.time_constant_down_s;
      speeds[i] = commands[i] + (speeds[i] - commands[i]) * std::exp(-h / tau);
    }
  }

  // Forces and torques of the rotors in B plus the fuselage drag in W, from the state at the
  // start of the sub-step and the rotor speeds over it.
  void applyForces(const Mat3& R_WB, const Vec3& v_W, const Vec3& w_B) {
    Vec3 force_B = Vec3::Zero(), torque_B = Vec3::Zero();
    const Vec3 v_air_W = v_W - config.wind_W;  // the drag acts on the velocity through the air
    const Vec3 v_B = R_WB.transpose() * v_air_W;
    for (int i = 0; i < QuadrotorParams::kNumRotors; ++i) {
      const double w = speeds[i];
      const double f = params.motor_constant * w * w;
      const Vec3& r = rotor_pos_B[i];
      const int s = QuadrotorParams::rotorSpinDirection(i);
      force_B.z() += f;
      torque_B += r.cross(Vec3(0.0, 0.0, f));
      torque_B.z() += -s * params.moment_constant_m * f;  // drag torque opposes the spin
      if (config.rotor_drag || config.rolling_moment) {
        // Hub velocity in the rotor plane (the rotor axis is z_B).
        Vec3 v_hub = v_B + w_B.cross(r);
        v_hub.z() = 0.0;
        if (config.rotor_drag) {
          const Vec3 drag = -params.rotor_drag_coefficient * w * v_hub;
          force_B += drag;
          torque_B += r.cross(drag);
        }
        // The advancing blade lifts more: a ccw rotor moving along +x rolls its right side up.
        if (config.rolling_moment) torque_B += -s * params.rolling_moment_coefficient * w * v_hub;
      }
    }
    dBodyAddRelForce(body, force_B.x(), force_B.y(), force_B.z());
    dBodyAddRelTorque(body, torque_B.x(), torque_B.y(), torque_B.z());
    if (config.linear_drag && params.linear_drag_coefficient > 0.0) {
      const Vec3 drag_W = -params.linear_drag_coefficient * v_air_W;
      dBodyAddForce(body, drag_W.x(), drag_W.y(), drag_W.z());
    }
  }

  // One fixed sub-step. ODE's dWorldStep integrates Newton–Euler (velocity update including the
  // gyroscopic term) and then moves the body with the new velocity (semi-implicit Euler), which
  // is only first-order in position: a 1 s free fall at 1 kHz would end g h t / 2 ≈ 4.9 mm too
  // low. Forces are constant over the sub-step (zero-order hold), so the exact translation is
  // x + h v + h²/2 a = x + h (v_n + v_{n+1})/2: the pose is re-set from the average of the old
  // and new velocities (trapezoidal kinematics), exact for a constant force and second order in
  // general; the rotation uses the average angular velocity the same way.
  void substep(double h) {
    const Vec3 p0 = toVec3(dBodyGetPosition(body));
    const Vec3 v0 = toVec3(dBodyGetLinearVel(body));
    const Vec3 w0_W = toVec3(dBodyGetAngularVel(body));  // ODE stores ω in W
    const Eigen::Quaterniond q0 = quaternion();
    const Mat3 R0 = q0.toRotationMatrix();
    updateMotors(h);
    applyForces(R0, v0, R0.transpose() * w0_W);
    dWorldStep(world, h);
    const Vec3 v1 = toVec3(dBodyGetLinearVel(body));
    const Vec3 w1_W = toVec3(dBodyGetAngularVel(body));
    const Vec3 p1 = p0 + 0.5 * h * (v0 + v1);
    const Vec3 w_mid = 0.5 * (w0_W + w1_W);
    const double angle = w_mid.norm() * h;
    Eigen::Quaterniond q1 = q0;
    if (angle > 0.0) q1 = Eigen::Quaterniond(Eigen::AngleAxisd(angle, w_mid / w_mid.norm())) * q0;
    q1.normalize();
    setOdeState(p1, q1, v1, w1_W);
    t += h;
    ++substeps;
  }

  // Returns true if the sphere entered the scene in this sub-step.
  bool checkContact() {
    if (grid.empty()) return false;
    const Vec3 p = toVec3(dBodyGetPosition(body));
    const double r = params.collision_radius_m;
    const NearestHit hit = grid.nearest(p, r);
    const bool touching = hit.distance < r;
    const bool entered = touching && !in_contact;
    in_contact = touching;
    if (!entered) return false;
    ContactEvent e;
    e.t_s = t;
    e.p_W = p;
    e.v_W = toVec3(dBodyGetLinearVel(body));
    e.point_W = hit.point;
    e.normal_W = hit.distance > 0.0 ? Vec3((p - hit.point) / hit.distance) : grid.triangleNormal(hit.triangle);
    e.penetration_m = r - hit.distance;
    e.triangle = hit.triangle;
    contacts.push_back(e);
    return true;
  }
};

Quadrotor::Quadrotor(const QuadrotorParams& params, const QuadrotorSimConfig& config)
    : impl_(std::make_unique<Impl>(params, config)) {
  reset(QuadrotorState{});
}

Quadrotor::~Quadrotor() = default;
Quadrotor::Quadrotor(Quadrotor&&) noexcept = default;
Quadrotor& Quadrotor::operator=(Quadrotor&&) noexcept = default;

void Quadrotor::setScene(const TriangleMesh& scene_W) {
  scene_W.validate();
  const double cell = impl_->config.collision_cell_m > 0.0 ? impl_->config.collision_cell_m
                                                             : std::max(1.0, 2.0 * impl_->params.collision_radius_m);
  impl_->grid.build(scene_W, cell);
}

void Quadrotor::reset(const QuadrotorState& s, double t_s) {
  if (!s.p_W.allFinite()) bad("quadrotor state p_W", s.p_W.transpose(), "finite coordinates");
  if (!s.v_W.allFinite()) bad("quadrotor state v_W", s.v_W.transpose(), "finite coordinates");
  if (!s.omega_B.allFinite()) bad("quadrotor state omega_B", s.omega_B.transpose(), "finite coordinates");
  Transform T = Transform::Identity();
  T.linear() = s.R_WB;
  const std::string err = rigidTransformError(T, 1e-6);
  if (!err.empty()) throw InvalidArgument("quadrotor state R_WB is not a rotation: " + err);
  for (int i = 0; i < QuadrotorParams::kNumRotors; ++i)
    if (!(s.rotor_speeds_radps[i] >= 0.0 && s.rotor_speeds_radps[i] <= impl_->params.max_rotor_speed_radps))
      bad(("quadrotor state rotor_speeds_radps[" + std::to_string(i) + "]").c_str(), s.rotor_speeds_radps[i],
          "[0, max_rotor_speed_radps]");
  if (!std::isfinite(t_s)) bad("quadrotor reset time t_s", t_s, "a finite time");
  OdeLibrary::attachThisThread();
  const Eigen::Quaterniond q = Eigen::Quaterniond(s.R_WB).normalized();
  impl_->setOdeState(s.p_W, q, s.v_W, q.toRotationMatrix() * s.omega_B);
  impl_->speeds = s.rotor_speeds_radps;
  impl_->commands = s.rotor_speeds_radps;
  impl_->t = t_s;
  impl_->substeps = 0;
  impl_->contacts.clear();
  impl_->in_contact = false;
  impl_->stopped = false;
}

void Quadrotor::commandRotorSpeeds(const RotorSpeeds& cmd) {
  for (int i = 0; i < QuadrotorParams::kNumRotors; ++i) {
    if (!std::isfinite(cmd[i]))
      bad(("quadrotor rotor command " + std::to_string(i)).c_str(), cmd[i], "a finite speed in rad/s");
    impl_->commands[i] = std::clamp(cmd[i], 0.0, impl_->params.max_rotor_speed_radps);
  }
}

const RotorSpeeds& Quadrotor::rotorCommands() const { return impl_->commands; }

bool Quadrotor::step(double dt_s) {
  if (!(dt_s > 0.0 && std::isfinite(dt_s))) bad("quadrotor step dt_s", dt_s, "a finite duration > 0 s");
  Impl& m = *impl_;
  if (m.stopped) return false;
  OdeLibrary::attachThisThread();
  // Equal sub-steps no longer than the internal step; the tolerance keeps dt = k/rate exact.
  const double n_real = std::ceil(dt_s * m.config.step_rate_hz * (1.0 - 1e-12));
  const auto n = static_cast<std::uint64_t>(std::max(1.0, n_real));
  const double h = dt_s / static_cast<double>(n);
  for (std::uint64_t k = 0; k < n; ++k) {
    m.substep(h);
    if (m.checkContact() && m.config.stop_on_contact) {
      m.stopped = true;
      return false;
    }
  }
  return true;
}

QuadrotorState Quadrotor::state() const {
  QuadrotorState s;
  s.p_W = toVec3(dBodyGetPosition(impl_->body));
  s.v_W = toVec3(dBodyGetLinearVel(impl_->body));
  s.R_WB = impl_->quaternion().toRotationMatrix();
  s.omega_B = s.R_WB.transpose() * toVec3(dBodyGetAngularVel(impl_->body));
  s.rotor_speeds_radps = impl_->speeds;
  return s;
}

double Quadrotor::timeS() const { return impl_->t; }
std::uint64_t Quadrotor::numSubsteps() const { return impl_->substeps; }
const std::vector<ContactEvent>& Quadrotor::contacts() const { return impl_->contacts; }
bool Quadrotor::inContact() const { return impl_->in_contact; }
bool Quadrotor::stopped() const { return impl_->stopped; }

double Quadrotor::distanceToScene(const Vec3& p_W, double max_distance_m) const {
  if (!(max_distance_m > 0.0 && std::isfinite(max_distance_m)))
    bad("distanceToScene max_distance_m", max_distance_m, "a finite distance > 0 m");
  if (!p_W.allFinite()) bad("distanceToScene p_W", p_W.transpose(), "finite coordinates");
  return std::min(impl_->grid.nearest(p_W, max_distance_m).distance, max_distance_m);
}

const QuadrotorParams& Quadrotor::params() const { return impl_->params; }
const QuadrotorSimConfig& Quadrotor::config() const { return impl_->config; }

}  // namespace voxplore::sim
