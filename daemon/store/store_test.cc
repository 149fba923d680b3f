#include "daemon/store/store.h"

#include <sqlite3.h>
#include <unistd.h>

#include <filesystem>
#include <string>

#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace seekmap::store {
namespace {

using ::testing::HasSubstr;

class StoreTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::path(::testing::TempDir()) /
           ("store_test_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::remove_all(dir_);
    auto store = Store::Open(dir_.string());
    ASSERT_TRUE(store.ok()) << store.status();
    store_ = std::move(*store);
  }
  void TearDown() override {
    store_.reset();
    std::filesystem::remove_all(dir_);
  }
  void Reopen() {
    store_.reset();
    auto store = Store::Open(dir_.string());
    ASSERT_TRUE(store.ok()) << store.status();
    store_ = std::move(*store);
  }

  std::filesystem::path dir_;
  std::unique_ptr<Store> store_;
};

TEST_F(StoreTest, FirstOpenCreatesActiveDefaultMapInWalMode) {
  auto active = store_->ActiveMap();
  ASSERT_TRUE(active.ok()) << active.status();
  EXPECT_EQ(active->name, Store::kDefaultMapName);
  EXPECT_TRUE(active->active);
  EXPECT_TRUE(std::filesystem::exists(dir_ / "seekmap.db-wal") ||
              std::filesystem::exists(dir_ / "seekmap.db"));
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open((dir_ / "seekmap.db").c_str(), &db), SQLITE_OK);
  sqlite3_stmt* st = nullptr;
  sqlite3_prepare_v2(db, "PRAGMA journal_mode", -1, &st, nullptr);
  ASSERT_EQ(sqlite3_step(st), SQLITE_ROW);
  EXPECT_STREQ(reinterpret_cast<const char*>(sqlite3_column_text(st, 0)), "wal");
  sqlite3_finalize(st);
  sqlite3_prepare_v2(db, "PRAGMA user_version", -1, &st, nullptr);
  ASSERT_EQ(sqlite3_step(st), SQLITE_ROW);
  EXPECT_EQ(sqlite3_column_int(st, 0), Store::kSchemaVersion);
  sqlite3_finalize(st);
  sqlite3_close(db);
}

TEST_F(StoreTest, RoomLabelsPersistAndAreUniquePerMapCaseInsensitively) {
  const MapId map = store_->ActiveMap()->id;
  ASSERT_TRUE(store_->SetRoomLabel(map, 1, "Kitchen").ok());
  ASSERT_TRUE(store_->SetRoomLabel(map, 2, "Hall").ok());
  absl::Status clash = store_->SetRoomLabel(map, 3, "kitchen");
  EXPECT_EQ(clash.code(), absl::StatusCode::kAlreadyExists);
  EXPECT_THAT(clash.message(), HasSubstr("room 1"));
  // Relabelling the same room with another case is fine.
  EXPECT_TRUE(store_->SetRoomLabel(map, 1, "KITCHEN").ok());
  Reopen();
  auto labels = store_->ListRoomLabels(map);
  ASSERT_TRUE(labels.ok());
  ASSERT_EQ(labels->size(), 2u);
  EXPECT_EQ((*labels)[0].label, "KITCHEN");
  EXPECT_EQ((*labels)[1].room_id, 2u);
  EXPECT_TRUE(store_->ClearRoomLabel(map, 2).ok());
  EXPECT_EQ(store_->ClearRoomLabel(map, 2).code(), absl::StatusCode::kNotFound);
}

TEST_F(StoreTest, ActiveMapLabelHelpersFollowTheActiveMap) {
  auto first = store_->SetActiveRoomLabel(5, "den");
  ASSERT_TRUE(first.ok());
  EXPECT_EQ(first->name, "default");
  ASSERT_TRUE(store_->SaveMap("other", false, 1, "", 0).ok());
  auto second = store_->SetActiveRoomLabel(6, "study");
  ASSERT_TRUE(second.ok());
  EXPECT_EQ(second->name, "other");
  auto listed = store_->ListActiveRoomLabels();
  ASSERT_TRUE(listed.ok());
  EXPECT_EQ(listed->first.name, "other");
  EXPECT_EQ(listed->second.size(), 2u);  // den (copied) + study
  EXPECT_EQ(store_->ListRoomLabels(first->id)->size(), 1u);
  EXPECT_TRUE(store_->ClearActiveRoomLabel(5).ok());
  EXPECT_EQ(store_->ClearActiveRoomLabel(5).status().code(), absl::StatusCode::kNotFound);
  EXPECT_EQ(store_->ListRoomLabels(first->id)->size(), 1u) << "other maps untouched";
}

TEST_F(StoreTest, SaveAsCopiesLabelsAndActivates) {
  const MapId first = store_->ActiveMap()->id;
  ASSERT_TRUE(store_->SetRoomLabel(first, 7, "bath").ok());
  auto saved = store_->SaveMap("flat", false, 1, std::string("blob\0data", 9), 42);
  ASSERT_TRUE(saved.ok()) << saved.status();
  EXPECT_EQ(saved->name, "flat");
  EXPECT_TRUE(saved->active);
  EXPECT_EQ(saved->size_bytes, 9u);
  EXPECT_EQ(saved->laser_scans, 42u);
  auto labels = store_->ListRoomLabels(saved->id);
  ASSERT_TRUE(labels.ok());
  ASSERT_EQ(labels->size(), 1u);
  EXPECT_EQ((*labels)[0].label, "bath");
  // Labels are per map: the old map keeps its own copy.
  ASSERT_TRUE(store_->SetRoomLabel(saved->id, 8, "bath2").ok());
  EXPECT_EQ(store_->ListRoomLabels(first)->size(), 1u);

  auto read = store_->ReadMap("flat");
  ASSERT_TRUE(read.ok());
  EXPECT_EQ(read->second, std::string("blob\0data", 9));
  EXPECT_EQ(store_->ReadMap("nope").status().code(), absl::StatusCode::kNotFound);
}

TEST_F(StoreTest, CreateMapIsEmptyWithoutLabelsAndActive) {
  const MapId first = store_->ActiveMap()->id;
  ASSERT_TRUE(store_->SetRoomLabel(first, 7, "bath").ok());
  auto created = store_->CreateMap("upstairs");
  ASSERT_TRUE(created.ok()) << created.status();
  EXPECT_TRUE(created->active);
  EXPECT_EQ(created->format_version, 0u);
  EXPECT_EQ(store_->ActiveMap()->name, "upstairs");
  EXPECT_TRUE(store_->ListRoomLabels(created->id)->empty());
  auto read = store_->ReadMap("upstairs");
  ASSERT_TRUE(read.ok());
  EXPECT_TRUE(read->second.empty());
  EXPECT_EQ(store_->CreateMap("upstairs").status().code(), absl::StatusCode::kAlreadyExists);
  EXPECT_EQ(store_->CreateMap("default").status().code(), absl::StatusCode::kAlreadyExists);
  EXPECT_EQ(store_->ListRoomLabels(first)->size(), 1u);
}

TEST_F(StoreTest, SaveOverOtherMapNeedsOverwrite) {
  ASSERT_TRUE(store_->SaveMap("a", false, 1, "1", 1).ok());
  ASSERT_TRUE(store_->SaveMap("b", false, 1, "2", 2).ok());
  EXPECT_EQ(store_->SaveMap("a", false, 1, "3", 3).status().code(),
            absl::StatusCode::kAlreadyExists);
  auto over = store_->SaveMap("a", true, 1, "33", 3);
  ASSERT_TRUE(over.ok());
  EXPECT_EQ(store_->ActiveMap()->name, "a");
  // Saving into the active map by its name or by "" needs no overwrite.
  EXPECT_TRUE(store_->SaveMap("a", false, 1, "4", 4).ok());
  EXPECT_TRUE(store_->SaveMap("", false, 1, "5", 5).ok());
  EXPECT_EQ(store_->ReadMap("a")->second, "5");
}

TEST_F(StoreTest, OverwritingAnotherMapReplacesItsLabels) {
  ASSERT_TRUE(store_->SaveMap("a", false, 1, "1", 1).ok());
  const MapId a = store_->ActiveMap()->id;
  ASSERT_TRUE(store_->SetRoomLabel(a, 3, "kitchen").ok());
  ASSERT_TRUE(store_->CreateMap("b").ok());
  const MapId b = store_->ActiveMap()->id;
  ASSERT_TRUE(store_->SetRoomLabel(b, 5, "hall").ok());
  // b's state goes into a: a's labels named a's old rooms, b's name b's.
  auto over = store_->SaveMap("a", true, 1, "2", 2);
  ASSERT_TRUE(over.ok()) << over.status();
  auto labels = store_->ListRoomLabels(a);
  ASSERT_TRUE(labels.ok());
  ASSERT_EQ(labels->size(), 1u);
  EXPECT_EQ((*labels)[0].room_id, 5u);
  EXPECT_EQ((*labels)[0].label, "hall");
  EXPECT_EQ(store_->ListRoomLabels(b)->size(), 1u) << "the source keeps its own";
}

TEST_F(StoreTest, DeleteMapRefusesActiveAndCascadesLabels) {
  ASSERT_TRUE(store_->SaveMap("other", false, 1, "x", 0).ok());
  EXPECT_EQ(store_->DeleteMap("other").code(), absl::StatusCode::kFailedPrecondition);
  ASSERT_TRUE(store_->ActivateMap("default").ok());
  const MapId other = (*store_->ReadMap("other")).first.id;
  ASSERT_TRUE(store_->SetRoomLabel(other, 1, "den").ok());
  ASSERT_TRUE(store_->DeleteMap("other").ok());
  EXPECT_EQ(store_->DeleteMap("other").code(), absl::StatusCode::kNotFound);
  EXPECT_TRUE(store_->ListRoomLabels(other)->empty());
  auto maps = store_->ListMaps();
  ASSERT_EQ(maps->size(), 1u);
}

TEST_F(StoreTest, ObjectsCatalogue) {
  auto cup = store_->InsertObject({"Cup", 1, "model-bytes", "thumb", "mask"});
  ASSERT_TRUE(cup.ok()) << cup.status();
  EXPECT_EQ(cup->model_bytes, 11u);
  EXPECT_EQ(store_->InsertObject({"cup", 1, "m", "t", "k"}).status().code(),
            absl::StatusCode::kAlreadyExists);
  auto rice = store_->InsertObject({"rice", 1, "m", "t", "k"});
  ASSERT_TRUE(rice.ok());
  EXPECT_EQ(store_->RenameObject(rice->object_id, "CUP").status().code(),
            absl::StatusCode::kAlreadyExists);
  auto renamed = store_->RenameObject(rice->object_id, "rice bag");
  ASSERT_TRUE(renamed.ok());
  EXPECT_EQ(renamed->name, "rice bag");
  auto list = store_->ListObjects();
  ASSERT_EQ(list->size(), 2u);
  EXPECT_EQ((*list)[0].name, "Cup");
  EXPECT_TRUE((*list)[0].thumbnail_png.empty());
  auto full = store_->GetObjectByName("cUP", true);
  ASSERT_TRUE(full.ok());
  EXPECT_EQ(full->thumbnail_png, "thumb");
  EXPECT_EQ(full->mask_png, "mask");
  EXPECT_TRUE(store_->DeleteObject(cup->object_id).ok());
  EXPECT_EQ(store_->DeleteObject(cup->object_id).code(), absl::StatusCode::kNotFound);
  EXPECT_EQ(store_->GetObject(cup->object_id, false).status().code(), absl::StatusCode::kNotFound);
  // Ids are never reused.
  auto again = store_->InsertObject({"cup", 1, "m", "t", "k"});
  ASSERT_TRUE(again.ok());
  EXPECT_GT(again->object_id, rice->object_id);
  EXPECT_EQ(*store_->IntegrityCheck(), "ok");
}

TEST_F(StoreTest, SightingsAndPlacesPerMapSurviveReopenAndFollowDeletes) {
  auto cup = store_->InsertObject({"cup", 1, "m", "t", "k"});
  auto rice = store_->InsertObject({"rice", 1, "m", "t", "k"});
  ASSERT_TRUE(cup.ok() && rice.ok());
  const MapId map = store_->ActiveMap()->id;
  SightingRecord a;
  a.object_id = cup->object_id;
  a.seen_at_us = 1000;
  a.robot_x = 1.5;
  a.bearing_rad = 0.25;
  a.range_m = 1.8;
  a.score = 0.7;
  a.crop_jpeg = "jpeg-bytes";
  SightingRecord b = a;
  b.seen_at_us = 2000;
  b.range_m.reset();
  ObjectPlaceRecord place;
  place.object_id = cup->object_id;
  place.x_m = 3.0;
  place.y_m = 2.0;
  place.cov_xx = 0.01;
  place.cov_yy = 0.02;
  place.room_id = 7;
  place.last_seen_us = 2000;
  ASSERT_TRUE(store_->RecordSightings(map, {a, b}, {place}).ok());
  Reopen();
  auto places = store_->ListObjectPlaces(map);
  ASSERT_TRUE(places.ok()) << places.status();
  ASSERT_EQ(places->size(), 1u);
  EXPECT_EQ((*places)[0].name, "cup");
  EXPECT_EQ((*places)[0].x_m, 3.0);
  EXPECT_EQ((*places)[0].cov_yy, 0.02);
  EXPECT_EQ((*places)[0].room_id, 7u);
  EXPECT_EQ((*places)[0].sightings, 2u);
  EXPECT_FALSE((*places)[0].moved);
  auto seen = store_->ListSightings(map, cup->object_id, false, 10);
  ASSERT_TRUE(seen.ok());
  ASSERT_EQ(seen->size(), 2u);
  EXPECT_EQ((*seen)[0].seen_at_us, 2000) << "newest first";
  EXPECT_FALSE((*seen)[0].range_m.has_value());
  EXPECT_EQ((*seen)[1].range_m, 1.8);
  EXPECT_TRUE((*seen)[1].crop_jpeg.empty()) << "crops only when asked";
  EXPECT_EQ((*store_->ListSightings(map, cup->object_id, true, 1))[0].crop_jpeg, "jpeg-bytes");
  // A new place replaces the old one; moved marks it.
  place.x_m = 4.0;
  ASSERT_TRUE(store_->RecordSightings(map, {}, {place}).ok());
  ASSERT_TRUE(store_->MarkObjectsMoved(map, {cup->object_id, rice->object_id}).ok());
  places = store_->ListObjectPlaces(map);
  ASSERT_EQ(places->size(), 1u) << "rice has no place: nothing to mark";
  EXPECT_EQ((*places)[0].x_m, 4.0);
  EXPECT_TRUE((*places)[0].moved);
  // Another map has its own; deleting the object drops its rows.
  auto other = store_->CreateMap("upstairs");
  ASSERT_TRUE(other.ok());
  EXPECT_TRUE(store_->ListObjectPlaces(other->id)->empty());
  ASSERT_TRUE(store_->DeleteObject(cup->object_id).ok());
  EXPECT_TRUE(store_->ListObjectPlaces(map)->empty());
  EXPECT_TRUE(store_->ListSightings(map, cup->object_id, false, 10)->empty());
  // A sighting of an object that does not exist fails as a whole.
  EXPECT_FALSE(store_->RecordSightings(map, {a}, {}).ok());
  EXPECT_EQ(*store_->IntegrityCheck(), "ok");
}

TEST_F(StoreTest, SaveAsCopiesObjectPlacesAndOverwriteReplacesThem) {
  auto cup = store_->InsertObject({"cup", 1, "m", "t", "k"});
  ASSERT_TRUE(cup.ok());
  const MapId first = store_->ActiveMap()->id;
  SightingRecord seen;
  seen.object_id = cup->object_id;
  seen.seen_at_us = 5;
  ObjectPlaceRecord place;
  place.object_id = cup->object_id;
  place.x_m = 1.0;
  ASSERT_TRUE(store_->RecordSightings(first, {seen}, {place}).ok());
  // Save as: the new, now active map has the cup where the old one had it.
  auto copy = store_->SaveMap("copy", false, 1, "state", 10);
  ASSERT_TRUE(copy.ok()) << copy.status();
  auto places = store_->ListObjectPlaces(copy->id);
  ASSERT_EQ(places->size(), 1u);
  EXPECT_EQ((*places)[0].x_m, 1.0);
  EXPECT_EQ((*places)[0].sightings, 1u);
  // Overwriting "copy" from another map replaces its places with that map's.
  ASSERT_TRUE(store_->ActivateMap(Store::kDefaultMapName).ok());
  place.x_m = 2.0;
  ASSERT_TRUE(store_->RecordSightings(first, {}, {place}).ok());
  ASSERT_TRUE(store_->SaveMap("copy", true, 1, "state", 10).ok());
  places = store_->ListObjectPlaces(copy->id);
  ASSERT_EQ(places->size(), 1u);
  EXPECT_EQ((*places)[0].x_m, 2.0);
  EXPECT_EQ((*places)[0].sightings, 1u) << "the old copy's sighting went with it";
}

TEST_F(StoreTest, AVersion1DatabaseIsMigratedKeepingItsObjects) {
  ASSERT_TRUE(store_->InsertObject({"cup", 1, "m", "t", "k"}).ok());
  store_.reset();
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open((dir_ / "seekmap.db").c_str(), &db), SQLITE_OK);
  ASSERT_EQ(
      sqlite3_exec(db, "DROP TABLE sightings; DROP TABLE object_places; PRAGMA user_version=1",
                   nullptr, nullptr, nullptr),
      SQLITE_OK);
  sqlite3_close(db);
  Reopen();
  ASSERT_EQ(store_->ListObjects()->size(), 1u);
  EXPECT_TRUE(store_->ListObjectPlaces(store_->ActiveMap()->id)->empty());
}

TEST_F(StoreTest, RefusesNewerSchema) {
  store_.reset();
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open((dir_ / "seekmap.db").c_str(), &db), SQLITE_OK);
  sqlite3_exec(db, "PRAGMA user_version=99", nullptr, nullptr, nullptr);
  sqlite3_close(db);
  auto store = Store::Open(dir_.string());
  ASSERT_FALSE(store.ok());
  EXPECT_EQ(store.status().code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_THAT(store.status().message(), HasSubstr("newer"));
}

TEST_F(StoreTest, UnwritableStateDirIsAClearError) {
  auto store = Store::Open("/proc/seekmap-cannot-exist/x");
  ASSERT_FALSE(store.ok());
  EXPECT_THAT(store.status().message(), HasSubstr("/proc/seekmap-cannot-exist/x"));
}

}  // namespace
}  // namespace seekmap::store
