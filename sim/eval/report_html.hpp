// The report's pages. report.html: one self-contained page, the tables, the figures inlined as
// SVG and the run index, with inline CSS and a small inline script that sorts a table by the
// column whose header is clicked. Nothing is fetched (no network, no other file but the runs'
// files the index links to); without the script the page reads the same, unsorted.
// report.md: the same tables in Markdown, linking the SVG files.
#pragma once

#include <string>

#include "sim/eval/report.hpp"

namespace voxplore::sim {

/// A <table class="sortable">: numeric cells carry their value (data-v) for sorting, summary
/// rows go into <tfoot> (never sorted). Every string is escaped.
std::string htmlOf(const ReportTable& table);

/// The whole page.
std::string reportHtml(const ReportTables& tables);

/// report.md: every table with its notes, the definitions, the figures as links to their
/// SVG files and their captions.
std::string reportMarkdown(const ReportTables& tables);

}  // namespace voxplore::sim
