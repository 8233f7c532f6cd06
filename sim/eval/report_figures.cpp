#include "sim/eval/report_figures.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <optional>
#include <set>

#include "sim/eval/report_svg.hpp"

namespace voxplore::sim {

namespace {

using Series = std::vector<std::pair<double, double>>;

/// Mean, min and max over the series on a grid of `intervals` + 1 times over [0, t_end].
BandSeries band(const std::vector<const Series*>& runs, double t_end, std::size_t intervals) {
  BandSeries b;
  for (std::size_t i = 0; i <= intervals; ++i) {
    const double t = t_end * static_cast<double>(i) / static_cast<double>(intervals);
    double sum = 0.0, lo = 1e300, hi = -1e300;
    for (const Series* s : runs) {
      const double v = curveValueAt(*s, t);
      sum += v;
      lo = std::min(lo, v);
      hi = std::max(hi, v);
    }
    b.t.push_back(t);
    b.mean.push_back(sum / static_cast<double>(runs.size()));
    b.lo.push_back(lo);
    b.hi.push_back(hi);
  }
  return b;
}

/// A scene's name as a file name part: [A-Za-z0-9._-], not starting with a dot.
std::string fileNamePart(const std::string& s) {
  std::string o;
  for (unsigned char c : s) o += std::isalnum(c) || c == '.' || c == '_' || c == '-' ? static_cast<char>(c) : '_';
  if (o.empty() || o[0] == '.') o = "_" + o;
  return o;
}

std::string seconds(double s) {
  char b[32];
  std::snprintf(b, sizeof b, std::abs(s - std::round(s)) < 1e-9 ? "%.0f" : "%.1f", s);
  return b;
}

std::string seeds(std::size_t n) { return " (" + std::to_string(n) + (n == 1 ? " seed)" : " seeds)"); }

}  // namespace

std::vector<ReportFigure> reportFigures(const std::vector<RunRecord>& runs, const std::map<std::string, double>& plateau_s,
                                        std::size_t intervals) {
  std::set<std::string> scenes, planner_set;
  std::map<std::pair<std::string, std::string>, std::vector<const RunRecord*>> cells;  // (scene, planner)
  std::map<std::string, double> t_end;  // per scene: its longest run
  for (const RunRecord& r : runs) {
    scenes.insert(r.scene);
    planner_set.insert(r.planner);
    cells[{r.scene, r.planner}].push_back(&r);
    double end = r.sim_duration_s;
    if (!r.volume.empty()) end = std::max(end, r.volume.back().first);
    if (!r.recall.empty()) end = std::max(end, r.recall.back().first);
    t_end[r.scene] = std::max(t_end[r.scene], end);
  }
  const std::vector<std::string> planners(planner_set.begin(), planner_set.end());
  std::vector<ReportFigure> figures;
  std::set<std::string> used_names;
  for (const std::string& s : scenes) {
    std::string name = fileNamePart(s);
    for (int i = 2; !used_names.insert(name).second; ++i) name = fileNamePart(s) + "-" + std::to_string(i);
    const double end = t_end[s];
    const std::string grid = std::to_string(intervals + 1) + " common times from 0 to " + seconds(end) + " s";
    BandChart vol{s + ": explored volume", "simulated time (s)", "explored volume (m³)", {}, std::nullopt};
    BandChart rec{s + ": reconstruction recall", "simulated time (s)", "recall at 4 cm", {}, 1.0};
    ScatterChart sc{s + ": time to 95 % coverage vs F-score", "time to 95 % coverage (s)", "F-score at 4 cm",
                    "never reached 95 %", end, {}};
    std::size_t without_recall = 0, edge = 0, unscored = 0, unrecorded = 0, points = 0;
    for (std::size_t pi = 0; pi < planners.size(); ++pi) {
      const auto it = cells.find({s, planners[pi]});
      if (it == cells.end()) continue;
      const std::vector<const RunRecord*>& cell = it->second;
      const std::string colour = paletteColour(pi);
      std::vector<const Series*> volumes, recalls;
      for (const RunRecord* r : cell) {
        volumes.push_back(&r->volume);
        if (r->recall.empty()) ++without_recall;
        else recalls.push_back(&r->recall);
      }
      BandSeries v = band(volumes, end, intervals);
      v.label = planners[pi] + seeds(volumes.size());
      v.colour = colour;
      vol.series.push_back(v);
      if (!recalls.empty()) {
        BandSeries b = band(recalls, end, intervals);
        b.label = planners[pi] + seeds(recalls.size());
        b.colour = colour;
        rec.series.push_back(b);
      }
      ScatterSeries ss{planners[pi], colour, {}};
      for (const RunRecord* r : cell) {
        if (!r->scored) {
          ++unscored;
        } else if (!r->coverage_times) {
          ++unrecorded;
        } else {
          ss.points.push_back(r->t95_s ? ScatterPoint{*r->t95_s, r->fscore, false} : ScatterPoint{0.0, r->fscore, true});
          edge += !r->t95_s;
          ++points;
        }
      }
      if (!ss.points.empty()) sc.series.push_back(ss);
    }
    const auto plateau = plateau_s.find(s);
    figures.push_back({s, "volume", "volume_" + name + ".svg", vol.title,
                       "Explored volume against simulated time: per method the mean over seeds (line) and their min–max "
                       "(band), each run resampled onto " + grid + ", a run's last value held after it ended" +
                           (plateau != plateau_s.end() ? "; Table 4.1 reads it at the plateau, " + seconds(plateau->second) + " s."
                                                       : std::string(".")),
                       bandChartSvg(vol)});
    if (!rec.series.empty())
      figures.push_back({s, "recall", "recall_" + name + ".svg", rec.title,
                         "Recall of the reconstruction at 4 cm against simulated time: mean over seeds (line), min–max "
                         "(band), resampled onto " + grid + "." +
                             (without_recall ? " " + std::to_string(without_recall) +
                                                   " run(s) without a recall curve (no reconstruction) left out."
                                             : std::string()),
                         bandChartSvg(rec)});
    if (points > 0) {
      std::string cap = "One point per run: the time its coverage first reached 95 % against its F-score; " +
                        std::to_string(points) + " run(s) drawn, " + std::to_string(edge) +
                        " of them never reached 95 % (hollow triangles at the right edge).";
      if (unscored) cap += " " + std::to_string(unscored) + " run(s) without an F-score not drawn.";
      if (unrecorded) cap += " " + std::to_string(unrecorded) + " run(s) whose summary.json has no time_to_95_s not drawn.";
      figures.push_back({s, "t95_fscore", "t95_fscore_" + name + ".svg", sc.title, cap, scatterChartSvg(sc)});
    }
  }
  return figures;
}

}  // namespace voxplore::sim
