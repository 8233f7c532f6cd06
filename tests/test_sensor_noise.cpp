// Depth and odometry noise (thesis §3.4.2): statistics over many samples, bounds, determinism.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <functional>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include "sim/sensors/depth_camera.hpp"
#include "sim/sensors/sensor_noise.hpp"
#include "sim/world/box_world.hpp"
#include "voxplore/core/depth_integrator.hpp"
#include "voxplore/core/occupancy_map.hpp"
#include "voxplore/core/pose.hpp"
#include "voxplore/core/error.hpp"

using namespace voxplore;
using namespace voxplore::sim;

namespace {
constexpr double kPi = 3.14159265358979323846;
constexpr int kW = 600, kH = 450;  // FLYBO image (thesis eq. 3.1)

double Phi(double x) { return 0.5 * std::erfc(-x / std::sqrt(2.0)); }

// Probability that round(N(0, σ)) = k.
double roundedGaussianP(int k, double sigma) { return Phi((k + 0.5) / sigma) - Phi((k - 0.5) / sigma); }

// Tolerance on an observed frequency of an event of probability p over n trials: 5 standard
// errors (a false alarm about once in 10⁶ runs), plus a floor for p ≈ 0.
double freqTol(double p, double n) { return 5.0 * std::sqrt(p * (1.0 - p) / n) + 1e-5; }

// Every pixel holds a different depth from which its index can be read back exactly:
// 1 + idx · 2⁻¹⁹ is exact in float for idx < 2¹⁹ (the spacing of floats in [1, 2) is 2⁻²³).
DepthImage indexImage() {
  DepthImage img(kW, kH);
  for (int i = 0; i < kW * kH; ++i) img.data()[i] = 1.0f + static_cast<float>(i) * 0x1.0p-19f;
  return img;
}
int decodeIndex(float d) { return static_cast<int>(std::lround((static_cast<double>(d) - 1.0) * 524288.0)); }

// Jitter only: the axial noise is switched off so that depths carry the source index.
DepthNoiseConfig jitterOnly() {
  DepthNoiseConfig c;
  c.axial_coeff_per_m = 0.0;
  c.d_max_m = 10.0;
  return c;
}

struct Moments {
  double mean = 0.0, std = 0.0;
  long n = 0;
};
Moments moments(const std::vector<double>& x) {
  Moments m;
  m.n = static_cast<long>(x.size());
  for (double v : x) m.mean += v;
  m.mean /= m.n;
  for (double v : x) m.std += (v - m.mean) * (v - m.mean);
  m.std = std::sqrt(m.std / (m.n - 1));
  return m;
}

// Valid (non-zero) pixels of an image, as doubles.
std::vector<double> validPixels(const DepthImage& img) {
  std::vector<double> out;
  for (std::size_t i = 0; i < img.size(); ++i)
    if (img.data()[i] > 0.0f) out.push_back(img.data()[i]);  // not 0 (no return), not NaN (invalid)
  return out;
}

template <class E>
void expectThrowsMentioning(const std::function<void()>& f, const std::vector<std::string>& words) {
  try {
    f();
    ADD_FAILURE() << "no exception thrown";
  } catch (const E& e) {
    const std::string what = e.what();
    for (const std::string& w : words) EXPECT_NE(what.find(w), std::string::npos) << "'" << what << "' lacks '" << w << "'";
  } catch (const std::exception& e) {
    ADD_FAILURE() << "wrong exception type: " << e.what();
  }
}

// (roll, pitch, yaw) of R = Rz(yaw) Ry(pitch) Rx(roll), for small angles.
Vec3 rollPitchYaw(const Mat3& R) {
  return Vec3(std::atan2(R(2, 1), R(2, 2)), std::asin(-R(2, 0)), std::atan2(R(1, 0), R(0, 0)));
}

// A true trajectory for the odometry tests: a climbing, turning, banking flight.
Transform truePose(int k) {
  const double t = 0.01 * k;
  return bodyPose(Vec3(3.0 * std::cos(0.1 * t), 2.0 * std::sin(0.13 * t), 1.2 + 0.3 * std::sin(0.05 * t)), 0.2 * t,
                  0.1 * std::sin(0.7 * t), 0.15 * std::cos(0.3 * t));
}

}  // namespace

// ---- Gaussian sampler ---------------------------------------------------------------------

TEST(StandardNormal, HistogramMatchesTheGaussian) {
  std::mt19937_64 rng(2024);
  const int n = 2000000;
  const int bins = 48;  // [-4, 4] in steps of 1/6, plus both tails
  std::vector<long> count(bins + 2, 0);
  double sum = 0.0, sum2 = 0.0;
  long beyond_r = 0;  // beyond the ziggurat's tail start r = 3.654
  for (int i = 0; i < n; ++i) {
    const double x = standardNormal(rng);
    sum += x;
    sum2 += x * x;
    beyond_r += std::abs(x) > 3.6541528853610088;
    const int b = x < -4.0 ? 0 : x >= 4.0 ? bins + 1 : 1 + static_cast<int>((x + 4.0) * bins / 8.0);
    ++count[std::min(b, bins + 1)];
  }
  EXPECT_NEAR(sum / n, 0.0, 5.0 / std::sqrt(n));
  EXPECT_NEAR(sum2 / n, 1.0, 5.0 * std::sqrt(2.0 / n));
  for (int b = 0; b < bins + 2; ++b) {
    const double lo = b == 0 ? -INFINITY : -4.0 + (b - 1) * 8.0 / bins;
    const double hi = b == bins + 1 ? INFINITY : -4.0 + b * 8.0 / bins;
    const double p = Phi(hi) - Phi(lo);
    EXPECT_NEAR(static_cast<double>(count[b]) / n, p, freqTol(p, n)) << "bin [" << lo << ", " << hi << ")";
  }
  const double p_tail = std::erfc(3.6541528853610088 / std::sqrt(2.0));
  EXPECT_NEAR(static_cast<double>(beyond_r) / n, p_tail, freqTol(p_tail, n));
}

// ---- Depth noise ---------------------------------------------------------------------------

TEST(DepthNoise, ContinuousJitterHasHalfPixelSigma) {
  DepthNoise noise(DepthNoiseConfig{}, 7);
  std::vector<double> s(200000);
  for (double& x : s) x = noise.sampleJitterPx();
  const Moments m = moments(s);
  EXPECT_NEAR(m.std, 0.5, 0.5 * 0.05);  // Handa et al. 2014: σ = 0.5 px
  EXPECT_NEAR(m.mean, 0.0, 5.0 * 0.5 / std::sqrt(m.n));
}

// The rounded-Gaussian table over every 4096th 32-bit value: each offset takes its share of
// them to within two values (the thresholds are the CDF rounded to 2^-32).
TEST(DepthNoise, TheRoundedGaussianTableSplitsTheUniformsByTheOffsetsProbabilities) {
  for (const double sigma : {0.5, 2.5, 10.0}) {
    SCOPED_TRACE("sigma " + std::to_string(sigma));
    const RoundedGaussianTable t(sigma);
    std::map<int, std::uint64_t> count;
    const std::uint64_t stride = 4096, n = (std::uint64_t{1} << 32) / stride;
    for (std::uint64_t u = 0; u < (std::uint64_t{1} << 32); u += stride) ++count[t.sample(static_cast<std::uint32_t>(u))];
    std::uint64_t total = 0;
    for (const auto& [k, c] : count) {
      EXPECT_NEAR(static_cast<double>(c), roundedGaussianP(k, sigma) * n, 2.0) << "k = " << k;
      EXPECT_LE(std::abs(k), std::ceil(7.0 * sigma) + 1);
      total += c;
    }
    EXPECT_EQ(total, n);
    for (int k = -3; k <= 3; ++k)  // every offset drawn that has ten or more of them
      if (roundedGaussianP(k, sigma) * n >= 10.0) EXPECT_GT(count[k], 0u) << k;
    // The ends: u = 0 takes the first offset of a threshold above 0 (those below have
    // probability under 2^-33), the largest u the last offset.
    const std::size_t first = static_cast<std::size_t>(t.sample(0) - t.k_min);
    EXPECT_GT(t.cdf[first], 0u);
    if (first > 0) EXPECT_EQ(t.cdf[first - 1], 0u);
    EXPECT_EQ(t.sample(~std::uint32_t{0}), t.k_min + static_cast<int>(t.cdf.size()) - 1);
  }
  const RoundedGaussianTable none(0.0);
  EXPECT_EQ(none.sample(123456789u), 0);
}

TEST(DepthNoise, JitterOffsetsFollowRoundedGaussian) {
  DepthNoise noise(jitterOnly(), 11);
  const DepthImage ideal = indexImage();
  std::map<int, long> du_count, dv_count;
  long both_zero = 0, n = 0;
  const int margin = 8;  // far from the border: no clipping
  for (int frame = 0; frame < 2; ++frame) {
    const DepthImage out = noise.apply(ideal);
    for (int v = margin; v < kH - margin; ++v)
      for (int u = margin; u < kW - margin; ++u) {
        const int idx = decodeIndex(out.at(u, v));
        ASSERT_GE(idx, 0);
        ASSERT_LT(idx, kW * kH);
        const int du = idx % kW - u, dv = idx / kW - v;
        ++du_count[du];
        ++dv_count[dv];
        both_zero += du == 0 && dv == 0;
        ++n;
      }
  }
  const double N = static_cast<double>(n);
  EXPECT_NEAR(roundedGaussianP(0, 0.5), 0.6827, 1e-4);  // P(|N(0, 0.5)| < 0.5) = P(|Z| < 1)
  for (int k = -4; k <= 4; ++k) {
    const double p = roundedGaussianP(k, 0.5);
    EXPECT_NEAR(du_count[k] / N, p, freqTol(p, N)) << "du = " << k;
    EXPECT_NEAR(dv_count[k] / N, p, freqTol(p, N)) << "dv = " << k;
  }
  // Offsets along u and v are independent.
  const double p00 = roundedGaussianP(0, 0.5) * roundedGaussianP(0, 0.5);
  EXPECT_NEAR(both_zero / N, p00, freqTol(p00, N));
}

TEST(DepthNoise, JitterIsClippedToTheImage) {
  DepthNoise noise(jitterOnly(), 5);
  const DepthImage ideal = indexImage();
  long border = 0, stays_on_border = 0;
  for (int frame = 0; frame < 5; ++frame) {
    const DepthImage out = noise.apply(ideal);
    for (int u = 0; u < kW; ++u) {
      for (int v : {0, kH - 1}) {
        const int sv = decodeIndex(out.at(u, v)) / kW;
        ASSERT_GE(sv, 0);
        ASSERT_LT(sv, kH);
        ++border;
        stays_on_border += sv == v;  // every offset pointing outside lands on the border row
      }
    }
    for (int v = 0; v < kH; ++v) {
      for (int u : {0, kW - 1}) {
        const int su = decodeIndex(out.at(u, v)) % kW;
        ++border;
        stays_on_border += su == u;
      }
    }
  }
  const double p = Phi(0.5 / 0.5);  // P(round(N(0, 0.5)) ≤ 0) = P(N < 0.5)
  EXPECT_NEAR(stays_on_border / static_cast<double>(border), p, freqTol(p, border));
}

TEST(DepthNoise, AxialSigmaFollowsKeselman) {
  DepthNoiseConfig c;
  c.d_max_m = 10.0;  // so that nothing near 5 m is cut by the range
  DepthNoise noise(c, 3);
  for (double z : {1.0, 3.0, 5.0}) {
    // A constant image: the jitter moves nothing, only the axial noise shows.
    const DepthImage out = noise.apply(DepthImage(kW, kH, static_cast<float>(z)));
    const std::vector<double> valid = validPixels(out);
    ASSERT_EQ(valid.size(), out.size()) << "z = " << z;
    const Moments m = moments(valid);
    const double sigma = 0.0024 * z * z;  // Keselman et al. 2017
    EXPECT_DOUBLE_EQ(noise.axialSigmaM(z), sigma);
    EXPECT_NEAR(m.std, sigma, 0.05 * sigma) << "z = " << z;
    EXPECT_NEAR(m.mean, z, 5.0 * sigma / std::sqrt(m.n)) << "z = " << z;
  }
}

TEST(DepthNoise, NoisyDepthOutsideTheRangeIsInvalidNotNoReturn) {
  {
    // A surface just inside d_max = 5 m: the part of the Gaussian at or beyond 5 m is an
    // invalid reading (NaN, counted), not "no return" (0, which clears free space to d_max
    // behind the surface).
    DepthNoise noise(DepthNoiseConfig{}, 21);
    const double z = 4.99, sigma = 0.0024 * z * z;
    const DepthImage out = noise.apply(DepthImage(kW, kH, static_cast<float>(z)));
    long zeros = 0, invalid = 0;
    float max_valid = 0.0f;
    for (std::size_t i = 0; i < out.size(); ++i) {
      zeros += out.data()[i] == 0.0f;
      invalid += std::isnan(out.data()[i]);
      if (!std::isnan(out.data()[i])) max_valid = std::max(max_valid, out.data()[i]);
    }
    const double p = 1.0 - Phi((5.0 - static_cast<float>(z)) / sigma);
    EXPECT_EQ(zeros, 0);
    EXPECT_NEAR(invalid / static_cast<double>(out.size()), p, freqTol(p, out.size()));
    EXPECT_EQ(noise.lastOutOfRange(), static_cast<std::size_t>(invalid));
    EXPECT_LT(max_valid, 5.0f);
    // The count is per frame; the total adds up.
    const DepthImage again = noise.apply(DepthImage(kW, kH, static_cast<float>(z)));
    EXPECT_EQ(noise.totalOutOfRange(), static_cast<std::size_t>(invalid) + noise.lastOutOfRange());
    // A pixel with nothing within range stays no return.
    const DepthImage none = noise.apply(DepthImage(kW, kH, 0.0f));
    EXPECT_EQ(noise.lastOutOfRange(), 0u);
    for (std::size_t i = 0; i < none.size(); ++i) ASSERT_EQ(none.data()[i], 0.0f);
  }
  {
    // Near 0 with a large coefficient: noisy depths <= 0 are invalid too, never negative.
    DepthNoiseConfig c;
    c.axial_coeff_per_m = 1.0;
    DepthNoise noise(c, 22);
    const DepthImage out = noise.apply(DepthImage(kW, kH, 0.5f));  // σ = 0.25 m
    long zeros = 0, negative = 0, invalid = 0;
    for (std::size_t i = 0; i < out.size(); ++i) {
      zeros += out.data()[i] == 0.0f;
      negative += out.data()[i] < 0.0f;
      invalid += std::isnan(out.data()[i]);
    }
    const double p = Phi(-2.0);
    EXPECT_EQ(negative, 0);
    EXPECT_EQ(zeros, 0);
    EXPECT_NEAR(invalid / static_cast<double>(out.size()), p, freqTol(p, out.size()));
  }
}

TEST(DepthNoise, NoReturnPixelsStayNoReturn) {
  DepthNoise noise(DepthNoiseConfig{}, 9);
  const DepthImage empty = noise.apply(DepthImage(kW, kH, 0.0f));
  EXPECT_TRUE(validPixels(empty).empty());

  // Every 7th pixel has no return. Outputs are only ever copies of valid sources.
  DepthImage ideal = indexImage();
  for (int i = 0; i < kW * kH; i += 7) ideal.data()[i] = 0.0f;
  DepthNoise jitter(jitterOnly(), 10);
  const DepthImage out = jitter.apply(ideal);
  long zeros = 0;
  for (std::size_t i = 0; i < out.size(); ++i) {
    if (out.data()[i] == 0.0f) {
      ++zeros;
      continue;
    }
    const int idx = decodeIndex(out.data()[i]);
    ASSERT_NE(idx % 7, 0) << "pixel " << i << " took the depth of a no-return pixel";
  }
  EXPECT_NEAR(zeros / static_cast<double>(out.size()), 1.0 / 7.0, freqTol(1.0 / 7.0, out.size()));
}

TEST(DepthNoise, SameSeedSameNoiseOtherSeedOtherNoise) {
  DepthImage ideal(kW, kH);
  for (int v = 0; v < kH; ++v)
    for (int u = 0; u < kW; ++u) ideal.at(u, v) = (u / 40 + v / 40) % 5 == 0 ? 0.0f : 0.8f + 0.006f * u + 0.002f * v;
  DepthNoise a(DepthNoiseConfig{}, 42), b(DepthNoiseConfig{}, 42), c(DepthNoiseConfig{}, 43);
  const DepthImage a1 = a.apply(ideal), b1 = b.apply(ideal), c1 = c.apply(ideal);
  const std::size_t bytes = ideal.size() * sizeof(float);
  EXPECT_EQ(std::memcmp(a1.data(), b1.data(), bytes), 0);
  long differ = 0;
  for (std::size_t i = 0; i < ideal.size(); ++i) differ += a1.data()[i] != c1.data()[i];
  EXPECT_GT(differ, static_cast<long>(ideal.size() / 2));
  // The generator advances: the next frame is different, and reseeding replays the first.
  const DepthImage a2 = a.apply(ideal);
  EXPECT_NE(std::memcmp(a1.data(), a2.data(), bytes), 0);
  a.reseed(42);
  DepthImage again(3, 3);
  a.apply(ideal, &again);
  EXPECT_EQ(std::memcmp(a1.data(), again.data(), bytes), 0);
  // The thread count does not change the noise (fixed row bands, one generator each).
  for (int threads : {2, 3, 8, 16}) {
    DepthNoiseConfig cfg;
    cfg.threads = threads;
    DepthNoise t(cfg, 42);
    const DepthImage t1 = t.apply(ideal), t2 = t.apply(ideal);
    EXPECT_EQ(std::memcmp(a1.data(), t1.data(), bytes), 0) << threads << " threads";
    EXPECT_EQ(std::memcmp(a2.data(), t2.data(), bytes), 0) << threads << " threads";
  }
}

TEST(DepthNoise, DisabledIsExactlyTheInput) {
  DepthImage ideal = indexImage();
  ideal.at(0, 0) = 0.0f;
  ideal.at(1, 0) = 7.5f;   // beyond d_max
  ideal.at(2, 0) = -1.0f;  // garbage passes through untouched too
  DepthNoiseConfig c;
  c.enabled = false;
  DepthNoise noise(c, 1);
  const DepthImage out = noise.apply(ideal);
  ASSERT_EQ(out.size(), ideal.size());
  EXPECT_EQ(std::memcmp(out.data(), ideal.data(), ideal.size() * sizeof(float)), 0);
}

TEST(DepthNoise, RejectsBadConfigAndAliasing) {
  DepthNoiseConfig c;
  c.jitter_sigma_px = -1.0;
  expectThrowsMentioning<InvalidArgument>([&] { DepthNoise n(c, 1); }, {"depth_noise.jitter_sigma_px", "-1", "[0, 10]"});
  c = DepthNoiseConfig{};
  c.axial_coeff_per_m = std::numeric_limits<double>::quiet_NaN();
  expectThrowsMentioning<InvalidArgument>([&] { DepthNoise n(c, 1); }, {"axial_coeff_per_m", "nan", "[0, 1]"});
  c = DepthNoiseConfig{};
  c.d_max_m = 0.0;
  expectThrowsMentioning<InvalidArgument>([&] { DepthNoise n(c, 1); }, {"d_max_m", "(0, 1000]"});

  DepthNoise noise(DepthNoiseConfig{}, 1);
  DepthImage img(4, 4, 1.0f);
  expectThrowsMentioning<InvalidArgument>([&] { noise.apply(img, &img); }, {"must not be the input"});
}

// ---- Odometry noise ------------------------------------------------------------------------

TEST(OdometryNoise, ErrorNeverExceedsItsBounds) {
  OdometryNoiseConfig stressed;  // steps as large as the bound: reflections every few steps
  stressed.step_sigma_translation_m = stressed.bound_translation_m;
  stressed.step_sigma_rotation_rad = stressed.bound_rotation_rad;
  for (const OdometryNoiseConfig& c : {OdometryNoiseConfig{}, stressed}) {
    EXPECT_DOUBLE_EQ(c.bound_translation_m, 0.025);            // thesis: 2.5 cm
    EXPECT_DOUBLE_EQ(c.bound_rotation_rad, 0.5 * kPi / 180.0);  // thesis: 0.5°
    OdometryNoise noise(c, 77);
    Vec3 max_p = Vec3::Zero(), max_r = Vec3::Zero();
    for (int k = 0; k < 100000; ++k) {
      const Transform T_true = truePose(k);
      const Transform T_noisy = noise.apply(T_true);
      for (int a = 0; a < 3; ++a) {
        ASSERT_LE(std::abs(noise.translationError()[a]), c.bound_translation_m) << "step " << k;
        ASSERT_LE(std::abs(noise.rotationError()[a]), c.bound_rotation_rad) << "step " << k;
      }
      // The same, measured on the poses themselves.
      const Vec3 e_p = T_noisy.translation() - T_true.translation();
      const Vec3 e_r = rollPitchYaw(T_true.linear().transpose() * T_noisy.linear());
      ASSERT_LE(e_p.cwiseAbs().maxCoeff(), c.bound_translation_m + 1e-12) << "step " << k;
      ASSERT_LE(e_r.cwiseAbs().maxCoeff(), c.bound_rotation_rad + 1e-12) << "step " << k;
      ASSERT_NEAR((e_r - noise.rotationError()).norm(), 0.0, 1e-12);
      max_p = max_p.cwiseMax(e_p.cwiseAbs());
      max_r = max_r.cwiseMax(e_r.cwiseAbs());
    }
    // The walk does explore its whole range on every axis.
    EXPECT_GT(max_p.minCoeff(), 0.9 * c.bound_translation_m);
    EXPECT_GT(max_r.minCoeff(), 0.9 * c.bound_rotation_rad);
  }
}

TEST(OdometryNoise, ReflectsAtTheBoundInsteadOfClamping) {
  OdometryNoiseConfig c;
  c.step_sigma_translation_m = c.bound_translation_m;
  c.step_sigma_rotation_rad = c.bound_rotation_rad;
  OdometryNoise noise(c, 5);
  const int n = 100000;
  long on_bound = 0;
  double sum_abs = 0.0;
  for (int k = 0; k < n; ++k) {
    noise.apply(Transform::Identity());
    const double e = noise.translationError().x();
    on_bound += std::abs(e) == c.bound_translation_m;
    sum_abs += std::abs(e);
  }
  // A clamped walk with such steps would sit on the bound a large fraction of the time; a
  // reflected one never does and spreads uniformly over [-b, b] (mean |e| = b / 2).
  EXPECT_EQ(on_bound, 0);
  EXPECT_NEAR(sum_abs / n / c.bound_translation_m, 0.5, 0.05);
}

TEST(OdometryNoise, StepsHaveTheConfiguredSigma) {
  const OdometryNoiseConfig c;
  OdometryNoise noise(c, 13);
  std::vector<double> dp, dr;
  Vec3 p_prev = Vec3::Zero(), r_prev = Vec3::Zero();
  for (int k = 0; k < 100000; ++k) {
    noise.apply(Transform::Identity());
    const Vec3 p = noise.translationError(), r = noise.rotationError();
    for (int a = 0; a < 3; ++a) {
      // Only steps well inside the bounds, where no reflection happened.
      if (std::abs(p[a]) < c.bound_translation_m - 6 * c.step_sigma_translation_m &&
          std::abs(p_prev[a]) < c.bound_translation_m - 6 * c.step_sigma_translation_m)
        dp.push_back(p[a] - p_prev[a]);
      if (std::abs(r[a]) < c.bound_rotation_rad - 6 * c.step_sigma_rotation_rad &&
          std::abs(r_prev[a]) < c.bound_rotation_rad - 6 * c.step_sigma_rotation_rad)
        dr.push_back(r[a] - r_prev[a]);
    }
    p_prev = p;
    r_prev = r;
  }
  ASSERT_GT(dp.size(), 100000u);
  ASSERT_GT(dr.size(), 100000u);
  EXPECT_NEAR(moments(dp).std, c.step_sigma_translation_m, 0.05 * c.step_sigma_translation_m);
  EXPECT_NEAR(moments(dr).std, c.step_sigma_rotation_rad, 0.05 * c.step_sigma_rotation_rad);
}

TEST(OdometryNoise, SameSeedSameNoiseOtherSeedOtherNoise) {
  const OdometryNoiseConfig c;
  OdometryNoise a(c, 100), b(c, 100), d(c, 101);
  std::vector<Transform> first;
  int differ = 0;
  for (int k = 0; k < 1000; ++k) {
    const Transform T = truePose(k);
    const Transform ta = a.apply(T), tb = b.apply(T), td = d.apply(T);
    ASSERT_TRUE(ta.matrix() == tb.matrix()) << "step " << k;  // bit-identical
    differ += !(ta.matrix() == td.matrix());
    first.push_back(ta);
  }
  EXPECT_EQ(differ, 1000);
  a.reseed(100);  // also zeroes the error
  EXPECT_EQ(a.translationError(), Vec3::Zero());
  for (int k = 0; k < 1000; ++k) ASSERT_TRUE(a.apply(truePose(k)).matrix() == first[k].matrix()) << "step " << k;
}

TEST(OdometryNoise, DisabledIsExactlyTheInput) {
  OdometryNoiseConfig c;
  c.enabled = false;
  OdometryNoise noise(c, 1);
  for (int k = 0; k < 100; ++k) {
    const Transform T = truePose(k);
    EXPECT_TRUE(noise.apply(T).matrix() == T.matrix());
  }
  EXPECT_EQ(noise.translationError(), Vec3::Zero());
}

TEST(OdometryNoise, RejectsBadConfigAndPose) {
  OdometryNoiseConfig c;
  c.step_sigma_translation_m = 0.03;  // larger than the 2.5 cm bound
  expectThrowsMentioning<InvalidArgument>([&] { OdometryNoise n(c, 1); },
                                          {"odometry_noise.step_sigma_translation_m", "0.03", "0.025"});
  c = OdometryNoiseConfig{};
  c.bound_rotation_rad = -0.1;
  expectThrowsMentioning<InvalidArgument>([&] { OdometryNoise n(c, 1); }, {"bound_rotation_rad", "-0.1", "[0, 0.5]"});

  OdometryNoise noise(OdometryNoiseConfig{}, 1);
  Transform T = truePose(3);
  T.translation().y() = std::numeric_limits<double>::quiet_NaN();
  expectThrowsMentioning<InvalidArgument>([&] { noise.apply(T); }, {"T_WB_true", "NaN"});
}

TEST(DepthNoise, NoFreeVoxelAppearsBehindAWallAtFourPointNineMetresUnderNoise) {
  // A room whose far wall is 4.9 m in front of the camera (d_max 5 m): the axial noise
  // (σ = 5.8 cm there) pushes about 4 % of the wall's readings past the range. They are
  // invalid, not "no return": nothing behind the wall may turn free, over 40 noisy frames.
  const BoxWorld world(Aabb{Vec3(-1.0, -3.0, 0.0), Vec3(4.9, 3.0, 2.5)});
  const PinholeCamera cam(CameraConfig::flybo());
  const DepthCamera camera(world.toMesh(), cam);
  const Transform T_WC = cameraPose(Vec3(0.0, 0.0, 1.25), 0.0);
  MapConfig mc;
  mc.box_min_W = Vec3(-1.5, -3.5, -0.5);
  mc.box_max_W = Vec3(6.0, 3.5, 3.0);
  mc.resolution_m = 0.1;
  OccupancyMap map(mc);
  DepthIntegrator integrator(cam);
  DepthNoiseConfig nc;
  nc.jitter_sigma_px = 0.0;  // axial noise only: the wall's depth is the same at every pixel
  DepthNoise noise(nc, 5);
  const DepthImage ideal = camera.render(T_WC);
  std::size_t out_of_range = 0;
  for (int f = 0; f < 40; ++f) {
    const DepthImage noisy = noise.apply(ideal);
    out_of_range += noise.lastOutOfRange();
    integrator.integrate(noisy, T_WC, map);
  }
  EXPECT_GT(out_of_range, 0u);  // the case is exercised
  std::size_t behind = 0, free_behind = 0, free_in_front = 0;
  for (std::size_t i = 0; i < map.numVoxels(); ++i) {
    const Vec3 c = map.voxelCenter_W(map.indexOf(i));
    if (c.x() > 4.9 && map.voxel(i).weight > 0) {
      ++behind;
      free_behind += map.voxel(i).state == VoxelState::kFree;
    }
    free_in_front += c.x() > 4.0 && c.x() < 4.5 && map.voxel(i).state == VoxelState::kFree;
  }
  EXPECT_GT(behind, 0u);  // the wall's band reaches behind it
  EXPECT_EQ(free_behind, 0u);
  EXPECT_GT(free_in_front, 100u);
}
