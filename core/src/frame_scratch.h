// Per-thread-slot buffers of a frame's tiles (internal to the renderer). They belong to the
// Renderer and keep their capacity from frame to frame, so a repeated frame allocates nothing.
#pragma once

#include <cstdint>
#include <vector>

#include "pcube/kernel.h"
#include "leaf_block.h"
#include "pair_batch.h"

namespace pcube {

// Cache-line aligned so that two slots' vector headers (written on every push_back) never share
// a line.
// A pending pixel of a brick and the brick's cubes its ray may cross (BrickRayTables' mirrored bits).
struct BrickPixel {
  std::int32_t p;
  int px, py;
  std::uint64_t cubes;
};

template <typename T>
struct alignas(64) Scratch {
  // The rays of the cube being queued (its pairs' part of the batch; their segments are the batch's).
  std::vector<const T*> k;                  // quantized, polynomial crossing: K table per ray
  std::vector<T> c;                         // bound skip: the cube's C_n
  std::vector<std::uint32_t> pending;       // bound skip: pairs left to sample
  std::vector<Segment<T>> pending_segment;  //   their segments (direct crossing)
  std::vector<T> pending_c, pending_tau;    //   their C_n (polynomial crossing) and results
  PairBatch<T> batch;
  std::vector<std::uint64_t> coverage;   // the tile's (Tile::coverage)
  LeafBlock<T> block;                    // bricked leaves: the leaf's samples and its cubes' net ranges
  std::vector<BrickPixel> brick_pixels;  // ProcessBrickPixels' pending pixels
  std::vector<std::uint8_t> reachable;   // RayMarch: the tile's pixels whose rays may meet a live node
  T sink = 0;                            // keeps eagerly computed S (--eager-coefficients) from being optimized away
};

}  // namespace pcube
