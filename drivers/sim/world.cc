#include "drivers/sim/world.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <utility>
#include <vector>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "core/common/check.h"

namespace seekmap::drivers::sim {
namespace {

// docs/datasets.md section 3: grey >= 250 is free.
constexpr int kFreeGreyMin = 250;

}  // namespace

World::World(std::string name, int width_cells, int height_cells, double resolution_m,
             std::vector<uint8_t> occupied)
    : name_(std::move(name)),
      width_(width_cells),
      height_(height_cells),
      resolution_m_(resolution_m),
      occupied_(std::move(occupied)) {
  SEEKMAP_CHECK(width_ > 0 && height_ > 0 && resolution_m_ > 0.0 &&
                    occupied_.size() == static_cast<size_t>(width_) * height_,
                "World: bad grid %d x %d, resolution %g, %zu cells", width_, height_, resolution_m_,
                occupied_.size());
  // Distance transform over the grid padded by one occupied cell on each
  // side (outside is occupied); zero pixels are the obstacles.
  cv::Mat free_mask(height_ + 2, width_ + 2, CV_8U, cv::Scalar(0));
  for (int cy = 0; cy < height_; ++cy) {
    for (int cx = 0; cx < width_; ++cx) {
      if (occupied_[Index(cx, cy)] == 0) free_mask.at<uint8_t>(cy + 1, cx + 1) = 255;
    }
  }
  cv::Mat distance;
  cv::distanceTransform(free_mask, distance, cv::DIST_L2, cv::DIST_MASK_PRECISE, CV_32F);
  clearance_m_.assign(occupied_.size(), 0.0f);
  for (int cy = 0; cy < height_; ++cy) {
    for (int cx = 0; cx < width_; ++cx) {
      const float d = distance.at<float>(cy + 1, cx + 1);
      if (d > 0.0f) {
        clearance_m_[Index(cx, cy)] = static_cast<float>((d - 0.5) * resolution_m_);
      }
    }
  }
}

absl::StatusOr<World> World::FromImage(const std::string& path, double resolution_m) {
  if (!std::isfinite(resolution_m) || resolution_m <= 0.0) {
    return absl::InvalidArgumentError(absl::StrCat(
        path, ": resolution_m must be a positive number of metres per pixel, got ", resolution_m));
  }
  std::error_code error;
  if (!std::filesystem::exists(path, error)) {
    return absl::NotFoundError(absl::StrCat(path, ": floor plan not found"));
  }
  if (!std::filesystem::is_regular_file(path, error)) {
    return absl::InvalidArgumentError(absl::StrCat(path, ": floor plan is not a regular file"));
  }
  cv::Mat image;
  try {
    image = cv::imread(path, cv::IMREAD_GRAYSCALE);
  } catch (const cv::Exception& e) {
    return absl::InvalidArgumentError(
        absl::StrCat(path, ": cannot decode floor plan image: ", e.what()));
  }
  if (image.empty() || image.type() != CV_8U) {
    return absl::InvalidArgumentError(
        absl::StrCat(path, ": cannot decode floor plan image (PNG/PGM expected)"));
  }
  const int width = image.cols;
  const int height = image.rows;
  std::vector<uint8_t> occupied(static_cast<size_t>(width) * height);
  for (int row = 0; row < height; ++row) {
    const uint8_t* pixels = image.ptr<uint8_t>(row);
    const int cy = height - 1 - row;
    for (int cx = 0; cx < width; ++cx) {
      occupied[static_cast<size_t>(cy) * width + cx] = pixels[cx] >= kFreeGreyMin ? 0 : 1;
    }
  }
  return World(std::filesystem::path(path).stem().string(), width, height, resolution_m,
               std::move(occupied));
}

namespace {

constexpr double kFlatResolutionM = 0.05;
constexpr double kFlatWidthM = 10.0;
constexpr double kFlatHeightM = 8.0;

struct Rect {
  double x0, y0, x1, y1;  // metres
};

// Walls and furniture of the built-in flat (see BuiltInFlat), metres.
// Rooms: bottom row y in [0.1, 3.3] kitchen | bathroom | office; hall y in
// [3.4, 5.0]; top row y in [5.1, 7.9] living room | bedroom.
constexpr Rect kFlatWalls[] = {
    // Outer walls.
    {0.0, 0.0, 10.0, 0.1},
    {0.0, 7.9, 10.0, 8.0},
    {0.0, 0.0, 0.1, 8.0},
    {9.9, 0.0, 10.0, 8.0},
    // Wall between the bottom row and the hall, with doorways at
    // x [2.8, 3.7] (kitchen, 0.9 m), [4.8, 5.6] (bathroom, 0.8 m),
    // [7.0, 7.9] (office, 0.9 m).
    {0.0, 3.3, 2.8, 3.4},
    {3.7, 3.3, 4.8, 3.4},
    {5.6, 3.3, 7.0, 3.4},
    {7.9, 3.3, 10.0, 3.4},
    // Wall between the hall and the top row, with doorways at x [2.0, 2.9]
    // (living room, 0.9 m) and [8.5, 9.3] (bedroom, 0.8 m).
    {0.0, 5.0, 2.0, 5.1},
    {2.9, 5.0, 8.5, 5.1},
    {9.3, 5.0, 10.0, 5.1},
    // Room dividers.
    {4.0, 0.0, 4.1, 3.4},  // kitchen | bathroom
    {6.4, 0.0, 6.5, 3.4},  // bathroom | office
    {6.0, 5.0, 6.1, 8.0},  // living room | bedroom
};

// Furniture of the built-in flat: name, extent (metres), height (metres).
struct FlatFurniture {
  const char* name;
  Rect extent;
  double height_m;
};
constexpr FlatFurniture kFlatFurniture[] = {
    {"kitchen counter", {0.1, 0.1, 2.5, 0.7}, 0.9},
    {"kitchen table", {1.2, 1.6, 2.2, 2.4}, 0.75},
    {"bathtub", {5.6, 0.1, 6.4, 1.8}, 0.6},
    {"wash basin", {4.1, 0.1, 4.6, 0.6}, 0.85},
    {"desk", {8.4, 0.1, 9.9, 0.8}, 0.75},
    {"shelf", {6.5, 1.5, 6.9, 3.0}, 1.8},
    {"sofa", {1.0, 7.0, 3.0, 7.9}, 0.8},
    {"coffee table", {1.5, 6.0, 2.5, 6.5}, 0.45},
    {"cabinet", {4.8, 7.4, 6.0, 7.9}, 1.0},
    {"bed", {7.0, 5.9, 8.6, 7.9}, 0.55},
    {"wardrobe", {9.3, 6.5, 9.9, 7.9}, 2.0},
    {"shoe cabinet", {9.5, 3.4, 9.9, 4.4}, 1.0},
};

// Sets the cells of the rectangle [x0, x1) x [y0, y1) (metres, rounded to
// cell boundaries, clipped to the grid) to `value`.
void Rasterise(double x0, double y0, double x1, double y1, double resolution_m, int width,
               int height, std::vector<uint8_t>* occupied, uint8_t value = 1) {
  const int cx0 = static_cast<int>(std::lround(x0 / resolution_m));
  const int cx1 = static_cast<int>(std::lround(x1 / resolution_m));
  const int cy0 = static_cast<int>(std::lround(y0 / resolution_m));
  const int cy1 = static_cast<int>(std::lround(y1 / resolution_m));
  for (int cy = std::max(cy0, 0); cy < std::min(cy1, height); ++cy) {
    for (int cx = std::max(cx0, 0); cx < std::min(cx1, width); ++cx) {
      (*occupied)[static_cast<size_t>(cy) * width + cx] = value;
    }
  }
}

}  // namespace

World World::BuiltInFlat() {
  const int width = static_cast<int>(std::lround(kFlatWidthM / kFlatResolutionM));
  const int height = static_cast<int>(std::lround(kFlatHeightM / kFlatResolutionM));
  std::vector<uint8_t> occupied(static_cast<size_t>(width) * height, 0);
  for (const Rect& r : kFlatWalls) {
    Rasterise(r.x0, r.y0, r.x1, r.y1, kFlatResolutionM, width, height, &occupied);
  }
  for (const FlatFurniture& f : kFlatFurniture) {
    Rasterise(f.extent.x0, f.extent.y0, f.extent.x1, f.extent.y1, kFlatResolutionM, width, height,
              &occupied);
  }
  return World("built-in flat", width, height, kFlatResolutionM, std::move(occupied));
}

std::vector<Furniture> World::BuiltInFlatFurniture() {
  std::vector<Furniture> out;
  for (const FlatFurniture& f : kFlatFurniture) {
    out.push_back({f.name, f.extent.x0, f.extent.y0, f.extent.x1, f.extent.y1, f.height_m});
  }
  return out;
}

World World::Furnished(const std::vector<Furniture>& furniture) const {
  std::vector<uint8_t> occupied = occupied_;
  for (const Furniture& f : furniture) {
    Rasterise(f.x0_m, f.y0_m, f.x1_m, f.y1_m, resolution_m_, width_, height_, &occupied);
  }
  return World(name_, width_, height_, resolution_m_, std::move(occupied));
}

World World::Without(const std::vector<Furniture>& furniture) const {
  std::vector<uint8_t> occupied = occupied_;
  for (const Furniture& f : furniture) {
    Rasterise(f.x0_m, f.y0_m, f.x1_m, f.y1_m, resolution_m_, width_, height_, &occupied, 0);
  }
  return World(name_, width_, height_, resolution_m_, std::move(occupied));
}

std::vector<Place> World::BuiltInFlatPlaces() {
  return {{"hall", 5.0, 4.2},   {"kitchen", 3.2, 1.5},     {"bathroom", 5.0, 2.0},
          {"office", 8.0, 2.0}, {"living room", 3.5, 6.5}, {"bedroom", 9.2, 5.6}};
}

int World::CellX(double x_m) const { return static_cast<int>(std::floor(x_m / resolution_m_)); }
int World::CellY(double y_m) const { return static_cast<int>(std::floor(y_m / resolution_m_)); }

double World::CastRay(double x_m, double y_m, double angle_rad, double max_range_m) const {
  return internal::Traverse(*this, x_m, y_m, angle_rad, max_range_m, [](int, int) {});
}

}  // namespace seekmap::drivers::sim
