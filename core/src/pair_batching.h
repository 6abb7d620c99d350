// Pair batching: a cube reached by the walk puts its pending rays into the slot's batch
// (pair_batch.h), with its S_ijk when it has any (internal to the renderer).
#pragma once

#include <bit>
#include <cstddef>
#include <cstdint>

#include "pcube/internal/debug_check.h"
#include "pcube/internal/quantization.h"
#include "pcube/render.h"
#include "frame_context.h"
#include "frame_scratch.h"
#include "pair_segment.h"
#include "ray_clipping.h"
#include "tile_coverage.h"

namespace pcube {

template <typename T>
class PairBatcher {
 public:
  explicit PairBatcher(const FrameContext<T>& ctx) : ctx_(ctx), hex_(TemplateHexagon(ctx.view)), rays_(ctx.view) {}

  // Queues the cube (ci, cj, ck), centred at pixel (ac, bc) and ray parameter tc: a pair for
  // every pixel of its footprint in the tile with no hit yet whose ray crosses it — from the
  // quantized pixel lists, or each pixel's own ray clipped to the cube. Each pair's ray goes to
  // the batch too (its segment), or to the slot's per-cube buffer of K tables for the polynomial
  // crossing of quantized rays, and the cube to the batch, its support left to SetSupport (eq.
  // 1b: only a cube with a pair gets an S). Returns the number of pairs queued.
  // Perspective views: `rect` is the cube's footprint (the walk's), (ac, bc, tc) unused, and each
  // pixel's ray from the eye is clipped to the cube. Either camera: each ray's interval is cut
  // to what the clipping keeps (ray_clipping.h).
  // *met: what of the footprint's rectangle the exact orthographic rays met in the tile (no
  // pixel centre, only pixels with a hit, or some without), for a walk that did not test the
  // footprint itself; kPending for the other rays.
  enum class Met { kNoPixel, kAllHit, kPending };
  std::size_t Queue(std::int64_t ci, std::int64_t cj, std::int64_t ck, double ac, double bc, double tc, const PixelRect* rect,
                    const Tile& tile, Scratch<T>& sc, FrameStats& st, Met* met) const;
  // Exact orthographic rays: the cube's pairs among the pixels a brick found its rays may cross
  // (bit r of `listed`: pixels[r], pixels of the tile), each decided as Queue decides a pixel of
  // the cube's footprint, in the list's order; the cube queued as Queue queues it. Returns the
  // pairs queued.
  std::size_t QueueListed(std::int64_t ci, std::int64_t cj, std::int64_t ck, double ac, double bc, double tc, const BrickPixel* pixels,
                          std::uint64_t listed, Scratch<T>& sc, FrameStats& st) const;
  // The support (minus iso) of the cube Queue just queued into its lane of the batch: `gathered`,
  // or gathered here where null. Its S is the crossing stage's (crossing.h).
  void SetSupport(const T* gathered, Scratch<T>& sc) const;
  // S of a cube Queue found no pair for, computed anyway and dropped (counted in cubes_eager):
  // what ExperimentalOptions::lazy_coefficients = false measures.
  void EagerCoefficients(std::int64_t ci, std::int64_t cj, std::int64_t ck, const T* gathered, Scratch<T>& sc, FrameStats& st) const;

 private:
  void QueueQuantized(double ac, double bc, std::int32_t cube, const Tile& tile, Scratch<T>& sc) const;
  Met QueueExact(double ac, double bc, double tc, std::int32_t cube, const Tile& tile, Scratch<T>& sc) const;
  // Two helpers of Queue's and QueueListed's, always inlined (on every pixel's and cube's path;
  // as calls they made the frames slower).
  // Pixel (px, py), index p, without a hit: its pair with the cube, where its ray crosses it.
  void QueuePixel(int px, int py, std::int32_t p, double ac, double bc, double tc, std::int32_t cube, Scratch<T>& sc) const;
  // The cube whose pairs from `first` on were just queued, if it has any: its entry in the batch.
  std::size_t AddCube(std::int64_t ci, std::int64_t cj, std::int64_t ck, double tc, std::size_t first, Scratch<T>& sc,
                      FrameStats& st) const;
  void QueueFromEye(const Vec3& centre, const PixelRect& rect, std::int32_t cube, Scratch<T>& sc) const;
  // S of cube (ci, cj, ck) (eq. 1b), from `gathered` or its support gathered here.
  void Coefficients(std::int64_t ci, std::int64_t cj, std::int64_t ck, const T* gathered, T* s) const;

  const FrameContext<T>& ctx_;
  HexagonBounds hex_;
  OrthographicRays rays_;
};

// Inline: called per cube of a brick, and per pixel (QueuePixel), on the hot path.
template <typename T>
[[gnu::always_inline]] inline void PairBatcher<T>::QueuePixel(int px, int py, std::int32_t p, double ac, double bc, double tc,
                                                              std::int32_t cube, Scratch<T>& sc) const {
  double s0, s1;
  Segment<T> seg;
  if (!OrthographicPair(rays_, ctx_.view, ctx_.kept, px, py, ac, bc, tc, &s0, &s1, &seg)) return;
  PCUBE_DCHECK(s0 <= s1);
  sc.batch.Add(p, cube, s0, s1, seg);
}

template <typename T>
[[gnu::always_inline]] inline std::size_t PairBatcher<T>::AddCube(std::int64_t ci, std::int64_t cj, std::int64_t ck, double tc,
                                                                  std::size_t first, Scratch<T>& sc, FrameStats& st) const {
  PairBatch<T>& b = sc.batch;
  const std::size_t n = b.size() - first;
  if (n == 0) return 0;  // S is computed only for cubes that some pending ray crosses
  st.work.cubes_visited++;
  b.cubes.emplace_back();
  typename PairBatch<T>::Cube& c = b.cubes.back();
  c.i = ci, c.j = cj, c.k = ck, c.tc = tc;
  return n;
}

template <typename T>
[[gnu::always_inline]] inline std::size_t PairBatcher<T>::QueueListed(std::int64_t ci, std::int64_t cj, std::int64_t ck, double ac,
                                                                      double bc, double tc, const BrickPixel* pixels,
                                                                      std::uint64_t listed, Scratch<T>& sc, FrameStats& st) const {
  const std::size_t first = sc.batch.size();
  const auto cube = static_cast<std::int32_t>(sc.batch.cubes.size());
  // The footprint's bounds, compared as QueueExact's rounding to pixel centres decides them: for a
  // pixel of the tile, px ≥ FirstCentre(v) exactly when px ≥ v, and px ≤ LastCentre(v) when px ≤ v.
  const double x0 = ac + hex_.a_min, x1 = ac + hex_.a_max, y0 = bc + hex_.b_min, y1 = bc + hex_.b_max;
  // Every listed pixel's pair computed and kept by its flags rather than branched on (the
  // bricks' pixels have no clipping: BricksDecidePixels), so that a view whose pixels go either
  // way on the footprint, the pending flag or the crossing costs no mispredicted branch per pixel.
  PCUBE_DCHECK(!ctx_.kept.Cuts());
  PairBatch<T>& b = sc.batch;
  b.Reserve(64);  // `listed` holds at most 64 pixels (and std::popcount is a library call on the baseline x86-64)
  for (; listed != 0; listed &= listed - 1) {
    const BrickPixel& pixel = pixels[std::countr_zero(listed)];
    const double px = pixel.px, py = pixel.py;
    const bool in_footprint = (px >= x0) & (px <= x1) & (py >= y0) & (py <= y1);
    const bool pending = ctx_.frame.hit[pixel.p] == 0;
    double q[3], s0, s1;
    OrthographicOffset(rays_, pixel.px, pixel.py, ac, bc, q);
    const bool crosses = CubeEntryExit(rays_, q, &s0, &s1);
    Segment<T> seg;
    OrthographicSegment(rays_, q, s0, s1, &seg);
    b.AddIf(in_footprint & pending & crosses, pixel.p, cube, s0, s1, seg);
  }
  return AddCube(ci, cj, ck, tc, first, sc, st);
}

}  // namespace pcube
