// Receptive-field cooccurrence histograms (RFCH, Ekvall & Kragic; seed
// sections 4.1.1 and 4.2): pixels are quantised with an object's k-means
// clusters, and the histogram counts pairs of cluster labels (a, b) over
// pixel pairs closer than d_max, normalised by the number of pairs.
#ifndef SEEKMAP_CORE_VISION_RFCH_H_
#define SEEKMAP_CORE_VISION_RFCH_H_

#include <cstdint>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "core/vision/descriptors.h"
#include "core/vision/kmeans.h"
#include "opencv2/core.hpp"

namespace seekmap::vision {

// Cluster label per pixel, kBackgroundLabel (-1) outside every cluster.
struct LabelImage {
  int width = 0;
  int height = 0;
  std::vector<int16_t> labels;
  int At(int x, int y) const { return labels[static_cast<size_t>(y) * width + x]; }
};

// Fast nearest-containing-centre quantiser: a grid over (up to) the three
// descriptor channels along which the centres spread most (32 bins each)
// lists, per grid cell, the clusters whose radius sphere reaches that cell.
// A pixel computes the full distances to those candidates kLanes at a time
// with SSE2 (centres stored channel-major per group of kLanes, so the loop
// has no data-dependent branch; scalar with early exit elsewhere) and keeps
// the nearest containing one. Each lane
// sums the squared channel differences in NearestContainingCluster's order
// with the same float operations, and ties go to the lowest cluster index
// as there: exactly NearestContainingCluster's labels. Keeps a reference to
// clusters.
class Quantiser {
 public:
  explicit Quantiser(const Clusters& clusters);
  int Label(const uint8_t* v) const;
  void Quantise(const uint8_t* descriptors, int width, int height, LabelImage* out) const;

 private:
  static constexpr int kShift = 3;  // 256 >> 3 = 32 bins per axis
  static constexpr int kBins = 256 >> kShift;
  static constexpr int kLanes = 4;
  static constexpr int kMaxDims = 32;  // beyond: the scalar candidate loop
  int Cell(const uint8_t* v) const;
  int LabelScalar(const uint8_t* v, int cell) const;
  template <int kDims>
  int LabelGroups(const uint8_t* v) const;
  template <int kDims>
  void QuantiseGroups(const uint8_t* descriptors, size_t n, int16_t* out) const;

  const Clusters& clusters_;
  int num_axes_ = 0;
  int axes_[3] = {0, 0, 0};
  std::vector<int32_t> cell_begin_;  // kBins^num_axes + 1
  std::vector<int16_t> candidates_;
  // Groups of kLanes candidates: cell c owns groups [group_begin_[c],
  // group_begin_[c + 1]); group g holds centre channel d of its lanes at
  // group_centres_[(g * dims + d) * kLanes + lane], the squared radius at
  // group_radius_sq_[g * kLanes + lane] (-1 for padding lanes, which
  // contain nothing) and the cluster at group_cluster_[g * kLanes + lane].
  std::vector<int32_t> group_begin_;
  std::vector<float> group_centres_;
  std::vector<float> group_radius_sq_;
  std::vector<int32_t> group_cluster_;
};

// Unordered pixel-pair offsets (dx, dy) with 0 < dx^2 + dy^2 <= d_max^2 in
// the half plane dy > 0 or (dy == 0 and dx > 0); d_max 0 gives the single
// offset (0, 0), i.e. the RFCH degenerates to a label histogram.
struct PairOffset {
  int dx = 0;
  int dy = 0;
};
std::vector<PairOffset> PairOffsets(int d_max_px);

// Histogram bins: unordered label pairs (a <= b), b - a + a * N - a (a - 1) / 2.
inline int NumPairBins(int num_labels) { return num_labels * (num_labels + 1) / 2; }
// pair_bin[a * N + b] for both orders.
std::vector<int32_t> PairBinTable(int num_labels);

struct RfchOptions {
  KMeansOptions kmeans;
  // Pixel pairs closer than (<=) this distance, pixels at detection scale
  // (seed: 10). 0 = colour/label histogram.
  int d_max_px = 10;
  // Seed: the descriptors are computed on the masked training image (black
  // background), so edge channels see the object/black border. false =
  // computed on the photo and only the masked pixels used.
  bool black_background = true;
  // Object-dependent hypothesis threshold = this fraction of the best window
  // vote on the training image itself.
  double threshold_fraction = 0.5;
  bool IsValid(std::string* error) const;
};

struct ObjectModel {
  std::string name;
  DescriptorSet descriptors;
  Clusters clusters;
  int d_max_px = 10;
  // Normalised cooccurrence histogram, NumPairBins(N) bins: pair counts of
  // object pixels / number of all pixel pairs of the mask.
  std::vector<float> histogram;
  // Training image and object (mask bounding box) size, pixels.
  int image_width = 0;
  int image_height = 0;
  int object_width = 0;
  int object_height = 0;
  // Windows voting >= threshold are hypotheses (see RfchOptions).
  double threshold = 0;
  // Best window vote on the training image itself (default detector
  // options): the scale on which votes of different models compare.
  double self_vote = 0;
};

// Trains a model from one BGR 8UC3 image and an 8UC1 mask (non-zero =
// object) of the same size. InvalidArgument for mismatched or empty input,
// or a mask with fewer pixels than clusters.
absl::StatusOr<ObjectModel> TrainObjectModel(const std::string& name, const cv::Mat& bgr,
                                             const cv::Mat& mask, const DescriptorSet& descriptors,
                                             const RfchOptions& options);

}  // namespace seekmap::vision

#endif  // SEEKMAP_CORE_VISION_RFCH_H_
