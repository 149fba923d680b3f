#include "daemon/runtime/map_products.h"

#include <vector>

#include "core/navgraph/room_partition.h"
#include "core/navgraph/segment_rooms.h"
#include "gtest/gtest.h"

namespace seekmap::runtime {
namespace {

using navgraph::kFirstExtraRoomId;
using navgraph::NodeId;
using navgraph::NodeKind;
using navgraph::RoomId;

// 4 x 2 m at 0.1 m, percent cells: outer walls, and unless `open` a wall at
// column 20 with a 0.8 m doorway (rows 6-13); `box`: a 0.2 x 0.2 m box in the
// right room's corner.
mapping::OccupancyGrid Flat(bool open, bool box) {
  mapping::OccupancyGrid g;
  g.resolution_m = 0.1;
  g.width = 40;
  g.height = 20;
  g.cells.assign(800, 0);
  for (int y = 0; y < 20; ++y) {
    for (int x = 0; x < 40; ++x) {
      const bool border = x == 0 || y == 0 || x == 39 || y == 19;
      const bool wall = !open && x == 20 && (y < 6 || y > 13);
      const bool in_box = box && x >= 37 && y <= 2;
      if (border || wall || in_box) g.cells[y * 40 + x] = 100;
    }
  }
  return g;
}

// Both nodes in the left room: the right room is an extra room (the map
// cue cuts the doorway, no node reaches beyond it).
MapProductsInputs LeftRoomInputs() {
  MapProductsInputs in;
  const NodeId a = in.graph.AddNode(NodeKind::kWaypoint, 0.6, 1.0, 0);
  const NodeId b = in.graph.AddNode(NodeKind::kWaypoint, 1.5, 1.0, 0);
  in.graph.ConnectNodes(a, b);
  in.rooms = navgraph::PartitionRooms(in.graph, navgraph::RoomPartition());
  in.robot_node = b;
  in.robot_pose = {1.5, 1.0, 0.0};
  return in;
}

TEST(MapProductsTest, ExtraRoomIsListedFoundAndKeepsItsIdOverBuilds) {
  const GridSource with_box = [] { return Flat(/*open=*/false, /*box=*/true); };
  MapProductsInputs in = LeftRoomInputs();
  const RoomId graph_room = in.rooms.rooms.at(0).id;
  auto first = std::make_shared<const MapProducts>(BuildMapProducts(in, with_box, 1));
  ASSERT_EQ(first->areas.extra_rooms.size(), 1u);
  const RoomId extra = first->areas.extra_rooms[0];
  EXPECT_EQ(extra, RoomId(kFirstExtraRoomId));
  EXPECT_EQ(first->RoomIds(), (std::vector<RoomId>{graph_room, extra}));
  EXPECT_TRUE(first->HasRoom(extra));
  EXPECT_TRUE(first->IsExtraRoom(extra));
  EXPECT_FALSE(first->IsExtraRoom(graph_room));
  EXPECT_EQ(first->areas.RoomAt(3.5, 1.0), extra);
  EXPECT_GT(first->areas.AreaCells(extra), 300);
  EXPECT_EQ(first->robot_room, graph_room);
  // The robot walks into the extra room: its node is still in the graph
  // room, the point is in the extra room.
  EXPECT_EQ(first->RoomOf(NodeId(1), graph_room, 3.5, 1.0), extra);
  EXPECT_EQ(first->RoomOf(NodeId(1), graph_room, 1.0, 1.0), graph_room);

  // Next build: a few more free cells, the same room and id.
  MapProductsInputs next = LeftRoomInputs();
  next.previous = first;
  next.robot_pose = {3.5, 1.0, 0.0};
  const MapProducts second = BuildMapProducts(
      next, [] { return Flat(/*open=*/false, /*box=*/false); }, 2);
  ASSERT_EQ(second.areas.extra_rooms.size(), 1u);
  EXPECT_EQ(second.areas.extra_rooms[0], extra);
  EXPECT_EQ(second.areas.RoomAt(3.75, 0.15), extra);
  EXPECT_EQ(second.robot_room, extra);
  EXPECT_EQ(second.rooms.rooms.at(0).id, graph_room);

  // Without the previous products but with the map's stored counter: a new
  // id above it (never one given out before).
  MapProductsInputs restored = LeftRoomInputs();
  restored.next_extra_room_id = kFirstExtraRoomId + 5;
  const MapProducts third = BuildMapProducts(restored, with_box, 3);
  ASSERT_EQ(third.areas.extra_rooms.size(), 1u);
  EXPECT_EQ(third.areas.extra_rooms[0], RoomId(kFirstExtraRoomId + 5));
  EXPECT_EQ(third.areas.next_extra_room_id, kFirstExtraRoomId + 6);
  // No grid: of the areas only the previous extra rooms, the counter
  // carries on.
  MapProductsInputs no_grid = LeftRoomInputs();
  no_grid.previous = std::make_shared<const MapProducts>(third);
  const MapProducts fourth = BuildMapProducts(no_grid, nullptr, 4);
  EXPECT_EQ(fourth.areas.next_extra_room_id, kFirstExtraRoomId + 6);
  EXPECT_EQ(fourth.RoomIds(), (std::vector<RoomId>{graph_room, RoomId(kFirstExtraRoomId + 5)}));
  EXPECT_EQ(fourth.areas.RoomAt(1.0, 1.0), RoomId());
  EXPECT_EQ(fourth.areas.RoomAt(3.5, 1.0), RoomId(kFirstExtraRoomId + 5));
}

TEST(MapProductsTest, StoredExtraRoomsKeepTheirIdsAfterARestore) {
  const GridSource with_box = [] { return Flat(/*open=*/false, /*box=*/true); };
  MapProductsInputs in = LeftRoomInputs();
  in.next_extra_room_id = kFirstExtraRoomId + 3;
  const MapProducts saved = BuildMapProducts(in, with_box, 1);
  ASSERT_EQ(saved.areas.extra_rooms, (std::vector<RoomId>{RoomId(kFirstExtraRoomId + 3)}));
  const RoomId extra = saved.areas.extra_rooms[0];
  // What SaveMap stores: the extra room's cells and outline only.
  auto stored = std::make_shared<const navgraph::RoomAreas>(navgraph::ExtraRoomsOnly(saved.areas));
  EXPECT_EQ(stored->AreaCells(extra), saved.areas.AreaCells(extra));
  EXPECT_EQ(stored->RoomAt(1.0, 1.0), RoomId());
  ASSERT_EQ(stored->polygons.size(), 1u);
  EXPECT_EQ(stored->polygons[0].room, extra);

  // Restored (a new mapping state, no previous products), before the grid
  // is rendered: the stored room is there with its outline.
  MapProductsInputs restored = LeftRoomInputs();
  restored.stored_areas = stored;
  restored.next_extra_room_id = kFirstExtraRoomId + 4;
  const MapProducts before_grid = BuildMapProducts(restored, nullptr, 1);
  EXPECT_TRUE(before_grid.HasRoom(extra));
  EXPECT_EQ(before_grid.areas.polygons.size(), 1u);
  // With the grid (slightly different: the box is gone): the same id, not
  // a fresh one.
  const MapProducts after_grid = BuildMapProducts(
      restored, [] { return Flat(/*open=*/false, /*box=*/false); }, 2);
  EXPECT_EQ(after_grid.areas.extra_rooms, (std::vector<RoomId>{extra}));
  EXPECT_EQ(after_grid.areas.RoomAt(3.75, 0.15), extra);
  EXPECT_EQ(after_grid.areas.next_extra_room_id, kFirstExtraRoomId + 4);
  // Without the stored areas the room would get a fresh id.
  restored.stored_areas = nullptr;
  EXPECT_EQ(BuildMapProducts(restored, with_box, 3).areas.extra_rooms,
            (std::vector<RoomId>{RoomId(kFirstExtraRoomId + 4)}));
}

TEST(MapProductsTest, DoorsTheMapRefutesMergeRoomsKeepingTheOldestId) {
  // An open room; the laser "door" in its middle has no walls at its jambs.
  MapProductsInputs in;
  const NodeId a = in.graph.AddNode(NodeKind::kWaypoint, 1.0, 1.0, 0);
  const NodeId d = in.graph.AddNode(NodeKind::kDoor, 2.05, 1.0, 0);
  in.graph.mutable_node(d).door = {2.05, 0.6, 2.05, 1.4};
  const NodeId b = in.graph.AddNode(NodeKind::kWaypoint, 3.0, 1.0, 0);
  in.graph.ConnectNodes(a, d);
  in.graph.ConnectNodes(d, b);
  in.rooms = navgraph::PartitionRooms(in.graph, navgraph::RoomPartition());
  ASSERT_EQ(in.rooms.rooms.size(), 2u);
  const RoomId left = in.rooms.RoomOfNode(a), right = in.rooms.RoomOfNode(b);
  in.robot_node = b;
  in.robot_pose = {3.0, 1.0, 0.0};
  const MapProducts p = BuildMapProducts(
      in, [] { return Flat(/*open=*/true, /*box=*/false); }, 1);
  EXPECT_EQ(p.map_refuted_doors, 1);
  EXPECT_EQ(p.graph.node(d).kind, NodeKind::kFalseDoor);
  ASSERT_EQ(p.rooms.rooms.size(), 1u);
  EXPECT_EQ(p.rooms.rooms[0].id, left);
  EXPECT_EQ(p.robot_room, left);
  EXPECT_FALSE(p.HasRoom(right));
  // A node newer than the products, in the mapping thread's right room.
  EXPECT_EQ(p.RoomOf(NodeId(7), right, 3.0, 1.0), left);
}

TEST(MapProductsTest, RestoredCountersStartAboveLabelledExtraRooms) {
  EXPECT_EQ(ExtraRoomIdAboveLabels(0, {}), kFirstExtraRoomId);
  EXPECT_EQ(ExtraRoomIdAboveLabels(kFirstExtraRoomId + 2, {3, 7}), kFirstExtraRoomId + 2);
  EXPECT_EQ(ExtraRoomIdAboveLabels(kFirstExtraRoomId + 2, {3, kFirstExtraRoomId + 8}),
            kFirstExtraRoomId + 9);
  EXPECT_EQ(ExtraRoomIdAboveLabels(kFirstExtraRoomId, {uint64_t{1} << 40}), kFirstExtraRoomId);
  // A stray label near the end of the range (LabelRoom refuses those now)
  // must not exhaust the ids.
  EXPECT_EQ(ExtraRoomIdAboveLabels(kFirstExtraRoomId, {INT32_MAX - 1}), kFirstExtraRoomId);
}

TEST(MapProductsTest, RestoredCountersStartAboveLabelledGraphRooms) {
  EXPECT_EQ(GraphRoomIdAboveLabels(0, {}), 1);
  EXPECT_EQ(GraphRoomIdAboveLabels(5, {3}), 5);
  EXPECT_EQ(GraphRoomIdAboveLabels(5, {3, 9}), 10);
  // Extra-range and out-of-bounds labels leave the graph's counter alone.
  EXPECT_EQ(GraphRoomIdAboveLabels(
                5, {uint64_t{kMaxLabelledGraphRoomId}, kFirstExtraRoomId + 1, uint64_t{1} << 40}),
            5);
}

TEST(MapProductsTest, OnlyIdsARoomCanHaveAreLabelled) {
  MapProducts p;
  p.rooms.next_room_id = 4;
  p.areas.next_extra_room_id = kFirstExtraRoomId + 2;
  p.areas.extra_rooms = {RoomId(kFirstExtraRoomId + 1)};
  EXPECT_FALSE(MayLabel(p, 0, false));
  EXPECT_TRUE(MayLabel(p, 3, false));
  // A graph room not mapped yet: a label waiting for its room.
  EXPECT_TRUE(MayLabel(p, 99, false));
  // ... but not near the extra rooms' range, unless handed out.
  EXPECT_FALSE(MayLabel(p, kMaxLabelledGraphRoomId, false));
  p.rooms.next_room_id = kMaxLabelledGraphRoomId + 1;
  EXPECT_TRUE(MayLabel(p, kMaxLabelledGraphRoomId, false));
  // Extra rooms: handed out (mapped or not), never handed out, labelled.
  EXPECT_TRUE(MayLabel(p, kFirstExtraRoomId + 1, false));
  EXPECT_TRUE(MayLabel(p, kFirstExtraRoomId, false));
  EXPECT_FALSE(MayLabel(p, kFirstExtraRoomId + 2, false));
  EXPECT_FALSE(MayLabel(p, INT32_MAX - 1, false));
  EXPECT_TRUE(MayLabel(p, INT32_MAX - 1, true));
  EXPECT_FALSE(MayLabel(p, uint64_t{INT32_MAX} + 1, true));
}

}  // namespace
}  // namespace seekmap::runtime
