// voxplore-sim: flies a simulated drone through a scene with an exploration planner and
// scores the run (explored volume over time, coverage, collisions), writing its outputs and
// a plot of explored volume against time.
#include "sim/sitl/lcm_onboard_link.hpp"
#include "voxplore/core/atomic_file.hpp"
#include <CLI/CLI.hpp>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include "sim/campaign/campaign.hpp"
#include "sim/eval/ground_truth.hpp"
#include "sim/eval/report.hpp"
#include "sim/sitl/exploration_run.hpp"
#include "sim/vehicle/sysid_flight.hpp"
#include "sim/world/scene.hpp"
#include "voxplore/core/error.hpp"
#include "voxplore/planning/builtin_planners.hpp"
#include "voxplore/planning/planners/splat_planner.hpp"
#include "voxplore/sysid/attitude_sysid.hpp"
#include "viewer_cli.hpp"

using namespace voxplore;
namespace fs = std::filesystem;

namespace {

/// This executable's path ("" when /proc/self/exe cannot be read).
std::string selfPath() {
  std::error_code ec;
  const fs::path p = fs::read_symlink("/proc/self/exe", ec);
  return ec ? std::string() : p.string();
}

std::string exeDir() { return fs::path(selfPath()).parent_path().string(); }

/// Scene files: $VOXPLORE_SCENE_DIR, else the installed share folder, else the source tree.
std::string sceneDir() {
  if (const char* d = std::getenv("VOXPLORE_SCENE_DIR"); d && *d) return d;
  const fs::path installed = fs::path(exeDir()) / ".." / "share" / "voxplore" / "scenes";
  if (fs::is_directory(installed)) return installed.string();
  return VOXPLORE_SOURCE_SCENE_DIR;
}

std::string plotScript() {
  const fs::path installed = fs::path(exeDir()) / ".." / "share" / "voxplore" / "scripts" / "plot_run.py";
  if (fs::exists(installed)) return installed.string();
  return VOXPLORE_SOURCE_SCRIPT_DIR "/plot_run.py";
}

std::string reportScript() {
  const fs::path installed = fs::path(exeDir()) / ".." / "share" / "voxplore" / "scripts" / "plot_report.py";
  if (fs::exists(installed)) return installed.string();
  return VOXPLORE_SOURCE_SCRIPT_DIR "/plot_report.py";
}

std::string shellQuote(const std::string& s) {
  std::string o = "'";
  for (char c : s) o += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return o + "'";
}

/// Runs the plotting script on the output folder; false (with a message) if it failed.
bool plotRun(const std::string& out_dir) {
  const std::string python = fs::exists("/usr/bin/python3") ? "/usr/bin/python3" : "python3";
  const std::string cmd = python + " " + shellQuote(plotScript()) + " " + shellQuote(out_dir);
  const int rc = std::system(cmd.c_str());
  if (rc != 0) {
    std::fprintf(stderr, "warning: plotting failed (%s exited with %d); volume.csv holds the data\n", cmd.c_str(), rc);
    return false;
  }
  return true;
}

/// The output folder must exist (or be creatable) and take a file.
std::string checkWritable(const std::string& out_dir) {
  std::error_code ec;
  fs::create_directories(out_dir, ec);
  if (!fs::is_directory(out_dir))
    return "cannot create the output folder '" + out_dir + "'" + (ec ? ": " + ec.message() : std::string());
  const fs::path probe = fs::path(out_dir) / ".voxplore-write-test";
  {
    std::ofstream f(probe);
    if (!f) return "the output folder '" + out_dir + "' is not writable";
  }
  fs::remove(probe, ec);
  return "";
}

std::string joined(const std::vector<std::string>& v) {
  std::string s;
  for (const std::string& x : v) s += (s.empty() ? "" : ", ") + x;
  return s;
}


/// voxplore-sim campaign's options.
struct CampaignArgs {
  std::string planners, scenes, seeds, file, out, backend = "local", slurm_partition, slurm_time;
  double time_budget_s = 0.0;
  int jobs = 0, throttle = 0;
  std::uint64_t mem_mb = 0;
  std::size_t index = 0;
  bool dry_run = false;
  std::vector<std::string> run_args;
};

std::string selfExecutable() {
  const std::string p = selfPath();
  if (p.empty()) throw Error("campaign: cannot find this executable (/proc/self/exe)");
  return p;
}

std::string duration(double s) {
  if (s < 0) return "?";
  char b[32];
  const long t = std::lround(s);
  if (t >= 3600) std::snprintf(b, sizeof b, "%ldh%02ldm", t / 3600, (t % 3600) / 60);
  else std::snprintf(b, sizeof b, "%ldm%02lds", t / 60, t % 60);
  return b;
}

/// campaign (run), status, collect, task.
int runCampaignCommand(const std::string& what, const CampaignArgs& a,
                       const std::function<int(const std::vector<std::string>&, const std::string&)>& writeReportOf) {
  if (what == "status") {
    std::printf("%s", sim::campaignStatus(sim::readCampaignFile(a.out)).c_str());
    return 0;
  }
  if (what == "collect") {
    const sim::CampaignFile c = sim::readCampaignFile(a.out);
    std::vector<std::string> done;
    std::string csv = "scene,planner,seed,state,dir\n";
    for (const sim::CampaignRun& r : c.runs) {
      const sim::RunState st = sim::runState(r, c.build);
      csv += r.scene + "," + r.planner + "," + std::to_string(r.seed) + "," + sim::runStateName(st) + "," + r.dir + "\n";
      if (st == sim::RunState::kDone) done.push_back(r.dir);
    }
    writeFileAtomically((fs::path(a.out) / "runs.csv").string(), csv);
    if (done.empty()) throw Error("campaign: no finished run in " + a.out);
    std::printf("%zu of %zu runs finished\n", done.size(), c.runs.size());
    return writeReportOf(done, (fs::path(a.out) / "report").string());
  }
  if (what == "task") {
    const sim::CampaignFile c = sim::readCampaignFile(a.out);
    if (a.index >= c.runs.size())
      throw InvalidArgument("campaign task: index " + std::to_string(a.index) + " outside the " + std::to_string(c.runs.size()) + " runs");
    const std::string build = sim::buildIdOf(c.executable);
    if (build != c.build)
      throw Error("campaign task: " + c.executable + " is not the build the campaign was written with (" + build + " vs " + c.build + ")");
    const sim::CampaignRun& r = c.runs[a.index];
    if (sim::runState(r, c.build) == sim::RunState::kDone) {
      std::printf("%s %s s%llu: already done\n", r.scene.c_str(), r.planner.c_str(), static_cast<unsigned long long>(r.seed));
      return 0;
    }
    const sim::RunOutcome o = sim::runCampaignRun(r, c.executable, c.build);
    std::printf("%s %s s%llu: %s after %d attempt(s), %.0f s\n", r.scene.c_str(), r.planner.c_str(),
                static_cast<unsigned long long>(r.seed), o.ok ? (o.collision ? "collision" : "done") : o.why.c_str(), o.attempts, o.wall_s);
    return o.ok ? 0 : 1;
  }

  if (a.out.empty()) throw InvalidArgument("campaign: --out DIR is required");
  sim::CampaignSpec spec;
  if (!a.file.empty()) spec = sim::loadCampaignFile(a.file);
  if (!a.planners.empty()) spec.planners = sim::parseNameList(a.planners, "planners");
  if (!a.scenes.empty()) spec.scenes = sim::parseNameList(a.scenes, "scenes");
  if (!a.seeds.empty()) spec.seeds = sim::parseSeeds(a.seeds);
  if (spec.seeds.empty()) spec.seeds = {1};
  if (a.time_budget_s > 0.0) spec.time_budget_s = a.time_budget_s;
  if (!a.run_args.empty()) spec.run_args = a.run_args;
  spec.validate();
  sim::CampaignFile c;
  c.out_dir = a.out;
  c.executable = selfExecutable();
  c.build = sim::buildIdOf(c.executable);
  c.spec = spec;
  c.runs = sim::expandCampaign(spec, a.out);
  // Every planner and scene is checked before anything runs.
  for (const std::string& p : spec.planners)
    if (!PlannerRegistry::instance().contains(p)) PlannerRegistry::instance().create(p);  // throws, listing the planners
  int threads = 2;
  for (std::size_t i = 0; i + 1 < spec.run_args.size(); ++i)
    if (spec.run_args[i] == "--threads") threads = std::max(1, std::atoi(spec.run_args[i + 1].c_str()));
  std::uint64_t mem_mb = a.mem_mb;
  std::uint64_t largest = 0;
  for (const std::string& name : spec.scenes) {
    TriangleMesh mesh;
    const sim::Scene scene = sim::builtinScene(name, sceneDir(), &mesh);
    largest = std::max<std::uint64_t>(largest, sim::estimateRunMemory(scene, mesh).bytes);
  }
  if (mem_mb == 0) mem_mb = largest / (1024 * 1024) + 1024;  // + the reconstruction and the ground truth
  const sim::CampaignLock lock(a.out);  // held until the runs end (local) or are submitted (slurm)
  sim::writeCampaignFile(c);
  std::printf("campaign: %zu runs (%zu planners x %zu scenes x %zu seeds) in %s; build %s\n", c.runs.size(), spec.planners.size(),
              spec.scenes.size(), spec.seeds.size(), a.out.c_str(), c.build.c_str());
  std::fflush(stdout);

  if (a.backend == "slurm") {
    sim::SlurmOptions so;
    so.cpus_per_task = threads;
    so.mem_mb = mem_mb;
    so.throttle = a.throttle;
    so.partition = a.slurm_partition;
    so.time_limit = a.slurm_time;
    const std::string script = sim::writeSlurmScript(c, so);
    if (script.empty()) {
      std::printf("campaign: every run is done\n");
      return 0;
    }
    std::printf("campaign: wrote %s (%d CPUs, %llu MB per task)\n", script.c_str(), threads, static_cast<unsigned long long>(mem_mb));
    if (a.dry_run) return 0;
    const std::string cmd = "sbatch --parsable " + shellQuote(script) + " 2>&1";
    std::FILE* pipe = popen(cmd.c_str(), "r");
    if (!pipe) throw Error("campaign: cannot run sbatch");
    std::string answer;
    char buf[256];
    while (std::fgets(buf, sizeof buf, pipe)) answer += buf;
    const int rc = pclose(pipe);
    while (!answer.empty() && (answer.back() == '\n' || answer.back() == '\r')) answer.pop_back();
    if (rc != 0) throw Error("campaign: sbatch failed: " + answer);
    writeFileAtomically((fs::path(a.out) / "slurm_job_id").string(), answer + "\n");
    std::printf("campaign: submitted job %s; 'voxplore-sim campaign status --out %s' follows it\n", answer.c_str(), a.out.c_str());
    return 0;
  }

  const unsigned cores = std::max(1u, std::thread::hardware_concurrency());
  const int jobs = a.jobs > 0 ? a.jobs : std::max(1, static_cast<int>(cores) / threads);
  const bool tty = isatty(fileno(stderr)) != 0;
  std::string last_line;
  const std::vector<sim::RunOutcome> outcomes = sim::runCampaignLocal(c, jobs, [&](const sim::CampaignProgress& p) {
    char line[256];
    std::snprintf(line, sizeof line, "campaign: %zu/%zu done (%zu skipped), %zu running, %zu failed, %s elapsed, ETA %s",
                  p.done + p.skipped, p.total, p.skipped, p.running, p.failed, duration(p.elapsed_s).c_str(),
                  duration(p.eta_s).c_str());
    if (tty) std::fprintf(stderr, "\r%-110s", line);
    else if (line != last_line) std::fprintf(stderr, "%s\n", line);
    last_line = line;
  });
  if (tty) std::fprintf(stderr, "\n");
  int failed = 0;
  for (std::size_t i = 0; i < outcomes.size(); ++i)
    if (!outcomes[i].ok) {
      ++failed;
      std::fprintf(stderr, "campaign: %s %s s%llu failed after %d attempt(s): %s (logs in %s.failed/)\n", c.runs[i].scene.c_str(),
                   c.runs[i].planner.c_str(), static_cast<unsigned long long>(c.runs[i].seed), outcomes[i].attempts,
                   outcomes[i].why.c_str(), c.runs[i].dir.c_str());
    }
  std::printf("%s", sim::campaignStatus(c).c_str());
  return failed > 0 ? 1 : 0;
}
}  // namespace

int main(int argc, char** argv) {
  registerBuiltinPlanners();
  CLI::App app{"voxplore-sim: simulated autonomous exploration of a scene with a depth camera"};
  std::string scene_arg = "maze";
  std::string planner = "splat";
  std::uint64_t seed = 1;
  double time_budget = 0.0;
  std::string out_dir;
  std::string config_file;
  bool realtime = false, deterministic = false, no_plot = false, quiet = false, list = false;
  bool control_on_odometry = false, no_noise = false, no_reconstruction = false;
  int threads = 0;
  app.add_option("--scene", scene_arg, "scene name (see --list) or path to a scene YAML file")->capture_default_str();
  app.add_option("--planner", planner, "exploration planner (see --list)")->capture_default_str();
  app.add_option("--seed", seed, "seed of every random choice of the run")->capture_default_str();
  app.add_option("--time-budget", time_budget, "simulated seconds to explore (default: the scene's budget)");
  app.add_option("--out", out_dir, "output folder (default: out/<scene>-<planner>-s<seed>)");
  app.add_option("--config", config_file, "YAML file of run settings (rates, noise, planner_params, ...)");
  app.add_option("--threads", threads, "depth rendering threads (default 2)");
  app.add_flag("--realtime", realtime, "pace simulated time to the wall clock (default: as fast as possible)");
  double rate_factor = 1.0;
  app.add_option("--rate-factor", rate_factor,
                 "with --realtime or --onboard: simulated seconds per wall second, [0.01, 100] (other than 1 with "
                 "--onboard, voxplore-onboard runs on the simulator's clock: clock: sim)")
      ->capture_default_str();
  app.add_flag("--deterministic", deterministic,
               "charge a fixed modelled planning time and stop RRT* on iterations: bit-for-bit replays");
  app.add_flag("--control-on-odometry", control_on_odometry, "fly on noisy odometry instead of ground truth");
  app.add_flag("--no-noise", no_noise, "ground-truth depth and odometry");
  app.add_flag("--no-plot", no_plot, "do not write volume.png");
  app.add_flag("--no-reconstruction", no_reconstruction, "no reconstruction TSDF and no recall / F-score / RMSE");
  app.add_flag("--quiet", quiet, "no progress line");
  app.add_flag("--list", list, "list the known scenes and planners, then exit");
  std::string mesh_kind;
  app.add_option("--mesh", mesh_kind, "final (reconstruction.ply at the end; the default) or none")
      ->check(CLI::IsMember({"none", "final"}));
  double mesh_cluster = -1.0;
  app.add_option("--mesh-cluster", mesh_cluster,
                 "reconstruction.ply's vertices clustered in cubes of this size, m (0: the full mesh; default 0.03, the reconstruction voxel)")
      ->check(CLI::Range(0.0, 1.0));
  std::string mission_kind;
  app.add_option("--mission", mission_kind,
                 "benchmark (hover at completion or at the budget; the default) or full (take off, explore, return, land)")
      ->check(CLI::IsMember({"benchmark", "full"}));
  bool onboard = false;
  std::string lcm_url = "udpm://239.255.76.67:7667?ttl=0&recv_buf_size=4194304";
  double cut_sensors_after = -1.0;
  app.add_flag("--onboard", onboard,
               "SITL with a separate voxplore-onboard: publish the sensors over LCM and fly its references, in real time");
  app.add_option("--lcm-url", lcm_url, "LCM provider for --onboard")->capture_default_str();
  std::string write_onboard_config;
  app.add_option("--write-onboard-config", write_onboard_config,
                 "write the voxplore-onboard config that flies this scene and run config in SITL, then exit");
  app.add_option("--cut-sensors-after", cut_sensors_after,
                 "with --onboard: stop publishing depth and odometry after this many seconds (a failsafe test)");
  sim::SitlFcSettings fc_settings;
  app.add_option("--fc", fc_settings.autopilot,
                 "with --onboard (and --write-onboard-config): SITL over MAVLink, an emulated flight controller "
                 "instead of the LCM stand-in")
      ->check(CLI::IsMember({"px4", "ardupilot"}));
  app.add_option("--fc-transport", fc_settings.transport,
                 "with --fc: serial (a pseudo-terminal), udp, or can (ardupilot only: MAVLink in the DroneCAN serial "
                 "tunnel, on a fake CAN bus at --fc-device)")
      ->check(CLI::IsMember({"serial", "udp", "can"}))
      ->capture_default_str();
  app.add_option("--fc-device", fc_settings.device, "with --fc: the pseudo-terminal's path (a symbolic link)")
      ->capture_default_str();
  app.add_option("--fc-baud", fc_settings.baud, "with --fc: the UART rate the bytes are paced at (8N1)")->capture_default_str();
  app.add_option("--fc-udp-port", fc_settings.udp_port, "with --fc-transport udp: the emulator's UDP port")
      ->check(CLI::Range(1, 65535))
      ->capture_default_str();
  // Watching a run (docs/viewer.md).
  apps::ViewerArgs viewer_args;
  apps::addViewerOptions(app, viewer_args, "--record", true);
  std::string sysid_flight_log;
  app.add_option("--sysid-flight", sysid_flight_log,
                 "fly the attitude-identification pattern (free space, 60 s of random roll and pitch steps through the "
                 "flight controller's attitude loop, seeded by --seed), write its log to this CSV, then exit");
  // voxplore-sim sysid LOG [--yaml OUT]: the attitude loop identified from a log.
  CLI::App* sysid = app.add_subcommand("sysid", "identify the attitude loop (time constants, gains) from a flight log");
  std::string sysid_log, sysid_yaml;
  sysid->add_option("log", sysid_log, "log CSV (docs/outputs.md, attitude identification log)")->required();
  sysid->add_option("--yaml", sysid_yaml, "write a run config flying the NMPC with the identified model");
  // voxplore-sim report [--out DIR] RUN_DIR...: the thesis' tables and figures over runs.
  CLI::App* report = app.add_subcommand(
      "report", "tables (thesis 4.1, 4.2), SVG figures, a run index and one report.html over several run folders");
  std::string report_out = "out/report";
  std::vector<std::string> report_runs;
  report->add_option("--out", report_out, "report folder (created if missing)")->capture_default_str();
  report->add_option("runs", report_runs, "voxplore-sim output folders")->required()->check(CLI::ExistingDirectory);
  // voxplore-sim campaign …: planners × scenes × seeds in their own processes (docs/campaign.md).
  CLI::App* campaign = app.add_subcommand("campaign", "run planners × scenes × seeds, resumable, on local workers or Slurm");
  CampaignArgs ca;
  campaign->add_option("--planners", ca.planners, "planners, comma-separated (splat,classic,rapid)");
  campaign->add_option("--scenes", ca.scenes, "scenes, comma-separated (names or scene YAML files)");
  campaign->add_option("--seeds", ca.seeds, "seeds: 1-5, or 1,3,7 (default 1)");
  campaign->add_option("--time-budget", ca.time_budget_s, "simulated seconds per run for every scene (default: each scene's)");
  campaign->add_option("--file", ca.file, "a campaign YAML file (planners, scenes, seeds, time_budget_s, run_args); options override it");
  campaign->add_option("--out", ca.out, "the campaign folder: <scene>/<planner>/s<seed>/ per run (required)");
  campaign->add_option("--jobs", ca.jobs, "local runs at once (default: cores / render threads per run)")->check(CLI::Range(1, 1024));
  campaign->add_option("--backend", ca.backend, "local (a pool of processes here) or slurm (a job array)")
      ->check(CLI::IsMember({"local", "slurm"}))
      ->capture_default_str();
  campaign->add_flag("--dry-run", ca.dry_run, "with --backend slurm: write the sbatch script, do not submit it");
  campaign->add_option("--slurm-throttle", ca.throttle, "with --backend slurm: at most this many tasks at once (0: no limit)")
      ->check(CLI::Range(0, 100000));
  campaign->add_option("--slurm-partition", ca.slurm_partition, "with --backend slurm: the partition");
  campaign->add_option("--slurm-time", ca.slurm_time, "with --backend slurm: each task's time limit (e.g. 02:00:00)");
  campaign->add_option("--slurm-mem-mb", ca.mem_mb, "with --backend slurm: memory per task (default: the largest scene's estimate + 1 GiB)");
  campaign->add_option("run_args", ca.run_args, "after --: voxplore-sim options for every run (e.g. -- --no-reconstruction)");
  CLI::App* c_status = campaign->add_subcommand("status", "the state of every run of a campaign folder");
  c_status->add_option("--out", ca.out, "the campaign folder")->required();
  CLI::App* c_collect = campaign->add_subcommand("collect", "the report over the finished runs (into <out>/report) and results.csv");
  c_collect->add_option("--out", ca.out, "the campaign folder")->required();
  CLI::App* c_task = campaign->add_subcommand("task", "one run of a campaign folder by index (what each Slurm array task runs)");
  c_task->add_option("--out", ca.out, "the campaign folder")->required();
  c_task->add_option("--index", ca.index, "the run's index in campaign.json")->required();
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help and --version exit 0; every command-line error exits 2 like every other error.
    return app.exit(e) == 0 ? 0 : 2;
  }

  // The report over run folders (voxplore-sim report, campaign collect).
  auto writeReportOf = [&](const std::vector<std::string>& report_runs, const std::string& report_out) -> int {
    try {
      std::vector<sim::RunRecord> records;
      for (const std::string& d : report_runs) records.push_back(sim::loadRunRecord(d));
      sim::ReportOptions options;
      options.report_dir = report_out;  // the run index links to the runs' files from there
      const sim::ReportTables tables = sim::buildReport(records, options);
      sim::writeReport(tables, report_out);
      for (const std::string& w : tables.warnings) std::fprintf(stderr, "warning: %s\n", w.c_str());
      std::string cmd = (fs::exists("/usr/bin/python3") ? std::string("/usr/bin/python3") : std::string("python3")) +
                        " " + shellQuote(reportScript()) + " " + shellQuote(report_out);
      for (const std::string& d : report_runs) cmd += " " + shellQuote(d);
      if (!no_plot && std::system(cmd.c_str()) != 0)
        std::fprintf(stderr, "warning: plotting failed (%s); the tables are written\n", cmd.c_str());
      std::printf("%zu runs\n\n## Completeness at the plateau, %% of the best method, and coverage (thesis Table 4.1)\n\n"
                  "%s\n## Reconstruction: F-score at 4 cm and RMSE (thesis Table 4.2)\n\n%s\nreport in %s (report.html: "
                  "tables, %zu figures, the run index)\n",
                  records.size(), tables.completeness_md.c_str(), tables.reconstruction_md.c_str(), report_out.c_str(),
                  tables.figures.size());
      return 0;
    } catch (const std::bad_alloc&) {
      std::fprintf(stderr, "error: out of memory while building the report\n");
      return 2;
    } catch (const std::exception& e) {
      std::fprintf(stderr, "error: %s\n", e.what());
      return 2;
    }
  };
  if (report->parsed()) return writeReportOf(report_runs, report_out);
  if (campaign->parsed()) {
    try {
      return runCampaignCommand(c_status->parsed() ? "status" : c_collect->parsed() ? "collect" : c_task->parsed() ? "task" : "run",
                                ca, writeReportOf);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "error: %s\n", e.what());
      return 2;
    }
  }

  if (sysid->parsed()) {
    try {
      const AttitudeLog log = loadAttitudeLog(sysid_log);
      const AttitudeFit fit = identifyAttitudeLoop(log);
      std::printf("%s", fit.report.c_str());
      if (!fit.converged) std::fprintf(stderr, "warning: the fit did not converge; see the solver report\n");
      if (!sysid_yaml.empty()) {
        const std::string tmp = sysid_yaml + ".tmp";
        {
          std::ofstream f(tmp);
          char buf[512];
          std::snprintf(buf, sizeof buf,
                        "# The attitude loop identified from %s (voxplore-sim sysid)\ncontroller: nmpc\n"
                        "controller_params:\n  tau_roll_s: %.5f\n  gain_roll: %.5f\n  tau_pitch_s: %.5f\n  gain_pitch: %.5f\n",
                        sysid_log.c_str(), fit.roll.tau_s, fit.roll.gain, fit.pitch.tau_s, fit.pitch.gain);
          f << buf;
          if (!f) throw Error("cannot write " + tmp);
        }
        fs::rename(tmp, sysid_yaml);
        std::printf("run config in %s\n", sysid_yaml.c_str());
      }
      return 0;
    } catch (const std::bad_alloc&) {
      std::fprintf(stderr, "error: out of memory while identifying\n");
      return 2;
    } catch (const std::exception& e) {
      std::fprintf(stderr, "error: %s\n", e.what());
      return 2;
    }
  }
  if (!sysid_flight_log.empty()) {
    try {
      sim::SysidFlightConfig fc;
      fc.seed = seed;
      writeAttitudeLog(sim::flySysidPattern(fc), sysid_flight_log);
      std::printf("identification flight (%.0f s, seed %llu) logged to %s\n", fc.duration_s,
                  static_cast<unsigned long long>(seed), sysid_flight_log.c_str());
      return 0;
    } catch (const std::exception& e) {
      std::fprintf(stderr, "error: %s\n", e.what());
      return 2;
    }
  }
  if (list) {
    std::printf("scenes: %s\nplanners: %s\n", joined(sim::builtinSceneNames()).c_str(),
                joined(PlannerRegistry::instance().names()).c_str());
    return 0;
  }
  try {
    sim::ExplorationRunConfig cfg;
    if (!config_file.empty()) cfg = sim::loadRunConfig(config_file, cfg);
    // Command-line options override the config file.
    if (app.count("--seed") || config_file.empty()) cfg.seed = seed;
    if (app.count("--planner") || config_file.empty()) cfg.planner = planner;
    if (app.count("--time-budget")) {
      if (!(time_budget > 0.0) || time_budget > 1e6) {
        std::fprintf(stderr, "error: --time-budget %g is out of range; allowed: (0, 1e6] simulated seconds\n",
                     time_budget);
        return 2;
      }
      cfg.time_budget_s = time_budget;
    }
    if (threads != 0) cfg.render_threads = threads;
    if (realtime) cfg.realtime = true;
    if (rate_factor != 1.0) {
      if (!realtime && !onboard && write_onboard_config.empty()) {
        std::fprintf(stderr, "error: --rate-factor paces a run: it needs --realtime, --onboard or --write-onboard-config\n");
        return 2;
      }
      cfg.rate_factor = rate_factor;
    }
    if (deterministic) cfg.deterministic = true;
    if (control_on_odometry) cfg.control_on_odometry = true;
    if (no_noise) cfg.depth_noise = cfg.odometry_noise = false;
    if (no_reconstruction) cfg.reconstruction = false;
    if (!mesh_kind.empty()) cfg.write_mesh = mesh_kind == "final";
    if (mesh_cluster >= 0.0) cfg.mesh_cluster_m = mesh_cluster;
    if (!mission_kind.empty()) cfg.full_mission = mission_kind == "full";
    if (!fc_settings.autopilot.empty() && !onboard && write_onboard_config.empty()) {
      std::fprintf(stderr, "error: --fc emulates the flight controller of SITL over MAVLink: it needs --onboard or "
                           "--write-onboard-config\n");
      return 2;
    }
    if (fc_settings.transport == "can" && fc_settings.autopilot != "ardupilot") {
      std::fprintf(stderr, "error: --fc-transport can tunnels MAVLink through DroneCAN as ArduPilot does (4.5 and later): "
                           "it needs --fc ardupilot\n");
      return 2;
    }
    if (!fc_settings.autopilot.empty() && fc_settings.transport == "serial" &&
        links::SerialTransport::speedOf(fc_settings.baud) == 0) {
      std::fprintf(stderr, "error: --fc-baud %d is not a standard serial rate (9600 .. 4000000)\n", fc_settings.baud);
      return 2;
    }
    if (onboard && cfg.full_mission) {
      std::fprintf(stderr, "error: --onboard flies the onboard binary's own full mission; --mission full (or mission: "
                           "full) is for runs without it\n");
      return 2;
    }
    cfg.validate();
    {
      const std::vector<std::string> known = PlannerRegistry::instance().names();
      if (std::find(known.begin(), known.end(), cfg.planner) == known.end()) {
        std::fprintf(stderr, "error: unknown planner '%s'; known planners: %s\n", cfg.planner.c_str(),
                     joined(known).c_str());
        return 2;
      }
    }

    const auto preparation0 = std::chrono::steady_clock::now();
    TriangleMesh mesh;
    const sim::Scene scene = sim::builtinScene(scene_arg, sceneDir(), &mesh);
    if (!write_onboard_config.empty()) {
      writeFileAtomically(write_onboard_config, sim::onboardConfigText(scene, cfg, fc_settings));
      std::printf("onboard config for scene %s in %s\n", scene.name.c_str(), write_onboard_config.c_str());
      return 0;
    }
    if (out_dir.empty()) out_dir = "out/" + scene.name + "-" + cfg.planner + "-s" + std::to_string(cfg.seed);
    if (const std::string problem = checkWritable(out_dir); !problem.empty()) {
      std::fprintf(stderr, "error: %s; pass a writable folder with --out\n", problem.c_str());
      return 2;
    }

    sim::checkRunMemory(scene, mesh, cfg);  // before any grid is allocated
    const sim::ObservableVolume obs = sim::computeObservableVolume(
        scene, mesh, scene.resolution_m,
        sim::ObservabilityModel::of(scene, scene.collision_radius_m + cfg.planning_margin_voxels * scene.resolution_m +
                                               cfg.tracking_margin_m),
        sim::defaultCacheDir());
    const double budget = cfg.time_budget_s > 0.0 ? cfg.time_budget_s : scene.time_budget_s;
    std::printf("scene %s: %s\n", scene.name.c_str(), scene.description.c_str());
    std::printf("planner %s, seed %llu, budget %.0f s%s, observable volume %.1f m³ (%.1f m³ of poses, %.1f m³ seen "
                "from them)%s\n",
                cfg.planner.c_str(), static_cast<unsigned long long>(cfg.seed), budget,
                cfg.deterministic ? ", deterministic" : "", obs.total_m3, obs.reachable_m3, obs.visible_m3,
                obs.from_cache ? " (cached)" : "");
    std::fflush(stdout);

    sim::GroundTruth gt;
    if (cfg.reconstruction) {
      const auto t0 = std::chrono::steady_clock::now();
      sim::GroundTruthConfig gt_cfg;
      gt_cfg.viewpoint_min_z_m = cfg.ground_truth_min_z_m;
      gt_cfg.viewpoint_max_z_m = cfg.ground_truth_max_z_m;
      gt = sim::computeGroundTruth(scene, mesh, scene.cameraConfig(), gt_cfg, sim::defaultCacheDir());
      std::printf("ground truth: %zu points from %zu viewpoints (last batch added %.2f %%)%s, %.1f s\n",
                  gt.points.size(), gt.viewpoints, 100.0 * gt.last_batch_new_fraction, gt.from_cache ? " (cached)" : "",
                  std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
      std::fflush(stdout);
    }
    sim::ExplorationRun run(scene, mesh, cfg, obs, cfg.reconstruction ? &gt : nullptr);
    run.setPreparationTime(std::chrono::duration<double>(std::chrono::steady_clock::now() - preparation0).count());
    // The viewer: a live server and/or a recording of the same channels.
    const std::unique_ptr<apps::Viewer> viewer =
        apps::openViewer(viewer_args, "voxplore-sim " + scene.name, (fs::path(out_dir) / "run.mcap").string());
    if (viewer) {
      run.setLiveView(viewer->view.get());
      viewer->waitForSubscriber(viewer_args.serve_wait_s);
    }
    std::unique_ptr<lcm::LCM> lcm;
    std::unique_ptr<sim::LcmOnboardLink> link;
    std::unique_ptr<sim::FcSitl> fc_sitl;  // after the link: it reads the link's clock
    if (onboard) {
      lcm = std::make_unique<lcm::LCM>(lcm_url);
      if (!lcm->good()) {
        std::fprintf(stderr, "error: cannot open the LCM provider %s (a multicast route on lo may be missing: see "
                             "docs/onboard.md)\n", lcm_url.c_str());
        return 2;
      }
      sim::LcmOnboardLinkConfig lc;
      lc.cut_sensors_after_s = cut_sensors_after;
      lc.sim_clock = cfg.rate_factor != 1.0;
      link = std::make_unique<sim::LcmOnboardLink>(*lcm, true, lc);
      run.setOnboardLink(link.get());
      if (!fc_settings.autopilot.empty()) {
        sim::FcSitlConfig fcc;
        fcc.emulator.personality = fc_settings.autopilot == "px4" ? links::Autopilot::kPx4 : links::Autopilot::kArduPilot;
        std::unique_ptr<links::ByteTransport> port;
        if (fc_settings.transport == "udp") {
          fcc.baud = 0;
          port = std::make_unique<links::UdpTransport>(links::UdpSettings{"127.0.0.1", fc_settings.udp_port, "127.0.0.1", 0});
        } else if (fc_settings.transport == "can") {
          // The autopilot's end of the serial tunnel (node 10, its port 0 to node 42), on a fake
          // CAN bus voxplore-onboard connects to; a CAN bus is not paced at a UART's rate.
          fcc.baud = 0;
          sim::OnboardLink* clock_of = link.get();
          port = sim::emulatedAutopilotTunnel(links::FakeCanTransport::listen(fc_settings.device),
                                              [clock_of] { return clock_of->now(); }, static_cast<std::uint32_t>(fc_settings.baud));
        } else {
          fcc.baud = fc_settings.baud;
          port = std::make_unique<sim::PseudoTerminal>(fc_settings.device);
        }
        const std::string where = port->describe();
        sim::OnboardLink* clock_link = link.get();
        fc_sitl = std::make_unique<sim::FcSitl>(fcc, std::move(port), [clock_link] { return clock_link->now(); });
        run.setFlightController(fc_sitl.get());
        std::printf("SITL over MAVLink: an emulated %s on %s%s\n", fc_settings.autopilot == "px4" ? "PX4" : "ArduCopter",
                    where.c_str(), fcc.baud > 0 ? (", paced at " + std::to_string(fcc.baud) + " baud").c_str() : "");
      }
      std::printf("SITL over %s: waiting for voxplore-onboard's references (the vehicle hovers meanwhile)\n", lcm_url.c_str());
      std::fflush(stdout);
    }
    const bool tty = isatty(fileno(stderr)) != 0;
    double last_line_t = -1e9;
    const sim::ExplorationRunResult& r = run.run([&](const sim::RunProgress& p) {
      if (quiet) return;
      if (tty) {
        std::fprintf(stderr, "\r  t %7.1f s  explored %8.1f m³  coverage %5.1f %%  RTF %5.2f  %-10s", p.t_s,
                     p.explored_m3, 100.0 * p.coverage, p.real_time_factor, p.phase.c_str());
        if (p.phase == "done") std::fprintf(stderr, "\n");
      } else if (p.t_s - last_line_t >= 60.0 || p.phase == "done") {
        last_line_t = p.t_s;
        std::fprintf(stderr, "  t %7.1f s  explored %8.1f m³  coverage %5.1f %%  RTF %5.2f  %s\n", p.t_s,
                     p.explored_m3, 100.0 * p.coverage, p.real_time_factor, p.phase.c_str());
      }
    });
    if (fc_sitl) {
      const sim::FcSitl::Stats f = fc_sitl->stats();
      const double d = std::max(r.sim_duration_s, 1e-9);
      std::printf("flight controller: %s, %llu setpoints, %llu frames in (%llu bad checksums); bytes in %llu, out %llu; "
                  "UART busy %.1f %% in, %.1f %% out; %llu bytes overrun; %llu offboard losses\n",
                  fc_sitl->modeName().c_str(), static_cast<unsigned long long>(fc_sitl->setpointsReceived()),
                  static_cast<unsigned long long>(f.frames), static_cast<unsigned long long>(f.bad_checksums),
                  static_cast<unsigned long long>(f.bytes_in), static_cast<unsigned long long>(f.bytes_out),
                  100.0 * f.busy_in_s / d, 100.0 * f.busy_out_s / d, static_cast<unsigned long long>(f.rx_overruns),
                  static_cast<unsigned long long>(fc_sitl->offboardLosses()));
    }
    sim::writeRunOutputs(r, run.map(), out_dir, cfg.reconstruction && cfg.write_mesh ? &run.reconstruction() : nullptr,
                         cfg.mesh_cluster_m);
    if (!no_plot) plotRun(out_dir);
    if (viewer) std::printf("viewer: %s\n", viewer->finish(out_dir, r.sim_duration_s).c_str());

    std::printf("%s", sim::summaryJson(r).c_str());
    if (r.deterministic)
      std::printf("wall time %.1f s, real-time factor %.2f\n", r.wall_time_s, r.real_time_factor);
    std::printf("outputs in %s\n", out_dir.c_str());
    return r.collisions > 0 ? 3 : 0;
  } catch (const std::bad_alloc&) {
    // Grids are checked against the memory limit before they are allocated (checkRunMemory);
    // what is left is the surface-dependent part (reconstruction, ground truth) or the OS.
    std::fprintf(stderr, "error: out of memory (a reconstruction or ground truth too large for the memory limit? "
                         "try --no-reconstruction)\n");
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 2;
  }
}
