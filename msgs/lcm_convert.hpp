// Between the onboard contract's LCM types (msgs/*.lcm, docs/onboard.md) and the library's
// types: depth frames with their camera, odometry, references, and the checked decoding of
// bytes received from the network.
//
// Nothing here throws: a message that is malformed, hostile or physically meaningless is
// refused with a sentence naming what is wrong, and the caller counts it and drops it.
#pragma once

#include <cstdint>
#include <string>

#include "voxplore/control/flat_reference.hpp"
#include "voxplore/core/camera.hpp"
#include "voxplore/core/depth_image.hpp"
#include "voxplore/core/pose.hpp"
#include "voxplore/core/time.hpp"
#include "voxplore_msgs/command_ack_t.hpp"
#include "voxplore_msgs/depth_image_t.hpp"
#include "voxplore_msgs/map_summary_t.hpp"
#include "voxplore_msgs/mission_state_t.hpp"
#include "voxplore_msgs/odometry_t.hpp"
#include "voxplore_msgs/operator_command_t.hpp"
#include "voxplore_msgs/planner_status_t.hpp"
#include "voxplore_msgs/reference_t.hpp"
#include "voxplore_msgs/sim_clock_t.hpp"
#include "voxplore_msgs/vehicle_state_t.hpp"

namespace voxplore::msgs {

/// Channel names (docs/onboard.md).
inline constexpr const char* kDepthChannel = "VOXPLORE_DEPTH";
inline constexpr const char* kOdometryChannel = "VOXPLORE_ODOMETRY";
inline constexpr const char* kVehicleChannel = "VOXPLORE_VEHICLE";
inline constexpr const char* kReferenceChannel = "VOXPLORE_REFERENCE";
inline constexpr const char* kPlannerChannel = "VOXPLORE_PLANNER";
inline constexpr const char* kMapChannel = "VOXPLORE_MAP";
inline constexpr const char* kMissionChannel = "VOXPLORE_MISSION";
inline constexpr const char* kCommandChannel = "VOXPLORE_COMMAND";
inline constexpr const char* kCommandAckChannel = "VOXPLORE_COMMAND_ACK";
inline constexpr const char* kClockChannel = "VOXPLORE_CLOCK";

/// The largest depth image accepted from the network: the camera type's limit.
inline constexpr std::int64_t kMaxDepthPixels = 16777216;

/// A depth image with the camera that took it.
struct DepthFrame {
  TimeNs stamp_ns = 0;
  std::int64_t seq = 0;
  CameraConfig camera;
  DepthImage depth_m;            ///< z-depth, m; 0 where the sensor gave nothing
  bool no_return_is_far = false;  ///< see depth_image_t.no_return_is_far
};

enum class DepthEncoding { kFloat32, kUint16 };

/// The message of a frame. kUint16 stores round(d / scale_m), clamped to 65535; NaN, ±inf
/// and readings ≤ 0 become 0 (no measurement).
voxplore_msgs::depth_image_t toMessage(const DepthFrame& frame, DepthEncoding encoding = DepthEncoding::kFloat32,
                                       double scale_m = 0.001);
/// The frame of a message. Refuses (false, `why`) sizes out of range, a payload that is not
/// width × height samples of the encoding, an unknown encoding, a scale outside (0, 1] m,
/// intrinsics or a mount the camera type refuses (CameraConfig::validate), and a mount
/// quaternion whose norm is off by more than 1e-3 (it is normalised within that). Decoded
/// NaN, ±inf and negative readings become 0 (no measurement).
bool fromMessage(const voxplore_msgs::depth_image_t& message, DepthFrame* frame, std::string* why);

/// The body's state estimate.
struct Odometry {
  TimeNs stamp_ns = 0;
  std::int64_t seq = 0;
  Transform T_WB = Transform::Identity();
  Vec3 v_W = Vec3::Zero();
  Vec3 omega_B = Vec3::Zero();
  std::int32_t estimator_status = 0;  ///< 0 = healthy
};

voxplore_msgs::odometry_t toMessage(const Odometry& odometry);
/// Refuses non-finite values and an orientation quaternion whose norm is off by more than
/// 1e-3 (normalised within that).
bool fromMessage(const voxplore_msgs::odometry_t& message, Odometry* odometry, std::string* why);

/// A position reference (kind KIND_POSITION) or a velocity reference (KIND_VELOCITY, v and
/// yaw rate commanded).
struct Reference {
  TimeNs stamp_ns = 0;
  std::int64_t seq = 0;
  std::int8_t kind = voxplore_msgs::reference_t::KIND_POSITION;
  FlatReference flat;
  std::string mission_state;
};

voxplore_msgs::reference_t toMessage(const Reference& reference);
/// Refuses an unknown kind and non-finite values of a position or velocity reference.
bool fromMessage(const voxplore_msgs::reference_t& message, Reference* reference, std::string* why);

/// Unit quaternion (w, x, y, z) from a rotation, and back (false when its norm is off by more
/// than 1e-3, or not finite).
void toWxyz(const Mat3& R, double q[4]);
bool fromWxyz(const double q[4], Mat3* R);

/// Decodes received bytes into `message`. LCM's generated decoder trusts the lengths in the
/// bytes: it overflows on a string length of INT32_MIN, throws on one of 0 or less, and sizes
/// an array from its count before it checks the buffer (a 100-byte datagram claiming 2 GB
/// would allocate 2 GB). So the type's layout is walked first, every length checked against
/// the buffer, and what the decoder throws is caught. False with `why` for a wrong type hash,
/// a truncated or hostile buffer, or bytes left over.
bool decode(const void* data, int size, voxplore_msgs::depth_image_t* message, std::string* why);
bool decode(const void* data, int size, voxplore_msgs::odometry_t* message, std::string* why);
bool decode(const void* data, int size, voxplore_msgs::vehicle_state_t* message, std::string* why);
bool decode(const void* data, int size, voxplore_msgs::reference_t* message, std::string* why);
bool decode(const void* data, int size, voxplore_msgs::planner_status_t* message, std::string* why);
bool decode(const void* data, int size, voxplore_msgs::map_summary_t* message, std::string* why);
bool decode(const void* data, int size, voxplore_msgs::mission_state_t* message, std::string* why);
bool decode(const void* data, int size, voxplore_msgs::operator_command_t* message, std::string* why);
bool decode(const void* data, int size, voxplore_msgs::command_ack_t* message, std::string* why);
bool decode(const void* data, int size, voxplore_msgs::sim_clock_t* message, std::string* why);

/// The header of a message stamped t with sequence number seq in `frame_id`.
voxplore_msgs::header_t header(TimeNs t, std::int64_t seq, const std::string& frame_id);

}  // namespace voxplore::msgs
