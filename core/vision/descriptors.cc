#include "core/vision/descriptors.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "core/vision/parallel_for.h"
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

// std::lround(v) clamped to [0, 255], without the libm call (it was a tenth
// of the descriptor time): in (0, 255), lround(v) = trunc(v) + (fraction
// >= 0.5) exactly, the fraction v - trunc(v) being exact in double.
uint8_t Clamp255(double v) {
  if (!(v > 0)) return 0;
  if (v >= 255) return 255;
  const int t = static_cast<int>(v);
  return static_cast<uint8_t>(t + (v - t >= 0.5 ? 1 : 0));
}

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

absl::StatusOr<DescriptorImage> ComputeDescriptors(const cv::Mat& bgr, const DescriptorSet& set,
                                                   int num_threads) {
  if (bgr.empty() || bgr.type() != CV_8UC3) {
    return absl::InvalidArgumentError("ComputeDescriptors: needs a non-empty BGR 8UC3 image");
  }
  if (set.channels.empty()) {
    return absl::InvalidArgumentError(
        absl::StrCat("descriptor set '", set.name, "' has no channels"));
  }
  const int w = bgr.cols, h = bgr.rows;
  // Row blocks for the per-pixel loops split over threads.
  constexpr int kBlockRows = 32;
  const int num_blocks = (h + kBlockRows - 1) / kBlockRows;
  // Base planes in [0, 1].
  cv::Mat intensity(h, w, CV_32F), r(h, w, CV_32F), g(h, w, CV_32F);
  ParallelFor(num_blocks, num_threads, [&](int block) {
    for (int y = block * kBlockRows; y < std::min(h, (block + 1) * kBlockRows); ++y) {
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
  });
  DescriptorImage out;
  out.width = w;
  out.height = h;
  out.dims = static_cast<int>(set.channels.size());
  out.data.assign(static_cast<size_t>(w) * h * out.dims, 0);
  // Smoothed planes and derivatives (grad, lap) once per (base, sigma) the
  // set uses, the (base, sigma) pairs in parallel.
  std::vector<std::pair<Base, double>> keys;
  auto key_of = [](const Channel& ch) {
    switch (ch.kind) {
      case K::kGrad:
      case K::kLap:
        return std::make_pair(Base::kIntensity, ch.sigma_px);
      case K::kGradR:
      case K::kLapR:
        return std::make_pair(Base::kR, ch.sigma_px);
      case K::kGradG:
      case K::kLapG:
        return std::make_pair(Base::kG, ch.sigma_px);
      default:
        return std::make_pair(Base::kIntensity, -1.0);  // no derivatives
    }
  };
  for (const Channel& ch : set.channels) {
    const auto key = key_of(ch);
    if (key.second >= 0 && std::find(keys.begin(), keys.end(), key) == keys.end()) {
      keys.push_back(key);
    }
  }
  std::vector<std::pair<cv::Mat, cv::Mat>> derivatives(keys.size());  // grad, lap
  ParallelFor(static_cast<int>(keys.size()), num_threads, [&](int i) {
    const auto [base, sigma] = keys[i];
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
    derivatives[i] = std::make_pair(grad, lap);
  });
  auto plane_of = [&](const Channel& ch) -> const cv::Mat& {
    const auto key = key_of(ch);
    const size_t i = std::find(keys.begin(), keys.end(), key) - keys.begin();
    return ch.kind == K::kGrad || ch.kind == K::kGradR || ch.kind == K::kGradG
               ? derivatives[i].first
               : derivatives[i].second;
  };
  struct Source {
    const cv::Mat* plane;
    double scale, offset;
  };
  std::vector<Source> sources;
  for (const Channel& ch : set.channels) {
    switch (ch.kind) {
      case K::kR:
        sources.push_back({&r, 255.0, 0.0});
        break;
      case K::kG:
        sources.push_back({&g, 255.0, 0.0});
        break;
      case K::kI:
        sources.push_back({&intensity, 255.0, 0.0});
        break;
      case K::kGrad:
        sources.push_back({&plane_of(ch), kGradScale, 0.0});
        break;
      case K::kLap:
        sources.push_back({&plane_of(ch), kLapScale, 128.0});
        break;
      case K::kGradR:
      case K::kGradG:
        sources.push_back({&plane_of(ch), kChromaGradScale, 0.0});
        break;
      case K::kLapR:
      case K::kLapG:
        sources.push_back({&plane_of(ch), kChromaLapScale, 128.0});
        break;
    }
  }
  ParallelFor(num_blocks, num_threads, [&](int block) {
    for (int c = 0; c < out.dims; ++c) {
      const Source& src = sources[c];
      for (int y = block * kBlockRows; y < std::min(h, (block + 1) * kBlockRows); ++y) {
        const float* p = src.plane->ptr<float>(y);
        uint8_t* o = out.data.data() + static_cast<size_t>(y) * w * out.dims + c;
        for (int x = 0; x < w; ++x) {
          o[static_cast<size_t>(x) * out.dims] = Clamp255(src.offset + src.scale * p[x]);
        }
      }
    }
  });
  return out;
}

}  // namespace seekmap::vision
