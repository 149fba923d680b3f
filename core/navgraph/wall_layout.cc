#include "core/navgraph/wall_layout.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <map>
#include <numeric>
#include <utility>

#include "core/navgraph/line_scan.h"

namespace seekmap::navgraph {
namespace {

// A stretch of wall face along a row (or column): line index pos, cells
// begin..end along it.
struct Line {
  int pos = 0;
  int begin = 0;
  int end = 0;
  int Length() const { return end - begin + 1; }
};

// face(u, v): u along the line, v the line index; lines as ScanLines.
template <typename FaceFn>
std::vector<Line> FindLines(int len_u, int len_v, FaceFn face, int max_gap, int min_len,
                            double min_fill) {
  std::vector<Line> out;
  std::vector<uint8_t> f(len_u);
  for (int v = 0; v < len_v; ++v) {
    for (int u = 0; u < len_u; ++u) f[u] = face(u, v) ? 1 : 0;
    ScanLines(f, max_gap, min_len, min_fill, [&](int start, int last) {
      out.push_back({v, start, last});
    });
  }
  return out;
}

// Lines within merge_cells of the first of a group (by position) are one
// wall at their length-weighted mean position; covered[pos][u] = 1 where a
// line of a wall at pos lies.
std::map<int, std::vector<uint8_t>> Walls(std::vector<Line> lines, int merge_cells, int len_u) {
  std::sort(lines.begin(), lines.end(), [](const Line& a, const Line& b) { return a.pos < b.pos; });
  std::map<int, std::vector<uint8_t>> walls;
  size_t i = 0;
  while (i < lines.size()) {
    size_t j = i;
    double weight = 0, sum = 0;
    while (j < lines.size() && lines[j].pos - lines[i].pos <= merge_cells) {
      weight += lines[j].Length();
      sum += static_cast<double>(lines[j].Length()) * lines[j].pos;
      ++j;
    }
    std::vector<uint8_t>& covered = walls[static_cast<int>(std::lround(sum / weight))];
    covered.resize(len_u, 0);
    for (size_t k = i; k < j; ++k) {
      std::fill(covered.begin() + lines[k].begin, covered.begin() + lines[k].end + 1, 1);
    }
    i = j;
  }
  return walls;
}

std::vector<int> Boundaries(const std::map<int, std::vector<uint8_t>>& walls, int len) {
  std::vector<int> b{0};
  for (const auto& [pos, covered] : walls) {
    if (pos > 0 && pos < len) b.push_back(pos);
  }
  b.push_back(len);
  return b;
}

// Share of [from, to) covered by the wall at pos (0 when there is none).
double Cover(const std::map<int, std::vector<uint8_t>>& walls, int pos, int from, int to) {
  const auto it = walls.find(pos);
  if (it == walls.end() || to <= from) return 0.0;
  int n = 0;
  for (int u = from; u < to; ++u) n += it->second[u];
  return static_cast<double>(n) / (to - from);
}

}  // namespace

WallLayout FindWallLayout(const FreeSpaceGrid& grid, const WallLayoutOptions& o) {
  WallLayout out;
  const int w = grid.width, h = grid.height;
  if (w <= 0 || h <= 0) return out;
  const double res = grid.resolution_m;
  // Wall faces, widened by a cell across their direction.
  std::vector<uint8_t> hface(static_cast<size_t>(w) * h, 0), vface(hface.size(), 0);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      if (grid.IsFree(x, y)) continue;
      if (grid.IsFree(x, y - 1) || grid.IsFree(x, y + 1)) hface[y * w + x] = 1;
      if (grid.IsFree(x - 1, y) || grid.IsFree(x + 1, y)) vface[y * w + x] = 1;
    }
  }
  auto h_band = [&](int x, int y) {
    for (int dy = -1; dy <= 1; ++dy) {
      if (y + dy >= 0 && y + dy < h && hface[(y + dy) * w + x]) return true;
    }
    return false;
  };
  auto v_band = [&](int x, int y) {
    for (int dx = -1; dx <= 1; ++dx) {
      if (x + dx >= 0 && x + dx < w && vface[y * w + x + dx]) return true;
    }
    return false;
  };
  const int max_gap = std::max(1, static_cast<int>(std::floor(o.max_gap_m / res)));
  const int min_len = std::max(1, static_cast<int>(std::ceil(o.min_length_m / res)));
  const int merge = std::max(0, static_cast<int>(std::lround(o.merge_m / res)));
  const auto rows =
      Walls(FindLines(
                w, h, [&](int u, int v) { return h_band(u, v); }, max_gap, min_len, o.min_fill),
            merge, w);
  const auto cols =
      Walls(FindLines(
                h, w, [&](int u, int v) { return v_band(v, u); }, max_gap, min_len, o.min_fill),
            merge, h);
  out.ys = Boundaries(rows, h);
  out.xs = Boundaries(cols, w);
  const int nx = static_cast<int>(out.xs.size()) - 1, ny = static_cast<int>(out.ys.size()) - 1;

  // Free cells per layout cell (integral image).
  std::vector<int64_t> integral(static_cast<size_t>(w + 1) * (h + 1), 0);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      integral[(y + 1) * (w + 1) + x + 1] = integral[y * (w + 1) + x + 1] +
                                            integral[(y + 1) * (w + 1) + x] -
                                            integral[y * (w + 1) + x] + (grid.IsFree(x, y) ? 1 : 0);
    }
  }
  auto free_cells = [&](int x0, int y0, int x1, int y1) {  // [x0, x1) x [y0, y1)
    return integral[y1 * (w + 1) + x1] - integral[y0 * (w + 1) + x1] - integral[y1 * (w + 1) + x0] +
           integral[y0 * (w + 1) + x0];
  };
  std::vector<uint8_t> inside(static_cast<size_t>(nx) * ny, 0);
  for (int j = 0; j < ny; ++j) {
    for (int i = 0; i < nx; ++i) {
      const int64_t area =
          static_cast<int64_t>(out.xs[i + 1] - out.xs[i]) * (out.ys[j + 1] - out.ys[j]);
      const int64_t f = free_cells(out.xs[i], out.ys[j], out.xs[i + 1], out.ys[j + 1]);
      inside[j * nx + i] = f > 0 && static_cast<double>(f) >= o.min_free_share * area;
    }
  }
  // Rooms: inside cells joined across edges the walls do not cover.
  std::vector<int> parent(inside.size());
  std::iota(parent.begin(), parent.end(), 0);
  std::function<int(int)> find = [&](int v) {
    return parent[v] == v ? v : parent[v] = find(parent[v]);
  };
  auto vertical_cover = [&](int i, int j) {  // edge between (i - 1, j) and (i, j)
    return Cover(cols, out.xs[i], out.ys[j], out.ys[j + 1]);
  };
  auto horizontal_cover = [&](int i, int j) {  // edge between (i, j - 1) and (i, j)
    return Cover(rows, out.ys[j], out.xs[i], out.xs[i + 1]);
  };
  for (int j = 0; j < ny; ++j) {
    for (int i = 0; i < nx; ++i) {
      const int c = j * nx + i;
      if (!inside[c]) continue;
      if (i > 0 && inside[c - 1] && vertical_cover(i, j) < o.min_cover) {
        parent[find(c)] = find(c - 1);
      }
      if (j > 0 && inside[c - nx] && horizontal_cover(i, j) < o.min_cover) {
        parent[find(c)] = find(c - nx);
      }
    }
  }
  out.room.assign(inside.size(), -1);
  std::map<int, int32_t> ids;
  for (size_t c = 0; c < inside.size(); ++c) {
    if (!inside[c]) continue;
    const auto it = ids.emplace(find(static_cast<int>(c)), static_cast<int32_t>(ids.size())).first;
    out.room[c] = it->second;
  }
  // Cuts: the common edges of different rooms, on the wall's row/column.
  for (int j = 0; j < ny; ++j) {
    for (int i = 0; i < nx; ++i) {
      const int c = j * nx + i;
      if (out.room[c] < 0) continue;
      if (i > 0 && out.room[c - 1] >= 0 && out.room[c - 1] != out.room[c]) {
        out.cuts.push_back(
            {grid.CellCentre(out.xs[i], out.ys[j]), grid.CellCentre(out.xs[i], out.ys[j + 1] - 1)});
      }
      if (j > 0 && out.room[c - nx] >= 0 && out.room[c - nx] != out.room[c]) {
        out.cuts.push_back(
            {grid.CellCentre(out.xs[i], out.ys[j]), grid.CellCentre(out.xs[i + 1] - 1, out.ys[j])});
      }
    }
  }
  return out;
}

}  // namespace seekmap::navgraph
