// Scores every frontier voxel by the density of unknown space around it (thesis §2.5.2):
// unknown space is splatted on the permutohedral lattice A3*, blurred, and sliced at the
// frontier voxels. A score is a smoothed count of unknown voxels near the frontier; the
// influence reaches about 3λ.
#pragma once

#include <cstddef>
#include <memory>
#include <vector>

#include "voxplore/core/occupancy_map.hpp"

namespace voxplore {

struct FrontierScorerConfig {
  /// Λ = diag(λx, λy, λz), metres: positions are scaled by Λ⁻¹ before splatting, so the
  /// filter is a Gaussian of standard deviation λ per axis (thesis: Λ = I₃, 1 m).
  Vec3 lambda_m = Vec3::Ones();
  /// What is splatted: unknown space (the thesis) or the frontier voxels themselves (what the
  /// original code effectively scored: frontier density), for comparison.
  enum class Source { kUnknown, kFrontiers } source = Source::kUnknown;
  /// Unknown space farther than this many λ from every frontier is not sampled (its weight
  /// at a frontier is below e^(-reach²/2)).
  double reach_lambdas = 3.0;
  /// Edge of the cells unknown space is sampled by, metres (rounded to 1, 2, 4 or 8 voxels).
  /// Each cell contributes one sample at the centroid of its unknown voxels, weighted by
  /// their count. 0 = one sample per unknown voxel (exact, slow on large grids).
  double sample_cell_m = 0.4;

  /// Throws InvalidArgument naming the field, its value and the allowed range.
  void validate() const;
};

struct ScoredFrontier {
  Vec3 p_W;                ///< centre of the frontier voxel
  std::size_t voxel = 0;   ///< its linear index in the map
  float score = 0.0f;      ///< smoothed unknown-voxel count (arbitrary positive scale)
};

/// What one score() call did.
struct ScoringStats {
  std::size_t frontiers = 0;
  std::size_t samples = 0;          ///< points splatted
  std::size_t unknown_voxels = 0;   ///< unknown voxels they stand for
  std::size_t lattice_vertices = 0;
};

class FrontierScorer {
 public:
  explicit FrontierScorer(const FrontierScorerConfig& config = {});
  ~FrontierScorer();
  FrontierScorer(FrontierScorer&&) noexcept;
  FrontierScorer& operator=(FrontierScorer&&) noexcept;

  const FrontierScorerConfig& config() const { return config_; }

  /// Scores every frontier of `map`, in the order of OccupancyMap::frontierIndices().
  /// Positions are taken relative to the map origin, so translating a whole map (box and
  /// content) leaves the scores unchanged.
  std::vector<ScoredFrontier> score(const OccupancyMap& map, ScoringStats* stats = nullptr);

 private:
  struct Impl;
  FrontierScorerConfig config_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace voxplore
