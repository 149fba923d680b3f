#include "core/navgraph/room_partition.h"

#include "gtest/gtest.h"

namespace seekmap::navgraph {
namespace {

// Rooms A (nodes 0-2) and B (4-6), door 3 between 2 and 4.
NavGraph TwoRooms() {
  NavGraph g;
  for (int i = 0; i < 7; ++i) {
    g.AddNode(i == 3 ? NodeKind::kDoor : NodeKind::kWaypoint, i, 0, 0);
  }
  for (int i = 0; i < 6; ++i) g.ConnectNodes(NodeId(i), NodeId(i + 1));
  return g;
}

TEST(RoomPartitionTest, DoorsSplitTheGraph) {
  const NavGraph g = TwoRooms();
  const RoomPartition p = PartitionRooms(g, RoomPartition());
  ASSERT_EQ(p.rooms.size(), 2u);
  EXPECT_EQ(p.RoomOfNode(NodeId(0)), RoomId(1));
  EXPECT_EQ(p.RoomOfNode(NodeId(2)), RoomId(1));
  EXPECT_EQ(p.RoomOfNode(NodeId(4)), RoomId(2));
  EXPECT_FALSE(p.RoomOfNode(NodeId(3)).valid());
  EXPECT_EQ(p.FindRoom(RoomId(1))->doors, std::vector<NodeId>{NodeId(3)});
  EXPECT_EQ(p.FindRoom(RoomId(2))->nodes.size(), 3u);
  EXPECT_EQ(p.next_room_id, 3);
}

TEST(RoomPartitionTest, IdsAreStableWhenRoomsGrowSplitAndMerge) {
  NavGraph g = TwoRooms();
  RoomPartition p = PartitionRooms(g, RoomPartition());
  // B grows: ids unchanged.
  const NodeId n7 = g.AddNode(NodeKind::kWaypoint, 7, 0, 0);
  g.ConnectNodes(NodeId(6), n7);
  p = PartitionRooms(g, p);
  EXPECT_EQ(p.RoomOfNode(NodeId(0)), RoomId(1));
  EXPECT_EQ(p.RoomOfNode(n7), RoomId(2));
  // A new room C behind a new door from A: A keeps 1, C is new (3).
  const NodeId d8 = g.AddNode(NodeKind::kDoor, 0, 1, 0);
  const NodeId n9 = g.AddNode(NodeKind::kWaypoint, 0, 2, 0);
  const NodeId n10 = g.AddNode(NodeKind::kWaypoint, 0, 3, 0);
  g.ConnectNodes(NodeId(0), d8);
  g.ConnectNodes(d8, n9);
  g.ConnectNodes(n9, n10);
  p = PartitionRooms(g, p);
  EXPECT_EQ(p.RoomOfNode(NodeId(1)), RoomId(1));
  EXPECT_EQ(p.RoomOfNode(n9), RoomId(3));
  EXPECT_EQ(p.RoomOfNode(NodeId(5)), RoomId(2));
  // Split B at node 5 (now a door): the larger part (6, 7) keeps 2.
  g.mutable_node(NodeId(5)).kind = NodeKind::kDoor;
  p = PartitionRooms(g, p);
  EXPECT_EQ(p.RoomOfNode(NodeId(6)), RoomId(2));
  EXPECT_EQ(p.RoomOfNode(n7), RoomId(2));
  EXPECT_EQ(p.RoomOfNode(NodeId(4)), RoomId(4));
  EXPECT_EQ(p.RoomOfNode(n10), RoomId(3));
  // The robot gets from C (room 3) to A's node 2 without passing door 8:
  // door 8 is false, the rooms merge and keep the older id 1.
  g.ConnectNodes(n10, NodeId(2));
  EXPECT_EQ(DropFalseDoors(&g), 1);
  EXPECT_EQ(g.node(d8).kind, NodeKind::kFalseDoor);
  p = PartitionRooms(g, p);
  EXPECT_EQ(p.RoomOfNode(n9), RoomId(1));
  EXPECT_EQ(p.RoomOfNode(d8), RoomId(1));
  EXPECT_EQ(p.RoomOfNode(NodeId(0)), RoomId(1));
  EXPECT_EQ(p.RoomOfNode(NodeId(6)), RoomId(2));
  EXPECT_EQ(p.FindRoom(RoomId(3)), nullptr);  // retired, never reused
  EXPECT_EQ(p.next_room_id, 5);
}

TEST(RoomPartitionTest, DoorWithNodesOnOneSideOnlyIsFalse) {
  NavGraph g;
  const NodeId a = g.AddNode(NodeKind::kWaypoint, 0, 0, 0);
  const NodeId b = g.AddNode(NodeKind::kWaypoint, 1, 0, 0);
  const NodeId d = g.AddNode(NodeKind::kDoor, 2, 0, 0);
  g.ConnectNodes(a, b);
  g.ConnectNodes(b, d);
  g.ConnectNodes(a, d);
  // The pending door (the robot stands in it) is left alone.
  EXPECT_EQ(DropFalseDoors(&g, d), 0);
  EXPECT_EQ(DropFalseDoors(&g), 1);
  EXPECT_EQ(PartitionRooms(g, RoomPartition()).rooms.size(), 1u);
}

}  // namespace
}  // namespace seekmap::navgraph
