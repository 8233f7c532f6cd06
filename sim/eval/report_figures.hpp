// The report's figures, per scene (thesis Figures 4.1 and 4.5 and one of our own): explored
// volume and recall against simulated time, per method the mean over seeds and the min–max
// band on a common time grid, and the time to 95 % coverage against the F-score, one point
// per run. Drawn as SVG by report_svg.hpp.
#pragma once

#include <cstddef>
#include <map>
#include <string>
#include <vector>

#include "sim/eval/report.hpp"

namespace voxplore::sim {

/// Per scene (alphabetical): volume_<scene>.svg; recall_<scene>.svg when a run of the scene
/// has a recall curve; t95_fscore_<scene>.svg when a scored run records its coverage times.
/// Each run's curve is resampled onto `intervals` + 1 times from 0 to the scene's longest run
/// (curveValueAt: a run that ended keeps its last value); a planner's colour is the same in
/// every figure. `plateau_s` (per scene) goes into the volume figure's caption.
std::vector<ReportFigure> reportFigures(const std::vector<RunRecord>& runs, const std::map<std::string, double>& plateau_s,
                                        std::size_t intervals);

}  // namespace voxplore::sim
