#include "pair_batching.h"

#include <algorithm>
#include <cmath>

#include "pcube/camera.h"
#include "pcube/filter.h"
#include "support_gather.h"
#include "pcube/internal/debug_check.h"

namespace pcube {

template <typename T>
std::size_t PairBatcher<T>::Queue(std::int64_t ci, std::int64_t cj, std::int64_t ck, double ac, double bc, double tc,
                                  const T* gathered, const PixelRect* rect, const Tile& tile, Scratch<T>& sc, FrameStats& st) const {
  PairBatch<T>& b = sc.batch;
  const std::size_t first = b.size();
  const auto cube = static_cast<std::int32_t>(b.cubes.size());
  sc.k.clear();
  sc.segment.clear();
  if (rect != nullptr) {
    QueueFromEye(ctx_.Centre(ci, cj, ck), *rect, cube, sc);
    tc = 0;  // the intervals are absolute
  } else if (ctx_.qrays != nullptr) {
    QueueQuantized(ac, bc, cube, tile, sc);
  } else {
    QueueExact(ac, bc, tc, cube, tile, sc);
  }
  const std::size_t n = b.size() - first;
  if (n == 0) {  // S is computed only for cubes that some pending ray crosses
    st.work.cubes_idle++;
    return 0;
  }
  st.work.cubes_visited++;
  b.cubes.emplace_back();
  typename PairBatch<T>::Cube& c = b.cubes.back();
  c.i = ci, c.j = cj, c.k = ck, c.tc = tc;
  Coefficients(ci, cj, ck, gathered, c.s);
  return n;
}

template <typename T>
void PairBatcher<T>::EagerCoefficients(std::int64_t ci, std::int64_t cj, std::int64_t ck, const T* gathered, Scratch<T>& sc,
                                       FrameStats& st) const {
  T s[kSupport];
  Coefficients(ci, cj, ck, gathered, s);
  st.work.cubes_eager++;
  sc.sink += s[0];
}

template <typename T>
void PairBatcher<T>::Coefficients(std::int64_t ci, std::int64_t cj, std::int64_t ck, const T* gathered, T* s) const {
  T own[kSupport];
  const T* support = gathered;
  if (support == nullptr) {
    if (ctx_.byte_values != nullptr) {
      GatherByteSupport(ctx_.volume, ctx_.opt.filter, ci, cj, ck, ctx_.byte_values, own);
    } else {
      GatherSupport(ctx_.volume, ctx_.opt.filter, ci, cj, ck, ctx_.opt.iso, own);
    }
    support = own;
  }
  ctx_.kernel.CubeCoefficients(ctx_.opt.filter, support, s);
}

template <typename T>
void PairBatcher<T>::QueueQuantized(double ac, double bc, std::int32_t cube, const Tile& tile, Scratch<T>& sc) const {
  PairBatch<T>& b = sc.batch;
  const QuantizedRays<T>& q = *ctx_.qrays;
  const int width = ctx_.frame.width;
  const double fla = std::floor(ac), flb = std::floor(bc);
  const auto ia = static_cast<std::int64_t>(fla), ib = static_cast<std::int64_t>(flb);
  const typename QuantizedRays<T>::PixelEntry *begin, *end;
  q.Pixels(ac - fla, bc - flb, &begin, &end);
  for (auto* e = begin; e != end; ++e) {
    const std::int64_t px = ia + e->da, py = ib + e->db;
    if (px < tile.x0 || px >= tile.x1 || py < tile.y0 || py >= tile.y1) continue;
    const auto p = static_cast<std::int32_t>(py * width + px);
    if (ctx_.frame.hit[p]) continue;
    const auto& ray = q.ray(e->ray);
    b.pixel.push_back(p);
    b.cube.push_back(cube);
    b.s0.push_back(ray.s0);
    b.s1.push_back(ray.s1);
    if (ctx_.UsesK()) {
      sc.k.push_back(q.K(e->ray));
    } else {
      sc.segment.push_back(ray.segment);
    }
  }
}

template <typename T>
void PairBatcher<T>::QueueExact(double ac, double bc, double tc, std::int32_t cube, const Tile& tile, Scratch<T>& sc) const {
  PairBatch<T>& b = sc.batch;
  const View& view = ctx_.view;
  const int width = ctx_.frame.width;
  const int pa0 = FirstCentre(ac + hex_.a_min, tile.x0, tile.x1 - 1), pa1 = LastCentre(ac + hex_.a_max, tile.x0, tile.x1 - 1);
  const int pb0 = FirstCentre(bc + hex_.b_min, tile.y0, tile.y1 - 1), pb1 = LastCentre(bc + hex_.b_max, tile.y0, tile.y1 - 1);
  for (int py = pb0; py <= pb1; ++py)
    for (int px = pa0; px <= pa1; ++px) {
      const auto p = static_cast<std::int32_t>(py * width + px);
      if (ctx_.frame.hit[p]) continue;
      const double ea = static_cast<double>(px) - ac, eb = static_cast<double>(py) - bc;
      double q[3], s0, s1;
      for (int i = 0; i < 3; ++i) q[i] = ea * view.du[i] + eb * view.dv[i];
      if (!CubeInterval(q, view.dir.data(), &s0, &s1)) continue;
      if (ctx_.kept.Cuts()) {  // the kept interval, moved to t relative to the cube centre's tc
        double t0 = -1e300, t1 = 1e300;
        if (!ctx_.kept.Narrow(view.RayOrigin(px, py), view.dir, &t0, &t1)) continue;
        s0 = std::max(s0, t0 - tc), s1 = std::min(s1, t1 - tc);
        if (!(s0 < s1)) continue;
      }
      Segment<T> seg;
      for (int i = 0; i < 3; ++i) {
        seg.entry[i] = static_cast<T>(q[i] + s0 * view.dir[i]);
        seg.delta[i] = static_cast<T>((s1 - s0) * view.dir[i]);
      }
      PCUBE_DCHECK(s0 <= s1);
      b.pixel.push_back(p);
      b.cube.push_back(cube);
      b.s0.push_back(s0);
      b.s1.push_back(s1);
      sc.segment.push_back(seg);
    }
}

// Each pixel's own ray from the eye, o + t·d, against the cube [c − ½, c + ½]: with q = o − c,
// the interval where q + t·d lies in the unit cube, cut to what the clipping keeps (where it
// cuts: ray_clipping.h); the segment in the cube's local coordinates as for orthographic rays.
template <typename T>
void PairBatcher<T>::QueueFromEye(const Vec3& centre, const PixelRect& rect, std::int32_t cube, Scratch<T>& sc) const {
  PairBatch<T>& b = sc.batch;
  const View& view = ctx_.view;
  const int width = ctx_.frame.width;
  const double q[3] = {view.origin[0] - centre[0], view.origin[1] - centre[1], view.origin[2] - centre[2]};
  for (int py = rect.y0; py <= rect.y1; ++py)
    for (int px = rect.x0; px <= rect.x1; ++px) {
      const auto p = static_cast<std::int32_t>(py * width + px);
      if (ctx_.frame.hit[p]) continue;
      const Vec3 d = view.RayDirection(px, py);
      double s0, s1;
      if (!CubeInterval(q, d.data(), &s0, &s1)) continue;
      s0 = std::max(s0, view.near);  // never behind the eye, whatever the rounding of the domain's depth
      if (!(s0 < s1) || (ctx_.kept.Cuts() && !ctx_.kept.Narrow(view.origin, d, &s0, &s1))) continue;
      Segment<T> seg;
      for (int i = 0; i < 3; ++i) {
        seg.entry[i] = static_cast<T>(q[i] + s0 * d[i]);
        seg.delta[i] = static_cast<T>((s1 - s0) * d[i]);
      }
      b.pixel.push_back(p);
      b.cube.push_back(cube);
      b.s0.push_back(s0);
      b.s1.push_back(s1);
      sc.segment.push_back(seg);
    }
}

template class PairBatcher<float>;
template class PairBatcher<double>;

}  // namespace pcube
