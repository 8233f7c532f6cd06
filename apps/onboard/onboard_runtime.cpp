#include "onboard_runtime.hpp"

#include <chrono>
#include <cmath>
#include <cstring>
#include <ctime>
#include <sstream>

#include "text_out.hpp"
#include "voxplore/core/error.hpp"

namespace voxplore::onboard {

namespace vm = voxplore_msgs;

namespace {
const char* const kInputs[] = {msgs::kDepthChannel, msgs::kOdometryChannel, msgs::kVehicleChannel, msgs::kCommandChannel};
}  // namespace

OnboardRuntime::OnboardRuntime(const OnboardConfig& config, lcm::LCM& lcm, bool dispatch, const std::string& record_path)
    : config_(config), lcm_(lcm), dispatch_(dispatch), clock_(config.clock == "sim") {
  if (!record_path.empty()) {
    log_ = std::make_unique<lcm::LogFile>(record_path, "w");
    if (!log_->good()) throw Error("cannot create the LCM log " + record_path);
  }
  if (config_.link == "mavlink" || config_.link == "can") {
    if (config_.link == "can") {
      std::unique_ptr<links::CanTransport> bus;
      if (!config_.can.fake_bus.empty()) bus = links::FakeCanTransport::connect(config_.can.fake_bus);
      else bus = std::make_unique<links::SocketCanTransport>(links::SocketCanSettings{config_.can.interface, {}});
      auto port = std::make_unique<links::DroneCanTunnelPort>(std::move(bus), config_.can.node, config_.can.tunnel,
                                                              [this] { return clock_.now(); });
      can_port_ = port.get();
      transport_ = std::move(port);
    } else if (config_.mavlink.transport == "udp") {
      transport_ = std::make_unique<links::UdpTransport>(config_.mavlink.udp);
    } else {
      transport_ = std::make_unique<links::SerialTransport>(config_.mavlink.serial);
    }
    mavlink_ = std::make_unique<links::MavlinkLink>(config_.mavlink.link, *transport_, [this] { return clock_.now(); });
  }
  core_ = std::make_unique<OnboardCore>(
      config_,
      [this](const char* ch, const std::vector<std::uint8_t>& b) {
        publish(ch, b);
        if (mavlink_ && std::strcmp(ch, msgs::kReferenceChannel) == 0) toFlightController(b);
      },
      [this] { return clock_.now(); });
  for (const char* ch : kInputs) subscriptions_.push_back(lcm_.subscribe(ch, &OnboardRuntime::handle, this));
  if (clock_.followsSim()) subscriptions_.push_back(lcm_.subscribe(msgs::kClockChannel, &OnboardRuntime::handle, this));
}

OnboardRuntime::~OnboardRuntime() {
  stop();
  for (lcm::Subscription* s : subscriptions_) lcm_.unsubscribe(s);
}

void OnboardRuntime::record(const std::string& channel, const void* data, int size) {
  if (!log_) return;
  std::lock_guard<std::mutex> lk(log_mutex_);
  lcm::LogEvent ev;
  ev.eventnum = log_events_++;
  ev.timestamp = clock_.now() / 1000;  // µs on the runtime clock (lcm-logplayer paces by differences)
  ev.channel = channel;
  ev.datalen = size;
  ev.data = const_cast<void*>(data);
  log_->writeEvent(&ev);
}

void OnboardRuntime::handle(const lcm::ReceiveBuffer* rbuf, const std::string& channel) {
  if (rbuf->data_size > static_cast<std::uint32_t>(INT32_MAX)) return;
  const int size = static_cast<int>(rbuf->data_size);
  if (channel == msgs::kClockChannel) {
    vm::sim_clock_t m;
    std::string why;
    if (msgs::decode(rbuf->data, size, &m, &why)) clock_.onClock(m.header.stamp_ns, m.rate_factor);
    else clock_.countRefused();
    return;  // not recorded: the log's event times are on this clock already
  }
  record(channel, rbuf->data, size);
  if (mavlink_ && channel == msgs::kVehicleChannel) return;  // our own publication: the link is the source
  core_->onMessage(channel, rbuf->data, size, clock_.now());
  if (mavlink_ && config_.mavlink.send_odometry && channel == msgs::kOdometryChannel) {
    vm::odometry_t m;
    msgs::Odometry o;
    std::string why;
    if (msgs::decode(rbuf->data, size, &m, &why) && msgs::fromMessage(m, &o, &why) && o.estimator_status == 0)
      mavlink_->sendOdometry(o.stamp_ns, o.T_WB, o.v_W, o.omega_B);
  }
}

void OnboardRuntime::toFlightController(const std::vector<std::uint8_t>& bytes) {
  vm::reference_t m;
  msgs::Reference r;
  std::string why;
  links::FcTarget target;  // kNone unless the reference says what to fly
  target.arm = core_->armWanted();
  if (msgs::decode(bytes.data(), static_cast<int>(bytes.size()), &m, &why)) {
    if (m.kind == vm::reference_t::KIND_POSITION || m.kind == vm::reference_t::KIND_VELOCITY) {
      if (msgs::fromMessage(m, &r, &why)) {
        target.kind = m.kind == vm::reference_t::KIND_POSITION ? links::FcTarget::Kind::kPosition : links::FcTarget::Kind::kVelocity;
        target.p_W = r.flat.p_W;
        target.v_W = r.flat.v_W;
        target.a_W = r.flat.a_W;
        target.yaw_rad = r.flat.yaw_rad;
        target.yaw_rate_radps = r.flat.yaw_rate_radps;
      }
    }
  }
  const TimeNs now = clock_.now();
  mavlink_->tick(now, target);
  const links::FcState s = mavlink_->state();
  if (m.mission_state == "LANDED" && s.armed && !disarm_asked_) {
    mavlink_->requestDisarm();
    disarm_asked_ = true;
  }
  // The link's state as the contract's vehicle state: into the core, and out for observers.
  vm::vehicle_state_t v;
  v.header = msgs::header(now, vehicle_seq_++, "");
  v.armed = s.armed;
  v.offboard = s.in_control;
  v.landed = s.landed;
  v.mode = s.mode;
  v.battery_voltage_v = s.battery_voltage_v;
  v.battery_fraction = s.battery_fraction;
  v.link_ok = s.link_ok;
  v.link_age_s = s.link_age_s;
  v.link = config_.link;
  std::vector<std::uint8_t> b(static_cast<std::size_t>(v.getEncodedSize()));
  v.encode(b.data(), 0, static_cast<int>(b.size()));
  core_->onMessage(msgs::kVehicleChannel, b.data(), static_cast<int>(b.size()), now);
  publish(msgs::kVehicleChannel, b);
}

void OnboardRuntime::publish(const char* channel, const std::vector<std::uint8_t>& bytes) {
  {
    std::lock_guard<std::mutex> lk(publish_mutex_);
    lcm_.publish(channel, bytes.data(), static_cast<unsigned>(bytes.size()));
  }
  record(channel, bytes.data(), static_cast<int>(bytes.size()));
}

void OnboardRuntime::writeOutputs(const std::string& dir) const {
  std::ostringstream j;
  const RuntimeClock::Stats k = clock_.stats();
  j << "\"clock\": {\"source\": \"" << (clock_.followsSim() ? "sim" : "monotonic") << "\", \"messages\": " << k.messages
    << ", \"refused\": " << k.refused << ", \"source_lost\": " << k.source_lost << ", \"rate_factor\": " << k.rate_factor
    << "}";
  if (mavlink_) {
    const links::FcState s = mavlink_->state();
    j << ",\n  \"mavlink\": {\"link_ok\": " << (s.link_ok ? "true" : "false") << ", \"mode\": " << text_out::jsonString(s.mode)
      << ", \"setpoints_sent\": " << s.setpoints_sent << ", \"commands_sent\": " << s.commands_sent
      << ", \"commands_denied\": " << s.commands_denied << ", \"commands_unanswered\": " << s.commands_unanswered
      << ", \"frames_received\": " << s.frames_received << ", \"frames_lost\": " << s.frames_lost
      << ", \"bytes_sent\": " << s.bytes_sent << ", \"bytes_received\": " << s.bytes_received
      << ", \"write_failures\": " << s.write_failures << ", \"bad_checksums\": " << s.parser.bad_checksums
      << ", \"garbage_bytes\": " << s.parser.garbage_bytes << "}";
  }
  if (can_port_) {
    const links::CanBusState b = can_port_->node().transport().state();
    const links::DroneCanTunnel::Stats t = can_port_->tunnel().stats();
    const dronecan::Reassembler::Stats r = can_port_->node().receptionStats();
    j << ",\n  \"can\": {\"bus\": " << text_out::jsonString(can_port_->node().transport().describe())
      << ", \"frames_sent\": " << b.frames_sent << ", \"frames_received\": " << b.frames_received
      << ", \"data_bytes_sent\": " << b.data_bytes_sent << ", \"data_bytes_received\": " << b.data_bytes_received
      << ", \"wire_bits\": " << b.wireBits() << ", \"error_frames\": " << b.error_frames << ", \"bus_off\": "
      << (b.bus_off ? "true" : "false") << ", \"transfers_refused\": " << b.transfers_refused
      << ", \"tunnel_messages_sent\": " << t.messages_out << ", \"tunnel_messages_received\": " << t.messages_in
      << ", \"tunnel_keepalives_sent\": " << t.keepalives_out << ", \"tunnel_ignored\": " << t.ignored
      << ", \"bad_crc\": " << r.bad_crc << ", \"wrong_toggle\": " << r.wrong_toggle
      << ", \"wrong_transfer_id\": " << r.wrong_transfer_id << "}";
  }
  core_->writeOutputs(dir, j.str());
}

void OnboardRuntime::start() {
  if (running_) return;
  running_ = true;
  if (dispatch_)
    threads_.emplace_back([this] {
      while (running_) lcm_.handleTimeout(20);
    });
  // Mapping: frames as they come (and as their odometry comes).
  threads_.emplace_back([this] {
    while (running_) {
      if (core_->mapStep(clock_.now()) == 0) std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
  });
  // A planner's own map (NBVP, AEP): the newest mapped frame, beside voxplore's mapping.
  threads_.emplace_back([this] {
    while (running_) {
      if (core_->waitForPlannerFrame(0.05)) core_->plannerMapStep();
    }
  });
  // The distance field: refreshed every edf_period_s (the planner refreshes it too).
  threads_.emplace_back([this] {
    while (running_) {
      core_->fieldStep(clock_.now());
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  });
  // The flight controller's bytes (link: mavlink).
  if (mavlink_)
    threads_.emplace_back([this] {
      while (running_) mavlink_->receive(0.02);
    });
  // Planning: one request at a time, on a snapshot of the map.
  threads_.emplace_back([this] {
    while (running_) {
      if (core_->waitForRequest(0.05)) core_->planStep();
    }
  });
  // Control: at control_rate_hz on absolute deadlines; a deadline missed is an overrun and the
  // ticks it skipped are not made up.
  threads_.emplace_back([this] {
    const TimeNs period = nanoseconds(1.0 / config_.control_rate_hz);
    TimeNs next = clock_.now();
    while (running_) {
      core_->controlStep(clock_.now());
      next += period;
      const TimeNs now = clock_.now();
      if (now > next) {
        core_->countControlOverrun();
        next = now + period - (now - next) % period;
      }
      clock_.sleepUntil(next, running_);
    }
  });
}

void OnboardRuntime::stop() {
  if (!running_.exchange(false)) return;
  for (std::thread& t : threads_) t.join();
  threads_.clear();
  // Stop commanding: the flight controller's own failsafe (the stand-in: hold) takes over.
  vm::reference_t r;
  r.header = msgs::header(clock_.now(), -1, "world");
  r.kind = vm::reference_t::KIND_NONE;
  r.mission_state = "shutdown";
  std::vector<std::uint8_t> b(static_cast<std::size_t>(r.getEncodedSize()));
  r.encode(b.data(), 0, static_cast<int>(b.size()));
  publish(msgs::kReferenceChannel, b);
  // PX4 hears nothing more (its offboard-loss failsafe holds); ArduPilot gets one last hold.
  if (mavlink_) toFlightController(b);
}

ReplayResult replayLog(const OnboardConfig& config, const std::string& log_path, const std::string& out_dir,
                       viz::LiveView* view) {
  lcm::LogFile log(log_path, "r");
  if (!log.good()) throw Error("cannot read the LCM log " + log_path);
  TimeNs t = 0;
  OnboardCore core(config, [](const char*, const std::vector<std::uint8_t>&) {}, [&t] { return t; });
  core.setLiveView(view);
  ReplayResult res;
  const auto wall0 = std::chrono::steady_clock::now();
  const TimeNs period = nanoseconds(1.0 / config.control_rate_hz);
  TimeNs next_tick = -1, first = -1;
  for (const lcm::LogEvent* ev = log.readNextEvent(); ev != nullptr; ev = log.readNextEvent()) {
    ++res.events;
    const TimeNs te = static_cast<TimeNs>(ev->timestamp) * 1000;
    if (first < 0) first = next_tick = te;
    // The control ticks due before this event, each with the planning it asks answered.
    while (next_tick <= te) {
      t = next_tick;
      core.mapStep(t);
      core.plannerMapStep();
      core.fieldStep(t);
      core.controlStep(t);
      for (int i = 0; i < 8 && core.planStep(); ++i) core.controlStep(t);
      next_tick += period;
    }
    t = te;
    bool input = false;
    for (const char* ch : kInputs) input = input || ev->channel == ch;
    if (!input || ev->datalen < 0) continue;
    core.onMessage(ev->channel, ev->data, ev->datalen, te);
    ++res.fed;
    if (ev->channel == msgs::kDepthChannel) {
      core.mapStep(t);
      core.plannerMapStep();
    }
  }
  // What the log ends with: the frames still waiting.
  t += nanoseconds(config.depth_wait_s) + 1;
  core.mapStep(t);
  core.plannerMapStep();
  res.log_duration_s = first < 0 ? 0.0 : secondsBetween(first, t);
  core.writeOutputs(out_dir);
  res.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return res;
}

}  // namespace voxplore::onboard
