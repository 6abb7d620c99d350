#include "crossing.h"

#include <algorithm>

#include "pcube/internal/exact_roots.h"

namespace pcube {

template <typename T>
PairCrossings<T>::PairCrossings(const FrameContext<T>& ctx) : ctx_(ctx) {
  const RenderOptions& o = ctx.opt;
  bound_skip_ = o.roots == Roots::kSampled && (o.experimental.bound_skip == BoundSkip::kOn ||
                                               (o.experimental.bound_skip == BoundSkip::kAuto && ctx.kernel.Name() == "scalar"));
  batched_ = o.roots == Roots::kExact || (!bound_skip_ && o.crossing == Crossing::kPolynomial);
  k_tables_ = ctx.qrays != nullptr && ctx.UsesK();
  in_lanes_ = batched_ && !k_tables_;
}

// C_n of the cube's rays: from the quantized rays' K tables (polynomial crossing) or from each
// ray's segment.
template <typename T>
void PairCrossings<T>::Polynomials(const T* s, std::size_t n, const Scratch<T>& sc, const Segment<T>* seg, T* c) const {
  if (k_tables_) {
    ctx_.kernel.RayPolynomialsFromK(s, sc.k.data(), n, c);
  } else {
    ctx_.kernel.RayPolynomialsFromSegments(s, seg, n, c);
  }
}

template <typename T>
void PairCrossings<T>::PerCube(std::size_t n, Scratch<T>& sc, FrameStats& st) const {
  PairBatch<T>& b = sc.batch;
  const std::size_t first = b.size() - n, cube = b.cubes.size() - 1;
  T support[kSupport], s[kSupport];
  b.SupportOf(cube, support);
  ctx_.kernel.CubeCoefficients(ctx_.opt.filter, support, s);
  b.SetCoefficients(cube, s);                                              // for the hits' normals
  const Segment<T>* seg = k_tables_ ? nullptr : b.segment.data() + first;  // the K path queues no segments
  PairBatch<T>::GrowTo(b.tau, b.size());
  if (batched_) {
    PairBatch<T>::GrowTo(b.c, b.size() * kRayCoefficients);
    Polynomials(s, n, sc, seg, &b.c[first * kRayCoefficients]);
  } else if (bound_skip_) {
    BoundedSampledCrossings(s, n, sc, seg, &b.tau[first], st);
  } else {
    ctx_.kernel.FirstCrossingsDirect(s, seg, n, ctx_.opt.steps, &b.tau[first], nullptr);
  }
}

template <typename T>
void PairCrossings<T>::Flush(PairBatch<T>& b) const {
  if (!batched_ || b.size() == 0) return;
  if (in_lanes_) {
    PairBatch<T>::GrowTo(b.tau, b.size());
    ctx_.kernel.CubeCoefficientsInLanes(ctx_.opt.filter, b.support, b.cubes.size(), b.s);
    if (ctx_.opt.roots == Roots::kExact) {  // C_n and its roots in one call, C_n kept in lanes
      ctx_.kernel.ExactCrossingsInLanes(b.s, b.cube.data(), b.segment.data(), b.size(), b.tau.data());
      return;
    }
    PairBatch<T>::GrowTo(b.c, b.size() * kRayCoefficients);
    ctx_.kernel.RayPolynomialsInLanes(b.s, b.cube.data(), b.segment.data(), b.size(), b.c.data());
  }
  if (ctx_.opt.roots == Roots::kExact) {
    ctx_.kernel.ExactFirstCrossings(b.c.data(), b.size(), b.tau.data());
  } else {
    ctx_.kernel.FirstCrossings(b.c.data(), b.size(), ctx_.opt.steps, b.tau.data(), nullptr);
  }
}

// Sampled first crossings with the Bernstein bound first: h(t) on [0, 1] lies in the hull of
// its Bernstein coefficients b_0..b_6 (b_0 = C_0 = h(0), b_6 = h(1)), so max b < 0 (by more
// than rounding) means no sample can reach the isovalue, and b_0 ≥ 0 is the entry hit eq. (4)
// would return; only the other pairs are sampled, in one compacted batch.
template <typename T>
void PairCrossings<T>::BoundedSampledCrossings(const T* s, std::size_t n, Scratch<T>& sc, const Segment<T>* seg, T* tau,
                                               FrameStats& st) const {
  sc.c.resize(n * kRayCoefficients);
  Polynomials(s, n, sc, seg, sc.c.data());
  sc.pending.clear();
  for (std::size_t r = 0; r < n; ++r) {
    const T* c = &sc.c[r * kRayCoefficients];
    if (c[0] >= 0) {
      tau[r] = 0;
      continue;
    }
    T bern[kRayCoefficients];
    MonomialToBernstein(c, bern);
    // Rounding margin, the exact roots' hull band 32ε Σ|C_n|: the conversion errs by ≤ 7ε
    // Σ|C_n| and Horner at a sample by ≤ 14ε Σ|C_n|, so below −band no computed sample can
    // reach 0 either: the decision is the one sampling would make, and ties within rounding
    // of the isovalue are sampled.
    if (*std::max_element(bern, bern + kRayCoefficients) < -HullBand(c)) {
      tau[r] = static_cast<T>(kNoCrossing);
      continue;
    }
    sc.pending.push_back(static_cast<std::uint32_t>(r));
  }
  const std::size_t m = sc.pending.size();
  st.pairs_bounded += static_cast<std::int64_t>(n - m);
  if (m == 0) return;
  sc.pending_tau.resize(m);
  if (ctx_.opt.crossing == Crossing::kDirect) {
    sc.pending_segment.resize(m);
    for (std::size_t i = 0; i < m; ++i) sc.pending_segment[i] = seg[sc.pending[i]];
    ctx_.kernel.FirstCrossingsDirect(s, sc.pending_segment.data(), m, ctx_.opt.steps, sc.pending_tau.data(), nullptr);
  } else {
    sc.pending_c.resize(m * kRayCoefficients);
    for (std::size_t i = 0; i < m; ++i)
      std::copy_n(&sc.c[sc.pending[i] * kRayCoefficients], kRayCoefficients, &sc.pending_c[i * kRayCoefficients]);
    ctx_.kernel.FirstCrossings(sc.pending_c.data(), m, ctx_.opt.steps, sc.pending_tau.data(), nullptr);
  }
  for (std::size_t i = 0; i < m; ++i) tau[sc.pending[i]] = sc.pending_tau[i];
}

template class PairCrossings<float>;
template class PairCrossings<double>;

}  // namespace pcube
