#ifndef SEEKMAP_DAEMON_SERVICE_SEARCH_SERVICE_H_
#define SEEKMAP_DAEMON_SERVICE_SEARCH_SERVICE_H_

#include <atomic>
#include <cstdint>
#include <functional>
#include <string>
#include <thread>
#include <vector>

#include "absl/status/status.h"
#include "daemon/runtime/tasks/search_task.h"
#include "daemon/service/context.h"
#include "seekmap/v1/search_service.pb.h"

namespace seekmap::service {

// seekmap.v1.SearchService: starts, watches and cancels the runtime's
// search task (runtime/tasks/search_task.h) and answers from the store's
// object places of the active map (what SearchRecorder wrote).
class SearchService {
 public:
  explicit SearchService(ServiceContext* context) : ctx_(context) {}

  absl::Status StartSearch(const v1::StartSearchRequest& req, v1::Search* resp) noexcept;
  absl::Status GetSearch(const v1::GetSearchRequest& req, v1::Search* resp) noexcept;
  // Calls `write` with each change (at least once a second) until the
  // search ends, the client is gone (`write` false or `cancelled`) or the
  // daemon shuts down.
  absl::Status WatchSearch(const v1::WatchSearchRequest& req,
                           const std::function<bool(const v1::Search&)>& write,
                           const std::function<bool()>& cancelled) noexcept;
  absl::Status CancelSearch(const v1::CancelSearchRequest& req, v1::Search* resp) noexcept;
  absl::Status WhereIs(const v1::WhereIsRequest& req, v1::ObjectPlace* resp) noexcept;
  absl::Status ListRoomObjects(const v1::ListRoomObjectsRequest& req,
                               v1::ListRoomObjectsResponse* resp) noexcept;
  absl::Status FetchGoal(const v1::FetchGoalRequest& req, v1::FetchGoalResponse* resp) noexcept;

 private:
  ServiceContext* ctx_;
};

// Persists what the search finds: polls the search task's status and
// writes each new sighting and the triangulated places to the store
// (sightings and places of the active map), each object's room from the
// map's room areas. When a search succeeds, objects it looked for whose
// stored place is in a room it searched and that it did not see are marked
// moved. The store's only writer of sightings and places. Known gap: when
// a search ends and the next starts within one poll (200 ms), the first's
// last sightings and moved marks are not written.
//
// Thread-safety: Start/Stop from one thread; Poll from the recorder's
// thread only (tests call it directly without Start).
class SearchRecorder {
 public:
  explicit SearchRecorder(ServiceContext* context) : ctx_(context) {}
  ~SearchRecorder() { Stop(); }
  SearchRecorder(const SearchRecorder&) = delete;
  SearchRecorder& operator=(const SearchRecorder&) = delete;

  // Polls every 200 ms on its own thread.
  void Start();
  void Stop();
  // One poll: records what is new. Store errors are logged and retried at
  // the next poll (nothing recorded is lost; nothing is written twice).
  absl::Status Poll();

 private:
  ServiceContext* ctx_;
  std::thread thread_;
  std::atomic<bool> stop_{false};
  uint64_t search_id_ = 0;
  store::MapId map_;     // where search_id_'s sightings go
  size_t recorded_ = 0;  // sightings of search_id_ written
  bool finished_ = false;
};

// The sentence WhereIs answers with ("The cup is in the kitchen, about 0.4 m
// from the table; I saw it 5 minutes ago."). `room` is the room's label
// (empty: "in room <room_id>", or "in no room I know" for id 0);
// `place_name` empty: no named place nearby.
std::string WhereSentence(const std::string& object, const std::string& room, uint64_t room_id,
                          const std::string& place_name, double place_distance_m,
                          double seconds_ago, bool moved);

}  // namespace seekmap::service

#endif  // SEEKMAP_DAEMON_SERVICE_SEARCH_SERVICE_H_
