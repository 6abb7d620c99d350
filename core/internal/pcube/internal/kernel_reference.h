// The scalar reference kernel's free functions, one item at a time, and helpers the kernels
// share (core, simd and the tests; not installed). Naming rule: the reference of the kernel
// method CubeKernel::M for one cube, ray or brick is MRef in the singular (CubeCoefficientsRef,
// RayPolynomialFromKRef, FirstCrossingRef, ExactFirstCrossingRef in exact_roots.h, GradientRef,
// EvaluateRef, BrickNetRangesRef); helpers that are no kernel method keep plain names.
#pragma once

#include <algorithm>
#include <cstdint>

#include "pcube/kernel.h"

namespace pcube {

// clang-format off
template <typename T> void CubeCoefficientsRef(Filter f, const T* support, T* s);
template <typename T> void RayKTable(const Segment<T>& seg, T* k);  // kKTableSize K for one ray
template <typename T> void RayPolynomialFromKRef(const T* s, const T* k, T* c);
template <typename T> void RayPolynomialFromSegmentRef(const T* s, const Segment<T>& seg, T* c);
template <typename T> T FirstCrossingRef(const T* c, int steps, int* step = nullptr);
template <typename T> T FirstCrossingDirectRef(const T* s, const Segment<T>& seg, int steps, int* step = nullptr);
template <typename T> T EvaluateRef(const T* s, const T* local);
template <typename T> void GradientRef(const T* s, const T* local, T* grad);
template <typename T> T EvaluateRayPolynomial(const T* c, T t);
template <typename T> void BrickNetRangesRef(Filter f, int edge, const T* samples, const std::uint8_t* rows, T* scratch, T* lo, T* hi);
// clang-format on

// BrickNetRanges' row flags, for the passes along y and x: the rows j whose cubes' supports
// (`width` samples per axis from their own index) reach sample slice z, as a bit mask; and
// whether sample row (y, z) is in a flagged row's support.
inline std::uint32_t BrickSliceRows(const std::uint8_t* rows, int edge, int width, int z) {
  if (rows == nullptr) return ~std::uint32_t{0};
  std::uint32_t mask = 0;
  for (int k = std::max(0, z - width + 1); k <= std::min(edge - 1, z); ++k) mask |= rows[k];
  return mask;
}
inline bool BrickSampleRowWanted(std::uint32_t slice_rows, int width, int y) {
  const std::uint32_t upto_y = (std::uint32_t{2} << y) - 1, below = (std::uint32_t{1} << std::max(0, y - width + 1)) - 1;
  return (slice_rows & upto_y & ~below) != 0;
}

}  // namespace pcube
