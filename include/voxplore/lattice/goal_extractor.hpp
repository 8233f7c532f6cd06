// Exploration goals from scored frontiers (thesis §2.5.3, Algorithm 2).
#pragma once

#include <cstdint>
#include <vector>

#include "voxplore/lattice/frontier_scorer.hpp"

namespace voxplore {

struct GoalExtractorConfig {
  double r_thresh_m = 2.5;       ///< kept candidates are at least this far apart (thesis: 2.5 m)
  std::size_t max_candidates = 350;
  std::size_t n_scores = 10;     ///< best-scored candidates taken as goals (thesis: 10)
  std::size_t n_uniform = 10;    ///< plus this many drawn uniformly from the rest (thesis: 10)

  /// Throws InvalidArgument naming the field, its value and the allowed range.
  void validate() const;
};

struct Goal {
  Vec3 p_W;
  float score = 0.0f;
  bool random = false;  ///< drawn uniformly (not among the best scored)
};

struct GoalSet {
  std::vector<ScoredFrontier> candidates;  ///< kept by Algorithm 2, best first
  std::vector<Goal> goals;                 ///< n_scores best, then n_uniform random ones
};

class GoalExtractor {
 public:
  explicit GoalExtractor(const GoalExtractorConfig& config = {});
  const GoalExtractorConfig& config() const { return config_; }

  /// Algorithm 2 on `frontiers` (any order: sorted here by decreasing score, ties by voxel
  /// index), then the goal selection. `seed` drives the uniform draw: the same seed gives the
  /// same goals on every platform.
  GoalSet extract(const std::vector<ScoredFrontier>& frontiers, std::uint64_t seed) const;

 private:
  GoalExtractorConfig config_;
};

}  // namespace voxplore
