#include "core/slam/submap.h"

#include "gtest/gtest.h"

namespace seekmap::slam {
namespace {

RangeData DataAt(float x) {
  RangeData data;
  data.origin = Eigen::Vector2f(x, 0.f);
  data.returns = {{x + 1.f, 0.f}, {x, 1.f}};
  return data;
}

TEST(SubmapsTest, TwoOverlappingActiveSubmapsLifecycle) {
  SubmapOptions options;
  options.num_range_data = 2;
  Submaps submaps(options);
  EXPECT_FALSE(submaps.matching_submap().has_value());

  SubmapInsertion r = submaps.InsertRangeData(DataAt(0.f));  // 0: 1
  ASSERT_EQ(r.insertion_submaps.size(), 1u);
  EXPECT_EQ(r.insertion_submaps[0], SubmapId{0});
  EXPECT_FALSE(r.finished_submap.has_value());

  r = submaps.InsertRangeData(DataAt(1.f));  // 0: 2
  EXPECT_EQ(r.insertion_submaps.size(), 1u);

  r = submaps.InsertRangeData(DataAt(2.f));  // 0: 3, 1: 1
  ASSERT_EQ(r.insertion_submaps.size(), 2u);
  EXPECT_EQ(r.insertion_submaps[1], SubmapId{1});
  EXPECT_NEAR(submaps.submap(SubmapId{1}).local_pose().x, 2.0, 1e-9);

  r = submaps.InsertRangeData(DataAt(3.f));  // 0: 4 -> finished, 1: 2
  ASSERT_TRUE(r.finished_submap.has_value());
  EXPECT_EQ(*r.finished_submap, SubmapId{0});
  EXPECT_TRUE(submaps.submap(SubmapId{0}).finished());
  EXPECT_EQ(submaps.submap(SubmapId{0}).num_range_data(), 4);

  r = submaps.InsertRangeData(DataAt(4.f));  // 1: 3, 2: 1
  ASSERT_EQ(r.insertion_submaps.size(), 2u);
  EXPECT_EQ(r.insertion_submaps[0], SubmapId{1});
  EXPECT_EQ(r.insertion_submaps[1], SubmapId{2});
  EXPECT_EQ(*submaps.matching_submap(), SubmapId{1});
  EXPECT_EQ(submaps.num_submaps(), 3);
  // Finished submaps stay addressable and unchanged.
  EXPECT_EQ(submaps.submap(SubmapId{0}).num_range_data(), 4);
  EXPECT_GT(submaps.submap(SubmapId{0}).grid().NumKnownCells(), 0);
}

TEST(SubmapsTest, Validation) {
  SubmapOptions options;
  std::string error;
  EXPECT_TRUE(options.IsValid(&error));
  options.inserter.hit_probability = 0.4;
  EXPECT_FALSE(options.IsValid(&error));
  EXPECT_NE(error.find("inserter.hit_probability"), std::string::npos);
}

}  // namespace
}  // namespace seekmap::slam
