#include "voxplore/viz/live_view.hpp"

#include <algorithm>
#include <cmath>
#include <chrono>
#include <cstdio>
#include <unordered_map>

#include "voxplore/core/error.hpp"
#include "voxplore/planning/min_snap_trajectory.hpp"
#include "voxplore/viz/foxglove_json.hpp"
#include "voxplore/viz/foxglove_server.hpp"
#include "voxplore/viz/mcap_writer.hpp"

namespace voxplore::viz {

namespace {

void checkRate(const char* name, double hz) {
  if (!std::isfinite(hz) || hz < 0.0 || hz > 1000.0)
    throw InvalidArgument("live view: " + std::string(name) + " " + std::to_string(hz) + " Hz outside [0, 1000]");
}

const char* kStatusSchema =
    R"({"title":"voxplore.Status","type":"object","properties":{"timestamp":{"type":"object","properties":)"
    R"({"sec":{"type":"integer"},"nsec":{"type":"integer"}}},"state":{"type":"string"},"reason":{"type":"string"},)"
    R"("t_s":{"type":"number"},"explored_m3":{"type":"number"},"coverage":{"type":["number","null"]},)"
    R"("real_time_factor":{"type":["number","null"]}}})";

std::uint64_t stamp(TimeNs t) { return t < 0 ? 0 : static_cast<std::uint64_t>(t); }

}  // namespace

void LiveViewConfig::validate() const {
  checkRate("tf_hz", tf_hz);
  checkRate("map_hz", map_hz);
  checkRate("frontiers_hz", frontiers_hz);
  checkRate("depth_hz", depth_hz);
  checkRate("status_hz", status_hz);
  checkRate("time_hz", time_hz);
  if (depth_decimation < 1 || depth_decimation > 64)
    throw InvalidArgument("live view: depth_decimation " + std::to_string(depth_decimation) + " outside [1, 64]");
  if (max_frontier_points < 1 || max_frontier_points > 10000000)
    throw InvalidArgument("live view: max_frontier_points " + std::to_string(max_frontier_points) + " outside [1, 10000000]");
  scorer.validate();
}

void LiveViewConfig::set(const std::string& name, const std::string& value) {
  std::size_t used = 0;
  double v = 0.0;
  try {
    v = std::stod(value, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || used != value.size())
    throw InvalidArgument("live view: " + name + " = '" + value + "' is not a number");
  if (name == "depth_decimation") {
    if (v != std::floor(v) || v < 1 || v > 64)
      throw InvalidArgument("live view: depth_decimation " + value + " is not a whole number in [1, 64]");
    depth_decimation = static_cast<int>(v);
    return;
  }
  double* rate = name == "tf"          ? &tf_hz
                 : name == "map"       ? &map_hz
                 : name == "frontiers" ? &frontiers_hz
                 : name == "depth"     ? &depth_hz
                 : name == "status"    ? &status_hz
                 : name == "time"      ? &time_hz
                                       : nullptr;
  if (!rate)
    throw InvalidArgument("live view: unknown setting '" + name +
                          "'; known: tf, map, frontiers, depth, status, time (Hz), depth_decimation");
  checkRate(name.c_str(), v);
  *rate = v;
}

struct LiveView::Impl {
  enum Channel { kTf, kOccupied, kFrontiers, kGoals, kPath, kTrajectory, kDepth, kStatus, kCount };
  struct Sink {
    std::uint32_t server_id = 0;
    std::uint16_t mcap_id = 0;
    LiveViewChannelStats stats;
  };

  LiveViewConfig cfg;
  FoxgloveServer* server;
  McapWriter* recorder;
  std::string recorder_error;
  Sink sinks[kCount];
  TimeNs next_tf = std::numeric_limits<TimeNs>::min(), next_map = next_tf, next_frontiers = next_tf, next_depth = next_tf,
         next_status = next_tf, next_time = next_tf;
  FrontierScorer scorer;
  // /map/occupied: per block, a signature of its occupied voxels as last sent (absent: empty).
  std::unordered_map<std::size_t, std::uint64_t> sent_blocks;
  std::uint64_t map_version = 0;
  bool map_sent_once = false;
  std::uint64_t occupied_subscriptions = 0;
  std::uint64_t occupied_dropped = 0;  ///< the server's drops on /map/occupied, as last seen
  TimeNs last_full_map = std::numeric_limits<TimeNs>::min();
  double busy_s = 0.0;

  Impl(const LiveViewConfig& c, FoxgloveServer* s, McapWriter* r) : cfg(c), server(s), recorder(r), scorer(c.scorer) {
    struct Def {
      Channel c;
      const char* topic;
      const char* schema;
    };
    const Def defs[] = {{kTf, "/tf", "foxglove.FrameTransforms"},       {kOccupied, "/map/occupied", "foxglove.SceneUpdate"},
                        {kFrontiers, "/map/frontiers", "foxglove.PointCloud"}, {kGoals, "/goals", "foxglove.SceneUpdate"},
                        {kPath, "/path", "foxglove.SceneUpdate"},       {kTrajectory, "/trajectory", "foxglove.SceneUpdate"},
                        {kDepth, "/depth", "foxglove.RawImage"},        {kStatus, "/status", "voxplore.Status"}};
    std::uint16_t mcap_schema[kCount] = {};
    for (const Def& d : defs) {
      const std::string schema = d.c == kStatus ? std::string(kStatusSchema) : foxgloveJsonSchema(d.schema);
      sinks[d.c].stats.topic = d.topic;
      if (server) sinks[d.c].server_id = server->addChannel(FoxgloveChannel{d.topic, "json", d.schema, schema, "jsonschema"});
      if (recorder) {
        // One schema record per schema name.
        std::uint16_t sid = 0;
        for (const Def& e : defs)
          if (e.c < d.c && std::string(e.schema) == d.schema) sid = mcap_schema[e.c];
        if (sid == 0) sid = recorder->addSchema(d.schema, "jsonschema", schema);
        mcap_schema[d.c] = sid;
        sinks[d.c].mcap_id = recorder->addChannel(sid, d.topic, "json");
      }
    }
  }

  /// True when channel `c`'s message would reach someone (so that it is worth building).
  bool wanted(Channel c) const {
    return (recorder && recorder_error.empty()) || (server && server->hasSubscribers(sinks[c].server_id));
  }

  void send(Channel c, TimeNs t, const std::string& payload) {
    Sink& s = sinks[c];
    ++s.stats.messages;
    s.stats.bytes += payload.size();
    if (server) server->publish(s.server_id, stamp(t), payload);
    if (recorder && recorder_error.empty()) {
      try {
        recorder->write(s.mcap_id, stamp(t), stamp(t), payload);
      } catch (const std::exception& e) {
        recorder_error = e.what();
      }
    }
  }

  static bool due(TimeNs t, TimeNs* next, double hz) {
    if (hz <= 0.0 || t < *next) return false;
    const TimeNs period = nanoseconds(1.0 / hz);
    // A caller that fell behind does not get a burst: the next one is a period from now.
    *next = (*next == std::numeric_limits<TimeNs>::min() || t - *next >= period) ? t + period : *next + period;
    return true;
  }

  void time(TimeNs t) {
    if (server && due(t, &next_time, cfg.time_hz)) server->broadcastTime(stamp(t));
  }

  void occupied(TimeNs t, const OccupancyMap& map) {
    bool full = !map_sent_once;
    if (server) {
      const std::uint64_t made = server->subscriptionsMade(sinks[kOccupied].server_id);
      if (made != occupied_subscriptions) full = true;  // someone new: the whole map again
      occupied_subscriptions = made;
      // A client lost blocks (it fell behind): the whole map again, at most every 10 s.
      const FoxgloveServerStats ss = server->stats();
      const std::uint64_t dropped = sinks[kOccupied].server_id <= ss.channels.size() ? ss.channels[sinks[kOccupied].server_id - 1].dropped : 0;
      if (dropped != occupied_dropped && (last_full_map == std::numeric_limits<TimeNs>::min() || t - last_full_map >= nanoseconds(10.0))) {
        full = true;
        occupied_dropped = dropped;
      }
    }
    if (!wanted(kOccupied)) return;
    if (!full && map.version() == map_version) return;
    IndexBox region = full ? IndexBox{Index3::Zero(), map.dims()} : map.changedRegionSince(map_version);
    map_version = map.version();
    map_sent_once = true;
    if (full) last_full_map = t;
    const double r = map.resolution();
    const double z0 = map.origin_W().z(), z_span = std::max(r, static_cast<double>(map.dims().z()) * r);
    std::vector<std::string> deleted;
    std::vector<SceneEntity> entities;
    const int E = OccupancyMap::kBlockEdge;
    const Index3 b_lo = region.min / E;
    const Index3 b_hi = (region.max + Index3::Constant(E - 1)) / E;  // exclusive
    for (int bz = b_lo.z(); bz < b_hi.z(); ++bz)
      for (int by = b_lo.y(); by < b_hi.y(); ++by)
        for (int bx = b_lo.x(); bx < b_hi.x(); ++bx) {
          const std::size_t b = map.blockOf(Index3(bx * E, by * E, bz * E));
          const IndexBox box = map.blockBox(b);
          SceneEntity en;
          std::uint64_t sig = 1469598103934665603ull;  // FNV-1a over the occupied voxels' offsets
          for (int z = box.min.z(); z < box.max.z(); ++z)
            for (int y = box.min.y(); y < box.max.y(); ++y)
              for (int x = box.min.x(); x < box.max.x(); ++x) {
                const Index3 ijk(x, y, z);
                if (map.state(ijk) != VoxelState::kOccupied) continue;
                const std::uint64_t off = static_cast<std::uint64_t>(((z - box.min.z()) * E + (y - box.min.y())) * E + (x - box.min.x()));
                sig = (sig ^ off) * 1099511628211ull;
                const Vec3 c = map.voxelCenter_W(ijk);
                Rgba color = colorMap((c.z() - z0) / z_span);
                en.cubes.push_back(Cube{c, Vec3::Constant(r), color});
              }
          const auto it = sent_blocks.find(b);
          if (en.cubes.empty()) {
            if (it != sent_blocks.end()) {
              deleted.push_back("b" + std::to_string(b));
              sent_blocks.erase(it);
            }
            continue;
          }
          if (!full && it != sent_blocks.end() && it->second == sig) continue;
          sent_blocks[b] = sig;
          en.id = "b" + std::to_string(b);
          entities.push_back(std::move(en));
        }
    if (deleted.empty() && entities.empty()) return;
    // Large updates go out in parts of at most ~20 000 cubes, so no single message is huge.
    std::vector<SceneEntity> part;
    std::size_t part_cubes = 0;
    for (std::size_t i = 0; i < entities.size(); ++i) {
      part_cubes += entities[i].cubes.size();
      part.push_back(std::move(entities[i]));
      if (part_cubes >= 20000 || i + 1 == entities.size()) {
        send(kOccupied, t, sceneUpdateJson(t, "world", deleted, part));
        deleted.clear();
        part.clear();
        part_cubes = 0;
      }
    }
    if (!deleted.empty()) send(kOccupied, t, sceneUpdateJson(t, "world", deleted, {}));
  }

  void frontiers(TimeNs t, const OccupancyMap& map) {
    if (!wanted(kFrontiers)) return;
    const std::vector<ScoredFrontier> scored = scorer.score(map);
    float top = 0.0f;
    for (const ScoredFrontier& f : scored) top = std::max(top, f.score);
    const std::size_t stride = (scored.size() + cfg.max_frontier_points - 1) / cfg.max_frontier_points;
    std::vector<CloudPoint> pts;
    pts.reserve(scored.size() / std::max<std::size_t>(1, stride) + 1);
    for (std::size_t i = 0; i < scored.size(); i += std::max<std::size_t>(1, stride)) {
      const ScoredFrontier& f = scored[i];
      pts.push_back(CloudPoint{static_cast<float>(f.p_W.x()), static_cast<float>(f.p_W.y()), static_cast<float>(f.p_W.z()),
                               top > 0.0f ? f.score / top : 0.0f});
    }
    send(kFrontiers, t, pointCloudJson(t, "world", pts, "score"));
  }
};

namespace {

/// Adds the wall time of its scope to `*total`.
struct BusyTimer {
  explicit BusyTimer(double* total) : total_(total), t0_(std::chrono::steady_clock::now()) {}
  ~BusyTimer() { *total_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count(); }
  double* total_;
  std::chrono::steady_clock::time_point t0_;
};

}  // namespace

LiveView::LiveView(const LiveViewConfig& config, FoxgloveServer* server, McapWriter* recorder) {
  config.validate();
  impl_ = std::make_unique<Impl>(config, server, recorder);
}

LiveView::~LiveView() = default;

void LiveView::onPose(TimeNs t, const Transform& T_WB, const Transform& T_BC) {
  Impl& m = *impl_;
  const BusyTimer busy(&m.busy_s);
  try {
    m.time(t);
    if (!Impl::due(t, &m.next_tf, m.cfg.tf_hz) || !m.wanted(Impl::kTf)) return;
    m.send(Impl::kTf, t, frameTransformsJson(t, {{"world", "body", T_WB}, {"body", "camera", T_BC}}));
  } catch (const std::exception&) {
    // Out of memory while building a message: this one is not shown; the flight goes on.
  }
}

void LiveView::onDepth(TimeNs t, const DepthImage& depth) {
  Impl& m = *impl_;
  const BusyTimer busy(&m.busy_s);
  try {
    if (!Impl::due(t, &m.next_depth, m.cfg.depth_hz) || !m.wanted(Impl::kDepth)) return;
    const int d = m.cfg.depth_decimation;
    const int w = (depth.width() + d - 1) / d, h = (depth.height() + d - 1) / d;
    std::vector<float> px(static_cast<std::size_t>(w) * h);
    for (int v = 0; v < h; ++v) {
      const float* row = depth.row(v * d);
      for (int u = 0; u < w; ++u) px[static_cast<std::size_t>(v) * w + u] = row[u * d];
    }
    m.send(Impl::kDepth, t, rawImageJson(t, "camera", w, h, px.data()));
  } catch (const std::exception&) {
    // Out of memory while building a message: this one is not shown; the flight goes on.
  }
}

void LiveView::onMap(TimeNs t, const OccupancyMap& map) {
  Impl& m = *impl_;
  const BusyTimer busy(&m.busy_s);
  m.time(t);
  try {
    if (Impl::due(t, &m.next_map, m.cfg.map_hz)) m.occupied(t, map);
    if (Impl::due(t, &m.next_frontiers, m.cfg.frontiers_hz)) m.frontiers(t, map);
  } catch (const std::exception&) {
    // Out of memory while building a message: this one is not shown; the run goes on.
  }
}

void LiveView::onPlan(TimeNs t, const PlanResult& plan) {
  Impl& m = *impl_;
  const BusyTimer busy(&m.busy_s);
  try {
    if (!m.cfg.plan || plan.status != PlanResult::Status::kPlanned) return;
    if (m.wanted(Impl::kGoals)) {
      SceneEntity goals;
      goals.id = "goals";
      double best = 0.0;
      for (const GoalEvaluation& g : plan.evaluations) best = std::max(best, g.gain_per_s);
      for (std::size_t i = 0; i < plan.evaluations.size(); ++i) {
        const GoalEvaluation& g = plan.evaluations[i];
        const bool chosen = i == plan.chosen;
        Rgba c = colorMap(best > 0.0 ? g.gain_per_s / best : 0.0);
        c.a = g.path_found ? 0.9f : 0.35f;
        goals.spheres.push_back(Sphere{g.goal_W, chosen ? 0.45 : 0.2, c});
      }
      m.send(Impl::kGoals, t, sceneUpdateJson(t, "world", {}, {goals}));
    }
    if (m.wanted(Impl::kPath)) {
      SceneEntity path;
      path.id = "path";
      if (plan.path_W.size() >= 2) path.lines.push_back(LineStrip{plan.path_W, 3.0, Rgba{1.0f, 0.85f, 0.1f, 1.0f}});
      m.send(Impl::kPath, t, sceneUpdateJson(t, "world", {}, {path}));
    }
    if (m.wanted(Impl::kTrajectory)) {
      SceneEntity traj;
      traj.id = "trajectory";
      LineStrip line{{}, 2.0, Rgba{0.2f, 1.0f, 0.4f, 1.0f}};
      for (const MinSnapTrajectory& tr : plan.trajectory) {
        const double T = tr.duration();
        const int n = std::min(100000, static_cast<int>(std::ceil(T / 0.1)));
        for (int i = 0; i <= n; ++i) line.points_W.push_back(tr.sample(n ? T * i / n : 0.0).p);
      }
      if (line.points_W.size() >= 2) traj.lines.push_back(std::move(line));
      m.send(Impl::kTrajectory, t, sceneUpdateJson(t, "world", {}, {traj}));
    }
  } catch (const std::exception&) {
    // Out of memory while building a message: this one is not shown; the flight goes on.
  }
}

void LiveView::onStatus(TimeNs t, const LiveViewStatus& s) {
  Impl& m = *impl_;
  const BusyTimer busy(&m.busy_s);
  try {
    if (!Impl::due(t, &m.next_status, m.cfg.status_hz) || !m.wanted(Impl::kStatus)) return;
    std::string o = "{\"timestamp\":{\"sec\":" + std::to_string(stamp(t) / 1000000000) +
                    ",\"nsec\":" + std::to_string(stamp(t) % 1000000000) + "},\"state\":";
    appendString(o, s.state);
    o += ",\"reason\":";
    appendString(o, s.reason);
    o += ",\"t_s\":";
    appendNumber(o, s.t_s);
    o += ",\"explored_m3\":";
    appendNumber(o, s.explored_m3);
    o += ",\"coverage\":";
    if (std::isfinite(s.coverage)) appendNumber(o, s.coverage);
    else o += "null";
    o += ",\"real_time_factor\":";
    if (std::isfinite(s.real_time_factor)) appendNumber(o, s.real_time_factor);
    else o += "null";
    o += "}";
    m.send(Impl::kStatus, t, o);
  } catch (const std::exception&) {
    // Out of memory while building a message: this one is not shown; the flight goes on.
  }
}

std::vector<LiveViewChannelStats> LiveView::stats() const {
  std::vector<LiveViewChannelStats> out;
  for (const Impl::Sink& s : impl_->sinks) out.push_back(s.stats);
  return out;
}

const std::string& LiveView::recorderError() const { return impl_->recorder_error; }

double LiveView::busySeconds() const { return impl_->busy_s; }

}  // namespace voxplore::viz

namespace voxplore::viz {

std::string viewerStatsJson(const LiveView& view, const FoxgloveServer* server, const McapWriter* recorder,
                            double duration_s) {
  const double d = std::max(duration_s, 1e-9);
  const std::vector<LiveViewChannelStats> built = view.stats();
  FoxgloveServerStats ss;
  if (server) ss = server->stats();
  std::string o = "{\n  \"duration_s\": ";
  appendNumber(o, duration_s);
  o += ",\n  \"view_busy_s\": ";
  appendNumber(o, view.busySeconds());
  o += ",\n  \"channels\": [";
  for (std::size_t i = 0; i < built.size(); ++i) {
    const LiveViewChannelStats& c = built[i];
    o += i ? ",\n    " : "\n    ";
    o += "{\"topic\": ";
    appendString(o, c.topic);
    o += ", \"messages\": " + std::to_string(c.messages) + ", \"bytes\": " + std::to_string(c.bytes) + ", \"bytes_per_s\": ";
    appendNumber(o, std::round(static_cast<double>(c.bytes) / d));
    if (server && i < ss.channels.size()) {
      o += ", \"sent\": " + std::to_string(ss.channels[i].sent) + ", \"sent_bytes\": " + std::to_string(ss.channels[i].sent_bytes) +
           ", \"dropped\": " + std::to_string(ss.channels[i].dropped);
    }
    o += "}";
  }
  o += "\n  ]";
  if (server) {
    o += ",\n  \"server\": {\"port\": " + std::to_string(server->port()) +
         ", \"clients_accepted\": " + std::to_string(ss.clients_accepted) +
         ", \"clients_refused\": " + std::to_string(ss.clients_refused) +
         ", \"clients_disconnected_for_input\": " + std::to_string(ss.clients_disconnected_for_input) +
         ", \"time_messages\": " + std::to_string(ss.time_messages) + ", \"io_thread_cpu_s\": ";
    appendNumber(o, ss.io_thread_cpu_s);
    o += "}";
  }
  if (recorder) {
    o += ",\n  \"recording\": {\"path\": ";
    appendString(o, recorder->path());
    o += ", \"messages\": " + std::to_string(recorder->stats().messages) + ", \"chunks\": " +
         std::to_string(recorder->stats().chunks) + ", \"bytes\": " + std::to_string(recorder->stats().bytes) + ", \"error\": ";
    appendString(o, view.recorderError());
    o += "}";
  }
  o += "\n}\n";
  return o;
}

std::string viewerStatsLine(const LiveView& view, const FoxgloveServer* server, const McapWriter* recorder,
                            double duration_s) {
  std::uint64_t messages = 0, bytes = 0;
  for (const LiveViewChannelStats& c : view.stats()) {
    messages += c.messages;
    bytes += c.bytes;
  }
  char buf[512];
  std::snprintf(buf, sizeof buf, "%llu messages, %.1f MB (%.0f kB/s)", static_cast<unsigned long long>(messages), bytes / 1e6,
                bytes / 1e3 / std::max(duration_s, 1e-9));
  std::string line = buf;
  if (server) {
    const FoxgloveServerStats ss = server->stats();
    std::uint64_t sent = 0, dropped = 0;
    for (const FoxgloveChannelStats& c : ss.channels) {
      sent += c.sent;
      dropped += c.dropped;
    }
    line += "; served " + std::to_string(sent) + " to " + std::to_string(ss.clients_accepted) + " client(s), " +
            std::to_string(dropped) + " dropped";
  }
  if (recorder) {
    std::snprintf(buf, sizeof buf, "; recorded %.1f MB to %s", recorder->stats().bytes / 1e6, recorder->path().c_str());
    line += buf;
    if (!view.recorderError().empty()) line += " (stopped: " + view.recorderError() + ")";
  }
  return line;
}

}  // namespace voxplore::viz
