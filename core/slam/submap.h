#ifndef SEEKMAP_CORE_SLAM_SUBMAP_H_
#define SEEKMAP_CORE_SLAM_SUBMAP_H_

#include <deque>
#include <optional>
#include <string>
#include <vector>

#include "core/common/rigid2.h"
#include "core/slam/id.h"
#include "core/slam/probability_grid.h"
#include "core/slam/range_data.h"

namespace seekmap::slam {

struct SubmapOptions {
  // Grid cell edge (Cartographer 2D: 0.05 m).
  double resolution_m = 0.05;
  // Range data per submap before the next one starts; a submap is finished
  // after 2 * num_range_data insertions, so each range datum goes into two
  // overlapping submaps (Hess et al. 2016, Sec. IV-B; Cartographer: 90).
  int num_range_data = 90;
  RangeDataInserterOptions inserter;

  bool IsValid(std::string* error) const;
};

// A probability grid built from consecutive range data (Hess et al. 2016,
// Sec. IV-B). The grid is expressed in the local SLAM frame; local_pose()
// is the submap's origin in that frame (the origin of its first range
// data, zero rotation), which is the pose the global optimizer moves.
class Submap {
 public:
  Submap(const Rigid2& local_pose, double resolution_m);

  const Rigid2& local_pose() const { return local_pose_; }
  const ProbabilityGrid& grid() const { return grid_; }
  int num_range_data() const { return num_range_data_; }
  bool finished() const { return finished_; }

  // `range_data` in the local frame. Aborts if finished.
  void InsertRangeData(const RangeData& range_data, const RangeDataInserter& inserter);
  // Marks the grid final and crops it to its known cells.
  void Finish();

 private:
  Rigid2 local_pose_;
  ProbabilityGrid grid_;
  int num_range_data_ = 0;
  bool finished_ = false;
};

struct SubmapInsertion {
  // The submaps the range data went into, oldest first.
  std::vector<SubmapId> insertion_submaps;
  // Set when this insertion finished a submap.
  std::optional<SubmapId> finished_submap;
};

// Owns every submap of one trajectory (finished ones too, for the global
// layer) and the two active ones, Cartographer's ActiveSubmaps2D. Submaps
// are addressed by SubmapId; references stay valid for the object's life.
class Submaps {
 public:
  explicit Submaps(const SubmapOptions& options);

  // Inserts `range_data` (local frame) into the active submaps, first
  // starting a new submap at range_data.origin when none exists or the
  // newest has num_range_data insertions (then dropping the finished oldest
  // from the active set).
  SubmapInsertion InsertRangeData(const RangeData& range_data);

  // Finishes the active submaps (those not finished yet) and empties the
  // active set: the next insertion starts a new submap. Returns the ids it
  // finished, oldest first. For a trajectory that continues elsewhere
  // (LocalSlam::Restart).
  std::vector<SubmapId> FinishActive();

  // The submap to match new scans against: the oldest active one.
  std::optional<SubmapId> matching_submap() const;
  std::vector<SubmapId> active_submaps() const { return active_; }
  const Submap& submap(SubmapId id) const;
  int num_submaps() const { return static_cast<int>(submaps_.size()); }

 private:
  SubmapOptions options_;
  RangeDataInserter inserter_;
  std::deque<Submap> submaps_;  // Index = SubmapId::value; deque: stable references.
  std::vector<SubmapId> active_;
};

}  // namespace seekmap::slam

#endif  // SEEKMAP_CORE_SLAM_SUBMAP_H_
