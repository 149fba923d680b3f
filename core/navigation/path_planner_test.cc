#include "core/navigation/path_planner.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <string>

namespace seekmap::navigation {
namespace {

using navgraph::NavGraph;
using navgraph::NodeKind;
using ::testing::HasSubstr;

// Two 4 x 4 m rooms side by side (x 0..4 and 4.1..8.1), a wall between them
// at x 4.0..4.1 with a 1 m doorway at y 1.5..2.5; 0.05 m cells, free inside,
// occupied walls, unknown outside.
mapping::OccupancyGrid TwoRooms() {
  mapping::OccupancyGrid grid;
  grid.resolution_m = 0.05;
  grid.width = 170;
  grid.height = 90;
  grid.origin = Eigen::Vector2d(-0.2, -0.2);
  grid.cells.assign(grid.width * grid.height, mapping::OccupancyGrid::kUnknown);
  for (int j = 0; j < grid.height; ++j) {
    for (int i = 0; i < grid.width; ++i) {
      const double x = grid.origin.x() + (i + 0.5) * grid.resolution_m;
      const double y = grid.origin.y() + (j + 0.5) * grid.resolution_m;
      int8_t v = mapping::OccupancyGrid::kUnknown;
      if (x > -0.1 && x < 8.2 && y > -0.1 && y < 4.1) v = 100;            // walls
      if (x > 0.0 && x < 8.1 && y > 0.0 && y < 4.0) v = 0;                // inside
      if (x > 4.0 && x < 4.1 && (y < 1.5 || y > 2.5) && v == 0) v = 100;  // the middle wall
      grid.cells[static_cast<size_t>(j) * grid.width + i] = v;
    }
  }
  return grid;
}

// Waypoints in both rooms and a door node in the doorway.
NavGraph TwoRoomGraph() {
  NavGraph g;
  const auto a = g.AddNode(NodeKind::kWaypoint, 1.0, 1.0, 0.0);
  const auto b = g.AddNode(NodeKind::kWaypoint, 3.0, 2.0, 0.0);
  const auto door = g.AddNode(NodeKind::kDoor, 4.05, 2.0, 0.0);
  const auto c = g.AddNode(NodeKind::kWaypoint, 5.5, 2.0, 0.0);
  const auto d = g.AddNode(NodeKind::kWaypoint, 7.0, 3.2, 0.0);
  g.ConnectNodes(a, b);
  g.ConnectNodes(b, door);
  g.ConnectNodes(door, c);
  g.ConnectNodes(c, d);
  return g;
}

SegmentFreeFn On(const GridClearance& free) {
  return [&free](double x0, double y0, double x1, double y1) {
    return free.SegmentFree(x0, y0, x1, y1);
  };
}

TEST(GridClearanceTest, WallsAndUnknownAreObstaclesInflatedByTheRadius) {
  const GridClearance free(TwoRooms(), 0.25);
  EXPECT_TRUE(free.Free(2.0, 2.0));
  EXPECT_FALSE(free.Free(0.1, 2.0)) << "too close to the outer wall";
  EXPECT_FALSE(free.Free(-5.0, 2.0)) << "outside the grid";
  EXPECT_FALSE(free.Free(4.05, 1.0)) << "in the middle wall";
  EXPECT_TRUE(free.Free(4.05, 2.0)) << "in the doorway (1 m, radius 0.25 m)";
  EXPECT_FALSE(GridClearance(TwoRooms(), 0.6).Free(4.05, 2.0)) << "too wide for the doorway";
  EXPECT_TRUE(free.SegmentFree(1.0, 1.0, 3.0, 3.0));
  EXPECT_FALSE(free.SegmentFree(3.0, 1.0, 5.0, 1.0)) << "through the middle wall";
  // Unknown space is not free, but a segment may start in an unknown
  // footprint (the robot's own, unseen by its laser).
  mapping::OccupancyGrid blind = TwoRooms();
  const int ci = static_cast<int>((2.0 - blind.origin.x()) / blind.resolution_m);
  const int cj = static_cast<int>((2.0 - blind.origin.y()) / blind.resolution_m);
  for (int j = cj - 3; j <= cj + 3; ++j) {
    for (int i = ci - 3; i <= ci + 3; ++i) {
      blind.cells[static_cast<size_t>(j) * blind.width + i] = mapping::OccupancyGrid::kUnknown;
    }
  }
  const GridClearance partly(blind, 0.25);
  EXPECT_FALSE(partly.Free(2.0, 2.0));
  EXPECT_TRUE(partly.SegmentFree(2.0, 2.0, 3.0, 2.0));
  EXPECT_FALSE(partly.SegmentFree(1.0, 2.0, 3.0, 2.0)) << "across the unknown patch";
  // From a tight spot 0.15 m from the outer wall: away from it, not along it
  // nearer, nor into it.
  EXPECT_TRUE(free.SegmentFree(0.15, 2.0, 1.5, 2.0));
  EXPECT_FALSE(free.SegmentFree(0.15, 2.0, 0.05, 2.0));
  EXPECT_FALSE(free.SegmentFree(1.5, 2.0, 0.15, 2.0)) << "a tight end that is not the start";
  EXPECT_FALSE(free.SegmentFree(0.15, 2.0, 0.15, 3.5)) << "along the wall";
}

TEST(PathPlannerTest, StraightWhenFreeOverTheGraphThroughTheDoorOtherwise) {
  const GridClearance free(TwoRooms(), 0.25);
  const SegmentFreeFn fn = On(free);
  const NavGraph graph = TwoRoomGraph();
  absl::StatusOr<Path> straight = PlanPath(graph, 0.8, 0.8, 3.5, 3.5, fn);
  ASSERT_TRUE(straight.ok()) << straight.status();
  EXPECT_EQ(straight->waypoints.size(), 2u);
  EXPECT_NEAR(straight->length_m, std::hypot(2.7, 2.7), 1e-9);

  absl::StatusOr<Path> across = PlanPath(graph, 0.8, 0.8, 7.5, 0.8, fn);
  ASSERT_TRUE(across.ok()) << across.status();
  // Through the doorway: some waypoint is the door node, and every leg is
  // free.
  bool door = false;
  for (const Waypoint& w : across->waypoints) door = door || (w.node.valid() && w.node.value == 2);
  EXPECT_TRUE(door);
  for (size_t k = 1; k < across->waypoints.size(); ++k) {
    const Waypoint& p = across->waypoints[k - 1];
    const Waypoint& q = across->waypoints[k];
    EXPECT_TRUE(free.SegmentFree(p.x_m, p.y_m, q.x_m, q.y_m)) << "leg " << k;
  }
  EXPECT_NEAR(across->waypoints.back().x_m, 7.5, 1e-12);
  EXPECT_GT(across->length_m, 6.7);
  EXPECT_LT(across->length_m, 9.0);

  // Without shortcuts every graph node between entry and exit is kept:
  // entering at the nearest node (0) and leaving at the nearest (4), the
  // path is the whole chain.
  PlannerOptions keep;
  keep.shortcut = false;
  keep.entry_candidates = 1;
  absl::StatusOr<Path> full = PlanPath(graph, 0.5, 3.6, 7.6, 3.6, fn, keep);
  ASSERT_TRUE(full.ok()) << full.status();
  EXPECT_EQ(full->waypoints.size(), 7u);
  PlannerOptions nearest;
  nearest.entry_candidates = 1;
  absl::StatusOr<Path> short_cut = PlanPath(graph, 0.5, 3.6, 7.6, 3.6, fn, nearest);
  ASSERT_TRUE(short_cut.ok());
  EXPECT_GT(full->waypoints.size(), short_cut->waypoints.size());
  EXPECT_GE(full->length_m, short_cut->length_m);
}

TEST(PathPlannerTest, UnreachableGoalsAndDisconnectedGraphsNameWhy) {
  const GridClearance free(TwoRooms(), 0.25);
  const SegmentFreeFn fn = On(free);
  const NavGraph graph = TwoRoomGraph();
  absl::StatusOr<Path> outside = PlanPath(graph, 0.8, 0.8, 12.0, 2.0, fn);
  EXPECT_EQ(outside.status().code(), absl::StatusCode::kNotFound);
  EXPECT_THAT(std::string(outside.status().message()), HasSubstr("goal (12.00, 2.00)"));
  absl::StatusOr<Path> stuck = PlanPath(graph, -3.0, 2.0, 7.0, 3.0, fn);
  EXPECT_THAT(std::string(stuck.status().message()), HasSubstr("start (-3.00, 2.00)"));

  NavGraph split;                                     // a node in each room, no edge between them
  split.AddNode(NodeKind::kWaypoint, 1.0, 3.0, 0.0);  // in reach of the start only
  split.AddNode(NodeKind::kWaypoint, 7.5, 2.0, 0.0);  // in reach of the goal only
  absl::StatusOr<Path> apart = PlanPath(split, 0.8, 3.5, 7.5, 3.5, fn);
  EXPECT_EQ(apart.status().code(), absl::StatusCode::kNotFound);
  EXPECT_THAT(std::string(apart.status().message()), HasSubstr("does not connect node 0"));
}

}  // namespace
}  // namespace seekmap::navigation
