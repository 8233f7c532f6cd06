// The onboard binary's logic without its threads and clock (docs/onboard.md): received LCM
// bytes in, the mapping of depth frames matched to odometry, the planner's iterations on a
// snapshot of the map, the full mission's control ticks, and the messages it publishes. The
// threaded runtime (onboard_runtime) calls it on the drone's monotonic clock; the replay of a
// recorded log calls it on the log's clock, faster than real time.
//
// Thread safety: onMessage() from the receiving thread, mapStep() from the mapping thread,
// fieldStep() from the distance field's, plannerMapStep() from the planner map's, planStep()
// from the planning thread and controlStep() from the control thread may run at the same time; each is called from one
// thread at a time. Nothing here throws
// once constructed: bad input is counted and dropped, a failing planner is a fault the
// mission handles.
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "lcm_convert.hpp"
#include "onboard_config.hpp"
#include "voxplore/core/mapper.hpp"
#include "voxplore/core/odometry_buffer.hpp"
#include "voxplore/mission/flight_supervisor.hpp"
#include "voxplore/planning/return_path.hpp"
#include "voxplore/recon/reconstruction_tsdf.hpp"
#include "voxplore/viz/live_view.hpp"

namespace voxplore::onboard {

/// What the binary counted, for its summary and its status messages.
struct OnboardCounters {
  std::uint64_t depth_received = 0, depth_integrated = 0;
  std::map<std::string, std::uint64_t> depth_dropped;  ///< by reason
  std::uint64_t odometry_received = 0, odometry_refused = 0;
  std::uint64_t vehicle_received = 0, commands_received = 0;
  std::uint64_t messages_refused = 0;  ///< bytes that did not decode
  std::uint64_t plans = 0, plan_faults = 0, return_paths = 0;
  std::uint64_t control_ticks = 0, control_overruns = 0, mapping_overruns = 0, watchdog_trips = 0;
  std::uint64_t references_sent = 0, safety_stops = 0;
  /// Frames for a planner's own map: handed over, and replaced before its thread took them.
  std::uint64_t planner_map_frames = 0, planner_map_superseded = 0;
  /// Depth stamp to the end of its integration, s: median and 99th percentile (of the last
  /// 10 000 frames).
  double map_latency_median_s = 0.0, map_latency_p99_s = 0.0;
  /// Depth stamp to the first reference computed from a plan whose map contained the frame
  /// (the newest frame in the planner's snapshot), s.
  double plan_latency_median_s = 0.0, plan_latency_p99_s = 0.0;
};

class OnboardCore {
 public:
  using Publish = std::function<void(const char* channel, const std::vector<std::uint8_t>& bytes)>;
  using Clock = std::function<TimeNs()>;

  /// Validates `config` (throws InvalidArgument / the planner registry's errors). `clock`
  /// reads the time the calls are given (for durations within a call).
  OnboardCore(const OnboardConfig& config, Publish publish, Clock clock);
  ~OnboardCore();
  OnboardCore(const OnboardCore&) = delete;
  OnboardCore& operator=(const OnboardCore&) = delete;

  /// Shows the flight (a live server, a recording): the newest pose and the mission's status
  /// from the control thread, each integrated depth frame and the map from the mapping
  /// thread (under the map's lock, at the view's rates), the plans as the mission takes them.
  /// `view` must outlive the core's threads; call before they start. Null: none.
  void setLiveView(viz::LiveView* view) { view_ = view; }

  /// Bytes received on `channel` at t_rx (channels the binary does not read are ignored).
  void onMessage(const std::string& channel, const void* data, int size, TimeNs t_rx);

  /// Maps the depth frames whose pose is known at time t (and drops those that cannot get
  /// one); returns how many it took off the queue.
  std::size_t mapStep(TimeNs t);
  /// The distance field's periodic refresh (MapperConfig::edf_period_s) at time t, for its
  /// own thread; true when it refreshed.
  bool fieldStep(TimeNs t);
  /// True when depth frames wait to be mapped.
  bool depthPending() const;
  /// A planner with a map of its own (NBVP's and AEP's OctoMap, ExplorationPlanner::observes)
  /// gets the mapped frames on a thread of its own, so that its slower update never delays
  /// voxplore's map: mapStep() leaves the newest frame here (one that was not taken yet is
  /// replaced and counted, planner_map_superseded), and this hands it to the planner. True
  /// when it took one.
  bool plannerMapStep();
  /// Waits up to timeout_s for such a frame (for the planner map's thread).
  bool waitForPlannerFrame(double timeout_s);

  /// Runs the pending planning or return request, if any (blocking for the iteration);
  /// returns false at once when none is pending. `now` reads the clock (for the latency).
  bool planStep();
  /// Waits up to timeout_s for a request (for the planning thread); true when one is pending.
  bool waitForRequest(double timeout_s);
  bool requestPending() const;

  /// One control tick at time t: inputs into the mission, the mission's tick, the reference
  /// out, the status at its rate. Returns the mission's output.
  FlightOutput controlStep(TimeNs t);
  /// Counts a control period missed (the runtime's deadline passed).
  void countControlOverrun() { ++overruns_control_; }

  FlightState state() const;
  /// The newest control tick's FlightOutput::arm (readable while the tick publishes).
  bool armWanted() const { return arm_wanted_.load(); }
  std::string stateReason() const;
  OnboardCounters counters() const;
  /// The transitions so far, as "t_s,from,to,reason" lines.
  std::string transitionsCsv() const;
  /// Writes map.vxm, reconstruction.ply (when enabled), transitions.csv and summary.json into
  /// `dir` (created), each atomically; `extra_json` (members "\"key\": value", comma-separated)
  /// goes at the end of summary.json's object. Throws Error on failure.
  void writeOutputs(const std::string& dir, const std::string& extra_json = "") const;
  const OnboardConfig& config() const { return config_; }
  /// The map (only while no other thread runs).
  const OccupancyMap& map() const { return mapper_.map(); }

 private:
  struct PlanJob;
  struct PlanAnswer;
  void publishStatus(TimeNs t);
  void drop(const std::string& reason);

  OnboardConfig config_;
  Publish publish_;
  Clock clock_;
  PinholeCamera camera_;

  // Inputs (inputs_mutex_).
  mutable std::mutex inputs_mutex_;
  OdometryBuffer odometry_;
  struct Pending {
    msgs::DepthFrame frame;
    TimeNs t_rx = 0;
  };
  std::deque<Pending> depth_queue_;
  std::vector<std::pair<TimeNs, Transform>> odometry_new_;  ///< for the mission, in arrival order
  std::vector<TimeNs> depth_integrated_;                     ///< stamps, for the mission
  std::optional<std::pair<TimeNs, VehicleStatus>> vehicle_;
  std::vector<voxplore_msgs::operator_command_t> commands_;
  OnboardCounters counters_;
  std::vector<double> map_latency_s_, plan_latency_s_;

  // The map (map_mutex_).
  mutable std::mutex map_mutex_;
  Mapper mapper_;
  std::unique_ptr<ReconstructionTsdf> recon_;
  TimeNs last_recon_t_ = 0;
  TimeNs previous_frame_t_ = -1;
  bool recon_started_ = false;
  TimeNs newest_integrated_ = -1;
  std::atomic<std::uint64_t> map_version_{0};
  std::atomic<TimeNs> mapping_progress_t_{0};  ///< when the mapping thread last took a frame
  std::atomic<std::uint64_t> overruns_mapping_{0};
  std::atomic<std::uint64_t> overruns_control_{0};

  // Planning (plan_mutex_).
  mutable std::mutex plan_mutex_;
  std::condition_variable plan_cv_;
  std::unique_ptr<PlanJob> job_;
  std::vector<PlanAnswer> answers_;
  std::atomic<TimeNs> planning_since_{-1};  ///< when the running iteration started (-1: idle)
  std::unique_ptr<ExplorationPlanner> planner_;

  // The planner's own map (planner_frame_mutex_).
  struct PlannerFrame {
    DepthImage depth_m;
    Transform T_WC = Transform::Identity();
    double t_s = 0.0;
  };
  mutable std::mutex planner_frame_mutex_;
  std::condition_variable planner_frame_cv_;
  std::optional<PlannerFrame> planner_frame_;
  std::uint64_t planner_frames_ = 0, planner_superseded_ = 0;

  // Control (the control thread only, but read by state() under control_mutex_).
  mutable std::mutex control_mutex_;
  FlightSupervisor supervisor_;
  std::int64_t seq_reference_ = 0, seq_status_ = 0;
  TimeNs next_status_t_ = 0;
  std::uint64_t transitions_published_ = 0;
  std::uint64_t safety_checked_version_ = 0;
  TimeNs pending_plan_frame_t_ = -1;
  double summary_explored_m3_ = 0.0, summary_occupied_m3_ = 0.0;  ///< the last map summary's figures
  std::int64_t summary_frontiers_ = 0;  ///< newest frame in the snapshot of the plan being flown next
  bool mapping_stuck_ = false, planning_stuck_ = false;
  std::atomic<bool> arm_wanted_{false};

  // The viewer (view_mutex_: its calls come from the mapping and the control threads; taken
  // after map_mutex_, never before it).
  viz::LiveView* view_ = nullptr;
  std::mutex view_mutex_;
};

}  // namespace voxplore::onboard
