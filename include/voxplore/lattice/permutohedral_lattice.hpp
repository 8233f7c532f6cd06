// Permutohedral lattice A_d* with splat / blur / slice (Adams, Baek & Davis 2010; thesis
// §2.5.2, eq. 2.1–2.2). Points of R^d are elevated into the hyperplane H_d ⊂ R^(d+1), each
// falls in one simplex of the lattice, and its value is spread to the simplex's d+1 vertices
// with barycentric weights. Blurring the vertex values with [1/4, 1/2, 1/4] along the d+1
// lattice directions and reading them back (slice) approximates a Gaussian filter whose
// standard deviation is 1 in the input units: callers scale positions by 1/σ first.
//
// Instantiated for d = 1 … 8 (src/lattice/permutohedral_lattice.cpp).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace voxplore {

template <int D>
class PermutohedralLattice {
  static_assert(D >= 1 && D <= 8, "PermutohedralLattice is instantiated for d = 1 .. 8");

 public:
  /// Lattice coordinates of a vertex: its d+1 coordinates in H_d (they sum to 0), scaled so
  /// that they are integers (thesis Definition 2.5.6).
  using Vertex = std::array<int, D + 1>;

  /// Enclosing simplex of an elevated point: vertex k has remainder k (Definition 2.5.7);
  /// barycentric[k] is its weight (eq. 2.1), all ≥ 0, summing to 1.
  struct Simplex {
    std::array<Vertex, D + 1> vertices;
    std::array<float, D + 1> barycentric;
  };

  /// Elevates a point of R^d (already scaled by 1/σ) into H_d (eq. 2.2, with the scale
  /// (d+1)·sqrt(2/3) that makes the blur a unit-σ Gaussian).
  static std::array<float, D + 1> elevate(const float* position);

  /// Enclosing simplex of an elevated point (rounding to the nearest remainder-0 vertex, then
  /// ranking the differences: thesis Theorem 2.5.1).
  static Simplex enclosingSimplex(const std::array<float, D + 1>& elevated);

  /// The lattice vector of direction j (0 … d): d at position j, −1 elsewhere (§2.5.2).
  static Vertex direction(int j);

  /// `expected_vertices` sizes the vertex table up front (it grows when needed).
  explicit PermutohedralLattice(std::size_t expected_vertices = 1024);

  /// Removes every vertex, query and value; keeps the allocated memory.
  void clear();

  /// Adds `weight` at `position` (R^d, scaled by 1/σ), spread over its simplex.
  void splat(const float* position, float weight);

  /// splat() and addQuery() at once (one simplex computation): the filter's own points.
  std::size_t splatQuery(const float* position, float weight);

  /// Registers a point where the filtered value will be read; its simplex's vertices are
  /// created (value 0) so that the blur carries value into them. Returns the query's index.
  std::size_t addQuery(const float* position);

  /// Blurs the vertex values with [1/4, 1/2, 1/4] along each of the d+1 lattice directions;
  /// a neighbour that is not in the lattice holds 0.
  void blur();

  /// Filtered value at query `q` (Σ_k b_k · value(vertex_k)).
  float sliceQuery(std::size_t q) const;

  /// Filtered value at any point; vertices missing from the lattice count as 0.
  float slice(const float* position) const;

  std::size_t numVertices() const { return values_.size(); }
  std::size_t numQueries() const { return query_weights_.size() / (D + 1); }

 private:
  static constexpr int kKeyWords = (16 * D + 63) / 64;  // d coordinates, 16 bits each
  using Key = std::array<std::uint64_t, kKeyWords>;

  static Key keyOf(const Vertex& v);
  void locate(const float* position, std::array<std::uint32_t, D + 1>& idx, std::array<float, D + 1>& w);
  std::uint32_t findOrInsert(const Key& key);
  std::int64_t find(const Key& key) const;
  void grow();

  std::vector<Key> slot_keys_;              // open addressing, linear probing
  std::vector<std::uint32_t> slot_vertex_;  // vertex index + 1, 0 = empty slot
  std::vector<Key> vertex_keys_;
  std::vector<float> values_;
  std::vector<std::uint32_t> query_vertices_;  // (d+1) per query
  std::vector<float> query_weights_;
  std::vector<float> scratch_;
};

}  // namespace voxplore
