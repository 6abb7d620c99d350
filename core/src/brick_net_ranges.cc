// The scalar reference of CubeKernel::BrickNetRanges (kernel.h): a brick's cubes' control-net
// ranges from its samples, one axis at a time.
//
// Quadratic: the halved net of ControlNetRange (filter.h, kHalvedNet), 4 points per cube along
// each axis, combined x, then y, then z. Every output is a sum of two products in the same order
// as ControlNetRange's sum of three (whose third, zero-weighted product changes no value, only,
// at most, a zero's sign), so the two give the same bounds and a bricked leaf culls exactly the
// cubes a one-cube leaf would. Trilinear: the range of each cell's 8 corners, sliding minima and
// maxima of width 2. The innermost loops run over the cubes along x (and, for y and z, their x
// points too), compile-time counts the compiler vectorizes; simd/ does the same with Highway.
#include <algorithm>
#include <limits>

#include "pcube/kernel.h"
#include "pcube/internal/kernel_reference.h"
#include "pcube/internal/debug_check.h"

namespace pcube {
namespace {

constexpr int kQ = kHalvedNetPoints;

// The halved net's four points along one axis from the samples a, b, c (kHalvedNet).
template <typename T>
struct NetPoints {
  static constexpr T kHalf = T(0.5), kQuarter = T(0.25), kThreeQuarters = T(0.75);
  static T P0(T a, T b) { return kHalf * a + kHalf * b; }
  static T P1(T a, T b) { return kQuarter * a + kThreeQuarters * b; }
  static T P2(T b, T c) { return kThreeQuarters * b + kQuarter * c; }
  static T P3(T b, T c) { return kHalf * b + kHalf * c; }
};

// The quadratic net ranges of an E³ brick from its (E + 2)³ samples.
template <typename T, int E>
void QuadraticRanges(const T* s, const std::uint8_t* rows, T* xp, T* yp, T* lo, T* hi) {
  static_assert(kHalvedNetPoints == 4, "NetPoints names the four points");
  using N = NetPoints<T>;
  constexpr int w = E + 2;
  // x: X[z][y][q][i] over every sample row.
  for (int zy = 0; zy < w * w; ++zy) {
    if (!BrickSampleRowWanted(BrickSliceRows(rows, E, 3, zy / w), 3, zy % w)) continue;
    const T* r = s + zy * w;
    T* out = xp + zy * kQ * E;
    for (int i = 0; i < E; ++i) {
      out[i] = N::P0(r[i], r[i + 1]);
      out[E + i] = N::P1(r[i], r[i + 1]);
      out[2 * E + i] = N::P2(r[i + 1], r[i + 2]);
      out[3 * E + i] = N::P3(r[i + 1], r[i + 2]);
    }
  }
  // y: Y[z][j][qy][qx·E + i] from the x points of rows j, j + 1, j + 2.
  constexpr int row = kQ * E;  // one sample row's x points
  for (int z = 0; z < w; ++z)
    for (int j = 0; j < E; ++j) {
      if (((BrickSliceRows(rows, E, 3, z) >> j) & 1) == 0) continue;
      const T* r0 = xp + (z * w + j) * row;
      const T* r1 = r0 + row;
      const T* r2 = r1 + row;
      T* out = yp + (z * E + j) * kQ * row;
      for (int m = 0; m < row; ++m) {
        out[m] = N::P0(r0[m], r1[m]);
        out[row + m] = N::P1(r0[m], r1[m]);
        out[2 * row + m] = N::P2(r1[m], r2[m]);
        out[3 * row + m] = N::P3(r1[m], r2[m]);
      }
    }
  // z, and the range of each cube's 64 points: lanes m = qx·E + i, reduced over qx at the end.
  constexpr int plane = E * kQ * row;  // one z of Y
  constexpr int line = kQ * row;       // one (z, j) of Y: the points (qy, qx, i)
  for (int k = 0; k < E; ++k)
    for (int j = 0; j < E; ++j) {
      if (rows != nullptr && ((rows[k] >> j) & 1) == 0) continue;
      const T* r0 = yp + k * plane + j * line;
      const T* r1 = r0 + plane;
      const T* r2 = r1 + plane;
      T mn[row], mx[row];
      for (int m = 0; m < row; ++m) mn[m] = std::numeric_limits<T>::infinity(), mx[m] = -std::numeric_limits<T>::infinity();
      for (int qy = 0; qy < kQ; ++qy)
        for (int m = 0; m < row; ++m) {
          const int at = qy * row + m;
          const T v0 = N::P0(r0[at], r1[at]), v1 = N::P1(r0[at], r1[at]);
          const T v2 = N::P2(r1[at], r2[at]), v3 = N::P3(r1[at], r2[at]);
          mn[m] = std::min(mn[m], std::min(std::min(v0, v1), std::min(v2, v3)));
          mx[m] = std::max(mx[m], std::max(std::max(v0, v1), std::max(v2, v3)));
        }
      T* l = lo + (k * E + j) * E;
      T* h = hi + (k * E + j) * E;
      for (int i = 0; i < E; ++i) {
        l[i] = std::min(std::min(mn[i], mn[E + i]), std::min(mn[2 * E + i], mn[3 * E + i]));
        h[i] = std::max(std::max(mx[i], mx[E + i]), std::max(mx[2 * E + i], mx[3 * E + i]));
      }
    }
}

// Trilinear: the range of each cell's 8 corners, as sliding minima and maxima of width 2.
template <typename T, int E>
void TrilinearRanges(const T* s, const std::uint8_t* rows, T* xp, T* yp, T* lo, T* hi) {
  constexpr int w = E + 1;
  // x: per sample row, [zy][0 = min, 1 = max][i].
  for (int zy = 0; zy < w * w; ++zy) {
    const T* row = s + zy * w;
    T* out = xp + zy * 2 * E;
    for (int i = 0; i < E; ++i) out[i] = std::min(row[i], row[i + 1]), out[E + i] = std::max(row[i], row[i + 1]);
  }
  // y: [z][j][min/max][i].
  for (int z = 0; z < w; ++z)
    for (int j = 0; j < E; ++j) {
      const T* r0 = xp + (z * w + j) * 2 * E;
      const T* r1 = r0 + 2 * E;
      T* out = yp + (z * E + j) * 2 * E;
      for (int i = 0; i < E; ++i) out[i] = std::min(r0[i], r1[i]), out[E + i] = std::max(r0[E + i], r1[E + i]);
    }
  for (int k = 0; k < E; ++k)
    for (int j = 0; j < E; ++j) {
      if (rows != nullptr && ((rows[k] >> j) & 1) == 0) continue;
      const T* r0 = yp + (k * E + j) * 2 * E;
      const T* r1 = r0 + E * 2 * E;
      for (int i = 0; i < E; ++i) {
        lo[(k * E + j) * E + i] = std::min(r0[i], r1[i]);
        hi[(k * E + j) * E + i] = std::max(r0[E + i], r1[E + i]);
      }
    }
}

template <typename T, int E>
void Ranges(Filter filter, const T* s, const std::uint8_t* rows, T* xp, T* yp, T* lo, T* hi) {
  if (filter == Filter::kQuadratic) {
    QuadraticRanges<T, E>(s, rows, xp, yp, lo, hi);
  } else {
    TrilinearRanges<T, E>(s, rows, xp, yp, lo, hi);
  }
}

}  // namespace

template <typename T>
void BrickNetRangesRef(Filter f, int edge, const T* samples, const std::uint8_t* rows, T* scratch, T* lo, T* hi) {
  PCUBE_DCHECK(edge == 2 || edge == 4 || edge == 8);
  T* xp = scratch;
  T* yp = scratch + BrickXPointCount(edge);
  switch (edge) {
    case 2: Ranges<T, 2>(f, samples, rows, xp, yp, lo, hi); break;
    case 4: Ranges<T, 4>(f, samples, rows, xp, yp, lo, hi); break;
    default: Ranges<T, 8>(f, samples, rows, xp, yp, lo, hi); break;
  }
}

template void BrickNetRangesRef<float>(Filter, int, const float*, const std::uint8_t*, float*, float*, float*);
template void BrickNetRangesRef<double>(Filter, int, const double*, const std::uint8_t*, double*, double*, double*);

}  // namespace pcube
