// A repeated frame allocates (almost) nothing: the frame buffers, the tiles' statistics, the
// per-thread-slot scratch and the quantization tables keep their storage from frame to frame.
// Counted by replacing the global operator new for this test binary (the count is switched on
// only around the frame under test).
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <malloc.h>
#include <new>

#include "pcube/io.h"
#include "pcube/kernel_registry.h"
#include "pcube/render.h"
#include "pcube/internal/synthetic.h"

namespace {
std::atomic<bool> g_counting{false};
std::atomic<long> g_allocations{0};
// Live bytes of the blocks allocated while counting (malloc_usable_size: what the block
// really holds), and their peak.
std::atomic<long long> g_live{0}, g_peak{0};

void* Allocate(std::size_t n, std::size_t align) {
  if (g_counting.load(std::memory_order_relaxed)) {
    g_allocations.fetch_add(1, std::memory_order_relaxed);
  }
  if (n == 0) n = 1;
  void* p = align <= alignof(std::max_align_t) ? std::malloc(n) : std::aligned_alloc(align, (n + align - 1) / align * align);
  if (!p) throw std::bad_alloc();
  if (g_counting.load(std::memory_order_relaxed)) {
    const long long live = g_live.fetch_add(static_cast<long long>(malloc_usable_size(p))) +
                           static_cast<long long>(malloc_usable_size(p));
    for (long long peak = g_peak.load(); live > peak && !g_peak.compare_exchange_weak(peak, live);) {
    }
  }
  return p;
}
void Free(void* p) {
  if (p && g_counting.load(std::memory_order_relaxed)) g_live.fetch_sub(static_cast<long long>(malloc_usable_size(p)));
  std::free(p);
}
}  // namespace

void* operator new(std::size_t n) { return Allocate(n, alignof(std::max_align_t)); }
void* operator new[](std::size_t n) { return Allocate(n, alignof(std::max_align_t)); }
void* operator new(std::size_t n, std::align_val_t a) { return Allocate(n, static_cast<std::size_t>(a)); }
void* operator new[](std::size_t n, std::align_val_t a) { return Allocate(n, static_cast<std::size_t>(a)); }
void operator delete(void* p) noexcept { Free(p); }
void operator delete[](void* p) noexcept { Free(p); }
void operator delete(void* p, std::size_t) noexcept { Free(p); }
void operator delete[](void* p, std::size_t) noexcept { Free(p); }
void operator delete(void* p, std::align_val_t) noexcept { Free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { Free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { Free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { Free(p); }

namespace pcube {
namespace {

long AllocationsOfOneFrame(Renderer& r, const RenderOptions& o, TileExecutor& executor, Frame* f) {
  g_allocations = 0;
  g_live = 0;
  g_peak = 0;
  g_counting = true;
  const Status st = r.Render(o, KernelsNamed("auto"), executor, f);
  g_counting = false;
  EXPECT_TRUE(st.ok()) << st.message();
  return g_allocations.load();
}

TEST(Allocation, ARepeatedFrameAllocatesAFewTimesWhateverTheTilesAndCubes) {
  // What is left per frame is a fixed handful of small objects (13 here: the kernel, the
  // frame's walk tables, …); nothing per tile, per cube or per ray. Before the scratch slots
  // moved into the Renderer every scratch buffer grew from empty again in every frame (26–30
  // allocations here), which this bound catches.
  const Volume ml = MakeMarschnerLobb(41);
  Renderer r(ml);
  auto serial = MakeSerialExecutor();
  for (RayMode rays : {RayMode::kExact, RayMode::kQuantized}) {
    for (Walk walk : {Walk::kCubes, Walk::kRays}) {
      if (walk == Walk::kRays && rays == RayMode::kQuantized) continue;
      for (int tile : {16, 128}) {
        RenderOptions o;
        o.iso = 0.5;
        o.rays = rays;
        o.walk = walk;
        o.tile = tile;
        o.leaf_edge = walk == Walk::kRays ? 4 : 1;  // the rays' leaf verdicts are kept too
        o.camera.width = o.camera.height = 128;
        Frame f;
        AllocationsOfOneFrame(r, o, *serial, &f);  // the first frame sizes everything
        const long n = AllocationsOfOneFrame(r, o, *serial, &f);
        EXPECT_LE(n, 16) << "tile " << tile << (rays == RayMode::kExact ? ", exact rays" : ", quantized rays") << ", walk "
                         << WalkName(walk);
        EXPECT_GT(f.stats.ray_cube_pairs, 1000);  // the frame did real work
      }
    }
  }
}

// The image-order walk's verdicts on bricked leaves (9 bytes a leaf) are in the estimate.
TEST(Allocation, TheEstimateCountsTheKeptLeafVerdicts) {
  // Bricked leaves of 4³ cubes keep their cubes' verdicts (leaf_verdicts.h), for either walk: a
  // mark and a slot count per 64 leaves, and at most a quarter of the leaves' slots of 18 bytes —
  // leaves as the octree stores them: 40 × 30 × 24, the axes padded to its bricks of 8 leaves.
  const Volume v({160, 120, 96}, SampleType::kUInt8, {1, 1, 1});
  RenderOptions o;
  o.leaf_edge = 8;  // 512 cubes a leaf: decided one by one, nothing kept
  const auto eight = EstimateFrameMemory(v, o, 1, true);
  ASSERT_TRUE(eight.ok());
  const std::uint64_t leaves = 40 * 32 * 24;
  for (Walk walk : {Walk::kCubes, Walk::kRays}) {
    o.leaf_edge = 4;
    o.walk = walk;
    const auto four = EstimateFrameMemory(v, o, 1, true);
    ASSERT_TRUE(four.ok());
    EXPECT_EQ(four->tables - eight->tables, leaves / 64 * 16 + leaves / 4 * 18);
  }
}

TEST(Allocation, TheFirstFrameStaysWithinItsMemoryEstimate) {
  // EstimateFrameMemory (what --max-memory checks before a frame) must not undercount: the peak
  // of the bytes a fresh Renderer's first frame holds — buffers, tables, each slot's scratch,
  // its batch of pairs and its brick block, with what vector growth holds for a moment — lies
  // within the estimate's frame, tables and tiles, for both ray modes and precisions, one-cube
  // and bricked leaves, and small and large tiles.
  const Volume ml = MakeMarschnerLobb(41);
  for (RayMode rays : {RayMode::kExact, RayMode::kQuantized})
    for (Precision precision : {Precision::kFloat, Precision::kDouble})
      for (int leaf : {1, 4, 8})
        for (int tile : {32, 512}) {
          RenderOptions o;
          o.iso = 0.5;
          o.rays = rays;
          // Exact rays through bricked leaves of 4³ cubes: the image-order walk and its leaves' verdicts.
          o.walk = rays == RayMode::kExact && leaf == 4 ? Walk::kRays : Walk::kAuto;
          o.precision = precision;
          o.leaf_edge = leaf;
          o.tile = tile;
          o.camera.width = o.camera.height = 400;
          o.camera.zoom = 3;  // cubes of several pixels: large per-cube ray buffers
          Renderer r(ml);
          r.BuildAcceleration(o.filter, leaf);  // built outside the count, as the estimate's octree_built says
          auto serial = MakeSerialExecutor();
          const auto estimate = EstimateFrameMemory(ml, o, 1, true);
          ASSERT_TRUE(estimate.ok());
          Frame f;
          AllocationsOfOneFrame(r, o, *serial, &f);
          const long long used = g_peak.load();
          const std::uint64_t allowed = estimate->frame + estimate->tables + estimate->tiles;
          EXPECT_LE(static_cast<std::uint64_t>(used), allowed)
              << (rays == RayMode::kExact ? "exact" : "quantized") << (precision == Precision::kFloat ? " float" : " double")
              << ", leaf " << leaf << ", tile " << tile << ", walk " << WalkName(o.walk);
          EXPECT_GT(f.stats.ray_cube_pairs, 1000);
        }
}

}  // namespace
}  // namespace pcube
