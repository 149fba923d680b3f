#ifndef SEEKMAP_DAEMON_STORE_STORE_H_
#define SEEKMAP_DAEMON_STORE_STORE_H_

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "absl/base/thread_annotations.h"
#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/synchronization/mutex.h"

struct sqlite3;

namespace seekmap::store {

// Small value-type ids (style.md habit 6).
struct MapId {
  int64_t value = 0;
  friend bool operator==(MapId, MapId) = default;
};

struct MapRecord {
  MapId id;
  std::string name;
  uint32_t format_version = 0;
  uint64_t size_bytes = 0;
  uint64_t laser_scans = 0;
  int64_t created_at_us = 0;  // Unix time, microseconds
  int64_t updated_at_us = 0;
  bool active = false;
};

struct RoomLabel {
  uint64_t room_id = 0;
  std::string label;
};

struct ObjectRecord {
  uint64_t object_id = 0;
  std::string name;
  int64_t created_at_us = 0;
  uint32_t model_version = 0;
  uint64_t model_bytes = 0;
  // Filled only when asked for (GetObject with images); PNG bytes.
  std::string thumbnail_png;
  std::string mask_png;
};

// An object's stored model (for detection).
struct ObjectModelRecord {
  uint64_t object_id = 0;
  std::string name;
  uint32_t model_version = 0;
  std::string model;
};

// A new object model to store (teaching fills it).
struct NewObject {
  std::string name;
  uint32_t model_version = 0;
  std::string model;
  std::string thumbnail_png;
  std::string mask_png;
};

// One verified detection of an object by the search (map frame).
struct SightingRecord {
  uint64_t object_id = 0;
  int64_t seen_at_us = 0;  // Unix time, microseconds
  double robot_x = 0, robot_y = 0, robot_theta = 0;
  double pan_rad = 0, tilt_rad = 0, zoom = 1;
  double image_x = 0, image_y = 0;
  double bearing_rad = 0;
  std::optional<double> range_m;
  double score = 0;
  int sift_matches = 0;
  std::string crop_jpeg;  // empty unless asked for when read
};

// Where an object is in one map.
struct ObjectPlaceRecord {
  uint64_t object_id = 0;
  std::string name;  // filled when read
  double x_m = 0, y_m = 0;
  double cov_xx = 0, cov_xy = 0, cov_yy = 0;
  uint64_t room_id = 0;  // 0: in no room
  int64_t last_seen_us = 0;
  bool moved = false;
  uint32_t sightings = 0;  // filled when read: the object's sightings in the map
};

// The daemon's persistent state: a SQLite database (seekmap.db) in WAL mode
// with synchronous=FULL, schema versioned by PRAGMA user_version and migrated
// forward at Open. Every mutating method is one transaction and returns only
// after it has committed, so an acknowledged write survives a crash (SIGKILL
// or power loss) of the process.
//
// Inputs are expected to be validated by the caller (names normalised);
// uniqueness and existence are checked here, returning AlreadyExists /
// NotFound / FailedPrecondition. Storage failures return Internal or
// Unavailable with SQLite's message.
//
// Thread-safety: all methods are thread-safe (one connection, serialised by
// a mutex). Never call from a real-time loop.
class Store {
 public:
  // Name of the map created at first start.
  static constexpr const char* kDefaultMapName = "default";
  // Schema version this build writes.
  static constexpr int kSchemaVersion = 2;

  // Opens (creating if needed) `state_dir`/seekmap.db. Fails with
  // FailedPrecondition for a database written by a newer schema, and with
  // the path and SQLite's message for anything else.
  static absl::StatusOr<std::unique_ptr<Store>> Open(const std::string& state_dir);

  Store(const Store&) = delete;
  Store& operator=(const Store&) = delete;
  ~Store();

  const std::string& path() const { return path_; }

  // --- maps ---
  absl::StatusOr<MapRecord> ActiveMap();
  absl::StatusOr<std::vector<MapRecord>> ListMaps();
  // Writes `state` into the map `name` (empty = the active map) and makes it
  // active. A new name copies the active map's room labels, object places
  // and sightings ("save as"); an existing other map needs `overwrite` (else
  // AlreadyExists) and then has them replaced by the active map's (they
  // named and placed things in its old frame).
  absl::StatusOr<MapRecord> SaveMap(const std::string& name, bool overwrite,
                                    uint32_t format_version, const std::string& state,
                                    uint64_t laser_scans);
  // Creates an empty map (format 0, no labels) and makes it active;
  // AlreadyExists when the name is taken.
  absl::StatusOr<MapRecord> CreateMap(const std::string& name);
  // Reads a stored map's state blob; NotFound when absent.
  absl::StatusOr<std::pair<MapRecord, std::string>> ReadMap(const std::string& name);
  // Makes the map active; NotFound when absent.
  absl::StatusOr<MapRecord> ActivateMap(const std::string& name);
  // Deletes a map and its labels; FailedPrecondition for the active map.
  absl::Status DeleteMap(const std::string& name);

  // --- room labels of one map ---
  absl::StatusOr<std::vector<RoomLabel>> ListRoomLabels(MapId map);
  // The active map and its labels, read consistently.
  absl::StatusOr<std::pair<MapRecord, std::vector<RoomLabel>>> ListActiveRoomLabels();
  // Sets or replaces a room's label; AlreadyExists when another room of the
  // map has the same label (ASCII case-insensitive).
  absl::Status SetRoomLabel(MapId map, uint64_t room_id, const std::string& label);
  // NotFound when the room has no label.
  absl::Status ClearRoomLabel(MapId map, uint64_t room_id);
  // The same on whichever map is active, resolved inside the write's
  // transaction (so a concurrent SaveMap/LoadMap cannot split the two).
  // Return the map the label was written to.
  absl::StatusOr<MapRecord> SetActiveRoomLabel(uint64_t room_id, const std::string& label);
  absl::StatusOr<MapRecord> ClearActiveRoomLabel(uint64_t room_id);

  // --- objects ---
  absl::StatusOr<std::vector<ObjectRecord>> ListObjects();
  absl::StatusOr<ObjectRecord> GetObject(uint64_t object_id, bool with_images);
  absl::StatusOr<ObjectRecord> GetObjectByName(const std::string& name, bool with_images);
  absl::StatusOr<ObjectRecord> InsertObject(const NewObject& object);
  // The models of every object, sorted by name.
  absl::StatusOr<std::vector<ObjectModelRecord>> ListObjectModels();
  absl::StatusOr<ObjectRecord> RenameObject(uint64_t object_id, const std::string& new_name);
  absl::Status DeleteObject(uint64_t object_id);

  // --- objects in a map (the search) ---
  // Appends sightings and sets places (replacing an object's place in the
  // map), in one transaction. NotFound-free: ids are the caller's (a
  // deleted object's rows fail the foreign key: Internal).
  absl::Status RecordSightings(MapId map, const std::vector<SightingRecord>& sightings,
                               const std::vector<ObjectPlaceRecord>& places);
  // Marks objects' places in the map as moved (unknown ids are ignored).
  absl::Status MarkObjectsMoved(MapId map, const std::vector<uint64_t>& object_ids);
  // Every placed object of the map, sorted by name.
  absl::StatusOr<std::vector<ObjectPlaceRecord>> ListObjectPlaces(MapId map);
  // An object's sightings in the map, newest first, at most `limit`.
  absl::StatusOr<std::vector<SightingRecord>> ListSightings(MapId map, uint64_t object_id,
                                                            bool with_crops, int limit);

  // Runs PRAGMA integrity_check; returns its text ("ok" when healthy).
  absl::StatusOr<std::string> IntegrityCheck();

 private:
  Store(std::string path, sqlite3* db);
  absl::Status Migrate() ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_);
  absl::StatusOr<MapRecord> ActiveMapLocked() ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_);
  // Records `id` as the active map (inside the caller's transaction).
  absl::Status SetActiveMapLocked(int64_t id) ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_);
  // Copies map `from`'s room labels, object places and sightings to map
  // `to` (which must have none).
  absl::Status CopyMapAnnotationsLocked(int64_t from, int64_t to)
      ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_);
  absl::StatusOr<std::optional<MapRecord>> FindMapLocked(const std::string& name)
      ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_);
  absl::StatusOr<std::vector<RoomLabel>> ListRoomLabelsLocked(MapId map)
      ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_);
  absl::Status SetRoomLabelLocked(MapId map, uint64_t room_id, const std::string& label)
      ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_);
  absl::Status ClearRoomLabelLocked(MapId map, uint64_t room_id) ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_);
  absl::StatusOr<ObjectRecord> GetObjectLocked(const char* where_sql, const std::string& key,
                                               bool with_images) ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_);

  const std::string path_;
  absl::Mutex mu_;
  sqlite3* db_ ABSL_GUARDED_BY(mu_);
};

}  // namespace seekmap::store

#endif  // SEEKMAP_DAEMON_STORE_STORE_H_
