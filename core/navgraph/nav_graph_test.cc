#include "core/navgraph/nav_graph.h"

#include <cmath>
#include <string>
#include <vector>

#include "core/navgraph/nav_graph_builder.h"
#include "core/navgraph/scan_test_util.h"
#include "gtest/gtest.h"

namespace seekmap::navgraph {
namespace {

// Drives the builder along a straight line from (x0, y) to (x1, y) in 5 cm
// steps, without scans.
void DriveX(NavGraphBuilder* b, double x0, double x1, double y, double* t) {
  const int steps = static_cast<int>(std::abs(x1 - x0) / 0.05);
  for (int i = 0; i <= steps; ++i) {
    const double x = x0 + (x1 - x0) * i / steps;
    b->AddPose(*t, Rigid2{x, y, x1 > x0 ? 0.0 : M_PI}, nullptr);
    *t += 0.1;
  }
}

TEST(NavGraphBuilderTest, NodesAreSpacedAlongThePath) {
  NavGraphOptions options;
  NavGraphBuilder b(options);
  double t = 0;
  DriveX(&b, 0.0, 10.0, 0.0, &t);
  const NavGraph& g = b.graph();
  // A node at the start and one each time the robot is farther than 2 m
  // from all nodes (5 cm steps: at 2.05, 4.1, ...).
  ASSERT_EQ(g.nodes().size(), 5u);
  for (size_t i = 0; i < g.nodes().size(); ++i) {
    EXPECT_NEAR(g.nodes()[i].x_m, 2.05 * i, 1e-6) << i;
  }
  // A chain: consecutive nodes connected.
  EXPECT_EQ(g.edges().size(), 4u);
  for (size_t i = 0; i + 1 < g.nodes().size(); ++i) {
    EXPECT_TRUE(g.FindEdge(NodeId(i), NodeId(i + 1)).valid()) << i;
  }
}

TEST(NavGraphBuilderTest, NoNewNodeNearAnExistingOneAndEdgesOnReturn) {
  NavGraphBuilder b{NavGraphOptions()};
  double t = 0;
  DriveX(&b, 0.0, 6.0, 0.0, &t);
  const size_t nodes = b.graph().nodes().size();
  // Back along the same line, 0.3 m aside: no new node, the edges are
  // traversed again.
  DriveX(&b, 6.0, 0.0, 0.3, &t);
  EXPECT_EQ(b.graph().nodes().size(), nodes);
  for (const Edge& e : b.graph().edges()) EXPECT_GE(e.traversals, 2) << e.id.value;
  EXPECT_EQ(b.current_node(), NodeId(0));
}

TEST(NavGraphBuilderTest, PlacesByName) {
  NavGraphBuilder b{NavGraphOptions()};
  double t = 0;
  DriveX(&b, 0.0, 5.0, 0.0, &t);
  const NodeId charger = b.AddPlace("charger", Rigid2{3.9, 0.5, 0.0});
  const NodeId sofa = b.AddPlace("the sofa", Rigid2{0.2, -0.5, 0.0});
  EXPECT_EQ(b.graph().node(charger).kind, NodeKind::kPlace);
  EXPECT_EQ(b.FindPlace("charger"), charger);
  EXPECT_EQ(b.FindPlace("the sofa"), sofa);
  EXPECT_FALSE(b.FindPlace("bed").valid());
  // Connected to the nearest waypoint: the one at x = 4.1.
  ASSERT_EQ(b.graph().incident(charger).size(), 1u);
  EXPECT_NEAR(b.graph().node(b.graph().Other(b.graph().incident(charger)[0], charger)).x_m, 4.1,
              1e-6);
  // Same name again moves the place, and links it to the waypoint nearest
  // its new pose (x = 0), not the old one.
  EXPECT_EQ(b.AddPlace("charger", Rigid2{0.6, 0.5, 0.0}), charger);
  EXPECT_DOUBLE_EQ(b.graph().node(charger).x_m, 0.6);
  ASSERT_EQ(b.graph().incident(charger).size(), 1u);
  EXPECT_EQ(b.graph().Other(b.graph().incident(charger)[0], charger), NodeId(0));
  // Places belong to the room of their waypoint.
  const RoomPartition rooms = b.rooms();
  EXPECT_EQ(rooms.rooms.size(), 1u);
  EXPECT_EQ(rooms.RoomOfNode(charger), rooms.RoomOfNode(NodeId(0)));
}

NavGraph SampleGraph() {
  NavGraph g;
  const NodeId a = g.AddNode(NodeKind::kWaypoint, 0.125, -3.5, 0.1);
  const NodeId d = g.AddNode(NodeKind::kDoor, 1.0, 0.0, M_PI / 3);
  g.mutable_node(d).door = {1.0, 0.4, 1.0, -0.4};
  g.mutable_node(d).passages = 2;
  const NodeId p = g.AddNode(NodeKind::kPlace, 2.0, 1.0 / 3.0, 0.0);
  g.mutable_node(p).name = "living room sofa";
  const NodeId f = g.AddNode(NodeKind::kFalseDoor, 3.0, 0.0, 0.0);
  g.mutable_node(f).door = {3.0, 0.5, 3.0, -0.5};
  g.ConnectNodes(a, d);
  g.ConnectNodes(d, p);
  g.ConnectNodes(d, p);
  g.ConnectNodes(p, f);
  return g;
}

TEST(NavGraphTest, SerialisationRoundTripIsExact) {
  const NavGraph g = SampleGraph();
  const std::string text = g.Serialize();
  absl::StatusOr<NavGraph> back = NavGraph::Parse(text);
  ASSERT_TRUE(back.ok()) << back.status();
  EXPECT_EQ(back->Serialize(), text);
  ASSERT_EQ(back->nodes().size(), 4u);
  EXPECT_EQ(back->node(NodeId(2)).name, "living room sofa");
  EXPECT_EQ(back->node(NodeId(2)).y_m, 1.0 / 3.0);
  EXPECT_EQ(back->node(NodeId(1)).door.ay_m, 0.4);
  EXPECT_EQ(back->node(NodeId(1)).passages, 2);
  EXPECT_EQ(back->edges()[1].traversals, 2);
  EXPECT_EQ(back->node(NodeId(3)).kind, NodeKind::kFalseDoor);
}

TEST(NavGraphTest, CorruptInputNamesTheLine) {
  const std::string good = SampleGraph().Serialize();
  struct Case {
    std::string text;
    std::string expect;
  };
  const Case cases[] = {
      {"", "empty input"},
      {"seekmap_navgraph 2\nend\n", "unsupported version"},
      {"hello\n", "line 1"},
      {"seekmap_navgraph 1\nnode 0 waypoint 1 2\nend\n", "line 2"},
      {"seekmap_navgraph 1\nnode 0 sofa 1 2 3 0\nend\n", "unknown node kind"},
      {"seekmap_navgraph 1\nnode 0 waypoint 1 x 3 0\nend\n", "bad node coordinates"},
      {"seekmap_navgraph 1\nnode 1 waypoint 1 2 3 0\nend\n", "out of order"},
      {"seekmap_navgraph 1\nnode 0 waypoint 1 2 3 0\nedge 0 0 5 1\nend\n", "line 3: edge 0 refers"},
      {"seekmap_navgraph 1\nnode 0 waypoint 1 2 3 0\n", "truncated"},
      {good.substr(0, good.size() / 2), "line"},
      // A line of blanks is a blank line, not a crash.
      {"seekmap_navgraph 1\n   \nnode 0 sofa 1 2 3 0\nend\n", "line 3: unknown node kind"},
  };
  for (const Case& c : cases) {
    absl::StatusOr<NavGraph> g = NavGraph::Parse(c.text);
    ASSERT_FALSE(g.ok()) << c.text;
    EXPECT_EQ(g.status().code(), absl::StatusCode::kInvalidArgument);
    EXPECT_NE(std::string(g.status().message()).find(c.expect), std::string::npos)
        << g.status() << " for\n"
        << c.text;
  }
}

TEST(NavGraphBuilderTest, StateRoundTripKeepsRoomIds) {
  NavGraphBuilder b{NavGraphOptions()};
  double t = 0;
  DriveX(&b, 0.0, 6.0, 0.0, &t);
  b.AddPlace("charger", Rigid2{1.0, 0.2, 0.0});
  const RoomPartition rooms = b.rooms();
  const std::string state = b.SerializeState();
  absl::StatusOr<NavGraphBuilder> restored = NavGraphBuilder::Restore(NavGraphOptions(), state);
  ASSERT_TRUE(restored.ok()) << restored.status();
  EXPECT_EQ(restored->SerializeState(), state);
  EXPECT_EQ(restored->rooms().room_of_node, rooms.room_of_node);
  EXPECT_EQ(restored->FindPlace("charger"), b.FindPlace("charger"));

  absl::StatusOr<NavGraphBuilder> bad =
      NavGraphBuilder::Restore(NavGraphOptions(), "seekmap_navgraph_state 1\nroom_of x 1\ngraph\n");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(std::string(bad.status().message()).find("line 2"), std::string::npos) << bad.status();
}

// A room (y < 0) under a 0.5 m wall with two 0.9 m doors, A at x = 0 and
// B at x = 5, and a 2 m corridor above it. The tour starts 0.2 m inside A,
// leaves the room through B and drives back along the corridor past A, 0.4 m
// from the wall.
struct TwoDoorTour {
  std::vector<testing::Segment> walls;
  TwoDoorTour() {
    testing::AddBox(&walls, -6.0, 0.0, -0.45, 0.5);
    testing::AddBox(&walls, 0.45, 0.0, 4.55, 0.5);
    testing::AddBox(&walls, 5.45, 0.0, 6.0, 0.5);
    testing::AddBox(&walls, -6.5, -4.5, 6.5, -4.0);  // floor of the room
    testing::AddBox(&walls, -6.5, 2.5, 6.5, 3.0);    // corridor's far wall
    testing::AddBox(&walls, -6.5, -4.0, -6.0, 2.5);
    testing::AddBox(&walls, 6.0, -4.0, 6.5, 2.5);
  }
  // Straight legs, heading along the motion, 4 cm per scan.
  void Drive(NavGraphBuilder* b, Eigen::Vector2d from, Eigen::Vector2d to, double* t) const {
    testing::DriveStraight(from, to, [&](const Rigid2& pose) {
      const sensors::LaserScan scan = testing::Scan(walls, pose);
      b->AddPose(*t, pose, &scan);
      *t += 0.1;
    });
  }
  void Run(NavGraphBuilder* b) const {
    double t = 0;
    Drive(b, {0.0, -0.2}, {0.0, -2.0}, &t);
    Drive(b, {0.0, -2.0}, {5.0, -2.0}, &t);
    Drive(b, {5.0, -2.0}, {5.0, 0.9}, &t);  // through door B
    Drive(b, {5.0, 0.9}, {-4.0, 0.9}, &t);  // along the corridor, past A
  }
};

TEST(NavGraphBuilderTest, NodeSeenThroughADoorNotPassedIsNoMove) {
  const TwoDoorTour tour;
  NavGraphOptions options;
  options.node_spacing_m = 3.0;
  NavGraphBuilder b(options);
  tour.Run(&b);
  // Node 0 is the start, 0.2 m inside door A; the corridor passes 1.1 m from
  // it, nearer than the corridor's nodes (3 m apart here). No edge may join
  // it to a corridor node: the robot never went through A.
  const NavGraph& g = b.graph();
  ASSERT_EQ(g.nodes()[0].y_m, -0.2);
  for (EdgeId e : g.incident(NodeId(0))) {
    const Node& other = g.node(g.Other(e, NodeId(0)));
    EXPECT_LT(other.y_m, 0.0) << "edge to node " << other.id.value << " at " << other.x_m << ", "
                              << other.y_m;
  }
  // So door B is a door and the room and the corridor are two rooms.
  EXPECT_EQ(g.CountNodes(NodeKind::kDoor), 1);
  EXPECT_EQ(b.rooms().rooms.size(), 2u);

  // Without the check the robot "moves" to node 0 from the corridor: the
  // loop refutes door B and the room and the corridor become one.
  NavGraphOptions off = options;
  off.opening_check = false;
  NavGraphBuilder naive(off);
  tour.Run(&naive);
  EXPECT_EQ(naive.graph().CountNodes(NodeKind::kDoor), 0);
  EXPECT_EQ(naive.rooms().rooms.size(), 1u);
}

TEST(NavGraphOptionsTest, ValidationNamesTheField) {
  NavGraphOptions options;
  options.node_spacing_m = -1;
  EXPECT_NE(std::string(options.Validate().message()).find("navgraph.node_spacing_m"),
            std::string::npos);
  options = NavGraphOptions();
  options.door.max_door_width_m = 0.1;
  EXPECT_NE(std::string(options.Validate().message()).find("door.max_door_width_m"),
            std::string::npos);
  EXPECT_TRUE(NavGraphOptions().Validate().ok());
}

}  // namespace
}  // namespace seekmap::navgraph
