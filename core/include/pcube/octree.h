// Min-max octree (paper §4.3). Leaves bound the whole support of each cube (27 voxels for the
// quadratic filter, 8 for trilinear); since the filter weights are non-negative and sum to 1 the
// field inside a cube lies within its leaf's [min, max], so culling is exact and conservative.
// It is built once per volume and filter: changing the isovalue needs no rebuild.
//
// Storage: a pyramid of levels (level 0 = cubes, each level halves every axis, rounding up), so
// children need no pointers. Bounds are 16-bit codes of the volume's value range, min rounded
// down and max rounded up (exact for 8- and 16-bit data): 4 bytes per leaf, about 1.14 × 4 bytes
// per cube in all — 2.3× a 16-bit volume, near the paper's 2.5× with pointers.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "pcube/filter.h"
#include "pcube/volume.h"

namespace pcube {

class MinMaxOctree {
 public:
  MinMaxOctree() = default;
  MinMaxOctree(const Volume& volume, Filter filter);

  Filter filter() const { return filter_; }
  int levels() const { return static_cast<int>(levels_.size()); }
  const std::array<std::int64_t, 3>& LevelDims(int level) const { return dims_[level]; }
  // Conservative value bounds of node (x,y,z) at `level` (0 = one cube).
  void Bounds(int level, std::int64_t x, std::int64_t y, std::int64_t z, double* lo, double* hi) const {
    const auto& d = dims_[level];
    const std::uint16_t* code = &levels_[level][2 * (x + d[0] * (y + d[1] * z))];
    *lo = offset_ + scale_ * code[0];
    *hi = offset_ + scale_ * code[1];
  }
  std::size_t bytes() const;

 private:
  Filter filter_ = Filter::kQuadratic;
  double offset_ = 0, scale_ = 1;
  std::vector<std::array<std::int64_t, 3>> dims_;
  std::vector<std::vector<std::uint16_t>> levels_;
};

}  // namespace pcube
