// Sensor noise of the simulator (thesis §3.4.2): depth-image noise and odometry noise.
//
// Every model owns a std::mt19937_64 seeded explicitly: the same seed and the same inputs give
// bit-identical outputs (mt19937_64 is fully specified by the standard and the Gaussian
// sampler below is ours, not the library's std::normal_distribution, whose algorithm differs
// between standard libraries). The depth noise's row bands draw from xoshiro256++ generators
// seeded from it (also fully specified: ours). `enabled = false` makes a model return its
// input unchanged.
#pragma once

#include <array>
#include <cstdint>
#include <random>
#include <vector>

#include "voxplore/core/depth_image.hpp"
#include "voxplore/core/pose.hpp"

namespace voxplore::sim {

/// A standard normal deviate N(0, 1) drawn from `rng` (ziggurat method of Marsaglia & Tsang
/// 2000, 256 layers; one 64-bit draw per deviate ~99 % of the time).
double standardNormal(std::mt19937_64& rng);

/// Row bands of a depth image with their own noise generator (DepthNoise::apply).
constexpr int kNoiseBands = 8;

/// The distribution of round(σ·Z), Z ~ N(0, 1), as 32-bit thresholds: sample(u) for a uniform
/// 32-bit u is k with probability Φ((k + ½)/σ) − Φ((k − ½)/σ) to within 2^-32, offsets beyond
/// 7σ + 1 (probability below 2^-34 on each side) left out. One table lookup and a short scan
/// instead of a Gaussian deviate and a rounding: the jitter's two offsets per pixel cost one
/// 64-bit draw. σ outside (0, 1e3] gives the offset 0 always.
struct RoundedGaussianTable {
  explicit RoundedGaussianTable(double sigma);
  int k_min = 0;                      ///< offset of cdf[0]
  std::vector<std::uint32_t> cdf;     ///< cdf[i]: 2^32 · P(offset ≤ k_min + i), rounded; last 2^32 − 1
  std::array<std::uint16_t, 256> guide{};  ///< first entry to test for u's top 8 bits
  int sample(std::uint32_t u) const {
    std::size_t i = guide[u >> 24];
    while (i + 1 < cdf.size() && u >= cdf[i]) ++i;
    return k_min + static_cast<int>(i);
  }
};

struct DepthNoiseConfig {
  bool enabled = true;
  /// σ of the per-pixel image-coordinate jitter (Handa et al. 2014), pixels. Allowed [0, 10].
  double jitter_sigma_px = 0.5;
  /// a in the axial noise σ(z) = a · z² (Keselman et al. 2017, RealSense R200), 1/m.
  /// Allowed [0, 1].
  double axial_coeff_per_m = 0.0024;
  /// Range of the sensor: a noisy depth outside (0, d_max) becomes 0 (no return). Allowed
  /// (0, 1000] m; use the camera's d_max.
  double d_max_m = 5.0;
  /// Threads applying the noise to an image (rows split into fixed bands, each with its own
  /// generator: the output does not depend on the thread count). Allowed [1, 256].
  int threads = 1;

  /// Throws InvalidArgument naming the field, its value and the allowed range.
  void validate() const;
};

/// Depth-image noise of FLYBO (thesis §3.4.2):
///  1. jitter: output pixel (u, v) takes the input depth at
///     (u + round(N(0, σ_px)), v + round(N(0, σ_px))), clipped to the image;
///  2. axial noise: a valid depth z becomes z + N(0, (a z²)²).
/// No-return pixels (0) stay 0, and a noisy depth that leaves (0, d_max) becomes 0.
class DepthNoise {
 public:
  /// Throws InvalidArgument if the config is invalid.
  DepthNoise(const DepthNoiseConfig& config, std::uint64_t seed);

  const DepthNoiseConfig& config() const { return config_; }
  /// Restarts the noise sequence as if just constructed with `seed`.
  void reseed(std::uint64_t seed);

  /// Noisy copy of `ideal`; the generator advances, so successive frames get fresh noise.
  DepthImage apply(const DepthImage& ideal);
  /// Same, writing into `*noisy` (resized if needed). Throws InvalidArgument if `noisy` is
  /// null or is `&ideal` (the jitter reads neighbours of the pixel it writes).
  void apply(const DepthImage& ideal, DepthImage* noisy);

  /// Pixels of the last apply() whose noisy depth fell at or past d_max (or to zero or
  /// below): written as NaN, an invalid reading the integrator drops; a surface seen near the
  /// range is not "no return" (0, free space to d_max). Over every frame since construction:
  /// totalOutOfRange().
  std::size_t lastOutOfRange() const { return last_out_of_range_; }
  std::size_t totalOutOfRange() const { return total_out_of_range_; }

  /// σ of the axial noise at z-depth z_m: axial_coeff_per_m · z².
  double axialSigmaM(double z_m) const { return config_.axial_coeff_per_m * z_m * z_m; }

  /// One continuous jitter sample N(0, σ_px) from this model's generator, the quantity whose
  /// rounding apply() draws (from RoundedGaussianTable). Exposed to validate the model; it
  /// advances the generator.
  double sampleJitterPx();

 private:
  DepthNoiseConfig config_;
  std::mt19937_64 rng_;          ///< one seed per frame; the bands draw from xoshiro256++
  RoundedGaussianTable jitter_;  ///< round(N(0, σ_px))
  std::size_t last_out_of_range_ = 0;
  std::size_t total_out_of_range_ = 0;
};

struct OdometryNoiseConfig {
  bool enabled = true;
  /// Bound of the position error on each world axis, metres (thesis: 2.5 cm). Allowed [0, 1].
  double bound_translation_m = 0.025;
  /// Bound of each rotation error angle (roll, pitch, yaw), radians (thesis: 0.5°).
  /// Allowed [0, 0.5].
  double bound_rotation_rad = 0.5 * 3.14159265358979323846 / 180.0;
  /// σ of the random-walk step per apply() on each translation axis, metres. Allowed
  /// [0, bound_translation_m]. The default crosses the ±bound range in ~(2·25)² = 2500
  /// updates, a slow drift like the thesis' Fig. 3.9 at odometry rates.
  double step_sigma_translation_m = 0.025 / 25.0;
  /// σ of the random-walk step per apply() of each rotation angle, radians. Allowed
  /// [0, bound_rotation_rad].
  double step_sigma_rotation_rad = 0.5 * 3.14159265358979323846 / 180.0 / 25.0;

  /// Throws InvalidArgument naming the field, its value and the allowed range.
  void validate() const;
};

/// Odometry noise of FLYBO (thesis §3.4.2): the pose error is a bounded random walk, each of
/// the 3 position errors (world axes) within ±bound_translation_m and each of the 3 rotation
/// errors (roll, pitch, yaw about the body axes) within ±bound_rotation_rad. The walk reflects
/// at its bounds.
class OdometryNoise {
 public:
  /// Throws InvalidArgument if the config is invalid. The error starts at zero.
  OdometryNoise(const OdometryNoiseConfig& config, std::uint64_t seed);

  const OdometryNoiseConfig& config() const { return config_; }
  /// Zeroes the error and restarts the noise sequence as if just constructed with `seed`.
  void reseed(std::uint64_t seed);

  /// Advances the walk by one step and returns the noisy pose:
  /// p_noisy = p_true + e_p (world frame), R_noisy = R_true · Rz(e_yaw) Ry(e_pitch) Rx(e_roll).
  /// Disabled: returns T_WB_true unchanged and does not advance. Throws InvalidArgument if
  /// T_WB_true is not a finite rigid transform.
  Transform apply(const Transform& T_WB_true);

  /// Current position error e_p (world axes), metres.
  const Vec3& translationError() const { return error_p_W_; }
  /// Current rotation error (roll, pitch, yaw), radians.
  const Vec3& rotationError() const { return error_rpy_; }

 private:
  OdometryNoiseConfig config_;
  std::mt19937_64 rng_;
  Vec3 error_p_W_ = Vec3::Zero();
  Vec3 error_rpy_ = Vec3::Zero();
};

}  // namespace voxplore::sim
