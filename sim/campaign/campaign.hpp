// Benchmark campaigns: planners × scenes × seeds of voxplore-sim runs, each in its own process
// writing into DIR/<scene>/<planner>/s<seed>/, resumable, on a pool of local workers or as a
// Slurm job array (docs/campaign.md).
//
// A run's folder appears only when the run is complete: the run writes into a temporary
// sibling, which is renamed into place once every file is written, with campaign_run.json (the
// run's settings, the build, the exit code, the attempts) last. On a restart a run is skipped
// only when its campaign_run.json records the same settings and the same build; a run whose
// process was killed or crashed is retried once and then reported as failed (its logs kept in
// <folder>.failed/); a collision (exit code 3) is a result and never retried; bad input (exit
// code 2) fails at once.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace voxplore::sim {

struct CampaignSpec {
  std::vector<std::string> planners;
  std::vector<std::string> scenes;   ///< names or scene YAML paths
  std::vector<std::uint64_t> seeds;
  double time_budget_s = 0.0;        ///< 0: each scene's own budget
  /// More voxplore-sim options for every run (e.g. --no-reconstruction, --deterministic,
  /// --config FILE, --threads N); not --scene, --planner, --seed, --time-budget or --out.
  std::vector<std::string> run_args;
  /// Throws InvalidArgument naming what is wrong (empty lists, duplicates, a forbidden or
  /// malformed run argument, a budget out of range).
  void validate() const;
};

/// "1-5,7,10-12" → 1 2 3 4 5 7 10 11 12 (ascending, each once; at most 100 000 seeds).
/// Throws InvalidArgument naming the part that is not a seed or a range.
std::vector<std::uint64_t> parseSeeds(const std::string& text);
/// "a,b,c" → a b c (empty items are errors).
std::vector<std::string> parseNameList(const std::string& text, const std::string& what);
/// A campaign file (YAML: planners, scenes, seeds (list or "1-5" text), time_budget_s,
/// run_args); every key is checked, unknown keys are errors naming the file.
CampaignSpec loadCampaignFile(const std::string& path);

struct CampaignRun {
  std::size_t index = 0;
  std::string scene, planner;
  std::uint64_t seed = 0;
  std::string dir;                ///< DIR/<scene>/<planner>/s<seed>
  std::vector<std::string> args;  ///< voxplore-sim's arguments, without --out
  std::string settings;           ///< the run's settings as one line (args joined), recorded
};

/// The grid in scene, planner, seed order. A scene given as a path is named by its file stem.
std::vector<CampaignRun> expandCampaign(const CampaignSpec& spec, const std::string& out_dir);

/// What identifies the build that runs: the CRC-32 of the executable's bytes (hex) and its size.
std::string buildIdOf(const std::string& executable);

enum class RunState { kPending, kDone, kStale, kFailed };
const char* runStateName(RunState s);
/// kDone: the folder holds summary.json and a campaign_run.json with `settings` and `build`;
/// kStale: a complete folder of other settings or another build (run again, replaced
/// atomically); kFailed: only <dir>.failed exists; kPending: nothing.
RunState runState(const CampaignRun& run, const std::string& build);

struct CampaignFile {
  std::string out_dir, executable, build;
  CampaignSpec spec;
  std::vector<CampaignRun> runs;
};
/// DIR/campaign.json: the spec, the executable, its build id and the expanded runs (written
/// atomically); what the Slurm tasks and `campaign status` read. Throws Error / FormatError
/// naming the file.
void writeCampaignFile(const CampaignFile& c);
CampaignFile readCampaignFile(const std::string& out_dir);

/// One campaign process per folder: an exclusive flock(2) on DIR/campaign.lock, taken before
/// campaign.json is written and held while the runs go (the kernel drops it when the process
/// ends, however it ends, so a killed campaign leaves no stale lock). The file records the
/// holder's pid for the message. Throws Error naming the folder (and the holder) when another
/// process holds it, or when the lock file cannot be made.
class CampaignLock {
 public:
  explicit CampaignLock(const std::string& out_dir);
  ~CampaignLock();
  CampaignLock(const CampaignLock&) = delete;
  CampaignLock& operator=(const CampaignLock&) = delete;

 private:
  int fd_ = -1;
};

/// The result of one run attempted (with its retry).
struct RunOutcome {
  bool ok = false;          ///< the folder is in place (exit code 0 or 3)
  int exit_code = -1;       ///< of the last attempt; -N: killed by signal N
  int attempts = 0;
  bool collision = false;   ///< exit code 3
  double wall_s = 0.0;
  std::string why;          ///< when not ok
};

/// Runs `run` with `executable` (voxplore-sim) in a child process into a temporary folder,
/// retrying once after a crash or a kill, and renames the folder into place (replacing a stale
/// one). Output of the process goes to run.log in the folder. Never throws for the run's
/// failures (they are the outcome); throws Error when the campaign folder cannot be written.
RunOutcome runCampaignRun(const CampaignRun& run, const std::string& executable, const std::string& build);

struct CampaignProgress {
  std::size_t total = 0, done = 0, skipped = 0, running = 0, failed = 0;
  double elapsed_s = 0.0;
  double eta_s = -1.0;  ///< -1: not known yet
};
/// Runs every run not already done on `jobs` concurrent processes; `progress` is called at
/// each start and end of a run. Returns the outcomes by run index (skipped runs: ok, 0
/// attempts).
std::vector<RunOutcome> runCampaignLocal(const CampaignFile& c, int jobs,
                                         const std::function<void(const CampaignProgress&)>& progress = {});

struct SlurmOptions {
  int cpus_per_task = 2;
  std::uint64_t mem_mb = 4096;
  int throttle = 0;          ///< at most this many tasks at once (0: no limit)
  std::string partition;     ///< "" for the default
  std::string time_limit;    ///< e.g. "02:00:00"; "" for the partition's default
};
/// DIR/campaign.sbatch: one array task per run not done (its index in campaign.json), each
/// `executable campaign task --out DIR --index $SLURM_ARRAY_TASK_ID`, logs in DIR/logs/.
/// Returns the script's path, or "" when every run is done.
std::string writeSlurmScript(const CampaignFile& c, const SlurmOptions& o);

/// One line per run of DIR (state, exit code, attempts, coverage, collisions, wall time) and
/// the counts, for `campaign status`.
std::string campaignStatus(const CampaignFile& c);

}  // namespace voxplore::sim
