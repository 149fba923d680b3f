#ifndef SEEKMAP_DAEMON_CONVERT_API_H_
#define SEEKMAP_DAEMON_CONVERT_API_H_

#include <cstdint>
#include <string>
#include <vector>

#include "core/common/rigid2.h"
#include "core/sensors/sensor_types.h"
#include "core/vision/rfch_detector.h"
#include "daemon/runtime/map_products.h"
#include "daemon/runtime/mapper.h"
#include "daemon/runtime/object_pipeline.h"
#include "daemon/runtime/periodic_loop.h"
#include "daemon/store/store.h"
#include "drivers/interfaces/sensor_stream.h"
#include "google/protobuf/timestamp.pb.h"
#include "seekmap/v1/common.pb.h"
#include "seekmap/v1/map_service.pb.h"
#include "seekmap/v1/object_service.pb.h"
#include "seekmap/v1/robot_service.pb.h"
#include "seekmap/v1/room_service.pb.h"

// Every mapping between the API's messages (seekmap.v1) and the daemon's
// domain types, in one place. The service layer validates requests
// (daemon/service/validate.h) and applies the rules; these only copy.
namespace seekmap::convert {

void ToProto(const sensors::Pose2& pose, v1::Pose2D* out);
void ToProto(const Rigid2& pose, v1::Pose2D* out);
Rigid2 FromProto(const v1::Pose2D& pose);
// Unix time in microseconds.
void ToProto(int64_t unix_us, google::protobuf::Timestamp* out);

void ToProto(const store::MapRecord& map, v1::MapInfo* out);
// Without the images unless the record carries them.
void ToProto(const store::ObjectRecord& object, v1::Object* out);

// The source block of GetStatus: `kind` of the device set, the status of
// its streams.
void ToProto(const std::string& kind, const drivers::StreamStatus& status, v1::SourceStatus* out);
void ToProto(const runtime::LoopStats& loop, v1::LoopStatus* out);
v1::MappingMode ToProto(runtime::MappingMode mode);
void ToProto(const mapping::MapConsistency& consistency, size_t nodes, v1::MapConsistency* out);

// A room as the products segment the map: its nodes, area and outline (the
// first, largest polygon), with `label` and whether the robot (in
// `robot_room`) is inside. mapped = false when the products have no such
// room (a label waiting for its room, or one whose room went away).
void ToRoom(uint64_t room_id, const std::string& label, const runtime::MapProducts& products,
            navgraph::RoomId robot_room, v1::Room* out);
// The products' navigation graph with each node's room and the places.
void ToNavGraph(const runtime::MapProducts& products, v1::NavGraph* out);

void ToProto(const vision::Hypothesis& h, v1::Hypothesis* out);
void ToProto(const runtime::ObjectDetectionResult& r, v1::ObjectDetection* out);
// The segmentation of a TeachObject (threshold, mask pixels, box, clusters,
// keypoints); the object itself is filled by the caller.
void ToProto(const runtime::TaughtObject& taught, v1::TeachObjectResponse* out);

}  // namespace seekmap::convert

#endif  // SEEKMAP_DAEMON_CONVERT_API_H_
