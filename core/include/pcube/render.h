// The renderer (paper §4.1): object order, front to back through the min-max octree, per cube
// S_ijk, per (ray, cube) C_n and the first crossing, per hit the analytic normal and shading.
// The image is cut into tiles; each tile walks the octree over the part of the volume that
// projects into it, so a TileExecutor (serial here, oneTBB in parallel/) can run tiles at once.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "pcube/aligned.h"
#include "pcube/brick.h"
#include "pcube/camera.h"
#include "pcube/filter.h"
#include "pcube/kernel.h"
#include "pcube/shading.h"
#include "pcube/status.h"
#include "pcube/volume.h"

namespace pcube {

enum class RayMode { kQuantized, kExact };
enum class Precision { kFloat, kDouble };
// How a (ray, cube) pair's first crossing is found: kPolynomial forms C_n (eq. 6, from the
// quantized ray's K table or the exact ray's segment) and samples h(t) (eq. 3–4), as the paper
// does; kDirect samples eq. (1b) at the same points without forming C_n. Same samples and
// refinement, so the two differ by rounding only.
enum class Crossing { kPolynomial, kDirect };
// Sampled: the paper's N steps per cube with the linear refinement (eq. 4); it can miss a
// surface that enters and leaves between two steps. Exact: the first crossing of the ray's
// polynomial by Bernstein subdivision (core/internal/pcube/internal/exact_roots.h), which cannot.
enum class Roots { kSampled, kExact };
// Sampled roots: whether C_n is formed first and each pair decided from the range of its
// Bernstein coefficients (ExperimentalOptions::bound_skip).
enum class BoundSkip { kAuto, kOn, kOff };
// Which walk finds a frame's pairs. Both find the same pairs in the same order along each ray, so
// the same image, AOVs and counters (tested bitwise). kCubes: object order, the paper's §4.1 —
// the octree front to back, each cube's pending pixels from its footprint; the quantized rays'
// pixel lists need it. kRays: image order, each pixel's own ray marched front to back through
// the octree's levels to the cubes it meets: it costs what the pixels cost, so it is the faster
// where cubes are smaller than pixels (bench rows Alternating/walk). kAuto: FrameWalkOf.
enum class Walk { kAuto, kRays, kCubes };

// The enums' names, as the CLI takes them and the statistics and AOV headers write them, and
// their parsers, which refuse every other name with a message listing the choices.
std::string_view RayModeName(RayMode mode);   // "quantized", "exact"
std::string_view PrecisionName(Precision p);  // "float", "double"
std::string_view CrossingName(Crossing c);    // "polynomial", "direct"
std::string_view RootsName(Roots r);          // "sampled", "exact"
std::string_view BoundSkipName(BoundSkip b);  // "auto", "on", "off"
std::string_view WalkName(Walk w);            // "auto", "rays", "cubes"
Result<RayMode> ParseRayMode(std::string_view name);
Result<Precision> ParsePrecision(std::string_view name);
Result<Crossing> ParseCrossing(std::string_view name);
Result<Roots> ParseRoots(std::string_view name);
Result<BoundSkip> ParseBoundSkip(std::string_view name);
Result<Walk> ParseWalk(std::string_view name);

// Switches that turn one of the frame's skips off, so that a benchmark can measure what it
// saves (pcube_bench's Skips rows; `pcube render --help-all`). Every setting gives the same
// image; a frame for a user leaves them at their defaults.
struct ExperimentalOptions {
  bool cull_inside = true;  // skip interior octree nodes entirely above the isovalue
  bool occlusion = true;    // skip nodes and cubes whose footprint in the tile is all hit
  // Sampled roots: form C_n first and decide each pair from the range of its Bernstein
  // coefficients (h lies in their hull on [0, 1]): all < 0 → no crossing, b_0 = h(0) ≥ 0 → hit
  // at entry; only the remaining pairs are sampled (exact roots always do this). kAuto: on for
  // the scalar kernel, off for the SIMD kernels, whose sampling is cheaper than the bound
  // (bench rows Alternating/bound/<scene>/{scalar,auto}).
  BoundSkip bound_skip = BoundSkip::kAuto;
  // S of a cube is computed only once a pending ray is found in its footprint (and then shared
  // by all its rays). false: also for every cube reached without one, as a walk that computes S
  // on entry would (counted in TraversalWork::cubes_eager).
  bool lazy_coefficients = true;
  // Orthographic exact rays, 4³ bricks whose cubes are small on screen: a brick's pending pixels
  // are decided together, each pixel's ray giving the word of the brick's cubes it may cross, and
  // each live cube then meets only the pixels whose rays do. false: the brick's rows and cubes are
  // tested by their footprints one at a time, as where cubes are large (same pairs and image).
  bool brick_pixels = true;
};

struct RenderOptions {
  double iso = 0.5;
  Filter filter = Filter::kQuadratic;
  // Exact rays by default, each pixel's own ray (faster and more accurate than the paper's 64²
  // quantized rays: bench/RESULTS.md, "Run time against error"); kQuantized is §4.2.
  RayMode rays = RayMode::kExact;
  Precision precision = Precision::kFloat;
  Crossing crossing = Crossing::kDirect;  // sampled roots only; exact roots always form C_n
  // Exact roots by default: no thin surface is missed (bench rows Alternating/roots give the
  // cost against kSampled, the paper's 16 steps per cube).
  Roots roots = Roots::kExact;
  Walk walk = Walk::kAuto;
  int steps = 16;         // samples per cube along each ray (paper: 16)
  int subdivisions = 64;  // sub-pixel positions per axis for the pixel lists (paper: 64)
  int ray_table = 64;     // precomputed rays per axis of the hexagon's rectangle (paper: 64)
  int tile = 64;          // tile edge in pixels
  // Octree leaves of leaf_edge³ cubes: bricks of 4 (the default), 2 or 8, or 1 (the paper's one
  // per cube). A brick's cubes are decided by their own control nets, found by the first frame
  // at an isovalue and kept for the frames after it, so every size culls the same cubes and
  // renders the same frame; the sizes differ in memory and time (`pcube info` gives the
  // octree's bytes; bench rows Alternating/leaf:4, leaf:8 and leaf-new-iso:4 the frames').
  int leaf_edge = 4;
  CameraParams camera;
  ShadingParams shading;
  ExperimentalOptions experimental;
};

// The walk a frame of these options and view takes. kAuto: kCubes for quantized rays; for exact
// rays kRays where a cube's footprint (its projection's bounding rectangle; perspective: of a cube
// midway through the depths the domain spans) is smaller than kRayWalkCubeArea square pixels,
// kCubes otherwise. Where the object order's bricks decide their pixels together (orthographic,
// unclipped, leaves of 4³: ExperimentalOptions::brick_pixels) it stays ahead down to
// kRayWalkBrickCubeArea, and further wherever the surface is small against the image: it then
// takes the rays only where the leaves the surface may cross (`surface_leaves`: those whose codes
// straddle the isovalue, FrameStats::surface_leaves of a frame at it; −1 where the octree's
// leaves keep no verdicts, which leaves the footprint's test alone) number at least
// kRayWalkSurfaceLeaves per pixel. The thresholds are where the two walks cross over on the
// paper's scenes and the built-in volumes (the Alternating/walk rows, and the sweep of both
// walks in bench/notes/2026-12-18-branch-free-pairs.md).
inline constexpr double kRayWalkCubeArea = 0.3;
inline constexpr double kRayWalkBrickCubeArea = 0.06;
inline constexpr double kRayWalkSurfaceLeaves = 8;
Walk FrameWalkOf(const RenderOptions& options, const View& view, std::int64_t surface_leaves);

// The work the tiles did to find the frame. In the object-order walk every tile walks the octree
// over its own part of the image, so a node or cube that projects into several tiles is entered
// — and its S computed — by each of them: like the tile times, these depend on the tile size
// (and are identical for any thread count, tested). The image-order walk counts each ray's own
// cells and cubes (nodes_visited/culled: the cells it descends into or skips; cubes_idle: cubes
// its interval misses; cubes_visited: one per pair), which no tile size changes. They are
// reported as work, apart from the frame's statistics.
struct TraversalWork {
  std::int64_t cubes_visited = 0;    // cubes whose S_ijk was computed
  std::int64_t cubes_culled = 0;     // cubes of bricked leaves skipped by their own control net
  std::int64_t cubes_idle = 0;       // leaves reached whose footprint had no pending ray
  std::int64_t cubes_eager = 0;      // of those, S computed anyway (experimental.lazy_coefficients false)
  std::int64_t pairs_discarded = 0;  // pairs batched behind an earlier pair's hit on their pixel
  std::int64_t nodes_visited = 0;    // octree nodes (all levels) entered
  std::int64_t nodes_culled = 0;     // octree nodes (leaves included) skipped by their bounds
  std::int64_t nodes_outside = 0;    // nodes skipped because they project outside the tile
  std::int64_t nodes_occluded = 0;   // nodes (all levels, cubes included) whose footprint was all hit
  void Add(const TraversalWork& tile);
};

// A frame's statistics. The counters (relevant_rays, ray_cube_pairs, pairs_bounded) depend only
// on the view and the options: bitwise identical for any thread count and any tile size (each
// (pixel, cube) pair belongs to exactly one tile), and Frame::tile_stats add up to them. `work`
// says what the tiles did (above); the times are wall-clock, traverse_ms and shade_ms summed over
// the tiles, max/mean_tile_ms the load balance.
struct FrameStats {
  std::int64_t relevant_rays = 0;   // pixels with a hit
  std::int64_t ray_cube_pairs = 0;  // C_n computed (the paper's "total rays", Table 2)
  std::int64_t pairs_bounded = 0;   // sampled roots: pairs the Bernstein bound decided unsampled
  TraversalWork work;
  double setup_ms = 0;     // view, quantization tables, K
  double traverse_ms = 0;  // octree walk, S, C, crossings, normals (summed over tiles)
  double shade_ms = 0;
  double total_ms = 0;  // wall time of the frame
  double max_tile_ms = 0, mean_tile_ms = 0;
  std::size_t table_bytes = 0;  // quantization tables
  // Bricked leaves: the verdicts on their cubes the Renderer keeps for this isovalue (found by
  // the first frame at it, reused by the frames after it), 0 for one-cube leaves.
  std::size_t verdict_bytes = 0;
  // Bricked leaves of ≤ 64 cubes: the leaves whose codes straddle the isovalue (and those above it
  // in the octree's outer layer), which FrameWalkOf weighs against the pixels; −1 otherwise.
  std::int64_t surface_leaves = -1;
  int tiles = 0;
  int threads = 1;
  std::string kernel;
  Walk walk = Walk::kCubes;          // the walk the frame took (FrameWalkOf)
  void Add(const FrameStats& tile);  // sums the counters, the work and the tile times (not the frame times)
};

// Per-pixel outputs, row-major (y down), each buffer starting on a cache line: with an image
// width and tile edge that are multiples of 64 (the default tile), no two tiles write to the same
// cache line of any buffer, so parallel tiles never falsely share one. Positions and normals in
// index coordinates. t, position and normal are defined where hit is 1 (elsewhere they hold
// whatever a reused frame had); rgb is defined everywhere.
struct Frame {
  int width = 0, height = 0;
  View view;
  // 0 miss, 1 crossing; a cap (the ray entered the kept domain at or above iso): 2/3/4 through
  // a face of the domain or the clip box ⊥ x/y/z, 5 at the near depth, 6 + i through clip plane i.
  AlignedVector<std::uint8_t> hit;
  AlignedVector<float> t;           // ray parameter of the hit (camera.h: its ray formulas)
  AlignedVector<float> position;    // 3 per pixel
  AlignedVector<float> normal;      // 3 per pixel, unit ∇h in index space (towards higher values)
  AlignedVector<std::uint8_t> rgb;  // 3 per pixel, sRGB
  FrameStats stats;
  std::vector<FrameStats> tile_stats;  // per tile, row-major; their counters add up to stats'
};

// Runs `tiles` independent tile bodies; body(tile, thread_slot) with thread_slot < Slots().
class TileExecutor {
 public:
  virtual ~TileExecutor() = default;
  virtual int Slots() const = 0;
  virtual void Run(int tiles, const std::function<void(int tile, int slot)>& body) = 0;
};
std::unique_ptr<TileExecutor> MakeSerialExecutor();

// Shades every pixel of `frame` from its hit, t and normal buffers and its view, as a frame's
// tiles do at their end; returns the pixels with a hit. For a frame whose buffers were put
// together from bricks' frames (parallel/mpi: the bricks are composited before shading).
std::int64_t ShadeFrame(const ShadingParams& shading, Frame* frame);

// Holds a volume and its acceleration structures (a min-max octree per filter and leaf size,
// built on first use; isovalue-free), and the per-frame tables and scratch. Render calls on one
// Renderer must not overlap (frames are parallel inside). A moved-from Renderer holds nothing:
// its Render fails with a message, and it may only be assigned to or destroyed.
class Renderer {
 public:
  explicit Renderer(const Volume& volume);
  // One brick of a larger grid (brick.h): `samples` holds BrickSamples(brick), and frames show
  // only the brick's cubes in the whole grid's view (its octree covers only them). Render
  // refuses a frame of another filter than the brick's (BuildAcceleration builds nothing for it).
  // The samples must outlive the Renderer, as a whole volume must.
  Renderer(const Volume& samples, const GridBrick& brick);
  ~Renderer();
  Renderer(Renderer&&) noexcept;
  Renderer& operator=(Renderer&&) noexcept;
  const Volume& volume() const;
  // Builds the octree a frame of `filter` and `leaf_edge` walks, unless it is built, and returns
  // its size in bytes: a program calls it to take the build out of its first frame. `kernels`:
  // whose BrickNetRanges finds the bounds (the same octree, built faster; Render passes its own).
  std::size_t BuildAcceleration(Filter filter, int leaf_edge = RenderOptions().leaf_edge, const Kernels* kernels = nullptr);
  // Renders one frame into `frame` with `kernels` (the one of the options' precision) and
  // `executor`, reusing the frame's buffers (no allocation or page faults when the size is
  // unchanged: render loops and benchmarks should keep one Frame). Fails with a message naming
  // the option for bad options; `frame` is then unspecified.
  Status Render(const RenderOptions& options, const Kernels& kernels, TileExecutor& executor, Frame* frame);
  Result<Frame> Render(const RenderOptions& options, const Kernels& kernels, TileExecutor& executor);
  Result<Frame> Render(const RenderOptions& options, const Kernels& kernels);  // serial
  // With the scalar reference kernels (ScalarKernels()), serial.
  Result<Frame> Render(const RenderOptions& options);

 private:
  struct State;  // the octrees, quantization tables and per-slot scratch (render.cc)
  std::unique_ptr<State> state_;
};

// What a frame of `options` needs besides the volume, estimated from above without allocating
// it, so that a caller can hold frames to a memory limit before it starts one (the pcube CLI's
// --max-memory). octree: the octree's storage and the temporaries of its build (0 when
// `octree_built`); frame: Frame's per-pixel buffers; tables: the quantization tables (quantized
// rays); tiles: per-tile statistics and the thread slots' batch buffers for `threads` slots.
struct FrameMemory {
  std::uint64_t octree = 0, frame = 0, tables = 0, tiles = 0;
  std::uint64_t total() const { return octree + frame + tables + tiles; }
};
// Frame's buffers alone: hit, t, position, normal, rgb (32 bytes a pixel).
std::uint64_t FrameBufferBytes(int width, int height);
Result<FrameMemory> EstimateFrameMemory(const Volume& volume, const RenderOptions& options, int threads, bool octree_built);

// Checks options that do not depend on the volume (iso finite, steps ≥ 1, the camera's
// ValidateCamera, ...).
Status ValidateOptions(const RenderOptions& options);

// The values the kernels' arithmetic supports. Every frame forms P − iso (filter.h,
// GatherSupport) and everything after it scales with M = max |P − iso| over the samples: S,
// C_n, the Bernstein coefficients and the gradient grow by at most a few thousand times M, and
// the gradient's squared length is taken in double. So M must stay well inside the precision's
// range: M ≤ limit keeps every intermediate finite, M ≥ floor keeps it clear of subnormals.
// An isovalue outside the samples' range is first moved towards it (EffectiveIsovalue), which
// changes no pixel: above the range nothing is hit, below it every ray hits the domain's face.
// A volume beyond the limits is refused with a message, never rendered wrongly; so is one with
// a NaN or infinite sample.
inline constexpr double kFloatValueLimit = 1e30, kFloatValueFloor = 1e-30;
inline constexpr double kDoubleValueLimit = 1e150, kDoubleValueFloor = 1e-150;
// The isovalue the kernels use for `iso` on samples in [lo, hi]: iso itself inside the range
// and up to one range width (or 1e-12 of the values' magnitude, if wider) beyond it; clamped
// there otherwise.
double EffectiveIsovalue(double iso, double lo, double hi);
// Fails, naming `name`, when samples in [lo, hi] at `iso` exceed the limits of `precision`.
Status CheckValueRange(const std::string& name, double lo, double hi, double iso, Precision precision);

}  // namespace pcube
