#include "ray_march.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "pcube/filter.h"
#include "pcube/internal/debug_check.h"
#include "leaf_block.h"
#include "pair_segment.h"

namespace pcube {

// The DDA's levels: from two below the octree's root (the root is one node: stepping through
// it would add a step to every ray and decide nothing its descendants' codes do not), every
// other level down to the leaves (a cell holds 4³ cells of the next level, 2³ on the last step
// to the leaves), then — for bricked leaves — the cubes. The ray's cells are found in cube
// coordinates u = x − (centre offset − ½), where cube i spans [i, i + 1) on each axis.
template <typename T>
RayMarch<T>::RayMarch(const FrameContext<T>& ctx)
    : ctx_(ctx), crossings_(ctx), hits_(ctx), net_(ctx.octree, ctx.opt.iso), perspective_(ctx.view.perspective()), rays_(ctx.view) {
  const MinMaxOctree& octree = ctx.octree;
  for (int a = 0; a < 3; ++a) cubes_[a] = ctx.place.cubes[a];
  const std::int64_t e = octree.leaf_edge();
  const int top = octree.levels() > 2 ? octree.levels() - 3 : octree.levels() - 1;
  for (int l = top; l >= 0; l = l > 1 ? l - 2 : l - 1) levels_.push_back({l, e << l, octree.LevelDims(l), 0, 0, 0});
  if (e > 1) levels_.push_back({-1, 1, {cubes_[0], cubes_[1], cubes_[2]}, 0, 0, 0});
  for (std::size_t i = 0; i < levels_.size(); ++i) {
    Level& m = levels_[i];
    m.inv_edge = 1 / static_cast<double>(m.edge);
    m.edge_real = static_cast<double>(m.edge);
    if (i > 0)
      while ((m.edge << m.shift) < levels_[i - 1].edge) ++m.shift;
  }
  PCUBE_DCHECK(static_cast<int>(levels_.size()) <= kMaxLevels);
  leaf_verdicts_ = ctx.leaf_verdicts != nullptr;  // RenderWith gives them where KeepsLeafVerdicts
  PCUBE_DCHECK(leaf_verdicts_ == KeepsLeafVerdicts(static_cast<int>(e)));
  own_net_ = e * e * e > 64;
  iso_code_ = octree.IsoCode(ctx.opt.iso);
  // Orthographic views: the finest level whose nodes' footprints are 8 pixels or more wide (the
  // descent to finer ones costs more than the rays they would leave out: the Alternating/walk
  // scenes and the built-ins at 512³ at 64²–128²), with the object walk's margin for the
  // rounding of the projected centres.
  if (!perspective_ && octree.levels() > 0) {
    const int levels = octree.levels();
    extent_a_.resize(levels), extent_b_.resize(levels);
    for (int l = 0; l < levels; ++l) {
      FootprintHalfExtents(ctx.view, 0.5 * static_cast<double>(e << l), kExactFootprintMargin, &extent_a_[l], &extent_b_[l]);
      if (mask_level_ < 0 && 2 * std::min(extent_a_[l], extent_b_[l]) >= 8) mask_level_ = l;
    }
    if (mask_level_ < 0) mask_level_ = levels - 1;
  }
}

template <typename T>
void RayMarch<T>::MarkReachable(int level, std::int64_t x, std::int64_t y, std::int64_t z, const Tile& tile, Scratch<T>& sc) const {
  const MinMaxOctree& octree = ctx_.octree;
  const auto& d = octree.LevelDims(level);
  if (x >= d[0] || y >= d[1] || z >= d[2]) return;
  std::uint32_t lo, hi;
  octree.Codes(level, x, y, z, &lo, &hi);
  if (hi < iso_code_) return;
  if (level > mask_level_) {
    for (int o = 0; o < 8; ++o) MarkReachable(level - 1, 2 * x + (o & 1), 2 * y + ((o >> 1) & 1), 2 * z + (o >> 2), tile, sc);
    return;
  }
  // The node's full box (2^level leaves per axis): its centre's projection ± the extents.
  const std::int64_t span = static_cast<std::int64_t>(octree.leaf_edge()) << level;
  const double half = 0.5 * static_cast<double>(span - 1);
  const Vec3 first = ctx_.Centre(x * span, y * span, z * span);
  double ac, bc, tc;
  ctx_.view.Project({first[0] + half, first[1] + half, first[2] + half}, &ac, &bc, &tc);
  const int x0 = FirstCentre(ac - extent_a_[level], tile.x0, tile.x1 - 1),
            x1 = LastCentre(ac + extent_a_[level], tile.x0, tile.x1 - 1);
  const int y0 = FirstCentre(bc - extent_b_[level], tile.y0, tile.y1 - 1),
            y1 = LastCentre(bc + extent_b_[level], tile.y0, tile.y1 - 1);
  const int w = tile.x1 - tile.x0;
  for (int py = y0; py <= y1; ++py)
    for (int px = x0; px <= x1; ++px) sc.reachable[static_cast<std::size_t>(py - tile.y0) * w + (px - tile.x0)] = 1;
}

// The pixel's ray cut to the grid of cubes (the filter's domain) and to what the clipping keeps,
// widened by a rounding margin: the DDA only proposes cubes, each pair's own interval decides.
template <typename T>
bool RayMarch<T>::Start(int px, int py, Cursor& c) const {
  const View& view = ctx_.view;
  c.px = px, c.py = py;
  c.pixel = static_cast<std::int32_t>(py * ctx_.frame.width + px);
  c.origin = view.RayOrigin(px, py);
  c.dir = view.RayDirection(px, py);
  const double base = CubeCentreOffset(ctx_.opt.filter) - 0.5;
  double t0 = -std::numeric_limits<double>::infinity(), t1 = std::numeric_limits<double>::infinity();
  for (int a = 0; a < 3; ++a) {
    c.u0[a] = c.origin[a] - base - static_cast<double>(ctx_.place.origin[a]);  // the octree's cube coordinates
    const double d = c.dir[a];
    if (d == 0) {
      c.step[a] = 0, c.inv[a] = 0, c.sign[a] = 0;
      if (c.u0[a] < 0 || c.u0[a] > static_cast<double>(cubes_[a])) return false;
      continue;
    }
    c.step[a] = d > 0 ? 1 : -1;
    c.sign[a] = d > 0 ? 1.0 : -1.0;
    c.inv[a] = 1 / d;
    double ta = -c.u0[a] * c.inv[a], tb = (static_cast<double>(cubes_[a]) - c.u0[a]) * c.inv[a];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta), t1 = std::min(t1, tb);
  }
  if (perspective_) t0 = std::max(t0, view.near);
  if (ctx_.kept.Cuts() && !ctx_.kept.Narrow(c.origin, c.dir, &t0, &t1)) return false;
  if (!(t0 < t1)) return false;
  const double pad = 1e-9 * (1 + std::fabs(t0) + std::fabs(t1));
  c.depth = 0;
  c.nodes_visited = c.nodes_culled = c.cubes_culled = 0;
  c.next_cube[0] = c.next_cube[1] = c.next_cube[2] = -1;
  Enter(c, 0, t0 - pad, t1 + pad);
  return true;
}

// The cell of level `depth` holding the ray's point at t, among the cells its parent holds.
template <typename T>
void RayMarch<T>::Enter(Cursor& c, int depth, double t, double end) const {
  const Level& m = levels_[static_cast<std::size_t>(depth)];
  typename Cursor::Cell& L = c.lv[depth];
  for (int a = 0; a < 3; ++a) {
    if (depth == 0) {
      L.lo[a] = 0, L.hi[a] = m.dims[a] - 1;
    } else {
      L.lo[a] = c.lv[depth - 1].cell[a] << m.shift;
      L.hi[a] = std::min(L.lo[a] + (std::int64_t{1} << m.shift) - 1, m.dims[a] - 1);
    }
    const double u = (c.u0[a] + t * c.dir[a]) * m.inv_edge;
    // Clamped before the conversion (a truncation: the range starts at 0 or above).
    L.cell[a] = static_cast<std::int64_t>(std::clamp(u, static_cast<double>(L.lo[a]), static_cast<double>(L.hi[a])));
    // The far side of the cell along the ray (none for an axis the ray does not move along).
    L.bound[a] = static_cast<double>((L.cell[a] + (c.step[a] > 0 ? 1 : 0)) * m.edge);
    L.next[a] = c.step[a] == 0 ? std::numeric_limits<double>::infinity() : (L.bound[a] - c.u0[a]) * c.inv[a];
  }
  L.t = t, L.end = end;
}

// Into the next cell along the ray: across the nearest boundary; past the parent's cells, the
// level is done.
template <typename T>
void RayMarch<T>::Advance(Cursor& c, int depth) const {
  typename Cursor::Cell& L = c.lv[depth];
  const int a = L.next[0] < L.next[1] ? (L.next[0] < L.next[2] ? 0 : 2) : (L.next[1] < L.next[2] ? 1 : 2);
  L.t = std::max(L.t, L.next[a]);
  L.cell[a] += c.step[a];
  if (L.cell[a] < L.lo[a] || L.cell[a] > L.hi[a]) {
    L.t = std::numeric_limits<double>::infinity();
    return;
  }
  // a has the nearest finite boundary, so the ray moves along it (step ≠ 0).
  L.bound[a] += c.sign[a] * levels_[static_cast<std::size_t>(depth)].edge_real;
  L.next[a] = (L.bound[a] - c.u0[a]) * c.inv[a];
}

template <typename T>
bool RayMarch<T>::NextCube(Cursor& c, std::int64_t cube[3], Scratch<T>& sc) const {
  const int last = static_cast<int>(levels_.size()) - 1;
  for (;;) {
    typename Cursor::Cell& L = c.lv[c.depth];
    if (!(L.t < L.end)) {
      if (c.depth == 0) return false;
      --c.depth;
      Advance(c, c.depth);
      continue;
    }
    const Level& m = levels_[static_cast<std::size_t>(c.depth)];
    if (m.octree_level >= 0) {
      std::uint32_t lo, hi;
      ctx_.octree.Codes(m.octree_level, L.cell[0], L.cell[1], L.cell[2], &lo, &hi);
      if (hi < iso_code_) {
        if (c.depth == last) {
          c.cubes_culled++;
        } else {
          c.nodes_culled++;
        }
        Advance(c, c.depth);
        continue;
      }
    }
    if (c.depth == last) {
      if (leaf_verdicts_) {
        const std::int64_t e = levels_[static_cast<std::size_t>(last - 1)].edge;
        const auto& leaf = c.lv[last - 1].cell;
        const std::int64_t bit = (L.cell[0] - leaf[0] * e) + e * ((L.cell[1] - leaf[1] * e) + e * (L.cell[2] - leaf[2] * e));
        if (((c.live >> bit) & 1) == 0) {
          c.cubes_culled++;
          Advance(c, c.depth);
          continue;
        }
      }
      cube[0] = L.cell[0], cube[1] = L.cell[1], cube[2] = L.cell[2];
      Advance(c, c.depth);
      return true;
    }
    c.nodes_visited++;
    const double exit = std::min(std::min(L.next[0], L.next[1]), std::min(L.next[2], L.end));
    if (leaf_verdicts_ && c.depth + 1 == last) {
      c.live = LeafLive(L.cell, sc);
      // None of the leaf's cubes can hold the isovalue, or none of those the ray's stretch
      // through the leaf can reach.
      if ((c.live & ReachableCubes(c, L.cell, L.t, exit)) == 0) {
        Advance(c, c.depth);
        continue;
      }
    }
    Enter(c, c.depth + 1, L.t, exit);
    ++c.depth;
  }
}

// The net's points are convex combinations of the support's samples, so a support whose largest
// sample is already at or below the threshold needs no net (most culled cubes lie well below the
// isovalue); the others are decided by their net, as the object-order walk decides them.
template <typename T>
bool RayMarch<T>::NetCulled(const T* support) const {
  const int width = SupportWidth(ctx_.opt.filter);
  T top = support[0];
  for (int c = 0; c < width; ++c)
    for (int b = 0; b < width; ++b)
      for (int a = 0; a < width; ++a) top = std::max(top, support[a + 3 * b + 9 * c]);
  if (static_cast<double>(top) <= net_.cull_below) return true;
  T lo, hi;
  ControlNetRange(ctx_.opt.filter, support, &lo, &hi);
  return static_cast<double>(hi) <= net_.cull_below;
}

// A leaf the walk enters is not below the isovalue by its codes. One above it by them (lo_code >
// iso_code, no slot) has every cube's net at least two code steps above the cull threshold: all
// of them live (debug builds check it from the samples). The others' verdicts are kept in their
// slot, or found each time where they have none.
template <typename T>
std::uint64_t RayMarch<T>::LeafLive(const std::int64_t leaf[3], Scratch<T>& sc) const {
  const Level& m = levels_[levels_.size() - 2];
  const int e = static_cast<int>(m.edge);
  const std::uint32_t all_rows = (std::uint32_t{1} << (e * e)) - 1;
  LeafVerdicts& verdicts = *ctx_.leaf_verdicts;
  const std::int64_t slot = verdicts.Slot(static_cast<std::size_t>(ctx_.octree.LeafSlot(leaf[0], leaf[1], leaf[2])));
  if (slot != LeafVerdicts::kNoSlot && verdicts.KnownRows(slot) == all_rows) return verdicts.NotBelow(slot);
  bool above = false;
  if (slot == LeafVerdicts::kNoSlot) {
    std::uint32_t lo, hi;
    ctx_.octree.Codes(m.octree_level, leaf[0], leaf[1], leaf[2], &lo, &hi);
    above = lo > iso_code_;
  }
  const std::uint64_t all_cubes = ~std::uint64_t{0} >> (64 - e * e * e);
  if (above && !kDebugChecks) return all_cubes;
  LeafBlock<T>& block = sc.block;
  block.Fill(ctx_.volume, ctx_.opt.filter, ctx_.kernel, ctx_.Local(0, leaf[0] * e), ctx_.Local(1, leaf[1] * e),
             ctx_.Local(2, leaf[2] * e), e, ctx_.opt.iso);
  std::uint64_t not_below = 0, inside = 0;
  block.Verdicts(all_rows, net_.cull_below, net_.inside_from, &not_below, &inside);
  if (above) {
    PCUBE_DCHECK((not_below & InGridCubes(leaf, e)) == InGridCubes(leaf, e));
    return all_cubes;
  }
  if (slot != LeafVerdicts::kNoSlot) verdicts.Store(slot, all_rows, not_below, inside);
  return not_below;
}

// The bits of leaf (x, y, z)'s cubes (bit i + e·(j + e·k)) that the ray's stretch [t0, t1] can
// meet: those of the box spanned by its two ends' cubes, widened by a cube on each side where an
// end lies within rounding of a face (the DDA's steps, which propose the cubes, round too).
template <typename T>
std::uint64_t RayMarch<T>::ReachableCubes(const Cursor& c, const std::int64_t leaf[3], double t0, double t1) const {
  const int e = static_cast<int>(levels_[levels_.size() - 2].edge);
  int lo[3], hi[3];
  for (int a = 0; a < 3; ++a) {
    const double u0 = c.u0[a] + t0 * c.dir[a], u1 = c.u0[a] + t1 * c.dir[a];
    const double first = static_cast<double>(leaf[a] * e);
    const double pad = 1e-9 * (1 + std::fabs(u0) + std::fabs(u1));
    const double from = std::clamp(std::min(u0, u1) - pad - first, 0.0, e - 1.0);
    const double to = std::clamp(std::max(u0, u1) + pad - first, 0.0, e - 1.0);
    lo[a] = static_cast<int>(from), hi[a] = static_cast<int>(to);  // truncation: floor of values ≥ 0
  }
  std::uint64_t bits = 0;
  for (int k = lo[2]; k <= hi[2]; ++k)
    for (int j = lo[1]; j <= hi[1]; ++j) {
      const std::uint64_t row = ((std::uint64_t{2} << (hi[0] - lo[0])) - 1) << lo[0];
      bits |= row << (e * (j + e * k));
    }
  return bits;
}

// The bits of leaf (x, y, z)'s cubes that lie inside the grid (a leaf at its far edge may hold fewer).
template <typename T>
std::uint64_t RayMarch<T>::InGridCubes(const std::int64_t leaf[3], int e) const {
  std::uint64_t bits = 0;
  for (int k = 0; k < e; ++k)
    for (int j = 0; j < e; ++j)
      for (int i = 0; i < e; ++i)
        if (leaf[0] * e + i < cubes_[0] && leaf[1] * e + j < cubes_[1] && leaf[2] * e + k < cubes_[2])
          bits |= std::uint64_t{1} << (i + e * (j + e * k));
  return bits;
}

template <typename T>
bool RayMarch<T>::QueueNext(Cursor& c, Scratch<T>& sc, FrameStats& st) const {
  std::int64_t* q = c.next_cube;  // the cube found for it, then each one after it (a `continue` takes the next)
  do {
    T support[kSupport];
    ctx_.Support(q[0], q[1], q[2], support);
    if (own_net_ && NetCulled(support)) {
      st.work.cubes_culled++;
      continue;
    }
    const Vec3 centre = ctx_.Centre(q[0], q[1], q[2]);
    double s0, s1, tc = 0;
    Segment<T> seg;
    bool crosses;
    if (perspective_) {
      const double rel[3] = {c.origin[0] - centre[0], c.origin[1] - centre[1], c.origin[2] - centre[2]};
      crosses = EyePair(ctx_.view, ctx_.kept, rel, c.dir, &s0, &s1, &seg);
    } else {
      double ac, bc;
      ctx_.view.Project(centre, &ac, &bc, &tc);
      crosses = OrthographicPair(rays_, ctx_.view, ctx_.kept, c.px, c.py, ac, bc, tc, &s0, &s1, &seg);
    }
    if (!crosses) {
      st.work.cubes_idle++;
      continue;
    }
    PairBatch<T>& b = sc.batch;
    b.Add(c.pixel, static_cast<std::int32_t>(b.cubes.size()), s0, s1, seg);
    b.cubes.emplace_back();
    typename PairBatch<T>::Cube& cube = b.cubes.back();
    cube.i = q[0], cube.j = q[1], cube.k = q[2], cube.tc = tc;
    b.SetSupport(support);
    crossings_.Cube(1, sc, st);
    st.work.cubes_visited++;
    return true;
  } while (NextCube(c, q, sc));
  return false;
}

template <typename T>
void RayMarch<T>::Retire(const Cursor& c, FrameStats& st) const {
  st.work.nodes_visited += c.nodes_visited;
  st.work.nodes_culled += c.nodes_culled;
  st.work.cubes_culled += c.cubes_culled;
}

template <typename T>
void RayMarch<T>::RenderTile(Tile tile, Scratch<T>& sc, FrameStats& st) const {
  const auto t0 = FrameClock::now();
  Frame& frame = ctx_.frame;
  for (int y = tile.y0; y < tile.y1; ++y) {  // the tile clears its own hit flags (frame_walk.cc says why)
    std::uint8_t* row = frame.hit.data() + static_cast<std::size_t>(y) * frame.width;
    std::fill(row + tile.x0, row + tile.x1, std::uint8_t{0});
  }
  sc.batch.Clear();
  std::array<Cursor, kLanes> cursors;
  int lane[kLanes], free_cursor[kLanes];
  int active = 0, free_count = kLanes;
  for (int i = 0; i < kLanes; ++i) free_cursor[i] = kLanes - 1 - i;
  const int w = tile.x1 - tile.x0;
  // A grid without cubes (trilinear, one sample along an axis) has no octree levels: no ray meets anything.
  const std::int64_t count = levels_.empty() ? 0 : static_cast<std::int64_t>(w) * (tile.y1 - tile.y0);
  const bool masked = mask_level_ >= 0 && count > 0;
  if (masked) {
    sc.reachable.assign(static_cast<std::size_t>(count), 0);
    MarkReachable(ctx_.octree.levels() - 1, 0, 0, 0, tile, sc);
  }
  std::int64_t next = 0;
  auto leave = [&](int l) {  // lane l's ray leaves the group: its counts to the tile, its cursor freed
    Retire(cursors[static_cast<std::size_t>(lane[l])], st);
    free_cursor[free_count++] = lane[l];
    lane[l] = lane[--active];
  };
  for (;;) {
    while (active < kLanes && next < count) {
      if (masked && !sc.reachable[static_cast<std::size_t>(next)]) {  // a miss: no pair, no hit
        ++next;
        continue;
      }
      const int px = tile.x0 + static_cast<int>(next % w), py = tile.y0 + static_cast<int>(next / w);
      ++next;
      const int id = free_cursor[free_count - 1];
      if (Start(px, py, cursors[static_cast<std::size_t>(id)])) {
        lane[active++] = id;
        --free_count;
      }
    }
    if (active == 0) break;
    // One pair per ray; a ray past the volume is a miss. Every ray's next cube first, then the
    // pairs.
    for (int l = 0; l < active;) {
      Cursor& c = cursors[static_cast<std::size_t>(lane[l])];
      if (NextCube(c, c.next_cube, sc)) {
        ++l;
      } else {
        leave(l);
      }
    }
    for (int l = 0; l < active;) {
      if (QueueNext(cursors[static_cast<std::size_t>(lane[l])], sc, st)) {
        ++l;
      } else {
        leave(l);
      }
    }
    crossings_.Flush(sc.batch);
    hits_.Write(sc.batch, tile, st);
    sc.batch.Clear();
    for (int l = 0; l < active;) {
      if (frame.hit[static_cast<std::size_t>(cursors[static_cast<std::size_t>(lane[l])].pixel)]) {
        leave(l);
      } else {
        ++l;
      }
    }
  }
  const auto t1 = FrameClock::now();
  st.relevant_rays += hits_.Shade(tile);
  const auto t2 = FrameClock::now();
  st.traverse_ms += ElapsedMs(t0, t1);
  st.shade_ms += ElapsedMs(t1, t2);
}

template class RayMarch<float>;
template class RayMarch<double>;

}  // namespace pcube
