// Crash durability: the real seekmapd is killed with SIGKILL at random
// moments while clients stream writes at it; after every kill the database
// must pass PRAGMA integrity_check, and after the restart every write the
// daemon acknowledged must be there. 100 rounds by default
// (SEEKMAP_DURABILITY_ROUNDS overrides), seeded, so a failure reproduces.
#include <signal.h>
#include <sqlite3.h>

#include <atomic>
#include <chrono>
#include <cstdlib>
#include <map>
#include <mutex>
#include <random>
#include <thread>

#include "absl/strings/str_cat.h"
#include "gmock/gmock.h"
#include "grpcpp/client_context.h"
#include "gtest/gtest.h"
#include "seekmap/v1/map_service.grpc.pb.h"
#include "seekmap/v1/room_service.grpc.pb.h"
#include "tests/testing/daemon_process.h"

namespace seekmap {
namespace {

constexpr int kWriters = 4;

std::string IntegrityCheck(const std::string& db_path) {
  sqlite3* db = nullptr;
  if (sqlite3_open_v2(db_path.c_str(), &db, SQLITE_OPEN_READWRITE, nullptr) != SQLITE_OK) {
    std::string err = db ? sqlite3_errmsg(db) : "open failed";
    sqlite3_close(db);
    return err;
  }
  sqlite3_stmt* st = nullptr;
  std::string out;
  sqlite3_prepare_v2(db, "PRAGMA integrity_check", -1, &st, nullptr);
  while (sqlite3_step(st) == SQLITE_ROW) {
    out += reinterpret_cast<const char*>(sqlite3_column_text(st, 0));
  }
  sqlite3_finalize(st);
  sqlite3_close(db);
  return out;
}

TEST(DurabilityTest, AcknowledgedWritesSurviveSigkill) {
  int rounds = 100;
  if (const char* r = std::getenv("SEEKMAP_DURABILITY_ROUNDS")) rounds = std::atoi(r);
  std::mt19937 rng(20261213);
  std::uniform_int_distribution<int> kill_after_ms(5, 250);

  const std::string state_dir = testing::MakeTempDir("durability");
  // Every acknowledged label: room id -> label.
  std::map<uint64_t, std::string> acked;
  uint64_t acked_saves = 0;
  // updated_at of the newest acknowledged SaveMap, microseconds.
  int64_t newest_save_us = 0;
  uint64_t total_acked = 0;
  uint64_t failed_after_kill = 0;

  for (int round = 0; round <= rounds; ++round) {
    testing::DaemonProcess::Options options;
    options.state_dir = state_dir;
    auto daemon = testing::DaemonProcess::Start(options);
    ASSERT_TRUE(daemon.ok()) << "round " << round << ": " << daemon.status();
    auto channel = (*daemon)->Channel();
    auto rooms = v1::RoomService::NewStub(channel);
    auto maps = v1::MapService::NewStub(channel);

    // Everything acknowledged in earlier rounds must be there now.
    {
      grpc::ClientContext ctx;
      v1::ListRoomsResponse list;
      ASSERT_TRUE(rooms->ListRooms(&ctx, {}, &list).ok());
      std::map<uint64_t, std::string> present;
      for (const auto& r : list.rooms()) present[r.room_id()] = r.label();
      for (const auto& [id, label] : acked) {
        auto it = present.find(id);
        ASSERT_NE(it, present.end()) << "round " << round << ": acknowledged label of room " << id
                                     << " ('" << label << "') is lost";
        ASSERT_EQ(it->second, label) << "round " << round << ", room " << id;
      }
    }
    {
      grpc::ClientContext ctx;
      v1::ListMapsResponse list;
      ASSERT_TRUE(maps->ListMaps(&ctx, {}, &list).ok());
      ASSERT_EQ(list.maps_size(), 1);
      const auto& t = list.maps(0).updated_at();
      ASSERT_GE(t.seconds() * 1000000 + t.nanos() / 1000, newest_save_us)
          << "round " << round << ": an acknowledged SaveMap is lost";
    }
    if (round == rounds) break;  // the last start only verifies

    std::mutex mu;
    std::atomic<bool> killed{false};
    std::vector<std::thread> writers;
    for (int w = 0; w < kWriters; ++w) {
      writers.emplace_back([&, w] {
        for (uint64_t i = 0;; ++i) {
          // Graph-room ids below 2^23 (LabelRoom refuses higher ones no room has).
          const uint64_t room = static_cast<uint64_t>(round) * 40000 + w * 10000 + i + 1;
          grpc::ClientContext ctx;
          ctx.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(5));
          grpc::Status st;
          if (w == 0 && i % 10 == 9) {
            // Some map saves in the stream too (the blob path).
            v1::SaveMapRequest save;
            v1::MapInfo info;
            st = maps->SaveMap(&ctx, save, &info);
            if (st.ok()) {
              std::lock_guard<std::mutex> lock(mu);
              ++acked_saves;
              newest_save_us =
                  std::max<int64_t>(newest_save_us, info.updated_at().seconds() * 1000000 +
                                                        info.updated_at().nanos() / 1000);
            }
          } else {
            v1::LabelRoomRequest req;
            req.set_room_id(room);
            req.set_name(absl::StrCat("r", round, "w", w, "n", i));
            v1::Room resp;
            st = rooms->LabelRoom(&ctx, req, &resp);
            if (st.ok()) {
              std::lock_guard<std::mutex> lock(mu);
              acked[room] = req.name();
              ++total_acked;
            }
          }
          if (!st.ok()) {
            if (killed.load()) {
              std::lock_guard<std::mutex> lock(mu);
              ++failed_after_kill;
              return;
            }
            ADD_FAILURE() << "write failed before the kill: " << st.error_message();
            return;
          }
        }
      });
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(kill_after_ms(rng)));
    killed = true;
    (*daemon)->Kill();
    for (auto& t : writers) t.join();
    ASSERT_EQ(IntegrityCheck(state_dir + "/seekmap.db"), "ok")
        << "after the kill in round " << round;
  }
  std::cout << "durability: " << rounds << " SIGKILL rounds, " << total_acked
            << " acknowledged labels and " << acked_saves
            << " acknowledged map saves, all present after restart; " << failed_after_kill
            << " writes cut off by the kills\n";
  EXPECT_GT(total_acked, static_cast<uint64_t>(rounds));
}

}  // namespace
}  // namespace seekmap
