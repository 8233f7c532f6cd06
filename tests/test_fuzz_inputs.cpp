// The fuzzing harnesses (fuzz/harnesses.hpp) on their seed corpus and on every input a
// finding left in fuzz/regressions/<harness>/: each must pass through its reader with a
// result or a voxplore error (a harness aborts on anything else; in the sanitizer build a
// memory error or undefined behaviour fails the test too).
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "fuzz/harnesses.hpp"
#include "sim/eval/ground_truth.hpp"
#include "sim/eval/observable_volume.hpp"
#include "sim/sitl/run_config.hpp"
#include "sim/world/cache_file.hpp"
#include "voxplore/core/map_io.hpp"

namespace fs = std::filesystem;

namespace {

std::vector<fs::path> inputsIn(const fs::path& dir) {
  std::vector<fs::path> files;
  if (!fs::exists(dir)) return files;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.is_regular_file()) files.push_back(e.path());
  std::sort(files.begin(), files.end());
  return files;
}

std::vector<std::uint8_t> bytesOf(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  return std::vector<std::uint8_t>((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
}

}  // namespace

TEST(FuzzInputs, EveryHarnessPassesItsSeedCorpusAndKeptFindings) {
  const fs::path root = VOXPLORE_FUZZ_DIR;
  for (const voxplore::fuzz::HarnessInfo& h : voxplore::fuzz::harnesses()) {
    const std::vector<fs::path> seeds = inputsIn(root / "corpus" / h.name);
    EXPECT_GE(seeds.size(), 3u) << "harness " << h.name << " has too small a seed corpus";
    std::vector<fs::path> all = seeds;
    for (const fs::path& p : inputsIn(root / "regressions" / h.name)) all.push_back(p);
    for (const fs::path& p : all) {
      const std::vector<std::uint8_t> in = bytesOf(p);
      SCOPED_TRACE(p.string());
      EXPECT_EQ(h.run(in.data(), in.size()), 0);
    }
    // The empty input, and every prefix of the first seed: truncation at every byte.
    EXPECT_EQ(h.run(nullptr, 0), 0);
    if (!seeds.empty()) {
      const std::vector<std::uint8_t> first = bytesOf(seeds.front());
      for (std::size_t n = 0; n < first.size() && n < 4096; ++n) ASSERT_EQ(h.run(first.data(), n), 0) << n;
    }
  }
}

TEST(FuzzInputs, TheBinarySeedsAreValidFilesSoMutationsStartFromTheRealFormat) {
  const fs::path root = VOXPLORE_FUZZ_DIR;
  for (const fs::path& p : inputsIn(root / "corpus" / "map")) {
    SCOPED_TRACE(p.string());
    std::ifstream f(p, std::ios::binary);
    EXPECT_NO_THROW(voxplore::loadMap(f));
  }
  const std::vector<std::uint8_t> obs = bytesOf(root / "corpus" / "caches" / "1_observable_payload.bin");
  voxplore::sim::ObservableVolume v;
  ASSERT_TRUE(voxplore::sim::parseObservableCachePayload(obs.data() + 1, obs.size() - 1, {20, 15, 10}, &v));
  EXPECT_EQ(v.mask.size(), 3000u);
  const std::vector<std::uint8_t> env = bytesOf(root / "corpus" / "caches" / "0_observable_file.bin");
  std::vector<unsigned char> payload;
  const char magic[8] = {'V', 'X', 'P', 'L', 'O', 'B', 'S', 'V'};
  ASSERT_TRUE(voxplore::sim::decodeCacheFile(env.data() + 1, env.size() - 1, magic, 3, 1u << 20, &payload));
  EXPECT_EQ(payload, std::vector<unsigned char>(obs.begin() + 1, obs.end()));
  const std::vector<std::uint8_t> gt = bytesOf(root / "corpus" / "caches" / "2_ground_truth_payload.bin");
  voxplore::sim::GroundTruth g;
  ASSERT_TRUE(voxplore::sim::parseGroundTruthCachePayload(gt.data() + 1, gt.size() - 1, &g));
  EXPECT_EQ(g.points.size(), 40u);
  const std::vector<std::uint8_t> cfg = bytesOf(root / "corpus" / "run_config" / "full.yaml");
  const voxplore::sim::ExplorationRunConfig c =
      voxplore::sim::parseRunConfigText(std::string(cfg.begin(), cfg.end()), "full.yaml");
  EXPECT_EQ(c.seed, 7u);
  EXPECT_EQ(c.planner_params.size(), 3u);
}
