// FrontierScorer on hand-built maps: what a frontier's score means.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>

#include "voxplore/core/error.hpp"
#include "voxplore/lattice/frontier_scorer.hpp"

using namespace voxplore;

namespace {

// 12 × 6 × 2.4 m at 0.1 m: free everywhere except a large unknown room (x ≥ 7 m), a small
// unknown pocket (0.3 m cube) near x = 2 m and a single unknown voxel near x = 4.5 m.
OccupancyMap buildMap(const Vec3& offset) {
  MapConfig c;
  c.box_min_W = offset;
  c.box_max_W = offset + Vec3(12.0, 6.0, 2.4);
  c.resolution_m = 0.1;
  OccupancyMap m(c);
  for (int z = 0; z < m.dims().z(); ++z)
    for (int y = 0; y < m.dims().y(); ++y)
      for (int x = 0; x < 70; ++x) {
        const bool pocket = x >= 20 && x < 23 && y >= 30 && y < 33 && z >= 10 && z < 13;
        const bool single = x == 45 && y == 15 && z == 12;
        if (!pocket && !single) m.setState(Index3(x, y, z), VoxelState::kFree);
      }
  m.commitUpdate();
  return m;
}

float scoreAt(const std::vector<ScoredFrontier>& s, const OccupancyMap& m, const Index3& c) {
  const std::size_t i = m.linearIndex(c);
  for (const auto& f : s)
    if (f.voxel == i) return f.score;
  ADD_FAILURE() << "voxel " << c.transpose() << " is not a frontier";
  return 0.0f;
}

}  // namespace

TEST(FrontierScorer, BigUnknownRoomOutscoresSmallPocketAndIsolatedVoxel) {
  const OccupancyMap map = buildMap(Vec3::Zero());
  FrontierScorer scorer;
  ScoringStats st;
  const auto scores = scorer.score(map, &st);
  ASSERT_EQ(scores.size(), map.numFrontiers());
  EXPECT_GT(st.samples, 0u);
  const float room = scoreAt(scores, map, Index3(70, 30, 12));   // middle of the room's face
  const float pocket = scoreAt(scores, map, Index3(20, 31, 11));  // a face of the pocket
  const float single = scoreAt(scores, map, Index3(45, 15, 12));
  EXPECT_GT(room, 10.0f * pocket);
  EXPECT_LT(single, 0.01f * room);
  EXPECT_LT(single, pocket);
  // Every frontier of the room's face outscores every frontier of the pocket.
  float min_room = 1e30f, max_pocket = 0.0f;
  for (const auto& f : scores) {
    const Index3 c = map.indexOf(f.voxel);
    if (c.x() == 70) min_room = std::min(min_room, f.score);
    if (c.x() < 30 && c.x() > 10) max_pocket = std::max(max_pocket, f.score);
  }
  EXPECT_GT(min_room, max_pocket);
}

TEST(FrontierScorer, ScoresAreUnchangedByTranslatingTheMap) {
  const OccupancyMap a = buildMap(Vec3::Zero());
  const OccupancyMap b = buildMap(Vec3(3.7, -1.3, 0.45));
  FrontierScorer scorer;
  const auto sa = scorer.score(a);
  const auto sb = scorer.score(b);
  ASSERT_EQ(sa.size(), sb.size());
  for (std::size_t i = 0; i < sa.size(); ++i) {
    ASSERT_EQ(sa[i].voxel, sb[i].voxel);
    ASSERT_EQ(sa[i].score, sb[i].score);
    ASSERT_NEAR((sb[i].p_W - sa[i].p_W - Vec3(3.7, -1.3, 0.45)).norm(), 0.0, 1e-9);
  }
}

TEST(FrontierScorer, SampledUnknownSpaceMatchesSplattingEveryVoxel) {
  const OccupancyMap map = buildMap(Vec3::Zero());
  // Exact: every unknown voxel splatted, out to 10 λ (beyond which a Gaussian weighs < 2e-22).
  FrontierScorerConfig exact_cfg;
  exact_cfg.sample_cell_m = 0.0;
  exact_cfg.reach_lambdas = 10.0;
  FrontierScorer exact(exact_cfg), sampled;
  ScoringStats st_exact, st_sampled;
  const auto se = exact.score(map, &st_exact);
  const auto ss = sampled.score(map, &st_sampled);
  ASSERT_EQ(se.size(), ss.size());
  EXPECT_LE(st_sampled.unknown_voxels, st_exact.unknown_voxels);
  EXPECT_LT(st_sampled.samples * 20, st_exact.samples);
  double err = 0, norm = 0;
  for (std::size_t i = 0; i < se.size(); ++i) {
    err += (se[i].score - ss[i].score) * (se[i].score - ss[i].score);
    norm += se[i].score * se[i].score;
  }
  const double rel = std::sqrt(err / norm);
  std::printf("sampled (0.4 m cells) vs exact unknown splatting: %zu vs %zu samples, normalised error %.4f\n",
              st_sampled.samples, st_exact.samples, rel);
  EXPECT_LT(rel, 0.05);
}

TEST(FrontierScorer, FrontierDensitySourceScoresClustersOfFrontiers) {
  const OccupancyMap map = buildMap(Vec3::Zero());
  FrontierScorerConfig cfg;
  cfg.source = FrontierScorerConfig::Source::kFrontiers;
  const auto s = FrontierScorer(cfg).score(map);
  // The isolated unknown voxel is a lone frontier; the room's face is a dense sheet of them.
  EXPECT_GT(scoreAt(s, map, Index3(70, 30, 12)), 10.0f * scoreAt(s, map, Index3(45, 15, 12)));
}

TEST(FrontierScorer, InvalidSettingsNameTheField) {
  FrontierScorerConfig c;
  c.lambda_m = Vec3(1, 0, 1);
  try {
    FrontierScorer s(c);
    FAIL();
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("lambda_m"), std::string::npos);
  }
  c = FrontierScorerConfig{};
  c.sample_cell_m = -1;
  EXPECT_THROW(FrontierScorer{c}, InvalidArgument);
}
