#include "core/search/search_plan.h"

#include <gtest/gtest.h>

#include <cmath>

namespace seekmap::search {
namespace {

using navgraph::NavGraph;
using navgraph::NodeId;
using navgraph::NodeKind;
using navgraph::RoomId;

// Room 1: nodes 0, 1, 2 in a row, 2 next to the door 3; room 2: nodes 4
// (next to the door) and 5.
struct TwoRooms {
  NavGraph graph;
  navgraph::RoomPartition partition;
  TwoRooms() {
    for (double x : {0.0, 2.0, 4.0}) graph.AddNode(NodeKind::kWaypoint, x, 0.0, 0.0);
    graph.AddNode(NodeKind::kDoor, 5.0, 0.0, 0.0);
    graph.AddNode(NodeKind::kWaypoint, 6.0, 0.0, 0.0);
    graph.AddNode(NodeKind::kWaypoint, 8.0, 1.0, 0.0);
    for (int i = 0; i < 5; ++i) graph.ConnectNodes(NodeId(i), NodeId(i + 1));
    partition.rooms = {{RoomId(1), {NodeId(0), NodeId(1), NodeId(2)}, {NodeId(3)}},
                       {RoomId(2), {NodeId(4), NodeId(5)}, {NodeId(3)}}};
    partition.room_of_node = {RoomId(1), RoomId(1), RoomId(1), RoomId(), RoomId(2), RoomId(2)};
  }
};

TEST(PlanStopsTest, SkipsDoorsAndTheirNeighboursNearestFirst) {
  const TwoRooms t;
  const std::vector<SearchStop> all = PlanStops(t.graph, t.partition, {}, 9.0, 1.0);
  ASSERT_EQ(all.size(), 3u);
  EXPECT_EQ(all[0].node, NodeId(5));  // nearest to the robot
  EXPECT_EQ(all[1].node, NodeId(1));
  EXPECT_EQ(all[2].node, NodeId(0));
  EXPECT_EQ(all[0].room, RoomId(2));
  const std::vector<SearchStop> one = PlanStops(t.graph, t.partition, {RoomId(1)}, 0.0, 0.0);
  ASSERT_EQ(one.size(), 2u);
  EXPECT_EQ(one[0].node, NodeId(0));
}

TEST(PlanStopsTest, ARoomOfDoorNeighboursKeepsOneStop) {
  TwoRooms t;
  t.partition.rooms[1].nodes = {NodeId(4)};  // only the node next to the door
  const std::vector<SearchStop> stops = PlanStops(t.graph, t.partition, {RoomId(2)}, 0.0, 0.0);
  ASSERT_EQ(stops.size(), 1u);
  EXPECT_EQ(stops[0].node, NodeId(4));
  EXPECT_TRUE(PlanStops(t.graph, t.partition, {RoomId(7)}, 0, 0).empty()) << "no such room";
}

TEST(SeedScheduleTest, TwoHeadingsFourPansEach) {
  const std::vector<ViewDirection> views = SeedSchedule(0.5, ScheduleOptions());
  ASSERT_EQ(views.size(), 8u);
  EXPECT_NEAR(views[0].heading_rad, 0.5, 1e-12);
  EXPECT_NEAR(views[4].heading_rad, 0.5 - M_PI, 1e-12);
  EXPECT_NEAR(views[0].pan_rad, -2.356 / 2, 1e-12);
  EXPECT_NEAR(views[3].pan_rad, 2.356 / 2, 1e-12);
  // Adjacent pans 45 degrees apart: the 47.5 degree views overlap.
  EXPECT_LT(views[1].pan_rad - views[0].pan_rad, 47.5 * M_PI / 180);
  ScheduleOptions bad;
  bad.pans = 0;
  EXPECT_FALSE(bad.Validate().ok());
}

}  // namespace
}  // namespace seekmap::search
