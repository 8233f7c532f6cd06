// Multi-run report: the thesis' Table 4.1 (with the plateau time and the absolute coverage)
// and Table 4.2, the run index, the SVG figures and the HTML page, from fixtures of run
// folders whose every number is computed by hand in the comments.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>

#include "output_schema.hpp"
#include "sim/eval/report.hpp"
#include "voxplore/core/error.hpp"

using namespace voxplore;
using namespace voxplore::sim;
namespace fs = std::filesystem;

namespace {

/// A folder of the test's own: ctest runs the suite's tests in parallel.
fs::path fixtureRoot() {
  return fs::temp_directory_path() /
         ("voxplore_test_report_" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
}

std::string readFile(const fs::path& p) {
  std::ifstream f(p);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

std::size_t count(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t i = text.find(what); i != std::string::npos; i = text.find(what, i + what.size())) ++n;
  return n;
}

/// A run folder with the files a report reads (the older fixture: no end reason, no times).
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

/// One run of the campaign fixture, written as voxplore-sim writes it (docs/outputs.md).
struct FixtureRun {
  std::string scene, planner;
  int seed = 1;
  std::string end_reason;
  double duration_s = 0.0, coverage = 0.0;
  int collisions = 0;
  std::optional<double> t90, t95, t99;
  std::optional<std::pair<double, double>> score;  ///< (F-score, RMSE m); none: not scored, no recall.csv
  std::vector<std::pair<double, double>> volume, recall;
  bool trajectory = false;
};

std::string json(const std::optional<double>& t) {
  if (!t) return "null";
  std::ostringstream o;
  o << *t;
  return o.str();
}

std::string writeRun(const FixtureRun& r) {
  const fs::path d = fixtureRoot() / r.scene / r.planner / ("s" + std::to_string(r.seed));
  fs::create_directories(d);
  std::ofstream s(d / "summary.json");
  s << "{\n  \"scene\": \"" << r.scene << "\",\n  \"planner\": \"" << r.planner << "\",\n  \"seed\": " << r.seed
    << ",\n  \"deterministic\": true,\n  \"time_budget_s\": 500,\n  \"sim_duration_s\": " << r.duration_s
    << ",\n  \"end_reason\": \"" << r.end_reason << "\",\n  \"explored_m3\": " << r.volume.back().second
    << ",\n  \"observable_m3\": 1000,\n  \"observed_m3\": " << 1000 * r.coverage << ",\n  \"coverage\": " << r.coverage
    << ",\n  \"time_to_90_s\": " << json(r.t90) << ",\n  \"time_to_95_s\": " << json(r.t95)
    << ",\n  \"time_to_99_s\": " << json(r.t99) << ",\n  \"distance_flown_m\": 100,\n  \"collisions\": " << r.collisions;
  if (r.collisions) s << ",\n  \"first_collision\": {\"t_s\": " << r.duration_s << ", \"p_W\": [1, 2, 1]}";
  if (r.score)
    s << ",\n  \"reconstruction\": {\"precision\": 0.9, \"recall\": 0.9, \"fscore\": " << r.score->first
      << ", \"rmse_m\": " << r.score->second << "}";
  s << "\n}\n";
  std::ofstream v(d / "volume.csv");
  v << "t_s,explored_m3,observed_m3,distance_flown_m\n";
  for (const auto& [t, m3] : r.volume) v << t << "," << m3 << "," << m3 << ",0\n";
  if (r.score) {
    std::ofstream c(d / "recall.csv");
    c << "t_s,recall,reconstructed_points\n";
    for (const auto& [t, x] : r.recall) c << t << "," << x << ",100\n";
  }
  if (r.trajectory) std::ofstream(d / "trajectory.csv") << "t_s,x_m,y_m,z_m,qw,qx,qy,qz,vx_mps,vy_mps,vz_mps\n";
  return d.string();
}

/// 2 scenes × 3 planners (rapid only on offices_a) × 2 seeds.
std::vector<RunRecord> campaign() {
  fs::remove_all(fixtureRoot());
  const std::nullopt_t never = std::nullopt;
  const std::vector<FixtureRun> spec = {
      // maze. splat's mean curve: 0, 850, 950, 1000 m³ at 0, 100, 200, 300 s: 99 % (990) at 280 s.
      {"maze", "splat", 1, "exploration complete", 200, 0.99, 0, 80.0, 120.0, 190.0, std::make_pair(0.96, 0.020),
       {{0, 0}, {100, 900}, {200, 1000}}, {{0, 0}, {100, 0.8}, {200, 0.9}}, true},
      {"maze", "splat", 2, "exploration complete", 300, 0.97, 0, 90.0, 150.0, never, std::make_pair(0.94, 0.022),
       {{0, 0}, {100, 800}, {300, 1000}}, {{0, 0}, {100, 0.7}, {200, 0.85}, {300, 0.9}}},
      // classic's: 0, 500, 780, 800 m³ at 0, 200, 300, 500 s: 99 % (792) at 420 s. The plateau
      // is 450 s, where classic's runs read 795 m³ (79.5 % of splat's 1000), not their final 800.
      {"maze", "classic", 1, "time budget", 500, 0.90, 0, 480.0, never, never, std::make_pair(0.90, 0.030),
       {{0, 0}, {200, 600}, {300, 780}, {500, 800}}, {{0, 0}, {200, 0.5}, {500, 0.8}}},
      {"maze", "classic", 2, "time budget", 500, 0.88, 0, never, never, never, std::make_pair(0.86, 0.026),
       {{0, 0}, {200, 400}, {300, 780}, {500, 800}}, {{0, 0}, {200, 0.4}, {500, 0.7}}},
      // offices_a. classic: 99 % (297) at 170 s; seed 2 has no reconstruction.
      {"offices_a", "classic", 1, "exploration complete", 200, 0.60, 0, never, never, never, std::make_pair(0.80, 0.040),
       {{0, 0}, {100, 290}, {200, 300}}, {{0, 0}, {200, 0.5}}},
      {"offices_a", "classic", 2, "exploration complete", 200, 0.62, 0, never, never, never, std::nullopt,
       {{0, 0}, {100, 290}, {200, 300}}, {}},
      // rapid: 99 % (524.7) at 150 + 4.7 / 10 × 150 = 220.5 s, so the plateau is 250 s, where
      // rapid reads 520 + 100 / 150 × 10 = 526.667 m³, the best of the scene.
      {"offices_a", "rapid", 1, "time budget", 300, 0.99, 0, 40.0, 100.0, never, std::make_pair(0.97, 0.025),
       {{0, 0}, {50, 400}, {150, 520}, {300, 530}}, {{0, 0}, {150, 0.8}, {300, 0.9}}},
      {"offices_a", "rapid", 2, "collision", 300, 0.95, 1, 45.0, 290.0, never, std::make_pair(0.93, 0.027),
       {{0, 0}, {50, 400}, {150, 520}, {300, 530}}, {{0, 0}, {150, 0.7}, {300, 0.85}}},
      // splat: mean 0, 400, 500 m³ at 0, 100, 200 s: 99 % (495) at 195 s.
      {"offices_a", "splat", 1, "exploration complete", 200, 0.96, 0, 60.0, 150.0, never, std::make_pair(0.95, 0.020),
       {{0, 0}, {100, 450}, {200, 500}}, {{0, 0}, {200, 0.9}}},
      {"offices_a", "splat", 2, "exploration complete", 200, 0.98, 0, 70.0, 180.0, never, std::make_pair(0.93, 0.020),
       {{0, 0}, {100, 350}, {200, 500}}, {{0, 0}, {200, 0.92}}},
  };
  std::vector<RunRecord> runs;
  for (const FixtureRun& r : spec) runs.push_back(loadRunRecord(writeRun(r)));
  return runs;
}

ReportOptions inReport() {
  ReportOptions o;
  o.report_dir = (fixtureRoot() / "report").string();
  return o;
}

}  // namespace

TEST(Report, FixtureGivesTheThesisTablesWithExactNumbers) {
  const ReportTables t = buildReport(fixture());
  // Every curve rises linearly to its end at 100 s: 99 % at 99 s, the plateau 100 s.
  // Completeness: maze 905 / 1005 = 90.05 %, offices_a 510 / 530 = 96.23 %; means over scenes.
  EXPECT_EQ(t.completeness_md,
            "| scene | plateau (s) | other % of best | other coverage % | splat % of best | splat coverage % |\n"
            "|---|---|---|---|---|---|\n"
            "| maze | 100 | 90.0 | 99.0 (min 99.0) | 100.0 | 99.0 (min 99.0) |\n"
            "| offices_a | 100 | 100.0 | 99.0 (min 99.0) | 96.2 | 99.0 (min 99.0) |\n"
            "| mean |  | 95.0 | 99.0 (min 99.0) | 98.1 | 99.0 (min 99.0) |\n"
            "| mean rank |  | 1.50 |  | 1.50 |  |\n");
  // These summaries predate end_reason and time_to_*_s: no times, not "never".
  EXPECT_EQ(t.completeness_csv,
            "scene,planner,runs,collided_runs,plateau_s,plateau_m3,completeness_pct,final_m3,coverage_mean_pct,"
            "coverage_min_pct,t90_mean_s,t90_reached,t90_recorded,t95_mean_s,t95_reached,t95_recorded,t99_mean_s,"
            "t99_reached,t99_recorded,methods_on_scene\n"
            "maze,other,2,0,100,905.000,90.050,905.000,99.000,99.000,,,,,,,,,,2\n"
            "maze,splat,2,0,100,1005.000,100.000,1005.000,99.000,99.000,,,,,,,,,,2\n"
            "offices_a,other,1,0,100,530.000,100.000,530.000,99.000,99.000,,,,,,,,,,2\n"
            "offices_a,splat,2,0,100,510.000,96.226,510.000,99.000,99.000,,,,,,,,,,2\n");
  EXPECT_TRUE(t.warnings.empty());
  // F: maze splat 0.985 > other 0.910, offices_a other 0.960 > splat 0.945; RMSE: splat lower
  // on both. Mean ranks: splat F 1.5, RMSE 1; other F 1.5, RMSE 2. (Unchanged by the report's
  // extension.)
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
  for (const char* f : {"completeness.md", "completeness.csv", "reconstruction.md", "reconstruction.csv", "runs.csv",
                        "report.md", "report.html", "volume_maze.svg", "recall_maze.svg"})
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
            "| scene | plateau (s) | splat % of best | splat coverage % |\n"
            "|---|---|---|---|\n"
            "| maze | 100 | 100.0* | 99.0 (min 99.0) |\n"
            "| offices_a | 100 | 100.0* | 99.0 (min 99.0) |\n"
            "| mean |  | 100.0 | 99.0 (min 99.0) |\n"
            "| mean rank |  | 1.00 |  |");
  EXPECT_NE(one.completeness_md.find("Table 4.1 compares nothing"), std::string::npos);
  ASSERT_EQ(one.warnings.size(), 1u);
  EXPECT_NE(one.warnings[0].find("one method (splat)"), std::string::npos);
  const ReportTables two = buildReport(mixed);
  EXPECT_EQ(two.completeness_md.substr(0, two.completeness_md.find("\n\n")),
            "| scene | plateau (s) | other % of best | other coverage % | splat % of best | splat coverage % |\n"
            "|---|---|---|---|---|---|\n"
            "| maze | 100 | 90.0 | 99.0 (min 99.0) | 100.0 | 99.0 (min 99.0) |\n"
            "| offices_a | 100 | – | – | 100.0* | 99.0 (min 99.0) |\n"
            "| mean |  | 90.0 | 99.0 (min 99.0) | 100.0 | 99.0 (min 99.0) |\n"
            "| mean rank |  | 2.00 |  | 1.00 |  |");
  ASSERT_EQ(two.warnings.size(), 1u);
  EXPECT_NE(two.completeness_md.find("Only one method ran on this scene"), std::string::npos);
  fs::remove_all(fixtureRoot());
}

TEST(Report, ThePlateauIsWhereEveryMethodHasReached99PercentRoundedUpTo50s) {
  const ReportTables t = buildReport(campaign(), inReport());
  // maze: splat at 280 s, classic at 420 s → 450 s; offices_a: classic 170, splat 195, rapid
  // 220.5 s → 250 s.
  EXPECT_EQ(t.plateau_s.at("maze"), 450.0);
  EXPECT_EQ(t.plateau_s.at("offices_a"), 250.0);
  // At 450 s classic reads 795 / 1000 = 79.5 %; at 250 s offices_a's best is rapid's
  // 526.667 m³: splat 500 (ended at 200 s, held) = 94.937 %, classic 300 = 56.962 %. Coverage
  // (summary.json): maze classic 0.90, 0.88; splat 0.99, 0.97; offices_a classic 0.60, 0.62;
  // rapid 0.99, 0.95; splat 0.96, 0.98. Ranks: maze splat 1, classic 2; offices_a rapid 1,
  // splat 2, classic 3.
  EXPECT_EQ(t.completeness_md,
            "| scene | plateau (s) | classic % of best | classic coverage % | rapid % of best | rapid coverage % | "
            "splat % of best | splat coverage % |\n"
            "|---|---|---|---|---|---|---|---|\n"
            "| maze | 450 | 79.5 | 89.0 (min 88.0) | – | – | 100.0 | 98.0 (min 97.0) |\n"
            "| offices_a | 250 | 57.0 | 61.0 (min 60.0) | 100.0 | 97.0 (min 95.0) | 94.9 | 97.0 (min 96.0) |\n"
            "| mean |  | 68.2 | 75.0 (min 60.0) | 100.0 | 97.0 (min 95.0) | 97.5 | 97.5 (min 96.0) |\n"
            "| mean rank |  | 2.50 |  | 1.00 |  | 1.50 |  |\n");
  // Runs that reached a coverage level, of those recorded: maze splat 90 % at 80 and 90 s,
  // 95 % at 120 and 150 s, 99 % once (190 s); rapid 95 % at 100 and 290 s; rapid seed 2
  // collided.
  EXPECT_EQ(t.completeness_detail_md,
            "| scene | method | runs | collided runs | plateau (s) | explored at plateau (m³) | % of best | "
            "final explored (m³) | coverage mean (%) | coverage min (%) | to 90 % coverage (s) | to 95 % coverage (s) | "
            "to 99 % coverage (s) |\n"
            "|---|---|---|---|---|---|---|---|---|---|---|---|---|\n"
            "| maze | classic | 2 | 0 | 450 | 795.0 | 79.5 | 800.0 | 89.0 | 88.0 | 480.0 (1/2) | never (0/2) | never (0/2) |\n"
            "| maze | splat | 2 | 0 | 450 | 1000.0 | 100.0 | 1000.0 | 98.0 | 97.0 | 85.0 (2/2) | 135.0 (2/2) | 190.0 (1/2) |\n"
            "| offices_a | classic | 2 | 0 | 250 | 300.0 | 57.0 | 300.0 | 61.0 | 60.0 | never (0/2) | never (0/2) | "
            "never (0/2) |\n"
            "| offices_a | rapid | 2 | 1 | 250 | 526.7 | 100.0 | 530.0 | 97.0 | 95.0 | 42.5 (2/2) | 195.0 (2/2) | "
            "never (0/2) |\n"
            "| offices_a | splat | 2 | 0 | 250 | 500.0 | 94.9 | 500.0 | 97.0 | 96.0 | 65.0 (2/2) | 165.0 (2/2) | "
            "never (0/2) |\n");
  EXPECT_EQ(t.completeness_csv,
            "scene,planner,runs,collided_runs,plateau_s,plateau_m3,completeness_pct,final_m3,coverage_mean_pct,"
            "coverage_min_pct,t90_mean_s,t90_reached,t90_recorded,t95_mean_s,t95_reached,t95_recorded,t99_mean_s,"
            "t99_reached,t99_recorded,methods_on_scene\n"
            "maze,classic,2,0,450,795.000,79.500,800.000,89.000,88.000,480.000,1,2,,0,2,,0,2,2\n"
            "maze,splat,2,0,450,1000.000,100.000,1000.000,98.000,97.000,85.000,2,2,135.000,2,2,190.000,1,2,2\n"
            "offices_a,classic,2,0,250,300.000,56.962,300.000,61.000,60.000,,0,2,,0,2,,0,2,3\n"
            "offices_a,rapid,2,1,250,526.667,100.000,530.000,97.000,95.000,42.500,2,2,195.000,2,2,,0,2,3\n"
            "offices_a,splat,2,0,250,500.000,94.937,500.000,97.000,96.000,65.000,2,2,165.000,2,2,,0,2,3\n");
  // F: maze classic (0.90 + 0.86) / 2, splat (0.96 + 0.94) / 2; offices_a classic 0.80 (seed 2
  // not scored), rapid 0.95, splat 0.94. RMSE (cm): maze 2.80, 2.10; offices_a 4.00, 2.60, 2.00.
  EXPECT_EQ(t.reconstruction_md,
            "| method | maze F | maze RMSE (cm) | offices_a F | offices_a RMSE (cm) | mean F | mean rank F | mean RMSE (cm) | "
            "mean rank RMSE |\n"
            "|---|---|---|---|---|---|---|---|---|\n"
            "| classic | 0.880 | 2.80 | 0.800 | 4.00 | 0.840 | 2.50 | 3.40 | 2.50 |\n"
            "| rapid | – | – | 0.950 | 2.60 | 0.950 | 1.00 | 2.60 | 2.00 |\n"
            "| splat | 0.950 | 2.10 | 0.940 | 2.00 | 0.945 | 1.50 | 2.05 | 1.00 |\n");
  EXPECT_EQ(t.reconstruction_csv,
            "scene,planner,runs,fscore,rmse_m,rank_fscore,rank_rmse\n"
            "maze,classic,2,0.880000,0.028000,2,2\n"
            "maze,splat,2,0.950000,0.021000,1,1\n"
            "offices_a,classic,1,0.800000,0.040000,3,3\n"
            "offices_a,rapid,2,0.950000,0.026000,1,2\n"
            "offices_a,splat,2,0.940000,0.020000,2,1\n");
  EXPECT_TRUE(t.warnings.empty());
  fs::remove_all(fixtureRoot());
}

TEST(Report, TheRunIndexLinksEachRunsFilesRelativeToTheReportFolder) {
  const ReportTables t = buildReport(campaign(), inReport());
  EXPECT_EQ(t.runs_csv,
            "scene,planner,seed,end_reason,coverage_pct,fscore,rmse_m,sim_duration_s,collisions,dir,files\n"
            "maze,classic,1,time budget,90.000,0.900000,0.030000,500.000,0,../maze/classic/s1,summary.json;volume.csv;recall.csv\n"
            "maze,classic,2,time budget,88.000,0.860000,0.026000,500.000,0,../maze/classic/s2,summary.json;volume.csv;recall.csv\n"
            "maze,splat,1,exploration complete,99.000,0.960000,0.020000,200.000,0,../maze/splat/s1,"
            "summary.json;volume.csv;trajectory.csv;recall.csv\n"
            "maze,splat,2,exploration complete,97.000,0.940000,0.022000,300.000,0,../maze/splat/s2,summary.json;volume.csv;recall.csv\n"
            "offices_a,classic,1,exploration complete,60.000,0.800000,0.040000,200.000,0,../offices_a/classic/s1,"
            "summary.json;volume.csv;recall.csv\n"
            "offices_a,classic,2,exploration complete,62.000,,,200.000,0,../offices_a/classic/s2,summary.json;volume.csv\n"
            "offices_a,rapid,1,time budget,99.000,0.970000,0.025000,300.000,0,../offices_a/rapid/s1,summary.json;volume.csv;recall.csv\n"
            "offices_a,rapid,2,collision,95.000,0.930000,0.027000,300.000,1,../offices_a/rapid/s2,summary.json;volume.csv;recall.csv\n"
            "offices_a,splat,1,exploration complete,96.000,0.950000,0.020000,200.000,0,../offices_a/splat/s1,"
            "summary.json;volume.csv;recall.csv\n"
            "offices_a,splat,2,exploration complete,98.000,0.930000,0.020000,200.000,0,../offices_a/splat/s2,"
            "summary.json;volume.csv;recall.csv\n");
  ASSERT_EQ(t.run_index.rows.size(), 10u);
  EXPECT_EQ(markdownOf({"x", t.run_index.header, {t.run_index.rows[2]}, {}}),
            "| scene | method | seed | end reason | coverage (%) | F-score | RMSE (cm) | sim time (s) | collisions | files |\n"
            "|---|---|---|---|---|---|---|---|---|---|\n"
            "| maze | splat | 1 | exploration complete | 99.0 | 0.960 | 2.00 | 200.0 | 0 | "
            "[summary.json](../maze/splat/s1/summary.json) [volume.csv](../maze/splat/s1/volume.csv) "
            "[trajectory.csv](../maze/splat/s1/trajectory.csv) [recall.csv](../maze/splat/s1/recall.csv) |\n");
  const std::string classic2 = markdownOf({"x", t.run_index.header, {t.run_index.rows[5]}, {}});
  EXPECT_EQ(classic2.substr(classic2.rfind("\n", classic2.size() - 2) + 1),
            "| offices_a | classic | 2 | exploration complete | 62.0 | – | – | 200.0 | 0 | "
            "[summary.json](../offices_a/classic/s2/summary.json) [volume.csv](../offices_a/classic/s2/volume.csv) |\n");
  // The links resolve from the report folder.
  writeReport(t, (fixtureRoot() / "report").string());
  for (const auto& row : t.run_index.rows)
    for (const auto& [label, href] : row.back().links) EXPECT_TRUE(fs::is_regular_file(fixtureRoot() / "report" / href)) << href;
  const std::string md = readFile(fixtureRoot() / "report" / "report.md");
  EXPECT_NE(md.find(t.runs_md), std::string::npos);
  EXPECT_NE(md.find(t.completeness_md), std::string::npos);
  EXPECT_NE(md.find(t.completeness_detail_md), std::string::npos);
  EXPECT_NE(md.find(t.reconstruction_md), std::string::npos);
  EXPECT_NE(md.find("Plateau (s): the time by which the mean explored-volume curve of every method on the scene has "
                    "reached 99 % of its final value, rounded up to a multiple of 50 s"),
            std::string::npos);
  EXPECT_EQ(readFile(fixtureRoot() / "report" / "runs.csv"), t.runs_csv);
  fs::remove_all(fixtureRoot());
}

TEST(Report, FiguresHaveOneBandPerPlannerAndOnePointPerScoredRun) {
  const ReportTables t = buildReport(campaign(), inReport());
  std::map<std::string, const ReportFigure*> f;
  for (const ReportFigure& x : t.figures) f[x.file] = &x;
  ASSERT_EQ(t.figures.size(), 6u);
  for (const char* name : {"volume_maze.svg", "recall_maze.svg", "t95_fscore_maze.svg", "volume_offices_a.svg",
                           "recall_offices_a.svg", "t95_fscore_offices_a.svg"})
    ASSERT_TRUE(f.count(name)) << name;
  // Volume and recall: a band and a mean per planner of the scene (rapid only on offices_a;
  // classic's seed 2 there has no recall curve, its seed 1 still makes a band).
  for (const auto& [name, bands] : std::map<std::string, std::size_t>{
           {"volume_maze.svg", 2}, {"recall_maze.svg", 2}, {"volume_offices_a.svg", 3}, {"recall_offices_a.svg", 3}}) {
    const std::string& svg = f[name]->svg;
    EXPECT_EQ(count(svg, "<path class=\"band\""), bands) << name;
    EXPECT_EQ(count(svg, "<polyline class=\"mean\""), bands) << name;
    EXPECT_EQ(svg.rfind("<svg xmlns=\"http://www.w3.org/2000/svg\"", 0), 0u) << name;
    EXPECT_NE(svg.find(">simulated time (s)</text>"), std::string::npos) << name;
    EXPECT_NE(svg.find("band: min–max over seeds"), std::string::npos) << name;
  }
  EXPECT_NE(f["volume_maze.svg"]->svg.find(">maze: explored volume</text>"), std::string::npos);
  EXPECT_NE(f["volume_maze.svg"]->svg.find(">splat (2 seeds)</text>"), std::string::npos);
  EXPECT_NE(f["recall_offices_a.svg"]->svg.find(">classic (1 seed)</text>"), std::string::npos);
  EXPECT_NE(f["recall_offices_a.svg"]->caption.find("1 run(s) without a recall curve"), std::string::npos);
  // The x axis of the maze's figures runs to its longest run, 500 s: ticks 0, 100, …, 500.
  for (const char* tick : {">0</text>", ">100</text>", ">500</text>"})
    EXPECT_NE(f["volume_maze.svg"]->svg.find(tick), std::string::npos) << tick;
  // Scatter: maze 2 splat runs reached 95 %, classic's 2 never did (at the edge); offices_a
  // 4 reached (rapid, splat), classic seed 1 never, seed 2 has no F-score (not drawn).
  const std::string& maze = f["t95_fscore_maze.svg"]->svg;
  EXPECT_EQ(count(maze, "class=\"pt\""), 2u);
  EXPECT_EQ(count(maze, "class=\"pt pt-edge\""), 2u);
  EXPECT_NE(maze.find(">never reached 95 %</text>"), std::string::npos);
  const std::string& offices = f["t95_fscore_offices_a.svg"]->svg;
  EXPECT_EQ(count(offices, "class=\"pt\""), 4u);
  EXPECT_EQ(count(offices, "class=\"pt pt-edge\""), 1u);
  EXPECT_NE(f["t95_fscore_offices_a.svg"]->caption.find("5 run(s) drawn, 1 of them never reached 95 %"), std::string::npos);
  EXPECT_NE(f["t95_fscore_offices_a.svg"]->caption.find("1 run(s) without an F-score not drawn"), std::string::npos);

  writeReport(t, (fixtureRoot() / "report").string());
  for (const ReportFigure& x : t.figures) EXPECT_EQ(readFile(fixtureRoot() / "report" / x.file), x.svg) << x.file;
  const std::string md = readFile(fixtureRoot() / "report" / "report.md");
  EXPECT_NE(md.find("![maze: explored volume](volume_maze.svg)"), std::string::npos);
  EXPECT_NE(md.find("(t95_fscore_offices_a.svg)"), std::string::npos);
  fs::remove_all(fixtureRoot());
}

TEST(Report, TheHtmlPageHoldsEveryTableAndFigureInlineAndFetchesNothing) {
  const ReportTables t = buildReport(campaign(), inReport());
  writeReport(t, (fixtureRoot() / "report").string());
  const std::string html = readFile(fixtureRoot() / "report" / "report.html");
  EXPECT_EQ(html.rfind("<!DOCTYPE html>", 0), 0u);
  for (const char* id : {"completeness", "completeness-detail", "reconstruction", "runs"})
    EXPECT_NE(html.find("<table class=\"sortable\" id=\"" + std::string(id) + "\">"), std::string::npos) << id;
  EXPECT_EQ(count(html, "<table"), 4u);
  // Every figure, inline; rows: 2 scenes + mean + mean rank, 5 cells, 3 planners, 10 runs.
  for (const ReportFigure& f : t.figures) EXPECT_NE(html.find(f.svg), std::string::npos) << f.file;
  EXPECT_EQ(count(html, "<svg"), 6u);
  EXPECT_EQ(count(html, "<tr>"), 1 + 4 + 1 + 5 + 1 + 3 + 1 + 10u);
  EXPECT_NE(html.find("<th scope=\"col\">to 95 % coverage (s)</th>"), std::string::npos);
  EXPECT_NE(html.find("<td class=\"num\" data-v=\"79.5\">79.5</td>"), std::string::npos);
  EXPECT_NE(html.find("<td>never (0/2)</td>"), std::string::npos);
  EXPECT_NE(html.find("<a href=\"../maze/splat/s1/trajectory.csv\">trajectory.csv</a>"), std::string::npos);
  EXPECT_NE(html.find("<tfoot>"), std::string::npos);
  // Self-contained: no external resource of any kind.
  for (const char* bad : {"src=\"http", "src='http", "<link", "<script src", "@import", "url(", "<img", "<iframe"})
    EXPECT_EQ(html.find(bad), std::string::npos) << bad;
  EXPECT_EQ(count(html, "<script>"), 1u);
  EXPECT_EQ(count(html, "<style>"), 1u);
  fs::remove_all(fixtureRoot());
}

TEST(Report, NamesFromFilesAreEscapedInHtmlSvgAndMarkdown) {
  fs::remove_all(fixtureRoot());
  FixtureRun r{"<b>lab|1</b>", "x\"&'y", 1, "time <budget>", 100, 0.5, 0, std::nullopt, std::nullopt, std::nullopt,
               std::make_pair(0.5, 0.01), {{0, 0}, {100, 10}}, {{0, 0}, {100, 0.5}}};
  // Quotes in JSON strings need their backslashes: written by hand.
  const std::string d = writeRun(r);
  std::ofstream(fs::path(d) / "summary.json")
      << "{\"scene\": \"<b>lab|1</b>\", \"planner\": \"x\\\"&'y\", \"seed\": 1, \"end_reason\": \"time <budget>\", "
         "\"explored_m3\": 10, \"coverage\": 0.5, \"time_to_90_s\": null, \"time_to_95_s\": null, \"time_to_99_s\": null, "
         "\"collisions\": 0, \"reconstruction\": {\"fscore\": 0.5, \"rmse_m\": 0.01}}\n";
  const ReportTables t = buildReport({loadRunRecord(d)}, inReport());
  writeReport(t, (fixtureRoot() / "report").string());
  const std::string html = readFile(fixtureRoot() / "report" / "report.html");
  EXPECT_EQ(html.find("<b>"), std::string::npos);
  EXPECT_EQ(html.find("x\"&'y"), std::string::npos);
  EXPECT_NE(html.find("&lt;b&gt;lab|1&lt;/b&gt;"), std::string::npos);
  EXPECT_NE(html.find("x&quot;&amp;&#39;y"), std::string::npos);
  EXPECT_NE(html.find("time &lt;budget&gt;"), std::string::npos);
  ASSERT_EQ(t.figures.size(), 3u);
  EXPECT_EQ(t.figures[0].file, "volume__b_lab_1__b_.svg");  // a file name of [A-Za-z0-9._-]
  for (const ReportFigure& f : t.figures) {
    EXPECT_EQ(f.svg.find("<b>"), std::string::npos) << f.file;
    EXPECT_TRUE(fs::exists(fixtureRoot() / "report" / f.file)) << f.file;
  }
  EXPECT_NE(html.find("<a href=\"../%3Cb%3Elab%7C1%3C/b%3E/x%22%26%27y/s1/summary.json\">summary.json</a>"),
            std::string::npos);
  // Markdown is text: only the table's '|' needs escaping.
  EXPECT_NE(t.completeness_md.find("| <b>lab\\|1</b> | 100 |"), std::string::npos) << t.completeness_md;
  fs::remove_all(fixtureRoot());
}

TEST(Report, TheCsvFilesMatchTheirTablesInDocsOutputsMd) {
  const auto docs = voxplore::testing::outputSchema(VOXPLORE_DOCS_DIR);
  const ReportTables t = buildReport(campaign(), inReport());
  const fs::path out = fixtureRoot() / "report";
  writeReport(t, out.string());
  for (const char* f : {"completeness.csv", "reconstruction.csv", "runs.csv"}) {
    const std::string section = std::string("voxplore-sim report ") + f;
    ASSERT_TRUE(docs.count(section)) << section << " has no table in docs/outputs.md";
    EXPECT_EQ(voxplore::testing::csvHeader(out / f),
              voxplore::testing::expectedFields(docs.at(section), {"always", "recorded", "scored"}))
        << f;
  }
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
  std::ofstream(fs::path(d) / "volume.csv") << "t_s,explored_m3\n5.0,1\n1.0,2\n";
  EXPECT_NE(message(d).find("volume.csv:3: t_s goes backwards"), std::string::npos);
  std::ofstream(fs::path(d) / "volume.csv") << "t_s,explored_m3\n0.0,1\n";
  std::ofstream(fs::path(d) / "summary.json") << "{\"scene\": \"maze\"}\n";
  EXPECT_NE(message(d).find("missing key 'planner'"), std::string::npos);
  std::ofstream(fs::path(d) / "summary.json")
      << "{\"scene\": \"maze\", \"planner\": \"splat\", \"seed\": 1, \"explored_m3\": 1, \"coverage\": 0.5, "
         "\"collisions\": \"many\"}\n";
  EXPECT_NE(message(d).find("summary.json: key 'collisions': expected a number, got 'many'"), std::string::npos);
  std::ofstream(fs::path(d) / "summary.json")
      << "{\"scene\": \"maze\", \"planner\": \"splat\", \"seed\": 1, \"explored_m3\": 1, \"coverage\": 0.5, "
         "\"time_to_95_s\": [1]}\n";
  EXPECT_NE(message(d).find("key 'time_to_95_s': expected a number, got a list or object"), std::string::npos);
  EXPECT_THROW(buildReport({}), InvalidArgument);
  const std::vector<RunRecord> one = {loadRunRecord(makeRun("maze", "splat", 2, 1000, 0.98, 0.018))};
  ReportOptions bad;
  bad.plateau_fraction = 1.5;
  try {
    buildReport(one, bad);
    ADD_FAILURE() << "a plateau fraction of 1.5 was taken";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("plateau_fraction = 1.5"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("allowed: (0, 1]"), std::string::npos) << e.what();
  }
  bad = ReportOptions{};
  bad.plateau_step_s = 0.0;
  EXPECT_THROW(buildReport(one, bad), InvalidArgument);
  fs::remove_all(fixtureRoot());
}
