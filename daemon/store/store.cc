#include "daemon/store/store.h"

#include <sqlite3.h>
#include <sys/stat.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <utility>

#include "absl/strings/str_cat.h"
#include "core/common/names.h"

namespace seekmap::store {
namespace {

// Migration i (0-based) takes the schema from version i to i + 1. Never edit
// a released migration: append a new one.
constexpr const char* kMigrations[] = {
    // v1: maps, active-map setting, room labels per map, object models.
    R"sql(
CREATE TABLE maps (
  id INTEGER PRIMARY KEY,
  name TEXT NOT NULL UNIQUE,
  format_version INTEGER NOT NULL,
  state BLOB NOT NULL,
  laser_scans INTEGER NOT NULL DEFAULT 0,
  created_at_us INTEGER NOT NULL,
  updated_at_us INTEGER NOT NULL
);
CREATE TABLE settings (
  key TEXT PRIMARY KEY,
  value TEXT NOT NULL
);
CREATE TABLE room_labels (
  map_id INTEGER NOT NULL REFERENCES maps(id) ON DELETE CASCADE,
  room_id INTEGER NOT NULL,
  label TEXT NOT NULL,
  label_key TEXT NOT NULL,
  updated_at_us INTEGER NOT NULL,
  PRIMARY KEY (map_id, room_id),
  UNIQUE (map_id, label_key)
);
CREATE TABLE objects (
  id INTEGER PRIMARY KEY AUTOINCREMENT,
  name TEXT NOT NULL,
  name_key TEXT NOT NULL UNIQUE,
  created_at_us INTEGER NOT NULL,
  model_version INTEGER NOT NULL,
  model BLOB NOT NULL,
  thumbnail_png BLOB NOT NULL,
  mask_png BLOB NOT NULL
);
)sql",
    // v2: object sightings and places per map (the object search).
    R"sql(
CREATE TABLE sightings (
  id INTEGER PRIMARY KEY AUTOINCREMENT,
  map_id INTEGER NOT NULL REFERENCES maps(id) ON DELETE CASCADE,
  object_id INTEGER NOT NULL REFERENCES objects(id) ON DELETE CASCADE,
  seen_at_us INTEGER NOT NULL,
  robot_x REAL NOT NULL, robot_y REAL NOT NULL, robot_theta REAL NOT NULL,
  pan REAL NOT NULL, tilt REAL NOT NULL, zoom REAL NOT NULL,
  image_x REAL NOT NULL, image_y REAL NOT NULL,
  bearing REAL NOT NULL,
  range_m REAL,
  score REAL NOT NULL,
  sift_matches INTEGER NOT NULL,
  crop_jpeg BLOB NOT NULL
);
CREATE INDEX sightings_of_object ON sightings(map_id, object_id, seen_at_us);
CREATE TABLE object_places (
  map_id INTEGER NOT NULL REFERENCES maps(id) ON DELETE CASCADE,
  object_id INTEGER NOT NULL REFERENCES objects(id) ON DELETE CASCADE,
  x REAL NOT NULL, y REAL NOT NULL,
  cov_xx REAL NOT NULL, cov_xy REAL NOT NULL, cov_yy REAL NOT NULL,
  room_id INTEGER NOT NULL,
  last_seen_us INTEGER NOT NULL,
  moved INTEGER NOT NULL DEFAULT 0,
  PRIMARY KEY (map_id, object_id)
);
)sql",
};
constexpr int kMigrationCount = static_cast<int>(std::size(kMigrations));
static_assert(kMigrationCount == Store::kSchemaVersion);

int64_t NowUs() {
  return std::chrono::duration_cast<std::chrono::microseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

absl::Status SqliteError(sqlite3* db, std::string_view what) {
  const int code = sqlite3_extended_errcode(db);
  std::string msg = absl::StrCat("store: ", std::string(what), ": ", sqlite3_errmsg(db));
  if ((code & 0xff) == SQLITE_BUSY || (code & 0xff) == SQLITE_LOCKED) {
    return absl::UnavailableError(msg);
  }
  if ((code & 0xff) == SQLITE_FULL) return absl::ResourceExhaustedError(msg);
  return absl::InternalError(msg);
}

// RAII prepared statement. Bind indices are 1-based as in SQLite.
class Stmt {
 public:
  Stmt(sqlite3* db, const char* sql) : db_(db) {
    rc_ = sqlite3_prepare_v2(db, sql, -1, &stmt_, nullptr);
  }
  Stmt(const Stmt&) = delete;
  Stmt& operator=(const Stmt&) = delete;
  ~Stmt() { sqlite3_finalize(stmt_); }

  absl::Status status(std::string_view what) const {
    return rc_ == SQLITE_OK ? absl::OkStatus() : SqliteError(db_, what);
  }
  Stmt& Bind(int i, int64_t v) {
    if (rc_ == SQLITE_OK) rc_ = sqlite3_bind_int64(stmt_, i, v);
    return *this;
  }
  Stmt& BindDouble(int i, double v) {
    if (rc_ == SQLITE_OK) rc_ = sqlite3_bind_double(stmt_, i, v);
    return *this;
  }
  Stmt& BindNull(int i) {
    if (rc_ == SQLITE_OK) rc_ = sqlite3_bind_null(stmt_, i);
    return *this;
  }
  Stmt& Bind(int i, const std::string& v) {
    if (rc_ == SQLITE_OK) {
      rc_ = sqlite3_bind_text(stmt_, i, v.data(), static_cast<int>(v.size()), SQLITE_TRANSIENT);
    }
    return *this;
  }
  Stmt& BindBlob(int i, const std::string& v) {
    if (rc_ == SQLITE_OK) {
      rc_ = sqlite3_bind_blob(stmt_, i, v.data(), static_cast<int>(v.size()), SQLITE_TRANSIENT);
    }
    return *this;
  }
  // Steps once. Returns true for a row, false when done; errors in status.
  absl::StatusOr<bool> Step(std::string_view what) {
    if (rc_ != SQLITE_OK) return SqliteError(db_, what);
    const int rc = sqlite3_step(stmt_);
    if (rc == SQLITE_ROW) return true;
    if (rc == SQLITE_DONE) return false;
    return SqliteError(db_, what);
  }
  int64_t Int(int col) const { return sqlite3_column_int64(stmt_, col); }
  double Double(int col) const { return sqlite3_column_double(stmt_, col); }
  bool IsNull(int col) const { return sqlite3_column_type(stmt_, col) == SQLITE_NULL; }
  std::string Text(int col) const {
    const auto* p = sqlite3_column_blob(stmt_, col);
    const int n = sqlite3_column_bytes(stmt_, col);
    return p ? std::string(static_cast<const char*>(p), static_cast<size_t>(n)) : std::string();
  }

 private:
  sqlite3* db_;
  sqlite3_stmt* stmt_ = nullptr;
  int rc_ = SQLITE_OK;
};

absl::Status Exec(sqlite3* db, const char* sql, std::string_view what) {
  char* err = nullptr;
  if (sqlite3_exec(db, sql, nullptr, nullptr, &err) != SQLITE_OK) {
    std::string msg = absl::StrCat("store: ", std::string(what), ": ", err ? err : "unknown error");
    sqlite3_free(err);
    return absl::InternalError(msg);
  }
  return absl::OkStatus();
}

// BEGIN IMMEDIATE ... COMMIT, rolled back unless Commit() succeeded.
class Transaction {
 public:
  explicit Transaction(sqlite3* db) : db_(db) {
    begin_ = Exec(db_, "BEGIN IMMEDIATE", "begin transaction");
  }
  Transaction(const Transaction&) = delete;
  Transaction& operator=(const Transaction&) = delete;
  ~Transaction() {
    if (begin_.ok() && !done_) sqlite3_exec(db_, "ROLLBACK", nullptr, nullptr, nullptr);
  }
  const absl::Status& begin_status() const { return begin_; }
  absl::Status Commit() {
    absl::Status s = Exec(db_, "COMMIT", "commit");
    if (s.ok()) done_ = true;
    return s;
  }

 private:
  sqlite3* db_;
  absl::Status begin_;
  bool done_ = false;
};

#define SEEKMAP_RETURN_IF_ERROR(expr) \
  do {                                \
    absl::Status _s = (expr);         \
    if (!_s.ok()) return _s;          \
  } while (0)

constexpr const char* kMapColumns =
    "SELECT m.id, m.name, m.format_version, length(m.state), m.laser_scans, m.created_at_us, "
    "m.updated_at_us, (m.id = (SELECT CAST(value AS INTEGER) FROM settings WHERE "
    "key = 'active_map_id')) FROM maps m ";

MapRecord ReadMapRow(const Stmt& s) {
  MapRecord m;
  m.id = MapId{s.Int(0)};
  m.name = s.Text(1);
  m.format_version = static_cast<uint32_t>(s.Int(2));
  m.size_bytes = static_cast<uint64_t>(s.Int(3));
  m.laser_scans = static_cast<uint64_t>(s.Int(4));
  m.created_at_us = s.Int(5);
  m.updated_at_us = s.Int(6);
  m.active = s.Int(7) != 0;
  return m;
}

constexpr const char* kObjectColumns =
    "SELECT id, name, created_at_us, model_version, length(model), "
    "CASE WHEN ?1 THEN thumbnail_png ELSE x'' END, CASE WHEN ?1 THEN mask_png ELSE x'' END "
    "FROM objects ";

ObjectRecord ReadObjectRow(const Stmt& s) {
  ObjectRecord o;
  o.object_id = static_cast<uint64_t>(s.Int(0));
  o.name = s.Text(1);
  o.created_at_us = s.Int(2);
  o.model_version = static_cast<uint32_t>(s.Int(3));
  o.model_bytes = static_cast<uint64_t>(s.Int(4));
  o.thumbnail_png = s.Text(5);
  o.mask_png = s.Text(6);
  return o;
}

bool IsConstraintError(sqlite3* db) {
  return (sqlite3_extended_errcode(db) & 0xff) == SQLITE_CONSTRAINT;
}

}  // namespace

absl::StatusOr<std::unique_ptr<Store>> Store::Open(const std::string& state_dir) {
  if (state_dir.empty()) return absl::InvalidArgumentError("state_dir: must not be empty");
  if (::mkdir(state_dir.c_str(), 0700) != 0 && errno != EEXIST) {
    return absl::FailedPreconditionError(
        absl::StrCat("cannot create state directory ", state_dir, ": ", std::strerror(errno)));
  }
  std::string path = state_dir + "/seekmap.db";
  sqlite3* db = nullptr;
  const int rc = sqlite3_open_v2(
      path.c_str(), &db, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE | SQLITE_OPEN_NOMUTEX, nullptr);
  if (rc != SQLITE_OK) {
    std::string msg =
        absl::StrCat("cannot open ", path, ": ", db ? sqlite3_errmsg(db) : sqlite3_errstr(rc));
    sqlite3_close(db);
    return absl::FailedPreconditionError(msg);
  }
  std::unique_ptr<Store> store(new Store(std::move(path), db));
  absl::MutexLock lock(&store->mu_);
  sqlite3_busy_timeout(db, 5000);
  // WAL: readers never block the writer; synchronous=FULL: a commit is on
  // disk (fsync of the WAL) before it is acknowledged.
  for (const char* pragma :
       {"PRAGMA journal_mode=WAL", "PRAGMA synchronous=FULL", "PRAGMA foreign_keys=ON"}) {
    absl::Status s = Exec(db, pragma, pragma);
    if (!s.ok())
      return absl::FailedPreconditionError(absl::StrCat(store->path_, ": ", s.message()));
  }
  {
    Stmt mode(db, "PRAGMA journal_mode");
    auto row = mode.Step("journal mode");
    if (!row.ok()) return row.status();
    if (!*row || mode.Text(0) != "wal") {
      return absl::FailedPreconditionError(
          absl::StrCat(store->path_, ": the file system does not support WAL mode"));
    }
  }
  absl::Status migrated = store->Migrate();
  if (!migrated.ok()) {
    return absl::Status(migrated.code(), absl::StrCat(store->path_, ": ", migrated.message()));
  }
  return store;
}

Store::Store(std::string path, sqlite3* db) : path_(std::move(path)), db_(db) {}

Store::~Store() {
  absl::MutexLock lock(&mu_);
  sqlite3_close(db_);
}

absl::Status Store::Migrate() {
  Stmt get(db_, "PRAGMA user_version");
  auto row = get.Step("read schema version");
  if (!row.ok()) return row.status();
  const int version = *row ? static_cast<int>(get.Int(0)) : 0;
  if (version > kSchemaVersion) {
    return absl::FailedPreconditionError(absl::StrCat("database schema version ", version,
                                                      " is newer than this build's ",
                                                      kSchemaVersion, "; upgrade seekmap"));
  }
  for (int v = version; v < kSchemaVersion; ++v) {
    Transaction tx(db_);
    SEEKMAP_RETURN_IF_ERROR(tx.begin_status());
    SEEKMAP_RETURN_IF_ERROR(Exec(db_, kMigrations[v], absl::StrCat("migration to v", v + 1)));
    SEEKMAP_RETURN_IF_ERROR(
        Exec(db_, absl::StrCat("PRAGMA user_version=", v + 1).c_str(), "set schema version"));
    SEEKMAP_RETURN_IF_ERROR(tx.Commit());
  }
  // Ensure there is an active map.
  Transaction tx(db_);
  SEEKMAP_RETURN_IF_ERROR(tx.begin_status());
  {
    Stmt active(db_,
                "SELECT 1 FROM settings s JOIN maps m ON m.id = CAST(s.value AS INTEGER) "
                "WHERE s.key = 'active_map_id'");
    auto has = active.Step("read active map");
    if (!has.ok()) return has.status();
    if (*has) return tx.Commit();
  }
  int64_t id = 0;
  {
    Stmt find(db_, "SELECT id FROM maps WHERE name = ?1");
    find.Bind(1, std::string(kDefaultMapName));
    auto found = find.Step("find default map");
    if (!found.ok()) return found.status();
    if (*found) id = find.Int(0);
  }
  if (id == 0) {
    const int64_t now = NowUs();
    Stmt ins(db_,
             "INSERT INTO maps(name, format_version, state, laser_scans, created_at_us, "
             "updated_at_us) VALUES (?1, 0, x'', 0, ?2, ?2)");
    ins.Bind(1, std::string(kDefaultMapName)).Bind(2, now);
    auto done = ins.Step("create default map");
    if (!done.ok()) return done.status();
    id = sqlite3_last_insert_rowid(db_);
  }
  SEEKMAP_RETURN_IF_ERROR(SetActiveMapLocked(id));
  return tx.Commit();
}

absl::StatusOr<MapRecord> Store::ActiveMapLocked() {
  Stmt s(db_, (std::string(kMapColumns) +
               "WHERE m.id = (SELECT CAST(value AS INTEGER) FROM settings WHERE key = "
               "'active_map_id')")
                  .c_str());
  auto row = s.Step("read active map");
  if (!row.ok()) return row.status();
  if (!*row) return absl::InternalError("store: no active map");
  return ReadMapRow(s);
}

absl::StatusOr<std::optional<MapRecord>> Store::FindMapLocked(const std::string& name) {
  Stmt s(db_, (std::string(kMapColumns) + "WHERE m.name = ?1").c_str());
  s.Bind(1, name);
  auto row = s.Step("find map");
  if (!row.ok()) return row.status();
  if (!*row) return std::optional<MapRecord>();
  return std::optional<MapRecord>(ReadMapRow(s));
}

absl::StatusOr<MapRecord> Store::ActiveMap() {
  absl::MutexLock lock(&mu_);
  return ActiveMapLocked();
}

absl::StatusOr<std::vector<MapRecord>> Store::ListMaps() {
  absl::MutexLock lock(&mu_);
  Stmt s(db_, (std::string(kMapColumns) + "ORDER BY m.name").c_str());
  std::vector<MapRecord> out;
  while (true) {
    auto row = s.Step("list maps");
    if (!row.ok()) return row.status();
    if (!*row) break;
    out.push_back(ReadMapRow(s));
  }
  return out;
}

absl::Status Store::SetActiveMapLocked(int64_t id) {
  Stmt set(db_, "INSERT OR REPLACE INTO settings(key, value) VALUES ('active_map_id', ?1)");
  set.Bind(1, std::to_string(id));
  auto done = set.Step("set active map");
  return done.ok() ? absl::OkStatus() : done.status();
}

absl::Status Store::CopyMapAnnotationsLocked(int64_t from, int64_t to) {
  // Room labels, object places and sightings: what names or is placed in
  // the map's frame.
  static constexpr const char* kCopies[][2] = {
      {"INSERT INTO room_labels(map_id, room_id, label, label_key, updated_at_us) "
       "SELECT ?1, room_id, label, label_key, updated_at_us FROM room_labels WHERE map_id = ?2",
       "copy room labels"},
      {"INSERT INTO object_places(map_id, object_id, x, y, cov_xx, cov_xy, cov_yy, room_id, "
       "last_seen_us, moved) SELECT ?1, object_id, x, y, cov_xx, cov_xy, cov_yy, room_id, "
       "last_seen_us, moved FROM object_places WHERE map_id = ?2",
       "copy object places"},
      {"INSERT INTO sightings(map_id, object_id, seen_at_us, robot_x, robot_y, robot_theta, pan, "
       "tilt, zoom, image_x, image_y, bearing, range_m, score, sift_matches, crop_jpeg) SELECT "
       "?1, object_id, seen_at_us, robot_x, robot_y, robot_theta, pan, tilt, zoom, image_x, "
       "image_y, bearing, range_m, score, sift_matches, crop_jpeg FROM sightings WHERE map_id = "
       "?2 ORDER BY id",
       "copy sightings"}};
  for (const auto& [sql, what] : kCopies) {
    Stmt copy(db_, sql);
    copy.Bind(1, to).Bind(2, from);
    auto done = copy.Step(what);
    if (!done.ok()) return done.status();
  }
  return absl::OkStatus();
}

absl::StatusOr<MapRecord> Store::SaveMap(const std::string& name, bool overwrite,
                                         uint32_t format_version, const std::string& state,
                                         uint64_t laser_scans) {
  absl::MutexLock lock(&mu_);
  Transaction tx(db_);
  SEEKMAP_RETURN_IF_ERROR(tx.begin_status());
  auto active = ActiveMapLocked();
  if (!active.ok()) return active.status();
  const std::string target = name.empty() ? active->name : name;
  auto existing = FindMapLocked(target);
  if (!existing.ok()) return existing.status();
  const int64_t now = NowUs();
  int64_t id = 0;
  if (existing->has_value()) {
    id = (*existing)->id.value;
    if (id != active->id.value && !overwrite) {
      return absl::AlreadyExistsError(
          absl::StrCat("name: a map named '", target, "' exists; set overwrite to replace it"));
    }
    Stmt up(db_,
            "UPDATE maps SET format_version = ?2, state = ?3, laser_scans = ?4, "
            "updated_at_us = ?5 WHERE id = ?1");
    up.Bind(1, id)
        .Bind(2, static_cast<int64_t>(format_version))
        .BindBlob(3, state)
        .Bind(4, static_cast<int64_t>(laser_scans))
        .Bind(5, now);
    auto done = up.Step("update map");
    if (!done.ok()) return done.status();
    if (id != active->id.value) {
      // Overwriting another map: it now holds the active map's state, so
      // its old labels, places and sightings (in its old frame) give way
      // to the active map's.
      for (const char* sql : {"DELETE FROM room_labels WHERE map_id = ?1",
                              "DELETE FROM object_places WHERE map_id = ?1",
                              "DELETE FROM sightings WHERE map_id = ?1"}) {
        Stmt drop(db_, sql);
        drop.Bind(1, id);
        auto dropped = drop.Step("replace the map's labels and objects");
        if (!dropped.ok()) return dropped.status();
      }
      SEEKMAP_RETURN_IF_ERROR(CopyMapAnnotationsLocked(active->id.value, id));
    }
  } else {
    Stmt ins(db_,
             "INSERT INTO maps(name, format_version, state, laser_scans, created_at_us, "
             "updated_at_us) VALUES (?1, ?2, ?3, ?4, ?5, ?5)");
    ins.Bind(1, target)
        .Bind(2, static_cast<int64_t>(format_version))
        .BindBlob(3, state)
        .Bind(4, static_cast<int64_t>(laser_scans))
        .Bind(5, now);
    auto done = ins.Step("insert map");
    if (!done.ok()) return done.status();
    id = sqlite3_last_insert_rowid(db_);
    // "Save as": the new map keeps the labels and objects of the map it was
    // made from.
    SEEKMAP_RETURN_IF_ERROR(CopyMapAnnotationsLocked(active->id.value, id));
  }
  if (id != active->id.value) SEEKMAP_RETURN_IF_ERROR(SetActiveMapLocked(id));
  auto saved = FindMapLocked(target);
  if (!saved.ok()) return saved.status();
  SEEKMAP_RETURN_IF_ERROR(tx.Commit());
  MapRecord record = **saved;
  record.active = true;
  return record;
}

absl::StatusOr<MapRecord> Store::CreateMap(const std::string& name) {
  absl::MutexLock lock(&mu_);
  Transaction tx(db_);
  SEEKMAP_RETURN_IF_ERROR(tx.begin_status());
  auto existing = FindMapLocked(name);
  if (!existing.ok()) return existing.status();
  if (existing->has_value()) {
    return absl::AlreadyExistsError(absl::StrCat("name: a map named '", name, "' exists"));
  }
  Stmt ins(db_,
           "INSERT INTO maps(name, format_version, state, laser_scans, created_at_us, "
           "updated_at_us) VALUES (?1, 0, ?2, 0, ?3, ?3)");
  ins.Bind(1, name).BindBlob(2, std::string()).Bind(3, NowUs());
  auto done = ins.Step("insert map");
  if (!done.ok()) return done.status();
  const int64_t id = sqlite3_last_insert_rowid(db_);
  SEEKMAP_RETURN_IF_ERROR(SetActiveMapLocked(id));
  auto created = FindMapLocked(name);
  if (!created.ok()) return created.status();
  SEEKMAP_RETURN_IF_ERROR(tx.Commit());
  MapRecord record = **created;
  record.active = true;
  return record;
}

absl::StatusOr<std::pair<MapRecord, std::string>> Store::ReadMap(const std::string& name) {
  absl::MutexLock lock(&mu_);
  auto found = FindMapLocked(name);
  if (!found.ok()) return found.status();
  if (!found->has_value()) {
    return absl::NotFoundError(absl::StrCat("name: no map named '", name, "'"));
  }
  Stmt s(db_, "SELECT state FROM maps WHERE id = ?1");
  s.Bind(1, (*found)->id.value);
  auto row = s.Step("read map state");
  if (!row.ok()) return row.status();
  if (!*row) return absl::NotFoundError(absl::StrCat("name: no map named '", name, "'"));
  return std::make_pair(**found, s.Text(0));
}

absl::StatusOr<MapRecord> Store::ActivateMap(const std::string& name) {
  absl::MutexLock lock(&mu_);
  Transaction tx(db_);
  SEEKMAP_RETURN_IF_ERROR(tx.begin_status());
  auto found = FindMapLocked(name);
  if (!found.ok()) return found.status();
  if (!found->has_value()) {
    return absl::NotFoundError(absl::StrCat("name: no map named '", name, "'"));
  }
  SEEKMAP_RETURN_IF_ERROR(SetActiveMapLocked((*found)->id.value));
  SEEKMAP_RETURN_IF_ERROR(tx.Commit());
  MapRecord record = **found;
  record.active = true;
  return record;
}

absl::Status Store::DeleteMap(const std::string& name) {
  absl::MutexLock lock(&mu_);
  Transaction tx(db_);
  SEEKMAP_RETURN_IF_ERROR(tx.begin_status());
  auto found = FindMapLocked(name);
  if (!found.ok()) return found.status();
  if (!found->has_value()) {
    return absl::NotFoundError(absl::StrCat("name: no map named '", name, "'"));
  }
  if ((*found)->active) {
    return absl::FailedPreconditionError(
        absl::StrCat("name: map '", name, "' is the active map; load another map first"));
  }
  Stmt del(db_, "DELETE FROM maps WHERE id = ?1");
  del.Bind(1, (*found)->id.value);
  auto done = del.Step("delete map");
  if (!done.ok()) return done.status();
  return tx.Commit();
}

absl::StatusOr<std::vector<RoomLabel>> Store::ListRoomLabels(MapId map) {
  absl::MutexLock lock(&mu_);
  return ListRoomLabelsLocked(map);
}

absl::StatusOr<std::pair<MapRecord, std::vector<RoomLabel>>> Store::ListActiveRoomLabels() {
  // One connection under one lock: no write can come between the reads.
  absl::MutexLock lock(&mu_);
  auto active = ActiveMapLocked();
  if (!active.ok()) return active.status();
  auto labels = ListRoomLabelsLocked(active->id);
  if (!labels.ok()) return labels.status();
  return std::make_pair(*std::move(active), *std::move(labels));
}

absl::StatusOr<std::vector<RoomLabel>> Store::ListRoomLabelsLocked(MapId map) {
  Stmt s(db_, "SELECT room_id, label FROM room_labels WHERE map_id = ?1 ORDER BY room_id");
  s.Bind(1, map.value);
  std::vector<RoomLabel> out;
  while (true) {
    auto row = s.Step("list room labels");
    if (!row.ok()) return row.status();
    if (!*row) break;
    out.push_back(RoomLabel{static_cast<uint64_t>(s.Int(0)), s.Text(1)});
  }
  return out;
}

absl::Status Store::SetRoomLabel(MapId map, uint64_t room_id, const std::string& label) {
  absl::MutexLock lock(&mu_);
  Transaction tx(db_);
  SEEKMAP_RETURN_IF_ERROR(tx.begin_status());
  SEEKMAP_RETURN_IF_ERROR(SetRoomLabelLocked(map, room_id, label));
  return tx.Commit();
}

absl::StatusOr<MapRecord> Store::SetActiveRoomLabel(uint64_t room_id, const std::string& label) {
  absl::MutexLock lock(&mu_);
  Transaction tx(db_);
  SEEKMAP_RETURN_IF_ERROR(tx.begin_status());
  auto active = ActiveMapLocked();
  if (!active.ok()) return active.status();
  SEEKMAP_RETURN_IF_ERROR(SetRoomLabelLocked(active->id, room_id, label));
  SEEKMAP_RETURN_IF_ERROR(tx.Commit());
  return active;
}

absl::Status Store::SetRoomLabelLocked(MapId map, uint64_t room_id, const std::string& label) {
  const std::string key = FoldCase(label);
  {
    Stmt clash(db_, "SELECT room_id, label FROM room_labels WHERE map_id = ?1 AND label_key = ?2");
    clash.Bind(1, map.value).Bind(2, key);
    auto row = clash.Step("check label");
    if (!row.ok()) return row.status();
    if (*row && static_cast<uint64_t>(clash.Int(0)) != room_id) {
      return absl::AlreadyExistsError(
          absl::StrCat("name: room ", clash.Int(0), " is already labelled '", clash.Text(1), "'"));
    }
  }
  Stmt up(db_,
          "INSERT INTO room_labels(map_id, room_id, label, label_key, updated_at_us) "
          "VALUES (?1, ?2, ?3, ?4, ?5) ON CONFLICT(map_id, room_id) DO UPDATE SET "
          "label = excluded.label, label_key = excluded.label_key, "
          "updated_at_us = excluded.updated_at_us");
  up.Bind(1, map.value)
      .Bind(2, static_cast<int64_t>(room_id))
      .Bind(3, label)
      .Bind(4, key)
      .Bind(5, NowUs());
  auto done = up.Step("set room label");
  return done.ok() ? absl::OkStatus() : done.status();
}

absl::Status Store::ClearRoomLabel(MapId map, uint64_t room_id) {
  absl::MutexLock lock(&mu_);
  Transaction tx(db_);
  SEEKMAP_RETURN_IF_ERROR(tx.begin_status());
  SEEKMAP_RETURN_IF_ERROR(ClearRoomLabelLocked(map, room_id));
  return tx.Commit();
}

absl::StatusOr<MapRecord> Store::ClearActiveRoomLabel(uint64_t room_id) {
  absl::MutexLock lock(&mu_);
  Transaction tx(db_);
  SEEKMAP_RETURN_IF_ERROR(tx.begin_status());
  auto active = ActiveMapLocked();
  if (!active.ok()) return active.status();
  SEEKMAP_RETURN_IF_ERROR(ClearRoomLabelLocked(active->id, room_id));
  SEEKMAP_RETURN_IF_ERROR(tx.Commit());
  return active;
}

absl::Status Store::ClearRoomLabelLocked(MapId map, uint64_t room_id) {
  Stmt del(db_, "DELETE FROM room_labels WHERE map_id = ?1 AND room_id = ?2");
  del.Bind(1, map.value).Bind(2, static_cast<int64_t>(room_id));
  auto done = del.Step("clear room label");
  if (!done.ok()) return done.status();
  if (sqlite3_changes(db_) == 0) {
    return absl::NotFoundError(absl::StrCat("room_id: room ", room_id, " has no label"));
  }
  return absl::OkStatus();
}

absl::StatusOr<std::vector<ObjectRecord>> Store::ListObjects() {
  absl::MutexLock lock(&mu_);
  Stmt s(db_, (std::string(kObjectColumns) + "ORDER BY name_key").c_str());
  s.Bind(1, int64_t{0});
  std::vector<ObjectRecord> out;
  while (true) {
    auto row = s.Step("list objects");
    if (!row.ok()) return row.status();
    if (!*row) break;
    out.push_back(ReadObjectRow(s));
  }
  return out;
}

absl::StatusOr<std::vector<ObjectModelRecord>> Store::ListObjectModels() {
  absl::MutexLock lock(&mu_);
  Stmt s(db_, "SELECT id, name, model_version, model FROM objects ORDER BY name_key");
  std::vector<ObjectModelRecord> out;
  while (true) {
    auto row = s.Step("list object models");
    if (!row.ok()) return row.status();
    if (!*row) break;
    ObjectModelRecord o;
    o.object_id = static_cast<uint64_t>(s.Int(0));
    o.name = s.Text(1);
    o.model_version = static_cast<uint32_t>(s.Int(2));
    o.model = s.Text(3);
    out.push_back(std::move(o));
  }
  return out;
}

absl::StatusOr<ObjectRecord> Store::GetObjectLocked(const char* where_sql, const std::string& key,
                                                    bool with_images) {
  Stmt s(db_, (std::string(kObjectColumns) + where_sql).c_str());
  s.Bind(1, int64_t{with_images ? 1 : 0}).Bind(2, key);
  auto row = s.Step("get object");
  if (!row.ok()) return row.status();
  if (!*row) return absl::NotFoundError("no such object");
  return ReadObjectRow(s);
}

absl::StatusOr<ObjectRecord> Store::GetObject(uint64_t object_id, bool with_images) {
  absl::MutexLock lock(&mu_);
  auto o =
      GetObjectLocked("WHERE id = CAST(?2 AS INTEGER)", std::to_string(object_id), with_images);
  if (absl::IsNotFound(o.status())) {
    return absl::NotFoundError(absl::StrCat("object_id: no object with id ", object_id));
  }
  return o;
}

absl::StatusOr<ObjectRecord> Store::GetObjectByName(const std::string& name, bool with_images) {
  absl::MutexLock lock(&mu_);
  auto o = GetObjectLocked("WHERE name_key = ?2", FoldCase(name), with_images);
  if (absl::IsNotFound(o.status())) {
    return absl::NotFoundError(absl::StrCat("name: no object named '", name, "'"));
  }
  return o;
}

absl::StatusOr<ObjectRecord> Store::InsertObject(const NewObject& object) {
  absl::MutexLock lock(&mu_);
  Transaction tx(db_);
  SEEKMAP_RETURN_IF_ERROR(tx.begin_status());
  Stmt ins(db_,
           "INSERT INTO objects(name, name_key, created_at_us, model_version, model, "
           "thumbnail_png, mask_png) VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7)");
  ins.Bind(1, object.name)
      .Bind(2, FoldCase(object.name))
      .Bind(3, NowUs())
      .Bind(4, static_cast<int64_t>(object.model_version))
      .BindBlob(5, object.model)
      .BindBlob(6, object.thumbnail_png)
      .BindBlob(7, object.mask_png);
  auto done = ins.Step("insert object");
  if (!done.ok()) {
    if (IsConstraintError(db_)) {
      return absl::AlreadyExistsError(
          absl::StrCat("name: an object named '", object.name, "' exists"));
    }
    return done.status();
  }
  const auto id = static_cast<uint64_t>(sqlite3_last_insert_rowid(db_));
  auto record = GetObjectLocked("WHERE id = CAST(?2 AS INTEGER)", std::to_string(id), false);
  if (!record.ok()) return record.status();
  SEEKMAP_RETURN_IF_ERROR(tx.Commit());
  return record;
}

absl::StatusOr<ObjectRecord> Store::RenameObject(uint64_t object_id, const std::string& new_name) {
  absl::MutexLock lock(&mu_);
  Transaction tx(db_);
  SEEKMAP_RETURN_IF_ERROR(tx.begin_status());
  Stmt up(db_, "UPDATE objects SET name = ?2, name_key = ?3 WHERE id = ?1");
  up.Bind(1, static_cast<int64_t>(object_id)).Bind(2, new_name).Bind(3, FoldCase(new_name));
  auto done = up.Step("rename object");
  if (!done.ok()) {
    if (IsConstraintError(db_)) {
      return absl::AlreadyExistsError(
          absl::StrCat("new_name: an object named '", new_name, "' exists"));
    }
    return done.status();
  }
  if (sqlite3_changes(db_) == 0) {
    return absl::NotFoundError(absl::StrCat("object_id: no object with id ", object_id));
  }
  auto record = GetObjectLocked("WHERE id = CAST(?2 AS INTEGER)", std::to_string(object_id), false);
  if (!record.ok()) return record.status();
  SEEKMAP_RETURN_IF_ERROR(tx.Commit());
  return record;
}

absl::Status Store::DeleteObject(uint64_t object_id) {
  absl::MutexLock lock(&mu_);
  Transaction tx(db_);
  SEEKMAP_RETURN_IF_ERROR(tx.begin_status());
  Stmt del(db_, "DELETE FROM objects WHERE id = ?1");
  del.Bind(1, static_cast<int64_t>(object_id));
  auto done = del.Step("delete object");
  if (!done.ok()) return done.status();
  if (sqlite3_changes(db_) == 0) {
    return absl::NotFoundError(absl::StrCat("object_id: no object with id ", object_id));
  }
  return tx.Commit();
}

absl::StatusOr<std::string> Store::IntegrityCheck() {
  absl::MutexLock lock(&mu_);
  Stmt s(db_, "PRAGMA integrity_check");
  std::string out;
  while (true) {
    auto row = s.Step("integrity check");
    if (!row.ok()) return row.status();
    if (!*row) break;
    if (!out.empty()) out += "\n";
    out += s.Text(0);
  }
  return out;
}

absl::Status Store::RecordSightings(MapId map, const std::vector<SightingRecord>& sightings,
                                    const std::vector<ObjectPlaceRecord>& places) {
  absl::MutexLock lock(&mu_);
  Transaction tx(db_);
  SEEKMAP_RETURN_IF_ERROR(tx.begin_status());
  for (const SightingRecord& r : sightings) {
    Stmt ins(db_,
             "INSERT INTO sightings(map_id, object_id, seen_at_us, robot_x, robot_y, robot_theta, "
             "pan, tilt, zoom, image_x, image_y, bearing, range_m, score, sift_matches, crop_jpeg) "
             "VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11, ?12, ?13, ?14, ?15, ?16)");
    ins.Bind(1, map.value)
        .Bind(2, static_cast<int64_t>(r.object_id))
        .Bind(3, r.seen_at_us)
        .BindDouble(4, r.robot_x)
        .BindDouble(5, r.robot_y)
        .BindDouble(6, r.robot_theta)
        .BindDouble(7, r.pan_rad)
        .BindDouble(8, r.tilt_rad)
        .BindDouble(9, r.zoom)
        .BindDouble(10, r.image_x)
        .BindDouble(11, r.image_y)
        .BindDouble(12, r.bearing_rad)
        .BindDouble(14, r.score)
        .Bind(15, int64_t{r.sift_matches})
        .BindBlob(16, r.crop_jpeg);
    if (r.range_m) {
      ins.BindDouble(13, *r.range_m);
    } else {
      ins.BindNull(13);
    }
    auto done = ins.Step("record sighting");
    if (!done.ok()) return done.status();
  }
  for (const ObjectPlaceRecord& p : places) {
    Stmt up(db_,
            "INSERT INTO object_places(map_id, object_id, x, y, cov_xx, cov_xy, cov_yy, room_id, "
            "last_seen_us, moved) VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10) "
            "ON CONFLICT(map_id, object_id) DO UPDATE SET x = ?3, y = ?4, cov_xx = ?5, "
            "cov_xy = ?6, cov_yy = ?7, room_id = ?8, last_seen_us = ?9, moved = ?10");
    up.Bind(1, map.value)
        .Bind(2, static_cast<int64_t>(p.object_id))
        .BindDouble(3, p.x_m)
        .BindDouble(4, p.y_m)
        .BindDouble(5, p.cov_xx)
        .BindDouble(6, p.cov_xy)
        .BindDouble(7, p.cov_yy)
        .Bind(8, static_cast<int64_t>(p.room_id))
        .Bind(9, p.last_seen_us)
        .Bind(10, int64_t{p.moved ? 1 : 0});
    auto done = up.Step("record object place");
    if (!done.ok()) return done.status();
  }
  return tx.Commit();
}

absl::Status Store::MarkObjectsMoved(MapId map, const std::vector<uint64_t>& object_ids) {
  absl::MutexLock lock(&mu_);
  Transaction tx(db_);
  SEEKMAP_RETURN_IF_ERROR(tx.begin_status());
  for (uint64_t id : object_ids) {
    Stmt up(db_, "UPDATE object_places SET moved = 1 WHERE map_id = ?1 AND object_id = ?2");
    up.Bind(1, map.value).Bind(2, static_cast<int64_t>(id));
    auto done = up.Step("mark object moved");
    if (!done.ok()) return done.status();
  }
  return tx.Commit();
}

absl::StatusOr<std::vector<ObjectPlaceRecord>> Store::ListObjectPlaces(MapId map) {
  absl::MutexLock lock(&mu_);
  Stmt s(db_,
         "SELECT p.object_id, o.name, p.x, p.y, p.cov_xx, p.cov_xy, p.cov_yy, p.room_id, "
         "p.last_seen_us, p.moved, (SELECT COUNT(*) FROM sightings g WHERE g.map_id = p.map_id "
         "AND g.object_id = p.object_id) FROM object_places p JOIN objects o ON o.id = "
         "p.object_id WHERE p.map_id = ?1 ORDER BY o.name_key");
  s.Bind(1, map.value);
  std::vector<ObjectPlaceRecord> out;
  while (true) {
    auto row = s.Step("list object places");
    if (!row.ok()) return row.status();
    if (!*row) break;
    ObjectPlaceRecord p;
    p.object_id = static_cast<uint64_t>(s.Int(0));
    p.name = s.Text(1);
    p.x_m = s.Double(2);
    p.y_m = s.Double(3);
    p.cov_xx = s.Double(4);
    p.cov_xy = s.Double(5);
    p.cov_yy = s.Double(6);
    p.room_id = static_cast<uint64_t>(s.Int(7));
    p.last_seen_us = s.Int(8);
    p.moved = s.Int(9) != 0;
    p.sightings = static_cast<uint32_t>(s.Int(10));
    out.push_back(std::move(p));
  }
  return out;
}

absl::StatusOr<std::vector<SightingRecord>> Store::ListSightings(MapId map, uint64_t object_id,
                                                                 bool with_crops, int limit) {
  absl::MutexLock lock(&mu_);
  Stmt s(db_,
         "SELECT object_id, seen_at_us, robot_x, robot_y, robot_theta, pan, tilt, zoom, image_x, "
         "image_y, bearing, range_m, score, sift_matches, CASE WHEN ?3 THEN crop_jpeg ELSE x'' "
         "END FROM sightings WHERE map_id = ?1 AND object_id = ?2 ORDER BY seen_at_us DESC, id "
         "DESC LIMIT ?4");
  s.Bind(1, map.value)
      .Bind(2, static_cast<int64_t>(object_id))
      .Bind(3, int64_t{with_crops ? 1 : 0})
      .Bind(4, int64_t{limit});
  std::vector<SightingRecord> out;
  while (true) {
    auto row = s.Step("list sightings");
    if (!row.ok()) return row.status();
    if (!*row) break;
    SightingRecord r;
    r.object_id = static_cast<uint64_t>(s.Int(0));
    r.seen_at_us = s.Int(1);
    r.robot_x = s.Double(2);
    r.robot_y = s.Double(3);
    r.robot_theta = s.Double(4);
    r.pan_rad = s.Double(5);
    r.tilt_rad = s.Double(6);
    r.zoom = s.Double(7);
    r.image_x = s.Double(8);
    r.image_y = s.Double(9);
    r.bearing_rad = s.Double(10);
    if (!s.IsNull(11)) r.range_m = s.Double(11);
    r.score = s.Double(12);
    r.sift_matches = static_cast<int>(s.Int(13));
    r.crop_jpeg = s.Text(14);
    out.push_back(std::move(r));
  }
  return out;
}

}  // namespace seekmap::store
