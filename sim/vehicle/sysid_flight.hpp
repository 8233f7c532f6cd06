// The identification flight (`voxplore-sim sysid-flight`): the simulated vehicle in free space,
// flown through the flight controller's attitude loop on random roll and pitch steps (seeded),
// with the thrust that holds its height, logged at 100 Hz with noisy measured attitude: the log
// from which the attitude loop's response is identified (voxplore/sysid/attitude_sysid.hpp).
#pragma once

#include <cstdint>

#include "sim/vehicle/attitude_loop.hpp"
#include "voxplore/sysid/attitude_sysid.hpp"

namespace voxplore::sim {

struct SysidFlightConfig {
  double duration_s = 60.0;
  double log_rate_hz = 100.0;
  double max_tilt_rad = 0.2;          ///< step amplitudes uniform in [−max, max]
  double hold_min_s = 0.4, hold_max_s = 1.2;  ///< how long each step is held
  double attitude_noise_rad = 0.003;  ///< of the logged attitude (an IMU attitude estimate)
  std::uint64_t seed = 1;
  /// Throws InvalidArgument naming the field and its allowed range.
  void validate() const;
};

/// Flies the default vehicle (or `params`) and returns its log. Throws InvalidArgument for a
/// bad configuration.
AttitudeLog flySysidPattern(const SysidFlightConfig& config, const QuadrotorParams& params = {},
                            const AttitudeLoopConfig& loop = {});

}  // namespace voxplore::sim
