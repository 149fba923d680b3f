#include "core/vision/rfch_detector.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <limits>
#include <map>
#include <memory>
#include <mutex>
#include <utility>

#include "absl/strings/str_cat.h"
#include "core/common/check.h"

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace seekmap::vision {
namespace {

// Number of pixel pairs (offsets of `offsets`) with both pixels inside a
// window x window square: the normaliser of every full window.
int64_t WindowPairCount(int window_w, int window_h, const std::vector<PairOffset>& offsets) {
  int64_t n = 0;
  for (const PairOffset& o : offsets) {
    const int64_t nx = window_w - std::abs(o.dx), ny = window_h - std::abs(o.dy);
    if (nx > 0 && ny > 0) n += nx * ny;
  }
  return n;
}

// Scene-wide bin weights for DetectorOptions::scene_ratio.
std::vector<float> SceneRatioWeights(const std::vector<float>& model,
                                     const std::vector<int64_t>& scene_counts, int64_t scene_pairs,
                                     SceneWeighting mode) {
  std::vector<float> w(model.size(), 1.0f);
  if (scene_pairs <= 0) return w;
  const double inv = 1.0 / static_cast<double>(scene_pairs);
  for (size_t b = 0; b < model.size(); ++b) {
    const double hs = static_cast<double>(scene_counts[b]) * inv;
    if (mode == SceneWeighting::kRatio) {
      if (hs > model[b]) w[b] = static_cast<float>(model[b] / hs);
    } else {
      w[b] = model[b] > 0 ? static_cast<float>(std::max(0.0, 1.0 - hs / model[b])) : 0.0f;
    }
  }
  return w;
}

// Similarity of a window's integer pair counts with the model; `counts` is
// reset to zero on the way. Shared by the fast and the naive path so that
// equal counts give bit-identical votes.
float Match(const std::vector<float>& model, const float* weights, int32_t* counts, float inv_pairs,
            Similarity similarity) {
  const size_t n = model.size();
  float s = 0;
  if (similarity == Similarity::kIntersection) {
    for (size_t b = 0; b < n; ++b) {
      const float hw = static_cast<float>(counts[b]) * inv_pairs;
      counts[b] = 0;
      const float m = std::min(model[b], hw);
      s += weights != nullptr ? m * weights[b] : m;
    }
    return s;
  }
  for (size_t b = 0; b < n; ++b) {
    const float hw = static_cast<float>(counts[b]) * inv_pairs;
    counts[b] = 0;
    const float sum = model[b] + hw;
    if (sum > 0) {
      const float d = model[b] - hw;
      s += (weights != nullptr ? weights[b] : 1.0f) * d * d / sum;
    }
  }
  return 1.0f - 0.5f * s;
}

// Match for kIntersection over the bins set in `present` (num_words
// 64-bit words, bin b = bit b % 64 of word b / 64), ascending. Bit-identical
// to Match when every other bin has count 0: each skipped term is
// min(model, 0) (times a finite weight) = +0, and adding +0 to a sum of
// non-negative terms leaves it unchanged. Resets those counts and bits.
float MatchPresent(const std::vector<float>& model, const float* weights, int32_t* counts,
                   float inv_pairs, uint64_t* present, int num_words) {
  float s = 0;
  for (int i = 0; i < num_words; ++i) {
    uint64_t bits = present[i];
    present[i] = 0;
    while (bits != 0) {
      const int b = i * 64 + __builtin_ctzll(bits);
      bits &= bits - 1;
      const float hw = static_cast<float>(counts[b]) * inv_pairs;
      counts[b] = 0;
      const float m = std::min(model[b], hw);
      s += weights != nullptr ? m * weights[b] : m;
    }
  }
  return s;
}

// log2 of ComputeVotes' slots per relative cell offset: the smallest power
// of two >= N^2 (one slot per ordered label pair).
int SlotShift(int num_labels) {
  int shift = 0;
  while ((int64_t{1} << shift) < static_cast<int64_t>(num_labels) * num_labels) ++shift;
  return shift;
}

// ComputeVotes' scratch: relative cell offsets times the slots per offset.
int64_t VoteScratchSlots(int num_labels, int d_max_px, int step_px) {
  const int64_t reach = (d_max_px + step_px - 1) / step_px;
  return (reach + 1) * (2 * reach + 1) * (int64_t{1} << SlotShift(num_labels));
}
constexpr int64_t kMaxVoteScratchSlots = int64_t{1} << 28;

// Longest run (pixels): bounds the pair-count table.
constexpr int kMaxRunPx = 16;

// ComputeVotes' pair-count tables for runs of at most max_run px and rows
// whose dx intervals have the given widths (see there), built once per
// parameter set and shared (read-only) by all calls and threads.
std::shared_ptr<const std::vector<int32_t>> PairCountTables(int max_run, int max_dx,
                                                            const std::vector<int>& widths) {
  using Key = std::pair<std::pair<int, int>, std::vector<int>>;
  static std::mutex* mutex = new std::mutex;
  static auto* cache = new std::map<Key, std::shared_ptr<const std::vector<int32_t>>>;
  Key key{{max_run, max_dx}, widths};
  {
    std::lock_guard<std::mutex> lock(*mutex);
    auto it = cache->find(key);
    if (it != cache->end()) return it->second;
  }
  const int f_origin = 2 * max_dx + max_run + 1;
  const int f_stride = f_origin + max_run + 2 * max_dx + 2;
  const size_t f_slice = static_cast<size_t>(max_run + 1) * f_stride;  // one n1
  std::vector<int32_t> f_table((max_run + 1) * f_slice, 0);
  for (int n1 = 1; n1 <= max_run; ++n1) {
    for (int n2 = 1; n2 <= max_run; ++n2) {
      const int32_t* prev =
          f_table.data() + (n1 - 1) * f_slice + static_cast<size_t>(n2) * f_stride;
      int32_t* f = f_table.data() + n1 * f_slice + static_cast<size_t>(n2) * f_stride;
      for (int i = 0; i < f_stride; ++i) f[i] = prev[i] + std::clamp(n1 - (i - f_origin), 0, n2);
    }
  }
  const size_t g_size = (max_run + 1) * f_slice;  // one width
  auto g_table = std::make_shared<std::vector<int32_t>>(widths.size() * g_size, 0);
  for (size_t wi = 0; wi < widths.size(); ++wi) {
    const int w = std::min(widths[wi], f_stride);
    for (size_t row = 0; row < static_cast<size_t>(max_run + 1) * (max_run + 1); ++row) {
      const int32_t* f = f_table.data() + row * f_stride;
      int32_t* g = g_table->data() + wi * g_size + row * f_stride;
      // m + w beyond the table (left 0) never occurs.
      for (int i = 0; i + w < f_stride; ++i) g[i] = f[i] - f[i + w];
    }
  }
  std::lock_guard<std::mutex> lock(*mutex);
  if (cache->size() >= 16) cache->clear();  // a handful of parameter sets in practice
  return cache->emplace(std::move(key), std::move(g_table)).first->second;
}

double ThreadCpuSeconds() {
  timespec t;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

VoteMatrix EmptyMatrix(const LabelImage& labels, const DetectorOptions& options) {
  VoteMatrix m;
  m.window_px = options.window_px;
  m.window_height_px = options.WindowHeight();
  m.step_px = options.step_px;
  if (labels.width >= m.window_px && labels.height >= m.window_height_px) {
    m.cols = (labels.width - m.window_px) / options.step_px + 1;
    m.rows = (labels.height - m.window_height_px) / options.step_px + 1;
  }
  m.votes.assign(static_cast<size_t>(m.rows) * m.cols, 0.0f);
  return m;
}

// Scene histogram counts over the grid area for scene_ratio (naive path).
std::vector<int64_t> SceneCounts(const LabelImage& labels, int x_end, int y_end,
                                 const std::vector<PairOffset>& offsets,
                                 const std::vector<int32_t>& bins, int n, int64_t* pairs) {
  std::vector<int64_t> counts(NumPairBins(n), 0);
  *pairs = 0;
  for (int y = 0; y < y_end; ++y) {
    for (int x = 0; x < x_end; ++x) {
      const int a = labels.At(x, y);
      for (const PairOffset& o : offsets) {
        const int qx = x + o.dx, qy = y + o.dy;
        if (qx < 0 || qx >= x_end || qy >= y_end) continue;
        ++*pairs;
        const int b = labels.At(qx, qy);
        if (a >= 0 && b >= 0) ++counts[bins[a * n + b]];
      }
    }
  }
  return counts;
}

}  // namespace

bool DetectorOptions::IsValid(std::string* error) const {
  if (window_px < 2 || step_px < 1 || window_px % step_px != 0) {
    *error = "window_px must be >= 2 and a multiple of step_px >= 1";
    return false;
  }
  if (window_height_px != 0 && (window_height_px < 2 || window_height_px % step_px != 0)) {
    *error = "window_height_px must be 0 or >= 2 and a multiple of step_px";
    return false;
  }
  if (!(window_object_fraction >= 0 && window_object_fraction <= 4)) {
    *error = "window_object_fraction must be in [0, 4]";
    return false;
  }
  return true;
}

DetectorOptions EffectiveOptions(const ObjectModel& model, const DetectorOptions& options) {
  DetectorOptions out = options;
  if (options.window_object_fraction > 0) {
    const double f = options.window_object_fraction;
    const double short_side = f * std::min(model.object_width, model.object_height);
    // Step: half the short side, a multiple of 4 px, at least 4.
    const int step = std::max(4, static_cast<int>(std::lround(short_side / 8.0)) * 4);
    auto fit = [&](double side) {
      return std::max(2 * step, static_cast<int>(std::lround(side / step)) * step);
    };
    if (options.window_object_shape) {
      out.window_px = fit(f * model.object_width);
      out.window_height_px = fit(f * model.object_height);
    } else {
      out.window_px = fit(short_side);
      out.window_height_px = 0;
    }
    out.step_px = step;
    out.window_object_fraction = 0;
  }
  return out;
}

absl::Status CheckVoteScratch(const ObjectModel& model, const DetectorOptions& options) {
  if (VoteScratchSlots(model.clusters.size(), model.d_max_px, options.step_px) >
      kMaxVoteScratchSlots) {
    return absl::InvalidArgumentError(absl::StrCat(
        "object '", model.name, "': ", model.clusters.size(), " clusters with d_max ",
        model.d_max_px, " px and a window step of ", options.step_px,
        " px need more than 2^28 vote counters; use fewer clusters or a smaller d_max"));
  }
  return absl::OkStatus();
}

VoteMatrix ComputeVotesNaive(const LabelImage& labels, const ObjectModel& model,
                             const DetectorOptions& options) {
  VoteMatrix m = EmptyMatrix(labels, options);
  if (m.votes.empty()) return m;
  const int n = model.clusters.size();
  const int win = options.window_px, win_h = options.WindowHeight(), step = options.step_px;
  const std::vector<PairOffset> offsets = PairOffsets(model.d_max_px);
  const std::vector<int32_t> bins = PairBinTable(n);
  const float inv_pairs = 1.0f / static_cast<float>(WindowPairCount(win, win_h, offsets));
  std::vector<float> weights;
  if (options.scene_ratio != SceneWeighting::kNone) {
    int64_t pairs = 0;
    const int x_end = (labels.width / step) * step, y_end = (labels.height / step) * step;
    const std::vector<int64_t> scene = SceneCounts(labels, x_end, y_end, offsets, bins, n, &pairs);
    weights = SceneRatioWeights(model.histogram, scene, pairs, options.scene_ratio);
  }
  std::vector<int32_t> counts(NumPairBins(n), 0);
  for (int r = 0; r < m.rows; ++r) {
    for (int c = 0; c < m.cols; ++c) {
      const int x0 = c * step, y0 = r * step;
      for (int y = y0; y < y0 + win_h; ++y) {
        for (int x = x0; x < x0 + win; ++x) {
          const int a = labels.At(x, y);
          if (a < 0) continue;
          for (const PairOffset& o : offsets) {
            const int qx = x + o.dx, qy = y + o.dy;
            if (qx < x0 || qx >= x0 + win || qy >= y0 + win_h) continue;
            const int b = labels.At(qx, qy);
            if (b >= 0) ++counts[bins[a * n + b]];
          }
        }
      }
      m.votes[static_cast<size_t>(r) * m.cols + c] =
          Match(model.histogram, weights.empty() ? nullptr : weights.data(), counts.data(),
                inv_pairs, options.similarity);
    }
  }
  return m;
}

VoteMatrix ComputeVotes(const LabelImage& labels, const ObjectModel& model,
                        const DetectorOptions& options, VoteStats* stats) {
  VoteMatrix m = EmptyMatrix(labels, options);
  if (m.votes.empty()) return m;
  const int n = model.clusters.size();
  const int nbins = NumPairBins(n);
  const int step = options.step_px;
  const int kx = options.window_px / step, ky = options.WindowHeight() / step;  // cells per window
  const int ncx = labels.width / step, ncy = labels.height / step;
  const int x_end = ncx * step, y_end = ncy * step;
  const std::vector<PairOffset> offsets = PairOffsets(model.d_max_px);
  const std::vector<int32_t> bins = PairBinTable(n);
  const float inv_pairs = 1.0f / static_cast<float>(WindowPairCount(
                                     options.window_px, options.WindowHeight(), offsets));
  const double t0 = stats != nullptr ? ThreadCpuSeconds() : 0;

  // Canonical cell offsets r = (rx, ry): ry in [0, R], rx in [-R, R], with
  // ry > 0 or rx >= 0, R = ceil(d_max / step): every pixel pair lies in
  // two cells at most R apart. Index ry * (2R + 1) + rx + R. (When R > k - 1
  // the blocks of cells farther apart than k - 1 are in no window; counting
  // them anyway spares the pair loop a clamp.)
  const int reach = (model.d_max_px + step - 1) / step;
  const int span = 2 * reach + 1;
  const int num_rel = (reach + 1) * span;
  auto rel_index = [&](int rx, int ry) { return ry * span + rx + reach; };
  // Sparse (bin, count) lists, one flat array: cell c's pairs with offset
  // index ri are entries[block_begin[c * num_rel + ri] ..
  // block_begin[c * num_rel + ri + 1]). The non-canonical indices (rx < 0,
  // ry = 0) hold pairs with the cell rx to the left, i.e. part of that
  // cell's block (-rx, 0).
  std::vector<std::pair<int32_t, int32_t>> entries;
  std::vector<int32_t> block_begin(static_cast<size_t>(ncx) * ncy * num_rel + 1, 0);

  // Per row distance dy the offsets' dx form one interval [dx_lo, dx_hi]
  // (PairOffsets: a half disc; d_max 0: dy = 0, dx in [0, 0]).
  int max_dy = 0;
  for (const PairOffset& o : offsets) max_dy = std::max(max_dy, o.dy);
  std::vector<int> dx_lo(max_dy + 1, std::numeric_limits<int>::max()),
      dx_hi(max_dy + 1, std::numeric_limits<int>::min()), dx_count(max_dy + 1, 0);
  for (const PairOffset& o : offsets) {
    dx_lo[o.dy] = std::min(dx_lo[o.dy], o.dx);
    dx_hi[o.dy] = std::max(dx_hi[o.dy], o.dx);
    ++dx_count[o.dy];
  }
  int max_dx = 0;
  for (int dy = 0; dy <= max_dy; ++dy) {
    if (dx_count[dy] != dx_hi[dy] - dx_lo[dy] + 1) {
      SEEKMAP_CHECK(false, "ComputeVotes: pair offsets of row %d are not an interval", dy);
    }
    max_dx = std::max({max_dx, dx_hi[dy], -dx_lo[dy]});
  }

  // Pair counts between two runs in O(1) with one table look-up. Runs are
  // at most max_run pixels long (cut at cell borders and every max_run px).
  // For runs a (x1 = a.begin + u, u < n1) and b (x2 = b.begin + v, v < n2),
  // reflecting u and v gives #{x2 - x1 >= t} = F_{n1,n2}(t + a.end + 1 -
  // b.end - 1) with F_{n1,n2}(m) = #{(u, v): u - v >= m}, so the pairs with
  // x2 - x1 in [lo, hi] number F(lo + a.end + 1 - (b.end + 1)) -
  // F(hi + a.end + 2 - (b.end + 1)). Tabulated (recurrence over n1:
  // F_{n1,n2}(m) = F_{n1-1,n2}(m) + clamp(n1 - m, 0, n2)) at
  // f_table[(n1 * (max_run + 1) + n2) * f_stride + m + f_origin] for every m
  // that occurs: -(2 max_dx + max_run) <= m <= max_run + 2 max_dx + 1, and
  // the count F(m) - F(m + hi - lo + 1) at g_table[width_index(hi - lo + 1)
  // * g_size + the same index].
  const int max_run = std::min(step, kMaxRunPx);
  const int f_origin = 2 * max_dx + max_run + 1;
  const int f_stride = f_origin + max_run + 2 * max_dx + 2;
  const size_t f_slice = static_cast<size_t>(max_run + 1) * f_stride;  // one n1
  // The counts themselves, G_w(m) = F(m) - F(m + w), one table per interval
  // width w of the rows (width_index[dy] its index): one look-up per run
  // pair. They depend on the parameters only and are shared between calls.
  std::vector<int> width_index(max_dy + 1);
  std::vector<int> widths;
  for (int dy = 0; dy <= max_dy; ++dy) {
    const int w = dx_hi[dy] - dx_lo[dy] + 1;
    const auto it = std::find(widths.begin(), widths.end(), w);
    width_index[dy] = static_cast<int>(it - widths.begin());
    if (it == widths.end()) widths.push_back(w);
  }
  const size_t g_size = (max_run + 1) * f_slice;  // one width
  const std::shared_ptr<const std::vector<int32_t>> g_tables =
      PairCountTables(max_run, max_dx, widths);
  const int32_t* g_table = g_tables->data();

  // Per-cell dense scratch, one row of slot_stride per relative offset incl.
  // the non-canonical same-row ones to the left (rx < 0, ry = 0), stored at
  // index rel_index(rx, 0) < rel_index(0, 0). Within a row the slot is the
  // ordered label pair a * n + b (a of the run in this cell): both parts
  // are then plain sums of per-run values, with no pair-bin lookup per run
  // pair; the flush maps them to the unordered bins (count_bins), where
  // pairs that are not counted go to the trash bin nbins. touched: the
  // slots in order of their first addition since the last flush (appended
  // always, kept when the slot was 0), so the flush visits only those.
  const int slot_shift = SlotShift(n);
  const int slot_stride = 1 << slot_shift, trash = nbins;
  // Slots are int32 indices (CheckVoteScratch).
  SEEKMAP_CHECK(VoteScratchSlots(n, model.d_max_px, step) <= kMaxVoteScratchSlots,
                "ComputeVotes: too many clusters for d_max / step (%d, %d / %d)", n, model.d_max_px,
                step);
  std::vector<int32_t> scratch(static_cast<size_t>(num_rel) * slot_stride, 0);
  std::vector<int32_t> touched(static_cast<size_t>(num_rel) * slot_stride + 1);
  int32_t num_touched = 0;
  std::vector<int32_t> rel_fill(num_rel + 1);

  // Runs: maximal horizontal stretches of one non-background label inside
  // one cell row segment (cut at cell borders, every max_run px and at
  // x_end), built row by row as the cell rows need them. Background pixels
  // are never visited again. For a row y and x in [0, x_end], in a ring of
  // the ring_rows rows one cell row reaches: ends_from[(y % ring_rows) *
  // (x_end + 1) + x] = the first run of the row ending at or after x,
  // starts_from[...] = the first beginning at or after x (the row's end
  // index when there is none).
  //
  // Runs are stored as a structure of arrays so that pass 1 below reads the
  // data of kBlock consecutive runs with vector loads; the arrays are kept
  // at least kBlock entries longer than num_runs for those reads.
  struct RunArrays {
    std::vector<int32_t> begin, end, label;
    std::vector<int32_t> f_offset;    // n * f_stride - (end + 1): G index part
    std::vector<int32_t> cell_label;  // cell column * slot_stride + label
    void Resize(size_t size) {
      for (std::vector<int32_t>* v : {&begin, &end, &label, &f_offset, &cell_label})
        v->resize(size);
    }
  };
  constexpr int kBlock = 8;
  RunArrays runs;
  int32_t num_runs = 0;
  runs.Resize(static_cast<size_t>(x_end) * y_end / 4 + x_end + kBlock);
  // Each row's entries run from x = -max_dx to x_end + max_dx, so that the
  // candidate look-ups below need no clamp at the image's sides.
  // The right padding also takes the surplus of the fixed-width fills below.
  const size_t row_len = static_cast<size_t>(x_end) + 1 + max_dx + std::max(max_dx, kMaxRunPx);
  const int ring_rows = step + max_dy;
  std::vector<int32_t> ends_from(row_len * ring_rows), starts_from(row_len * ring_rows);
  int rows_built = 0;
  // A copy of the row with kMaxRunPx sentinels (no label) after x_end, so
  // that a run's end is found with one 16-label comparison.
  std::vector<int16_t> row_copy(static_cast<size_t>(x_end) + kMaxRunPx, INT16_MIN);
  auto build_row = [&](int y) {
    std::copy_n(labels.labels.data() + static_cast<size_t>(y) * labels.width, x_end,
                row_copy.data());
    const int16_t* row = row_copy.data();
    int32_t* ef = ends_from.data() + (y % ring_rows) * row_len + max_dx;
    int32_t* sf = starts_from.data() + (y % ring_rows) * row_len + max_dx;
    // A row adds at most x_end runs.
    if (runs.begin.size() < static_cast<size_t>(num_runs) + x_end + kBlock) {
      runs.Resize(2 * runs.begin.size() + x_end + kBlock);
    }
    for (int cx = 0; cx < ncx; ++cx) {
      const int cell_end = (cx + 1) * step;
      for (int x = cx * step; x < cell_end;) {
        const int a = row[x];
        const int run_end = std::min(cell_end, x + max_run);
#if defined(__SSE2__)
        static_assert(kMaxRunPx == 16, "one 16-label comparison");
        const __m128i va = _mm_set1_epi16(static_cast<int16_t>(a));
        const __m128i* p = reinterpret_cast<const __m128i*>(row + x);
        const uint32_t differs = ~static_cast<uint32_t>(_mm_movemask_epi8(_mm_packs_epi16(
                                     _mm_cmpeq_epi16(_mm_loadu_si128(p), va),
                                     _mm_cmpeq_epi16(_mm_loadu_si128(p + 1), va)))) &
                                 0xffffu;
        const int e = std::min(run_end, x + (differs != 0 ? __builtin_ctz(differs) : kMaxRunPx));
#else
        int e = x + 1;
        while (e < run_end && row[e] == a) ++e;
#endif
        const int32_t index = num_runs;
        if (a >= 0) {
          runs.begin[index] = x;
          runs.end[index] = e - 1;
          runs.label[index] = a;
          runs.f_offset[index] = (e - x) * f_stride - e;
          runs.cell_label[index] = cx * slot_stride + a;
          ++num_runs;
        }
        // A run is at most kMaxRunPx long: fill that many entries (vector
        // stores, no loop on the run's length); the next run overwrites
        // the surplus, the padding takes it at the row's end.
        const int32_t after = index + (a >= 0 ? 1 : 0);
        for (int i = 0; i < kMaxRunPx; ++i) {
          ef[x + i] = index;
          sf[x + i] = after;
        }
        sf[x] = index;
        x = e;
      }
    }
    for (int x = -max_dx; x < 0; ++x) ef[x] = ef[0];
    for (int x = x_end; x <= x_end + max_dx; ++x) ef[x] = sf[x] = num_runs;
  };
  const double t1 = stats != nullptr ? ThreadCpuSeconds() : 0;
  int64_t run_pairs = 0;

  // Intersection: a bin the model lacks adds min(0, h) = 0 whatever its
  // count, so its pairs are not counted (they go to the trash slot) and
  // matching visits only the bins counted. Chi-square needs every bin.
  const bool sparse = options.similarity == Similarity::kIntersection;
  std::vector<int32_t> count_bins = bins;
  if (sparse) {
    for (int32_t& bin : count_bins) {
      if (!(model.histogram[bin] > 0)) bin = trash;
    }
  }
  struct RowPass {
    int32_t g_lo;              // g_table offset of the row's width, plus lo + 1
    int32_t base;              // plus a candidate's cell_label: its offset's scratch row
                               // for cell column 0 (minus cx * slot_stride for cx)
    const int32_t* ends_lo;    // ends_from of row y + dy, shifted by lo: index begin
    const int32_t* starts_hi;  // starts_from of row y + dy, shifted by hi + 1: index end
  };
  // Per row of a cell row and row distance; the same for every cell column.
  std::vector<RowPass> row_pass(static_cast<size_t>(step) * (max_dy + 1));
  // Pass 1 output, per candidate pair: the index of its count in g_table
  // and its scratch slot. At most max_run + 2 max_dx + 1 candidates per row (runs are
  // >= 1 px); rows are written in whole blocks, hence the surplus.
  const size_t max_pending = static_cast<size_t>(max_dy + 1) * (max_run + 2 * max_dx + 2) + kBlock;
  std::vector<int32_t> pend_lo(max_pending), pend_slot(max_pending);
  for (int cy = 0; cy < ncy; ++cy) {
    // The rows this cell row reaches (the ring holds exactly those).
    const int rows_needed = std::min({y_end, (cy + 1) * step + max_dy, (cy + reach + 1) * step});
    for (; rows_built < rows_needed; ++rows_built) build_row(rows_built);
    // Per dy the table offsets of [lo, hi], the scratch row of its cell row
    // (for cell column 0) and the run index of row y + dy.
    for (int y = cy * step; y < (cy + 1) * step; ++y) {
      const int dy_end = std::min({max_dy + 1, y_end - y, (cy + reach + 1) * step - y});
      RowPass* pass = row_pass.data() + static_cast<size_t>(y - cy * step) * (max_dy + 1);
      for (int dy = 0; dy < dy_end; ++dy) {
        pass[dy].g_lo = static_cast<int32_t>(width_index[dy] * g_size) + dx_lo[dy] + 1;
        pass[dy].base = rel_index(0, (y + dy) / step - cy) * slot_stride;
        const size_t row = ((y + dy) % ring_rows) * row_len + max_dx;
        pass[dy].ends_lo = ends_from.data() + row + dx_lo[dy];
        pass[dy].starts_hi = starts_from.data() + row + dx_hi[dy] + 1;
      }
    }
    for (int cx = 0; cx < ncx; ++cx) {
      for (int y = cy * step; y < (cy + 1) * step; ++y) {
        const int32_t* ef = ends_from.data() + (y % ring_rows) * row_len + max_dx;
        const int32_t r1_end = ef[(cx + 1) * step];
        // Row distances reaching a counted cell row.
        const int dy_end = std::min({max_dy + 1, y_end - y, (cy + reach + 1) * step - y});
        const RowPass* row_pass_y =
            row_pass.data() + static_cast<size_t>(y - cy * step) * (max_dy + 1);
        for (int32_t r1 = ef[cx * step]; r1 < r1_end; ++r1) {
          const int begin1 = runs.begin[r1], end1 = runs.end[r1];
          // The scratch row of r1's label and cell column.
          const int32_t arow = runs.label[r1] * n - cx * slot_stride;
          // The G index of a candidate: g1 + the row's g_lo + the candidate's
          // f_offset (n2 * f_stride - (end2 + 1)).
          const int32_t g1 = static_cast<int32_t>((end1 - begin1 + 1) * f_slice) + f_origin + end1;
          // Pass 1: per row, the candidates' pass 2 operands from their
          // consecutive run data, in whole blocks of kBlock (vector loads and
          // stores; the surplus is overwritten or ignored): one block without
          // a data-dependent branch, rarely more. Pass 2 then needs one
          // table look-up per pair.
          int32_t num_pending = 0;
          for (int dy = 0; dy < dy_end; ++dy) {
            // Candidates: the runs of row y + dy meeting [begin + lo, end + hi].
            const RowPass& pass = row_pass_y[dy];
            const int32_t r2_begin = pass.ends_lo[begin1];
            const int32_t r2_end = pass.starts_hi[end1];
            const int32_t count = r2_end - r2_begin;
            const int32_t* __restrict f_offset = runs.f_offset.data() + r2_begin;
            const int32_t* __restrict cell_label = runs.cell_label.data() + r2_begin;
            int32_t* __restrict lo = pend_lo.data() + num_pending;
            int32_t* __restrict slot = pend_slot.data() + num_pending;
            const int32_t g_lo = g1 + pass.g_lo, base = pass.base + arow;
            for (int i = 0; i < kBlock; ++i) {
              lo[i] = g_lo + f_offset[i];
              slot[i] = base + cell_label[i];
            }
            for (int b = kBlock; b < count; b += kBlock) {
              for (int i = b; i < b + kBlock; ++i) {
                lo[i] = g_lo + f_offset[i];
                slot[i] = base + cell_label[i];
              }
            }
            num_pending += count;
          }
          run_pairs += num_pending;
          // Pass 2: one flat loop over the run's pairs.
          for (int32_t i = 0; i < num_pending; ++i) {
            const int32_t count = g_table[pend_lo[i]];
            const int32_t slot = pend_slot[i];
            const int32_t old = scratch[slot];
            scratch[slot] = old + count;
            touched[num_touched] = slot;
            num_touched += old == 0 ? 1 : 0;
          }
        }
      }
      // Flush: the touched slots' counts as (bin, count) entries, by block.
      const size_t cell_block = (static_cast<size_t>(cy) * ncx + cx) * num_rel;
      // Counting sort of the touched slots by offset index (the blocks);
      // within a block the entries keep their first-touch order.
      std::fill(rel_fill.begin(), rel_fill.end(), 0);
      for (int32_t i = 0; i < num_touched; ++i) {
        const int32_t slot = touched[i];
        rel_fill[(slot >> slot_shift) + 1] += count_bins[slot & (slot_stride - 1)] != trash ? 1 : 0;
      }
      const int32_t first = static_cast<int32_t>(entries.size());
      for (int rel = 0; rel < num_rel; ++rel) {
        rel_fill[rel + 1] += rel_fill[rel];
        block_begin[cell_block + rel] = first + rel_fill[rel];
      }
      entries.resize(first + rel_fill[num_rel]);
      for (int32_t i = 0; i < num_touched; ++i) {
        const int32_t slot = touched[i];
        const int32_t bin = count_bins[slot & (slot_stride - 1)];
        if (bin != trash) entries[first + rel_fill[slot >> slot_shift]++] = {bin, scratch[slot]};
        scratch[slot] = 0;
      }
      num_touched = 0;
      block_begin[cell_block + num_rel] = static_cast<int32_t>(entries.size());
    }
  }
  const double t2 = stats != nullptr ? ThreadCpuSeconds() : 0;

  std::vector<float> weights;
  if (options.scene_ratio != SceneWeighting::kNone) {
    // The scene's histogram is the sum of all blocks (every pair of the grid
    // area when d_max <= (k - 1) * step, as the naive path counts them);
    // under intersection the bins the model lacks are missing, and their
    // weights are never used.
    std::vector<int64_t> scene(nbins, 0);
    for (const auto& [bin, cnt] : entries) scene[bin] += cnt;
    int64_t pairs = 0;
    for (const PairOffset& o : offsets) {
      const int64_t nx = x_end - std::abs(o.dx), ny = y_end - std::abs(o.dy);
      if (nx > 0 && ny > 0) pairs += nx * ny;
    }
    weights = SceneRatioWeights(model.histogram, scene, pairs, options.scene_ratio);
  }

  // Windows: the sum of the blocks of their cell pairs. For intersection
  // only the bins with a non-zero count are matched, in ascending order
  // (a bitmap of them), which adds the same non-zero terms in the same order
  // as Match: bit-identical votes.
  std::vector<int32_t> acc(nbins, 0);
  std::vector<uint64_t> present((nbins + 63) / 64, 0);
  const float* w = weights.empty() ? nullptr : weights.data();
  for (int r = 0; r < m.rows; ++r) {
    for (int c = 0; c < m.cols; ++c) {
      for (int j = 0; j < ky; ++j) {
        for (int i = 0; i < kx; ++i) {
          const int ax = c + i, ay = r + j;
          for (int ry = 0; ry <= reach; ++ry) {
            for (int rx = -reach; rx <= reach; ++rx) {
              if (ry == 0 && rx < 0) continue;
              const int bx = i + rx, by = j + ry;
              if (bx < 0 || bx >= kx || by >= ky) continue;
              auto add = [&](size_t block) {
                for (int32_t e = block_begin[block]; e < block_begin[block + 1]; ++e) {
                  const auto [bin, cnt] = entries[e];
                  acc[bin] += cnt;
                  present[bin >> 6] |= uint64_t{1} << (bin & 63);
                }
              };
              add((static_cast<size_t>(ay) * ncx + ax) * num_rel + rel_index(rx, ry));
              // Same-row pairs counted from the right cell.
              if (ry == 0 && rx > 0) {
                add((static_cast<size_t>(ay) * ncx + ax + rx) * num_rel + rel_index(-rx, 0));
              }
            }
          }
        }
      }
      float& vote = m.votes[static_cast<size_t>(r) * m.cols + c];
      if (sparse) {
        vote = MatchPresent(model.histogram, w, acc.data(), inv_pairs, present.data(),
                            static_cast<int>(present.size()));
      } else {
        vote = Match(model.histogram, w, acc.data(), inv_pairs, options.similarity);
        std::fill(present.begin(), present.end(), 0);
      }
    }
  }
  if (stats != nullptr) {
    stats->setup_seconds = t1 - t0;
    stats->histogram_seconds = t2 - t1;
    stats->matching_seconds = ThreadCpuSeconds() - t2;
    stats->runs = num_runs;
    stats->run_pairs = run_pairs;
    stats->block_entries = static_cast<int64_t>(entries.size());
  }
  return m;
}

Hypothesis Strongest(const VoteMatrix& votes) {
  Hypothesis best;
  best.score = -std::numeric_limits<double>::infinity();
  for (int r = 0; r < votes.rows; ++r) {
    for (int c = 0; c < votes.cols; ++c) {
      if (votes.At(r, c) > best.score) {
        best.score = votes.At(r, c);
        best.x = c * votes.step_px + votes.window_px / 2.0;
        best.y = r * votes.step_px + votes.window_height_px / 2.0;
      }
    }
  }
  return best;
}

std::vector<Hypothesis> Hypotheses(const VoteMatrix& votes, double threshold) {
  std::vector<Hypothesis> out;
  for (int r = 0; r < votes.rows; ++r) {
    for (int c = 0; c < votes.cols; ++c) {
      const float v = votes.At(r, c);
      if (v < threshold) continue;
      bool is_max = true;
      for (int dr = -1; dr <= 1 && is_max; ++dr) {
        for (int dc = -1; dc <= 1; ++dc) {
          const int rr = r + dr, cc = c + dc;
          if ((dr == 0 && dc == 0) || rr < 0 || cc < 0 || rr >= votes.rows || cc >= votes.cols) {
            continue;
          }
          if (votes.At(rr, cc) > v) {
            is_max = false;
            break;
          }
        }
      }
      if (is_max) {
        out.push_back({c * votes.step_px + votes.window_px / 2.0,
                       r * votes.step_px + votes.window_height_px / 2.0, v});
      }
    }
  }
  std::stable_sort(out.begin(), out.end(),
                   [](const Hypothesis& a, const Hypothesis& b) { return a.score > b.score; });
  return out;
}

RfchDetector::RfchDetector(const DetectorOptions& options) : options_(options) {}

absl::Status RfchDetector::AddObject(ObjectModel model) {
  std::string error;
  if (!options_.IsValid(&error) || !EffectiveOptions(model, options_).IsValid(&error)) {
    return absl::InvalidArgumentError("DetectorOptions: " + error);
  }
  if (absl::Status s = CheckVoteScratch(model, EffectiveOptions(model, options_)); !s.ok()) {
    return s;
  }
  if (by_name_.count(model.name) != 0) {
    return absl::InvalidArgumentError(absl::StrCat("object '", model.name, "' added twice"));
  }
  by_name_[model.name] = static_cast<int>(models_.size());
  models_.push_back(std::make_unique<ObjectModel>(std::move(model)));
  return absl::OkStatus();
}

const ObjectModel* RfchDetector::Find(const std::string& name) const {
  auto it = by_name_.find(name);
  return it == by_name_.end() ? nullptr : models_[it->second].get();
}

absl::StatusOr<std::vector<Detection>> RfchDetector::Detect(const cv::Mat& scene_bgr,
                                                            const std::vector<std::string>& names,
                                                            int num_threads) const {
  std::vector<const ObjectModel*> models;
  for (const std::string& name : names) {
    const ObjectModel* m = Find(name);
    if (m == nullptr) return absl::NotFoundError(absl::StrCat("no object '", name, "'"));
    models.push_back(m);
  }
  // Descriptor images once per descriptor set (by name).
  std::map<std::string, DescriptorImage> descriptors;
  for (const ObjectModel* m : models) {
    if (descriptors.count(m->descriptors.name) != 0) continue;
    absl::StatusOr<DescriptorImage> d = ComputeDescriptors(scene_bgr, m->descriptors, num_threads);
    if (!d.ok()) return d.status();
    descriptors.emplace(m->descriptors.name, *std::move(d));
  }
  std::vector<Detection> out(models.size());
  ParallelFor(static_cast<int>(models.size()), num_threads, [&](int i) {
    const ObjectModel& m = *models[i];
    const DescriptorImage& d = descriptors.at(m.descriptors.name);
    LabelImage labels;
    Quantiser(m.clusters).Quantise(d.data.data(), d.width, d.height, &labels);
    Detection& det = out[i];
    det.name = m.name;
    det.votes = ComputeVotes(labels, m, EffectiveOptions(m, options_));
    det.strongest = Strongest(det.votes);
    det.hypotheses = Hypotheses(det.votes, m.threshold);
  });
  return out;
}

}  // namespace seekmap::vision
