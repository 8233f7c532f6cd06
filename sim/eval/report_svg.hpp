// The report's figures as SVG documents, written without a plotting library so that the
// HTML report needs nothing but a browser: curves with a band (thesis Figures 4.1 and 4.5:
// mean over seeds, min–max band) and a scatter of one point per run. Both have axes with
// ticks and labels, a title and a legend. Every string is escaped; no element has an id, so
// that several figures can be inlined into one HTML page.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

namespace voxplore::sim {

/// One curve: the mean and the band [lo, hi] on a time grid t (all the same length).
struct BandSeries {
  std::string label;
  std::string colour;  ///< "#rrggbb"
  std::vector<double> t, mean, lo, hi;
};

struct BandChart {
  std::string title, x_label, y_label;
  std::vector<BandSeries> series;
  std::optional<double> y_max;  ///< fixed top of the y axis (recall: 1); else from the data
};

/// One run: at_edge runs have no x (they never reached it) and are drawn at the right edge
/// with a marker of their own.
struct ScatterPoint {
  double x = 0.0, y = 0.0;
  bool at_edge = false;
};

struct ScatterSeries {
  std::string label;
  std::string colour;
  std::vector<ScatterPoint> points;
};

struct ScatterChart {
  std::string title, x_label, y_label;
  std::string edge_label;  ///< legend entry of the edge marker
  double x_edge_min = 0.0; ///< the x axis reaches at least this (the longest run): its right edge
  std::vector<ScatterSeries> series;
};

/// Each series: a <path class="band"> (omitted when the series has fewer than two samples),
/// a <polyline class="mean">, a legend entry.
std::string bandChartSvg(const BandChart& chart);

/// Each point: <circle class="pt"> or, at the edge, <path class="pt pt-edge">.
std::string scatterChartSvg(const ScatterChart& chart);

/// The i-th colour of a fixed palette of ten (wrapping around).
std::string paletteColour(std::size_t i);

/// & < > " ' as entities: for XML and HTML text and attribute values.
std::string xmlEscape(const std::string& s);

}  // namespace voxplore::sim
