#include "core/navgraph/room_areas.h"

#include "core/navgraph/grid_doorways.h"
#include "gtest/gtest.h"

namespace seekmap::navgraph {
namespace {

// `width` x 20 cells at 0.1 m: outer walls one cell thick and a wall at
// column `wall_x` with a 0.8 m doorway (rows 6-13).
FreeSpaceGrid GridWithDoorway(int width, int wall_x) {
  FreeSpaceGrid g;
  g.width = width;
  g.height = 20;
  g.resolution_m = 0.1;
  g.free.assign(static_cast<size_t>(width) * 20, 1);
  for (int y = 0; y < 20; ++y) {
    for (int x = 0; x < width; ++x) {
      const bool border = x == 0 || y == 0 || x == width - 1 || y == 19;
      const bool wall = x == wall_x && (y < 6 || y > 13);
      if (border || wall) g.free[y * width + x] = 0;
    }
  }
  return g;
}

// 4 x 2 m, the wall at column 20.
FreeSpaceGrid TwoRoomGrid() { return GridWithDoorway(40, 20); }

TEST(RoomAreasTest, TwoRoomsSplitAtTheDoor) {
  const FreeSpaceGrid grid = TwoRoomGrid();
  NavGraph g;
  const NodeId a = g.AddNode(NodeKind::kWaypoint, 0.5, 0.5, 0);
  const NodeId a2 = g.AddNode(NodeKind::kWaypoint, 1.5, 1.0, 0);
  const NodeId d = g.AddNode(NodeKind::kDoor, 2.05, 1.0, 0);
  g.mutable_node(d).door = {2.05, 0.6, 2.05, 1.4};
  // The right room's node sits close to the door: geodesic distance with the
  // cut still gives the whole left room to the left nodes.
  const NodeId b = g.AddNode(NodeKind::kWaypoint, 2.3, 1.0, 0);
  g.ConnectNodes(a, a2);
  g.ConnectNodes(a2, d);
  g.ConnectNodes(d, b);
  const RoomPartition p = PartitionRooms(g, RoomPartition());
  ASSERT_EQ(p.rooms.size(), 2u);
  const RoomAreas areas = AssignRoomAreas(grid, g, p);
  const RoomId left = p.RoomOfNode(a), right = p.RoomOfNode(b);
  for (int y = 1; y < 19; ++y) {
    for (int x = 1; x < 39; ++x) {
      if (!grid.IsFree(x, y) || x == 20) continue;
      EXPECT_EQ(areas.labels[y * 40 + x], x < 20 ? left.value : right.value) << x << "," << y;
    }
  }
  EXPECT_EQ(areas.RoomAt(1.0, 1.0), left);
  EXPECT_EQ(areas.RoomAt(3.5, 0.3), right);
  EXPECT_FALSE(areas.RoomAt(0.05, 0.05).valid());  // wall
  EXPECT_FALSE(areas.RoomAt(-1.0, 0.5).valid());   // outside
  // Something on the wall cell (0.05, 1.0) seen from the right room across
  // the left one belongs to the left room; seen from nowhere, to none.
  EXPECT_EQ(areas.RoomSeenFrom(0.05, 1.0, 3.5, 1.0), left);
  EXPECT_EQ(areas.RoomSeenFrom(1.0, 1.0, 3.5, 1.0), left);
  EXPECT_FALSE(areas.RoomSeenFrom(0.05, 0.05, 0.05, 0.05).valid());
  EXPECT_FALSE(areas.RoomSeenFrom(-1.0, 1.0, -0.5, 1.0).valid());
  EXPECT_EQ(areas.AreaCells(left) + areas.AreaCells(right), 18 * 38 - 10);
  // One outline per room, about the room's box.
  ASSERT_EQ(areas.polygons.size(), 2u);
  for (const RoomPolygon& poly : areas.polygons) {
    EXPECT_GE(poly.vertices_m.size(), 4u);
    for (const Eigen::Vector2d& v : poly.vertices_m) {
      EXPECT_GE(v.y(), 0.1);
      EXPECT_LE(v.y(), 1.9);
      if (poly.room == left) {
        EXPECT_LE(v.x(), 2.1);
      }
      if (poly.room == right) {
        EXPECT_GE(v.x(), 2.0);
      }
    }
  }
}

TEST(RoomAreasTest, MapCueSplitsARoomTheGraphDidNot) {
  const FreeSpaceGrid grid = TwoRoomGrid();
  const std::vector<DoorCut> cuts = FindGridDoorways(grid);
  ASSERT_EQ(cuts.size(), 1u);
  EXPECT_NEAR(cuts[0].a.x(), 2.05, 0.01);
  EXPECT_NEAR(std::abs(cuts[0].b.y() - cuts[0].a.y()), 0.7, 0.01);  // cell centres
  // One room in the graph (no door seen), nodes on both sides.
  NavGraph g;
  const NodeId a = g.AddNode(NodeKind::kWaypoint, 1.0, 1.0, 0);
  const NodeId b = g.AddNode(NodeKind::kWaypoint, 3.0, 1.0, 0);
  g.ConnectNodes(a, b);
  const RoomPartition p = PartitionRooms(g, RoomPartition());
  ASSERT_EQ(p.rooms.size(), 1u);
  EXPECT_EQ(AssignRoomAreas(grid, g, p).RoomAt(3.0, 1.0), p.RoomOfNode(a));
  RoomAreaOptions options;
  options.map_door_cuts = cuts;
  const RoomAreas areas = AssignRoomAreas(grid, g, p, options);
  EXPECT_EQ(areas.RoomAt(1.0, 1.0), p.RoomOfNode(a));
  ASSERT_EQ(areas.extra_rooms.size(), 1u);
  EXPECT_EQ(areas.RoomAt(3.0, 1.0), areas.extra_rooms[0]);
  EXPECT_EQ(areas.extra_rooms[0], RoomId(p.next_room_id));
}

// 7 x 2 m at 0.1 m: a wall at column 30 (x = 3 m) with a 0.8 m doorway
// (rows 6-13), open floor right of it. Room R's nodes lie on both sides of
// the doorway (the robot drove through, no laser door), room Q's node far
// right behind a laser door at x = 4.5 m.
TEST(RoomAreasTest, APieceOpenToAnotherRoomStaysWithItsRoom) {
  const FreeSpaceGrid grid = GridWithDoorway(70, 30);
  const std::vector<DoorCut> cuts = FindGridDoorways(grid);
  ASSERT_EQ(cuts.size(), 1u);
  EXPECT_NEAR(cuts[0].a.x(), 3.05, 0.01);
  NavGraph g;
  const NodeId a = g.AddNode(NodeKind::kWaypoint, 1.5, 1.0, 0);
  const NodeId m = g.AddNode(NodeKind::kWaypoint, 3.5, 1.0, 0);
  const NodeId d = g.AddNode(NodeKind::kDoor, 4.5, 1.0, 0);
  g.mutable_node(d).door = {4.5, 0.7, 4.5, 1.3};
  const NodeId b = g.AddNode(NodeKind::kWaypoint, 6.0, 1.0, 0);
  g.ConnectNodes(a, m);
  g.ConnectNodes(m, d);
  g.ConnectNodes(d, b);
  const RoomPartition p = PartitionRooms(g, RoomPartition());
  const RoomId r = p.RoomOfNode(a), q = p.RoomOfNode(b);
  ASSERT_TRUE(r.valid());
  ASSERT_TRUE(q.valid());
  ASSERT_NE(r, q);
  ASSERT_EQ(p.RoomOfNode(m), r);

  // The laser door's cut covers only 0.6 m of the 1.8 m opening: right of
  // the doorway R's piece and Q's room are one component.
  RoomAreaOptions options;
  options.map_door_cuts = cuts;
  options.max_cut_half_length_m = 0.3;
  options.min_cue_room_m2 = 1.0;            // R's piece is about 1.5 x 1.8 m
  ASSERT_TRUE(options.closed_pieces_only);  // the default
  const RoomAreas kept = AssignRoomAreas(grid, g, p, options);
  EXPECT_TRUE(kept.extra_rooms.empty());
  EXPECT_EQ(kept.RoomAt(1.5, 1.0), r);
  EXPECT_EQ(kept.RoomAt(3.5, 1.0), r);
  EXPECT_EQ(kept.RoomAt(6.0, 1.0), q);

  // Off: the piece is a room of its own.
  options.closed_pieces_only = false;
  const RoomAreas split = AssignRoomAreas(grid, g, p, options);
  ASSERT_EQ(split.extra_rooms.size(), 1u);
  EXPECT_EQ(split.RoomAt(3.5, 1.0), split.extra_rooms[0]);
  EXPECT_EQ(split.RoomAt(1.5, 1.0), r);
  EXPECT_EQ(split.RoomAt(6.0, 1.0), q);

  // A piece the cuts do close off (the laser door's cut spans the opening)
  // is still a room of its own.
  options.closed_pieces_only = true;
  options.max_cut_half_length_m = 1.0;
  const RoomAreas closed = AssignRoomAreas(grid, g, p, options);
  ASSERT_EQ(closed.extra_rooms.size(), 1u);
  EXPECT_EQ(closed.RoomAt(3.5, 1.0), closed.extra_rooms[0]);
  EXPECT_EQ(closed.RoomAt(6.0, 1.0), q);
}

TEST(GridDoorwaysTest, DoorsInWallsStayGapsBetweenFurnitureGo) {
  const FreeSpaceGrid walls = TwoRoomGrid();
  // Two 0.2 m blocks 0.8 m apart in an open 4 x 2 m room.
  FreeSpaceGrid furniture = walls;
  for (int y = 1; y < 19; ++y) furniture.free[y * 40 + 20] = 1;
  for (int y : {4, 5, 14, 15}) {
    for (int x : {19, 20}) furniture.free[y * 40 + x] = 0;
  }
  const Eigen::Vector2d a(2.05, 0.6), b(2.05, 1.4);
  EXPECT_TRUE(WallsContinue(walls, a, b, 0.3));
  EXPECT_FALSE(WallsContinue(furniture, a, b, 0.3));
  EXPECT_TRUE(WallsContinue(furniture, a, b, 0.0));  // test disabled
  NavGraph g;
  const NodeId d = g.AddNode(NodeKind::kDoor, 2.05, 1.0, 0);
  g.mutable_node(d).door = {a.x(), a.y(), b.x(), b.y()};
  NavGraph g2 = g;
  EXPECT_EQ(RefuteDoorsByMap(walls, 0.3, 0.0, &g), 0);
  EXPECT_EQ(RefuteDoorsByMap(furniture, 0.3, 0.0, &g2), 1);
  EXPECT_EQ(g2.node(d).kind, NodeKind::kFalseDoor);
}

TEST(RoomAreasTest, DoorsOneCanWalkAroundAreRefuted) {
  const FreeSpaceGrid walls = TwoRoomGrid();
  // The same door line, but between the bottom wall and a block standing
  // free (0.3 m from the top wall): one can walk around the block.
  FreeSpaceGrid block = walls;
  for (int y = 1; y < 19; ++y) block.free[y * 40 + 20] = 1;
  for (int y = 12; y < 16; ++y) {
    for (int x = 19; x < 22; ++x) block.free[y * 40 + x] = 0;
  }
  NavGraph g;
  const NodeId d = g.AddNode(NodeKind::kDoor, 2.05, 1.0, 0);
  g.mutable_node(d).door = {2.05, 0.6, 2.05, 1.4};
  NavGraph g2 = g;
  EXPECT_EQ(RefuteDoorsNotSeparating(walls, RoomAreaOptions(), &g), 0);
  EXPECT_EQ(g.node(d).kind, NodeKind::kDoor);
  EXPECT_EQ(RefuteDoorsNotSeparating(block, RoomAreaOptions(), &g2), 1);
  EXPECT_EQ(g2.node(d).kind, NodeKind::kFalseDoor);
}

TEST(RoomAreasTest, WallCutsSplitOnlyLargePieces) {
  // TwoRoomGrid with the wall at column 20 opened completely (a broken wall
  // the robot drove through): one graph room spanning both halves.
  FreeSpaceGrid grid = TwoRoomGrid();
  for (int y = 1; y < 19; ++y) grid.free[y * 40 + 20] = 1;
  NavGraph g;
  const NodeId a = g.AddNode(NodeKind::kWaypoint, 1.0, 1.0, 0);
  const NodeId b = g.AddNode(NodeKind::kWaypoint, 3.0, 1.0, 0);
  g.ConnectNodes(a, b);
  const RoomPartition p = PartitionRooms(g, RoomPartition());
  ASSERT_EQ(p.rooms.size(), 1u);
  RoomAreaOptions o;
  o.wall_cuts.push_back({{2.05, 0.0}, {2.05, 2.0}});
  // Each half is 1.9 x 1.8 m = 3.4 m^2.
  o.min_wall_room_m2 = 3.0;
  const RoomAreas split = AssignRoomAreas(grid, g, p, o);
  ASSERT_EQ(split.extra_rooms.size(), 1u);
  const RoomId left = split.RoomAt(1.0, 1.0), right = split.RoomAt(3.0, 1.0);
  EXPECT_NE(left, right);
  // The graph's room keeps one piece; the other gets a new id.
  EXPECT_TRUE(left == p.rooms[0].id || right == p.rooms[0].id);
  EXPECT_TRUE(left == split.extra_rooms[0] || right == split.extra_rooms[0]);
  EXPECT_GE(split.extra_rooms[0].value, p.next_room_id);
  // Pieces below the size limit stay with their room.
  o.min_wall_room_m2 = 4.0;
  const RoomAreas whole = AssignRoomAreas(grid, g, p, o);
  EXPECT_TRUE(whole.extra_rooms.empty());
  EXPECT_EQ(whole.RoomAt(1.0, 1.0), whole.RoomAt(3.0, 1.0));
}

// TwoRoomGrid with the wall at column 20 gone and a block at columns 19-21,
// rows 10-13: a "door" between the block and the top wall (rows 14-18) that
// the robot passed, and 0.9 m of open floor under the block (rows 1-9).
struct BlockRoom {
  FreeSpaceGrid grid;
  NavGraph graph;
  NodeId left, door, right;
};

BlockRoom OneRoomWithABlock() {
  BlockRoom r;
  r.grid = TwoRoomGrid();
  for (int y = 1; y < 19; ++y) r.grid.free[y * 40 + 20] = 1;
  for (int y = 10; y <= 13; ++y) {
    for (int x = 19; x <= 21; ++x) r.grid.free[y * 40 + x] = 0;
  }
  r.left = r.graph.AddNode(NodeKind::kWaypoint, 1.0, 1.0, 0);
  r.door = r.graph.AddNode(NodeKind::kDoor, 2.05, 1.65, 0);
  r.graph.mutable_node(r.door).door = {2.05, 1.45, 2.05, 1.85};
  r.right = r.graph.AddNode(NodeKind::kWaypoint, 3.0, 1.0, 0);
  r.graph.ConnectNodes(r.left, r.door);
  r.graph.ConnectNodes(r.door, r.right);
  return r;
}

TEST(RoomAreasTest, RoomsTouchingInTheOpenAreOneRoom) {
  BlockRoom r = OneRoomWithABlock();
  RoomPartition p = PartitionRooms(r.graph, RoomPartition());
  ASSERT_EQ(p.rooms.size(), 2u);
  const RoomId left = p.RoomOfNode(r.left), right = p.RoomOfNode(r.right);
  RoomAreas areas = AssignRoomAreas(r.grid, r.graph, p);
  ASSERT_NE(areas.RoomAt(1.0, 0.5), areas.RoomAt(3.0, 0.5));
  const std::vector<uint8_t> cut = DoorCutMask(r.grid, r.graph, RoomAreaOptions());

  // The areas meet under the block along at most 0.9 m (9 edges): a longer
  // border is asked for, nothing changes.
  {
    NavGraph g = r.graph;
    RoomPartition q = p;
    RoomAreas a = areas;
    EXPECT_EQ(MergeRoomsTouchingInTheOpen(r.grid, cut, nullptr, 1.0, 0.1, &g, &q, &a), 0);
    EXPECT_EQ(q.rooms.size(), 2u);
    EXPECT_EQ(a.labels, areas.labels);
    EXPECT_EQ(g.node(r.door).kind, NodeKind::kDoor);
  }
  // Open floor outside every region (here: under the block) joins nothing.
  {
    std::vector<int32_t> region(r.grid.free.size());
    for (size_t i = 0; i < region.size(); ++i) region[i] = i / 40 < 10 ? -1 : 0;
    NavGraph g = r.graph;
    RoomPartition q = p;
    RoomAreas a = areas;
    EXPECT_EQ(MergeRoomsTouchingInTheOpen(r.grid, cut, &region, 0.5, 0.1, &g, &q, &a), 0);
    EXPECT_EQ(q.rooms.size(), 2u);
  }
  // So does a cut along the open border (e.g. a grid doorway there).
  {
    RoomAreaOptions o;
    o.map_door_cuts.push_back({{2.05, 0.1}, {2.05, 0.95}});
    NavGraph g = r.graph;
    RoomPartition q = p;
    RoomAreas a = AssignRoomAreas(r.grid, r.graph, p, o);
    EXPECT_EQ(MergeRoomsTouchingInTheOpen(r.grid, DoorCutMask(r.grid, r.graph, o), nullptr, 0.5,
                                          0.1, &g, &q, &a),
              0);
  }
  // 0.5 m of open border: one room, under the older id; the door between
  // them was false and is now a waypoint of that room.
  ASSERT_EQ(MergeRoomsTouchingInTheOpen(r.grid, cut, nullptr, 0.5, 0.1, &r.graph, &p, &areas), 1);
  ASSERT_EQ(p.rooms.size(), 1u);
  const RoomId merged(std::min(left.value, right.value));
  EXPECT_EQ(p.rooms[0].id, merged);
  EXPECT_EQ(p.rooms[0].nodes, (std::vector<NodeId>{r.left, r.door, r.right}));
  EXPECT_TRUE(p.rooms[0].doors.empty());
  EXPECT_EQ(r.graph.node(r.door).kind, NodeKind::kFalseDoor);
  for (NodeId n : {r.left, r.door, r.right}) EXPECT_EQ(p.RoomOfNode(n), merged);
  for (size_t i = 0; i < areas.labels.size(); ++i) {
    if (r.grid.free[i]) {
      EXPECT_EQ(areas.labels[i], merged.value) << i;
    }
  }
  ASSERT_EQ(areas.polygons.size(), 1u);
  EXPECT_EQ(areas.polygons[0].room, merged);
}

TEST(RoomAreasTest, UnreachedSpaceIsARoomOnlyWhereARobotFits) {
  // 10 x 3 m at 5 cm, all occupied but for the robot's room (with its
  // node), a closed 1 x 1 m closet and a closed strip one cell wide and 5 m
  // long (the fan a laser beam leaves through a window).
  FreeSpaceGrid grid;
  grid.width = 200;
  grid.height = 60;
  grid.resolution_m = 0.05;
  grid.free.assign(200 * 60, 0);
  auto open = [&](int x0, int y0, int x1, int y1) {
    for (int y = y0; y <= y1; ++y) {
      for (int x = x0; x <= x1; ++x) grid.free[y * 200 + x] = 1;
    }
  };
  open(2, 2, 60, 57);
  open(70, 10, 89, 29);
  open(70, 45, 169, 45);
  NavGraph g;
  g.AddNode(NodeKind::kWaypoint, 1.5, 1.5, 0);
  const RoomPartition p = PartitionRooms(g, RoomPartition());
  const RoomAreas areas = AssignRoomAreas(grid, g, p);
  ASSERT_EQ(areas.extra_rooms.size(), 1u);
  EXPECT_EQ(areas.RoomAt(4.0, 1.0), areas.extra_rooms[0]);
  EXPECT_FALSE(areas.RoomAt(6.0, 2.275).valid());
  // Without the clearance rule the strip (100 cells) is a room as well.
  RoomAreaOptions any_shape;
  any_shape.min_extra_room_clearance_m = 0.0;
  const RoomAreas all = AssignRoomAreas(grid, g, p, any_shape);
  EXPECT_EQ(all.extra_rooms.size(), 2u);
  EXPECT_TRUE(all.RoomAt(6.0, 2.275).valid());
}

TEST(GridDoorwaysTest, ADoorLiesInALongWall) {
  const FreeSpaceGrid walls = TwoRoomGrid();
  // Two 0.4 m cabinets 0.8 m apart in an open room: their ends pass the
  // 0.3 m test, but neither runs on for 0.6 m in line with the gap.
  FreeSpaceGrid cabinets = walls;
  for (int y = 1; y < 19; ++y) cabinets.free[y * 40 + 20] = 1;
  for (int y : {2, 3, 4, 5, 14, 15, 16, 17}) {
    for (int x : {19, 20}) cabinets.free[y * 40 + x] = 0;
  }
  const Eigen::Vector2d a(2.05, 0.6), b(2.05, 1.4);
  EXPECT_TRUE(WallsContinue(cabinets, a, b, 0.3));
  EXPECT_FALSE(WallsContinue(cabinets, a, b, 0.3, 0.6));
  EXPECT_TRUE(WallsContinue(walls, a, b, 0.3, 0.6));
  NavGraph g;
  const NodeId d = g.AddNode(NodeKind::kDoor, 2.05, 1.0, 0);
  g.mutable_node(d).door = {a.x(), a.y(), b.x(), b.y()};
  NavGraph g2 = g;
  EXPECT_EQ(RefuteDoorsByMap(walls, 0.3, 0.6, &g), 0);
  EXPECT_EQ(RefuteDoorsByMap(cabinets, 0.3, 0.6, &g2), 1);
}

TEST(GridDoorwaysTest, CorridorsAndWideOpeningsAreNotDoorways) {
  FreeSpaceGrid g;
  g.width = 60;
  g.height = 9;  // a 0.7 m wide, 6 m long corridor (rows 1-7)
  g.resolution_m = 0.1;
  g.free.assign(540, 1);
  for (int x = 0; x < 60; ++x) g.free[x] = g.free[8 * 60 + x] = 0;
  EXPECT_TRUE(FindGridDoorways(g).empty());
}

}  // namespace
}  // namespace seekmap::navgraph
