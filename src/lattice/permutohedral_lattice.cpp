#include "voxplore/lattice/permutohedral_lattice.hpp"

#include <cmath>
#include <string>

#include "voxplore/core/error.hpp"

namespace voxplore {
namespace {
constexpr int kCoordLimit = 32767;  // keys pack coordinates as 16-bit fields
}

namespace {
// Per-axis scale of the elevation: (d+1)·sqrt(2/3) / sqrt(i (i+1)), i = 1 … d.
template <int D>
struct ElevationScale {
  std::array<float, D + 1> s{};
  ElevationScale() {
    for (int i = 1; i <= D; ++i)
      s[i] = static_cast<float>((D + 1) * std::sqrt(2.0 / 3.0) / std::sqrt(static_cast<double>(i) * (i + 1)));
  }
};
}  // namespace

template <int D>
std::array<float, D + 1> PermutohedralLattice<D>::elevate(const float* x) {
  // Thesis eq. 2.2 (Adams et al. 2010): E x, with the per-axis scale (d+1)·sqrt(2/3) /
  // sqrt((i+1)(i+2)) that makes the lattice spacing match a unit standard deviation.
  static const ElevationScale<D> kScale;
  std::array<float, D + 1> e{};
  float sum = 0.0f;
  for (int i = D; i >= 1; --i) {
    const float c = x[i - 1] * kScale.s[i];
    e[i] = sum - static_cast<float>(i) * c;
    sum += c;
  }
  e[0] = sum;
  return e;
}

template <int D>
typename PermutohedralLattice<D>::Simplex PermutohedralLattice<D>::enclosingSimplex(
    const std::array<float, D + 1>& e) {
  constexpr int kD1 = D + 1;
  // Nearest remainder-0 point: every coordinate rounded to a multiple of d+1 …
  // (Rounding by truncation with a correction: std::floor is a library call without SSE4.1.)
  std::array<int, D + 1> rem0;
  int sum = 0;
  constexpr float kInvD1 = 1.0f / kD1;
  for (int i = 0; i <= D; ++i) {
    const float v = e[i] * kInvD1 + 0.5f;
    int q = static_cast<int>(v);
    q -= (v < static_cast<float>(q));
    rem0[i] = q * kD1;
    sum += rem0[i];
  }
  sum /= kD1;
  // … ranked by the differences (decreasing order gives the permutation ρ of Theorem 2.5.1) …
  // (Branch-free: for random points these comparisons are coin flips.)
  std::array<float, D + 1> diff;
  for (int i = 0; i <= D; ++i) diff[i] = e[i] - static_cast<float>(rem0[i]);
  std::array<int, D + 1> rank{};
  for (int i = 0; i <= D; ++i)
    for (int j = i + 1; j <= D; ++j) {
      const int lt = diff[i] < diff[j];
      rank[i] += lt;
      rank[j] += 1 - lt;
    }
  // … and brought back onto H_d (coordinates summing to 0) by moving the extreme ones.
  for (int i = 0; i <= D; ++i) {
    const int hi = (sum > 0) & (rank[i] >= kD1 - sum);  // ranked too high: move down by d+1
    const int lo = (sum < 0) & (rank[i] < -sum);        // ranked too low: move up by d+1
    rem0[i] += (lo - hi) * kD1;
    rank[i] += sum + (lo - hi) * kD1;
  }
  // Barycentric weights (eq. 2.1) from the sorted differences y = x − l0.
  std::array<float, D + 2> b{};
  for (int i = 0; i <= D; ++i) {
    const float delta = (e[i] - static_cast<float>(rem0[i])) * kInvD1;
    b[D - rank[i]] += delta;
    b[D + 1 - rank[i]] -= delta;
  }
  b[0] += 1.0f + b[D + 1];
  Simplex s;
  for (int k = 0; k <= D; ++k) {
    s.barycentric[k] = b[k];
    // Vertex of remainder k: l0 + ρ⁻¹(s_k), s_k the canonical simplex's k-th vertex.
    for (int i = 0; i <= D; ++i) s.vertices[k][i] = rem0[i] + k - (rank[i] > D - k ? kD1 : 0);
  }
  return s;
}

template <int D>
typename PermutohedralLattice<D>::Vertex PermutohedralLattice<D>::direction(int j) {
  Vertex v;
  for (int i = 0; i <= D; ++i) v[i] = (i == j) ? D : -1;
  return v;
}

template <int D>
PermutohedralLattice<D>::PermutohedralLattice(std::size_t expected_vertices) {
  std::size_t n = 64;
  while (n < 2 * expected_vertices) n *= 2;
  slot_keys_.resize(n);
  slot_vertex_.assign(n, 0);
}

template <int D>
void PermutohedralLattice<D>::clear() {
  std::fill(slot_vertex_.begin(), slot_vertex_.end(), 0u);
  vertex_keys_.clear();
  values_.clear();
  query_vertices_.clear();
  query_weights_.clear();
}

template <int D>
typename PermutohedralLattice<D>::Key PermutohedralLattice<D>::keyOf(const Vertex& v) {
  // The last coordinate is minus the sum of the others: d coordinates identify a vertex.
  Key k{};
  for (int i = 0; i < D; ++i) {
    if (v[i] > kCoordLimit || v[i] < -kCoordLimit)
      throw InvalidArgument("permutohedral lattice: a point lies too far from the origin for the lattice scale "
                            "(coordinate " + std::to_string(v[i]) + "); scale positions down or move the origin");
    const std::uint64_t field = static_cast<std::uint16_t>(v[i] + 32768);
    k[(16 * i) / 64] |= field << ((16 * i) % 64);
  }
  return k;
}

namespace {
template <std::size_t N>
inline bool sameKey(const std::array<std::uint64_t, N>& a, const std::array<std::uint64_t, N>& b) {
  bool same = true;
  for (std::size_t i = 0; i < N; ++i) same &= a[i] == b[i];  // (std::array == calls memcmp)
  return same;
}

template <std::size_t N>
inline std::size_t hashKey(const std::array<std::uint64_t, N>& k) {
  std::uint64_t h = 0x9E3779B97F4A7C15ull;
  for (std::uint64_t w : k) h = (h ^ w) * 0xBF58476D1CE4E5B9ull;
  return static_cast<std::size_t>(h ^ (h >> 31));
}
}  // namespace

template <int D>
std::uint32_t PermutohedralLattice<D>::findOrInsert(const Key& key) {
  if (2 * (values_.size() + 1) > slot_vertex_.size()) grow();
  const std::size_t mask = slot_vertex_.size() - 1;
  for (std::size_t s = hashKey(key) & mask;; s = (s + 1) & mask) {
    const std::uint32_t v = slot_vertex_[s];
    if (v == 0) {
      slot_keys_[s] = key;
      vertex_keys_.push_back(key);
      values_.push_back(0.0f);
      slot_vertex_[s] = static_cast<std::uint32_t>(values_.size());
      return static_cast<std::uint32_t>(values_.size() - 1);
    }
    if (sameKey(slot_keys_[s], key)) return v - 1;
  }
}

template <int D>
std::int64_t PermutohedralLattice<D>::find(const Key& key) const {
  const std::size_t mask = slot_vertex_.size() - 1;
  for (std::size_t s = hashKey(key) & mask;; s = (s + 1) & mask) {
    const std::uint32_t v = slot_vertex_[s];
    if (v == 0) return -1;
    if (sameKey(slot_keys_[s], key)) return static_cast<std::int64_t>(v) - 1;
  }
}

template <int D>
void PermutohedralLattice<D>::grow() {
  const std::size_t n = slot_vertex_.size() * 2;
  slot_keys_.assign(n, Key{});
  slot_vertex_.assign(n, 0);
  const std::size_t mask = n - 1;
  for (std::size_t v = 0; v < vertex_keys_.size(); ++v) {
    std::size_t s = hashKey(vertex_keys_[v]) & mask;
    while (slot_vertex_[s] != 0) s = (s + 1) & mask;
    slot_keys_[s] = vertex_keys_[v];
    slot_vertex_[s] = static_cast<std::uint32_t>(v + 1);
  }
}

template <int D>
void PermutohedralLattice<D>::locate(const float* position, std::array<std::uint32_t, D + 1>& idx,
                                     std::array<float, D + 1>& w) {
  const Simplex s = enclosingSimplex(elevate(position));
  for (int k = 0; k <= D; ++k) {
    idx[k] = findOrInsert(keyOf(s.vertices[k]));
    w[k] = s.barycentric[k];
  }
}

template <int D>
void PermutohedralLattice<D>::splat(const float* position, float weight) {
  std::array<std::uint32_t, D + 1> idx;
  std::array<float, D + 1> w;
  locate(position, idx, w);
  for (int k = 0; k <= D; ++k) values_[idx[k]] += weight * w[k];
}

template <int D>
std::size_t PermutohedralLattice<D>::splatQuery(const float* position, float weight) {
  std::array<std::uint32_t, D + 1> idx;
  std::array<float, D + 1> w;
  locate(position, idx, w);
  for (int k = 0; k <= D; ++k) {
    values_[idx[k]] += weight * w[k];
    query_vertices_.push_back(idx[k]);
    query_weights_.push_back(w[k]);
  }
  return numQueries() - 1;
}

template <int D>
std::size_t PermutohedralLattice<D>::addQuery(const float* position) {
  std::array<std::uint32_t, D + 1> idx;
  std::array<float, D + 1> w;
  locate(position, idx, w);
  for (int k = 0; k <= D; ++k) {
    query_vertices_.push_back(idx[k]);
    query_weights_.push_back(w[k]);
  }
  return numQueries() - 1;
}

template <int D>
void PermutohedralLattice<D>::blur() {
  const std::size_t n = values_.size();
  // Neighbours of every vertex along direction j differ by ±direction(j) (§2.5.2); the
  // lattice does not change during the blur, so they are found once per direction.
  std::vector<std::int32_t> nb(2 * n);
  scratch_.resize(n);
  for (int j = 0; j <= D; ++j) {
    for (std::size_t v = 0; v < n; ++v) {
      // Unpack the d stored coordinates.
      Vertex c;
      int last = 0;
      for (int i = 0; i < D; ++i) {
        c[i] = static_cast<int>((vertex_keys_[v][(16 * i) / 64] >> ((16 * i) % 64)) & 0xFFFFu) - 32768;
        last -= c[i];
      }
      c[D] = last;
      Vertex plus = c, minus = c;
      for (int i = 0; i <= D; ++i) {
        const int step = (i == j) ? D : -1;
        plus[i] += step;
        minus[i] -= step;
      }
      // Keys only hold d coordinates; coordinates stay in range for vertices near the data.
      const auto safeFind = [&](const Vertex& x) -> std::int32_t {
        for (int i = 0; i < D; ++i)
          if (x[i] > kCoordLimit || x[i] < -kCoordLimit) return -1;
        return static_cast<std::int32_t>(find(keyOf(x)));
      };
      nb[2 * v] = safeFind(minus);
      nb[2 * v + 1] = safeFind(plus);
    }
    const float* in = values_.data();
    float* out = scratch_.data();
    for (std::size_t v = 0; v < n; ++v) {
      const float lo = nb[2 * v] >= 0 ? in[nb[2 * v]] : 0.0f;
      const float hi = nb[2 * v + 1] >= 0 ? in[nb[2 * v + 1]] : 0.0f;
      out[v] = 0.5f * in[v] + 0.25f * (lo + hi);
    }
    values_.swap(scratch_);
  }
}

template <int D>
float PermutohedralLattice<D>::sliceQuery(std::size_t q) const {
  float s = 0.0f;
  for (int k = 0; k <= D; ++k) s += query_weights_[q * (D + 1) + k] * values_[query_vertices_[q * (D + 1) + k]];
  return s;
}

template <int D>
float PermutohedralLattice<D>::slice(const float* position) const {
  const Simplex s = enclosingSimplex(elevate(position));
  float out = 0.0f;
  for (int k = 0; k <= D; ++k) {
    bool in_range = true;
    for (int i = 0; i < D; ++i) in_range &= s.vertices[k][i] <= kCoordLimit && s.vertices[k][i] >= -kCoordLimit;
    if (!in_range) continue;
    const std::int64_t v = find(keyOf(s.vertices[k]));
    if (v >= 0) out += s.barycentric[k] * values_[static_cast<std::size_t>(v)];
  }
  return out;
}

template class PermutohedralLattice<1>;
template class PermutohedralLattice<2>;
template class PermutohedralLattice<3>;
template class PermutohedralLattice<4>;
template class PermutohedralLattice<5>;
template class PermutohedralLattice<6>;
template class PermutohedralLattice<7>;
template class PermutohedralLattice<8>;

}  // namespace voxplore
