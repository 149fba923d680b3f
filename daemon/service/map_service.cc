#include "daemon/service/map_service.h"

#include <algorithm>
#include <memory>
#include <utility>
#include <vector>

#include "core/common/status_macros.h"
#include "core/mapping/map_server.h"
#include "core/navgraph/segment_rooms.h"
#include "daemon/convert/api.h"
#include "daemon/convert/mapping_state.h"
#include "daemon/runtime/log.h"
#include "daemon/service/validate.h"
#include "opencv2/imgcodecs.hpp"

namespace seekmap::service {
namespace {

using runtime::Mapper;
using runtime::MapSession;

// map_server colours of one occupancy cell (percent, -1 unknown).
uint8_t MapServerGrey(int8_t v) {
  if (v == mapping::OccupancyGrid::kUnknown) return 205;
  if (v > 65) return 0;
  if (v < 20) return 254;
  return 205;
}

std::string EncodePng(const mapping::OccupancyGrid& grid) {
  cv::Mat image(grid.height, grid.width, CV_8UC1);
  for (int j = 0; j < grid.height; ++j) {
    uint8_t* row = image.ptr<uint8_t>(grid.height - 1 - j);
    for (int i = 0; i < grid.width; ++i) row[i] = MapServerGrey(grid.at(i, j));
  }
  std::vector<uint8_t> png;
  cv::imencode(".png", image, png);
  return std::string(png.begin(), png.end());
}

absl::Status NoMapYet() {
  return absl::UnavailableError("no map yet (no laser scans integrated, or SLAM is disabled)");
}

// What SaveMap takes from the loop: a copy of the state (the trajectory's
// chunks and the SLAM map are shared, the graph is small) and a view of
// the SLAM map being built.
struct SaveView {
  runtime::MappingState state;
  std::optional<mapping::MapBuilderView> slam;
};

}  // namespace

absl::StatusOr<MapSession> MapService::SwapIn(MapSession next) {
  auto next_ptr = std::make_shared<MapSession>(std::move(next));
  auto swap = ctx_->mapper().commands().Post<MapSession>(
      [next_ptr](Mapper& mapper) -> absl::StatusOr<MapSession> {
        return mapper.Swap(std::move(*next_ptr));
      });
  absl::StatusOr<MapSession> old = runtime::Await(swap, ctx_->command_timeout, "mapping");
  if (!old.ok()) {
    // The swap never ran and never will: take the session back here, so
    // that neither its builder (tasks queued on the worker) nor its maps
    // are freed on the loop when the dead command is drained.
    MapSession unused = std::move(*next_ptr);
    ctx_->mapper().Retire(std::move(unused.builder));
  }
  return old;
}

void MapService::SwapBack(MapSession old, const absl::Status& why) {
  auto old_ptr = std::make_shared<MapSession>(std::move(old));
  auto undo = ctx_->mapper().commands().Post<MapSession>(
      [old_ptr](Mapper& mapper) -> absl::StatusOr<MapSession> {
        return mapper.Swap(std::move(*old_ptr));
      },
      runtime::CommandQueue<Mapper>::Admission::kAlways);
  absl::StatusOr<MapSession> undone = runtime::AwaitCompletion(undo);
  if (!undone.ok()) {
    // Only a closed queue refuses it: the daemon is stopping. The store
    // still names the previous map, which a restart restores.
    runtime::LogError(absl::StrCat("could not restore the previous map after '", why.message(),
                                   "': ", std::string(undone.status().message())));
    MapSession unused = std::move(*old_ptr);
    ctx_->mapper().Retire(std::move(unused.builder));
    return;
  }
  ctx_->mapper().Retire(std::move(undone->builder));
}

absl::Status MapService::ListMaps(const v1::ListMapsRequest&, v1::ListMapsResponse* resp) noexcept {
  return Guard("ListMaps", [&]() -> absl::Status {
    SEEKMAP_ASSIGN_OR_RETURN(const auto maps, ctx_->store->ListMaps());
    for (const auto& m : maps) convert::ToProto(m, resp->add_maps());
    return absl::OkStatus();
  });
}

absl::Status MapService::SaveMap(const v1::SaveMapRequest& req, v1::MapInfo* resp) noexcept {
  return Guard("SaveMap", [&]() -> absl::Status {
    SEEKMAP_RETURN_IF_ERROR(Validate(req));
    absl::MutexLock lock(&maps_mu_);
    auto taken =
        ctx_->mapper().commands().Post<SaveView>([](Mapper& mapper) -> absl::StatusOr<SaveView> {
          return SaveView{mapper.state(), mapper.SlamView()};
        });
    SEEKMAP_ASSIGN_OR_RETURN(SaveView view,
                             runtime::Await(taken, ctx_->command_timeout, "mapping"));
    runtime::MappingState& state = view.state;
    {
      // Extra-room ids the latest products gave out (a label may already
      // name one) are never given again after a restart.
      const auto products = ctx_->mapper().products();
      if (products->generation == state.generation) {
        state.next_extra_room_id =
            std::max(state.next_extra_room_id, products->areas.next_extra_room_id);
        // Their cells too: a restore gives the same rooms the same ids.
        if (products->areas.width > 0) {
          state.extra_room_areas = std::make_shared<const navgraph::RoomAreas>(
              navgraph::ExtraRoomsOnly(products->areas));
        }
      }
    }
    if (!state.slam_map && view.slam) {
      // Mapping: the SLAM map as it stands, copied here, off the loop.
      auto frozen = std::make_shared<mapping::FrozenMap>(view.slam->Freeze());
      if (!frozen->nodes.empty()) state.slam_map = std::move(frozen);
    }
    const std::string blob = convert::SerializeMappingState(state);
    if (ctx_->max_map_bytes > 0 && blob.size() > ctx_->max_map_bytes) {
      return absl::ResourceExhaustedError(absl::StrCat("mapping state is ", blob.size(),
                                                       " bytes, more than the limit of ",
                                                       ctx_->max_map_bytes));
    }
    SEEKMAP_ASSIGN_OR_RETURN(
        const store::MapRecord saved,
        ctx_->store->SaveMap(req.name(), req.overwrite(), convert::kMappingFormatVersion, blob,
                             state.laser_scans));
    convert::ToProto(saved, resp);
    return absl::OkStatus();
  });
}

absl::Status MapService::LoadMap(const v1::LoadMapRequest& req, v1::MapInfo* resp) noexcept {
  return Guard("LoadMap", [&]() -> absl::Status {
    SEEKMAP_RETURN_IF_ERROR(Validate(req));
    absl::MutexLock lock(&maps_mu_);
    SEEKMAP_ASSIGN_OR_RETURN(const auto stored, ctx_->store->ReadMap(req.name()));
    const navgraph::NavGraphOptions& nav = ctx_->mapper().options().navgraph;
    absl::StatusOr<runtime::MappingState> state =
        convert::ParseMappingState(stored.first.format_version, stored.second, nav);
    if (!state.ok()) {
      return absl::FailedPreconditionError(
          absl::StrCat("name: map '", req.name(), "': ", std::string(state.status().message())));
    }
    if (auto labels = ctx_->store->ListRoomLabels(stored.first.id); labels.ok()) {
      std::vector<uint64_t> ids;
      for (const store::RoomLabel& l : *labels) ids.push_back(l.room_id);
      runtime::RaiseRoomIdsAboveLabels(ids, nav, &*state);
    }
    if (!state->slam_map && req.has_initial_pose()) {
      return absl::FailedPreconditionError(
          absl::StrCat("initial_pose: map '", req.name(),
                       "' has no SLAM map to localise in (saved by an older version)"));
    }
    // Localisation in the loaded map (its localizer is built here, off the
    // mapping loop: rendering the map takes about a second for a building),
    // or mapping on for a map saved without one.
    absl::StatusOr<MapSession> session = ctx_->mapper().SessionFor(*std::move(state));
    if (!session.ok()) {
      return absl::FailedPreconditionError(
          absl::StrCat("name: map '", req.name(), "': ", std::string(session.status().message())));
    }
    if (req.has_initial_pose()) {
      session->state.localizer->SetPose(convert::FromProto(req.initial_pose()));
    }
    SEEKMAP_ASSIGN_OR_RETURN(MapSession old, SwapIn(*std::move(session)));
    absl::StatusOr<store::MapRecord> activated = ctx_->store->ActivateMap(req.name());
    if (!activated.ok()) {
      SwapBack(std::move(old), activated.status());
      return activated.status();
    }
    ctx_->mapper().Retire(std::move(old.builder));
    convert::ToProto(*activated, resp);
    return absl::OkStatus();
  });
}

absl::Status MapService::NewMap(const v1::NewMapRequest& req, v1::MapInfo* resp) noexcept {
  return Guard("NewMap", [&]() -> absl::Status {
    SEEKMAP_RETURN_IF_ERROR(Validate(req));
    absl::MutexLock lock(&maps_mu_);
    // A taken name is refused before anything changes (the store still
    // checks, for a map made meanwhile by another connection).
    SEEKMAP_ASSIGN_OR_RETURN(const auto maps, ctx_->store->ListMaps());
    for (const store::MapRecord& m : maps) {
      if (m.name == req.name()) {
        return absl::AlreadyExistsError(
            absl::StrCat("name: a map named '", req.name(), "' exists"));
      }
    }
    // The fresh session is made here, off the loop; nothing has changed
    // when that fails.
    SEEKMAP_ASSIGN_OR_RETURN(std::shared_ptr<mapping::MapBuilder> builder,
                             ctx_->mapper().CreateBuilder());
    MapSession fresh{runtime::MappingState{}, std::move(builder)};
    fresh.state.nav.emplace(ctx_->mapper().options().navgraph);
    SEEKMAP_ASSIGN_OR_RETURN(MapSession old, SwapIn(std::move(fresh)));
    absl::StatusOr<store::MapRecord> created = ctx_->store->CreateMap(req.name());
    if (!created.ok()) {
      SwapBack(std::move(old), created.status());
      return created.status();
    }
    ctx_->mapper().Retire(std::move(old.builder));
    convert::ToProto(*created, resp);
    return absl::OkStatus();
  });
}

absl::Status MapService::DeleteMap(const v1::DeleteMapRequest& req,
                                   v1::DeleteMapResponse*) noexcept {
  return Guard("DeleteMap", [&]() -> absl::Status {
    SEEKMAP_RETURN_IF_ERROR(Validate(req));
    absl::MutexLock lock(&maps_mu_);
    return ctx_->store->DeleteMap(req.name());
  });
}

absl::Status MapService::GetTrajectory(const v1::GetTrajectoryRequest& req,
                                       v1::GetTrajectoryResponse* resp) noexcept {
  return Guard("GetTrajectory", [&]() -> absl::Status {
    SEEKMAP_RETURN_IF_ERROR(Validate(req));
    const size_t stride = std::max<uint32_t>(req.stride(), 1);
    const size_t max_poses = req.max_poses() == 0 ? 100000 : req.max_poses();
    // From the loop's published status: no command, no lock.
    const auto status = ctx_->mapper().status();
    std::vector<std::pair<double, sensors::Pose2>> poses;
    if (status->mode == runtime::MappingMode::kMapping && status->slam) {
      for (const auto& p : status->slam->Trajectory()) {
        poses.push_back({p.timestamp_s, {p.pose.x, p.pose.y, p.pose.theta}});
      }
      resp->set_optimised(true);
    } else {
      for (const sensors::Pose2& p : status->trajectory) poses.push_back({0.0, p});
    }
    resp->set_total_poses(poses.size());
    std::vector<size_t> picked;
    for (size_t i = 0; i < poses.size(); i += stride) picked.push_back(i);
    if (!poses.empty() && picked.back() != poses.size() - 1) picked.push_back(poses.size() - 1);
    const size_t first = picked.size() > max_poses ? picked.size() - max_poses : 0;
    resp->mutable_poses()->Reserve(static_cast<int>(picked.size() - first));
    for (size_t k = first; k < picked.size(); ++k) {
      const auto& [t, pose] = poses[picked[k]];
      v1::TimedPose* out = resp->add_poses();
      out->set_timestamp_s(t);
      convert::ToProto(pose, out->mutable_pose());
    }
    return absl::OkStatus();
  });
}

absl::Status MapService::GetMap(const v1::GetMapRequest& req, v1::GetMapResponse* resp) noexcept {
  return Guard("GetMap", [&]() -> absl::Status {
    SEEKMAP_RETURN_IF_ERROR(Validate(req));
    const auto products = ctx_->mapper().products();
    const mapping::OccupancyGrid& grid = products->grid;
    if (grid.width == 0 || grid.height == 0) return NoMapYet();
    const bool pgm = req.format() == v1::MAP_IMAGE_FORMAT_PGM;
    resp->set_image(pgm ? mapping::EncodeMapServer(grid, "map.pgm").pgm : EncodePng(grid));
    resp->set_format(pgm ? v1::MAP_IMAGE_FORMAT_PGM : v1::MAP_IMAGE_FORMAT_PNG);
    resp->set_width(static_cast<uint32_t>(grid.width));
    resp->set_height(static_cast<uint32_t>(grid.height));
    resp->set_resolution_m(grid.resolution_m);
    resp->mutable_origin()->set_x_m(grid.origin.x());
    resp->mutable_origin()->set_y_m(grid.origin.y());
    resp->set_laser_scans(products->laser_scans);
    return absl::OkStatus();
  });
}

absl::Status MapService::ExportMap(const v1::ExportMapRequest& req,
                                   v1::ExportMapResponse* resp) noexcept {
  return Guard("ExportMap", [&]() -> absl::Status {
    SEEKMAP_RETURN_IF_ERROR(Validate(req));
    std::string name = req.name();
    if (name.empty()) {
      SEEKMAP_ASSIGN_OR_RETURN(const store::MapRecord active, ctx_->store->ActiveMap());
      name = active.name;
    }
    const auto products = ctx_->mapper().products();
    if (products->grid.width == 0 || products->grid.height == 0) return NoMapYet();
    const mapping::MapServerFiles files =
        mapping::EncodeMapServer(products->grid, absl::StrCat(name, ".pgm"));
    resp->set_yaml_file_name(absl::StrCat(name, ".yaml"));
    resp->set_yaml(files.yaml);
    resp->set_pgm_file_name(absl::StrCat(name, ".pgm"));
    resp->set_pgm(files.pgm);
    return absl::OkStatus();
  });
}

}  // namespace seekmap::service
