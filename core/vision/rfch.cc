#include "core/vision/rfch.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>
#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "core/vision/rfch_detector.h"

namespace seekmap::vision {

Quantiser::Quantiser(const Clusters& clusters) : clusters_(clusters) {
  const int dims = clusters.dims;
  const int k = clusters.size();
  // Axes: the channels of largest centre variance.
  std::vector<std::pair<double, int>> spread;
  for (int d = 0; d < dims; ++d) {
    double mean = 0, sq = 0;
    for (int c = 0; c < k; ++c) mean += clusters.Centre(c)[d];
    mean /= std::max(1, k);
    for (int c = 0; c < k; ++c)
      sq += (clusters.Centre(c)[d] - mean) * (clusters.Centre(c)[d] - mean);
    spread.emplace_back(-sq, d);
  }
  std::stable_sort(spread.begin(), spread.end());
  num_axes_ = std::min(3, dims);
  for (int i = 0; i < num_axes_; ++i) axes_[i] = spread[i].second;
  int num_cells = 1;
  for (int i = 0; i < num_axes_; ++i) num_cells *= kBins;
  constexpr float kBinSize = 1 << kShift;
  auto gap = [](float v, int b) {
    const float lo = b * kBinSize, hi = lo + kBinSize - 1;
    return v < lo ? lo - v : v > hi ? v - hi : 0.0f;
  };
  // Cluster c is a candidate of a cell when the squared distance from its
  // centre to the cell's box on the axes (a lower bound of its distance to
  // any vector of the cell) is within its radius. Only the cells of the box
  // of bins where each axis alone passes are tested; (cell, cluster) in
  // cluster order, then sorted stably by cell, so every list ascends.
  std::vector<std::pair<int32_t, int16_t>> hits;
  float g2_axis[3][kBins];
  for (int c = 0; c < k; ++c) {
    const float r2 = clusters.radius_sq[c];
    int lo[3] = {0, 0, 0}, hi[3] = {0, 0, 0};  // bins [lo, hi] per axis
    bool empty = false;
    for (int i = 0; i < 3; ++i) {
      if (i >= num_axes_) {
        g2_axis[i][0] = 0.0f;
        continue;
      }
      lo[i] = kBins;
      hi[i] = -1;
      for (int b = 0; b < kBins; ++b) {
        const float g = gap(clusters.Centre(c)[axes_[i]], b);
        g2_axis[i][b] = g * g;
        if (g * g <= r2) {
          lo[i] = std::min(lo[i], b);
          hi[i] = b;
        }
      }
      empty = empty || hi[i] < 0;
    }
    if (empty) continue;
    for (int b2 = lo[2]; b2 <= hi[2]; ++b2) {
      for (int b1 = lo[1]; b1 <= hi[1]; ++b1) {
        for (int b0 = lo[0]; b0 <= hi[0]; ++b0) {
          // The same sum order as the axes: ((0 + g0^2) + g1^2) + g2^2.
          const float g2 = g2_axis[0][b0] + g2_axis[1][b1] + g2_axis[2][b2];
          if (g2 <= r2) hits.emplace_back((b2 * kBins + b1) * kBins + b0, static_cast<int16_t>(c));
        }
      }
    }
  }
  cell_begin_.assign(num_cells + 1, 0);
  for (const auto& hit : hits) ++cell_begin_[hit.first + 1];
  for (int cell = 0; cell < num_cells; ++cell) cell_begin_[cell + 1] += cell_begin_[cell];
  candidates_.resize(hits.size());
  {
    std::vector<int32_t> fill(cell_begin_.begin(), cell_begin_.end() - 1);
    for (const auto& hit : hits) candidates_[fill[hit.first]++] = hit.second;
  }
  cell_begin_[num_cells] = static_cast<int32_t>(candidates_.size());
#if defined(__SSE2__)
  if (dims > kMaxDims) return;
#else
  return;
#endif
  group_begin_.assign(num_cells + 1, 0);
  for (int cell = 0; cell < num_cells; ++cell) {
    const int n = cell_begin_[cell + 1] - cell_begin_[cell];
    group_begin_[cell + 1] = group_begin_[cell] + (n + kLanes - 1) / kLanes;
  }
  const size_t num_groups = group_begin_[num_cells];
  group_centres_.assign(num_groups * dims * kLanes, 0.0f);
  group_radius_sq_.assign(num_groups * kLanes, -1.0f);
  group_cluster_.assign(num_groups * kLanes, 0);
  for (int cell = 0; cell < num_cells; ++cell) {
    for (int i = cell_begin_[cell]; i < cell_begin_[cell + 1]; ++i) {
      const int slot = i - cell_begin_[cell];
      const size_t g = group_begin_[cell] + slot / kLanes;
      const int lane = slot % kLanes, c = candidates_[i];
      group_cluster_[g * kLanes + lane] = c;
      group_radius_sq_[g * kLanes + lane] = clusters.radius_sq[c];
      for (int d = 0; d < dims; ++d) {
        group_centres_[(g * dims + d) * kLanes + lane] = clusters.Centre(c)[d];
      }
    }
  }
}

int Quantiser::LabelScalar(const uint8_t* v, int cell) const {
  const int dims = clusters_.dims;
  int best = kBackgroundLabel;
  float best_d = std::numeric_limits<float>::max();
  for (int i = cell_begin_[cell]; i < cell_begin_[cell + 1]; ++i) {
    const int k = candidates_[i];
    const float* c = clusters_.Centre(k);
    const float bound = std::min(best_d, clusters_.radius_sq[k]);
    float s = 0;
    int d = 0;
    // Partial distance with early exit; the same summation order as
    // NearestContainingCluster, so the full sums agree bit for bit.
    for (; d < dims; ++d) {
      const float e = c[d] - static_cast<float>(v[d]);
      s += e * e;
      if (s > bound) break;
    }
    if (d < dims) continue;
    if (s <= clusters_.radius_sq[k] && s < best_d) {
      best_d = s;
      best = k;
    }
  }
  return best;
}

int Quantiser::Cell(const uint8_t* v) const {
  int cell = 0;
  for (int i = num_axes_ - 1; i >= 0; --i) cell = cell * kBins + (v[axes_[i]] >> kShift);
  return cell;
}

#if defined(__SSE2__)
// kDims > 0: the channel count known at compile time (unrolled, the pixel
// kept in registers); 0: any count up to kMaxDims.
template <int kDims>
int Quantiser::LabelGroups(const uint8_t* v) const {
  const int cell = Cell(v);
  // SSE2 (every x86-64): no FMA, so each lane rounds exactly like the scalar
  // sum of NearestContainingCluster.
  static_assert(kLanes == 4, "one __m128 per group");
  const int dims = kDims > 0 ? kDims : clusters_.dims;
  __m128 value[kDims > 0 ? kDims : kMaxDims];
  for (int d = 0; d < dims; ++d) value[d] = _mm_set1_ps(static_cast<float>(v[d]));
  __m128 best_s = _mm_set1_ps(std::numeric_limits<float>::max());
  __m128 best_k = _mm_castsi128_ps(_mm_set1_epi32(kBackgroundLabel));
  for (int g = group_begin_[cell]; g < group_begin_[cell + 1]; ++g) {
    const float* centres = group_centres_.data() + static_cast<size_t>(g) * dims * kLanes;
    __m128 s = _mm_setzero_ps();
    for (int d = 0; d < dims; ++d) {
      const __m128 e = _mm_sub_ps(_mm_loadu_ps(centres + d * kLanes), value[d]);
      s = _mm_add_ps(s, _mm_mul_ps(e, e));
    }
    const __m128 r = _mm_loadu_ps(group_radius_sq_.data() + static_cast<size_t>(g) * kLanes);
    const __m128 k = _mm_castsi128_ps(_mm_loadu_si128(
        reinterpret_cast<const __m128i*>(group_cluster_.data() + static_cast<size_t>(g) * kLanes)));
    // Strict <: within a lane the earlier (lower) cluster keeps a tie.
    const __m128 better = _mm_and_ps(_mm_cmple_ps(s, r), _mm_cmplt_ps(s, best_s));
    best_s = _mm_or_ps(_mm_and_ps(better, s), _mm_andnot_ps(better, best_s));
    best_k = _mm_or_ps(_mm_and_ps(better, k), _mm_andnot_ps(better, best_k));
  }
  alignas(16) float lane_s[kLanes];
  alignas(16) int32_t lane_k[kLanes];
  _mm_store_ps(lane_s, best_s);
  _mm_store_si128(reinterpret_cast<__m128i*>(lane_k), _mm_castps_si128(best_k));
  // Across lanes: the smallest distance, ties to the lowest cluster index
  // (branch-free: the lanes' results are data, a branch on them would
  // mispredict). Lanes without a containing cluster hold (max, -1) and
  // lose to any found one, whose distance is within its finite radius.
  float best_d = lane_s[0];
  int best = lane_k[0];
  for (int lane = 1; lane < kLanes; ++lane) {
    const bool take = lane_s[lane] < best_d || (lane_s[lane] == best_d && lane_k[lane] < best);
    best_d = take ? lane_s[lane] : best_d;
    best = take ? lane_k[lane] : best;
  }
  return best;
}

template <int kDims>
void Quantiser::QuantiseGroups(const uint8_t* descriptors, size_t n, int16_t* out) const {
  const int dims = kDims > 0 ? kDims : clusters_.dims;
  for (size_t i = 0; i < n; ++i) {
    out[i] = static_cast<int16_t>(LabelGroups<kDims>(descriptors + i * dims));
  }
}
#endif

int Quantiser::Label(const uint8_t* v) const {
#if defined(__SSE2__)
  if (!group_begin_.empty()) return LabelGroups<0>(v);
#endif
  return LabelScalar(v, Cell(v));
}

void Quantiser::Quantise(const uint8_t* descriptors, int width, int height, LabelImage* out) const {
  out->width = width;
  out->height = height;
  out->labels.resize(static_cast<size_t>(width) * height);
  const size_t n = out->labels.size();
  int16_t* labels = out->labels.data();
#if defined(__SSE2__)
  if (!group_begin_.empty()) {
    // The descriptor sets' channel counts (descriptors.h) unrolled.
    switch (clusters_.dims) {
      case 2:
        return QuantiseGroups<2>(descriptors, n, labels);
      case 4:
        return QuantiseGroups<4>(descriptors, n, labels);
      case 5:
        return QuantiseGroups<5>(descriptors, n, labels);
      case 6:
        return QuantiseGroups<6>(descriptors, n, labels);
      case 9:
        return QuantiseGroups<9>(descriptors, n, labels);
      case 10:
        return QuantiseGroups<10>(descriptors, n, labels);
      default:
        return QuantiseGroups<0>(descriptors, n, labels);
    }
  }
#endif
  const int dims = clusters_.dims;
  for (size_t i = 0; i < n; ++i) {
    labels[i] =
        static_cast<int16_t>(LabelScalar(descriptors + i * dims, Cell(descriptors + i * dims)));
  }
}

std::vector<PairOffset> PairOffsets(int d_max_px) {
  if (d_max_px <= 0) return {PairOffset{0, 0}};
  std::vector<PairOffset> out;
  const int d2 = d_max_px * d_max_px;
  for (int dy = 0; dy <= d_max_px; ++dy) {
    for (int dx = -d_max_px; dx <= d_max_px; ++dx) {
      if (dy == 0 && dx <= 0) continue;
      if (dx * dx + dy * dy <= d2) out.push_back({dx, dy});
    }
  }
  return out;
}

std::vector<int32_t> PairBinTable(int num_labels) {
  const int n = num_labels;
  std::vector<int32_t> table(static_cast<size_t>(n) * n);
  for (int a = 0; a < n; ++a) {
    for (int b = a; b < n; ++b) {
      const int bin = b - a + a * n - a * (a - 1) / 2;
      table[a * n + b] = table[b * n + a] = bin;
    }
  }
  return table;
}

bool RfchOptions::IsValid(std::string* error) const {
  if (!kmeans.IsValid(error)) {
    *error = "kmeans." + *error;
    return false;
  }
  if (d_max_px < 0 || d_max_px > 64) {
    *error = "d_max_px must be in [0, 64]";
    return false;
  }
  if (!(threshold_fraction >= 0 && threshold_fraction <= 1)) {
    *error = "threshold_fraction must be in [0, 1]";
    return false;
  }
  return true;
}

absl::StatusOr<ObjectModel> TrainObjectModel(const std::string& name, const cv::Mat& bgr,
                                             const cv::Mat& mask, const DescriptorSet& descriptors,
                                             const RfchOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) return absl::InvalidArgumentError("RfchOptions: " + error);
  if (bgr.empty() || bgr.type() != CV_8UC3 || mask.type() != CV_8UC1 || mask.size() != bgr.size()) {
    return absl::InvalidArgumentError(absl::StrCat(
        "object '", name, "': needs a BGR 8UC3 image and an 8UC1 mask of the same size"));
  }
  // A fresh buffer: assigning Mat::zeros to a header sharing bgr's data
  // would zero the caller's image in place.
  cv::Mat source;
  if (options.black_background) {
    source.create(bgr.size(), CV_8UC3);
    source.setTo(cv::Scalar::all(0));
    bgr.copyTo(source, mask);
  } else {
    source = bgr;
  }
  absl::StatusOr<DescriptorImage> desc = ComputeDescriptors(source, descriptors);
  if (!desc.ok()) return desc.status();
  const int w = bgr.cols, h = bgr.rows, dims = desc->dims;
  std::vector<uint8_t> samples;
  int min_x = w, min_y = h, max_x = -1, max_y = -1;
  for (int y = 0; y < h; ++y) {
    const uint8_t* m = mask.ptr<uint8_t>(y);
    for (int x = 0; x < w; ++x) {
      if (m[x] == 0) continue;
      const uint8_t* v = desc->At(x, y);
      samples.insert(samples.end(), v, v + dims);
      min_x = std::min(min_x, x);
      max_x = std::max(max_x, x);
      min_y = std::min(min_y, y);
      max_y = std::max(max_y, y);
    }
  }
  absl::StatusOr<Clusters> clusters = KMeans(samples, dims, options.kmeans);
  if (!clusters.ok()) {
    return absl::InvalidArgumentError(
        absl::StrCat("object '", name, "': ", clusters.status().message()));
  }
  ObjectModel model;
  model.name = name;
  model.descriptors = descriptors;
  model.clusters = *std::move(clusters);
  model.d_max_px = options.d_max_px;
  model.image_width = w;
  model.image_height = h;
  model.object_width = max_x - min_x + 1;
  model.object_height = max_y - min_y + 1;

  LabelImage labels;
  Quantiser(model.clusters).Quantise(desc->data.data(), w, h, &labels);
  const int n = model.clusters.size();
  const std::vector<int32_t> bins = PairBinTable(n);
  std::vector<int64_t> counts(NumPairBins(n), 0);
  int64_t pairs = 0;
  const std::vector<PairOffset> offsets = PairOffsets(options.d_max_px);
  for (int y = min_y; y <= max_y; ++y) {
    const uint8_t* m = mask.ptr<uint8_t>(y);
    for (int x = min_x; x <= max_x; ++x) {
      if (m[x] == 0) continue;
      const int a = labels.At(x, y);
      for (const PairOffset& o : offsets) {
        const int qx = x + o.dx, qy = y + o.dy;
        if (qx < 0 || qx >= w || qy >= h || mask.at<uint8_t>(qy, qx) == 0) continue;
        ++pairs;
        const int b = labels.At(qx, qy);
        if (a != kBackgroundLabel && b != kBackgroundLabel) ++counts[bins[a * n + b]];
      }
    }
  }
  model.histogram.assign(counts.size(), 0.0f);
  if (pairs > 0) {
    for (size_t i = 0; i < counts.size(); ++i) {
      model.histogram[i] = static_cast<float>(static_cast<double>(counts[i]) / pairs);
    }
  }
  // Object-dependent threshold: a fraction of the best vote on the training
  // image itself (black background, the seed's model image).
  cv::Mat black = cv::Mat::zeros(bgr.size(), CV_8UC3);
  bgr.copyTo(black, mask);
  absl::StatusOr<DescriptorImage> black_desc =
      options.black_background ? std::move(desc) : ComputeDescriptors(black, descriptors);
  if (!black_desc.ok()) return black_desc.status();
  Quantiser(model.clusters).Quantise(black_desc->data.data(), w, h, &labels);
  const DetectorOptions detector = EffectiveOptions(model, DetectorOptions());
  if (absl::Status s = CheckVoteScratch(model, detector); !s.ok()) return s;
  const Hypothesis best = Strongest(ComputeVotes(labels, model, detector));
  model.self_vote = std::max(0.0, best.score);
  model.threshold = options.threshold_fraction * model.self_vote;
  return model;
}

}  // namespace seekmap::vision
