#include "sim/eval/report.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <tuple>
#include <type_traits>

#include "sim/eval/report_figures.hpp"
#include "sim/eval/report_html.hpp"
#include "voxplore/core/atomic_file.hpp"
#include "voxplore/core/error.hpp"

namespace voxplore::sim {

namespace {

namespace fs = std::filesystem;
using Series = std::vector<std::pair<double, double>>;

/// The first two columns of a CSV file with a header line; times must not go backwards.
Series readTwoColumns(const fs::path& p, const std::string& first, const std::string& second) {
  std::ifstream f(p);
  if (!f) throw FormatError(p.string() + ": cannot open");
  std::string line;
  if (!std::getline(f, line) || line.rfind(first + "," + second, 0) != 0)
    throw FormatError(p.string() + ":1: expected a header starting with '" + first + "," + second + "'");
  Series rows;
  std::size_t n = 1;
  while (std::getline(f, line)) {
    ++n;
    if (line.empty()) continue;
    std::istringstream is(line);
    double a = 0.0, b = 0.0;
    char comma = 0;
    if (!(is >> a >> comma >> b) || comma != ',' || !std::isfinite(a) || !std::isfinite(b))
      throw FormatError(p.string() + ":" + std::to_string(n) + ": expected two numbers");
    if (!rows.empty() && a < rows.back().first)
      throw FormatError(p.string() + ":" + std::to_string(n) + ": " + first + " goes backwards (" + std::to_string(a) +
                        " after " + std::to_string(rows.back().first) + ")");
    rows.emplace_back(a, b);
  }
  return rows;
}

std::string fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

/// Seconds: whole numbers without decimals (the plateau), else one decimal.
std::string seconds(double s) { return std::abs(s - std::round(s)) < 1e-9 ? fmt("%.0f", s) : fmt("%.1f", s); }

ReportCell text(const std::string& s) { return ReportCell{s, std::nullopt, {}}; }
ReportCell number(const std::string& s, double v) { return ReportCell{s, v, {}}; }
const ReportCell kNone{"–", std::nullopt, {}};

std::string csvField(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string o = "\"";
  for (char c : s) o += c == '"' ? std::string("\"\"") : std::string(1, c);
  return o + "\"";
}

/// The first time the mean of the series reaches `fraction` of its final value. Between the
/// union of their sample times every series is linear, so the mean is too and the crossing
/// is exact.
double firstReach(const std::vector<const Series*>& runs, double fraction) {
  std::vector<double> times;
  for (const Series* s : runs)
    for (const auto& [t, v] : *s) times.push_back(t);
  if (times.empty()) return 0.0;
  std::sort(times.begin(), times.end());
  times.erase(std::unique(times.begin(), times.end()), times.end());
  const auto mean = [&](double t) {
    double sum = 0.0;
    for (const Series* s : runs) sum += curveValueAt(*s, t);
    return sum / static_cast<double>(runs.size());
  };
  const double goal = fraction * mean(times.back());
  const double tol = 1e-9 * std::abs(goal);
  double t0 = times.front(), m0 = mean(t0);
  if (m0 >= goal - tol) return t0;
  for (std::size_t i = 1; i < times.size(); ++i) {
    const double t1 = times[i], m1 = mean(t1);
    if (m1 >= goal - tol) return m1 > m0 ? t0 + (goal - m0) / (m1 - m0) * (t1 - t0) : t1;
    t0 = t1;
    m0 = m1;
  }
  return times.back();
}

/// Ranks of the values (1 = best), ties sharing the better rank.
std::map<std::string, double> ranks(const std::map<std::string, double>& v, bool higher_is_better) {
  std::map<std::string, double> r;
  for (const auto& [k, x] : v) {
    int better = 0;
    for (const auto& [k2, y] : v) better += higher_is_better ? (y > x) : (y < x);
    r[k] = 1.0 + better;
  }
  return r;
}

/// Runs that reached a coverage level, of those whose summary records it.
struct Reach {
  std::size_t recorded = 0, reached = 0;
  double sum_s = 0.0;
  void add(const RunRecord& r, const std::optional<double>& t) {
    if (!r.coverage_times) return;
    ++recorded;
    if (t) {
      ++reached;
      sum_s += *t;
    }
  }
  ReportCell cell() const {
    if (recorded == 0) return kNone;
    const std::string of = " (" + std::to_string(reached) + "/" + std::to_string(recorded) + ")";
    if (reached == 0) return text("never" + of);
    const double mean = sum_s / static_cast<double>(reached);
    return number(fmt("%.1f", mean) + of, mean);
  }
  std::string csv() const {
    if (recorded == 0) return ",,";
    return (reached ? fmt("%.3f", sum_s / static_cast<double>(reached)) : std::string()) + "," + std::to_string(reached) +
           "," + std::to_string(recorded);
  }
};

/// Per (scene, planner).
struct Cell {
  std::vector<const RunRecord*> runs;
  std::size_t scored = 0, collided = 0;
  double fscore = 0.0, rmse = 0.0, final_m3 = 0.0, plateau_m3 = 0.0;
  double coverage_mean = 0.0, coverage_min = 0.0;
  Reach t90, t95, t99;
};

/// The run folder as a path relative to the report folder ("" report folder: as given).
std::string relativeDir(const std::string& run_dir, const std::string& report_dir) {
  std::string s;
  if (report_dir.empty()) {
    s = fs::path(run_dir).lexically_normal().generic_string();
  } else {
    std::error_code ec;
    fs::path a = fs::weakly_canonical(fs::absolute(run_dir), ec);
    if (ec) a = fs::absolute(run_dir).lexically_normal();
    fs::path b = fs::weakly_canonical(fs::absolute(report_dir), ec);
    if (ec) b = fs::absolute(report_dir).lexically_normal();
    const fs::path r = a.lexically_relative(b);
    s = (r.empty() ? a : r).generic_string();
  }
  while (s.size() > 1 && s.back() == '/') s.pop_back();
  return s.empty() ? "." : s;
}

/// A relative path as a URL path: every byte but unreserved characters and '/' %-encoded.
std::string hrefOf(const std::string& path) {
  std::string o;
  for (unsigned char c : path) {
    if (std::isalnum(c) || c == '-' || c == '.' || c == '_' || c == '~' || c == '/') {
      o += static_cast<char>(c);
    } else {
      char b[4];
      std::snprintf(b, sizeof b, "%%%02X", c);
      o += b;
    }
  }
  return o;
}

std::string percent(double fraction) { return fmt("%.1f", 100.0 * fraction); }

}  // namespace

double curveValueAt(const std::vector<std::pair<double, double>>& s, double t) {
  if (s.empty()) return 0.0;
  if (t <= s.front().first) return s.front().second;
  if (t >= s.back().first) return s.back().second;
  const auto b = std::upper_bound(s.begin(), s.end(), t, [](double x, const std::pair<double, double>& p) { return x < p.first; });
  const auto a = b - 1;
  if (b->first <= a->first) return b->second;
  return a->second + (b->second - a->second) * (t - a->first) / (b->first - a->first);
}

RunRecord loadRunRecord(const std::string& dir) {
  const fs::path d(dir);
  const fs::path summary = d / "summary.json";
  const std::string where = summary.string();
  YAML::Node s;
  try {
    s = YAML::LoadFile(where);  // JSON is YAML
  } catch (const YAML::BadFile&) {
    throw FormatError(where + ": cannot open (is " + dir + " a voxplore-sim output folder?)");
  } catch (const YAML::Exception& e) {
    throw FormatError(where + ":" + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
  if (!s.IsMap()) throw FormatError(where + ": expected a JSON object");
  const auto get = [&](const YAML::Node& n, const std::string& key, auto value) {
    try {
      return n.as<decltype(value)>();
    } catch (const YAML::Exception&) {
      const std::string got = n.IsScalar() ? "'" + n.Scalar() + "'" : n.IsNull() ? "null" : "a list or object";
      throw FormatError(where + ": key '" + key + "': expected " +
                        (std::is_same_v<decltype(value), std::string> ? "a string" : "a number") + ", got " + got);
    }
  };
  RunRecord r;
  r.dir = dir;
  for (const char* key : {"scene", "planner", "seed", "explored_m3", "coverage"})
    if (!s[key]) throw FormatError(where + ": missing key '" + key + "'");
  r.scene = get(s["scene"], "scene", std::string());
  r.planner = get(s["planner"], "planner", std::string());
  r.seed = get(s["seed"], "seed", 0ULL);
  r.explored_m3 = get(s["explored_m3"], "explored_m3", 0.0);
  r.coverage = get(s["coverage"], "coverage", 0.0);
  if (s["end_reason"]) r.end_reason = get(s["end_reason"], "end_reason", std::string());
  if (s["collisions"]) r.collisions = get(s["collisions"], "collisions", 0ULL);
  const char* const time_keys[] = {"time_to_90_s", "time_to_95_s", "time_to_99_s"};
  std::optional<double>* const times[] = {&r.t90_s, &r.t95_s, &r.t99_s};
  for (int i = 0; i < 3; ++i) {
    const YAML::Node n = s[time_keys[i]];
    if (!n) continue;
    r.coverage_times = true;
    if (!n.IsNull()) *times[i] = get(n, time_keys[i], 0.0);
  }
  if (const YAML::Node rec = s["reconstruction"]) {
    for (const char* key : {"fscore", "rmse_m"})
      if (!rec[key]) throw FormatError(where + ": missing key 'reconstruction." + key + "'");
    // null: a score that is not a number (nothing reconstructed), a run not scored.
    r.scored = !rec["fscore"].IsNull() && !rec["rmse_m"].IsNull();
    if (r.scored) {
      r.fscore = get(rec["fscore"], "reconstruction.fscore", 0.0);
      r.rmse_m = get(rec["rmse_m"], "reconstruction.rmse_m", 0.0);
    }
  }
  r.volume = readTwoColumns(d / "volume.csv", "t_s", "explored_m3");
  if (fs::exists(d / "recall.csv")) r.recall = readTwoColumns(d / "recall.csv", "t_s", "recall");
  if (s["sim_duration_s"]) r.sim_duration_s = get(s["sim_duration_s"], "sim_duration_s", 0.0);
  else if (!r.volume.empty()) r.sim_duration_s = r.volume.back().first;
  for (const char* f : {"summary.json", "timing.json", "volume.csv", "iterations.csv", "trajectory.csv", "recall.csv",
                        "map.vxm", "occupied.ply", "reconstruction.ply", "volume.png", "viewer.json", "run.mcap",
                        "run.log", "campaign_run.json"})
    if (fs::is_regular_file(d / f)) r.files.push_back(f);
  return r;
}

std::string markdownOf(const ReportTable& t) {
  const auto cell = [](const ReportCell& c) {
    std::string s;
    if (!c.links.empty()) {
      for (const auto& [label, href] : c.links) {
        std::string h;
        for (char ch : href) h += ch == '(' ? "%28" : ch == ')' ? "%29" : std::string(1, ch);
        s += (s.empty() ? "" : " ") + ("[" + label + "](" + h + ")");
      }
      return s;
    }
    for (char ch : c.text) s += ch == '|' ? std::string("\\|") : ch == '\n' ? std::string(" ") : std::string(1, ch);
    return s;
  };
  std::ostringstream o;
  o << "|";
  for (const std::string& h : t.header) o << " " << cell(text(h)) << " |";
  o << "\n|";
  for (std::size_t i = 0; i < t.header.size(); ++i) o << "---|";
  o << "\n";
  for (const auto* rows : {&t.rows, &t.footer})
    for (const auto& row : *rows) {
      o << "|";
      for (const ReportCell& c : row) o << " " << cell(c) << " |";
      o << "\n";
    }
  return o.str();
}

ReportTables buildReport(const std::vector<RunRecord>& runs, const ReportOptions& opt) {
  if (runs.empty()) throw InvalidArgument("report: no runs");
  if (!(opt.plateau_fraction > 0.0 && opt.plateau_fraction <= 1.0))
    throw InvalidArgument("report: plateau_fraction = " + fmt("%g", opt.plateau_fraction) + " is out of range; allowed: (0, 1]");
  if (!(opt.plateau_step_s > 0.0 && std::isfinite(opt.plateau_step_s)))
    throw InvalidArgument("report: plateau_step_s = " + fmt("%g", opt.plateau_step_s) + " is out of range; allowed: > 0 s");
  if (opt.curve_intervals < 10 || opt.curve_intervals > 100000)
    throw InvalidArgument("report: curve_intervals = " + std::to_string(opt.curve_intervals) +
                          " is out of range; allowed: [10, 100000]");
  ReportTables t;
  t.runs = runs.size();
  std::set<std::string> scene_set, planner_set;
  std::map<std::pair<std::string, std::string>, Cell> cells;  // (scene, planner)
  for (const RunRecord& r : runs) {
    scene_set.insert(r.scene);
    planner_set.insert(r.planner);
    Cell& c = cells[{r.scene, r.planner}];
    c.runs.push_back(&r);
    c.final_m3 += r.explored_m3;
    c.coverage_mean += r.coverage;
    c.coverage_min = c.runs.size() == 1 ? r.coverage : std::min(c.coverage_min, r.coverage);
    c.collided += r.collisions > 0 || r.end_reason == "collision";
    c.t90.add(r, r.t90_s);
    c.t95.add(r, r.t95_s);
    c.t99.add(r, r.t99_s);
    if (r.scored) {
      ++c.scored;
      c.fscore += r.fscore;
      c.rmse += r.rmse_m;
    }
  }
  const std::vector<std::string> scenes(scene_set.begin(), scene_set.end()), planners(planner_set.begin(), planner_set.end());
  t.scenes = scenes;
  t.planners = planners;
  for (auto& [k, c] : cells) {
    const double n = static_cast<double>(c.runs.size());
    c.final_m3 /= n;
    c.coverage_mean /= n;
    if (c.scored) {
      c.fscore /= static_cast<double>(c.scored);
      c.rmse /= static_cast<double>(c.scored);
    }
  }
  const auto volumes = [](const Cell& c) {
    std::vector<const Series*> v;
    for (const RunRecord* r : c.runs) v.push_back(&r->volume);
    return v;
  };

  // The plateau of each scene (thesis Table 4.1's "Plateau (s)") and the volumes read there.
  std::map<std::string, double> best;  // per scene, at its plateau
  std::map<std::string, int> methods;  // per scene: a scene one method ran on is 100 % by construction
  for (const std::string& s : scenes) {
    double latest = 0.0;
    for (const std::string& p : planners)
      if (const auto it = cells.find({s, p}); it != cells.end())
        latest = std::max(latest, firstReach(volumes(it->second), opt.plateau_fraction));
    const double plateau = std::max(0.0, std::ceil(latest / opt.plateau_step_s - 1e-9) * opt.plateau_step_s);
    t.plateau_s[s] = plateau;
    for (const std::string& p : planners)
      if (const auto it = cells.find({s, p}); it != cells.end()) {
        Cell& c = it->second;
        for (const Series* v : volumes(c)) c.plateau_m3 += curveValueAt(*v, plateau);
        c.plateau_m3 /= static_cast<double>(c.runs.size());
        best[s] = std::max(best[s], c.plateau_m3);
        ++methods[s];
      }
  }
  const auto pct = [&](const std::string& s, const Cell& c) { return best[s] > 0.0 ? 100.0 * c.plateau_m3 / best[s] : 0.0; };

  // Table 4.1: scenes down, per method the completeness and the coverage across.
  bool flagged = false;
  {
    ReportTable& tb = t.completeness;
    tb.id = "completeness";
    tb.header = {"scene", "plateau (s)"};
    for (const std::string& p : planners) {
      tb.header.push_back(p + " % of best");
      tb.header.push_back(p + " coverage %");
    }
    std::map<std::string, double> pct_sum, cov_sum, cov_min, rank_sum;
    std::map<std::string, int> n;
    for (const std::string& s : scenes) {
      std::vector<ReportCell> row = {text(s), number(seconds(t.plateau_s[s]), t.plateau_s[s])};
      std::map<std::string, double> of_best;
      for (const std::string& p : planners) {
        const auto it = cells.find({s, p});
        if (it == cells.end()) {
          row.push_back(kNone);
          row.push_back(kNone);
          continue;
        }
        const Cell& c = it->second;
        const double v = pct(s, c);
        const bool alone = methods[s] == 1;
        flagged = flagged || alone;
        row.push_back(number(fmt("%.1f", v) + (alone ? "*" : ""), v));
        row.push_back(number(percent(c.coverage_mean) + " (min " + percent(c.coverage_min) + ")", 100.0 * c.coverage_mean));
        of_best[p] = v;
        pct_sum[p] += v;
        cov_sum[p] += c.coverage_mean;
        cov_min[p] = n[p] == 0 ? c.coverage_min : std::min(cov_min[p], c.coverage_min);
        ++n[p];
      }
      for (const auto& [p, r] : ranks(of_best, true)) rank_sum[p] += r;
      tb.rows.push_back(row);
    }
    std::vector<ReportCell> mean = {text("mean"), text("")}, rank = {text("mean rank"), text("")};
    for (const std::string& p : planners) {
      if (n[p] == 0) {
        mean.insert(mean.end(), {kNone, kNone});
        rank.insert(rank.end(), {kNone, text("")});
        continue;
      }
      const double k = n[p];
      mean.push_back(number(fmt("%.1f", pct_sum[p] / k), pct_sum[p] / k));
      mean.push_back(number(percent(cov_sum[p] / k) + " (min " + percent(cov_min[p]) + ")", 100.0 * cov_sum[p] / k));
      rank.push_back(number(fmt("%.2f", rank_sum[p] / k), rank_sum[p] / k));
      rank.push_back(text(""));
    }
    tb.footer = {mean, rank};
  }
  std::string md = markdownOf(t.completeness);
  if (planners.size() == 1) {
    t.warnings.push_back("Table 4.1 compares methods, and these runs are of one method (" + planners.front() +
                         "): its completeness is 100 % of itself by construction; the plateau volumes are in "
                         "completeness.csv");
    md += "\n*Only one method ran on this scene: 100 % of itself by construction, not a result. These runs are of "
          "one method, so Table 4.1 compares nothing; the plateau volumes (m³) are in completeness.csv.*\n";
  } else if (flagged) {
    t.warnings.push_back("Table 4.1: some scenes were run by one method only; their 100 % is by construction");
    md += "\n*Only one method ran on this scene: 100 % of itself by construction, not a result.*\n";
  }
  t.completeness_md = md;

  // Table 4.1 in detail, and its CSV.
  {
    ReportTable& tb = t.completeness_detail;
    tb.id = "completeness-detail";
    tb.header = {"scene", "method", "runs", "collided runs", "plateau (s)", "explored at plateau (m³)", "% of best",
                 "final explored (m³)", "coverage mean (%)", "coverage min (%)", "to 90 % coverage (s)",
                 "to 95 % coverage (s)", "to 99 % coverage (s)"};
    std::ostringstream csv;
    csv << "scene,planner,runs,collided_runs,plateau_s,plateau_m3,completeness_pct,final_m3,coverage_mean_pct,"
           "coverage_min_pct,t90_mean_s,t90_reached,t90_recorded,t95_mean_s,t95_reached,t95_recorded,t99_mean_s,"
           "t99_reached,t99_recorded,methods_on_scene\n";
    for (const auto& [k, c] : cells) {
      const double plateau = t.plateau_s[k.first], v = pct(k.first, c);
      tb.rows.push_back({text(k.first), text(k.second), number(std::to_string(c.runs.size()), static_cast<double>(c.runs.size())),
                         number(std::to_string(c.collided), static_cast<double>(c.collided)), number(seconds(plateau), plateau),
                         number(fmt("%.1f", c.plateau_m3), c.plateau_m3), number(fmt("%.1f", v), v),
                         number(fmt("%.1f", c.final_m3), c.final_m3), number(percent(c.coverage_mean), 100.0 * c.coverage_mean),
                         number(percent(c.coverage_min), 100.0 * c.coverage_min), c.t90.cell(), c.t95.cell(), c.t99.cell()});
      csv << csvField(k.first) << "," << csvField(k.second) << "," << c.runs.size() << "," << c.collided << ","
          << fmt("%g", plateau) << "," << fmt("%.3f", c.plateau_m3) << "," << fmt("%.3f", v) << ","
          << fmt("%.3f", c.final_m3) << "," << fmt("%.3f", 100.0 * c.coverage_mean) << ","
          << fmt("%.3f", 100.0 * c.coverage_min) << "," << c.t90.csv() << "," << c.t95.csv() << "," << c.t99.csv() << ","
          << methods[k.first] << "\n";
    }
    t.completeness_detail_md = markdownOf(tb);
    t.completeness_csv = csv.str();
  }

  // Table 4.2: F-score and RMSE per scene, mean and mean rank.
  std::map<std::string, std::map<std::string, double>> f_rank, e_rank;  // scene → planner → rank
  for (const std::string& s : scenes) {
    std::map<std::string, double> f, e;
    for (const std::string& p : planners) {
      const auto it = cells.find({s, p});
      if (it != cells.end() && it->second.scored) {
        f[p] = it->second.fscore;
        e[p] = it->second.rmse;
      }
    }
    f_rank[s] = ranks(f, true);
    e_rank[s] = ranks(e, false);
  }
  {
    ReportTable& tb = t.reconstruction;
    tb.id = "reconstruction";
    tb.header = {"method"};
    for (const std::string& s : scenes) {
      tb.header.push_back(s + " F");
      tb.header.push_back(s + " RMSE (cm)");
    }
    for (const char* h : {"mean F", "mean rank F", "mean RMSE (cm)", "mean rank RMSE"}) tb.header.push_back(h);
    for (const std::string& p : planners) {
      std::vector<ReportCell> row = {text(p)};
      double fs_sum = 0.0, fr_sum = 0.0, e_sum = 0.0, er_sum = 0.0;
      int n = 0;
      for (const std::string& s : scenes) {
        const auto it = cells.find({s, p});
        if (it == cells.end() || !it->second.scored) {
          row.insert(row.end(), {kNone, kNone});
          continue;
        }
        const Cell& c = it->second;
        row.push_back(number(fmt("%.3f", c.fscore), c.fscore));
        row.push_back(number(fmt("%.2f", 100.0 * c.rmse), 100.0 * c.rmse));
        fs_sum += c.fscore;
        e_sum += c.rmse;
        fr_sum += f_rank[s][p];
        er_sum += e_rank[s][p];
        ++n;
      }
      if (n) {
        const double k = n;
        row.push_back(number(fmt("%.3f", fs_sum / k), fs_sum / k));
        row.push_back(number(fmt("%.2f", fr_sum / k), fr_sum / k));
        row.push_back(number(fmt("%.2f", 100.0 * e_sum / k), 100.0 * e_sum / k));
        row.push_back(number(fmt("%.2f", er_sum / k), er_sum / k));
      } else {
        row.insert(row.end(), {kNone, kNone, kNone, kNone});
      }
      tb.rows.push_back(row);
    }
    t.reconstruction_md = markdownOf(tb);
  }
  std::ostringstream csv2;
  csv2 << "scene,planner,runs,fscore,rmse_m,rank_fscore,rank_rmse\n";
  for (const auto& [k, c] : cells) {
    if (!c.scored) continue;
    csv2 << csvField(k.first) << "," << csvField(k.second) << "," << c.scored << "," << fmt("%.6f", c.fscore) << ","
         << fmt("%.6f", c.rmse) << "," << fmt("%g", f_rank[k.first][k.second]) << "," << fmt("%g", e_rank[k.first][k.second])
         << "\n";
  }
  t.reconstruction_csv = csv2.str();

  // The run index.
  {
    std::vector<const RunRecord*> order;
    for (const RunRecord& r : runs) order.push_back(&r);
    std::stable_sort(order.begin(), order.end(), [](const RunRecord* a, const RunRecord* b) {
      return std::tie(a->scene, a->planner, a->seed, a->dir) < std::tie(b->scene, b->planner, b->seed, b->dir);
    });
    ReportTable& tb = t.run_index;
    tb.id = "runs";
    tb.header = {"scene", "method", "seed", "end reason", "coverage (%)", "F-score", "RMSE (cm)", "sim time (s)",
                 "collisions", "files"};
    std::ostringstream csv;
    csv << "scene,planner,seed,end_reason,coverage_pct,fscore,rmse_m,sim_duration_s,collisions,dir,files\n";
    for (const RunRecord* r : order) {
      const std::string dir = relativeDir(r->dir, opt.report_dir);
      ReportCell files;
      std::string file_list;
      for (const std::string& f : r->files) {
        files.links.emplace_back(f, hrefOf(dir + "/" + f));
        file_list += (file_list.empty() ? "" : ";") + f;
      }
      files.text = file_list.empty() ? "–" : file_list;
      tb.rows.push_back({text(r->scene), text(r->planner), number(std::to_string(r->seed), static_cast<double>(r->seed)),
                         r->end_reason.empty() ? kNone : text(r->end_reason),
                         number(percent(r->coverage), 100.0 * r->coverage),
                         r->scored ? number(fmt("%.3f", r->fscore), r->fscore) : kNone,
                         r->scored ? number(fmt("%.2f", 100.0 * r->rmse_m), 100.0 * r->rmse_m) : kNone,
                         number(fmt("%.1f", r->sim_duration_s), r->sim_duration_s),
                         number(std::to_string(r->collisions), static_cast<double>(r->collisions)), files});
      csv << csvField(r->scene) << "," << csvField(r->planner) << "," << r->seed << "," << csvField(r->end_reason) << ","
          << fmt("%.3f", 100.0 * r->coverage) << "," << (r->scored ? fmt("%.6f", r->fscore) : "") << ","
          << (r->scored ? fmt("%.6f", r->rmse_m) : "") << "," << fmt("%.3f", r->sim_duration_s) << "," << r->collisions
          << "," << csvField(dir) << "," << csvField(file_list) << "\n";
    }
    t.runs_md = markdownOf(tb);
    t.runs_csv = csv.str();
  }

  t.figures = reportFigures(runs, t.plateau_s, opt.curve_intervals);
  t.definitions = {
      "Plateau (s): the time by which the mean explored-volume curve of every method on the scene has reached " +
          fmt("%g", 100.0 * opt.plateau_fraction) + " % of its final value, rounded up to a multiple of " +
          seconds(opt.plateau_step_s) +
          " s (thesis Table 4.1). A method's mean curve is the mean over its seeds of each run's volume.csv, linear "
          "between samples and holding a run's last value after it ended; its final value is the mean of the runs' "
          "last values.",
      "% of best (completeness): the method's mean explored volume at the plateau, in % of the largest on the scene. "
      "Mean: over the scenes the method ran on; mean rank: 1 is the best, ties share the better rank.",
      "Coverage: summary.json's coverage, the observed share of the scene's observable volume at the end of each run, "
      "in %: mean over seeds (min). A relative 100 % can hide a method that stopped short of the observable volume; "
      "the coverage says how far.",
      "To 90 / 95 / 99 % coverage: summary.json's time_to_*_s, the mean over the runs that reached it (reached / runs "
      "recorded); never: none reached it. Collided runs: runs with a contact with the scene."};
  return t;
}

void writeReport(const ReportTables& t, const std::string& out_dir) {
  std::error_code ec;
  fs::create_directories(out_dir, ec);
  if (!fs::is_directory(out_dir)) throw Error("cannot create the report folder " + out_dir);
  auto write = [&](const std::string& name, const std::string& content) {
    writeFileAtomically((fs::path(out_dir) / name).string(), content);
  };
  write("completeness.md", t.completeness_md + "\n" + t.completeness_detail_md);
  write("completeness.csv", t.completeness_csv);
  write("reconstruction.md", t.reconstruction_md);
  write("reconstruction.csv", t.reconstruction_csv);
  write("runs.csv", t.runs_csv);
  for (const ReportFigure& f : t.figures) write(f.file, f.svg);
  write("report.md", reportMarkdown(t));
  write("report.html", reportHtml(t));
}

}  // namespace voxplore::sim
