// An emulated flight controller that speaks MAVLink v2 as PX4 (offboard) or ArduCopter
// (guided) do, for SITL over the very byte stream a serial port carries (voxplore-sim
// --onboard --fc px4|ardupilot): heartbeats with the right custom mode, the offboard / guided
// gating (PX4 takes OFFBOARD only while setpoints stream at > 2 Hz), arming and disarming,
// take-off (ArduCopter: NAV_TAKEOFF), setpoint following (the simulator's controller flies
// what output() says), the offboard-loss timeout (PX4's COM_OF_LOSS_T, then hold or land),
// auto-disarm after landing, LOCAL_POSITION_NED / ATTITUDE_QUATERNION / EXTENDED_SYS_STATE /
// SYS_STATUS streams and TIMESYNC answers.
//
// It owns no clock and no transport: receive() takes bytes, step() returns the bytes to send,
// both at the simulator's time.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "voxplore/control/flat_reference.hpp"
#include "voxplore/core/pose.hpp"
#include "voxplore/core/time.hpp"
#include "voxplore/links/mavlink/frame.hpp"
#include "voxplore/links/mavlink_link.hpp"

namespace voxplore::sim {

struct FcEmulatorConfig {
  links::Autopilot personality = links::Autopilot::kPx4;
  std::uint8_t sysid = 1, compid = 1;
  double offboard_loss_timeout_s = 1.0;  ///< PX4 COM_OF_LOSS_T
  bool loss_lands = false;               ///< after the loss: land instead of holding
  double offboard_min_rate_hz = 2.0;     ///< PX4 takes OFFBOARD only above this setpoint rate
  double telemetry_rate_hz = 30.0;       ///< LOCAL_POSITION_NED, ATTITUDE_QUATERNION
  double status_rate_hz = 1.0;           ///< HEARTBEAT, EXTENDED_SYS_STATE, SYS_STATUS
  double auto_disarm_s = 2.0;            ///< landed this long after a flight: disarm (COM_DISARM_LAND)
  double land_speed_mps = 0.5;
  double max_thrust_n = 0.0;             ///< to turn a normalised attitude thrust into newtons
  /// false emulates a link whose acknowledgements are lost (commands are still carried out).
  bool acknowledge_commands = true;
  void validate() const;
};

/// The vehicle as the simulator has it (W, FLU body).
struct FcVehicle {
  Vec3 p_W = Vec3::Zero(), v_W = Vec3::Zero();
  Eigen::Quaterniond q_WB = Eigen::Quaterniond::Identity();
  bool on_ground = true;
  double battery_fraction = 1.0;
};

/// What the emulated flight controller has the vehicle do.
struct FcOutput {
  bool motors = false;   ///< false: disarmed (or armed on the ground before a take-off)
  FlatReference flat;    ///< when motors: the reference its position controller tracks
  bool attitude = false; ///< an attitude target instead (SET_ATTITUDE_TARGET)
  Eigen::Quaterniond q_WB = Eigen::Quaterniond::Identity();
  double thrust_n = 0.0;
};

class FcEmulator {
 public:
  explicit FcEmulator(const FcEmulatorConfig& config);

  /// Bytes from the companion computer, received at t.
  void receive(TimeNs t, const std::uint8_t* data, std::size_t n);
  /// Advances the behaviour to t with the vehicle's state and returns the bytes to send.
  std::vector<std::uint8_t> step(TimeNs t, const FcVehicle& vehicle);
  FcOutput output() const { return output_; }

  bool armed() const { return armed_; }
  bool inCompanionMode() const;  ///< OFFBOARD / GUIDED
  std::string modeName() const;
  std::uint32_t customMode() const { return custom_mode_; }
  std::uint64_t setpointsReceived() const { return setpoints_; }
  /// When the newest setpoint was received (receive()'s t), -1 before the first.
  TimeNs lastSetpointTime() const { return last_setpoint_t_; }
  std::uint64_t offboardLosses() const { return losses_; }
  /// The newest STATUSTEXT it sent.
  const std::string& lastText() const { return last_text_; }
  const mavlink::ParserStats& parserStats() const { return parser_.stats(); }
  /// Companion heartbeats seen (MAV_TYPE_ONBOARD_CONTROLLER).
  std::uint64_t companionHeartbeats() const { return companion_heartbeats_; }
  struct CommandSeen {
    TimeNs t = 0;
    std::uint16_t command = 0;
    std::uint8_t confirmation = 0;
    std::uint8_t result = 0;
  };
  /// Every COMMAND_LONG received, with what it answered.
  const std::vector<CommandSeen>& commands() const { return commands_; }
  /// The pilot moves the mode switch (the vehicle leaves OFFBOARD / GUIDED).
  void pilotSetsMode(std::uint32_t custom_mode) { setMode(custom_mode); }

 private:
  void onFrame(TimeNs t, const mavlink::Frame& f);
  void ack(std::uint16_t command, std::uint8_t result, std::uint8_t sysid, std::uint8_t compid);
  void text(std::uint8_t severity, const std::string& s);
  void setMode(std::uint32_t custom_mode);
  bool offboardSignal(TimeNs t) const;
  void noteSetpoint(TimeNs t);  ///< a setpoint arrived: the count and the rate window
  void holdHere();

  FcEmulatorConfig config_;
  mavlink::FrameParser parser_;
  mavlink::FrameWriter writer_;
  std::vector<std::uint8_t> out_;
  TimeNs t_ = 0, t0_ = -1;
  FcVehicle vehicle_;
  bool armed_ = false, flown_ = false;
  std::uint32_t custom_mode_ = 0;
  std::vector<TimeNs> setpoint_times_;  ///< of the last second
  TimeNs last_setpoint_t_ = -1, landed_since_ = -1;
  TimeNs next_telemetry_ = 0, next_status_ = 0;
  bool taking_off_ = false;
  double takeoff_z_W_ = 0.0;
  FcOutput output_;
  std::uint64_t setpoints_ = 0, losses_ = 0, companion_heartbeats_ = 0;
  std::string last_text_;
  std::vector<CommandSeen> commands_;
};

}  // namespace voxplore::sim
