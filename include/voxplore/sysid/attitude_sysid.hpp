// Identification of a flight controller's attitude loop from a logged flight (thesis §4.3.1:
// the NMPC's roll and pitch time constants and gains were fitted to a logged flight): the
// first-order response roll' = (gain · roll_cmd − roll) / tau, the same for pitch, fitted by
// nonlinear least squares (Ceres, automatic differentiation, Huber loss) on the simulation
// error over short segments of the log.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

namespace voxplore {

/// One row of the identification log (docs/outputs.md, "Attitude identification log").
struct AttitudeLogSample {
  double t_s = 0.0;
  double roll_cmd_rad = 0.0, pitch_cmd_rad = 0.0;  ///< commanded (what the NMPC sends)
  double thrust_cmd_mps2 = 0.0;                    ///< commanded thrust / mass (logged, not fitted)
  double roll_rad = 0.0, pitch_rad = 0.0;          ///< measured attitude (ZYX Euler angles)
};

struct AttitudeLog {
  std::vector<AttitudeLogSample> samples;
};

/// The CSV header of the log, in this column order.
extern const char* const kAttitudeLogHeader;
/// Limits of a log: at least `kMinLogSeconds` long, sampled at 100 Hz or more (median step),
/// at most 64 MiB and 10 M rows.
constexpr double kMinLogSeconds = 5.0;

/// Parses a log; throws FormatError naming the line and what is wrong: another header, a
/// field that is not a finite number, time not increasing, a log too short or sampled below
/// 100 Hz, a file over the limits. `name` is used in the messages.
AttitudeLog parseAttitudeLog(const std::string& text, const std::string& name);
AttitudeLog loadAttitudeLog(const std::string& path);
/// Writes the log atomically (a temporary file renamed into place). Throws Error on failure.
void writeAttitudeLog(const AttitudeLog& log, const std::string& path);

struct AttitudeSysidConfig {
  double segment_s = 1.0;    ///< the simulation error restarts from the measurement this often
  double huber_rad = 0.02;   ///< Huber loss threshold on a residual
  int max_iterations = 100;  ///< of the Levenberg–Marquardt solver
};

struct AxisFit {
  double tau_s = 0.0;
  double gain = 0.0;
  double rms_residual_rad = 0.0;  ///< of the simulation error over the segments
  double max_residual_rad = 0.0;
  double tau_sd_s = 0.0, gain_sd = 0.0;  ///< standard deviations from the Gauss–Newton covariance
};

struct AttitudeFit {
  AxisFit roll, pitch;
  std::size_t samples = 0;
  double duration_s = 0.0;
  double solve_time_s = 0.0;
  bool converged = false;
  /// A readable summary: parameters, residuals, what the solver did.
  std::string report;
};

/// Fits both axes. Throws InvalidArgument for a bad configuration or a log that fails the
/// limits above (a hand-made AttitudeLog is checked as a parsed one is).
AttitudeFit identifyAttitudeLoop(const AttitudeLog& log, const AttitudeSysidConfig& config = {});

}  // namespace voxplore
