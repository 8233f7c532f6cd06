// Matching depth frames to the odometry at their stamps (the onboard binary's time matching,
// docs/onboard.md): a bounded, time-ordered window of odometry samples, and the pose at a
// stamp, interpolated between the two samples around it.
//
// Odometry arrives at 100–200 Hz, depth at 20–30 Hz, each stamped with its measurement time;
// the two streams are skewed (a depth frame is stamped mid-exposure and arrives tens of
// milliseconds late) and a network may reorder or lose messages. A depth frame must be
// integrated with the pose at its own stamp: a pose 30 ms off at 1.5 m/s and 90°/s misplaces
// every voxel by 4.5 cm and 2.7°.
#pragma once

#include <cstddef>
#include <cstdint>
#include <deque>

#include "voxplore/core/pose.hpp"
#include "voxplore/core/time.hpp"

namespace voxplore {

struct OdometryBufferConfig {
  /// Interpolate only between two samples at most this far apart, [1e-3, 1] s (longer gaps
  /// are lost odometry: the motion between them is unknown).
  double max_gap_s = 0.1;
  /// Without two samples around it, a stamp within this of the nearest sample takes that
  /// sample, [0, 0.1] s (the bounded skew).
  double max_skew_s = 0.01;
  /// Samples older than the newest by more than this are let go, [0.1, 60] s; a depth frame
  /// older than the window finds no pose.
  double window_s = 2.0;
  /// At most this many samples are kept, [2, 100000] (a bound on memory whatever the rate).
  std::size_t capacity = 4096;

  /// Throws InvalidArgument naming the field.
  void validate() const;
};

struct StampedPose3 {
  TimeNs t_ns = 0;
  Transform T_WB = Transform::Identity();
};

enum class PoseMatch {
  kInterpolated,  ///< between two samples at most max_gap_s apart (or exactly on one)
  kNearest,       ///< the nearest sample, within max_skew_s
  kNotYet,        ///< after the newest sample (beyond the skew): odometry may still come
  kTooOld,        ///< before the oldest sample kept (beyond the skew)
  kGap,           ///< between two samples too far apart, and no sample within the skew
  kEmpty,         ///< no sample yet
};

/// "interpolated", "nearest", "not yet", "too old", "gap", "empty".
const char* poseMatchName(PoseMatch match);

class OdometryBuffer {
 public:
  /// Validates `config` (throws InvalidArgument).
  explicit OdometryBuffer(const OdometryBufferConfig& config = {});

  /// Adds a sample in stamp order (a reordered sample goes where its stamp says). A sample
  /// older than the window, or with the stamp of a sample already kept, is not added and
  /// counted (late() / duplicates()). The pose must be rigid (the caller checks).
  void add(TimeNs t_ns, const Transform& T_WB);

  /// The pose at stamp t: see PoseMatch. *T_WB is set for kInterpolated and kNearest only.
  PoseMatch poseAt(TimeNs t_ns, Transform* T_WB) const;

  std::size_t size() const { return samples_.size(); }
  bool empty() const { return samples_.empty(); }
  TimeNs newest() const { return samples_.empty() ? 0 : samples_.back().t_ns; }
  TimeNs oldest() const { return samples_.empty() ? 0 : samples_.front().t_ns; }
  std::uint64_t late() const { return late_; }
  std::uint64_t duplicates() const { return duplicates_; }
  std::uint64_t reordered() const { return reordered_; }
  const OdometryBufferConfig& config() const { return config_; }

 private:
  OdometryBufferConfig config_;
  std::deque<StampedPose3> samples_;
  std::uint64_t late_ = 0, duplicates_ = 0, reordered_ = 0;
};

/// The pose a fraction w ∈ [0, 1] of the way from T0 to T1: linear in position, spherical
/// (slerp) in orientation. w = 0 and w = 1 give T0 and T1 exactly.
Transform interpolatePose(const Transform& T0, const Transform& T1, double w);

}  // namespace voxplore
