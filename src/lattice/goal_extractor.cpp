#include "voxplore/lattice/goal_extractor.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>
#include <sstream>
#include <unordered_map>

#include "voxplore/core/error.hpp"
#include "voxplore/core/random.hpp"

namespace voxplore {
namespace {
template <typename T>
[[noreturn]] void bad(const char* field, const T& value, const char* allowed) {
  std::ostringstream os;
  os << "goal_extractor." << field << " = " << value << " is out of range; allowed: " << allowed;
  throw InvalidArgument(os.str());
}
}  // namespace

void GoalExtractorConfig::validate() const {
  if (!(r_thresh_m >= 0.0 && r_thresh_m <= 1000.0)) bad("r_thresh_m", r_thresh_m, "[0, 1000] m");
  if (max_candidates < 1 || max_candidates > 1000000) bad("max_candidates", max_candidates, "1 .. 1000000");
  if (n_scores > max_candidates) bad("n_scores", n_scores, "at most max_candidates");
  if (n_uniform > max_candidates) bad("n_uniform", n_uniform, "at most max_candidates");
}

GoalExtractor::GoalExtractor(const GoalExtractorConfig& config) : config_(config) { config_.validate(); }

GoalSet GoalExtractor::extract(const std::vector<ScoredFrontier>& frontiers, std::uint64_t seed) const {
  GoalSet out;
  std::vector<std::size_t> order(frontiers.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    if (frontiers[a].score != frontiers[b].score) return frontiers[a].score > frontiers[b].score;
    return frontiers[a].voxel < frontiers[b].voxel;
  });
  // Algorithm 2: keep a frontier only if no kept one lies closer than r_thresh. Kept ones are
  // hashed on a grid of r_thresh cells, so only the 27 surrounding cells are searched.
  const double cell = std::max(config_.r_thresh_m, 1e-6);
  const double r2 = config_.r_thresh_m * config_.r_thresh_m;
  std::unordered_map<std::uint64_t, std::vector<std::size_t>> grid;
  auto cellKey = [](std::int64_t x, std::int64_t y, std::int64_t z) {
    return (static_cast<std::uint64_t>(x + (1 << 20)) << 42) | (static_cast<std::uint64_t>(y + (1 << 20)) << 21) |
           static_cast<std::uint64_t>(z + (1 << 20));
  };
  for (const std::size_t i : order) {
    if (out.candidates.size() >= config_.max_candidates) break;
    const Vec3& p = frontiers[i].p_W;
    const std::int64_t cx = static_cast<std::int64_t>(std::floor(p.x() / cell)),
                       cy = static_cast<std::int64_t>(std::floor(p.y() / cell)),
                       cz = static_cast<std::int64_t>(std::floor(p.z() / cell));
    bool discarded = false;
    for (std::int64_t dz = -1; dz <= 1 && !discarded; ++dz)
      for (std::int64_t dy = -1; dy <= 1 && !discarded; ++dy)
        for (std::int64_t dx = -1; dx <= 1 && !discarded; ++dx) {
          const auto it = grid.find(cellKey(cx + dx, cy + dy, cz + dz));
          if (it == grid.end()) continue;
          for (const std::size_t k : it->second)
            if ((out.candidates[k].p_W - p).squaredNorm() < r2) {
              discarded = true;
              break;
            }
        }
    if (discarded) continue;
    grid[cellKey(cx, cy, cz)].push_back(out.candidates.size());
    out.candidates.push_back(frontiers[i]);
  }
  // Goals: the n_scores best candidates, then n_uniform drawn uniformly without replacement
  // from the remaining ones (thesis §2.5.3: the mix of best and random balances local and
  // global exploration).
  const std::size_t n_best = std::min(config_.n_scores, out.candidates.size());
  for (std::size_t k = 0; k < n_best; ++k) out.goals.push_back({out.candidates[k].p_W, out.candidates[k].score, false});
  std::vector<std::size_t> rest(out.candidates.size() - n_best);
  std::iota(rest.begin(), rest.end(), n_best);
  // uniformBelow, not std::uniform_int_distribution: the same goals from a seed everywhere.
  std::mt19937_64 rng(seed);
  const std::size_t n_rand = std::min(config_.n_uniform, rest.size());
  for (std::size_t k = 0; k < n_rand; ++k) {
    const std::size_t j = k + static_cast<std::size_t>(uniformBelow(rng, rest.size() - k));
    std::swap(rest[k], rest[j]);
    const ScoredFrontier& c = out.candidates[rest[k]];
    out.goals.push_back({c.p_W, c.score, true});
  }
  return out;
}

}  // namespace voxplore
