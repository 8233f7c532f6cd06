// Multi-run reports in the form of the thesis' result tables (§4.2): completeness at the
// plateau relative to the best method of each scene (Table 4.1), and F-score and RMSE per scene
// with their mean and mean rank (Table 4.2), from voxplore-sim output folders.
#pragma once

#include <string>
#include <vector>

namespace voxplore::sim {

/// What a report needs from one run folder (summary.json, volume.csv, recall.csv).
struct RunRecord {
  std::string dir;
  std::string scene;
  std::string planner;
  unsigned long long seed = 0;
  double explored_m3 = 0.0;   ///< final (plateau) explored volume
  double coverage = 0.0;
  bool scored = false;        ///< reconstruction scores present
  double fscore = 0.0;
  double rmse_m = 0.0;
  std::vector<std::pair<double, double>> volume;  ///< (t, explored m³)
  std::vector<std::pair<double, double>> recall;  ///< (t, recall)
};

/// Reads a run folder. Throws FormatError naming the file and what is missing or malformed.
RunRecord loadRunRecord(const std::string& dir);

struct ReportTables {
  std::string completeness_md, completeness_csv;        ///< Table 4.1
  std::string reconstruction_md, reconstruction_csv;    ///< Table 4.2
  /// What the tables cannot say: a Table 4.1 of one method, or scenes one method ran on
  /// (flagged "*" in completeness_md: 100 % of itself by construction).
  std::vector<std::string> warnings;
};

/// Means over seeds per (scene, planner). Completeness = mean plateau volume / the largest
/// mean plateau volume of the scene, in %; per planner also the mean over scenes. F-score and
/// RMSE (cm) per scene, their mean over scenes and the mean rank (F: higher is better, RMSE:
/// lower; ties share the better rank). Scenes and planners in alphabetical order; missing
/// combinations print "–". Throws InvalidArgument for no runs.
ReportTables buildReport(const std::vector<RunRecord>& runs);

/// Writes completeness.md/.csv, reconstruction.md/.csv and report.md (both tables) into
/// out_dir. Throws Error naming a file that cannot be written.
void writeReport(const ReportTables& tables, const std::string& out_dir);

}  // namespace voxplore::sim
