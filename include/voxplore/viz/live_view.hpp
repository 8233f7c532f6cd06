// What a run shows while it flies: the vehicle's frames, the map, the frontiers scored by the
// lattice, the goals, the path, the trajectory, the depth image and the mission's status, as
// Foxglove messages (foxglove_json) on named channels, sent to a live server, recorded to an
// MCAP file, or both. The simulator and the onboard binary feed it the same way.
//
// Channels (each at its own rate; the plan's channels when a plan arrives):
//   /tf              foxglove.FrameTransforms  world → body → camera
//   /map/occupied    foxglove.SceneUpdate      one entity per map block ("b<index>") holding a
//                                              cube per occupied voxel, coloured by height;
//                                              only the blocks changed since the last message
//                                              (all of them again when someone subscribes,
//                                              deletions for blocks that became empty)
//   /map/frontiers   foxglove.PointCloud       frontier voxels, field "score": the lattice's
//                                              score (thesis §2.5.2) over its maximum
//   /goals           foxglove.SceneUpdate      the goals of the deciding round, coloured by
//                                              gain per second, the chosen one larger
//   /path            foxglove.SceneUpdate      the chosen path (line strip)
//   /trajectory      foxglove.SceneUpdate      the trajectories to fly, sampled every 0.1 s
//   /depth           foxglove.RawImage         16UC1 millimetres, decimated
//   /status          voxplore.Status           mission state, explored m³, coverage, RTF
// plus the server's time messages (simulated time in the simulator).
//
// It never throws once constructed: a recording that cannot be written stops and says why
// (recorderError()); the server never blocks (foxglove_server).
#pragma once

#include <cstdint>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "voxplore/core/depth_image.hpp"
#include "voxplore/core/occupancy_map.hpp"
#include "voxplore/core/pose.hpp"
#include "voxplore/core/time.hpp"
#include "voxplore/lattice/frontier_scorer.hpp"
#include "voxplore/planning/exploration_planner.hpp"

namespace voxplore::viz {

class FoxgloveServer;
class McapWriter;

struct LiveViewConfig {
  /// Messages per second of each channel; 0 turns a channel off. [0, 1000] each.
  double tf_hz = 20.0;
  double map_hz = 1.0;
  double frontiers_hz = 1.0;
  double depth_hz = 2.0;
  double status_hz = 2.0;
  double time_hz = 20.0;
  bool plan = true;  ///< /goals, /path and /trajectory on every plan
  /// Every n-th pixel of every n-th row of the depth image; [1, 64].
  int depth_decimation = 4;
  /// Frontier points at most (a deterministic stride beyond); [1, 10⁷].
  std::size_t max_frontier_points = 200000;
  FrontierScorerConfig scorer;  ///< the lattice's settings for /map/frontiers
  /// Throws InvalidArgument naming the field, its value and the range.
  void validate() const;
  /// Sets a rate by channel name ("tf", "map", "frontiers", "depth", "status", "time"; the
  /// value in Hz) or "depth_decimation". Throws InvalidArgument naming what is wrong.
  void set(const std::string& name, const std::string& value);
};

struct LiveViewStatus {
  std::string state;   ///< the mission's phase or state
  std::string reason;  ///< why (empty while flying)
  double t_s = 0.0;    ///< since the start
  double explored_m3 = 0.0;
  double coverage = std::numeric_limits<double>::quiet_NaN();  ///< NaN: not known (onboard)
  double real_time_factor = std::numeric_limits<double>::quiet_NaN();
};

struct LiveViewChannelStats {
  std::string topic;
  std::uint64_t messages = 0;  ///< built and handed to the sinks
  std::uint64_t bytes = 0;     ///< their payload bytes
};

class LiveView {
 public:
  /// Either sink may be null; both must outlive the view. Advertises the channels on the
  /// server and adds them to the recording. Throws InvalidArgument for a bad config.
  LiveView(const LiveViewConfig& config, FoxgloveServer* server, McapWriter* recorder);
  ~LiveView();
  LiveView(const LiveView&) = delete;
  LiveView& operator=(const LiveView&) = delete;

  /// The vehicle's pose (world ← body) and the camera's mounting (body ← camera).
  void onPose(TimeNs t, const Transform& T_WB, const Transform& T_BC);
  void onDepth(TimeNs t, const DepthImage& depth);
  /// Call as often as convenient (each call costs a time comparison when nothing is due).
  void onMap(TimeNs t, const OccupancyMap& map);
  void onPlan(TimeNs t, const PlanResult& plan);
  void onStatus(TimeNs t, const LiveViewStatus& status);

  std::vector<LiveViewChannelStats> stats() const;
  /// Wall time spent in the calls above (building messages, scoring frontiers, recording), s.
  double busySeconds() const;
  /// Why the recording stopped (empty while it is written).
  const std::string& recorderError() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// The viewer's figures (viewer.json): per channel the messages and payload bytes built and
/// their mean rate over `duration_s`; with a server, what it sent and dropped per channel and
/// its clients; with a recording, its path, messages, chunks and size.
std::string viewerStatsJson(const LiveView& view, const FoxgloveServer* server, const McapWriter* recorder,
                            double duration_s);
/// One line of the same for the console.
std::string viewerStatsLine(const LiveView& view, const FoxgloveServer* server, const McapWriter* recorder,
                            double duration_s);

}  // namespace voxplore::viz
