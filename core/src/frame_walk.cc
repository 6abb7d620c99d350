#include "frame_walk.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>

namespace pcube {
namespace {

// The i-th child in front-to-back order: i's bits (x, y, z) flipped on the axes where the far
// child comes first.
int FlippedOctant(int i, const int flip[3]) {
  return ((i & 1) ^ flip[0]) | ((((i >> 1) & 1) ^ flip[1]) << 1) | ((((i >> 2) & 1) ^ flip[2]) << 2);
}

}  // namespace

template <typename T, bool kExperimental>
FrameWalk<T, kExperimental>::FrameWalk(const FrameContext<T>& ctx)
    : ctx_(ctx), perspective_(ctx.view.perspective()), batcher_(ctx), crossings_(ctx), hits_(ctx), net_(ctx.octree, ctx.opt.iso) {
  const MinMaxOctree& octree = ctx.octree;
  const RenderOptions& opt = ctx.opt;
  for (int a = 0; a < 3; ++a) {
    cubes_[a] = ctx.place.cubes[a];
    flip_[a] = ctx.view.dir[a] < 0 ? 1 : 0;
  }
  for (int o = 0; o < 8; ++o) child_order_[o] = FlippedOctant(o, flip_);
  iso_code_ = octree.IsoCode(opt.iso);
  leaf_edge_ = octree.leaf_edge();
  PCUBE_DCHECK((ctx.leaf_verdicts != nullptr) == KeepsLeafVerdicts(leaf_edge_));
  // A footprint is the projected box's bounding rectangle widened by a margin: half a pixel for
  // the quantized rays, whose pixel lists hold the pixels of a cube centre's quantized sub-pixel
  // cell (quantization.h); for exact rays only the rounding of the walk's accumulated centres
  // (kExactFootprintMargin). Zoomed out, where cubes are smaller than pixels, most cubes then
  // cover no pixel centre and are skipped unvisited.
  margin_ = ctx.qrays != nullptr ? 0.5 : kExactFootprintMargin;
  FootprintHalfExtents(ctx.view, 0.5, margin_, &cube_extent_a_, &cube_extent_b_);
  PrepareLevels();
  // A brick's pixels together where its cubes are small on screen: zoomed in, a brick covers
  // hundreds of pixels, each pixel's test would cost what a cube's pass costs, and a batch of 48
  // pairs from a few large cubes would recompute their S once per batch.
  const double cube_area = 4 * (cube_extent_a_ - margin_) * (cube_extent_b_ - margin_);
  brick_pixels_ = BricksDecidePixels(opt, ctx.view) && cube_area <= kBrickPixelsCubeArea;
  if (brick_pixels_) brick_tables_.emplace(ctx.view.du.data(), ctx.view.dv.data(), ctx.view.dir.data(), flip_);
}

template <typename T, bool kExperimental>
void FrameWalk<T, kExperimental>::RenderTile(Tile tile, Scratch<T>& sc, FrameStats& st) const {
  const auto t0 = FrameClock::now();
  Frame& frame = ctx_.frame;
  const MinMaxOctree& octree = ctx_.octree;
  // The tile clears its own hit flags (every pixel belongs to one tile, and a tile reads only
  // its own): cleared by the frame's thread instead, every line of the buffer would start the
  // frame in that thread's cache and move to the tile's.
  for (int y = tile.y0; y < tile.y1; ++y) {
    std::uint8_t* row = frame.hit.data() + static_cast<std::size_t>(y) * frame.width;
    std::fill(row + tile.x0, row + tile.x1, std::uint8_t{0});
  }
  sc.batch.Clear();
  if (octree.levels() > 0 && perspective_) {
    if (tile.remaining > 0 && !RootCulled(st)) VisitFromEye(octree.levels() - 1, 0, 0, 0, tile, sc, st);
    WriteBatch(tile, sc, st);
  } else if (octree.levels() > 0) {
    // The root's full box: 2^(levels-1) cubes per axis from cube 0.
    const double half = 0.5 * static_cast<double>((std::int64_t{1} << (octree.levels() - 1)) * leaf_edge_ - 1);
    const Vec3 first = ctx_.Centre(0, 0, 0);
    double ac, bc, tc;
    ctx_.view.Project({first[0] + half, first[1] + half, first[2] + half}, &ac, &bc, &tc);
    if (tile.remaining > 0 && !RootCulled(st)) Visit(octree.levels() - 1, 0, 0, 0, ac, bc, tc, tile, sc, st);
    WriteBatch(tile, sc, st);  // what the walk left queued
  }
  const auto t1 = FrameClock::now();
  st.relevant_rays += hits_.Shade(tile);
  const auto t2 = FrameClock::now();
  st.traverse_ms += ElapsedMs(t0, t1);
  st.shade_ms += ElapsedMs(t1, t2);
}

// Whether node (x, y, z) at `level` is left out by its codes: outside the grid (the pyramid's
// nodes cover whole powers of two), wholly below the isovalue, or — a node entirely above it
// that does not touch the domain boundary — only reached by rays that already hit in the cube
// before it (the field is continuous). "Above" by at least one code step: where the bound
// equals iso (the control net reaches its minimum at a corner, e.g. (0 + 200)/2 = 100 = iso),
// the cube before would meet iso exactly at their common face, and rounding must not decide
// whether that ray hits there or far behind. Tested by the parent, before a call per child.
template <typename T, bool kExperimental>
[[gnu::always_inline]] inline bool FrameWalk<T, kExperimental>::Culled(int level, std::int64_t x, std::int64_t y, std::int64_t z,
                                                                       std::uint32_t lo, std::uint32_t hi, FrameStats& st) const {
  const auto& d = ctx_.octree.LevelDims(level);
  if (x >= d[0] || y >= d[1] || z >= d[2]) return true;
  bool culled = hi < iso_code_;
  // With clipping (or a perspective eye, whose rays start at the near depth) a node that no ray
  // keeps is culled, and one that a cutting surface reaches is not "only entered from the cube
  // before": rays may start inside it.
  if (!culled && ctx_.kept.Cuts()) culled = ctx_.kept.Outside(NodeBox(level, x, y, z));
  if (!culled && CullInside() && lo > iso_code_) {
    const std::int64_t c[3] = {x, y, z};
    bool boundary = false;
    const std::int64_t span = (std::int64_t{1} << level) * leaf_edge_;
    for (int a = 0; a < 3; ++a) boundary |= ctx_.place.OnGridFace(a, c[a] * span, (c[a] + 1) * span);
    if (!boundary && ctx_.kept.Cuts()) boundary = ctx_.kept.Touches(NodeBox(level, x, y, z));
    culled = !boundary;
  }
  if (culled) st.work.nodes_culled++;
  return culled;
}

template <typename T, bool kExperimental>
bool FrameWalk<T, kExperimental>::RootCulled(FrameStats& st) const {
  const int root = ctx_.octree.levels() - 1;
  const auto& d = ctx_.octree.LevelDims(root);
  if (d[0] == 0 || d[1] == 0 || d[2] == 0) return true;  // a grid without cubes
  std::uint32_t lo, hi;
  ctx_.octree.Codes(root, 0, 0, 0, &lo, &hi);
  return Culled(root, 0, 0, 0, lo, hi, st);
}

// Front to back: children in binary order of their coordinates flipped by the sign of the view
// direction on each axis (a linear extension of the order in which any ray meets them).
// Nodes are walked with the centre and footprint of their full (unclipped) box, 2^level cubes
// per axis: conservative for nodes cut by the grid's edge, and the child centres follow from
// the parent's by per-level offsets (no projection per node). A visited node is one its parent
// found not culled (Culled) while the tile still had pixels without a hit.
template <typename T, bool kExperimental>
void FrameWalk<T, kExperimental>::Visit(int level, std::int64_t x, std::int64_t y, std::int64_t z, double ac, double bc, double tc,
                                        Tile& tile, Scratch<T>& sc, FrameStats& st) const {
  if (FootprintSkipped(tile, ac, bc, extent_a_[level], extent_b_[level], st)) return;
  if (level == 0) {
    ProcessLeaf(x, y, z, ac, bc, tile, sc, st);
    return;
  }
  st.work.nodes_visited++;
  const double* off = child_offset_[level].data();
  std::uint32_t lo[8], hi[8];
  ctx_.octree.ChildCodes(level, x, y, z, lo, hi);
  for (int o = 0; o < 8; ++o) {
    const int oct = child_order_[o];
    const std::int64_t cx = 2 * x + (oct & 1), cy = 2 * y + ((oct >> 1) & 1), cz = 2 * z + (oct >> 2);
    if (tile.remaining == 0) return;
    if (Culled(level - 1, cx, cy, cz, lo[oct], hi[oct], st)) continue;
    if (level == 1) {  // the children are leaves: Visit's level 0 here, without a call per leaf
      const double a = ac + off[3 * oct], b = bc + off[3 * oct + 1];
      if (FootprintSkipped(tile, a, b, extent_a_[0], extent_b_[0], st)) continue;
      ProcessLeaf(cx, cy, cz, a, b, tile, sc, st);
      continue;
    }
    Visit(level - 1, cx, cy, cz, ac + off[3 * oct], bc + off[3 * oct + 1], tc + off[3 * oct + 2], tile, sc, st);
  }
}

// Perspective: the same walk with each node's box projected, and its children ordered by the
// eye's side of its split planes (on each axis the child holding the eye's side first: a linear
// extension of the order in which any ray from the eye meets them).
template <typename T, bool kExperimental>
void FrameWalk<T, kExperimental>::VisitFromEye(int level, std::int64_t x, std::int64_t y, std::int64_t z, Tile& tile, Scratch<T>& sc,
                                               FrameStats& st) const {
  PixelRect rect;
  if (BoxSkipped(tile, NodeBox(level, x, y, z), &rect, st)) return;
  if (level == 0) {
    if (leaf_edge_ == 1) {
      ProcessCube(x, y, z, 0, 0, 0, {}, &rect, true, tile, sc, st);
    } else {
      ProcessLeaf(x, y, z, 0, 0, tile, sc, st);
    }
    return;
  }
  st.work.nodes_visited++;
  int flip[3];
  const double o = CubeCentreOffset(ctx_.opt.filter);
  const std::int64_t c[3] = {x, y, z};
  for (int a = 0; a < 3; ++a) {
    const double split = static_cast<double>((2 * c[a] + 1) * (std::int64_t{1} << (level - 1)) * leaf_edge_ + ctx_.place.origin[a]) +
                         o - 0.5;
    flip[a] = ctx_.view.origin[a] >= split ? 1 : 0;
  }
  std::uint32_t lo[8], hi[8];
  ctx_.octree.ChildCodes(level, x, y, z, lo, hi);
  for (int i = 0; i < 8; ++i) {
    const int oct = FlippedOctant(i, flip);
    const std::int64_t cx = 2 * x + (oct & 1), cy = 2 * y + ((oct >> 1) & 1), cz = 2 * z + (oct >> 2);
    if (tile.remaining == 0) return;
    if (!Culled(level - 1, cx, cy, cz, lo[oct], hi[oct], st)) VisitFromEye(level - 1, cx, cy, cz, tile, sc, st);
  }
}

template <typename T, bool kExperimental>
Box FrameWalk<T, kExperimental>::CubesBox(const std::int64_t c0[3], const std::int64_t c1[3]) const {
  const double o = CubeCentreOffset(ctx_.opt.filter);
  Box b;
  for (int a = 0; a < 3; ++a) {
    b.lo[a] = static_cast<double>(c0[a] + ctx_.place.origin[a]) + o - 0.5;
    b.hi[a] = static_cast<double>(c1[a] + ctx_.place.origin[a]) + o - 0.5;
  }
  return b;
}

template <typename T, bool kExperimental>
Box FrameWalk<T, kExperimental>::NodeBox(int level, std::int64_t x, std::int64_t y, std::int64_t z) const {
  const std::int64_t c[3] = {x, y, z};
  std::int64_t c0[3], c1[3];
  for (int a = 0; a < 3; ++a) {
    const std::int64_t span = (std::int64_t{1} << level) * leaf_edge_;
    c0[a] = std::min(c[a] * span, cubes_[a]);
    c1[a] = std::min((c[a] + 1) * span, cubes_[a]);
  }
  return CubesBox(c0, c1);
}

// Perspective: the pixel centres the box's projection may hold (ProjectedBounds).
template <typename T, bool kExperimental>
bool FrameWalk<T, kExperimental>::BoxSkipped(const Tile& tile, const Box& box, PixelRect* rect, FrameStats& st) const {
  double r[4];
  if (!ProjectedBounds(ctx_.view, box, r)) {  // reaches the eye's plane: any pixel may see it
    *rect = {tile.x0, tile.x1 - 1, tile.y0, tile.y1 - 1};
    return RectSkipped(tile, *rect, st);
  }
  *rect = {FirstCentre(r[0] - margin_, tile.x0, tile.x1 - 1), LastCentre(r[1] + margin_, tile.x0, tile.x1 - 1),
           FirstCentre(r[2] - margin_, tile.y0, tile.y1 - 1), LastCentre(r[3] + margin_, tile.y0, tile.y1 - 1)};
  return RectSkipped(tile, *rect, st);
}

template <typename T, bool kExperimental>
bool FrameWalk<T, kExperimental>::RectSkipped(const Tile& tile, const PixelRect& r, FrameStats& st) const {
  if (r.x0 > r.x1 || r.y0 > r.y1) {
    st.work.nodes_outside++;
    return true;
  }
  if (Occlusion() && tile.Covered(r.x0, r.x1, r.y0, r.y1)) {
    st.work.nodes_occluded++;
    return true;
  }
  return false;
}

template <typename T, bool kExperimental>
void FrameWalk<T, kExperimental>::BrickOrder(int a, std::int64_t first, int n, int* order) const {
  if (!perspective_) {
    for (int i = 0; i < n; ++i) order[i] = flip_[a] ? n - 1 - i : i;
    return;
  }
  // The cube holding the eye's coordinate (clamped to the brick), then alternately one further
  // on each side: along a ray from the eye the cube index moves away from the eye's, so its
  // rank here only grows, and so does the (k, j, i) order of the ranks.
  const double e = ctx_.view.origin[a] - CubeCentreOffset(ctx_.opt.filter) - static_cast<double>(first + ctx_.place.origin[a]);
  const int m = static_cast<int>(std::clamp(std::floor(e + 0.5), 0.0, static_cast<double>(n - 1)));
  int count = 0;
  order[count++] = m;
  for (int d = 1; count < n; ++d) {
    if (m - d >= 0) order[count++] = m - d;
    if (m + d < n) order[count++] = m + d;
  }
}

// Whether a node or cube centred at pixel (a, b) with footprint half extents (ea, eb) can be
// skipped: its footprint holds no pixel centre of the tile (outside), or — the traversal being
// front to back for every ray, so a pixel with a hit cannot get an earlier one — every pixel of
// the tile it holds already has a hit (occluded).
template <typename T, bool kExperimental>
[[gnu::always_inline]] inline bool FrameWalk<T, kExperimental>::FootprintSkipped(const Tile& tile, double a, double b, double ea,
                                                                                 double eb, FrameStats& st) const {
  // The pixels whose centres it holds, clamped to the tile before the conversion: zoomed in, a
  // node's footprint can span more pixels than an int holds.
  const PixelRect rect{FirstCentre(a - ea, tile.x0, tile.x1 - 1), LastCentre(a + ea, tile.x0, tile.x1 - 1),
                       FirstCentre(b - eb, tile.y0, tile.y1 - 1), LastCentre(b + eb, tile.y0, tile.y1 - 1)};
  return RectSkipped(tile, rect, st);
}

// Per level: the footprint's half extents in pixels and the projected offsets from a node's
// centre to its children's (index (bz·4 + by·2 + bx)·3 + {a, b, t}).
template <typename T, bool kExperimental>
void FrameWalk<T, kExperimental>::PrepareLevels() {
  const View& view = ctx_.view;
  const int levels = ctx_.octree.levels();
  extent_a_.resize(levels);
  extent_b_.resize(levels);
  child_offset_.resize(levels);
  for (int l = 0; l < levels; ++l) {
    FootprintHalfExtents(view, 0.5 * static_cast<double>((std::int64_t{1} << l) * leaf_edge_), margin_, &extent_a_[l], &extent_b_[l]);
    for (int oct = 0; oct < 8; ++oct) {
      const double step = l > 0 ? 0.5 * static_cast<double>((std::int64_t{1} << (l - 1)) * leaf_edge_) : 0;
      const Vec3 delta{((oct & 1) ? step : -step), (((oct >> 1) & 1) ? step : -step), ((oct >> 2) ? step : -step)};
      for (int r = 0; r < 3; ++r) {
        child_offset_[l][3 * oct + r] = view.inverse[r][0] * delta[0] + view.inverse[r][1] * delta[1] + view.inverse[r][2] * delta[2];
      }
    }
  }
}

// The verdicts on the cubes of a leaf's rows (`rows`: bit j of rows[k] for row (j, k)), as the
// words LeafBlock::Verdicts gives: kept from earlier frames or tiles where the leaf has a slot
// and they are known (leaf_verdicts.h, leaves of ≤ 64 cubes), which returns true; otherwise
// found from the leaf's samples (sc.block, which then also gives the cubes their supports) and
// kept where the leaf has a slot. Leaves of more than 64 cubes have no words: their cubes'
// verdicts are the block's net ranges.
template <typename T, bool kExperimental>
bool FrameWalk<T, kExperimental>::RowVerdicts(std::int64_t x, std::int64_t y, std::int64_t z, std::int64_t slot,
                                              const std::uint8_t* rows, Scratch<T>& sc, std::uint64_t* not_below,
                                              std::uint64_t* above) const {
  const int e = leaf_edge_;
  LeafVerdicts* verdicts = ctx_.leaf_verdicts;
  std::uint32_t wanted = 0;  // bit j + e·k: row (j, k)
  if (verdicts != nullptr)
    for (int k = 0; k < e; ++k) wanted |= static_cast<std::uint32_t>(rows[k]) << (e * k);
  const bool known = slot != LeafVerdicts::kNoSlot && (verdicts->KnownRows(slot) & wanted) == wanted;
  *not_below = 0, *above = 0;
  if (known) {
    *not_below = verdicts->NotBelow(slot), *above = verdicts->Above(slot);
    return true;
  }
  sc.block.Fill(ctx_.volume, ctx_.opt.filter, ctx_.kernel, ctx_.Local(0, x * e), ctx_.Local(1, y * e), ctx_.Local(2, z * e), e,
                ctx_.opt.iso, rows);
  if (verdicts != nullptr) sc.block.Verdicts(wanted, net_.cull_below, net_.inside_from, not_below, above);
  if (slot != LeafVerdicts::kNoSlot) verdicts->Store(slot, wanted, *not_below, *above);
  return false;
}

// The cubes of a leaf, front to back (each axis in the direction of the view). A one-cube
// leaf's bounds and footprint were tested by Visit. A brick's rows of cubes (along x) have their
// footprints tested first, against the tile and its coverage: zoomed out many hold no pixel
// centre, and behind the tile's hits many have nothing left to find. Only the other rows are
// decided: by the verdicts kept from an earlier frame or tile at this isovalue, else from their
// samples and their cubes' control-net ranges (LeafBlock), by the same rule and code thresholds
// as a one-cube leaf (NetThresholds), so that every leaf size culls the same cubes; each cube
// left is then tested by its own footprint (with exact orthographic rays, by the batcher's pass
// over the footprint's pixels, which a separate test would only repeat). Bricks of small cubes
// under exact orthographic rays decide their pixels together instead (ProcessBrickPixels).
template <typename T, bool kExperimental>
void FrameWalk<T, kExperimental>::ProcessLeaf(std::int64_t x, std::int64_t y, std::int64_t z, double ac, double bc, Tile& tile,
                                              Scratch<T>& sc, FrameStats& st) const {
  const int e = leaf_edge_;
  if (e == 1) {
    ProcessCubeAt(x, y, z, tile, sc, st);
    return;
  }
  if (brick_pixels_) {
    ProcessBrickPixels(x, y, z, ac, bc, tile, sc, st);
    return;
  }
  const int in_grid[3] = {static_cast<int>(std::min<std::int64_t>(e, cubes_[0] - x * e)),
                          static_cast<int>(std::min<std::int64_t>(e, cubes_[1] - y * e)),
                          static_cast<int>(std::min<std::int64_t>(e, cubes_[2] - z * e))};
  // A row's footprint: the box of its in-grid cubes, centred between its first and last.
  const double half_row = 0.5 * (in_grid[0] - 1);
  const double row_ea = cube_extent_a_ + std::fabs(ctx_.view.inverse[0][0]) * half_row;
  const double row_eb = cube_extent_b_ + std::fabs(ctx_.view.inverse[1][0]) * half_row;
  std::uint8_t rows[LeafBlock<T>::kMaxEdge] = {};  // bit j of rows[k]: row (j, k)
  bool any = false;
  for (int k = 0; k < in_grid[2]; ++k)
    for (int j = 0; j < in_grid[1]; ++j) {
      if (perspective_) {
        const std::int64_t c0[3] = {x * e, y * e + j, z * e + k}, c1[3] = {x * e + in_grid[0], y * e + j + 1, z * e + k + 1};
        PixelRect rect;
        if (BoxSkipped(tile, CubesBox(c0, c1), &rect, st)) continue;
      } else {
        const Vec3 c = ctx_.Centre(x * e, y * e + j, z * e + k);
        double a, b, t;
        ctx_.view.Project({c[0] + half_row, c[1], c[2]}, &a, &b, &t);
        if (FootprintSkipped(tile, a, b, row_ea, row_eb, st)) continue;
      }
      rows[k] = static_cast<std::uint8_t>(rows[k] | (1u << j));
      any = true;
    }
  if (!any) return;
  LeafBlock<T>& block = sc.block;
  LeafVerdicts* verdicts = ctx_.leaf_verdicts;
  std::uint64_t not_below = 0, above = 0;
  const bool known = RowVerdicts(x, y, z, VerdictSlot(x, y, z), rows, sc, &not_below, &above);
  // Cube c's verdict: from the words, or (leaves of more than 64 cubes) from its net's range.
  auto below_at = [&](int c) { return verdicts != nullptr ? ((not_below >> c) & 1) == 0 : block.NetBelow(c, net_.cull_below); };
  auto above_at = [&](int c) { return verdicts != nullptr ? ((above >> c) & 1) != 0 : block.NetAbove(c, net_.inside_from); };
  const bool inside = CullInside();
  int order[3][LeafBlock<T>::kMaxEdge];
  BrickOrder(0, x * e, in_grid[0], order[0]);
  BrickOrder(1, y * e, in_grid[1], order[1]);
  BrickOrder(2, z * e, in_grid[2], order[2]);
  for (int kk = 0; kk < in_grid[2]; ++kk) {
    const int k = order[2][kk];
    const std::int64_t ck = z * e + k;
    for (int jj = 0; jj < in_grid[1]; ++jj) {
      const int j = order[1][jj];
      if (((rows[k] >> j) & 1) == 0) continue;
      const std::int64_t cj = y * e + j;
      // Each cube's verdict, the row in one branch-free pass: 0 below the isovalue, 1 above it
      // (culled unless on the domain's boundary), 2 to visit.
      std::uint8_t verdict[LeafBlock<T>::kMaxEdge];
      int to_visit = 0;
      for (int i = 0; i < in_grid[0]; ++i) {
        const int c = i + e * (j + e * k);
        verdict[i] = static_cast<std::uint8_t>(below_at(c) ? 0 : inside && above_at(c) ? 1 : 2);
        to_visit |= verdict[i];
      }
      if (to_visit == 0) {  // the whole row lies below the isovalue
        st.work.cubes_culled += in_grid[0];
        continue;
      }
      for (int ii = 0; ii < in_grid[0]; ++ii) {
        const int i = order[0][ii];
        const std::int64_t ci = x * e + i;
        const CubePlacement& place = ctx_.place;
        bool culled = verdict[i] == 0 || (verdict[i] == 1 && !(place.OnGridFace(0, ci, ci + 1) || place.OnGridFace(1, cj, cj + 1) ||
                                                               place.OnGridFace(2, ck, ck + 1)));
        // As for nodes (Culled): what the clipping removes, and no "inside" culling where it cuts.
        if (ctx_.kept.Cuts() && verdict[i] != 0) {
          const std::int64_t c0[3] = {ci, cj, ck}, c1[3] = {ci + 1, cj + 1, ck + 1};
          const Box box = CubesBox(c0, c1);
          culled = ctx_.kept.Outside(box) || (culled && !ctx_.kept.Touches(box));
        }
        if (culled) {
          st.work.cubes_culled++;
          continue;
        }
        // The support only for a cube with a pair: from the block where this walk filled it,
        // else gathered by the batcher (FrameContext::Support: the same values).
        const BlockCube from = known ? BlockCube{} : BlockCube{&block, i, j, k};
        if (perspective_) {
          const std::int64_t c0[3] = {ci, cj, ck}, c1[3] = {ci + 1, cj + 1, ck + 1};
          PixelRect rect;
          if (BoxSkipped(tile, CubesBox(c0, c1), &rect, st)) continue;
          ProcessCube(ci, cj, ck, 0, 0, 0, from, &rect, true, tile, sc, st);
          continue;
        }
        double a, b, t;
        ctx_.view.Project(ctx_.Centre(ci, cj, ck), &a, &b, &t);
        // Exact rays: the batcher's own pass over the footprint's pixels is the test (a cube of
        // a row with pending pixels mostly has some too); the quantized rays' footprint has a
        // half-pixel margin the pixel lists do not.
        const bool tested = ctx_.qrays != nullptr;
        if (tested && FootprintSkipped(tile, a, b, cube_extent_a_, cube_extent_b_, st)) continue;
        ProcessCube(ci, cj, ck, a, b, t, from, nullptr, tested, tile, sc, st);
      }
    }
  }
}

// A 4³ brick whose cubes are small on screen, its pending pixels decided together: each pixel's
// ray gives the word of cubes it may cross (BrickRayTables), their union the rows whose verdicts
// are needed (kept where every such row was decided before, else found from the brick's samples
// as ProcessLeaf finds them; the verdicts kept for the decided rows also drop each pixel whose
// ray meets only culled cubes before the cubes' pixel lists are made), and the live
// cubes' words, turned into each live cube's pixels, the pairs: front to back, cube by cube, each
// pixel without a hit yet whose ray crosses the cube inside its footprint (OrthographicPair's
// interval and segment, kept by its flags: QueueListed) —
// the pairs, order and batches of ProcessLeaf's cube by cube passes, without a footprint test
// per row and cube or a pass over pixels no ray of which meets the cube. A brick with more than
// 64 pending pixels (cubes of several pixels) takes them 64 at a time, each run front to back:
// every ray still meets its cubes in order, so the hits are the same, the batches not.
template <typename T, bool kExperimental>
void FrameWalk<T, kExperimental>::ProcessBrickPixels(std::int64_t x, std::int64_t y, std::int64_t z, double ac, double bc, Tile& tile,
                                                     Scratch<T>& sc, FrameStats& st) const {
  constexpr int e = 4;
  const int pa0 = FirstCentre(ac - extent_a_[0], tile.x0, tile.x1 - 1), pa1 = LastCentre(ac + extent_a_[0], tile.x0, tile.x1 - 1);
  const int pb0 = FirstCentre(bc - extent_b_[0], tile.y0, tile.y1 - 1), pb1 = LastCentre(bc + extent_b_[0], tile.y0, tile.y1 - 1);
  const std::int64_t first[3] = {x * e, y * e, z * e};
  int in_grid[3];
  for (int a = 0; a < 3; ++a) in_grid[a] = static_cast<int>(std::min<std::int64_t>(e, cubes_[a] - first[a]));
  const bool whole = in_grid[0] == e && in_grid[1] == e && in_grid[2] == e;
  const std::uint64_t grid_mirrored = whole ? ~std::uint64_t{0} : MirrorBrickBits(BrickBox(in_grid[0], in_grid[1], in_grid[2]), flip_);
  double a0, b0, t0;
  ctx_.view.Project(ctx_.Centre(first[0], first[1], first[2]), &a0, &b0, &t0);
  const BrickRayTables::Brick brick(*brick_tables_, a0, b0, flip_);
  // Culled: below the isovalue, or above it away from the domain's faces (as ProcessLeaf).
  std::uint64_t on_face = 0;
  const CubePlacement& place = ctx_.place;
  static constexpr std::uint64_t kLayer[3] = {0x1111111111111111ull, 0x000F000F000F000Full, 0xFFFFull};  // cubes with i, j or k = 0
  for (int a = 0; a < 3; ++a) {
    if (!place.OnGridFace(a, first[a], first[a] + e)) continue;  // most bricks: none of their cubes
    for (int n = 0; n < e; ++n)
      if (place.OnGridFace(a, first[a] + n, first[a] + n + 1)) on_face |= kLayer[a] << (n << (2 * a));
  }
  // The verdicts kept for the leaf's rows, where it has a slot: the cubes of its decided rows that
  // are not culled, and every cube of the rows not decided yet (live until a frame decides them),
  // so that a pixel whose ray meets only culled cubes is dropped before the cubes' lists are made.
  LeafVerdicts* verdicts = ctx_.leaf_verdicts;
  const std::int64_t slot = VerdictSlot(x, y, z);
  std::uint32_t known_rows = 0;
  std::uint64_t kept_live = ~std::uint64_t{0};  // unmirrored
  if (slot != LeafVerdicts::kNoSlot) {
    known_rows = verdicts->KnownRows(slot);  // before the words (LeafVerdicts::Store)
    kept_live = (verdicts->NotBelow(slot) & ~(verdicts->Above(slot) & ~on_face)) | CubesOfRows(~known_rows);
  }
  const std::uint64_t kept_live_mirrored = MirrorBrickBits(kept_live, flip_);
  // The pending pixels and the cubes their rays may cross.
  auto& pixels = sc.brick_pixels;
  const std::size_t rect = static_cast<std::size_t>(std::max(0, pa1 - pa0 + 1)) * static_cast<std::size_t>(std::max(0, pb1 - pb0 + 1));
  if (pixels.size() < rect) pixels.resize(rect);
  std::size_t count = 0;
  const Frame& frame = ctx_.frame;
  const int width = frame.width;
  std::uint64_t needed = 0;
  for (int py = pb0; py <= pb1; ++py)
    for (int px = pa0; px <= pa1; ++px) {
      const auto p = static_cast<std::int32_t>(py * width + px);
      if (frame.hit[p]) continue;
      const std::uint64_t cubes = brick.Cubes(px, py) & grid_mirrored;
      needed |= cubes;
      const std::uint64_t listed = cubes & kept_live_mirrored;
      if (listed == 0) continue;
      pixels[count++] = {p, px, py, listed};
    }
  if (needed == 0) return;
  // The rows (j, k) those cubes lie in, and their verdicts: the kept ones where every such row
  // is decided, else RowVerdicts'.
  const std::uint64_t needed_cubes = MirrorBrickBits(needed, flip_);
  const std::uint32_t needed_rows = RowsOfCubes(needed_cubes);
  std::uint64_t live_cubes = needed_cubes & kept_live;
  bool known = slot != LeafVerdicts::kNoSlot && (needed_rows & ~known_rows) == 0;
  LeafBlock<T>& block = sc.block;
  // Rows not decided when the words were read: RowVerdicts decides them (or reads them, where
  // another tile decided them since).
  if (!known) {
    std::uint8_t rows[LeafBlock<T>::kMaxEdge] = {};  // bit j of rows[k]: row (j, k)
    for (int k = 0; k < e; ++k) rows[k] = static_cast<std::uint8_t>((needed_rows >> (e * k)) & 0xF);
    std::uint64_t not_below = 0, above = 0;
    known = RowVerdicts(x, y, z, slot, rows, sc, &not_below, &above);
    live_cubes = needed_cubes & not_below & ~(above & ~on_face);
  }
  st.work.cubes_culled += CountBits(needed_cubes & ~live_cubes);
  const std::uint64_t live = MirrorBrickBits(live_cubes, flip_);
  if (live == 0) return;
  // Cube by cube, front to back, each with the pixels (of up to 64 at a time) whose rays may
  // cross it.
  std::uint64_t pixels_of[64];
  for (std::size_t r0 = 0; r0 < count; r0 += 64) {
    const std::size_t chunk = std::min<std::size_t>(64, count - r0);
    std::uint64_t cubes = 0;
    // Each live cube's pixels: with a few pixels (zoomed out), read off each cube's bit in every
    // pixel's word (a loop of fixed length); with more, from each pixel's cubes (fewer steps,
    // but of a length the branch predictor cannot know).
    const bool few = chunk <= kFewBrickPixels;
    if (few) {
      for (std::size_t r = 0; r < chunk; ++r) cubes |= pixels[r0 + r].cubes;
      cubes &= live;
    } else {
      for (std::size_t r = 0; r < chunk; ++r)
        for (std::uint64_t m = pixels[r0 + r].cubes & live; m != 0; m &= m - 1) {
          const int w = std::countr_zero(m);
          const std::uint64_t bit = std::uint64_t{1} << w;
          if ((cubes & bit) == 0) pixels_of[w] = 0;
          cubes |= bit;
          pixels_of[w] |= std::uint64_t{1} << r;
        }
    }
    for (; cubes != 0; cubes &= cubes - 1) {
      const int w = std::countr_zero(cubes);
      if (few) {
        pixels_of[w] = 0;
        for (std::size_t r = 0; r < chunk; ++r) pixels_of[w] |= ((pixels[r0 + r].cubes >> w) & 1) << r;
      }
      const int i = flip_[0] ? e - 1 - (w & 3) : (w & 3), j = flip_[1] ? e - 1 - ((w >> 2) & 3) : ((w >> 2) & 3),
                k = flip_[2] ? e - 1 - (w >> 4) : (w >> 4);
      const std::int64_t ci = first[0] + i, cj = first[1] + j, ck = first[2] + k;
      double ac_c, bc_c, tc_c;
      ctx_.view.Project(ctx_.Centre(ci, cj, ck), &ac_c, &bc_c, &tc_c);
      const std::size_t n = batcher_.QueueListed(ci, cj, ck, ac_c, bc_c, tc_c, &pixels[r0], pixels_of[w], sc, st);
      if (n > 0) CubeQueued(n, known ? BlockCube{} : BlockCube{&block, i, j, k}, tile, sc, st);
    }
  }
}

// A one-cube leaf reached by the walk (Visit tested its footprint): its centre's projection
// from its own index, not accumulated along the walk, so that a cube's arithmetic does not
// depend on the leaf size or the path to it (a brick's cubes are projected the same way).
template <typename T, bool kExperimental>
void FrameWalk<T, kExperimental>::ProcessCubeAt(std::int64_t ci, std::int64_t cj, std::int64_t ck, Tile& tile, Scratch<T>& sc,
                                                FrameStats& st) const {
  double a, b, t;
  ctx_.view.Project(ctx_.Centre(ci, cj, ck), &a, &b, &t);
  ProcessCube(ci, cj, ck, a, b, t, {}, nullptr, true, tile, sc, st);
}

// The cube's pairs queued, then what CubeQueued does with them.
template <typename T, bool kExperimental>
void FrameWalk<T, kExperimental>::ProcessCube(std::int64_t ci, std::int64_t cj, std::int64_t ck, double ac, double bc, double tc,
                                              BlockCube from, const PixelRect* rect, bool walk_tested, Tile& tile, Scratch<T>& sc,
                                              FrameStats& st) const {
  typename PairBatcher<T>::Met met;
  const std::size_t n = batcher_.Queue(ci, cj, ck, ac, bc, tc, rect, tile, sc, st, &met);
  if (n == 0) {
    // Skipped by its footprint where the walk did not test that itself (counted as
    // FootprintSkipped counts), otherwise idle.
    if (!walk_tested && met == PairBatcher<T>::Met::kNoPixel) {
      st.work.nodes_outside++;
      return;
    }
    if (!walk_tested && Occlusion() && met == PairBatcher<T>::Met::kAllHit) {
      st.work.nodes_occluded++;
      return;
    }
    st.work.cubes_idle++;
    if (LazyCoefficients()) return;
    T support[kSupport];
    batcher_.EagerCoefficients(ci, cj, ck, BlockSupport(from, support), sc, st);
    return;
  }
  CubeQueued(n, from, tile, sc, st);
}

// The cube just queued with its n > 0 pairs: its support into its lane, what of its pairs'
// crossings needs the cube, and the batch written once it is full (PairBatch::Full; after every
// cube, where the crossings are found per cube).
template <typename T, bool kExperimental>
[[gnu::always_inline]] inline void FrameWalk<T, kExperimental>::CubeQueued(std::size_t n, BlockCube from, Tile& tile, Scratch<T>& sc,
                                                                           FrameStats& st) const {
  T support[kSupport];
  batcher_.SetSupport(BlockSupport(from, support), sc);
  crossings_.Cube(n, sc, st);
  if (!crossings_.Batched() || sc.batch.Full(n)) WriteBatch(tile, sc, st);
}

// The cube's support from its block into buffer, or null (no block: the batcher gathers it).
template <typename T, bool kExperimental>
[[gnu::always_inline]] inline const T* FrameWalk<T, kExperimental>::BlockSupport(BlockCube from, T* buffer) const {
  if (from.block == nullptr) return nullptr;
  from.block->Support(from.i, from.j, from.k, buffer);
  return buffer;
}

template <typename T, bool kExperimental>
void FrameWalk<T, kExperimental>::WriteBatch(Tile& tile, Scratch<T>& sc, FrameStats& st) const {
  crossings_.Flush(sc.batch);
  hits_.Write(sc.batch, tile, st);
  sc.batch.Clear();
}

template class FrameWalk<float, false>;
template class FrameWalk<float, true>;
template class FrameWalk<double, false>;
template class FrameWalk<double, true>;

}  // namespace pcube
