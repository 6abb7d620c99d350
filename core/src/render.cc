// The renderer: a frame set up (view, quantized rays, buffers), its tiles handed to the executor
// — each walked front to back by FrameWalk (frame_walk.h: walk, pair batching, crossing, hit
// writing) — and their statistics summed; the options checked and the memory estimated.
#include "pcube/render.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <optional>

#include "pcube/brick.h"
#include "pcube/kernel.h"
#include "pcube/internal/debug_check.h"
#include "pcube/internal/enum_names.h"
#include "pcube/internal/octree.h"
#include "pcube/internal/quantization.h"
#include "frame_context.h"
#include "frame_scratch.h"
#include "frame_walk.h"
#include "hit_writing.h"
#include "pair_batch.h"
#include "ray_march.h"
#include "tile_coverage.h"

namespace pcube {
namespace {

class SerialExecutor final : public TileExecutor {
 public:
  int Slots() const override { return 1; }
  void Run(int tiles, const std::function<void(int, int)>& body) override {
    for (int t = 0; t < tiles; ++t) body(t, 0);
  }
};

// Whether no ExperimentalOptions switch turns a skip off (bound_skip is no skip of the walk).
bool AllSkipsOn(const ExperimentalOptions& e) { return e.cull_inside && e.occlusion && e.lazy_coefficients && e.brick_pixels; }

// The grid a frame is framed, clipped and capped as: the volume's, or a brick's whole grid.
struct FrameGrid {
  std::array<std::int64_t, 3> samples;
  CubePlacement place;
  bool brick = false;
};

// The pixels a brick's frame can hit: the bounding rectangle of its box's projected corners
// (ProjectedBounds; all of the image where a corner lies at or behind the eye's plane), widened
// by two pixels — more than the rounding of the walks' footprints and the quantized rays'
// half-pixel lists. x0 > x1 when the brick lies outside the image.
PixelRect BrickFootprint(const View& view, const CubePlacement& place, Filter filter) {
  const double o = CubeCentreOffset(filter) - 0.5;
  Box box;
  for (int a = 0; a < 3; ++a) {
    box.lo[a] = static_cast<double>(place.origin[a]) + o;
    box.hi[a] = static_cast<double>(place.origin[a] + place.cubes[a]) + o;
  }
  double r[4];
  if (!ProjectedBounds(view, box, r)) return {0, view.width - 1, 0, view.height - 1};
  constexpr double kMargin = 2;
  return {FirstCentre(r[0] - kMargin, 0, view.width - 1), LastCentre(r[1] + kMargin, 0, view.width - 1),
          FirstCentre(r[2] - kMargin, 0, view.height - 1), LastCentre(r[3] + kMargin, 0, view.height - 1)};
}

template <typename T>
Status RenderWith(const Volume& volume, const FrameGrid& grid, const MinMaxOctree& octree, const RenderOptions& opt,
                  const CubeKernel<T>* kernel, TileExecutor& executor, QuantizedRays<T>& tables, std::vector<Scratch<T>>& scratch,
                  LeafVerdicts& verdicts, Frame& frame) {
  const auto start = FrameClock::now();
  if (kernel == nullptr) {
    return Status::Error(std::string("--precision ") + (sizeof(T) == 4 ? "float" : "double") + ": no kernel was given for it");
  }
  auto view = MakeView(grid.samples, volume.spacing(), volume.name(), opt.camera);
  if (!view.ok()) return view.status();
  frame.width = view->width;
  frame.height = view->height;
  frame.view = view.value();
  frame.stats = FrameStats();
  const std::size_t pixels = static_cast<std::size_t>(frame.width) * frame.height;
  // Only the hit flags must start cleared: t, position, normal and rgb are written for every
  // hit (and rgb for every pixel) before they are read; misses get zeros in the AOV writer.
  frame.hit.resize(pixels);  // cleared by the tiles (RenderTile)
  frame.t.resize(pixels);
  frame.position.resize(3 * pixels);
  frame.normal.resize(3 * pixels);
  frame.rgb.resize(3 * pixels);
  const QuantizedRays<T>* qrays = nullptr;
  if (opt.rays == RayMode::kQuantized) {
    tables.Build(
        frame.view, opt.subdivisions, opt.ray_table, opt.crossing == Crossing::kPolynomial,
        [&executor](int count, const std::function<void(int)>& body) { executor.Run(count, [&body](int row, int) { body(row); }); });
    qrays = &tables;
  }
  const auto setup_end = FrameClock::now();

  const bool bytes = volume.type() == SampleType::kUInt8;
  T byte_values[256];
  for (int v = 0; v < (bytes ? 256 : 0); ++v) byte_values[v] = static_cast<T>(static_cast<double>(v) - opt.iso);
  const KeptRegion kept(frame.view, DomainBox(opt.filter, grid.samples));
  const bool leaf_verdicts = KeepsLeafVerdicts(octree.leaf_edge());
  if (leaf_verdicts) verdicts.Prepare(octree, opt.iso, static_cast<int>(sizeof(T)));
  const std::int64_t surface_leaves = leaf_verdicts ? static_cast<std::int64_t>(verdicts.marked()) : -1;
  const Walk chosen = FrameWalkOf(opt, frame.view, surface_leaves);
  const bool rays = chosen == Walk::kRays;
  const FrameContext<T> context{volume,
                                octree,
                                opt,
                                frame.view,
                                *kernel,
                                qrays,
                                frame,
                                kept,
                                bytes ? byte_values : nullptr,
                                leaf_verdicts ? &verdicts : nullptr,
                                grid.place};
  const int tiles_x = (frame.width + opt.tile - 1) / opt.tile, tiles_y = (frame.height + opt.tile - 1) / opt.tile;
  const int tiles = tiles_x * tiles_y;
  // Per-tile statistics go straight into the frame (each tile writes its own entry once, at its
  // end). The scratch slots belong to the Renderer and keep their capacity from frame to frame,
  // so a repeated frame allocates nothing for them.
  std::vector<FrameStats>& tile_stats = frame.tile_stats;
  tile_stats.assign(static_cast<std::size_t>(tiles), FrameStats());
  if (scratch.size() < static_cast<std::size_t>(executor.Slots())) scratch.resize(static_cast<std::size_t>(executor.Slots()));
  // A brick's frame walks only the tiles its box projects into; the others are misses.
  const PixelRect reach = grid.brick ? BrickFootprint(frame.view, grid.place, opt.filter)
                                     : PixelRect{0, frame.width - 1, 0, frame.height - 1};
  const FrameShader background(opt.shading, frame.view);
  auto run_tiles = [&](const auto& walk) {
    executor.Run(tiles, [&](int index, int slot) {
      Tile tile;
      tile.x0 = (index % tiles_x) * opt.tile;
      tile.y0 = (index / tiles_x) * opt.tile;
      tile.x1 = std::min(tile.x0 + opt.tile, frame.width);
      tile.y1 = std::min(tile.y0 + opt.tile, frame.height);
      if (tile.x1 <= reach.x0 || tile.x0 > reach.x1 || tile.y1 <= reach.y0 || tile.y0 > reach.y1) {
        for (int y = tile.y0; y < tile.y1; ++y) {
          std::fill_n(frame.hit.data() + static_cast<std::size_t>(y) * frame.width + tile.x0, tile.x1 - tile.x0, std::uint8_t{0});
        }
        ShadePixels(background, frame.view, tile.x0, tile.y0, tile.x1, tile.y1, frame, *kernel);
        return;
      }
      tile.remaining = static_cast<std::int64_t>(tile.x1 - tile.x0) * (tile.y1 - tile.y0);
      Scratch<T>& sc = scratch[static_cast<std::size_t>(slot)];
      tile.words = (tile.x1 - tile.x0 + 63) / 64;
      sc.coverage.assign(static_cast<std::size_t>(tile.words) * (tile.y1 - tile.y0), 0);
      tile.coverage = sc.coverage.data();
      FrameStats local;  // counted on the task's own stack, stored once: no false sharing
      walk.RenderTile(tile, sc, local);
      tile_stats[static_cast<std::size_t>(index)] = local;
    });
  };
  // A frame with every skip on walks with the skips as constants; one with an experimental
  // switch off, with them read from the options (frame_walk.h).
  if (rays) {
    run_tiles(RayMarch<T>(context));
  } else if (AllSkipsOn(opt.experimental)) {
    run_tiles(FrameWalk<T, false>(context));
  } else {
    run_tiles(FrameWalk<T, true>(context));
  }
  FrameStats& st = frame.stats;
  for (const auto& ts : tile_stats) {
    st.Add(ts);
    st.max_tile_ms = std::max(st.max_tile_ms, ts.traverse_ms + ts.shade_ms);
  }
  st.mean_tile_ms = tiles > 0 ? (st.traverse_ms + st.shade_ms) / tiles : 0;

  st.setup_ms = ElapsedMs(start, setup_end);
  st.table_bytes = qrays ? qrays->bytes() : 0;
  st.verdict_bytes = leaf_verdicts ? verdicts.bytes() : 0;
  st.surface_leaves = surface_leaves;
  st.tiles = tiles;
  st.threads = executor.Slots();
  st.kernel = kernel->Name();
  st.walk = chosen;
  st.total_ms = ElapsedMs(start, FrameClock::now());
  return Status();
}

}  // namespace

void TraversalWork::Add(const TraversalWork& o) {
  cubes_eager += o.cubes_eager;
  cubes_visited += o.cubes_visited;
  cubes_culled += o.cubes_culled;
  cubes_idle += o.cubes_idle;
  pairs_discarded += o.pairs_discarded;
  nodes_visited += o.nodes_visited;
  nodes_culled += o.nodes_culled;
  nodes_outside += o.nodes_outside;
  nodes_occluded += o.nodes_occluded;
}

void FrameStats::Add(const FrameStats& o) {
  relevant_rays += o.relevant_rays;
  ray_cube_pairs += o.ray_cube_pairs;
  pairs_bounded += o.pairs_bounded;
  work.Add(o.work);
  traverse_ms += o.traverse_ms;
  shade_ms += o.shade_ms;
}

std::unique_ptr<TileExecutor> MakeSerialExecutor() { return std::make_unique<SerialExecutor>(); }

std::int64_t ShadeFrame(const ShadingParams& shading, Frame* frame) {
  const std::size_t pixels = static_cast<std::size_t>(frame->width) * frame->height;
  PCUBE_DCHECK(frame->hit.size() == pixels && frame->normal.size() == 3 * pixels && frame->t.size() == pixels);
  frame->rgb.resize(3 * pixels);
  const FrameShader shader(shading, frame->view);
  return ShadePixels(shader, frame->view, 0, 0, frame->width, frame->height, *frame, *MakeScalarKernel<float>());
}

double EffectiveIsovalue(double iso, double lo, double hi) {
  double margin = std::max(hi - lo, 1e-12 * std::max(std::fabs(lo), std::fabs(hi)));
  if (!(margin > 0)) margin = 1;  // an all-zero volume
  return std::clamp(iso, lo - margin, hi + margin);
}

Status CheckValueRange(const std::string& name, double lo, double hi, double iso, Precision precision) {
  const double e = EffectiveIsovalue(iso, lo, hi);
  const double m = std::max(hi - e, e - lo);
  const bool is_double = precision == Precision::kDouble;
  const double limit = is_double ? kDoubleValueLimit : kFloatValueLimit;
  const double floor = is_double ? kDoubleValueFloor : kFloatValueFloor;
  char text[400];
  if (m > limit) {
    std::snprintf(text, sizeof text,
                  "%s: values %g .. %g at isovalue %g: |value - iso| reaches %g, beyond the %s kernels' limit of %g (%s)",
                  name.c_str(), lo, hi, iso, m, is_double ? "double" : "float", limit,
                  is_double ? "rescale the data" : "use --precision double, which supports up to 1e150, or rescale the data");
    return Status::Error(text);
  }
  if (m > 0 && m < floor) {
    std::snprintf(text, sizeof text,
                  "%s: values %g .. %g at isovalue %g: |value - iso| is at most %g, below the %s kernels' floor of %g (%s)",
                  name.c_str(), lo, hi, iso, m, is_double ? "double" : "float", floor,
                  is_double ? "rescale the data" : "use --precision double, which supports down to 1e-150, or rescale the data");
    return Status::Error(text);
  }
  return Status();
}

namespace {
constexpr internal::EnumNames<RayMode, 2> kRayModes{{{RayMode::kQuantized, "quantized"}, {RayMode::kExact, "exact"}}};
constexpr internal::EnumNames<Precision, 2> kPrecisions{{{Precision::kFloat, "float"}, {Precision::kDouble, "double"}}};
constexpr internal::EnumNames<Crossing, 2> kCrossings{{{Crossing::kPolynomial, "polynomial"}, {Crossing::kDirect, "direct"}}};
constexpr internal::EnumNames<Roots, 2> kRoots{{{Roots::kSampled, "sampled"}, {Roots::kExact, "exact"}}};
constexpr internal::EnumNames<BoundSkip, 3> kBoundSkips{
    {{BoundSkip::kAuto, "auto"}, {BoundSkip::kOn, "on"}, {BoundSkip::kOff, "off"}}};
constexpr internal::EnumNames<Walk, 3> kWalks{{{Walk::kAuto, "auto"}, {Walk::kRays, "rays"}, {Walk::kCubes, "cubes"}}};
}  // namespace

std::string_view RayModeName(RayMode mode) { return internal::EnumName(kRayModes, mode); }
std::string_view PrecisionName(Precision p) { return internal::EnumName(kPrecisions, p); }
std::string_view CrossingName(Crossing c) { return internal::EnumName(kCrossings, c); }
std::string_view RootsName(Roots r) { return internal::EnumName(kRoots, r); }
std::string_view BoundSkipName(BoundSkip b) { return internal::EnumName(kBoundSkips, b); }
Result<RayMode> ParseRayMode(std::string_view name) { return internal::ParseEnum(kRayModes, "ray mode", name); }
Result<Precision> ParsePrecision(std::string_view name) { return internal::ParseEnum(kPrecisions, "precision", name); }
Result<Crossing> ParseCrossing(std::string_view name) { return internal::ParseEnum(kCrossings, "crossing", name); }
Result<Roots> ParseRoots(std::string_view name) { return internal::ParseEnum(kRoots, "root finder", name); }
Result<BoundSkip> ParseBoundSkip(std::string_view name) { return internal::ParseEnum(kBoundSkips, "bound-skip setting", name); }
std::string_view WalkName(Walk w) { return internal::EnumName(kWalks, w); }
Result<Walk> ParseWalk(std::string_view name) { return internal::ParseEnum(kWalks, "walk", name); }

// A unit cube's footprint along image axis r spans Σ_a |inverse[r][a]| pixels (orthographic);
// perspective divides the pixel coordinates by the depth. Its area counts, not its width: an
// anisotropic volume's cubes can be narrow one way and wide the other.
Walk FrameWalkOf(const RenderOptions& o, const View& view, std::int64_t surface_leaves) {
  if (o.walk != Walk::kAuto) return o.walk;
  if (o.rays == RayMode::kQuantized) return Walk::kCubes;
  double width[2];  // a unit cube's: the half extents of a box reaching one cube either side
  FootprintHalfExtents(view, 1, 0, &width[0], &width[1]);
  // Perspective: at the middle of the depths the domain's bounding sphere spans.
  const double depth = view.perspective() ? std::max(0.5 * (view.t_near + view.t_far), 1e-300) : 1;
  const bool bricks = BricksDecidePixels(o, view);
  const double threshold = bricks ? kRayWalkBrickCubeArea : kRayWalkCubeArea;
  if (width[0] * width[1] / (depth * depth) >= threshold) return Walk::kCubes;
  // Cubes smaller than pixels: the bricks' walk costs what the surface's leaves cost, the rays
  // what the pixels do (each steps through the pyramid until its hit).
  if (bricks && surface_leaves >= 0) {
    const double pixels = static_cast<double>(view.width) * static_cast<double>(view.height);
    return static_cast<double>(surface_leaves) >= kRayWalkSurfaceLeaves * pixels ? Walk::kRays : Walk::kCubes;
  }
  return Walk::kRays;
}

Status ValidateOptions(const RenderOptions& o) {
  if (!std::isfinite(o.iso)) return Status::Error("--iso: the isovalue must be a finite number");
  PCUBE_RETURN_IF_ERROR(ValidateCamera(o.camera));
  if (o.camera.kind == CameraKind::kPerspective && o.rays == RayMode::kQuantized) {
    return Status::Error(
        "--rays quantized: the paper's quantized rays need an orthographic view (every cube projects to the same hexagon); "
        "use --rays exact with --camera perspective");
  }
  if (o.walk == Walk::kRays && o.rays == RayMode::kQuantized) {
    return Status::Error(
        "--walk rays: the paper's quantized rays come from the object-order walk's pixel lists; use --walk cubes (or auto) "
        "with --rays quantized");
  }
  if (o.steps < 1 || o.steps > 65536) return Status::Error("--steps: must be between 1 and 65536");
  if (o.subdivisions < 1 || o.subdivisions > 1024) return Status::Error("--subdivisions: must be between 1 and 1024");
  if (o.ray_table < 1 || o.ray_table > 4096) return Status::Error("--ray-table: must be between 1 and 4096");
  if (o.tile < 1 || o.tile > 16384) return Status::Error("--tile: must be between 1 and 16384");
  if (o.leaf_edge != 1 && o.leaf_edge != 2 && o.leaf_edge != 4 && o.leaf_edge != 8) {
    return Status::Error("--leaf: cubes per leaf edge must be 1, 2, 4 or 8");
  }
  return Status();
}

std::uint64_t FrameBufferBytes(int width, int height) {
  return static_cast<std::uint64_t>(std::max(width, 0)) * static_cast<std::uint64_t>(std::max(height, 0)) *
         (sizeof(std::uint8_t) + sizeof(float) * 7 + 3);
}

Result<FrameMemory> EstimateFrameMemory(const Volume& volume, const RenderOptions& o, int threads, bool octree_built) {
  PCUBE_RETURN_IF_ERROR(ValidateOptions(o));
  auto view = MakeView(volume, o.camera);
  if (!view.ok()) return view.status();
  FrameMemory m;
  const auto& d = volume.dims();
  const std::array<std::int64_t, 3> cubes{CubeCount(o.filter, d[0]), CubeCount(o.filter, d[1]), CubeCount(o.filter, d[2])};
  if (!octree_built) {
    std::uint64_t slots = 0;
    for (std::int64_t n : MinMaxOctree::Plan(cubes, o.leaf_edge).slots) slots += static_cast<std::uint64_t>(n);
    // The codes, plus the one-cube build's row of net points (NetRangeOfRow, octree.cc).
    m.octree = 4 * slots + 768 * static_cast<std::uint64_t>(cubes[0]);
  }
  m.frame = FrameBufferBytes(view->width, view->height);
  const std::uint64_t real = o.precision == Precision::kDouble ? 8 : 4;
  // A cube's footprint in pixels (its hexagon's bounding rectangle, one pixel of slack a side).
  const HexagonBounds hex = TemplateHexagon(view.value());
  const double footprint = (hex.a_max - hex.a_min + 2) * (hex.b_max - hex.b_min + 2);
  if (o.rays == RayMode::kQuantized) {
    // The pixel lists' entries, and one row of them being gathered per thread (quantization.cc),
    // up to twice its entries while it grows.
    const double entry = static_cast<double>(sizeof(QuantizedRays<float>::PixelEntry));
    const double lists = static_cast<double>(o.subdivisions) * footprint * entry * (o.subdivisions + 2.0 * std::max(threads, 1));
    const double rays = static_cast<double>(o.ray_table) * o.ray_table * static_cast<double>(64 + real * (kKTableSize + 8));
    m.tables = static_cast<std::uint64_t>(std::min(lists + rays, 1e19));
  }
  // Frames over bricked leaves keep their cubes' verdicts (leaf_verdicts.h), counted with the
  // frame's tables: at most LeafVerdicts::MaxBytes.
  if (KeepsLeafVerdicts(o.leaf_edge)) {
    m.tables += LeafVerdicts::MaxBytes(static_cast<std::uint64_t>(MinMaxOctree::Plan(cubes, o.leaf_edge).slots[0]));
  }
  const int tiles_x = (view->width + o.tile - 1) / o.tile, tiles_y = (view->height + o.tile - 1) / o.tile;
  // The slot's batch: fewer than kFlushPairs queued pairs, then one more cube's (at most its
  // footprint in the tile), each with a cube's S (pair_batch.h), besides the cube's own ray
  // buffers.
  // Seen in perspective, a cube near the eye may cover the whole tile.
  const double cube_pairs = view->perspective() ? static_cast<double>(o.tile) * o.tile
                                                : std::min(footprint, static_cast<double>(o.tile) * o.tile);
  const double batch = cube_pairs + static_cast<double>(PairBatch<float>::kFlushPairs);
  // Bricked leaves: each slot's LeafBlock (samples, the kernel's scratch, the cubes' ranges).
  const auto e = static_cast<std::uint64_t>(o.leaf_edge);
  const std::uint64_t brick = o.leaf_edge > 1 ? real * ((e + 2) * (e + 2) * (e + 2) + BrickScratchSize(o.leaf_edge) + 2 * e * e * e)
                                              : 0;
  m.tiles = static_cast<std::uint64_t>(tiles_x) * tiles_y * sizeof(FrameStats) +
            static_cast<std::uint64_t>(std::max(threads, 1)) *
                (static_cast<std::uint64_t>(batch * (56 + 36 * static_cast<double>(real)) +
                                            cube_pairs * (12 + 27 * static_cast<double>(real)) + o.tile * (o.tile / 8.0 + 8) + 65536) +
                 brick);
  return m;
}

struct Renderer::State {
  explicit State(const Volume& v) : volume(&v) {}
  const Volume* volume;
  std::optional<GridBrick> brick;  // the Renderer of a brick (brick.h)
  std::vector<std::unique_ptr<MinMaxOctree>> octrees;
  // Quantization tables, rebuilt per frame into the same storage (one Render at a time).
  QuantizedRays<float> rays_float;
  QuantizedRays<double> rays_double;
  // The tiles' scratch buffers, one set per executor thread slot, kept from frame to frame so
  // that a frame allocates nothing per slot.
  std::vector<Scratch<float>> float_slots;
  std::vector<Scratch<double>> double_slots;
  LeafVerdicts leaf_verdicts;  // over bricked leaves, kept from frame to frame at the same isovalue

  const MinMaxOctree& Octree(Filter filter, int leaf_edge, const Kernels* kernels) {
    for (const auto& o : octrees)
      if (o->filter() == filter && o->leaf_edge() == leaf_edge) return *o;
    if (brick) {
      const FrameGrid g = Grid(filter);
      MinMaxOctree::Window window{g.place.first, g.place.cubes, brick->value_min, brick->value_max};
      octrees.push_back(std::make_unique<MinMaxOctree>(*volume, filter, leaf_edge, kernels, window));
    } else {
      octrees.push_back(std::make_unique<MinMaxOctree>(*volume, filter, leaf_edge, kernels));
    }
    return *octrees.back();
  }
  // A whole volume's grid: its own cubes from (0, 0, 0). A brick's: the whole grid, the octree
  // over the brick's cubes, the volume's samples from BrickSamples' first.
  FrameGrid Grid(Filter filter) const {
    FrameGrid g;
    if (!brick) {
      g.samples = volume->dims();
      for (int a = 0; a < 3; ++a) g.place.cubes[a] = g.place.grid[a] = CubeCount(filter, g.samples[a]);
      return g;
    }
    g.samples = brick->grid;
    g.brick = true;
    const IndexBox samples = BrickSamples(*brick);
    for (int a = 0; a < 3; ++a) {
      g.place.origin[a] = brick->cubes.lo[a];
      g.place.first[a] = brick->cubes.lo[a] - samples.lo[a];  // cube c's first support sample is c − 1 or c either way
      g.place.cubes[a] = brick->cubes.hi[a] - brick->cubes.lo[a];
      g.place.grid[a] = CubeCount(brick->filter, brick->grid[a]);
    }
    return g;
  }
};

Renderer::Renderer(const Volume& volume) : state_(std::make_unique<State>(volume)) {}
Renderer::Renderer(const Volume& samples, const GridBrick& brick) : state_(std::make_unique<State>(samples)) { state_->brick = brick; }
Renderer::~Renderer() = default;
Renderer::Renderer(Renderer&&) noexcept = default;
Renderer& Renderer::operator=(Renderer&&) noexcept = default;

const Volume& Renderer::volume() const {
  PCUBE_DCHECK(state_ != nullptr);
  return *state_->volume;
}

std::size_t Renderer::BuildAcceleration(Filter filter, int leaf_edge, const Kernels* kernels) {
  PCUBE_DCHECK(state_ != nullptr);
  if (state_->brick && filter != state_->brick->filter) return 0;  // its frames refuse that filter
  return state_->Octree(filter, leaf_edge, kernels).bytes();
}

Status Renderer::Render(const RenderOptions& options, const Kernels& kernels, TileExecutor& executor, Frame* frame) {
  if (!state_) return Status::Error("Renderer: moved from, it holds no volume (render with the Renderer it was moved to)");
  PCUBE_RETURN_IF_ERROR(ValidateOptions(options));
  State& st = *state_;
  const Volume& volume = *st.volume;
  if (st.brick) {
    PCUBE_RETURN_IF_ERROR(CheckBrick(*st.brick, &volume));
    if (st.brick->filter != options.filter) {
      return Status::Error("--filter " + std::string(FilterName(options.filter)) + ": this brick was cut from the " +
                           std::string(FilterName(st.brick->filter)) + " filter's cubes");
    }
  }
  const MinMaxOctree& octree = st.Octree(options.filter, options.leaf_edge, &kernels);
  if (!octree.samples_finite()) return Status::Error(volume.name() + ": the volume has NaN or infinite samples");
  const FrameGrid grid = st.Grid(options.filter);
  PCUBE_RETURN_IF_ERROR(CheckValueRange(volume.name(), octree.sample_min(), octree.sample_max(), options.iso, options.precision));
  RenderOptions effective = options;
  effective.iso = EffectiveIsovalue(options.iso, octree.sample_min(), octree.sample_max());
  if (options.precision == Precision::kDouble) {
    return RenderWith<double>(volume, grid, octree, effective, kernels.d.get(), executor, st.rays_double, st.double_slots,
                              st.leaf_verdicts, *frame);
  }
  return RenderWith<float>(volume, grid, octree, effective, kernels.f.get(), executor, st.rays_float, st.float_slots, st.leaf_verdicts,
                           *frame);
}

Result<Frame> Renderer::Render(const RenderOptions& options, const Kernels& kernels, TileExecutor& executor) {
  Frame frame;
  PCUBE_RETURN_IF_ERROR(Render(options, kernels, executor, &frame));
  return frame;
}

Result<Frame> Renderer::Render(const RenderOptions& options, const Kernels& kernels) {
  auto serial = MakeSerialExecutor();
  return Render(options, kernels, *serial);
}

Result<Frame> Renderer::Render(const RenderOptions& options) { return Render(options, ScalarKernels()); }

}  // namespace pcube
