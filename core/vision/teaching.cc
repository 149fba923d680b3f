#include "core/vision/teaching.h"

#include <algorithm>
#include <array>
#include <cstdlib>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "absl/strings/str_format.h"

namespace seekmap::vision {
namespace {

// Per-threshold statistics of the kept pixels, exact integers so that the
// histogram and the naive search produce bit-identical scores.
struct Moments {
  int64_t n = 0, sx = 0, sy = 0, sxx = 0, syy = 0;
};

double Score(const Moments& m, int width, int height, int64_t total, double penalty) {
  const double n = static_cast<double>(m.n);
  const double mx = static_cast<double>(m.sx) / n;
  const double my = static_cast<double>(m.sy) / n;
  const double var =
      (static_cast<double>(m.sxx) / n - mx * mx) + (static_cast<double>(m.syy) / n - my * my);
  const double norm = static_cast<double>(width) * width + static_cast<double>(height) * height;
  return var / norm + penalty * static_cast<double>(total - m.n) / static_cast<double>(total);
}

absl::Status CheckImage(const cv::Mat& image, const char* what, const TeachingOptions& options) {
  if (image.empty()) return absl::InvalidArgumentError(absl::StrFormat("%s image is empty", what));
  if (image.type() != CV_8UC3 && image.type() != CV_8UC1) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "%s image must be BGR 8UC3 or grey 8UC1, got OpenCV type %d", what, image.type()));
  }
  if (image.cols < options.min_image_side_px || image.rows < options.min_image_side_px) {
    return absl::InvalidArgumentError(
        absl::StrFormat("%s image is %dx%d, too small: each side must be >= %d px", what,
                        image.cols, image.rows, options.min_image_side_px));
  }
  if (image.cols > options.max_image_side_px || image.rows > options.max_image_side_px) {
    return absl::InvalidArgumentError(
        absl::StrFormat("%s image is %dx%d, too large: each side must be <= %d px", what,
                        image.cols, image.rows, options.max_image_side_px));
  }
  return absl::OkStatus();
}

absl::Status CheckMaskSize(int pixels, const cv::Size& size, const TeachingOptions& options) {
  const double total = static_cast<double>(size.area());
  const double fraction = pixels / total;
  if (pixels == 0) return absl::InvalidArgumentError("mask is empty: no object pixel");
  if (pixels < options.min_mask_pixels || fraction < options.min_mask_fraction) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "mask is too small: %d px (%.4f%% of the image), need >= %d px and >= %.4f%%", pixels,
        100.0 * fraction, options.min_mask_pixels, 100.0 * options.min_mask_fraction));
  }
  if (fraction > options.max_mask_fraction) {
    return absl::InvalidArgumentError(
        absl::StrFormat("mask is too large: %.1f%% of the image, at most %.1f%% allowed "
                        "(did the whole view change, e.g. the camera moved or the light?)",
                        100.0 * fraction, 100.0 * options.max_mask_fraction));
  }
  return absl::OkStatus();
}

TeachingResult MakeResult(const cv::Mat& image, const cv::Mat& mask, int pixels) {
  TeachingResult result;
  result.mask = mask;
  result.masked_image = cv::Mat::zeros(image.size(), image.type());
  image.copyTo(result.masked_image, mask);
  result.bounding_box = cv::boundingRect(mask);
  result.mask_pixels = pixels;
  return result;
}

}  // namespace

absl::Status TeachingOptions::Validate() const {
  if (min_threshold < 0 || max_threshold > 254 || min_threshold > max_threshold) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "teaching.min_threshold/max_threshold must satisfy 0 <= min <= max <= 254, got %d..%d",
        min_threshold, max_threshold));
  }
  if (!(discarded_pixel_penalty >= 0.0)) {
    return absl::InvalidArgumentError("teaching.discarded_pixel_penalty must be >= 0");
  }
  for (const auto& [name, k] : {std::pair{"erode_kernel_px", erode_kernel_px},
                                std::pair{"close_kernel_px", close_kernel_px}}) {
    if (k < 1 || k % 2 == 0) {
      return absl::InvalidArgumentError(
          absl::StrFormat("teaching.%s must be odd and >= 1, got %d", name, k));
    }
  }
  if (!(noise_floor_mads >= 0.0)) {
    return absl::InvalidArgumentError("teaching.noise_floor_mads must be >= 0");
  }
  if (min_grow_threshold < 0 || min_grow_threshold > 254) {
    return absl::InvalidArgumentError("teaching.min_grow_threshold must be in [0, 254]");
  }
  if (!(min_component_fraction >= 0.0 && min_component_fraction <= 1.0)) {
    return absl::InvalidArgumentError("teaching.min_component_fraction must be in [0, 1]");
  }
  if (min_mask_pixels < 1 || !(min_mask_fraction >= 0.0) ||
      !(max_mask_fraction > min_mask_fraction && max_mask_fraction <= 1.0)) {
    return absl::InvalidArgumentError(
        "teaching.min_mask_pixels must be >= 1 and 0 <= min_mask_fraction < max_mask_fraction <= "
        "1");
  }
  if (min_image_side_px < 1 || max_image_side_px < min_image_side_px) {
    return absl::InvalidArgumentError(
        "teaching.min_image_side_px must be >= 1 and <= max_image_side_px");
  }
  return absl::OkStatus();
}

cv::Mat DifferenceImage(const cv::Mat& a, const cv::Mat& b) {
  if (a.size() != b.size() || a.type() != b.type()) {
    // Programmer error: the public entry points validate first.
    CV_Error(cv::Error::StsUnmatchedSizes, "DifferenceImage: size or type mismatch");
  }
  cv::Mat diff;
  cv::absdiff(a, b, diff);
  if (diff.channels() == 1) return diff;
  std::vector<cv::Mat> channels;
  cv::split(diff, channels);
  cv::Mat result = channels[0];
  for (size_t c = 1; c < channels.size(); ++c) result = cv::max(result, channels[c]);
  return result;
}

cv::Mat CompensateBrightness(const cv::Mat& background, const cv::Mat& with_object) {
  CV_Assert(background.size() == with_object.size() && background.type() == with_object.type());
  const int channels = background.channels();
  std::vector<double> gain(channels, 1.0), offset(channels, 0.0);
  constexpr int kStep = 4;
  for (int c = 0; c < channels; ++c) {
    // Two passes: all samples, then only those within 3 robust sigmas of the
    // first fit.
    double a = 1.0, b = 0.0, limit = 1e30;
    for (int pass = 0; pass < 2; ++pass) {
      double n = 0, sx = 0, sy = 0, sxx = 0, sxy = 0;
      std::vector<float> residuals;
      for (int y = 0; y < background.rows; y += kStep) {
        const uint8_t* pb = background.ptr<uint8_t>(y);
        const uint8_t* pw = with_object.ptr<uint8_t>(y);
        for (int x = 0; x < background.cols; x += kStep) {
          const double u = pb[x * channels + c], v = pw[x * channels + c];
          const double r = v - (a * u + b);
          if (std::abs(r) > limit) continue;
          n += 1;
          sx += u;
          sy += v;
          sxx += u * u;
          sxy += u * v;
        }
      }
      const double det = n * sxx - sx * sx;
      if (n < 10 || det <= 1e-9 * n * n) break;
      a = (n * sxy - sx * sy) / det;
      b = (sy - a * sx) / n;
      // Robust sigma of the residuals of this fit, for the second pass.
      residuals.clear();
      for (int y = 0; y < background.rows; y += kStep) {
        const uint8_t* pb = background.ptr<uint8_t>(y);
        const uint8_t* pw = with_object.ptr<uint8_t>(y);
        for (int x = 0; x < background.cols; x += kStep) {
          residuals.push_back(
              static_cast<float>(std::abs(pw[x * channels + c] - (a * pb[x * channels + c] + b))));
        }
      }
      std::nth_element(residuals.begin(), residuals.begin() + residuals.size() / 2,
                       residuals.end());
      limit = std::max(3.0, 3.0 * 1.4826 * residuals[residuals.size() / 2]);
    }
    if (a >= 0.5 && a <= 2.0) {
      gain[c] = a;
      offset[c] = b;
    }
  }
  cv::Mat mapped;
  if (channels == 1) {
    background.convertTo(mapped, CV_8U, gain[0], offset[0]);
    return mapped;
  }
  std::vector<cv::Mat> planes;
  cv::split(background, planes);
  for (int c = 0; c < channels; ++c) planes[c].convertTo(planes[c], CV_8U, gain[c], offset[c]);
  cv::merge(planes, mapped);
  return mapped;
}

ThresholdChoice SearchThreshold(const cv::Mat& difference, const TeachingOptions& options) {
  CV_Assert(difference.type() == CV_8UC1);
  std::array<Moments, 256> bins{};
  std::array<int64_t, 256> row_count{};
  for (int y = 0; y < difference.rows; ++y) {
    row_count.fill(0);
    const uint8_t* row = difference.ptr<uint8_t>(y);
    for (int x = 0; x < difference.cols; ++x) {
      Moments& m = bins[row[x]];
      m.sx += x;
      m.sxx += static_cast<int64_t>(x) * x;
      ++row_count[row[x]];
    }
    for (int v = 0; v < 256; ++v) {
      if (row_count[v] == 0) continue;
      bins[v].n += row_count[v];
      bins[v].sy += row_count[v] * y;
      bins[v].syy += row_count[v] * y * y;
    }
  }
  const int64_t total = static_cast<int64_t>(difference.total());
  const int64_t max_kept = static_cast<int64_t>(options.max_mask_fraction * total);
  ThresholdChoice best;
  // Suffix sums: kept(t) = sum over values v > t.
  Moments kept;
  for (int v = 255; v > options.max_threshold; --v) {
    kept.n += bins[v].n;
    kept.sx += bins[v].sx;
    kept.sy += bins[v].sy;
    kept.sxx += bins[v].sxx;
    kept.syy += bins[v].syy;
  }
  for (int t = options.max_threshold; t >= options.min_threshold; --t) {
    if (kept.n > 0 && kept.n <= max_kept) {
      const double s =
          Score(kept, difference.cols, difference.rows, total, options.discarded_pixel_penalty);
      // <= while walking down: ties go to the lowest threshold, as in the
      // naive search that walks up with <.
      if (best.threshold < 0 || s <= best.score) best = {t, s, kept.n};
    }
    const Moments& b = bins[t];
    kept.n += b.n;
    kept.sx += b.sx;
    kept.sy += b.sy;
    kept.sxx += b.sxx;
    kept.syy += b.syy;
  }
  return best;
}

ThresholdChoice SearchThresholdNaive(const cv::Mat& difference, const TeachingOptions& options) {
  CV_Assert(difference.type() == CV_8UC1);
  const int64_t total = static_cast<int64_t>(difference.total());
  ThresholdChoice best;
  for (int t = options.min_threshold; t <= options.max_threshold; ++t) {
    Moments m;
    for (int y = 0; y < difference.rows; ++y) {
      const uint8_t* row = difference.ptr<uint8_t>(y);
      for (int x = 0; x < difference.cols; ++x) {
        if (row[x] <= t) continue;
        ++m.n;
        m.sx += x;
        m.sy += y;
        m.sxx += static_cast<int64_t>(x) * x;
        m.syy += static_cast<int64_t>(y) * y;
      }
    }
    if (m.n == 0 || m.n > static_cast<int64_t>(options.max_mask_fraction * total)) continue;
    const double s =
        Score(m, difference.cols, difference.rows, total, options.discarded_pixel_penalty);
    if (best.threshold < 0 || s < best.score) best = {t, s, m.n};
  }
  return best;
}

int NoiseFloor(const cv::Mat& difference, const TeachingOptions& options) {
  CV_Assert(difference.type() == CV_8UC1);
  std::array<int64_t, 256> histogram{};
  for (int y = 0; y < difference.rows; ++y) {
    const uint8_t* row = difference.ptr<uint8_t>(y);
    for (int x = 0; x < difference.cols; ++x) ++histogram[row[x]];
  }
  const int64_t half = (static_cast<int64_t>(difference.total()) + 1) / 2;
  auto median_of = [&](const std::array<int64_t, 256>& h) {
    int64_t sum = 0;
    for (int v = 0; v < 256; ++v) {
      sum += h[v];
      if (sum >= half) return v;
    }
    return 255;
  };
  const int median = median_of(histogram);
  std::array<int64_t, 256> deviations{};
  for (int v = 0; v < 256; ++v) deviations[std::abs(v - median)] += histogram[v];
  const int mad = median_of(deviations);
  // A MAD of 0 (quantised, noise-free images) still leaves one grey level.
  return median + static_cast<int>(options.noise_floor_mads * 1.4826 * std::max(mad, 1) + 0.5);
}

cv::Mat CleanMask(const cv::Mat& difference, int threshold, int grow_threshold,
                  const TeachingOptions& options) {
  cv::Mat mask;
  cv::threshold(difference, mask, threshold, 255, cv::THRESH_BINARY);
  if (options.erode_kernel_px > 1) {
    cv::erode(mask, mask,
              cv::getStructuringElement(cv::MORPH_RECT,
                                        {options.erode_kernel_px, options.erode_kernel_px}));
  }
  if (options.grow && grow_threshold < threshold) {
    cv::Mat allowed;
    cv::threshold(difference, allowed, grow_threshold, 255, cv::THRESH_BINARY);
    cv::Mat labels;
    const int n = cv::connectedComponents(allowed, labels, 8, CV_32S);
    std::vector<uint8_t> seeded(n, 0);
    for (int y = 0; y < mask.rows; ++y) {
      const int* l = labels.ptr<int>(y);
      const uint8_t* m = mask.ptr<uint8_t>(y);
      for (int x = 0; x < mask.cols; ++x) {
        if (m[x] != 0) seeded[l[x]] = 1;
      }
    }
    seeded[0] = 0;
    for (int y = 0; y < mask.rows; ++y) {
      const int* l = labels.ptr<int>(y);
      uint8_t* m = mask.ptr<uint8_t>(y);
      for (int x = 0; x < mask.cols; ++x) {
        if (seeded[l[x]] != 0) m[x] = 255;
      }
    }
  }
  if (options.close_kernel_px > 1) {
    cv::morphologyEx(mask, mask, cv::MORPH_CLOSE,
                     cv::getStructuringElement(cv::MORPH_RECT,
                                               {options.close_kernel_px, options.close_kernel_px}),
                     {-1, -1}, 1, cv::BORDER_CONSTANT, cv::Scalar(0));
  }
  if (options.fill_holes) {
    std::vector<std::vector<cv::Point>> contours;
    cv::findContours(mask.clone(), contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE);
    cv::drawContours(mask, contours, -1, cv::Scalar(255), cv::FILLED);
  }
  if (options.min_component_fraction > 0.0) {
    cv::Mat labels, stats, centroids;
    const int n = cv::connectedComponentsWithStats(mask, labels, stats, centroids, 8, CV_32S);
    int largest = 0;
    for (int i = 1; i < n; ++i) largest = std::max(largest, stats.at<int>(i, cv::CC_STAT_AREA));
    std::vector<uint8_t> keep(n, 0);
    for (int i = 1; i < n; ++i) {
      keep[i] = stats.at<int>(i, cv::CC_STAT_AREA) >= options.min_component_fraction * largest;
    }
    for (int y = 0; y < mask.rows; ++y) {
      const int* l = labels.ptr<int>(y);
      uint8_t* m = mask.ptr<uint8_t>(y);
      for (int x = 0; x < mask.cols; ++x) m[x] = keep[l[x]] ? 255 : 0;
    }
  }
  return mask;
}

absl::StatusOr<TeachingResult> TeachFromPair(const cv::Mat& background, const cv::Mat& with_object,
                                             const TeachingOptions& options) {
  if (absl::Status s = options.Validate(); !s.ok()) return s;
  if (absl::Status s = CheckImage(background, "background (without object)", options); !s.ok()) {
    return s;
  }
  if (absl::Status s = CheckImage(with_object, "with-object", options); !s.ok()) return s;
  if (background.size() != with_object.size()) {
    return absl::InvalidArgumentError(
        absl::StrFormat("image sizes differ: background %dx%d, with-object %dx%d", background.cols,
                        background.rows, with_object.cols, with_object.rows));
  }
  if (background.type() != with_object.type()) {
    return absl::InvalidArgumentError(
        "image types differ: both must be BGR 8UC3 or both grey 8UC1");
  }
  const cv::Mat diff = DifferenceImage(
      options.compensate_brightness ? CompensateBrightness(background, with_object) : background,
      with_object);
  const ThresholdChoice choice = SearchThreshold(diff, options);
  if (choice.threshold < 0) {
    cv::Mat changed;
    cv::threshold(diff, changed, options.min_threshold, 255, cv::THRESH_BINARY);
    if (cv::countNonZero(changed) > 0) {
      // Pixels differ, but every threshold keeps more than the mask limit.
      return absl::InvalidArgumentError(absl::StrFormat(
          "mask is too large: at every threshold up to %d more than %.1f%% of the image differs "
          "(did the whole view change, e.g. the camera moved or the light?)",
          options.max_threshold, 100.0 * options.max_mask_fraction));
    }
    return absl::InvalidArgumentError(
        absl::StrFormat("no difference found between the two images: no pixel differs by more "
                        "than %d grey levels",
                        options.min_threshold));
  }
  const int grow_threshold =
      std::min(choice.threshold, std::max(options.min_grow_threshold, NoiseFloor(diff, options)));
  const cv::Mat mask = CleanMask(diff, choice.threshold, grow_threshold, options);
  const int pixels = cv::countNonZero(mask);
  if (pixels == 0) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "no object found: the %lld pixels differing by more than %d were all removed as noise",
        static_cast<long long>(choice.kept_pixels), choice.threshold));
  }
  if (absl::Status s = CheckMaskSize(pixels, mask.size(), options); !s.ok()) return s;
  TeachingResult result = MakeResult(with_object, mask, pixels);
  result.threshold = choice.threshold;
  result.threshold_score = choice.score;
  result.grow_threshold = grow_threshold;
  return result;
}

absl::StatusOr<TeachingResult> TeachFromMask(const cv::Mat& image, const cv::Mat& mask,
                                             const TeachingOptions& options) {
  if (absl::Status s = options.Validate(); !s.ok()) return s;
  if (absl::Status s = CheckImage(image, "object", options); !s.ok()) return s;
  if (mask.empty()) return absl::InvalidArgumentError("mask image is empty");
  if (mask.type() != CV_8UC1) {
    return absl::InvalidArgumentError(
        absl::StrFormat("mask must be 8UC1, got OpenCV type %d", mask.type()));
  }
  if (mask.size() != image.size()) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "mask is %dx%d but the image is %dx%d", mask.cols, mask.rows, image.cols, image.rows));
  }
  cv::Mat binary;
  cv::threshold(mask, binary, 0, 255, cv::THRESH_BINARY);
  const int pixels = cv::countNonZero(binary);
  if (absl::Status s = CheckMaskSize(pixels, binary.size(), options); !s.ok()) return s;
  return MakeResult(image, binary, pixels);
}

}  // namespace seekmap::vision
