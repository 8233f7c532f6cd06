// The SITL link to voxplore-onboard over LCM (docs/onboard.md): the simulator's side of the
// onboard contract. Publishes VOXPLORE_ODOMETRY, VOXPLORE_DEPTH (float32 z-depth, "no return
// is far") and VOXPLORE_VEHICLE (the stand-in flight controller: link up, armed); reads
// VOXPLORE_REFERENCE and VOXPLORE_MISSION.
#pragma once

#include <atomic>
#include <mutex>
#include <string>
#include <thread>

#include <lcm/lcm-cpp.hpp>

#include "sim/sitl/onboard_link.hpp"
#include "sim/sitl/run_config.hpp"
#include "sim/world/scene.hpp"

namespace voxplore::sim {

struct LcmOnboardLinkConfig {
  /// Stop publishing depth and odometry this many seconds after the first was sent (< 0:
  /// never): the sensors' stream dies, as when a driver crashes.
  double cut_sensors_after_s = -1.0;
};

/// The voxplore-onboard settings (YAML) that fly `scene` as the run config `c` would, in
/// SITL: the scene's box, resolution, camera and its mount, radius and limits; the
/// simulator's pixel policy; the take-off from the run's spawn point (0.8 m below the start
/// pose) and an automatic start; the planner, its settings and budget.
std::string onboardConfigText(const Scene& scene, const ExplorationRunConfig& c);

class LcmOnboardLink final : public OnboardLink {
 public:
  /// Subscribes on `lcm` (which must outlive this object). With `dispatch`, a thread of its
  /// own calls lcm.handleTimeout(); without, the caller dispatches.
  LcmOnboardLink(lcm::LCM& lcm, bool dispatch, const LcmOnboardLinkConfig& config = {});
  ~LcmOnboardLink() override;

  TimeNs now() override;
  void sendOdometry(TimeNs stamp, const Transform& T_WB, const Vec3& v_W, const Vec3& omega_B) override;
  void sendDepth(TimeNs stamp, const DepthImage& depth_m, const CameraConfig& camera) override;
  void sendVehicle(TimeNs stamp, bool armed, bool landed) override;
  LinkReference reference() override;
  std::string missionState() override;
  std::string missionReason() override;
  /// Messages received that did not decode.
  std::uint64_t refused() const { return refused_; }

 private:
  void onReference(const lcm::ReceiveBuffer* rbuf, const std::string& channel);
  void onMission(const lcm::ReceiveBuffer* rbuf, const std::string& channel);
  bool sensorsCut();

  lcm::LCM& lcm_;
  LcmOnboardLinkConfig config_;
  lcm::Subscription* sub_reference_ = nullptr;
  lcm::Subscription* sub_mission_ = nullptr;
  std::mutex mutex_;
  LinkReference reference_;
  std::string state_, reason_;
  std::int64_t seq_odometry_ = 0, seq_depth_ = 0, seq_vehicle_ = 0;
  TimeNs first_sensor_ = -1;
  std::atomic<std::uint64_t> refused_{0};
  std::atomic<bool> running_{true};
  std::thread dispatcher_;
};

}  // namespace voxplore::sim
