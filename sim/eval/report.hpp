// Multi-run reports in the form of the thesis' results (§4.2), from voxplore-sim output
// folders: completeness at the plateau relative to the best method of each scene with the
// plateau time and the absolute coverage (Table 4.1), F-score and RMSE per scene with their
// mean and mean rank (Table 4.2), explored volume and recall against time (Figures 4.1, 4.5),
// time to 95 % coverage against F-score, and an index of the runs with links to their files.
// Written as Markdown, CSV, SVG and one self-contained HTML page (report_html.hpp).
#pragma once

#include <cstddef>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace voxplore::sim {

/// What a report needs from one run folder (summary.json, volume.csv, recall.csv; the keys
/// are in docs/outputs.md).
struct RunRecord {
  std::string dir;
  std::string scene;
  std::string planner;
  unsigned long long seed = 0;
  std::string end_reason;       ///< "" when summary.json has none (runs older than the key)
  double sim_duration_s = 0.0;  ///< summary.json's, else the last volume sample's time
  double explored_m3 = 0.0;     ///< final explored volume
  double coverage = 0.0;        ///< final observed / observable, in [0, 1]
  std::size_t collisions = 0;
  /// Sim time the coverage first reached 90 / 95 / 99 % (none: never); `coverage_times` is
  /// false when summary.json has no time_to_*_s keys at all (not recorded, not "never").
  bool coverage_times = false;
  std::optional<double> t90_s, t95_s, t99_s;
  bool scored = false;          ///< reconstruction scores present
  double fscore = 0.0;
  double rmse_m = 0.0;
  std::vector<std::pair<double, double>> volume;  ///< (t, explored m³)
  std::vector<std::pair<double, double>> recall;  ///< (t, recall)
  /// The run's files found in `dir` (summary.json, volume.csv, recall.csv, trajectory.csv, …),
  /// in the order of docs/outputs.md.
  std::vector<std::string> files;
};

/// Reads a run folder. Throws FormatError naming the file and what is missing or malformed.
RunRecord loadRunRecord(const std::string& dir);

/// A run's curve (volume or recall, sorted by time) at t: linear between samples, its first
/// value before them and its last after them (a run that ended keeps its plateau). 0 if empty.
double curveValueAt(const std::vector<std::pair<double, double>>& curve, double t);

/// How a report is built. Checked by buildReport (InvalidArgument naming the value and the
/// allowed range).
struct ReportOptions {
  /// The plateau of a scene: the time by which every method's mean explored-volume curve has
  /// reached this fraction of its final value (0, 1] ...
  double plateau_fraction = 0.99;
  /// ... rounded up to a multiple of this (s, > 0): the thesis' Table 4.1 gives 550, 600, 700 s.
  double plateau_step_s = 50.0;
  /// The folder the report is written to: the run index links to the runs' files relative to
  /// it. "" links to the run folders as given.
  std::string report_dir;
  /// Intervals of the common time grid the figures resample the seeds onto, [10, 100000].
  std::size_t curve_intervals = 300;
};

/// One cell of a report table.
struct ReportCell {
  std::string text;              ///< as printed; "–" when not available
  std::optional<double> value;   ///< the number it shows, for sorting (none: not a number)
  /// (label, href relative to the report folder): shown instead of `text` when not empty.
  std::vector<std::pair<std::string, std::string>> links;
};

/// A table of the report, rendered to Markdown (markdownOf) and HTML (report_html.hpp).
struct ReportTable {
  std::string id;                                 ///< HTML id, [a-z0-9-]
  std::vector<std::string> header;
  std::vector<std::vector<ReportCell>> rows;
  std::vector<std::vector<ReportCell>> footer;    ///< summary rows (means, ranks): not sorted
};

/// "| a | b |\n|---|---|\n| … |\n", footer rows after the rows; '|' in a cell escaped.
std::string markdownOf(const ReportTable& table);

/// One figure of the report: an SVG document (report_svg.hpp).
struct ReportFigure {
  std::string scene;
  std::string kind;     ///< volume, recall or t95_fscore
  std::string file;     ///< <kind>_<scene>.svg (the scene's name reduced to [A-Za-z0-9._-])
  std::string title;
  std::string caption;  ///< what the figure shows and what it leaves out
  std::string svg;
};

struct ReportTables {
  std::size_t runs = 0;
  std::vector<std::string> scenes, planners;  ///< alphabetical
  /// Table 4.1, thesis layout: per scene the plateau time and per method the completeness at
  /// the plateau (% of the scene's best) and the coverage (mean and min over seeds); mean
  /// and mean rank per method.
  ReportTable completeness;
  /// Table 4.1 in detail: per (scene, method) runs, collided runs, volumes, coverage and the
  /// times to 90 / 95 / 99 % coverage.
  ReportTable completeness_detail;
  ReportTable reconstruction;  ///< Table 4.2
  ReportTable run_index;       ///< one row per run, with links to its files
  std::map<std::string, double> plateau_s;  ///< per scene
  std::string completeness_md, completeness_csv;        ///< Table 4.1 (md: with its notes)
  std::string completeness_detail_md;
  std::string reconstruction_md, reconstruction_csv;    ///< Table 4.2
  std::string runs_md, runs_csv;                        ///< the run index
  std::vector<ReportFigure> figures;                    ///< per scene: volume, recall, t95_fscore
  /// What the tables' words mean (plateau, completeness, coverage, times): paragraphs of the page.
  std::vector<std::string> definitions;
  /// What the tables cannot say: a Table 4.1 of one method, or scenes one method ran on
  /// (flagged "*" in completeness_md: 100 % of itself by construction).
  std::vector<std::string> warnings;
};

/// Means over seeds per (scene, planner). Plateau and completeness as ReportOptions says,
/// reading each run's volume curve (linear between samples, its last value after its end);
/// per planner also the mean over scenes and the mean rank. F-score and RMSE (cm) per scene,
/// their mean over scenes and the mean rank (F: higher is better, RMSE: lower; ties share the
/// better rank). Scenes and planners in alphabetical order; missing combinations print "–".
/// Throws InvalidArgument for no runs or bad options.
ReportTables buildReport(const std::vector<RunRecord>& runs, const ReportOptions& options = {});

/// Writes into out_dir (created if missing), each file atomically: completeness.md/.csv,
/// reconstruction.md/.csv, runs.csv, the figures' SVG files, report.md (every table, links to
/// the figures) and report.html (one self-contained page). Throws Error naming a file that
/// cannot be written.
void writeReport(const ReportTables& tables, const std::string& out_dir);

}  // namespace voxplore::sim
