// End-to-end tests of the real seekmapd binary over real gRPC and REST on
// loopback sockets (port 0), with a temporary state directory.
#include <httplib.h>
#include <signal.h>
#include <sys/wait.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <thread>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "daemon/store/store.h"
#include "gmock/gmock.h"
#include "google/protobuf/descriptor.pb.h"
#include "grpc/health/v1/health.grpc.pb.h"
#include "grpc/reflection/v1alpha/reflection.grpc.pb.h"
#include "grpcpp/client_context.h"
#include "gtest/gtest.h"
#include "seekmap/v1/map_service.grpc.pb.h"
#include "seekmap/v1/object_service.grpc.pb.h"
#include "seekmap/v1/robot_service.grpc.pb.h"
#include "seekmap/v1/room_service.grpc.pb.h"
#include "tests/testing/daemon_process.h"

namespace seekmap {
namespace {

using testing::DaemonProcess;
using ::testing::HasSubstr;

class DaemonTest : public ::testing::Test {
 protected:
  void SetUp() override { StartDaemon({}); }

  void StartDaemon(std::vector<std::string> extra) {
    if (state_dir_.empty()) state_dir_ = testing::MakeTempDir("it");
    DaemonProcess::Options options;
    options.state_dir = state_dir_;
    options.extra_args = std::move(extra);
    auto d = DaemonProcess::Start(options);
    ASSERT_TRUE(d.ok()) << d.status();
    daemon_ = std::move(*d);
    channel_ = daemon_->Channel();
    robot_ = v1::RobotService::NewStub(channel_);
    rooms_ = v1::RoomService::NewStub(channel_);
    objects_ = v1::ObjectService::NewStub(channel_);
    maps_ = v1::MapService::NewStub(channel_);
    rest_ = std::make_unique<httplib::Client>("127.0.0.1", daemon_->rest_port());
    rest_->set_read_timeout(10, 0);
  }

  void TearDown() override {
    if (HasFailure() && daemon_) std::cerr << "seekmapd stderr:\n" << daemon_->Stderr();
  }

  std::unique_ptr<grpc::ClientContext> Ctx() {
    auto ctx = std::make_unique<grpc::ClientContext>();
    ctx->set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(10));
    return ctx;
  }

  grpc::Status Label(uint64_t room, const std::string& name, v1::Room* out = nullptr) {
    v1::LabelRoomRequest req;
    req.set_room_id(room);
    req.set_name(name);
    v1::Room resp;
    auto st = rooms_->LabelRoom(Ctx().get(), req, &resp);
    if (out) *out = resp;
    return st;
  }

  std::string state_dir_;
  std::unique_ptr<DaemonProcess> daemon_;
  std::shared_ptr<grpc::Channel> channel_;
  std::unique_ptr<v1::RobotService::Stub> robot_;
  std::unique_ptr<v1::RoomService::Stub> rooms_;
  std::unique_ptr<v1::ObjectService::Stub> objects_;
  std::unique_ptr<v1::MapService::Stub> maps_;
  std::unique_ptr<httplib::Client> rest_;
};

TEST_F(DaemonTest, GetStatusReportsVersionLoopsAndIdleSource) {
  v1::GetStatusResponse status;
  ASSERT_TRUE(robot_->GetStatus(Ctx().get(), {}, &status).ok());
  EXPECT_THAT(status.version(), HasSubstr("0.1.0"));
  EXPECT_EQ(status.source().kind(), "none");
  EXPECT_EQ(status.source().state(), v1::SOURCE_STATE_IDLE);
  EXPECT_EQ(status.active_map(), "default");
  std::set<std::string> names;
  for (const auto& loop : status.loops()) {
    names.insert(loop.name());
    EXPECT_GT(loop.period_us(), 0u);
  }
  EXPECT_EQ(names, (std::set<std::string>{"sensor_intake", "mapping"}));
  EXPECT_GE(status.uptime_s(), 0.0);
}

TEST_F(DaemonTest, RoomLabelsOverGrpcWithValidation) {
  v1::Room room;
  ASSERT_TRUE(Label(3, "  Kitchen ", &room).ok());
  EXPECT_EQ(room.label(), "Kitchen");
  ASSERT_TRUE(Label(4, "Living room").ok());

  auto st = Label(0, "x");
  EXPECT_EQ(st.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_THAT(st.error_message(), HasSubstr("room_id"));
  st = Label(5, "   ");
  EXPECT_EQ(st.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_THAT(st.error_message(), HasSubstr("name"));
  st = Label(5, std::string(65, 'x'));
  EXPECT_EQ(st.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  st = Label(5, "KITCHEN");
  EXPECT_EQ(st.error_code(), grpc::StatusCode::ALREADY_EXISTS);

  v1::ListRoomsResponse list;
  ASSERT_TRUE(rooms_->ListRooms(Ctx().get(), {}, &list).ok());
  EXPECT_EQ(list.map(), "default");
  ASSERT_EQ(list.rooms_size(), 2);
  EXPECT_EQ(list.rooms(0).room_id(), 3u);
  EXPECT_EQ(list.rooms(1).label(), "Living room");

  v1::ClearLabelRequest clear;
  clear.set_room_id(4);
  v1::Room cleared;
  ASSERT_TRUE(rooms_->ClearLabel(Ctx().get(), clear, &cleared).ok());
  EXPECT_EQ(rooms_->ClearLabel(Ctx().get(), clear, &cleared).error_code(),
            grpc::StatusCode::NOT_FOUND);
}

TEST_F(DaemonTest, LabelsSurviveRestart) {
  ASSERT_TRUE(Label(9, "garage").ok());
  auto exit = daemon_->SignalAndWait(SIGTERM, std::chrono::seconds(5));
  ASSERT_TRUE(exit.ok());
  StartDaemon({});
  v1::ListRoomsResponse list;
  ASSERT_TRUE(rooms_->ListRooms(Ctx().get(), {}, &list).ok());
  ASSERT_EQ(list.rooms_size(), 1);
  EXPECT_EQ(list.rooms(0).label(), "garage");
}

TEST_F(DaemonTest, ObjectCatalogue) {
  {
    // Teaching arrives later; put models into the real store directly
    // (a second SQLite connection, as WAL allows).
    auto store = store::Store::Open(state_dir_);
    ASSERT_TRUE(store.ok()) << store.status();
    ASSERT_TRUE((*store)->InsertObject({"cup", 1, "MODEL", "\x89PNGthumb", "\x89PNGmask"}).ok());
    ASSERT_TRUE((*store)->InsertObject({"rice", 1, "MODEL2", "t", "m"}).ok());
  }
  v1::ListObjectsResponse list;
  ASSERT_TRUE(objects_->ListObjects(Ctx().get(), {}, &list).ok());
  ASSERT_EQ(list.objects_size(), 2);
  EXPECT_EQ(list.objects(0).name(), "cup");
  EXPECT_TRUE(list.objects(0).thumbnail_png().empty());
  const uint64_t cup = list.objects(0).object_id();

  v1::GetObjectRequest get;
  get.set_name("CUP");
  v1::Object obj;
  ASSERT_TRUE(objects_->GetObject(Ctx().get(), get, &obj).ok());
  EXPECT_EQ(obj.thumbnail_png(), "\x89PNGthumb");
  EXPECT_EQ(obj.model_bytes(), 5u);
  get.set_object_id(cup);
  EXPECT_EQ(objects_->GetObject(Ctx().get(), get, &obj).error_code(),
            grpc::StatusCode::INVALID_ARGUMENT);

  v1::RenameObjectRequest rename;
  rename.set_object_id(cup);
  rename.set_new_name("Rice");
  EXPECT_EQ(objects_->RenameObject(Ctx().get(), rename, &obj).error_code(),
            grpc::StatusCode::ALREADY_EXISTS);
  rename.set_new_name("blue mug");
  ASSERT_TRUE(objects_->RenameObject(Ctx().get(), rename, &obj).ok());
  EXPECT_EQ(obj.name(), "blue mug");
  rename.set_object_id(999);
  EXPECT_EQ(objects_->RenameObject(Ctx().get(), rename, &obj).error_code(),
            grpc::StatusCode::NOT_FOUND);

  v1::DeleteObjectRequest del;
  del.set_object_id(cup);
  v1::DeleteObjectResponse deleted;
  ASSERT_TRUE(objects_->DeleteObject(Ctx().get(), del, &deleted).ok());
  EXPECT_EQ(objects_->DeleteObject(Ctx().get(), del, &deleted).error_code(),
            grpc::StatusCode::NOT_FOUND);
}

TEST_F(DaemonTest, MapStore) {
  ASSERT_TRUE(Label(1, "hall").ok());
  v1::SaveMapRequest save;
  save.set_name("flat");
  v1::MapInfo info;
  ASSERT_TRUE(maps_->SaveMap(Ctx().get(), save, &info).ok());
  EXPECT_EQ(info.name(), "flat");
  EXPECT_TRUE(info.active());
  EXPECT_EQ(info.format_version(), 3u);

  v1::ListRoomsResponse rooms;
  ASSERT_TRUE(rooms_->ListRooms(Ctx().get(), {}, &rooms).ok());
  EXPECT_EQ(rooms.map(), "flat");
  ASSERT_EQ(rooms.rooms_size(), 1) << "save-as keeps the labels";

  save.set_name("bad name!");
  EXPECT_EQ(maps_->SaveMap(Ctx().get(), save, &info).error_code(),
            grpc::StatusCode::INVALID_ARGUMENT);
  save.set_name("default");
  EXPECT_EQ(maps_->SaveMap(Ctx().get(), save, &info).error_code(),
            grpc::StatusCode::ALREADY_EXISTS);

  v1::DeleteMapRequest del;
  del.set_name("flat");
  v1::DeleteMapResponse deleted;
  EXPECT_EQ(maps_->DeleteMap(Ctx().get(), del, &deleted).error_code(),
            grpc::StatusCode::FAILED_PRECONDITION);
  v1::LoadMapRequest load;
  load.set_name("default");
  ASSERT_TRUE(maps_->LoadMap(Ctx().get(), load, &info).ok());
  EXPECT_TRUE(info.active());
  ASSERT_TRUE(maps_->DeleteMap(Ctx().get(), del, &deleted).ok());
  load.set_name("flat");
  EXPECT_EQ(maps_->LoadMap(Ctx().get(), load, &info).error_code(), grpc::StatusCode::NOT_FOUND);

  v1::ListMapsResponse list;
  ASSERT_TRUE(maps_->ListMaps(Ctx().get(), {}, &list).ok());
  ASSERT_EQ(list.maps_size(), 1);
  EXPECT_EQ(list.maps(0).name(), "default");

  // A new, empty map: active, no labels, and the name must be free.
  v1::NewMapRequest fresh;
  fresh.set_name("upstairs");
  ASSERT_TRUE(maps_->NewMap(Ctx().get(), fresh, &info).ok());
  EXPECT_EQ(info.name(), "upstairs");
  EXPECT_TRUE(info.active());
  ASSERT_TRUE(rooms_->ListRooms(Ctx().get(), {}, &rooms).ok());
  EXPECT_EQ(rooms.map(), "upstairs");
  EXPECT_EQ(rooms.rooms_size(), 0);
  EXPECT_EQ(maps_->NewMap(Ctx().get(), fresh, &info).error_code(),
            grpc::StatusCode::ALREADY_EXISTS);
  fresh.set_name("../etc");
  EXPECT_EQ(maps_->NewMap(Ctx().get(), fresh, &info).error_code(),
            grpc::StatusCode::INVALID_ARGUMENT);
  ASSERT_TRUE(maps_->ListMaps(Ctx().get(), {}, &list).ok());
  EXPECT_EQ(list.maps_size(), 2);
}

TEST_F(DaemonTest, RestMirror) {
  auto r = rest_->Get("/v1/status");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 200);
  EXPECT_THAT(r->body, HasSubstr("\"loops\""));
  EXPECT_THAT(r->body, HasSubstr("\"activeMap\":\"default\""));

  r = rest_->Post("/v1/rooms/12:label", R"({"name": "Bathroom"})", "application/json");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 200) << r->body;
  EXPECT_THAT(r->body, HasSubstr("\"label\":\"Bathroom\""));
  // The same data is seen over gRPC.
  v1::ListRoomsResponse list;
  ASSERT_TRUE(rooms_->ListRooms(Ctx().get(), {}, &list).ok());
  ASSERT_EQ(list.rooms_size(), 1);
  EXPECT_EQ(list.rooms(0).room_id(), 12u);

  r = rest_->Get("/v1/rooms");
  ASSERT_TRUE(r);
  EXPECT_THAT(r->body, HasSubstr("\"roomId\":\"12\""));  // uint64 as JSON string

  r = rest_->Post("/v1/rooms/13:label", R"({"name": "bathroom"})", "application/json");
  EXPECT_EQ(r->status, 409);
  EXPECT_THAT(r->body, HasSubstr("ALREADY_EXISTS"));
  r = rest_->Post("/v1/rooms/abc:label", R"({"name": "x"})", "application/json");
  EXPECT_EQ(r->status, 400);
  EXPECT_THAT(r->body, HasSubstr("room_id"));
  r = rest_->Post("/v1/rooms/13:label", R"({"name": )", "application/json");
  EXPECT_EQ(r->status, 400);
  EXPECT_THAT(r->body, HasSubstr("INVALID_ARGUMENT"));
  r = rest_->Post("/v1/rooms/13:label", R"({"nmae": "x"})", "application/json");
  EXPECT_EQ(r->status, 400) << "unknown fields are rejected, not ignored";
  r = rest_->Post("/v1/rooms/12:clearLabel", "", "application/json");
  EXPECT_EQ(r->status, 200);
  r = rest_->Post("/v1/rooms/12:clearLabel", "", "application/json");
  EXPECT_EQ(r->status, 404);
  r = rest_->Get("/v1/nothing");
  EXPECT_EQ(r->status, 404);
  EXPECT_THAT(r->body, HasSubstr("no route"));

  r = rest_->Post("/v1/maps:save", R"({"name": "m2"})", "application/json");
  EXPECT_EQ(r->status, 200) << r->body;
  r = rest_->Get("/v1/maps");
  EXPECT_THAT(r->body, HasSubstr("\"m2\""));
  r = rest_->Post("/v1/maps/default:load", "", "application/json");
  EXPECT_EQ(r->status, 200) << r->body;
  r = rest_->Delete("/v1/maps/m2");
  EXPECT_EQ(r->status, 200) << r->body;
  r = rest_->Delete("/v1/objects/77");
  EXPECT_EQ(r->status, 404);
  r = rest_->Get("/v1/objects");
  EXPECT_EQ(r->status, 200);
  r = rest_->Get("/v1/health");
  EXPECT_EQ(r->status, 200);
  EXPECT_THAT(r->body, HasSubstr("SERVING"));
}

TEST_F(DaemonTest, OversizeRequestsAreRefused) {
  // Restart with a 4 KiB request limit.
  const std::string conf = state_dir_ + "/small.conf";
  std::ofstream(conf) << "max_request_bytes: 4096\n";
  ASSERT_TRUE(daemon_->SignalAndWait(SIGTERM, std::chrono::seconds(5)).ok());
  StartDaemon({"--config", conf});
  auto st = Label(1, std::string(8000, 'a'));
  EXPECT_EQ(st.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED) << st.error_message();
  auto r = rest_->Post("/v1/rooms/1:label", "{\"name\": \"" + std::string(8000, 'a') + "\"}",
                       "application/json");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 413);
  // A normal request still works.
  EXPECT_TRUE(Label(1, "ok").ok());
}

TEST_F(DaemonTest, ReflectionListsAndDescribesServices) {
  auto stub = grpc::reflection::v1alpha::ServerReflection::NewStub(channel_);
  auto ctx = Ctx();
  auto stream = stub->ServerReflectionInfo(ctx.get());
  grpc::reflection::v1alpha::ServerReflectionRequest req;
  req.set_list_services("*");
  ASSERT_TRUE(stream->Write(req));
  grpc::reflection::v1alpha::ServerReflectionResponse resp;
  ASSERT_TRUE(stream->Read(&resp));
  std::set<std::string> services;
  for (const auto& s : resp.list_services_response().service()) services.insert(s.name());
  for (const char* want :
       {"seekmap.v1.RobotService", "seekmap.v1.RoomService", "seekmap.v1.ObjectService",
        "seekmap.v1.MapService", "grpc.health.v1.Health"}) {
    EXPECT_TRUE(services.count(want)) << want;
  }
  // "describe": the file defining RoomService, with its methods.
  req.set_file_containing_symbol("seekmap.v1.RoomService");
  ASSERT_TRUE(stream->Write(req));
  ASSERT_TRUE(stream->Read(&resp));
  ASSERT_GT(resp.file_descriptor_response().file_descriptor_proto_size(), 0);
  bool found = false;
  for (const auto& bytes : resp.file_descriptor_response().file_descriptor_proto()) {
    google::protobuf::FileDescriptorProto file;
    ASSERT_TRUE(file.ParseFromString(bytes));
    for (const auto& service : file.service()) {
      if (service.name() != "RoomService") continue;
      found = true;
      std::set<std::string> methods;
      for (const auto& m : service.method()) methods.insert(m.name());
      EXPECT_EQ(methods, (std::set<std::string>{"ListRooms", "LabelRoom", "ClearLabel",
                                                "GetNavGraph", "RoomAt", "AddPlace"}));
    }
  }
  EXPECT_TRUE(found);
  stream->WritesDone();
}

TEST_F(DaemonTest, HealthService) {
  auto health = grpc::health::v1::Health::NewStub(channel_);
  grpc::health::v1::HealthCheckRequest req;
  grpc::health::v1::HealthCheckResponse resp;
  ASSERT_TRUE(health->Check(Ctx().get(), req, &resp).ok());
  EXPECT_EQ(resp.status(), grpc::health::v1::HealthCheckResponse::SERVING);
  req.set_service("seekmap.v1.RoomService");
  ASSERT_TRUE(health->Check(Ctx().get(), req, &resp).ok());
  req.set_service("no.such.Service");
  EXPECT_EQ(health->Check(Ctx().get(), req, &resp).error_code(), grpc::StatusCode::NOT_FOUND);
}

TEST_F(DaemonTest, SigtermFinishesInFlightCallsAndExitsZeroWithin5s) {
  // Keep a stream of calls in flight while SIGTERM arrives.
  std::atomic<bool> stop{false};
  std::atomic<int> ok_calls{0};
  std::thread client([&] {
    int i = 0;
    while (!stop.load()) {
      if (Label(100 + (i % 50), "room" + std::to_string(i)).ok()) ++ok_calls;
      ++i;
    }
  });
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  const auto t0 = std::chrono::steady_clock::now();
  auto status = daemon_->SignalAndWait(SIGTERM, std::chrono::seconds(5));
  const auto elapsed = std::chrono::steady_clock::now() - t0;
  stop = true;
  client.join();
  ASSERT_TRUE(status.ok()) << status.status();
  EXPECT_TRUE(WIFEXITED(*status));
  EXPECT_EQ(WEXITSTATUS(*status), 0);
  EXPECT_LT(elapsed, std::chrono::seconds(5));
  EXPECT_GT(ok_calls.load(), 0);
  EXPECT_THAT(daemon_->Stderr(), HasSubstr("stopped"));
}

TEST_F(DaemonTest, SigintStopsCleanlyToo) {
  ASSERT_TRUE(Label(1, "before").ok());
  auto status = daemon_->SignalAndWait(SIGINT, std::chrono::seconds(5));
  ASSERT_TRUE(status.ok()) << status.status();
  EXPECT_TRUE(WIFEXITED(*status));
  EXPECT_EQ(WEXITSTATUS(*status), 0);
  EXPECT_THAT(daemon_->Stderr(), HasSubstr("received Interrupt"));
}

TEST(DaemonStartupTest, BadConfigurationIsRefusedWithFileAndLine) {
  const std::string dir = testing::MakeTempDir("badconf");
  const std::string conf = dir + "/seekmapd.conf";
  std::ofstream(conf) << "listen: \"127.0.0.1:0\"\nloops {\n  mapping_period_ms: 0\n}\n";
  auto [status, out] =
      testing::RunCommand({testing::BinaryPath("seekmapd"), "--config", conf, "--state-dir", dir});
  EXPECT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 2);
  EXPECT_THAT(out, HasSubstr(conf + ":3: loops.mapping_period_ms: must be in 1..10000, got 0"));

  std::tie(status, out) =
      testing::RunCommand({testing::BinaryPath("seekmapd"), "--config", dir + "/missing.conf"});
  EXPECT_EQ(WEXITSTATUS(status), 2);
  EXPECT_THAT(out, HasSubstr("missing.conf"));

  std::tie(status, out) = testing::RunCommand({testing::BinaryPath("seekmapd"), "--bogus"});
  EXPECT_EQ(WEXITSTATUS(status), 2);
  EXPECT_THAT(out, HasSubstr("unknown option"));
}

TEST(DaemonStartupTest, MissingReplayFileIsAClearError) {
  const std::string dir = testing::MakeTempDir("noreplay");
  auto [status, out] = testing::RunCommand({testing::BinaryPath("seekmapd"), "--state-dir", dir,
                                            "--listen", "127.0.0.1:0", "--rest-listen",
                                            "127.0.0.1:0", "--replay", dir + "/nope.clf"});
  EXPECT_EQ(WEXITSTATUS(status), 1);
  EXPECT_THAT(out, HasSubstr("nope.clf"));
}

TEST(DaemonReplayTest, MalformedLineFailsTheSourceWithItsLineNumber) {
  const std::string dir = testing::MakeTempDir("badlog");
  const std::string log = dir + "/bad.clf";
  std::ofstream(log)
      << "# comment\nODOM 0 0 0 0 0 0 1.0 host 1.0\nODOM 0 0 zero 0 0 0 1.1 host 1.1\n";
  DaemonProcess::Options options;
  options.state_dir = dir + "/state";
  options.extra_args = {"--replay", log, "--replay-speed", "0"};
  auto d = DaemonProcess::Start(options);
  ASSERT_TRUE(d.ok()) << d.status();
  auto robot = v1::RobotService::NewStub((*d)->Channel());
  v1::GetStatusResponse status;
  for (int i = 0; i < 100; ++i) {
    grpc::ClientContext ctx;
    ASSERT_TRUE(robot->GetStatus(&ctx, {}, &status).ok());
    if (status.source().state() == v1::SOURCE_STATE_FAILED) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  EXPECT_EQ(status.source().state(), v1::SOURCE_STATE_FAILED);
  EXPECT_THAT(status.source().error(), HasSubstr("bad.clf:3:"));
  EXPECT_EQ(status.source().odometry_readings(), 1u);
  // The daemon keeps serving: a bad log is the source's failure, not a crash.
  EXPECT_TRUE(status.healthy());
}

TEST(DaemonReplayTest, ReplaysIntelLogWithProgress) {
  const std::string log = testing::DataDir() + "/slam/intel/intel.clf";
  if (!std::filesystem::exists(log)) {
    GTEST_SKIP() << "SKIPPED: real data not found at " << log << " (set SEEKMAP_DATA)";
  }
  const std::string dir = testing::MakeTempDir("intel");
  DaemonProcess::Options options;
  options.state_dir = dir;
  options.extra_args = {"--replay", log, "--replay-speed", "100"};
  auto d = DaemonProcess::Start(options);
  ASSERT_TRUE(d.ok()) << d.status();
  auto robot = v1::RobotService::NewStub((*d)->Channel());
  v1::GetStatusResponse first, later;
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  {
    grpc::ClientContext ctx;
    ASSERT_TRUE(robot->GetStatus(&ctx, {}, &first).ok());
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  {
    grpc::ClientContext ctx;
    ASSERT_TRUE(robot->GetStatus(&ctx, {}, &later).ok());
  }
  EXPECT_EQ(later.source().kind(), "replay");
  EXPECT_EQ(later.source().state(), v1::SOURCE_STATE_RUNNING);
  EXPECT_GT(later.source().laser_scans(), first.source().laser_scans());
  EXPECT_GT(later.source().progress(), first.source().progress());
  EXPECT_NEAR(later.source().log_duration_s(), 2691, 30);
  // At 100x, 1.5 s of wall time is about 150 s of log.
  EXPECT_GT(later.source().log_time_s() - first.source().log_time_s(), 75.0);
  EXPECT_TRUE(later.healthy());
}

TEST(DaemonSimulatorTest, BuiltInDefaultSimulatesTheFlatAndMapsIt) {
  // No --replay and no --no-sim: the built-in default, the simulated flat.
  const std::string dir = testing::MakeTempDir("sim");
  DaemonProcess::Options options;
  options.state_dir = dir;
  options.simulator = true;
  options.extra_args = {"--sim-speed", "10"};
  auto d = DaemonProcess::Start(options);
  ASSERT_TRUE(d.ok()) << d.status();
  auto robot = v1::RobotService::NewStub((*d)->Channel());
  v1::GetStatusResponse status;
  for (int i = 0; i < 100; ++i) {
    grpc::ClientContext ctx;
    ASSERT_TRUE(robot->GetStatus(&ctx, {}, &status).ok());
    if (status.source().laser_scans() >= 100) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  EXPECT_EQ(status.source().kind(), "sim");
  EXPECT_THAT(status.source().description(), HasSubstr("built-in flat"));
  EXPECT_GE(status.source().laser_scans(), 100u);
  EXPECT_GT(status.source().progress(), 0.0);
  // The robot has driven: SLAM's pose left the start.
  EXPECT_GT(std::hypot(status.pose().x_m(), status.pose().y_m()), 0.2);
  EXPECT_TRUE(status.healthy());

  // The SLAM trajectory: one pose per scan, with sensor timestamps.
  auto maps = v1::MapService::NewStub((*d)->Channel());
  v1::GetTrajectoryRequest treq;
  treq.set_stride(10);
  v1::GetTrajectoryResponse traj;
  {
    grpc::ClientContext ctx;
    ASSERT_TRUE(maps->GetTrajectory(&ctx, treq, &traj).ok());
  }
  EXPECT_TRUE(traj.optimised());
  EXPECT_GE(traj.total_poses(), 50u);  // the loop may lag the source by a cycle
  ASSERT_GE(traj.poses_size(), 10);
  EXPECT_LT(traj.poses(0).timestamp_s(), traj.poses(traj.poses_size() - 1).timestamp_s());
  treq.set_stride(10001);
  {
    grpc::ClientContext ctx;
    const grpc::Status bad = maps->GetTrajectory(&ctx, treq, &traj);
    EXPECT_EQ(bad.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
    EXPECT_THAT(bad.error_message(), HasSubstr("stride"));
  }

  // The pose stream delivers growing scan counts while the robot drives.
  {
    grpc::ClientContext ctx;
    v1::StreamPoseRequest sreq;
    sreq.set_rate_hz(20);
    auto reader = robot->StreamPose(&ctx, sreq);
    v1::PoseUpdate update;
    std::vector<uint64_t> scans;
    while (scans.size() < 5 && reader->Read(&update)) scans.push_back(update.laser_scans());
    ctx.TryCancel();
    ASSERT_EQ(scans.size(), 5u);
    EXPECT_GT(scans.back(), scans.front());
    EXPECT_GT(update.timestamp_s(), 0.0);
  }

  // REST mirror of the stream: newline-delimited JSON.
  httplib::Client rest("127.0.0.1", (*d)->rest_port());
  int lines = 0;
  std::string buffer;
  rest.Get("/v1/pose:stream?rate_hz=20", [&](const char* data, size_t n) {
    buffer.append(data, n);
    for (size_t nl; (nl = buffer.find('\n')) != std::string::npos;) {
      EXPECT_THAT(buffer.substr(0, nl), HasSubstr("\"laserScans\""));
      buffer.erase(0, nl + 1);
      ++lines;
    }
    return lines < 3;  // false ends the download
  });
  EXPECT_GE(lines, 3);
  auto bad_rate = rest.Get("/v1/pose:stream?rate_hz=500");
  ASSERT_TRUE(bad_rate);
  EXPECT_EQ(bad_rate->status, 400);
}

TEST(DaemonSimulatorTest, AWaitingLabelIsNotTakenByARoomMadeAfterARestart) {
  // A label on a graph-room id no room has had yet (stored at once), then a
  // restart into a fresh tour: the new rooms must not take that id, or the
  // label would name a room the user never saw.
  const std::string dir = testing::MakeTempDir("simwait");
  DaemonProcess::Options options;
  options.state_dir = dir;
  const auto ctx = [] {
    auto c = std::make_unique<grpc::ClientContext>();
    c->set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(10));
    return c;
  };
  {
    auto d = DaemonProcess::Start(options);
    ASSERT_TRUE(d.ok()) << d.status();
    auto rooms = v1::RoomService::NewStub((*d)->Channel());
    v1::LabelRoomRequest label;
    label.set_room_id(2);
    label.set_name("garage");
    v1::Room labelled;
    ASSERT_TRUE(rooms->LabelRoom(ctx().get(), label, &labelled).ok());
    EXPECT_FALSE(labelled.mapped());
    // Extra-room ids come from the segmentation only: one it never gave out
    // is no room (and would have pushed the restored counter to its end).
    label.set_room_id(INT32_MAX - 1);
    label.set_name("nowhere");
    EXPECT_EQ(rooms->LabelRoom(ctx().get(), label, &labelled).error_code(),
              grpc::StatusCode::NOT_FOUND);
    ASSERT_TRUE((*d)->SignalAndWait(SIGTERM, std::chrono::seconds(5)).ok());
  }
  options.simulator = true;
  options.extra_args = {"--sim-speed", "20"};
  auto d = DaemonProcess::Start(options);
  ASSERT_TRUE(d.ok()) << d.status();
  auto rooms = v1::RoomService::NewStub((*d)->Channel());
  v1::ListRoomsResponse listed;
  int graph_rooms = 0;
  for (int i = 0; i < 240 && graph_rooms < 2; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(250));
    ASSERT_TRUE(rooms->ListRooms(ctx().get(), {}, &listed).ok());
    graph_rooms = 0;
    for (const auto& r : listed.rooms()) graph_rooms += r.mapped() && r.nodes() > 0 ? 1 : 0;
  }
  ASSERT_GE(graph_rooms, 2) << (*d)->Stderr();
  for (const auto& r : listed.rooms()) {
    if (r.label() == "garage") {
      EXPECT_EQ(r.room_id(), 2u);
      EXPECT_FALSE(r.mapped()) << "a new room took the labelled id";
    } else if (r.mapped()) {
      EXPECT_NE(r.room_id(), 2u);
    }
  }
}

TEST(DaemonSimulatorTest, RoomsAppearAsTheRobotExploresAndSurviveARestart) {
  const std::string dir = testing::MakeTempDir("simrooms");
  DaemonProcess::Options options;
  options.state_dir = dir;
  options.simulator = true;
  // 10x: products are rebuilt every 2 s of wall time, so the rooms appear
  // over several builds even when the machine is loaded (at 20x a loaded CI
  // run once saw only two distinct counts).
  options.extra_args = {"--sim-speed", "10"};
  auto d = DaemonProcess::Start(options);
  ASSERT_TRUE(d.ok()) << d.status();
  auto robot = v1::RobotService::NewStub((*d)->Channel());
  auto rooms = v1::RoomService::NewStub((*d)->Channel());
  auto maps = v1::MapService::NewStub((*d)->Channel());
  const auto ctx = [] {
    auto c = std::make_unique<grpc::ClientContext>();
    c->set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(10));
    return c;
  };
  // Rooms appear while the robot explores: poll until the tour is done.
  v1::ListRoomsResponse listed;
  v1::GetStatusResponse status;
  std::vector<int> mapped_over_time;
  for (int i = 0; i < 480; ++i) {
    ASSERT_TRUE(robot->GetStatus(ctx().get(), {}, &status).ok());
    ASSERT_TRUE(rooms->ListRooms(ctx().get(), {}, &listed).ok());
    int mapped = 0;
    for (const auto& r : listed.rooms()) mapped += r.mapped() ? 1 : 0;
    mapped_over_time.push_back(mapped);
    if (status.source().state() == v1::SOURCE_STATE_FINISHED && mapped >= 3) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(250));
  }
  ASSERT_EQ(status.source().state(), v1::SOURCE_STATE_FINISHED) << (*d)->Stderr();
  // Let the last products build finish (rebuilt every 2 s).
  std::this_thread::sleep_for(std::chrono::milliseconds(3000));
  ASSERT_TRUE(rooms->ListRooms(ctx().get(), {}, &listed).ok());
  // The status says how consistent the map is: the simulated flat, mapped
  // with loop closures, contradicts itself hardly anywhere.
  ASSERT_TRUE(robot->GetStatus(ctx().get(), {}, &status).ok());
  ASSERT_TRUE(status.consistency().evaluated());
  EXPECT_GT(status.consistency().nodes(), 100u);
  EXPECT_GT(status.consistency().tested_endpoints(), 1000);
  EXPECT_LT(status.consistency().contradiction_ratio(), 0.03);
  const uint64_t mapped_nodes = status.consistency().nodes();
  int mapped = 0, with_area = 0, inside = 0;
  // Rooms the map cues cut off have an area but no graph nodes.
  std::set<uint64_t> extra_rooms;
  for (const auto& r : listed.rooms()) {
    if (!r.mapped()) continue;
    ++mapped;
    if (r.area_m2() > 1.0 && r.polygon_size() >= 3) ++with_area;
    if (r.robot_inside()) ++inside;
    if (r.nodes() == 0) extra_rooms.insert(r.room_id());
  }
  EXPECT_LT(extra_rooms.size(), static_cast<size_t>(mapped));
  // The built-in flat has five rooms; a room-level result of 3..7 is sane.
  EXPECT_GE(mapped, 3);
  EXPECT_LE(mapped, 7);
  // ... and they appeared one after another while it explored.
  EXPECT_LE(mapped_over_time.front(), 1);
  EXPECT_GE(std::set<int>(mapped_over_time.begin(), mapped_over_time.end()).size(), 3u)
      << "mapped rooms per poll: " << absl::StrJoin(mapped_over_time, " ");
  EXPECT_EQ(with_area, mapped);
  EXPECT_EQ(inside, 1);
  // The next products build keeps the extra rooms' ids.
  std::this_thread::sleep_for(std::chrono::milliseconds(2500));
  ASSERT_TRUE(rooms->ListRooms(ctx().get(), {}, &listed).ok());
  std::set<uint64_t> extra_again;
  for (const auto& r : listed.rooms()) {
    if (r.mapped() && r.nodes() == 0) extra_again.insert(r.room_id());
  }
  EXPECT_EQ(extra_again, extra_rooms);

  v1::NavGraph graph;
  ASSERT_TRUE(rooms->GetNavGraph(ctx().get(), {}, &graph).ok());
  EXPECT_GE(graph.nodes_size(), 5);
  EXPECT_GE(graph.edges_size(), 4);
  int doors = 0;
  for (const auto& n : graph.nodes()) {
    if (n.door()) {
      ++doors;
      EXPECT_EQ(n.room_id(), 0u);
      EXPECT_GT(n.door_width_m(), 0.4);
    } else {
      EXPECT_GT(n.room_id(), 0u);
    }
  }
  EXPECT_GE(doors, 2);

  // Label the room the robot is in; RoomAt at the robot gives it back.
  v1::LabelRoomRequest label;
  label.set_current_room(true);
  label.set_name("study");
  v1::Room labelled;
  ASSERT_TRUE(rooms->LabelRoom(ctx().get(), label, &labelled).ok());
  EXPECT_TRUE(labelled.robot_inside());
  v1::RoomAtRequest at;
  at.set_x_m(status.pose().x_m());
  at.set_y_m(status.pose().y_m());
  v1::Room here;
  ASSERT_TRUE(rooms->RoomAt(ctx().get(), at, &here).ok());
  EXPECT_EQ(here.label(), "study");
  at.set_x_m(1e6);
  EXPECT_EQ(rooms->RoomAt(ctx().get(), at, &here).error_code(), grpc::StatusCode::NOT_FOUND);

  v1::AddPlaceRequest place;
  place.set_name("charger");
  v1::Place added;
  ASSERT_TRUE(rooms->AddPlace(ctx().get(), place, &added).ok());
  EXPECT_EQ(added.room_id(), labelled.room_id());

  // The map: PNG and map_server export.
  v1::GetMapResponse map;
  ASSERT_TRUE(maps->GetMap(ctx().get(), {}, &map).ok());
  EXPECT_EQ(map.format(), v1::MAP_IMAGE_FORMAT_PNG);
  EXPECT_GT(map.width(), 100u);  // the flat is 10 m wide: 200 cells at 5 cm
  EXPECT_EQ(map.image().substr(1, 3), "PNG");
  v1::ExportMapResponse exported;
  ASSERT_TRUE(maps->ExportMap(ctx().get(), {}, &exported).ok());
  EXPECT_EQ(exported.pgm().substr(0, 2), "P5");
  EXPECT_THAT(exported.yaml(), HasSubstr("image: default.pgm"));
  EXPECT_THAT(exported.yaml(), HasSubstr("resolution: 0.05"));

  // A room the map cues made (no nodes) gets a label too: it must name the
  // same room after the restart, though the graph cannot restore it.
  extra_rooms.erase(labelled.room_id());  // not the study
  ASSERT_FALSE(extra_rooms.empty()) << "the flat's tour made no extra room to test";
  const uint64_t alcove_id = *extra_rooms.begin();
  label.Clear();
  label.set_room_id(alcove_id);
  label.set_name("alcove");
  ASSERT_TRUE(rooms->LabelRoom(ctx().get(), label, &labelled).ok());
  const auto alcove_of = [&](const v1::ListRoomsResponse& list) {
    for (const auto& r : list.rooms()) {
      if (r.label() == "alcove") return r;
    }
    return v1::Room();
  };

  // Saved maps keep the graph: restart and compare.
  v1::MapInfo saved;
  ASSERT_TRUE(maps->SaveMap(ctx().get(), {}, &saved).ok());
  d->reset();
  options.extra_args = {"--no-sim"};
  options.simulator = false;
  auto again = DaemonProcess::Start(options);
  ASSERT_TRUE(again.ok()) << again.status();
  auto rooms2 = v1::RoomService::NewStub((*again)->Channel());
  v1::NavGraph restored;
  ASSERT_TRUE(rooms2->GetNavGraph(ctx().get(), {}, &restored).ok());
  EXPECT_EQ(restored.nodes_size(), graph.nodes_size() + 1);  // + the charger
  ASSERT_EQ(restored.places_size(), 1);
  EXPECT_EQ(restored.places(0).name(), "charger");
  v1::ListRoomsResponse relisted;
  ASSERT_TRUE(rooms2->ListRooms(ctx().get(), {}, &relisted).ok());
  bool study_mapped = false;
  for (const auto& r : relisted.rooms()) {
    if (r.label() == "study") study_mapped = r.mapped();
  }
  EXPECT_TRUE(study_mapped);
  // The cue room is there at once (stored with the map) ...
  const auto describe = [](const v1::ListRoomsResponse& list) {
    std::string out;
    for (const auto& r : list.rooms()) {
      absl::StrAppend(&out, " [", r.room_id(), " '", r.label(), "' mapped ", r.mapped(), " nodes ",
                      r.nodes(), " area ", r.area_m2(), "]");
    }
    return out;
  };
  SCOPED_TRACE("before the restart:" + describe(listed) + "\nafter:" + describe(relisted));
  v1::Room alcove = alcove_of(relisted);
  EXPECT_EQ(alcove.room_id(), alcove_id);
  EXPECT_TRUE(alcove.mapped());
  EXPECT_GE(alcove.polygon_size(), 3);
  // The saved map carries the SLAM map: the restarted daemon localises in
  // it (no scans yet with --no-sim, so not localised) and serves it.
  auto robot2 = v1::RobotService::NewStub((*again)->Channel());
  auto maps2 = v1::MapService::NewStub((*again)->Channel());
  v1::GetStatusResponse restarted;
  ASSERT_TRUE(robot2->GetStatus(ctx().get(), {}, &restarted).ok());
  EXPECT_EQ(restarted.mapping_mode(), v1::MAPPING_MODE_LOCALIZING);
  EXPECT_FALSE(restarted.localized());
  v1::GetMapResponse restored_map;
  for (int i = 0; i < 40 && restored_map.width() == 0; ++i) {
    // UNAVAILABLE ("no map yet") until the first products build renders
    // the loaded map.
    const grpc::Status got = maps2->GetMap(ctx().get(), {}, &restored_map);
    ASSERT_TRUE(got.ok() || got.error_code() == grpc::StatusCode::UNAVAILABLE)
        << got.error_message();
    std::this_thread::sleep_for(std::chrono::milliseconds(250));
  }
  EXPECT_NEAR(static_cast<double>(restored_map.width()), map.width(), 2.0);
  EXPECT_NEAR(static_cast<double>(restored_map.height()), map.height(), 2.0);
  // The loaded map's consistency is measured once, over all its nodes.
  ASSERT_TRUE(robot2->GetStatus(ctx().get(), {}, &restarted).ok());
  ASSERT_TRUE(restarted.consistency().evaluated());
  EXPECT_GE(restarted.consistency().nodes(), mapped_nodes);
  EXPECT_LT(restarted.consistency().contradiction_ratio(), 0.03);
  // ... and once the saved grid is segmented again, under the same id.
  std::this_thread::sleep_for(std::chrono::milliseconds(2500));
  ASSERT_TRUE(rooms2->ListRooms(ctx().get(), {}, &relisted).ok());
  alcove = alcove_of(relisted);
  EXPECT_EQ(alcove.room_id(), alcove_id);
  EXPECT_TRUE(alcove.mapped());
  EXPECT_GT(alcove.area_m2(), 0.5);

  // With the simulator again the robot starts where it started mapping but
  // the daemon does not know that: it finds itself by the global search,
  // then maps on in the loaded map (EXTENDING): the flat is the one mapped,
  // so the map keeps its size.
  again->reset();
  options.simulator = true;
  options.extra_args = {"--sim-speed", "20"};
  auto third = DaemonProcess::Start(options);
  ASSERT_TRUE(third.ok()) << third.status();
  auto robot3 = v1::RobotService::NewStub((*third)->Channel());
  auto rooms3 = v1::RoomService::NewStub((*third)->Channel());
  auto maps3 = v1::MapService::NewStub((*third)->Channel());
  v1::GetStatusResponse localizing;
  int localized_polls = 0, in_a_room = 0, extending_polls = 0;
  for (int i = 0; i < 120 && localized_polls < 8; ++i) {
    ASSERT_TRUE(robot3->GetStatus(ctx().get(), {}, &localizing).ok());
    const bool extending = localizing.mapping_mode() == v1::MAPPING_MODE_EXTENDING;
    if (!extending) {
      EXPECT_EQ(localizing.mapping_mode(), v1::MAPPING_MODE_LOCALIZING);
    }
    if (extending_polls > 0) {
      EXPECT_TRUE(extending) << "EXTENDING is not left";
    }
    if (extending) ++extending_polls;
    if (localizing.localized()) {
      ++localized_polls;
      if (!extending) {
        EXPECT_GT(localizing.localization_score(), 0.5);
      }
      // The localised pose is in a mapped room (or passing a door).
      v1::RoomAtRequest where;
      where.set_x_m(localizing.pose().x_m());
      where.set_y_m(localizing.pose().y_m());
      v1::Room room;
      if (rooms3->RoomAt(ctx().get(), where, &room).ok()) ++in_a_room;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(250));
  }
  EXPECT_GE(localized_polls, 8) << (*third)->Stderr();
  EXPECT_GE(in_a_room, localized_polls / 2);
  EXPECT_GT(extending_polls, 0);
  v1::GetMapResponse localized_map;
  ASSERT_TRUE(maps3->GetMap(ctx().get(), {}, &localized_map).ok());
  // 0.5 m of slack: new scans of the same walls from elsewhere.
  EXPECT_NEAR(static_cast<double>(localized_map.width()), restored_map.width(), 10.0);
  EXPECT_NEAR(static_cast<double>(localized_map.height()), restored_map.height(), 10.0);

  // NewMap: back to mapping, from an empty graph that grows again.
  v1::NewMapRequest fresh;
  fresh.set_name("second");
  v1::MapInfo created;
  ASSERT_TRUE(maps3->NewMap(ctx().get(), fresh, &created).ok());
  v1::GetStatusResponse mapping_again;
  ASSERT_TRUE(robot3->GetStatus(ctx().get(), {}, &mapping_again).ok());
  EXPECT_EQ(mapping_again.mapping_mode(), v1::MAPPING_MODE_MAPPING);
  EXPECT_EQ(mapping_again.active_map(), "second");
  v1::NavGraph regrown;
  ASSERT_TRUE(rooms3->GetNavGraph(ctx().get(), {}, &regrown).ok());
  EXPECT_LT(regrown.nodes_size(), restored.nodes_size());
  EXPECT_EQ(regrown.places_size(), 0);
  for (int i = 0; i < 40 && regrown.nodes_size() < 3; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(250));
    ASSERT_TRUE(rooms3->GetNavGraph(ctx().get(), {}, &regrown).ok());
  }
  EXPECT_GE(regrown.nodes_size(), 3) << (*third)->Stderr();
}

}  // namespace
}  // namespace seekmap
