#include "daemon/runtime/tasks/search_task.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <utility>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "core/common/rigid2.h"
#include "daemon/runtime/mapper.h"

namespace seekmap::runtime {
namespace {}  // namespace

std::string_view SearchStateName(SearchState state) {
  switch (state) {
    case SearchState::kIdle:
      return "idle";
    case SearchState::kRunning:
      return "running";
    case SearchState::kSucceeded:
      return "succeeded";
    case SearchState::kFailed:
      return "failed";
    case SearchState::kCancelled:
      return "cancelled";
  }
  return "unknown";
}

SearchTaskOptions SearchTaskOptions::Seed() {
  SearchTaskOptions o;
  o.schedule = search::ScheduleOptions();
  o.detection_zoom = 1.0;
  return o;
}

absl::Status SearchTaskOptions::Validate() const {
  if (absl::Status s = schedule.Validate(); !s.ok()) {
    return absl::InvalidArgumentError(absl::StrCat("schedule.", s.message()));
  }
  if (!(detection_zoom >= 1.0 && detection_zoom <= 100.0)) {
    return absl::InvalidArgumentError(
        absl::StrCat("detection_zoom: must be in [1, 100], got ", detection_zoom));
  }
  if (candidates_per_object < 1 || candidates_per_object > 20) {
    return absl::InvalidArgumentError(
        absl::StrCat("candidates_per_object: must be in [1, 20], got ", candidates_per_object));
  }
  for (const auto& [value, field] : {std::pair{verify_range_per_zoom_m, "verify_range_per_zoom_m"},
                                     {verify_default_zoom, "verify_default_zoom"},
                                     {bearing_sigma_rad, "bearing_sigma_rad"},
                                     {range_sigma_m, "range_sigma_m"}}) {
    if (!(value > 0.0) || !std::isfinite(value)) {
      return absl::InvalidArgumentError(absl::StrCat(field, ": must be > 0, got ", value));
    }
  }
  if (!(second_look_m >= 0.0 && second_look_m <= 5.0)) {
    return absl::InvalidArgumentError(
        absl::StrCat("second_look_m: must be in [0, 5], got ", second_look_m));
  }
  if (!(settle_s >= 0.0 && settle_s <= 60.0)) {
    return absl::InvalidArgumentError(absl::StrCat("settle_s: must be in [0, 60], got ", settle_s));
  }
  if (step_timeout.count() <= 0)
    return absl::InvalidArgumentError("step_timeout_ms: must be positive");
  if (absl::Status s = check.Validate(); !s.ok()) {
    return absl::InvalidArgumentError(absl::StrCat("check.", s.message()));
  }
  return pipeline.Validate();
}

SearchTask::SearchTask(const Mapper* mapper, Navigator* navigator,
                       drivers::PanTiltZoomInterface* ptz, drivers::CameraInterface* camera,
                       const SearchTaskOptions& options, Schedule vision)
    : mapper_(mapper),
      navigator_(navigator),
      ptz_(ptz),
      camera_(camera),
      options_(options),
      vision_(std::move(vision)) {}

absl::StatusOr<uint64_t> SearchTask::Start(SearchRequest request, drivers::SteadyTime now) {
  if (current_.state == SearchState::kRunning) {
    return absl::FailedPreconditionError(
        absl::StrCat("search ", current_.search_id, " is running: cancel it or wait for its end"));
  }
  if (camera_ == nullptr || ptz_ == nullptr || navigator_ == nullptr) {
    return absl::FailedPreconditionError(
        "searching needs a camera, a pan-tilt-zoom unit and a drivable base");
  }
  if (absl::Status s = navigator_->CanDrive(); !s.ok()) return s;
  if (request.objects.empty()) return absl::InvalidArgumentError("objects: none to look for");
  for (size_t i = 0; i < request.objects.size(); ++i) {
    if (request.objects[i].rfch.empty()) {
      return absl::InvalidArgumentError(absl::StrCat("objects[", i, "] (", request.objects[i].name,
                                                     "): no RFCH model to detect it with"));
    }
  }
  const std::shared_ptr<const MapProducts> products = mapper_->products();
  if (products->graph.nodes().empty() || products->grid.width == 0) {
    return absl::FailedPreconditionError("no map yet: a search needs the navigation graph");
  }
  for (navgraph::RoomId room : request.rooms) {
    if (products->rooms.FindRoom(room) == nullptr) {
      return absl::NotFoundError(
          absl::StrCat("room ", room.value, " does not exist in the current map"));
    }
  }
  const sensors::Pose2 pose = mapper_->status()->pose;
  std::vector<search::SearchStop> stops =
      search::PlanStops(products->graph, products->rooms, request.rooms, pose.x, pose.y);
  if (stops.empty()) return absl::NotFoundError("the rooms asked have no place to stop at");
  const uint64_t id = current_.search_id + 1;
  current_ = SearchStatus();
  current_.search_id = id;
  current_.state = SearchState::kRunning;
  current_.stops_planned = static_cast<int>(stops.size());
  current_.stop = -1;
  current_.views_planned =
      static_cast<int>(stops.size() * options_.schedule.headings * options_.schedule.pans);
  for (const LoadedObject& o : request.objects) {
    current_.object_ids.push_back(o.object_id);
    current_.object_names.push_back(o.name);
  }
  current_.rooms = request.rooms;
  objects_ = std::make_shared<const std::vector<LoadedObject>>(std::move(request.objects));
  stops_ = std::move(stops);
  stops_left_.clear();
  for (const search::SearchStop& stop : stops_) ++stops_left_[stop.room];
  looked_.clear();
  in_look_ = false;
  step_ = Step::kNextStop;
  step_started_ = now;
  Publish();
  return id;
}

absl::Status SearchTask::Cancel() {
  if (current_.state != SearchState::kRunning) {
    return absl::FailedPreconditionError(
        absl::StrCat("no search is running (the last, ", current_.search_id, ", is ",
                     std::string(SearchStateName(current_.state)), ")"));
  }
  (void)navigator_->Cancel();
  current_.state = SearchState::kCancelled;
  current_.message = "cancelled";
  Publish();
  return absl::OkStatus();
}

void SearchTask::Fail(std::string message) {
  (void)navigator_->Cancel();
  current_.state = SearchState::kFailed;
  current_.message = std::move(message);
  Publish();
}

void SearchTask::Finish() {
  current_.state = SearchState::kSucceeded;
  current_.message = current_.skipped.empty()
                         ? std::string()
                         : absl::StrCat(current_.skipped.size(), " of ", current_.stops_planned,
                                        " stops skipped; the first: ", current_.skipped.front());
  Publish();
}

void SearchTask::Publish() { status_.Publish(std::make_shared<const SearchStatus>(current_)); }

double SearchTask::FocalPx(double zoom) const {
  const drivers::CameraSpec spec = camera_->spec();
  return (spec.width_px / 2.0) * zoom / std::tan(spec.horizontal_fov_rad / 2.0);
}

std::optional<double> SearchTask::LaserRange(double bearing_rad) const {
  const std::shared_ptr<const MapperStatus> status = mapper_->status();
  const sensors::LaserScan* scan = status->last_scan.get();
  if (scan == nullptr || scan->ranges_m.empty() || scan->angle_increment_rad == 0.0) {
    return std::nullopt;
  }
  const double mount = scan->has_poses ? scan->laser_pose.theta - scan->robot_pose.theta : 0.0;
  const double a = NormalizeAngle(bearing_rad - status->pose.theta - mount);
  const long i = std::lround((a - scan->angle_min_rad) / scan->angle_increment_rad);
  if (i < 0 || i >= static_cast<long>(scan->ranges_m.size())) return std::nullopt;
  const double r = scan->ranges_m[static_cast<size_t>(i)];
  if (!(r > 0.0) || r >= scan->max_range_m) return std::nullopt;
  return r;
}

void SearchTask::Point(const drivers::PtzPose& target, Step next, drivers::SteadyTime now) {
  const drivers::PtzLimits limits = ptz_->limits();
  target_.pan_rad = std::clamp(target.pan_rad, limits.min_pan_rad, limits.max_pan_rad);
  target_.tilt_rad = std::clamp(target.tilt_rad, limits.min_tilt_rad, limits.max_tilt_rad);
  target_.zoom = std::clamp(target.zoom, limits.min_zoom, limits.max_zoom);
  if (absl::Status s = ptz_->MoveTo(target_); !s.ok()) {
    Fail(absl::StrCat("the pan-tilt-zoom unit refused a move: ", s.message()));
    return;
  }
  settled_at_s_.reset();
  after_point_ = next;
  step_ = Step::kPointing;
  step_started_ = now;
}

bool SearchTask::Settled() {
  const drivers::PtzState state = ptz_->Current();
  const double now_s = mapper_->status()->last_scan_time_s;
  if (state.moving) {
    settled_at_s_.reset();
    return false;
  }
  if (!settled_at_s_.has_value()) settled_at_s_ = now_s;
  return now_s >= *settled_at_s_ + options_.settle_s;
}

void SearchTask::Triangulated() {
  std::map<uint64_t, std::vector<const Sighting*>> by_object;
  for (const Sighting& s : current_.sightings) by_object[s.object_id].push_back(&s);
  current_.found.clear();
  for (const auto& [id, sightings] : by_object) {
    std::vector<search::BearingRay> rays;
    for (const Sighting* s : sightings) {
      search::BearingRay ray;
      ray.x_m = s->robot_pose.x;
      ray.y_m = s->robot_pose.y;
      ray.bearing_rad = s->bearing_rad;
      ray.bearing_sigma_rad = options_.bearing_sigma_rad;
      ray.range_m = s->range_m;
      ray.range_sigma_m = options_.range_sigma_m;
      rays.push_back(ray);
    }
    absl::StatusOr<search::PositionEstimate> p = search::Triangulate(rays);
    if (!p.ok()) {
      // Inconsistent rays: the newest ranged sighting alone.
      for (auto it = rays.rbegin(); it != rays.rend() && !p.ok(); ++it) {
        if (it->range_m) p = search::Triangulate({*it});
      }
    }
    if (!p.ok()) continue;
    current_.found.push_back({id, sightings.front()->name, *p, static_cast<int>(sightings.size())});
  }
}

bool SearchTask::PlanLooks() {
  looks_.clear();
  look_ = 0;
  if (options_.second_look_m <= 0.0) return false;
  for (const FoundObject& f : current_.found) {
    if (std::count(looked_.begin(), looked_.end(), f.object_id) > 0) continue;
    // Seen from one position only (within 0.3 m)?
    const Sighting* first = nullptr;
    bool one_place = true;
    for (const Sighting& s : current_.sightings) {
      if (s.object_id != f.object_id) continue;
      if (first == nullptr) first = &s;
      one_place = one_place && std::hypot(s.robot_pose.x - first->robot_pose.x,
                                          s.robot_pose.y - first->robot_pose.y) < 0.3;
    }
    if (first == nullptr || !one_place) continue;
    size_t object = 0;
    while (object < objects_->size() && (*objects_)[object].object_id != f.object_id) ++object;
    if (object == objects_->size()) continue;
    // The object's height from the first sighting's tilt and distance.
    const double distance =
        std::hypot(f.position.x_m - first->robot_pose.x, f.position.y_m - first->robot_pose.y);
    looks_.push_back({object, first->robot_pose.x, first->robot_pose.y, first->bearing_rad,
                      first->range_m.value_or(distance), std::tan(first->ptz.tilt_rad) * distance});
    looked_.push_back(f.object_id);
  }
  current_.views_planned += static_cast<int>(looks_.size());
  return !looks_.empty();
}

void SearchTask::Cycle(drivers::SteadyTime now) {
  commands_.Drain(*this, 2);
  if (current_.state != SearchState::kRunning) return;
  if (now - step_started_ > options_.step_timeout) {
    Fail(absl::StrFormat("a step of the search took longer than %d s (stop %d, view %d)",
                         static_cast<int>(options_.step_timeout.count() / 1000), current_.stop,
                         static_cast<int>(view_)));
    return;
  }
  for (const drivers::DeviceInterface* device :
       {static_cast<const drivers::DeviceInterface*>(camera_),
        static_cast<const drivers::DeviceInterface*>(ptz_)}) {
    if (device->state() != drivers::LifecycleState::kActive) {
      const drivers::DeviceHealth health = device->Health();
      Fail(absl::StrCat("the ", health.name, " is ", drivers::LifecycleStateName(device->state()),
                        health.message.empty() ? "" : ": ", health.message));
      return;
    }
  }
  const std::shared_ptr<const NavigatorStatus> nav = navigator_->status();
  switch (step_) {
    case Step::kNextStop: {
      ++current_.stop;
      if (current_.stop >= static_cast<int>(stops_.size())) {
        Finish();
        return;
      }
      const search::SearchStop& stop = stops_[current_.stop];
      absl::StatusOr<uint64_t> goal =
          navigator_->StartGoal({stop.x_m, stop.y_m, std::nullopt}, now);
      step_started_ = now;
      if (!goal.ok() && goal.status().code() == absl::StatusCode::kFailedPrecondition) {
        Fail(absl::StrCat("cannot drive to stop ", current_.stop, ": ", goal.status().message()));
        return;
      }
      if (!goal.ok()) {
        current_.message =
            absl::StrCat("stop ", current_.stop, " skipped: ", goal.status().message());
        current_.skipped.push_back(current_.message);
        current_.views_planned -= options_.schedule.headings * options_.schedule.pans;
        Publish();
        return;  // the next stop next cycle
      }
      goal_id_ = *goal;
      step_ = Step::kDriving;
      current_.message = absl::StrCat("driving to stop ", current_.stop);
      Publish();
      return;
    }
    case Step::kDriving:
    case Step::kTurning: {
      if (nav->goal_id != goal_id_ || nav->state == NavigationState::kDriving) return;
      if (nav->state != NavigationState::kArrived) {
        if (step_ == Step::kDriving) {
          current_.message = absl::StrCat("stop ", current_.stop, " skipped: ", nav->message);
          current_.skipped.push_back(current_.message);
          current_.views_planned -= options_.schedule.headings * options_.schedule.pans;
          step_ = Step::kNextStop;
          Publish();
        } else {
          Fail(absl::StrCat("turning at stop ", current_.stop, " failed: ", nav->message));
        }
        return;
      }
      if (step_ == Step::kDriving) {
        views_ = search::SeedSchedule(mapper_->status()->pose.theta, options_.schedule);
        view_ = 0;
        step_ = Step::kNextView;
      } else {
        const search::ViewDirection& v = views_[view_];
        Point({v.pan_rad, v.tilt_rad, options_.detection_zoom}, Step::kDetecting, now);
      }
      return;
    }
    case Step::kNextLook: {
      if (look_ >= looks_.size()) {
        step_ = Step::kNextStop;
        return;
      }
      // To the side of the first sighting's position, across its ray, facing
      // the ray's likely part.
      const Look& look = looks_[look_];
      const double mid = look.near_m + 0.5;
      const double tx = look.x_m + mid * std::cos(look.bearing_rad);
      const double ty = look.y_m + mid * std::sin(look.bearing_rad);
      absl::StatusOr<uint64_t> goal = absl::NotFoundError("no side to look from");
      for (const double side : {1.0, -1.0}) {
        const double x = look.x_m - side * options_.second_look_m * std::sin(look.bearing_rad);
        const double y = look.y_m + side * options_.second_look_m * std::cos(look.bearing_rad);
        goal = navigator_->StartGoal({x, y, std::atan2(ty - y, tx - x)}, now);
        if (goal.ok()) break;
      }
      if (!goal.ok()) {
        current_.message = absl::StrCat("no second look at ", (*objects_)[look.object].name, ": ",
                                        goal.status().message());
        --current_.views_planned;
        ++look_;
        Publish();
        return;
      }
      goal_id_ = *goal;
      step_ = Step::kLookDriving;
      step_started_ = now;
      current_.message =
          absl::StrCat("looking at ", (*objects_)[look.object].name, " from another side");
      Publish();
      return;
    }
    case Step::kLookDriving: {
      if (nav->goal_id != goal_id_ || nav->state == NavigationState::kDriving) return;
      const Look& look = looks_[look_];
      if (nav->state != NavigationState::kArrived) {
        current_.message =
            absl::StrCat("no second look at ", (*objects_)[look.object].name, ": ", nav->message);
        --current_.views_planned;
        ++look_;
        step_ = Step::kNextLook;
        Publish();
        return;
      }
      const sensors::Pose2 pose = mapper_->status()->pose;
      const double mid = look.near_m + 0.5;
      const double tx = look.x_m + mid * std::cos(look.bearing_rad);
      const double ty = look.y_m + mid * std::sin(look.bearing_rad);
      const double pan = NormalizeAngle(std::atan2(ty - pose.y, tx - pose.x) - pose.theta);
      const double tilt = std::atan2(look.rise_m, std::hypot(tx - pose.x, ty - pose.y));
      in_look_ = true;
      Point({pan, tilt, options_.detection_zoom}, Step::kDetecting, now);
      return;
    }
    case Step::kNextView: {
      if (view_ >= views_.size()) {
        const navgraph::RoomId room = stops_[current_.stop].room;
        if (--stops_left_[room] == 0) current_.rooms_searched.push_back(room);
        step_ = PlanLooks() ? Step::kNextLook : Step::kNextStop;
        Publish();
        return;
      }
      const search::ViewDirection& v = views_[view_];
      const sensors::Pose2 pose = mapper_->status()->pose;
      if (std::abs(NormalizeAngle(v.heading_rad - pose.theta)) > 0.05) {
        absl::StatusOr<uint64_t> goal = navigator_->StartGoal({pose.x, pose.y, v.heading_rad}, now);
        if (!goal.ok()) {
          Fail(absl::StrCat("cannot turn at stop ", current_.stop, ": ", goal.status().message()));
          return;
        }
        goal_id_ = *goal;
        step_ = Step::kTurning;
        step_started_ = now;
        return;
      }
      Point({v.pan_rad, v.tilt_rad, options_.detection_zoom}, Step::kDetecting, now);
      return;
    }
    case Step::kPointing: {
      if (!Settled()) return;
      frame_pose_ = mapper_->status()->pose;
      const double ready_s = *settled_at_s_ + options_.settle_s;
      drivers::CameraInterface* camera = camera_;
      auto promise = std::make_shared<std::promise<VisionResult>>();
      vision_result_ = promise->get_future();
      const Step kind = after_point_;
      const ObjectPipelineOptions pipeline = options_.pipeline;
      const CandidateCheckOptions check = options_.check;
      const size_t count = static_cast<size_t>(options_.candidates_per_object);
      const std::shared_ptr<const std::vector<LoadedObject>> objects = objects_;
      const size_t verified = kind == Step::kVerifying ? candidates_[candidate_].object : 0;
      vision_([promise, camera, ready_s, kind, pipeline, check, count, objects, verified] {
        VisionResult out;
        std::shared_ptr<const drivers::CameraFrame> frame = camera->LatestFrame();
        if (frame == nullptr || frame->timestamp_s < ready_s ||
            (frame->has_ptz && frame->ptz.moving)) {
          promise->set_value(std::move(out));  // not ready: asked again
          return;
        }
        out.frame = frame;
        if (kind == Step::kDetecting) {
          absl::StatusOr<std::vector<ObjectDetectionResult>> d =
              DetectCandidates(frame->bgr, *objects, count, pipeline);
          if (d.ok()) {
            out.detections = *std::move(d);
          } else {
            out.status = d.status();
          }
        } else {
          absl::StatusOr<CandidateCheck> v =
              CheckCandidate(frame->bgr, (*objects)[verified], check, pipeline);
          if (v.ok()) {
            out.verification = *v;
          } else {
            out.status = v.status();
          }
        }
        promise->set_value(std::move(out));
      });
      step_ = kind;
      return;
    }
    case Step::kDetecting:
    case Step::kVerifying: {
      if (vision_result_.wait_for(std::chrono::seconds(0)) != std::future_status::ready) return;
      VisionResult result = vision_result_.get();
      if (result.frame == nullptr) {  // the frame was not ready yet
        step_ = Step::kPointing;
        return;
      }
      if (!result.status.ok()) {
        Fail(absl::StrCat("image processing failed: ", result.status.message()));
        return;
      }
      const drivers::CameraFrame& frame = *result.frame;
      const double cx = frame.bgr.cols / 2.0, cy = frame.bgr.rows / 2.0;
      const double f = FocalPx(frame.ptz.pose.zoom);
      if (step_ == Step::kDetecting) {
        candidates_.clear();
        for (const ObjectDetectionResult& r : result.detections) {
          size_t object = 0;
          while (object < objects_->size() && (*objects_)[object].object_id != r.object_id) {
            ++object;
          }
          if (object == objects_->size()) continue;
          if (in_look_ && object != looks_[look_].object) continue;  // a look is for one
          for (const vision::Hypothesis& h : r.hypotheses) {
            Candidate c;
            c.object = object;
            c.pan_rad = frame.ptz.pose.pan_rad + std::atan((cx - h.x) / f);
            c.tilt_rad = frame.ptz.pose.tilt_rad + std::atan((cy - h.y) / f);
            c.range_m = LaserRange(frame_pose_.theta + c.pan_rad);
            c.zoom = c.range_m ? *c.range_m / options_.verify_range_per_zoom_m
                               : options_.verify_default_zoom;
            c.score = h.score;
            candidates_.push_back(c);
          }
        }
        ++current_.views_done;
        candidate_ = 0;
        step_ = Step::kNextCandidate;
        Publish();
        return;
      }
      // Verified?
      const Candidate& c = candidates_[candidate_];
      ++current_.candidates_checked;
      current_.checks.push_back({(*objects_)[c.object].object_id, current_.stop, frame_pose_,
                                 frame.ptz.pose, c.range_m, result.verification.score,
                                 result.verification.recognised});
      if (result.verification.recognised) {
        Sighting s;
        const LoadedObject& o = (*objects_)[c.object];
        s.object_id = o.object_id;
        s.name = o.name;
        s.time_s = frame.timestamp_s;
        s.robot_pose = frame_pose_;
        s.ptz = frame.ptz.pose;
        s.image_x = result.verification.x;
        s.image_y = result.verification.y;
        s.bearing_rad = NormalizeAngle(frame_pose_.theta + frame.ptz.pose.pan_rad +
                                       std::atan((cx - result.verification.x) / f));
        s.range_m = LaserRange(s.bearing_rad);
        s.sift_matches = result.verification.sift_matches;
        s.check_score = result.verification.score;
        s.candidate_score = c.score;
        s.stop = stops_[current_.stop].node;
        const cv::Rect around(static_cast<int>(result.verification.x) - 64,
                              static_cast<int>(result.verification.y) - 64, 128, 128);
        s.crop = frame.bgr(around & cv::Rect(0, 0, frame.bgr.cols, frame.bgr.rows)).clone();
        current_.sightings.push_back(std::move(s));
        Triangulated();
      }
      ++candidate_;
      step_ = Step::kNextCandidate;
      Publish();
      return;
    }
    case Step::kNextCandidate: {
      if (candidate_ >= candidates_.size()) {
        if (in_look_) {
          in_look_ = false;
          ++look_;
          step_ = Step::kNextLook;
        } else {
          ++view_;
          step_ = Step::kNextView;
        }
        return;
      }
      const Candidate& c = candidates_[candidate_];
      Point({c.pan_rad, c.tilt_rad, c.zoom}, Step::kVerifying, now);
      return;
    }
  }
}

}  // namespace seekmap::runtime
