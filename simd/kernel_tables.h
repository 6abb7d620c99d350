// Constant tables of the Highway kernels, shared by all targets (constant-initialized: no
// dynamic initializers in per-target code).
#pragma once

#include "pcube/filter.h"

namespace pcube::simd {

// The filters' 1D monomial matrices M[coefficient][sample] in cube-centred coordinates (the
// reference's, core/src/kernel_scalar.cc): eq. (1b) is S = (M⊗M⊗M)·P.
inline constexpr double kQuadraticM[3][3] = {{0.125, 0.75, 0.125}, {-0.5, 0.0, 0.5}, {0.5, -1.0, 0.5}};
inline constexpr double kTrilinearM[3][3] = {{0.5, 0.5, 0.0}, {-1.0, 1.0, 0.0}, {0.0, 0.0, 0.0}};

// The symmetries the kernels' per-axis transform (AxisTransform) is written for.
static_assert(kQuadraticM[0][0] == kQuadraticM[0][2] && kQuadraticM[1][0] == -kQuadraticM[1][2] && kQuadraticM[1][1] == 0 &&
                  kQuadraticM[2][0] == kQuadraticM[2][2] && kQuadraticM[2][1] == -1 && kQuadraticM[1][2] == kQuadraticM[2][0],
              "quadratic M: q0 = m00 (p0 + p2) + m01 p1, q1 = m12 (p2 - p0), q2 = m20 (p0 + p2) - p1");
static_assert(kTrilinearM[0][0] == kTrilinearM[0][1] && kTrilinearM[1][0] == -1 && kTrilinearM[1][1] == 1 && kTrilinearM[0][2] == 0 &&
                  kTrilinearM[1][2] == 0 && kTrilinearM[2][0] == 0 && kTrilinearM[2][1] == 0 && kTrilinearM[2][2] == 0,
              "trilinear M: q0 = m00 (p0 + p1), q1 = p1 - p0, q2 = 0");

}  // namespace pcube::simd
