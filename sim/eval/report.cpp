#include "sim/eval/report.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "voxplore/core/atomic_file.hpp"
#include "voxplore/core/error.hpp"

namespace voxplore::sim {

namespace {

namespace fs = std::filesystem;

/// The first two columns of a CSV file with a header line.
std::vector<std::pair<double, double>> readTwoColumns(const fs::path& p, const std::string& first,
                                                      const std::string& second) {
  std::ifstream f(p);
  if (!f) throw FormatError(p.string() + ": cannot open");
  std::string line;
  if (!std::getline(f, line) || line.rfind(first + "," + second, 0) != 0)
    throw FormatError(p.string() + ":1: expected a header starting with '" + first + "," + second + "'");
  std::vector<std::pair<double, double>> rows;
  std::size_t n = 1;
  while (std::getline(f, line)) {
    ++n;
    if (line.empty()) continue;
    std::istringstream is(line);
    double a = 0.0, b = 0.0;
    char comma = 0;
    if (!(is >> a >> comma >> b) || comma != ',' || !std::isfinite(a) || !std::isfinite(b))
      throw FormatError(p.string() + ":" + std::to_string(n) + ": expected two numbers");
    rows.emplace_back(a, b);
  }
  return rows;
}

std::string fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

struct Cell {
  std::size_t runs = 0, scored = 0;
  double plateau = 0.0, fscore = 0.0, rmse = 0.0;
};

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

}  // namespace

RunRecord loadRunRecord(const std::string& dir) {
  const fs::path d(dir);
  const fs::path summary = d / "summary.json";
  YAML::Node s;
  try {
    s = YAML::LoadFile(summary.string());  // JSON is YAML
  } catch (const YAML::BadFile&) {
    throw FormatError(summary.string() + ": cannot open (is " + dir + " a voxplore-sim output folder?)");
  } catch (const YAML::Exception& e) {
    throw FormatError(summary.string() + ":" + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
  RunRecord r;
  r.dir = dir;
  try {
    for (const char* key : {"scene", "planner", "seed", "explored_m3", "coverage"})
      if (!s[key]) throw FormatError(summary.string() + ": missing key '" + key + "'");
    r.scene = s["scene"].as<std::string>();
    r.planner = s["planner"].as<std::string>();
    r.seed = s["seed"].as<unsigned long long>();
    r.explored_m3 = s["explored_m3"].as<double>();
    r.coverage = s["coverage"].as<double>();
    if (s["reconstruction"]) {
      r.scored = true;
      r.fscore = s["reconstruction"]["fscore"].as<double>();
      r.rmse_m = s["reconstruction"]["rmse_m"].as<double>();
    }
  } catch (const YAML::Exception& e) {
    throw FormatError(summary.string() + ": " + e.msg);
  }
  r.volume = readTwoColumns(d / "volume.csv", "t_s", "explored_m3");
  if (fs::exists(d / "recall.csv")) r.recall = readTwoColumns(d / "recall.csv", "t_s", "recall");
  return r;
}

ReportTables buildReport(const std::vector<RunRecord>& runs) {
  if (runs.empty()) throw InvalidArgument("report: no runs");
  std::set<std::string> scenes, planners;
  std::map<std::pair<std::string, std::string>, Cell> cells;  // (scene, planner)
  for (const RunRecord& r : runs) {
    scenes.insert(r.scene);
    planners.insert(r.planner);
    Cell& c = cells[{r.scene, r.planner}];
    ++c.runs;
    c.plateau += r.explored_m3;
    if (r.scored) {
      ++c.scored;
      c.fscore += r.fscore;
      c.rmse += r.rmse_m;
    }
  }
  for (auto& [k, c] : cells) {
    c.plateau /= static_cast<double>(c.runs);
    if (c.scored) {
      c.fscore /= static_cast<double>(c.scored);
      c.rmse /= static_cast<double>(c.scored);
    }
  }
  ReportTables t;
  // Table 4.1: completeness at the plateau relative to the best method of the scene.
  std::map<std::string, double> best;
  std::map<std::string, int> methods;  // per scene: a scene one method ran on is 100 % by construction
  for (const auto& [k, c] : cells) {
    best[k.first] = std::max(best[k.first], c.plateau);
    ++methods[k.first];
  }
  bool flagged = false;
  std::ostringstream md, csv;
  md << "| method |";
  for (const std::string& s : scenes) md << " " << s << " |";
  md << " mean |\n|---|";
  for (std::size_t i = 0; i <= scenes.size(); ++i) md << "---|";
  md << "\n";
  csv << "scene,planner,runs,plateau_m3,completeness_pct,methods_on_scene\n";
  for (const std::string& p : planners) {
    md << "| " << p << " |";
    double sum = 0.0;
    int n = 0;
    for (const std::string& s : scenes) {
      const auto it = cells.find({s, p});
      if (it == cells.end()) {
        md << " – |";
        continue;
      }
      const double pct = best[s] > 0.0 ? 100.0 * it->second.plateau / best[s] : 0.0;
      const bool alone = methods[s] == 1;
      flagged = flagged || alone;
      md << " " << fmt("%.1f", pct) << (alone ? "*" : "") << " |";
      sum += pct;
      ++n;
    }
    md << " " << (n ? fmt("%.1f", sum / n) : std::string("–")) << " |\n";
  }
  for (const auto& [k, c] : cells)
    csv << k.first << "," << k.second << "," << c.runs << "," << fmt("%.3f", c.plateau) << ","
        << fmt("%.3f", best[k.first] > 0.0 ? 100.0 * c.plateau / best[k.first] : 0.0) << "," << methods[k.first]
        << "\n";
  if (planners.size() == 1) {
    t.warnings.push_back("Table 4.1 compares methods, and these runs are of one method (" + *planners.begin() +
                         "): its completeness is 100 % of itself by construction; the plateau volumes are in "
                         "completeness.csv");
    md << "\n*Only one method ran on this scene: 100 % of itself by construction, not a result. These runs are of "
          "one method, so Table 4.1 compares nothing; the plateau volumes (m³) are in completeness.csv.*\n";
  } else if (flagged) {
    t.warnings.push_back("Table 4.1: some scenes were run by one method only; their 100 % is by construction");
    md << "\n*Only one method ran on this scene: 100 % of itself by construction, not a result.*\n";
  }
  t.completeness_md = md.str();
  t.completeness_csv = csv.str();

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
  std::ostringstream md2, csv2;
  md2 << "| method |";
  for (const std::string& s : scenes) md2 << " " << s << " F | " << s << " RMSE (cm) |";
  md2 << " mean F | mean rank F | mean RMSE (cm) | mean rank RMSE |\n|---|";
  for (std::size_t i = 0; i < 2 * scenes.size() + 4; ++i) md2 << "---|";
  md2 << "\n";
  csv2 << "scene,planner,runs,fscore,rmse_m,rank_fscore,rank_rmse\n";
  for (const std::string& p : planners) {
    md2 << "| " << p << " |";
    double fs_sum = 0.0, fr_sum = 0.0, e_sum = 0.0, er_sum = 0.0;
    int n = 0;
    for (const std::string& s : scenes) {
      const auto it = cells.find({s, p});
      if (it == cells.end() || !it->second.scored) {
        md2 << " – | – |";
        continue;
      }
      md2 << " " << fmt("%.3f", it->second.fscore) << " | " << fmt("%.2f", 100.0 * it->second.rmse) << " |";
      fs_sum += it->second.fscore;
      e_sum += it->second.rmse;
      fr_sum += f_rank[s][p];
      er_sum += e_rank[s][p];
      ++n;
    }
    if (n)
      md2 << " " << fmt("%.3f", fs_sum / n) << " | " << fmt("%.2f", fr_sum / n) << " | " << fmt("%.2f", 100.0 * e_sum / n)
          << " | " << fmt("%.2f", er_sum / n) << " |\n";
    else
      md2 << " – | – | – | – |\n";
  }
  for (const auto& [k, c] : cells) {
    if (!c.scored) continue;
    csv2 << k.first << "," << k.second << "," << c.scored << "," << fmt("%.6f", c.fscore) << "," << fmt("%.6f", c.rmse)
         << "," << fmt("%g", f_rank[k.first][k.second]) << "," << fmt("%g", e_rank[k.first][k.second]) << "\n";
  }
  t.reconstruction_md = md2.str();
  t.reconstruction_csv = csv2.str();
  return t;
}

void writeReport(const ReportTables& t, const std::string& out_dir) {
  std::error_code ec;
  fs::create_directories(out_dir, ec);
  if (!fs::is_directory(out_dir)) throw Error("cannot create the report folder " + out_dir);
  auto write = [&](const char* name, const std::string& text) {
    const fs::path p = fs::path(out_dir) / name;
    writeFileAtomically(p.string(), text);
  };
  write("completeness.md", t.completeness_md);
  write("completeness.csv", t.completeness_csv);
  write("reconstruction.md", t.reconstruction_md);
  write("reconstruction.csv", t.reconstruction_csv);
  write("report.md", "# Exploration report\n\n## Completeness at the plateau, % of the best method (thesis Table 4.1)\n\n" +
                         t.completeness_md +
                         "\n## Reconstruction: F-score at 4 cm and RMSE (thesis Table 4.2)\n\n" + t.reconstruction_md);
}

}  // namespace voxplore::sim
