// voxplore-onboard's threads around OnboardCore (docs/onboard.md): LCM receiving, mapping,
// planning and the control loop, on the runtime clock (monotonic, or the simulator's), with the recording of the traffic
// to an LCM log and the replay of such a log.
#pragma once

#include <atomic>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include <lcm/lcm-cpp.hpp>

#include "onboard_core.hpp"
#include "runtime_clock.hpp"
#include "voxplore/links/byte_transport.hpp"
#include "voxplore/links/mavlink_link.hpp"

namespace voxplore::onboard {

class OnboardRuntime {
 public:
  /// Subscribes on `lcm` (which must outlive this object). With `dispatch`, a thread of its
  /// own calls lcm.handleTimeout(); without, the caller dispatches (several users of one
  /// memq:// instance in one process). With `record_path`, every message received and
  /// published is written to that LCM log (lcm-logplayer reads it). With link: mavlink it opens
  /// the serial port or binds the UDP port. Throws Error when the log cannot be created or the
  /// UDP port cannot be bound (a serial port that is not there yet is retried).
  OnboardRuntime(const OnboardConfig& config, lcm::LCM& lcm, bool dispatch, const std::string& record_path = "");
  ~OnboardRuntime();
  OnboardRuntime(const OnboardRuntime&) = delete;
  OnboardRuntime& operator=(const OnboardRuntime&) = delete;

  /// Starts the threads.
  void start();
  /// Stops and joins them (idempotent); the last reference sent is KIND_NONE (stop commanding).
  void stop();
  bool running() const { return running_; }

  OnboardCore& core() { return *core_; }
  /// The clock every stamp of the contract is on (config clock: monotonic or sim).
  RuntimeClock& clock() { return clock_; }
  /// The core's outputs (OnboardCore::writeOutputs) with the runtime's own figures in
  /// summary.json: the clock ("clock") and, with link: mavlink, the link's counters ("mavlink").
  void writeOutputs(const std::string& dir) const;
  /// The MAVLink link (link: mavlink), or null.
  const links::MavlinkLink* mavlinkLink() const { return mavlink_.get(); }
  /// With link: can, the CAN stack under the MAVLink link.
  links::DroneCanTunnelPort* canPort() const { return can_port_; }

 private:
  void handle(const lcm::ReceiveBuffer* rbuf, const std::string& channel);
  void publish(const char* channel, const std::vector<std::uint8_t>& bytes);
  void record(const std::string& channel, const void* data, int size);
  /// link: mavlink — a reference the core published, to the flight controller, and the link's
  /// state back into the core (and out on VOXPLORE_VEHICLE).
  void toFlightController(const std::vector<std::uint8_t>& reference_bytes);

  OnboardConfig config_;
  lcm::LCM& lcm_;
  bool dispatch_;
  RuntimeClock clock_;
  std::unique_ptr<OnboardCore> core_;
  std::vector<lcm::Subscription*> subscriptions_;
  std::unique_ptr<lcm::LogFile> log_;
  std::mutex publish_mutex_, log_mutex_;
  std::int64_t log_events_ = 0;
  std::atomic<bool> running_{false};
  std::vector<std::thread> threads_;
  std::unique_ptr<links::ByteTransport> transport_;
  links::DroneCanTunnelPort* can_port_ = nullptr;  ///< transport_ with link: can
  std::unique_ptr<links::MavlinkLink> mavlink_;
  std::int64_t vehicle_seq_ = 0;
  bool disarm_asked_ = false;
};

/// The result of a replay.
struct ReplayResult {
  std::uint64_t events = 0;     ///< log events read
  std::uint64_t fed = 0;        ///< of them fed to the core (depth, odometry, vehicle, commands)
  double log_duration_s = 0.0;
  double wall_s = 0.0;
};

/// Re-runs mapping and planning on a recorded log, on the log's clock and as fast as it
/// goes: depth, odometry, vehicle state and operator commands are fed in their recorded order
/// (at their receive times), the control tick runs every 1 / control_rate_hz of log time, and
/// every planning request is answered before the next tick. Nothing is flown: the recorded
/// odometry is the motion. Writes the outputs (OnboardCore::writeOutputs) to out_dir. Throws
/// Error for a log that cannot be read. With `view`, the replay is shown or recorded as the
/// flight would have been (on the log's clock).
ReplayResult replayLog(const OnboardConfig& config, const std::string& log_path, const std::string& out_dir,
                       viz::LiveView* view = nullptr);

}  // namespace voxplore::onboard
