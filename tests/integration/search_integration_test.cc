// SearchService against the real seekmapd over gRPC and REST, with the real
// SQLite store and the built-in simulator's camera showing the KO8
// photographs: the cup is taught from two pictures of the simulated camera,
// a search of the kitchen runs to its end while WatchSearch streams its
// progress, and WhereIs / ListRoomObjects answer from the store exactly what
// the search found. Bad requests are refused with clear errors. Needs the
// KO8 photographs (skips loudly without).
#include <httplib.h>
#include <sys/wait.h>

#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "drivers/sim/simulator.h"
#include "gmock/gmock.h"
#include "grpcpp/grpcpp.h"
#include "gtest/gtest.h"
#include "opencv2/imgcodecs.hpp"
#include "seekmap/v1/object_service.grpc.pb.h"
#include "seekmap/v1/room_service.grpc.pb.h"
#include "seekmap/v1/search_service.grpc.pb.h"
#include "tests/testing/daemon_process.h"

namespace seekmap {
namespace {

using testing::DaemonProcess;
using ::testing::HasSubstr;

std::string ObjectsDir() {
  const char* env = std::getenv("SEEKMAP_DATA");
  return std::string(env != nullptr && env[0] != '\0' ? env : SEEKMAP_DATA_DEFAULT) + "/objects";
}

std::string Png(const cv::Mat& m) {
  std::vector<uint8_t> out;
  cv::imencode(".png", m, out);
  return std::string(out.begin(), out.end());
}

std::unique_ptr<grpc::ClientContext> Ctx(int seconds = 30) {
  auto ctx = std::make_unique<grpc::ClientContext>();
  ctx->set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(seconds));
  return ctx;
}

TEST(SearchIntegrationTest, SearchTheKitchenWatchItAndAskWhereTheCupIs) {
  const std::string objects = ObjectsDir();
  if (!std::filesystem::exists(objects + "/ko8_views")) {
    GTEST_SKIP() << "\n\n*** SKIPPED: KO8 photographs not found under " << objects
                 << " (set SEEKMAP_DATA) ***\n";
  }
  const std::string dir = testing::MakeTempDir("search");
  const std::string config = dir + "/seekmapd.conf";
  {
    std::ofstream out(config);
    out << "sim {\n  speed: 0\n  continue_after_tour: true\n  scene {\n    photos_dir: \""
        << objects
        << "\"\n    objects { name: \"cup\" x_m: 1.7 y_m: 2.0 yaw_deg: 31 }\n"
           "    objects { name: \"pitcher\" x_m: 1.0 y_m: 0.4 yaw_deg: 20 }\n  }\n}\n";
  }
  DaemonProcess::Options options;
  options.state_dir = dir + "/state";
  options.simulator = true;
  options.extra_args = {"--config", config};
  auto d = DaemonProcess::Start(options);
  ASSERT_TRUE(d.ok()) << d.status();
  std::unique_ptr<DaemonProcess> daemon = std::move(*d);
  auto search = v1::SearchService::NewStub(daemon->Channel());
  auto object_service = v1::ObjectService::NewStub(daemon->Channel());
  auto rooms = v1::RoomService::NewStub(daemon->Channel());

  // Nothing taught: NOT_FOUND; no search yet: NOT_FOUND; nothing to cancel.
  v1::Search s;
  EXPECT_EQ(search->StartSearch(Ctx().get(), {}, &s).error_code(), grpc::StatusCode::NOT_FOUND);
  EXPECT_EQ(search->GetSearch(Ctx().get(), {}, &s).error_code(), grpc::StatusCode::NOT_FOUND);
  EXPECT_EQ(search->CancelSearch(Ctx().get(), {}, &s).error_code(),
            grpc::StatusCode::FAILED_PRECONDITION);

  // Teach the cup from the simulated camera's pictures (the same world and
  // photographs as the daemon's), 1 m away at 2x, as a user would.
  drivers::SimulatorOptions sim;
  sim.scene.photos_dir = objects;
  sim.scene.objects.push_back({"cup", 1.7, 2.0, -1, 31});
  sim.scene.objects.push_back({"pitcher", 1.0, 0.4, -1, 20});
  auto simulator = std::make_unique<drivers::Simulator>(sim);
  ASSERT_TRUE(simulator->Configure().ok());
  drivers::sim::CameraView teach;
  teach.x_m = 1.7 + std::cos(31 * M_PI / 180);
  teach.y_m = 2.0 + std::sin(31 * M_PI / 180);
  teach.z_m = 1.1;
  teach.yaw_rad = M_PI + 31 * M_PI / 180;
  teach.tilt_rad = std::atan2(0.8 - 1.1, 1.0);
  teach.horizontal_fov_rad = 2.0 * std::atan(std::tan(47.5 * M_PI / 360.0) / 2.0);
  v1::TeachObjectRequest taught;
  taught.set_name("cup");
  taught.set_background_image(Png(simulator->renderer().Render(teach, nullptr, 0)));
  taught.set_object_image(Png(simulator->renderer().Render(teach)));
  v1::TeachObjectResponse teach_resp;
  const grpc::Status t = object_service->TeachObject(Ctx().get(), taught, &teach_resp);
  ASSERT_TRUE(t.ok()) << t.error_message();

  // Bad requests.
  v1::StartSearchRequest unknown;
  unknown.add_object_names("spoon");
  grpc::Status st = search->StartSearch(Ctx().get(), unknown, &s);
  EXPECT_EQ(st.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_THAT(st.error_message(), HasSubstr("object_names[0]: no object named 'spoon'"));
  v1::WhereIsRequest where;
  where.set_name("spoon");
  v1::ObjectPlace place;
  st = search->WhereIs(Ctx().get(), where, &place);
  EXPECT_EQ(st.error_code(), grpc::StatusCode::NOT_FOUND);
  EXPECT_THAT(st.error_message(), HasSubstr("unknown object"));
  where.set_name("CUP");
  st = search->WhereIs(Ctx().get(), where, &place);
  EXPECT_EQ(st.error_code(), grpc::StatusCode::NOT_FOUND);
  EXPECT_THAT(st.error_message(), HasSubstr("never seen"));

  // The kitchen's room id, once the map has it; the search can start once
  // the coverage tour is over (FAILED_PRECONDITION naming the tour before).
  v1::StartSearchRequest start;
  start.add_object_names("cup");
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::minutes(4);
  uint64_t kitchen = 0;
  while (std::chrono::steady_clock::now() < deadline) {
    // The map frame starts at the robot's true start pose; the kitchen's
    // middle is (2.5, 1.5) in the world.
    const sensors::Pose2 s0 = simulator->start_pose();
    const double c = std::cos(s0.theta), sn = std::sin(s0.theta);
    v1::RoomAtRequest at;
    at.set_x_m(c * (2.5 - s0.x) + sn * (1.5 - s0.y));
    at.set_y_m(-sn * (2.5 - s0.x) + c * (1.5 - s0.y));
    v1::Room room;
    if (kitchen == 0 && rooms->RoomAt(Ctx().get(), at, &room).ok()) {
      kitchen = room.room_id();
      start.add_room_ids(kitchen);
    }
    if (kitchen != 0) {
      st = search->StartSearch(Ctx().get(), start, &s);
      if (st.ok()) break;
      ASSERT_EQ(st.error_code(), grpc::StatusCode::FAILED_PRECONDITION) << st.error_message();
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
  }
  ASSERT_TRUE(st.ok()) << "the search never started: " << st.error_message() << "\n"
                       << daemon->Stderr();
  EXPECT_EQ(s.state(), v1::Search::RUNNING);
  EXPECT_GT(s.stops_planned(), 0u);
  EXPECT_GT(s.views_planned(), 0u);
  EXPECT_THAT(s.object_names(), ::testing::ElementsAre("cup"));
  const uint64_t id = s.search_id();
  // One search at a time.
  st = search->StartSearch(Ctx().get(), start, &s);
  EXPECT_EQ(st.error_code(), grpc::StatusCode::FAILED_PRECONDITION);
  EXPECT_THAT(st.error_message(), HasSubstr("is running"));

  // Watch it to its end: views counted up to the plan, a final state last.
  v1::WatchSearchRequest watch;
  watch.set_search_id(id);
  auto watch_ctx = Ctx(600);
  auto reader = search->WatchSearch(watch_ctx.get(), watch);
  v1::Search update, last;
  uint32_t views = 0;
  int updates = 0;
  while (reader->Read(&update)) {
    EXPECT_GE(update.views_done(), views) << "progress never goes back";
    views = update.views_done();
    last = update;
    ++updates;
  }
  ASSERT_TRUE(reader->Finish().ok());
  EXPECT_GT(updates, 2);
  ASSERT_EQ(last.state(), v1::Search::SUCCEEDED) << last.message();
  EXPECT_GT(last.views_done(), 0u) << last.message() << "\n" << daemon->Stderr();
  EXPECT_EQ(last.views_done(), last.views_planned());
  EXPECT_GE(last.candidates_checked(), last.views_done());
  EXPECT_EQ(search->CancelSearch(Ctx().get(), {}, &s).error_code(),
            grpc::StatusCode::FAILED_PRECONDITION)
      << "a finished search cannot be cancelled";
  std::cout << "search " << id << ": " << last.stops_planned() << " stops, " << last.views_done()
            << " views, " << last.candidates_checked() << " candidates, " << last.sightings()
            << " sightings, " << last.found_size() << " objects found (" << last.message() << ")\n";
  v1::StartSearchRequest no_room;
  no_room.add_room_ids(999);
  st = search->StartSearch(Ctx().get(), no_room, &s);
  EXPECT_EQ(st.error_code(), grpc::StatusCode::NOT_FOUND) << st.error_message();
  EXPECT_THAT(st.error_message(), HasSubstr("room 999"));

  // WhereIs answers from the store what the search found (the recorder
  // writes within a fraction of a second).
  where.set_include_sightings(true);
  if (last.found_size() == 0) {
    st = search->WhereIs(Ctx().get(), where, &place);
    EXPECT_EQ(st.error_code(), grpc::StatusCode::NOT_FOUND) << "not found: never seen";
    std::cout << "the cup was not found (docs/search.md)\n";
  } else {
    const v1::ObjectPlace& found = last.found(0);
    for (int i = 0; i < 20; ++i) {
      st = search->WhereIs(Ctx().get(), where, &place);
      if (st.ok() && place.sighting_count() == last.sightings()) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    ASSERT_TRUE(st.ok()) << st.error_message();
    EXPECT_EQ(place.name(), "cup");
    EXPECT_NEAR(place.x_m(), found.x_m(), 1e-9);
    EXPECT_NEAR(place.y_m(), found.y_m(), 1e-9);
    EXPECT_EQ(place.room_id(), found.room_id());
    EXPECT_EQ(place.sighting_count(), last.sightings());
    EXPECT_EQ(place.sightings_size(), static_cast<int>(last.sightings()));
    EXPECT_THAT(place.sentence(), HasSubstr("The cup is in room "));
    // Near the truth, in the kitchen: the two sightings from the stop and
    // the second look from 0.8 m to the side (measured 0.12-0.16 m in the
    // runtime's test; the laser range alone puts it 0.7 m short).
    const sensors::Pose2 s0 = simulator->start_pose();
    const double c = std::cos(s0.theta), sn = std::sin(s0.theta);
    const double tx = c * (1.7 - s0.x) + sn * (2.0 - s0.y),
                 ty = -sn * (1.7 - s0.x) + c * (2.0 - s0.y);
    const double error = std::hypot(place.x_m() - tx, place.y_m() - ty);
    std::cout << place.sentence() << " (" << place.x_m() << ", " << place.y_m() << "), truth ("
              << tx << ", " << ty << "), error " << error << " m\n";
    EXPECT_LT(error, 0.35);
    EXPECT_EQ(place.room_id(), kitchen);
    // Labelled, the room's name is in the sentence.
    v1::LabelRoomRequest label;
    label.set_room_id(kitchen);
    label.set_name("kitchen");
    v1::Room labelled;
    ASSERT_TRUE(rooms->LabelRoom(Ctx().get(), label, &labelled).ok());
    ASSERT_TRUE(search->WhereIs(Ctx().get(), where, &place).ok());
    EXPECT_THAT(place.sentence(), HasSubstr("The cup is in the kitchen"));
    EXPECT_EQ(place.room_label(), "kitchen");
    v1::ListRoomObjectsRequest list;
    list.set_room_id(place.room_id());
    v1::ListRoomObjectsResponse listed;
    const grpc::Status in_room = search->ListRoomObjects(Ctx().get(), list, &listed);
    ASSERT_TRUE(in_room.ok()) << in_room.error_message() << " (room " << place.room_id() << ")";
    ASSERT_EQ(listed.objects_size(), 1);
    EXPECT_EQ(listed.objects(0).name(), "cup");
    v1::ListRoomsResponse all_rooms;
    ASSERT_TRUE(rooms->ListRooms(Ctx().get(), {}, &all_rooms).ok());
    for (const v1::Room& r : all_rooms.rooms()) {
      if (r.room_id() == kitchen) {
        EXPECT_THAT(r.object_names(), ::testing::ElementsAre("cup"));
      } else {
        EXPECT_EQ(r.object_names_size(), 0) << "room " << r.room_id();
      }
    }
    // Fetching it from the kitchen: a path to a pose 0.6 m (up to 1.05 m) from it, facing it.
    v1::FetchGoalRequest fetch;
    fetch.set_name("cup");
    fetch.set_room_id(kitchen);
    v1::FetchGoalResponse goal;
    const grpc::Status fetched = search->FetchGoal(Ctx().get(), fetch, &goal);
    ASSERT_TRUE(fetched.ok()) << fetched.error_message();
    EXPECT_TRUE(goal.known());
    const double ax = goal.approach().x_m(), ay = goal.approach().y_m();
    EXPECT_NEAR(std::hypot(ax - place.x_m(), ay - place.y_m()), goal.standoff_m(), 1e-6);
    EXPECT_GE(goal.standoff_m(), 0.6 - 1e-9);
    EXPECT_LE(goal.standoff_m(), 1.05 + 1e-9);
    EXPECT_NEAR(
        std::remainder(goal.approach().theta_rad() - std::atan2(place.y_m() - ay, place.x_m() - ax),
                       2 * M_PI),
        0.0, 1e-6)
        << "facing the cup";
    ASSERT_GE(goal.path_size(), 2);
    EXPECT_NEAR(goal.path(goal.path_size() - 1).x_m(), ax, 1e-6);
    EXPECT_GT(goal.path_length_m(), 0.0);
    EXPECT_THAT(goal.sentence(), HasSubstr("to the cup in the kitchen"));
    std::cout << goal.sentence() << "\n";
  }
  // Not known in another room: the search plan for it; unknown names and
  // bad stand-offs are refused.
  {
    v1::FetchGoalRequest fetch;
    fetch.set_name("cup");
    v1::NavGraph graph;
    ASSERT_TRUE(rooms->GetNavGraph(Ctx().get(), {}, &graph).ok());
    uint64_t other = 0;
    for (const v1::NavNode& n : graph.nodes()) {
      if (n.room_id() != 0 && n.room_id() != kitchen) other = n.room_id();
    }
    ASSERT_NE(other, 0u);
    fetch.set_room_id(other);
    v1::FetchGoalResponse goal;
    const grpc::Status planned = search->FetchGoal(Ctx().get(), fetch, &goal);
    ASSERT_TRUE(planned.ok()) << planned.error_message();
    EXPECT_FALSE(goal.known());
    EXPECT_GT(goal.search_stops_size(), 0);
    EXPECT_THAT(goal.sentence(), HasSubstr("I have not seen the cup in room"));
    fetch.set_name("spoon");
    EXPECT_EQ(search->FetchGoal(Ctx().get(), fetch, &goal).error_code(),
              grpc::StatusCode::NOT_FOUND);
    fetch.set_name("cup");
    fetch.set_standoff_m(5);
    EXPECT_EQ(search->FetchGoal(Ctx().get(), fetch, &goal).error_code(),
              grpc::StatusCode::INVALID_ARGUMENT);
  }
  v1::ListRoomObjectsResponse none;
  EXPECT_EQ(search->ListRoomObjects(Ctx().get(), {}, &none).error_code(),
            grpc::StatusCode::INVALID_ARGUMENT)
      << "room 0";

  // A second search, cancelled while it runs: CANCELLED, the first one's
  // place (if any) kept.
  ASSERT_TRUE(search->StartSearch(Ctx().get(), start, &s).ok());
  EXPECT_EQ(s.search_id(), id + 1);
  v1::Search cancelled;
  ASSERT_TRUE(search->CancelSearch(Ctx().get(), {}, &cancelled).ok());
  EXPECT_EQ(cancelled.state(), v1::Search::CANCELLED);
  EXPECT_EQ(search->GetSearch(Ctx().get(), {}, &s).ok(), true);
  EXPECT_EQ(s.state(), v1::Search::CANCELLED);
  v1::GetSearchRequest old;
  old.set_search_id(id);
  EXPECT_EQ(search->GetSearch(Ctx().get(), old, &s).error_code(), grpc::StatusCode::NOT_FOUND)
      << "only the current or last search is kept";
  where.set_include_sightings(false);
  EXPECT_EQ(search->WhereIs(Ctx().get(), where, &place).ok(), last.found_size() > 0);

  // The REST mirror (the cancelled search).
  httplib::Client http("127.0.0.1", daemon->rest_port());
  auto got = http.Get("/v1/searches/" + std::to_string(id + 1));
  ASSERT_TRUE(got);
  EXPECT_EQ(got->status, 200);
  EXPECT_THAT(got->body, HasSubstr("CANCELLED"));
  auto streamed = http.Get("/v1/searches/0:watch");
  ASSERT_TRUE(streamed);
  EXPECT_EQ(streamed->status, 200);
  EXPECT_THAT(streamed->body, HasSubstr("CANCELLED")) << "a finished search streams its end";
  auto missing = http.Get("/v1/searches/77:watch");
  ASSERT_TRUE(missing);
  EXPECT_EQ(missing->status, 404);
  auto where_rest = http.Get("/v1/objects:whereIs/spoon");
  ASSERT_TRUE(where_rest);
  EXPECT_EQ(where_rest->status, 404);
  EXPECT_THAT(where_rest->body, HasSubstr("unknown object"));

  // A clean stop after searches (the recorder's last write, then the store
  // closes): exit status 0.
  absl::StatusOr<int> exited = daemon->SignalAndWait(SIGTERM, std::chrono::seconds(20));
  ASSERT_TRUE(exited.ok()) << exited.status();
  EXPECT_TRUE(WIFEXITED(*exited) && WEXITSTATUS(*exited) == 0) << "status " << *exited << "\n"
                                                               << daemon->Stderr();
}

}  // namespace
}  // namespace seekmap
