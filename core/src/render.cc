// Object-order, front-to-back rendering of parametric cubes (paper §4.1), one tile at a time.
#include "pcube/render.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <optional>

#include "pcube/exact_roots.h"
#include "pcube/kernel.h"
#include "pcube/quantization.h"
#include "leaf_block.h"

namespace pcube {
namespace {

using Clock = std::chrono::steady_clock;
double Ms(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double, std::milli>(b - a).count();
}

class SerialExecutor final : public TileExecutor {
 public:
  int Slots() const override { return 1; }
  void Run(int tiles, const std::function<void(int, int)>& body) override {
    for (int t = 0; t < tiles; ++t) body(t, 0);
  }
};

// Per-thread-slot buffers for one cube's batch of rays; cache-line aligned so that two slots'
// vector headers (written on every push_back) never share a line.
template <typename T>
struct alignas(64) Scratch {
  std::vector<std::int32_t> pixel;     // pixel index in the frame
  std::vector<const T*> k;             // quantized: K table per ray
  std::vector<std::int32_t> ray;       // quantized: precomputed ray id
  std::vector<Segment<T>> segment;     // exact: own segment
  std::vector<double> s0, s1;          // exact: parameter interval relative to the centre's t
  std::vector<T> c, tau;
  std::vector<std::uint32_t> pending;       // bound skip: pairs left to sample
  std::vector<Segment<T>> pending_segment;  //   their segments (direct crossing)
  std::vector<T> pending_c, pending_tau;    //   their C_n (polynomial crossing) and results
  std::vector<std::uint64_t> coverage;
  LeafBlock<T> block;  // bricked leaves: the leaf's samples and its cubes' net ranges
  std::uint8_t verdict[LeafBlock<T>::kMaxEdge * LeafBlock<T>::kMaxEdge * LeafBlock<T>::kMaxEdge];  // and what each cube needs
  T sink = 0;  // keeps eagerly computed S (--eager-coefficients) from being optimized away
};

// A tile of the frame and the bitmap of its pixels that already have a hit (one bit per pixel,
// rows of `words` 64-bit words), so that a footprint can be tested for full coverage in
// O(rows) word operations.
struct Tile {
  int x0, y0, x1, y1;
  std::int64_t remaining;  // pixels of the tile without a hit yet
  int words = 0;
  std::uint64_t* coverage = nullptr;

  void MarkHit(int px, int py) {
    const int x = px - x0, y = py - y0;
    coverage[static_cast<std::size_t>(y) * words + x / 64] |= std::uint64_t{1} << (x % 64);
  }
  // Whether every pixel of the tile-clipped rectangle [ax0, ax1] × [ay0, ay1] has a hit.
  bool Covered(int ax0, int ax1, int ay0, int ay1) const {
    ax0 = std::max(ax0, x0) - x0, ax1 = std::min(ax1, x1 - 1) - x0;
    ay0 = std::max(ay0, y0) - y0, ay1 = std::min(ay1, y1 - 1) - y0;
    if (ax0 > ax1 || ay0 > ay1) return true;  // nothing of it lies in the tile
    for (int y = ay0; y <= ay1; ++y) {
      const std::uint64_t* row = coverage + static_cast<std::size_t>(y) * words;
      for (int w = ax0 / 64; w <= ax1 / 64; ++w) {
        const int lo = w == ax0 / 64 ? ax0 % 64 : 0, hi = w == ax1 / 64 ? ax1 % 64 : 63;
        const std::uint64_t mask = (hi == 63 ? ~std::uint64_t{0} : ((std::uint64_t{1} << (hi + 1)) - 1)) & ~((std::uint64_t{1} << lo) - 1);
        if ((row[w] & mask) != mask) return false;
      }
    }
    return true;
  }
};

template <typename T>
class FrameRenderer {
 public:
  FrameRenderer(const Volume& volume, const MinMaxOctree& octree, const RenderOptions& opt, const View& view,
                const CubeKernel<T>& kernel, const QuantizedRays<T>* qrays, Frame& frame)
      : volume_(volume), octree_(octree), opt_(opt), view_(view), kernel_(kernel), qrays_(qrays),
        hex_(TemplateHexagon(view)), frame_(frame), offset_(CubeCentreOffset(opt.filter)), shader_(opt.shading, view) {
    for (int a = 0; a < 3; ++a) {
      cubes_[a] = CubeCount(opt.filter, volume.dims()[a]);
      flip_[a] = view.dir[a] < 0 ? 1 : 0;
    }
    iso_code_ = octree.IsoCode(opt.iso);
    leaf_edge_ = octree.leaf_edge();
    // A leaf's codes cull where hi_code < iso_code and count as inside where lo_code > iso_code;
    // for a cube's own net range (of P - iso) the same decisions are these two thresholds.
    constexpr double kInf = std::numeric_limits<double>::infinity();
    cull_below_ = iso_code_ == 0 ? -kInf : iso_code_ > 65535 ? kInf : octree.CodeValue(iso_code_ - 1) - opt.iso;
    inside_from_ = iso_code_ >= 65535 ? kInf : octree.CodeValue(iso_code_ + 1) - opt.iso;
    bound_skip_ = opt.bound_skip == BoundSkip::kOn || (opt.bound_skip == BoundSkip::kAuto && kernel.Name() == "scalar");
    cube_extent_a_ = 0.5, cube_extent_b_ = 0.5;
    for (int a = 0; a < 3; ++a) {
      cube_extent_a_ += 0.5 * std::fabs(view.inverse[0][a]);
      cube_extent_b_ += 0.5 * std::fabs(view.inverse[1][a]);
    }
    PrepareLevels();
  }

  void RenderTile(Tile tile, Scratch<T>& sc, FrameStats& st) {
    const auto t0 = Clock::now();
    // The tile clears its own hit flags (every pixel belongs to one tile, and a tile reads only
    // its own): cleared by the frame's thread instead, every line of the buffer would start the
    // frame in that thread's cache and move to the tile's.
    for (int y = tile.y0; y < tile.y1; ++y) {
      std::uint8_t* row = frame_.hit.data() + static_cast<std::size_t>(y) * frame_.width;
      std::fill(row + tile.x0, row + tile.x1, std::uint8_t{0});
    }
    if (octree_.levels() > 0) {
      // The root's full box: 2^(levels-1) cubes per axis from cube 0.
      const double half = 0.5 * static_cast<double>((std::int64_t{1} << (octree_.levels() - 1)) * leaf_edge_ - 1);
      const Vec3 centre{half + offset_, half + offset_, half + offset_};
      double ac, bc, tc;
      view_.Project(centre, &ac, &bc, &tc);
      Visit(octree_.levels() - 1, 0, 0, 0, ac, bc, tc, tile, sc, st);
    }
    const auto t1 = Clock::now();
    st.relevant_rays += Shade(tile);
    const auto t2 = Clock::now();
    st.traverse_ms += Ms(t0, t1);
    st.shade_ms += Ms(t1, t2);
  }

 private:
  // Front to back: children in binary order of their coordinates flipped by the sign of the view
  // direction on each axis (a linear extension of the order in which any ray meets them).
  // Nodes are walked with the centre and footprint of their full (unclipped) box, 2^level cubes
  // per axis: conservative for nodes cut by the grid's edge, and the child centres follow from
  // the parent's by per-level offsets (no projection per node).
  void Visit(int level, std::int64_t x, std::int64_t y, std::int64_t z, double ac, double bc, double tc, Tile& tile,
             Scratch<T>& sc, FrameStats& st) {
    const auto& d = octree_.LevelDims(level);
    if (x >= d[0] || y >= d[1] || z >= d[2]) return;
    if (tile.remaining == 0) return;
    std::uint32_t lo, hi;
    octree_.Codes(level, x, y, z, &lo, &hi);
    bool culled = hi < iso_code_;
    // A node entirely above iso that does not touch the domain boundary is only reached by rays
    // that already hit in the cube before it (the field is continuous). "Above" by at least one
    // code step: where the bound equals iso (the control net reaches its minimum at a corner,
    // e.g. (0 + 200)/2 = 100 = iso), the cube before would meet iso exactly at their common
    // face, and rounding must not decide whether that ray hits there or far behind.
    if (!culled && opt_.cull_inside && lo > iso_code_) {
      const std::int64_t c[3] = {x, y, z};
      bool boundary = false;
      for (int a = 0; a < 3; ++a) boundary |= c[a] == 0 || ((c[a] + 1) << level) * leaf_edge_ >= cubes_[a];
      culled = !boundary;
    }
    if (culled) {
      st.work.nodes_culled++;
      return;
    }
    if (FootprintSkipped(tile, ac, bc, extent_a_[level], extent_b_[level], st)) return;
    if (level == 0) {
      ProcessLeaf(x, y, z, tile, sc, st);
      return;
    }
    st.work.nodes_visited++;
    const double* off = child_offset_[level].data();
    for (int o = 0; o < 8; ++o) {
      const int oct = ((o & 1) ^ flip_[0]) | ((((o >> 1) & 1) ^ flip_[1]) << 1) | ((((o >> 2) & 1) ^ flip_[2]) << 2);
      Visit(level - 1, 2 * x + (oct & 1), 2 * y + ((oct >> 1) & 1), 2 * z + (oct >> 2), ac + off[3 * oct],
            bc + off[3 * oct + 1], tc + off[3 * oct + 2], tile, sc, st);
    }
  }

  // Whether a node or cube centred at pixel (a, b) with footprint half extents (ea, eb) can be
  // skipped: it projects outside the tile (half a pixel of margin covers quantized centres), or
  // — the traversal being front to back for every ray, so a pixel with a hit cannot get an
  // earlier one — its whole footprint in the tile is already hit.
  bool FootprintSkipped(const Tile& tile, double a, double b, double ea, double eb, FrameStats& st) const {
    if (a + ea < tile.x0 || a - ea > tile.x1 - 1 || b + eb < tile.y0 || b - eb > tile.y1 - 1) {
      st.work.nodes_outside++;
      return true;
    }
    // Clamped to the tile before the conversion: zoomed in, a node's footprint can span more
    // pixels than an int holds.
    auto pixel = [](double v, int lo, int hi) { return static_cast<int>(std::clamp(v, double(lo), double(hi))); };
    if (opt_.occlusion && tile.Covered(pixel(std::ceil(a - ea), tile.x0, tile.x1), pixel(std::floor(a + ea), tile.x0 - 1, tile.x1),
                                       pixel(std::ceil(b - eb), tile.y0, tile.y1), pixel(std::floor(b + eb), tile.y0 - 1, tile.y1))) {
      st.work.nodes_occluded++;
      return true;
    }
    return false;
  }

  // Per level: the footprint's half extents in pixels and the projected offsets from a node's
  // centre to its children's (index (bz·4 + by·2 + bx)·3 + {a, b, t}).
  void PrepareLevels() {
    const int levels = octree_.levels();
    extent_a_.resize(levels);
    extent_b_.resize(levels);
    child_offset_.resize(levels);
    for (int l = 0; l < levels; ++l) {
      const double half = 0.5 * static_cast<double>((std::int64_t{1} << l) * leaf_edge_);
      double ea = 0.5, eb = 0.5;
      for (int a = 0; a < 3; ++a) {
        ea += std::fabs(view_.inverse[0][a]) * half;
        eb += std::fabs(view_.inverse[1][a]) * half;
      }
      extent_a_[l] = ea, extent_b_[l] = eb;
      for (int oct = 0; oct < 8; ++oct) {
        const double step = l > 0 ? 0.5 * static_cast<double>((std::int64_t{1} << (l - 1)) * leaf_edge_) : 0;
        const Vec3 delta{((oct & 1) ? step : -step), (((oct >> 1) & 1) ? step : -step), ((oct >> 2) ? step : -step)};
        for (int r = 0; r < 3; ++r) {
          child_offset_[l][3 * oct + r] =
              view_.inverse[r][0] * delta[0] + view_.inverse[r][1] * delta[1] + view_.inverse[r][2] * delta[2];
        }
      }
    }
  }

  // The cubes of a leaf, front to back (each axis in the direction of the view). A one-cube
  // leaf's bounds were tested by Visit; a brick's cubes are tested one by one against their own
  // control net's range (LeafBlock, from the brick's samples gathered once), by the same rule and
  // code thresholds as a one-cube leaf, so that every leaf size culls the same cubes; then their
  // footprints against the tile and its coverage.
  void ProcessLeaf(std::int64_t x, std::int64_t y, std::int64_t z, Tile& tile, Scratch<T>& sc, FrameStats& st) {
    const int e = leaf_edge_;
    if (e == 1) {
      ProcessCubeAt(x, y, z, nullptr, tile, sc, st);
      return;
    }
    LeafBlock<T>& block = sc.block;
    block.Fill(volume_, opt_.filter, kernel_, x * e, y * e, z * e, e, opt_.iso);
    // Each cube's verdict from its net range, for the whole brick in one branch-free pass:
    // 0 below the isovalue, 1 above it (culled unless on the domain's boundary), 2 to visit.
    const int count = e * e * e;
    std::uint8_t* verdict = sc.verdict;
    const T* lo = block.lows();
    const T* hi = block.highs();
    const bool inside = opt_.cull_inside;
    for (int c = 0; c < count; ++c) {
      const bool below = static_cast<double>(hi[c]) <= cull_below_;
      const bool above = inside && static_cast<double>(lo[c]) >= inside_from_;
      verdict[c] = static_cast<std::uint8_t>(below ? 0 : above ? 1 : 2);
    }
    const int in_grid = static_cast<int>(std::min<std::int64_t>(e, cubes_[0] - x * e));  // cubes of a row
    for (int kk = 0; kk < e; ++kk) {
      const int k = flip_[2] ? e - 1 - kk : kk;
      const std::int64_t ck = z * e + k;
      if (ck >= cubes_[2]) continue;
      for (int jj = 0; jj < e; ++jj) {
        const int j = flip_[1] ? e - 1 - jj : jj;
        const std::int64_t cj = y * e + j;
        if (cj >= cubes_[1]) continue;
        const std::uint8_t* row = verdict + (k * e + j) * e;
        int any = 0;
        for (int i = 0; i < in_grid; ++i) any |= row[i];
        if (any == 0) {  // the whole row lies below the isovalue
          st.work.cubes_culled += in_grid;
          continue;
        }
        for (int ii = 0; ii < e; ++ii) {
          const int i = flip_[0] ? e - 1 - ii : ii;
          const std::int64_t ci = x * e + i;
          if (ci >= cubes_[0]) continue;
          const bool culled = row[i] == 0 || (row[i] == 1 && !(ci == 0 || cj == 0 || ck == 0 || ci == cubes_[0] - 1 ||
                                                              cj == cubes_[1] - 1 || ck == cubes_[2] - 1));
          if (culled) {
            st.work.cubes_culled++;
            continue;
          }
          T support[kSupport];
          block.Support(i, j, k, support);
          ProcessCubeAt(ci, cj, ck, support, tile, sc, st);
        }
      }
    }
  }

  // A cube reached by the walk: its centre's projection from its own index (not accumulated
  // along the walk, so that a cube's arithmetic does not depend on the leaf size or the path to
  // it); a brick's cube then has its footprint tested (Visit tested a one-cube leaf's).
  void ProcessCubeAt(std::int64_t ci, std::int64_t cj, std::int64_t ck, const T* gathered, Tile& tile, Scratch<T>& sc,
                     FrameStats& st) {
    double a, b, t;
    view_.Project({static_cast<double>(ci) + offset_, static_cast<double>(cj) + offset_, static_cast<double>(ck) + offset_},
                  &a, &b, &t);
    if (leaf_edge_ > 1 && FootprintSkipped(tile, a, b, cube_extent_a_, cube_extent_b_, st)) return;
    ProcessCube(ci, cj, ck, a, b, t, gathered, tile, sc, st);
  }

  // `gathered`: the cube's support minus iso, or null to gather it here once a pending ray is found.
  void ProcessCube(std::int64_t ci, std::int64_t cj, std::int64_t ck, double ac, double bc, double tc,
                   const T* gathered, Tile& tile, Scratch<T>& sc, FrameStats& st) {
    const Vec3 centre{static_cast<double>(ci) + offset_, static_cast<double>(cj) + offset_, static_cast<double>(ck) + offset_};
    const int width = frame_.width;
    sc.pixel.clear();
    sc.segment.clear();
    if (qrays_ != nullptr) {
      sc.k.clear();
      sc.ray.clear();
      const double fla = std::floor(ac), flb = std::floor(bc);
      const auto ia = static_cast<std::int64_t>(fla), ib = static_cast<std::int64_t>(flb);
      const typename QuantizedRays<T>::PixelEntry *begin, *end;
      qrays_->Pixels(ac - fla, bc - flb, &begin, &end);
      for (auto* e = begin; e != end; ++e) {
        const std::int64_t px = ia + e->da, py = ib + e->db;
        if (px < tile.x0 || px >= tile.x1 || py < tile.y0 || py >= tile.y1) continue;
        const auto p = static_cast<std::int32_t>(py * width + px);
        if (frame_.hit[p]) continue;
        sc.pixel.push_back(p);
        sc.ray.push_back(e->ray);
        if (UsesK()) {
          sc.k.push_back(qrays_->K(e->ray));
        } else {
          sc.segment.push_back(qrays_->ray(e->ray).segment);
        }
      }
    } else {
      sc.s0.clear();
      sc.s1.clear();
      const auto pa0 = std::max<std::int64_t>(tile.x0, static_cast<std::int64_t>(std::ceil(ac + hex_.a_min)));
      const auto pa1 = std::min<std::int64_t>(tile.x1 - 1, static_cast<std::int64_t>(std::floor(ac + hex_.a_max)));
      const auto pb0 = std::max<std::int64_t>(tile.y0, static_cast<std::int64_t>(std::ceil(bc + hex_.b_min)));
      const auto pb1 = std::min<std::int64_t>(tile.y1 - 1, static_cast<std::int64_t>(std::floor(bc + hex_.b_max)));
      for (std::int64_t py = pb0; py <= pb1; ++py)
        for (std::int64_t px = pa0; px <= pa1; ++px) {
          const auto p = static_cast<std::int32_t>(py * width + px);
          if (frame_.hit[p]) continue;
          const double ea = static_cast<double>(px) - ac, eb = static_cast<double>(py) - bc;
          double q[3], s0, s1;
          for (int i = 0; i < 3; ++i) q[i] = ea * view_.du[i] + eb * view_.dv[i];
          if (!CubeInterval(q, view_.dir.data(), &s0, &s1)) continue;
          Segment<T> seg;
          for (int i = 0; i < 3; ++i) {
            seg.entry[i] = static_cast<T>(q[i] + s0 * view_.dir[i]);
            seg.delta[i] = static_cast<T>((s1 - s0) * view_.dir[i]);
          }
          sc.pixel.push_back(p);
          sc.segment.push_back(seg);
          sc.s0.push_back(s0);
          sc.s1.push_back(s1);
        }
    }
    const std::size_t n = sc.pixel.size();
    // Eq. (1b) from the gathered support (gathered here when the caller had none).
    T s[kSupport];
    auto coefficients = [&] {
      T own[kSupport];
      const T* support = gathered;
      if (support == nullptr) {
        GatherSupport(volume_, opt_.filter, ci, cj, ck, opt_.iso, own);
        support = own;
      }
      kernel_.CubeCoefficients(opt_.filter, support, s);
    };
    if (n == 0) {  // S is computed only for cubes that some pending ray crosses
      st.work.cubes_idle++;
      if (!opt_.lazy_coefficients) {  // the comparison switch: S for every cube reached
        coefficients();
        st.work.cubes_eager++;
        sc.sink += s[0];
      }
      return;
    }
    st.work.cubes_visited++;
    st.ray_cube_pairs += static_cast<std::int64_t>(n);
    coefficients();
    sc.tau.resize(n);
    if (opt_.roots == Roots::kExact) {
      sc.c.resize(n * kRayCoefficients);
      if (qrays_ != nullptr && UsesK()) {
        kernel_.RayPolynomialsFromK(s, sc.k.data(), n, sc.c.data());
      } else {
        kernel_.RayPolynomialsFromSegments(s, sc.segment.data(), n, sc.c.data());
      }
      kernel_.ExactFirstCrossings(sc.c.data(), n, sc.tau.data());
    } else if (bound_skip_) {
      BoundedSampledCrossings(s, n, sc, st);
    } else if (opt_.crossing == Crossing::kDirect) {
      kernel_.FirstCrossingsDirect(s, sc.segment.data(), n, opt_.steps, sc.tau.data(), nullptr);
    } else {
      sc.c.resize(n * kRayCoefficients);
      if (qrays_ != nullptr) {
        kernel_.RayPolynomialsFromK(s, sc.k.data(), n, sc.c.data());
      } else {
        kernel_.RayPolynomialsFromSegments(s, sc.segment.data(), n, sc.c.data());
      }
      kernel_.FirstCrossings(sc.c.data(), n, opt_.steps, sc.tau.data(), nullptr);
    }
    for (std::size_t r = 0; r < n; ++r) {
      const double tau = static_cast<double>(sc.tau[r]);
      if (tau < 0) continue;
      const std::int32_t p = sc.pixel[r];
      double s0, s1;
      if (qrays_ != nullptr) {
        const auto& ray = qrays_->ray(sc.ray[r]);
        s0 = ray.s0, s1 = ray.s1;
      } else {
        s0 = sc.s0[r], s1 = sc.s1[r];
      }
      const double t = tc + s0 + tau * (s1 - s0);
      const Vec3 pos = view_.RayPoint(p % width, p / width, t);
      Point3<T> local;
      for (int i = 0; i < 3; ++i) local.v[i] = static_cast<T>(std::clamp(pos[i] - centre[i], -0.5, 0.5));
      Vec3 g = Gradient(ci, cj, ck, s, local);
      const double len = std::sqrt(g[0] * g[0] + g[1] * g[1] + g[2] * g[2]);
      if (len > 0 && std::isfinite(len)) {  // the value-range check (Renderer::Render) keeps it finite
        for (double& x : g) x /= len;
      } else {
        g = {-view_.forward[0], -view_.forward[1], -view_.forward[2]};  // flat field: face the viewer
      }
      frame_.hit[p] = tau == 0 ? HitFlag(p % width, p / width, t) : 1;
      tile.MarkHit(p % width, p / width);
      frame_.t[p] = static_cast<float>(t);
      for (int i = 0; i < 3; ++i) {
        frame_.position[3 * p + i] = static_cast<float>(pos[i]);
        frame_.normal[3 * p + i] = static_cast<float>(g[i]);
      }
      tile.remaining--;
    }
  }

  // Sampled first crossings with the Bernstein bound first: h(t) on [0, 1] lies in the hull of
  // its Bernstein coefficients b_0..b_6 (b_0 = C_0 = h(0), b_6 = h(1)), so max b < 0 (by more
  // than rounding) means no sample can reach the isovalue, and b_0 ≥ 0 is the entry hit eq. (4)
  // would return; only the other pairs are sampled, in one compacted batch.
  void BoundedSampledCrossings(const T* s, std::size_t n, Scratch<T>& sc, FrameStats& st) {
    sc.c.resize(n * kRayCoefficients);
    if (qrays_ != nullptr && UsesK()) {
      kernel_.RayPolynomialsFromK(s, sc.k.data(), n, sc.c.data());
    } else {
      kernel_.RayPolynomialsFromSegments(s, sc.segment.data(), n, sc.c.data());
    }
    sc.pending.clear();
    for (std::size_t r = 0; r < n; ++r) {
      const T* c = &sc.c[r * kRayCoefficients];
      if (c[0] >= 0) {
        sc.tau[r] = 0;
        continue;
      }
      T b[kRayCoefficients];
      MonomialToBernstein(c, b);
      // Rounding margin, the exact roots' hull band 32ε Σ|C_n|: the conversion errs by ≤ 7ε
      // Σ|C_n| and Horner at a sample by ≤ 14ε Σ|C_n|, so below −band no computed sample can
      // reach 0 either: the decision is the one sampling would make, and ties within rounding
      // of the isovalue are sampled.
      if (*std::max_element(b, b + kRayCoefficients) < -HullBand(c)) {
        sc.tau[r] = static_cast<T>(kNoCrossing);
        continue;
      }
      sc.pending.push_back(static_cast<std::uint32_t>(r));
    }
    const std::size_t m = sc.pending.size();
    st.pairs_bounded += static_cast<std::int64_t>(n - m);
    if (m == 0) return;
    sc.pending_tau.resize(m);
    if (opt_.crossing == Crossing::kDirect) {
      sc.pending_segment.resize(m);
      for (std::size_t i = 0; i < m; ++i) sc.pending_segment[i] = sc.segment[sc.pending[i]];
      kernel_.FirstCrossingsDirect(s, sc.pending_segment.data(), m, opt_.steps, sc.pending_tau.data(), nullptr);
    } else {
      sc.pending_c.resize(m * kRayCoefficients);
      for (std::size_t i = 0; i < m; ++i)
        std::copy_n(&sc.c[sc.pending[i] * kRayCoefficients], kRayCoefficients, &sc.pending_c[i * kRayCoefficients]);
      kernel_.FirstCrossings(sc.pending_c.data(), m, opt_.steps, sc.pending_tau.data(), nullptr);
    }
    for (std::size_t i = 0; i < m; ++i) sc.tau[sc.pending[i]] = sc.pending_tau[i];
  }

  // ∇h in index space: analytic (eq. 5) for the quadratic filter; for trilinear, the trilinear
  // interpolation of the central-difference gradients at the cell's 8 corners (the paper's
  // ray-casting comparison).
  Vec3 Gradient(std::int64_t ci, std::int64_t cj, std::int64_t ck, const T* s, const Point3<T>& local) const {
    if (opt_.filter == Filter::kQuadratic) {
      Point3<T> g;
      kernel_.Gradients(s, &local, 1, &g);
      return {static_cast<double>(g.v[0]), static_cast<double>(g.v[1]), static_cast<double>(g.v[2])};
    }
    // The cell's local coordinates run over [−½, ½] per axis (f(u) = (P0 + P1)/2 + (P1 − P0)·u),
    // so the trilinear weights of the corners are ½ − u and ½ + u: 24 multiply-adds in double
    // on the eight corner gradients, instead of three monomial transforms and evaluations.
    std::array<double, 3> cd[8];
    CornerGradients(volume_, ci, cj, ck, cd);
    double w[3][2];
    for (int i = 0; i < 3; ++i) {
      const double u = static_cast<double>(local.v[i]);
      w[i][0] = 0.5 - u, w[i][1] = 0.5 + u;
    }
    Vec3 g{0, 0, 0};
    for (int c = 0; c < 2; ++c)
      for (int b = 0; b < 2; ++b)
        for (int a = 0; a < 2; ++a) {
          const double weight = w[0][a] * w[1][b] * w[2][c];
          for (int i = 0; i < 3; ++i) g[i] += weight * cd[a + 2 * b + 4 * c][i];
        }
    return g;
  }

  // Shades the tile's pixels; returns how many have a hit (the tile's relevant rays).
  std::int64_t Shade(const Tile& tile) {
    const auto& sp = view_.spacing;
    const unsigned char* bg = shader_.background();
    std::int64_t hits = 0;
    for (int py = tile.y0; py < tile.y1; ++py)
      for (int px = tile.x0; px < tile.x1; ++px) {
        const std::size_t p = static_cast<std::size_t>(py) * frame_.width + px;
        unsigned char* rgb = &frame_.rgb[3 * p];
        if (!frame_.hit[p]) {
          rgb[0] = bg[0], rgb[1] = bg[1], rgb[2] = bg[2];
          continue;
        }
        ++hits;
        // World-space gradient = index gradient / spacing; the outward normal points to lower values.
        Vec3 n{};
        double len = 0;
        for (int i = 0; i < 3; ++i) {
          n[i] = -static_cast<double>(frame_.normal[3 * p + i]) / sp[i];
          len += n[i] * n[i];
        }
        len = std::sqrt(len);
        for (double& x : n) x /= len > 0 && std::isfinite(len) ? len : 1;
        CapNormal(frame_.hit[p], &n);
        shader_.ShadeHit(n, frame_.t[p], rgb);
      }
    return hits;
  }

  // A ray that enters the domain where the field is already at or above the isovalue hits the
  // domain's face: the visible surface there is that face (a cap, as where a clipping plane cuts
  // a solid), so it is shaded with the face's normal. The field's gradient lies nearly in the
  // face there and its sign against the view is decided by rounding, which made SIMD and scalar
  // shading differ on the whole cap. The AOV keeps the gradient.
  bool UsesK() const { return opt_.crossing == Crossing::kPolynomial; }

  // Frame::hit value of a hit at a cube's entry, at ray parameter t: 2 + axis when the pixel's
  // ray enters the domain there through the face perpendicular to that axis (a cap), else 1.
  // Decided on the pixel's own ray, within the quantized rays' error (0.05 voxel), so the same
  // for every kernel and for quantized and exact rays.
  std::uint8_t HitFlag(int px, int py, double t) const {
    const Vec3 o = view_.RayPoint(px, py, 0);
    double entry = -1e300;
    int axis = -1;
    for (int a = 0; a < 3; ++a) {
      const double d = view_.dir[a];
      if (d == 0) continue;
      const double lo = DomainLow(opt_.filter), hi = DomainHigh(opt_.filter, volume_.dims()[a]);
      const double ta = ((d > 0 ? lo : hi) - o[a]) / d;
      if (ta > entry) entry = ta, axis = a;
    }
    if (axis < 0) return 1;
    return std::fabs(t - entry) * std::fabs(view_.dir[axis]) <= 0.05 ? static_cast<std::uint8_t>(2 + axis) : 1;
  }
  void CapNormal(std::uint8_t flag, Vec3* n) const {
    if (flag < 2) return;
    const int a = flag - 2;
    *n = {0, 0, 0};
    (*n)[a] = view_.dir[a] > 0 ? -1 : 1;  // index and world axes are parallel
  }

  const Volume& volume_;
  const MinMaxOctree& octree_;
  const RenderOptions& opt_;
  const View& view_;
  const CubeKernel<T>& kernel_;
  const QuantizedRays<T>* qrays_;
  HexagonBounds hex_;
  Frame& frame_;
  double offset_;
  FrameShader shader_;
  std::int64_t cubes_[3];
  int flip_[3];
  std::uint32_t iso_code_ = 0;
  int leaf_edge_ = 1;
  bool bound_skip_ = false;  // sampled roots: the Bernstein bound decides pairs first
  double cull_below_ = 0, inside_from_ = 0;  // bricked leaves: a cube's net range against iso
  double cube_extent_a_ = 0, cube_extent_b_ = 0;
  std::vector<double> extent_a_, extent_b_;
  std::vector<std::array<double, 24>> child_offset_;
};

template <typename T>
Status RenderWith(const Volume& volume, const MinMaxOctree& octree, const RenderOptions& opt, const CubeKernel<T>* kernel,
                  TileExecutor& executor, QuantizedRays<T>& tables, std::vector<Scratch<T>>& scratch, Frame& frame) {
  const auto start = Clock::now();
  if (kernel == nullptr) {
    return Status::Error(std::string("--precision ") + (sizeof(T) == 4 ? "float" : "double") + ": no kernel was given for it");
  }
  auto view = MakeView(volume, opt.camera);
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
    tables.Build(frame.view, opt.subdivisions, opt.ray_table, opt.crossing == Crossing::kPolynomial,
                 [&executor](int count, const std::function<void(int)>& body) {
                   executor.Run(count, [&body](int row, int) { body(row); });
                 });
    qrays = &tables;
  }
  const auto setup_end = Clock::now();

  FrameRenderer<T> renderer(volume, octree, opt, frame.view, *kernel, qrays, frame);
  const int tiles_x = (frame.width + opt.tile - 1) / opt.tile, tiles_y = (frame.height + opt.tile - 1) / opt.tile;
  const int tiles = tiles_x * tiles_y;
  // Per-tile statistics go straight into the frame (each tile writes its own entry once, at its
  // end). The scratch slots belong to the Renderer and keep their capacity from frame to frame,
  // so a repeated frame allocates nothing for them (allocated per frame, every buffer grew from
  // empty again; frame times did not measurably differ, parallel/README.md).
  std::vector<FrameStats>& tile_stats = frame.tile_stats;
  tile_stats.assign(static_cast<std::size_t>(tiles), FrameStats());
  if (scratch.size() < static_cast<std::size_t>(executor.Slots())) scratch.resize(static_cast<std::size_t>(executor.Slots()));
  executor.Run(tiles, [&](int index, int slot) {
    Tile tile;
    tile.x0 = (index % tiles_x) * opt.tile;
    tile.y0 = (index / tiles_x) * opt.tile;
    tile.x1 = std::min(tile.x0 + opt.tile, frame.width);
    tile.y1 = std::min(tile.y0 + opt.tile, frame.height);
    tile.remaining = static_cast<std::int64_t>(tile.x1 - tile.x0) * (tile.y1 - tile.y0);
    Scratch<T>& sc = scratch[static_cast<std::size_t>(slot)];
    tile.words = (tile.x1 - tile.x0 + 63) / 64;
    sc.coverage.assign(static_cast<std::size_t>(tile.words) * (tile.y1 - tile.y0), 0);
    tile.coverage = sc.coverage.data();
    FrameStats local;  // counted on the task's own stack, stored once: no false sharing
    renderer.RenderTile(tile, sc, local);
    tile_stats[static_cast<std::size_t>(index)] = local;
  });
  FrameStats& st = frame.stats;
  for (const auto& ts : tile_stats) {
    st.Add(ts);
    st.max_tile_ms = std::max(st.max_tile_ms, ts.traverse_ms + ts.shade_ms);
  }
  st.mean_tile_ms = tiles > 0 ? (st.traverse_ms + st.shade_ms) / tiles : 0;

  st.setup_ms = Ms(start, setup_end);
  st.table_bytes = qrays ? qrays->bytes() : 0;
  st.tiles = tiles;
  st.threads = executor.Slots();
  st.kernel = kernel->Name();
  st.total_ms = Ms(start, Clock::now());
  return Status();
}

}  // namespace

void TraversalWork::Add(const TraversalWork& o) {
  cubes_eager += o.cubes_eager;
  cubes_visited += o.cubes_visited;
  cubes_culled += o.cubes_culled;
  cubes_idle += o.cubes_idle;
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

Status ValidateOptions(const RenderOptions& o) {
  if (!std::isfinite(o.iso)) return Status::Error("--iso: the isovalue must be a finite number");
  if (Status s = ValidateCamera(o.camera); !s.ok()) return s;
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
  if (Status s = ValidateOptions(o); !s.ok()) return s;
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
    const double lists = static_cast<double>(o.subdivisions) * o.subdivisions * footprint * static_cast<double>(sizeof(QuantizedRays<float>::PixelEntry));
    const double rays = static_cast<double>(o.ray_table) * o.ray_table * static_cast<double>(64 + real * (kKTableSize + 8));
    m.tables = static_cast<std::uint64_t>(std::min(lists + rays, 1e19));
  }
  const int tiles_x = (view->width + o.tile - 1) / o.tile, tiles_y = (view->height + o.tile - 1) / o.tile;
  const double batch = std::min(footprint, static_cast<double>(o.tile) * o.tile);  // pairs of one cube in one tile
  // Bricked leaves: each slot's LeafBlock (samples, the kernel's scratch, the cubes' ranges).
  const auto e = static_cast<std::uint64_t>(o.leaf_edge);
  const std::uint64_t brick = o.leaf_edge > 1 ? real * ((e + 2) * (e + 2) * (e + 2) + BrickScratchSize(o.leaf_edge) + 2 * e * e * e) : 0;
  m.tiles = static_cast<std::uint64_t>(tiles_x) * tiles_y * sizeof(FrameStats) +
            static_cast<std::uint64_t>(std::max(threads, 1)) *
                (static_cast<std::uint64_t>(batch * (48 + 24 * static_cast<double>(real)) + o.tile * (o.tile / 8.0 + 8) + 65536) + brick);
  return m;
}


struct Renderer::TileScratch {
  std::vector<Scratch<float>> float_slots;    // frames in float precision
  std::vector<Scratch<double>> double_slots;  // and in double
};

Renderer::Renderer(const Volume& volume) : volume_(&volume), scratch_(std::make_unique<TileScratch>()) {}
Renderer::~Renderer() = default;
Renderer::Renderer(Renderer&&) noexcept = default;
Renderer& Renderer::operator=(Renderer&&) noexcept = default;

const MinMaxOctree& Renderer::Octree(Filter filter, int leaf_edge) {
  for (const auto& o : octrees_)
    if (o->filter() == filter && o->leaf_edge() == leaf_edge) return *o;
  octrees_.push_back(std::make_unique<MinMaxOctree>(*volume_, filter, leaf_edge));
  return *octrees_.back();
}

Status Renderer::Render(const RenderOptions& options, const Kernels& kernels, TileExecutor& executor, Frame* frame) {
  Status valid = ValidateOptions(options);
  if (!valid.ok()) return valid;
  const MinMaxOctree& octree = Octree(options.filter, options.leaf_edge);
  if (!octree.samples_finite()) return Status::Error(volume_->name() + ": the volume has NaN or infinite samples");
  if (Status s = CheckValueRange(volume_->name(), octree.sample_min(), octree.sample_max(), options.iso, options.precision); !s.ok()) {
    return s;
  }
  RenderOptions effective = options;
  effective.iso = EffectiveIsovalue(options.iso, octree.sample_min(), octree.sample_max());
  if (!scratch_) scratch_ = std::make_unique<TileScratch>();  // a Renderer assigned from a moved-from one
  if (options.precision == Precision::kDouble) {
    return RenderWith<double>(*volume_, octree, effective, kernels.d.get(), executor, rays_double_, scratch_->double_slots, *frame);
  }
  return RenderWith<float>(*volume_, octree, effective, kernels.f.get(), executor, rays_float_, scratch_->float_slots, *frame);
}

Result<Frame> Renderer::Render(const RenderOptions& options, const Kernels& kernels, TileExecutor& executor) {
  Frame frame;
  Status s = Render(options, kernels, executor, &frame);
  if (!s.ok()) return s;
  return frame;
}

Result<Frame> Renderer::Render(const RenderOptions& options, const Kernels& kernels) {
  auto serial = MakeSerialExecutor();
  return Render(options, kernels, *serial);
}

Result<Frame> Renderer::Render(const RenderOptions& options) { return Render(options, ScalarKernels()); }

}  // namespace pcube
