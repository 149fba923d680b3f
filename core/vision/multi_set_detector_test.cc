#include "core/vision/multi_set_detector.h"

#include <random>

#include "gtest/gtest.h"

namespace seekmap::vision {
namespace {

// Coloured blocks with noise: an object the 6d and 9d sets both describe.
cv::Mat Blocks(int w, int h, uint64_t seed) {
  std::mt19937_64 rng(seed);
  cv::Mat img(h, w, CV_8UC3);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const int b = ((x / 9) * 7 + (y / 11) * 3) % 5;
      img.at<cv::Vec3b>(y, x) = cv::Vec3b(static_cast<uint8_t>(40 * b + rng() % 20),
                                          static_cast<uint8_t>(200 - 30 * b + rng() % 20),
                                          static_cast<uint8_t>(60 + 25 * b + rng() % 20));
    }
  }
  return img;
}

ObjectModel Train(const std::string& set, uint64_t seed) {
  const cv::Mat train = Blocks(160, 120, seed);
  cv::Mat mask = cv::Mat::zeros(train.size(), CV_8UC1);
  mask(cv::Rect(40, 30, 80, 60)).setTo(255);
  RfchOptions options;
  options.kmeans.num_clusters = 20;
  absl::StatusOr<ObjectModel> m =
      TrainObjectModel("m", train, mask, *ParseDescriptorSet(set), options);
  EXPECT_TRUE(m.ok()) << m.status();
  return *m;
}

TEST(MultiSetDetectorTest, CombinesEachGroupsSetVotesOverTheirSelfVotes) {
  const std::vector<ObjectModel> models = {Train("6d", 1), Train("9d", 1), Train("6d", 2)};
  const cv::Mat scene = Blocks(320, 240, 7);
  // Reference: the single models' votes from RfchDetector.
  RfchDetector single{DetectorOptions()};
  const std::vector<std::string> names = {"m0", "m1", "m2"};
  for (size_t i = 0; i < models.size(); ++i) {
    ObjectModel m = models[i];
    m.name = names[i];
    ASSERT_TRUE(single.AddObject(m).ok());
  }
  const std::vector<Detection> ref = *single.Detect(scene, names);
  for (const SetCombination combination : {SetCombination::kSum, SetCombination::kMean}) {
    MultiSetDetector detector(DetectorOptions(), combination);
    // Group 0: two sets; group 1: one model, taken as it is.
    ASSERT_TRUE(detector.AddObject("obj", {{models[0], models[1]}, {models[2]}}).ok());
    EXPECT_FALSE(detector.AddObject("obj", {{models[0]}}).ok());
    EXPECT_FALSE(detector.AddObject("bad", {{}}).ok());
    const std::vector<MultiSetDetection> d = *detector.Detect(scene, {"obj"}, 2);
    ASSERT_EQ(d.size(), 1u);
    const double n = combination == SetCombination::kMean ? 2 : 1;
    VoteMatrix group0 = ref[0].votes;
    double threshold0 = 0;
    for (size_t i = 0; i < group0.votes.size(); ++i) group0.votes[i] = 0;
    for (int k = 0; k < 2; ++k) {
      const float w = static_cast<float>(1.0 / (models[k].self_vote * n));
      for (size_t i = 0; i < group0.votes.size(); ++i) group0.votes[i] += w * ref[k].votes.votes[i];
      threshold0 += models[k].threshold / (models[k].self_vote * n);
    }
    const Hypothesis h0 = Strongest(group0), h1 = Strongest(ref[2].votes);
    const bool first = h0.score >= h1.score;
    EXPECT_EQ(d[0].group, first ? 0 : 1);
    EXPECT_EQ(d[0].votes.votes, first ? group0.votes : ref[2].votes.votes);
    EXPECT_DOUBLE_EQ(d[0].strongest.score, first ? h0.score : h1.score);
    EXPECT_DOUBLE_EQ(d[0].threshold, first ? threshold0 : models[2].threshold);
  }
  MultiSetDetector detector(DetectorOptions(), SetCombination::kSum);
  EXPECT_EQ(detector.Detect(scene, {"nope"}).status().code(), absl::StatusCode::kNotFound);
  ASSERT_TRUE(detector.AddObject("none", {}).ok());
  const std::vector<MultiSetDetection> none = *detector.Detect(scene, {"none"});
  EXPECT_EQ(none[0].group, -1);
  EXPECT_TRUE(none[0].votes.votes.empty());
}

}  // namespace
}  // namespace seekmap::vision
