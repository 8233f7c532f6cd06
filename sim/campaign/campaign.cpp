#include "sim/campaign/campaign.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cerrno>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <thread>

#include "voxplore/core/atomic_file.hpp"
#include "voxplore/core/crc32.hpp"
#include "voxplore/core/error.hpp"

namespace voxplore::sim {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr const char* kRunFile = "campaign_run.json";
const std::set<std::string> kReserved = {"--scene", "--planner", "--seed", "--time-budget", "--out", "--serve",
                                         "--record", "--onboard", "--write-onboard-config", "--sysid-flight", "--list"};

std::string shellQuote(const std::string& s) {
  if (!s.empty() && s.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789-_./=:,+") == std::string::npos)
    return s;
  std::string o = "'";
  for (char c : s) o += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return o + "'";
}

std::string joinArgs(const std::vector<std::string>& args) {
  std::string o;
  for (const std::string& a : args) o += (o.empty() ? "" : " ") + shellQuote(a);
  return o;
}

std::string sceneNameOf(const std::string& scene) {
  const fs::path p(scene);
  return p.has_extension() && (p.extension() == ".yaml" || p.extension() == ".yml") ? p.stem().string() : scene;
}

std::string budgetText(double s) {
  char b[32];
  std::snprintf(b, sizeof b, "%.9g", s);
  return b;
}

bool validName(const std::string& s) {
  return !s.empty() && s.find_first_of("/\\ \t\n") == std::string::npos && s != "." && s != "..";
}

json readJsonFile(const fs::path& p) {
  std::ifstream f(p);
  if (!f) throw Error("campaign: cannot read " + p.string());
  json j = json::parse(f, nullptr, false);
  if (j.is_discarded()) throw FormatError("campaign: " + p.string() + " is not JSON");
  return j;
}

}  // namespace

void CampaignSpec::validate() const {
  if (planners.empty()) throw InvalidArgument("campaign: no planners");
  if (scenes.empty()) throw InvalidArgument("campaign: no scenes");
  if (seeds.empty()) throw InvalidArgument("campaign: no seeds");
  for (const std::string& p : planners)
    if (!validName(p)) throw InvalidArgument("campaign: planner '" + p + "' is not a name");
  std::set<std::string> names;
  for (const std::string& s : scenes) {
    const std::string n = sceneNameOf(s);
    if (!validName(n)) throw InvalidArgument("campaign: scene '" + s + "' does not name a folder");
    if (!names.insert(n).second) throw InvalidArgument("campaign: scene '" + n + "' twice");
  }
  if (std::set<std::string>(planners.begin(), planners.end()).size() != planners.size())
    throw InvalidArgument("campaign: a planner is listed twice");
  if (std::set<std::uint64_t>(seeds.begin(), seeds.end()).size() != seeds.size())
    throw InvalidArgument("campaign: a seed is listed twice");
  if (!std::isfinite(time_budget_s) || time_budget_s < 0.0 || time_budget_s > 1e6)
    throw InvalidArgument("campaign: time budget " + budgetText(time_budget_s) + " s outside [0, 1e6] (0: each scene's)");
  for (const std::string& a : run_args) {
    const std::string key = a.substr(0, a.find('='));
    if (kReserved.count(key)) throw InvalidArgument("campaign: run option " + key + " is set by the campaign itself");
  }
}

std::vector<std::uint64_t> parseSeeds(const std::string& text) {
  std::set<std::uint64_t> out;
  auto number = [&](const std::string& s) {
    if (s.empty() || s.size() > 19 || s.find_first_not_of("0123456789") != std::string::npos)
      throw InvalidArgument("campaign: seeds '" + text + "': '" + s + "' is not a seed (a whole number)");
    return static_cast<std::uint64_t>(std::stoull(s));
  };
  std::stringstream ss(text);
  for (std::string part; std::getline(ss, part, ',');) {
    const std::size_t dash = part.find('-');
    if (dash == std::string::npos) {
      out.insert(number(part));
    } else {
      const std::uint64_t a = number(part.substr(0, dash)), b = number(part.substr(dash + 1));
      if (b < a) throw InvalidArgument("campaign: seeds '" + text + "': range " + part + " runs backwards");
      if (b - a >= 100000) throw InvalidArgument("campaign: seeds '" + text + "': range " + part + " has more than 100000 seeds");
      for (std::uint64_t s = a; s <= b; ++s) out.insert(s);
    }
    if (out.size() > 100000) throw InvalidArgument("campaign: seeds '" + text + "': more than 100000 seeds");
  }
  if (out.empty()) throw InvalidArgument("campaign: seeds '" + text + "': none");
  return {out.begin(), out.end()};
}

std::vector<std::string> parseNameList(const std::string& text, const std::string& what) {
  std::vector<std::string> out;
  std::stringstream ss(text);
  for (std::string part; std::getline(ss, part, ',');) {
    if (part.empty()) throw InvalidArgument("campaign: " + what + " '" + text + "' has an empty item");
    out.push_back(part);
  }
  if (out.empty()) throw InvalidArgument("campaign: no " + what);
  return out;
}

CampaignSpec loadCampaignFile(const std::string& path) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::Exception& e) {
    throw FormatError("campaign file " + path + ": " + e.what());
  }
  if (!root.IsMap()) throw FormatError("campaign file " + path + ": not a map of settings");
  CampaignSpec s;
  auto list = [&](const char* key, std::vector<std::string>* out) {
    const YAML::Node n = root[key];
    if (!n) return;
    if (n.IsScalar()) {
      *out = parseNameList(n.as<std::string>(), key);
      return;
    }
    if (!n.IsSequence()) throw FormatError("campaign file " + path + ": " + key + " is not a list");
    for (const YAML::Node& v : n) {
      if (!v.IsScalar()) throw FormatError("campaign file " + path + ": " + key + " holds a non-text item");
      out->push_back(v.as<std::string>());
    }
  };
  for (const auto& kv : root) {
    const std::string k = kv.first.as<std::string>();
    if (k != "planners" && k != "scenes" && k != "seeds" && k != "time_budget_s" && k != "run_args")
      throw FormatError("campaign file " + path + ": unknown key '" + k +
                        "' (known: planners, scenes, seeds, time_budget_s, run_args)");
  }
  list("planners", &s.planners);
  list("scenes", &s.scenes);
  list("run_args", &s.run_args);
  if (const YAML::Node n = root["seeds"]) {
    if (n.IsScalar()) {
      s.seeds = parseSeeds(n.as<std::string>());
    } else if (n.IsSequence()) {
      std::string text;
      for (const YAML::Node& v : n) text += (text.empty() ? "" : ",") + v.as<std::string>();
      s.seeds = parseSeeds(text);
    } else {
      throw FormatError("campaign file " + path + ": seeds is neither a list nor a range text");
    }
  }
  if (const YAML::Node n = root["time_budget_s"]) {
    try {
      s.time_budget_s = n.as<double>();
    } catch (const YAML::Exception&) {
      throw FormatError("campaign file " + path + ": time_budget_s is not a number");
    }
  }
  s.validate();
  return s;
}

std::vector<CampaignRun> expandCampaign(const CampaignSpec& spec, const std::string& out_dir) {
  spec.validate();
  std::vector<CampaignRun> runs;
  for (const std::string& scene : spec.scenes)
    for (const std::string& planner : spec.planners)
      for (const std::uint64_t seed : spec.seeds) {
        CampaignRun r;
        r.index = runs.size();
        r.scene = sceneNameOf(scene);
        r.planner = planner;
        r.seed = seed;
        r.dir = (fs::path(out_dir) / r.scene / planner / ("s" + std::to_string(seed))).string();
        r.args = {"--scene", scene, "--planner", planner, "--seed", std::to_string(seed)};
        if (spec.time_budget_s > 0.0) {
          r.args.push_back("--time-budget");
          r.args.push_back(budgetText(spec.time_budget_s));
        }
        r.args.insert(r.args.end(), spec.run_args.begin(), spec.run_args.end());
        r.args.push_back("--quiet");
        r.settings = joinArgs(r.args);
        runs.push_back(std::move(r));
      }
  return runs;
}

std::string buildIdOf(const std::string& executable) {
  std::ifstream f(executable, std::ios::binary);
  if (!f) throw Error("campaign: cannot read the executable " + executable);
  std::uint32_t crc = 0;
  std::uint64_t n = 0;
  std::vector<char> buf(1 << 20);
  while (f) {
    f.read(buf.data(), static_cast<std::streamsize>(buf.size()));
    const std::size_t got = static_cast<std::size_t>(f.gcount());
    crc = crc32(buf.data(), got, crc);
    n += got;
  }
  char b[48];
  std::snprintf(b, sizeof b, "crc32 %08x, %llu bytes", crc, static_cast<unsigned long long>(n));
  return b;
}

const char* runStateName(RunState s) {
  switch (s) {
    case RunState::kPending: return "pending";
    case RunState::kDone: return "done";
    case RunState::kStale: return "stale";
    case RunState::kFailed: return "failed";
  }
  return "?";
}

RunState runState(const CampaignRun& run, const std::string& build) {
  const fs::path dir(run.dir);
  std::error_code ec;
  if (fs::exists(dir / kRunFile, ec) && fs::exists(dir / "summary.json", ec)) {
    try {
      const json j = readJsonFile(dir / kRunFile);
      if (j.value("settings", "") == run.settings && j.value("build", "") == build) return RunState::kDone;
    } catch (const std::exception&) {
      // unreadable: run it again
    }
    return RunState::kStale;
  }
  if (fs::exists(fs::path(run.dir + ".failed"), ec)) return RunState::kFailed;
  return RunState::kPending;
}

void writeCampaignFile(const CampaignFile& c) {
  json runs = json::array();
  for (const CampaignRun& r : c.runs)
    runs.push_back({{"index", r.index}, {"scene", r.scene}, {"planner", r.planner}, {"seed", r.seed}, {"dir", r.dir},
                    {"args", r.args}, {"settings", r.settings}});
  const json j = {{"version", 1},
                  {"out_dir", c.out_dir},
                  {"executable", c.executable},
                  {"build", c.build},
                  {"spec",
                   {{"planners", c.spec.planners},
                    {"scenes", c.spec.scenes},
                    {"seeds", c.spec.seeds},
                    {"time_budget_s", c.spec.time_budget_s},
                    {"run_args", c.spec.run_args}}},
                  {"runs", runs}};
  fs::create_directories(c.out_dir);
  writeFileAtomically((fs::path(c.out_dir) / "campaign.json").string(), j.dump(1) + "\n");
}

CampaignLock::CampaignLock(const std::string& out_dir) {
  std::error_code ec;
  fs::create_directories(out_dir, ec);
  const std::string path = (fs::path(out_dir) / "campaign.lock").string();
  fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0) throw Error("campaign: cannot open " + path + ": " + std::strerror(errno));
  if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
    const int err = errno;
    char buf[32] = {};
    const ssize_t n = ::pread(fd_, buf, sizeof buf - 1, 0);
    std::string holder = n > 0 ? std::string(buf, static_cast<std::size_t>(n)) : std::string();
    while (!holder.empty() && (holder.back() == '\n' || holder.back() == ' ')) holder.pop_back();
    ::close(fd_);
    fd_ = -1;
    if (err == EWOULDBLOCK)
      throw Error("campaign: another campaign process" + (holder.empty() ? std::string() : " (pid " + holder + ")") +
                  " works on " + out_dir + "; wait for it or stop it first ('campaign status' reads the folder meanwhile)");
    throw Error("campaign: cannot lock " + path + ": " + std::strerror(err));
  }
  const std::string pid = std::to_string(::getpid()) + "\n";
  // A pid not written costs only a second process's message its pid: the lock holds anyway.
  const bool pid_written = ::ftruncate(fd_, 0) == 0 && ::pwrite(fd_, pid.data(), pid.size(), 0) == static_cast<ssize_t>(pid.size());
  (void)pid_written;
}

CampaignLock::~CampaignLock() {
  if (fd_ >= 0) ::close(fd_);  // releases the flock
}

CampaignFile readCampaignFile(const std::string& out_dir) {
  const fs::path p = fs::path(out_dir) / "campaign.json";
  const json j = readJsonFile(p);
  CampaignFile c;
  try {
    if (j.at("version").get<int>() != 1) throw FormatError("campaign: " + p.string() + ": version is not 1");
    c.out_dir = j.at("out_dir").get<std::string>();
    c.executable = j.at("executable").get<std::string>();
    c.build = j.at("build").get<std::string>();
    const json& s = j.at("spec");
    c.spec.planners = s.at("planners").get<std::vector<std::string>>();
    c.spec.scenes = s.at("scenes").get<std::vector<std::string>>();
    c.spec.seeds = s.at("seeds").get<std::vector<std::uint64_t>>();
    c.spec.time_budget_s = s.at("time_budget_s").get<double>();
    c.spec.run_args = s.at("run_args").get<std::vector<std::string>>();
    for (const json& r : j.at("runs")) {
      CampaignRun run;
      run.index = r.at("index").get<std::size_t>();
      run.scene = r.at("scene").get<std::string>();
      run.planner = r.at("planner").get<std::string>();
      run.seed = r.at("seed").get<std::uint64_t>();
      run.dir = r.at("dir").get<std::string>();
      run.args = r.at("args").get<std::vector<std::string>>();
      run.settings = r.at("settings").get<std::string>();
      if (run.index != c.runs.size()) throw FormatError("campaign: " + p.string() + ": run indexes are not 0, 1, 2, ...");
      c.runs.push_back(std::move(run));
    }
  } catch (const json::exception& e) {
    throw FormatError("campaign: " + p.string() + ": " + e.what());
  }
  return c;
}

RunOutcome runCampaignRun(const CampaignRun& run, const std::string& executable, const std::string& build) {
  RunOutcome out;
  const fs::path dir(run.dir);
  const fs::path parent = dir.parent_path();
  fs::create_directories(parent);
  const std::string base = dir.filename().string();
  // What an interrupted earlier attempt left.
  for (const auto& e : fs::directory_iterator(parent))
    if (e.path().filename().string().rfind("." + base + ".tmp-", 0) == 0) fs::remove_all(e.path());
  const auto t0 = std::chrono::steady_clock::now();
  fs::path tmp;
  for (int attempt = 1; attempt <= 2; ++attempt) {
    out.attempts = attempt;
    tmp = parent / ("." + base + ".tmp-" + std::to_string(::getpid()) + "-" + std::to_string(attempt));
    fs::remove_all(tmp);
    fs::create_directories(tmp);
    std::vector<std::string> args = run.args;
    args.push_back("--out");
    args.push_back(tmp.string());
    std::vector<char*> argv;
    argv.push_back(const_cast<char*>(executable.c_str()));
    for (std::string& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    const std::string log = (tmp / "run.log").string();
    const pid_t parent = ::getpid();
    const pid_t pid = ::fork();
    if (pid < 0) throw Error(std::string("campaign: cannot start a run: ") + std::strerror(errno));
    if (pid == 0) {
      // The child: only async-signal-safe calls until exec. It dies with the campaign (a
      // campaign killed leaves no run going on in its folder).
      ::prctl(PR_SET_PDEATHSIG, SIGKILL);
      if (::getppid() != parent) ::_exit(126);
      const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      if (fd >= 0) {
        ::dup2(fd, 1);
        ::dup2(fd, 2);
        ::close(fd);
      }
      ::execv(executable.c_str(), argv.data());
      ::_exit(127);
    }
    int status = 0;
    while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
    }
    out.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : WIFSIGNALED(status) ? -WTERMSIG(status) : -1;
    const bool complete = fs::exists(tmp / "summary.json");
    if ((out.exit_code == 0 || out.exit_code == 3) && complete) {
      out.ok = true;
      out.collision = out.exit_code == 3;
      break;
    }
    out.why = out.exit_code < 0 ? "killed by signal " + std::to_string(-out.exit_code)
              : out.exit_code == 127 ? "cannot execute " + executable
              : (out.exit_code == 0 || out.exit_code == 3) ? "exit code " + std::to_string(out.exit_code) + " without summary.json"
                                                          : "exit code " + std::to_string(out.exit_code);
    // Bad input (2) and a program that cannot start fail the same way twice: no retry.
    if (out.exit_code == 2 || out.exit_code == 127) break;
    if (attempt == 1) fs::remove_all(tmp);
  }
  out.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const json record = {{"scene", run.scene},        {"planner", run.planner},  {"seed", run.seed},
                       {"settings", run.settings},  {"build", build},          {"exit_code", out.exit_code},
                       {"attempts", out.attempts},  {"collision", out.collision}, {"wall_s", out.wall_s},
                       {"why", out.why}};
  writeFileAtomically((tmp / kRunFile).string(), record.dump(1) + "\n");
  const fs::path failed = run.dir + ".failed";
  if (!out.ok) {
    fs::remove_all(failed);
    fs::rename(tmp, failed);
    return out;
  }
  // Into place: a stale folder is moved aside first, then removed.
  fs::remove_all(failed);
  if (fs::exists(dir)) {
    const fs::path old = parent / ("." + base + ".old-" + std::to_string(::getpid()));
    fs::remove_all(old);
    fs::rename(dir, old);
    fs::rename(tmp, dir);
    fs::remove_all(old);
  } else {
    fs::rename(tmp, dir);
  }
  return out;
}

std::vector<RunOutcome> runCampaignLocal(const CampaignFile& c, int jobs,
                                         const std::function<void(const CampaignProgress&)>& progress) {
  if (jobs < 1 || jobs > 1024) throw InvalidArgument("campaign: --jobs " + std::to_string(jobs) + " outside [1, 1024]");
  std::vector<RunOutcome> outcomes(c.runs.size());
  std::vector<std::size_t> todo;
  CampaignProgress p;
  p.total = c.runs.size();
  for (const CampaignRun& r : c.runs) {
    if (runState(r, c.build) == RunState::kDone) {
      outcomes[r.index].ok = true;
      ++p.skipped;
    } else {
      todo.push_back(r.index);
    }
  }
  std::mutex m;
  std::atomic<std::size_t> next{0};
  double run_wall_sum = 0.0;
  std::size_t finished = 0;
  const auto t0 = std::chrono::steady_clock::now();
  auto report = [&] {
    p.elapsed_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const std::size_t left = todo.size() - finished;
    p.eta_s = finished > 0 ? run_wall_sum / static_cast<double>(finished) * std::ceil(static_cast<double>(left) / jobs) : -1.0;
    if (progress) progress(p);
  };
  auto worker = [&] {
    for (;;) {
      const std::size_t k = next.fetch_add(1);
      if (k >= todo.size()) return;
      const CampaignRun& r = c.runs[todo[k]];
      {
        std::lock_guard<std::mutex> lk(m);
        ++p.running;
        report();
      }
      RunOutcome o;
      try {
        o = runCampaignRun(r, c.executable, c.build);
      } catch (const std::exception& e) {
        o.why = e.what();
      }
      std::lock_guard<std::mutex> lk(m);
      outcomes[r.index] = o;
      --p.running;
      ++finished;
      run_wall_sum += o.wall_s;
      if (o.ok) ++p.done;
      else ++p.failed;
      report();
    }
  };
  std::vector<std::thread> pool;
  for (int i = 0; i < std::min<int>(jobs, static_cast<int>(todo.size())); ++i) pool.emplace_back(worker);
  for (std::thread& t : pool) t.join();
  if (todo.empty()) report();
  return outcomes;
}

namespace {

/// "0,3,5-9": the indexes as Slurm's --array ranges.
std::string arrayRanges(const std::vector<std::size_t>& idx) {
  std::string o;
  for (std::size_t i = 0; i < idx.size();) {
    std::size_t j = i;
    while (j + 1 < idx.size() && idx[j + 1] == idx[j] + 1) ++j;
    o += (o.empty() ? "" : ",") + std::to_string(idx[i]) + (j > i ? "-" + std::to_string(idx[j]) : "");
    i = j + 1;
  }
  return o;
}

}  // namespace

std::string writeSlurmScript(const CampaignFile& c, const SlurmOptions& o) {
  if (o.cpus_per_task < 1 || o.cpus_per_task > 1024) throw InvalidArgument("campaign: Slurm cpus per task outside [1, 1024]");
  if (o.mem_mb < 64) throw InvalidArgument("campaign: Slurm memory below 64 MB");
  if (o.throttle < 0) throw InvalidArgument("campaign: --slurm-throttle below 0");
  if (o.partition.find_first_of(" \t\n'\"") != std::string::npos || o.time_limit.find_first_of(" \t\n'\"") != std::string::npos)
    throw InvalidArgument("campaign: the Slurm partition and time limit are single words");
  std::vector<std::size_t> pending;
  for (const CampaignRun& r : c.runs)
    if (runState(r, c.build) != RunState::kDone) pending.push_back(r.index);
  if (pending.empty()) return {};
  const fs::path dir = fs::absolute(c.out_dir);
  fs::create_directories(dir / "logs");
  std::string s = "#!/bin/bash\n# voxplore campaign: one array task per run (campaign.json); written by voxplore-sim campaign.\n";
  s += "#SBATCH --job-name=voxplore-campaign\n";
  s += "#SBATCH --array=" + arrayRanges(pending) + (o.throttle > 0 ? "%" + std::to_string(o.throttle) : "") + "\n";
  s += "#SBATCH --ntasks=1\n#SBATCH --cpus-per-task=" + std::to_string(o.cpus_per_task) + "\n";
  s += "#SBATCH --mem=" + std::to_string(o.mem_mb) + "M\n";
  if (!o.partition.empty()) s += "#SBATCH --partition=" + o.partition + "\n";
  if (!o.time_limit.empty()) s += "#SBATCH --time=" + o.time_limit + "\n";
  s += "#SBATCH --output=" + (dir / "logs" / "task-%a.out").string() + "\n";
  s += "#SBATCH --error=" + (dir / "logs" / "task-%a.err").string() + "\n";
  s += "exec " + shellQuote(fs::absolute(c.executable).string()) + " campaign task --out " + shellQuote(dir.string()) +
       " --index \"$SLURM_ARRAY_TASK_ID\"\n";
  const std::string path = (dir / "campaign.sbatch").string();
  writeFileAtomically(path, s);
  fs::permissions(path, fs::perms::owner_exec | fs::perms::group_exec, fs::perm_options::add);
  return path;
}

std::string campaignStatus(const CampaignFile& c) {
  std::string o = "| scene | planner | seed | state | exit | attempts | coverage | collisions | wall s |\n|---|---|---|---|---|---|---|---|---|\n";
  std::size_t n[4] = {0, 0, 0, 0};
  for (const CampaignRun& r : c.runs) {
    const RunState st = runState(r, c.build);
    ++n[static_cast<int>(st)];
    std::string exit = "–", attempts = "–", coverage = "–", collisions = "–", wall = "–";
    const fs::path rec = st == RunState::kFailed ? fs::path(r.dir + ".failed") / kRunFile : fs::path(r.dir) / kRunFile;
    try {
      if (fs::exists(rec)) {
        const json j = readJsonFile(rec);
        exit = std::to_string(j.value("exit_code", -1));
        attempts = std::to_string(j.value("attempts", 0));
        char b[32];
        std::snprintf(b, sizeof b, "%.0f", j.value("wall_s", 0.0));
        wall = b;
      }
      if (st == RunState::kDone) {
        const json s = readJsonFile(fs::path(r.dir) / "summary.json");
        char b[32];
        std::snprintf(b, sizeof b, "%.2f %%", 100.0 * s.value("coverage", 0.0));
        coverage = b;
        collisions = std::to_string(s.value("collisions", 0));
      }
    } catch (const std::exception&) {
      // a record that cannot be read shows as "–"
    }
    o += "| " + r.scene + " | " + r.planner + " | " + std::to_string(r.seed) + " | " + runStateName(st) + " | " + exit + " | " +
         attempts + " | " + coverage + " | " + collisions + " | " + wall + " |\n";
  }
  o += "\n" + std::to_string(c.runs.size()) + " runs: " + std::to_string(n[1]) + " done, " + std::to_string(n[0]) + " pending, " +
       std::to_string(n[2]) + " stale, " + std::to_string(n[3]) + " failed\n";
  return o;
}

}  // namespace voxplore::sim
