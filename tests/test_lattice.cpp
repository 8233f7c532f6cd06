// Permutohedral lattice: geometry (thesis §2.5.2) and filter accuracy against an exact
// Gaussian kernel density.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>
#include <vector>

#include "voxplore/lattice/permutohedral_lattice.hpp"

using namespace voxplore;

namespace {

template <int D>
void checkGeometry(int n_points, std::uint32_t seed) {
  using L = PermutohedralLattice<D>;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> U(-20.0f, 20.0f);
  for (int n = 0; n < n_points; ++n) {
    float x[D];
    for (int i = 0; i < D; ++i) x[i] = U(rng);
    const auto e = L::elevate(x);
    float sum_e = 0.0f;
    for (float c : e) sum_e += c;
    ASSERT_NEAR(sum_e, 0.0f, 1e-3f);  // the elevated point lies in H_d
    const auto s = L::enclosingSimplex(e);
    float sum_b = 0.0f;
    for (int k = 0; k <= D; ++k) {
      ASSERT_GE(s.barycentric[k], -1e-5f);
      sum_b += s.barycentric[k];
    }
    ASSERT_NEAR(sum_b, 1.0f, 1e-5f);
    // Σ b_k v_k reproduces the elevated point.
    for (int i = 0; i <= D; ++i) {
      double acc = 0.0;
      for (int k = 0; k <= D; ++k) acc += s.barycentric[k] * s.vertices[k][i];
      ASSERT_NEAR(acc, e[i], 2e-3 * (1.0 + std::abs(e[i])));
    }
    for (int k = 0; k <= D; ++k) {
      int sum_v = 0;
      for (int i = 0; i <= D; ++i) {
        // Remainder-k vertex: every coordinate ≡ k (mod d+1) (Definition 2.5.7).
        ASSERT_EQ(((s.vertices[k][i] % (D + 1)) + (D + 1)) % (D + 1), k);
        sum_v += s.vertices[k][i];
      }
      ASSERT_EQ(sum_v, 0);
    }
    // Consecutive simplex vertices differ by minus one lattice direction vector.
    for (int k = 0; k < D; ++k) {
      bool found = false;
      for (int j = 0; j <= D && !found; ++j) {
        const auto dj = L::direction(j);
        bool same = true;
        for (int i = 0; i <= D; ++i) same &= s.vertices[k + 1][i] - s.vertices[k][i] == -dj[i];
        found = same;
      }
      ASSERT_TRUE(found) << "vertices " << k << " and " << k + 1 << " are not lattice neighbours";
    }
  }
}

// Input point whose elevation is the lattice point `v` (elevation is linear and injective).
template <int D>
std::array<float, D> preimage(const typename PermutohedralLattice<D>::Vertex& v) {
  Eigen::Matrix<double, D + 1, D> M;
  for (int i = 0; i < D; ++i) {
    float x[D] = {};
    x[i] = 1.0f;
    const auto e = PermutohedralLattice<D>::elevate(x);
    for (int r = 0; r <= D; ++r) M(r, i) = e[r];
  }
  Eigen::Matrix<double, D + 1, 1> b;
  for (int r = 0; r <= D; ++r) b(r) = v[r];
  const Eigen::Matrix<double, D, 1> x = M.colPivHouseholderQr().solve(b);
  std::array<float, D> out;
  for (int i = 0; i < D; ++i) out[i] = static_cast<float>(x(i));
  return out;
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
  const double n = static_cast<double>(a.size());
  const double mean = (n - 1) / 2;
  double num = 0, da = 0, db = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    num += (ra[i] - mean) * (rb[i] - mean);
    da += (ra[i] - mean) * (ra[i] - mean);
    db += (rb[i] - mean) * (rb[i] - mean);
  }
  return num / std::sqrt(da * db);
}

}  // namespace

TEST(PermutohedralLattice, GeometryD3) { checkGeometry<3>(20000, 1); }
TEST(PermutohedralLattice, GeometryD1D2D5D8) {
  checkGeometry<1>(2000, 2);
  checkGeometry<2>(2000, 3);
  checkGeometry<5>(2000, 4);
  checkGeometry<8>(2000, 5);
}

TEST(PermutohedralLattice, BlurIsTheBinomialKernelOnALine) {
  // d = 1: the two lattice directions are opposite, so the blur is [1 2 1]/4 twice along the
  // line: [1 4 6 4 1]/16 around a unit splat on a vertex.
  using L = PermutohedralLattice<1>;
  L lattice;
  const float origin[1] = {0.0f};
  lattice.splatQuery(origin, 1.0f);
  const auto step = preimage<1>(L::direction(0));
  for (int k = -3; k <= 3; ++k) {
    const float x[1] = {static_cast<float>(k) * step[0]};
    lattice.addQuery(x);
  }
  lattice.blur();
  const float expected[7] = {0.0f, 1.0f / 16, 4.0f / 16, 6.0f / 16, 4.0f / 16, 1.0f / 16, 0.0f};
  for (int k = 0; k < 7; ++k) EXPECT_NEAR(lattice.sliceQuery(1 + k), expected[k], 1e-6f) << "offset " << k - 3;
}

TEST(PermutohedralLattice, BlurReachesEveryNeighbourOfAVertex) {
  // d = 3: a unit splat on a vertex keeps (1/2)^(d+1), plus at most (1/4)^(d+1) that comes
  // back around the cycle d0 + d1 + d2 + d3 = 0 when its vertices exist, and gives every one
  // of its 2(d+1) neighbours at least 2^-(d+2).
  using L = PermutohedralLattice<3>;
  L lattice;
  const float origin[3] = {0, 0, 0};
  lattice.splatQuery(origin, 1.0f);
  for (int j = 0; j <= 3; ++j)
    for (int sgn = -1; sgn <= 1; sgn += 2) {
      L::Vertex v = L::direction(j);
      for (int& c : v) c *= sgn;
      lattice.addQuery(preimage<3>(v).data());
    }
  lattice.blur();
  const float centre = lattice.sliceQuery(0);
  EXPECT_GE(centre, 1.0f / 16.0f - 1e-6f);
  EXPECT_LE(centre, 1.0f / 16.0f + 1.0f / 256.0f + 1e-6f);
  for (std::size_t q = 1; q < 9; ++q) EXPECT_GE(lattice.sliceQuery(q), 1.0f / 32.0f - 1e-5f) << q;
  EXPECT_NEAR(lattice.slice(origin), centre, 1e-6f);
  const float far[3] = {50, 50, 50};
  EXPECT_EQ(lattice.slice(far), 0.0f);
}

TEST(PermutohedralLattice, FilterIsProportionalToAGaussianKernelDensity) {
  // Clustered random points; the exact density with σ = 1 (the lattice's unit) is compared
  // with splat → blur → slice at the same points.
  std::mt19937 rng(42);
  std::uniform_real_distribution<float> U(0.0f, 12.0f);
  std::normal_distribution<float> N(0.0f, 1.0f);
  std::vector<std::array<float, 3>> pts;
  for (int c = 0; c < 12; ++c) {
    const std::array<float, 3> centre = {U(rng), U(rng), U(rng) * 0.4f};
    const float spread = 0.3f + 0.15f * static_cast<float>(c % 5);
    const int n = 40 + 30 * (c % 4);
    for (int k = 0; k < n; ++k) pts.push_back({centre[0] + spread * N(rng), centre[1] + spread * N(rng), centre[2] + spread * N(rng)});
  }
  for (int k = 0; k < 300; ++k) pts.push_back({U(rng), U(rng), U(rng) * 0.4f});
  PermutohedralLattice<3> lattice;
  for (const auto& p : pts) lattice.splatQuery(p.data(), 1.0f);
  lattice.blur();
  std::vector<double> kde(pts.size()), lat(pts.size());
  for (std::size_t i = 0; i < pts.size(); ++i) {
    double s = 0.0;
    for (const auto& q : pts) {
      const double dx = pts[i][0] - q[0], dy = pts[i][1] - q[1], dz = pts[i][2] - q[2];
      s += std::exp(-0.5 * (dx * dx + dy * dy + dz * dz));
    }
    kde[i] = s;
    lat[i] = lattice.sliceQuery(i);
  }
  const double rho = spearman(kde, lat);
  double num = 0, den = 0;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    num += kde[i] * lat[i];
    den += lat[i] * lat[i];
  }
  const double alpha = num / den;
  double err = 0, norm = 0;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    err += (kde[i] - alpha * lat[i]) * (kde[i] - alpha * lat[i]);
    norm += kde[i] * kde[i];
  }
  const double rel = std::sqrt(err / norm);
  std::printf("lattice vs exact Gaussian KDE (sigma 1, %zu points): spearman %.4f, normalised error %.4f, scale %.3f\n",
              pts.size(), rho, rel, alpha);
  EXPECT_GE(rho, 0.95);
  EXPECT_LT(rel, 0.25);
}

TEST(PermutohedralLattice, FarPointsAreRefused) {
  PermutohedralLattice<3> lattice;
  const float far[3] = {1e5f, 0.0f, 0.0f};
  EXPECT_THROW(lattice.splat(far, 1.0f), std::exception);
  EXPECT_EQ(lattice.numVertices(), 0u);
}
