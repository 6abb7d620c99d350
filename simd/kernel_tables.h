// Constant tables of the Highway kernels, shared by all targets (constant-initialized: no
// dynamic initializers in per-target code).
#pragma once

#include <array>

#include "pcube/filter.h"

namespace pcube::simd {

// Eq. (1b) as one matrix: S = W·P with W = M⊗M⊗M, M the filter's 1D monomial matrix in
// cube-centred coordinates (core/src/kernel_scalar.cc). Stored by column: W[a·32 + o] is the
// weight of support sample a in output o; rows 27..31 are zero so that a column is whole
// vectors of up to 16 floats. 64-byte aligned.
inline constexpr int kWRows = 32;

template <typename T>
struct alignas(64) WeightMatrix {
  T w[kSupport * kWRows];
};

template <typename T>
constexpr WeightMatrix<T> MakeWeights(const double (&m)[3][3]) {
  WeightMatrix<T> out{};
  for (int a = 0; a < kSupport; ++a) {
    const int p = a % 3, q = (a / 3) % 3, r = a / 9;
    for (int o = 0; o < kSupport; ++o) {
      const int i = o % 3, j = (o / 3) % 3, k = o / 9;
      out.w[a * kWRows + o] = static_cast<T>(m[i][p] * m[j][q] * m[k][r]);
    }
  }
  return out;
}

inline constexpr double kQuadraticM[3][3] = {{0.125, 0.75, 0.125}, {-0.5, 0.0, 0.5}, {0.5, -1.0, 0.5}};
inline constexpr double kTrilinearM[3][3] = {{0.5, 0.5, 0.0}, {-1.0, 1.0, 0.0}, {0.0, 0.0, 0.0}};

template <typename T>
inline constexpr WeightMatrix<T> kQuadraticW = MakeWeights<T>(kQuadraticM);
template <typename T>
inline constexpr WeightMatrix<T> kTrilinearW = MakeWeights<T>(kTrilinearM);

}  // namespace pcube::simd
