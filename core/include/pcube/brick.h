// Bricks: one process's part of a distributed frame (pcube_mpi, parallel/mpi/). The grid's cubes
// are cut into boxes; each process holds only the samples its box's cubes need (a ghost layer
// beyond the box) and renders only those cubes, into the whole grid's view: framed, clipped
// and capped as the whole grid is, each cube's arithmetic in the whole grid's coordinates. A
// pixel's hit in a brick is then the first hit the whole grid's frame finds among that brick's
// cubes, and the first brick along the ray that has one holds the whole frame's hit (bricks are
// convex and disjoint): compositing the bricks' frames in visibility order gives the whole
// grid's frame bit for bit (parallel/mpi/include/pcube/bricks.h).
#pragma once

#include <array>
#include <cstdint>

#include "pcube/filter.h"
#include "pcube/status.h"
#include "pcube/volume.h"

namespace pcube {

// A half-open box of indices (cubes or samples), [lo, hi) per axis.
struct IndexBox {
  std::array<std::int64_t, 3> lo{0, 0, 0}, hi{0, 0, 0};
  std::array<std::int64_t, 3> size() const { return {hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]}; }
  bool empty() const { return hi[0] <= lo[0] || hi[1] <= lo[1] || hi[2] <= lo[2]; }
};

struct GridBrick {
  Filter filter = Filter::kQuadratic;         // the cube grid the box was cut from
  std::array<std::int64_t, 3> grid{0, 0, 0};  // the whole grid's samples per axis
  IndexBox cubes;                             // the brick's cubes, whole-grid cube indices
  // The whole grid's sample range: the octree's code space and the effective isovalue
  // (render.h) are the whole grid's, so every brick makes the whole frame's decisions.
  double value_min = 0, value_max = 0;
};

// The samples a brick's cubes need, cut to the grid: their supports ([lo − 1, hi + 1) per axis
// for the quadratic filter, [lo, hi + 1) for trilinear cells) and, for trilinear, the central
// differences of its cells' corner gradients (hit_writing's normals): [lo − 1, hi + 2).
IndexBox BrickSamples(const GridBrick& brick);
// Checks a brick against the grid (cubes inside CubeCount(filter, grid), not empty, a finite
// value range with min ≤ max) and, when `samples` is given, that it holds BrickSamples' box.
Status CheckBrick(const GridBrick& brick, const Volume* samples = nullptr);

}  // namespace pcube
