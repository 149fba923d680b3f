#include "drivers/sim/object_views.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <utility>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "core/common/rigid2.h"

namespace seekmap::drivers::sim {
namespace {

// The KO8 calibration board: 2.2 cm squares, 5 x 4 inner corners.
constexpr double kSquareM = 0.022;
const cv::Size kBoardCorners(5, 4);
// A nominal focal length for the 640x480 photographs. The bearing and the
// scale at the object (pixels per metre = focal / depth) hardly depend on
// it: a wrong focal length scales the recovered depths with it.
constexpr double kNominalFocalPx = 600.0;

struct Calibrated {
  double bearing_rad;    // from the object to the camera, board frame
  double elevation_rad;  // camera above the board plane, seen from the object
  double px_per_m;       // at the object's base
};

// The camera's pose from the board, and where the object's base (the mask's
// lowest pixels) meets the board plane; nullopt when the board is not found.
std::optional<Calibrated> Calibrate(const cv::Mat& grey, const cv::Mat& mask) {
  std::vector<cv::Point2f> corners;
  if (!cv::findChessboardCorners(grey, kBoardCorners, corners,
                                 cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE)) {
    return std::nullopt;
  }
  std::vector<cv::Point3f> board;
  for (int r = 0; r < kBoardCorners.height; ++r) {
    for (int c = 0; c < kBoardCorners.width; ++c) {
      board.emplace_back(static_cast<float>(c * kSquareM), static_cast<float>(r * kSquareM), 0.f);
    }
  }
  const cv::Matx33d k(kNominalFocalPx, 0, grey.cols / 2.0, 0, kNominalFocalPx, grey.rows / 2.0, 0,
                      0, 1);
  cv::Mat rvec, tvec;
  if (!cv::solvePnP(board, corners, k, cv::Mat(), rvec, tvec)) return std::nullopt;
  cv::Matx33d r;
  cv::Rodrigues(rvec, r);
  const cv::Vec3d t(tvec.at<double>(0), tvec.at<double>(1), tvec.at<double>(2));
  const cv::Vec3d centre = -(r.t() * t);  // camera centre, board frame
  // The object's base: the mean column of the mask's lowest rows.
  int bottom = -1;
  for (int y = mask.rows - 1; y >= 0 && bottom < 0; --y) {
    if (cv::countNonZero(mask.row(y)) > 0) bottom = y;
  }
  if (bottom < 0) return std::nullopt;
  double sum_x = 0.0, count = 0.0;
  for (int y = std::max(0, bottom - 4); y <= bottom; ++y) {
    const uint8_t* row = mask.ptr<uint8_t>(y);
    for (int x = 0; x < mask.cols; ++x) {
      if (row[x] != 0) {
        sum_x += x;
        count += 1.0;
      }
    }
  }
  const cv::Vec3d ray_cam((sum_x / count - k(0, 2)) / kNominalFocalPx,
                          (bottom - k(1, 2)) / kNominalFocalPx, 1.0);
  const cv::Vec3d ray = r.t() * ray_cam;  // board frame
  if (std::abs(ray[2]) < 1e-9) return std::nullopt;
  const double s = -centre[2] / ray[2];
  if (s <= 0.0) return std::nullopt;
  const cv::Vec3d base = centre + s * ray;
  const cv::Vec3d to_camera = centre - base;
  const double horizontal = std::hypot(to_camera[0], to_camera[1]);
  const double depth = (r * base + t)[2];
  if (depth <= 0.0) return std::nullopt;
  // The board's z axis points away from the camera's side: height above it
  // is -z.
  return Calibrated{std::atan2(to_camera[1], to_camera[0]), std::atan2(-to_camera[2], horizontal),
                    kNominalFocalPx / depth};
}

}  // namespace

const ObjectView& ObjectViews::Closest(double azimuth_rad) const {
  const ObjectView* best = &views.front();
  double best_d = std::abs(NormalizeAngle(azimuth_rad - best->azimuth_rad));
  for (const ObjectView& v : views) {
    const double d = std::abs(NormalizeAngle(azimuth_rad - v.azimuth_rad));
    if (d < best_d) {
      best_d = d;
      best = &v;
    }
  }
  return *best;
}

absl::StatusOr<ObjectViews> LoadObjectViews(const std::string& dir, const std::string& name) {
  namespace fs = std::filesystem;
  const std::string info_path = (fs::path(dir) / (name + ".info")).string();
  std::ifstream info(info_path);
  if (!info) return absl::NotFoundError(absl::StrCat(info_path, ": object info not found"));
  ObjectViews out;
  out.name = name;
  double position_cm[3], size_cm[3];
  if (!(info >> position_cm[0] >> position_cm[1] >> position_cm[2] >> size_cm[0] >> size_cm[1] >>
        size_cm[2]) ||
      !(size_cm[0] > 0 && size_cm[1] > 0 && size_cm[2] > 0)) {
    return absl::InvalidArgumentError(
        absl::StrCat(info_path, ": expected two lines [x y z] and [w l h] in cm, w l h > 0"));
  }
  out.width_m = size_cm[0] / 100.0;
  out.length_m = size_cm[1] / 100.0;
  out.height_m = size_cm[2] / 100.0;

  std::vector<std::string> photos;
  std::error_code error;
  for (const auto& entry : fs::directory_iterator(dir, error)) {
    const std::string file = entry.path().filename().string();
    if (file.rfind(name + "_", 0) == 0 && entry.path().extension() == ".jpg") {
      photos.push_back(entry.path().string());
    }
  }
  if (photos.empty()) {
    return absl::NotFoundError(absl::StrCat(dir, ": no photographs ", name, "_NNN.jpg"));
  }
  std::sort(photos.begin(), photos.end());
  std::vector<double> bearings;
  for (const std::string& photo : photos) {
    const std::string mask_path = photo.substr(0, photo.size() - 4) + "_mask.png";
    const cv::Mat bgr = cv::imread(photo, cv::IMREAD_COLOR);
    const cv::Mat mask = cv::imread(mask_path, cv::IMREAD_GRAYSCALE);
    if (bgr.empty()) return absl::InvalidArgumentError(absl::StrCat(photo, ": cannot decode"));
    if (mask.empty() || mask.size() != bgr.size()) {
      return absl::InvalidArgumentError(
          absl::StrCat(mask_path, ": missing, unreadable or not the photograph's size"));
    }
    cv::Mat grey;
    cv::cvtColor(bgr, grey, cv::COLOR_BGR2GRAY);
    const cv::Mat binary = mask > 127;
    const std::optional<Calibrated> c = Calibrate(grey, binary);
    const cv::Rect box = cv::boundingRect(binary);
    if (!c.has_value() || box.area() == 0) {
      ++out.views_skipped;
      continue;
    }
    ObjectView view;
    std::vector<cv::Mat> channels;
    cv::split(bgr(box), channels);
    channels.push_back(binary(box).clone());
    cv::merge(channels, view.bgra);
    view.width_m = box.width / c->px_per_m;
    view.height_m = box.height / c->px_per_m;
    view.azimuth_rad = c->bearing_rad;
    view.elevation_rad = c->elevation_rad;
    view.file = photo;
    bearings.push_back(c->bearing_rad);
    out.views.push_back(std::move(view));
  }
  if (out.views.empty()) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "%s: no view of %s could be calibrated (calibration board of %dx%d inner corners not "
        "found in %d photographs)",
        dir, name, kBoardCorners.width, kBoardCorners.height, out.views_skipped));
  }
  // The front: the circular mean of the bearings.
  double sx = 0.0, sy = 0.0;
  for (double b : bearings) {
    sx += std::cos(b);
    sy += std::sin(b);
  }
  const double front = std::atan2(sy, sx);
  for (ObjectView& v : out.views) v.azimuth_rad = NormalizeAngle(v.azimuth_rad - front);
  return out;
}

}  // namespace seekmap::drivers::sim
