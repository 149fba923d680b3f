#include "tools/eval/baselines.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <opencv2/calib3d.hpp>
#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "absl/strings/str_cat.h"

namespace seekmap::eval {
namespace {

absl::Status CheckObject(const BaselineObject& object) {
  if (object.image.empty() || object.image.type() != CV_8UC3) {
    return absl::InvalidArgumentError(
        absl::StrCat("object '", object.name, "': image must be a non-empty BGR 8UC3 image"));
  }
  if (object.mask.empty() || object.mask.type() != CV_8UC1) {
    return absl::InvalidArgumentError(
        absl::StrCat("object '", object.name, "': mask must be a non-empty 8UC1 image"));
  }
  if (object.mask.size() != object.image.size()) {
    return absl::InvalidArgumentError(absl::StrCat(
        "object '", object.name, "': mask is ", object.mask.cols, "x", object.mask.rows,
        " but the image is ", object.image.cols, "x", object.image.rows));
  }
  if (cv::countNonZero(object.mask) == 0) {
    return absl::InvalidArgumentError(absl::StrCat("object '", object.name, "': mask is empty"));
  }
  return absl::OkStatus();
}

absl::Status CheckScene(const cv::Mat& scene) {
  if (scene.empty() || scene.type() != CV_8UC3) {
    return absl::InvalidArgumentError("scene must be a non-empty BGR 8UC3 image");
  }
  return absl::OkStatus();
}

absl::Status UnknownObject(const std::string& name) {
  return absl::NotFoundError(absl::StrCat("no object named '", name, "' was added"));
}

// Shared bookkeeping: objects by name, a duplicate is an error.
template <typename Model>
class NamedModels {
 public:
  absl::Status Add(const std::string& name, Model model) {
    if (!models_.emplace(name, std::move(model)).second) {
      return absl::InvalidArgumentError(absl::StrCat("object '", name, "' was already added"));
    }
    return absl::OkStatus();
  }
  const Model* Find(const std::string& name) const {
    const auto it = models_.find(name);
    return it == models_.end() ? nullptr : &it->second;
  }

 private:
  std::map<std::string, Model> models_;
};

// Mask centroid in mask pixels.
cv::Point2d MaskCentre(const cv::Mat& mask) {
  const cv::Moments m = cv::moments(mask, true);
  return {m.m10 / m.m00, m.m01 / m.m00};
}

class BackprojectDetector : public BaselineDetector {
 public:
  absl::Status AddObject(const BaselineObject& object) override {
    if (absl::Status s = CheckObject(object); !s.ok()) return s;
    Model model;
    cv::Mat hsv;
    cv::cvtColor(object.image, hsv, cv::COLOR_BGR2HSV);
    const int channels[] = {0, 1};
    const int bins[] = {30, 32};
    const float hue_range[] = {0, 180};
    const float sat_range[] = {0, 256};
    const float* ranges[] = {hue_range, sat_range};
    cv::calcHist(&hsv, 1, channels, object.mask, model.histogram, 2, bins, ranges);
    cv::normalize(model.histogram, model.histogram, 0, 255, cv::NORM_MINMAX);
    model.window = cv::boundingRect(object.mask).size();
    return models_.Add(object.name, std::move(model));
  }

  absl::StatusOr<BaselineHypothesis> Strongest(const cv::Mat& scene_bgr,
                                               const std::string& name) override {
    if (absl::Status s = CheckScene(scene_bgr); !s.ok()) return s;
    const Model* model = models_.Find(name);
    if (model == nullptr) return UnknownObject(name);
    cv::Mat hsv, back;
    cv::cvtColor(scene_bgr, hsv, cv::COLOR_BGR2HSV);
    const int channels[] = {0, 1};
    const float hue_range[] = {0, 180};
    const float sat_range[] = {0, 256};
    const float* ranges[] = {hue_range, sat_range};
    cv::calcBackProject(&hsv, 1, channels, model->histogram, back, ranges);
    cv::Mat sum;
    back.convertTo(sum, CV_32F);
    const cv::Size window(std::clamp(model->window.width, 1, scene_bgr.cols) | 1,
                          std::clamp(model->window.height, 1, scene_bgr.rows) | 1);
    cv::blur(sum, sum, window, {-1, -1}, cv::BORDER_CONSTANT);
    double max_value = 0.0;
    cv::Point max_loc;
    cv::minMaxLoc(sum, nullptr, &max_value, nullptr, &max_loc);
    return BaselineHypothesis{static_cast<double>(max_loc.x), static_cast<double>(max_loc.y),
                              max_value / 255.0};
  }

 private:
  struct Model {
    cv::Mat histogram;
    cv::Size window;
  };
  NamedModels<Model> models_;
};

class SiftDetector : public BaselineDetector {
 public:
  SiftDetector() : sift_(cv::SIFT::create()), matcher_(cv::NORM_L2) {}

  absl::Status AddObject(const BaselineObject& object) override {
    if (absl::Status s = CheckObject(object); !s.ok()) return s;
    Model model;
    cv::Mat grey;
    cv::cvtColor(object.image, grey, cv::COLOR_BGR2GRAY);
    sift_->detectAndCompute(grey, object.mask, model.keypoints, model.descriptors);
    if (model.keypoints.empty()) {
      return absl::InvalidArgumentError(
          absl::StrCat("object '", object.name, "': no SIFT keypoint inside the mask"));
    }
    model.centre = MaskCentre(object.mask);
    const cv::Rect box = cv::boundingRect(object.mask);
    model.radius = 0.5 * std::hypot(box.width, box.height);
    return models_.Add(object.name, std::move(model));
  }

  absl::StatusOr<BaselineHypothesis> Strongest(const cv::Mat& scene_bgr,
                                               const std::string& name) override {
    if (absl::Status s = CheckScene(scene_bgr); !s.ok()) return s;
    const Model* model = models_.Find(name);
    if (model == nullptr) return UnknownObject(name);
    cv::Mat grey, descriptors;
    std::vector<cv::KeyPoint> keypoints;
    cv::cvtColor(scene_bgr, grey, cv::COLOR_BGR2GRAY);
    sift_->detectAndCompute(grey, cv::noArray(), keypoints, descriptors);
    if (keypoints.size() < 2) return absl::NotFoundError("sift: fewer than 2 scene keypoints");
    std::vector<std::vector<cv::DMatch>> knn;
    matcher_.knnMatch(model->descriptors, descriptors, knn, 2);
    std::vector<cv::Point2f> object_points, scene_points;
    for (const auto& m : knn) {
      if (m.size() == 2 && m[0].distance < 0.8f * m[1].distance) {
        object_points.push_back(model->keypoints[m[0].queryIdx].pt);
        scene_points.push_back(keypoints[m[0].trainIdx].pt);
      }
    }
    if (scene_points.empty()) return absl::NotFoundError("sift: no match passes the ratio test");
    if (scene_points.size() >= 4) {
      cv::Mat inliers;
      const cv::Mat h = cv::findHomography(object_points, scene_points, cv::RANSAC, 5.0, inliers);
      const int inlier_count = h.empty() ? 0 : cv::countNonZero(inliers);
      if (!h.empty() && inlier_count >= 4) {
        std::vector<cv::Point2f> centre = {cv::Point2f(model->centre)}, projected;
        cv::perspectiveTransform(centre, projected, h);
        const cv::Point2f p = projected[0];
        if (std::isfinite(p.x) && std::isfinite(p.y) && p.x >= 0 && p.y >= 0 &&
            p.x < scene_bgr.cols && p.y < scene_bgr.rows) {
          return BaselineHypothesis{p.x, p.y, static_cast<double>(inlier_count)};
        }
      }
    }
    // Densest cluster: the matched scene point with the most matched points
    // within the object's half diagonal; their mean.
    const double r2 = model->radius * model->radius;
    size_t best = 0;
    int best_count = -1;
    for (size_t i = 0; i < scene_points.size(); ++i) {
      int count = 0;
      for (const cv::Point2f& q : scene_points) {
        const double dx = q.x - scene_points[i].x, dy = q.y - scene_points[i].y;
        count += dx * dx + dy * dy <= r2;
      }
      if (count > best_count) {
        best_count = count;
        best = i;
      }
    }
    double sx = 0, sy = 0;
    int n = 0;
    for (const cv::Point2f& q : scene_points) {
      const double dx = q.x - scene_points[best].x, dy = q.y - scene_points[best].y;
      if (dx * dx + dy * dy <= r2) {
        sx += q.x;
        sy += q.y;
        ++n;
      }
    }
    return BaselineHypothesis{sx / n, sy / n, static_cast<double>(n)};
  }

 private:
  struct Model {
    std::vector<cv::KeyPoint> keypoints;
    cv::Mat descriptors;
    cv::Point2d centre;
    double radius = 0;
  };
  cv::Ptr<cv::SIFT> sift_;
  cv::BFMatcher matcher_;
  NamedModels<Model> models_;
};

class TemplateDetector : public BaselineDetector {
 public:
  absl::Status AddObject(const BaselineObject& object) override {
    if (absl::Status s = CheckObject(object); !s.ok()) return s;
    const cv::Rect box = cv::boundingRect(object.mask);
    Model model;
    model.image = object.image(box).clone();
    model.mask = (object.mask(box) > 0);
    return models_.Add(object.name, std::move(model));
  }

  absl::StatusOr<BaselineHypothesis> Strongest(const cv::Mat& scene_bgr,
                                               const std::string& name) override {
    if (absl::Status s = CheckScene(scene_bgr); !s.ok()) return s;
    const Model* model = models_.Find(name);
    if (model == nullptr) return UnknownObject(name);
    BaselineHypothesis best;
    bool found = false;
    for (int step = 0; step <= 10; ++step) {
      const double scale = 0.5 + 0.1 * step;
      const cv::Size size(static_cast<int>(std::lround(model->image.cols * scale)),
                          static_cast<int>(std::lround(model->image.rows * scale)));
      if (size.width < 4 || size.height < 4 || size.width > scene_bgr.cols ||
          size.height > scene_bgr.rows) {
        continue;
      }
      cv::Mat templ, mask;
      cv::resize(model->image, templ, size, 0, 0, cv::INTER_AREA);
      cv::resize(model->mask, mask, size, 0, 0, cv::INTER_NEAREST);
      if (cv::countNonZero(mask) == 0) continue;
      cv::Mat result;
      cv::matchTemplate(scene_bgr, templ, result, cv::TM_CCOEFF_NORMED, mask);
      // Flat scene regions give 0/0: not a match.
      cv::patchNaNs(result, -1.0);
      cv::threshold(result, result, 1.0, 1.0, cv::THRESH_TRUNC);
      double max_value = 0.0;
      cv::Point max_loc;
      cv::minMaxLoc(result, nullptr, &max_value, nullptr, &max_loc);
      if (!found || max_value > best.score) {
        const cv::Point2d centre = MaskCentre(mask);
        best = {max_loc.x + centre.x, max_loc.y + centre.y, max_value};
        found = true;
      }
    }
    if (!found) return absl::NotFoundError("template: the object is larger than the scene");
    return best;
  }

 private:
  struct Model {
    cv::Mat image, mask;
  };
  NamedModels<Model> models_;
};

}  // namespace

absl::StatusOr<std::unique_ptr<BaselineDetector>> CreateBaselineDetector(
    const std::string& method) {
  if (method == "backproject") return std::make_unique<BackprojectDetector>();
  if (method == "sift") return std::make_unique<SiftDetector>();
  if (method == "template") return std::make_unique<TemplateDetector>();
  return absl::NotFoundError(
      absl::StrCat("unknown baseline method '", method, "' (known: backproject, sift, template)"));
}

}  // namespace seekmap::eval
