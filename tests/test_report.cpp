// Multi-run report: the thesis' Table 4.1 and 4.2 from a fixture of run folders.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "sim/eval/report.hpp"
#include "voxplore/core/error.hpp"

using namespace voxplore;
using namespace voxplore::sim;
namespace fs = std::filesystem;

namespace {

fs::path fixtureRoot() { return fs::temp_directory_path() / "voxplore_test_report"; }

/// A run folder with the files a report reads.
std::string makeRun(const std::string& scene, const std::string& planner, int seed, double explored, double fscore,
                    double rmse) {
  const fs::path d = fixtureRoot() / (scene + "-" + planner + "-s" + std::to_string(seed));
  fs::create_directories(d);
  std::ofstream(d / "summary.json") << "{\n  \"scene\": \"" << scene << "\",\n  \"planner\": \"" << planner
                                    << "\",\n  \"seed\": " << seed << ",\n  \"explored_m3\": " << explored
                                    << ",\n  \"coverage\": 0.99,\n  \"reconstruction\": {\"precision\": 0.9, \"recall\": 0.9, "
                                    << "\"fscore\": " << fscore << ", \"rmse_m\": " << rmse << "}\n}\n";
  std::ofstream(d / "volume.csv") << "t_s,explored_m3,observed_m3,distance_flown_m\n0.000,0,0,0\n100.000," << explored
                                  << "," << explored << ",50\n";
  std::ofstream(d / "recall.csv") << "t_s,recall,reconstructed_points\n0.000,0,0\n100.000,0.9,1000\n";
  return d.string();
}

std::vector<RunRecord> fixture() {
  fs::remove_all(fixtureRoot());
  std::vector<RunRecord> runs;
  // maze: splat plateaus at 1005 m³ on average, other at 905; offices_a: 510 and 530.
  for (const std::string& d : {makeRun("maze", "splat", 1, 1000, 0.98, 0.018), makeRun("maze", "splat", 2, 1010, 0.99, 0.020),
                               makeRun("maze", "other", 1, 900, 0.90, 0.025), makeRun("maze", "other", 2, 910, 0.92, 0.027),
                               makeRun("offices_a", "splat", 1, 500, 0.945, 0.02),
                               makeRun("offices_a", "splat", 2, 520, 0.945, 0.02),
                               makeRun("offices_a", "other", 1, 530, 0.96, 0.03)})
    runs.push_back(loadRunRecord(d));
  return runs;
}

}  // namespace

TEST(Report, FixtureGivesTheThesisTablesWithExactNumbers) {
  const ReportTables t = buildReport(fixture());
  // Completeness: maze 905 / 1005 = 90.05 %, offices_a 510 / 530 = 96.23 %; means over scenes.
  EXPECT_EQ(t.completeness_md,
            "| method | maze | offices_a | mean |\n"
            "|---|---|---|---|\n"
            "| other | 90.0 | 100.0 | 95.0 |\n"
            "| splat | 100.0 | 96.2 | 98.1 |\n");
  EXPECT_EQ(t.completeness_csv,
            "scene,planner,runs,plateau_m3,completeness_pct,methods_on_scene\n"
            "maze,other,2,905.000,90.050,2\n"
            "maze,splat,2,1005.000,100.000,2\n"
            "offices_a,other,1,530.000,100.000,2\n"
            "offices_a,splat,2,510.000,96.226,2\n");
  EXPECT_TRUE(t.warnings.empty());
  // F: maze splat 0.985 > other 0.910, offices_a other 0.960 > splat 0.945; RMSE: splat lower
  // on both. Mean ranks: splat F 1.5, RMSE 1; other F 1.5, RMSE 2.
  EXPECT_EQ(t.reconstruction_md,
            "| method | maze F | maze RMSE (cm) | offices_a F | offices_a RMSE (cm) | mean F | mean rank F | mean RMSE (cm) | "
            "mean rank RMSE |\n"
            "|---|---|---|---|---|---|---|---|---|\n"
            "| other | 0.910 | 2.60 | 0.960 | 3.00 | 0.935 | 1.50 | 2.80 | 2.00 |\n"
            "| splat | 0.985 | 1.90 | 0.945 | 2.00 | 0.965 | 1.50 | 1.95 | 1.00 |\n");
  EXPECT_EQ(t.reconstruction_csv,
            "scene,planner,runs,fscore,rmse_m,rank_fscore,rank_rmse\n"
            "maze,other,2,0.910000,0.026000,2,2\n"
            "maze,splat,2,0.985000,0.019000,1,1\n"
            "offices_a,other,1,0.960000,0.030000,1,2\n"
            "offices_a,splat,2,0.945000,0.020000,2,1\n");
  writeReport(t, (fixtureRoot() / "report").string());
  for (const char* f : {"completeness.md", "completeness.csv", "reconstruction.md", "reconstruction.csv", "report.md"})
    EXPECT_TRUE(fs::exists(fixtureRoot() / "report" / f)) << f;
  fs::remove_all(fixtureRoot());
}

TEST(Report, ATableOfOneMethodSaysItComparesNothing) {
  std::vector<RunRecord> runs = fixture();
  std::vector<RunRecord> splat, mixed;
  for (const RunRecord& r : runs) {
    if (r.planner == "splat") splat.push_back(r);
    // "other" on the maze only: offices_a is one method's.
    if (r.planner == "splat" || r.scene == "maze") mixed.push_back(r);
  }
  const ReportTables one = buildReport(splat);
  EXPECT_EQ(one.completeness_md.substr(0, one.completeness_md.find("\n\n")),
            "| method | maze | offices_a | mean |\n"
            "|---|---|---|---|\n"
            "| splat | 100.0* | 100.0* | 100.0 |");
  EXPECT_NE(one.completeness_md.find("Table 4.1 compares nothing"), std::string::npos);
  ASSERT_EQ(one.warnings.size(), 1u);
  EXPECT_NE(one.warnings[0].find("one method (splat)"), std::string::npos);
  const ReportTables two = buildReport(mixed);
  EXPECT_EQ(two.completeness_md.substr(0, two.completeness_md.find("\n\n")),
            "| method | maze | offices_a | mean |\n"
            "|---|---|---|---|\n"
            "| other | 90.0 | – | 90.0 |\n"
            "| splat | 100.0 | 100.0* | 100.0 |");
  ASSERT_EQ(two.warnings.size(), 1u);
  EXPECT_NE(two.completeness_md.find("Only one method ran on this scene"), std::string::npos);
  fs::remove_all(fixtureRoot());
}

TEST(Report, BadRunFoldersNameTheFileAndTheProblem) {
  fs::remove_all(fixtureRoot());
  auto message = [](const std::string& dir) {
    try {
      loadRunRecord(dir);
    } catch (const FormatError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message((fixtureRoot() / "nothing").string()).find("summary.json: cannot open"), std::string::npos);
  const std::string d = makeRun("maze", "splat", 1, 1000, 0.98, 0.018);
  std::ofstream(fs::path(d) / "volume.csv") << "t_s,explored_m3\n0.0,1\n1.0,abc\n";
  EXPECT_NE(message(d).find("volume.csv:3: expected two numbers"), std::string::npos);
  std::ofstream(fs::path(d) / "summary.json") << "{\"scene\": \"maze\"}\n";
  EXPECT_NE(message(d).find("missing key 'planner'"), std::string::npos);
  EXPECT_THROW(buildReport({}), InvalidArgument);
  fs::remove_all(fixtureRoot());
}
