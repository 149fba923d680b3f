// Edge-orientation shape score for re-ranking RFCH hypotheses (an extension
// beyond the seed, docs/vision-eval.md). Colour cooccurrence says little
// about grey, white or black objects (KO8's baking pan, pitcher, saucepan,
// scissors); their outline does. The model is a sparse set of edge points
// of the training image (offset from the object's centre, gradient
// orientation in 8 bins of 22.5 degrees, modulo 180 so that the contrast
// polarity against a different background does not matter). The scene's
// orientations are spread over a small neighbourhood (as in LINE-2D,
// Hinterstoisser et al.), and a placement scores the fraction of model
// points that find their orientation (or a neighbouring bin) there,
// corrected for chance: clutter with edges of every orientation matches any
// model, so the expected match rate from the local density of each
// orientation is subtracted, m - e. A placement is searched
// over positions and scales around each hypothesis.
#ifndef SEEKMAP_CORE_VISION_SHAPE_SCORE_H_
#define SEEKMAP_CORE_VISION_SHAPE_SCORE_H_

#include <cstdint>
#include <vector>

#include "absl/status/statusor.h"
#include "core/vision/rfch_detector.h"
#include "opencv2/core.hpp"

namespace seekmap::vision {

struct ShapeOptions {
  // Gradient magnitude (3x3 Sobel of the 1-sigma-smoothed grey image, up
  // to about 1440) below which a pixel has no orientation.
  double min_magnitude = 60.0;
  // Model points: the strongest edges inside the (dilated) mask, at least
  // min_spacing_px apart, at most max_points.
  int max_points = 160;
  int min_spacing_px = 3;
  // Scene orientations are spread over (2 spread_px + 1)^2 pixels.
  int spread_px = 1;
  // Scales searched around each hypothesis, relative to the training image.
  std::vector<double> scales = {0.8, 0.9, 1.0, 1.12, 1.25};
  // Positions searched: within search_px of the hypothesis (0: the model's
  // smaller half-side), every step_px.
  int search_px = 0;
  int step_px = 2;
};

// At most 65535 points (ScoreAround counts matches in 16 bits).
struct ShapeModel {
  struct Point {
    int16_t dx, dy;  // from the mask's bounding-box centre, pixels
    uint8_t bin;     // orientation bin 0..7
  };
  std::vector<Point> points;
  int width = 0, height = 0;  // the mask's bounding box
};

// InvalidArgument for an empty image, a mask of another size, an empty
// mask or fewer than 8 edge points.
absl::StatusOr<ShapeModel> TrainShapeModel(const cv::Mat& bgr, const cv::Mat& mask,
                                           const ShapeOptions& options = ShapeOptions());

// The scene's spread orientations, computed once per scene: one bit per
// bin, and per bin the integral image of "bin or a neighbour present" for
// the chance correction.
class ShapeScene {
 public:
  ShapeScene(const cv::Mat& bgr, const ShapeOptions& options = ShapeOptions());
  // Best chance-corrected score m - e in [-1, 1] of `model` placed around (x, y)
  // (any of options.scales, centres within the search radius); also the
  // best centre. -1 when the model has no points.
  double Score(const ShapeModel& model, double x, double y, double* best_x = nullptr,
               double* best_y = nullptr) const;
  // Score around each of `centres` (best placements into best_at if not
  // null), computed together: per scale the match counts of every
  // placement in the centres' union box at once.
  std::vector<double> ScoreAround(const ShapeModel& model, const std::vector<cv::Point2d>& centres,
                                  std::vector<cv::Point>* best_at = nullptr) const;

 private:
  ShapeOptions options_;
  cv::Mat spread_;  // CV_8U, bit b = orientation bin b within spread_px
  // match_[b]: CV_8U, 1 where (spread_ & (bin b or b +- 1)) != 0;
  // tolerant_[b]: its CV_32S integral image.
  std::vector<cv::Mat> match_;
  std::vector<cv::Mat> tolerant_;
};

// Re-ranking of a vote matrix's hypotheses: the `candidates` strongest
// local maxima (8-neighbourhood, vote > 0) each score
// vote / best vote + weight x Score at the window's centre; the best wins.
struct ShapeRerankOptions {
  double weight = 3.0;
  int candidates = 32;
};

struct RerankedHypothesis {
  Hypothesis window;      // the winning window (centre, its vote)
  double shape = -1.0;    // its shape score
  double combined = 0.0;  // vote / best vote + weight x shape
};

// The strongest window itself (shape -1) when the matrix has no positive
// vote.
RerankedHypothesis RerankByShape(const VoteMatrix& votes, const ShapeScene& scene,
                                 const ShapeModel& model, const ShapeRerankOptions& options);

}  // namespace seekmap::vision

#endif  // SEEKMAP_CORE_VISION_SHAPE_SCORE_H_
