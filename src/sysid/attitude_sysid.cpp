#include "voxplore/sysid/attitude_sysid.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <ceres/ceres.h>

#include "voxplore/core/atomic_file.hpp"
#include "voxplore/core/error.hpp"
#include "voxplore/core/validation.hpp"

namespace voxplore {

const char* const kAttitudeLogHeader = "t_s,roll_cmd_rad,pitch_cmd_rad,thrust_cmd_mps2,roll_rad,pitch_rad";

namespace {

constexpr std::size_t kMaxLogBytes = std::size_t{64} << 20;
constexpr std::size_t kMaxLogRows = 10'000'000;

/// Checks what parse and identify both need: finite values, increasing time, length and rate.
void checkLog(const AttitudeLog& log, const std::string& name) {
  const auto& s = log.samples;
  if (s.size() < 2) throw FormatError(name + ": the log has " + std::to_string(s.size()) + " rows; it needs a flight");
  if (s.size() > kMaxLogRows)
    throw FormatError(name + ": the log has " + std::to_string(s.size()) + " rows; at most " +
                      std::to_string(kMaxLogRows) + " are read");
  std::vector<double> steps;
  steps.reserve(s.size() - 1);
  for (std::size_t i = 1; i < s.size(); ++i) steps.push_back(s[i].t_s - s[i - 1].t_s);
  std::nth_element(steps.begin(), steps.begin() + static_cast<std::ptrdiff_t>(steps.size() / 2), steps.end());
  const double median = steps[steps.size() / 2];
  const double duration = s.back().t_s - s.front().t_s;
  if (duration < kMinLogSeconds)
    throw FormatError(name + ": the log covers " + std::to_string(duration) + " s; identification needs at least " +
                      std::to_string(kMinLogSeconds) + " s");
  if (median > 0.0105)
    throw FormatError(name + ": the log is sampled every " + std::to_string(median) +
                      " s (median); identification needs 100 Hz or more");
}

/// Simulation error of sample j of a segment: the first-order response from the segment's
/// first measurement, driven by the commands with a zero-order hold (exact discretisation).
struct SegmentSampleError {
  const AttitudeLogSample* first;  ///< the segment's first sample
  int j;                           ///< index in the segment, ≥ 1
  bool roll;

  template <class T>
  bool operator()(const T* tau, const T* gain, T* residual) const {
    using std::exp;
    T y = T(roll ? first[0].roll_rad : first[0].pitch_rad);
    for (int i = 0; i < j; ++i) {
      const double dt = first[i + 1].t_s - first[i].t_s;
      const T a = exp(-T(dt) / tau[0]);
      const double u = roll ? first[i].roll_cmd_rad : first[i].pitch_cmd_rad;
      y = a * y + (T(1.0) - a) * gain[0] * T(u);
    }
    residual[0] = y - T(roll ? first[j].roll_rad : first[j].pitch_rad);
    return true;
  }
};

AxisFit fitAxis(const AttitudeLog& log, const AttitudeSysidConfig& cfg, bool roll, bool* converged,
                std::string* summary) {
  double tau = 0.2, gain = 1.0;
  ceres::Problem problem;
  const auto& s = log.samples;
  std::vector<std::pair<std::size_t, int>> residuals;  // (segment start, j)
  std::size_t start = 0;
  while (start + 1 < s.size()) {
    std::size_t end = start + 1;
    while (end + 1 < s.size() && s[end].t_s - s[start].t_s < cfg.segment_s) ++end;
    for (std::size_t k = start + 1; k <= end; ++k) {
      const int j = static_cast<int>(k - start);
      residuals.emplace_back(start, j);
      problem.AddResidualBlock(new ceres::AutoDiffCostFunction<SegmentSampleError, 1, 1, 1>(
                                   new SegmentSampleError{&s[start], j, roll}),
                               new ceres::HuberLoss(cfg.huber_rad), &tau, &gain);
    }
    start = end;
  }
  problem.SetParameterLowerBound(&tau, 0, 1e-3);
  problem.SetParameterUpperBound(&tau, 0, 10.0);
  problem.SetParameterLowerBound(&gain, 0, 0.1);
  problem.SetParameterUpperBound(&gain, 0, 10.0);
  ceres::Solver::Options options;
  options.max_num_iterations = cfg.max_iterations;
  options.linear_solver_type = ceres::DENSE_QR;
  options.num_threads = 1;
  options.logging_type = ceres::SILENT;
  ceres::Solver::Summary sum;
  ceres::Solve(options, &problem, &sum);
  *converged = sum.termination_type == ceres::CONVERGENCE;
  *summary = sum.BriefReport();
  AxisFit f;
  f.tau_s = tau;
  f.gain = gain;
  double sum2 = 0.0;
  for (const auto& [st, j] : residuals) {
    double r = 0.0;
    SegmentSampleError{&s[st], j, roll}(&tau, &gain, &r);
    sum2 += r * r;
    f.max_residual_rad = std::max(f.max_residual_rad, std::abs(r));
  }
  f.rms_residual_rad = std::sqrt(sum2 / static_cast<double>(std::max<std::size_t>(residuals.size(), 1)));
  ceres::Covariance::Options copt;
  ceres::Covariance cov(copt);
  std::vector<std::pair<const double*, const double*>> blocks = {{&tau, &tau}, {&gain, &gain}};
  if (cov.Compute(blocks, &problem)) {
    double ct = 0.0, cg = 0.0;
    cov.GetCovarianceBlock(&tau, &tau, &ct);
    cov.GetCovarianceBlock(&gain, &gain, &cg);
    // Scaled by the residual variance: the covariance Ceres returns is that of unit noise.
    f.tau_sd_s = std::sqrt(std::max(ct, 0.0)) * f.rms_residual_rad;
    f.gain_sd = std::sqrt(std::max(cg, 0.0)) * f.rms_residual_rad;
  }
  return f;
}

}  // namespace

AttitudeLog parseAttitudeLog(const std::string& text, const std::string& name) {
  if (text.size() > kMaxLogBytes)
    throw FormatError(name + ": the log is " + std::to_string(text.size()) + " bytes; logs are at most " +
                      std::to_string(kMaxLogBytes));
  AttitudeLog log;
  std::istringstream in(text);
  std::string line;
  std::size_t line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line_no == 1) {
      if (line != kAttitudeLogHeader)
        throw FormatError(name + ":1: the header must be '" + std::string(kAttitudeLogHeader) + "'");
      continue;
    }
    if (line.empty()) continue;
    if (log.samples.size() >= kMaxLogRows)
      throw FormatError(name + ": more than " + std::to_string(kMaxLogRows) + " rows");
    double v[6];
    std::size_t at = 0;
    for (int c = 0; c < 6; ++c) {
      const std::size_t comma = c < 5 ? line.find(',', at) : line.size();
      if (comma == std::string::npos)
        throw FormatError(name + ":" + std::to_string(line_no) + ": " + std::to_string(c + 1) +
                          " fields; a row has 6");
      const std::string field = line.substr(at, comma - at);
      char* end = nullptr;
      v[c] = std::strtod(field.c_str(), &end);
      if (field.empty() || end != field.c_str() + field.size() || !std::isfinite(v[c]))
        throw FormatError(name + ":" + std::to_string(line_no) + ": field " + std::to_string(c + 1) + " '" + field +
                          "' is not a finite number");
      at = comma + 1;
    }
    if (!log.samples.empty() && !(v[0] > log.samples.back().t_s))
      throw FormatError(name + ":" + std::to_string(line_no) + ": t_s = " + std::to_string(v[0]) +
                        " does not increase");
    log.samples.push_back({v[0], v[1], v[2], v[3], v[4], v[5]});
  }
  if (line_no == 0) throw FormatError(name + ": the log is empty");
  checkLog(log, name);
  return log;
}

AttitudeLog loadAttitudeLog(const std::string& path) {
  std::error_code ec;
  const auto size = std::filesystem::file_size(path, ec);
  if (ec) throw FormatError(path + ": cannot read the log (" + ec.message() + ")");
  if (size > kMaxLogBytes)
    throw FormatError(path + ": the log is " + std::to_string(size) + " bytes; logs are at most " +
                      std::to_string(kMaxLogBytes));
  std::ifstream f(path, std::ios::binary);
  if (!f) throw FormatError(path + ": cannot open the log");
  std::ostringstream s;
  s << f.rdbuf();
  return parseAttitudeLog(s.str(), path);
}

void writeAttitudeLog(const AttitudeLog& log, const std::string& path) {
  const std::filesystem::path parent = std::filesystem::path(path).parent_path();
  if (!parent.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(parent, ec);
    if (ec) throw Error("cannot create the folder " + parent.string() + " for the log (" + ec.message() + ")");
  }
  writeFileAtomically(path, [&](std::ostream& f) {
    f << kAttitudeLogHeader << '\n';
    char row[256];
    for (const AttitudeLogSample& s : log.samples) {
      std::snprintf(row, sizeof row, "%.6f,%.7f,%.7f,%.5f,%.7f,%.7f\n", s.t_s, s.roll_cmd_rad, s.pitch_cmd_rad,
                    s.thrust_cmd_mps2, s.roll_rad, s.pitch_rad);
      f << row;
    }
  });
}

AttitudeFit identifyAttitudeLoop(const AttitudeLog& log, const AttitudeSysidConfig& cfg) {
  requireInRange("attitude_sysid", "segment_s", cfg.segment_s, 0.05, 10.0, "s");
  requireInRangeOpenLow("attitude_sysid", "huber_rad", cfg.huber_rad, 0.0, 1.0, "rad");
  requireInRange("attitude_sysid", "max_iterations", cfg.max_iterations, 1, 10000, "");
  for (const AttitudeLogSample& s : log.samples)
    if (!std::isfinite(s.t_s) || !std::isfinite(s.roll_cmd_rad) || !std::isfinite(s.pitch_cmd_rad) ||
        !std::isfinite(s.roll_rad) || !std::isfinite(s.pitch_rad))
      throw InvalidArgument("attitude identification: the log holds a value that is not finite");
  for (std::size_t i = 1; i < log.samples.size(); ++i)
    if (!(log.samples[i].t_s > log.samples[i - 1].t_s))
      throw InvalidArgument("attitude identification: time does not increase at row " + std::to_string(i + 1));
  try {
    checkLog(log, "attitude identification");
  } catch (const FormatError& e) {
    throw InvalidArgument(e.what());
  }
  const auto t0 = std::chrono::steady_clock::now();
  AttitudeFit fit;
  fit.samples = log.samples.size();
  fit.duration_s = log.samples.back().t_s - log.samples.front().t_s;
  bool ok_roll = false, ok_pitch = false;
  std::string sum_roll, sum_pitch;
  fit.roll = fitAxis(log, cfg, true, &ok_roll, &sum_roll);
  fit.pitch = fitAxis(log, cfg, false, &ok_pitch, &sum_pitch);
  fit.converged = ok_roll && ok_pitch;
  fit.solve_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  char buf[512];
  std::snprintf(buf, sizeof buf,
                "attitude loop from %zu samples over %.1f s (%.2f s to fit)\n"
                "  roll:  tau %.4f ± %.4f s, gain %.4f ± %.4f, residual RMS %.4f rad, max %.4f rad\n"
                "  pitch: tau %.4f ± %.4f s, gain %.4f ± %.4f, residual RMS %.4f rad, max %.4f rad\n",
                fit.samples, fit.duration_s, fit.solve_time_s, fit.roll.tau_s, fit.roll.tau_sd_s, fit.roll.gain,
                fit.roll.gain_sd, fit.roll.rms_residual_rad, fit.roll.max_residual_rad, fit.pitch.tau_s,
                fit.pitch.tau_sd_s, fit.pitch.gain, fit.pitch.gain_sd, fit.pitch.rms_residual_rad,
                fit.pitch.max_residual_rad);
  fit.report = buf;
  fit.report += "  solver (roll): " + sum_roll + "\n  solver (pitch): " + sum_pitch + "\n";
  return fit;
}

}  // namespace voxplore
