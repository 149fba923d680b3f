#ifndef SEEKMAP_DAEMON_RUNTIME_TASKS_SEARCH_TASK_H_
#define SEEKMAP_DAEMON_RUNTIME_TASKS_SEARCH_TASK_H_

#include <chrono>
#include <cmath>
#include <cstdint>
#include <functional>
#include <future>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "core/navgraph/ids.h"
#include "core/search/search_plan.h"
#include "core/search/triangulate.h"
#include "core/sensors/sensor_types.h"
#include "daemon/runtime/command_queue.h"
#include "daemon/runtime/object_pipeline.h"
#include "daemon/runtime/snapshot.h"
#include "daemon/runtime/tasks/navigator.h"
#include "daemon/runtime/tasks/task.h"
#include "drivers/interfaces/camera.h"
#include "drivers/interfaces/pan_tilt_zoom.h"

namespace seekmap::runtime {

class Mapper;

struct SearchTaskOptions {
  // The seed's method: two headings and four pans per stop, candidates in
  // the wide view (zoom 1).
  static SearchTaskOptions Seed();
  // Views per stop: two headings, seven pans 25 degrees apart over 150
  // degrees (the views at detection_zoom overlap).
  search::ScheduleOptions schedule = [] {
    search::ScheduleOptions o;
    o.pans = 7;
    o.pan_span_rad = 150.0 * M_PI / 180.0;
    return o;
  }();
  // Zoom of the views candidates are generated in: 2 (24.8 degrees wide);
  // in the wide view (the seed's 1) an object across the room is too small
  // for RFCH (docs/search.md).
  double detection_zoom = 2.0;
  // Candidates per object and view that are zoomed on and verified.
  int candidates_per_object = 3;
  // A candidate is verified zoomed in so that the laser range towards it
  // divided by the zoom is this (1.8 m -> 4x), within the unit's limits.
  double verify_range_per_zoom_m = 0.45;
  // Without a laser range towards a candidate, this zoom.
  double verify_default_zoom = 4.0;
  // A frame counts once the unit has settled and this much sensor time has
  // passed since (at least the camera's focus time).
  double settle_s = 1.0;
  // Bearing error of a sighting (radians) and range error of the laser
  // range along it (metres) for the triangulation.
  double bearing_sigma_rad = 0.02;
  double range_sigma_m = 0.3;
  // A step (reaching a stop, a frame, a detection) that takes longer (wall
  // clock) fails the search.
  std::chrono::milliseconds step_timeout{60000};
  // Whether a zoomed view shows the candidate's object (CheckCandidate).
  CandidateCheckOptions check;
  // An object seen from one position only is looked at again from a point
  // this far to the side of that position (across its bearing), so that its
  // place is triangulated from two rays rather than from the laser range
  // (which hits the front of the furniture it stands on); 0: never.
  double second_look_m = 0.8;
  ObjectPipelineOptions pipeline;

  absl::Status Validate() const;  // InvalidArgument naming the field
};

struct SearchRequest {
  // The objects to look for (the service loads them from the store).
  std::vector<LoadedObject> objects;
  // Rooms of the map products' partition; empty: every room.
  std::vector<navgraph::RoomId> rooms;
};

// One verified detection.
struct Sighting {
  uint64_t object_id = 0;
  std::string name;
  double time_s = 0.0;        // sensor time of the zoomed frame
  sensors::Pose2 robot_pose;  // map frame
  drivers::PtzPose ptz;       // of the zoomed frame
  double image_x = 0.0, image_y = 0.0;
  // Map-frame bearing from the camera (at the robot's position) and the
  // laser's range along it when it has one.
  double bearing_rad = 0.0;
  std::optional<double> range_m;
  int sift_matches = 0;
  double check_score = 0.0;  // CheckCandidate's mean score
  double candidate_score = 0.0;
  navgraph::NodeId stop;
  cv::Mat crop;  // the zoomed frame around the object, BGR
};

// One candidate zoomed on and checked (for diagnosis and evaluation).
struct CandidateOutcome {
  uint64_t object_id = 0;
  int stop = 0;
  sensors::Pose2 robot_pose;
  drivers::PtzPose ptz;           // of the zoomed view
  std::optional<double> range_m;  // the laser's along the candidate's bearing
  double score = 0.0;             // CheckCandidate's
  bool recognised = false;
};

struct FoundObject {
  uint64_t object_id = 0;
  std::string name;
  search::PositionEstimate position;
  int sightings = 0;
};

enum class SearchState { kIdle, kRunning, kSucceeded, kFailed, kCancelled };
std::string_view SearchStateName(SearchState state);

struct SearchStatus {
  SearchState state = SearchState::kIdle;
  uint64_t search_id = 0;
  // What was asked: the objects (ids and names) and rooms (empty: all).
  std::vector<uint64_t> object_ids;
  std::vector<std::string> object_names;
  std::vector<navgraph::RoomId> rooms;
  // Rooms all of whose stops had their views taken, in order.
  std::vector<navgraph::RoomId> rooms_searched;
  int stops_planned = 0;
  int stop = 0;  // the current stop's index
  int views_planned = 0;
  int views_done = 0;
  int candidates_checked = 0;
  std::vector<Sighting> sightings;
  std::vector<CandidateOutcome> checks;  // every candidate checked, in order
  std::vector<FoundObject> found;        // objects seen, positions triangulated
  // Stops not searched and why ("stop 2 skipped: ...").
  std::vector<std::string> skipped;
  std::string message;  // why it failed, what it does now, or what it skipped
};

// The object search (seed sections 4.3 and 5.2): for the rooms asked, it
// drives to each stop (search::PlanStops) with the navigator, takes the
// views of the schedule (robot heading through the navigator, pan and tilt
// through the pan-tilt-zoom unit), generates candidates for every sought
// object at once (DetectCandidates) in each view, zooms on each candidate
// (zoom from the laser range towards it) and records it when CheckCandidate recognises the
// object in the zoomed view (RFCH at three scales with the edge shape, SIFT); objects seen are
// triangulated (search::Triangulate). The image work runs on `vision` (a SerialWorker), never on
// the tasks loop.
//
// Thread-safety: Cycle and the loop-thread methods on the tasks loop's
// thread (commands run there); commands() and status() from any thread.
class SearchTask final : public TaskInterface {
 public:
  using Schedule = std::function<void(std::function<void()>)>;
  // Everything outlives the task; `navigator` is on the same loop.
  SearchTask(const Mapper* mapper, Navigator* navigator, drivers::PanTiltZoomInterface* ptz,
             drivers::CameraInterface* camera, const SearchTaskOptions& options, Schedule vision);

  std::string name() const override { return "search"; }
  void Cycle(drivers::SteadyTime now) override;
  bool finished() const override { return false; }

  CommandQueue<SearchTask>& commands() { return commands_; }
  std::shared_ptr<const SearchStatus> status() const { return status_.Get(); }

  // --- tasks loop (commands) ---
  // The search id. FailedPrecondition while one runs, without a map or a
  // camera; InvalidArgument without objects or with an object without RFCH
  // model; NotFound for rooms that do not exist or have no stop.
  absl::StatusOr<uint64_t> Start(SearchRequest request, drivers::SteadyTime now);
  // FailedPrecondition when no search runs.
  absl::Status Cancel();

 private:
  enum class Step {
    kNextStop,
    kNextLook,
    kLookDriving,
    kDriving,
    kNextView,
    kTurning,
    kPointing,
    kDetecting,
    kNextCandidate,
    kVerifying
  };
  struct Candidate {
    size_t object = 0;  // index into request_.objects
    double pan_rad = 0.0, tilt_rad = 0.0, zoom = 1.0;
    double score = 0.0;
    std::optional<double> range_m;
  };
  void Fail(std::string message);
  void Finish();
  void Publish();
  // Asks the unit for `target`; the frame is taken once it has settled for
  // settle_s of sensor time, then `next` (kDetecting or kVerifying) runs on
  // the vision worker.
  void Point(const drivers::PtzPose& target, Step next, drivers::SteadyTime now);
  // Whether the unit has settled at the target long enough (sensor time).
  bool Settled();
  double FocalPx(double zoom) const;
  std::optional<double> LaserRange(double bearing_rad) const;
  void Triangulated();

  const Mapper* mapper_;
  Navigator* navigator_;
  drivers::PanTiltZoomInterface* ptz_;
  drivers::CameraInterface* camera_;
  SearchTaskOptions options_;
  Schedule vision_;
  CommandQueue<SearchTask> commands_{8};
  Snapshot<SearchStatus> status_;

  // Tasks loop state.
  SearchStatus current_;
  // The request's objects, shared with the vision worker's jobs.
  std::shared_ptr<const std::vector<LoadedObject>> objects_;
  std::vector<search::SearchStop> stops_;
  std::vector<search::ViewDirection> views_;
  size_t view_ = 0;
  Step step_ = Step::kNextStop;
  uint64_t goal_id_ = 0;
  drivers::SteadyTime step_started_{};
  drivers::PtzPose target_;
  Step after_point_ = Step::kNextView;
  std::optional<double> settled_at_s_;
  sensors::Pose2 frame_pose_;
  // What the vision worker returns: the frame it took (null: none ready
  // yet) and the detections or the verification.
  struct VisionResult {
    std::shared_ptr<const drivers::CameraFrame> frame;
    absl::Status status;
    std::vector<ObjectDetectionResult> detections;
    CandidateCheck verification;
  };
  std::future<VisionResult> vision_result_;
  std::vector<Candidate> candidates_;
  size_t candidate_ = 0;
  // Second looks at objects seen from one position (second_look_m).
  // The object lies on the first sighting's ray, beyond the laser's hit
  // (the front of what it stands on): the look aims at the middle of the
  // ray's next metre from there.
  struct Look {
    size_t object = 0;
    double x_m = 0.0, y_m = 0.0;  // the first sighting's position
    double bearing_rad = 0.0;     // its ray
    double near_m = 0.0;          // where the ray's likely part starts
    double rise_m = 0.0;          // the object's height above the camera
  };
  // Plans the looks after a stop's views; false when there are none.
  bool PlanLooks();
  std::vector<Look> looks_;
  size_t look_ = 0;
  bool in_look_ = false;
  std::vector<uint64_t> looked_;                // objects already looked at again
  std::map<navgraph::RoomId, int> stops_left_;  // per room, stops not yet searched
};

}  // namespace seekmap::runtime

#endif  // SEEKMAP_DAEMON_RUNTIME_TASKS_SEARCH_TASK_H_
