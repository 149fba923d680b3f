#include "core/vision/rfch_detector.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <thread>
#include <utility>

#include "absl/strings/str_cat.h"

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
                        const DetectorOptions& options) {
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

  // Canonical cell offsets r = (rx, ry): ry in [0, R], rx in [-R, R], with
  // ry > 0 or rx >= 0, R = min(k - 1, ceil(d_max / step)). Index
  // ry * (2R + 1) + rx + R. Pairs between cells farther apart than k - 1 are
  // never inside one window and are skipped.
  const int reach = std::min(std::max(kx, ky) - 1, (model.d_max_px + step - 1) / step);
  const int span = 2 * reach + 1;
  const int num_rel = (reach + 1) * span;
  auto rel_index = [&](int rx, int ry) { return ry * span + rx + reach; };
  // blocks[cell * num_rel + rel]: sparse (bin, count) lists; a list may hold
  // a bin twice (contributions from both cells of a row pair).
  std::vector<std::vector<std::pair<int32_t, int32_t>>> blocks(static_cast<size_t>(ncx) * ncy *
                                                               num_rel);

  // Per-cell dense scratch, one per relative offset incl. the non-canonical
  // same-row ones to the left (rx < 0, ry = 0), stored at index
  // rel_index(rx, 0) < rel_index(0, 0), unused otherwise.
  std::vector<int32_t> scratch(static_cast<size_t>(num_rel) * nbins, 0);
  std::vector<std::vector<int32_t>> touched(num_rel);
  // rel_of[(uy * step + ux) * num_offsets + o]: relative-offset index of the
  // pair (p, p + o) for p at (ux, uy) inside its cell, -1 beyond the reach;
  // linear[o]: o as an index offset. No division in the pair loop.
  const int num_offsets = static_cast<int>(offsets.size());
  std::vector<int16_t> rel_of(static_cast<size_t>(step) * step * num_offsets);
  std::vector<int> linear(num_offsets);
  for (int o = 0; o < num_offsets; ++o) {
    linear[o] = offsets[o].dy * labels.width + offsets[o].dx;
  }
  auto floor_div = [](int a, int b) { return a >= 0 ? a / b : -((-a + b - 1) / b); };
  for (int uy = 0; uy < step; ++uy) {
    for (int ux = 0; ux < step; ++ux) {
      for (int o = 0; o < num_offsets; ++o) {
        const int rx = floor_div(ux + offsets[o].dx, step),
                  ry = floor_div(uy + offsets[o].dy, step);
        rel_of[(static_cast<size_t>(uy) * step + ux) * num_offsets + o] =
            static_cast<int16_t>(rx > reach || rx < -reach || ry > reach ? -1 : rel_index(rx, ry));
      }
    }
  }
  const int16_t* lab = labels.labels.data();
  std::vector<int> pixels;  // non-background pixel indices of one cell
  for (int cy = 0; cy < ncy; ++cy) {
    for (int cx = 0; cx < ncx; ++cx) {
      pixels.clear();
      for (int y = cy * step; y < (cy + 1) * step; ++y) {
        const int16_t* row = lab + static_cast<size_t>(y) * labels.width;
        for (int x = cx * step; x < (cx + 1) * step; ++x) {
          if (row[x] >= 0) pixels.push_back(y * labels.width + x);
        }
      }
      if (pixels.empty()) continue;
      // Cells whose d_max neighbourhood stays inside the grid area need no
      // bounds checks.
      const bool interior = cx * step - model.d_max_px >= 0 &&
                            (cx + 1) * step + model.d_max_px <= x_end &&
                            (cy + 1) * step + model.d_max_px <= y_end;
      for (const int p : pixels) {
        const int px = p % labels.width, py = p / labels.width;
        const int16_t* rel =
            rel_of.data() +
            (static_cast<size_t>(py - cy * step) * step + (px - cx * step)) * num_offsets;
        const int32_t* arow = bins.data() + static_cast<size_t>(lab[p]) * n;
        for (int o = 0; o < num_offsets; ++o) {
          if (!interior) {
            const int qx = px + offsets[o].dx, qy = py + offsets[o].dy;
            if (qx < 0 || qx >= x_end || qy >= y_end) continue;
          }
          const int b = lab[p + linear[o]];
          const int ri = rel[o];
          if (b < 0 || ri < 0) continue;
          const int bin = arow[b];
          int32_t& cnt = scratch[static_cast<size_t>(ri) * nbins + bin];
          if (cnt++ == 0) touched[ri].push_back(bin);
        }
      }
      // Flush: canonical offsets to this cell's blocks, same-row left ones
      // to the left neighbour's (rx' = -rx, 0) block.
      for (int ri = 0; ri < num_rel; ++ri) {
        if (touched[ri].empty()) continue;
        const int ry = ri / span, rx = ri % span - reach;
        size_t block;
        if (ry == 0 && rx < 0) {
          block = (static_cast<size_t>(cy) * ncx + (cx + rx)) * num_rel + rel_index(-rx, 0);
        } else {
          block = (static_cast<size_t>(cy) * ncx + cx) * num_rel + ri;
        }
        auto& list = blocks[block];
        int32_t* s = scratch.data() + static_cast<size_t>(ri) * nbins;
        for (const int32_t bin : touched[ri]) {
          list.emplace_back(bin, s[bin]);
          s[bin] = 0;
        }
        touched[ri].clear();
      }
    }
  }

  std::vector<float> weights;
  if (options.scene_ratio != SceneWeighting::kNone) {
    // The scene's histogram is the sum of all blocks (every pair of the grid
    // area when d_max <= (k - 1) * step, as the naive path counts them).
    std::vector<int64_t> scene(nbins, 0);
    for (const auto& list : blocks) {
      for (const auto& [bin, cnt] : list) scene[bin] += cnt;
    }
    int64_t pairs = 0;
    for (const PairOffset& o : offsets) {
      const int64_t nx = x_end - std::abs(o.dx), ny = y_end - std::abs(o.dy);
      if (nx > 0 && ny > 0) pairs += nx * ny;
    }
    weights = SceneRatioWeights(model.histogram, scene, pairs, options.scene_ratio);
  }

  std::vector<int32_t> acc(nbins, 0);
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
              const auto& list =
                  blocks[(static_cast<size_t>(ay) * ncx + ax) * num_rel + rel_index(rx, ry)];
              for (const auto& [bin, cnt] : list) acc[bin] += cnt;
            }
          }
        }
      }
      m.votes[static_cast<size_t>(r) * m.cols + c] =
          Match(model.histogram, weights.empty() ? nullptr : weights.data(), acc.data(), inv_pairs,
                options.similarity);
    }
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

void ParallelFor(int n, int num_threads, const std::function<void(int)>& fn) {
  const int threads = std::max(1, std::min(num_threads, n));
  if (threads == 1) {
    for (int i = 0; i < n; ++i) fn(i);
    return;
  }
  std::atomic<int> next{0};
  auto worker = [&] {
    for (int i = next++; i < n; i = next++) fn(i);
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(worker);
  worker();
  for (std::thread& t : pool) t.join();
}

RfchDetector::RfchDetector(const DetectorOptions& options) : options_(options) {}

absl::Status RfchDetector::AddObject(ObjectModel model) {
  std::string error;
  if (!options_.IsValid(&error) || !EffectiveOptions(model, options_).IsValid(&error)) {
    return absl::InvalidArgumentError("DetectorOptions: " + error);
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
    absl::StatusOr<DescriptorImage> d = ComputeDescriptors(scene_bgr, m->descriptors);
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
