// Each message's fields in the order of their declaration in MAVLink's common.xml /
// minimal.xml (extensions after <extensions/>); message_def derives the rest.
#include "voxplore/links/mavlink/messages.hpp"

namespace voxplore::mavlink {

#define VOXPLORE_F(M, name) field(#name, &M::name)
#define VOXPLORE_E(M, name) extension(#name, &M::name)

const MessageDef& Heartbeat::def() {
  using M = Heartbeat;
  // mavlink_version is declared "uint8_t_mavlink_version": a uint8_t that the sender fills.
  static const MessageDef d(kId, "HEARTBEAT",
                            {VOXPLORE_F(M, type), VOXPLORE_F(M, autopilot), VOXPLORE_F(M, base_mode), VOXPLORE_F(M, custom_mode),
                             VOXPLORE_F(M, system_status), VOXPLORE_F(M, mavlink_version)});
  return d;
}

const MessageDef& SysStatus::def() {
  using M = SysStatus;
  static const MessageDef d(
      kId, "SYS_STATUS",
      {VOXPLORE_F(M, onboard_control_sensors_present), VOXPLORE_F(M, onboard_control_sensors_enabled),
       VOXPLORE_F(M, onboard_control_sensors_health), VOXPLORE_F(M, load), VOXPLORE_F(M, voltage_battery),
       VOXPLORE_F(M, current_battery), VOXPLORE_F(M, battery_remaining), VOXPLORE_F(M, drop_rate_comm), VOXPLORE_F(M, errors_comm),
       VOXPLORE_F(M, errors_count1), VOXPLORE_F(M, errors_count2), VOXPLORE_F(M, errors_count3), VOXPLORE_F(M, errors_count4),
       VOXPLORE_E(M, onboard_control_sensors_present_extended), VOXPLORE_E(M, onboard_control_sensors_enabled_extended),
       VOXPLORE_E(M, onboard_control_sensors_health_extended)});
  return d;
}

const MessageDef& SetMode::def() {
  using M = SetMode;
  static const MessageDef d(kId, "SET_MODE", {VOXPLORE_F(M, target_system), VOXPLORE_F(M, base_mode), VOXPLORE_F(M, custom_mode)});
  return d;
}

const MessageDef& Attitude::def() {
  using M = Attitude;
  static const MessageDef d(kId, "ATTITUDE",
                            {VOXPLORE_F(M, time_boot_ms), VOXPLORE_F(M, roll), VOXPLORE_F(M, pitch), VOXPLORE_F(M, yaw),
                             VOXPLORE_F(M, rollspeed), VOXPLORE_F(M, pitchspeed), VOXPLORE_F(M, yawspeed)});
  return d;
}

const MessageDef& AttitudeQuaternion::def() {
  using M = AttitudeQuaternion;
  static const MessageDef d(kId, "ATTITUDE_QUATERNION",
                            {VOXPLORE_F(M, time_boot_ms), VOXPLORE_F(M, q1), VOXPLORE_F(M, q2), VOXPLORE_F(M, q3), VOXPLORE_F(M, q4),
                             VOXPLORE_F(M, rollspeed), VOXPLORE_F(M, pitchspeed), VOXPLORE_F(M, yawspeed),
                             VOXPLORE_E(M, repr_offset_q)});
  return d;
}

const MessageDef& LocalPositionNed::def() {
  using M = LocalPositionNed;
  static const MessageDef d(kId, "LOCAL_POSITION_NED",
                            {VOXPLORE_F(M, time_boot_ms), VOXPLORE_F(M, x), VOXPLORE_F(M, y), VOXPLORE_F(M, z), VOXPLORE_F(M, vx),
                             VOXPLORE_F(M, vy), VOXPLORE_F(M, vz)});
  return d;
}

const MessageDef& CommandLong::def() {
  using M = CommandLong;
  static const MessageDef d(kId, "COMMAND_LONG",
                            {VOXPLORE_F(M, target_system), VOXPLORE_F(M, target_component), VOXPLORE_F(M, command),
                             VOXPLORE_F(M, confirmation), VOXPLORE_F(M, param1), VOXPLORE_F(M, param2), VOXPLORE_F(M, param3),
                             VOXPLORE_F(M, param4), VOXPLORE_F(M, param5), VOXPLORE_F(M, param6), VOXPLORE_F(M, param7)});
  return d;
}

const MessageDef& CommandAck::def() {
  using M = CommandAck;
  static const MessageDef d(kId, "COMMAND_ACK",
                            {VOXPLORE_F(M, command), VOXPLORE_F(M, result), VOXPLORE_E(M, progress), VOXPLORE_E(M, result_param2),
                             VOXPLORE_E(M, target_system), VOXPLORE_E(M, target_component)});
  return d;
}

const MessageDef& SetAttitudeTarget::def() {
  using M = SetAttitudeTarget;
  static const MessageDef d(kId, "SET_ATTITUDE_TARGET",
                            {VOXPLORE_F(M, time_boot_ms), VOXPLORE_F(M, target_system), VOXPLORE_F(M, target_component),
                             VOXPLORE_F(M, type_mask), VOXPLORE_F(M, q), VOXPLORE_F(M, body_roll_rate), VOXPLORE_F(M, body_pitch_rate),
                             VOXPLORE_F(M, body_yaw_rate), VOXPLORE_F(M, thrust), VOXPLORE_E(M, thrust_body)});
  return d;
}

const MessageDef& AttitudeTarget::def() {
  using M = AttitudeTarget;
  static const MessageDef d(kId, "ATTITUDE_TARGET",
                            {VOXPLORE_F(M, time_boot_ms), VOXPLORE_F(M, type_mask), VOXPLORE_F(M, q), VOXPLORE_F(M, body_roll_rate),
                             VOXPLORE_F(M, body_pitch_rate), VOXPLORE_F(M, body_yaw_rate), VOXPLORE_F(M, thrust)});
  return d;
}

const MessageDef& SetPositionTargetLocalNed::def() {
  using M = SetPositionTargetLocalNed;
  static const MessageDef d(kId, "SET_POSITION_TARGET_LOCAL_NED",
                            {VOXPLORE_F(M, time_boot_ms), VOXPLORE_F(M, target_system), VOXPLORE_F(M, target_component),
                             VOXPLORE_F(M, coordinate_frame), VOXPLORE_F(M, type_mask), VOXPLORE_F(M, x), VOXPLORE_F(M, y),
                             VOXPLORE_F(M, z), VOXPLORE_F(M, vx), VOXPLORE_F(M, vy), VOXPLORE_F(M, vz), VOXPLORE_F(M, afx),
                             VOXPLORE_F(M, afy), VOXPLORE_F(M, afz), VOXPLORE_F(M, yaw), VOXPLORE_F(M, yaw_rate)});
  return d;
}

const MessageDef& PositionTargetLocalNed::def() {
  using M = PositionTargetLocalNed;
  static const MessageDef d(kId, "POSITION_TARGET_LOCAL_NED",
                            {VOXPLORE_F(M, time_boot_ms), VOXPLORE_F(M, coordinate_frame), VOXPLORE_F(M, type_mask), VOXPLORE_F(M, x),
                             VOXPLORE_F(M, y), VOXPLORE_F(M, z), VOXPLORE_F(M, vx), VOXPLORE_F(M, vy), VOXPLORE_F(M, vz),
                             VOXPLORE_F(M, afx), VOXPLORE_F(M, afy), VOXPLORE_F(M, afz), VOXPLORE_F(M, yaw), VOXPLORE_F(M, yaw_rate)});
  return d;
}

const MessageDef& Timesync::def() {
  using M = Timesync;
  static const MessageDef d(kId, "TIMESYNC",
                            {VOXPLORE_F(M, tc1), VOXPLORE_F(M, ts1), VOXPLORE_E(M, target_system), VOXPLORE_E(M, target_component)});
  return d;
}

const MessageDef& BatteryStatus::def() {
  using M = BatteryStatus;
  static const MessageDef d(kId, "BATTERY_STATUS",
                            {VOXPLORE_F(M, id), VOXPLORE_F(M, battery_function), VOXPLORE_F(M, type), VOXPLORE_F(M, temperature),
                             VOXPLORE_F(M, voltages), VOXPLORE_F(M, current_battery), VOXPLORE_F(M, current_consumed),
                             VOXPLORE_F(M, energy_consumed), VOXPLORE_F(M, battery_remaining), VOXPLORE_E(M, time_remaining),
                             VOXPLORE_E(M, charge_state), VOXPLORE_E(M, voltages_ext), VOXPLORE_E(M, mode),
                             VOXPLORE_E(M, fault_bitmask)});
  return d;
}

const MessageDef& ExtendedSysState::def() {
  using M = ExtendedSysState;
  static const MessageDef d(kId, "EXTENDED_SYS_STATE", {VOXPLORE_F(M, vtol_state), VOXPLORE_F(M, landed_state)});
  return d;
}

const MessageDef& Statustext::def() {
  using M = Statustext;
  static const MessageDef d(kId, "STATUSTEXT",
                            {VOXPLORE_F(M, severity), VOXPLORE_F(M, text), VOXPLORE_E(M, id), VOXPLORE_E(M, chunk_seq)});
  return d;
}

const MessageDef& Odometry::def() {
  using M = Odometry;
  static const MessageDef d(kId, "ODOMETRY",
                            {VOXPLORE_F(M, time_usec), VOXPLORE_F(M, frame_id), VOXPLORE_F(M, child_frame_id), VOXPLORE_F(M, x),
                             VOXPLORE_F(M, y), VOXPLORE_F(M, z), VOXPLORE_F(M, q), VOXPLORE_F(M, vx), VOXPLORE_F(M, vy),
                             VOXPLORE_F(M, vz), VOXPLORE_F(M, rollspeed), VOXPLORE_F(M, pitchspeed), VOXPLORE_F(M, yawspeed),
                             VOXPLORE_F(M, pose_covariance), VOXPLORE_F(M, velocity_covariance), VOXPLORE_E(M, reset_counter),
                             VOXPLORE_E(M, estimator_type), VOXPLORE_E(M, quality)});
  return d;
}

#undef VOXPLORE_F
#undef VOXPLORE_E

std::vector<const MessageDef*> standardMessages() {
  return {&Heartbeat::def(),         &SysStatus::def(),     &SetMode::def(),
          &Attitude::def(),          &AttitudeQuaternion::def(), &LocalPositionNed::def(),
          &CommandLong::def(),       &CommandAck::def(),    &SetAttitudeTarget::def(),
          &AttitudeTarget::def(),    &SetPositionTargetLocalNed::def(), &PositionTargetLocalNed::def(),
          &Timesync::def(),          &BatteryStatus::def(), &ExtendedSysState::def(),
          &Statustext::def(),        &Odometry::def()};
}

}  // namespace voxplore::mavlink
