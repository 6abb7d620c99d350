// A tile of the frame and the bitmap of its pixels that already have a hit (internal to the
// renderer): one bit per pixel, rows of `words` 64-bit words, so that a footprint is tested for
// full coverage in O(rows) word operations.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>

#include "pcube/camera.h"
#include "pcube/internal/debug_check.h"
#include "ray_clipping.h"

namespace pcube {

// The first and the last pixel centre of [v - e, v + e] on one axis, clamped to [lo - 1, hi + 1]
// (first > last: none): ceil and floor of the clamped ends, by truncation, since the baseline
// x86-64 has no rounding instruction and std::ceil/std::floor are library calls there — taken
// for every node and cube the walk meets. Clamping first is exact (the bounds are integers), and
// keeps the conversion inside int's range for footprints of any size.
inline int FirstCentre(double v, int lo, int hi) {
  v = std::clamp(v, double(lo), double(hi) + 1);
  const int i = static_cast<int>(v);
  return i + (static_cast<double>(i) < v);
}
inline int LastCentre(double v, int lo, int hi) {
  v = std::clamp(v, double(lo) - 1, double(hi));
  const int i = static_cast<int>(v);
  return i - (static_cast<double>(i) > v);
}

// The pixels whose centres a footprint may hold, inclusive ranges clamped to a tile.
struct PixelRect {
  int x0, x1, y0, y1;
};

// Exact rays' footprint margin, in pixels: the rounding of projected centres (far below 1e-3
// pixel at any zoom the camera accepts), since a pixel's own ray crosses a box only where its
// centre lies inside the box's projection.
inline constexpr double kExactFootprintMargin = 1e-3;

// A box's footprint half extents in pixels (orthographic): a box reaching `half` cubes either
// side of its centre on every axis projects within its centre's projection ± Σ_a
// |inverse[r][a]|·half on image axis r; widened here by margin.
inline void FootprintHalfExtents(const View& view, double half, double margin, double* ea, double* eb) {
  *ea = margin, *eb = margin;
  for (int a = 0; a < 3; ++a) {
    *ea += std::fabs(view.inverse[0][a]) * half;
    *eb += std::fabs(view.inverse[1][a]) * half;
  }
}

// The bounding rectangle {a0, a1, b0, b1}, in pixel coordinates, of a box's projected corners: a
// convex box projects into their convex hull, so it holds every pixel centre whose ray meets the
// box. False for a perspective view where a corner lies at or behind the eye's plane (then any
// pixel may see the box). The corners from the first one's projection and the box's edges (the
// projection is linear).
inline bool ProjectedBounds(const View& view, const Box& box, double bounds[4]) {
  double base[3], edge[3][3];
  view.Project(box.lo, &base[0], &base[1], &base[2]);
  for (int r = 0; r < 3; ++r)
    for (int a = 0; a < 3; ++a) edge[a][r] = view.inverse[r][a] * (box.hi[a] - box.lo[a]);
  double a0 = 1e300, a1 = -1e300, b0 = 1e300, b1 = -1e300;
  for (int c = 0; c < 8; ++c) {
    double p[3] = {base[0], base[1], base[2]};
    for (int a = 0; a < 3; ++a)
      if ((c >> a) & 1) p[0] += edge[a][0], p[1] += edge[a][1], p[2] += edge[a][2];
    double a = p[0], b = p[1];
    if (view.perspective()) {
      if (!(p[2] > 0)) return false;
      const double inv = 1 / p[2];
      a *= inv, b *= inv;
    }
    a0 = std::min(a0, a), a1 = std::max(a1, a);
    b0 = std::min(b0, b), b1 = std::max(b1, b);
  }
  bounds[0] = a0, bounds[1] = a1, bounds[2] = b0, bounds[3] = b1;
  return true;
}

struct Tile {
  int x0, y0, x1, y1;
  std::int64_t remaining;  // pixels of the tile without a hit yet
  int words = 0;
  std::uint64_t* coverage = nullptr;

  void MarkHit(int px, int py) {
    PCUBE_DCHECK(px >= x0 && px < x1 && py >= y0 && py < y1);  // a tile writes its own pixels only
    const int x = px - x0, y = py - y0;
    coverage[static_cast<std::size_t>(y) * words + x / 64] |= std::uint64_t{1} << (x % 64);
  }
  // Whether every pixel of the tile-clipped rectangle [ax0, ax1] × [ay0, ay1] has a hit.
  bool Covered(int ax0, int ax1, int ay0, int ay1) const {
    ax0 = std::max(ax0, x0) - x0, ax1 = std::min(ax1, x1 - 1) - x0;
    ay0 = std::max(ay0, y0) - y0, ay1 = std::min(ay1, y1 - 1) - y0;
    if (ax0 > ax1 || ay0 > ay1) return true;  // nothing of it lies in the tile
    if (ax0 / 64 == ax1 / 64) {               // one word per row (every footprint in a tile of ≤ 64 columns)
      const int w = ax0 / 64, lo = ax0 % 64, hi = ax1 % 64;
      const std::uint64_t mask = (~std::uint64_t{0} >> (63 - hi)) & (~std::uint64_t{0} << lo);
      for (int y = ay0; y <= ay1; ++y)
        if ((coverage[static_cast<std::size_t>(y) * words + w] & mask) != mask) return false;
      return true;
    }
    for (int y = ay0; y <= ay1; ++y) {
      const std::uint64_t* row = coverage + static_cast<std::size_t>(y) * words;
      for (int w = ax0 / 64; w <= ax1 / 64; ++w) {
        const int lo = w == ax0 / 64 ? ax0 % 64 : 0, hi = w == ax1 / 64 ? ax1 % 64 : 63;
        const std::uint64_t mask = (hi == 63 ? ~std::uint64_t{0} : ((std::uint64_t{1} << (hi + 1)) - 1)) &
                                   ~((std::uint64_t{1} << lo) - 1);
        if ((row[w] & mask) != mask) return false;
      }
    }
    return true;
  }
};

}  // namespace pcube
