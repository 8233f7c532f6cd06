// GoalExtractor (thesis Algorithm 2).
#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <set>

#include "voxplore/core/error.hpp"
#include "voxplore/lattice/goal_extractor.hpp"

using namespace voxplore;

namespace {
std::vector<ScoredFrontier> randomFrontiers(int n, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> X(0, 40), Y(0, 30), Z(0, 3), S(0, 100);
  std::vector<ScoredFrontier> f(n);
  for (int i = 0; i < n; ++i) {
    f[i].p_W = Vec3(X(rng), Y(rng), Z(rng));
    f[i].voxel = static_cast<std::size_t>(i);
    f[i].score = static_cast<float>(S(rng));
  }
  return f;
}
}  // namespace

TEST(GoalExtractor, KeptCandidatesAreSpreadAndBestFirst) {
  const auto frontiers = randomFrontiers(5000, 3);
  const GoalExtractor ex;
  const GoalSet g = ex.extract(frontiers, 1);
  ASSERT_GT(g.candidates.size(), 20u);
  EXPECT_LE(g.candidates.size(), 350u);
  for (std::size_t i = 0; i < g.candidates.size(); ++i)
    for (std::size_t j = i + 1; j < g.candidates.size(); ++j)
      ASSERT_GE((g.candidates[i].p_W - g.candidates[j].p_W).norm(), 2.5);
  for (std::size_t i = 1; i < g.candidates.size(); ++i) ASSERT_GE(g.candidates[i - 1].score, g.candidates[i].score);
  // Greedy by score: every frontier not kept lies within r_thresh of a kept one that
  // scores at least as high.
  for (const auto& f : frontiers) {
    bool kept_or_covered = false;
    for (const auto& c : g.candidates)
      if (c.voxel == f.voxel || ((c.p_W - f.p_W).norm() < 2.5 && c.score >= f.score)) kept_or_covered = true;
    if (g.candidates.size() < 350) {
      ASSERT_TRUE(kept_or_covered);
    }
  }
  ASSERT_EQ(g.goals.size(), 20u);
  for (std::size_t k = 0; k < 10; ++k) {
    EXPECT_FALSE(g.goals[k].random);
    EXPECT_EQ(g.goals[k].p_W, g.candidates[k].p_W);  // exactly the top-scored kept ones
  }
  std::set<std::size_t> picked;
  for (std::size_t k = 10; k < 20; ++k) {
    EXPECT_TRUE(g.goals[k].random);
    const auto it = std::find_if(g.candidates.begin(), g.candidates.end(),
                                 [&](const ScoredFrontier& c) { return c.p_W == g.goals[k].p_W; });
    ASSERT_NE(it, g.candidates.end());
    const std::size_t idx = static_cast<std::size_t>(it - g.candidates.begin());
    EXPECT_GE(idx, 10u);  // drawn from the remaining candidates
    EXPECT_TRUE(picked.insert(idx).second) << "drawn twice";
  }
}

TEST(GoalExtractor, SeedsReplay) {
  const auto frontiers = randomFrontiers(3000, 9);
  const GoalExtractor ex;
  const GoalSet a = ex.extract(frontiers, 77), b = ex.extract(frontiers, 77), c = ex.extract(frontiers, 78);
  ASSERT_EQ(a.goals.size(), b.goals.size());
  bool differs = false;
  for (std::size_t k = 0; k < a.goals.size(); ++k) {
    EXPECT_EQ(a.goals[k].p_W, b.goals[k].p_W);
    if (k < 10) {
      EXPECT_EQ(a.goals[k].p_W, c.goals[k].p_W);  // best ones do not depend on the seed
    } else {
      differs |= a.goals[k].p_W != c.goals[k].p_W;
    }
  }
  EXPECT_TRUE(differs);
}

TEST(GoalExtractor, FewerCandidatesThanRequestedReturnsThemAll) {
  std::vector<ScoredFrontier> f(7);
  for (int i = 0; i < 7; ++i) {
    f[i].p_W = Vec3(3.0 * i, 0, 1);
    f[i].voxel = static_cast<std::size_t>(i);
    f[i].score = static_cast<float>(i);
  }
  const GoalSet g = GoalExtractor().extract(f, 5);
  EXPECT_EQ(g.candidates.size(), 7u);
  EXPECT_EQ(g.goals.size(), 7u);
  EXPECT_EQ(g.goals[0].p_W, Vec3(18, 0, 1));  // highest score first
  EXPECT_TRUE(GoalExtractor().extract({}, 5).goals.empty());
}

TEST(GoalExtractor, ConfigurationIsValidated) {
  GoalExtractorConfig c;
  c.n_scores = 400;
  try {
    GoalExtractor e(c);
    FAIL();
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("n_scores"), std::string::npos);
  }
  c = GoalExtractorConfig{};
  c.r_thresh_m = -1;
  EXPECT_THROW(GoalExtractor{c}, InvalidArgument);
  c = GoalExtractorConfig{};
  c.r_thresh_m = 5.0;
  c.n_scores = 2;
  c.n_uniform = 0;
  const GoalSet g = GoalExtractor(c).extract(randomFrontiers(2000, 1), 0);
  EXPECT_EQ(g.goals.size(), 2u);
  for (std::size_t i = 0; i < g.candidates.size(); ++i)
    for (std::size_t j = i + 1; j < g.candidates.size(); ++j) ASSERT_GE((g.candidates[i].p_W - g.candidates[j].p_W).norm(), 5.0);
}
