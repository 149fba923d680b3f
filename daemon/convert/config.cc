#include "daemon/convert/config.h"

#include <chrono>

#include "core/common/check.h"
#include "daemon/convert/options.h"

namespace seekmap::convert {

using std::chrono::milliseconds;

runtime::RuntimeOptions ToRuntimeOptions(const v1::DaemonConfig& config) {
  runtime::RuntimeOptions o;
  o.sensor_intake_period = milliseconds(config.loops().sensor_intake_period_ms());
  o.mapping_period = milliseconds(config.loops().mapping_period_ms());
  o.tasks_period = milliseconds(config.loops().tasks_period_ms());
  o.stall_timeout = milliseconds(config.loops().stall_timeout_ms());
  o.realtime_priority = static_cast<int>(config.loops().realtime_priority());
  o.mapper.slam_enabled = config.slam_enabled();
  o.mapper.extend_loaded_maps = config.extend_loaded_maps();
  absl::StatusOr<mapping::MapBuilderOptions> mapping = ToMapBuilderOptions(config.mapping());
  SEEKMAP_CHECK_OK(mapping.status());
  o.mapper.mapping = *std::move(mapping);
  absl::StatusOr<mapping::LocalizerOptions> localizer =
      ToLocalizerOptions(config.localizer(), o.mapper.mapping);
  SEEKMAP_CHECK_OK(localizer.status());
  o.mapper.localizer = *std::move(localizer);
  absl::StatusOr<navgraph::NavGraphOptions> navgraph = ToNavGraphOptions(config.navgraph());
  SEEKMAP_CHECK_OK(navgraph.status());
  o.mapper.navgraph = *std::move(navgraph);
  absl::StatusOr<runtime::NavigatorOptions> navigator = ToNavigatorOptions(config.navigator());
  SEEKMAP_CHECK_OK(navigator.status());
  o.navigator = *std::move(navigator);
  absl::StatusOr<runtime::ObjectPipelineOptions> detector =
      ToObjectPipelineOptions(config.detector());
  SEEKMAP_CHECK_OK(detector.status());
  absl::StatusOr<runtime::SearchTaskOptions> search =
      ToSearchTaskOptions(config.search(), *detector);
  SEEKMAP_CHECK_OK(search.status());
  o.search = *std::move(search);
  return o;
}

drivers::CarmenReplayOptions ToReplayOptions(const v1::ReplayConfig& replay) {
  drivers::CarmenReplayOptions o;
  o.path = replay.file();
  o.speed = replay.speed();
  o.skip_malformed = replay.skip_malformed();
  return o;
}

drivers::SimulatorOptions ToSimulatorOptions(const v1::SimulatorConfig& sim) {
  drivers::SimulatorOptions o;
  o.floor_plan_path = sim.floor_plan();
  o.floor_plan_resolution_m = sim.floor_plan_resolution_m();
  o.speed = sim.speed();
  o.seed = sim.seed();
  o.driver_period_s = sim.driver_period_s();
  const v1::SimulatorScene& scene = sim.scene();
  if (scene.has_photos_dir()) o.scene.photos_dir = scene.photos_dir();
  if (scene.has_textures()) o.scene.textures = scene.textures();
  if (scene.has_wall_height_m()) o.scene.wall_height_m = scene.wall_height_m();
  for (const v1::SimulatorScene::Object& object : scene.objects()) {
    drivers::SimSceneObject placed;
    placed.name = object.name();
    placed.x_m = object.x_m();
    placed.y_m = object.y_m();
    if (object.has_z_m()) placed.z_m = object.z_m();
    placed.yaw_deg = object.yaw_deg();
    o.scene.objects.push_back(placed);
  }
  return o;
}

}  // namespace seekmap::convert
