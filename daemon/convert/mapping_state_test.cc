#include "daemon/convert/mapping_state.h"

#include <cmath>
#include <functional>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "core/slam/testing/synthetic_room.h"
#include "gtest/gtest.h"
#include "seekmap/v1/mapping_state.pb.h"

namespace seekmap::convert {
namespace {

using runtime::MappingState;

absl::StatusOr<MappingState> Parse(uint32_t version, const std::string& blob) {
  return ParseMappingState(version, blob, navgraph::NavGraphOptions());
}

// The synthetic room mapped from exact poses on an ellipse.
std::shared_ptr<const mapping::FrozenMap> RoomMap() {
  auto map = std::make_shared<mapping::FrozenMap>();
  const auto segments = slam::testing::RoomSegments();
  for (int k = 0; k < 40; ++k) {
    const double a = 2.0 * M_PI * k / 40.0;
    mapping::FrozenMapNode& node = map->nodes.emplace_back();
    node.timestamp_s = 0.5 * k;
    node.pose = Rigid2{2.2 * std::cos(a), 1.2 * std::sin(a), a + M_PI / 2};
    node.range_data = slam::ToRangeData(slam::testing::SimulateScan(node.pose, segments),
                                        slam::RangeDataOptions{});
  }
  slam::LineSegment line;
  line.start = {-4.0, -2.5};
  line.end = {4.0, -2.5};
  map->lines.push_back(line);
  return map;
}

TEST(MappingStateTest, SerialisationRoundTripsAndRejectsUnknownVersions) {
  MappingState s;
  s.laser_scans = 7;
  s.odometry_readings = 9;
  s.pose = {1, 2, 3};
  s.trajectory.push_back({1, 1, 0});
  s.trajectory.push_back({2, 2, 0.5});
  s.next_extra_room_id = navgraph::kFirstExtraRoomId + 3;
  const std::string blob = SerializeMappingState(s);
  auto back = Parse(kMappingFormatVersion, blob);
  ASSERT_TRUE(back.ok());
  EXPECT_EQ(back->laser_scans, 7u);
  EXPECT_EQ(back->next_extra_room_id, navgraph::kFirstExtraRoomId + 3);
  // Blobs without the counter (older daemons) start the extra rooms' range.
  s.next_extra_room_id = 0;
  auto old = Parse(kMappingFormatVersion, SerializeMappingState(s));
  ASSERT_TRUE(old.ok());
  EXPECT_EQ(old->next_extra_room_id, navgraph::kFirstExtraRoomId);
  ASSERT_EQ(back->trajectory.size(), 2u);
  EXPECT_DOUBLE_EQ(back->trajectory[1].theta, 0.5);
  EXPECT_TRUE(Parse(0, "").ok());
  EXPECT_EQ(Parse(99, blob).status().code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_EQ(Parse(kMappingFormatVersion, "\xff\xff garbage").status().code(),
            absl::StatusCode::kFailedPrecondition);
}

TEST(MappingStateTest, ExtraRoomAreasRoundTripAndCorruptOnesAreRefused) {
  auto areas = std::make_shared<navgraph::RoomAreas>();
  areas->width = 4;
  areas->height = 3;
  areas->resolution_m = 0.05;
  areas->origin_x_m = -1.25;
  areas->origin_y_m = 2.5;
  const int32_t a = navgraph::kFirstExtraRoomId, b = navgraph::kFirstExtraRoomId + 2;
  areas->labels = {0, a, a, 0, b, b, a, a, 0, 0, 0, b};
  areas->extra_rooms = {navgraph::RoomId(a), navgraph::RoomId(b)};
  navgraph::RoomPolygon& pa = areas->polygons.emplace_back();
  pa.room = navgraph::RoomId(a);
  pa.vertices_m = {{-1.2, 2.5}, {-1.05, 2.5}, {-1.05, 2.6}};
  navgraph::RoomPolygon& pb = areas->polygons.emplace_back();
  pb.room = navgraph::RoomId(b);
  pb.vertices_m = {{-1.25, 2.55}, {-1.15, 2.6}};
  MappingState s;
  s.next_extra_room_id = b + 1;
  s.extra_room_areas = areas;
  auto back = Parse(kMappingFormatVersion, SerializeMappingState(s));
  ASSERT_TRUE(back.ok()) << back.status();
  ASSERT_NE(back->extra_room_areas, nullptr);
  const navgraph::RoomAreas& r = *back->extra_room_areas;
  EXPECT_EQ(r.width, 4);
  EXPECT_EQ(r.height, 3);
  EXPECT_DOUBLE_EQ(r.origin_x_m, -1.25);
  EXPECT_EQ(r.labels, areas->labels);
  EXPECT_EQ(r.extra_rooms, areas->extra_rooms);
  EXPECT_EQ(r.next_extra_room_id, b + 1);
  ASSERT_EQ(r.polygons.size(), 2u);
  EXPECT_EQ(r.polygons[1].room, navgraph::RoomId(b));
  ASSERT_EQ(r.polygons[0].vertices_m.size(), 3u);
  EXPECT_NEAR(r.polygons[0].vertices_m[2].y(), 2.6, 1e-9);
  EXPECT_EQ(r.RoomAt(-1.25 + 0.07, 2.5 + 0.01), navgraph::RoomId(a));
  // A Mapper restored from it serves the stored rooms before any grid.
  {
    runtime::SensorQueue q(4);
    runtime::Mapper m(runtime::MapperOptions(), &q, {*std::move(back), nullptr});
    EXPECT_TRUE(m.products()->HasRoom(navgraph::RoomId(b)));
    EXPECT_EQ(m.products()->areas.polygons.size(), 2u);
  }
  // Maps saved without areas restore none.
  s.extra_room_areas = nullptr;
  auto none = Parse(kMappingFormatVersion, SerializeMappingState(s));
  ASSERT_TRUE(none.ok());
  EXPECT_EQ(none->extra_room_areas, nullptr);

  // Corrupt areas refuse the whole map, with the reason.
  s.extra_room_areas = areas;
  v1::MappingState good;
  ASSERT_TRUE(good.ParseFromString(SerializeMappingState(s)));
  const std::vector<std::pair<std::string, std::function<void(v1::StoredRoomAreas*)>>> breaks = {
      {"runs short", [](v1::StoredRoomAreas* p) { p->mutable_label_runs()->RemoveLast(); }},
      {"run too long", [](v1::StoredRoomAreas* p) { p->set_label_runs(1, 50); }},
      {"zero run", [](v1::StoredRoomAreas* p) { p->set_label_runs(1, 0); }},
      {"unknown label", [](v1::StoredRoomAreas* p) { p->set_label_runs(2, 5); }},
      {"graph room id", [](v1::StoredRoomAreas* p) { p->set_room_ids(0, 3); }},
      {"id above counter", [b](v1::StoredRoomAreas* p) { p->set_room_ids(1, b + 1); }},
      {"zero width", [](v1::StoredRoomAreas* p) { p->set_width(0); }},
      {"huge grid",
       [](v1::StoredRoomAreas* p) {
         p->set_width(1 << 30);
         p->set_height(1 << 30);
       }},
      {"grid far larger than its runs (refused before allocating it)",
       [](v1::StoredRoomAreas* p) {
         p->set_width(1 << 16);
         p->set_height(1 << 15);
       }},
      {"bad resolution", [](v1::StoredRoomAreas* p) { p->set_resolution_m(-0.05); }},
      {"polygon index", [](v1::StoredRoomAreas* p) { p->set_polygon_begin(2, 9); }},
      {"polygon past the vertices", [](v1::StoredRoomAreas* p) { p->set_polygon_begin(1, 1000); }},
      {"polygon room", [](v1::StoredRoomAreas* p) { p->set_polygon_rooms(0, 77); }},
  };
  for (const auto& [what, corrupt] : breaks) {
    v1::MappingState bad = good;
    corrupt(bad.mutable_extra_room_areas());
    auto refused = Parse(kMappingFormatVersion, bad.SerializeAsString());
    EXPECT_EQ(refused.status().code(), absl::StatusCode::kFailedPrecondition) << what;
    EXPECT_NE(refused.status().message().find("room areas are corrupt"), std::string::npos)
        << what << ": " << refused.status();
  }
}

TEST(MappingStateTest, SlamMapRoundTripsToTheMillimetre) {
  MappingState s;
  s.slam_map = RoomMap();
  auto back = Parse(kMappingFormatVersion, SerializeMappingState(s));
  ASSERT_TRUE(back.ok()) << back.status();
  ASSERT_NE(back->slam_map, nullptr);
  ASSERT_EQ(back->slam_map->nodes.size(), s.slam_map->nodes.size());
  for (size_t n = 0; n < s.slam_map->nodes.size(); ++n) {
    const auto& a = s.slam_map->nodes[n];
    const auto& b = back->slam_map->nodes[n];
    EXPECT_DOUBLE_EQ(a.timestamp_s, b.timestamp_s);
    EXPECT_DOUBLE_EQ(a.pose.theta, b.pose.theta);
    ASSERT_EQ(a.range_data.returns.size(), b.range_data.returns.size());
    ASSERT_EQ(a.range_data.misses.size(), b.range_data.misses.size());
    for (size_t i = 0; i < a.range_data.returns.size(); ++i) {
      EXPECT_LE((a.range_data.returns[i] - b.range_data.returns[i]).cwiseAbs().maxCoeff(),
                5.01e-4f);
    }
  }
  ASSERT_EQ(back->slam_map->lines.size(), 1u);
  EXPECT_NEAR(back->slam_map->lines[0].end.x(), 4.0, 1e-9);
}

TEST(MappingStateTest, OlderFormatsLoadWithoutASlamMapAndCorruptMapsAreRefused) {
  v1::MappingState v2;
  v2.set_format_version(2);
  v2.set_laser_scans(3);
  auto old = Parse(2, v2.SerializeAsString());
  ASSERT_TRUE(old.ok()) << old.status();
  EXPECT_EQ(old->laser_scans, 3u);
  EXPECT_EQ(old->slam_map, nullptr);

  v1::MappingState bad;
  bad.set_format_version(kMappingFormatVersion);
  v1::StoredSlamNode* node = bad.mutable_slam_map()->add_nodes();
  node->add_returns_mm(1);  // half a point
  auto refused = Parse(kMappingFormatVersion, bad.SerializeAsString());
  EXPECT_EQ(refused.status().code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_NE(refused.status().message().find("SLAM map node 0"), std::string::npos)
      << refused.status();
}

}  // namespace
}  // namespace seekmap::convert
