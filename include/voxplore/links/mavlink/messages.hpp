// The MAVLink messages the flight-controller links speak (common.xml), each a struct whose
// fields are listed once, in declaration order, in messages.cpp. Member names are the
// definition's field names; units are MAVLink's (NED/FRD frames, mm, cdeg, ...), which only
// the link code converts.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "voxplore/links/mavlink/frame.hpp"
#include "voxplore/links/mavlink/message_def.hpp"

namespace voxplore::mavlink {

struct Heartbeat {
  static constexpr std::uint32_t kId = 0;
  std::uint8_t type = 0, autopilot = 0, base_mode = 0;
  std::uint32_t custom_mode = 0;
  std::uint8_t system_status = 0;
  std::uint8_t mavlink_version = 3;
  static const MessageDef& def();
};

struct SysStatus {
  static constexpr std::uint32_t kId = 1;
  std::uint32_t onboard_control_sensors_present = 0, onboard_control_sensors_enabled = 0, onboard_control_sensors_health = 0;
  std::uint16_t load = 0;             ///< d%
  std::uint16_t voltage_battery = 0;  ///< mV; UINT16_MAX unknown
  std::int16_t current_battery = 0;   ///< cA; -1 unknown
  std::int8_t battery_remaining = 0;  ///< %; -1 unknown
  std::uint16_t drop_rate_comm = 0, errors_comm = 0, errors_count1 = 0, errors_count2 = 0, errors_count3 = 0, errors_count4 = 0;
  std::uint32_t onboard_control_sensors_present_extended = 0, onboard_control_sensors_enabled_extended = 0,
                onboard_control_sensors_health_extended = 0;
  static const MessageDef& def();
};

struct SetMode {
  static constexpr std::uint32_t kId = 11;
  std::uint8_t target_system = 0, base_mode = 0;
  std::uint32_t custom_mode = 0;
  static const MessageDef& def();
};

struct Attitude {
  static constexpr std::uint32_t kId = 30;
  std::uint32_t time_boot_ms = 0;
  float roll = 0, pitch = 0, yaw = 0, rollspeed = 0, pitchspeed = 0, yawspeed = 0;
  static const MessageDef& def();
};

struct AttitudeQuaternion {
  static constexpr std::uint32_t kId = 31;
  std::uint32_t time_boot_ms = 0;
  float q1 = 1, q2 = 0, q3 = 0, q4 = 0;  ///< w, x, y, z: FRD body in NED
  float rollspeed = 0, pitchspeed = 0, yawspeed = 0;
  std::array<float, 4> repr_offset_q{};
  static const MessageDef& def();
};

struct LocalPositionNed {
  static constexpr std::uint32_t kId = 32;
  std::uint32_t time_boot_ms = 0;
  float x = 0, y = 0, z = 0, vx = 0, vy = 0, vz = 0;
  static const MessageDef& def();
};

struct CommandLong {
  static constexpr std::uint32_t kId = 76;
  std::uint8_t target_system = 0, target_component = 0;
  std::uint16_t command = 0;
  std::uint8_t confirmation = 0;
  float param1 = 0, param2 = 0, param3 = 0, param4 = 0, param5 = 0, param6 = 0, param7 = 0;
  static const MessageDef& def();
};

struct CommandAck {
  static constexpr std::uint32_t kId = 77;
  std::uint16_t command = 0;
  std::uint8_t result = 0;
  std::uint8_t progress = 0;
  std::int32_t result_param2 = 0;
  std::uint8_t target_system = 0, target_component = 0;
  static const MessageDef& def();
};

struct SetAttitudeTarget {
  static constexpr std::uint32_t kId = 82;
  std::uint32_t time_boot_ms = 0;
  std::uint8_t target_system = 0, target_component = 0, type_mask = 0;
  std::array<float, 4> q{1, 0, 0, 0};
  float body_roll_rate = 0, body_pitch_rate = 0, body_yaw_rate = 0, thrust = 0;
  std::array<float, 3> thrust_body{};
  static const MessageDef& def();
};

struct AttitudeTarget {
  static constexpr std::uint32_t kId = 83;
  std::uint32_t time_boot_ms = 0;
  std::uint8_t type_mask = 0;
  std::array<float, 4> q{1, 0, 0, 0};
  float body_roll_rate = 0, body_pitch_rate = 0, body_yaw_rate = 0, thrust = 0;
  static const MessageDef& def();
};

struct SetPositionTargetLocalNed {
  static constexpr std::uint32_t kId = 84;
  std::uint32_t time_boot_ms = 0;
  std::uint8_t target_system = 0, target_component = 0, coordinate_frame = 0;
  std::uint16_t type_mask = 0;
  float x = 0, y = 0, z = 0, vx = 0, vy = 0, vz = 0, afx = 0, afy = 0, afz = 0, yaw = 0, yaw_rate = 0;
  static const MessageDef& def();
};

struct PositionTargetLocalNed {
  static constexpr std::uint32_t kId = 85;
  std::uint32_t time_boot_ms = 0;
  std::uint8_t coordinate_frame = 0;
  std::uint16_t type_mask = 0;
  float x = 0, y = 0, z = 0, vx = 0, vy = 0, vz = 0, afx = 0, afy = 0, afz = 0, yaw = 0, yaw_rate = 0;
  static const MessageDef& def();
};

struct Timesync {
  static constexpr std::uint32_t kId = 111;
  std::int64_t tc1 = 0, ts1 = 0;  ///< ns
  std::uint8_t target_system = 0, target_component = 0;
  static const MessageDef& def();
};

struct BatteryStatus {
  static constexpr std::uint32_t kId = 147;
  std::uint8_t id = 0, battery_function = 0, type = 0;
  std::int16_t temperature = 0;  ///< cdegC; INT16_MAX unknown
  std::array<std::uint16_t, 10> voltages{};  ///< mV per cell; UINT16_MAX unused
  std::int16_t current_battery = 0;   ///< cA
  std::int32_t current_consumed = 0;  ///< mAh
  std::int32_t energy_consumed = 0;   ///< hJ
  std::int8_t battery_remaining = 0;  ///< %
  std::int32_t time_remaining = 0;    ///< s
  std::uint8_t charge_state = 0;
  std::array<std::uint16_t, 4> voltages_ext{};
  std::uint8_t mode = 0;
  std::uint32_t fault_bitmask = 0;
  static const MessageDef& def();
};

struct ExtendedSysState {
  static constexpr std::uint32_t kId = 245;
  std::uint8_t vtol_state = 0, landed_state = 0;
  static const MessageDef& def();
};

struct Statustext {
  static constexpr std::uint32_t kId = 253;
  std::uint8_t severity = 0;
  std::array<char, 50> text{};  ///< not terminated when 50 long
  std::uint16_t id = 0;
  std::uint8_t chunk_seq = 0;
  static const MessageDef& def();
};

struct Odometry {
  static constexpr std::uint32_t kId = 331;
  std::uint64_t time_usec = 0;
  std::uint8_t frame_id = 0, child_frame_id = 0;
  float x = 0, y = 0, z = 0;
  std::array<float, 4> q{1, 0, 0, 0};
  float vx = 0, vy = 0, vz = 0, rollspeed = 0, pitchspeed = 0, yawspeed = 0;
  std::array<float, 21> pose_covariance{};      ///< upper triangle; NaN in [0]: unknown
  std::array<float, 21> velocity_covariance{};
  std::uint8_t reset_counter = 0, estimator_type = 0;
  std::int8_t quality = 0;
  static const MessageDef& def();
};

/// Every message above, for MessageSet::standard().
std::vector<const MessageDef*> standardMessages();

/// The message of a frame (the caller checked frame.msgid == M::kId).
template <class M> M decode(const Frame& frame) {
  M m{};
  M::def().unpack(frame.payload.data(), &m);
  return m;
}

// Enumerations of common.xml and minimal.xml that the links use.
namespace mav_type { constexpr std::uint8_t kGeneric = 0, kQuadrotor = 2, kGcs = 6, kOnboardController = 18; }
namespace mav_autopilot { constexpr std::uint8_t kGeneric = 0, kArdupilotMega = 3, kInvalid = 8, kPx4 = 12; }
namespace mav_mode_flag {
constexpr std::uint8_t kCustomModeEnabled = 1, kTestEnabled = 2, kAutoEnabled = 4, kGuidedEnabled = 8, kStabilizeEnabled = 16,
                       kHilEnabled = 32, kManualInputEnabled = 64, kSafetyArmed = 128;
}
namespace mav_state {
constexpr std::uint8_t kUninit = 0, kBoot = 1, kCalibrating = 2, kStandby = 3, kActive = 4, kCritical = 5, kEmergency = 6,
                       kPoweroff = 7, kFlightTermination = 8;
}
namespace mav_cmd {
constexpr std::uint16_t kNavLand = 21, kNavTakeoff = 22, kDoSetMode = 176, kComponentArmDisarm = 400, kSetMessageInterval = 511;
}
namespace mav_result {
constexpr std::uint8_t kAccepted = 0, kTemporarilyRejected = 1, kDenied = 2, kUnsupported = 3, kFailed = 4, kInProgress = 5,
                       kCancelled = 6;
}
namespace mav_frame { constexpr std::uint8_t kLocalNed = 1, kLocalOffsetNed = 7, kBodyNed = 8, kBodyOffsetNed = 9, kBodyFrd = 12; }
namespace mav_landed_state { constexpr std::uint8_t kUndefined = 0, kOnGround = 1, kInAir = 2, kTakeoff = 3, kLanding = 4; }
namespace mav_severity {
constexpr std::uint8_t kEmergency = 0, kAlert = 1, kCritical = 2, kError = 3, kWarning = 4, kNotice = 5, kInfo = 6, kDebug = 7;
}
namespace mav_estimator_type { constexpr std::uint8_t kUnknown = 0, kNaive = 1, kVision = 2, kVio = 3, kGps = 4, kGpsIns = 5, kMocap = 6; }
/// POSITION_TARGET_TYPEMASK: a set bit means "ignore".
namespace position_target_ignore {
constexpr std::uint16_t kX = 1, kY = 2, kZ = 4, kVx = 8, kVy = 16, kVz = 32, kAx = 64, kAy = 128, kAz = 256, kForceSet = 512,
                        kYaw = 1024, kYawRate = 2048;
}
/// ATTITUDE_TARGET_TYPEMASK: a set bit means "ignore".
namespace attitude_target_ignore {
constexpr std::uint8_t kBodyRollRate = 1, kBodyPitchRate = 2, kBodyYawRate = 4, kThrustBody = 32, kThrust = 64, kAttitude = 128;
}

}  // namespace voxplore::mavlink
