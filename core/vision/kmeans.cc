#include "core/vision/kmeans.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"

namespace seekmap::vision {
namespace {

float DistSq(const float* c, const uint8_t* v, int dims) {
  float s = 0;
  for (int d = 0; d < dims; ++d) {
    const float e = c[d] - static_cast<float>(v[d]);
    s += e * e;
  }
  return s;
}

}  // namespace

bool KMeansOptions::IsValid(std::string* error) const {
  if (num_clusters < 1 || num_clusters > 4096) {
    *error = "num_clusters must be in [1, 4096]";
    return false;
  }
  if (!(alpha > 0)) {
    *error = "alpha must be > 0";
    return false;
  }
  if (max_iterations < 1) {
    *error = "max_iterations must be >= 1";
    return false;
  }
  return true;
}

absl::StatusOr<Clusters> KMeans(const std::vector<uint8_t>& samples, int dims,
                                const KMeansOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) return absl::InvalidArgumentError("KMeansOptions: " + error);
  if (dims < 1 || samples.size() % static_cast<size_t>(dims) != 0) {
    return absl::InvalidArgumentError("KMeans: samples are not a whole number of vectors");
  }
  const size_t n = samples.size() / dims;
  const int k = options.num_clusters;
  if (n < static_cast<size_t>(k)) {
    return absl::InvalidArgumentError(
        absl::StrCat("KMeans: ", n, " samples for ", k, " clusters (object mask too small?)"));
  }
  std::mt19937_64 rng(options.seed);
  Clusters out;
  out.dims = dims;
  out.centres.resize(static_cast<size_t>(k) * dims);
  // Random start: k distinct sample indices (partial Fisher-Yates).
  {
    std::vector<size_t> idx(n);
    for (size_t i = 0; i < n; ++i) idx[i] = i;
    for (int c = 0; c < k; ++c) {
      std::uniform_int_distribution<size_t> pick(c, n - 1);
      std::swap(idx[c], idx[pick(rng)]);
      for (int d = 0; d < dims; ++d) out.centres[c * dims + d] = samples[idx[c] * dims + d];
    }
  }
  std::vector<int> assign(n, -1);
  std::vector<double> sums(static_cast<size_t>(k) * dims);
  std::vector<int64_t> counts(k);
  std::vector<double> total_dist(k);
  std::uniform_real_distribution<float> jitter(-0.5f, 0.5f);
  for (int iter = 0; iter < options.max_iterations; ++iter) {
    bool changed = false;
    std::fill(sums.begin(), sums.end(), 0.0);
    std::fill(counts.begin(), counts.end(), 0);
    std::fill(total_dist.begin(), total_dist.end(), 0.0);
    for (size_t i = 0; i < n; ++i) {
      const uint8_t* v = samples.data() + i * dims;
      int best = 0;
      float best_d = std::numeric_limits<float>::max();
      for (int c = 0; c < k; ++c) {
        const float dd = DistSq(out.centres.data() + static_cast<size_t>(c) * dims, v, dims);
        if (dd < best_d) {
          best_d = dd;
          best = c;
        }
      }
      if (assign[i] != best) changed = true;
      assign[i] = best;
      counts[best]++;
      total_dist[best] += std::sqrt(best_d);
      for (int d = 0; d < dims; ++d) sums[best * dims + d] += v[d];
    }
    for (int c = 0; c < k; ++c) {
      if (counts[c] == 0) continue;
      for (int d = 0; d < dims; ++d) {
        out.centres[c * dims + d] = static_cast<float>(sums[c * dims + d] / counts[c]);
      }
    }
    // Empty clusters: next to the cluster with the largest total member
    // distance, which the next assignment then splits.
    bool moved = false;
    for (int c = 0; c < k; ++c) {
      if (counts[c] != 0) continue;
      int worst = 0;
      for (int o = 1; o < k; ++o) {
        if (total_dist[o] > total_dist[worst]) worst = o;
      }
      for (int d = 0; d < dims; ++d) {
        out.centres[c * dims + d] = out.centres[worst * dims + d] + jitter(rng);
      }
      total_dist[worst] = 0;  // do not stack two empty clusters on one
      moved = true;
    }
    if (!changed && !moved) break;
  }
  // Final assignment for the radius limits.
  std::fill(counts.begin(), counts.end(), 0);
  std::fill(total_dist.begin(), total_dist.end(), 0.0);
  for (size_t i = 0; i < n; ++i) {
    const uint8_t* v = samples.data() + i * dims;
    int best = 0;
    float best_d = std::numeric_limits<float>::max();
    for (int c = 0; c < k; ++c) {
      const float dd = DistSq(out.centres.data() + static_cast<size_t>(c) * dims, v, dims);
      if (dd < best_d) {
        best_d = dd;
        best = c;
      }
    }
    counts[best]++;
    total_dist[best] += std::sqrt(best_d);
  }
  out.radius_sq.resize(k);
  for (int c = 0; c < k; ++c) {
    // A cluster left empty (duplicate samples) contains nothing but its centre.
    const double mean = counts[c] > 0 ? total_dist[c] / counts[c] : 0.0;
    // At least 0.5 so that clusters of identical samples still hold them.
    const double radius = std::max(options.alpha * mean, 0.5);
    out.radius_sq[c] = static_cast<float>(radius * radius);
  }
  return out;
}

int NearestContainingCluster(const Clusters& clusters, const uint8_t* v) {
  int best = kBackgroundLabel;
  float best_d = std::numeric_limits<float>::max();
  for (int c = 0; c < clusters.size(); ++c) {
    const float dd = DistSq(clusters.Centre(c), v, clusters.dims);
    if (dd <= clusters.radius_sq[c] && dd < best_d) {
      best_d = dd;
      best = c;
    }
  }
  return best;
}

}  // namespace seekmap::vision
