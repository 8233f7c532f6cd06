#include "sim/sensors/sensor_noise.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "voxplore/core/random.hpp"
#include "voxplore/core/error.hpp"
#include "voxplore/core/parallel.hpp"

namespace voxplore::sim {
namespace {

[[noreturn]] void bad(const char* prefix, const char* field, double value, const std::string& allowed) {
  std::ostringstream os;
  os << prefix << "." << field << " = " << value << " is out of range; allowed: " << allowed;
  throw InvalidArgument(os.str());
}

std::string interval(double lo, double hi, const char* unit) {
  std::ostringstream os;
  os << "[" << lo << ", " << hi << "] " << unit;
  return os.str();
}

// ---- Ziggurat (Marsaglia & Tsang 2000, "The ziggurat method for generating random
// variables", J. Stat. Softw. 5(8)) for the density f(x) = exp(-x²/2), x ≥ 0, with a random
// sign. 256 layers of equal area kArea: layer 0 is the base strip [0, x_0] × [0, f(r)] (its
// part beyond r stands for the tail), layer i ≥ 1 the rectangle [0, x_i] × [f(x_i), f(x_{i+1})].
constexpr int kLayers = 256;
constexpr double kR = 3.6541528853610088;     // x_1: where the tail starts (256 layers)
constexpr double kArea = 4.92867323399e-3;    // area of every layer under f

struct Ziggurat {
  double x[kLayers + 1];   // x_0 = kArea / f(r) (base strip width), x_1 = r > x_2 > ... > x_256 = 0
  double f[kLayers + 1];   // f(x_i)
  double accept[kLayers];  // x_{i+1} / x_i: below this fraction of layer i a point is surely under f

  Ziggurat() {
    x[0] = kArea / std::exp(-0.5 * kR * kR);
    x[1] = kR;
    for (int i = 1; i < kLayers; ++i) {
      // Equal areas: x_i (f(x_{i+1}) - f(x_i)) = kArea.
      const double y = kArea / x[i] + std::exp(-0.5 * x[i] * x[i]);
      x[i + 1] = y < 1.0 ? std::sqrt(-2.0 * std::log(y)) : 0.0;
    }
    x[kLayers] = 0.0;  // the top layer ends on the axis (the recurrence lands there to ~1e-12)
    for (int i = 0; i <= kLayers; ++i) f[i] = std::exp(-0.5 * x[i] * x[i]);
    for (int i = 0; i < kLayers; ++i) accept[i] = x[i + 1] / x[i];
  }
};

const Ziggurat& ziggurat() {
  static const Ziggurat z;
  return z;
}


// Reflects e into [-b, b] (b ≥ 0) as a random walk bouncing off both walls; a triangle wave of
// period 4b handles steps of any size. Values already inside are returned untouched.
double reflectIntoBounds(double e, double b) {
  if (e >= -b && e <= b) return e;
  if (!(b > 0.0)) return 0.0;
  double y = std::fmod(e + b, 4.0 * b);
  if (y < 0.0) y += 4.0 * b;
  if (y > 2.0 * b) y = 4.0 * b - y;
  return std::clamp(y - b, -b, b);  // the clamp only absorbs rounding of the fold
}

/// xoshiro256++ (Blackman and Vigna 2019, "Scrambled linear pseudorandom number generators"):
/// 256 bits of state, period 2^256 − 1, a handful of integer operations per 64-bit output. The
/// depth noise draws two to three words per pixel; this is several times cheaper per word than
/// std::mt19937_64. The state is filled from one seed by splitmix64 (never all zero).
class Xoshiro256pp {
 public:
  using result_type = std::uint64_t;
  explicit Xoshiro256pp(std::uint64_t seed) {
    for (int i = 0; i < 4; ++i) s_[i] = subSeed(seed, static_cast<std::uint64_t>(i));
    if ((s_[0] | s_[1] | s_[2] | s_[3]) == 0) s_[0] = 1;
  }
  std::uint64_t operator()() {
    const std::uint64_t out = rotl(s_[0] + s_[3], 23) + s_[0];
    const std::uint64_t t = s_[1] << 17;
    s_[2] ^= s_[0];
    s_[3] ^= s_[1];
    s_[1] ^= s_[2];
    s_[0] ^= s_[3];
    s_[2] ^= t;
    s_[3] = rotl(s_[3], 45);
    return out;
  }

 private:
  static std::uint64_t rotl(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
  std::uint64_t s_[4];
};

template <class G>
double fastStandardNormal(G& rng, const Ziggurat& z);

// The rare cases of the ziggurat (~1 % of draws), out of line so that the common path inlines.
template <class G>
[[gnu::noinline]] double zigguratSlowPath(G& rng, int i, double x, double sign) {
  const Ziggurat& z = ziggurat();
  if (i == 0) {
    // Tail x > r (Marsaglia 1964): x = r + a with a ~ Exp(r), accepted with exp(-a²/2).
    double a, b;
    do {
      a = -std::log(uniformOpen01(rng)) / kR;
      b = -std::log(uniformOpen01(rng));
    } while (b + b < a * a);
    return sign * (kR + a);
  }
  // Wedge between x_{i+1} and x_i: accept if a uniform height falls under the curve;
  // otherwise start over with a fresh draw.
  const double y = z.f[i] + uniformOpen01(rng) * (z.f[i + 1] - z.f[i]);
  if (y < std::exp(-0.5 * x * x)) return sign * x;
  return fastStandardNormal(rng, z);
}

template <class G>
double fastStandardNormal(G& rng, const Ziggurat& z) {
  // Independent bits for the layer (0..7), the sign (8) and the abscissa (11..63): reusing
  // the layer bits for the abscissa correlates them (Doornik 2005).
  const std::uint64_t bits = rng();
  const int i = static_cast<int>(bits & 0xFFu);
  const double sign = 1.0 - 2.0 * static_cast<double>((bits >> 8) & 1u);
  // Via int64: exact (53 bits) and a single instruction, unlike uint64 -> double.
  const double u = static_cast<double>(static_cast<std::int64_t>(bits >> 11)) * 0x1.0p-53;  // [0, 1)
  const double x = u * z.x[i];
  if (u < z.accept[i]) return sign * x;  // inside the rectangle below the curve
  return zigguratSlowPath(rng, i, x, sign);
}

}  // namespace

double standardNormal(std::mt19937_64& rng) { return fastStandardNormal(rng, ziggurat()); }

RoundedGaussianTable::RoundedGaussianTable(double sigma) {
  if (!(sigma > 0.0 && sigma <= 1e3)) {
    k_min = 0;
    cdf = {~std::uint32_t{0}};
    guide.fill(0);
    return;
  }
  // P(round(σZ) ≤ k) = Φ((k + ½)/σ) (the boundaries have probability 0, whatever way halves
  // round). Offsets whose tail lies below 2^-34 on each side are left out (|k| ≤ 7σ + 1).
  const int K = static_cast<int>(std::ceil(7.0 * sigma)) + 1;
  k_min = -K;
  cdf.clear();
  for (int k = -K; k <= K; ++k) {
    const double F = 0.5 * std::erfc(-((k + 0.5) / sigma) / std::sqrt(2.0));
    const double t = std::min(std::round(F * 0x1.0p32), 4294967295.0);
    cdf.push_back(k == K ? ~std::uint32_t{0} : static_cast<std::uint32_t>(t));
  }
  // guide[j]: the first entry whose threshold exceeds j · 2^24, where a search for a u in
  // [j · 2^24, (j + 1) · 2^24) starts.
  std::size_t e = 0;
  for (std::size_t j = 0; j < guide.size(); ++j) {
    const std::uint64_t lo = static_cast<std::uint64_t>(j) << 24;
    while (e + 1 < cdf.size() && cdf[e] <= lo) ++e;
    guide[j] = static_cast<std::uint16_t>(e);
  }
}

// ---------------------------------------------------------------------------------------------
void DepthNoiseConfig::validate() const {
  const char* p = "depth_noise";
  if (!(jitter_sigma_px >= 0.0 && jitter_sigma_px <= 10.0)) bad(p, "jitter_sigma_px", jitter_sigma_px, interval(0, 10, "px"));
  if (!(axial_coeff_per_m >= 0.0 && axial_coeff_per_m <= 1.0))
    bad(p, "axial_coeff_per_m", axial_coeff_per_m, interval(0, 1, "1/m"));
  if (!(d_max_m > 0.0 && d_max_m <= 1000.0)) bad(p, "d_max_m", d_max_m, "(0, 1000] m");
  if (!(threads >= 1 && threads <= 256)) bad(p, "threads", threads, "[1, 256]");
}

DepthNoise::DepthNoise(const DepthNoiseConfig& config, std::uint64_t seed)
    : config_(config), rng_(seed), jitter_((config.validate(), config.jitter_sigma_px)) {}

void DepthNoise::reseed(std::uint64_t seed) { rng_.seed(seed); }

double DepthNoise::sampleJitterPx() { return config_.jitter_sigma_px * standardNormal(rng_); }

DepthImage DepthNoise::apply(const DepthImage& ideal) {
  DepthImage noisy;
  apply(ideal, &noisy);
  return noisy;
}

void DepthNoise::apply(const DepthImage& ideal, DepthImage* noisy) {
  if (!noisy) throw InvalidArgument("DepthNoise::apply: the output image pointer is null");
  if (noisy == &ideal) throw InvalidArgument("DepthNoise::apply: the output image must not be the input image");
  last_out_of_range_ = 0;
  if (!config_.enabled || ideal.size() == 0) {
    *noisy = ideal;
    return;
  }
  const int W = ideal.width(), H = ideal.height();
  if (noisy->width() != W || noisy->height() != H) *noisy = DepthImage(W, H);

  const double sigma_px = config_.jitter_sigma_px, a = config_.axial_coeff_per_m, d_max = config_.d_max_m;
  const Ziggurat& zig = ziggurat();
  // The frame draws one seed from the model's generator; each of kNoiseBands row bands draws
  // from its own xoshiro256++ seeded from it (splitmix64 of the frame seed and the band), in a
  // fixed order within the band (one word for the pixel's du and dv, then the axial deviate
  // of a valid pixel). So a seed replays every frame exactly, whatever the thread count. A
  // zero σ draws no jitter word.
  const std::uint64_t frame_seed = rng_();
  std::array<std::size_t, kNoiseBands> band_out_of_range{};
  const RoundedGaussianTable& jitter = jitter_;
  auto band = [&](int b) {
    Xoshiro256pp g(subSeed(frame_seed, static_cast<std::uint64_t>(b)));
    for (int v = H * b / kNoiseBands; v < H * (b + 1) / kNoiseBands; ++v) {
      float* out = noisy->row(v);
      for (int u = 0; u < W; ++u) {
        int su = u, sv = v;
        if (sigma_px > 0.0) {
          // Handa et al. 2014 (thesis §3.4.2): (û, v̂) = E(u + N(0, σ), v + N(0, σ)), E = nearest
          // integer; clipped to the image like a sensor that cannot sample outside it. The two
          // rounded offsets are drawn from their exact distribution (RoundedGaussianTable),
          // one 32-bit half of one word each.
          const std::uint64_t w = g();
          const long du = jitter.sample(static_cast<std::uint32_t>(w));
          const long dv = jitter.sample(static_cast<std::uint32_t>(w >> 32));
          su = static_cast<int>(std::clamp<long>(u + du, 0, W - 1));
          sv = static_cast<int>(std::clamp<long>(v + dv, 0, H - 1));
        }
        const double z_m = ideal.at(su, sv);
        if (!(z_m > 0.0)) {  // no return (0), or a corrupt value, stays no return
          out[u] = 0.0f;
          continue;
        }
        if (!(z_m < d_max)) {  // nothing within range: no return, whatever the noise
          out[u] = 0.0f;
          continue;
        }
        // Keselman et al. 2017 via Schmid et al. (thesis §3.4.2): ẑ = z + N(0, 0.0024 z²), the
        // second parameter read as the standard deviation: 0.0024 z² fits the sensor's RMS error.
        const double zn = a > 0.0 ? z_m + a * z_m * z_m * fastStandardNormal(g, zig) : z_m;
        // Tested after the cast to float: a depth just below d_max may round up to it. A
        // surface the noise pushes to or past the range (or below zero) was seen: it is not
        // "no return" (which would clear free space to d_max behind it) but an invalid
        // reading, dropped by the integrator and counted here.
        const float zf = static_cast<float>(zn);
        if (zf > 0.0f && zf < d_max) {
          out[u] = zf;
        } else {
          out[u] = std::numeric_limits<float>::quiet_NaN();
          ++band_out_of_range[static_cast<std::size_t>(b)];
        }
      }
    }
  };
  const int threads = std::min(config_.threads, kNoiseBands);
  // Each band draws from its own stream: which thread runs a band does not change the image.
  runWorkers(threads, [&](int t) {
    for (int b = t; b < kNoiseBands; b += threads) band(b);
  });
  last_out_of_range_ = 0;
  for (const std::size_t n : band_out_of_range) last_out_of_range_ += n;
  total_out_of_range_ += last_out_of_range_;
}

// ---------------------------------------------------------------------------------------------
void OdometryNoiseConfig::validate() const {
  const char* p = "odometry_noise";
  if (!(bound_translation_m >= 0.0 && bound_translation_m <= 1.0))
    bad(p, "bound_translation_m", bound_translation_m, interval(0, 1, "m"));
  if (!(bound_rotation_rad >= 0.0 && bound_rotation_rad <= 0.5))
    bad(p, "bound_rotation_rad", bound_rotation_rad, interval(0, 0.5, "rad"));
  if (!(step_sigma_translation_m >= 0.0 && step_sigma_translation_m <= bound_translation_m))
    bad(p, "step_sigma_translation_m", step_sigma_translation_m, interval(0, bound_translation_m, "m (0 .. bound_translation_m)"));
  if (!(step_sigma_rotation_rad >= 0.0 && step_sigma_rotation_rad <= bound_rotation_rad))
    bad(p, "step_sigma_rotation_rad", step_sigma_rotation_rad,
        interval(0, bound_rotation_rad, "rad (0 .. bound_rotation_rad)"));
}

OdometryNoise::OdometryNoise(const OdometryNoiseConfig& config, std::uint64_t seed) : config_(config), rng_(seed) {
  config_.validate();
}

void OdometryNoise::reseed(std::uint64_t seed) {
  rng_.seed(seed);
  error_p_W_.setZero();
  error_rpy_.setZero();
}

Transform OdometryNoise::apply(const Transform& T_WB_true) {
  requireRigidTransform(T_WB_true, "OdometryNoise::apply T_WB_true");
  if (!config_.enabled) return T_WB_true;

  // Thesis §3.4.2: a random walk bounded so that it cannot drift away. At a bound the walk
  // reflects rather than clamps: clamping parks the error exactly on the bound for many steps
  // (a point mass of probability there, a flat error that looks like a stuck estimator),
  // while reflection keeps every step a Gaussian increment folded back inside and spreads the
  // long-run error uniformly over [-bound, bound].
  for (int k = 0; k < 3; ++k)
    error_p_W_[k] = reflectIntoBounds(error_p_W_[k] + config_.step_sigma_translation_m * standardNormal(rng_),
                                      config_.bound_translation_m);
  for (int k = 0; k < 3; ++k)
    error_rpy_[k] = reflectIntoBounds(error_rpy_[k] + config_.step_sigma_rotation_rad * standardNormal(rng_),
                                      config_.bound_rotation_rad);

  Transform T = T_WB_true;
  T.translation() += error_p_W_;
  // Roll, pitch, yaw errors about the body axes, as an attitude estimator's angle errors.
  const Mat3 R_err = (Eigen::AngleAxisd(error_rpy_[2], Vec3::UnitZ()) * Eigen::AngleAxisd(error_rpy_[1], Vec3::UnitY()) *
                      Eigen::AngleAxisd(error_rpy_[0], Vec3::UnitX()))
                         .toRotationMatrix();
  T.linear() = T_WB_true.linear() * R_err;
  return T;
}

}  // namespace voxplore::sim
