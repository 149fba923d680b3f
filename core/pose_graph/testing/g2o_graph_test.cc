#include "core/pose_graph/testing/g2o_graph.h"

#include <fstream>
#include <string>

#include "absl/status/status.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace seekmap::pose_graph::testing {
namespace {

using ::testing::HasSubstr;

// Three nodes, an odometry edge, a Huber loop closure with a full
// information matrix, comments, a blank line and CRLF line ends.
constexpr char kGoodGraph[] =
    "# seekmap pose graph: 3 nodes, 2 constraints\n"
    "VERTEX_SE2 0 0 0 0\n"
    "VERTEX_SE2 1 1.5 -0.25 3.5\r\n"
    "\n"
    "VERTEX_SE2\t2 2 1e-3 -0.5\n"
    "FIX 0\n"
    "EDGE_SE2 0 1 1.5 -0.25 0.1 100 0 0 100 0 400\n"
    "EDGE_SE2_HUBER 2 0 -2 0.5 0.2 10 1 2 20 3 30 2.5\n"
    "FIX 0\n";

TEST(G2oGraphTest, ParsesVerticesEdgesAndFixedNodes) {
  const absl::StatusOr<G2oGraph> graph = ParseG2oGraph(kGoodGraph, "good.g2o");
  ASSERT_TRUE(graph.ok()) << graph.status();
  ASSERT_EQ(graph->initial.size(), 3u);
  EXPECT_DOUBLE_EQ(graph->initial[1].x, 1.5);
  EXPECT_DOUBLE_EQ(graph->initial[1].y, -0.25);
  EXPECT_DOUBLE_EQ(graph->initial[1].theta, 3.5);  // As written, not wrapped.
  EXPECT_DOUBLE_EQ(graph->initial[2].y, 1e-3);
  ASSERT_EQ(graph->fixed.size(), 1u);  // Duplicates dropped.
  EXPECT_EQ(graph->fixed[0], NodeId{0});

  ASSERT_EQ(graph->constraints.size(), 2u);
  const Constraint& odometry = graph->constraints[0];
  EXPECT_EQ(odometry.from, NodeId{0});
  EXPECT_EQ(odometry.to, NodeId{1});
  EXPECT_DOUBLE_EQ(odometry.measurement.theta, 0.1);
  EXPECT_EQ(odometry.information, Eigen::Vector3d(100, 100, 400).asDiagonal().toDenseMatrix());
  EXPECT_EQ(odometry.loss.type, LossType::kNone);

  const Constraint& closure = graph->constraints[1];
  EXPECT_EQ(closure.from, NodeId{2});
  EXPECT_EQ(closure.to, NodeId{0});
  Eigen::Matrix3d expected;
  expected << 10, 1, 2,  //
      1, 20, 3,          //
      2, 3, 30;
  EXPECT_EQ(closure.information, expected);
  EXPECT_EQ(closure.loss.type, LossType::kHuber);
  EXPECT_DOUBLE_EQ(closure.loss.scale, 2.5);
}

TEST(G2oGraphTest, LoadsIntoOptimizer) {
  const absl::StatusOr<G2oGraph> graph = ParseG2oGraph(kGoodGraph, "good.g2o");
  ASSERT_TRUE(graph.ok()) << graph.status();
  PoseGraphOptimizer optimizer;
  LoadInto(*graph, &optimizer);
  EXPECT_EQ(optimizer.num_nodes(), 3);
  EXPECT_EQ(optimizer.num_constraints(), 2);
  EXPECT_TRUE(optimizer.IsFixed(NodeId{0}));
  EXPECT_FALSE(optimizer.IsFixed(NodeId{1}));
}

TEST(G2oGraphTest, ReadsFile) {
  const std::string path = ::testing::TempDir() + "/g2o_graph_test.g2o";
  {
    std::ofstream out(path);
    out << kGoodGraph;
  }
  const absl::StatusOr<G2oGraph> graph = ReadG2oGraph(path);
  ASSERT_TRUE(graph.ok()) << graph.status();
  EXPECT_EQ(graph->initial.size(), 3u);
  EXPECT_EQ(graph->constraints.size(), 2u);
}

TEST(G2oGraphTest, MissingFileIsNotFound) {
  const absl::StatusOr<G2oGraph> graph = ReadG2oGraph("/nonexistent/graph.g2o");
  EXPECT_EQ(graph.status().code(), absl::StatusCode::kNotFound) << graph.status();
}

struct MalformedCase {
  const char* name;
  const char* bad_line;  // Becomes line 4 of the file.
  const char* message;   // Expected in the status after "bad.g2o:4: ".
};

class G2oGraphMalformedTest : public ::testing::TestWithParam<MalformedCase> {};

TEST_P(G2oGraphMalformedTest, NamesTheLine) {
  const std::string text = std::string(
                               "VERTEX_SE2 0 0 0 0\n"
                               "VERTEX_SE2 1 1 0 0\n"
                               "EDGE_SE2 0 1 1 0 0 1 0 0 1 0 1\n") +
                           GetParam().bad_line + "\nFIX 0\n";
  const absl::StatusOr<G2oGraph> graph = ParseG2oGraph(text, "bad.g2o");
  ASSERT_FALSE(graph.ok());
  EXPECT_EQ(graph.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(std::string(graph.status().message()), HasSubstr("bad.g2o:4: "));
  EXPECT_THAT(std::string(graph.status().message()), HasSubstr(GetParam().message));
}

INSTANTIATE_TEST_SUITE_P(
    Lines, G2oGraphMalformedTest,
    ::testing::Values(
        MalformedCase{"TooFewFields", "EDGE_SE2 0 1 1 0 0 1 0 0 1 0",
                      "EDGE_SE2 needs 11 fields after the tag, got 10"},
        MalformedCase{"HuberWithoutScale", "EDGE_SE2_HUBER 0 1 1 0 0 1 0 0 1 0 1",
                      "EDGE_SE2_HUBER needs 12 fields"},
        MalformedCase{"BadNumber", "EDGE_SE2 0 1 1 0 0x 1 0 0 1 0 1", "dtheta: bad number \"0x\""},
        MalformedCase{"NonFinite", "EDGE_SE2 0 1 1 0 nan 1 0 0 1 0 1",
                      "dtheta: bad number \"nan\""},
        MalformedCase{"UnknownNode", "EDGE_SE2 0 7 1 0 0 1 0 0 1 0 1", "unknown node id 7"},
        MalformedCase{"SelfEdge", "EDGE_SE2 1 1 1 0 0 1 0 0 1 0 1", "edge from node 1 to itself"},
        MalformedCase{"Indefinite", "EDGE_SE2 0 1 1 0 0 1 2 0 1 0 1", "not positive semi-definite"},
        MalformedCase{"BadHuberScale", "EDGE_SE2_HUBER 0 1 1 0 0 1 0 0 1 0 1 0",
                      "Huber scale must be > 0"},
        MalformedCase{"VertexOutOfOrder", "VERTEX_SE2 5 0 0 0", "vertex id 5 out of order"},
        MalformedCase{"NegativeId", "FIX -1", "bad node id \"-1\""},
        MalformedCase{"FixUnknownNode", "FIX 9", "unknown node id 9"},
        MalformedCase{"UnknownRecord", "VERTEX_XY 2 0 0", "unsupported record \"VERTEX_XY\""}),
    [](const ::testing::TestParamInfo<MalformedCase>& info) { return info.param.name; });

}  // namespace
}  // namespace seekmap::pose_graph::testing
