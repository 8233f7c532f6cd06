#include "voxplore/core/odometry_buffer.hpp"

#include <algorithm>
#include <cmath>

#include "voxplore/core/validation.hpp"

namespace voxplore {

void OdometryBufferConfig::validate() const {
  requireInRange("odometry_buffer", "max_gap_s", max_gap_s, 1e-3, 1.0, "s");
  requireInRange("odometry_buffer", "max_skew_s", max_skew_s, 0.0, 0.1, "s");
  requireInRange("odometry_buffer", "window_s", window_s, 0.1, 60.0, "s");
  requireInRange("odometry_buffer", "capacity", static_cast<double>(capacity), 2.0, 100000.0, "");
}

const char* poseMatchName(PoseMatch match) {
  switch (match) {
    case PoseMatch::kInterpolated: return "interpolated";
    case PoseMatch::kNearest: return "nearest";
    case PoseMatch::kNotYet: return "not yet";
    case PoseMatch::kTooOld: return "too old";
    case PoseMatch::kGap: return "gap";
    case PoseMatch::kEmpty: return "empty";
  }
  return "";
}

namespace {
const OdometryBufferConfig& validated(const OdometryBufferConfig& c) {
  c.validate();
  return c;
}
}  // namespace

OdometryBuffer::OdometryBuffer(const OdometryBufferConfig& config) : config_(validated(config)) {}

void OdometryBuffer::add(TimeNs t, const Transform& T_WB) {
  const TimeNs window = nanoseconds(config_.window_s);
  if (!samples_.empty() && t < samples_.back().t_ns - window) {
    ++late_;
    return;
  }
  const auto it = std::lower_bound(samples_.begin(), samples_.end(), t,
                                   [](const StampedPose3& s, TimeNs x) { return s.t_ns < x; });
  if (it != samples_.end() && it->t_ns == t) {
    ++duplicates_;
    return;
  }
  if (it != samples_.end()) ++reordered_;
  samples_.insert(it, StampedPose3{t, T_WB});
  // Let go of what left the window, and of the oldest beyond the capacity.
  const TimeNs newest = samples_.back().t_ns;
  while (!samples_.empty() && samples_.front().t_ns < newest - window) samples_.pop_front();
  while (samples_.size() > config_.capacity) samples_.pop_front();
}

PoseMatch OdometryBuffer::poseAt(TimeNs t, Transform* T_WB) const {
  if (samples_.empty()) return PoseMatch::kEmpty;
  const TimeNs skew = nanoseconds(config_.max_skew_s);
  const auto it = std::lower_bound(samples_.begin(), samples_.end(), t,
                                   [](const StampedPose3& s, TimeNs x) { return s.t_ns < x; });
  if (it != samples_.end() && it->t_ns == t) {
    *T_WB = it->T_WB;
    return PoseMatch::kInterpolated;
  }
  if (it != samples_.begin() && it != samples_.end()) {
    const StampedPose3 &s0 = *std::prev(it), &s1 = *it;
    if (s1.t_ns - s0.t_ns <= nanoseconds(config_.max_gap_s)) {
      const double w = static_cast<double>(t - s0.t_ns) / static_cast<double>(s1.t_ns - s0.t_ns);
      *T_WB = interpolatePose(s0.T_WB, s1.T_WB, w);
      return PoseMatch::kInterpolated;
    }
  }
  // The nearest sample within the skew.
  const StampedPose3* nearest = nullptr;
  TimeNs d_best = 0;
  if (it != samples_.end()) {
    nearest = &*it;
    d_best = it->t_ns - t;
  }
  if (it != samples_.begin() && (nearest == nullptr || t - std::prev(it)->t_ns < d_best)) {
    nearest = &*std::prev(it);
    d_best = t - nearest->t_ns;
  }
  if (d_best <= skew) {
    *T_WB = nearest->T_WB;
    return PoseMatch::kNearest;
  }
  if (it == samples_.end()) return PoseMatch::kNotYet;
  if (it == samples_.begin()) return PoseMatch::kTooOld;
  return PoseMatch::kGap;
}

Transform interpolatePose(const Transform& T0, const Transform& T1, double w) {
  if (w <= 0.0) return T0;
  if (w >= 1.0) return T1;
  const Eigen::Quaterniond q0(T0.rotation()), q1(T1.rotation());
  Transform T = Transform::Identity();
  T.linear() = q0.slerp(w, q1).normalized().toRotationMatrix();
  T.translation() = T0.translation() + w * (T1.translation() - T0.translation());
  return T;
}

}  // namespace voxplore
