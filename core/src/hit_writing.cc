#include "hit_writing.h"

#include <algorithm>
#include <array>
#include <cmath>

#include "pcube/filter.h"
#include "pcube/internal/kernel_reference.h"
#include "pcube/internal/debug_check.h"

namespace pcube {

template <typename T>
HitWriter<T>::HitWriter(const FrameContext<T>& ctx) : ctx_(ctx), shader_(ctx.opt.shading, ctx.view) {}

template <typename T>
void HitWriter<T>::Write(const PairBatch<T>& b, Tile& tile, FrameStats& st) const {
  Frame& frame = ctx_.frame;
  const View& view = ctx_.view;
  const int width = frame.width;
  const double inv_width = 1.0 / width;
  const bool quadratic = ctx_.opt.filter == Filter::kQuadratic;
  // The quadratic filter's normals a chunk of hits at a time, each hit in its own cube (the
  // kernel's lanes hold the hits); every other buffer is written as the hit is found.
  PendingNormals pending;
  // 64 pairs at a time: first which of them are hits, without a branch per pair (whether a
  // crossing was found is a coin toss to the branch predictor), the pixel's flag set at once so
  // that the pixel's later pairs are discarded; then each hit's buffers, in walk order.
  std::int32_t hits[64];
  for (std::size_t r0 = 0; r0 < b.size(); r0 += 64) {
    const std::size_t end = std::min(b.size(), r0 + 64);
    int n = 0;
    std::int64_t live = 0;
    for (std::size_t r = r0; r < end; ++r) {
      const std::int32_t p = b.pixel[r];
      const std::uint8_t had = frame.hit[p];  // a hit of this batch's earlier pairs
      const bool pending_pixel = had == 0;
      const bool hit = pending_pixel & !(b.tau[r] < 0);
      live += pending_pixel;
      hits[n] = static_cast<std::int32_t>(r);
      n += hit;
      frame.hit[p] = static_cast<std::uint8_t>(had | static_cast<std::uint8_t>(hit));
    }
    st.ray_cube_pairs += live;
    st.work.pairs_discarded += static_cast<std::int64_t>(end - r0) - live;
    for (int h = 0; h < n; ++h) {
      const auto r = static_cast<std::size_t>(hits[h]);
      const std::int32_t p = b.pixel[r];
      const double tau = static_cast<double>(b.tau[r]);
      PCUBE_DCHECK(tau >= 0 && tau <= 1);  // the crossing kernels return a crossing in [0, 1] of the interval
      const auto& cube = b.cubes[static_cast<std::size_t>(b.cube[r])];
      const double s0 = b.s0[r], s1 = b.s1[r];
      const double t = cube.tc + s0 + tau * (s1 - s0);
      // p's row without an integer division: (p + ½)/width lies at least ½/width from the
      // integers, far beyond the product's rounding for any frame that fits in memory.
      const int py = static_cast<int>((static_cast<double>(p) + 0.5) * inv_width), px = p - py * width;
      PCUBE_DCHECK(px == p % width && py == p / width);
      const Vec3 pos = view.RayPoint(px, py, t);
      const Vec3 centre = ctx_.Centre(cube.i, cube.j, cube.k);
      // The quadratic filter's local point straight into the pending chunk (a copy of a point
      // just stored as three values would wait for the stores).
      Point3<T> own;
      Point3<T>& local = quadratic ? pending.local[pending.size] : own;
      for (int i = 0; i < 3; ++i) local.v[i] = static_cast<T>(std::clamp(pos[i] - centre[i], -0.5, 0.5));
      if (tau == 0) frame.hit[p] = HitFlag(px, py, t);
      tile.MarkHit(px, py);
      frame.t[p] = static_cast<float>(t);
      for (int i = 0; i < 3; ++i) frame.position[3 * p + i] = static_cast<float>(pos[i]);
      tile.remaining--;
      if (!quadratic) {
        StoreNormal(p, TrilinearGradient(cube.i, cube.j, cube.k, local));
        continue;
      }
      pending.pixel[pending.size] = p;
      pending.lane[pending.size] = b.cube[r];
      if (++pending.size == PendingNormals::kChunk) WriteNormals(b, pending);
    }
  }
  WriteNormals(b, pending);
}

template <typename T>
void HitWriter<T>::WriteNormals(const PairBatch<T>& b, PendingNormals& pending) const {
  if (pending.size == 0) return;
  ctx_.kernel.GradientsInLanes(b.s, pending.lane, pending.local, pending.size, pending.grad);
  for (int h = 0; h < pending.size; ++h) {
    const Point3<T>& g = pending.grad[h];
    StoreNormal(pending.pixel[h], {static_cast<double>(g.v[0]), static_cast<double>(g.v[1]), static_cast<double>(g.v[2])});
  }
  pending.size = 0;
}

// The unit gradient into the normal buffer; a flat field's faces the viewer.
template <typename T>
void HitWriter<T>::StoreNormal(std::int32_t p, Vec3 g) const {
  const double len = std::sqrt(g[0] * g[0] + g[1] * g[1] + g[2] * g[2]);
  if (len > 0 && std::isfinite(len)) {  // the value-range check (Renderer::Render) keeps it finite
    for (double& x : g) x /= len;
  } else {
    const View& view = ctx_.view;
    g = {-view.forward[0], -view.forward[1], -view.forward[2]};
  }
  for (int i = 0; i < 3; ++i) ctx_.frame.normal[3 * p + i] = static_cast<float>(g[i]);
}

// The trilinear filter's ∇h in index space (the paper's ray-casting comparison): the trilinear
// interpolation of the central-difference gradients at the cell's 8 corners. (The quadratic
// filter's is analytic, eq. 5: the kernel's GradientsInLanes.)
template <typename T>
Vec3 HitWriter<T>::TrilinearGradient(std::int64_t ci, std::int64_t cj, std::int64_t ck, const Point3<T>& local) const {
  // The cell's local coordinates run over [−½, ½] per axis (f(u) = (P0 + P1)/2 + (P1 − P0)·u),
  // so the trilinear weights of the corners are ½ − u and ½ + u: 24 multiply-adds in double
  // on the eight corner gradients, instead of three monomial transforms and evaluations.
  std::array<double, 3> cd[8];
  CornerGradients(ctx_.volume, ctx_.Local(0, ci), ctx_.Local(1, cj), ctx_.Local(2, ck), cd);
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

template <typename T>
std::int64_t HitWriter<T>::Shade(const Tile& tile) const {
  return ShadePixels(shader_, ctx_.view, tile.x0, tile.y0, tile.x1, tile.y1, ctx_.frame, ctx_.kernel);
}

template <typename T>
std::int64_t ShadePixels(const FrameShader& shader, const View& view, int x0, int y0, int x1, int y1, Frame& frame,
                         const CubeKernel<T>& kernel) {
  const PixelShading& k = shader.pixels();
  std::int64_t hits = 0;
  if (view.perspective()) {  // two-sided against each pixel's own ray
    for (int py = y0; py < y1; ++py)
      for (int px = x0; px < x1; ++px) {
        const std::size_t p = static_cast<std::size_t>(py) * frame.width + px;
        unsigned char* rgb = &frame.rgb[3 * p];
        if (!frame.hit[p]) {
          UnpackRgb(k.background, rgb);
          continue;
        }
        ++hits;
        Vec3 n = StoredWorldNormal(k, &frame.normal[3 * p]);
        CapNormal(view, frame.hit[p], px, py, &n);
        const Vec3 d = view.RayDirection(px, py);
        const Vec3 toward{-d[0] * k.spacing[0], -d[1] * k.spacing[1], -d[2] * k.spacing[2]};
        shader.ShadeHit(n, frame.t[p], rgb, &toward);
      }
    return hits;
  }
  // Orthographic: the kernel shades a row's pixels at a time; the caps (Frame::hit ≥ 2), whose
  // normal is the cut's, one by one.
  constexpr int kChunk = 64;
  std::uint32_t packed[kChunk];
  for (int py = y0; py < y1; ++py)
    for (int c0 = x0; c0 < x1; c0 += kChunk) {
      const int n = std::min(kChunk, x1 - c0);
      const std::size_t p0 = static_cast<std::size_t>(py) * frame.width + c0;
      const std::uint8_t* hit = &frame.hit[p0];
      kernel.ShadePixels(k, hit, &frame.normal[3 * p0], &frame.t[p0], static_cast<std::size_t>(n), packed);
      unsigned char* rgb = &frame.rgb[3 * p0];
      for (int x = 0; x < n; ++x) {
        hits += hit[x] != 0;
        if (hit[x] >= 2) {
          Vec3 cap{};
          CapNormal(view, hit[x], c0 + x, py, &cap);
          shader.ShadeHit(cap, frame.t[p0 + x], rgb + 3 * x);
          continue;
        }
        UnpackRgb(packed[x], rgb + 3 * x);
      }
    }
  return hits;
}

template std::int64_t ShadePixels(const FrameShader&, const View&, int, int, int, int, Frame&, const CubeKernel<float>&);
template std::int64_t ShadePixels(const FrameShader&, const View&, int, int, int, int, Frame&, const CubeKernel<double>&);

// Frame::hit value of a hit at a cube's entry, at ray parameter t: the cap value of the surface
// through which the pixel's ray enters the kept part of the domain (ray_clipping.h: 2 + axis for
// a face of the domain or the clip box, 5 the near plane, 6 + i clip plane i) when the hit lies
// there, else 1. Decided on the pixel's own ray, within the quantized rays' error (0.05 voxel),
// so the same for every kernel and for quantized and exact rays.
template <typename T>
std::uint8_t HitWriter<T>::HitFlag(int px, int py, double t) const {
  const View& view = ctx_.view;
  double entry, scale;
  int surface;
  ctx_.kept.Entry(view.RayOrigin(px, py), view.RayDirection(px, py), &entry, &surface, &scale);
  if (surface < 0) return 1;
  return std::fabs(t - entry) * scale <= 0.05 ? static_cast<std::uint8_t>(surface) : 1;
}

// A ray that enters the kept domain where the field is already at or above the isovalue hits
// the surface it enters through: the visible surface there is that face or cut (a cap, as where
// a clipping plane cuts a solid), so it is shaded with the surface's outward normal (towards
// the removed side). The field's gradient lies nearly in the face there and its sign against
// the view is decided by rounding, which made SIMD and scalar shading differ on the whole cap.
// The AOV keeps the gradient.
void CapNormal(const View& view, std::uint8_t flag, int px, int py, Vec3* n) {
  if (flag < 2) return;
  if (flag <= 4) {
    const int a = flag - 2;
    *n = {0, 0, 0};
    (*n)[a] = view.RayDirection(px, py)[a] > 0 ? -1 : 1;  // index and world axes are parallel
  } else if (flag == 5) {
    *n = {-view.forward[0], -view.forward[1], -view.forward[2]};
  } else {
    // A plane's index-space normal is the gradient of a·x + b·y + c·z + d; in world space
    // (x_world = x·spacing) it is divided by the spacing.
    const ClipPlane& p = view.planes[static_cast<std::size_t>(flag - 6)];
    const Vec3 g{p.a / view.spacing[0], p.b / view.spacing[1], p.c / view.spacing[2]};
    const double len = std::sqrt(g[0] * g[0] + g[1] * g[1] + g[2] * g[2]);
    *n = {-g[0] / len, -g[1] / len, -g[2] / len};
  }
}

template class HitWriter<float>;
template class HitWriter<double>;

}  // namespace pcube
