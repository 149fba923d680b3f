// Tests of the seekmap client against an in-process fake seekmapd: the four
// seekmap.v1 services with canned answers, served on 127.0.0.1 with a port
// the kernel picks.
#include "clients/cli/cli_commands.h"

#include <google/protobuf/util/json_util.h>
#include <google/protobuf/util/message_differencer.h>
#include <grpcpp/grpcpp.h>
#include <gtest/gtest.h>
#include <stdlib.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <memory>
#include <mutex>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "clients/cli/cli_app.h"
#include "clients/cli/cli_format.h"

namespace seekmap::cli {
namespace {

namespace v1 = ::seekmap::v1;
using ::google::protobuf::util::MessageDifferencer;

// 2024-01-02T03:04:05Z.
constexpr int64_t kJan2 = 1704164645;

google::protobuf::Timestamp At(int64_t seconds) {
  google::protobuf::Timestamp timestamp;
  timestamp.set_seconds(seconds);
  return timestamp;
}

// Remembers the last request of one RPC and how many calls it had.
template <typename Request>
class Recorder {
 public:
  void Record(const Request& request) {
    std::lock_guard<std::mutex> lock(mutex_);
    last_ = request;
    ++calls_;
  }
  Request last() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return last_;
  }
  int calls() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return calls_;
  }

 private:
  mutable std::mutex mutex_;
  Request last_;
  int calls_ = 0;
};

class FakeRobotService final : public v1::RobotService::Service {
 public:
  grpc::Status GetStatus(grpc::ServerContext* context, const v1::GetStatusRequest* request,
                         v1::GetStatusResponse* response) override {
    calls.Record(*request);
    if (hang) {
      // Never answers: the client's deadline has to end the call.
      const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(10);
      while (!context->IsCancelled() && std::chrono::steady_clock::now() < give_up) {
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
      }
      return grpc::Status(grpc::StatusCode::CANCELLED, "gave up");
    }
    std::lock_guard<std::mutex> lock(mutex);
    *response = status;
    return grpc::Status::OK;
  }

  std::mutex mutex;
  v1::GetStatusResponse status;
  std::atomic<bool> hang{false};
  Recorder<v1::GetStatusRequest> calls;
};

class FakeRoomService final : public v1::RoomService::Service {
 public:
  grpc::Status ListRooms(grpc::ServerContext*, const v1::ListRoomsRequest*,
                         v1::ListRoomsResponse* response) override {
    std::lock_guard<std::mutex> lock(mutex);
    *response = rooms;
    return grpc::Status::OK;
  }
  grpc::Status LabelRoom(grpc::ServerContext*, const v1::LabelRoomRequest* request,
                         v1::Room* response) override {
    label_calls.Record(*request);
    if (request->name() == "hall") {
      return grpc::Status(grpc::StatusCode::ALREADY_EXISTS,
                          "room 1 of map \"default\" is already named \"hall\"");
    }
    response->set_room_id(request->room_id());
    response->set_label(request->name());
    response->set_mapped(true);
    return grpc::Status::OK;
  }
  grpc::Status ClearLabel(grpc::ServerContext*, const v1::ClearLabelRequest* request,
                          v1::Room* response) override {
    clear_calls.Record(*request);
    if (request->room_id() == 2) {
      return grpc::Status(grpc::StatusCode::NOT_FOUND, "room 2 has no label");
    }
    response->set_room_id(request->room_id());
    response->set_mapped(true);
    return grpc::Status::OK;
  }

  std::mutex mutex;
  v1::ListRoomsResponse rooms;
  Recorder<v1::LabelRoomRequest> label_calls;
  Recorder<v1::ClearLabelRequest> clear_calls;
};

class FakeObjectService final : public v1::ObjectService::Service {
 public:
  // The one object with images: id 7, "cup".
  static v1::Object Cup() {
    v1::Object cup;
    cup.set_object_id(7);
    cup.set_name("cup");
    *cup.mutable_created_at() = At(kJan2);
    cup.set_model_version(2);
    cup.set_model_bytes(1536);
    cup.set_thumbnail_png(std::string("\x89PNG\r\n\x1a\nthumb\0bytes", 20));
    cup.set_mask_png("\x89PNG\r\n\x1a\nmask");
    return cup;
  }

  grpc::Status ListObjects(grpc::ServerContext*, const v1::ListObjectsRequest*,
                           v1::ListObjectsResponse* response) override {
    std::lock_guard<std::mutex> lock(mutex);
    *response = objects;
    return grpc::Status::OK;
  }
  grpc::Status GetObject(grpc::ServerContext*, const v1::GetObjectRequest* request,
                         v1::Object* response) override {
    get_calls.Record(*request);
    if ((request->object_id() == 0) == request->name().empty()) {
      return grpc::Status(grpc::StatusCode::INVALID_ARGUMENT,
                          "exactly one of object_id and name must be set");
    }
    if (request->object_id() == 7 || request->name() == "cup") {
      *response = Cup();
      return grpc::Status::OK;
    }
    if (request->object_id() == 8 || request->name() == "plate") {
      // An object without a mask.
      *response = Cup();
      response->set_object_id(8);
      response->set_name("plate");
      response->clear_mask_png();
      return grpc::Status::OK;
    }
    return grpc::Status(grpc::StatusCode::NOT_FOUND,
                        request->name().empty()
                            ? "no object with id " + std::to_string(request->object_id())
                            : "no object named \"" + request->name() + "\"");
  }
  grpc::Status RenameObject(grpc::ServerContext*, const v1::RenameObjectRequest* request,
                            v1::Object* response) override {
    rename_calls.Record(*request);
    *response = Cup();
    response->set_object_id(request->object_id());
    response->set_name(request->new_name());
    response->clear_thumbnail_png();
    response->clear_mask_png();
    return grpc::Status::OK;
  }
  grpc::Status DeleteObject(grpc::ServerContext*, const v1::DeleteObjectRequest* request,
                            v1::DeleteObjectResponse*) override {
    delete_calls.Record(*request);
    if (request->object_id() != 7) {
      return grpc::Status(grpc::StatusCode::NOT_FOUND,
                          "no object with id " + std::to_string(request->object_id()));
    }
    return grpc::Status::OK;
  }

  std::mutex mutex;
  v1::ListObjectsResponse objects;
  Recorder<v1::GetObjectRequest> get_calls;
  Recorder<v1::RenameObjectRequest> rename_calls;
  Recorder<v1::DeleteObjectRequest> delete_calls;
};

class FakeMapService final : public v1::MapService::Service {
 public:
  grpc::Status ListMaps(grpc::ServerContext*, const v1::ListMapsRequest*,
                        v1::ListMapsResponse* response) override {
    std::lock_guard<std::mutex> lock(mutex);
    *response = maps;
    return grpc::Status::OK;
  }
  grpc::Status SaveMap(grpc::ServerContext*, const v1::SaveMapRequest* request,
                       v1::MapInfo* response) override {
    save_calls.Record(*request);
    if (request->name() == "kitchen" && !request->overwrite()) {
      return grpc::Status(grpc::StatusCode::ALREADY_EXISTS,
                          "map \"kitchen\" exists; set overwrite to replace it");
    }
    if (request->name() == "busy") {
      return grpc::Status(grpc::StatusCode::UNAVAILABLE, "mapping loop did not answer in time");
    }
    response->set_name(request->name().empty() ? "default" : request->name());
    response->set_laser_scans(600);
    response->set_size_bytes(3 * 1024 * 1024 / 2);
    response->set_active(true);
    return grpc::Status::OK;
  }
  grpc::Status LoadMap(grpc::ServerContext*, const v1::LoadMapRequest* request,
                       v1::MapInfo* response) override {
    load_calls.Record(*request);
    if (request->name() != "kitchen") {
      return grpc::Status(grpc::StatusCode::NOT_FOUND, "no map named \"" + request->name() + "\"");
    }
    response->set_name("kitchen");
    response->set_laser_scans(42);
    response->set_size_bytes(2048);
    response->set_active(true);
    return grpc::Status::OK;
  }
  grpc::Status DeleteMap(grpc::ServerContext*, const v1::DeleteMapRequest* request,
                         v1::DeleteMapResponse*) override {
    delete_calls.Record(*request);
    if (request->name() == "default") {
      return grpc::Status(grpc::StatusCode::FAILED_PRECONDITION,
                          "map \"default\" is active: load another first");
    }
    return grpc::Status::OK;
  }

  std::mutex mutex;
  v1::ListMapsResponse maps;
  Recorder<v1::SaveMapRequest> save_calls;
  Recorder<v1::LoadMapRequest> load_calls;
  Recorder<v1::DeleteMapRequest> delete_calls;
};

class FakeSearchService final : public v1::SearchService::Service {
 public:
  grpc::Status StartSearch(grpc::ServerContext*, const v1::StartSearchRequest* request,
                           v1::Search* response) override {
    start_calls.Record(*request);
    for (const std::string& n : request->object_names()) {
      if (n == "spoon") {
        return grpc::Status(grpc::StatusCode::INVALID_ARGUMENT,
                            "object_names[0]: no object named 'spoon' (ListObjects)");
      }
    }
    *response = Progress(0, v1::Search::RUNNING);
    return grpc::Status::OK;
  }
  grpc::Status WatchSearch(grpc::ServerContext*, const v1::WatchSearchRequest*,
                           grpc::ServerWriter<v1::Search>* writer) override {
    writer->Write(Progress(0, v1::Search::RUNNING));
    writer->Write(Progress(1, v1::Search::RUNNING));
    writer->Write(Progress(2, v1::Search::SUCCEEDED));
    return grpc::Status::OK;
  }
  grpc::Status WhereIs(grpc::ServerContext*, const v1::WhereIsRequest* request,
                       v1::ObjectPlace* response) override {
    if (request->name() != "blue cup") {
      return grpc::Status(grpc::StatusCode::NOT_FOUND,
                          "never seen: '" + request->name() + "' has no place in map 'default'");
    }
    *response = Cup();
    return grpc::Status::OK;
  }
  grpc::Status ListRoomObjects(grpc::ServerContext*, const v1::ListRoomObjectsRequest* request,
                               v1::ListRoomObjectsResponse* response) override {
    response->set_room_id(request->room_id());
    response->set_room_label("kitchen");
    if (request->room_id() == 3) *response->add_objects() = Cup();
    return grpc::Status::OK;
  }

  static v1::ObjectPlace Cup() {
    v1::ObjectPlace p;
    p.set_object_id(7);
    p.set_name("blue cup");
    p.set_x_m(1.25);
    p.set_y_m(-2.5);
    p.set_cov_xx(0.0009);
    p.set_cov_yy(0.0016);
    p.set_room_id(3);
    p.set_room_label("kitchen");
    p.set_sighting_count(2);
    *p.mutable_last_seen() = At(kJan2);
    p.set_sentence("The blue cup is in the kitchen; I saw it 5 minutes ago.");
    return p;
  }
  static v1::Search Progress(uint32_t stop, v1::Search::State state) {
    v1::Search s;
    s.set_search_id(4);
    s.set_state(state);
    s.set_stops_planned(3);
    s.set_stop(stop);
    s.set_views_planned(42);
    s.set_views_done(14 * stop);
    s.set_candidates_checked(40 * stop);
    if (stop == 2) {
      s.set_sightings(2);
      *s.add_found() = Cup();
    }
    return s;
  }

  grpc::Status FetchGoal(grpc::ServerContext*, const v1::FetchGoalRequest* request,
                         v1::FetchGoalResponse* response) override {
    fetch_calls.Record(*request);
    if (request->room_id() == 9) {
      response->set_sentence(
          "I have not seen the blue cup in room 9; I will look at 2 places there.");
      response->add_search_stops()->set_x_m(1.0);
      response->add_search_stops()->set_y_m(2.0);
      return grpc::Status::OK;
    }
    response->set_known(true);
    *response->mutable_object() = Cup();
    response->mutable_approach()->set_x_m(1.25);
    response->mutable_approach()->set_y_m(-1.9);
    response->mutable_approach()->set_theta_rad(-1.5708);
    response->add_path();
    response->add_path();
    response->set_path_length_m(4.25);
    response->set_sentence("I will drive 4.2 m to the blue cup in the kitchen and pick it up.");
    return grpc::Status::OK;
  }

  Recorder<v1::StartSearchRequest> start_calls;
  Recorder<v1::FetchGoalRequest> fetch_calls;
};

v1::GetStatusResponse CannedStatus() {
  v1::GetStatusResponse status;
  status.set_version("0.1.0+g1234567");
  *status.mutable_started_at() = At(kJan2);
  status.set_uptime_s(3723.5);
  status.set_active_map("default");
  status.mutable_pose()->set_x_m(1.25);
  status.mutable_pose()->set_y_m(-0.5);
  status.mutable_pose()->set_theta_rad(1.5707963);
  status.set_healthy(false);
  v1::SourceStatus* source = status.mutable_source();
  source->set_kind("replay");
  source->set_description("/data/intel.clf");
  source->set_state(v1::SOURCE_STATE_RUNNING);
  source->set_progress(0.42);
  source->set_messages(1234);
  source->set_laser_scans(600);
  source->set_odometry_readings(634);
  source->set_skipped_lines(3);
  source->set_speed(1);
  source->set_log_time_s(12.34);
  source->set_log_duration_s(45.6);
  v1::LoopStatus* intake = status.add_loops();
  intake->set_name("sensor_intake");
  intake->set_period_us(10'000);
  intake->set_last_latency_us(123);
  intake->set_max_latency_us(1'500);
  intake->set_cycles(12'345);
  intake->set_healthy(true);
  v1::LoopStatus* mapping = status.add_loops();
  mapping->set_name("mapping");
  mapping->set_period_us(100'000);
  mapping->set_last_latency_us(25'000);
  mapping->set_max_latency_us(250'000);
  mapping->set_cycles(1'234);
  mapping->set_deadline_misses(2);
  mapping->set_healthy(false);
  return status;
}

// Local times in expectations are UTC.
class UtcTest : public ::testing::Test {
 protected:
  void SetUp() override {
    ::setenv("TZ", "UTC", 1);
    ::tzset();
  }
};

class CliTest : public UtcTest {
 protected:
  void SetUp() override {
    UtcTest::SetUp();
    robot_.status = CannedStatus();
    grpc::ServerBuilder builder;
    builder.AddListeningPort("127.0.0.1:0", grpc::InsecureServerCredentials(), &port_);
    builder.RegisterService(&robot_);
    builder.RegisterService(&rooms_);
    builder.RegisterService(&objects_);
    builder.RegisterService(&maps_);
    builder.RegisterService(&search_);
    server_ = builder.BuildAndStart();
    ASSERT_NE(server_, nullptr);
    ASSERT_GT(port_, 0);
  }
  void TearDown() override {
    if (server_) server_->Shutdown(std::chrono::system_clock::now() + std::chrono::seconds(2));
  }

  std::string Address() const { return "127.0.0.1:" + std::to_string(port_); }

  // Runs `seekmap --server ADDRESS ARGS...`; output in out_ and err_.
  int Run(std::vector<std::string> args) {
    args.insert(args.begin(), {"--server", Address()});
    return RunRaw(args);
  }
  // Runs `seekmap ARGS...` as given.
  int RunRaw(const std::vector<std::string>& args) {
    std::ostringstream out, err;
    CliEnvironment env;
    env.version = "9.9.9+test";
    const int rc = RunCli(args, env, out, err);
    out_ = out.str();
    err_ = err.str();
    return rc;
  }

  // A fresh file name in the test's temporary directory.
  std::string TempPath(const std::string& name) const {
    const auto dir =
        std::filesystem::temp_directory_path() / ("seekmap_cli_test." + std::to_string(::getpid()));
    std::filesystem::create_directories(dir);
    return (dir / name).string();
  }

  static std::string ReadFile(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }

  FakeRobotService robot_;
  FakeRoomService rooms_;
  FakeObjectService objects_;
  FakeMapService maps_;
  FakeSearchService search_;
  std::unique_ptr<grpc::Server> server_;
  int port_ = 0;
  std::string out_;
  std::string err_;
};

// --- Usage and argument errors ------------------------------------------------

TEST_F(CliTest, HelpListsEveryCommandAndOption) {
  for (const std::vector<std::string>& args :
       {std::vector<std::string>{}, {"--help"}, {"-h"}, {"help"}, {"rooms", "--help"}}) {
    SCOPED_TRACE(testing::PrintToString(args));
    EXPECT_EQ(RunRaw(args), kExitOk);
    EXPECT_EQ(out_, UsageText());
    EXPECT_EQ(err_, "");
  }
  for (const char* word : {"status",
                           "rooms",
                           "label ROOM_ID NAME...",
                           "unlabel ROOM_ID",
                           "objects",
                           "object ID_OR_NAME",
                           "--save-thumbnail FILE",
                           "--save-mask FILE",
                           "rename ID NEW_NAME...",
                           "delete-object ID",
                           "maps",
                           "save-map [NAME] [--overwrite]",
                           "load-map NAME",
                           "delete-map NAME",
                           "search [--room ROOM_ID]... [NAME...]",
                           "search-status",
                           "cancel-search",
                           "where NAME...",
                           "room-objects ROOM_ID",
                           "fetch [--room ROOM_ID] NAME...",
                           "help",
                           "--server ADDR",
                           "--json",
                           "--timeout SECONDS",
                           "--help",
                           "--version",
                           "SEEKMAP_SERVER",
                           "127.0.0.1:50051",
                           "unix:/path"}) {
    EXPECT_NE(UsageText().find(word), std::string::npos) << word;
  }
  EXPECT_EQ(robot_.calls.calls(), 0);
}

TEST_F(CliTest, Version) {
  EXPECT_EQ(RunRaw({"--version"}), kExitOk);
  EXPECT_EQ(out_, "seekmap 9.9.9+test\n");
}

TEST_F(CliTest, UnknownCommandIsAUsageError) {
  EXPECT_EQ(Run({"frobnicate"}), kExitUsage);
  EXPECT_EQ(out_, "");
  EXPECT_EQ(err_,
            "seekmap: unknown command \"frobnicate\"\n"
            "Run 'seekmap --help' for every command and option.\n");
}

TEST_F(CliTest, BadArgumentsAreUsageErrors) {
  struct Case {
    std::vector<std::string> args;
    std::string message;
  };
  const Case cases[] = {
      {{"--frob", "status"}, "seekmap: unknown option \"--frob\"\n"},
      {{"status", "extra"}, "seekmap: status: unexpected argument \"extra\"\n"},
      {{"label", "3"}, "seekmap: label: missing arguments\nusage: seekmap label ROOM_ID NAME...\n"},
      {{"label", "kitchen", "3"},
       "seekmap: label: ROOM_ID must be a positive integer, got \"kitchen\"\n"},
      {{"label", "0", "kitchen"},
       "seekmap: label: ROOM_ID must be a positive integer, got \"0\"\n"},
      {{"unlabel", "-3"}, "seekmap: unknown option \"-3\"\n"},
      {{"unlabel", "99999999999999999999"},
       "seekmap: unlabel: ROOM_ID must be a positive integer, got \"99999999999999999999\"\n"},
      {{"unlabel", "1", "2"}, "seekmap: unlabel: unexpected argument \"2\"\n"},
      {{"rename", "7"}, "seekmap: rename: missing arguments\n"},
      {{"delete-object", "x7"}, "seekmap: delete-object: ID must be a positive integer"},
      {{"object"}, "seekmap: object: missing arguments\n"},
      {{"object", "0"}, "seekmap: object: \"0\" is not a valid object id"},
      {{"object", "7", "--save-thumbnail"}, "seekmap: option --save-thumbnail needs a value\n"},
      {{"object", "7", "--save-mask="}, "seekmap: option --save-mask needs a non-empty value\n"},
      {{"load-map"}, "seekmap: load-map: missing arguments\nusage: seekmap load-map NAME\n"},
      {{"load-map", "kitchen", "--overwrite"}, "seekmap: load-map takes no option --overwrite\n"},
      {{"maps", "--name"}, "seekmap: maps takes no option --name\n"},
      {{"save-map", "a", "b"}, "seekmap: save-map: unexpected argument \"b\"\n"},
      {{"--timeout", "soon", "status"},
       "seekmap: --timeout needs a positive number of seconds, got \"soon\"\n"},
      {{"--timeout", "0", "status"},
       "seekmap: --timeout needs a positive number of seconds, got \"0\"\n"},
      {{"--json=yes", "status"}, "seekmap: option --json takes no value\n"},
      {{"search", "--room", "kitchen"},
       "seekmap: search: --room needs a positive integer ROOM_ID, got \"kitchen\"\n"},
      {{"where"}, "seekmap: where: missing arguments\n"},
      {{"room-objects", "0"}, "seekmap: room-objects: ROOM_ID must be a positive integer"},
      {{"rooms", "--room", "3"}, "seekmap: rooms takes no option --room\n"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(testing::PrintToString(c.args));
    EXPECT_EQ(Run(c.args), kExitUsage);
    EXPECT_EQ(out_, "");
    EXPECT_EQ(err_.rfind(c.message, 0), 0u) << err_;
    EXPECT_NE(err_.find("seekmap --help"), std::string::npos) << err_;
  }
  EXPECT_EQ(RunRaw({"status", "--server"}), kExitUsage);
  EXPECT_EQ(err_.rfind("seekmap: option --server needs a value\n", 0), 0u) << err_;

  // Nothing reached the server.
  EXPECT_EQ(robot_.calls.calls(), 0);
  EXPECT_EQ(rooms_.label_calls.calls() + rooms_.clear_calls.calls(), 0);
  EXPECT_EQ(objects_.get_calls.calls() + objects_.rename_calls.calls(), 0);
  EXPECT_EQ(maps_.save_calls.calls() + maps_.load_calls.calls(), 0);
}

// --- Connection problems -----------------------------------------------------

TEST_F(CliTest, UnreachableServerNamesTheAddressAndHintsAtServerOption) {
  const std::string address = "unix:" + TempPath("no-such.sock");
  EXPECT_EQ(RunRaw({"--server", address, "status"}), kExitFailure);
  EXPECT_EQ(out_, "");
  EXPECT_EQ(err_.rfind("seekmap: GetStatus failed: UNAVAILABLE", 0), 0u) << err_;
  EXPECT_NE(err_.find("cannot connect to seekmapd at " + address), std::string::npos) << err_;
  EXPECT_NE(err_.find("--server ADDR"), std::string::npos) << err_;
  EXPECT_NE(err_.find("SEEKMAP_SERVER"), std::string::npos) << err_;
}

TEST_F(CliTest, ServerSideUnavailableGetsNoConnectionHint) {
  EXPECT_EQ(Run({"save-map", "busy"}), kExitFailure);
  EXPECT_EQ(err_, "seekmap: SaveMap failed: UNAVAILABLE: mapping loop did not answer in time\n");
}

TEST_F(CliTest, TimeoutEndsTheCall) {
  robot_.hang = true;
  const auto start = std::chrono::steady_clock::now();
  EXPECT_EQ(Run({"--timeout", "0.2", "status"}), kExitFailure);
  EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(5));
  EXPECT_EQ(err_.rfind("seekmap: GetStatus failed: DEADLINE_EXCEEDED", 0), 0u) << err_;
  EXPECT_NE(err_.find("within 0.2 s; allow longer with --timeout SECONDS"), std::string::npos)
      << err_;
}

// --- status ------------------------------------------------------------------

TEST_F(CliTest, StatusText) {
  EXPECT_EQ(Run({"status"}), kExitOk);
  EXPECT_EQ(err_, "");
  EXPECT_EQ(out_,
            "version:      0.1.0+g1234567\n"
            "started:      2024-01-02T03:04:05+00:00\n"
            "uptime:       1h 02m 03s\n"
            "active map:   default\n"
            "pose:         x 1.250 m, y -0.500 m, theta 1.571 rad\n"
            "healthy:      no\n"
            "\n"
            "source:       replay\n"
            "description:  /data/intel.clf\n"
            "state:        running\n"
            "progress:     42.0 %\n"
            "messages:     1234 (600 laser scans, 634 odometry readings)\n"
            "skipped:      3 lines\n"
            "log time:     12.3 s of 45.6 s, speed 1x\n"
            "error:        -\n"
            "\n"
            "LOOP           PERIOD MS  LAST MS   MAX MS  CYCLES  DEADLINE MISSES  HEALTHY\n"
            "sensor_intake     10.000    0.123    1.500   12345                0  yes\n"
            "mapping          100.000   25.000  250.000    1234                2  no\n");
}

TEST_F(CliTest, StatusOfAnIdleDaemonWithAFailedSource) {
  v1::GetStatusResponse status;
  status.set_version("0.1.0");
  status.set_active_map("default");
  status.mutable_source()->set_kind("replay");
  status.mutable_source()->set_state(v1::SOURCE_STATE_FAILED);
  status.mutable_source()->set_error("intel.clf:123: bad FLASER line");
  {
    std::lock_guard<std::mutex> lock(robot_.mutex);
    robot_.status = status;
  }
  EXPECT_EQ(Run({"status"}), kExitOk);
  EXPECT_NE(out_.find("pose:         -\n"), std::string::npos) << out_;
  EXPECT_NE(out_.find("started:      -\n"), std::string::npos) << out_;
  EXPECT_NE(out_.find("state:        failed\n"), std::string::npos) << out_;
  EXPECT_NE(out_.find("error:        intel.clf:123: bad FLASER line\n"), std::string::npos) << out_;
  EXPECT_EQ(out_.find("log time:"), std::string::npos) << out_;
  EXPECT_EQ(out_.substr(out_.size() - 11), "(no loops)\n");
}

TEST_F(CliTest, StatusJsonIsTheResponseInProto3JsonMapping) {
  EXPECT_EQ(Run({"--json", "status"}), kExitOk);
  EXPECT_EQ(err_, "");
  v1::GetStatusResponse parsed;
  ASSERT_TRUE(google::protobuf::util::JsonStringToMessage(out_, &parsed).ok()) << out_;
  EXPECT_TRUE(MessageDifferencer::Equals(parsed, CannedStatus())) << out_;
  // lowerCamelCase names, and fields at their default value are printed too.
  EXPECT_NE(out_.find("\"activeMap\": \"default\""), std::string::npos) << out_;
  EXPECT_NE(out_.find("\"deadlineMisses\": \"0\""), std::string::npos) << out_;
  EXPECT_NE(out_.find("\"error\": \"\""), std::string::npos) << out_;
  EXPECT_NE(out_.find("\"startedAt\": \"2024-01-02T03:04:05Z\""), std::string::npos) << out_;
  EXPECT_EQ(out_.find("active_map"), std::string::npos) << out_;
  EXPECT_EQ(out_.front(), '{');
  EXPECT_EQ(out_.substr(out_.size() - 2), "}\n");
}

// --- rooms -------------------------------------------------------------------

TEST_F(CliTest, RoomsTable) {
  {
    std::lock_guard<std::mutex> lock(rooms_.mutex);
    rooms_.rooms.set_map("default");
    auto* room = rooms_.rooms.add_rooms();
    room->set_room_id(1);
    room->set_label("hall");
    room->set_mapped(true);
    room->set_area_m2(12.34);
    room->set_nodes(3);
    room->set_robot_inside(true);
    room = rooms_.rooms.add_rooms();
    room->set_room_id(2);
    room->set_mapped(true);
    room->set_area_m2(7.0);
    room->set_nodes(1);
    room = rooms_.rooms.add_rooms();
    room->set_room_id(12);
    room->set_label("Küche");
    room->set_mapped(false);
  }
  EXPECT_EQ(Run({"rooms"}), kExitOk);
  EXPECT_EQ(out_,
            "map: default\n"
            "ROOM ID  LABEL  MAPPED  AREA M2  NODES  ROBOT\n"
            "      1  hall   yes        12.3      3  here\n"
            "      2  -      yes         7.0      1\n"
            "     12  Küche  no            -      -\n");
}

TEST_F(CliTest, NoRooms) {
  {
    std::lock_guard<std::mutex> lock(rooms_.mutex);
    rooms_.rooms.set_map("default");
  }
  EXPECT_EQ(Run({"rooms"}), kExitOk);
  EXPECT_EQ(out_, "map: default\n(no rooms)\n");
}

TEST_F(CliTest, RoomsJsonPrintsDefaultsAndOptionsMayFollowTheCommand) {
  {
    std::lock_guard<std::mutex> lock(rooms_.mutex);
    rooms_.rooms.set_map("default");
    rooms_.rooms.add_rooms()->set_room_id(5);
  }
  EXPECT_EQ(Run({"rooms", "--json"}), kExitOk);
  v1::ListRoomsResponse parsed;
  ASSERT_TRUE(google::protobuf::util::JsonStringToMessage(out_, &parsed).ok()) << out_;
  ASSERT_EQ(parsed.rooms_size(), 1);
  EXPECT_EQ(parsed.rooms(0).room_id(), 5u);
  EXPECT_NE(out_.find("\"roomId\": \"5\""), std::string::npos) << out_;
  EXPECT_NE(out_.find("\"label\": \"\""), std::string::npos) << out_;
  EXPECT_NE(out_.find("\"mapped\": false"), std::string::npos) << out_;
}

TEST_F(CliTest, LabelJoinsTheNameWords) {
  EXPECT_EQ(Run({"label", "3", "living", "room"}), kExitOk);
  EXPECT_EQ(rooms_.label_calls.last().room_id(), 3u);
  EXPECT_EQ(rooms_.label_calls.last().name(), "living room");
  EXPECT_EQ(out_, "Room 3 is now labelled \"living room\".\n");
  EXPECT_EQ(err_, "");
}

TEST_F(CliTest, LabelAfterDoubleDashMayStartWithADash) {
  EXPECT_EQ(Run({"label", "--", "3", "-x-"}), kExitOk);
  EXPECT_EQ(rooms_.label_calls.last().name(), "-x-");
}

TEST_F(CliTest, LabelErrorIsReportedWithRpcAndCodeName) {
  EXPECT_EQ(Run({"label", "4", "hall"}), kExitFailure);
  EXPECT_EQ(out_, "");
  EXPECT_EQ(err_,
            "seekmap: LabelRoom failed: ALREADY_EXISTS: room 1 of map \"default\" is already named "
            "\"hall\"\n");
}

TEST_F(CliTest, Unlabel) {
  EXPECT_EQ(Run({"unlabel", "3"}), kExitOk);
  EXPECT_EQ(rooms_.clear_calls.last().room_id(), 3u);
  EXPECT_EQ(out_, "Room 3 has no label now.\n");

  EXPECT_EQ(Run({"unlabel", "2"}), kExitFailure);
  EXPECT_EQ(out_, "");
  EXPECT_EQ(err_, "seekmap: ClearLabel failed: NOT_FOUND: room 2 has no label\n");
}

// --- objects -----------------------------------------------------------------

TEST_F(CliTest, ObjectsTable) {
  {
    std::lock_guard<std::mutex> lock(objects_.mutex);
    v1::Object cup = FakeObjectService::Cup();
    cup.clear_thumbnail_png();
    cup.clear_mask_png();
    *objects_.objects.add_objects() = cup;
    v1::Object* teapot = objects_.objects.add_objects();
    teapot->set_object_id(12);
    teapot->set_name("teapot");
    *teapot->mutable_created_at() = At(kJan2 + 86400 + 3600);
    teapot->set_model_bytes(5 * 1024 * 1024 + 1024 * 1024 / 4);
  }
  EXPECT_EQ(Run({"objects"}), kExitOk);
  EXPECT_EQ(out_,
            "ID  NAME    CREATED                    MODEL SIZE\n"
            " 7  cup     2024-01-02T03:04:05+00:00     1.5 KiB\n"
            "12  teapot  2024-01-03T04:04:05+00:00     5.2 MiB\n");
}

TEST_F(CliTest, NoObjects) {
  EXPECT_EQ(Run({"objects"}), kExitOk);
  EXPECT_EQ(out_, "(no objects)\n");
  EXPECT_EQ(Run({"--json", "objects"}), kExitOk);
  EXPECT_EQ(out_, "{\n \"objects\": []\n}\n");
}

TEST_F(CliTest, ObjectByIdByNameAndNumericName) {
  EXPECT_EQ(Run({"object", "7"}), kExitOk);
  EXPECT_EQ(objects_.get_calls.last().object_id(), 7u);
  EXPECT_EQ(objects_.get_calls.last().name(), "");
  EXPECT_EQ(out_,
            "id:           7\n"
            "name:         cup\n"
            "created:      2024-01-02T03:04:05+00:00\n"
            "model:        1.5 KiB (1536 bytes), format version 2\n"
            "thumbnail:    20 B PNG\n"
            "mask:         12 B PNG\n");

  EXPECT_EQ(Run({"object", "cup"}), kExitOk);
  EXPECT_EQ(objects_.get_calls.last().object_id(), 0u);
  EXPECT_EQ(objects_.get_calls.last().name(), "cup");

  EXPECT_EQ(Run({"object", "--name", "42"}), kExitFailure);
  EXPECT_EQ(objects_.get_calls.last().object_id(), 0u);
  EXPECT_EQ(objects_.get_calls.last().name(), "42");
  EXPECT_EQ(err_, "seekmap: GetObject failed: NOT_FOUND: no object named \"42\"\n");

  EXPECT_EQ(Run({"object", "9"}), kExitFailure);
  EXPECT_EQ(out_, "");
  EXPECT_EQ(err_, "seekmap: GetObject failed: NOT_FOUND: no object with id 9\n");
}

TEST_F(CliTest, ObjectSavesThumbnailAndMask) {
  const std::string thumbnail = TempPath("thumb.png");
  const std::string mask = TempPath("mask.png");
  std::filesystem::remove(thumbnail);
  std::filesystem::remove(mask);
  EXPECT_EQ(Run({"object", "7", "--save-thumbnail", thumbnail, "--save-mask=" + mask}), kExitOk);
  EXPECT_EQ(err_, "");
  EXPECT_EQ(ReadFile(thumbnail), FakeObjectService::Cup().thumbnail_png());
  EXPECT_EQ(ReadFile(mask), FakeObjectService::Cup().mask_png());
  EXPECT_NE(out_.find("Saved the thumbnail to " + thumbnail + ".\n"), std::string::npos) << out_;
  EXPECT_NE(out_.find("Saved the mask to " + mask + ".\n"), std::string::npos) << out_;
  // No temporary file left behind.
  EXPECT_EQ(std::distance(
                std::filesystem::directory_iterator(std::filesystem::path(thumbnail).parent_path()),
                std::filesystem::directory_iterator()),
            2);
}

TEST_F(CliTest, ObjectWithoutMaskCannotSaveIt) {
  const std::string mask = TempPath("plate-mask.png");
  std::filesystem::remove(mask);
  EXPECT_EQ(Run({"object", "plate", "--save-mask", mask}), kExitFailure);
  EXPECT_EQ(err_, "seekmap: object 8 has no mask; nothing written to " + mask + "\n");
  EXPECT_FALSE(std::filesystem::exists(mask));
}

TEST_F(CliTest, ObjectSaveToUnwritablePathFails) {
  const std::string path = TempPath("no-such-dir/thumb.png");
  EXPECT_EQ(Run({"object", "7", "--save-thumbnail", path}), kExitFailure);
  EXPECT_EQ(err_.rfind("seekmap: cannot write the thumbnail to " + path + ": ", 0), 0u) << err_;
}

TEST_F(CliTest, ObjectJsonCarriesTheImagesInBase64AndSavesQuietly) {
  const std::string thumbnail = TempPath("json-thumb.png");
  EXPECT_EQ(Run({"--json", "object", "cup", "--save-thumbnail", thumbnail}), kExitOk);
  v1::Object parsed;
  ASSERT_TRUE(google::protobuf::util::JsonStringToMessage(out_, &parsed).ok()) << out_;
  EXPECT_TRUE(MessageDifferencer::Equals(parsed, FakeObjectService::Cup())) << out_;
  EXPECT_NE(out_.find("\"thumbnailPng\": \""), std::string::npos) << out_;
  EXPECT_EQ(ReadFile(thumbnail), FakeObjectService::Cup().thumbnail_png());
}

TEST_F(CliTest, RenameObject) {
  EXPECT_EQ(Run({"rename", "7", "coffee", "mug"}), kExitOk);
  EXPECT_EQ(objects_.rename_calls.last().object_id(), 7u);
  EXPECT_EQ(objects_.rename_calls.last().new_name(), "coffee mug");
  EXPECT_EQ(out_, "Object 7 is now named \"coffee mug\".\n");
}

TEST_F(CliTest, DeleteObject) {
  EXPECT_EQ(Run({"delete-object", "7"}), kExitOk);
  EXPECT_EQ(out_, "Deleted object 7.\n");
  EXPECT_EQ(Run({"--json", "delete-object", "7"}), kExitOk);
  EXPECT_EQ(out_, "{}\n");

  EXPECT_EQ(Run({"delete-object", "9"}), kExitFailure);
  EXPECT_EQ(objects_.delete_calls.last().object_id(), 9u);
  EXPECT_EQ(err_, "seekmap: DeleteObject failed: NOT_FOUND: no object with id 9\n");
}

// --- maps --------------------------------------------------------------------

TEST_F(CliTest, MapsTableMarksTheActiveMap) {
  {
    std::lock_guard<std::mutex> lock(maps_.mutex);
    v1::MapInfo* map = maps_.maps.add_maps();
    map->set_name("default");
    map->set_laser_scans(12'000);
    map->set_size_bytes(3 * 1024 * 1024 / 2);
    *map->mutable_updated_at() = At(kJan2);
    map->set_active(true);
    map = maps_.maps.add_maps();
    map->set_name("kitchen");
    map->set_size_bytes(512);
  }
  EXPECT_EQ(Run({"maps"}), kExitOk);
  EXPECT_EQ(out_,
            "NAME     ACTIVE  SCANS     SIZE  UPDATED\n"
            "default  *       12000  1.5 MiB  2024-01-02T03:04:05+00:00\n"
            "kitchen              0    512 B  -\n");
}

TEST_F(CliTest, NoMaps) {
  EXPECT_EQ(Run({"maps"}), kExitOk);
  EXPECT_EQ(out_, "(no maps)\n");
}

TEST_F(CliTest, SaveMap) {
  EXPECT_EQ(Run({"save-map"}), kExitOk);
  EXPECT_EQ(maps_.save_calls.last().name(), "");
  EXPECT_FALSE(maps_.save_calls.last().overwrite());
  EXPECT_EQ(out_, "Saved map \"default\" (600 scans, 1.5 MiB, active).\n");

  EXPECT_EQ(Run({"save-map", "kitchen"}), kExitFailure);
  EXPECT_EQ(err_,
            "seekmap: SaveMap failed: ALREADY_EXISTS: map \"kitchen\" exists; set overwrite to "
            "replace it\n");

  EXPECT_EQ(Run({"save-map", "--overwrite", "kitchen"}), kExitOk);
  EXPECT_EQ(maps_.save_calls.last().name(), "kitchen");
  EXPECT_TRUE(maps_.save_calls.last().overwrite());

  EXPECT_EQ(Run({"--json", "save-map", "attic"}), kExitOk);
  v1::MapInfo parsed;
  ASSERT_TRUE(google::protobuf::util::JsonStringToMessage(out_, &parsed).ok()) << out_;
  EXPECT_EQ(parsed.name(), "attic");
  EXPECT_NE(out_.find("\"formatVersion\": 0"), std::string::npos) << out_;
}

TEST_F(CliTest, LoadMap) {
  EXPECT_EQ(Run({"load-map", "kitchen"}), kExitOk);
  EXPECT_EQ(out_, "Loaded map \"kitchen\" (42 scans, 2.0 KiB, active).\n");
  EXPECT_EQ(Run({"load-map", "attic"}), kExitFailure);
  EXPECT_EQ(maps_.load_calls.last().name(), "attic");
  EXPECT_EQ(err_, "seekmap: LoadMap failed: NOT_FOUND: no map named \"attic\"\n");
}

TEST_F(CliTest, DeleteMap) {
  EXPECT_EQ(Run({"delete-map", "kitchen"}), kExitOk);
  EXPECT_EQ(out_, "Deleted map \"kitchen\".\n");
  EXPECT_EQ(Run({"delete-map", "default"}), kExitFailure);
  EXPECT_EQ(err_,
            "seekmap: DeleteMap failed: FAILED_PRECONDITION: map \"default\" is active: load "
            "another first\n");
}

// --- The command layer on its own, over an in-process channel -----------------

TEST_F(CliTest, SearchStartsAndFollowsToTheEnd) {
  EXPECT_EQ(Run({"search", "--room", "3", "blue cup", "--room=5"}), kExitOk) << err_;
  ASSERT_EQ(search_.start_calls.calls(), 1);
  const v1::StartSearchRequest sent = search_.start_calls.last();
  ASSERT_EQ(sent.object_names_size(), 1);
  EXPECT_EQ(sent.object_names(0), "blue cup");
  ASSERT_EQ(sent.room_ids_size(), 2);
  EXPECT_EQ(sent.room_ids(0), 3u);
  EXPECT_EQ(sent.room_ids(1), 5u);
  EXPECT_EQ(out_,
            "Search 4 running: stop 1 of 3, views 0 of 42, 0 candidates checked, 0 sightings\n"
            "Search 4 running: stop 2 of 3, views 14 of 42, 40 candidates checked, 0 sightings\n"
            "Search 4 succeeded: stop 3 of 3, views 28 of 42, 80 candidates checked, 2 "
            "sightings\n"
            "  found blue cup in kitchen at (1.25, -2.50) +- 0.05 m\n");
  EXPECT_EQ(Run({"search", "spoon"}), kExitFailure);
  EXPECT_NE(err_.find("StartSearch failed: INVALID_ARGUMENT: object_names[0]"), std::string::npos)
      << err_;
}

TEST_F(CliTest, WhereAndRoomObjects) {
  EXPECT_EQ(Run({"where", "blue", "cup"}), kExitOk) << err_;
  EXPECT_EQ(
      out_,
      "The blue cup is in the kitchen; I saw it 5 minutes ago.\n"
      "  blue cup in kitchen at (1.25, -2.50) +- 0.05 m, last seen 2024-01-02T03:04:05+00:00, 2 "
      "sightings\n");
  EXPECT_EQ(Run({"where", "spoon"}), kExitFailure);
  EXPECT_NE(err_.find("WhereIs failed: NOT_FOUND: never seen"), std::string::npos) << err_;
  EXPECT_EQ(Run({"room-objects", "3"}), kExitOk);
  EXPECT_NE(out_.find("blue cup"), std::string::npos) << out_;
  EXPECT_NE(out_.find("1.25"), std::string::npos) << out_;
  EXPECT_EQ(Run({"room-objects", "4"}), kExitOk);
  EXPECT_EQ(out_, "(no objects placed in kitchen)\n");
}

TEST_F(CliTest, FetchShowsTheApproachOrTheSearchPlan) {
  EXPECT_EQ(Run({"fetch", "blue", "cup", "--room", "3"}), kExitOk) << err_;
  EXPECT_EQ(search_.fetch_calls.last().name(), "blue cup");
  EXPECT_EQ(search_.fetch_calls.last().room_id(), 3u);
  EXPECT_EQ(out_,
            "I will drive 4.2 m to the blue cup in the kitchen and pick it up.\n"
            "  approach (1.25, -1.90) heading -1.57 rad, path 4.2 m over 2 waypoints\n");
  EXPECT_EQ(Run({"fetch", "blue cup", "--room", "9"}), kExitOk);
  EXPECT_EQ(out_,
            "I have not seen the blue cup in room 9; I will look at 2 places there.\n"
            "  stop (1.00, 0.00)\n  stop (0.00, 2.00)\n");
  EXPECT_EQ(Run({"fetch", "cup", "--room", "3", "--room", "4"}), kExitUsage);
}

TEST_F(CliTest, CommandsOverAnInProcessChannel) {
  {
    std::lock_guard<std::mutex> lock(rooms_.mutex);
    rooms_.rooms.set_map("attic");
  }
  std::ostringstream out, err;
  CommandOptions options;
  options.server = "in-process";
  Commands commands(server_->InProcessChannel(grpc::ChannelArguments()), options, out, err);
  EXPECT_EQ(commands.Rooms(), kExitOk);
  EXPECT_EQ(commands.ClearLabel(2), kExitFailure);
  EXPECT_EQ(out.str(), "map: attic\n(no rooms)\n");
  EXPECT_EQ(err.str(), "seekmap: ClearLabel failed: NOT_FOUND: room 2 has no label\n");
}

// --- Formatting helpers --------------------------------------------------------

TEST(StatusCodeNameTest, NamesEveryCode) {
  EXPECT_EQ(StatusCodeName(grpc::StatusCode::OK), "OK");
  EXPECT_EQ(StatusCodeName(grpc::StatusCode::NOT_FOUND), "NOT_FOUND");
  EXPECT_EQ(StatusCodeName(grpc::StatusCode::UNAUTHENTICATED), "UNAUTHENTICATED");
  EXPECT_EQ(StatusCodeName(static_cast<grpc::StatusCode>(42)), "CODE_42");
}

TEST(DefaultServerTest, FromEnvironmentElseLocalhost) {
  EXPECT_EQ(DefaultServer(nullptr), "127.0.0.1:50051");
  EXPECT_EQ(DefaultServer(""), "127.0.0.1:50051");
  EXPECT_EQ(DefaultServer("unix:/run/seekmap/api.sock"), "unix:/run/seekmap/api.sock");
}

TEST(FormatTest, Bytes) {
  EXPECT_EQ(FormatBytes(0), "0 B");
  EXPECT_EQ(FormatBytes(1023), "1023 B");
  EXPECT_EQ(FormatBytes(1024), "1.0 KiB");
  EXPECT_EQ(FormatBytes(1536), "1.5 KiB");
  EXPECT_EQ(FormatBytes(1024 * 1024 - 1), "1.0 MiB");
  EXPECT_EQ(FormatBytes(5ull * 1024 * 1024 * 1024), "5.0 GiB");
  EXPECT_EQ(FormatBytes(UINT64_MAX), "16.0 EiB");
}

TEST(FormatTest, Durations) {
  EXPECT_EQ(FormatDuration(0), "0.0 s");
  EXPECT_EQ(FormatDuration(59.94), "59.9 s");
  EXPECT_EQ(FormatDuration(65), "1m 05s");
  EXPECT_EQ(FormatDuration(3723.9), "1h 02m 03s");
  EXPECT_EQ(FormatDuration(2 * 86400 + 3 * 3600 + 4 * 60 + 5), "2d 03h 04m 05s");
  EXPECT_EQ(FormatDuration(-1), "-");
}

TEST(FormatTest, MicrosAsMillis) {
  EXPECT_EQ(FormatMicrosAsMillis(0), "0.000");
  EXPECT_EQ(FormatMicrosAsMillis(1500), "1.500");
  EXPECT_EQ(FormatMicrosAsMillis(250'007), "250.007");
}

class LocalTimeTest : public UtcTest {};

TEST_F(LocalTimeTest, Iso8601WithOffset) {
  EXPECT_EQ(FormatLocalTime(At(kJan2)), "2024-01-02T03:04:05+00:00");
  EXPECT_EQ(FormatLocalTime(google::protobuf::Timestamp()), "-");
  ::setenv("TZ", "CET-1", 1);  // POSIX rule: UTC+1, no tz database needed.
  ::tzset();
  EXPECT_EQ(FormatLocalTime(At(kJan2)), "2024-01-02T04:04:05+01:00");
}

TEST(TableTest, AlignsUtf8AndSanitisesControlCharacters) {
  Table table({{"NAME"}, {"N", Table::Align::kRight}});
  table.AddRow({"Küche", "1"});
  table.AddRow({"a\nb", "100"});
  std::ostringstream out;
  table.Print(out);
  EXPECT_EQ(out.str(),
            "NAME     N\n"
            "Küche    1\n"
            "a?b    100\n");
  EXPECT_EQ(DisplayWidth("Küche"), 5u);
}

}  // namespace
}  // namespace seekmap::cli
