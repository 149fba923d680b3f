// K-means clustering of an object's descriptor vectors (seed section 4.1.1):
// the cluster centres quantise descriptor space; each cluster gets a radius
// limit so that scene pixels unlike any object pixel become background.
#ifndef SEEKMAP_CORE_VISION_KMEANS_H_
#define SEEKMAP_CORE_VISION_KMEANS_H_

#include <cstdint>
#include <string>
#include <vector>

#include "absl/status/statusor.h"

namespace seekmap::vision {

struct KMeansOptions {
  // Number of clusters N (seed: 80).
  int num_clusters = 80;
  // Radius limit of a cluster = alpha x mean distance of its members to the
  // centre (seed: 1.5).
  double alpha = 1.5;
  // Lloyd iterations at most; stops earlier when no assignment changes.
  int max_iterations = 30;
  // Seed of the random start (distinct samples drawn uniformly).
  uint64_t seed = 0;
  // OK, or false with the offending field in *error.
  bool IsValid(std::string* error) const;
};

// The background label of a quantised pixel (outside every cluster).
inline constexpr int kBackgroundLabel = -1;

struct Clusters {
  int dims = 0;
  // num_clusters x dims, row-major.
  std::vector<float> centres;
  // Squared radius limit per cluster (alpha x mean member distance, squared).
  std::vector<float> radius_sq;
  int size() const { return static_cast<int>(radius_sq.size()); }
  const float* Centre(int k) const { return centres.data() + static_cast<size_t>(k) * dims; }
};

// Clusters `samples` (count x dims bytes, row-major). An empty cluster is
// moved next to the cluster with the largest total member distance (which
// is then split between the two). Fewer samples than clusters is
// InvalidArgument, as are invalid options.
absl::StatusOr<Clusters> KMeans(const std::vector<uint8_t>& samples, int dims,
                                const KMeansOptions& options);

// Nearest centre among the clusters whose radius limit contains v, or
// kBackgroundLabel. Reference implementation (exhaustive); the detector's
// Quantiser gives the same answers faster.
int NearestContainingCluster(const Clusters& clusters, const uint8_t* v);

}  // namespace seekmap::vision

#endif  // SEEKMAP_CORE_VISION_KMEANS_H_
