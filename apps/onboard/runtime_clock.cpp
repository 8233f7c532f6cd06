#include "runtime_clock.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <thread>

namespace voxplore::onboard {

TimeNs monotonicNow() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

TimeNs RuntimeClock::now() {
  const TimeNs wall = monotonicNow();
  std::lock_guard<std::mutex> lk(mutex_);
  TimeNs t = wall;
  if (sim_ && have_) {
    const TimeNs since = wall - wall_msg_;
    if (since >= kSourceLost && !lost_) {
      lost_ = true;
      ++stats_.source_lost;
    }
    const TimeNs ahead = static_cast<TimeNs>(std::llround(static_cast<double>(since) * stats_.rate_factor));
    t = t_msg_ + (lost_ ? ahead : std::min(ahead, kHoldAhead));
  }
  last_ = std::max(last_, t);
  return last_;
}

void RuntimeClock::onClock(TimeNs t, double rate_factor) {
  const TimeNs wall = monotonicNow();
  std::lock_guard<std::mutex> lk(mutex_);
  if (!sim_) return;
  if (!std::isfinite(rate_factor) || rate_factor <= 0.0 || rate_factor > 1000.0 || (have_ && t < t_msg_)) {
    ++stats_.refused;
    return;
  }
  have_ = true;
  lost_ = false;
  t_msg_ = t;
  wall_msg_ = wall;
  stats_.rate_factor = rate_factor;
  ++stats_.messages;
}

void RuntimeClock::countRefused() {
  std::lock_guard<std::mutex> lk(mutex_);
  ++stats_.refused;
}

void RuntimeClock::sleepUntil(TimeNs t, const std::atomic<bool>& running) {
  if (!sim_) {
    timespec ts;
    ts.tv_sec = static_cast<time_t>(t / 1000000000);
    ts.tv_nsec = static_cast<long>(t % 1000000000);
    while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
    }
    return;
  }
  while (running) {
    const TimeNs n = now();
    if (n >= t) return;
    double rate = 1.0;
    {
      std::lock_guard<std::mutex> lk(mutex_);
      rate = stats_.rate_factor;
    }
    const double wall_s = std::min(static_cast<double>(t - n) / 1e9 / rate, 0.01);
    std::this_thread::sleep_for(std::chrono::duration<double>(std::max(wall_s, 1e-4)));
  }
}

RuntimeClock::Stats RuntimeClock::stats() const {
  std::lock_guard<std::mutex> lk(mutex_);
  return stats_;
}

}  // namespace voxplore::onboard
