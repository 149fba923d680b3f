#include "core/vision/shape_score.h"

#include <algorithm>
#include <array>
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
    if (static_cast<int>(model.points.size()) >= options.max_points) break;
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
  for (int b = 0; b < kBins; ++b) {
    const uint8_t t = TolerantBits(b);
    cv::Mat present(spread_.size(), CV_8U);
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
  if (model.points.empty() || spread_.empty()) return -1.0;
  const int w = spread_.cols, h = spread_.rows;
  std::array<int, kBins> per_bin{};
  for (const ShapeModel::Point& p : model.points) ++per_bin[p.bin];
  const double n = static_cast<double>(model.points.size());
  const int radius = options_.search_px > 0 ? options_.search_px
                                            : std::max(2, std::min(model.width, model.height) / 2);
  const int step = std::max(1, options_.step_px);
  double best = -1.0;
  std::vector<int> offsets;  // per point: dy * w + dx at this scale
  std::vector<int> dxs, dys;
  std::vector<uint8_t> wanted;
  wanted.reserve(model.points.size());
  for (const ShapeModel::Point& p : model.points) wanted.push_back(TolerantBits(p.bin));
  for (const double scale : options_.scales) {
    dxs.clear();
    dys.clear();
    int min_dx = 0, max_dx = 0, min_dy = 0, max_dy = 0;
    for (const ShapeModel::Point& p : model.points) {
      dxs.push_back(static_cast<int>(std::lround(p.dx * scale)));
      dys.push_back(static_cast<int>(std::lround(p.dy * scale)));
      min_dx = std::min(min_dx, dxs.back());
      max_dx = std::max(max_dx, dxs.back());
      min_dy = std::min(min_dy, dys.back());
      max_dy = std::max(max_dy, dys.back());
    }
    const int half_w = std::max(1, static_cast<int>(std::lround(0.5 * model.width * scale)));
    const int half_h = std::max(1, static_cast<int>(std::lround(0.5 * model.height * scale)));
    for (int oy = -radius; oy <= radius; oy += step) {
      const int cy = static_cast<int>(std::lround(y)) + oy;
      for (int ox = -radius; ox <= radius; ox += step) {
        const int cx = static_cast<int>(std::lround(x)) + ox;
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
          const int count = t.at<int32_t>(y1, x1) - t.at<int32_t>(y0, x1) - t.at<int32_t>(y1, x0) +
                            t.at<int32_t>(y0, x0);
          expected += per_bin[b] * static_cast<double>(count) / area;
        }
        expected /= n;
        int matched = 0;
        const bool inside =
            cx + min_dx >= 0 && cx + max_dx < w && cy + min_dy >= 0 && cy + max_dy < h;
        for (size_t i = 0; i < dxs.size(); ++i) {
          const int px = cx + dxs[i], py = cy + dys[i];
          if (!inside && (px < 0 || px >= w || py < 0 || py >= h)) continue;
          if ((spread_.ptr<uint8_t>(py)[px] & wanted[i]) != 0) ++matched;
        }
        const double m = matched / n;
        // The excess over chance (not normalised by 1 - e: where clutter
        // has every orientation everywhere, e -> 1 and the ratio would
        // blow up noise).
        const double score = m - expected;
        if (score > best) {
          best = score;
          if (best_x != nullptr) *best_x = cx;
          if (best_y != nullptr) *best_y = cy;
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
  out.combined = -std::numeric_limits<double>::infinity();
  for (const auto& [vote, index] : maxima) {
    Hypothesis h;
    h.x = (index % v.cols) * v.step_px + v.window_px / 2.0;
    h.y = (index / v.cols) * v.step_px + v.window_height_px / 2.0;
    h.score = vote;
    const double shape = scene.Score(model, h.x, h.y);
    const double combined = vote / best_vote + options.weight * shape;
    if (combined > out.combined) {
      out.window = h;
      out.shape = shape;
      out.combined = combined;
    }
  }
  return out;
}

}  // namespace seekmap::vision
