#include "core/vision/multi_set_detector.h"

#include <algorithm>
#include <utility>

#include "absl/strings/str_cat.h"

namespace seekmap::vision {

MultiSetDetector::MultiSetDetector(const DetectorOptions& options, SetCombination combination)
    : combination_(combination), detector_(options) {}

absl::Status MultiSetDetector::AddObject(const std::string& name,
                                         std::vector<std::vector<ObjectModel>> groups) {
  if (keys_.count(name) != 0) {
    return absl::InvalidArgumentError(absl::StrCat("object '", name, "' added twice"));
  }
  std::vector<std::vector<std::string>> keys(groups.size());
  for (size_t g = 0; g < groups.size(); ++g) {
    if (groups[g].empty()) {
      return absl::InvalidArgumentError(
          absl::StrCat("object '", name, "': model group ", g, " is empty"));
    }
    for (size_t k = 0; k < groups[g].size(); ++k) {
      ObjectModel& m = groups[g][k];
      m.name = absl::StrCat(name, "@", g, "/", k);
      keys[g].push_back(m.name);
      if (absl::Status st = detector_.AddObject(std::move(m)); !st.ok()) return st;
    }
  }
  keys_.emplace(name, std::move(keys));
  return absl::OkStatus();
}

absl::StatusOr<std::vector<MultiSetDetection>> MultiSetDetector::Detect(
    const cv::Mat& scene_bgr, const std::vector<std::string>& names, int num_threads) const {
  std::vector<const std::vector<std::vector<std::string>>*> objects;
  std::vector<std::string> all;
  for (const std::string& name : names) {
    auto it = keys_.find(name);
    if (it == keys_.end()) return absl::NotFoundError(absl::StrCat("no object '", name, "'"));
    objects.push_back(&it->second);
    for (const auto& group : it->second) all.insert(all.end(), group.begin(), group.end());
  }
  absl::StatusOr<std::vector<Detection>> found = detector_.Detect(scene_bgr, all, num_threads);
  if (!found.ok()) return found.status();
  // Detections come in the order of `all`: per object, per group, per set.
  std::vector<MultiSetDetection> out(names.size());
  size_t next = 0;
  for (size_t o = 0; o < names.size(); ++o) {
    MultiSetDetection& r = out[o];
    r.name = names[o];
    const auto& groups = *objects[o];
    for (size_t g = 0; g < groups.size(); ++g) {
      const size_t n = groups[g].size();
      VoteMatrix combined = (*found)[next].votes;
      double threshold = 0;
      if (n == 1) {
        threshold = detector_.Find(groups[g][0])->threshold;
      } else {
        std::fill(combined.votes.begin(), combined.votes.end(), 0.0f);
        for (size_t k = 0; k < n; ++k) {
          const ObjectModel& m = *detector_.Find(groups[g][k]);
          const std::vector<float>& v = (*found)[next + k].votes.votes;
          const double self = m.self_vote > 0 ? m.self_vote : 1;
          const double divisor =
              combination_ == SetCombination::kMean ? self * static_cast<double>(n) : self;
          const float w = static_cast<float>(1.0 / divisor);
          for (size_t i = 0; i < combined.votes.size() && i < v.size(); ++i) {
            combined.votes[i] += w * v[i];
          }
          threshold += m.threshold / divisor;
        }
      }
      next += n;
      const Hypothesis h = Strongest(combined);
      if (h.score > r.strongest.score) {
        r.strongest = h;
        r.votes = std::move(combined);
        r.threshold = threshold;
        r.group = static_cast<int>(g);
      }
    }
  }
  return out;
}

}  // namespace seekmap::vision
