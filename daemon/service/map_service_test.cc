// MapService's LoadMap and NewMap against a real SQLite store and a real
// Mapper whose loop the test runs (or stalls): after every failure the
// store's active map and the loop's session still agree.
#include "daemon/service/map_service.h"

#include <sqlite3.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <memory>
#include <string>
#include <thread>

#include "absl/strings/str_cat.h"
#include "daemon/runtime/runtime.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace seekmap::service {
namespace {

using std::chrono::milliseconds;
using ::testing::HasSubstr;

// Runs the mapping loop's cycles on a thread of its own while running.
class LoopPump {
 public:
  explicit LoopPump(runtime::Mapper* mapper) : mapper_(mapper) {}
  ~LoopPump() { Stop(); }
  void Start() {
    if (thread_.joinable()) return;
    stop_ = false;
    thread_ = std::thread([this] {
      while (!stop_.load()) {
        mapper_->Cycle();
        std::this_thread::sleep_for(milliseconds(2));
      }
    });
  }
  void Stop() {
    stop_ = true;
    if (thread_.joinable()) thread_.join();
  }

 private:
  runtime::Mapper* mapper_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

class MapServiceTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::path(::testing::TempDir()) /
           absl::StrCat("map_service_", getpid(), "_", counter_++);
    std::filesystem::create_directories(dir_);
    auto store = store::Store::Open(dir_.string());
    ASSERT_TRUE(store.ok()) << store.status();
    store_ = std::move(*store);
    // No devices, loops not started: the test runs the mapper's cycles.
    auto rt = runtime::Runtime::Create(runtime::RuntimeOptions(), drivers::DeviceSet(), {},
                                       runtime::MappingState());
    ASSERT_TRUE(rt.ok()) << rt.status();
    runtime_ = std::move(*rt);
    ctx_.store = store_.get();
    ctx_.runtime = runtime_.get();
    ctx_.command_timeout = milliseconds(100);
    maps_ = std::make_unique<MapService>(&ctx_);
    pump_ = std::make_unique<LoopPump>(&runtime_->mapper());
    pump_->Start();
  }
  void TearDown() override {
    pump_.reset();
    maps_.reset();
    runtime_.reset();
    store_.reset();
    std::filesystem::remove_all(dir_);
  }

  runtime::Mapper& mapper() { return runtime_->mapper(); }
  // Marks the loop's session (its scan counter) through a command.
  void MarkSession(uint64_t scans) {
    auto t = mapper().commands().Post<bool>([scans](runtime::Mapper& m) -> absl::StatusOr<bool> {
      m.state().laser_scans = scans;
      return true;
    });
    ASSERT_TRUE(runtime::Await(t, milliseconds(1000), "mapping").ok());
  }
  // The loop's session after it has run a few more cycles.
  std::shared_ptr<const runtime::MapperStatus> SessionAfterCycles() {
    pump_->Stop();  // one thread cycles the loop at a time
    for (int i = 0; i < 3; ++i) mapper().Cycle();
    return mapper().status();
  }
  std::string ActiveMap() {
    auto active = store_->ActiveMap();
    EXPECT_TRUE(active.ok());
    return active.ok() ? active->name : "";
  }

  static inline int counter_ = 0;
  std::filesystem::path dir_;
  std::unique_ptr<store::Store> store_;
  std::unique_ptr<runtime::Runtime> runtime_;
  ServiceContext ctx_;
  std::unique_ptr<MapService> maps_;
  std::unique_ptr<LoopPump> pump_;
};

TEST_F(MapServiceTest, LoadAndNewSwitchTheStoreAndTheLoopTogether) {
  MarkSession(5);
  v1::SaveMapRequest save;
  save.set_name("kitchen");
  v1::MapInfo info;
  ASSERT_TRUE(maps_->SaveMap(save, &info).ok());
  EXPECT_EQ(ActiveMap(), "kitchen");
  EXPECT_EQ(info.laser_scans(), 5u);

  v1::NewMapRequest fresh;
  fresh.set_name("hall");
  ASSERT_TRUE(maps_->NewMap(fresh, &info).ok());
  EXPECT_EQ(ActiveMap(), "hall");
  EXPECT_EQ(mapper().status()->laser_scans, 0u);
  EXPECT_EQ(mapper().status()->mode, runtime::MappingMode::kMapping);

  v1::LoadMapRequest load;
  load.set_name("kitchen");
  ASSERT_TRUE(maps_->LoadMap(load, &info).ok());
  EXPECT_EQ(ActiveMap(), "kitchen");
  EXPECT_EQ(mapper().status()->laser_scans, 5u);
}

TEST_F(MapServiceTest, ALoadThatTimesOutChangesNeitherTheStoreNorTheLoop) {
  MarkSession(5);
  v1::SaveMapRequest save;
  save.set_name("kitchen");
  v1::MapInfo info;
  ASSERT_TRUE(maps_->SaveMap(save, &info).ok());
  const uint64_t generation = mapper().status()->generation;

  pump_->Stop();  // the loop stalls
  v1::LoadMapRequest load;
  load.set_name("default");
  const absl::Status timed_out = maps_->LoadMap(load, &info);
  EXPECT_EQ(timed_out.code(), absl::StatusCode::kUnavailable) << timed_out;
  EXPECT_EQ(ActiveMap(), "kitchen");
  // The loop resumes: the dropped swap never runs late.
  const auto status = SessionAfterCycles();
  EXPECT_EQ(status->laser_scans, 5u);
  EXPECT_EQ(status->generation, generation);
}

TEST_F(MapServiceTest, ANewMapThatTimesOutChangesNeitherTheStoreNorTheLoop) {
  MarkSession(7);
  pump_->Stop();
  v1::NewMapRequest fresh;
  fresh.set_name("hall");
  v1::MapInfo info;
  EXPECT_EQ(maps_->NewMap(fresh, &info).code(), absl::StatusCode::kUnavailable);
  EXPECT_EQ(ActiveMap(), "default");
  auto maps = store_->ListMaps();
  ASSERT_TRUE(maps.ok());
  EXPECT_EQ(maps->size(), 1u) << "the new map was created after all";
  EXPECT_EQ(SessionAfterCycles()->laser_scans, 7u);
}

TEST_F(MapServiceTest, ANewMapWithATakenNameChangesNothing) {
  MarkSession(7);
  const uint64_t generation = mapper().status()->generation;
  v1::NewMapRequest taken;
  taken.set_name("default");  // exists
  v1::MapInfo info;
  const absl::Status refused = maps_->NewMap(taken, &info);
  EXPECT_EQ(refused.code(), absl::StatusCode::kAlreadyExists) << refused;
  EXPECT_EQ(ActiveMap(), "default");
  const auto status = SessionAfterCycles();
  EXPECT_EQ(status->laser_scans, 7u);
  EXPECT_EQ(status->generation, generation) << "the session was not even swapped";
}

// Holds the store's write lock from a second connection: the store can read
// but not write (SQLITE_BUSY after its busy timeout).
class WriteLock {
 public:
  explicit WriteLock(const std::filesystem::path& db) {
    EXPECT_EQ(sqlite3_open(db.string().c_str(), &db_), SQLITE_OK);
    EXPECT_EQ(sqlite3_exec(db_, "BEGIN IMMEDIATE", nullptr, nullptr, nullptr), SQLITE_OK);
  }
  ~WriteLock() {
    sqlite3_exec(db_, "ROLLBACK", nullptr, nullptr, nullptr);
    sqlite3_close(db_);
  }

 private:
  sqlite3* db_ = nullptr;
};

TEST_F(MapServiceTest, ANewMapTheStoreCannotCommitIsUndoneOnTheLoop) {
  MarkSession(7);
  const uint64_t generation = mapper().status()->generation;
  v1::NewMapRequest fresh;
  fresh.set_name("hall");
  v1::MapInfo info;
  absl::Status failed;
  {
    WriteLock lock(dir_ / "seekmap.db");
    failed = maps_->NewMap(fresh, &info);
  }
  EXPECT_FALSE(failed.ok());
  EXPECT_EQ(ActiveMap(), "default");
  const auto status = SessionAfterCycles();
  EXPECT_EQ(status->laser_scans, 7u) << "the old session is back";
  EXPECT_EQ(status->mode, runtime::MappingMode::kMapping);
  EXPECT_NE(status->generation, generation) << "it was swapped out and back";
}

TEST_F(MapServiceTest, ALoadTheStoreCannotCommitIsUndoneOnTheLoop) {
  MarkSession(5);
  v1::SaveMapRequest save;
  save.set_name("kitchen");
  v1::MapInfo info;
  ASSERT_TRUE(maps_->SaveMap(save, &info).ok());
  MarkSession(6);
  v1::LoadMapRequest load;
  load.set_name("default");
  absl::Status failed;
  {
    WriteLock lock(dir_ / "seekmap.db");  // reads work, the activation does not
    failed = maps_->LoadMap(load, &info);
  }
  EXPECT_FALSE(failed.ok());
  EXPECT_EQ(ActiveMap(), "kitchen");
  EXPECT_EQ(SessionAfterCycles()->laser_scans, 6u) << "the loop kept the kitchen's session";
}

}  // namespace
}  // namespace seekmap::service
