// The full mission of a real flight and its failsafes (DESIGN §7, docs/onboard.md): the
// exploration Mission wrapped in what a drone needs around it.
//
//   PREFLIGHT ─start─► TAKEOFF ─► INIT_SPIN ─► EXPLORE ─► RETURN ─► LAND ─► LANDED
//                         └──────────┴────────────┴──────────┴──► HOLD (and back)
//   any state ─flight-controller link lost / ABORT─► ABORTED (nothing commanded)
//
// PREFLIGHT waits for the flight-controller link, odometry and depth streaming at their
// rates and the vehicle inside the geofence, and for the operator's START (or starts by
// itself with auto_start) once the vehicle is armed. TAKEOFF climbs to a low hover, where the
// Mission looks around, then to the start pose takeoff_height_m above the ground; INIT_SPIN
// is the Mission's 360° turn; EXPLORE its planning and flying. RETURN flies back to the start
// pose along a path through known free space that the caller plans (returnRequest →
// onReturnPath, like the Mission's planning requests), and LAND descends on the spot until
// the vehicle is down.
//
// Failsafes (each transition is kept with its reason, transitions()):
//   flight-controller link lost          → ABORTED: stop commanding (its own failsafe flies)
//   odometry stale (> odometry_timeout_s) or jumping (> odometry_jump_m between samples)
//                                        → HOLD; still bad after odometry_land_s → LAND
//   depth stale (> depth_timeout_s)      → HOLD (TAKEOFF, INIT_SPIN, EXPLORE); back: resume;
//                                          still stale after depth_return_s → RETURN (the map
//                                          it returns through is already built)
//   time budget spent, battery below battery_return_fraction → RETURN
//   battery below battery_land_fraction  → LAND
//   planner exception (onPlannerFault) or the Mission's repeated no-plan
//                                        → HOLD for planner_hold_s → RETURN
//   a thread stuck (onWatchdog)          → HOLD; stuck for watchdog_land_s → LAND
//   return path not found return_attempts times → LAND where it is
//   operator: START, PAUSE (→ HOLD), RESUME, RETURN, LAND, ABORT
// Every commanded reference is clamped into the geofence (the map box minus the radius; the
// floor is the box floor while taking off and landing).
//
// Like the Mission it owns no clock and no thread, and once constructed nothing throws: the
// caller passes the time of each call (one clock for stamps and ticks: the monotonic clock on
// the drone, simulated time in SITL).
#pragma once

#include <cstdint>
#include <deque>
#include <optional>
#include <string>
#include <vector>

#include "voxplore/mission/geofence.hpp"
#include "voxplore/mission/mission.hpp"

namespace voxplore {

struct FlightSupervisorConfig {
  MissionConfig exploration;        ///< the exploration mission (limits, radius, planner budget, ...)
  Vec3 box_min_W = Vec3(-10, -10, 0);  ///< the map box: the geofence is it minus the radius
  Vec3 box_max_W = Vec3(10, 10, 3);
  double takeoff_height_m = 1.0;    ///< start pose above the ground, [0.3, 20] m (DESIGN §7)
  double look_height_m = 0.4;       ///< the low hover where the Mission looks around, [0.1, takeoff_height_m] m
  double land_speed_mps = 0.3;      ///< descent, [0.05, 1] m/s
  double odometry_timeout_s = 0.2;  ///< odometry older than this is stale, [0.01, 5] s
  double odometry_jump_m = 0.5;     ///< a larger step between two samples is a jump, [0.05, 10] m
  double odometry_land_s = 2.0;     ///< HOLD this long on bad odometry, then LAND, [0, 60] s
  double depth_timeout_s = 1.0;     ///< depth older than this is stale, [0.05, 10] s
  double depth_return_s = 5.0;      ///< HOLD this long on stale depth, then RETURN, [0, 600] s
  double link_timeout_s = 0.5;      ///< no vehicle state for this long: link lost, [0.05, 10] s
  double time_budget_s = 1860.0;    ///< from take-off, then RETURN, [1, 86400] s (thesis: 31 min)
  double battery_return_fraction = 0.3;  ///< [0, 1]; a negative reading means unknown
  double battery_land_fraction = 0.15;   ///< [0, battery_return_fraction]
  double planner_hold_s = 1.0;      ///< HOLD after a planner failure, then RETURN, [0, 60] s
  double watchdog_land_s = 5.0;     ///< a thread stuck this long: LAND, [0, 600] s
  double recover_s = 1.0;           ///< a cleared cause stays clear this long before resuming, [0, 60] s
  int return_attempts = 3;          ///< return paths asked before landing in place, [1, 100]
  double landed_dwell_s = 1.0;      ///< down and still this long: LANDED, [0.1, 60] s
  double min_odometry_rate_hz = 20.0;  ///< PREFLIGHT: streaming at least this, [0, 1000] Hz
  double min_depth_rate_hz = 5.0;      ///< [0, 1000] Hz
  bool auto_start = false;          ///< leave PREFLIGHT without an operator START

  /// Throws InvalidArgument naming the field, its value and the allowed range (and the box).
  void validate() const;
};

enum class FlightState : std::int8_t {
  kPreflight = 0, kTakeoff = 1, kInitSpin = 2, kExplore = 3, kReturn = 4, kLand = 5, kHold = 6,
  kLanded = 7, kAborted = 8,
};
/// "preflight", "takeoff", "init-spin", "explore", "return", "land", "hold", "landed", "aborted".
const char* flightStateName(FlightState state);

enum class OperatorCommand : std::int8_t { kStart = 1, kPause = 2, kResume = 3, kReturn = 4, kLand = 5, kAbort = 6 };
const char* operatorCommandName(OperatorCommand command);

struct CommandAck {
  bool accepted = false;
  std::string result;  ///< what was done, or why not
};

/// What the flight controller link reports.
struct VehicleStatus {
  bool link_ok = false;   ///< its heartbeats arrive
  bool armed = false;
  bool landed = false;    ///< its land detector
  double battery_fraction = -1.0;  ///< [0, 1]; negative: unknown
  /// It flies the companion's setpoints (PX4 OFFBOARD, ArduPilot GUIDED, the stand-in always).
  /// Leaving that mode in flight is the pilot (or its own failsafe) taking over.
  bool in_control = true;
  std::string mode;       ///< its mode's name, for the messages
};

struct FlightTransition {
  TimeNs t_ns = 0;
  FlightState from = FlightState::kPreflight, to = FlightState::kPreflight;
  std::string reason;
};

/// The caller plans a path from p_W back to to_W through known free space and answers with
/// onReturnPath().
struct ReturnRequest {
  std::size_t attempt = 0;
  TimeNs t_ns = 0;
  Vec3 p_W = Vec3::Zero();
  double yaw_rad = 0.0;
  Vec3 to_W = Vec3::Zero();
  /// The estimated track of the whole flight (a point per 10 cm of motion): voxels flown
  /// through are free whatever the map says about their clearance (PlanningContext::flown_W).
  std::vector<Vec3> flown_W;
};

struct FlightOutput {
  bool command = false;            ///< false: command nothing (ABORTED, LANDED, PREFLIGHT without odometry)
  FlatReference reference;         ///< when command: fly this (inside the geofence)
  std::optional<PlanningRequest> planning;   ///< an exploration iteration is due
  std::optional<ReturnRequest> return_path;  ///< a return path is due
  bool disarm = false;             ///< LANDED: the vehicle may disarm
  /// PREFLIGHT with a start asked for (or auto_start) and every check passed: the link may arm
  /// the vehicle. Never otherwise, so that nothing arms it before the start or after the landing.
  bool arm = false;
};

class FlightSupervisor {
 public:
  /// Validates `config` (throws InvalidArgument).
  explicit FlightSupervisor(const FlightSupervisorConfig& config);

  // Inputs, each with the time it is handed over (and the stamps it carries).
  /// A pose estimate stamped t_stamp (received at or before the next update()).
  void onOdometry(TimeNs t_stamp, const Transform& T_WB_est);
  /// A depth frame stamped t_stamp was integrated into the map.
  void onDepth(TimeNs t_stamp);
  /// The flight controller link's report, received at t.
  void onVehicle(TimeNs t, const VehicleStatus& status);
  CommandAck onCommand(TimeNs t, OperatorCommand command);
  /// The planner threw (or answered nonsense): HOLD, then RETURN.
  void onPlannerFault(TimeNs t, const std::string& why);
  /// A thread's watchdog: stuck (true) or alive again (false).
  void onWatchdog(TimeNs t, const std::string& thread, bool stuck);
  /// The planner's answer to the Mission's pending request (Mission::onPlan).
  bool onPlan(const PlanResult& result, TimeNs t);
  /// The answer to the pending return request: found (trajectories to fly one after the
  /// other; none when the vehicle is there already) or not (`why` says why).
  bool onReturnPath(bool found, const std::vector<MinSnapTrajectory>& trajectories, const std::string& why, TimeNs t);
  /// The planning context of a return request (planReturnPath): the exploration's context
  /// (map, field, limits, radius with the planning margin) from the request's pose with the
  /// whole flown track.
  PlanningContext returnContext(const ReturnRequest& request, const Mapper& mapper) const;
  /// Mission::stopIfUnsafe while exploring.
  bool stopIfUnsafe(TimeNs t, const OccupancyMap& map, std::string* why = nullptr);

  /// One control tick at time t (non-decreasing).
  FlightOutput update(TimeNs t);

  FlightState state() const { return state_; }
  const char* stateName() const { return flightStateName(state_); }
  /// Every transition so far (bounded: the first 64 and the last 4096 are kept), and how
  /// many there were.
  const std::deque<FlightTransition>& transitions() const { return transitions_; }
  std::uint64_t transitionCount() const { return transition_count_; }
  /// The reason of the last transition.
  const std::string& reason() const { return reason_; }
  /// The PREFLIGHT checks that do not pass at time t, one sentence each (empty: all pass).
  std::vector<std::string> preflightProblems(TimeNs t) const;
  /// References the geofence moved so far.
  std::uint64_t geofenceClamps() const { return geofence_clamps_; }
  /// Seconds of the time budget left at t (the whole budget before take-off).
  double timeLeft_s(TimeNs t) const;
  double batteryFraction() const { return vehicle_.battery_fraction; }
  const Mission& exploration() const { return mission_; }
  const Geofence& geofence() const { return fence_; }
  const FlightSupervisorConfig& config() const { return config_; }
  const Vec3& start_W() const { return start_W_; }
  /// The last pose estimate (identity before the first).
  const Transform& estimate() const { return T_WB_; }

 private:
  enum Cause : unsigned { kPauseCause = 1, kOdometryCause = 2, kDepthCause = 4, kWatchdogCause = 8, kPlannerCause = 16 };
  void enter(TimeNs t, FlightState to, const std::string& reason);
  void hold(TimeNs t, unsigned cause, const std::string& reason);
  void resume(TimeNs t, const std::string& reason);
  void beginTakeoff(TimeNs t);
  void beginReturn(TimeNs t, const std::string& reason);
  void beginLand(TimeNs t, const std::string& reason);
  bool odometryFresh(TimeNs t) const;
  bool depthFresh(TimeNs t) const;
  bool linkAlive(TimeNs t) const;
  bool landDetected(TimeNs t);
  FlatReference trajectoryReference(TimeNs t);  ///< own trajectories (takeoff climb, return), then a hover
  /// The failsafe checks of one tick; true when one changed the state.
  bool checkFailsafes(TimeNs t);

  FlightSupervisorConfig config_;
  Geofence fence_;
  Mission mission_;
  FlightState state_ = FlightState::kPreflight;
  FlightState resume_state_ = FlightState::kExplore;
  unsigned hold_causes_ = 0;
  TimeNs cause_since_[5] = {0, 0, 0, 0, 0};
  TimeNs clear_since_ = -1;  ///< when the causes last all looked clear (-1: not clear)
  std::string reason_;
  std::deque<FlightTransition> transitions_;
  std::uint64_t transition_count_ = 0;

  // Inputs.
  Transform T_WB_ = Transform::Identity();
  bool have_odometry_ = false;
  TimeNs odometry_stamp_ = 0;
  TimeNs last_jump_ = -1;          ///< stamp of the last jump (-1: none)
  std::deque<TimeNs> odometry_arrivals_, depth_arrivals_;
  bool have_depth_ = false;
  TimeNs depth_stamp_ = 0;
  bool have_vehicle_ = false;
  TimeNs vehicle_t_ = 0;
  VehicleStatus vehicle_;
  bool start_requested_ = false;
  bool planner_fault_ = false;
  std::string planner_fault_why_;
  std::vector<std::string> stuck_threads_;

  // Flight.
  TimeNs takeoff_t_ = -1;          ///< when TAKEOFF began (-1: not yet)
  Vec3 ground_W_ = Vec3::Zero();   ///< where it took off from
  Vec3 start_W_ = Vec3::Zero();    ///< the start pose above it
  double start_yaw_rad_ = 0.0;
  bool mission_started_ = false;   ///< the Mission runs (after the climb to the low hover)
  std::vector<MinSnapTrajectory> trajectories_;  ///< own flight: [0] since trajectory_t0_
  TimeNs trajectory_t0_ = 0;
  FlatReference hover_;            ///< when no trajectory runs
  FlatReference last_reference_;   ///< the last commanded one
  bool return_pending_ = false;    ///< a return request is out
  bool return_due_ = false;        ///< a return request is to be sent
  std::size_t return_attempts_ = 0;
  TimeNs return_retry_at_ = 0;
  std::vector<Vec3> track_W_;      ///< the estimated track of the flight, a point per 10 cm
  TimeNs land_t0_ = 0;
  FlatReference land_from_;
  TimeNs still_since_ = -1;
  double still_z_ = 0.0;
  std::uint64_t geofence_clamps_ = 0;
};

}  // namespace voxplore
