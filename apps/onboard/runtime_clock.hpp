// The clock voxplore-onboard's threads run on (docs/onboard.md "Clocks"): CLOCK_MONOTONIC on
// the drone (clock: monotonic), or the simulator's clock in SITL at a rate factor other than
// 1 (clock: sim), which the simulator publishes on VOXPLORE_CLOCK. Every stamp the binary
// compares (odometry and depth ages, failsafe timers, the control period, the MAVLink link's
// timeouts) is on this clock, so that the mission sees simulated time whatever its pace.
#pragma once

#include <atomic>
#include <cstdint>
#include <mutex>

#include "voxplore/core/time.hpp"

namespace voxplore::onboard {

/// Nanoseconds of CLOCK_MONOTONIC (std::chrono::steady_clock on Linux).
TimeNs monotonicNow();

class RuntimeClock {
 public:
  /// `follow_sim`: follow VOXPLORE_CLOCK (onClock); until its first message the clock reads
  /// CLOCK_MONOTONIC (the simulator's stamps start there).
  explicit RuntimeClock(bool follow_sim) : sim_(follow_sim) {}

  bool followsSim() const { return sim_; }

  /// Now, never less than a value returned before. Following the simulator: the last clock
  /// message's time advanced at its rate factor by the wall time since it arrived, by at most
  /// kHoldAhead (a simulator that stalls for a moment stalls this clock too); when no message
  /// came for kSourceLost of wall time the simulator is taken for gone and the clock runs on
  /// at the last rate factor, so that the failsafes' timers still run out.
  TimeNs now();
  /// A VOXPLORE_CLOCK message: simulated time `t` at `rate_factor` (> 0, finite; anything else
  /// is refused and counted, as a time behind the newest one received).
  void onClock(TimeNs t, double rate_factor);
  /// A VOXPLORE_CLOCK message that did not decode.
  void countRefused();
  /// Sleeps until now() >= t, or `running` turns false (checked at least every 10 ms).
  void sleepUntil(TimeNs t, const std::atomic<bool>& running);

  struct Stats {
    std::uint64_t messages = 0;   ///< clock messages taken
    std::uint64_t refused = 0;    ///< messages with a bad rate or a time behind the last one
    std::uint64_t source_lost = 0;  ///< times the messages stopped for kSourceLost
    double rate_factor = 1.0;     ///< the last one received
  };
  Stats stats() const;

  static constexpr TimeNs kHoldAhead = 100'000'000;     ///< 0.1 s of simulated time
  static constexpr TimeNs kSourceLost = 1'000'000'000;  ///< 1 s of wall time

 private:
  const bool sim_;
  mutable std::mutex mutex_;
  bool have_ = false;        ///< a clock message arrived
  TimeNs t_msg_ = 0;         ///< its simulated time
  TimeNs wall_msg_ = 0;      ///< CLOCK_MONOTONIC when it arrived
  TimeNs last_ = INT64_MIN;  ///< the largest value now() returned
  bool lost_ = false;
  Stats stats_;
};

}  // namespace voxplore::onboard
