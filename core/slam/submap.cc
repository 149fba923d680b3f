#include "core/slam/submap.h"

#include <cstdlib>

#include "absl/strings/str_cat.h"
#include "core/common/check.h"

namespace seekmap::slam {

bool SubmapOptions::IsValid(std::string* error) const {
  if (!(resolution_m > 0.0)) {
    if (error != nullptr) *error = absl::StrCat("resolution_m must be > 0, got ", resolution_m);
    return false;
  }
  if (num_range_data < 1) {
    if (error != nullptr) {
      *error = absl::StrCat("num_range_data must be >= 1, got ", num_range_data);
    }
    return false;
  }
  std::string sub;
  if (!inserter.IsValid(&sub)) {
    if (error != nullptr) *error = absl::StrCat("inserter.", sub);
    return false;
  }
  return true;
}

Submap::Submap(const Rigid2& local_pose, double resolution_m)
    : local_pose_(local_pose),
      grid_(resolution_m,
            Eigen::Vector2f(static_cast<float>(local_pose.x), static_cast<float>(local_pose.y))) {}

void Submap::InsertRangeData(const RangeData& range_data, const RangeDataInserter& inserter) {
  SEEKMAP_CHECK(!finished_, "insertion into a finished submap");
  inserter.Insert(range_data, &grid_);
  ++num_range_data_;
}

void Submap::Finish() {
  finished_ = true;
  grid_.CropToKnownCells();
}

Submaps::Submaps(const SubmapOptions& options) : options_(options), inserter_(options.inserter) {
  std::string error;
  SEEKMAP_CHECK(options_.IsValid(&error), "%s", error.c_str());
}

SubmapInsertion Submaps::InsertRangeData(const RangeData& range_data) {
  if (active_.empty() ||
      submaps_[active_.back().value].num_range_data() == options_.num_range_data) {
    if (active_.size() >= 2) {
      SEEKMAP_CHECK(submaps_[active_.front().value].finished());
      active_.erase(active_.begin());
    }
    submaps_.emplace_back(Rigid2{range_data.origin.x(), range_data.origin.y(), 0.0},
                          options_.resolution_m);
    active_.push_back(SubmapId{static_cast<int>(submaps_.size()) - 1});
  }
  SubmapInsertion result;
  for (SubmapId id : active_) {
    submaps_[id.value].InsertRangeData(range_data, inserter_);
    result.insertion_submaps.push_back(id);
  }
  Submap& front = submaps_[active_.front().value];
  if (front.num_range_data() == 2 * options_.num_range_data) {
    front.Finish();
    result.finished_submap = active_.front();
  }
  return result;
}

std::vector<SubmapId> Submaps::FinishActive() {
  std::vector<SubmapId> finished;
  for (SubmapId id : active_) {
    Submap& submap = submaps_[id.value];
    if (submap.finished()) continue;
    submap.Finish();
    finished.push_back(id);
  }
  active_.clear();
  return finished;
}

std::optional<SubmapId> Submaps::matching_submap() const {
  if (active_.empty()) return std::nullopt;
  return active_.front();
}

const Submap& Submaps::submap(SubmapId id) const {
  SEEKMAP_CHECK(id.value >= 0 && id.value < num_submaps(), "unknown submap %d", id.value);
  return submaps_[id.value];
}

}  // namespace seekmap::slam
