#include "core/navgraph/segment_rooms.h"

#include <vector>

#include "gtest/gtest.h"

namespace seekmap::navgraph {
namespace {

// 4 x 2 m at 0.1 m (as in room_areas_test.cc): outer walls one cell thick, a
// wall at column 20 with a 0.8 m doorway (rows 6-13), and a 0.2 x 0.2 m box
// in the right room's corner (columns 37-38, rows 1-2) unless `box` is false.
// `left_cells` more occupied columns on the left widen the grid without
// moving anything in the map frame (the origin moves left).
FreeSpaceGrid TwoRoomGrid(bool box = true, int left_cells = 0) {
  FreeSpaceGrid g;
  g.width = 40 + left_cells;
  g.height = 20;
  g.resolution_m = 0.1;
  g.origin_x_m = -0.1 * left_cells;
  g.free.assign(static_cast<size_t>(g.width) * g.height, 0);
  for (int y = 0; y < 20; ++y) {
    for (int x = 0; x < 40; ++x) {
      const bool border = x == 0 || y == 0 || x == 39 || y == 19;
      const bool wall = x == 20 && (y < 6 || y > 13);
      const bool in_box = box && x >= 37 && y <= 2;
      g.free[y * g.width + x + left_cells] = (border || wall || in_box) ? 0 : 1;
    }
  }
  return g;
}

// One room in the graph (no door seen), both nodes in the left room: the
// right room is reached only through the doorway the map cue cuts.
NavGraph LeftRoomGraph() {
  NavGraph g;
  const NodeId a = g.AddNode(NodeKind::kWaypoint, 0.6, 1.0, 0);
  const NodeId b = g.AddNode(NodeKind::kWaypoint, 1.5, 1.0, 0);
  g.ConnectNodes(a, b);
  return g;
}

TEST(SegmentRoomsTest, DoesWhatTheStepsDoInOrder) {
  const FreeSpaceGrid grid = TwoRoomGrid();
  const NavGraph graph = LeftRoomGraph();
  const RoomSegmentation s = SegmentRooms(grid, graph, RoomPartition(), RoomSegmentationOptions());
  EXPECT_EQ(s.map_doorways, 1);
  ASSERT_EQ(s.map_door_cuts.size(), 1u);
  ASSERT_EQ(s.partition.rooms.size(), 1u);
  ASSERT_EQ(s.areas.extra_rooms.size(), 1u);
  // Without previous areas the extra room's id follows the graph rooms'.
  EXPECT_EQ(s.areas.extra_rooms[0], RoomId(s.partition.next_room_id));
  EXPECT_EQ(s.areas.RoomAt(3.5, 1.0), s.areas.extra_rooms[0]);
  EXPECT_EQ(s.areas.RoomAt(1.0, 1.0), s.partition.rooms[0].id);
  // The same as the steps by hand.
  RoomAreaOptions options;
  options.map_door_cuts = FindGridDoorways(grid);
  const RoomPartition p = PartitionRooms(graph, RoomPartition());
  EXPECT_EQ(AssignRoomAreas(grid, graph, p, options).labels, s.areas.labels);
  // Seed only: one room over both halves.
  RoomSegmentationOptions seed_only;
  seed_only.map_cues = false;
  const RoomSegmentation plain = SegmentRooms(grid, graph, RoomPartition(), seed_only);
  EXPECT_TRUE(plain.areas.extra_rooms.empty());
  EXPECT_EQ(plain.map_doorways, 0);
  EXPECT_EQ(plain.areas.RoomAt(3.5, 1.0), plain.partition.rooms[0].id);
}

TEST(SegmentRoomsTest, ExtraRoomKeepsItsIdWhenTheGridChanges) {
  const NavGraph graph = LeftRoomGraph();
  const RoomSegmentationOptions options;
  const RoomAreas none;
  const RoomSegmentation first =
      SegmentRooms(TwoRoomGrid(), graph, RoomPartition(), options, &none);
  ASSERT_EQ(first.areas.extra_rooms.size(), 1u);
  const RoomId extra = first.areas.extra_rooms[0];
  EXPECT_EQ(extra, RoomId(kFirstExtraRoomId));
  EXPECT_EQ(first.areas.next_extra_room_id, kFirstExtraRoomId + 1);
  EXPECT_EQ(first.areas.RoomAt(3.5, 1.0), extra);
  for (const RoomPolygon& poly : first.areas.polygons) {
    EXPECT_TRUE(poly.room == extra || poly.room == first.partition.rooms[0].id);
  }
  // The box is gone (a few more free cells) and the grid grew to the left.
  const RoomSegmentation second = SegmentRooms(TwoRoomGrid(/*box=*/false, /*left_cells=*/3), graph,
                                               first.partition, options, &first.areas);
  ASSERT_EQ(second.areas.extra_rooms.size(), 1u);
  EXPECT_EQ(second.areas.extra_rooms[0], extra);
  EXPECT_EQ(second.areas.RoomAt(3.75, 0.15), extra);  // where the box was
  EXPECT_EQ(second.areas.next_extra_room_id, kFirstExtraRoomId + 1);
  // Graph room ids are the partition's, unaffected.
  ASSERT_EQ(second.partition.rooms.size(), 1u);
  EXPECT_EQ(second.partition.rooms[0].id, first.partition.rooms[0].id);
  EXPECT_EQ(second.areas.RoomAt(1.0, 1.0), first.partition.rooms[0].id);
}

TEST(SegmentRoomsTest, IdsOfVanishedExtraRoomsAreNeverReused) {
  const NavGraph graph = LeftRoomGraph();
  const RoomSegmentationOptions options;
  const RoomAreas none;
  const RoomSegmentation first =
      SegmentRooms(TwoRoomGrid(), graph, RoomPartition(), options, &none);
  ASSERT_EQ(first.areas.extra_rooms.size(), 1u);
  // The doorway closes: the right room is free space no node reaches, still
  // an extra room, the same one.
  FreeSpaceGrid closed = TwoRoomGrid();
  for (int y = 6; y <= 13; ++y) closed.free[y * closed.width + 20] = 0;
  const RoomSegmentation second =
      SegmentRooms(closed, graph, first.partition, options, &first.areas);
  ASSERT_EQ(second.areas.extra_rooms.size(), 1u);
  EXPECT_EQ(second.areas.extra_rooms[0], first.areas.extra_rooms[0]);
  // The right room is filled in: its room goes ...
  FreeSpaceGrid filled = closed;
  for (int y = 0; y < 20; ++y) {
    for (int x = 20; x < 40; ++x) filled.free[y * filled.width + x] = 0;
  }
  const RoomSegmentation third =
      SegmentRooms(filled, graph, second.partition, options, &second.areas);
  EXPECT_TRUE(third.areas.extra_rooms.empty());
  EXPECT_EQ(third.areas.next_extra_room_id, kFirstExtraRoomId + 1);
  // ... and when it comes back it is a new room with a new id.
  const RoomSegmentation fourth =
      SegmentRooms(TwoRoomGrid(), graph, third.partition, options, &third.areas);
  ASSERT_EQ(fourth.areas.extra_rooms.size(), 1u);
  EXPECT_EQ(fourth.areas.extra_rooms[0], RoomId(kFirstExtraRoomId + 1));
  EXPECT_EQ(fourth.areas.next_extra_room_id, kFirstExtraRoomId + 2);
  EXPECT_EQ(fourth.partition.rooms[0].id, first.partition.rooms[0].id);
}

// A one-row RoomAreas with the given labels and extra rooms.
RoomAreas Row(const std::vector<int32_t>& labels, const std::vector<int32_t>& extra,
              int32_t next_extra = kFirstExtraRoomId) {
  RoomAreas a;
  a.width = static_cast<int>(labels.size());
  a.height = 1;
  a.resolution_m = 1.0;
  a.labels = labels;
  for (int32_t e : extra) a.extra_rooms.push_back(RoomId(e));
  a.next_extra_room_id = next_extra;
  return a;
}

TEST(KeepExtraRoomIdsTest, MoreThanHalfAndLargestOverlapFirst) {
  constexpr int32_t E = kFirstExtraRoomId;
  const RoomAreas previous = Row({E, E, E, E, E, E, E, E, 1, 1}, {E}, E + 1);
  // A: 6 of 6 cells in E: keeps E; B: 2 of 4 in E (only half): fresh.
  RoomAreas split = Row({7, 7, 7, 7, 7, 7, 8, 8, 8, 8}, {7, 8});
  KeepExtraRoomIds(previous, &split);
  EXPECT_EQ(split.extra_rooms, (std::vector<RoomId>{RoomId(E), RoomId(E + 1)}));
  EXPECT_EQ(split.labels, (std::vector<int32_t>{E, E, E, E, E, E, E + 1, E + 1, E + 1, E + 1}));
  EXPECT_EQ(split.next_extra_room_id, E + 2);
  // Both wholly inside E: the larger (5 cells) wins, the other is fresh.
  RoomAreas two = Row({7, 7, 7, 8, 8, 8, 8, 8, 1, 1}, {7, 8});
  KeepExtraRoomIds(previous, &two);
  EXPECT_EQ(two.extra_rooms, (std::vector<RoomId>{RoomId(E + 1), RoomId(E)}));
  // Overlap with a graph room (1) does not count.
  RoomAreas on_graph_room = Row({0, 0, 0, 0, 0, 0, 0, 0, 7, 7}, {7});
  KeepExtraRoomIds(previous, &on_graph_room);
  EXPECT_EQ(on_graph_room.extra_rooms, (std::vector<RoomId>{RoomId(E + 1)}));
  // Graph room labels are left alone.
  EXPECT_EQ(two.labels[8], 1);
}

}  // namespace
}  // namespace seekmap::navgraph
