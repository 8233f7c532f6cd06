// Recorded depth sequences with known camera poses, in the two layouts researchers already
// have: the TUM RGB-D benchmark (depth.txt + groundtruth.txt, 16-bit PNG) and Microsoft's
// 7-Scenes (frame-NNNNNN.depth.png + frame-NNNNNN.pose.txt). Listing a sequence never fails
// on one bad frame: a frame without a usable pose is listed with the reason.
#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "voxplore/core/camera.hpp"
#include "voxplore/core/depth_image.hpp"
#include "voxplore/core/pose.hpp"

namespace voxplore::maptool {

enum class DatasetLayout { kTum, kSevenScenes };
const char* layoutName(DatasetLayout layout);

/// One depth frame of a sequence.
struct DatasetFrame {
  std::string id;          ///< TUM: the depth timestamp as written; 7-Scenes: "frame-000012"
  double stamp_s = 0.0;    ///< TUM: depth timestamp; 7-Scenes: the frame number
  std::string depth_path;  ///< the depth image's path ("" when the sequence lists none)
  bool has_pose = false;
  Transform T_WC = Transform::Identity();  ///< camera-to-world as read (rigidity not yet checked)
  std::string no_pose_reason;              ///< why has_pose is false
};

/// A TUM trajectory line: timestamp, position, orientation (qx qy qz qw in the file).
struct StampedPose {
  double t_s = 0.0;
  Vec3 p_W = Vec3::Zero();
  Eigen::Quaterniond q_WC = Eigen::Quaterniond::Identity();
};

/// How TUM depth stamps find their pose in groundtruth.txt (100 Hz motion capture).
struct TumAssociation {
  /// A stamp within this of a trajectory sample takes that sample; between two samples at
  /// most max_gap_s apart it is interpolated (linear in position, spherical in orientation).
  double max_dt_s = 0.02;  ///< TUM's associate.py default
  double max_gap_s = 0.1;  ///< ten missed motion-capture samples
};

/// Parses a TUM trajectory ("timestamp tx ty tz qx qy qz qw" per line, '#' comments). A
/// malformed line (field count, not a number, a quaternion far from unit norm) or a stamp out
/// of order throws FormatError naming the line; with `skipped` given, such a line is left out
/// and its message appended there instead (a recording's damaged line costs only the frames
/// that needed it). `name` is used in the messages.
std::vector<StampedPose> parseTumTrajectory(const std::string& text, const std::string& name,
                                            std::vector<std::string>* skipped = nullptr);

/// The pose at stamp t (see TumAssociation); false with the reason when there is none.
bool poseAt(const std::vector<StampedPose>& trajectory, double t_s, const TumAssociation& assoc, Transform* T_WC,
            std::string* why);

/// Parses a 7-Scenes pose file: a 4 × 4 camera-to-world matrix, row by row. Throws
/// FormatError naming the file for a malformed one.
Transform parseSevenScenesPose(const std::string& text, const std::string& name);

/// The frames of a TUM sequence folder (depth.txt, groundtruth.txt), in depth.txt's order.
/// Damaged trajectory lines are skipped and described in `skipped_lines`. Throws Error when
/// either file is missing or too large.
std::vector<DatasetFrame> listTumFrames(const std::string& dir, const TumAssociation& assoc,
                                        std::vector<std::string>* skipped_lines = nullptr);
/// The frames of a 7-Scenes sequence folder: every frame number that has a depth image or a
/// pose file, in order. Throws Error when the folder holds neither.
std::vector<DatasetFrame> listSevenScenesFrames(const std::string& dir);

/// How raw 16-bit depth becomes metres: d = raw / depth_scale (TUM 5000, 7-Scenes 1000 per
/// metre), computed in double and stored as float; raw codes in `invalid_raw` (0, the 65535
/// saturation code of 7-Scenes and Kinect) become NaN, no reading.
struct DepthDecoding {
  double depth_scale = 5000.0;
  std::vector<std::uint16_t> invalid_raw = {0};
};

/// Why a depth image was not decoded.
enum class DecodeStatus { kOk, kMissing, kUnreadable, kWrongSize };

/// Reads a 16-bit single-channel PNG into `out` (sized as the camera). The PNG header is read
/// first: an image of another size is refused before OpenCV allocates it. `why` says what was
/// wrong.
DecodeStatus decodeDepthPng(const std::string& path, const DepthDecoding& decoding, const PinholeCamera& camera,
                            DepthImage* out, std::string* why);

/// Metres of one raw value (the exact conversion decodeDepthPng applies).
inline float depthOfRaw(std::uint16_t raw, const DepthDecoding& d) {
  for (const std::uint16_t code : d.invalid_raw)
    if (raw == code) return std::numeric_limits<float>::quiet_NaN();
  return static_cast<float>(raw / d.depth_scale);
}

}  // namespace voxplore::maptool
