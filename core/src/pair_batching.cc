#include "pair_batching.h"

#include <algorithm>
#include <bit>
#include <cmath>

#include "pcube/camera.h"
#include "pcube/filter.h"
#include "pair_segment.h"
#include "pcube/internal/debug_check.h"

namespace pcube {

template <typename T>
std::size_t PairBatcher<T>::Queue(std::int64_t ci, std::int64_t cj, std::int64_t ck, double ac, double bc, double tc,
                                  const PixelRect* rect, const Tile& tile, Scratch<T>& sc, FrameStats& st, Met* met) const {
  PairBatch<T>& b = sc.batch;
  const std::size_t first = b.size();
  const auto cube = static_cast<std::int32_t>(b.cubes.size());
  sc.k.clear();
  *met = Met::kPending;
  if (rect != nullptr) {
    QueueFromEye(ctx_.Centre(ci, cj, ck), *rect, cube, sc);
    tc = 0;  // the intervals are absolute
  } else if (ctx_.qrays != nullptr) {
    QueueQuantized(ac, bc, cube, tile, sc);
  } else {
    *met = QueueExact(ac, bc, tc, cube, tile, sc);
  }
  return AddCube(ci, cj, ck, tc, first, sc, st);
}

template <typename T>
void PairBatcher<T>::SetSupport(const T* gathered, Scratch<T>& sc) const {
  PairBatch<T>& b = sc.batch;
  if (gathered != nullptr) {
    b.SetSupport(gathered);
    return;
  }
  const typename PairBatch<T>::Cube& c = b.cubes.back();
  ctx_.SupportInLane(c.i, c.j, c.k, b.SupportLane());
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
    ctx_.Support(ci, cj, ck, own);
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
    if (ctx_.UsesK()) {
      b.Add(p, cube, ray.s0, ray.s1);
      sc.k.push_back(q.K(e->ray));
    } else {
      b.Add(p, cube, ray.s0, ray.s1, ray.segment);
    }
  }
}

template <typename T>
typename PairBatcher<T>::Met PairBatcher<T>::QueueExact(double ac, double bc, double tc, std::int32_t cube, const Tile& tile,
                                                        Scratch<T>& sc) const {
  const int width = ctx_.frame.width;
  const int pa0 = FirstCentre(ac + hex_.a_min, tile.x0, tile.x1 - 1), pa1 = LastCentre(ac + hex_.a_max, tile.x0, tile.x1 - 1);
  const int pb0 = FirstCentre(bc + hex_.b_min, tile.y0, tile.y1 - 1), pb1 = LastCentre(bc + hex_.b_max, tile.y0, tile.y1 - 1);
  if (pa0 > pa1 || pb0 > pb1) return Met::kNoPixel;
  bool pending = false;
  for (int py = pb0; py <= pb1; ++py)
    for (int px = pa0; px <= pa1; ++px) {
      const auto p = static_cast<std::int32_t>(py * width + px);
      if (ctx_.frame.hit[p]) continue;
      pending = true;
      QueuePixel(px, py, p, ac, bc, tc, cube, sc);
    }
  return pending ? Met::kPending : Met::kAllHit;
}

// Each pixel's own ray from the eye against the cube (pair_segment.h).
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
      Segment<T> seg;
      if (!EyePair(view, ctx_.kept, q, d, &s0, &s1, &seg)) continue;
      b.Add(p, cube, s0, s1, seg);
    }
}

template class PairBatcher<float>;
template class PairBatcher<double>;

}  // namespace pcube
