#include "sim/world/obj_loader.hpp"

#include <charconv>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <limits>
#include <string_view>
#include <vector>

#include "voxplore/core/error.hpp"

namespace voxplore::sim {
namespace {

[[noreturn]] void fail(const std::string& name, std::size_t line, const std::string& reason) {
  throw FormatError(name + ":" + std::to_string(line) + ": " + reason);
}

std::string quoted(std::string_view s) { return "\"" + std::string(s) + "\""; }

/// Splits on blanks; the views point into `line`.
void tokenize(std::string_view line, std::vector<std::string_view>* tokens) {
  tokens->clear();
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) ++i;
    const std::size_t start = i;
    while (i < line.size() && line[i] != ' ' && line[i] != '\t') ++i;
    if (i > start) tokens->push_back(line.substr(start, i - start));
  }
}

// std::from_chars rather than strtod: it is locale independent (a German locale must not
// turn "1.5" into a bad number) and reports exactly how much of the token it consumed.
bool parseDouble(std::string_view s, double* out) {
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  if (s.empty()) return false;
  const auto r = std::from_chars(s.data(), s.data() + s.size(), *out);
  return r.ec == std::errc() && r.ptr == s.data() + s.size();
}

bool parseInt(std::string_view s, long long* out) {
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  if (s.empty()) return false;
  const auto r = std::from_chars(s.data(), s.data() + s.size(), *out);
  return r.ec == std::errc() && r.ptr == s.data() + s.size();
}

struct PendingTriangle {
  long long v[3];  ///< 0-based once resolved; positive references may point past the vertices read so far
  std::size_t line;
};

}  // namespace

TriangleMesh parseObj(std::istream& in, const std::string& name, ObjStats* stats) {
  ObjStats st;
  TriangleMesh mesh;
  std::vector<PendingTriangle> pending;
  std::vector<std::string_view> tokens;
  std::vector<long long> corners;
  std::string raw, line;
  std::size_t line_no = 0;

  while (std::getline(in, raw)) {
    ++line_no;
    const std::size_t first_line = line_no;
    line = raw;
    // A trailing backslash continues the statement on the next line (OBJ specification).
    while (!line.empty() && (line.back() == '\\' || line.back() == '\r')) {
      if (line.back() == '\r') {
        line.pop_back();
        continue;
      }
      line.pop_back();
      if (!std::getline(in, raw)) break;
      ++line_no;
      line += ' ';
      line += raw;
    }
    const std::size_t hash = line.find('#');
    std::string_view text(line);
    if (hash != std::string::npos) text = text.substr(0, hash);
    tokenize(text, &tokens);
    if (tokens.empty()) continue;

    const std::string_view kw = tokens[0];
    if (kw == "v") {
      // x y z, optionally w or an r g b colour (common exporter extension): 3 to 7 numbers.
      if (tokens.size() < 4 || tokens.size() > 8)
        fail(name, first_line, "vertex needs 3 coordinates (optionally w or r g b), got " +
                                   std::to_string(tokens.size() - 1) + " values");
      double xyz[3];
      for (std::size_t k = 1; k < tokens.size(); ++k) {
        double value = 0.0;
        if (!parseDouble(tokens[k], &value))
          fail(name, first_line, "bad number " + quoted(tokens[k]) + " in vertex value " + std::to_string(k));
        if (k <= 3) {
          if (!std::isfinite(value) || std::fabs(value) > std::numeric_limits<float>::max())
            fail(name, first_line, "vertex coordinate " + quoted(tokens[k]) + " is not a finite single-precision number");
          xyz[k - 1] = value;
        }
      }
      mesh.vertices.emplace_back(static_cast<float>(xyz[0]), static_cast<float>(xyz[1]), static_cast<float>(xyz[2]));
      ++st.vertices;
    } else if (kw == "f") {
      if (tokens.size() < 4)
        fail(name, first_line, "face needs at least 3 corners, got " + std::to_string(tokens.size() - 1));
      corners.clear();
      const auto defined = static_cast<long long>(mesh.vertices.size());
      for (std::size_t k = 1; k < tokens.size(); ++k) {
        const std::string_view tok = tokens[k];
        // v, v/vt, v//vn or v/vt/vn; only v matters for geometry but the others must be well formed.
        std::string_view parts[3];
        int nparts = 0;
        std::size_t start = 0;
        while (true) {
          const std::size_t slash = tok.find('/', start);
          if (nparts == 3) fail(name, first_line, "bad face corner " + quoted(tok) + " (more than v/vt/vn)");
          parts[nparts++] = tok.substr(start, slash == std::string_view::npos ? std::string_view::npos : slash - start);
          if (slash == std::string_view::npos) break;
          start = slash + 1;
        }
        long long index = 0;
        if (!parseInt(parts[0], &index))
          fail(name, first_line, "bad number " + quoted(parts[0]) + " as vertex index of face corner " + quoted(tok));
        for (int p = 1; p < nparts; ++p) {
          long long ignored = 0;
          const bool may_be_empty = (p == 1 && nparts == 3);  // v//vn
          if (!(parts[p].empty() && may_be_empty) && !parseInt(parts[p], &ignored))
            fail(name, first_line, "bad number " + quoted(parts[p]) + " in face corner " + quoted(tok));
        }
        if (index == 0) fail(name, first_line, "vertex index 0 in face corner " + quoted(tok) + " (OBJ indices start at 1)");
        if (index < 0) {
          // Relative to the vertices defined so far (OBJ specification).
          if (index < -defined)
            fail(name, first_line, "vertex index " + std::to_string(index) + " out of range: only " +
                                       std::to_string(defined) + " vertices defined before this line");
          index = defined + index;
        } else {
          index -= 1;
        }
        corners.push_back(index);
      }
      ++st.faces;
      for (std::size_t k = 1; k + 1 < corners.size(); ++k)
        pending.push_back({{corners[0], corners[k], corners[k + 1]}, first_line});
    } else {
      ++st.ignored_statements;
    }
  }
  if (in.bad()) fail(name, line_no, "read error");
  st.lines = line_no;

  const auto n = static_cast<long long>(mesh.vertices.size());
  mesh.triangles.reserve(pending.size());
  for (const PendingTriangle& p : pending) {
    for (long long v : p.v)
      if (v >= n)
        fail(name, p.line, "vertex index " + std::to_string(v + 1) + " out of range: the file has " +
                               std::to_string(n) + " vertices");
    const std::array<std::uint32_t, 3> tri = {static_cast<std::uint32_t>(p.v[0]), static_cast<std::uint32_t>(p.v[1]),
                                              static_cast<std::uint32_t>(p.v[2])};
    const Vec3f& a = mesh.vertices[tri[0]];
    const Vec3f& b = mesh.vertices[tri[1]];
    const Vec3f& c = mesh.vertices[tri[2]];
    // Same criterion as TriangleMesh::validate(), so a loaded mesh always validates.
    if (!((b - a).cross(c - a).norm() > 0.0f)) {
      ++st.degenerate_dropped;
      continue;
    }
    mesh.triangles.push_back(tri);
  }
  st.triangles = mesh.triangles.size();
  if (st.faces == 0) fail(name, line_no, "no faces (" + std::to_string(st.vertices) + " vertices, no f statement)");
  if (mesh.triangles.empty())
    fail(name, line_no, "no faces left: all " + std::to_string(st.degenerate_dropped) + " triangles are degenerate");
  if (stats) *stats = st;
  return mesh;
}

TriangleMesh loadObj(const std::string& path, ObjStats* stats) {
  std::ifstream in(path, std::ios::binary);
  // No line to name: the file itself is the problem.
  if (!in) throw FormatError(path + ": cannot open the OBJ file for reading (missing or unreadable)");
  return parseObj(in, path, stats);
}

}  // namespace voxplore::sim
