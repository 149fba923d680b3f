#ifndef SEEKMAP_DAEMON_SERVICE_MAP_SERVICE_H_
#define SEEKMAP_DAEMON_SERVICE_MAP_SERVICE_H_

#include "absl/base/thread_annotations.h"
#include "absl/status/status.h"
#include "absl/synchronization/mutex.h"
#include "daemon/service/context.h"
#include "seekmap/v1/map_service.pb.h"

namespace seekmap::service {

// seekmap.v1.MapService: the stored maps and the one the mapping loop runs.
//
// The store's active map and the loop's session change together or not at
// all: LoadMap and NewMap swap the loop's session first (a command the loop
// never runs late: if it does not answer in time nothing changed), then
// commit the store; if the store refuses, the old session is swapped back
// (a command that is waited for to the end). SaveMap takes a cheap view of
// the session on the loop and serialises off it.
class MapService {
 public:
  explicit MapService(ServiceContext* context) : ctx_(context) {}

  absl::Status ListMaps(const v1::ListMapsRequest& req, v1::ListMapsResponse* resp) noexcept;
  absl::Status SaveMap(const v1::SaveMapRequest& req, v1::MapInfo* resp) noexcept;
  absl::Status LoadMap(const v1::LoadMapRequest& req, v1::MapInfo* resp) noexcept;
  absl::Status NewMap(const v1::NewMapRequest& req, v1::MapInfo* resp) noexcept;
  absl::Status DeleteMap(const v1::DeleteMapRequest& req, v1::DeleteMapResponse* resp) noexcept;
  absl::Status GetTrajectory(const v1::GetTrajectoryRequest& req,
                             v1::GetTrajectoryResponse* resp) noexcept;
  absl::Status GetMap(const v1::GetMapRequest& req, v1::GetMapResponse* resp) noexcept;
  absl::Status ExportMap(const v1::ExportMapRequest& req, v1::ExportMapResponse* resp) noexcept;

 private:
  // Swaps `next` into the loop; on success returns the session it replaced.
  absl::StatusOr<runtime::MapSession> SwapIn(runtime::MapSession next);
  // Puts `old` back after a failed commit; logs when even that fails (the
  // daemon is shutting down: the store still names the old map, which a
  // restart restores).
  void SwapBack(runtime::MapSession old, const absl::Status& why);

  ServiceContext* ctx_;
  // Serialises SaveMap/LoadMap/NewMap/DeleteMap so that the active map and
  // the loop's session change together.
  absl::Mutex maps_mu_;
};

}  // namespace seekmap::service

#endif  // SEEKMAP_DAEMON_SERVICE_MAP_SERVICE_H_
