// Min-max octree (paper §4.3). The paper's leaves bound the whole support of each cube (27
// voxels for the quadratic filter, 8 for trilinear): with non-negative weights summing to 1 the
// field inside a cube lies within their [min, max]. pcube's leaves hold a tighter bound that is
// just as conservative: the range of the cube's Bézier control net (the field on a cube is a
// tensor Bézier patch, which lies in the convex hull of its net). For the quadratic filter the
// net's points are averages of neighbouring voxels ((P(c−1)+P(c))/2, P(c), (P(c)+P(c+1))/2 per
// axis), so a lone bright voxel bounds its neighbours' cubes by 1/2, 1/4 or 1/8 of its value
// instead of all of it; for trilinear the net is the 8 corners (the same bound as the paper's).
// The quadratic net is subdivided once at the cube's middle (de Casteljau, kHalvedNet in
// filter.h): the range of the eight half-size sub-cubes' nets, 4³ distinct points, is still
// conservative and reached at the corners, and its excess over the patch is a quarter of the
// whole net's — it halves the pairs of the prefiltered volumes, whose coefficients ring. It is
// built once per volume and filter: changing the isovalue needs no rebuild.
//
// Storage: a pyramid of levels (level 0 = cubes, each level halves every axis, rounding up), so
// children need no pointers. Bounds are 16-bit codes of the volume's value range, min rounded
// down and max rounded up (exact for 8- and 16-bit data): 4 bytes per leaf, about 1.14 × 4 bytes
// per cube in all — 2.3× a 16-bit volume, near the paper's 2.5× with pointers. Where every code
// fits a byte (integer samples spanning ≤ 255: 8-bit scans) they are stored as bytes, half of
// that, the same codes.
// The three finest levels are stored in bricks (8³ cubes, 4³ and 2³ nodes) in Morton order, so
// that the 8 children of every node lie in one 32-byte run: the front-to-back walk then touches
// one cache line per node instead of four. Coarser levels are linear.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "pcube/filter.h"
#include "pcube/internal/debug_check.h"
#include "pcube/kernel.h"
#include "pcube/volume.h"

namespace pcube {

class MinMaxOctree {
 public:
  MinMaxOctree() = default;
  // leaf_edge: cubes per axis in a leaf. 1: the paper's one leaf per cube, bounded by its
  // control net. 2, 4 or 8: bricks of leaf_edge³ cubes, 1/leaf_edge³ of the leaves, each bounded
  // by the union of its cubes' nets (found a brick at a time, core/src/leaf_block.h); the
  // renderer tests the cubes of a brick it enters against their own nets again, with these
  // codes' thresholds, so that every leaf size culls the same cubes (once per isovalue: the
  // verdicts are kept, core/src/leaf_verdicts.h). The renderer's default is 4.
  // kernels: whose BrickNetRanges finds the bricks' bounds (null: the scalar reference; every
  // kernel gives the same values, so the same codes).
  MinMaxOctree(const Volume& volume, Filter filter, int leaf_edge = 1, const Kernels* kernels = nullptr);
  // Over a box of the volume's cubes only (`first`, `cubes` per axis; their supports inside the
  // volume), its codes spanning [value_min, value_max] instead of the volume's own range: a
  // brick of a larger grid (brick.h), whose leaves then get the codes the whole grid's octree
  // gives the same cubes. Cube (0, 0, 0) of this octree is the volume's cube `first`.
  struct Window {
    std::array<std::int64_t, 3> first{0, 0, 0}, cubes{0, 0, 0};
    double value_min = 0, value_max = 0;
  };
  MinMaxOctree(const Volume& volume, Filter filter, int leaf_edge, const Kernels* kernels, const Window& window);

  Filter filter() const { return filter_; }
  int leaf_edge() const { return leaf_edge_; }
  int levels() const { return static_cast<int>(layout_.dims.size()); }
  const std::array<std::int64_t, 3>& LevelDims(int level) const { return layout_.dims[level]; }
  // Conservative value bounds of node (x,y,z) at `level` (0 = one leaf of leaf_edge³ cubes).
  void Bounds(int level, std::int64_t x, std::int64_t y, std::int64_t z, double* lo, double* hi) const {
    std::uint32_t c0, c1;
    Codes(level, x, y, z, &c0, &c1);
    *lo = offset_ + scale_ * c0;
    *hi = offset_ + scale_ * c1;
  }
  // The same bounds as codes: value = offset + scale·code. IsoCode(iso) is the smallest code
  // whose value is ≥ iso, so `hi < iso` ⇔ `hi_code < IsoCode(iso)` and `lo ≥ iso` ⇔
  // `lo_code ≥ IsoCode(iso)`: the traversal compares integers.
  void Codes(int level, std::int64_t x, std::int64_t y, std::int64_t z, std::uint32_t* lo, std::uint32_t* hi) const {
    StoredCodes(level, static_cast<std::size_t>(Slot(level, x, y, z)), lo, hi);
  }
  // The codes of node (x, y, z)'s 8 children at level − 1 (level ≥ 1), child o = (x bit, y bit,
  // z bit) of o at (2x + (o & 1), 2y + ((o >> 1) & 1), 2z + (o >> 2)), as Codes gives them; those
  // of a child outside the grid mean nothing (LevelDims says which). In the bricked levels the 8
  // are one run of slots (Morton order), read at once.
  void ChildCodes(int level, std::int64_t x, std::int64_t y, std::int64_t z, std::uint32_t lo[8], std::uint32_t hi[8]) const {
    const int child = level - 1;
    const auto& d = layout_.dims[static_cast<std::size_t>(child)];
    if (child < kBrickLevels) {
      const auto base = static_cast<std::size_t>(Slot(layout_.bricks[static_cast<std::size_t>(child)], child, 2 * x, 2 * y, 2 * z));
      for (int o = 0; o < 8; ++o) StoredCodes(child, base + static_cast<std::size_t>(o), &lo[o], &hi[o]);
    } else {
      for (int o = 0; o < 8; ++o) {
        const std::int64_t cx = 2 * x + (o & 1), cy = 2 * y + ((o >> 1) & 1), cz = 2 * z + (o >> 2);
        lo[o] = 1, hi[o] = 0;
        if (cx < d[0] && cy < d[1] && cz < d[2]) Codes(child, cx, cy, cz, &lo[o], &hi[o]);
      }
    }
  }
  // The leaves in storage order: their count (LeafSlot numbers them) and the codes of one; slots
  // past the grid's edge hold an empty bound (lo > hi).
  std::size_t LeafSlots() const { return static_cast<std::size_t>(layout_.slots.empty() ? 0 : layout_.slots[0]); }
  std::int64_t LeafSlot(std::int64_t x, std::int64_t y, std::int64_t z) const { return Slot(0, x, y, z); }
  void LeafCodes(std::size_t slot, std::uint32_t* lo, std::uint32_t* hi) const { StoredCodes(0, slot, lo, hi); }
  // Whether the codes are stored as bytes.
  bool byte_codes() const { return !byte_levels_.empty(); }
  std::uint32_t IsoCode(double iso) const;
  // The codes a leaf bound [lo, hi] is stored with: the largest code whose value is ≤ lo and the
  // smallest whose value is ≥ hi (so decoded bounds always enclose the true ones).
  std::uint16_t LowCode(double lo) const;
  std::uint16_t HighCode(double hi) const;
  double CodeValue(std::uint32_t code) const { return offset_ + scale_ * code; }
  std::size_t bytes() const;
  // The samples' range, found while building; samples_finite() is false when any sample is NaN
  // or infinite (the range then means nothing and the renderer refuses the volume).
  double sample_min() const { return sample_min_; }
  double sample_max() const { return sample_max_; }
  bool samples_finite() const { return samples_finite_; }

  // The storage plan of a grid of `cubes` per axis, without allocating it (all 64-bit: tested
  // at 2048³ and beyond): nodes per axis, bricks per axis and storage slots at each level.
  struct Layout {
    std::vector<std::array<std::int64_t, 3>> dims;
    std::vector<std::array<std::int64_t, 3>> bricks;
    std::vector<std::int64_t> slots;
  };
  static Layout Plan(const std::array<std::int64_t, 3>& cubes, int leaf_edge);
  static constexpr int kBrickLevels = 3;
  // Storage slot of node (x,y,z) at `level` whose level has `bricks` per axis: brick index ·
  // 8^b + Morton code inside the brick, with bricks of 2^b nodes per axis, b = kBrickLevels -
  // level (b = 0 above the bricked levels).
  static std::int64_t Slot(const std::array<std::int64_t, 3>& bricks, int level, std::int64_t x, std::int64_t y, std::int64_t z) {
    const int b = level < kBrickLevels ? kBrickLevels - level : 0;
    const std::int64_t brick = (x >> b) + bricks[0] * ((y >> b) + bricks[1] * (z >> b));
    const std::int64_t m = (std::int64_t{1} << b) - 1;
    return (brick << (3 * b)) | (Spread(x & m) | (Spread(y & m) << 1) | (Spread(z & m) << 2));
  }

 private:
  std::int64_t Slot(int level, std::int64_t x, std::int64_t y, std::int64_t z) const {
    PCUBE_DCHECK(level >= 0 && level < levels());
    PCUBE_DCHECK(x >= 0 && y >= 0 && z >= 0 && x < layout_.dims[level][0] && y < layout_.dims[level][1] && z < layout_.dims[level][2]);
    return Slot(layout_.bricks[level], level, x, y, z);
  }
  // Bits 0..2 of v moved to bits 0, 3, 6.
  static std::int64_t Spread(std::int64_t v) { return (v & 1) | ((v & 2) << 2) | ((v & 4) << 4); }
  void Build(const Volume& volume, const Kernels* kernels, const Window* window);
  void StoredCodes(int level, std::size_t slot, std::uint32_t* lo, std::uint32_t* hi) const {
    if (!byte_levels_.empty()) {
      const std::uint8_t* code = &byte_levels_[static_cast<std::size_t>(level)][2 * slot];
      *lo = code[0], *hi = code[1];
    } else {
      const std::uint16_t* code = &levels_[static_cast<std::size_t>(level)][2 * slot];
      *lo = code[0], *hi = code[1];
    }
  }

  Filter filter_ = Filter::kQuadratic;
  int leaf_edge_ = 1;
  double offset_ = 0, scale_ = 1;
  double sample_min_ = 0, sample_max_ = 0;
  bool samples_finite_ = true;
  Layout layout_;
  std::vector<std::vector<std::uint16_t>> levels_;      // the codes while building, and after it where any exceeds 255
  std::vector<std::vector<std::uint8_t>> byte_levels_;  // otherwise (empty: 255, 0)
};

}  // namespace pcube
