#include "daemon/runtime/runtime.h"

#include <utility>

#include "absl/strings/str_cat.h"
#include "daemon/runtime/log.h"

namespace seekmap::runtime {

using std::chrono::milliseconds;

Runtime::Runtime(const RuntimeOptions& options) : options_(options) {}

Runtime::~Runtime() { Stop(); }

absl::StatusOr<std::unique_ptr<Runtime>> Runtime::Create(
    const RuntimeOptions& options, drivers::DeviceSet devices,
    std::vector<std::unique_ptr<TaskInterface>> tasks, MappingState initial) {
  std::unique_ptr<Runtime> r(new Runtime(options));
  r->devices_ = std::move(devices);
  for (drivers::DeviceInterface* device : r->devices_.Devices()) {
    if (absl::Status s = device->Configure(); !s.ok()) {
      return absl::Status(s.code(), absl::StrCat(r->devices_.kind, " ", device->Health().name, ": ",
                                                 std::string(s.message())));
    }
  }
  r->intake_ = std::make_unique<SensorIntake>(r->devices_.Streams(), &r->queue_);
  r->slam_worker_ = std::make_unique<SerialWorker>("global_slam");
  r->products_worker_ = std::make_unique<SerialWorker>("map_products");
  SerialWorker* global = r->slam_worker_.get();
  SerialWorker* products = r->products_worker_.get();
  const Mapper::Schedule global_schedule = [global](std::function<void()> task) {
    global->Schedule(std::move(task));
  };
  MapperOptions mapper_options = options.mapper;
  mapper_options.cycle_budget = options.mapping_period / 2;
  const bool drivable = r->devices_.base != nullptr && r->devices_.base->limits().drivable;
  if (drivable) {
    mapper_options.navigation_clearance_m =
        options.navigator.follower.robot_radius_m + options.navigator.clearance_margin_m;
  }
  r->mapper_ = std::make_unique<Mapper>(
      mapper_options, &r->queue_, MapSession{},
      [products](std::function<void()> task) { products->Schedule(std::move(task)); },
      global_schedule);
  // The restored state: localised in if it has a SLAM map, mapped on
  // otherwise. A map that cannot be localised in is mapped anew (its nodes
  // stay in the store until the next SaveMap).
  const bool had_map = initial.slam_map != nullptr;
  absl::StatusOr<MapSession> session = r->mapper_->SessionFor(initial);
  if (!session.ok() && had_map) {
    LogWarning(absl::StrCat("no localisation in the restored map (",
                            std::string(session.status().message()), "); mapping anew"));
    initial.slam_map = nullptr;
    session = r->mapper_->SessionFor(std::move(initial));
  }
  if (!session.ok()) return session.status();
  r->mapper_->Swap(*std::move(session));  // no loop runs yet: this thread owns it
  if (drivable) {
    if (absl::Status s = options.navigator.Validate(); !s.ok()) {
      return absl::InvalidArgumentError(absl::StrCat("navigator.", s.message()));
    }
    // The navigator drives once the source's own tasks (the tour) are done.
    std::vector<TaskInterface*> others;
    for (const auto& t : tasks) others.push_back(t.get());
    auto navigator = std::make_unique<Navigator>(r->mapper_.get(), r->devices_.base.get(),
                                                 options.navigator, [others] {
                                                   for (TaskInterface* t : others) {
                                                     if (!t->finished()) return false;
                                                   }
                                                   return true;
                                                 });
    r->navigator_ = navigator.get();
    tasks.push_back(std::move(navigator));
    if (r->devices_.camera != nullptr && r->devices_.ptz != nullptr) {
      if (absl::Status s = options.search.Validate(); !s.ok()) {
        return absl::InvalidArgumentError(absl::StrCat("search.", s.message()));
      }
      r->vision_worker_ = std::make_unique<SerialWorker>("search_vision");
      SerialWorker* vision = r->vision_worker_.get();
      auto search = std::make_unique<SearchTask>(
          r->mapper_.get(), r->navigator_, r->devices_.ptz.get(), r->devices_.camera.get(),
          options.search,
          [vision](std::function<void()> job) { vision->Schedule(std::move(job)); });
      r->search_ = search.get();
      tasks.push_back(std::move(search));
    }
  }
  if (!tasks.empty()) r->tasks_ = std::make_unique<TaskRunner>(std::move(tasks));

  SensorIntake* intake = r->intake_.get();
  Mapper* mapper = r->mapper_.get();
  r->loops_.push_back(std::make_unique<PeriodicLoop>("sensor_intake", options.sensor_intake_period,
                                                     [intake] { intake->Cycle(); }));
  r->loops_.push_back(std::make_unique<PeriodicLoop>("mapping", options.mapping_period,
                                                     [mapper] { mapper->Cycle(); }));
  if (r->tasks_) {
    TaskRunner* runner = r->tasks_.get();
    r->loops_.push_back(std::make_unique<PeriodicLoop>("tasks", options.tasks_period, [runner] {
      runner->Cycle(std::chrono::steady_clock::now());
    }));
  }
  return r;
}

absl::Status Runtime::Start() {
  const auto now = std::chrono::steady_clock::now();
  for (drivers::DeviceInterface* device : devices_.Devices()) {
    if (absl::Status s = device->Activate(now); !s.ok()) {
      return absl::Status(s.code(), absl::StrCat(devices_.kind, " ", device->Health().name, ": ",
                                                 std::string(s.message())));
    }
  }
  for (auto& loop : loops_) {
    std::string rt_error;
    loop->Start(options_.realtime_priority, &rt_error);
    if (!rt_error.empty()) {
      LogWarning(
          absl::StrCat("loop ", loop->name(), ": ", rt_error, "; running at normal priority"));
    }
  }
  started_ = true;
  return absl::OkStatus();
}

bool Runtime::Stop() {
  if (stopped_) return clean_stop_;
  stopped_ = true;
  // Commands nobody will run any more fail instead of hanging.
  if (mapper_) mapper_->commands().Close();
  if (navigator_ != nullptr) navigator_->commands().Close();
  if (search_ != nullptr) search_->commands().Close();
  // The tasks first (what drives the robot), then the base stops at once,
  // whatever the other loops do (Stop is thread-safe by contract).
  for (auto it = loops_.rbegin(); it != loops_.rend(); ++it) {
    if (!(*it)->Stop(milliseconds(1000))) {
      LogError(absl::StrCat("loop ", (*it)->name(),
                            " did not stop within 1 s (stuck in its cycle); abandoning it"));
      clean_stop_ = false;
    }
    if ((*it)->name() == "tasks" && devices_.base) (void)devices_.base->Stop();
  }
  if (devices_.base) (void)devices_.base->Stop();
  if (!clean_stop_) return false;  // a stuck loop may still use the devices
  for (drivers::DeviceInterface* device : devices_.Devices()) device->Shutdown();
  return true;
}

std::vector<LoopStats> Runtime::LoopStatsNow() const {
  const auto now = std::chrono::steady_clock::now();
  std::vector<LoopStats> out;
  out.reserve(loops_.size());
  for (const auto& loop : loops_) out.push_back(loop->Stats(now, options_.stall_timeout));
  return out;
}

std::vector<std::string> Runtime::UnhealthyLoops() const {
  std::vector<std::string> out;
  for (const auto& s : LoopStatsNow()) {
    if (!s.healthy) out.push_back(s.name);
  }
  return out;
}

}  // namespace seekmap::runtime
