// Highway implementations of the kernel interface (core/include/pcube/kernel.h), compiled once
// per target through foreach_target.h and chosen at run time. Which loop each kernel vectorizes
// and why is in simd/README.md; the scalar reference in core/src/kernel_scalar.cc is the oracle.
//
//   CubeCoefficients     eq. (1b) in the separable form: vectors over a batch's cubes
//                        (CubeCoefficientsInLanes), one-lane vectors for one cube.
//   RayPolynomialsFromK  eq. (6) with the K table as rows of 4 (degree ≤ 3) and 8 coefficients:
//                        vectors over (row, n) flattened, so C_0..C_7 fall out of whole-vector
//                        FMAs with the cube's S expanded once per call; six accumulator chains.
//   RayPolynomialsFromSegments  exact rays: vectors over rays (S broadcast), contracting x,
//                        then y, then z; RayPolynomialsInLanes the same, each ray's own S.
//   FirstCrossings       eq. (3)–(4): vectors over the sample points t_n of one ray, Horner
//                        with broadcast C_n, first lane with h ≥ 0.
//   FirstCrossingsDirect the same crossing from eq. (1b) at u(t_n), vectors over samples.
//   ExactFirstCrossings  pcube/exact_roots.h: vectors over rays to classify by the Bernstein
//                        hull, then safeguarded Newton in lanes over the dense batch of pairs
//                        with one sign change; the rare rest take the scalar subdivision.
//   Gradients/Evaluate   eq. (5): vectors over points, nested Horner per axis (GradientsInLanes:
//                        each point's own cube).
//   BrickNetRanges       the control-net ranges of a brick's cubes: vectors over the cubes
//                        along x and their halved-net points, one axis at a time.
//   ShadePixels          pixel_shading.cc: vectors over a row's pixels.

// Sizeless vector types (SVE, RVV) cannot live in arrays, which these kernels use; pcube
// targets x86 (and NEON) only.
#ifndef HWY_DISABLED_TARGETS
#define HWY_DISABLED_TARGETS (HWY_SVE | HWY_SVE2 | HWY_SVE_256 | HWY_SVE2_128 | HWY_RVV)
#endif

#include <algorithm>
#include <cstring>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "cube_kernel.cc"
#include "hwy/foreach_target.h"  // IWYU pragma: keep
#include "hwy/highway.h"
#include "kernel_tables.h"
#include "pcube/internal/exact_roots.h"
#include "pcube/kernel.h"
#include "pcube/internal/simd_kernels.h"
#include "pcube/internal/kernel_reference.h"
#include "pcube/internal/debug_check.h"

HWY_BEFORE_NAMESPACE();
namespace pcube::simd {
namespace HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

template <typename T>
constexpr std::size_t kMaxLanes = HWY_MAX_BYTES / sizeof(T);

// ---- S = M⊗M⊗M·P (eq. 1b) --------------------------------------------------------------------
// The separable form: each of the 27 values one vector, transformed in place along x (nine
// lines of three values), then y, then z, by M's rows (kernel_tables.h) — quadratic:
// q0 = (p0 + p2)/8 + 3/4·p1, q1 = (p2 − p0)/2, q2 = (p0 + p2)/2 − p1; trilinear:
// q0 = (p0 + p1)/2, q1 = p1 − p0, q2 = 0. Six operations per line (three for trilinear), 162 in
// all. In lanes the vectors hold a batch's cubes (a whole vector of cubes for 162 operations,
// against 54 multiply-adds of one cube's outputs in the 27×27 form W·P); one cube is the same
// operations on one-lane vectors, so that a cube's S has the same bits either way.
template <class D>
HWY_INLINE void AxisTransform(D d, Filter f, hn::Vec<D>& p0, hn::Vec<D>& p1, hn::Vec<D>& p2) {
  using T = hn::TFromD<D>;
  if (f == Filter::kQuadratic) {
    const auto e = hn::Add(p0, p2);
    const auto q0 = hn::MulAdd(hn::Set(d, T(kQuadraticM[0][0])), e, hn::Mul(hn::Set(d, T(kQuadraticM[0][1])), p1));
    const auto q1 = hn::Mul(hn::Set(d, T(kQuadraticM[1][2])), hn::Sub(p2, p0));
    p2 = hn::MulSub(hn::Set(d, T(kQuadraticM[2][0])), e, p1);
    p0 = q0, p1 = q1;
  } else {
    const auto q1 = hn::Sub(p1, p0);
    p0 = hn::Mul(hn::Set(d, T(kTrilinearM[0][0])), hn::Add(p0, p1));
    p1 = q1;
    p2 = hn::Zero(d);
  }
}

// Value a of the vector's cubes at support[a·stride] (and S the same): stride 1 for one cube,
// kCubeLanes in lanes.
template <class D, typename T>
HWY_INLINE void SeparableCoefficients(D d, Filter f, const T* HWY_RESTRICT support, std::size_t stride, T* HWY_RESTRICT s) {
  // Unrolled whole, so that the 27 values stay in registers (one-lane vectors included).
  hn::Vec<D> v[kSupport];
  HWY_UNROLL(27)
  for (int a = 0; a < kSupport; ++a) v[a] = hn::LoadU(d, support + a * stride);
  HWY_UNROLL(9)
  for (int line = 0; line < 9; ++line) {  // along x: (y, z) = (line % 3, line / 3)
    const int o = 3 * line;
    AxisTransform(d, f, v[o], v[o + 1], v[o + 2]);
  }
  HWY_UNROLL(9)
  for (int line = 0; line < 9; ++line) {  // along y: (x, z)
    const int o = line % 3 + 9 * (line / 3);
    AxisTransform(d, f, v[o], v[o + 3], v[o + 6]);
  }
  HWY_UNROLL(9)
  for (int o = 0; o < 9; ++o) AxisTransform(d, f, v[o], v[o + 9], v[o + 18]);  // along z: (x, y)
  HWY_UNROLL(27)
  for (int a = 0; a < kSupport; ++a) hn::StoreU(v[a], d, s + a * stride);
}

template <typename T>
void CubeCoefficientsImpl(Filter f, const T* HWY_RESTRICT support, T* HWY_RESTRICT s) {
  SeparableCoefficients(hn::CappedTag<T, 1>(), f, support, 1, s);
}

template <typename T>
void CubeCoefficientsInLanesImpl(Filter f, const T* HWY_RESTRICT support, std::size_t count, T* HWY_RESTRICT s) {
  const hn::ScalableTag<T> d;
  for (std::size_t l = 0; l < count; l += hn::Lanes(d))
    SeparableCoefficients(d, f, support + l, static_cast<std::size_t>(kCubeLanes), s + l);
}

// ---- C from the quantized K tables ---------------------------------------------------------
// The table (kernel.h) is part A, 20 rows × 4 coefficients, then part B, 10 rows × 8. With S
// expanded the same way (S4/S8: S_ijk repeated in its row), the products over part A give
// C_n as the sum of entries with index ≡ n (mod 4), over part B (mod 8). Chains: two for part
// A and four for part B, in turn, so that every chain keeps one lane → n mapping (2N ≡ 0 mod 4
// and 4N ≡ 0 mod 8 for N ≥ 2 lanes); HWY_SCALAR (N = 1) takes the plain loop.
template <typename T>
void RayPolynomialsFromKImpl(const T* HWY_RESTRICT s, const T* const* HWY_RESTRICT k, std::size_t count, T* HWY_RESTRICT c) {
  const hn::ScalableTag<T> d;
  const std::size_t n = hn::Lanes(d);
  if (n == 1) {  // HWY_SCALAR: one lane, plain loop over the rows
    for (std::size_t r = 0; r < count; ++r) {
      T acc[8] = {};
      for (int ijk = 0; ijk < kSupport; ++ijk) {
        const KRowPlace row = KRow(ijk);
        for (int m = 0; m < row.width; ++m) acc[m] += s[ijk] * k[r][row.offset + m];
      }
      std::memcpy(c + r * kRayCoefficients, acc, kRayCoefficients * sizeof(T));
    }
    return;
  }
  HWY_ALIGN T sx[kKTableSize] = {};
  for (int ijk = 0; ijk < kSupport; ++ijk) {
    const KRowPlace row = KRow(ijk);
    for (int m = 0; m < row.width; ++m) sx[row.offset + m] = s[ijk];
  }
  const std::size_t chunks_a = kKPartA / n, chunks_b = (kKTableSize - kKPartA) / n;
  HWY_ALIGN T buf[4 * kMaxLanes<T>];
  for (std::size_t r = 0; r < count; ++r) {
    const T* HWY_RESTRICT kr = k[r];
    auto a0 = hn::Zero(d), a1 = hn::Zero(d);
    std::size_t j = 0;
    for (; j + 2 <= chunks_a; j += 2) {
      a0 = hn::MulAdd(hn::Load(d, sx + j * n), hn::LoadU(d, kr + j * n), a0);
      a1 = hn::MulAdd(hn::Load(d, sx + (j + 1) * n), hn::LoadU(d, kr + (j + 1) * n), a1);
    }
    if (j < chunks_a) a0 = hn::MulAdd(hn::Load(d, sx + j * n), hn::LoadU(d, kr + j * n), a0);
    const T* HWY_RESTRICT sb = sx + kKPartA;
    const T* HWY_RESTRICT kb = kr + kKPartA;
    auto b0 = hn::Zero(d), b1 = hn::Zero(d), b2 = hn::Zero(d), b3 = hn::Zero(d);
    j = 0;
    for (; j + 4 <= chunks_b; j += 4) {
      b0 = hn::MulAdd(hn::Load(d, sb + (j + 0) * n), hn::LoadU(d, kb + (j + 0) * n), b0);
      b1 = hn::MulAdd(hn::Load(d, sb + (j + 1) * n), hn::LoadU(d, kb + (j + 1) * n), b1);
      b2 = hn::MulAdd(hn::Load(d, sb + (j + 2) * n), hn::LoadU(d, kb + (j + 2) * n), b2);
      b3 = hn::MulAdd(hn::Load(d, sb + (j + 3) * n), hn::LoadU(d, kb + (j + 3) * n), b3);
    }
    if (j < chunks_b) b0 = hn::MulAdd(hn::Load(d, sb + j * n), hn::LoadU(d, kb + j * n), b0), ++j;
    if (j < chunks_b) b1 = hn::MulAdd(hn::Load(d, sb + j * n), hn::LoadU(d, kb + j * n), b1), ++j;
    if (j < chunks_b) b2 = hn::MulAdd(hn::Load(d, sb + j * n), hn::LoadU(d, kb + j * n), b2), ++j;
    T out[8] = {};
    if (n % 4 == 0) {  // all A chains share the mapping n = lane mod 4
      hn::Store(hn::Add(a0, a1), d, buf);
      for (std::size_t l = 0; l < n; ++l) out[l % 4] += buf[l];
    } else {
      hn::Store(a0, d, buf);
      hn::Store(a1, d, buf + n);
      for (std::size_t l = 0; l < 2 * n; ++l) out[l % 4] += buf[l];
    }
    if (n % 8 == 0) {  // all B chains share the mapping n = lane mod 8
      hn::Store(hn::Add(hn::Add(b0, b1), hn::Add(b2, b3)), d, buf);
      for (std::size_t l = 0; l < n; ++l) out[l % 8] += buf[l];
    } else {
      hn::Store(b0, d, buf);
      hn::Store(b1, d, buf + n);
      hn::Store(b2, d, buf + 2 * n);
      hn::Store(b3, d, buf + 3 * n);
      for (std::size_t l = 0; l < 4 * n; ++l) out[l % 8] += buf[l];
    }
    std::memcpy(c + r * kRayCoefficients, out, kRayCoefficients * sizeof(T));
  }
}

// ---- S_o over the lanes: one cube's, or each ray's own ------------------------------------
// Sources of S_o for kernels with rays (or points) in lanes: Start(d, r0, live) readies the
// rays r0.. (live of them), operator()(d, o) gives the vector of their S_o.
// One cube's S, broadcast.
template <typename T>
struct CubeCoefficient {
  const T* HWY_RESTRICT s;
  template <class D>
  HWY_INLINE void Start(D, std::size_t, std::size_t) {}
  template <class D>
  HWY_INLINE hn::Vec<D> operator()(D d, int o) const {
    return hn::Set(d, s[o]);
  }
};

// Each ray's own cube's S from S in lanes: broadcast where a vector's rays share one cube (a
// cube zoomed in on holds many), loaded where they are consecutive lanes (the image-order walk:
// ray l in lane l), else looked up: in the row of the batch's S_o where the row is one vector
// (16 floats: AVX-512), or in one vector's window of the row where the rays' lanes fit in it —
// always so for the object-order walk's pairs, which come grouped by cube in lane order, each
// cube with one pair or more, so that n rays span at most n lanes —, else gathered.
template <typename T>
struct LaneCoefficient {
  using TI = hwy::MakeSigned<T>;
  const T* HWY_RESTRICT s;
  const std::int32_t* HWY_RESTRICT lane;
  enum class Kind { kOne, kConsecutive, kLookup, kGather } kind = Kind::kOne;
  std::int32_t first = 0;  // kOne, kConsecutive: the first lane; kLookup: the window's
  HWY_ALIGN TI index[kMaxLanes<T>];

  template <class D>
  HWY_INLINE void Start(D d, std::size_t r0, std::size_t live) {
    const std::size_t n = hn::Lanes(d);
    first = lane[r0];
    bool one = true, consecutive = static_cast<std::size_t>(first) + n <= static_cast<std::size_t>(kCubeLanes);
    std::int32_t lo = first, hi = first;
    for (std::size_t l = 0; l < n; ++l) {
      const std::int32_t v = lane[r0 + std::min(l, live - 1)];
      index[l] = static_cast<TI>(v);
      one &= v == first;
      consecutive &= l >= live || v == first + static_cast<std::int32_t>(l);
      lo = std::min(lo, v), hi = std::max(hi, v);
    }
    if (one || consecutive) {
      kind = one ? Kind::kOne : Kind::kConsecutive;
      return;
    }
    if constexpr (hn::MaxLanes(D()) == static_cast<std::size_t>(kCubeLanes)) {
      kind = Kind::kLookup;  // the row is one vector: the window at lane 0
      first = 0;
      return;
    }
    // The window [base, base + n) inside the row, from the lowest lane where it fits.
    const auto width = static_cast<std::int32_t>(n);
    const std::int32_t base = std::min(lo, kCubeLanes - width);
    if (width > kCubeLanes || hi - base >= width) {
      kind = Kind::kGather;
      return;
    }
    kind = Kind::kLookup;
    first = base;
    for (std::size_t l = 0; l < n; ++l) index[l] = static_cast<TI>(index[l] - base);
  }
  template <class D>
  HWY_INLINE hn::Vec<D> operator()(D d, int o) const {
    const T* row = s + o * kCubeLanes;
    if (kind == Kind::kOne) return hn::Set(d, row[first]);
    if (kind == Kind::kConsecutive) return hn::LoadU(d, row + first);
    const hn::RebindToSigned<D> di;
    if constexpr (hn::MaxLanes(D()) == static_cast<std::size_t>(kCubeLanes)) {
      return hn::TableLookupLanes(hn::LoadU(d, row), hn::IndicesFromVec(d, hn::Load(di, index)));
    } else {
      if (kind == Kind::kLookup) return hn::TableLookupLanes(hn::LoadU(d, row + first), hn::IndicesFromVec(d, hn::Load(di, index)));
      return hn::GatherIndex(d, row, hn::Load(di, index));
    }
  }
};

// ---- C from exact segments -----------------------------------------------------------------
// Vectors over rays: A_jk = Σ_i S_ijk x^i (degree 2), B_k = Σ_j A_jk y^j (4), C = Σ_k B_k z^k (6),
// with x(t) = e + d·t and its square expanded per lane.
// S_o from `coef`: one cube's (CubeCoefficient) or each ray's own (LaneCoefficient).
// One vector of pairs, r0..r0+live-1 (lanes past them repeat the last), into cv: their C_n.
template <class D, typename T, class Coef>
HWY_INLINE void RayPolynomialsVector(D d, Coef& coef, const Segment<T>* HWY_RESTRICT seg, std::size_t r0, std::size_t live,
                                     hn::Vec<D>* HWY_RESTRICT cv) {
  using V = hn::Vec<D>;
  const std::size_t n = hn::Lanes(d);
  HWY_ALIGN T lanes[6][kMaxLanes<T>];
  const V two = hn::Set(d, T(2));
  coef.Start(d, r0, live);
  for (std::size_t l = 0; l < n; ++l) {
    const Segment<T>& sg = seg[r0 + std::min(l, live - 1)];
    for (int a = 0; a < 3; ++a) lanes[a][l] = sg.entry[a], lanes[3 + a][l] = sg.delta[a];
  }
  // Powers of each axis: p[axis][power][coefficient of t].
  V p[3][3][3];
  for (int a = 0; a < 3; ++a) {
    const V e = hn::Load(d, lanes[a]), dd = hn::Load(d, lanes[3 + a]);
    p[a][1][0] = e, p[a][1][1] = dd;
    p[a][2][0] = hn::Mul(e, e), p[a][2][1] = hn::Mul(two, hn::Mul(e, dd)), p[a][2][2] = hn::Mul(dd, dd);
  }
  for (int m = 0; m < kRayCoefficients; ++m) cv[m] = hn::Zero(d);
  for (int kz = 0; kz < 3; ++kz) {
    V b[5];
    for (auto& v : b) v = hn::Zero(d);
    for (int jy = 0; jy < 3; ++jy) {
      const V s0 = coef(d, 0 + 3 * jy + 9 * kz), s1 = coef(d, 1 + 3 * jy + 9 * kz), s2 = coef(d, 2 + 3 * jy + 9 * kz);
      // A(t) = s0 + s1·x + s2·x²
      const V a0 = hn::MulAdd(s2, p[0][2][0], hn::MulAdd(s1, p[0][1][0], s0));
      const V a1 = hn::MulAdd(s2, p[0][2][1], hn::Mul(s1, p[0][1][1]));
      const V a2 = hn::Mul(s2, p[0][2][2]);
      if (jy == 0) {
        b[0] = hn::Add(b[0], a0), b[1] = hn::Add(b[1], a1), b[2] = hn::Add(b[2], a2);
      } else {
        const V a[3] = {a0, a1, a2};
        for (int q = 0; q < 3; ++q)
          for (int m = 0; m < jy + 1; ++m) b[q + m] = hn::MulAdd(a[q], p[1][jy][m], b[q + m]);
      }
    }
    if (kz == 0) {
      for (int q = 0; q < 5; ++q) cv[q] = hn::Add(cv[q], b[q]);
    } else {
      for (int q = 0; q < 5; ++q)
        for (int m = 0; m < kz + 1; ++m) cv[q + m] = hn::MulAdd(b[q], p[2][kz][m], cv[q + m]);
    }
  }
}

template <class D, typename T, class Coef>
HWY_INLINE void RayPolynomialsFromSegmentsWith(D d, Coef& coef, const Segment<T>* HWY_RESTRICT seg, std::size_t count,
                                               T* HWY_RESTRICT c) {
  const std::size_t n = hn::Lanes(d);
  HWY_ALIGN T out[kRayCoefficients][kMaxLanes<T>];
  for (std::size_t r0 = 0; r0 < count; r0 += n) {
    const std::size_t live = std::min(n, count - r0);
    hn::Vec<D> cv[kRayCoefficients];
    RayPolynomialsVector(d, coef, seg, r0, live, cv);
    for (int m = 0; m < kRayCoefficients; ++m) hn::Store(cv[m], d, out[m]);
    for (std::size_t l = 0; l < live; ++l)
      for (int m = 0; m < kRayCoefficients; ++m) c[(r0 + l) * kRayCoefficients + m] = out[m][l];
  }
}

// A cube holds 1.4 pending rays on average (CT head, 512²): a batch that fills a quarter of a
// full vector runs on 4-lane vectors, which cost less per instruction than full-width ones
// (AVX-512 executes a 512-bit FMA as two 256-bit halves on this CPU) and need fewer lane copies.
template <typename T, class Coef>
void RayPolynomialsWith(Coef& coef, const Segment<T>* HWY_RESTRICT seg, std::size_t count, T* HWY_RESTRICT c) {
  const hn::ScalableTag<T> full;
  const hn::CappedTag<T, 4> quarter;
  if (count <= 4 && hn::Lanes(full) > 4) {
    RayPolynomialsFromSegmentsWith(quarter, coef, seg, count, c);
  } else {
    RayPolynomialsFromSegmentsWith(full, coef, seg, count, c);
  }
}

template <typename T>
void RayPolynomialsFromSegmentsImpl(const T* HWY_RESTRICT s, const Segment<T>* HWY_RESTRICT seg, std::size_t count,
                                    T* HWY_RESTRICT c) {
  CubeCoefficient<T> coef{s};
  RayPolynomialsWith(coef, seg, count, c);
}

template <typename T>
void RayPolynomialsInLanesImpl(const T* HWY_RESTRICT s, const std::int32_t* HWY_RESTRICT lane, const Segment<T>* HWY_RESTRICT seg,
                               std::size_t count, T* HWY_RESTRICT c) {
  LaneCoefficient<T> coef;
  coef.s = s, coef.lane = lane;
  RayPolynomialsWith(coef, seg, count, c);
}

// ---- First crossing ------------------------------------------------------------------------
// t_1..t_steps as in the reference (t_n = n·(1/steps), t_steps = 1), padded with 1 to whole
// vectors: a padded lane repeats the last sample and can never be the first to cross.
template <typename T>
class SampleTable {
 public:
  SampleTable(int steps, std::size_t lanes)
      : steps_(steps), padded_((static_cast<std::size_t>(steps) + lanes - 1) / lanes * lanes), dt_(T(1) / static_cast<T>(steps)) {
    if (padded_ > kSmall) large_.resize(padded_);
    T* t = data();
    for (std::size_t i = 0; i < padded_; ++i) {
      const std::size_t sample = i + 1;
      t[i] = sample >= static_cast<std::size_t>(steps) ? T(1) : static_cast<T>(sample) * dt_;
    }
  }
  T* data() { return padded_ > kSmall ? large_.data() : small_; }
  const T* data() const { return padded_ > kSmall ? large_.data() : small_; }
  std::size_t padded() const { return padded_; }
  T dt() const { return dt_; }

 private:
  static constexpr std::size_t kSmall = 64;
  int steps_;
  std::size_t padded_;
  T dt_;
  HWY_ALIGN T small_[kSmall];
  std::vector<T> large_;
};

// The first sample of one ray with h ≥ 0, vectors of samples at a time, and eq. (4) between it
// and the sample before; h0 = h(0) < 0 is known. h_of(t) evaluates h - iso on a vector of t.
template <class D, typename T, class HOf>
HWY_INLINE void CrossingOfRay(D d, const SampleTable<T>& table, T h0, const HOf& h_of, T* tau, int* step) {
  const std::size_t n = hn::Lanes(d);
  const T* t = table.data();
  HWY_ALIGN T h_lanes[kMaxLanes<T>];
  T last_prev = h0;  // h at the sample before the current vector
  for (std::size_t i = 0; i < table.padded(); i += n) {
    const auto h = h_of(hn::LoadU(d, t + i));
    hn::Store(h, d, h_lanes);
    const intptr_t first = hn::FindFirstTrue(d, h >= hn::Zero(d));
    if (first < 0) {
      last_prev = h_lanes[n - 1];
      continue;
    }
    const std::size_t sample = i + static_cast<std::size_t>(first) + 1;  // n in eq. (4)
    const T prev = first == 0 ? last_prev : h_lanes[first - 1];
    const T t0 = static_cast<T>(sample - 1) * table.dt();
    *tau = t0 + (t[sample - 1] - t0) * (-prev / (h_lanes[first] - prev));
    if (step) *step = static_cast<int>(sample);
    return;
  }
}

template <typename T>
void FirstCrossingsImpl(const T* HWY_RESTRICT c, std::size_t count, int steps, T* HWY_RESTRICT tau, int* HWY_RESTRICT step) {
  const hn::ScalableTag<T> d;
  const SampleTable<T> table(steps, hn::Lanes(d));
  for (std::size_t r = 0; r < count; ++r) {
    const T* cr = c + r * kRayCoefficients;
    tau[r] = static_cast<T>(kNoCrossing);
    if (step) step[r] = -1;
    if (cr[0] >= 0) {  // enters at or above the isovalue
      tau[r] = 0;
      if (step) step[r] = 0;
      continue;
    }
    const auto c0 = hn::Set(d, cr[0]), c1 = hn::Set(d, cr[1]), c2 = hn::Set(d, cr[2]), c3 = hn::Set(d, cr[3]), c4 = hn::Set(d, cr[4]),
               c5 = hn::Set(d, cr[5]), c6 = hn::Set(d, cr[6]);
    auto horner = [&](decltype(c0) tv) HWY_ATTR {  // eq. (3)
      auto h = hn::MulAdd(c6, tv, c5);
      h = hn::MulAdd(h, tv, c4);
      h = hn::MulAdd(h, tv, c3);
      h = hn::MulAdd(h, tv, c2);
      h = hn::MulAdd(h, tv, c1);
      return hn::MulAdd(h, tv, c0);
    };
    CrossingOfRay(d, table, cr[0], horner, tau + r, step ? step + r : nullptr);
  }
}

// ---- First crossing straight from eq. (1b) -------------------------------------------------
// Vectors over the sample points of one ray: u(t_n) = entry + t_n·delta per lane, then the
// nested Horner of PointsImpl. 29 FMAs per vector of samples, no C_n and no K table.
template <typename T>
void FirstCrossingsDirectImpl(const T* HWY_RESTRICT s, const Segment<T>* HWY_RESTRICT seg, std::size_t count, int steps,
                              T* HWY_RESTRICT tau, int* HWY_RESTRICT step) {
  const hn::ScalableTag<T> d;
  using V = hn::Vec<decltype(d)>;
  const SampleTable<T> table(steps, hn::Lanes(d));
  V sv[kSupport];
  for (int a = 0; a < kSupport; ++a) sv[a] = hn::Set(d, s[a]);
  auto field = [&](V x, V y, V z) HWY_ATTR {
    V b[3];
    for (int kz = 0; kz < 3; ++kz) {
      V a[3];
      for (int jy = 0; jy < 3; ++jy) {
        const int o = 3 * jy + 9 * kz;
        a[jy] = hn::MulAdd(hn::MulAdd(sv[o + 2], x, sv[o + 1]), x, sv[o]);
      }
      b[kz] = hn::MulAdd(hn::MulAdd(a[2], y, a[1]), y, a[0]);
    }
    return hn::MulAdd(hn::MulAdd(b[2], z, b[1]), z, b[0]);
  };
  for (std::size_t r = 0; r < count; ++r) {
    const Segment<T>& sg = seg[r];
    tau[r] = static_cast<T>(kNoCrossing);
    if (step) step[r] = -1;
    const V ex = hn::Set(d, sg.entry[0]), ey = hn::Set(d, sg.entry[1]), ez = hn::Set(d, sg.entry[2]);
    const V dx = hn::Set(d, sg.delta[0]), dy = hn::Set(d, sg.delta[1]), dz = hn::Set(d, sg.delta[2]);
    const T h0 = hn::GetLane(field(ex, ey, ez));  // every lane evaluates the entry point
    if (h0 >= 0) {
      tau[r] = 0;
      if (step) step[r] = 0;
      continue;
    }
    auto along = [&](V tv) HWY_ATTR { return field(hn::MulAdd(tv, dx, ex), hn::MulAdd(tv, dy, ey), hn::MulAdd(tv, dz, ez)); };
    CrossingOfRay(d, table, h0, along, tau + r, step ? step + r : nullptr);
  }
}

// ---- Gradient and value at points ----------------------------------------------------------
// Nested Horner per axis: A_jk = S_0jk + x(S_1jk + x S_2jk) and ∂A_jk/∂x = S_1jk + 2x S_2jk, then
// the same over y and z. coef(o) is the vector of S_o over the lanes: one cube's broadcast
// (PointsWith) or each lane's own cube (GradientsInLanesWith), the same operations either way.
template <bool kGradient, class D, class Coef, typename T>
HWY_INLINE void HornerAt(D d, const Coef& coef, hn::Vec<D> x, hn::Vec<D> y, hn::Vec<D> z, T (*out)[kMaxLanes<T>]) {
  using V = hn::Vec<D>;
  const V two = hn::Set(d, T(2));
  V b[3], bx[3], by[3];
  for (int kz = 0; kz < 3; ++kz) {
    V a[3], ax[3];
    for (int jy = 0; jy < 3; ++jy) {
      const int o = 3 * jy + 9 * kz;
      const V s0 = coef(o), s1 = coef(o + 1), s2 = coef(o + 2);
      a[jy] = hn::MulAdd(hn::MulAdd(s2, x, s1), x, s0);
      ax[jy] = hn::MulAdd(hn::Mul(two, s2), x, s1);
    }
    b[kz] = hn::MulAdd(hn::MulAdd(a[2], y, a[1]), y, a[0]);
    bx[kz] = hn::MulAdd(hn::MulAdd(ax[2], y, ax[1]), y, ax[0]);
    by[kz] = hn::MulAdd(hn::Mul(two, a[2]), y, a[1]);
  }
  if (kGradient) {
    hn::Store(hn::MulAdd(hn::MulAdd(bx[2], z, bx[1]), z, bx[0]), d, out[0]);
    hn::Store(hn::MulAdd(hn::MulAdd(by[2], z, by[1]), z, by[0]), d, out[1]);
    hn::Store(hn::MulAdd(hn::Mul(two, b[2]), z, b[1]), d, out[2]);
  } else {
    hn::Store(hn::MulAdd(hn::MulAdd(b[2], z, b[1]), z, b[0]), d, out[0]);
  }
}

template <bool kGradient, class D, typename T>
HWY_INLINE void PointsWith(D d, const T* HWY_RESTRICT s, const Point3<T>* HWY_RESTRICT pts, std::size_t count, T* HWY_RESTRICT value,
                           Point3<T>* HWY_RESTRICT grad) {
  const std::size_t n = hn::Lanes(d);
  HWY_ALIGN T lanes[3][kMaxLanes<T>];
  HWY_ALIGN T out[3][kMaxLanes<T>];
  auto coef = [&](int o) HWY_ATTR { return hn::Set(d, s[o]); };
  for (std::size_t r0 = 0; r0 < count; r0 += n) {
    const std::size_t live = std::min(n, count - r0);
    for (std::size_t l = 0; l < n; ++l)
      for (int a = 0; a < 3; ++a) lanes[a][l] = pts[r0 + std::min(l, live - 1)].v[a];
    HornerAt<kGradient>(d, coef, hn::Load(d, lanes[0]), hn::Load(d, lanes[1]), hn::Load(d, lanes[2]), out);
    if (kGradient) {
      for (std::size_t l = 0; l < live; ++l)
        for (int a = 0; a < 3; ++a) grad[r0 + l].v[a] = out[a][l];
    } else {
      for (std::size_t l = 0; l < live; ++l) value[r0 + l] = out[0][l];
    }
  }
}

// Each lane its own cube's S, from S in lanes (LaneCoefficient).
template <class D, typename T>
HWY_INLINE void GradientsInLanesWith(D d, const T* HWY_RESTRICT s, const std::int32_t* HWY_RESTRICT lane,
                                     const Point3<T>* HWY_RESTRICT pts, std::size_t count, Point3<T>* HWY_RESTRICT grad) {
  const std::size_t n = hn::Lanes(d);
  HWY_ALIGN T lanes[3][kMaxLanes<T>];
  HWY_ALIGN T out[3][kMaxLanes<T>];
  LaneCoefficient<T> from;
  from.s = s, from.lane = lane;
  auto coef = [&](int o) HWY_ATTR { return from(d, o); };
  for (std::size_t r0 = 0; r0 < count; r0 += n) {
    const std::size_t live = std::min(n, count - r0);
    from.Start(d, r0, live);
    for (std::size_t l = 0; l < n; ++l)
      for (int a = 0; a < 3; ++a) lanes[a][l] = pts[r0 + std::min(l, live - 1)].v[a];
    HornerAt<true>(d, coef, hn::Load(d, lanes[0]), hn::Load(d, lanes[1]), hn::Load(d, lanes[2]), out);
    for (std::size_t l = 0; l < live; ++l)
      for (int a = 0; a < 3; ++a) grad[r0 + l].v[a] = out[a][l];
  }
}

// The renderer asks for one point per hit: 4-lane vectors then, as for the ray polynomials.
template <typename T, bool kGradient>
void PointsImpl(const T* HWY_RESTRICT s, const Point3<T>* HWY_RESTRICT pts, std::size_t count, T* HWY_RESTRICT value,
                Point3<T>* HWY_RESTRICT grad) {
  const hn::ScalableTag<T> full;
  const hn::CappedTag<T, 4> quarter;
  if (count <= 4 && hn::Lanes(full) > 4) {
    PointsWith<kGradient>(quarter, s, pts, count, value, grad);
  } else {
    PointsWith<kGradient>(full, s, pts, count, value, grad);
  }
}

// ---- Exact first crossing (pcube/exact_roots.h) -------------------------------------------
// The scalar algorithm decides almost every pair at its first level: c_0 ≥ 0 is a hit at entry,
// a hull below zero is none, and one sign change with b_6 ≥ 0 brackets exactly one crossing on
// [0, 1], which safeguarded Newton finds. Only that Newton is expensive (a latency chain of two
// Horner evaluations and a division per step, 4–6 steps), so it runs in lanes, one candidate
// pair per lane:
//   1. Classify, vectors over the batch's rays: Bernstein coefficients (21 FMAs), the decisions
//      above; candidates are compressed into a dense SoA batch so that the Newton lanes are full.
//      Pairs with several sign changes (rare: a ray crossing the surface twice within a cube)
//      take the scalar subdivision of exact_roots.h.
//   2. Newton in lanes, each lane the scalar NewtonInBracket step for step (the secant start,
//      bracket update, bisection when a step leaves the bracket, the same stopping rules), until
//      every lane has stopped. Results agree with the scalar reference within the tolerance.
template <typename T>
struct NewtonCandidates {
  static constexpr std::size_t kBlock = 64;  // rays classified per pass (stack scratch, no heap)
  static constexpr std::size_t kCapacity = kBlock + kMaxLanes<T>;
  HWY_ALIGN T c[kRayCoefficients][kCapacity];
  HWY_ALIGN T b0[kCapacity];
  HWY_ALIGN T b6[kCapacity];
  HWY_ALIGN T ray[kCapacity];  // index within the block, exact in T
  std::size_t size = 0;
};

// One vector of C_n (pairs r0..r0+live-1 of the block; the lanes past them padded to enter above
// iso: decided, never stored): τ = 0 at entry, none where the hull stays below iso, Newton
// candidates compressed into cand, and the rest subdivided now with their own C_n, which
// own(l, c) writes for lane l.
template <class D, typename T, class Own>
HWY_INLINE void ClassifyExactVector(D d, const hn::Vec<D>* HWY_RESTRICT cv, std::size_t r0, std::size_t live, const Own& own,
                                    T* HWY_RESTRICT tau, NewtonCandidates<T>& cand) {
  using V = hn::Vec<D>;
  HWY_ALIGN T out[kMaxLanes<T>];
  HWY_ALIGN T scalar_lanes[kMaxLanes<T>];
  const V zero = hn::Zero(d);
  V b[kRayCoefficients];
  for (int k = 0; k <= kRayDegree; ++k) {
    V acc = hn::Mul(hn::Set(d, detail::kToBernstein<T>.m[k][0]), cv[0]);
    for (int j = 1; j <= k; ++j) acc = hn::MulAdd(hn::Set(d, detail::kToBernstein<T>.m[k][j]), cv[j], acc);
    b[k] = acc;
  }
  // The scalar test's comparisons, lane by lane (NaN behaves as there).
  V hi = b[0];
  auto down = hn::Lt(zero, zero);  // all false: a coefficient ≥ 0 followed by one < 0
  for (int k = 1; k <= kRayDegree; ++k) {
    hi = hn::IfThenElse(hn::Gt(b[k], hi), b[k], hi);
    down = hn::Or(down, hn::And(hn::Ge(b[k - 1], zero), hn::Lt(b[k], zero)));
  }
  const auto enters = hn::Ge(cv[0], zero);
  // The hull reaches iso up to its rounding band (exact_roots.h HullBand).
  V magnitude = hn::Abs(cv[0]);
  for (int m = 1; m < kRayCoefficients; ++m) magnitude = hn::Add(magnitude, hn::Abs(cv[m]));
  const V band = hn::Mul(hn::Set(d, ExactRootTolerance<T>::kBand * std::numeric_limits<T>::epsilon()), magnitude);
  const auto reaches = hn::Not(hn::Lt(hi, hn::Neg(band)));
  // b_0 < 0 ≤ b_6 with no downward change: exactly one sign change (changes = 1 + 2·downs).
  const auto newton = hn::AndNot(enters, hn::AndNot(down, hn::Ge(b[kRayDegree], zero)));
  const auto subdivide = hn::AndNot(enters, hn::AndNot(newton, reaches));
  hn::Store(hn::IfThenElse(enters, zero, hn::Set(d, static_cast<T>(kNoCrossing))), d, out);
  for (std::size_t l = 0; l < live; ++l) tau[r0 + l] = out[l];
  const std::size_t at = cand.size;
  for (int m = 0; m < kRayCoefficients; ++m) hn::CompressStore(cv[m], newton, d, cand.c[m] + at);
  hn::CompressStore(b[0], newton, d, cand.b0 + at);
  hn::CompressStore(b[kRayDegree], newton, d, cand.b6 + at);
  cand.size += hn::CompressStore(hn::Iota(d, static_cast<T>(r0)), newton, d, cand.ray + at);
  if (!hn::AllFalse(d, subdivide)) {
    hn::Store(hn::IfThenElseZero(subdivide, hn::Set(d, T(1))), d, scalar_lanes);
    for (std::size_t l = 0; l < live; ++l)
      if (scalar_lanes[l] != 0) {
        T c[kRayCoefficients];
        own(l, c);
        tau[r0 + l] = ExactFirstCrossingOutOfLine(c);  // the reference's own bits (exact_roots.h)
      }
  }
}

template <class D, typename T>
HWY_INLINE void ClassifyExactWith(D d, const T* HWY_RESTRICT c, std::size_t count, T* HWY_RESTRICT tau, NewtonCandidates<T>& cand) {
  const std::size_t n = hn::Lanes(d);
  HWY_ALIGN T lanes[kRayCoefficients][kMaxLanes<T>];
  for (std::size_t r0 = 0; r0 < count; r0 += n) {
    const std::size_t live = std::min(n, count - r0);
    for (std::size_t l = 0; l < n; ++l)
      for (int m = 0; m < kRayCoefficients; ++m)  // padded lanes enter above iso: decided, never stored
        lanes[m][l] = l < live ? c[(r0 + l) * kRayCoefficients + m] : T(m == 0 ? 1 : 0);
    hn::Vec<D> cv[kRayCoefficients];
    for (int m = 0; m < kRayCoefficients; ++m) cv[m] = hn::Load(d, lanes[m]);
    const auto own = [&](std::size_t l, T* one) { std::copy_n(c + (r0 + l) * kRayCoefficients, kRayCoefficients, one); };
    ClassifyExactVector(d, cv, r0, live, own, tau, cand);
  }
}

// A block's pairs' C_n formed vector by vector (RayPolynomialsVector) and classified in the
// same registers: no C_n written out and read back.
template <class D, typename T>
HWY_INLINE void ClassifyExactInLanesWith(D d, LaneCoefficient<T>& coef, const Segment<T>* HWY_RESTRICT seg, std::size_t b0,
                                         std::size_t count, T* HWY_RESTRICT tau, NewtonCandidates<T>& cand) {
  const std::size_t n = hn::Lanes(d);
  HWY_ALIGN T lanes[kRayCoefficients][kMaxLanes<T>];
  for (std::size_t r0 = 0; r0 < count; r0 += n) {
    const std::size_t live = std::min(n, count - r0);
    hn::Vec<D> cv[kRayCoefficients];
    RayPolynomialsVector(d, coef, seg, b0 + r0, live, cv);
    const auto in_batch = hn::FirstN(d, live);  // padded lanes enter above iso, as ClassifyExactWith's
    for (int m = 0; m < kRayCoefficients; ++m) cv[m] = hn::IfThenElse(in_batch, cv[m], hn::Set(d, T(m == 0 ? 1 : 0)));
    bool stored = false;  // C_n leaves the registers only for a vector with a pair to subdivide
    const auto own = [&](std::size_t l, T* one) {
      if (!stored) {
        for (int m = 0; m < kRayCoefficients; ++m) hn::Store(cv[m], d, lanes[m]);
        stored = true;
      }
      for (int m = 0; m < kRayCoefficients; ++m) one[m] = lanes[m][l];
    };
    ClassifyExactVector(d, cv, r0, live, own, tau, cand);
  }
}

template <class D, typename T>
HWY_INLINE void NewtonLanesWith(D d, const NewtonCandidates<T>& cand, T* HWY_RESTRICT tau) {
  using V = hn::Vec<D>;
  const std::size_t n = hn::Lanes(d);
  const V zero = hn::Zero(d), one = hn::Set(d, T(1)), half = hn::Set(d, T(0.5));
  const V tol = hn::Set(d, ExactRootTolerance<T>::kT), half_tol = hn::Set(d, T(0.5) * ExactRootTolerance<T>::kT);
  HWY_ALIGN T out[kMaxLanes<T>];
  for (std::size_t i0 = 0; i0 < cand.size; i0 += n) {
    V c[kRayCoefficients], dc[kRayDegree];  // dc[m-1] = m·c_m, the derivative's coefficients
    for (int m = 0; m < kRayCoefficients; ++m) c[m] = hn::Load(d, cand.c[m] + i0);
    for (int m = 1; m <= kRayDegree; ++m) dc[m - 1] = hn::Mul(hn::Set(d, static_cast<T>(m)), c[m]);
    auto horner = [&](V t) HWY_ATTR {
      V h = hn::MulAdd(c[6], t, c[5]);
      for (int m = 4; m >= 0; --m) h = hn::MulAdd(h, t, c[m]);
      return h;
    };
    auto slope = [&](V t) HWY_ATTR {
      V s = hn::MulAdd(dc[5], t, dc[4]);
      for (int m = 3; m >= 0; --m) s = hn::MulAdd(s, t, dc[m]);
      return s;
    };
    V lo = zero, hi = one;
    const V h_lo = hn::Load(d, cand.b0 + i0), h_hi = hn::Load(d, cand.b6 + i0);
    // The secant through (lo, h_lo), (hi, h_hi) on [0, 1], as NewtonInBracket starts.
    V t = hn::Add(lo, hn::Mul(hn::Sub(hi, lo), hn::Div(hn::Neg(h_lo), hn::Sub(h_hi, h_lo))));
    V mid = hn::Mul(half, hn::Add(lo, hi));
    t = hn::IfThenElse(hn::Gt(h_hi, h_lo), t, mid);
    t = hn::IfThenElse(hn::And(hn::Gt(t, lo), hn::Lt(t, hi)), t, mid);
    auto active = hn::FirstN(d, std::min(n, cand.size - i0));
    V result = hi;
    for (int it = 0; it < 200 && !hn::AllFalse(d, active); ++it) {
      const V h = horner(t), s = slope(t);
      const auto up = hn::Ge(h, zero);
      hi = hn::IfThenElse(up, t, hi);
      lo = hn::IfThenElse(up, lo, t);
      const auto narrow = hn::And(active, hn::Le(hn::Sub(hi, lo), tol));
      result = hn::IfThenElse(narrow, hi, result);
      active = hn::AndNot(narrow, active);
      mid = hn::Mul(half, hn::Add(lo, hi));
      V next = hn::IfThenElse(hn::Ne(s, zero), hn::Sub(t, hn::Div(h, s)), mid);
      // Converged before the bracket test, as in NewtonInBracket (a step that rounds to t is
      // the bracket's end and must not count as leaving it).
      const auto converged = hn::And(
          active, hn::And(hn::Le(hn::Abs(hn::Sub(next, t)), half_tol), hn::And(hn::Ge(next, lo), hn::Le(next, hi))));
      if (!hn::AllFalse(d, converged)) {
        // Within tol of the crossing: report the side at or above iso.
        const V at_next = hn::Min(next, hi), above = hn::Min(hi, hn::Add(t, tol));
        result = hn::IfThenElse(converged, hn::IfThenElse(hn::Ge(horner(next), zero), at_next, above), result);
        active = hn::AndNot(converged, active);
      }
      t = hn::IfThenElse(hn::And(hn::Gt(next, lo), hn::Lt(next, hi)), next, mid);
    }
    hn::Store(hn::IfThenElse(active, hi, result), d, out);  // out of steps: the bracket's upper end
    const std::size_t live = std::min(n, cand.size - i0);
    for (std::size_t l = 0; l < live; ++l) tau[static_cast<std::size_t>(cand.ray[i0 + l])] = out[l];
  }
}

// Batches of ≤ 4 (a front view holds 1.4 rays per cube) and ≤ 8 run on narrower vectors.
template <typename T, class F>
HWY_INLINE void WithWidthFor(std::size_t count, const F& f) {
  const hn::ScalableTag<T> full;
  if (count <= 4 && hn::Lanes(full) > 4) {
    f(hn::CappedTag<T, 4>());
  } else if (count <= 8 && hn::Lanes(full) > 8) {
    f(hn::CappedTag<T, 8>());
  } else {
    f(full);
  }
}

template <typename T>
void GradientsInLanesImpl(const T* HWY_RESTRICT s, const std::int32_t* HWY_RESTRICT lane, const Point3<T>* HWY_RESTRICT pts,
                          std::size_t count, Point3<T>* HWY_RESTRICT grad) {
  WithWidthFor<T>(count, [&](auto d) HWY_ATTR { GradientsInLanesWith(d, s, lane, pts, count, grad); });
}

// The block's Newton candidates (one sign change each) refined in whole vectors.
template <typename T>
void NewtonCandidatesOf(NewtonCandidates<T>& cand, T* HWY_RESTRICT tau) {
  if (cand.size == 0) return;
  for (std::size_t i = cand.size; i < cand.size + kMaxLanes<T>; ++i) {  // whole vectors, benign values
    for (int m = 0; m < kRayCoefficients; ++m) cand.c[m][i] = 0;
    cand.b0[i] = -1, cand.b6[i] = 1, cand.ray[i] = 0;
  }
  WithWidthFor<T>(cand.size, [&](auto d) HWY_ATTR { NewtonLanesWith(d, cand, tau); });
}

template <typename T>
void ExactFirstCrossingsImpl(const T* HWY_RESTRICT c, std::size_t count, T* HWY_RESTRICT tau) {
  NewtonCandidates<T> cand;
  for (std::size_t b0 = 0; b0 < count; b0 += NewtonCandidates<T>::kBlock) {
    const std::size_t block = std::min(NewtonCandidates<T>::kBlock, count - b0);
    cand.size = 0;
    WithWidthFor<T>(block, [&](auto d) HWY_ATTR { ClassifyExactWith(d, c + b0 * kRayCoefficients, block, tau + b0, cand); });
    NewtonCandidatesOf(cand, tau + b0);
  }
}

template <typename T>
void ExactCrossingsInLanesImpl(const T* HWY_RESTRICT s, const std::int32_t* HWY_RESTRICT lane, const Segment<T>* HWY_RESTRICT seg,
                               std::size_t count, T* HWY_RESTRICT tau) {
  LaneCoefficient<T> coef;
  coef.s = s, coef.lane = lane;
  NewtonCandidates<T> cand;
  for (std::size_t b0 = 0; b0 < count; b0 += NewtonCandidates<T>::kBlock) {
    const std::size_t block = std::min(NewtonCandidates<T>::kBlock, count - b0);
    cand.size = 0;
    WithWidthFor<T>(block, [&](auto d) HWY_ATTR { ClassifyExactInLanesWith(d, coef, seg, b0, block, tau + b0, cand); });
    NewtonCandidatesOf(cand, tau + b0);
  }
}

// ---- A brick's control-net ranges ---------------------------------------------------------
// The reference's passes (core/src/brick_net_ranges.cc) with its sums in the same order: the x
// pass in vectors over the cubes along x (up to E lanes), the y and z passes over one line of
// x points (4·E lanes: the cubes along x times their 4 halved-net points).
template <typename T, int E>
void QuadraticBrickRanges(const T* HWY_RESTRICT s, const std::uint8_t* rows, T* HWY_RESTRICT xp, T* HWY_RESTRICT yp,
                          T* HWY_RESTRICT lo, T* HWY_RESTRICT hi) {
  constexpr int w = E + 2, row = 4 * E;
  const hn::CappedTag<T, E> dx;
  const hn::CappedTag<T, row> d;
  const int nx = static_cast<int>(hn::Lanes(dx)), n = static_cast<int>(hn::Lanes(d));
  auto points = [](auto tag, auto a, auto b, auto c, T* out0, T* out1, T* out2, T* out3) HWY_ATTR {
    const auto half = hn::Set(tag, T(0.5)), quarter = hn::Set(tag, T(0.25)), three = hn::Set(tag, T(0.75));
    hn::StoreU(hn::Add(hn::Mul(half, a), hn::Mul(half, b)), tag, out0);
    hn::StoreU(hn::Add(hn::Mul(quarter, a), hn::Mul(three, b)), tag, out1);
    hn::StoreU(hn::Add(hn::Mul(three, b), hn::Mul(quarter, c)), tag, out2);
    hn::StoreU(hn::Add(hn::Mul(half, b), hn::Mul(half, c)), tag, out3);
  };
  for (int zy = 0; zy < w * w; ++zy) {
    if (!BrickSampleRowWanted(BrickSliceRows(rows, E, 3, zy / w), 3, zy % w)) continue;
    const T* r = s + zy * w;
    T* out = xp + zy * row;
    for (int i = 0; i < E; i += nx) {
      points(dx, hn::LoadU(dx, r + i), hn::LoadU(dx, r + i + 1), hn::LoadU(dx, r + i + 2), out + i, out + E + i, out + 2 * E + i,
             out + 3 * E + i);
    }
  }
  for (int z = 0; z < w; ++z)
    for (int j = 0; j < E; ++j) {
      if (((BrickSliceRows(rows, E, 3, z) >> j) & 1) == 0) continue;
      const T* r0 = xp + (z * w + j) * row;
      T* out = yp + (z * E + j) * 4 * row;
      for (int m = 0; m < row; m += n) {
        points(d, hn::LoadU(d, r0 + m), hn::LoadU(d, r0 + row + m), hn::LoadU(d, r0 + 2 * row + m), out + m, out + row + m,
               out + 2 * row + m, out + 3 * row + m);
      }
    }
  constexpr int line = 4 * row, plane = E * line;
  HWY_ALIGN T mn[row], mx[row];
  const auto half = hn::Set(d, T(0.5)), quarter = hn::Set(d, T(0.25)), three = hn::Set(d, T(0.75));
  for (int k = 0; k < E; ++k)
    for (int j = 0; j < E; ++j) {
      if (rows != nullptr && ((rows[k] >> j) & 1) == 0) continue;
      const T* r0 = yp + k * plane + j * line;
      for (int m = 0; m < row; m += n) {
        auto low = hn::Set(d, std::numeric_limits<T>::infinity()), high = hn::Neg(low);
        for (int qy = 0; qy < 4; ++qy) {
          const int at = qy * row + m;
          const auto a = hn::LoadU(d, r0 + at), b = hn::LoadU(d, r0 + plane + at), c = hn::LoadU(d, r0 + 2 * plane + at);
          const auto v0 = hn::Add(hn::Mul(half, a), hn::Mul(half, b)), v1 = hn::Add(hn::Mul(quarter, a), hn::Mul(three, b));
          const auto v2 = hn::Add(hn::Mul(three, b), hn::Mul(quarter, c)), v3 = hn::Add(hn::Mul(half, b), hn::Mul(half, c));
          low = hn::Min(low, hn::Min(hn::Min(v0, v1), hn::Min(v2, v3)));
          high = hn::Max(high, hn::Max(hn::Max(v0, v1), hn::Max(v2, v3)));
        }
        hn::StoreU(low, d, mn + m);
        hn::StoreU(high, d, mx + m);
      }
      for (int i = 0; i < E; ++i) {
        lo[(k * E + j) * E + i] = std::min(std::min(mn[i], mn[E + i]), std::min(mn[2 * E + i], mn[3 * E + i]));
        hi[(k * E + j) * E + i] = std::max(std::max(mx[i], mx[E + i]), std::max(mx[2 * E + i], mx[3 * E + i]));
      }
    }
}

// Trilinear: sliding minima and maxima of width 2 along x, y and z, vectors over the cubes along x.
template <typename T, int E>
void TrilinearBrickRanges(const T* HWY_RESTRICT s, const std::uint8_t* rows, T* HWY_RESTRICT xp, T* HWY_RESTRICT yp,
                          T* HWY_RESTRICT lo, T* HWY_RESTRICT hi) {
  constexpr int w = E + 1;
  const hn::CappedTag<T, E> d;
  const int n = static_cast<int>(hn::Lanes(d));
  for (int zy = 0; zy < w * w; ++zy)
    for (int i = 0; i < E; i += n) {
      const auto a = hn::LoadU(d, s + zy * w + i), b = hn::LoadU(d, s + zy * w + i + 1);
      hn::StoreU(hn::Min(a, b), d, xp + zy * 2 * E + i);
      hn::StoreU(hn::Max(a, b), d, xp + zy * 2 * E + E + i);
    }
  for (int z = 0; z < w; ++z)
    for (int j = 0; j < E; ++j)
      for (int i = 0; i < E; i += n) {
        const T* r0 = xp + (z * w + j) * 2 * E;
        T* out = yp + (z * E + j) * 2 * E;
        hn::StoreU(hn::Min(hn::LoadU(d, r0 + i), hn::LoadU(d, r0 + 2 * E + i)), d, out + i);
        hn::StoreU(hn::Max(hn::LoadU(d, r0 + E + i), hn::LoadU(d, r0 + 3 * E + i)), d, out + E + i);
      }
  for (int k = 0; k < E; ++k)
    for (int j = 0; j < E; ++j)
      for (int i = 0; i < E && (rows == nullptr || ((rows[k] >> j) & 1) != 0); i += n) {
        const T* r0 = yp + (k * E + j) * 2 * E;
        const T* r1 = r0 + E * 2 * E;
        hn::StoreU(hn::Min(hn::LoadU(d, r0 + i), hn::LoadU(d, r1 + i)), d, lo + (k * E + j) * E + i);
        hn::StoreU(hn::Max(hn::LoadU(d, r0 + E + i), hn::LoadU(d, r1 + E + i)), d, hi + (k * E + j) * E + i);
      }
}

template <typename T, int E>
void BrickRanges(Filter f, const T* s, const std::uint8_t* rows, T* scratch, T* lo, T* hi) {
  T* xp = scratch;
  T* yp = scratch + BrickXPointCount(E);
  if (f == Filter::kQuadratic) {
    QuadraticBrickRanges<T, E>(s, rows, xp, yp, lo, hi);
  } else {
    TrilinearBrickRanges<T, E>(s, rows, xp, yp, lo, hi);
  }
}

template <typename T>
void BrickNetRangesImpl(Filter f, int edge, const T* s, const std::uint8_t* rows, T* scratch, T* lo, T* hi) {
  switch (edge) {
    case 2: BrickRanges<T, 2>(f, s, rows, scratch, lo, hi); break;
    case 4: BrickRanges<T, 4>(f, s, rows, scratch, lo, hi); break;
    default: BrickRanges<T, 8>(f, s, rows, scratch, lo, hi); break;
  }
}

// pixel_shading.cc (each target's own).
void ShadePixelsImpl(const PixelShading& k, const std::uint8_t* HWY_RESTRICT hit, const float* HWY_RESTRICT normal,
                     const float* HWY_RESTRICT t, std::size_t count, std::uint32_t* HWY_RESTRICT rgb);

template <typename T>
class HwyKernel final : public CubeKernel<T> {
 public:
  std::string Name() const override { return std::string("simd:") + hwy::TargetName(HWY_TARGET); }
  void CubeCoefficients(Filter f, const T* support, T* s) const override { CubeCoefficientsImpl(f, support, s); }
  void CubeCoefficientsInLanes(Filter f, const T* support, std::size_t count, T* s) const override {
    PCUBE_DCHECK(count <= static_cast<std::size_t>(kCubeLanes));
    CubeCoefficientsInLanesImpl(f, support, count, s);
  }
  void RayPolynomialsFromK(const T* s, const T* const* k, std::size_t count, T* c) const override {
    RayPolynomialsFromKImpl(s, k, count, c);
  }
  void RayPolynomialsFromSegments(const T* s, const Segment<T>* seg, std::size_t count, T* c) const override {
    RayPolynomialsFromSegmentsImpl(s, seg, count, c);
  }
  void RayPolynomialsInLanes(const T* s, const std::int32_t* lane, const Segment<T>* seg, std::size_t count, T* c) const override {
    RayPolynomialsInLanesImpl(s, lane, seg, count, c);
  }
  void FirstCrossings(const T* c, std::size_t count, int steps, T* tau, int* step) const override {
    FirstCrossingsImpl(c, count, steps, tau, step);
  }
  void FirstCrossingsDirect(const T* s, const Segment<T>* seg, std::size_t count, int steps, T* tau, int* step) const override {
    FirstCrossingsDirectImpl(s, seg, count, steps, tau, step);
  }
  void ExactFirstCrossings(const T* c, std::size_t count, T* tau) const override { ExactFirstCrossingsImpl(c, count, tau); }
  void ExactCrossingsInLanes(const T* s, const std::int32_t* lane, const Segment<T>* seg, std::size_t count, T* tau) const override {
    ExactCrossingsInLanesImpl(s, lane, seg, count, tau);
  }
  void Gradients(const T* s, const Point3<T>* local, std::size_t count, Point3<T>* grad) const override {
    PointsImpl<T, true>(s, local, count, nullptr, grad);
  }
  void Evaluate(const T* s, const Point3<T>* local, std::size_t count, T* value) const override {
    PointsImpl<T, false>(s, local, count, value, nullptr);
  }
  void GradientsInLanes(const T* s, const std::int32_t* lane, const Point3<T>* local, std::size_t count,
                        Point3<T>* grad) const override {
    GradientsInLanesImpl(s, lane, local, count, grad);
  }
  void BrickNetRanges(Filter f, int edge, const T* samples, const std::uint8_t* rows, T* scratch, T* lo, T* hi) const override {
    PCUBE_DCHECK(edge == 2 || edge == 4 || edge == 8);
    BrickNetRangesImpl(f, edge, samples, rows, scratch, lo, hi);
  }
  void ShadePixels(const PixelShading& k, const std::uint8_t* hit, const float* normal, const float* t, std::size_t count,
                   std::uint32_t* rgb) const override {
    ShadePixelsImpl(k, hit, normal, t, count, rgb);
  }
};

CubeKernel<float>* NewKernelF() { return new HwyKernel<float>(); }
CubeKernel<double>* NewKernelD() { return new HwyKernel<double>(); }

}  // namespace HWY_NAMESPACE
}  // namespace pcube::simd
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace pcube::simd {
namespace {

struct Entry {
  std::int64_t bit;
  const char* name;
  CubeKernel<float>* (*make_f)();
  CubeKernel<double>* (*make_d)();
};

// Best first. Each line exists only when foreach_target.h compiled that target.
constexpr Entry kEntries[] = {
#if HWY_TARGETS & HWY_AVX3_DL
    {HWY_AVX3_DL, "avx3_dl", &N_AVX3_DL::NewKernelF, &N_AVX3_DL::NewKernelD},
#endif
#if HWY_TARGETS & HWY_AVX3
    {HWY_AVX3, "avx3", &N_AVX3::NewKernelF, &N_AVX3::NewKernelD},
#endif
#if HWY_TARGETS & HWY_AVX2
    {HWY_AVX2, "avx2", &N_AVX2::NewKernelF, &N_AVX2::NewKernelD},
#endif
#if HWY_TARGETS & HWY_SSE4
    {HWY_SSE4, "sse4", &N_SSE4::NewKernelF, &N_SSE4::NewKernelD},
#endif
#if HWY_TARGETS & HWY_SSSE3
    {HWY_SSSE3, "ssse3", &N_SSSE3::NewKernelF, &N_SSSE3::NewKernelD},
#endif
#if HWY_TARGETS & HWY_NEON
    {HWY_NEON, "neon", &N_NEON::NewKernelF, &N_NEON::NewKernelD},
#endif
#if HWY_TARGETS & HWY_EMU128
    {HWY_EMU128, "emu128", &N_EMU128::NewKernelF, &N_EMU128::NewKernelD},
#endif
#if HWY_TARGETS & HWY_SCALAR
    {HWY_SCALAR, "hwy_scalar", &N_SCALAR::NewKernelF, &N_SCALAR::NewKernelD},
#endif
};

const Entry* Find(std::int64_t target) {
  for (const Entry& e : kEntries)
    if (e.bit == target) return &e;
  return nullptr;
}

}  // namespace

std::vector<CompiledTarget> CompiledTargets() {
  std::vector<CompiledTarget> out;
  for (const Entry& e : kEntries) out.push_back({e.bit, e.name});
  return out;
}

std::int64_t SupportedTargetBits() { return hwy::SupportedTargets(); }

std::unique_ptr<CubeKernel<float>> MakeKernelF(std::int64_t target) {
  const Entry* e = Find(target);
  return e ? std::unique_ptr<CubeKernel<float>>(e->make_f()) : nullptr;
}
std::unique_ptr<CubeKernel<double>> MakeKernelD(std::int64_t target) {
  const Entry* e = Find(target);
  return e ? std::unique_ptr<CubeKernel<double>>(e->make_d()) : nullptr;
}

}  // namespace pcube::simd
#endif  // HWY_ONCE
