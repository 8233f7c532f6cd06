// Campaigns: the grid's expansion and its checks, campaign files, the run folders appearing
// only when complete, the retry after a crash or a kill (once), a collision and bad input
// never retried, the skip of finished runs (same settings, same build) and the replacement of
// stale ones, the local pool, and the Slurm job-array script. The runs here are small shell
// programs standing in for voxplore-sim (the suite's end-to-end test runs the real one).
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "sim/campaign/campaign.hpp"
#include "voxplore/core/error.hpp"

namespace fs = std::filesystem;
using namespace voxplore;
using namespace voxplore::sim;

namespace {

fs::path scratch(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("voxplore_campaign_" + std::to_string(::getpid())) / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

/// A stand-in for voxplore-sim: finds --out DIR in its arguments, then runs `body` (bash) with
/// $OUT set; `body` decides what the "run" writes and how it ends.
std::string fakeSim(const fs::path& dir, const std::string& body) {
  const fs::path p = dir / "fake_sim.sh";
  std::ofstream f(p);
  f << "#!/bin/bash\nOUT=\nwhile [ $# -gt 0 ]; do if [ \"$1\" = --out ]; then OUT=$2; fi; shift; done\n"
    << "echo \"fake run into $OUT\"\n"
    << body << "\n";
  f.close();
  fs::permissions(p, fs::perms::owner_all);
  return p.string();
}

const char* kWritesSummary = "echo '{\"coverage\": 0.5, \"collisions\": 0}' > \"$OUT/summary.json\"";

CampaignRun oneRun(const fs::path& out) {
  CampaignSpec s;
  s.planners = {"splat"};
  s.scenes = {"test_room"};
  s.seeds = {1};
  return expandCampaign(s, out.string()).at(0);
}

nlohmann::json record(const std::string& dir) {
  std::ifstream f(fs::path(dir) / "campaign_run.json");
  return nlohmann::json::parse(f);
}

}  // namespace

TEST(Campaign, SeedsAndListsParse) {
  EXPECT_EQ(parseSeeds("1-5,7"), (std::vector<std::uint64_t>{1, 2, 3, 4, 5, 7}));
  EXPECT_EQ(parseSeeds("3,1,3"), (std::vector<std::uint64_t>{1, 3}));
  for (const char* bad : {"", "5-1", "x", "1-", "-3", "1,,2", "0-100000", "1.5"}) EXPECT_THROW(parseSeeds(bad), InvalidArgument) << bad;
  EXPECT_EQ(parseNameList("splat,classic", "planners"), (std::vector<std::string>{"splat", "classic"}));
  EXPECT_THROW(parseNameList("splat,,classic", "planners"), InvalidArgument);
}

TEST(Campaign, TheGridExpandsSceneByPlannerBySeed) {
  CampaignSpec s;
  s.planners = {"splat", "rapid"};
  s.scenes = {"maze", "/some/where/my_scene.yaml"};
  s.seeds = {1, 2, 3};
  s.time_budget_s = 120;
  s.run_args = {"--no-reconstruction"};
  const std::vector<CampaignRun> runs = expandCampaign(s, "/camp");
  ASSERT_EQ(runs.size(), 12u);
  EXPECT_EQ(runs[0].dir, "/camp/maze/splat/s1");
  EXPECT_EQ(runs[3].dir, "/camp/maze/rapid/s1");
  EXPECT_EQ(runs[6].dir, "/camp/my_scene/splat/s1");
  EXPECT_EQ(runs[11].index, 11u);
  EXPECT_EQ(runs[11].seed, 3u);
  EXPECT_EQ(runs[6].args, (std::vector<std::string>{"--scene", "/some/where/my_scene.yaml", "--planner", "splat", "--seed", "1",
                                                    "--time-budget", "120", "--no-reconstruction", "--quiet"}));
  EXPECT_EQ(runs[0].settings, "--scene maze --planner splat --seed 1 --time-budget 120 --no-reconstruction --quiet");

  CampaignSpec bad = s;
  bad.run_args = {"--seed", "4"};
  EXPECT_THROW(expandCampaign(bad, "/camp"), InvalidArgument);
  bad = s;
  bad.run_args = {"--out=/x"};
  EXPECT_THROW(bad.validate(), InvalidArgument);
  bad = s;
  bad.planners = {"splat", "splat"};
  EXPECT_THROW(bad.validate(), InvalidArgument);
  bad = s;
  bad.scenes = {"maze", "x/maze.yaml"};  // two folders named maze
  EXPECT_THROW(bad.validate(), InvalidArgument);
  bad = s;
  bad.time_budget_s = -1;
  EXPECT_THROW(bad.validate(), InvalidArgument);
  bad = s;
  bad.planners = {"../up"};
  EXPECT_THROW(bad.validate(), InvalidArgument);
}

TEST(Campaign, CampaignFilesAreCheckedKeyByKey) {
  const fs::path d = scratch("file");
  {
    std::ofstream f(d / "c.yaml");
    f << "planners: [splat, classic]\nscenes: maze,offices_a\nseeds: 1-3\ntime_budget_s: 300\nrun_args: [--no-reconstruction]\n";
  }
  const CampaignSpec s = loadCampaignFile((d / "c.yaml").string());
  EXPECT_EQ(s.planners, (std::vector<std::string>{"splat", "classic"}));
  EXPECT_EQ(s.scenes, (std::vector<std::string>{"maze", "offices_a"}));
  EXPECT_EQ(s.seeds, (std::vector<std::uint64_t>{1, 2, 3}));
  EXPECT_EQ(s.time_budget_s, 300.0);
  {
    std::ofstream f(d / "bad.yaml");
    f << "planners: [splat]\nscenes: [maze]\nseed: 1\n";
  }
  try {
    loadCampaignFile((d / "bad.yaml").string());
    FAIL();
  } catch (const FormatError& e) {
    EXPECT_NE(std::string(e.what()).find("unknown key 'seed'"), std::string::npos) << e.what();
  }
  {
    std::ofstream f(d / "broken.yaml");
    f << "planners: [splat\n";
  }
  EXPECT_THROW(loadCampaignFile((d / "broken.yaml").string()), FormatError);
}

TEST(Campaign, ARunFolderAppearsOnlyWhenComplete) {
  const fs::path d = scratch("complete");
  const CampaignRun run = oneRun(d);
  // Inside the run, the final folder does not exist yet.
  const std::string sim = fakeSim(d, std::string("[ -e \"") + run.dir + "\" ] && exit 9\n" + kWritesSummary + "\necho data > \"$OUT/volume.csv\"");
  EXPECT_EQ(runState(run, "b1"), RunState::kPending);
  const RunOutcome o = runCampaignRun(run, sim, "b1");
  EXPECT_TRUE(o.ok) << o.why;
  EXPECT_EQ(o.attempts, 1);
  EXPECT_EQ(o.exit_code, 0);
  EXPECT_TRUE(fs::exists(fs::path(run.dir) / "volume.csv"));
  EXPECT_TRUE(fs::exists(fs::path(run.dir) / "run.log"));
  EXPECT_EQ(record(run.dir)["settings"], run.settings);
  EXPECT_EQ(record(run.dir)["build"], "b1");
  EXPECT_EQ(runState(run, "b1"), RunState::kDone);
  EXPECT_EQ(runState(run, "b2"), RunState::kStale) << "another build";
  CampaignRun other = run;
  other.settings += " --deterministic";
  EXPECT_EQ(runState(other, "b1"), RunState::kStale) << "other settings";
  std::size_t entries = 0;
  for (const auto& e : fs::directory_iterator(fs::path(run.dir).parent_path())) {
    ++entries;
    EXPECT_EQ(e.path().filename(), "s1") << "nothing temporary left";
  }
  EXPECT_EQ(entries, 1u);
}

TEST(Campaign, ACrashOrAKillIsRetriedOnce) {
  const fs::path d = scratch("retry");
  const CampaignRun run = oneRun(d);
  const std::string marker = (d / "tried").string();
  // First attempt: killed (SIGKILL) half-way, with a file written; the second completes.
  const std::string sim = fakeSim(d, "echo half > \"$OUT/volume.csv\"\nif [ ! -e " + marker + " ]; then touch " + marker +
                                         "; kill -KILL $$; fi\n" + kWritesSummary);
  const RunOutcome o = runCampaignRun(run, sim, "b");
  EXPECT_TRUE(o.ok) << o.why;
  EXPECT_EQ(o.attempts, 2);
  EXPECT_EQ(record(run.dir)["attempts"], 2);

  const fs::path d2 = scratch("retry_fails");
  const CampaignRun run2 = oneRun(d2);
  const RunOutcome f = runCampaignRun(run2, fakeSim(d2, "kill -SEGV $$"), "b");
  EXPECT_FALSE(f.ok);
  EXPECT_EQ(f.attempts, 2);
  EXPECT_EQ(f.exit_code, -11);
  EXPECT_NE(f.why.find("signal 11"), std::string::npos) << f.why;
  EXPECT_FALSE(fs::exists(run2.dir)) << "no folder for a failed run";
  EXPECT_TRUE(fs::exists(fs::path(run2.dir + ".failed") / "run.log")) << "its logs are kept";
  EXPECT_EQ(runState(run2, "b"), RunState::kFailed);

  // Exit 0 without summary.json is not a finished run either.
  const fs::path d3 = scratch("no_summary");
  const RunOutcome n = runCampaignRun(oneRun(d3), fakeSim(d3, "exit 0"), "b");
  EXPECT_FALSE(n.ok);
  EXPECT_EQ(n.attempts, 2);
}

TEST(Campaign, ACollisionIsAResultAndBadInputIsNotRetried) {
  const fs::path d = scratch("collision");
  const CampaignRun run = oneRun(d);
  const RunOutcome c = runCampaignRun(run, fakeSim(d, std::string(kWritesSummary) + "\nexit 3"), "b");
  EXPECT_TRUE(c.ok);
  EXPECT_TRUE(c.collision);
  EXPECT_EQ(c.attempts, 1);
  EXPECT_EQ(runState(run, "b"), RunState::kDone);

  const fs::path d2 = scratch("bad_input");
  const CampaignRun run2 = oneRun(d2);
  const RunOutcome b = runCampaignRun(run2, fakeSim(d2, "echo 'error: bad scene' >&2\nexit 2"), "b");
  EXPECT_FALSE(b.ok);
  EXPECT_EQ(b.attempts, 1);
  std::ifstream log(fs::path(run2.dir + ".failed") / "run.log");
  std::string text((std::istreambuf_iterator<char>(log)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("error: bad scene"), std::string::npos) << text;
}

TEST(Campaign, AStaleFolderIsReplacedAndLeftoversOfAKilledCampaignCleared) {
  const fs::path d = scratch("stale");
  const CampaignRun run = oneRun(d);
  ASSERT_TRUE(runCampaignRun(run, fakeSim(d, std::string(kWritesSummary) + "\necho old > \"$OUT/old.txt\""), "b1").ok);
  // What a campaign killed during a run leaves: a temporary sibling.
  const fs::path leftover = fs::path(run.dir).parent_path() / ".s1.tmp-99999-1";
  fs::create_directories(leftover);
  ASSERT_TRUE(runCampaignRun(run, fakeSim(d, kWritesSummary), "b2").ok);
  EXPECT_FALSE(fs::exists(fs::path(run.dir) / "old.txt")) << "the stale folder is replaced whole";
  EXPECT_EQ(record(run.dir)["build"], "b2");
  EXPECT_FALSE(fs::exists(leftover));
}

TEST(Campaign, TheLocalPoolRunsWhatIsNotDoneAndSkipsTheRest) {
  const fs::path d = scratch("pool");
  CampaignFile c;
  c.out_dir = (d / "camp").string();
  c.spec.planners = {"splat", "classic"};
  c.spec.scenes = {"test_room"};
  c.spec.seeds = {1, 2, 3};
  c.runs = expandCampaign(c.spec, c.out_dir);
  c.executable = fakeSim(d, kWritesSummary);
  c.build = "b";
  std::vector<CampaignProgress> seen;
  std::vector<RunOutcome> o = runCampaignLocal(c, 2, [&](const CampaignProgress& p) { seen.push_back(p); });
  ASSERT_EQ(o.size(), 6u);
  for (const RunOutcome& r : o) EXPECT_TRUE(r.ok && r.attempts == 1);
  ASSERT_FALSE(seen.empty());
  EXPECT_EQ(seen.back().done, 6u);
  EXPECT_EQ(seen.back().running, 0u);
  std::size_t most_running = 0;
  for (const CampaignProgress& p : seen) most_running = std::max(most_running, p.running);
  EXPECT_LE(most_running, 2u);
  // Again: everything is done; one run removed is the only one run.
  fs::remove_all(c.runs[4].dir);
  seen.clear();
  o = runCampaignLocal(c, 2, [&](const CampaignProgress& p) { seen.push_back(p); });
  EXPECT_EQ(seen.back().skipped, 5u);
  EXPECT_EQ(seen.back().done, 1u);
  EXPECT_EQ(o[4].attempts, 1);
  EXPECT_EQ(o[0].attempts, 0) << "skipped";
  EXPECT_THROW(runCampaignLocal(c, 0), InvalidArgument);
  const std::string status = campaignStatus(c);
  EXPECT_NE(status.find("6 runs: 6 done, 0 pending, 0 stale, 0 failed"), std::string::npos) << status;
}

TEST(Campaign, TheCampaignFileRoundTrips) {
  const fs::path d = scratch("json");
  CampaignFile c;
  c.out_dir = d.string();
  c.spec.planners = {"splat"};
  c.spec.scenes = {"maze", "offices_a"};
  c.spec.seeds = {4, 5};
  c.spec.time_budget_s = 60;
  c.spec.run_args = {"--threads", "1"};
  c.runs = expandCampaign(c.spec, c.out_dir);
  c.executable = "/usr/bin/voxplore-sim";
  c.build = "crc32 01234567, 10 bytes";
  writeCampaignFile(c);
  const CampaignFile r = readCampaignFile(d.string());
  EXPECT_EQ(r.build, c.build);
  EXPECT_EQ(r.spec.seeds, c.spec.seeds);
  ASSERT_EQ(r.runs.size(), 4u);
  EXPECT_EQ(r.runs[3].dir, c.runs[3].dir);
  EXPECT_EQ(r.runs[3].args, c.runs[3].args);
  EXPECT_EQ(r.runs[3].settings, c.runs[3].settings);
  {
    std::ofstream f(d / "campaign.json");
    f << "{\"version\": 1, \"runs\": 3}";
  }
  EXPECT_THROW(readCampaignFile(d.string()), FormatError);
}

// One campaign process per folder: a second one (another process, or another lock in this
// one: flock locks belong to the open file) is refused with the holder's pid; the lock goes
// with its holder, also when the holder is killed.
TEST(Campaign, OneCampaignProcessWorksOnAFolderAtATime) {
  const fs::path d = scratch("lock");
  {
    const CampaignLock first(d.string());
    try {
      const CampaignLock second(d.string());
      FAIL() << "a second lock on the same folder was granted";
    } catch (const Error& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find("another campaign process (pid " + std::to_string(::getpid()) + ")"), std::string::npos) << what;
      EXPECT_NE(what.find(d.string()), std::string::npos) << what;
    }
    // Another folder is another lock.
    EXPECT_NO_THROW(CampaignLock(scratch("lock_other").string()));
  }
  EXPECT_NO_THROW(CampaignLock(d.string()));  // released with its holder
  // A child holds it, then is killed: the folder is free again.
  int ready[2];
  ASSERT_EQ(::pipe(ready), 0);
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    const CampaignLock held(d.string());
    const char c = 'x';
    if (::write(ready[1], &c, 1) != 1) ::_exit(1);
    ::pause();
    ::_exit(0);
  }
  char c = 0;
  ASSERT_EQ(::read(ready[0], &c, 1), 1);
  EXPECT_THROW(CampaignLock(d.string()), Error);
  ::kill(child, SIGKILL);
  int status = 0;
  ::waitpid(child, &status, 0);
  ::close(ready[0]);
  ::close(ready[1]);
  EXPECT_NO_THROW(CampaignLock(d.string()));
}

TEST(Campaign, TheSlurmScriptIsAnArrayOfTheRunsNotDone) {
  const fs::path d = scratch("slurm");
  CampaignFile c;
  c.out_dir = (d / "camp").string();
  c.spec.planners = {"splat"};
  c.spec.scenes = {"test_room"};
  c.spec.seeds = {1, 2, 3, 4};
  c.runs = expandCampaign(c.spec, c.out_dir);
  c.executable = fakeSim(d, kWritesSummary);
  c.build = "b";
  ASSERT_TRUE(runCampaignRun(c.runs[1], c.executable, c.build).ok);
  SlurmOptions o;
  o.cpus_per_task = 2;
  o.mem_mb = 3000;
  o.throttle = 2;
  o.time_limit = "01:30:00";
  const std::string path = writeSlurmScript(c, o);
  ASSERT_FALSE(path.empty());
  std::ifstream f(path);
  const std::string s((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  const std::string dir = fs::absolute(c.out_dir).string();
  EXPECT_NE(s.find("#SBATCH --array=0,2-3%2\n"), std::string::npos) << s;
  EXPECT_NE(s.find("#SBATCH --cpus-per-task=2\n"), std::string::npos) << s;
  EXPECT_NE(s.find("#SBATCH --mem=3000M\n"), std::string::npos) << s;
  EXPECT_NE(s.find("#SBATCH --time=01:30:00\n"), std::string::npos) << s;
  EXPECT_NE(s.find("#SBATCH --output=" + dir + "/logs/task-%a.out\n"), std::string::npos) << s;
  EXPECT_NE(s.find(" campaign task --out " + dir + " --index \"$SLURM_ARRAY_TASK_ID\"\n"), std::string::npos) << s;
  EXPECT_TRUE((fs::status(path).permissions() & fs::perms::owner_exec) != fs::perms::none);
  for (const CampaignRun& r : c.runs) runCampaignRun(r, c.executable, c.build);
  EXPECT_EQ(writeSlurmScript(c, o), "") << "nothing left to run";
  o.partition = "a b";
  EXPECT_THROW(writeSlurmScript(c, o), InvalidArgument);
}
