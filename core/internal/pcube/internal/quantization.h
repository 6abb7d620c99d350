// Orthographic quantization (paper §4.2). All cubes project to one template hexagon, shifted
// by the projection of the cube's centre. The centre's position inside its pixel is quantized
// to one of `subdivisions`² sub-positions; each sub-position owns the list of pixels whose
// centres fall inside the hexagon (Fig. 2a). The hexagon's bounding rectangle is sampled by
// `rays`² regularly spaced precomputed rays; those that cross the cube carry their entry/exit
// parameters and K_ijkn table (eq. 6), and each pixel of a list points at its nearest one.
// Everything depends on the view only; building takes milliseconds.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <vector>

#include "pcube/aligned.h"
#include "pcube/camera.h"
#include "pcube/kernel.h"

namespace pcube {

// Rectangle bounding the template hexagon, in pixel units relative to the centre's projection.
struct HexagonBounds {
  double a_min = 0, a_max = 0, b_min = 0, b_max = 0;
};
HexagonBounds TemplateHexagon(const View& view);

template <typename T>
class QuantizedRays {
 public:
  struct PixelEntry {
    std::int32_t da, db;  // pixel = floor(centre projection) + (da, db)
    std::int32_t ray;     // index of the representative precomputed ray
  };
  struct Ray {
    double s0, s1;       // ray-parameter interval inside the cube, relative to the centre's t
    Segment<T> segment;  // local entry point and exit - entry
  };

  // with_k: also build the K tables (needed by Crossing::kPolynomial only).
  QuantizedRays(const View& view, int subdivisions, int rays, bool with_k = true);
  QuantizedRays() = default;
  // Rebuilds the tables for another view in place, reusing the storage: a render loop then
  // neither allocates nor page-faults per frame (which cost more than building the tables).
  // `parallel_rows(count, body)` may run body(row) for row = 0..count-1 concurrently (the rows
  // of sub-positions are independent); the default runs them in order.
  using RowRunner = std::function<void(int count, const std::function<void(int row)>& body)>;
  // The tables depend only on the view's orientation and scale (du, dv, dir: not its origin)
  // and on the three sizes; Build returns at once when they are the same as last time, so a
  // re-rendered view (another isovalue, other shading, the next frame of a still camera) pays
  // no setup. Returns whether it rebuilt.
  bool Build(const View& view, int subdivisions, int rays, bool with_k, const RowRunner& parallel_rows = {});

  int subdivisions() const { return subdivisions_; }
  int ray_count() const { return static_cast<int>(rays_.size()); }
  // Pixel list of the sub-position of a centre whose projection has fractional part (fa, fb).
  void Pixels(double fa, double fb, const PixelEntry** begin, const PixelEntry** end) const {
    int qa = static_cast<int>(fa * subdivisions_), qb = static_cast<int>(fb * subdivisions_);
    if (qa >= subdivisions_) qa = subdivisions_ - 1;
    if (qb >= subdivisions_) qb = subdivisions_ - 1;
    const std::vector<PixelEntry>& row = rows_[qb];
    const std::uint32_t* start = &list_start_[static_cast<std::size_t>(qb) * (subdivisions_ + 1) + qa];
    *begin = row.data() + start[0];
    *end = row.data() + start[1];
  }
  const Ray& ray(int r) const { return rays_[r]; }
  const T* K(int r) const { return k_.data() + static_cast<std::size_t>(r) * kKTableSize; }
  std::size_t bytes() const;
  const HexagonBounds& hexagon() const { return hexagon_; }

 private:
  int subdivisions_ = 0;
  HexagonBounds hexagon_;
  struct Key {
    Vec3 du, dv, dir;
    int subdivisions = 0, rays = 0;
    bool with_k = false;
    bool operator==(const Key&) const = default;
  };
  std::optional<Key> built_;                   // what the tables were last built for
  std::vector<std::int32_t> grid_;             // precomputed-ray index per cell of the rectangle, -1: misses
  std::vector<Ray> rays_;                      // only the precomputed rays that cross the cube
  AlignedVector<T> k_;                         // kKTableSize per ray, 64-byte aligned
  std::vector<std::vector<PixelEntry>> rows_;  // per row qb of sub-positions, its lists in order
  std::vector<std::uint32_t> list_start_;      // per row, subdivisions + 1 offsets into rows_[qb]
};

}  // namespace pcube
