// The samples of one bricked octree leaf and the bounds of its cubes, found together (internal to
// the renderer).
//
// A leaf of e³ cubes stores one bound for all of them (octree.h); which of its cubes can hold the
// isovalue is decided here from the samples themselves: the leaf's block of (e + 2)³ samples
// (quadratic; (e + 1)³ trilinear) is gathered once, minus the isovalue, and the kernel's
// BrickNetRanges (kernel.h) finds every cube's control-net range from it, the cubes along x as
// vector lanes — the same values as ControlNetRange of each cube's support, so that a bricked
// leaf culls exactly the cubes a one-cube leaf would. The cubes that pass take their supports
// from the same block.
#pragma once

#include <cstdint>
#include <vector>

#include "pcube/filter.h"
#include "pcube/kernel.h"
#include "pcube/volume.h"

namespace pcube {

template <typename T>
class LeafBlock {
 public:
  static constexpr int kMaxEdge = 8;
  // Gathers the samples of the leaf whose first cube is (ci, cj, ck), edge cubes per axis, minus
  // iso (in double, rounded once, as GatherSupport does), each index clamped to the grid; then
  // the net range of each of its cubes. Cubes past the grid's edge get bounds of clamped samples
  // (the caller skips them).
  // `rows` (BrickNetRanges' row masks, or null for all): only the flagged rows' cubes get their
  // bounds, and only their supports' samples are gathered.
  void Fill(const Volume& volume, Filter filter, const CubeKernel<T>& kernel, std::int64_t ci, std::int64_t cj, std::int64_t ck,
            int edge, double iso, const std::uint8_t* rows = nullptr);
  // Net range of the cube at (i, j, k) inside the leaf.
  T lo(int i, int j, int k) const { return lo_[Cube(i, j, k)]; }
  T hi(int i, int j, int k) const { return hi_[Cube(i, j, k)]; }
  // The cube's 27-slot support (GatherSupport's layout and values).
  void Support(int i, int j, int k, T* out) const;
  // Cube c's (i + edge·(j + edge·k)) net against the thresholds (NetThresholds): its top at or
  // below cull_below, its bottom at or above inside_from.
  bool NetBelow(int c, double cull_below) const { return static_cast<double>(hi_[c]) <= cull_below; }
  bool NetAbove(int c, double inside_from) const { return static_cast<double>(lo_[c]) >= inside_from; }
  // The verdicts on the cubes of `rows` (bit j + edge·k for the row (j, k) along x), as bits
  // i + edge·(j + edge·k) (edge³ ≤ 64): not_below where the net's top lies above cull_below,
  // above where its bottom lies at or above inside_from (NetThresholds); other rows' bits clear.
  void Verdicts(std::uint32_t rows, double cull_below, double inside_from, std::uint64_t* not_below, std::uint64_t* above) const;

 private:
  int Cube(int i, int j, int k) const { return i + edge_ * (j + edge_ * k); }
  const T* Sample(int x, int y, int z) const { return &samples_[static_cast<std::size_t>(x + width_ * (y + width_ * z))]; }

  Filter filter_ = Filter::kQuadratic;
  int edge_ = 0, width_ = 0;  // cubes and samples per axis
  std::vector<T> samples_;    // [z][y][x]
  std::vector<T> scratch_;    // the kernel's (BrickNetRanges)
  std::vector<T> lo_, hi_;    // per cube, [k][j][i]
};

}  // namespace pcube
