// Interpolating quadratic spline (beyond the paper): converts samples into quadratic B-spline
// coefficients whose spline passes through the samples, so that the paper's parametric cubes
// (the same 27-voxel filter) render the interpolating field instead of the smoothing one.
//
// Along each axis the coefficients c solve (c[i-1] + 6 c[i] + c[i+1]) / 8 = P[i], the filter's
// value at voxel centre i (§2). With the clamped field's boundary — c[-1] = c[0], c[n] = c[n-1],
// as the renderer clamps indices — the first and last rows read (7 c[0] + c[1]) / 8 = P[0] and
// (c[n-2] + 7 c[n-1]) / 8 = P[n-1]. The system is solved exactly by a causal pass (forward
// elimination; its coefficients converge to the pole z = √8 − 3 within a few samples) and an
// anti-causal pass (back substitution): the recursive prefilter, with the boundary rows exact
// rather than approximated by a truncated sum. Separable: x, then y, then z, in double, stored as
// float32 (the renderer's and the octree's input; the coefficients overshoot the data's range,
// and the octree bounds the coefficients, so culling stays exact).
#pragma once

#include "pcube/volume.h"

namespace pcube {

// The float32 coefficient volume of the same size and spacing (name gets " (prefiltered)").
Volume PrefilterQuadratic(const Volume& samples);

}  // namespace pcube
