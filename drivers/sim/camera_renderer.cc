#include "drivers/sim/camera_renderer.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>
#include <utility>

#include "core/common/rigid2.h"

namespace seekmap::drivers::sim {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

uint64_t Mix(uint64_t z) {
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}
uint64_t Hash3(int64_t a, int64_t b, int64_t c) {
  return Mix(Mix(Mix(static_cast<uint64_t>(a) + 0x9e3779b97f4a7c15ULL) + static_cast<uint64_t>(b)) +
             static_cast<uint64_t>(c));
}

struct Vec3 {
  double x, y, z;
};

// A flat colour per tile when there are no photographs.
cv::Vec3b TileColour(uint64_t h) {
  return cv::Vec3b(static_cast<uint8_t>(80 + h % 150), static_cast<uint8_t>(80 + (h >> 8) % 150),
                   static_cast<uint8_t>(80 + (h >> 16) % 150));
}

cv::Vec3b Shade(cv::Vec3b c, double f) {
  return cv::Vec3b(cv::saturate_cast<uint8_t>(c[0] * f), cv::saturate_cast<uint8_t>(c[1] * f),
                   cv::saturate_cast<uint8_t>(c[2] * f));
}

// Texture lookup at normalised (u, v) (wrapped to [0, 1)), bilinear.
cv::Vec3b Sample(const cv::Mat& tex, double u, double v) {
  u -= std::floor(u);
  v -= std::floor(v);
  const double fx = std::clamp(u * tex.cols - 0.5, 0.0, tex.cols - 1.0);
  const double fy = std::clamp(v * tex.rows - 0.5, 0.0, tex.rows - 1.0);
  const int x0 = static_cast<int>(fx), y0 = static_cast<int>(fy);
  const int x1 = std::min(x0 + 1, tex.cols - 1), y1 = std::min(y0 + 1, tex.rows - 1);
  const double ax = fx - x0, ay = fy - y0;
  const cv::Vec3b a = tex.at<cv::Vec3b>(y0, x0), b = tex.at<cv::Vec3b>(y0, x1);
  const cv::Vec3b c = tex.at<cv::Vec3b>(y1, x0), d = tex.at<cv::Vec3b>(y1, x1);
  cv::Vec3b out;
  for (int k = 0; k < 3; ++k) {
    const double top = a[k] * (1 - ax) + b[k] * ax;
    const double bottom = c[k] * (1 - ax) + d[k] * ax;
    out[k] = static_cast<uint8_t>(top * (1 - ay) + bottom * ay + 0.5);
  }
  return out;
}

// Bilinear colour and nearest alpha of a BGRA crop at pixel coordinates.
bool SampleObject(const cv::Mat& bgra, double px, double py, cv::Vec3b* out) {
  const int xi = static_cast<int>(px), yi = static_cast<int>(py);
  if (xi < 0 || yi < 0 || xi >= bgra.cols || yi >= bgra.rows) return false;
  if (bgra.at<cv::Vec4b>(yi, xi)[3] == 0) return false;
  const double fx = std::clamp(px - 0.5, 0.0, bgra.cols - 1.0);
  const double fy = std::clamp(py - 0.5, 0.0, bgra.rows - 1.0);
  const int x0 = static_cast<int>(fx), y0 = static_cast<int>(fy);
  const int x1 = std::min(x0 + 1, bgra.cols - 1), y1 = std::min(y0 + 1, bgra.rows - 1);
  const double ax = fx - x0, ay = fy - y0;
  const cv::Vec4b a = bgra.at<cv::Vec4b>(y0, x0), b = bgra.at<cv::Vec4b>(y0, x1);
  const cv::Vec4b c = bgra.at<cv::Vec4b>(y1, x0), d = bgra.at<cv::Vec4b>(y1, x1);
  for (int k = 0; k < 3; ++k) {
    const double top = a[k] * (1 - ax) + b[k] * ax;
    const double bottom = c[k] * (1 - ax) + d[k] * ax;
    (*out)[k] = cv::saturate_cast<uint8_t>(top * (1 - ay) + bottom * ay);
  }
  return true;
}

}  // namespace

CameraRenderer::CameraRenderer(const World& world, std::vector<Furniture> furniture,
                               std::vector<PlacedObject> objects, std::vector<cv::Mat> textures,
                               const CameraRendererOptions& options)
    : walls_(world.Without(furniture)),
      furniture_(std::move(furniture)),
      objects_(std::move(objects)),
      textures_(std::move(textures)),
      options_(options) {}

cv::Mat CameraRenderer::Render(const CameraView& view, cv::Mat* object_ids,
                               int hidden_object) const {
  const int w = view.width_px, h = view.height_px;
  cv::Mat image(h, w, CV_8UC3);
  if (object_ids != nullptr) *object_ids = cv::Mat(h, w, CV_8U, cv::Scalar(0));
  const double focal = (w / 2.0) / std::tan(view.horizontal_fov_rad / 2.0);
  const double cx = w / 2.0, cy = h / 2.0;
  const double cp = std::cos(view.yaw_rad), sp = std::sin(view.yaw_rad);
  const double ct = std::cos(view.tilt_rad), st = std::sin(view.tilt_rad);
  const Vec3 forward{cp * ct, sp * ct, st};
  const Vec3 right{sp, -cp, 0.0};
  const Vec3 down{cp * st, sp * st, -ct};
  auto ray = [&](double u, double v) {
    const double a = (u - cx) / focal, b = (v - cy) / focal;
    Vec3 d{forward.x + a * right.x + b * down.x, forward.y + a * right.y + b * down.y,
           forward.z + a * right.z + b * down.z};
    const double n = std::sqrt(d.x * d.x + d.y * d.y + d.z * d.z);
    return Vec3{d.x / n, d.y / n, d.z / n};
  };

  // The horizontal directions the image spans (around the yaw), from its
  // border, and the wall hits cast once per bin of half a pixel's angle.
  double lo = kInf, hi = -kInf;
  auto extend = [&](double u, double v) {
    const Vec3 d = ray(u, v);
    if (std::hypot(d.x, d.y) < 1e-9) return;
    const double a = NormalizeAngle(std::atan2(d.y, d.x) - view.yaw_rad);
    lo = std::min(lo, a);
    hi = std::max(hi, a);
  };
  for (int u = 0; u <= w; u += 8) {
    extend(u, 0);
    extend(u, h);
  }
  for (int v = 0; v <= h; v += 8) {
    extend(0, v);
    extend(w, v);
  }
  // Looking up or down steeply the image may span every direction.
  if (!(hi > lo) || hi - lo > 0.9 * M_PI || std::abs(view.tilt_rad) > 1.2) {
    lo = -M_PI;
    hi = M_PI;
  }
  const double pixel_angle = view.horizontal_fov_rad / w;
  const int bins = std::clamp(static_cast<int>((hi - lo) / (0.5 * pixel_angle)) + 2, 16, 16384);
  const double bin_width = (hi - lo) / (bins - 1);
  struct WallHit {
    double range;  // horizontal distance
    double along;  // coordinate along the wall face (texture u)
    bool x_face;   // the face is perpendicular to x
    uint64_t tile_key;
  };
  std::vector<WallHit> hits(bins);
  const double res = walls_.resolution_m();
  for (int i = 0; i < bins; ++i) {
    const double a = view.yaw_rad + lo + i * bin_width;
    const double dx = std::cos(a), dy = std::sin(a);
    const double r = walls_.CastRay(view.x_m, view.y_m, a, options_.max_range_m);
    const double px = view.x_m + r * dx, py = view.y_m + r * dy;
    const double ex = std::abs(px / res - std::round(px / res));
    const double ey = std::abs(py / res - std::round(py / res));
    WallHit& hit = hits[i];
    hit.range = r;
    hit.x_face = ex < ey;
    hit.along = hit.x_face ? py : px;
    const int64_t line = std::llround((hit.x_face ? px : py) / res);
    const int64_t tile = static_cast<int64_t>(std::floor(hit.along / options_.wall_tile_width_m));
    // Opposite faces of one wall differ by the side the ray came from.
    const int side = hit.x_face ? (dx > 0 ? 1 : 2) : (dy > 0 ? 3 : 4);
    hit.tile_key = Hash3(line, tile, side);
  }

  // Per object: the view photographed nearest to the camera's bearing, and
  // its billboard's plane (normal towards the camera, tangent to its right).
  struct Billboard {
    int index;  // into objects_
    const ObjectView* view;
    double x, y, z, nx, ny, tx, ty;
  };
  std::vector<Billboard> boards;
  for (size_t index = 0; index < objects_.size(); ++index) {
    const PlacedObject& o = objects_[index];
    if (o.views == nullptr || o.views->views.empty()) continue;
    if (static_cast<int>(index) == hidden_object) continue;
    const double bx = view.x_m - o.x_m, by = view.y_m - o.y_m;
    const double d = std::hypot(bx, by);
    if (d < 1e-6) continue;
    const double bearing = std::atan2(by, bx);
    Billboard b;
    b.index = static_cast<int>(index);
    b.view = &o.views->Closest(NormalizeAngle(bearing - o.yaw_rad));
    b.x = o.x_m;
    b.y = o.y_m;
    b.z = o.z_m;
    b.nx = bx / d;
    b.ny = by / d;
    b.tx = -b.ny;
    b.ty = b.nx;
    boards.push_back(b);
  }

  const double wall_h = options_.wall_height_m;
  const cv::Vec3b ceiling(228, 230, 232);
  for (int v = 0; v < h; ++v) {
    cv::Vec3b* row = image.ptr<cv::Vec3b>(v);
    uint8_t* ids = object_ids != nullptr ? object_ids->ptr<uint8_t>(v) : nullptr;
    for (int u = 0; u < w; ++u) {
      const Vec3 d = ray(u + 0.5, v + 0.5);
      const double horizontal = std::hypot(d.x, d.y);
      double best = kInf;
      cv::Vec3b colour(0, 0, 0);
      // Walls, floor, ceiling.
      if (horizontal > 1e-9) {
        const double a = NormalizeAngle(std::atan2(d.y, d.x) - view.yaw_rad);
        const int bin =
            std::clamp(static_cast<int>(std::lround((a - lo) / bin_width)), 0, bins - 1);
        const WallHit& hit = hits[bin];
        const double t = hit.range / horizontal;
        const double z = view.z_m + d.z * t;
        if (z >= 0.0 && z <= wall_h) {
          best = t;
          const double tu = hit.along / options_.wall_tile_width_m;
          const double tv = 1.0 - z / wall_h;
          const cv::Vec3b c = textures_.empty()
                                  ? TileColour(hit.tile_key)
                                  : Sample(textures_[hit.tile_key % textures_.size()], tu, tv);
          colour = Shade(c, hit.x_face ? 0.85 : 1.0);
        }
      }
      if (best == kInf) {
        if (d.z < 0.0) {
          best = -view.z_m / d.z;
          const double fx = view.x_m + d.x * best, fy = view.y_m + d.y * best;
          const int64_t plank = static_cast<int64_t>(std::floor(fx / 0.15));
          const int64_t piece = static_cast<int64_t>(std::floor(fy / 1.2 + 0.37 * plank));
          const double f = 0.8 + 0.4 * static_cast<double>(Hash3(plank, piece, 7) % 1000) / 1000.0;
          colour = Shade(cv::Vec3b(70, 110, 150), f);
        } else if (d.z > 0.0) {
          best = (wall_h - view.z_m) / d.z;
          colour = ceiling;
        }
      }
      // Furniture boxes (slab test).
      for (size_t k = 0; k < furniture_.size(); ++k) {
        const Furniture& f = furniture_[k];
        double t0 = 0.0, t1 = best;
        int axis = -1;
        const double o[3] = {view.x_m, view.y_m, view.z_m};
        const double dir[3] = {d.x, d.y, d.z};
        const double mn[3] = {f.x0_m, f.y0_m, 0.0}, mx[3] = {f.x1_m, f.y1_m, f.height_m};
        bool hit = true;
        for (int ax = 0; ax < 3 && hit; ++ax) {
          if (std::abs(dir[ax]) < 1e-12) {
            if (o[ax] < mn[ax] || o[ax] > mx[ax]) hit = false;
            continue;
          }
          double ta = (mn[ax] - o[ax]) / dir[ax], tb = (mx[ax] - o[ax]) / dir[ax];
          if (ta > tb) std::swap(ta, tb);
          if (ta > t0) {
            t0 = ta;
            axis = ax;
          }
          t1 = std::min(t1, tb);
          if (t0 > t1) hit = false;
        }
        if (!hit || axis < 0 || t0 >= best) continue;
        best = t0;
        const double px = o[0] + dir[0] * t0, py = o[1] + dir[1] * t0, pz = o[2] + dir[2] * t0;
        const size_t base = Hash3(static_cast<int64_t>(k), 11, 13);
        if (axis == 2) {  // top
          const double tu = (px - f.x0_m) / std::max(1e-6, f.x1_m - f.x0_m);
          const double tv = (py - f.y0_m) / std::max(1e-6, f.y1_m - f.y0_m);
          colour = textures_.empty() ? TileColour(base + 1)
                                     : Sample(textures_[(base + 1) % textures_.size()], tu, tv);
          colour = Shade(colour, 1.05);
        } else {
          const double along = axis == 0 ? (py - f.y0_m) / std::max(1e-6, f.y1_m - f.y0_m)
                                         : (px - f.x0_m) / std::max(1e-6, f.x1_m - f.x0_m);
          const double tv = 1.0 - pz / std::max(1e-6, f.height_m);
          colour = textures_.empty() ? TileColour(base)
                                     : Sample(textures_[base % textures_.size()], along, tv);
          colour = Shade(colour, axis == 0 ? 0.8 : 0.92);
        }
      }
      // Objects (billboards with their masks).
      int seen = 0;
      for (size_t k = 0; k < boards.size(); ++k) {
        const Billboard& b = boards[k];
        const double denom = d.x * b.nx + d.y * b.ny;
        if (denom > -1e-9) continue;  // parallel or from behind
        const double t = ((b.x - view.x_m) * b.nx + (b.y - view.y_m) * b.ny) / denom;
        if (t <= 0.0 || t >= best) continue;
        const double px = view.x_m + d.x * t - b.x, py = view.y_m + d.y * t - b.y;
        const double s = px * b.tx + py * b.ty;
        const double z = view.z_m + d.z * t - b.z;
        const ObjectView& ov = *b.view;
        if (std::abs(s) > ov.width_m / 2.0 || z < 0.0 || z > ov.height_m) continue;
        const double tx = (s / ov.width_m + 0.5) * ov.bgra.cols;
        const double ty = (1.0 - z / ov.height_m) * ov.bgra.rows;
        cv::Vec3b c;
        if (!SampleObject(ov.bgra, tx, ty, &c)) continue;
        best = t;
        colour = c;
        seen = b.index + 1;
      }
      row[u] = colour;
      if (ids != nullptr) ids[u] = static_cast<uint8_t>(std::min(seen, 255));
    }
  }
  return image;
}

void ApplyCameraEffects(double blur_sigma_px, double noise_sigma, uint64_t seed, cv::Mat* bgr) {
  if (blur_sigma_px > 0.0) cv::GaussianBlur(*bgr, *bgr, cv::Size(0, 0), blur_sigma_px);
  if (noise_sigma > 0.0) {
    cv::RNG rng(seed);
    cv::Mat noise(bgr->size(), CV_16SC(bgr->channels()));
    rng.fill(noise, cv::RNG::NORMAL, 0.0, noise_sigma);
    cv::Mat sum;
    cv::add(*bgr, noise, sum, cv::noArray(), CV_16S);
    sum.convertTo(*bgr, bgr->type());
  }
}

CameraView LookAt(double x_m, double y_m, double z_m, double tx_m, double ty_m, double tz_m,
                  double zoom) {
  CameraView v;
  v.x_m = x_m;
  v.y_m = y_m;
  v.z_m = z_m;
  v.yaw_rad = std::atan2(ty_m - y_m, tx_m - x_m);
  v.tilt_rad = std::atan2(tz_m - z_m, std::hypot(tx_m - x_m, ty_m - y_m));
  v.horizontal_fov_rad = 2.0 * std::atan(std::tan(47.5 * M_PI / 360.0) / zoom);
  return v;
}

}  // namespace seekmap::drivers::sim
