#include "sim/sitl/lcm_onboard_link.hpp"

#include <chrono>
#include <cstdio>

#include "lcm_convert.hpp"
#include "sim/sitl/exploration_run.hpp"

namespace voxplore::sim {

namespace vm = voxplore_msgs;

namespace {
template <class M>
void publishMessage(lcm::LCM& lcm, const char* channel, const M& m) {
  std::vector<std::uint8_t> b(static_cast<std::size_t>(m.getEncodedSize()));
  m.encode(b.data(), 0, static_cast<int>(b.size()));
  lcm.publish(channel, b.data(), static_cast<unsigned>(b.size()));
}
}  // namespace

std::string onboardConfigText(const Scene& scene, const ExplorationRunConfig& c, const SitlFcSettings& fc) {
  const CameraConfig cam = scene.cameraConfig();
  char b[4096];
  std::snprintf(b, sizeof b,
                "# voxplore-onboard settings for SITL in scene %s (voxplore-sim --write-onboard-config)\n"
                "planner: %s\n%s"
                "camera: {width: %d, height: %d, fx: %.17g, fy: %.17g, cx: %.17g, cy: %.17g, d_min_m: %.17g, d_max_m: %.17g,\n"
                "         mount_m: [%.17g, %.17g, %.17g], tilt_rad: %.17g}\n"
                "map: {box_min_m: [%.17g, %.17g, %.17g], box_max_m: [%.17g, %.17g, %.17g], resolution_m: %.17g,\n"
                "      edf_clip_m: %.17g, edf_period_s: %.17g, depth_pixels: simulator}\n"
                "vehicle: {radius_m: %.17g, v_max_mps: %.17g, a_max_mps2: %.17g, yaw_rate_max_radps: %.17g}\n"
                "mission: {takeoff_height_m: 0.8, look_height_m: 0.1, auto_start: true, time_budget_s: %.17g, seed: %llu,\n"
                "          planner_budget_s: %.17g, planner_iterations: %d, max_failed_iterations: %d,\n"
                "          planning_margin_voxels: %.17g, tracking_margin_m: %.17g}\n"
                "reconstruction: %s\n",
                scene.name.c_str(), c.planner.c_str(),
                c.rate_factor != 1.0 ? "clock: sim  # the simulator's clock: it runs at a rate factor other than 1\n" : "",
                cam.width_px, cam.height_px, cam.fx_px, cam.fy_px, cam.cx_px,
                cam.cy_px, cam.d_min_m, cam.d_max_m, c.camera_mount_m.x(), c.camera_mount_m.y(), c.camera_mount_m.z(),
                c.camera_tilt_rad, scene.box.min_W.x(), scene.box.min_W.y(), scene.box.min_W.z(), scene.box.max_W.x(),
                scene.box.max_W.y(), scene.box.max_W.z(), scene.resolution_m, c.edf_clip_m, c.edf_period_s,
                scene.collision_radius_m, scene.limits.v_max_mps, scene.limits.a_max_mps2,
                scene.limits.yaw_rate_max_radps, c.time_budget_s > 0.0 ? c.time_budget_s : scene.time_budget_s,
                static_cast<unsigned long long>(c.seed), c.planner_time_budget_s,
                c.deterministic ? c.deterministic_rrt_iterations : 0, c.max_failed_iterations,
                c.planning_margin_voxels, c.tracking_margin_m, c.reconstruction ? "true" : "false");
  std::string out = b;
  if (!fc.autopilot.empty() && fc.transport == "can") {
    // MAVLink in the DroneCAN serial tunnel, over the fake CAN bus the simulator hosts.
    out += "link: can\nmavlink: {autopilot: " + fc.autopilot + ", takeoff_height_m: 0.8}\n";
    out += "can: {fake_bus: \"" + fc.device + "\", node_id: 42, autopilot_node: 10, serial_id: 0, baud: " +
           std::to_string(fc.baud) + "}\n";
  } else if (!fc.autopilot.empty()) {
    out += "link: mavlink\nmavlink: {autopilot: " + fc.autopilot + ", transport: " + fc.transport;
    if (fc.transport == "udp")
      out += ", bind_host: 127.0.0.1, bind_port: 0, remote_host: 127.0.0.1, remote_port: " + std::to_string(fc.udp_port);
    else
      out += ", device: \"" + fc.device + "\", baud: " + std::to_string(fc.baud);
    out += ", takeoff_height_m: 0.8}\n";
  }
  if (const PlannerParams params = plannerParamsFor(scene, c); !params.empty()) {
    out += "planner_params:\n";
    for (const auto& [k, v] : params) out += "  " + k + ": \"" + v + "\"\n";
  }
  return out;
}

LcmOnboardLink::LcmOnboardLink(lcm::LCM& lcm, bool dispatch, const LcmOnboardLinkConfig& config)
    : lcm_(lcm), config_(config) {
  sub_reference_ = lcm_.subscribe(msgs::kReferenceChannel, &LcmOnboardLink::onReference, this);
  sub_mission_ = lcm_.subscribe(msgs::kMissionChannel, &LcmOnboardLink::onMission, this);
  if (dispatch)
    dispatcher_ = std::thread([this] {
      while (running_) lcm_.handleTimeout(20);
    });
}

LcmOnboardLink::~LcmOnboardLink() {
  running_ = false;
  if (dispatcher_.joinable()) dispatcher_.join();
  lcm_.unsubscribe(sub_reference_);
  lcm_.unsubscribe(sub_mission_);
}

TimeNs LcmOnboardLink::now() {
  if (config_.sim_clock) {
    const TimeNs t = clock_.load();
    if (t >= 0) return t;
  }
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

bool LcmOnboardLink::sensorsCut() {
  const TimeNs t = now();
  if (first_sensor_ < 0) first_sensor_ = t;
  return config_.cut_sensors_after_s >= 0.0 && secondsBetween(first_sensor_, t) > config_.cut_sensors_after_s;
}

void LcmOnboardLink::sendOdometry(TimeNs stamp, const Transform& T_WB, const Vec3& v_W, const Vec3& omega_B) {
  if (sensorsCut()) return;
  msgs::Odometry o;
  o.stamp_ns = stamp;
  o.seq = seq_odometry_++;
  o.T_WB = T_WB;
  o.v_W = v_W;
  o.omega_B = omega_B;
  publishMessage(lcm_, msgs::kOdometryChannel, msgs::toMessage(o));
}

void LcmOnboardLink::sendDepth(TimeNs stamp, const DepthImage& depth_m, const CameraConfig& camera) {
  if (sensorsCut()) return;
  msgs::DepthFrame f;
  f.stamp_ns = stamp;
  f.seq = seq_depth_++;
  f.camera = camera;
  f.depth_m = depth_m;
  f.no_return_is_far = true;  // the simulated camera: 0 and readings beyond range mean "nothing there"
  // Millimetres in 16 bits: half the bytes of float32 (a UDP datagram train of 0.5 MB per
  // 600 × 450 frame), at 0.5 mm of quantisation against the noise model's centimetres.
  publishMessage(lcm_, msgs::kDepthChannel, msgs::toMessage(f, msgs::DepthEncoding::kUint16, 0.001));
}

void LcmOnboardLink::sendVehicle(TimeNs stamp, bool armed, bool landed) {
  vm::vehicle_state_t v;
  v.header = msgs::header(stamp, seq_vehicle_++, "body");
  v.armed = armed;
  v.offboard = true;
  v.landed = landed;
  v.mode = "SITL";
  v.battery_voltage_v = std::nan("");
  v.battery_fraction = -1.0;
  v.link_ok = true;
  v.link_age_s = 0.0;
  v.link = "inprocess";
  publishMessage(lcm_, msgs::kVehicleChannel, v);
}

void LcmOnboardLink::sendClock(TimeNs stamp, double rate_factor) {
  clock_.store(stamp);
  vm::sim_clock_t m;
  m.header = msgs::header(stamp, seq_clock_++, "");
  m.rate_factor = rate_factor;
  publishMessage(lcm_, msgs::kClockChannel, m);
}

void LcmOnboardLink::onReference(const lcm::ReceiveBuffer* rbuf, const std::string&) {
  vm::reference_t m;
  msgs::Reference r;
  std::string why;
  if (!msgs::decode(rbuf->data, static_cast<int>(rbuf->data_size), &m, &why) || !msgs::fromMessage(m, &r, &why)) {
    ++refused_;
    return;
  }
  std::lock_guard<std::mutex> lk(mutex_);
  reference_.received = true;
  // A velocity reference carries the position the vehicle is expected at: the stand-in flies
  // both as a flat reference.
  reference_.command = r.kind != vm::reference_t::KIND_NONE;
  reference_.flat = r.flat;
  reference_.received_ns = now();
}

void LcmOnboardLink::onMission(const lcm::ReceiveBuffer* rbuf, const std::string&) {
  vm::mission_state_t m;
  std::string why;
  if (!msgs::decode(rbuf->data, static_cast<int>(rbuf->data_size), &m, &why)) {
    ++refused_;
    return;
  }
  std::lock_guard<std::mutex> lk(mutex_);
  state_ = m.state_name;
  reason_ = m.reason;
}

LinkReference LcmOnboardLink::reference() {
  std::lock_guard<std::mutex> lk(mutex_);
  return reference_;
}

std::string LcmOnboardLink::missionState() {
  std::lock_guard<std::mutex> lk(mutex_);
  return state_;
}

std::string LcmOnboardLink::missionReason() {
  std::lock_guard<std::mutex> lk(mutex_);
  return reason_;
}

}  // namespace voxplore::sim
