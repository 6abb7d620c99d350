// Hit writing: a batch's crossings into the frame's buffers, and a finished tile's pixels shaded
// (internal to the renderer).
#pragma once

#include <cstdint>

#include "pcube/render.h"
#include "pcube/shading.h"
#include "frame_context.h"
#include "pair_batch.h"
#include "ray_clipping.h"
#include "tile_coverage.h"

namespace pcube {

template <typename T>
class HitWriter {
 public:
  explicit HitWriter(const FrameContext<T>& ctx);

  // The batch's pairs in walk order: the first pair of a pixel with a crossing is its hit (t,
  // position, the analytic normal, the cap flag) and marks the tile's coverage; pairs of a pixel
  // that an earlier pair of the batch hit are discarded (work.pairs_discarded) and not counted
  // in ray_cube_pairs, which so counts what the per-cube walk computed: the same for any batch,
  // tile size and thread count.
  void Write(const PairBatch<T>& b, Tile& tile, FrameStats& st) const;
  // Shades the tile's pixels; returns how many have a hit (the tile's relevant rays).
  std::int64_t Shade(const Tile& tile) const;

 private:
  // Hits whose normals wait for one GradientsInLanes call.
  struct PendingNormals {
    static constexpr int kChunk = 64;
    int size = 0;
    std::int32_t pixel[kChunk];
    std::int32_t lane[kChunk];  // the hit's cube: its lane of the batch's S
    Point3<T> local[kChunk];
    Point3<T> grad[kChunk];
  };
  void WriteNormals(const PairBatch<T>& b, PendingNormals& pending) const;
  void StoreNormal(std::int32_t p, Vec3 g) const;
  Vec3 TrilinearGradient(std::int64_t ci, std::int64_t cj, std::int64_t ck, const Point3<T>& local) const;
  std::uint8_t HitFlag(int px, int py, double t) const;

  const FrameContext<T>& ctx_;
  FrameShader shader_;
};

// Shades the pixels [x0, x1) × [y0, y1) of `frame` from its hit, t and normal buffers; returns
// how many have a hit. A tile's end, and ShadeFrame's whole frame (render.h). Orthographic
// frames with the kernel's ShadePixels (every kernel gives the same bits).
template <typename T>
std::int64_t ShadePixels(const FrameShader& shader, const View& view, int x0, int y0, int x1, int y1, Frame& frame,
                         const CubeKernel<T>& kernel);
// A cap's normal (Frame::hit ≥ 2) in place of the gradient *n; other flags leave it.
void CapNormal(const View& view, std::uint8_t flag, int px, int py, Vec3* n);

}  // namespace pcube
