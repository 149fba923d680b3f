#ifndef SEEKMAP_DRIVERS_SIM_WORLD_H_
#define SEEKMAP_DRIVERS_SIM_WORLD_H_

#include <cstdint>
#include <string>
#include <vector>

#include "absl/status/statusor.h"

namespace seekmap::drivers::sim {

// A named point of a world, e.g. a room centre of the built-in flat.
struct Place {
  std::string name;
  double x_m = 0.0;
  double y_m = 0.0;
};

// A piece of furniture: an axis-aligned box standing on the floor, metres
// in the world frame.
struct Furniture {
  std::string name;
  double x0_m = 0.0, y0_m = 0.0, x1_m = 0.0, y1_m = 0.0;
  double height_m = 0.0;
};

// A static 2D occupancy world on a square grid: the simulator's ground truth.
//
// Frame ("world frame"): x to the right, y up, metres; the origin is the
// lower-left corner of the lower-left cell, so cell (cx, cy) covers
// [cx * res, (cx + 1) * res) x [cy * res, (cy + 1) * res). For a floor-plan
// image that cell is pixel (column cx, row height - 1 - cy): image row 0 is
// the top of the map. Everything outside the grid counts as occupied, so the
// world is closed.
//
// Also holds a clearance field (distance from each cell to the nearest
// occupied cell, see ClearanceM) for collision checks and planning.
//
// Immutable after construction; safe to share between threads.
class World {
 public:
  // `occupied` is row-major with row 0 at the BOTTOM (cy = 0), one byte per
  // cell, non-zero = occupied; width_cells * height_cells entries. CHECKs the
  // sizes and that resolution_m > 0.
  World(std::string name, int width_cells, int height_cells, double resolution_m,
        std::vector<uint8_t> occupied);

  // Loads a floor plan (PNG, PGM, anything OpenCV's imgcodecs reads; colour
  // and alpha are dropped by converting to 8-bit grey): grey >= 250 is free,
  // anything else occupied (docs/datasets.md section 3). The world's name is
  // the file's stem. Errors name the file: NotFound when it does not exist,
  // InvalidArgument when it cannot be decoded or resolution_m is not a
  // positive finite number.
  static absl::StatusOr<World> FromImage(const std::string& path, double resolution_m);

  // A small flat drawn in code: 10 x 8 m at 0.05 m/cell, 0.1 m walls, a
  // hall across the middle with doorways (0.8-0.9 m) into a kitchen,
  // bathroom, office, living room and bedroom, and furniture blocks.
  // BuiltInFlatPlaces() lists a free point in each room.
  static World BuiltInFlat();
  static std::vector<Place> BuiltInFlatPlaces();
  // The flat's furniture with heights (its cells are occupied in
  // BuiltInFlat()).
  static std::vector<Furniture> BuiltInFlatFurniture();

  // This world with the furniture's cells occupied (same name and grid).
  World Furnished(const std::vector<Furniture>& furniture) const;
  // This world with the furniture's cells free: what stands to the ceiling
  // (the walls) when `furniture` is what this world holds besides.
  World Without(const std::vector<Furniture>& furniture) const;

  const std::string& name() const { return name_; }
  int width_cells() const { return width_; }
  int height_cells() const { return height_; }
  double resolution_m() const { return resolution_m_; }
  double width_m() const { return width_ * resolution_m_; }
  double height_m() const { return height_ * resolution_m_; }

  bool InBounds(int cx, int cy) const { return cx >= 0 && cy >= 0 && cx < width_ && cy < height_; }
  // Out-of-bounds cells are occupied.
  bool IsOccupied(int cx, int cy) const {
    return !InBounds(cx, cy) || occupied_[Index(cx, cy)] != 0;
  }
  // The cell containing world point (x_m, y_m) (floor division).
  int CellX(double x_m) const;
  int CellY(double y_m) const;
  bool IsOccupiedAt(double x_m, double y_m) const { return IsOccupied(CellX(x_m), CellY(y_m)); }
  double CellCentreX(int cx) const { return (cx + 0.5) * resolution_m_; }
  double CellCentreY(int cy) const { return (cy + 0.5) * resolution_m_; }
  int Index(int cx, int cy) const { return cy * width_ + cx; }

  // Approximate distance, metres, from the centre of cell (cx, cy) to the
  // nearest edge of an occupied cell (the grid border counts as occupied):
  // Euclidean distance between cell centres minus half a cell, so accurate to
  // about 0.3 cells. 0 for occupied and out-of-bounds cells.
  double ClearanceM(int cx, int cy) const {
    return InBounds(cx, cy) ? clearance_m_[Index(cx, cy)] : 0.0;
  }
  double ClearanceAtM(double x_m, double y_m) const { return ClearanceM(CellX(x_m), CellY(y_m)); }

  // Distance, metres, from (x_m, y_m) along heading angle_rad (world frame,
  // counter-clockwise from +x) to the boundary of the first occupied cell,
  // found by a grid traversal (Amanatides & Woo, "A Fast Voxel Traversal
  // Algorithm for Ray Tracing", Eurographics 1987). Returns max_range_m when
  // nothing is hit within max_range_m, 0 when the start is occupied.
  double CastRay(double x_m, double y_m, double angle_rad, double max_range_m) const;

  // Calls visit(cx, cy) for every cell the ray from (x_m, y_m) passes through
  // before it has travelled range_m or reaches an occupied cell; the occupied
  // cell itself is not visited. Same traversal as CastRay.
  template <typename Visit>
  void TraceRay(double x_m, double y_m, double angle_rad, double range_m, Visit&& visit) const;

 private:
  std::string name_;
  int width_;
  int height_;
  double resolution_m_;
  std::vector<uint8_t> occupied_;
  std::vector<float> clearance_m_;
};

// Implementation of the traversal shared by CastRay and TraceRay. Calls
// visit(cx, cy) for each free cell entered, returns the distance at which the
// ray stopped (hit or range_m).
namespace internal {
template <typename Visit>
double Traverse(const World& world, double x_m, double y_m, double angle_rad, double range_m,
                Visit&& visit);
}  // namespace internal

}  // namespace seekmap::drivers::sim

#include "drivers/sim/world_inl.h"

#endif  // SEEKMAP_DRIVERS_SIM_WORLD_H_
