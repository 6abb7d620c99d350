// The image-order walk (internal to the renderer): each pixel's own ray marched front to back
// through the min-max octree and the cubes of the leaves it enters, stopping at its first
// crossing, so that a frame costs what its pixels cost rather than what its voxels cost.
//
// A ray is marched by a 3-D DDA on a few of the octree's levels (every other one, from two
// below the root: cells of 4³ children), descending into a cell only where its codes hold the
// isovalue, down to the cubes; a cube of a bricked leaf is tested by its own control net
// (ControlNetRange, filter.h), with the codes' threshold, before its S is formed, and a leaf
// whose live cubes all lie off the ray's stretch through it is not entered. The rays of a
// tile go through in groups of kLanes: each round takes the next pair of every ray of the group
// — one pair per ray, so the crossing kernel's lanes hold distinct rays and nothing is queued
// behind a hit — finds their crossings in one batch and writes the hits; a ray with a hit or
// past the volume leaves the group and the next pixel of the tile takes its place. Every pair is
// computed as the object-order walk computes it (pair_segment.h) and a ray meets its cubes in
// the order of t, so the two walks find the same first crossing for each pixel. Orthographic
// tiles first mark the pixels in the footprints of the coarse nodes their codes keep
// (MarkReachable); a pixel outside them all is a miss without a ray (its culled cells are then
// not counted).
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "pcube/render.h"
#include "crossing.h"
#include "frame_context.h"
#include "frame_scratch.h"
#include "hit_writing.h"
#include "pair_segment.h"
#include "tile_coverage.h"

namespace pcube {

template <typename T>
class RayMarch {
 public:
  explicit RayMarch(const FrameContext<T>& ctx);

  // Marches, writes and shades the tile; its counters and times go to st.
  void RenderTile(Tile tile, Scratch<T>& sc, FrameStats& st) const;

  // Rays marched at once: one vector of the widest target's float lanes, and each ray's cube in
  // its own lane of the batch (PairBatch).
  static constexpr int kLanes = static_cast<int>(PairBatch<T>::kVectorPairs);
  static_assert(kLanes <= kCubeLanes, "a group's cubes are one lane each");
  static constexpr int kMaxLevels = 24;

 private:
  // A level the DDA steps through: cells of `edge` cubes per axis; `octree_level` ≥ 0 where the
  // cells are that octree level's nodes (tested by their codes), −1 for the cubes of bricked
  // leaves (tested by their own nets).
  struct Level {
    int octree_level;
    std::int64_t edge;
    std::array<std::int64_t, 3> dims;
    int shift;         // log2 of the parent's cells per axis of this level's (0 at the top)
    double inv_edge;   // 1 / edge (a power of two: exact)
    double edge_real;  // edge as a double (exact)
  };
  // One ray's place in the DDA: per level the current cell, the range of cells its parent holds,
  // the coordinate (cube units) and t of the next cell boundary on each axis, the t where it
  // entered the cell and where the parent's cell (or the ray) ends. The boundary's coordinate
  // is an integer, stepped by ±edge in double (exact below 2^53): the t of the next boundary is
  // (coordinate − u0)·inv without converting the cell index for every step.
  struct Cursor {
    int px = 0, py = 0;
    std::int32_t pixel = 0;
    Vec3 origin{}, dir{};  // the pixel's ray (camera.h) in index coordinates
    double u0[3] = {}, inv[3] = {};
    int step[3] = {};
    double sign[3] = {};  // step as a double
    int depth = 0;
    std::uint64_t live = 0;          // bricked leaves of ≤ 64 cubes: the verdicts of the leaf being crossed
    std::int64_t next_cube[3] = {};  // the next cube found for the ray, then the last one QueueNext met
    // The ray's share of TraversalWork, added to the tile's when it leaves the group.
    std::int64_t nodes_visited = 0, nodes_culled = 0, cubes_culled = 0;
    struct Cell {
      std::int64_t cell[3], lo[3], hi[3];
      double bound[3], next[3];
      double t, end;
    } lv[kMaxLevels];
  };

  // Starts the ray of pixel (px, py): false when it keeps nothing of the domain.
  bool Start(int px, int py, Cursor& c) const;
  void Enter(Cursor& c, int depth, double t, double end) const;
  void Advance(Cursor& c, int depth) const;
  // The ray's next cube (front to back) that its levels' codes do not cull; false past the end.
  bool NextCube(Cursor& c, std::int64_t cube[3], Scratch<T>& sc) const;
  // The verdicts on the cubes of leaf (x, y, z): bit i + e·(j + e·k) set where cube (i, j, k)'s
  // net may hold the isovalue.
  std::uint64_t LeafLive(const std::int64_t leaf[3], Scratch<T>& sc) const;  // kept from frame to frame
  std::uint64_t InGridCubes(const std::int64_t leaf[3], int e) const;
  std::uint64_t ReachableCubes(const Cursor& c, const std::int64_t leaf[3], double t0, double t1) const;
  // Orthographic views: marks in sc.reachable the tile's pixels whose centres lie in the
  // footprint of a node at mask_level_ that its codes do not cull (node (x, y, z) at `level`
  // and its descendants): the others' rays meet no cube that could hold the isovalue and are
  // not marched.
  void MarkReachable(int level, std::int64_t x, std::int64_t y, std::int64_t z, const Tile& tile, Scratch<T>& sc) const;
  // Adds a ray's counts to the tile's as it leaves the group.
  void Retire(const Cursor& c, FrameStats& st) const;
  // Whether a cube of a bricked leaf is culled by its own control net (its support of P − iso).
  bool NetCulled(const T* support) const;
  // Queues the ray's next pair (its cube's S, interval and segment): c.next_cube's, or a later
  // cube's where that one is culled or not crossed; false when it has none left.
  bool QueueNext(Cursor& c, Scratch<T>& sc, FrameStats& st) const;

  const FrameContext<T>& ctx_;
  PairCrossings<T> crossings_;
  HitWriter<T> hits_;
  std::vector<Level> levels_;  // coarsest first, cubes last
  std::int64_t cubes_[3];
  std::uint32_t iso_code_ = 0;
  NetThresholds<T> net_;  // a cube's net range (of P − iso) against iso (leaf_verdicts.h)
  bool perspective_ = false;
  OrthographicRays rays_;                    // orthographic views: the pixels' rays as OrthographicPair reads them
  bool leaf_verdicts_ = false;               // bricked leaves of ≤ 64 cubes: verdicts per leaf (LeafLive)
  bool own_net_ = false;                     // bricked leaves of more: each cube's net on its own (NetCulled)
  int mask_level_ = -1;                      // MarkReachable's level (−1: every pixel marched)
  std::vector<double> extent_a_, extent_b_;  // per octree level: a node's footprint half extents (pixels)
};

}  // namespace pcube
