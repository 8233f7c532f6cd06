// Attitude-loop identification: the log format, its refusals, and the fit on known responses.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <random>
#include <string>

#include "voxplore/core/error.hpp"
#include "voxplore/sysid/attitude_sysid.hpp"

using namespace voxplore;

namespace {

/// A log of an exact first-order attitude response to random steps (seeded), sampled at
/// `rate_hz`, with Gaussian measurement noise and, every 200th sample, a 0.2 rad spike.
AttitudeLog firstOrderLog(double tau_roll, double gain_roll, double tau_pitch, double gain_pitch, double seconds,
                          double rate_hz, double noise_rad, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> amp(-0.25, 0.25), hold(0.3, 1.2);
  std::normal_distribution<double> noise(0.0, noise_rad);
  AttitudeLog log;
  double roll = 0.0, pitch = 0.0, cmd_r = 0.0, cmd_p = 0.0, next_r = 0.0, next_p = 0.0;
  const double dt = 1.0 / rate_hz;
  const int n = static_cast<int>(std::lround(seconds * rate_hz));
  for (int i = 0; i <= n; ++i) {
    const double t = i * dt;
    if (t >= next_r) {
      cmd_r = amp(rng);
      next_r = t + hold(rng);
    }
    if (t >= next_p) {
      cmd_p = amp(rng);
      next_p = t + hold(rng);
    }
    AttitudeLogSample s;
    s.t_s = t;
    s.roll_cmd_rad = cmd_r;
    s.pitch_cmd_rad = cmd_p;
    s.thrust_cmd_mps2 = 9.81;
    s.roll_rad = roll + noise(rng) + (i % 200 == 199 ? 0.2 : 0.0);
    s.pitch_rad = pitch + noise(rng);
    log.samples.push_back(s);
    // Exact zero-order-hold step of the first-order response.
    roll = std::exp(-dt / tau_roll) * roll + (1 - std::exp(-dt / tau_roll)) * gain_roll * cmd_r;
    pitch = std::exp(-dt / tau_pitch) * pitch + (1 - std::exp(-dt / tau_pitch)) * gain_pitch * cmd_p;
  }
  return log;
}

}  // namespace

TEST(AttitudeSysid, RecoversTimeConstantsAndGainsFromANoisyLog) {
  const AttitudeLog log = firstOrderLog(0.17, 0.95, 0.22, 1.08, 60.0, 100.0, 0.004, 5);
  const AttitudeFit fit = identifyAttitudeLoop(log);
  std::printf("%s", fit.report.c_str());
  EXPECT_TRUE(fit.converged);
  EXPECT_NEAR(fit.roll.tau_s, 0.17, 0.05 * 0.17);
  EXPECT_NEAR(fit.roll.gain, 0.95, 0.05 * 0.95);
  EXPECT_NEAR(fit.pitch.tau_s, 0.22, 0.05 * 0.22);
  EXPECT_NEAR(fit.pitch.gain, 1.08, 0.05 * 1.08);
  // The residual is the measurement noise (the roll spikes are down-weighted, not fitted).
  EXPECT_LT(fit.pitch.rms_residual_rad, 0.006);
  EXPECT_GT(fit.roll.max_residual_rad, 0.15);
  EXPECT_GT(fit.roll.tau_sd_s, 0.0);
}

TEST(AttitudeSysid, TheLogRoundTripsAndBadLogsAreRefusedWithTheReason) {
  const AttitudeLog log = firstOrderLog(0.15, 1.0, 0.15, 1.0, 6.0, 100.0, 0.0, 1);
  const std::string path = testing::TempDir() + "voxplore_sysid_new_folder/log.csv";  // the folder is made
  std::filesystem::remove_all(testing::TempDir() + "voxplore_sysid_new_folder");
  writeAttitudeLog(log, path);
  const AttitudeLog back = loadAttitudeLog(path);
  ASSERT_EQ(back.samples.size(), log.samples.size());
  EXPECT_NEAR(back.samples[123].roll_cmd_rad, log.samples[123].roll_cmd_rad, 1e-7);
  EXPECT_NEAR(back.samples[321].pitch_rad, log.samples[321].pitch_rad, 1e-7);

  auto message = [](const std::string& text) {
    try {
      parseAttitudeLog(text, "log.csv");
    } catch (const FormatError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  const std::string header = std::string(kAttitudeLogHeader) + "\n";
  auto rows = [](int n, double rate, const char* last = nullptr) {
    std::string s;
    for (int i = 0; i < n; ++i) s += std::to_string(i / rate) + ",0.1,0,9.81,0.05,0\n";
    if (last) s += last;
    return s;
  };
  EXPECT_NE(message("t,roll\n").find("log.csv:1: the header must be"), std::string::npos);
  EXPECT_NE(message(header + "0,0.1,0,9.81,abc,0\n").find("log.csv:2: field 5 'abc' is not a finite number"),
            std::string::npos);
  EXPECT_NE(message(header + "0,0.1,0,9.81,nan,0\n").find("field 5 'nan' is not a finite number"), std::string::npos);
  EXPECT_NE(message(header + "0,0.1,0,9.81,0\n").find("log.csv:2: 5 fields; a row has 6"), std::string::npos);
  EXPECT_NE(message(header + "0,0.1,0,9.81,0,0,7\n").find("is not a finite number"), std::string::npos);
  EXPECT_NE(message(header + rows(10, 100.0, "0.05,0,0,9.81,0,0\n")).find("log.csv:12: t_s = 0.050000 does not increase"),
            std::string::npos);
  EXPECT_NE(message(header + rows(300, 100.0)).find("the log covers 2.99"), std::string::npos);
  EXPECT_NE(message(header + rows(600, 50.0)).find("identification needs 100 Hz or more"), std::string::npos);
  EXPECT_NE(message("").find("the log is empty"), std::string::npos);
  EXPECT_EQ(message(header + rows(600, 100.0)), "no error");
  EXPECT_THROW(loadAttitudeLog(testing::TempDir() + "no_such_log.csv"), FormatError);
  AttitudeLog hand = log;
  hand.samples[10].roll_rad = std::nan("");
  EXPECT_THROW(identifyAttitudeLoop(hand), InvalidArgument);
  AttitudeSysidConfig bad;
  bad.segment_s = 0.0;
  EXPECT_THROW(identifyAttitudeLoop(log, bad), InvalidArgument);
}
