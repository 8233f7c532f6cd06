// Numbers and strings as the applications write them into summary.json and CSV files.
#pragma once

#include <algorithm>
#include <cstdio>
#include <string>
#include <vector>

namespace voxplore::text_out {

/// A number with 9 significant digits ("%.9g").
inline std::string num(double x) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.9g", x);
  return buf;
}

/// A JSON string literal: quotes and backslashes escaped, control characters as \u00XX.
inline std::string jsonString(const std::string& s) {
  std::string o = "\"";
  for (const char c : s) {
    if (c == '"' || c == '\\') o += '\\';
    if (static_cast<unsigned char>(c) < 0x20) {
      char b[8];
      std::snprintf(b, sizeof b, "\\u%04x", c);
      o += b;
      continue;
    }
    o += c;
  }
  return o + "\"";
}

/// The q-quantile (0 ≤ q ≤ 1) of the values: the element at index floor(q · n), clamped; 0 when empty.
inline double quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<std::size_t>(q * static_cast<double>(v.size())))];
}

}  // namespace voxplore::text_out
