#ifndef SEEKMAP_DAEMON_CONVERT_OPTIONS_H_
#define SEEKMAP_DAEMON_CONVERT_OPTIONS_H_

#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "core/mapping/localizer.h"
#include "core/mapping/map_builder.h"
#include "core/navgraph/nav_graph_builder.h"
#include "daemon/runtime/object_pipeline.h"
#include "daemon/runtime/tasks/navigator.h"
#include "daemon/runtime/tasks/search_task.h"
#include "seekmap/v1/options.pb.h"

// The configuration's option blocks (seekmap.v1 options.proto) to the
// components' options structs and back. The structs hold the defaults;
// a block only overrides the fields it sets. Each To* validates the result
// with the component's own check and returns InvalidArgument with the
// offending field's path inside the block ("local.submaps.resolution_m:
// must be > 0"), for the caller to prefix with the block's name and place.
namespace seekmap::convert {

absl::StatusOr<mapping::MapBuilderOptions> ToMapBuilderOptions(const v1::MappingOptions& proto);
// Unset fields that also exist while mapping follow `mapping`
// (mapping::LocalizerOptions::FromMapping).
absl::StatusOr<mapping::LocalizerOptions> ToLocalizerOptions(
    const v1::LocalizerOptions& proto, const mapping::MapBuilderOptions& mapping);
absl::StatusOr<navgraph::NavGraphOptions> ToNavGraphOptions(const v1::NavGraphOptions& proto);
// The `navigator` block over NavigatorOptions' defaults, validated.
absl::StatusOr<runtime::NavigatorOptions> ToNavigatorOptions(const v1::NavigatorOptions& proto);
// The `search` block over SearchTaskOptions' defaults, with `pipeline`
// (the detector block's) for its image work, validated.
absl::StatusOr<runtime::SearchTaskOptions> ToSearchTaskOptions(
    const v1::SearchOptions& proto, const runtime::ObjectPipelineOptions& pipeline);
absl::StatusOr<runtime::ObjectPipelineOptions> ToObjectPipelineOptions(
    const v1::DetectorOptions& proto);

// Every field set: what --print-default-config shows.
v1::MappingOptions ToProto(const mapping::MapBuilderOptions& options);
v1::LocalizerOptions ToProto(const mapping::LocalizerOptions& options);
v1::NavGraphOptions ToProto(const navgraph::NavGraphOptions& options);
v1::NavigatorOptions ToProto(const runtime::NavigatorOptions& options);
v1::SearchOptions ToProto(const runtime::SearchTaskOptions& options);
v1::DetectorOptions ToProto(const runtime::ObjectPipelineOptions& options);

// The bindings' gaps, for a test: proto fields no struct member is bound
// to, and bindings naming no proto field ("MappingOptions.foo").
std::vector<std::string> UnboundOptionFields();

}  // namespace seekmap::convert

#endif  // SEEKMAP_DAEMON_CONVERT_OPTIONS_H_
