#include "daemon/convert/options.h"

#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace seekmap::convert {
namespace {

using ::testing::HasSubstr;
using ::testing::StartsWith;

TEST(OptionsTest, EveryProtoFieldIsBoundToAStructMember) {
  EXPECT_THAT(UnboundOptionFields(), ::testing::IsEmpty());
}

TEST(OptionsTest, TheEnumsShareTheirValues) {
  EXPECT_EQ(static_cast<int>(pose_graph::LinearSolverType::kSparseLdlt), v1::SPARSE_LDLT);
  EXPECT_EQ(static_cast<int>(pose_graph::LinearSolverType::kDenseLdlt), v1::DENSE_LDLT);
  EXPECT_EQ(static_cast<int>(vision::Similarity::kIntersection), v1::INTERSECTION);
  EXPECT_EQ(static_cast<int>(vision::Similarity::kChiSquare), v1::CHI_SQUARE);
  EXPECT_EQ(static_cast<int>(vision::SceneWeighting::kNone), v1::SCENE_WEIGHTING_NONE);
  EXPECT_EQ(static_cast<int>(vision::SceneWeighting::kRatio), v1::SCENE_WEIGHTING_RATIO);
  EXPECT_EQ(static_cast<int>(vision::SceneWeighting::kContrast), v1::SCENE_WEIGHTING_CONTRAST);
}

TEST(OptionsTest, AnEmptyBlockGivesTheDefaultsAndTheDefaultsRoundTrip) {
  auto mapping = ToMapBuilderOptions(v1::MappingOptions());
  ASSERT_TRUE(mapping.ok()) << mapping.status();
  const mapping::MapBuilderOptions defaults;
  EXPECT_EQ(mapping->sampling_ratio, defaults.sampling_ratio);
  EXPECT_EQ(mapping->local.submaps.inserter.hit_probability, 0.6);
  const v1::MappingOptions printed = ToProto(defaults);
  EXPECT_TRUE(printed.has_sampling_ratio());
  EXPECT_TRUE(printed.local().submaps().inserter().has_hit_probability());
  auto back = ToMapBuilderOptions(printed);
  ASSERT_TRUE(back.ok());
  EXPECT_EQ(ToProto(*back).SerializeAsString(), printed.SerializeAsString());

  auto localizer = ToLocalizerOptions(v1::LocalizerOptions(), defaults);
  ASSERT_TRUE(localizer.ok());
  EXPECT_EQ(ToProto(*localizer).SerializeAsString(),
            ToProto(mapping::LocalizerOptions()).SerializeAsString());
  auto nav = ToNavGraphOptions(ToProto(navgraph::NavGraphOptions()));
  ASSERT_TRUE(nav.ok());
  EXPECT_EQ(nav->node_spacing_m, navgraph::NavGraphOptions().node_spacing_m);
  auto detector = ToObjectPipelineOptions(ToProto(runtime::ObjectPipelineOptions()));
  ASSERT_TRUE(detector.ok()) << detector.status();
  EXPECT_EQ(detector->descriptors, "6d+9d");
  EXPECT_EQ(detector->train_scales, std::vector<double>{1.0});
  EXPECT_EQ(detector->detector.scene_ratio, vision::SceneWeighting::kContrast);
}

TEST(OptionsTest, SetFieldsOverrideOnlyThemselves) {
  v1::MappingOptions p;
  p.set_sampling_ratio(0.3);
  p.mutable_local()->mutable_submaps()->set_num_range_data(45);
  p.mutable_optimizer()->set_linear_solver(v1::DENSE_LDLT);
  auto o = ToMapBuilderOptions(p);
  ASSERT_TRUE(o.ok());
  EXPECT_EQ(o->sampling_ratio, 0.3);
  EXPECT_EQ(o->local.submaps.num_range_data, 45);
  EXPECT_EQ(o->optimizer.linear_solver, pose_graph::LinearSolverType::kDenseLdlt);
  EXPECT_EQ(o->local.submaps.resolution_m, 0.05);
  EXPECT_EQ(o->huber_scale, mapping::MapBuilderOptions().huber_scale);

  v1::DetectorOptions d;
  d.add_train_scales(0.8);
  d.add_train_scales(1.2);
  auto detector = ToObjectPipelineOptions(d);
  ASSERT_TRUE(detector.ok());
  EXPECT_EQ(detector->train_scales, (std::vector<double>{0.8, 1.2}));
}

TEST(OptionsTest, TheComponentsOwnChecksNameTheFieldInsideTheBlock) {
  v1::MappingOptions p;
  p.set_sampling_ratio(2.0);
  EXPECT_THAT(std::string(ToMapBuilderOptions(p).status().message()),
              StartsWith("sampling_ratio: "));
  v1::MappingOptions q;
  q.mutable_local()->mutable_submaps()->set_resolution_m(-1.0);
  EXPECT_THAT(std::string(ToMapBuilderOptions(q).status().message()),
              StartsWith("local.submaps.resolution_m"));
  v1::NavGraphOptions n;
  n.set_node_spacing_m(-1.0);
  EXPECT_THAT(std::string(ToNavGraphOptions(n).status().message()), StartsWith("node_spacing_m"));
  v1::DetectorOptions d;
  d.mutable_rfch()->mutable_kmeans()->set_num_clusters(0);
  EXPECT_THAT(std::string(ToObjectPipelineOptions(d).status().message()),
              StartsWith("rfch.kmeans."));
  v1::DetectorOptions s;
  s.mutable_sift()->set_ratio(2.0);
  EXPECT_THAT(std::string(ToObjectPipelineOptions(s).status().message()), HasSubstr("sift.ratio"));
}

}  // namespace
}  // namespace seekmap::convert
