#include "core/vision/shape_score.h"

#include <algorithm>
#include <array>
#include <climits>
#include <cmath>
#include <limits>
#include <utility>

#include "opencv2/imgproc.hpp"

namespace seekmap::vision {
namespace {

constexpr int kBins = 8;

// Orientation bin per pixel (modulo 180 degrees), 255 below min_magnitude;
// and the magnitude.
void Orientations(const cv::Mat& bgr, double min_magnitude, cv::Mat* bins, cv::Mat* magnitude) {
  cv::Mat grey;
  if (bgr.channels() == 3) {
    cv::cvtColor(bgr, grey, cv::COLOR_BGR2GRAY);
  } else {
    grey = bgr;
  }
  cv::GaussianBlur(grey, grey, cv::Size(0, 0), 1.0);
  cv::Mat gx, gy;
  cv::Sobel(grey, gx, CV_32F, 1, 0, 3);
  cv::Sobel(grey, gy, CV_32F, 0, 1, 3);
  cv::magnitude(gx, gy, *magnitude);
  *bins = cv::Mat(grey.size(), CV_8U, cv::Scalar(255));
  for (int y = 0; y < grey.rows; ++y) {
    const float* mx = gx.ptr<float>(y);
    const float* my = gy.ptr<float>(y);
    const float* m = magnitude->ptr<float>(y);
    uint8_t* b = bins->ptr<uint8_t>(y);
    for (int x = 0; x < grey.cols; ++x) {
      if (m[x] < min_magnitude) continue;
      double a = std::atan2(my[x], mx[x]);
      if (a < 0) a += M_PI;
      b[x] = static_cast<uint8_t>(static_cast<int>(a / (M_PI / kBins)) % kBins);
    }
  }
}

uint8_t TolerantBits(int bin) {
  return static_cast<uint8_t>((1u << bin) | (1u << ((bin + 1) % kBins)) |
                              (1u << ((bin + kBins - 1) % kBins)));
}

}  // namespace

absl::StatusOr<ShapeModel> TrainShapeModel(const cv::Mat& bgr, const cv::Mat& mask,
                                           const ShapeOptions& options) {
  if (bgr.empty()) return absl::InvalidArgumentError("shape model: empty image");
  if (mask.size() != bgr.size() || mask.type() != CV_8U) {
    return absl::InvalidArgumentError("shape model: mask must be 8-bit and of the image's size");
  }
  const cv::Rect box = cv::boundingRect(mask);
  if (box.area() == 0) return absl::InvalidArgumentError("shape model: empty mask");
  cv::Mat bins, magnitude;
  Orientations(bgr, options.min_magnitude, &bins, &magnitude);
  // The outline is the strongest cue: the mask is dilated to take in the
  // edge between object and background.
  cv::Mat region;
  cv::dilate(mask > 0, region, cv::Mat(), cv::Point(-1, -1), 2);
  struct Candidate {
    float magnitude;
    int x, y;
  };
  std::vector<Candidate> candidates;
  for (int y = 0; y < bgr.rows; ++y) {
    for (int x = 0; x < bgr.cols; ++x) {
      if (region.at<uint8_t>(y, x) != 0 && bins.at<uint8_t>(y, x) != 255) {
        candidates.push_back({magnitude.at<float>(y, x), x, y});
      }
    }
  }
  std::sort(candidates.begin(), candidates.end(), [](const Candidate& a, const Candidate& b) {
    if (a.magnitude != b.magnitude) return a.magnitude > b.magnitude;
    return a.y != b.y ? a.y < b.y : a.x < b.x;
  });
  ShapeModel model;
  model.width = box.width;
  model.height = box.height;
  const double cx = box.x + 0.5 * (box.width - 1), cy = box.y + 0.5 * (box.height - 1);
  cv::Mat taken(bgr.size(), CV_8U, cv::Scalar(0));
  const int r = std::max(0, options.min_spacing_px - 1);
  for (const Candidate& c : candidates) {
    if (static_cast<int>(model.points.size()) >= std::min(options.max_points, 65535)) break;
    if (taken.at<uint8_t>(c.y, c.x) != 0) continue;
    model.points.push_back({static_cast<int16_t>(std::lround(c.x - cx)),
                            static_cast<int16_t>(std::lround(c.y - cy)),
                            bins.at<uint8_t>(c.y, c.x)});
    const cv::Rect around =
        cv::Rect(c.x - r, c.y - r, 2 * r + 1, 2 * r + 1) & cv::Rect(0, 0, bgr.cols, bgr.rows);
    taken(around).setTo(1);
  }
  if (model.points.size() < 8) {
    return absl::InvalidArgumentError("shape model: fewer than 8 edge points in the mask");
  }
  return model;
}

ShapeScene::ShapeScene(const cv::Mat& bgr, const ShapeOptions& options) : options_(options) {
  if (bgr.empty()) return;
  cv::Mat bins, magnitude;
  Orientations(bgr, options.min_magnitude, &bins, &magnitude);
  cv::Mat bits(bins.size(), CV_8U, cv::Scalar(0));
  for (int y = 0; y < bins.rows; ++y) {
    const uint8_t* b = bins.ptr<uint8_t>(y);
    uint8_t* o = bits.ptr<uint8_t>(y);
    for (int x = 0; x < bins.cols; ++x) o[x] = b[x] == 255 ? 0 : static_cast<uint8_t>(1u << b[x]);
  }
  // OR over the neighbourhood: separable, rows then columns.
  const int s = options.spread_px;
  cv::Mat rows(bits.size(), CV_8U, cv::Scalar(0));
  for (int y = 0; y < bits.rows; ++y) {
    const uint8_t* in = bits.ptr<uint8_t>(y);
    uint8_t* out = rows.ptr<uint8_t>(y);
    for (int x = 0; x < bits.cols; ++x) {
      uint8_t v = 0;
      for (int k = std::max(0, x - s); k <= std::min(bits.cols - 1, x + s); ++k) v |= in[k];
      out[x] = v;
    }
  }
  spread_ = cv::Mat(bits.size(), CV_8U, cv::Scalar(0));
  for (int y = 0; y < bits.rows; ++y) {
    uint8_t* out = spread_.ptr<uint8_t>(y);
    for (int k = std::max(0, y - s); k <= std::min(bits.rows - 1, y + s); ++k) {
      const uint8_t* in = rows.ptr<uint8_t>(k);
      for (int x = 0; x < bits.cols; ++x) out[x] |= in[x];
    }
  }
  tolerant_.resize(kBins);
  match_.resize(kBins);
  for (int b = 0; b < kBins; ++b) {
    const uint8_t t = TolerantBits(b);
    cv::Mat& present = match_[b];
    present.create(spread_.size(), CV_8U);
    for (int y = 0; y < spread_.rows; ++y) {
      const uint8_t* in = spread_.ptr<uint8_t>(y);
      uint8_t* out = present.ptr<uint8_t>(y);
      for (int x = 0; x < spread_.cols; ++x) out[x] = (in[x] & t) != 0 ? 1 : 0;
    }
    cv::integral(present, tolerant_[b], CV_32S);
  }
}

double ShapeScene::Score(const ShapeModel& model, double x, double y, double* best_x,
                         double* best_y) const {
  std::vector<cv::Point> best;
  const double score = ScoreAround(model, {cv::Point2d(x, y)}, &best)[0];
  if (best_x != nullptr) *best_x = best[0].x;
  if (best_y != nullptr) *best_y = best[0].y;
  return score;
}

std::vector<double> ShapeScene::ScoreAround(const ShapeModel& model,
                                            const std::vector<cv::Point2d>& centres,
                                            std::vector<cv::Point>* best_at) const {
  std::vector<double> best(centres.size(), -1.0);
  if (best_at != nullptr) best_at->assign(centres.size(), cv::Point(0, 0));
  if (model.points.empty() || spread_.empty() || centres.empty()) return best;
  const int w = spread_.cols, h = spread_.rows;
  std::array<int, kBins> per_bin{};
  for (const ShapeModel::Point& p : model.points) ++per_bin[p.bin];
  const double n = static_cast<double>(model.points.size());
  const int radius = options_.search_px > 0 ? options_.search_px
                                            : std::max(2, std::min(model.width, model.height) / 2);
  const int step = std::max(1, options_.step_px);
  // Placements: centre + (ox, oy), |o| <= radius in steps; their union
  // box [rx0, rx1) x [ry0, ry1) (may reach outside the scene: points
  // outside never match), and the rows some placement needs.
  std::vector<cv::Point> origin(centres.size());
  int rx0 = INT32_MAX, rx1 = INT32_MIN, ry0 = INT32_MAX, ry1 = INT32_MIN;
  for (size_t k = 0; k < centres.size(); ++k) {
    origin[k] = cv::Point(static_cast<int>(std::lround(centres[k].x)),
                          static_cast<int>(std::lround(centres[k].y)));
    rx0 = std::min(rx0, origin[k].x - radius);
    rx1 = std::max(rx1, origin[k].x + radius + 1);
    ry0 = std::min(ry0, origin[k].y - radius);
    ry1 = std::max(ry1, origin[k].y + radius + 1);
  }
  const int rw = rx1 - rx0, rh = ry1 - ry0;
  std::vector<uint8_t> row_needed(rh, 0);
  for (const cv::Point& o : origin) {
    for (int oy = -radius; oy <= radius; oy += step) row_needed[o.y + oy - ry0] = 1;
  }
  // Match counts of every placement in the box, one scale at a time: per
  // model point its bin's match map, shifted by the point's offset, added
  // row by row (contiguous, vectorised) instead of one gather per point
  // and placement.
  std::vector<uint16_t> counts(static_cast<size_t>(rw) * rh);
  for (const double scale : options_.scales) {
    std::fill(counts.begin(), counts.end(), 0);
    for (const ShapeModel::Point& p : model.points) {
      const int dx = static_cast<int>(std::lround(p.dx * scale));
      const int dy = static_cast<int>(std::lround(p.dy * scale));
      // Columns of the box whose point lands inside the scene.
      const int c0 = std::max(rx0, -dx), c1 = std::min(rx1, w - dx);
      if (c0 >= c1) continue;
      const cv::Mat& match = match_[p.bin];
      for (int r = 0; r < rh; ++r) {
        const int sy = ry0 + r + dy;
        if (row_needed[r] == 0 || sy < 0 || sy >= h) continue;
        const uint8_t* src = match.ptr<uint8_t>(sy) + (c0 + dx);
        uint16_t* dst = counts.data() + static_cast<size_t>(r) * rw + (c0 - rx0);
        const int len = c1 - c0;
        for (int i = 0; i < len; ++i) dst[i] = static_cast<uint16_t>(dst[i] + src[i]);
      }
    }
    const int half_w = std::max(1, static_cast<int>(std::lround(0.5 * model.width * scale)));
    const int half_h = std::max(1, static_cast<int>(std::lround(0.5 * model.height * scale)));
    for (size_t k = 0; k < origin.size(); ++k) {
      for (int oy = -radius; oy <= radius; oy += step) {
        const int cy = origin[k].y + oy;
        for (int ox = -radius; ox <= radius; ox += step) {
          const int cx = origin[k].x + ox;
          // score = m - e <= m (e >= 0): no better than the best so far.
          const double m = counts[static_cast<size_t>(cy - ry0) * rw + (cx - rx0)] / n;
          if (m <= best[k]) continue;
          // The model's box at this placement, clipped to the scene: the
          // local density of each orientation (the chance of a match).
          const int x0 = std::clamp(cx - half_w, 0, w), x1 = std::clamp(cx + half_w + 1, 0, w);
          const int y0 = std::clamp(cy - half_h, 0, h), y1 = std::clamp(cy + half_h + 1, 0, h);
          const int area = (x1 - x0) * (y1 - y0);
          if (area <= 0) continue;
          double expected = 0;
          for (int b = 0; b < kBins; ++b) {
            if (per_bin[b] == 0) continue;
            const cv::Mat& t = tolerant_[b];
            const int count = t.at<int32_t>(y1, x1) - t.at<int32_t>(y0, x1) -
                              t.at<int32_t>(y1, x0) + t.at<int32_t>(y0, x0);
            expected += per_bin[b] * static_cast<double>(count) / area;
          }
          expected /= n;
          // The excess over chance (not normalised by 1 - e: where clutter
          // has every orientation everywhere, e -> 1 and the ratio would
          // blow up noise).
          const double score = m - expected;
          if (score > best[k]) {
            best[k] = score;
            if (best_at != nullptr) (*best_at)[k] = cv::Point(cx, cy);
          }
        }
      }
    }
  }
  return best;
}

RerankedHypothesis RerankByShape(const VoteMatrix& v, const ShapeScene& scene,
                                 const ShapeModel& model, const ShapeRerankOptions& options) {
  RerankedHypothesis out;
  out.window = Strongest(v);
  out.combined = out.window.score;
  if (v.votes.empty() || !(out.window.score > 0)) return out;
  const double best_vote = out.window.score;
  std::vector<std::pair<float, int>> maxima;
  for (int r = 0; r < v.rows; ++r) {
    for (int c = 0; c < v.cols; ++c) {
      const float x = v.At(r, c);
      bool peak = x > 0;
      for (int dr = -1; dr <= 1 && peak; ++dr) {
        for (int dc = -1; dc <= 1 && peak; ++dc) {
          const int rr = r + dr, cc = c + dc;
          if ((dr != 0 || dc != 0) && rr >= 0 && rr < v.rows && cc >= 0 && cc < v.cols) {
            const float y = v.At(rr, cc);
            // Ties: the first in row-major order is the peak.
            if (y > x || (y == x && (rr < r || (rr == r && cc < c)))) peak = false;
          }
        }
      }
      if (peak) maxima.emplace_back(x, r * v.cols + c);
    }
  }
  std::sort(maxima.begin(), maxima.end(), [](const auto& a, const auto& b) {
    return a.first != b.first ? a.first > b.first : a.second < b.second;
  });
  if (static_cast<int>(maxima.size()) > options.candidates) maxima.resize(options.candidates);
  std::vector<Hypothesis> windows;
  std::vector<cv::Point2d> centres;
  for (const auto& [vote, index] : maxima) {
    Hypothesis& h = windows.emplace_back();
    h.x = (index % v.cols) * v.step_px + v.window_px / 2.0;
    h.y = (index / v.cols) * v.step_px + v.window_height_px / 2.0;
    h.score = vote;
    centres.emplace_back(h.x, h.y);
  }
  const std::vector<double> shapes = scene.ScoreAround(model, centres);
  out.combined = -std::numeric_limits<double>::infinity();
  for (size_t k = 0; k < windows.size(); ++k) {
    const Hypothesis& h = windows[k];
    const double shape = shapes[k];
    const double combined = h.score / best_vote + options.weight * shape;
    if (combined > out.combined) {
      out.window = h;
      out.shape = shape;
      out.combined = combined;
    }
  }
  return out;
}

}  // namespace seekmap::vision
