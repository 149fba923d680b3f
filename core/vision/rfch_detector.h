// RFCH object detection (seed section 4.2): the scene is quantised with the
// object's clusters, a window slides over it and each window's cooccurrence
// histogram is matched against the object's (histogram intersection or
// chi-square) into a vote matrix; the strongest window is the object.
//
// Speed: no window builds its histogram from scratch. With step = window / K
// (K integer, default 2) the image is cut into step x step cells; every pixel
// pair within d_max belongs to one unordered cell pair (c, c + r) with a
// canonical relative offset r (r.y > 0, or r.y == 0 and r.x >= 0). The pair
// counts of each such block (cell, r) are accumulated ONCE per scene as
// sparse (bin, count) lists; a window's histogram is then the sum of the
// blocks of the cell pairs inside it (for K = 2: 4 cells + 6 cell pairs).
// Pairs are not enumerated pixel by pixel: each row is run-length encoded
// (runs of one label, cut at cell borders, background dropped), and for two
// runs in rows dy apart the pixel pairs whose dx lies in the offsets'
// interval [lo(dy), hi(dy)] are counted in O(1) from a tabulated ramp sum.
// For intersection, label pairs the model lacks are not counted (they add
// min(0, h) = 0) and only a window's non-zero bins are matched, in bin
// order. ComputeVotesNaive enumerates each window's pairs directly; both
// give identical integer counts and sum the same terms in the same order,
// hence bit-identical votes.
#ifndef SEEKMAP_CORE_VISION_RFCH_DETECTOR_H_
#define SEEKMAP_CORE_VISION_RFCH_DETECTOR_H_

#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "core/vision/descriptors.h"
#include "core/vision/parallel_for.h"
#include "core/vision/rfch.h"
#include "opencv2/core.hpp"

namespace seekmap::vision {

enum class Similarity {
  kIntersection,  // sum_b min(h_model, h_window)
  kChiSquare,     // 1 - 0.5 * sum_b (h_m - h_w)^2 / (h_m + h_w), in [0, 1]
};

enum class SceneWeighting { kNone = 0, kRatio = 1, kContrast = 2 };

struct DetectorOptions {
  // Sliding window width, pixels at detection scale (seed: 40 at 320x240).
  int window_px = 40;
  // Window height, pixels; 0 = window_px (square, the seed). A multiple of
  // step_px.
  int window_height_px = 0;
  // Window step, pixels; window_px must be a multiple (seed: 50% = 20).
  int step_px = 20;
  Similarity similarity = Similarity::kIntersection;
  // Extension beyond the seed (0 = off, the seed's fixed window): the window
  // is sized from the object's trained box: step = half of this fraction of
  // the box's shorter side (a multiple of 4 px, >= 4); the window is square
  // with that side, or, with window_object_shape, the fraction of the box
  // (each side a multiple of the step, >= 2 steps).
  double window_object_fraction = 0.0;
  bool window_object_shape = false;
  // Extension beyond the seed (kNone = seed): each bin's overlap is weighted
  // by the scene's own statistics, h_scene = the histogram of the whole
  // scene (a background likelihood without negatives): kRatio
  // min(1, h_model / h_scene); kContrast max(0, 1 - h_scene / h_model), so
  // pairs at least as common in the scene as in the object count nothing.
  SceneWeighting scene_ratio = SceneWeighting::kNone;
  int WindowHeight() const { return window_height_px > 0 ? window_height_px : window_px; }
  bool IsValid(std::string* error) const;
};

// One vote per window position: votes[row * cols + col]; the window of
// (row, col) covers x in [col * step, col * step + window_px), y likewise
// with window_height_px.
struct VoteMatrix {
  int rows = 0;
  int cols = 0;
  int window_px = 0;  // width
  int window_height_px = 0;
  int step_px = 0;
  std::vector<float> votes;
  float At(int row, int col) const { return votes[static_cast<size_t>(row) * cols + col]; }
};

struct Hypothesis {
  // Window centre, pixels of the scene given to the detector.
  double x = 0;
  double y = 0;
  double score = 0;
};

// The options a model is searched with (resolves window_object_fraction).
DetectorOptions EffectiveOptions(const ObjectModel& model, const DetectorOptions& options);

// ComputeVotes counts into one scratch slot per ordered label pair and
// relative cell offset (ceil(d_max / step) cells in each direction); more
// than 2^28 slots (e.g. 4096 clusters with d_max > step) is refused:
// InvalidArgument naming the three values. `options` as for ComputeVotes.
absl::Status CheckVoteScratch(const ObjectModel& model, const DetectorOptions& options);

// Where ComputeVotes spends its time (thread CPU seconds) and how much work
// the scene gave it; for benchmarks.
struct VoteStats {
  double setup_seconds = 0;      // tables and buffers
  double histogram_seconds = 0;  // run-length encoding and pair counts of the cell blocks
  double matching_seconds = 0;   // window sums of blocks and similarity
  int64_t runs = 0;              // non-background runs
  int64_t run_pairs = 0;         // run pairs counted in closed form
  int64_t block_entries = 0;     // (bin, count) entries of all blocks
};

// Votes of all windows fully inside `labels` (quantised with model.clusters).
// `options` must be valid and already effective (EffectiveOptions). `stats`
// (optional) receives the phase times and work counts.
VoteMatrix ComputeVotes(const LabelImage& labels, const ObjectModel& model,
                        const DetectorOptions& options, VoteStats* stats = nullptr);
// Same, each window's histogram built from its pixels: baseline and test
// reference.
VoteMatrix ComputeVotesNaive(const LabelImage& labels, const ObjectModel& model,
                             const DetectorOptions& options);

// Strongest window (score -inf and centre 0 for an empty matrix).
Hypothesis Strongest(const VoteMatrix& votes);
// Windows voting >= threshold that are 8-neighbourhood maxima, strongest first.
std::vector<Hypothesis> Hypotheses(const VoteMatrix& votes, double threshold);

struct Detection {
  std::string name;
  VoteMatrix votes;
  Hypothesis strongest;
  std::vector<Hypothesis> hypotheses;
};

// Several objects searched in one scene. Descriptor images are computed once
// per scene and descriptor set, shared by the objects that use that set;
// quantisation and voting are split over objects on `num_threads` threads
// (1 = the calling thread only; the detector creates no other threads).
class RfchDetector {
 public:
  explicit RfchDetector(const DetectorOptions& options);
  RfchDetector(const RfchDetector&) = delete;
  RfchDetector& operator=(const RfchDetector&) = delete;

  // InvalidArgument for invalid options, a duplicate name or a model the
  // options cannot search (CheckVoteScratch).
  absl::Status AddObject(ObjectModel model);
  const ObjectModel* Find(const std::string& name) const;

  // scene: BGR 8UC3 at detection scale. NotFound for an unknown name.
  absl::StatusOr<std::vector<Detection>> Detect(const cv::Mat& scene_bgr,
                                                const std::vector<std::string>& names,
                                                int num_threads = 1) const;

 private:
  DetectorOptions options_;
  std::vector<std::unique_ptr<ObjectModel>> models_;
  std::map<std::string, int> by_name_;
};

}  // namespace seekmap::vision

#endif  // SEEKMAP_CORE_VISION_RFCH_DETECTOR_H_
