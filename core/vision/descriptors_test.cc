#include "core/vision/descriptors.h"

#include <random>

#include "gtest/gtest.h"

namespace seekmap::vision {
namespace {

cv::Mat RandomImage(int w, int h, uint64_t seed) {
  cv::Mat m(h, w, CV_8UC3);
  std::mt19937_64 rng(seed);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < 3 * w; ++x) m.ptr<uint8_t>(y)[x] = static_cast<uint8_t>(rng() & 255);
  }
  return m;
}

TEST(DescriptorsTest, NamedSetsParseWithTheSeedsDimensions) {
  const std::vector<std::pair<std::string, size_t>> expected = {
      {"colorhist", 2}, {"2d", 2}, {"4d", 4},  {"5d-grad", 5},
      {"5d-lap", 5},    {"6d", 6}, {"10d", 10}};
  for (const auto& [name, dims] : expected) {
    absl::StatusOr<DescriptorSet> set = ParseDescriptorSet(name);
    ASSERT_TRUE(set.ok()) << name;
    EXPECT_EQ(set->channels.size(), dims) << name;
  }
  EXPECT_FALSE(ParseDescriptorSet("7d").ok());
}

TEST(DescriptorsTest, FlatGreyImageHasThirdChromaticityAndNoStructure) {
  const cv::Mat grey(30, 40, CV_8UC3, cv::Scalar(100, 100, 100));
  absl::StatusOr<DescriptorImage> d = ComputeDescriptors(grey, *ParseDescriptorSet("6d"));
  ASSERT_TRUE(d.ok());
  ASSERT_EQ(d->dims, 6);
  const uint8_t* v = d->At(20, 15);
  EXPECT_EQ(v[0], 85);  // 255 / 3
  EXPECT_EQ(v[1], 85);
  EXPECT_EQ(v[2], 0);    // grad r
  EXPECT_EQ(v[3], 0);    // grad g
  EXPECT_EQ(v[4], 128);  // lap r
  EXPECT_EQ(v[5], 128);
}

TEST(DescriptorsTest, PureRedIsFullR) {
  const cv::Mat red(10, 10, CV_8UC3, cv::Scalar(0, 0, 200));
  absl::StatusOr<DescriptorImage> d = ComputeDescriptors(red, *ParseDescriptorSet("2d"));
  ASSERT_TRUE(d.ok());
  EXPECT_EQ(d->At(5, 5)[0], 255);
  EXPECT_EQ(d->At(5, 5)[1], 0);
}

TEST(DescriptorsTest, EdgesRespondAndValuesSpanTheRangeOnRandomImages) {
  const cv::Mat img = RandomImage(64, 48, 7);
  absl::StatusOr<DescriptorImage> d = ComputeDescriptors(img, *ParseDescriptorSet("10d"));
  ASSERT_TRUE(d.ok());
  ASSERT_EQ(d->data.size(), 64u * 48u * 10u);
  // Every channel varies (uint8 storage bounds the range to [0, 255]).
  for (int c = 0; c < 10; ++c) {
    int lo = 255, hi = 0;
    for (size_t i = c; i < d->data.size(); i += 10) {
      lo = std::min<int>(lo, d->data[i]);
      hi = std::max<int>(hi, d->data[i]);
    }
    EXPECT_LT(lo, hi) << "channel " << c;
  }
  // An intensity step gives a gradient peak at the edge and none far away.
  cv::Mat step(20, 40, CV_8UC3, cv::Scalar(0, 0, 0));
  step(cv::Rect(20, 0, 20, 20)).setTo(cv::Scalar(255, 255, 255));
  d = ComputeDescriptors(step, *ParseDescriptorSet("5d-grad"));
  ASSERT_TRUE(d.ok());
  EXPECT_GT(d->At(20, 10)[1], 150);
  EXPECT_EQ(d->At(5, 10)[1], 0);
}

TEST(DescriptorsTest, ThreadCountDoesNotChangeTheResult) {
  const cv::Mat img = RandomImage(97, 71, 9);
  for (const std::string& name : DescriptorSetNames()) {
    const DescriptorSet set = *ParseDescriptorSet(name);
    const DescriptorImage one = *ComputeDescriptors(img, set, 1);
    for (const int threads : {2, 3}) {
      EXPECT_EQ(ComputeDescriptors(img, set, threads)->data, one.data) << name << " " << threads;
    }
  }
}

TEST(DescriptorsTest, RejectsBadInput) {
  EXPECT_FALSE(ComputeDescriptors(cv::Mat(), *ParseDescriptorSet("6d")).ok());
  EXPECT_FALSE(ComputeDescriptors(cv::Mat(4, 4, CV_8UC1), *ParseDescriptorSet("6d")).ok());
  EXPECT_FALSE(ComputeDescriptors(cv::Mat(4, 4, CV_8UC3), DescriptorSet{"none", {}}).ok());
}

}  // namespace
}  // namespace seekmap::vision
