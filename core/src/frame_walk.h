// The walk: one tile of the frame, its octree front to back (paper §4.1), each reached cube's
// pairs queued, their crossings found and written a batch at a time (internal to the renderer).
//
// A short loop over the stages: Visit culls a node by its codes, skips it when its footprint
// lies outside the tile or is all hit, and descends; a leaf's cubes go to the pair batcher
// (pair_batching.h), the crossing stage (crossing.h) and, once the batch is full, the hit
// writer (hit_writing.h). The coverage that occlusion tests reads is that of the batches written
// so far: a node behind a queued, not yet written hit is walked (and its pairs discarded), never
// skipped wrongly.
//
// Orthographic views walk with the paper's per-level footprints (every node of a level projects
// to the same shape) and one child order for the frame. Perspective views (VisitFromEye) project
// each node's box and order its children by the eye's side of its split planes; both cull what
// the clipping removes (ray_clipping.h). Where a brick's cubes are small on screen, orthographic
// exact rays decide the brick's pending pixels together (brick_rays.h) instead of testing each
// row's and cube's footprint.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <vector>

#include "pcube/render.h"
#include "crossing.h"
#include "frame_context.h"
#include "frame_scratch.h"
#include "hit_writing.h"
#include "pair_batching.h"
#include "brick_rays.h"
#include "ray_clipping.h"
#include "tile_coverage.h"

namespace pcube {

// The largest on-screen cube (its projection's bounding rectangle, square pixels) whose bricks'
// pixels are decided together (ProcessBrickPixels).
inline constexpr double kBrickPixelsCubeArea = 6.0;
// At most this many pending pixels, a brick finds each live cube's pixels cube by cube
// (ProcessBrickPixels).
inline constexpr std::size_t kFewBrickPixels = 8;
// Whether a frame's object-order walk decides its bricks' pixels together where cubes are small
// enough: orthographic exact rays, no clipping, leaves of 4³, and the skips it needs on (cubes
// reached only through their pixels are never idle). FrameWalkOf's threshold depends on it too.
inline bool BricksDecidePixels(const RenderOptions& o, const View& view) {
  return !view.perspective() && !view.clipped && o.rays == RayMode::kExact && o.leaf_edge == 4 && o.experimental.brick_pixels &&
         o.experimental.lazy_coefficients;
}

// kExperimental: false in the walk a frame with every skip on runs, where the skips are
// constants; true in the one a frame with some ExperimentalOptions switch off runs (a benchmark
// measuring that skip), which reads them from the options. Same walk otherwise.
template <typename T, bool kExperimental>
class FrameWalk {
 public:
  explicit FrameWalk(const FrameContext<T>& ctx);

  // Walks, writes and shades the tile; its counters and times go to st.
  void RenderTile(Tile tile, Scratch<T>& sc, FrameStats& st) const;

 private:
  void Visit(int level, std::int64_t x, std::int64_t y, std::int64_t z, double ac, double bc, double tc, Tile& tile, Scratch<T>& sc,
             FrameStats& st) const;
  // Node (x, y, z) at `level` with its codes lo, hi (MinMaxOctree::ChildCodes reads a node's
  // children's at once); RootCulled: the root's.
  bool Culled(int level, std::int64_t x, std::int64_t y, std::int64_t z, std::uint32_t lo, std::uint32_t hi, FrameStats& st) const;
  bool RootCulled(FrameStats& st) const;
  void VisitFromEye(int level, std::int64_t x, std::int64_t y, std::int64_t z, Tile& tile, Scratch<T>& sc, FrameStats& st) const;
  bool FootprintSkipped(const Tile& tile, double a, double b, double ea, double eb, FrameStats& st) const;
  // Perspective: the box's footprint (the bounding rectangle of its corners' projections, the
  // whole tile where a corner lies at or behind the eye's plane) into *rect, or true to skip.
  bool BoxSkipped(const Tile& tile, const Box& box, PixelRect* rect, FrameStats& st) const;
  bool RectSkipped(const Tile& tile, const PixelRect& rect, FrameStats& st) const;
  // The cubes [c0, c1) per axis as a box (index coordinates), and a node's, clamped to the grid.
  Box CubesBox(const std::int64_t c0[3], const std::int64_t c1[3]) const;
  Box NodeBox(int level, std::int64_t x, std::int64_t y, std::int64_t z) const;
  // Front-to-back order of a brick's n cubes along axis a from its first cube `first`:
  // orthographic, the view's direction; perspective, outwards from the eye's cube.
  void BrickOrder(int a, std::int64_t first, int n, int* order) const;
  void PrepareLevels();
  // (ac, bc): the leaf's centre projected (orthographic views; Visit's).
  void ProcessLeaf(std::int64_t x, std::int64_t y, std::int64_t z, double ac, double bc, Tile& tile, Scratch<T>& sc,
                   FrameStats& st) const;
  // A 4³ brick's pending pixels decided together (brick_rays.h): orthographic exact rays, no
  // clipping, cubes of at most kBrickPixelsCubeArea on screen.
  void ProcessBrickPixels(std::int64_t x, std::int64_t y, std::int64_t z, double ac, double bc, Tile& tile, Scratch<T>& sc,
                          FrameStats& st) const;
  // The leaf's slot among the kept verdicts (leaf_verdicts.h), or LeafVerdicts::kNoSlot.
  std::int64_t VerdictSlot(std::int64_t x, std::int64_t y, std::int64_t z) const {
    if (ctx_.leaf_verdicts == nullptr) return LeafVerdicts::kNoSlot;
    return ctx_.leaf_verdicts->Slot(static_cast<std::size_t>(ctx_.octree.LeafSlot(x, y, z)));
  }
  // The verdicts on the rows of the leaf with that slot (the definition says whence); true where
  // they were kept.
  bool RowVerdicts(std::int64_t x, std::int64_t y, std::int64_t z, std::int64_t slot, const std::uint8_t* rows, Scratch<T>& sc,
                   std::uint64_t* not_below, std::uint64_t* above) const;
  void ProcessCubeAt(std::int64_t ci, std::int64_t cj, std::int64_t ck, Tile& tile, Scratch<T>& sc, FrameStats& st) const;
  // Where a cube's support comes from: its leaf's block (a brick whose verdicts this walk found
  // from its samples), cube (i, j, k) of it; or, with no block, the volume.
  struct BlockCube {
    const LeafBlock<T>* block = nullptr;
    int i = 0, j = 0, k = 0;
  };
  // `walk_tested`: whether the walk tested the cube's own footprint first (PairBatcher::Queue).
  void ProcessCube(std::int64_t ci, std::int64_t cj, std::int64_t ck, double ac, double bc, double tc, BlockCube from,
                   const PixelRect* rect, bool walk_tested, Tile& tile, Scratch<T>& sc, FrameStats& st) const;
  void CubeQueued(std::size_t n, BlockCube from, Tile& tile, Scratch<T>& sc, FrameStats& st) const;
  const T* BlockSupport(BlockCube from, T* buffer) const;
  void WriteBatch(Tile& tile, Scratch<T>& sc, FrameStats& st) const;
  bool CullInside() const {
    if constexpr (kExperimental) return ctx_.opt.experimental.cull_inside;
    return true;
  }
  bool Occlusion() const {
    if constexpr (kExperimental) return ctx_.opt.experimental.occlusion;
    return true;
  }
  bool LazyCoefficients() const {
    if constexpr (kExperimental) return ctx_.opt.experimental.lazy_coefficients;
    return true;
  }

  const FrameContext<T>& ctx_;
  bool perspective_ = false;
  bool brick_pixels_ = false;  // ProcessLeaf goes to ProcessBrickPixels
  PairBatcher<T> batcher_;
  PairCrossings<T> crossings_;
  HitWriter<T> hits_;
  std::int64_t cubes_[3];
  int flip_[3];
  int child_order_[8];  // orthographic: the children's octants front to back (FlippedOctant of flip_)
  std::uint32_t iso_code_ = 0;
  int leaf_edge_ = 1;
  NetThresholds<T> net_;                        // bricked leaves: a cube's net range against iso
  double margin_ = 0.5;                         // of a footprint, in pixels (the constructor says why)
  std::optional<BrickRayTables> brick_tables_;  // ProcessBrickPixels' (where brick_pixels_)
  double cube_extent_a_ = 0, cube_extent_b_ = 0;
  std::vector<double> extent_a_, extent_b_;
  std::vector<std::array<double, 24>> child_offset_;
};

}  // namespace pcube
