#include "sim/eval/report_svg.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

namespace voxplore::sim {

namespace {

// Layout (px): the plot area, with the legend to its right so that it never hides a curve.
constexpr double kWidth = 780.0, kHeight = 420.0;
constexpr double kLeft = 76.0, kTop = 46.0, kPlotW = 500.0, kPlotH = 300.0;
constexpr double kLegendX = kLeft + kPlotW + 18.0;

std::string num(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.1f", v);
  return b;
}

/// 1, 2 or 5 × 10^k, the nearest above raw (raw > 0).
double niceStep(double raw) {
  if (!(raw > 0.0) || !std::isfinite(raw)) return 1.0;
  const double p = std::pow(10.0, std::floor(std::log10(raw)));
  const double m = raw / p;
  return (m <= 1.0 ? 1.0 : m <= 2.0 ? 2.0 : m <= 5.0 ? 5.0 : 10.0) * p;
}

/// An axis over [lo, hi] widened to whole steps of about `ticks` intervals.
struct Axis {
  double lo = 0.0, hi = 1.0, step = 0.2;
  double px0 = 0.0, px1 = 1.0;  // screen positions of lo and hi
  double at(double v) const { return px0 + (v - lo) / (hi - lo) * (px1 - px0); }
  std::vector<double> ticks() const {
    std::vector<double> t;
    for (double v = lo; v <= hi + 1e-9 * step; v += step) t.push_back(std::abs(v) < 1e-12 * step ? 0.0 : v);
    return t;
  }
  std::string label(double v) const {
    const int decimals = step >= 1.0 ? 0 : static_cast<int>(std::ceil(-std::log10(step) - 1e-9));
    char b[32];
    std::snprintf(b, sizeof b, "%.*f", decimals, v);
    return b;
  }
};

Axis axisOver(double lo, double hi, double px0, double px1, int ticks = 5) {
  if (!std::isfinite(lo) || !std::isfinite(hi)) lo = 0.0, hi = 1.0;
  if (hi <= lo) hi = lo + (lo == 0.0 ? 1.0 : std::abs(lo) * 0.1);
  Axis a;
  a.step = niceStep((hi - lo) / ticks);
  a.lo = std::floor(lo / a.step + 1e-9) * a.step;
  a.hi = std::ceil(hi / a.step - 1e-9) * a.step;
  if (a.hi <= a.lo) a.hi = a.lo + a.step;
  a.px0 = px0;
  a.px1 = px1;
  return a;
}

/// The frame of a chart: title, grid, axes, tick labels and axis labels.
void frame(std::ostringstream& o, const std::string& title, const std::string& x_label, const std::string& y_label,
           const Axis& x, const Axis& y) {
  o << "<svg xmlns=\"http://www.w3.org/2000/svg\" class=\"figure\" width=\"" << kWidth << "\" height=\"" << kHeight
    << "\" viewBox=\"0 0 " << kWidth << " " << kHeight << "\" role=\"img\" font-family=\"DejaVu Sans, Arial, sans-serif\" "
    << "font-size=\"12\">\n<title>" << xmlEscape(title) << "</title>\n"
    << "<rect x=\"0\" y=\"0\" width=\"" << kWidth << "\" height=\"" << kHeight << "\" fill=\"#ffffff\"/>\n"
    << "<text class=\"title\" x=\"" << num(kLeft + kPlotW / 2) << "\" y=\"24\" text-anchor=\"middle\" font-size=\"15\" "
    << "font-weight=\"bold\">" << xmlEscape(title) << "</text>\n<g class=\"grid\" stroke=\"#dddddd\" stroke-width=\"1\">\n";
  for (double v : x.ticks())
    o << "<line x1=\"" << num(x.at(v)) << "\" y1=\"" << num(kTop) << "\" x2=\"" << num(x.at(v)) << "\" y2=\""
      << num(kTop + kPlotH) << "\"/>\n";
  for (double v : y.ticks())
    o << "<line x1=\"" << num(kLeft) << "\" y1=\"" << num(y.at(v)) << "\" x2=\"" << num(kLeft + kPlotW) << "\" y2=\""
      << num(y.at(v)) << "\"/>\n";
  o << "</g>\n<g class=\"axes\" stroke=\"#333333\" stroke-width=\"1\">\n"
    << "<line x1=\"" << num(kLeft) << "\" y1=\"" << num(kTop + kPlotH) << "\" x2=\"" << num(kLeft + kPlotW) << "\" y2=\""
    << num(kTop + kPlotH) << "\"/>\n<line x1=\"" << num(kLeft) << "\" y1=\"" << num(kTop) << "\" x2=\"" << num(kLeft)
    << "\" y2=\"" << num(kTop + kPlotH) << "\"/>\n";
  for (double v : x.ticks())
    o << "<line x1=\"" << num(x.at(v)) << "\" y1=\"" << num(kTop + kPlotH) << "\" x2=\"" << num(x.at(v)) << "\" y2=\""
      << num(kTop + kPlotH + 5) << "\"/>\n";
  for (double v : y.ticks())
    o << "<line x1=\"" << num(kLeft - 5) << "\" y1=\"" << num(y.at(v)) << "\" x2=\"" << num(kLeft) << "\" y2=\""
      << num(y.at(v)) << "\"/>\n";
  o << "</g>\n<g class=\"ticks\" fill=\"#333333\">\n";
  for (double v : x.ticks())
    o << "<text x=\"" << num(x.at(v)) << "\" y=\"" << num(kTop + kPlotH + 19) << "\" text-anchor=\"middle\">" << x.label(v)
      << "</text>\n";
  for (double v : y.ticks())
    o << "<text x=\"" << num(kLeft - 8) << "\" y=\"" << num(y.at(v) + 4) << "\" text-anchor=\"end\">" << y.label(v)
      << "</text>\n";
  o << "</g>\n<text class=\"x-label\" x=\"" << num(kLeft + kPlotW / 2) << "\" y=\"" << num(kTop + kPlotH + 42)
    << "\" text-anchor=\"middle\">" << xmlEscape(x_label) << "</text>\n"
    << "<text class=\"y-label\" transform=\"translate(18," << num(kTop + kPlotH / 2) << ") rotate(-90)\" "
    << "text-anchor=\"middle\">" << xmlEscape(y_label) << "</text>\n";
}

/// Legend text, shortened so that it stays within the figure.
std::string legendText(const std::string& s) {
  constexpr std::size_t kMax = 24;
  if (s.size() <= kMax) return s;
  std::size_t cut = kMax - 1;
  while (cut > 0 && (static_cast<unsigned char>(s[cut]) & 0xC0) == 0x80) --cut;  // not inside a UTF-8 character
  return s.substr(0, cut) + "…";
}

std::string trianglePath(double x, double y, double r) {
  return "M" + num(x) + "," + num(y - r) + " L" + num(x + r) + "," + num(y + r * 0.8) + " L" + num(x - r) + "," +
         num(y + r * 0.8) + " Z";
}

}  // namespace

std::string xmlEscape(const std::string& s) {
  std::string o;
  o.reserve(s.size());
  for (char c : s) {
    switch (c) {
      case '&': o += "&amp;"; break;
      case '<': o += "&lt;"; break;
      case '>': o += "&gt;"; break;
      case '"': o += "&quot;"; break;
      case '\'': o += "&#39;"; break;
      default:
        // Control characters are not allowed in XML 1.0 text.
        if (static_cast<unsigned char>(c) < 0x20 && c != '\n' && c != '\t') o += ' ';
        else o += c;
    }
  }
  return o;
}

std::string paletteColour(std::size_t i) {
  static const char* const kPalette[] = {"#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd",
                                         "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22", "#17becf"};
  return kPalette[i % 10];
}

std::string bandChartSvg(const BandChart& c) {
  double t_max = 0.0, y_top = 0.0;
  for (const BandSeries& s : c.series) {
    for (double t : s.t) t_max = std::max(t_max, t);
    for (double v : s.hi) y_top = std::max(y_top, v);
    for (double v : s.mean) y_top = std::max(y_top, v);
  }
  const Axis x = axisOver(0.0, t_max, kLeft, kLeft + kPlotW);
  const Axis y = axisOver(0.0, c.y_max ? *c.y_max : y_top, kTop + kPlotH, kTop);
  std::ostringstream o;
  frame(o, c.title, c.x_label, c.y_label, x, y);
  o << "<g class=\"series\">\n";
  for (const BandSeries& s : c.series) {
    const std::size_t n = std::min({s.t.size(), s.mean.size(), s.lo.size(), s.hi.size()});
    const std::string colour = xmlEscape(s.colour);
    if (n >= 2) {
      o << "<path class=\"band\" fill=\"" << colour << "\" fill-opacity=\"0.2\" stroke=\"none\" d=\"M";
      for (std::size_t i = 0; i < n; ++i) o << (i ? " " : "") << num(x.at(s.t[i])) << "," << num(y.at(s.hi[i]));
      for (std::size_t i = n; i-- > 0;) o << " " << num(x.at(s.t[i])) << "," << num(y.at(s.lo[i]));
      o << " Z\"/>\n";
    }
    o << "<polyline class=\"mean\" fill=\"none\" stroke=\"" << colour << "\" stroke-width=\"1.8\" points=\"";
    for (std::size_t i = 0; i < n; ++i) o << (i ? " " : "") << num(x.at(s.t[i])) << "," << num(y.at(s.mean[i]));
    o << "\"/>\n";
  }
  o << "</g>\n<g class=\"legend\">\n";
  double ly = kTop + 8.0;
  for (const BandSeries& s : c.series) {
    const std::string colour = xmlEscape(s.colour);
    o << "<rect x=\"" << num(kLegendX) << "\" y=\"" << num(ly - 7) << "\" width=\"22\" height=\"14\" fill=\"" << colour
      << "\" fill-opacity=\"0.2\"/><line x1=\"" << num(kLegendX) << "\" y1=\"" << num(ly) << "\" x2=\""
      << num(kLegendX + 22) << "\" y2=\"" << num(ly) << "\" stroke=\"" << colour << "\" stroke-width=\"1.8\"/>"
      << "<text x=\"" << num(kLegendX + 28) << "\" y=\"" << num(ly + 4) << "\">" << xmlEscape(legendText(s.label))
      << "</text>\n";
    ly += 20.0;
  }
  o << "<text x=\"" << num(kLegendX) << "\" y=\"" << num(ly + 6) << "\" fill=\"#555555\" font-size=\"11\">line: mean over "
    << "seeds</text>\n<text x=\"" << num(kLegendX) << "\" y=\"" << num(ly + 20) << "\" fill=\"#555555\" "
    << "font-size=\"11\">band: min–max over seeds</text>\n</g>\n</svg>\n";
  return o.str();
}

std::string scatterChartSvg(const ScatterChart& c) {
  double x_hi = c.x_edge_min, y_lo = 1e300, y_hi = -1e300;
  bool any = false;
  for (const ScatterSeries& s : c.series)
    for (const ScatterPoint& p : s.points) {
      if (!p.at_edge) x_hi = std::max(x_hi, p.x);
      y_lo = std::min(y_lo, p.y);
      y_hi = std::max(y_hi, p.y);
      any = true;
    }
  if (!any) y_lo = 0.0, y_hi = 1.0;
  // Points keep off the frame: a margin of a tenth of the spread (at least 0.01).
  const double pad = std::max(0.01, 0.1 * (y_hi - y_lo));
  const Axis x = axisOver(0.0, x_hi, kLeft, kLeft + kPlotW);
  const Axis y = axisOver(y_lo - pad, y_hi + pad, kTop + kPlotH, kTop);
  std::ostringstream o;
  frame(o, c.title, c.x_label, c.y_label, x, y);
  o << "<g class=\"points\">\n";
  for (const ScatterSeries& s : c.series) {
    const std::string colour = xmlEscape(s.colour);
    for (const ScatterPoint& p : s.points) {
      if (p.at_edge)
        o << "<path class=\"pt pt-edge\" d=\"" << trianglePath(x.at(x.hi), y.at(p.y), 6.0) << "\" fill=\"#ffffff\" "
          << "fill-opacity=\"0.6\" stroke=\"" << colour << "\" stroke-width=\"1.8\"/>\n";
      else
        o << "<circle class=\"pt\" cx=\"" << num(x.at(p.x)) << "\" cy=\"" << num(y.at(p.y)) << "\" r=\"4.5\" fill=\""
          << colour << "\" fill-opacity=\"0.85\" stroke=\"#ffffff\" stroke-width=\"0.8\"/>\n";
    }
  }
  o << "</g>\n<g class=\"legend\">\n";
  double ly = kTop + 8.0;
  for (const ScatterSeries& s : c.series) {
    o << "<circle cx=\"" << num(kLegendX + 8) << "\" cy=\"" << num(ly) << "\" r=\"4.5\" fill=\"" << xmlEscape(s.colour)
      << "\"/><text x=\"" << num(kLegendX + 20) << "\" y=\"" << num(ly + 4) << "\">" << xmlEscape(legendText(s.label))
      << "</text>\n";
    ly += 20.0;
  }
  o << "<path d=\"" << trianglePath(kLegendX + 8, ly, 6.0) << "\" fill=\"#ffffff\" stroke=\"#333333\" "
    << "stroke-width=\"1.8\"/><text x=\"" << num(kLegendX + 20) << "\" y=\"" << num(ly + 4) << "\">"
    << xmlEscape(legendText(c.edge_label)) << "</text>\n<text x=\"" << num(kLegendX + 20) << "\" y=\"" << num(ly + 18)
    << "\" fill=\"#555555\" font-size=\"11\">(drawn at the right edge)</text>\n</g>\n</svg>\n";
  return o.str();
}

}  // namespace voxplore::sim
