// Pixel descriptors of the receptive-field cooccurrence histogram (RFCH) of
// Ekvall & Kragic (seed sections 4.1.1 and 4.2): normalised colour r, g and
// Gaussian-derivative responses (gradient magnitude, Laplacian) at chosen
// scales, on intensity or on the normalised colour channels.
//
// Every channel is quantised to [0, 255] with FIXED scale factors (below),
// never by the range of the image at hand, so that a training image and a
// scene agree on what a value means.
#ifndef SEEKMAP_CORE_VISION_DESCRIPTORS_H_
#define SEEKMAP_CORE_VISION_DESCRIPTORS_H_

#include <cstdint>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "opencv2/core.hpp"

namespace seekmap::vision {

// What one channel of a descriptor vector measures.
enum class ChannelKind {
  kR,      // r = R / (R + G + B), x 255 (1/3 where R + G + B = 0)
  kG,      // g = G / (R + G + B), x 255
  kI,      // intensity I = (R + G + B) / 765, x 255 (beyond the seed: grey, white and
           // black objects are all r = g = 1/3)
  kGrad,   // sigma * |grad(G_sigma * I)|, I = (R+G+B)/765 in [0, 1]; x kGradScale
  kLap,    // sigma^2 * lap(G_sigma * I); 128 + kLapScale * value
  kGradR,  // as kGrad on r in [0, 1], x kChromaGradScale
  kGradG,  // as kGrad on g
  kLapR,   // as kLap on r, 128 + kChromaLapScale * value
  kLapG,   // as kLap on g
};

// Fixed scale factors (scale-normalised responses of a unit step edge peak
// at 0.40 for the gradient and 0.24 for the Laplacian; chroma steps are
// rarely above 0.5, hence the larger chroma factors). Results are clamped.
inline constexpr double kGradScale = 2.0 * 255.0;
inline constexpr double kLapScale = 2.0 * 255.0;
inline constexpr double kChromaGradScale = 4.0 * 255.0;
inline constexpr double kChromaLapScale = 4.0 * 255.0;

struct Channel {
  ChannelKind kind = ChannelKind::kR;
  // Gaussian smoothing, pixels; ignored for kR and kG.
  double sigma_px = 2.0;
  bool operator==(const Channel&) const = default;
};

struct DescriptorSet {
  std::string name;
  std::vector<Channel> channels;
};

// Named sets, the seed's Table 1 (datasets.md): "colorhist" and "2d" [R,G];
// "4d" [R,G,lap_rg s2]; "5d-grad" [grad s1,2,4, grad_rg s2]; "5d-lap"
// [lap s1,2,4, lap_rg s2]; "6d" [R,G,grad_rg s2,lap_rg s2]; "10d"
// [R,G,grad_rg,lap_rg s2,4]. "_rg" = one channel on r and one on g.
// Beyond the seed, with intensity I: "5d-i" [R,G,I,grad s2,lap s2]; "9d"
// [R,G,I,grad s2,lap s2,grad_rg s2,lap_rg s2].
// InvalidArgument for an unknown name (the message lists the known ones).
absl::StatusOr<DescriptorSet> ParseDescriptorSet(const std::string& name);
std::vector<std::string> DescriptorSetNames();

// One descriptor vector per pixel, interleaved: data[(y * width + x) * dims + c].
struct DescriptorImage {
  int width = 0;
  int height = 0;
  int dims = 0;
  std::vector<uint8_t> data;
  const uint8_t* At(int x, int y) const {
    return data.data() + (static_cast<size_t>(y) * width + x) * dims;
  }
};

// Descriptors of a BGR 8UC3 image. InvalidArgument for another type, an
// empty image or an empty set. The per-pixel loops and the derivative
// planes of different (base, sigma) are split over num_threads threads
// (ParallelFor); the result does not depend on the count.
absl::StatusOr<DescriptorImage> ComputeDescriptors(const cv::Mat& bgr, const DescriptorSet& set,
                                                   int num_threads = 1);

}  // namespace seekmap::vision

#endif  // SEEKMAP_CORE_VISION_DESCRIPTORS_H_
