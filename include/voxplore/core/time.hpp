// Time stamps of the callers' clocks. The library owns no clock: the simulator passes
// simulated time, the onboard binary a monotonic clock.
#pragma once

#include <cmath>
#include <cstdint>

namespace voxplore {

/// Nanoseconds on the caller's clock. Integer so that elapsed times are exact whatever the
/// clock's origin.
using TimeNs = std::int64_t;

/// Elapsed seconds from t0 to t1 (one correctly rounded division of an exact integer).
inline double secondsBetween(TimeNs t0, TimeNs t1) { return static_cast<double>(t1 - t0) / 1e9; }

/// Nearest whole number of nanoseconds of a duration in seconds.
inline TimeNs nanoseconds(double seconds) { return static_cast<TimeNs>(std::llround(seconds * 1e9)); }

}  // namespace voxplore
