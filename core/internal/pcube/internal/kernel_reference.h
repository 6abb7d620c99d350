// The scalar reference kernel's free functions, one item at a time, and helpers the kernels
// share (core, simd and the tests; not installed). Naming rule: the reference of the kernel
// method CubeKernel::M for one cube, ray or brick is MRef in the singular (CubeCoefficientsRef,
// RayPolynomialFromKRef, FirstCrossingRef, ExactFirstCrossingRef in exact_roots.h, GradientRef,
// EvaluateRef, BrickNetRangesRef, ShadePixelRef); helpers that are no kernel method keep plain
// names.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "pcube/kernel.h"
#include "pcube/shading.h"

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

// The shading's reference (FrameShader, shading.h), inline so that the scalar kernel's loop over
// a row's pixels keeps it in one piece. x clamped to [0, 1], NaN → 0: std::clamp passes NaN
// through, and a NaN cast to an index is undefined (it crashed on a NaN normal).
inline double UnitClamped(double x) { return x > 0 ? (x < 1 ? x : 1.0) : 0.0; }
// Blinn–Phong of a world-space unit normal n at ray parameter t, turned to `viewer`, packed as
// PixelShading::background. Every kernel's ShadePixels does these operations in this order.
inline std::uint32_t ShadeNormalRef(const PixelShading& k, Vec3 n, double t, const Vec3& viewer) {
  if (n[0] * viewer[0] + n[1] * viewer[1] + n[2] * viewer[2] < 0) n = {-n[0], -n[1], -n[2]};
  const double diff = std::max(0.0, n[0] * k.light[0] + n[1] * k.light[1] + n[2] * k.light[2]);
  const double nh = UnitClamped(n[0] * k.half[0] + n[1] * k.half[1] + n[2] * k.half[2]);  // indexes pow
  double spec = 0;
  if (diff > 0) {
    const double x = nh * PixelShading::kPow;
    const int i = static_cast<int>(x);
    spec = k.specular * (k.pow[i] + (x - i) * (k.pow[i + 1] - k.pow[i]));
  }
  const double cue = 1 - k.depth_cue * UnitClamped((t - k.t_near) * k.inv_depth);
  std::uint32_t packed = 0;
  for (int c = 0; c < 3; ++c) {
    const double linear = cue * (k.material[c] * (k.ambient + k.diffuse * diff) + spec);
    packed |= k.srgb[static_cast<int>(UnitClamped(linear) * PixelShading::kSrgb)] << (8 * c);
  }
  return packed;
}
// A pixel's packed colour (PixelShading::background's layout, r | g << 8 | b << 16) into its
// three bytes.
inline void UnpackRgb(std::uint32_t packed, unsigned char* rgb) {
  for (int c = 0; c < 3; ++c) rgb[c] = static_cast<unsigned char>(packed >> (8 * c));
}
// A hit's world-space outward unit normal from the one a frame stores (its normal AOV, the
// gradient's direction): negated, divided by the spacing, normalized (left undivided where its
// length is zero or not finite).
inline Vec3 StoredWorldNormal(const PixelShading& k, const float* normal) {
  Vec3 n{};
  double len = 0;
  for (int i = 0; i < 3; ++i) {
    n[i] = -static_cast<double>(normal[i]);
    if (!k.unit_spacing) n[i] /= k.spacing[i];
    len += n[i] * n[i];
  }
  len = std::sqrt(len);
  if (!(len > 0 && std::isfinite(len))) len = 1;
  for (double& x : n) x /= len;
  return n;
}
// ShadePixels' colour of a pixel with a plain hit (flag 1) of an orthographic frame, from its
// stored normal and its ray parameter t: what FrameShader::ShadeHit writes for it.
inline std::uint32_t ShadePixelRef(const PixelShading& k, const float* normal, float t) {
  return ShadeNormalRef(k, StoredWorldNormal(k, normal), t, {k.viewer[0], k.viewer[1], k.viewer[2]});
}

}  // namespace pcube
