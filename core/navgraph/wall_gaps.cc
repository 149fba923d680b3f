#include "core/navgraph/wall_gaps.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "core/navgraph/line_scan.h"

namespace seekmap::navgraph {
namespace {

struct Run {
  int line;   // v of the band row
  int begin;  // first free u
  int end;    // last free u
};

// free(u, v) on a transposable view: u along the line, v across.
template <typename FreeFn>
std::vector<Run> FindGapRuns(int len_u, int len_v, FreeFn free, const WallGapOptions& o,
                             double res) {
  const int max_gap = std::max(1, static_cast<int>(std::floor(o.max_gap_m / res)));
  const int min_len = std::max(1, static_cast<int>(std::ceil(o.min_length_m / res)));
  const int b = std::max(0, o.band_cells);
  std::vector<Run> runs;
  const int k_free = std::max(1, o.side_cells);
  // 1: the band is occupied there and free space lies within k_free cells
  // on both sides of it (a thin wall between two free areas); 0 otherwise.
  std::vector<uint8_t> occ(len_u);
  auto side_free = [&](int u, int v0, int dir) {
    for (int k = 1; k <= k_free; ++k) {
      const int v = v0 + dir * k;
      if (v < 0 || v >= len_v) return false;
      if (free(u, v)) return true;
    }
    return false;
  };
  for (int v = b; v + b < len_v; ++v) {
    for (int u = 0; u < len_u; ++u) {
      bool any = false;
      for (int dv = -b; dv <= b && !any; ++dv) any = !free(u, v + dv);
      occ[u] = (any && side_free(u, v + b, 1) && side_free(u, v - b, -1)) ? 1 : 0;
    }
    ScanLines(occ, max_gap, min_len, o.min_fill, [&](int start, int last) {
      for (int dv = -b; dv <= b; ++dv) {
        int x = start;
        while (x <= last) {
          if (!free(x, v + dv)) {
            ++x;
            continue;
          }
          int e = x;
          while (e + 1 <= last && free(e + 1, v + dv)) ++e;
          runs.push_back({v + dv, x, e});
          x = e + 1;
        }
      }
    });
  }
  return runs;
}

}  // namespace

std::vector<DoorCut> FindWallGaps(const FreeSpaceGrid& grid, const WallGapOptions& options) {
  std::vector<DoorCut> cuts;
  const double res = grid.resolution_m;
  for (const Run& r : FindGapRuns(
           grid.width, grid.height, [&](int u, int v) { return grid.IsFree(u, v); }, options,
           res)) {
    cuts.push_back({grid.CellCentre(r.begin, r.line), grid.CellCentre(r.end, r.line)});
  }
  for (const Run& r : FindGapRuns(
           grid.height, grid.width, [&](int u, int v) { return grid.IsFree(v, u); }, options,
           res)) {
    cuts.push_back({grid.CellCentre(r.line, r.begin), grid.CellCentre(r.line, r.end)});
  }
  return cuts;
}

}  // namespace seekmap::navgraph
