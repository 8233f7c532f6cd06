#include "sim/world/box_scenes.hpp"

#include <algorithm>
#include <cmath>
#include <random>

#include "voxplore/core/math.hpp"

namespace voxplore::sim {
namespace {
Aabb box(double x0, double y0, double z0, double x1, double y1, double z1) {
  return Aabb{Vec3(x0, y0, z0), Vec3(x1, y1, z1)};
}
}  // namespace

BoxWorld furnishedRoom() {
  BoxWorld w(box(-6.0, -4.5, 0.0, 6.0, 4.5, 3.0));
  w.addSolid(box(-0.3, -0.3, 0.0, 0.3, 0.3, 3.0));     // pillar
  w.addSolid(box(-4.5, 2.0, 0.0, -2.5, 3.0, 0.75));    // desk
  w.addSolid(box(2.5, 2.2, 0.0, 4.5, 3.2, 0.75));      // desk
  w.addSolid(box(2.0, -3.2, 0.0, 3.6, -2.4, 0.75));    // desk
  w.addSolid(box(-5.9, -4.0, 0.0, -5.5, 1.0, 2.0));    // shelves on the west wall
  w.addSolid(box(1.0, 4.1, 0.0, 4.0, 4.45, 1.8));      // shelves on the north wall
  w.addSolid(box(4.6, -4.3, 0.0, 5.8, -3.3, 1.4));     // cabinet
  w.addSolid(box(-3.0, -3.0, 2.6, 3.0, -2.7, 3.0));    // ceiling beam
  return w;
}

Aabb furnishedRoomMapBox(double margin_m) {
  const Aabb r = furnishedRoom().room();
  return Aabb{r.min_W - Vec3::Constant(margin_m), r.max_W + Vec3::Constant(margin_m)};
}

std::vector<Transform> furnishedRoomTour(int n) {
  std::vector<Transform> poses;
  poses.reserve(n);
  for (int k = 0; k < n; ++k) {
    const double s = static_cast<double>(k) / n;  // one loop
    const double a = 2.0 * kPi * s;
    const Vec3 p(3.0 * std::cos(a) - 0.5, 2.2 * std::sin(a), 1.2 + 0.2 * std::sin(3.0 * a));
    // Look ahead along the loop, sweeping ±60° around it, elevation within ±0.25 rad.
    const double heading = a + kPi / 2.0;
    const double yaw = heading + (kPi / 3.0) * std::sin(5.0 * a);
    const double elevation = 0.25 * std::sin(7.0 * a);
    poses.push_back(cameraPose(p, yaw, elevation));
  }
  return poses;
}

namespace {
constexpr int kMazeCells = 10;      // 10 × 10 cells of 2 m
constexpr double kMazeCell = 2.0;
constexpr double kMazeHalf = 10.1;  // 20.2 m side

struct MazeLayout {
  // open_e[i][j]: wall between cell (i, j) and (i+1, j) removed; open_n: between (i, j), (i, j+1).
  bool open_e[kMazeCells][kMazeCells] = {};
  bool open_n[kMazeCells][kMazeCells] = {};
  std::vector<std::pair<int, int>> walk;  // depth-first visiting order (with backtracking)
};

MazeLayout mazeLayout(std::uint64_t seed) {
  MazeLayout m;
  std::mt19937_64 rng(seed);
  bool seen[kMazeCells][kMazeCells] = {};
  std::vector<std::pair<int, int>> stack = {{0, 0}};
  seen[0][0] = true;
  m.walk.push_back({0, 0});
  while (!stack.empty()) {
    const auto [i, j] = stack.back();
    std::vector<std::pair<int, int>> next;
    if (i + 1 < kMazeCells && !seen[i + 1][j]) next.push_back({i + 1, j});
    if (i > 0 && !seen[i - 1][j]) next.push_back({i - 1, j});
    if (j + 1 < kMazeCells && !seen[i][j + 1]) next.push_back({i, j + 1});
    if (j > 0 && !seen[i][j - 1]) next.push_back({i, j - 1});
    if (next.empty()) {
      stack.pop_back();
      if (!stack.empty()) m.walk.push_back(stack.back());
      continue;
    }
    const auto [a, b] = next[rng() % next.size()];
    if (a != i) m.open_e[std::min(a, i)][j] = true;
    else m.open_n[i][std::min(b, j)] = true;
    seen[a][b] = true;
    stack.push_back({a, b});
    m.walk.push_back({a, b});
  }
  return m;
}

Vec3 mazeCellCentre(int i, int j) {
  return Vec3(-kMazeHalf + 0.1 + (i + 0.5) * kMazeCell, -kMazeHalf + 0.1 + (j + 0.5) * kMazeCell, 1.2);
}
}  // namespace

BoxWorld mazeWorld(std::uint64_t seed) {
  const MazeLayout m = mazeLayout(seed);
  BoxWorld w(box(-kMazeHalf, -kMazeHalf, 0.0, kMazeHalf, kMazeHalf, 2.5));
  const double t = 0.1, x0 = -kMazeHalf + 0.1, y0 = -kMazeHalf + 0.1;
  for (int i = 0; i < kMazeCells; ++i)
    for (int j = 0; j < kMazeCells; ++j) {
      // East wall of cell (i, j), unless opened or on the border (the room is the border).
      if (i + 1 < kMazeCells && !m.open_e[i][j]) {
        const double x = x0 + (i + 1) * kMazeCell;
        w.addSolid(box(x - t / 2, y0 + j * kMazeCell - t / 2, 0.0, x + t / 2, y0 + (j + 1) * kMazeCell + t / 2, 2.5));
      }
      if (j + 1 < kMazeCells && !m.open_n[i][j]) {
        const double y = y0 + (j + 1) * kMazeCell;
        w.addSolid(box(x0 + i * kMazeCell - t / 2, y - t / 2, 0.0, x0 + (i + 1) * kMazeCell + t / 2, y + t / 2, 2.5));
      }
    }
  return w;
}

std::vector<Transform> mazeTour(std::uint64_t seed, double fraction) {
  const MazeLayout m = mazeLayout(seed);
  const std::size_t n = std::max<std::size_t>(1, static_cast<std::size_t>(fraction * m.walk.size()));
  std::vector<Transform> poses;
  for (std::size_t k = 0; k < n && k < m.walk.size(); ++k) {
    const Vec3 p = mazeCellCentre(m.walk[k].first, m.walk[k].second);
    for (int y = 0; y < 8; ++y) poses.push_back(cameraPose(p, y * kPi / 4.0, 0.0));
  }
  return poses;
}

}  // namespace voxplore::sim
