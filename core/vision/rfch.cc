#include "core/vision/rfch.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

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
  cell_begin_.assign(num_cells + 1, 0);
  constexpr float kBinSize = 1 << kShift;
  auto gap = [](float v, int b) {
    const float lo = b * kBinSize, hi = lo + kBinSize - 1;
    return v < lo ? lo - v : v > hi ? v - hi : 0.0f;
  };
  for (int cell = 0; cell < num_cells; ++cell) {
    cell_begin_[cell] = static_cast<int32_t>(candidates_.size());
    for (int c = 0; c < k; ++c) {
      // Squared distance from the centre to the cell's box on the axes: a
      // lower bound of its distance to any vector of the cell.
      float g2 = 0;
      int rest = cell;
      for (int i = 0; i < num_axes_; ++i) {
        const float g = gap(clusters.Centre(c)[axes_[i]], rest % kBins);
        rest /= kBins;
        g2 += g * g;
      }
      if (g2 <= clusters.radius_sq[c]) candidates_.push_back(static_cast<int16_t>(c));
    }
  }
  cell_begin_[num_cells] = static_cast<int32_t>(candidates_.size());
}

int Quantiser::Label(const uint8_t* v) const {
  const int dims = clusters_.dims;
  int cell = 0;
  for (int i = num_axes_ - 1; i >= 0; --i) cell = cell * kBins + (v[axes_[i]] >> kShift);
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

void Quantiser::Quantise(const uint8_t* descriptors, int width, int height, LabelImage* out) const {
  out->width = width;
  out->height = height;
  out->labels.resize(static_cast<size_t>(width) * height);
  const size_t n = out->labels.size();
  const int dims = clusters_.dims;
  for (size_t i = 0; i < n; ++i) {
    out->labels[i] = static_cast<int16_t>(Label(descriptors + i * dims));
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
  const Hypothesis best = Strongest(ComputeVotes(labels, model, detector));
  model.self_vote = std::max(0.0, best.score);
  model.threshold = options.threshold_fraction * model.self_vote;
  return model;
}

}  // namespace seekmap::vision
