#include "core/slam/local_slam.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <utility>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "core/common/check.h"

namespace seekmap::slam {

bool LocalSlamOptions::IsValid(std::string* error) const {
  std::string sub;
  auto fail = [&](const char* field) {
    if (error != nullptr) *error = absl::StrCat(field, ".", sub);
    return false;
  };
  if (!range_data.IsValid(&sub)) return fail("range_data");
  if (!correlative_scan_matcher.IsValid(&sub)) return fail("correlative_scan_matcher");
  if (!scan_refiner.IsValid(&sub)) return fail("scan_refiner");
  if (!motion_filter.IsValid(&sub)) return fail("motion_filter");
  if (!submaps.IsValid(&sub)) return fail("submaps");
  return true;
}

LocalSlam::LocalSlam(const LocalSlamOptions& options)
    : options_(options),
      correlative_matcher_(options.correlative_scan_matcher),
      refiner_(options.scan_refiner),
      motion_filter_(options.motion_filter),
      submaps_(options.submaps) {
  std::string error;
  SEEKMAP_CHECK(options_.IsValid(&error), "%s", error.c_str());
}

absl::StatusOr<std::unique_ptr<LocalSlam>> LocalSlam::Create(const LocalSlamOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) {
    return absl::InvalidArgumentError(absl::StrCat("LocalSlamOptions: ", error));
  }
  return std::make_unique<LocalSlam>(options);
}

void LocalSlam::AddOdometry(const sensors::OdometryReading& odometry) {
  odometry_.Add(odometry, last_time_s_);
}

const Node& LocalSlam::node(NodeId id) const {
  SEEKMAP_CHECK(id.value >= 0 && id.value < num_nodes(), "unknown node %d", id.value);
  return nodes_[id.value];
}

absl::StatusOr<LocalSlamResult> LocalSlam::AddScan(const sensors::LaserScan& scan) {
  if (!std::isfinite(scan.timestamp_s) || !std::isfinite(scan.angle_min_rad) ||
      !std::isfinite(scan.angle_increment_rad)) {
    return absl::InvalidArgumentError(
        absl::StrCat("scan ", scan.timestamp_text, ": non-finite timestamp or angles"));
  }
  LocalSlamResult result;
  result.timestamp_s = scan.timestamp_s;
  result.timestamp_text = scan.timestamp_text;
  result.range_data = ToRangeData(scan, options_.range_data);
  PointCloud matching_points =
      AdaptiveVoxelFilter(result.range_data.returns, options_.range_data.adaptive_voxel_filter);

  // Pose prediction: last pose composed with the odometry increment.
  const std::optional<Rigid2> odometry_pose = odometry_.PoseAt(scan);
  Rigid2 predicted = last_pose_;
  if (num_scans_ > 0) {
    if (odometry_pose.has_value() && last_odometry_pose_.has_value()) {
      predicted = last_pose_ * Between(*last_odometry_pose_, *odometry_pose);
    } else {
      predicted = last_pose_ * last_delta_;
    }
  }

  Rigid2 pose = predicted;
  const std::optional<SubmapId> matching_id = submaps_.matching_submap();
  if (matching_id.has_value() && !matching_points.empty()) {
    const ProbabilityGrid& grid = submaps_.submap(*matching_id).grid();
    Rigid2 initial = predicted;
    if (options_.use_correlative_scan_matcher) {
      const ScanMatchResult match = correlative_matcher_.Match(predicted, matching_points, grid);
      initial = match.pose;
      result.match_score = match.mean_probability;
    }
    const Rigid2& prior = options_.regularize_towards_prediction ? predicted : initial;
    pose = refiner_.Refine(prior, initial, matching_points, grid);
  }
  result.local_pose = pose;

  if (!result.range_data.returns.empty() && !motion_filter_.IsSimilar(scan.timestamp_s, pose)) {
    const SubmapInsertion insertion =
        submaps_.InsertRangeData(TransformRangeData(result.range_data, pose));
    Node& node = nodes_.emplace_back();
    node.id = NodeId{static_cast<int>(nodes_.size()) - 1};
    node.timestamp_s = scan.timestamp_s;
    node.timestamp_text = scan.timestamp_text;
    node.local_pose = pose;
    node.range_data = result.range_data;
    node.matching_points = std::move(matching_points);
    result.insertion =
        InsertionResult{node.id, insertion.insertion_submaps, insertion.finished_submap};
  }

  if (num_scans_ > 0) last_delta_ = Between(last_pose_, pose);
  last_pose_ = pose;
  last_time_s_ = std::max(last_time_s_, scan.timestamp_s);
  if (odometry_pose.has_value()) last_odometry_pose_ = odometry_pose;
  ++num_scans_;
  return result;
}

InsertionResult LocalSlam::InsertNode(double timestamp_s, const std::string& timestamp_text,
                                      const Rigid2& pose, const RangeData& range_data) {
  const SubmapInsertion insertion = submaps_.InsertRangeData(TransformRangeData(range_data, pose));
  Node& node = nodes_.emplace_back();
  node.id = NodeId{static_cast<int>(nodes_.size()) - 1};
  node.timestamp_s = timestamp_s;
  node.timestamp_text = timestamp_text;
  node.local_pose = pose;
  node.range_data = range_data;
  node.matching_points =
      AdaptiveVoxelFilter(range_data.returns, options_.range_data.adaptive_voxel_filter);
  return InsertionResult{node.id, insertion.insertion_submaps, insertion.finished_submap};
}

std::vector<SubmapId> LocalSlam::Restart(const Rigid2& pose) {
  last_pose_ = pose;
  last_delta_ = Rigid2();
  last_odometry_pose_.reset();
  return submaps_.FinishActive();
}

}  // namespace seekmap::slam
