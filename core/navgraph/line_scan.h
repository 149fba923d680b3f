// One row of cells (on = 1) scanned for lines: a line runs from an on cell
// to an on cell with no stretch of off cells longer than max_gap, and is
// kept when it is at least min_len long with at least min_fill of it on.
// Shared by the wall-gap and the wall-layout cues.
#ifndef SEEKMAP_CORE_NAVGRAPH_LINE_SCAN_H_
#define SEEKMAP_CORE_NAVGRAPH_LINE_SCAN_H_

#include <cstdint>
#include <vector>

namespace seekmap::navgraph {

// Calls on_line(start, last) for each kept line, left to right.
template <typename LineFn>
void ScanLines(const std::vector<uint8_t>& on, int max_gap, int min_len, double min_fill,
               LineFn on_line) {
  const int n = static_cast<int>(on.size());
  int u = 0;
  while (u < n) {
    if (!on[u]) {
      ++u;
      continue;
    }
    // A line from on cell u: extend over gaps of at most max_gap.
    const int start = u;
    int last = u, filled = 0, k = u;
    while (k < n) {
      if (on[k]) {
        int e = k;
        while (e + 1 < n && on[e + 1]) ++e;
        filled += e - k + 1;
        last = e;
        k = e + 1;
        continue;
      }
      int g = k;
      while (g < n && !on[g]) ++g;
      if (g >= n || g - k > max_gap) break;
      k = g;
    }
    const int length = last - start + 1;
    if (length >= min_len && filled >= min_fill * length) on_line(start, last);
    u = last + 1;
  }
}

}  // namespace seekmap::navgraph

#endif  // SEEKMAP_CORE_NAVGRAPH_LINE_SCAN_H_
