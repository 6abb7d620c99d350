// The exact first crossing of a ray's degree-6 polynomial (beyond the paper, which samples):
// the first t in [0, 1] with h(t) - iso ≥ 0, found by a method that cannot miss a crossing.
//
//   1. Bernstein form on [0, 1]: b_k = Σ_{j≤k} (C(k,j)/C(6,j)) c_j (21 multiply-adds). h on an
//      interval lies in the convex hull of its Bernstein coefficients, so
//      max_k b_k < −band  ⇒  no crossing (the cheap bound that skips most pairs), and
//      b_0 ≥ 0            ⇒  a hit at the interval's start.
//      band = 32ε·Σ|c_n| covers the rounding of the conversion and of the subdivisions below:
//      near a tangent touch the hull is zero up to rounding, so without the band rounding
//      alone would decide whether the touch is found.
//   2. Otherwise split at the midpoint (de Casteljau, exact in the Bernstein basis) and search the
//      left half first, so the first crossing is found first.
//   3. An interval whose coefficients change sign once and end at or above zero holds exactly one
//      crossing (the variation-diminishing property): there, safeguarded Newton on h (bisection
//      when a step leaves the bracket) converges to |Δt| ≤ tol.
//   4. An interval narrower than tol whose hull still reaches −band is a hit at its start: this
//      is how tangent touches (h reaching iso without crossing) count as hits. So does a
//      polynomial that comes within rounding of iso without reaching it: a touch up to rounding.
// Accuracy: t within tol = 2⁻²⁰ (float) or 2⁻⁴⁰ (double) of a point where h = iso up to rounding;
// in voxels, tol times the segment's length (≤ √3). Header-only so that every kernel (the scalar
// reference in core, each Highway target in simd/) compiles the same algorithm.
#pragma once

#include <cmath>
#include <limits>

#include "pcube/filter.h"

namespace pcube {

template <typename T>
struct ExactRootTolerance {
  static constexpr T kT = sizeof(T) == 4 ? T(1.0 / (1 << 20)) : T(1.0 / (1LL << 40));
  // The hull's rounding band in units of ε·Σ|c_n| (step 1).
  static constexpr T kBand = T(32);
};

// The rounding band of a polynomial's Bernstein hull: kBand·ε·Σ|c_n|.
template <typename T>
inline T HullBand(const T* c) {
  T magnitude = 0;
  for (int n = 0; n <= kRayDegree; ++n) magnitude += std::fabs(c[n]);
  return ExactRootTolerance<T>::kBand * std::numeric_limits<T>::epsilon() * magnitude;
}

// Monomial coefficients c[0..6] on t ∈ [0,1] → Bernstein coefficients b[0..6].
namespace detail {
// kToBernstein[k][j] = C(k,j) / C(6,j) for j ≤ k ≤ 6 (0 above the diagonal).
template <typename T>
struct BernsteinMatrix {
  T m[7][7];
};
template <typename T>
constexpr BernsteinMatrix<T> MakeBernsteinMatrix() {
  BernsteinMatrix<T> out{};
  double pascal[7][7] = {};
  for (int k = 0; k < 7; ++k) {
    pascal[k][0] = 1;
    for (int j = 1; j <= k; ++j) pascal[k][j] = pascal[k - 1][j - 1] + (j < k ? pascal[k - 1][j] : 0);
  }
  for (int k = 0; k < 7; ++k)
    for (int j = 0; j <= k; ++j) out.m[k][j] = static_cast<T>(pascal[k][j] / pascal[6][j]);
  return out;
}
template <typename T>
inline constexpr BernsteinMatrix<T> kToBernstein = MakeBernsteinMatrix<T>();
}  // namespace detail

template <typename T>
inline void MonomialToBernstein(const T* c, T* b) {
  for (int k = 0; k <= kRayDegree; ++k) {
    T acc = 0;
    for (int j = 0; j <= k; ++j) acc += detail::kToBernstein<T>.m[k][j] * c[j];
    b[k] = acc;
  }
}

namespace detail {

template <typename T>
inline T Horner(const T* c, T t) {
  T h = c[kRayDegree];
  for (int n = kRayDegree - 1; n >= 0; --n) h = h * t + c[n];
  return h;
}
template <typename T>
inline T HornerDerivative(const T* c, T t) {
  T d = static_cast<T>(kRayDegree) * c[kRayDegree];
  for (int n = kRayDegree - 1; n >= 1; --n) d = d * t + static_cast<T>(n) * c[n];
  return d;
}

// Safeguarded Newton on h in [lo, hi] with h(lo) < 0 ≤ h(hi) and exactly one crossing there:
// every iterate narrows the bracket by its sign; a step that leaves the bracket bisects. Stops
// when the bracket or the step is below tol; returns a point within tol of the crossing where
// h ≥ 0 if one was evaluated, else the upper end of the bracket.
// h_lo < 0 ≤ h_hi are h at the bracket's ends (the first and last Bernstein coefficients of the
// interval, known for free): the secant through them starts Newton close to the root, which
// saves about half the iterations of starting at the midpoint.
// `evaluations`, when given, counts the iterations (for the test that Newton converges fast).
template <typename T>
inline T NewtonInBracket(const T* c, T lo, T hi, T tol, T h_lo, T h_hi, int* evaluations = nullptr) {
  T t = h_hi > h_lo ? lo + (hi - lo) * (-h_lo / (h_hi - h_lo)) : T(0.5) * (lo + hi);
  if (!(t > lo && t < hi)) t = T(0.5) * (lo + hi);
  for (int it = 0; it < 200; ++it) {
    if (evaluations) ++*evaluations;
    const T h = Horner(c, t);
    if (h >= 0) {
      hi = t;
    } else {
      lo = t;
    }
    if (hi - lo <= tol) break;
    const T d = HornerDerivative(c, t);
    T next = d != 0 ? t - h / d : T(0.5) * (lo + hi);
    // Converged: the step is below tol/2 and stays in the closed bracket; the crossing is within
    // tol of t, so report the side at or above iso. This test comes before the bracket test:
    // near the root the step often rounds to t itself, which is the bracket's end just moved
    // there, and treating that as a step out of the bracket would bisect away from the root
    // (which once made float Newton take 16–25 steps instead of 3–5).
    if (std::fabs(next - t) <= T(0.5) * tol && next >= lo && next <= hi) {
      const T up = std::fmin(hi, t + tol);
      return Horner(c, next) >= 0 ? std::fmin(next, hi) : up;
    }
    if (!(next > lo && next < hi)) next = T(0.5) * (lo + hi);  // step left the bracket: bisect
    t = next;
  }
  return hi;
}

// Leftmost crossing in [t0, t0 + w] with Bernstein coefficients b; returns -1 when none.
template <typename T>
inline T FirstCrossingBernstein(const T* c, const T* b, T t0, T w, T tol, T band, int depth) {
  T hi = b[0];
  int changes = 0;
  for (int k = 1; k <= kRayDegree; ++k) {  // a plain comparison: b holds no NaN, and std::fmax is a call
    hi = b[k] > hi ? b[k] : hi;
    changes += (b[k] >= 0) != (b[k - 1] >= 0);
  }
  if (hi < -band) return T(-1);           // hull below iso (beyond rounding): no crossing here
  if (b[0] >= 0) return t0;               // starts at or above iso
  if (w <= tol || depth > 60) return t0;  // hull reaches iso on a tiny interval: a touch
  if (changes == 1 && b[kRayDegree] >= 0) return NewtonInBracket(c, t0, t0 + w, tol, b[0], b[kRayDegree]);
  // de Casteljau at the midpoint: left coefficients l, right coefficients r.
  T l[kRayCoefficients], r[kRayCoefficients], tmp[kRayCoefficients];
  for (int k = 0; k <= kRayDegree; ++k) tmp[k] = b[k];
  for (int level = 0; level <= kRayDegree; ++level) {
    l[level] = tmp[0];
    r[kRayDegree - level] = tmp[kRayDegree - level];
    for (int k = 0; k < kRayDegree - level; ++k) tmp[k] = T(0.5) * (tmp[k] + tmp[k + 1]);
  }
  const T half = T(0.5) * w;
  const T left = FirstCrossingBernstein(c, l, t0, half, tol, band, depth + 1);
  if (left >= 0) return left;
  return FirstCrossingBernstein(c, r, t0 + half, half, tol, band, depth + 1);
}

}  // namespace detail

// The first t ∈ [0,1] with h(t) - iso ≥ 0 for c = C_0..C_6 of h - iso, or kNoCrossing.
template <typename T>
inline T ExactFirstCrossingRef(const T* c) {
  if (c[0] >= 0) return 0;
  T b[kRayCoefficients];
  MonomialToBernstein(c, b);
  const T t = detail::FirstCrossingBernstein(c, b, T(0), T(1), ExactRootTolerance<T>::kT, HullBand(c), 0);
  return t >= 0 ? t : static_cast<T>(-1.0);
}

// The same, compiled once in core for the baseline ISA and never inlined (core/src/exact_roots.cc):
// the scalar kernel calls it for every pair and the Highway kernels for the pairs they subdivide
// one at a time, so that those pairs' τ are the same bits in every kernel. Inlined into a
// target's code, the Bernstein conversion and the band are compiled with that target's FMA, and
// the release preset's link-time optimization contracts them (the ISO mode's -ffp-contract=off
// holds per compile, not at the link): their bits then depend on the target and on the code
// around the call.
template <typename T>
T ExactFirstCrossingOutOfLine(const T* c);
extern template float ExactFirstCrossingOutOfLine<float>(const float*);
extern template double ExactFirstCrossingOutOfLine<double>(const double*);

}  // namespace pcube
