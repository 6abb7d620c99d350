// What every stage of a frame reads (internal to the renderer): the volume and its octree, the
// options, the view, the kernel, the quantized rays when the frame uses them, and the frame the
// stages write. One per frame, shared read-only by all tiles.
#pragma once

#include <algorithm>
#include <array>
#include <chrono>
#include <cstdint>

#include "pcube/camera.h"
#include "pcube/filter.h"
#include "pcube/kernel.h"
#include "pcube/internal/octree.h"
#include "pcube/internal/quantization.h"
#include "pcube/render.h"
#include "pcube/volume.h"
#include "leaf_verdicts.h"
#include "support_gather.h"
#include "ray_clipping.h"

namespace pcube {

// The frame's and the tiles' phase times (FrameStats' *_ms).
using FrameClock = std::chrono::steady_clock;
inline double ElapsedMs(FrameClock::time_point a, FrameClock::time_point b) {
  return std::chrono::duration<double, std::milli>(b - a).count();
}

// Where the octree's cubes lie. Walks index cubes as the octree does, from (0, 0, 0); a whole
// volume's octree covers all its cubes, a brick's (brick.h) only the brick's, so cube c of the
// walks is cube c + origin of the whole grid (its coordinates: FrameContext::Centre) and cube
// c + first of the volume, whose samples start before the brick by its ghost layer (its
// samples: FrameContext::Support and Local).
struct CubePlacement {
  std::array<std::int64_t, 3> origin{0, 0, 0};  // whole-grid index of the octree's cube (0, 0, 0)
  std::array<std::int64_t, 3> first{0, 0, 0};   // the volume's index of it
  std::array<std::int64_t, 3> cubes{0, 0, 0};   // the octree's cubes per axis
  std::array<std::int64_t, 3> grid{0, 0, 0};    // the whole grid's cubes per axis
  // Whether the walks' cubes [lo, hi) along axis a reach the whole grid's first or last layer
  // (hi may pass the grid: a node of the pyramid covers whole powers of two).
  bool OnGridFace(int a, std::int64_t lo, std::int64_t hi) const { return lo + origin[a] == 0 || hi + origin[a] >= grid[a]; }
};

template <typename T>
struct FrameContext {
  const Volume& volume;
  const MinMaxOctree& octree;
  const RenderOptions& opt;
  const View& view;
  const CubeKernel<T>& kernel;
  const QuantizedRays<T>* qrays;  // null for exact rays
  Frame& frame;
  const KeptRegion& kept;  // what the clipping keeps (ray_clipping.h)
  // 8-bit volumes: P - iso for each of the 256 sample values, rounded as GatherSupport rounds
  // (in double, then once to T), so that a one-cube leaf's support is 27 loads instead of 27
  // conversions (a brick's contiguous rows convert as fast); null for other sample types.
  const T* byte_values = nullptr;
  // The image-order walk over bricked leaves of ≤ 64 cubes: their cubes' verdicts (leaf_verdicts.h).
  LeafVerdicts* leaf_verdicts = nullptr;
  CubePlacement place;

  // A cube's centre in index space: voxel-centred for the quadratic filter, cell-centred for
  // trilinear (CubeCentreOffset).
  Vec3 Centre(std::int64_t ci, std::int64_t cj, std::int64_t ck) const {
    const double o = CubeCentreOffset(opt.filter);
    return {static_cast<double>(ci + place.origin[0]) + o, static_cast<double>(cj + place.origin[1]) + o,
            static_cast<double>(ck + place.origin[2]) + o};
  }
  // The volume's index of the walks' cube c along axis a (its samples' reader takes it).
  std::int64_t Local(int a, std::int64_t c) const { return c + place.first[a]; }
  // Cube (ci, cj, ck)'s support minus iso (GatherSupport's layout and values), from the 8-bit
  // table where there is one. Both walks gather a cube's support through it.
  void Support(std::int64_t ci, std::int64_t cj, std::int64_t ck, T* out) const {
    if (byte_values != nullptr) {
      GatherByteSupport(volume, opt.filter, Local(0, ci), Local(1, cj), Local(2, ck), byte_values, out);
    } else {
      GatherSupport(volume, opt.filter, Local(0, ci), Local(1, cj), Local(2, ck), opt.iso, out);
    }
  }
  // The same into a batch's lane (value a at lane[a · kCubeLanes]).
  void SupportInLane(std::int64_t ci, std::int64_t cj, std::int64_t ck, T* lane) const {
    if (byte_values != nullptr) {
      GatherByteSupportInLane(volume, opt.filter, Local(0, ci), Local(1, cj), Local(2, ck), byte_values, lane);
    } else {
      GatherSupportInLane(volume, opt.filter, Local(0, ci), Local(1, cj), Local(2, ck), opt.iso, lane);
    }
  }
  // The polynomial crossing works on C_n from the quantized rays' K tables.
  bool UsesK() const { return opt.crossing == Crossing::kPolynomial; }
};

}  // namespace pcube
