// The MAZE generator.
#include "sim/world/generators/families.hpp"

#include <cstddef>
#include <utility>
#include <vector>

namespace voxplore::sim::generators {

// MAZE (thesis §3.3, Table 3.1): one level, flat floor, vertical walls only, several branches
// and loops. A grid of n × n cells (n odd, so that the DESIGN §8 start (0, 0) is the centre of a
// cell), a random spanning tree opened by a depth-first walk (every cell reachable), plus
// `loops` extra openings so that several paths exist.

void buildMaze(Builder& b, Rng& rng, const ParamValues& p) {
  const int n = static_cast<int>(p.at("cells"));
  const int loops = static_cast<int>(p.at("loops"));
  const double half = 10.0, t = 0.2, H = b.box().max_W.z(), pitch = 2.0 * half / n;
  const auto N = static_cast<std::size_t>(n);
  // hwall[line * n + cell]: wall on y = -half + line·pitch between cells (cell, line-1) and (cell, line);
  // vwall the same on x lines.
  std::vector<char> hwall((N + 1) * N, 1), vwall((N + 1) * N, 1), seen(N * N, 0);
  auto at = [N](int line, int cell) { return static_cast<std::size_t>(line) * N + static_cast<std::size_t>(cell); };
  std::vector<std::pair<int, int>> stack = {{n / 2, n / 2}};
  seen[at(n / 2, n / 2)] = 1;
  while (!stack.empty()) {
    const auto [i, j] = stack.back();
    int options[4], m = 0;
    if (i > 0 && !seen[at(j, i - 1)]) options[m++] = 0;
    if (i < n - 1 && !seen[at(j, i + 1)]) options[m++] = 1;
    if (j > 0 && !seen[at(j - 1, i)]) options[m++] = 2;
    if (j < n - 1 && !seen[at(j + 1, i)]) options[m++] = 3;
    if (m == 0) {
      stack.pop_back();
      continue;
    }
    int ni = i, nj = j;
    switch (options[rng.integer(0, m - 1)]) {
      case 0: vwall[at(i, j)] = 0; ni = i - 1; break;
      case 1: vwall[at(i + 1, j)] = 0; ni = i + 1; break;
      case 2: hwall[at(j, i)] = 0; nj = j - 1; break;
      default: hwall[at(j + 1, i)] = 0; nj = j + 1; break;
    }
    seen[at(nj, ni)] = 1;
    stack.push_back({ni, nj});
  }
  std::vector<char*> standing;
  for (int line = 1; line < n; ++line)
    for (int cell = 0; cell < n; ++cell) {
      if (hwall[at(line, cell)]) standing.push_back(&hwall[at(line, cell)]);
      if (vwall[at(line, cell)]) standing.push_back(&vwall[at(line, cell)]);
    }
  for (int k = 0; k < loops && !standing.empty(); ++k) {
    const auto pick = static_cast<std::size_t>(rng.integer(0, static_cast<int>(standing.size()) - 1));
    *standing[pick] = 0;
    standing[pick] = standing.back();
    standing.pop_back();
  }
  // Collinear wall pieces merge into one box each (fewer triangles, no seams).
  for (int line = 0; line <= n; ++line) {
    const double c = -half + line * pitch;
    for (const bool horizontal : {true, false}) {
      const std::vector<char>& walls = horizontal ? hwall : vwall;
      for (int cell = 0; cell < n;) {
        if (!walls[at(line, cell)]) {
          ++cell;
          continue;
        }
        int end = cell;
        while (end < n && walls[at(line, end)]) ++end;
        b.axisBox(horizontal ? 0 : 1, -half + cell * pitch - 0.5 * t, -half + end * pitch + 0.5 * t, c - 0.5 * t,
                  c + 0.5 * t, 0.0, H);
        cell = end;
      }
    }
  }
  const double q = half - 0.5 * pitch;
  for (const Vec3& probe : {Vec3(-q, -q, 1.2), Vec3(q, -q, 1.2), Vec3(-q, q, 1.2), Vec3(q, q, 1.2),
                            Vec3(0.0, q, 1.2), Vec3(0.0, -q, 1.2), Vec3(q, 0.0, 1.2), Vec3(-q, 0.0, 1.2)})
    b.probe(probe);
}

}  // namespace voxplore::sim::generators
