#include "sim/vehicle/fc_emulator.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "voxplore/core/error.hpp"
#include "voxplore/links/mavlink/messages.hpp"

namespace voxplore::sim {

namespace mv = voxplore::mavlink;
using links::Autopilot;
using links::MavlinkLink;

namespace {

// PX4 custom modes (main mode in bits 16-23, sub mode in 24-31) and ArduCopter's mode numbers.
const std::uint32_t kPx4Posctl = MavlinkLink::px4Mode(3);
const std::uint32_t kPx4Loiter = MavlinkLink::px4Mode(4, 3);
const std::uint32_t kPx4Land = MavlinkLink::px4Mode(4, 6);
const std::uint32_t kPx4Offboard = MavlinkLink::px4Mode(6);
constexpr std::uint32_t kApStabilize = 0, kApGuided = 4, kApLoiter = 5, kApLand = 9, kApBrake = 17;
/// The emulated autopilot's clock runs this far ahead of the simulator's (TIMESYNC has an
/// offset to find).
constexpr TimeNs kFcClockOffsetNs = 5'000'000'000;

}  // namespace

void FcEmulatorConfig::validate() const {
  auto positive = [](double v, const char* name) {
    if (!(v > 0.0 && v < 1e6)) throw InvalidArgument(std::string("fc emulator: ") + name + " = " + std::to_string(v) + " must be > 0");
  };
  positive(offboard_loss_timeout_s, "offboard_loss_timeout_s");
  positive(offboard_min_rate_hz, "offboard_min_rate_hz");
  positive(telemetry_rate_hz, "telemetry_rate_hz");
  positive(status_rate_hz, "status_rate_hz");
  positive(auto_disarm_s, "auto_disarm_s");
  positive(land_speed_mps, "land_speed_mps");
  if (!(max_thrust_n >= 0.0)) throw InvalidArgument("fc emulator: max_thrust_n must be >= 0");
}

FcEmulator::FcEmulator(const FcEmulatorConfig& config) : config_(config), writer_(config.sysid, config.compid) {
  config_.validate();
  parser_.setOwnAddress(config_.sysid, config_.compid);
  custom_mode_ = config_.personality == Autopilot::kPx4 ? kPx4Loiter : kApStabilize;
}

bool FcEmulator::inCompanionMode() const {
  return config_.personality == Autopilot::kPx4 ? custom_mode_ == kPx4Offboard : custom_mode_ == kApGuided;
}

std::string FcEmulator::modeName() const { return MavlinkLink::modeName(config_.personality, custom_mode_); }

void FcEmulator::receive(TimeNs t, const std::uint8_t* data, std::size_t n) {
  t_ = std::max(t_, t);
  parser_.push(data, n, [&](const mv::Frame& f) { onFrame(t, f); });
}

void FcEmulator::ack(std::uint16_t command, std::uint8_t result, std::uint8_t sysid, std::uint8_t compid) {
  mv::CommandAck a;
  a.command = command;
  a.result = result;
  a.target_system = sysid;
  a.target_component = compid;
  const auto b = writer_.write(a);
  out_.insert(out_.end(), b.begin(), b.end());
}

void FcEmulator::text(std::uint8_t severity, const std::string& s) {
  mv::Statustext st;
  st.severity = severity;
  std::memcpy(st.text.data(), s.data(), std::min(s.size(), st.text.size()));
  const auto b = writer_.write(st);
  out_.insert(out_.end(), b.begin(), b.end());
  last_text_ = s;
}

void FcEmulator::holdHere() {
  output_.attitude = false;
  output_.flat = FlatReference::hover(vehicle_.p_W, yawOf(vehicle_.q_WB.toRotationMatrix()));
}

void FcEmulator::setMode(std::uint32_t custom_mode) {
  if (custom_mode == custom_mode_) return;
  custom_mode_ = custom_mode;
  taking_off_ = false;
  holdHere();  // every mode starts from where the vehicle is
}

void FcEmulator::noteSetpoint(TimeNs t) {
  ++setpoints_;
  last_setpoint_t_ = t;
  setpoint_times_.push_back(t);
  while (!setpoint_times_.empty() && secondsBetween(setpoint_times_.front(), t) > 1.0) setpoint_times_.erase(setpoint_times_.begin());
}

bool FcEmulator::offboardSignal(TimeNs t) const {
  // PX4 takes OFFBOARD only while the setpoint stream is alive and fast enough.
  if (last_setpoint_t_ < 0 || secondsBetween(last_setpoint_t_, t) > 1.0 / config_.offboard_min_rate_hz) return false;
  std::size_t recent = 0;
  for (TimeNs s : setpoint_times_)
    if (secondsBetween(s, t) <= 1.0) ++recent;
  return double(recent) > config_.offboard_min_rate_hz;
}

void FcEmulator::onFrame(TimeNs t, const mv::Frame& f) {
  const bool px4 = config_.personality == Autopilot::kPx4;
  switch (f.msgid) {
    case mv::Heartbeat::kId: {
      if (mv::decode<mv::Heartbeat>(f).type == mv::mav_type::kOnboardController) ++companion_heartbeats_;
      break;
    }
    case mv::SetPositionTargetLocalNed::kId: {
      const auto sp = mv::decode<mv::SetPositionTargetLocalNed>(f);
      if (sp.coordinate_frame != mv::mav_frame::kLocalNed) break;
      noteSetpoint(t);
      if (!inCompanionMode() || !armed_ || taking_off_) break;
      if (!px4 && vehicle_.on_ground && !flown_) break;  // ArduCopter leaves the ground only by NAV_TAKEOFF
      namespace ig = mv::position_target_ignore;
      FlatReference r;
      const bool position = (sp.type_mask & (ig::kX | ig::kY | ig::kZ)) == 0;
      r.p_W = position ? MavlinkLink::fromNed(Vec3(sp.x, sp.y, sp.z)) : output_.flat.p_W;
      if ((sp.type_mask & (ig::kVx | ig::kVy | ig::kVz)) == 0) r.v_W = MavlinkLink::fromNed(Vec3(sp.vx, sp.vy, sp.vz));
      if ((sp.type_mask & (ig::kAx | ig::kAy | ig::kAz)) == 0) r.a_W = MavlinkLink::fromNed(Vec3(sp.afx, sp.afy, sp.afz));
      r.yaw_rad = (sp.type_mask & ig::kYaw) == 0 ? -double(sp.yaw) : output_.flat.yaw_rad;
      r.yaw_rate_radps = (sp.type_mask & ig::kYawRate) == 0 ? -double(sp.yaw_rate) : 0.0;
      if (std::isfinite(r.p_W.sum()) && std::isfinite(r.v_W.sum()) && std::isfinite(r.a_W.sum()) && std::isfinite(r.yaw_rad)) {
        output_.flat = r;
        output_.attitude = false;
      }
      break;
    }
    case mv::SetAttitudeTarget::kId: {
      const auto a = mv::decode<mv::SetAttitudeTarget>(f);
      noteSetpoint(t);
      if (!inCompanionMode() || !armed_ || config_.max_thrust_n <= 0.0) break;
      const Eigen::Quaterniond q(a.q[0], a.q[1], a.q[2], a.q[3]);
      if (!(q.norm() > 0.5) || !std::isfinite(a.thrust)) break;
      output_.attitude = true;
      output_.q_WB = MavlinkLink::fromNed(q.normalized());
      output_.thrust_n = std::clamp(double(a.thrust), 0.0, 1.0) * config_.max_thrust_n;
      break;
    }
    case mv::CommandLong::kId: {
      const auto c = mv::decode<mv::CommandLong>(f);
      std::uint8_t result = mv::mav_result::kUnsupported;
      if (c.command == mv::mav_cmd::kDoSetMode) {
        if ((std::uint8_t(c.param1) & mv::mav_mode_flag::kCustomModeEnabled) == 0) {
          result = mv::mav_result::kUnsupported;
        } else if (px4) {
          const std::uint32_t mode = MavlinkLink::px4Mode(std::uint8_t(c.param2), std::uint8_t(c.param3));
          if (mode == kPx4Offboard && !offboardSignal(t)) {
            result = mv::mav_result::kTemporarilyRejected;
            text(mv::mav_severity::kCritical, "Switching to Offboard is currently not available");
          } else if (mode == kPx4Offboard || mode == kPx4Posctl || mode == kPx4Loiter || mode == kPx4Land) {
            setMode(mode);
            result = mv::mav_result::kAccepted;
          }
        } else {
          const std::uint32_t mode = std::uint32_t(c.param2);
          if (mode == kApGuided || mode == kApLoiter || mode == kApLand || mode == kApBrake || mode == kApStabilize) {
            setMode(mode);
            result = mv::mav_result::kAccepted;
          }
        }
      } else if (c.command == mv::mav_cmd::kComponentArmDisarm) {
        if (c.param1 == 1.0f) {
          const bool landing_mode = custom_mode_ == kPx4Land || (!px4 && custom_mode_ == kApLand);
          if (armed_) result = mv::mav_result::kAccepted;
          else if (!vehicle_.on_ground || landing_mode) result = mv::mav_result::kDenied;
          else {
            armed_ = true;
            flown_ = false;
            landed_since_ = t;
            holdHere();
            result = mv::mav_result::kAccepted;
          }
        } else if (c.param1 == 0.0f) {
          if (vehicle_.on_ground || c.param2 == 21196.0f) {  // 21196: force, in the air too
            armed_ = false;
            result = mv::mav_result::kAccepted;
          } else {
            result = mv::mav_result::kDenied;
          }
        }
      } else if (c.command == mv::mav_cmd::kNavTakeoff && !px4) {
        if (armed_ && inCompanionMode() && vehicle_.on_ground) {
          taking_off_ = true;
          takeoff_z_W_ = vehicle_.p_W.z() + double(c.param7);
          output_.flat = FlatReference::hover(Vec3(vehicle_.p_W.x(), vehicle_.p_W.y(), takeoff_z_W_),
                                              yawOf(vehicle_.q_WB.toRotationMatrix()));
          result = mv::mav_result::kAccepted;
        } else {
          result = mv::mav_result::kDenied;
        }
      }
      if (commands_.size() < 100000) commands_.push_back(CommandSeen{t, c.command, c.confirmation, result});
      if (config_.acknowledge_commands) ack(c.command, result, f.sysid, f.compid);
      break;
    }
    case mv::Timesync::kId: {
      const auto ts = mv::decode<mv::Timesync>(f);
      if (ts.tc1 != 0) break;
      mv::Timesync answer;
      answer.tc1 = t + kFcClockOffsetNs;
      answer.ts1 = ts.ts1;
      answer.target_system = f.sysid;
      answer.target_component = f.compid;
      const auto b = writer_.write(answer);
      out_.insert(out_.end(), b.begin(), b.end());
      break;
    }
    default: break;
  }
}

std::vector<std::uint8_t> FcEmulator::step(TimeNs t, const FcVehicle& vehicle) {
  if (t0_ < 0) {
    t0_ = t;
    next_telemetry_ = next_status_ = t;
  }
  t_ = std::max(t_, t);
  vehicle_ = vehicle;
  const bool px4 = config_.personality == Autopilot::kPx4;
  if (armed_ && !vehicle.on_ground) {
    flown_ = true;
    landed_since_ = -1;
  }
  if (taking_off_ && vehicle.p_W.z() >= takeoff_z_W_ - 0.1) taking_off_ = false;
  // PX4's offboard-loss failsafe (COM_OF_LOSS_T); ArduCopter's GUIDED keeps the last target.
  if (px4 && custom_mode_ == kPx4Offboard && (last_setpoint_t_ < 0 || secondsBetween(last_setpoint_t_, t) > config_.offboard_loss_timeout_s)) {
    ++losses_;
    setMode(config_.loss_lands ? kPx4Land : kPx4Loiter);
    text(mv::mav_severity::kCritical, config_.loss_lands ? "Failsafe: offboard lost, landing" : "Failsafe: offboard lost, holding");
  }
  const bool landing = custom_mode_ == (px4 ? kPx4Land : kApLand);
  if (landing && armed_) {
    output_.attitude = false;
    output_.flat.v_W = Vec3(0, 0, -config_.land_speed_mps);
    output_.flat.p_W.z() = vehicle.p_W.z() - 0.5;
    output_.flat.a_W.setZero();
  }
  if (armed_ && vehicle.on_ground && (flown_ || landing)) {
    if (landed_since_ < 0) landed_since_ = t;
    if (secondsBetween(landed_since_, t) >= config_.auto_disarm_s) {
      armed_ = false;
      flown_ = false;
      text(mv::mav_severity::kInfo, "Disarmed by landing");
    }
  }
  // ArduCopter armed on the ground idles until a take-off; PX4 in OFFBOARD climbs to the target.
  output_.motors = armed_ && (px4 || flown_ || taking_off_ || !vehicle.on_ground);

  const std::uint32_t boot_ms = std::uint32_t((t - t0_) / 1000000);
  if (t >= next_status_) {
    next_status_ = t + nanoseconds(1.0 / config_.status_rate_hz);
    mv::Heartbeat hb;
    hb.type = mv::mav_type::kQuadrotor;
    hb.autopilot = px4 ? mv::mav_autopilot::kPx4 : mv::mav_autopilot::kArdupilotMega;
    hb.base_mode = mv::mav_mode_flag::kCustomModeEnabled | mv::mav_mode_flag::kStabilizeEnabled |
                   (armed_ ? mv::mav_mode_flag::kSafetyArmed : 0);
    hb.custom_mode = custom_mode_;
    hb.system_status = armed_ ? mv::mav_state::kActive : mv::mav_state::kStandby;
    mv::ExtendedSysState es;
    es.landed_state = vehicle.on_ground ? mv::mav_landed_state::kOnGround : mv::mav_landed_state::kInAir;
    mv::SysStatus ss;
    ss.voltage_battery = std::uint16_t(std::lround(14800.0 + 2000.0 * std::clamp(vehicle.battery_fraction, 0.0, 1.0)));
    ss.current_battery = -1;
    ss.battery_remaining = std::int8_t(std::lround(100.0 * std::clamp(vehicle.battery_fraction, 0.0, 1.0)));
    for (const auto& b : {writer_.write(hb), writer_.write(es), writer_.write(ss)}) out_.insert(out_.end(), b.begin(), b.end());
  }
  if (t >= next_telemetry_) {
    next_telemetry_ = t + nanoseconds(1.0 / config_.telemetry_rate_hz);
    mv::LocalPositionNed lp;
    lp.time_boot_ms = boot_ms;
    const Vec3 p = MavlinkLink::toNed(vehicle.p_W), v = MavlinkLink::toNed(vehicle.v_W);
    lp.x = float(p.x());
    lp.y = float(p.y());
    lp.z = float(p.z());
    lp.vx = float(v.x());
    lp.vy = float(v.y());
    lp.vz = float(v.z());
    mv::AttitudeQuaternion aq;
    aq.time_boot_ms = boot_ms;
    const Eigen::Quaterniond q = MavlinkLink::toNed(vehicle.q_WB.normalized());
    aq.q1 = float(q.w());
    aq.q2 = float(q.x());
    aq.q3 = float(q.y());
    aq.q4 = float(q.z());
    for (const auto& b : {writer_.write(lp), writer_.write(aq)}) out_.insert(out_.end(), b.begin(), b.end());
  }
  std::vector<std::uint8_t> out;
  out.swap(out_);
  return out;
}

}  // namespace voxplore::sim
