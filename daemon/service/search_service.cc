#include "daemon/service/search_service.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <utility>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "core/common/names.h"
#include "core/common/status_macros.h"
#include "core/navgraph/nav_graph.h"
#include "core/navigation/path_planner.h"
#include "core/search/search_plan.h"
#include "daemon/convert/api.h"
#include "daemon/convert/object_model.h"
#include "daemon/runtime/log.h"
#include "daemon/service/object_service.h"
#include "opencv2/imgcodecs.hpp"

namespace seekmap::service {
namespace {

using runtime::SearchState;
using runtime::SearchStatus;

absl::StatusOr<runtime::SearchTask*> TaskOf(ServiceContext* ctx) {
  runtime::SearchTask* task = ctx->runtime->search();
  if (task == nullptr) {
    return absl::FailedPreconditionError(
        "searching needs a camera, a pan-tilt-zoom unit and a drivable base; this source has "
        "not all three");
  }
  return task;
}

v1::Search::State StateOf(SearchState s) {
  switch (s) {
    case SearchState::kRunning:
      return v1::Search::RUNNING;
    case SearchState::kSucceeded:
      return v1::Search::SUCCEEDED;
    case SearchState::kFailed:
      return v1::Search::FAILED;
    case SearchState::kCancelled:
      return v1::Search::CANCELLED;
    case SearchState::kIdle:
      break;
  }
  return v1::Search::STATE_UNSPECIFIED;
}

std::string LabelOf(const std::vector<store::RoomLabel>& labels, uint64_t room_id) {
  for (const auto& l : labels) {
    if (l.room_id == room_id) return l.label;
  }
  return "";
}

// The room of an object at (x, y) seen from (from_x, from_y) (on furniture
// or against a wall it stands on cells no room has).
uint64_t RoomOf(const runtime::MapProducts& products, double x, double y, double from_x,
                double from_y) {
  const navgraph::RoomId room = products.areas.RoomSeenFrom(x, y, from_x, from_y);
  return room.valid() ? static_cast<uint64_t>(room.value) : 0;
}

// Where the newest sighting of `object_id` was taken from (the object's own
// position when there is none).
std::pair<double, double> SeenFrom(const SearchStatus& s, uint64_t object_id, double x, double y) {
  for (auto it = s.sightings.rbegin(); it != s.sightings.rend(); ++it) {
    if (it->object_id == object_id) return {it->robot_pose.x, it->robot_pose.y};
  }
  return {x, y};
}

// Sensor time (seconds) to Unix microseconds, by the mapper's newest scan.
int64_t WallUs(ServiceContext* ctx, double sensor_s) {
  const double newest = ctx->mapper().status()->last_scan_time_s;
  const int64_t now = std::chrono::duration_cast<std::chrono::microseconds>(
                          std::chrono::system_clock::now().time_since_epoch())
                          .count();
  return now - static_cast<int64_t>(std::llround(std::max(0.0, newest - sensor_s) * 1e6));
}

void ToProto(const SearchStatus& s, const runtime::MapProducts& products,
             const std::vector<store::RoomLabel>& labels, v1::Search* out) {
  out->set_search_id(s.search_id);
  out->set_state(StateOf(s.state));
  for (const std::string& n : s.object_names) out->add_object_names(n);
  for (navgraph::RoomId r : s.rooms) out->add_room_ids(static_cast<uint64_t>(r.value));
  out->set_stops_planned(static_cast<uint32_t>(s.stops_planned));
  out->set_stop(static_cast<uint32_t>(std::clamp(s.stop, 0, s.stops_planned)));
  out->set_views_planned(static_cast<uint32_t>(std::max(0, s.views_planned)));
  out->set_views_done(static_cast<uint32_t>(s.views_done));
  out->set_candidates_checked(static_cast<uint32_t>(s.candidates_checked));
  out->set_sightings(static_cast<uint32_t>(s.sightings.size()));
  out->set_message(s.message);
  for (const runtime::FoundObject& f : s.found) {
    v1::ObjectPlace* p = out->add_found();
    p->set_object_id(f.object_id);
    p->set_name(f.name);
    p->set_x_m(f.position.x_m);
    p->set_y_m(f.position.y_m);
    p->set_cov_xx(f.position.covariance(0, 0));
    p->set_cov_xy(f.position.covariance(0, 1));
    p->set_cov_yy(f.position.covariance(1, 1));
    const auto [fx, fy] = SeenFrom(s, f.object_id, f.position.x_m, f.position.y_m);
    const uint64_t room = RoomOf(products, f.position.x_m, f.position.y_m, fx, fy);
    p->set_room_id(room);
    p->set_room_label(LabelOf(labels, room));
    p->set_sighting_count(static_cast<uint32_t>(f.sightings));
  }
}

// The search's status as the API message (labels of the active map).
absl::Status Describe(ServiceContext* ctx, const SearchStatus& status, v1::Search* out) {
  SEEKMAP_ASSIGN_OR_RETURN(const auto active, ctx->store->ListActiveRoomLabels());
  ToProto(status, *ctx->mapper().products(), active.second, out);
  return absl::OkStatus();
}

std::string Ago(double seconds) {
  const auto n = [](double v) { return static_cast<long>(std::lround(std::max(v, 1.0))); };
  const auto unit = [](long v, const char* one) {
    return absl::StrCat(v, " ", one, v == 1 ? "" : "s", " ago");
  };
  if (seconds < 90) return seconds < 5 ? std::string("just now") : unit(n(seconds), "second");
  if (seconds < 90 * 60) return unit(n(seconds / 60), "minute");
  if (seconds < 36 * 3600) return unit(n(seconds / 3600), "hour");
  return unit(n(seconds / 86400), "day");
}

void PlaceToProto(const store::ObjectPlaceRecord& p, const std::string& room_label,
                  v1::ObjectPlace* out) {
  out->set_object_id(p.object_id);
  out->set_name(p.name);
  out->set_x_m(p.x_m);
  out->set_y_m(p.y_m);
  out->set_cov_xx(p.cov_xx);
  out->set_cov_xy(p.cov_xy);
  out->set_cov_yy(p.cov_yy);
  out->set_room_id(p.room_id);
  out->set_room_label(room_label);
  convert::ToProto(p.last_seen_us, out->mutable_last_seen());
  out->set_sighting_count(p.sightings);
  out->set_moved(p.moved);
}

// The named place of the graph nearest to (x, y) within 3 m.
std::pair<std::string, double> NearestPlace(const runtime::MapProducts& products, double x,
                                            double y) {
  std::pair<std::string, double> best{"", std::numeric_limits<double>::infinity()};
  for (const navgraph::Node& n : products.graph.nodes()) {
    if (n.kind != navgraph::NodeKind::kPlace || n.name.empty()) continue;
    const double d = std::hypot(n.x_m - x, n.y_m - y);
    if (d < best.second && d <= 3.0) best = {n.name, d};
  }
  return best;
}

}  // namespace

std::string WhereSentence(const std::string& object, const std::string& room, uint64_t room_id,
                          const std::string& place_name, double place_distance_m,
                          double seconds_ago, bool moved) {
  std::string where =
      room.empty() ? std::string("in no room I know") : absl::StrCat("in the ", room);
  if (room.empty() && room_id != 0) where = absl::StrCat("in room ", room_id);
  if (!place_name.empty()) {
    absl::StrAppend(&where, ", about ", absl::StrFormat("%.1f", place_distance_m), " m from the ",
                    place_name);
  }
  if (moved) {
    return absl::StrCat("I last saw the ", object, " ", where, " ", Ago(seconds_ago),
                        ", but it was not there when I looked again.");
  }
  return absl::StrCat("The ", object, " is ", where, "; I saw it ", Ago(seconds_ago), ".");
}

absl::Status SearchService::StartSearch(const v1::StartSearchRequest& req,
                                        v1::Search* resp) noexcept {
  return Guard("StartSearch", [&]() -> absl::Status {
    SEEKMAP_ASSIGN_OR_RETURN(runtime::SearchTask * task, TaskOf(ctx_));
    runtime::SearchRequest request;
    for (int i = 0; i < req.room_ids_size(); ++i) {
      const uint64_t id = req.room_ids(i);
      if (id == 0) return absl::InvalidArgumentError(absl::StrCat("room_ids[", i, "]: 0"));
      if (id > static_cast<uint64_t>(std::numeric_limits<int32_t>::max())) {
        return absl::NotFoundError(absl::StrCat("room ", id, " does not exist in the current map"));
      }
      request.rooms.push_back(navgraph::RoomId(static_cast<int32_t>(id)));
    }
    SEEKMAP_ASSIGN_OR_RETURN(request.objects,
                             LoadTaughtObjects(*ctx_->store, req.object_names(), "object_names"));
    auto ticket = task->commands().Post<uint64_t>(
        [request = std::move(request)](runtime::SearchTask& t) mutable {
          return t.Start(std::move(request), std::chrono::steady_clock::now());
        });
    SEEKMAP_ASSIGN_OR_RETURN(const uint64_t id, Await(ticket, ctx_->command_timeout, "search"));
    std::shared_ptr<const SearchStatus> status = task->status();
    if (status->search_id != id) return absl::InternalError("the search's status lags its start");
    return Describe(ctx_, *status, resp);
  });
}

absl::Status SearchService::GetSearch(const v1::GetSearchRequest& req, v1::Search* resp) noexcept {
  return Guard("GetSearch", [&]() -> absl::Status {
    SEEKMAP_ASSIGN_OR_RETURN(runtime::SearchTask * task, TaskOf(ctx_));
    std::shared_ptr<const SearchStatus> status = task->status();
    if (status->search_id == 0 || (req.search_id() != 0 && req.search_id() != status->search_id)) {
      return absl::NotFoundError(status->search_id == 0
                                     ? std::string("no search has run since the daemon started")
                                     : absl::StrCat("search ", req.search_id(),
                                                    " is not the current or last one (",
                                                    status->search_id, ")"));
    }
    return Describe(ctx_, *status, resp);
  });
}

absl::Status SearchService::WatchSearch(const v1::WatchSearchRequest& req,
                                        const std::function<bool(const v1::Search&)>& write,
                                        const std::function<bool()>& cancelled) noexcept {
  return Guard("WatchSearch", [&]() -> absl::Status {
    v1::GetSearchRequest get;
    get.set_search_id(req.search_id());
    v1::Search first;
    SEEKMAP_RETURN_IF_ERROR(GetSearch(get, &first));
    const uint64_t id = first.search_id();
    SEEKMAP_ASSIGN_OR_RETURN(runtime::SearchTask * task, TaskOf(ctx_));
    std::shared_ptr<const SearchStatus> last;
    auto last_sent = std::chrono::steady_clock::time_point{};
    constexpr auto kHeartbeat = std::chrono::seconds(1);
    while (!ctx_->shutting_down.load() && !cancelled()) {
      std::shared_ptr<const SearchStatus> status = task->status();
      if (status->search_id != id) {
        // A newer search replaced it before its final state was seen.
        return absl::AbortedError(absl::StrCat("search ", id, " was replaced by search ",
                                               status->search_id, " before its end was seen"));
      }
      const auto now = std::chrono::steady_clock::now();
      if (status != last || now - last_sent >= kHeartbeat) {
        v1::Search message;
        SEEKMAP_RETURN_IF_ERROR(Describe(ctx_, *status, &message));
        if (!write(message)) break;
        last = status;
        last_sent = now;
        if (status->state != SearchState::kRunning) break;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    return absl::OkStatus();
  });
}

absl::Status SearchService::CancelSearch(const v1::CancelSearchRequest&,
                                         v1::Search* resp) noexcept {
  return Guard("CancelSearch", [&]() -> absl::Status {
    SEEKMAP_ASSIGN_OR_RETURN(runtime::SearchTask * task, TaskOf(ctx_));
    auto ticket = task->commands().Post<bool>([](runtime::SearchTask& t) -> absl::StatusOr<bool> {
      SEEKMAP_RETURN_IF_ERROR(t.Cancel());
      return true;
    });
    SEEKMAP_RETURN_IF_ERROR(Await(ticket, ctx_->command_timeout, "search").status());
    return Describe(ctx_, *task->status(), resp);
  });
}

absl::Status SearchService::WhereIs(const v1::WhereIsRequest& req, v1::ObjectPlace* resp) noexcept {
  return Guard("WhereIs", [&]() -> absl::Status {
    if (req.name().find_first_not_of(' ') == std::string::npos) {
      return absl::InvalidArgumentError("name: empty");
    }
    absl::StatusOr<store::ObjectRecord> object = ctx_->store->GetObjectByName(req.name(), false);
    if (absl::IsNotFound(object.status())) {
      return absl::NotFoundError(
          absl::StrCat("unknown object: no object is named '", req.name(), "' (ListObjects)"));
    }
    if (!object.ok()) return object.status();
    SEEKMAP_ASSIGN_OR_RETURN(const auto active, ctx_->store->ListActiveRoomLabels());
    SEEKMAP_ASSIGN_OR_RETURN(const auto places, ctx_->store->ListObjectPlaces(active.first.id));
    const auto it = std::find_if(places.begin(), places.end(),
                                 [&](const auto& p) { return p.object_id == object->object_id; });
    if (it == places.end()) {
      return absl::NotFoundError(absl::StrCat("never seen: '", object->name,
                                              "' has no place in map '", active.first.name,
                                              "' (StartSearch looks for it)"));
    }
    const std::string label = LabelOf(active.second, it->room_id);
    PlaceToProto(*it, label, resp);
    if (req.include_sightings()) {
      SEEKMAP_ASSIGN_OR_RETURN(
          const auto sightings,
          ctx_->store->ListSightings(active.first.id, it->object_id, req.include_crops(), 50));
      for (const store::SightingRecord& s : sightings) {
        v1::Sighting* out = resp->add_sightings();
        convert::ToProto(s.seen_at_us, out->mutable_seen_at());
        out->mutable_robot_pose()->set_x_m(s.robot_x);
        out->mutable_robot_pose()->set_y_m(s.robot_y);
        out->mutable_robot_pose()->set_theta_rad(s.robot_theta);
        out->set_pan_rad(s.pan_rad);
        out->set_tilt_rad(s.tilt_rad);
        out->set_zoom(s.zoom);
        out->set_image_x(s.image_x);
        out->set_image_y(s.image_y);
        out->set_bearing_rad(s.bearing_rad);
        out->set_range_m(s.range_m.value_or(0.0));
        out->set_score(s.score);
        out->set_sift_matches(static_cast<uint32_t>(s.sift_matches));
        out->set_crop_jpeg(s.crop_jpeg);
      }
    }
    const auto [place, distance] = NearestPlace(*ctx_->mapper().products(), it->x_m, it->y_m);
    const int64_t now = std::chrono::duration_cast<std::chrono::microseconds>(
                            std::chrono::system_clock::now().time_since_epoch())
                            .count();
    resp->set_sentence(WhereSentence(it->name, label, it->room_id, place, distance,
                                     static_cast<double>(now - it->last_seen_us) / 1e6, it->moved));
    return absl::OkStatus();
  });
}

absl::Status SearchService::ListRoomObjects(const v1::ListRoomObjectsRequest& req,
                                            v1::ListRoomObjectsResponse* resp) noexcept {
  return Guard("ListRoomObjects", [&]() -> absl::Status {
    if (req.room_id() == 0) return absl::InvalidArgumentError("room_id: 0");
    const auto products = ctx_->mapper().products();
    const bool exists =
        req.room_id() <= static_cast<uint64_t>(std::numeric_limits<int32_t>::max()) &&
        products->HasRoom(navgraph::RoomId(static_cast<int32_t>(req.room_id())));
    SEEKMAP_ASSIGN_OR_RETURN(const auto active, ctx_->store->ListActiveRoomLabels());
    const std::string label = LabelOf(active.second, req.room_id());
    if (!exists && label.empty()) {
      return absl::NotFoundError(
          absl::StrCat("room_id: map '", active.first.name, "' has no room ", req.room_id()));
    }
    SEEKMAP_ASSIGN_OR_RETURN(const auto places, ctx_->store->ListObjectPlaces(active.first.id));
    resp->set_room_id(req.room_id());
    resp->set_room_label(label);
    for (const store::ObjectPlaceRecord& p : places) {
      if (p.room_id == req.room_id()) PlaceToProto(p, label, resp->add_objects());
    }
    return absl::OkStatus();
  });
}

absl::Status SearchService::FetchGoal(const v1::FetchGoalRequest& req,
                                      v1::FetchGoalResponse* resp) noexcept {
  return Guard("FetchGoal", [&]() -> absl::Status {
    if (req.name().find_first_not_of(' ') == std::string::npos) {
      return absl::InvalidArgumentError("name: empty");
    }
    const double standoff = req.standoff_m() == 0.0 ? 0.6 : req.standoff_m();
    if (!(standoff >= 0.2 && standoff <= 2.0)) {
      return absl::InvalidArgumentError(
          absl::StrCat("standoff_m: must be in 0.2..2, got ", req.standoff_m()));
    }
    absl::StatusOr<store::ObjectRecord> object = ctx_->store->GetObjectByName(req.name(), false);
    if (absl::IsNotFound(object.status())) {
      return absl::NotFoundError(
          absl::StrCat("unknown object: no object is named '", req.name(), "' (ListObjects)"));
    }
    if (!object.ok()) return object.status();
    const auto products = ctx_->mapper().products();
    if (products->graph.nodes().empty() || products->clearance == nullptr) {
      return absl::FailedPreconditionError("no map yet: a fetch goal needs the navigation graph");
    }
    const bool room_asked = req.room_id() != 0;
    if (room_asked && (req.room_id() > static_cast<uint64_t>(std::numeric_limits<int32_t>::max()) ||
                       products->rooms.FindRoom(
                           navgraph::RoomId(static_cast<int32_t>(req.room_id()))) == nullptr)) {
      return absl::NotFoundError(
          absl::StrCat("room_id: room ", req.room_id(), " does not exist in the current map"));
    }
    SEEKMAP_ASSIGN_OR_RETURN(const auto active, ctx_->store->ListActiveRoomLabels());
    SEEKMAP_ASSIGN_OR_RETURN(const auto places, ctx_->store->ListObjectPlaces(active.first.id));
    const auto it = std::find_if(places.begin(), places.end(), [&](const auto& p) {
      return p.object_id == object->object_id && (!room_asked || p.room_id == req.room_id());
    });
    const sensors::Pose2 pose = ctx_->mapper().status()->pose;
    convert::ToProto(pose, resp->mutable_start());
    const std::string room_label = LabelOf(active.second, req.room_id());
    const std::string room_name = room_label.empty() ? absl::StrCat("room ", req.room_id())
                                                     : absl::StrCat("the ", room_label);
    if (it == places.end()) {
      // Not known there: how a search of that room would go.
      resp->set_known(false);
      std::vector<navgraph::RoomId> rooms;
      if (room_asked) rooms.push_back(navgraph::RoomId(static_cast<int32_t>(req.room_id())));
      for (const search::SearchStop& stop :
           search::PlanStops(products->graph, products->rooms, rooms, pose.x, pose.y)) {
        v1::Point2D* p = resp->add_search_stops();
        p->set_x_m(stop.x_m);
        p->set_y_m(stop.y_m);
      }
      resp->set_search_room_id(req.room_id());
      resp->set_sentence(absl::StrCat(
          "I have not seen the ", object->name, room_asked ? absl::StrCat(" in ", room_name) : "",
          "; I will look at ", resp->search_stops_size(), " places", room_asked ? " there." : "."));
      return absl::OkStatus();
    }
    resp->set_known(true);
    PlaceToProto(*it, LabelOf(active.second, it->room_id), resp->mutable_object());
    // The approach pose: on free space standoff_m from the object (up to
    // 0.45 m farther when nothing that close is free and reachable), facing
    // it, the one with the shortest path from the robot (24 around it).
    const navigation::GridClearance& clearance = *products->clearance;
    const auto free_segment = [&](double x0, double y0, double x1, double y1) {
      return clearance.SegmentFree(x0, y0, x1, y1);
    };
    std::optional<navigation::Path> best;
    double best_x = 0, best_y = 0, used = standoff;
    std::string why = "no free space around it";
    for (int ring = 0; ring < 4 && !best; ++ring) {
      used = standoff + 0.15 * ring;
      for (int k = 0; k < 24; ++k) {
        const double a = 2.0 * M_PI * k / 24.0;
        const double x = it->x_m + used * std::cos(a), y = it->y_m + used * std::sin(a);
        if (!clearance.Free(x, y)) continue;
        absl::StatusOr<navigation::Path> path =
            navigation::PlanPath(products->graph, pose.x, pose.y, x, y, free_segment);
        if (!path.ok()) {
          why = std::string(path.status().message());
          continue;
        }
        if (!best || path->length_m < best->length_m) {
          best = *std::move(path);
          best_x = x;
          best_y = y;
        }
      }
    }
    if (!best) {
      return absl::NotFoundError(absl::StrCat("no approach pose ", standoff, "-", standoff + 0.45,
                                              " m from the ", object->name,
                                              " that the robot can reach: ", why));
    }
    sensors::Pose2 approach;
    approach.x = best_x;
    approach.y = best_y;
    approach.theta = std::atan2(it->y_m - best_y, it->x_m - best_x);
    convert::ToProto(approach, resp->mutable_approach());
    resp->set_standoff_m(used);
    for (const navigation::Waypoint& w : best->waypoints) {
      v1::Point2D* p = resp->add_path();
      p->set_x_m(w.x_m);
      p->set_y_m(w.y_m);
    }
    resp->set_path_length_m(best->length_m);
    const int64_t now = std::chrono::duration_cast<std::chrono::microseconds>(
                            std::chrono::system_clock::now().time_since_epoch())
                            .count();
    const bool stale = now - it->last_seen_us > int64_t{600} * 1000000;
    const bool uncertain = std::sqrt(std::max(0.0, it->cov_xx + it->cov_yy)) > 0.15;
    resp->set_redetect(stale || it->moved || uncertain);
    const std::string label = LabelOf(active.second, it->room_id);
    resp->set_sentence(
        absl::StrCat("I will drive ", absl::StrFormat("%.1f", best->length_m), " m to the ",
                     object->name, label.empty() ? std::string() : absl::StrCat(" in the ", label),
                     resp->redetect() ? " and look for it again there." : " and pick it up."));
    return absl::OkStatus();
  });
}

void SearchRecorder::Start() {
  stop_.store(false);
  thread_ = std::thread([this] {
    while (!stop_.load()) {
      if (absl::Status s = Poll(); !s.ok()) {
        runtime::LogWarning(absl::StrCat("search recorder: ", s.message(), " (retrying)"));
      }
      for (int i = 0; i < 4 && !stop_.load(); ++i) {
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
      }
    }
  });
}

void SearchRecorder::Stop() {
  stop_.store(true);
  if (!thread_.joinable()) return;  // never started, or stopped already
  thread_.join();
  (void)Poll();  // the last sightings
}

absl::Status SearchRecorder::Poll() {
  runtime::SearchTask* task = ctx_->runtime->search();
  if (task == nullptr) return absl::OkStatus();
  const std::shared_ptr<const SearchStatus> status = task->status();
  if (status->search_id == 0) return absl::OkStatus();
  if (status->search_id != search_id_) {
    // A search's sightings go to the map active when it is first seen
    // (within a poll of its start), whatever is loaded later.
    SEEKMAP_ASSIGN_OR_RETURN(const store::MapRecord active, ctx_->store->ActiveMap());
    map_ = active.id;
    search_id_ = status->search_id;
    recorded_ = 0;
    finished_ = false;
  }
  if (finished_) return absl::OkStatus();
  const store::MapId map_id = map_;
  if (status->sightings.size() > recorded_) {
    const auto products = ctx_->mapper().products();
    std::vector<store::SightingRecord> sightings;
    std::map<uint64_t, int64_t> last_seen;
    for (size_t i = 0; i < status->sightings.size(); ++i) {
      const runtime::Sighting& s = status->sightings[i];
      const int64_t seen = WallUs(ctx_, s.time_s);
      last_seen[s.object_id] = std::max(last_seen[s.object_id], seen);
      if (i < recorded_) continue;
      store::SightingRecord r;
      r.object_id = s.object_id;
      r.seen_at_us = seen;
      r.robot_x = s.robot_pose.x;
      r.robot_y = s.robot_pose.y;
      r.robot_theta = s.robot_pose.theta;
      r.pan_rad = s.ptz.pan_rad;
      r.tilt_rad = s.ptz.tilt_rad;
      r.zoom = s.ptz.zoom;
      r.image_x = s.image_x;
      r.image_y = s.image_y;
      r.bearing_rad = s.bearing_rad;
      r.range_m = s.range_m;
      r.score = s.check_score;
      r.sift_matches = s.sift_matches;
      if (!s.crop.empty()) {
        std::vector<uint8_t> jpeg;
        cv::imencode(".jpg", s.crop, jpeg, {cv::IMWRITE_JPEG_QUALITY, 85});
        r.crop_jpeg.assign(jpeg.begin(), jpeg.end());
      }
      sightings.push_back(std::move(r));
    }
    std::vector<store::ObjectPlaceRecord> places;
    for (const runtime::FoundObject& f : status->found) {
      store::ObjectPlaceRecord p;
      p.object_id = f.object_id;
      p.x_m = f.position.x_m;
      p.y_m = f.position.y_m;
      p.cov_xx = f.position.covariance(0, 0);
      p.cov_xy = f.position.covariance(0, 1);
      p.cov_yy = f.position.covariance(1, 1);
      const auto [fx, fy] = SeenFrom(*status, f.object_id, p.x_m, p.y_m);
      p.room_id = RoomOf(*products, p.x_m, p.y_m, fx, fy);
      p.last_seen_us = last_seen[f.object_id];
      places.push_back(p);
    }
    // Objects deleted meanwhile have no rows to refer to: their sightings
    // are dropped, the others written.
    SEEKMAP_ASSIGN_OR_RETURN(const auto objects, ctx_->store->ListObjects());
    const auto gone = [&](uint64_t id) {
      return std::none_of(objects.begin(), objects.end(),
                          [&](const store::ObjectRecord& o) { return o.object_id == id; });
    };
    sightings.erase(std::remove_if(sightings.begin(), sightings.end(),
                                   [&](const auto& r) { return gone(r.object_id); }),
                    sightings.end());
    places.erase(std::remove_if(places.begin(), places.end(),
                                [&](const auto& p) { return gone(p.object_id); }),
                 places.end());
    SEEKMAP_RETURN_IF_ERROR(ctx_->store->RecordSightings(map_id, sightings, places));
    recorded_ = status->sightings.size();
  }
  if (!finished_ && status->state != SearchState::kRunning) {
    if (status->state == SearchState::kSucceeded) {
      // Looked for in a room it was placed in, and not seen: moved.
      SEEKMAP_ASSIGN_OR_RETURN(const auto places, ctx_->store->ListObjectPlaces(map_id));
      std::vector<uint64_t> moved;
      for (const store::ObjectPlaceRecord& p : places) {
        const bool sought =
            std::count(status->object_ids.begin(), status->object_ids.end(), p.object_id) > 0;
        // Seen at all (a sighting whose rays did not triangulate counts).
        const bool found =
            std::any_of(status->sightings.begin(), status->sightings.end(),
                        [&](const runtime::Sighting& s) { return s.object_id == p.object_id; });
        const bool searched = std::any_of(
            status->rooms_searched.begin(), status->rooms_searched.end(), [&](navgraph::RoomId r) {
              return r.valid() && static_cast<uint64_t>(r.value) == p.room_id;
            });
        if (sought && !found && searched && !p.moved) moved.push_back(p.object_id);
      }
      if (!moved.empty()) SEEKMAP_RETURN_IF_ERROR(ctx_->store->MarkObjectsMoved(map_id, moved));
    }
    finished_ = true;
  }
  return absl::OkStatus();
}

}  // namespace seekmap::service
