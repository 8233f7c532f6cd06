#include "sim/eval/report_html.hpp"

#include <cstdio>
#include <sstream>

#include "sim/eval/report_svg.hpp"

namespace voxplore::sim {

namespace {

constexpr const char* kStyle = R"css(
body { font-family: "DejaVu Sans", Arial, sans-serif; color: #222; line-height: 1.4; max-width: 1250px;
       margin: 1.5em auto; padding: 0 1em; }
h1 { font-size: 1.6em; } h2 { font-size: 1.25em; margin-top: 1.8em; border-bottom: 1px solid #ccc; }
h3 { font-size: 1.05em; }
.scroll { overflow-x: auto; }
table { border-collapse: collapse; margin: 0.5em 0 1em; font-size: 13px; }
th, td { border: 1px solid #c8c8c8; padding: 3px 8px; text-align: left; vertical-align: top; }
thead th { background: #eef1f4; }
td.num { text-align: right; font-variant-numeric: tabular-nums; white-space: nowrap; }
tfoot td { background: #f7f7f7; font-weight: bold; }
tbody tr:nth-child(even) { background: #fbfbfb; }
th button { font: inherit; font-weight: bold; color: inherit; background: none; border: 0; padding: 0;
            cursor: pointer; text-align: left; }
th button:focus-visible { outline: 2px solid #1f77b4; }
th[aria-sort="ascending"] button::after { content: " \25B2"; }
th[aria-sort="descending"] button::after { content: " \25BC"; }
.warn { background: #fff3cd; border: 1px solid #e0c36c; padding: 0.4em 1em; }
.note { font-size: 13px; color: #444; max-width: 900px; }
figure { margin: 1em 0 1.5em; }
figure svg { max-width: 100%; height: auto; border: 1px solid #ddd; }
figcaption { font-size: 13px; color: #444; max-width: 780px; }
)css";

// Sorting by a clicked header: numbers (data-v) numerically, then text, then "–" and empty
// cells, which stay last in both directions; a second click reverses. Ties keep their order.
constexpr const char* kScript = R"js(
(function () {
  'use strict';
  function key(td) {
    if (!td) return { group: 2 };
    var v = td.getAttribute('data-v');
    if (v !== null && v !== '' && !isNaN(parseFloat(v))) return { group: 0, n: parseFloat(v) };
    var s = td.textContent.trim();
    if (s === '' || s === '\u2013') return { group: 2 };
    return { group: 1, s: s };
  }
  function compare(a, b, dir) {
    if (a.group !== b.group) return a.group - b.group;
    if (a.group === 0) return dir * (a.n - b.n);
    if (a.group === 1) return dir * a.s.localeCompare(b.s);
    return 0;
  }
  function sortBy(table, col, th) {
    var dir = th.getAttribute('aria-sort') === 'ascending' ? -1 : 1;
    var heads = table.tHead.rows[0].cells;
    for (var i = 0; i < heads.length; ++i) heads[i].removeAttribute('aria-sort');
    th.setAttribute('aria-sort', dir === 1 ? 'ascending' : 'descending');
    var body = table.tBodies[0];
    var rows = Array.prototype.map.call(body.rows, function (tr, i) { return { tr: tr, k: key(tr.cells[col]), i: i }; });
    rows.sort(function (a, b) { return compare(a.k, b.k, dir) || a.i - b.i; });
    rows.forEach(function (r) { body.appendChild(r.tr); });
  }
  Array.prototype.forEach.call(document.querySelectorAll('table.sortable'), function (table) {
    if (!table.tHead || !table.tBodies.length) return;
    Array.prototype.forEach.call(table.tHead.rows[0].cells, function (th, col) {
      var b = document.createElement('button');
      b.type = 'button';
      b.title = 'sort by this column';
      while (th.firstChild) b.appendChild(th.firstChild);
      th.appendChild(b);
      b.addEventListener('click', function () { sortBy(table, col, th); });
    });
  });
})();
)js";

std::string cellHtml(const ReportCell& c) {
  std::ostringstream o;
  o << "<td";
  if (c.value) {
    char b[40];
    std::snprintf(b, sizeof b, "%.10g", *c.value);
    o << " class=\"num\" data-v=\"" << b << "\"";
  }
  o << ">";
  if (!c.links.empty()) {
    bool first = true;
    for (const auto& [label, href] : c.links) {
      o << (first ? "" : " ") << "<a href=\"" << xmlEscape(href) << "\">" << xmlEscape(label) << "</a>";
      first = false;
    }
  } else {
    o << xmlEscape(c.text);
  }
  o << "</td>";
  return o.str();
}

}  // namespace

/// report.md: every table, its notes, the definitions, the figures as links.
std::string reportMarkdown(const ReportTables& t) {
  std::ostringstream o;
  o << "# Exploration report\n\n" << t.runs << " runs of " << t.planners.size() << " method(s) on " << t.scenes.size()
    << " scene(s). The same report as one page: [report.html](report.html).\n\n"
    << "## Completeness at the plateau, % of the best method, and coverage (thesis Table 4.1)\n\n"
    << t.completeness_md << "\n";
  for (const std::string& d : t.definitions) o << d << "\n\n";
  o << "## Table 4.1 per scene and method\n\n" << t.completeness_detail_md
    << "\n## Reconstruction: F-score at 4 cm and RMSE (thesis Table 4.2)\n\n" << t.reconstruction_md
    << "\n## Figures\n";
  std::string scene;
  for (const ReportFigure& f : t.figures) {
    if (f.scene != scene) o << "\n### " << f.scene << "\n";
    scene = f.scene;
    o << "\n![" << f.title << "](" << f.file << ")\n\n" << f.caption << "\n";
  }
  o << "\n## Runs\n\n" << t.runs_md;
  return o.str();
}

std::string htmlOf(const ReportTable& t) {
  std::ostringstream o;
  o << "<div class=\"scroll\"><table class=\"sortable\" id=\"" << xmlEscape(t.id) << "\">\n<thead><tr>";
  for (const std::string& h : t.header) o << "<th scope=\"col\">" << xmlEscape(h) << "</th>";
  o << "</tr></thead>\n<tbody>\n";
  for (const auto& row : t.rows) {
    o << "<tr>";
    for (const ReportCell& c : row) o << cellHtml(c);
    o << "</tr>\n";
  }
  o << "</tbody>\n";
  if (!t.footer.empty()) {
    o << "<tfoot>\n";
    for (const auto& row : t.footer) {
      o << "<tr>";
      for (const ReportCell& c : row) o << cellHtml(c);
      o << "</tr>\n";
    }
    o << "</tfoot>\n";
  }
  o << "</table></div>\n";
  return o.str();
}

std::string reportHtml(const ReportTables& t) {
  const auto list = [](const std::vector<std::string>& v) {
    std::string s;
    for (const std::string& x : v) s += (s.empty() ? "" : ", ") + xmlEscape(x);
    return s;
  };
  std::ostringstream o;
  o << "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
    << "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n"
    << "<title>Exploration report</title>\n<style>" << kStyle << "</style>\n</head>\n<body>\n"
    << "<h1>Exploration report</h1>\n<p>" << t.runs << " runs of " << t.planners.size() << " method(s) ("
    << list(t.planners) << ") on " << t.scenes.size() << " scene(s) (" << list(t.scenes)
    << "). Click a column header to sort a table by it; click again to reverse.</p>\n";
  for (const std::string& w : t.warnings) o << "<p class=\"warn\">" << xmlEscape(w) << "</p>\n";

  o << "<h2 id=\"table-4-1\">Completeness at the plateau, % of the best method, and coverage (thesis Table 4.1)</h2>\n"
    << htmlOf(t.completeness);
  bool flagged = false;
  for (const auto& row : t.completeness.rows)
    for (const ReportCell& c : row) flagged = flagged || (!c.text.empty() && c.text.back() == '*');
  if (flagged) o << "<p class=\"note\">* Only one method ran on this scene: 100 % of itself by construction, not a result.</p>\n";
  for (const std::string& d : t.definitions) o << "<p class=\"note\">" << xmlEscape(d) << "</p>\n";
  o << "<h2 id=\"table-4-1-detail\">Table 4.1 per scene and method</h2>\n" << htmlOf(t.completeness_detail)
    << "<h2 id=\"table-4-2\">Reconstruction: F-score at 4 cm and RMSE (thesis Table 4.2)</h2>\n" << htmlOf(t.reconstruction)
    << "<h2 id=\"figures\">Figures</h2>\n";
  std::string scene;
  bool open = false;
  for (const ReportFigure& f : t.figures) {
    if (!open || f.scene != scene) {
      if (open) o << "</section>\n";
      o << "<section class=\"scene\">\n<h3>" << xmlEscape(f.scene) << "</h3>\n";
      open = true;
      scene = f.scene;
    }
    o << "<figure class=\"" << xmlEscape(f.kind) << "\">\n" << f.svg << "<figcaption>" << xmlEscape(f.caption)
      << " (<a href=\"" << xmlEscape(f.file) << "\">" << xmlEscape(f.file) << "</a>)</figcaption>\n</figure>\n";
  }
  if (open) o << "</section>\n";
  o << "<h2 id=\"runs\">Runs</h2>\n<p class=\"note\">Links are relative to this page's folder.</p>\n" << htmlOf(t.run_index)
    << "<script>" << kScript << "</script>\n</body>\n</html>\n";
  return o.str();
}

}  // namespace voxplore::sim
