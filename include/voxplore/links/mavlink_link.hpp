// The MAVLink v2 flight-controller link (PX4 offboard, ArduPilot guided) over a byte
// transport: heartbeats both ways, the setpoint stream, the mode and arming sequence with
// acknowledged, retried commands, TIMESYNC, the flight controller's state, and our odometry
// as external vision. The only NED code of the project is in this link: its callers speak the
// world frame W (x forward, y left, z up at the start) and the body frame B (FLU).
//
// Frames: the flight controller's local frame is W turned about its x axis by 180° (x forward,
// y right, z down; "north" is W's x axis), as when it fuses our odometry (sent in
// MAV_FRAME_LOCAL_FRD) as external vision with its heading; FRD body = FLU body turned the same
// way (docs/decisions.md).
//
// Threads: receive() on a thread of its own (it blocks up to its timeout), tick() and the
// setters on the control thread; state() from anywhere. Nothing here throws once constructed.
#pragma once

#include <cmath>
#include <cstdint>
#include <functional>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "voxplore/core/pose.hpp"
#include "voxplore/core/time.hpp"
#include "voxplore/links/byte_transport.hpp"
#include "voxplore/links/mavlink/frame.hpp"
#include "voxplore/links/mavlink/messages.hpp"

namespace voxplore::links {

enum class Autopilot { kPx4, kArduPilot };
const char* autopilotName(Autopilot a);

struct MavlinkLinkConfig {
  Autopilot autopilot = Autopilot::kPx4;
  std::uint8_t sysid = 1;      ///< this computer's system (the vehicle's)
  std::uint8_t compid = 191;   ///< MAV_COMP_ID_ONBOARD_COMPUTER
  std::uint8_t target_sysid = 1, target_compid = 1;  ///< the autopilot
  double heartbeat_period_s = 1.0;
  double link_timeout_s = 1.5;      ///< no heartbeat from the autopilot this long: link lost
  /// PX4 accepts OFFBOARD only once setpoints stream (at > 2 Hz); the link streams this long
  /// before it asks.
  double setpoint_warmup_s = 1.0;
  double setpoint_rate_hz = 30.0;   ///< at most (the control rate sets the pace)
  /// ODOMETRY sent at most this often on average (PX4's EKF2 fuses external vision at about
  /// 30 Hz; one ODOMETRY is 244 bytes: at 100 Hz it would not fit a 115200 baud link).
  double odometry_rate_hz = 30.0;
  bool request_mode = true;         ///< ask for OFFBOARD / GUIDED; false: the pilot switches
  bool arm = true;                  ///< ask to arm once the mode is ours
  double command_timeout_s = 0.5;   ///< a command not acknowledged this long is sent again
  int command_attempts = 3;
  double timesync_period_s = 1.0;
  /// SET_ATTITUDE_TARGET's thrust is normalised by this (the vehicle's full collective thrust).
  double max_thrust_n = 0.0;
  double takeoff_height_m = 1.0;    ///< ArduPilot: NAV_TAKEOFF's altitude above the ground
  std::optional<mavlink::SigningKey> signing_key;
  bool require_signed = false;
  std::uint8_t signing_link_id = 0;

  void validate() const;  ///< throws InvalidArgument naming the setting
};

/// What the mission wants flown, in W.
struct FcTarget {
  enum class Kind { kNone, kPosition, kVelocity, kAttitude };
  Kind kind = Kind::kNone;  ///< kNone: stop commanding (PX4's offboard-loss failsafe takes over;
                            ///< ArduPilot, which would keep the last target, gets a hold)
  Vec3 p_W = Vec3::Zero(), v_W = Vec3::Zero(), a_W = Vec3::Zero();
  double yaw_rad = 0.0, yaw_rate_radps = 0.0;
  Eigen::Quaterniond q_WB = Eigen::Quaterniond::Identity();  ///< kAttitude
  double thrust_n = 0.0;                                     ///< kAttitude
  /// The mission is about to take off: the link may arm the vehicle (MavlinkLinkConfig::arm).
  /// It never arms otherwise: not before the start, not after a landing.
  bool arm = true;
};

struct FcState {
  bool link_ok = false;     ///< heartbeats arrive within the timeout
  double link_age_s = -1.0; ///< since the last heartbeat (negative: none yet)
  bool armed = false;
  bool in_control = false;  ///< in OFFBOARD (PX4) / GUIDED (ArduPilot): our setpoints are flown
  bool left_control = false;///< it was in our mode and left it (the pilot took over): latched
  bool landed = true;       ///< EXTENDED_SYS_STATE's landed state (on the ground unless in air)
  std::string mode;         ///< the autopilot's mode name
  double battery_voltage_v = std::nan("");
  double battery_fraction = -1.0;
  bool have_pose = false;   ///< the autopilot's own estimate, converted to W
  Vec3 p_W = Vec3::Zero(), v_W = Vec3::Zero();
  Eigen::Quaterniond q_WB = Eigen::Quaterniond::Identity();
  bool timesync_valid = false;
  double clock_offset_s = 0.0;  ///< autopilot clock minus ours
  double timesync_rtt_s = -1.0;
  std::string last_text;    ///< the newest STATUSTEXT
  std::string problem;      ///< why it does not fly our setpoints, when it does not ("" otherwise)
  std::uint64_t setpoints_sent = 0, commands_sent = 0, commands_denied = 0, commands_unanswered = 0;
  std::uint64_t frames_received = 0, frames_lost = 0, bytes_sent = 0, bytes_received = 0, write_failures = 0;
  mavlink::ParserStats parser;
};

class MavlinkLink {
 public:
  using Clock = std::function<TimeNs()>;
  /// `transport` must outlive the link. `clock` reads the time tick() is given (for receive()).
  MavlinkLink(const MavlinkLinkConfig& config, ByteTransport& transport, Clock clock);

  /// Reads for up to timeout_s and takes in every frame that arrived.
  void receive(double timeout_s);
  /// One control tick at time t: the heartbeat when due, the target (or the hold), the mode and
  /// arming sequence, TIMESYNC.
  void tick(TimeNs t, const FcTarget& target);
  /// Our odometry (stamped on our clock) as external vision (ODOMETRY, LOCAL_FRD / BODY_FRD),
  /// at most odometry_rate_hz on average: the samples in between are skipped.
  void sendOdometry(TimeNs stamp, const Transform& T_WB, const Vec3& v_W, const Vec3& omega_B);
  /// Asks to disarm (after landing), with the command's retries.
  void requestDisarm();

  FcState state() const;
  const MavlinkLinkConfig& config() const { return config_; }

  // The conversions, for tests and the emulators: W (FLU at the start) <-> local FRD/NED.
  static Vec3 toNed(const Vec3& v_W) { return Vec3(v_W.x(), -v_W.y(), -v_W.z()); }
  static Vec3 fromNed(const Vec3& v_N) { return Vec3(v_N.x(), -v_N.y(), -v_N.z()); }
  static double yawToNed(double yaw_W) { return -yaw_W; }
  /// q_NF (FRD body in NED) of q_WB (FLU body in W): the same 180° turn on both sides.
  static Eigen::Quaterniond toNed(const Eigen::Quaterniond& q_WB) {
    return Eigen::Quaterniond(q_WB.w(), q_WB.x(), -q_WB.y(), -q_WB.z());
  }
  static Eigen::Quaterniond fromNed(const Eigen::Quaterniond& q_NF) { return toNed(q_NF); }

  /// PX4's custom_mode of a main mode and sub mode (bits 16-23, 24-31).
  static std::uint32_t px4Mode(std::uint8_t main, std::uint8_t sub = 0) {
    return (std::uint32_t(main) << 16) | (std::uint32_t(sub) << 24);
  }
  static std::string modeName(Autopilot a, std::uint32_t custom_mode);

 private:
  struct PendingCommand {
    mavlink::CommandLong command;
    TimeNs sent_t = 0;
    int attempts = 0;
    std::string what;
  };
  void send(const std::vector<std::uint8_t>& frame);
  template <class M> void sendMessage(const M& m);
  void onFrame(const mavlink::Frame& f, TimeNs t_rx);
  void command(TimeNs t, std::uint16_t id, float p1, float p2, float p7, const std::string& what);
  void serviceCommand(TimeNs t);
  void giveUp(const mavlink::CommandLong& c);
  void sendTarget(TimeNs t, const FcTarget& target);
  std::uint32_t bootMs(TimeNs t) const;
  bool ourMode(std::uint32_t custom_mode) const;

  MavlinkLinkConfig config_;
  ByteTransport& transport_;
  Clock clock_;
  std::mutex send_mutex_;  // the writer and the transport's write side
  mavlink::FrameWriter writer_;
  mavlink::FrameParser parser_;  // the receive thread, under mutex_

  mutable std::mutex mutex_;  // everything below
  FcState state_;
  TimeNs t0_ = -1;
  TimeNs next_odometry_ = -1;  ///< the stamp from which the next ODOMETRY goes out
  TimeNs last_heartbeat_rx_ = -1, last_heartbeat_tx_ = -1, last_timesync_tx_ = -1, last_setpoint_tx_ = -1;
  TimeNs stream_since_ = -1;  ///< setpoints streamed without a gap since
  bool was_in_control_ = false;
  bool mode_requested_ = false, arm_requested_ = false, takeoff_requested_ = false, disarm_requested_ = false;
  bool mode_denied_ = false, arm_denied_ = false;
  TimeNs mode_retry_after_ = 0;
  TimeNs arm_retry_after_ = 0;  ///< an accepted arming waits this long for the heartbeat to show it
  std::optional<PendingCommand> pending_;
  std::vector<PendingCommand> queue_;
  double best_rtt_s_ = 1e9;
  std::uint8_t confirmation_ = 0;
  Vec3 hold_p_W_ = Vec3::Zero();
  double hold_yaw_rad_ = 0.0;
  bool holding_ = false;
};

}  // namespace voxplore::links
