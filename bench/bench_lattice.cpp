// Permutohedral lattice and frontier scoring speed and accuracy.
//
//   bench_lattice
//
// Prints, one per line: mpts_per_s (3-D splat + blur + slice of 300 k random points, one
// thread), score_ms_median (FrontierScorer on a half-explored 20 × 20 × 2.5 m maze at 0.1 m),
// kde_spearman (lattice filter vs exact Gaussian kernel density), then informative lines.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <random>
#include <vector>

#include "sim/world/box_scenes.hpp"
#include "voxplore/core/depth_integrator.hpp"
#include "voxplore/lattice/frontier_scorer.hpp"
#include "voxplore/lattice/permutohedral_lattice.hpp"

using namespace voxplore;
using Clock = std::chrono::steady_clock;

namespace {
double msSince(Clock::time_point t0) { return std::chrono::duration<double, std::milli>(Clock::now() - t0).count(); }
double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}
double spearman(const std::vector<double>& a, const std::vector<double>& b) {
  auto ranks = [](const std::vector<double>& v) {
    std::vector<std::size_t> idx(v.size());
    std::iota(idx.begin(), idx.end(), 0);
    std::sort(idx.begin(), idx.end(), [&](std::size_t i, std::size_t j) { return v[i] < v[j]; });
    std::vector<double> r(v.size());
    for (std::size_t k = 0; k < idx.size(); ++k) r[idx[k]] = static_cast<double>(k);
    return r;
  };
  const auto ra = ranks(a), rb = ranks(b);
  const double mean = (static_cast<double>(a.size()) - 1) / 2;
  double num = 0, da = 0, db = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    num += (ra[i] - mean) * (rb[i] - mean);
    da += (ra[i] - mean) * (ra[i] - mean);
    db += (rb[i] - mean) * (rb[i] - mean);
  }
  return num / std::sqrt(da * db);
}
double normalisedError(const std::vector<double>& ref, const std::vector<double>& x) {
  double num = 0, den = 0;
  for (std::size_t i = 0; i < ref.size(); ++i) {
    num += ref[i] * x[i];
    den += x[i] * x[i];
  }
  const double alpha = num / den;
  double err = 0, norm = 0;
  for (std::size_t i = 0; i < ref.size(); ++i) {
    err += (ref[i] - alpha * x[i]) * (ref[i] - alpha * x[i]);
    norm += ref[i] * ref[i];
  }
  return std::sqrt(err / norm);
}
}  // namespace

int main() {
  // 1. Raw filter speed: 300 k uniform points in a 20 × 20 × 2.5 m volume, σ = 1 m.
  std::mt19937 rng(1);
  std::uniform_real_distribution<float> X(0.0f, 20.0f), Z(0.0f, 2.5f);
  std::vector<std::array<float, 3>> pts(300000);
  for (auto& p : pts) p = {X(rng), X(rng), Z(rng)};
  std::vector<double> ms;
  PermutohedralLattice<3> lattice(1 << 14);
  double checksum = 0.0;
  for (int rep = 0; rep < 7; ++rep) {
    lattice.clear();
    const auto t0 = Clock::now();
    for (const auto& p : pts) lattice.splatQuery(p.data(), 1.0f);
    lattice.blur();
    double s = 0.0;
    for (std::size_t q = 0; q < pts.size(); ++q) s += lattice.sliceQuery(q);
    ms.push_back(msSince(t0));
    checksum = s;
  }
  const double mpts = pts.size() / (median(ms) * 1e3);

  // 2. Scoring on a half-explored maze.
  const sim::BoxWorld maze = sim::mazeWorld(1);
  const PinholeCamera camera(CameraConfig::flybo());
  MapConfig cfg;
  cfg.box_min_W = Vec3(-10.1, -10.1, 0.0);
  cfg.box_max_W = Vec3(10.1, 10.1, 2.5);
  cfg.resolution_m = 0.1;
  OccupancyMap map(cfg);
  DepthIntegrator integrator(camera);
  for (const Transform& T : sim::mazeTour(1, 0.25)) integrator.integrate(maze.render(camera, T), T, map);
  FrontierScorer scorer;
  std::vector<double> score_ms;
  ScoringStats st;
  std::vector<ScoredFrontier> scores;
  for (int rep = 0; rep < 15; ++rep) {
    const auto t0 = Clock::now();
    scores = scorer.score(map, &st);
    score_ms.push_back(msSince(t0));
  }
  // Sampling versus splatting every unknown voxel out to 10 λ.
  FrontierScorerConfig exact_cfg;
  exact_cfg.sample_cell_m = 0.0;
  exact_cfg.reach_lambdas = 10.0;
  FrontierScorer exact(exact_cfg);
  ScoringStats st_exact;
  const auto t_exact = Clock::now();
  const auto scores_exact = exact.score(map, &st_exact);
  const double exact_ms = msSince(t_exact);
  std::vector<double> se, ss;
  for (std::size_t i = 0; i < scores.size(); ++i) {
    se.push_back(scores_exact[i].score);
    ss.push_back(scores[i].score);
  }

  // 3. Filter accuracy: clustered points, lattice vs exact Gaussian KDE (σ = 1).
  std::vector<std::array<float, 3>> kp;
  std::normal_distribution<float> N(0.0f, 1.0f);
  std::uniform_real_distribution<float> U(0.0f, 15.0f);
  for (int c = 0; c < 20; ++c) {
    const std::array<float, 3> centre = {U(rng), U(rng), U(rng) * 0.3f};
    const float spread = 0.3f + 0.1f * static_cast<float>(c % 6);
    for (int k = 0; k < 40 + 25 * (c % 5); ++k)
      kp.push_back({centre[0] + spread * N(rng), centre[1] + spread * N(rng), centre[2] + spread * N(rng)});
  }
  for (int k = 0; k < 1000; ++k) kp.push_back({U(rng), U(rng), U(rng) * 0.3f});
  PermutohedralLattice<3> kl;
  for (const auto& p : kp) kl.splatQuery(p.data(), 1.0f);
  kl.blur();
  std::vector<double> kde(kp.size()), lat(kp.size());
  for (std::size_t i = 0; i < kp.size(); ++i) {
    double s = 0.0;
    for (const auto& q : kp) {
      const double dx = kp[i][0] - q[0], dy = kp[i][1] - q[1], dz = kp[i][2] - q[2];
      s += std::exp(-0.5 * (dx * dx + dy * dy + dz * dz));
    }
    kde[i] = s;
    lat[i] = kl.sliceQuery(i);
  }

  std::printf("mpts_per_s: %.1f\n", mpts);
  std::printf("score_ms_median: %.2f\n", median(score_ms));
  std::printf("kde_spearman: %.4f\n", spearman(kde, lat));
  std::printf("filter: %zu points in %.2f ms (median of 7), %zu lattice vertices, checksum %.1f\n", pts.size(),
              median(ms), lattice.numVertices(), checksum);
  std::printf("kde: %zu clustered points, normalised error %.4f after the best scale\n", kp.size(),
              normalisedError(kde, lat));
  std::printf("maze map: %d x %d x %d voxels, explored %.1f m3, %zu frontiers; scoring: %zu samples for %zu unknown "
              "voxels, %zu lattice vertices\n",
              map.dims().x(), map.dims().y(), map.dims().z(), map.exploredVolume_m3(), st.frontiers, st.samples,
              st.unknown_voxels, st.lattice_vertices);
  std::printf("sampling vs exact (every unknown voxel to 10 lambda, %zu samples, %.1f ms): spearman %.4f, normalised "
              "error %.4f\n",
              st_exact.samples, exact_ms, spearman(se, ss), normalisedError(se, ss));
  return 0;
}
