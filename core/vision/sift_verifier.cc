#include "core/vision/sift_verifier.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <opencv2/calib3d.hpp>
#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>

#include "absl/strings/str_format.h"

namespace seekmap::vision {
namespace {

constexpr char kMagic[4] = {'S', 'K', 'S', 'M'};
constexpr uint8_t kVersion = 1;
constexpr uint32_t kDims = 128;
constexpr size_t kHeaderBytes = 4 + 1 + 4 * 4;
constexpr size_t kKeypointBytes = 7 * 4;

void PutU32(std::string& out, uint32_t v) {
  for (int i = 0; i < 4; ++i) out.push_back(static_cast<char>((v >> (8 * i)) & 0xFF));
}
void PutF32(std::string& out, float f) {
  uint32_t v;
  std::memcpy(&v, &f, 4);
  PutU32(out, v);
}
uint32_t GetU32(std::string_view bytes, size_t offset) {
  uint32_t v = 0;
  for (int i = 0; i < 4; ++i)
    v |= static_cast<uint32_t>(static_cast<uint8_t>(bytes[offset + i])) << (8 * i);
  return v;
}
float GetF32(std::string_view bytes, size_t offset) {
  const uint32_t v = GetU32(bytes, offset);
  float f;
  std::memcpy(&f, &v, 4);
  return f;
}

cv::Mat Grey(const cv::Mat& image) {
  if (image.channels() == 1) return image;
  cv::Mat grey;
  cv::cvtColor(image, grey, cv::COLOR_BGR2GRAY);
  return grey;
}

absl::Status CheckImage(const cv::Mat& image, const char* what) {
  if (image.empty()) return absl::InvalidArgumentError(absl::StrFormat("%s image is empty", what));
  if (image.type() != CV_8UC3 && image.type() != CV_8UC1) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "%s image must be BGR 8UC3 or grey 8UC1, got OpenCV type %d", what, image.type()));
  }
  return absl::OkStatus();
}

double Median(std::vector<double> v) {
  const size_t mid = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + mid, v.end());
  const double upper = v[mid];
  if (v.size() % 2 == 1) return upper;
  return 0.5 * (upper + *std::max_element(v.begin(), v.begin() + mid));
}

}  // namespace

absl::StatusOr<SiftModel> BuildSiftModel(const cv::Mat& image, const cv::Mat& mask) {
  if (absl::Status s = CheckImage(image, "training"); !s.ok()) return s;
  if (!mask.empty() && (mask.type() != CV_8UC1 || mask.size() != image.size())) {
    return absl::InvalidArgumentError(
        absl::StrFormat("mask must be 8UC1 of the image's size %dx%d, got %dx%d type %d",
                        image.cols, image.rows, mask.cols, mask.rows, mask.type()));
  }
  SiftModel model;
  model.image_width = image.cols;
  model.image_height = image.rows;
  cv::SIFT::create()->detectAndCompute(Grey(image), mask, model.keypoints, model.descriptors);
  if (model.keypoints.empty()) {
    return absl::InvalidArgumentError(
        "no SIFT keypoint on the object: too small or untextured for SIFT verification");
  }
  return model;
}

std::string SerializeSiftModel(const SiftModel& model) {
  CV_Assert(model.descriptors.empty() ||
            (model.descriptors.type() == CV_32F && model.descriptors.cols == kDims &&
             model.descriptors.rows == static_cast<int>(model.keypoints.size())));
  std::string out;
  const size_t n = model.keypoints.size();
  out.reserve(kHeaderBytes + n * (kKeypointBytes + 4 * kDims));
  out.append(kMagic, 4);
  out.push_back(static_cast<char>(kVersion));
  PutU32(out, static_cast<uint32_t>(model.image_width));
  PutU32(out, static_cast<uint32_t>(model.image_height));
  PutU32(out, static_cast<uint32_t>(n));
  PutU32(out, kDims);
  for (const cv::KeyPoint& k : model.keypoints) {
    PutF32(out, k.pt.x);
    PutF32(out, k.pt.y);
    PutF32(out, k.size);
    PutF32(out, k.angle);
    PutF32(out, k.response);
    PutU32(out, static_cast<uint32_t>(k.octave));
    PutU32(out, static_cast<uint32_t>(k.class_id));
  }
  for (size_t i = 0; i < n; ++i) {
    const float* row = model.descriptors.ptr<float>(static_cast<int>(i));
    for (uint32_t d = 0; d < kDims; ++d) PutF32(out, row[d]);
  }
  return out;
}

absl::StatusOr<SiftModel> ParseSiftModel(std::string_view bytes) {
  if (bytes.size() < kHeaderBytes) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "SIFT model truncated: %d bytes, the header alone needs %d", bytes.size(), kHeaderBytes));
  }
  if (std::memcmp(bytes.data(), kMagic, 4) != 0) {
    return absl::InvalidArgumentError("not a SIFT model: bad magic at byte 0 (expected \"SKSM\")");
  }
  const uint8_t version = static_cast<uint8_t>(bytes[4]);
  if (version != kVersion) {
    return absl::InvalidArgumentError(
        absl::StrFormat("SIFT model version %d at byte 4 is not supported (this build reads %d)",
                        version, kVersion));
  }
  SiftModel model;
  const uint32_t width = GetU32(bytes, 5);
  const uint32_t height = GetU32(bytes, 9);
  const uint32_t count = GetU32(bytes, 13);
  const uint32_t dims = GetU32(bytes, 17);
  if (width > (1u << 20) || height > (1u << 20)) {
    return absl::InvalidArgumentError(
        absl::StrFormat("SIFT model corrupt: image size %dx%d at byte 5", width, height));
  }
  if (dims != kDims) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "SIFT model corrupt: descriptor length %d at byte 17, expected %d", dims, kDims));
  }
  const uint64_t expected =
      kHeaderBytes + static_cast<uint64_t>(count) * (kKeypointBytes + 4ull * kDims);
  if (bytes.size() < expected) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "SIFT model truncated: %d keypoints need %d bytes, got %d", count, expected, bytes.size()));
  }
  if (bytes.size() > expected) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "SIFT model corrupt: %d trailing bytes after byte %d", bytes.size() - expected, expected));
  }
  model.image_width = static_cast<int>(width);
  model.image_height = static_cast<int>(height);
  model.keypoints.resize(count);
  size_t offset = kHeaderBytes;
  for (uint32_t i = 0; i < count; ++i, offset += kKeypointBytes) {
    cv::KeyPoint& k = model.keypoints[i];
    k.pt.x = GetF32(bytes, offset);
    k.pt.y = GetF32(bytes, offset + 4);
    k.size = GetF32(bytes, offset + 8);
    k.angle = GetF32(bytes, offset + 12);
    k.response = GetF32(bytes, offset + 16);
    k.octave = static_cast<int32_t>(GetU32(bytes, offset + 20));
    k.class_id = static_cast<int32_t>(GetU32(bytes, offset + 24));
    if (!std::isfinite(k.pt.x) || !std::isfinite(k.pt.y) || !std::isfinite(k.size) ||
        !std::isfinite(k.angle) || !std::isfinite(k.response)) {
      return absl::InvalidArgumentError(absl::StrFormat(
          "SIFT model corrupt: keypoint %d at byte %d has a non-finite value", i, offset));
    }
  }
  model.descriptors.create(static_cast<int>(count), kDims, CV_32F);
  for (uint32_t i = 0; i < count; ++i) {
    float* row = model.descriptors.ptr<float>(static_cast<int>(i));
    for (uint32_t d = 0; d < kDims; ++d, offset += 4) {
      row[d] = GetF32(bytes, offset);
      if (!std::isfinite(row[d])) {
        return absl::InvalidArgumentError(absl::StrFormat(
            "SIFT model corrupt: descriptor %d at byte %d has a non-finite value", i, offset));
      }
    }
  }
  return model;
}

absl::Status SiftVerifierOptions::Validate() const {
  if (!(ratio > 0.0 && ratio <= 1.0)) {
    return absl::InvalidArgumentError("sift_verifier.ratio must be in (0, 1]");
  }
  if (!(min_match_fraction >= 0.0 && min_match_fraction <= 1.0)) {
    return absl::InvalidArgumentError("sift_verifier.min_match_fraction must be in [0, 1]");
  }
  if (min_matches < 1) return absl::InvalidArgumentError("sift_verifier.min_matches must be >= 1");
  if (!(geometric_tolerance >= 0.0 && geometric_tolerance <= 1.0)) {
    return absl::InvalidArgumentError("sift_verifier.geometric_tolerance must be in [0, 1]");
  }
  return absl::OkStatus();
}

int RequiredMatches(const SiftModel& model, const SiftVerifierOptions& options) {
  const int by_fraction = static_cast<int>(
      std::ceil(options.min_match_fraction * static_cast<double>(model.keypoints.size()) - 1e-9));
  return std::max(options.min_matches, by_fraction);
}

absl::StatusOr<SiftVerification> VerifySift(const SiftModel& model, const cv::Mat& view,
                                            const std::optional<cv::Rect>& region,
                                            const SiftVerifierOptions& options) {
  if (absl::Status s = options.Validate(); !s.ok()) return s;
  if (absl::Status s = CheckImage(view, "view"); !s.ok()) return s;
  if (model.keypoints.empty() ||
      model.descriptors.rows != static_cast<int>(model.keypoints.size())) {
    return absl::InvalidArgumentError("SIFT model is empty or inconsistent");
  }
  cv::Rect area(0, 0, view.cols, view.rows);
  if (region.has_value()) {
    area = *region & area;
    if (area.empty()) {
      return absl::InvalidArgumentError(
          absl::StrFormat("region (%d, %d, %dx%d) does not intersect the %dx%d view", region->x,
                          region->y, region->width, region->height, view.cols, view.rows));
    }
  }
  SiftVerification result;
  result.required_matches = RequiredMatches(model, options);
  result.x = result.y = std::numeric_limits<double>::quiet_NaN();
  std::vector<cv::KeyPoint> keypoints;
  cv::Mat descriptors;
  cv::SIFT::create()->detectAndCompute(Grey(view), cv::noArray(), keypoints, descriptors);
  if (keypoints.size() >= 2) {
    std::vector<std::vector<cv::DMatch>> knn;
    cv::BFMatcher(cv::NORM_L2).knnMatch(model.descriptors, descriptors, knn, 2);
    std::vector<cv::Point2f> from, to;
    for (const auto& m : knn) {
      if (m.size() < 2 || !(m[0].distance < options.ratio * m[1].distance)) continue;
      const cv::Point2f p = keypoints[m[0].trainIdx].pt;
      if (p.x < area.x || p.y < area.y || p.x >= area.x + area.width ||
          p.y >= area.y + area.height) {
        continue;
      }
      from.push_back(model.keypoints[m[0].queryIdx].pt);
      to.push_back(p);
    }
    std::vector<uchar> inlier(to.size(), 1);
    if (options.geometric_tolerance > 0.0) {
      if (to.size() >= 3) {
        const double tolerance = options.geometric_tolerance * std::hypot(view.cols, view.rows);
        const cv::Mat t =
            cv::estimateAffinePartial2D(from, to, inlier, cv::RANSAC, tolerance, 2000, 0.995, 10);
        // A transform that shrinks the model to a point is no sighting.
        const double scale = t.empty() ? 0.0 : std::hypot(t.at<double>(0, 0), t.at<double>(1, 0));
        if (t.empty() || scale < 0.05 || scale > 20.0) std::fill(inlier.begin(), inlier.end(), 0);
      } else {
        std::fill(inlier.begin(), inlier.end(), 0);
      }
    }
    std::vector<double> xs, ys;
    for (size_t i = 0; i < to.size(); ++i) {
      if (inlier[i] == 0) continue;
      xs.push_back(to[i].x);
      ys.push_back(to[i].y);
    }
    result.matches = static_cast<int>(xs.size());
    if (!xs.empty()) {
      result.x = Median(xs);
      result.y = Median(ys);
    }
  }
  result.recognised = result.matches >= result.required_matches;
  return result;
}

}  // namespace seekmap::vision
