// Test helpers for the grid cues' tests (not part of the library).
#ifndef SEEKMAP_CORE_NAVGRAPH_GRID_TEST_UTIL_H_
#define SEEKMAP_CORE_NAVGRAPH_GRID_TEST_UTIL_H_

#include <vector>

#include "core/navgraph/room_areas.h"

namespace seekmap::navgraph::testing {

// w x h cells at 0.05 m, outer walls two cells thick, the rest free.
inline FreeSpaceGrid WalledGrid(int w, int h) {
  FreeSpaceGrid g;
  g.width = w;
  g.height = h;
  g.resolution_m = 0.05;
  g.free.assign(static_cast<size_t>(w) * h, 1);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      if (x < 2 || y < 2 || x >= w - 2 || y >= h - 2) g.free[y * w + x] = 0;
    }
  }
  return g;
}

// Cells x0..x1, y0..y1 occupied.
inline void Block(FreeSpaceGrid* g, int x0, int y0, int x1, int y1) {
  for (int y = y0; y <= y1; ++y) {
    for (int x = x0; x <= x1; ++x) g->free[y * g->width + x] = 0;
  }
}

// Free components with the cuts' cells blocked, 4-connected.
inline int Components(FreeSpaceGrid g, const std::vector<DoorCut>& cuts) {
  for (const DoorCut& c : cuts) {
    const Eigen::Vector2d d = c.b - c.a;
    const int steps = static_cast<int>(d.norm() / (g.resolution_m / 3)) + 1;
    for (int s = 0; s <= steps; ++s) {
      const Eigen::Vector2d q = c.a + d * (static_cast<double>(s) / steps);
      const int cx = g.CellX(q.x()), cy = g.CellY(q.y());
      if (g.InBounds(cx, cy)) g.free[cy * g.width + cx] = 0;
    }
  }
  std::vector<int> seen(g.free.size(), 0), stack;
  int count = 0;
  for (size_t s = 0; s < g.free.size(); ++s) {
    if (!g.free[s] || seen[s]) continue;
    ++count;
    seen[s] = 1;
    stack.assign(1, static_cast<int>(s));
    while (!stack.empty()) {
      const int i = stack.back();
      stack.pop_back();
      const int x = i % g.width, y = i / g.width;
      const int nb[4][2] = {{x + 1, y}, {x - 1, y}, {x, y + 1}, {x, y - 1}};
      for (const auto& n : nb) {
        if (!g.IsFree(n[0], n[1]) || seen[n[1] * g.width + n[0]]) continue;
        seen[n[1] * g.width + n[0]] = 1;
        stack.push_back(n[1] * g.width + n[0]);
      }
    }
  }
  return count;
}

}  // namespace seekmap::navgraph::testing

#endif  // SEEKMAP_CORE_NAVGRAPH_GRID_TEST_UTIL_H_
