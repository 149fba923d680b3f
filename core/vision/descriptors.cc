#include "core/vision/descriptors.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <utility>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "opencv2/imgproc.hpp"

namespace seekmap::vision {
namespace {

using K = ChannelKind;

std::vector<std::pair<std::string, std::vector<Channel>>> NamedSets() {
  return {
      {"colorhist", {{K::kR, 0}, {K::kG, 0}}},
      {"2d", {{K::kR, 0}, {K::kG, 0}}},
      {"4d", {{K::kR, 0}, {K::kG, 0}, {K::kLapR, 2}, {K::kLapG, 2}}},
      {"5d-grad", {{K::kGrad, 1}, {K::kGrad, 2}, {K::kGrad, 4}, {K::kGradR, 2}, {K::kGradG, 2}}},
      {"5d-lap", {{K::kLap, 1}, {K::kLap, 2}, {K::kLap, 4}, {K::kLapR, 2}, {K::kLapG, 2}}},
      {"6d",
       {{K::kR, 0}, {K::kG, 0}, {K::kGradR, 2}, {K::kGradG, 2}, {K::kLapR, 2}, {K::kLapG, 2}}},
      {"10d",
       {{K::kR, 0},
        {K::kG, 0},
        {K::kGradR, 2},
        {K::kGradG, 2},
        {K::kLapR, 2},
        {K::kLapG, 2},
        {K::kGradR, 4},
        {K::kGradG, 4},
        {K::kLapR, 4},
        {K::kLapG, 4}}},
      {"5d-i", {{K::kR, 0}, {K::kG, 0}, {K::kI, 0}, {K::kGrad, 2}, {K::kLap, 2}}},
      {"9d",
       {{K::kR, 0},
        {K::kG, 0},
        {K::kI, 0},
        {K::kGrad, 2},
        {K::kLap, 2},
        {K::kGradR, 2},
        {K::kGradG, 2},
        {K::kLapR, 2},
        {K::kLapG, 2}}},
  };
}

uint8_t Clamp255(double v) { return static_cast<uint8_t>(std::clamp(std::lround(v), 0L, 255L)); }

enum class Base { kIntensity, kR, kG };

}  // namespace

std::vector<std::string> DescriptorSetNames() {
  std::vector<std::string> names;
  for (const auto& [name, channels] : NamedSets()) names.push_back(name);
  return names;
}

absl::StatusOr<DescriptorSet> ParseDescriptorSet(const std::string& name) {
  for (auto& [known, channels] : NamedSets()) {
    if (known == name) return DescriptorSet{known, channels};
  }
  return absl::InvalidArgumentError(absl::StrCat("unknown descriptor set '", name, "' (known: ",
                                                 absl::StrJoin(DescriptorSetNames(), ", "), ")"));
}

absl::StatusOr<DescriptorImage> ComputeDescriptors(const cv::Mat& bgr, const DescriptorSet& set) {
  if (bgr.empty() || bgr.type() != CV_8UC3) {
    return absl::InvalidArgumentError("ComputeDescriptors: needs a non-empty BGR 8UC3 image");
  }
  if (set.channels.empty()) {
    return absl::InvalidArgumentError(
        absl::StrCat("descriptor set '", set.name, "' has no channels"));
  }
  const int w = bgr.cols, h = bgr.rows;
  // Base planes in [0, 1].
  cv::Mat intensity(h, w, CV_32F), r(h, w, CV_32F), g(h, w, CV_32F);
  for (int y = 0; y < h; ++y) {
    const uint8_t* p = bgr.ptr<uint8_t>(y);
    float* pi = intensity.ptr<float>(y);
    float* pr = r.ptr<float>(y);
    float* pg = g.ptr<float>(y);
    for (int x = 0; x < w; ++x) {
      const int b = p[3 * x], gg = p[3 * x + 1], rr = p[3 * x + 2];
      const int sum = b + gg + rr;
      pi[x] = static_cast<float>(sum) / 765.0f;
      if (sum == 0) {
        pr[x] = pg[x] = 1.0f / 3.0f;
      } else {
        pr[x] = static_cast<float>(rr) / static_cast<float>(sum);
        pg[x] = static_cast<float>(gg) / static_cast<float>(sum);
      }
    }
  }
  DescriptorImage out;
  out.width = w;
  out.height = h;
  out.dims = static_cast<int>(set.channels.size());
  out.data.assign(static_cast<size_t>(w) * h * out.dims, 0);
  // Smoothed planes and derivatives are cached per (base, sigma).
  std::map<std::pair<int, double>, std::pair<cv::Mat, cv::Mat>> cache;  // grad, lap
  auto derivatives = [&](Base base, double sigma) -> const std::pair<cv::Mat, cv::Mat>& {
    const auto key = std::make_pair(static_cast<int>(base), sigma);
    auto it = cache.find(key);
    if (it != cache.end()) return it->second;
    const cv::Mat& src = base == Base::kIntensity ? intensity : base == Base::kR ? r : g;
    cv::Mat smooth;
    cv::GaussianBlur(src, smooth, cv::Size(0, 0), sigma, sigma, cv::BORDER_REFLECT);
    cv::Mat dx, dy, dxx, dyy, grad, lap;
    // Central differences: Sobel ksize 1 is [-1 0 1] (scale 1/2); ksize 1
    // second derivative is [1 -2 1].
    cv::Sobel(smooth, dx, CV_32F, 1, 0, 1, 0.5, 0, cv::BORDER_REFLECT);
    cv::Sobel(smooth, dy, CV_32F, 0, 1, 1, 0.5, 0, cv::BORDER_REFLECT);
    cv::Sobel(smooth, dxx, CV_32F, 2, 0, 1, 1.0, 0, cv::BORDER_REFLECT);
    cv::Sobel(smooth, dyy, CV_32F, 0, 2, 1, 1.0, 0, cv::BORDER_REFLECT);
    cv::magnitude(dx, dy, grad);
    grad *= sigma;
    lap = (dxx + dyy) * (sigma * sigma);
    return cache.emplace(key, std::make_pair(grad, lap)).first->second;
  };
  for (int c = 0; c < out.dims; ++c) {
    const Channel& ch = set.channels[c];
    const cv::Mat* plane = nullptr;
    double scale = 255.0, offset = 0.0;
    switch (ch.kind) {
      case K::kR:
        plane = &r;
        break;
      case K::kG:
        plane = &g;
        break;
      case K::kI:
        plane = &intensity;
        break;
      case K::kGrad:
        plane = &derivatives(Base::kIntensity, ch.sigma_px).first;
        scale = kGradScale;
        break;
      case K::kLap:
        plane = &derivatives(Base::kIntensity, ch.sigma_px).second;
        scale = kLapScale;
        offset = 128.0;
        break;
      case K::kGradR:
        plane = &derivatives(Base::kR, ch.sigma_px).first;
        scale = kChromaGradScale;
        break;
      case K::kGradG:
        plane = &derivatives(Base::kG, ch.sigma_px).first;
        scale = kChromaGradScale;
        break;
      case K::kLapR:
        plane = &derivatives(Base::kR, ch.sigma_px).second;
        scale = kChromaLapScale;
        offset = 128.0;
        break;
      case K::kLapG:
        plane = &derivatives(Base::kG, ch.sigma_px).second;
        scale = kChromaLapScale;
        offset = 128.0;
        break;
    }
    for (int y = 0; y < h; ++y) {
      const float* p = plane->ptr<float>(y);
      uint8_t* o = out.data.data() + static_cast<size_t>(y) * w * out.dims + c;
      for (int x = 0; x < w; ++x)
        o[static_cast<size_t>(x) * out.dims] = Clamp255(offset + scale * p[x]);
    }
  }
  return out;
}

}  // namespace seekmap::vision
