#include "core/navgraph/grid_doorways.h"

#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

namespace seekmap::navgraph {
namespace {

struct Hit {
  int line;   // row (or column) index
  int begin;  // first free cell along the line
  int end;    // last free cell
};

// Works on a transposable view: free(u, v) with u along the run, v across.
template <typename FreeFn>
std::vector<Hit> FindRuns(int len_u, int len_v, FreeFn free, const GridDoorwayOptions& o,
                          double res) {
  const int min_w = static_cast<int>(std::ceil(o.min_width_m / res));
  const int max_w = static_cast<int>(std::floor(o.max_width_m / res));
  const int depth = std::max(1, static_cast<int>(std::lround(o.max_depth_m / res)));
  const int widen = std::max(1, static_cast<int>(std::lround(o.widen_m / res)));
  // Run length through (u, v) along u, capped at max_w + widen + 1.
  const int cap = max_w + widen + 1;
  auto run_at = [&](int u, int v) {
    if (!free(u, v)) return 0;
    int a = u, b = u;
    while (a - 1 >= 0 && free(a - 1, v) && b - a < cap) --a;
    while (b + 1 < len_u && free(b + 1, v) && b - a < cap) ++b;
    return b - a + 1;
  };
  std::vector<Hit> hits;
  for (int v = 0; v < len_v; ++v) {
    int u = 0;
    while (u < len_u) {
      if (!free(u, v)) {
        ++u;
        continue;
      }
      int e = u;
      while (e + 1 < len_u && free(e + 1, v)) ++e;
      const int w = e - u + 1;
      // Bounded by occupied cells (or the border) on both ends by construction.
      if (w >= min_w && w <= max_w) {
        const int mid = (u + e) / 2;
        bool ok = true;
        for (int side : {1, -1}) {
          bool widened = false;
          for (int k = 1; k <= depth; ++k) {
            const int vv = v + side * k;
            if (vv < 0 || vv >= len_v || !free(mid, vv)) break;
            const int r = run_at(mid, vv);
            if (r < w) break;  // not the narrowest
            if (r >= w + widen) {
              widened = true;
              break;
            }
          }
          if (!widened) {
            ok = false;
            break;
          }
        }
        if (ok) hits.push_back({v, u, e});
      }
      u = e + 1;
    }
  }
  // Suppress overlapping hits of one opening: group hits on consecutive lines
  // with overlapping spans, keep the middle one.
  std::vector<DoorCut> unused;
  std::vector<Hit> kept;
  std::vector<bool> used(hits.size(), false);
  for (size_t i = 0; i < hits.size(); ++i) {
    if (used[i]) continue;
    std::vector<size_t> group = {i};
    used[i] = true;
    for (size_t g = 0; g < group.size(); ++g) {
      const Hit& h = hits[group[g]];
      for (size_t j = i + 1; j < hits.size(); ++j) {
        if (used[j] || std::abs(hits[j].line - h.line) > 1) continue;
        if (hits[j].begin > h.end || hits[j].end < h.begin) continue;
        used[j] = true;
        group.push_back(j);
      }
    }
    std::sort(group.begin(), group.end(),
              [&](size_t a, size_t b) { return hits[a].line < hits[b].line; });
    kept.push_back(hits[group[group.size() / 2]]);
  }
  return kept;
}

}  // namespace

bool WallsContinue(const FreeSpaceGrid& grid, const Eigen::Vector2d& a, const Eigen::Vector2d& b,
                   double min_wall_m, double min_long_wall_m) {
  if (min_wall_m <= 0.0) return true;
  const Eigen::Vector2d along = b - a;
  if (along.norm() < 1e-9) return false;
  const Eigen::Vector2d u = along.normalized();
  const Eigen::Vector2d perp(-u.y(), u.x());
  const double res = grid.resolution_m;
  const double step = res / 2.0;
  // Obstacles along `dir` from `from` for min_wall_m, within two cells of
  // the line through `from` along `dir`.
  auto continues_for = [&](const Eigen::Vector2d& from, const Eigen::Vector2d& dir, double length) {
    const Eigen::Vector2d side(-dir.y(), dir.x());
    for (double t = 0.0; t <= length; t += step) {
      bool hit = false;
      for (double off : {-2 * res, -res, 0.0, res, 2 * res}) {
        const Eigen::Vector2d r = from + t * dir + off * side;
        if (!grid.IsFree(grid.CellX(r.x()), grid.CellY(r.y()))) {
          hit = true;
          break;
        }
      }
      if (!hit) return false;
    }
    return true;
  };
  auto continues = [&](const Eigen::Vector2d& from, const Eigen::Vector2d& dir) {
    return continues_for(from, dir, min_wall_m);
  };
  // At least one jamb's wall runs on in line with the opening.
  bool long_wall = min_long_wall_m <= 0.0;
  auto occupied_at = [&](const Eigen::Vector2d& q) {
    return !grid.IsFree(grid.CellX(q.x()), grid.CellY(q.y()));
  };
  for (const auto& [start, dir] : {std::pair(a, Eigen::Vector2d(-u)), std::pair(b, u)}) {
    double t = 0.0;
    // Step onto the obstacle.
    while (t <= 0.2 + res && !occupied_at(start + t * dir)) t += step;
    if (t > 0.2 + res) return false;
    const Eigen::Vector2d jamb = start + t * dir;
    // A wall in line with the opening, or one meeting it at a right angle
    // (a door next to a room's corner).
    if (!continues(jamb, dir) && !continues(jamb, perp) && !continues(jamb, -perp)) return false;
    long_wall = long_wall || continues_for(jamb, dir, min_long_wall_m);
  }
  return long_wall;
}

int RefuteDoorsByMap(const FreeSpaceGrid& grid, double min_wall_m, double min_long_wall_m,
                     NavGraph* graph) {
  int refuted = 0;
  for (const Node& n : graph->nodes()) {
    if (!n.IsDoor()) continue;
    if (WallsContinue(grid, {n.door.ax_m, n.door.ay_m}, {n.door.bx_m, n.door.by_m}, min_wall_m,
                      min_long_wall_m)) {
      continue;
    }
    graph->mutable_node(n.id).kind = NodeKind::kFalseDoor;
    ++refuted;
  }
  return refuted;
}

std::vector<DoorCut> FindGridDoorways(const FreeSpaceGrid& grid,
                                      const GridDoorwayOptions& options) {
  std::vector<DoorCut> cuts;
  const double res = grid.resolution_m;
  // Runs along x (rows): u = x, v = y.
  for (const Hit& h : FindRuns(
           grid.width, grid.height, [&](int u, int v) { return grid.IsFree(u, v); }, options,
           res)) {
    const DoorCut cut{grid.CellCentre(h.begin, h.line), grid.CellCentre(h.end, h.line)};
    if (WallsContinue(grid, cut.a, cut.b, options.min_wall_m, options.min_long_wall_m)) {
      cuts.push_back(cut);
    }
  }
  // Runs along y (columns): u = y, v = x.
  for (const Hit& h : FindRuns(
           grid.height, grid.width, [&](int u, int v) { return grid.IsFree(v, u); }, options,
           res)) {
    const DoorCut cut{grid.CellCentre(h.line, h.begin), grid.CellCentre(h.line, h.end)};
    if (WallsContinue(grid, cut.a, cut.b, options.min_wall_m, options.min_long_wall_m)) {
      cuts.push_back(cut);
    }
  }
  return cuts;
}

}  // namespace seekmap::navgraph
