// The kernels' ShadePixels (core/include/pcube/kernel.h): an orthographic frame's Blinn–Phong
// shading (FrameShader, shading.h), vectors over a row's pixels in double, compiled once per
// target through foreach_target.h. The scalar reference is ShadePixelRef: the same
// operations in the same order, with its NaN-safe clamps as compares and selects, so the same
// bits. This file is compiled without contraction (simd/CMakeLists.txt): a multiply and an add
// fused into one rounding, where the reference rounds twice, would give the reference's colours
// only almost always.
#ifndef HWY_DISABLED_TARGETS
#define HWY_DISABLED_TARGETS (HWY_SVE | HWY_SVE2 | HWY_SVE_256 | HWY_SVE2_128 | HWY_RVV)
#endif

#include <cstddef>
#include <cstdint>
#include <limits>

#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "pixel_shading.cc"
#include "hwy/foreach_target.h"  // IWYU pragma: keep
#include "hwy/highway.h"
#include "pcube/internal/kernel_reference.h"

HWY_BEFORE_NAMESPACE();
namespace pcube::simd {
namespace HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

using D = hn::ScalableTag<double>;
using V = hn::Vec<D>;

// x > 0 ? (x < 1 ? x : 1) : 0, so NaN → 0 (kernel_reference.h's UnitClamped).
HWY_INLINE V Unit(D d, V x) {
  const V one = hn::Set(d, 1.0);
  return hn::IfThenElseZero(hn::Gt(x, hn::Zero(d)), hn::IfThenElse(hn::Lt(x, one), x, one));
}

// (x·v0 + y·v1) + z·v2, as the scalar code's left-to-right sum.
HWY_INLINE V Dot(D d, V x, V y, V z, const double* v) {
  return hn::Add(hn::Add(hn::Mul(x, hn::Set(d, v[0])), hn::Mul(y, hn::Set(d, v[1]))), hn::Mul(z, hn::Set(d, v[2])));
}

// One vector of pixels. Its pixels without a hit of flag 1 are the background; so is a vector
// with none.
HWY_INLINE void ShadeVector(const PixelShading& k, const std::uint8_t* HWY_RESTRICT hit, const float* HWY_RESTRICT normal,
                            const float* HWY_RESTRICT t, std::uint32_t* HWY_RESTRICT rgb) {
  const D d;
  const hn::Rebind<float, D> df;
  const hn::Rebind<std::int32_t, D> di;
  const hn::Rebind<std::uint32_t, D> du;
  const hn::Rebind<std::uint8_t, D> d8;
  const auto is_hit = hn::Eq(hn::PromoteTo(du, hn::LoadU(d8, hit)), hn::Set(du, 1u));
  if (hn::AllFalse(du, is_hit)) {
    hn::StoreU(hn::Set(du, k.background), du, rgb);
    return;
  }
  const V zero = hn::Zero(d), one = hn::Set(d, 1.0);
  // StoredWorldNormal: negated, divided by the spacing, normalized where it has a finite length.
  hn::Vec<decltype(df)> fx, fy, fz;
  hn::LoadInterleaved3(df, normal, fx, fy, fz);
  V nx = hn::Neg(hn::PromoteTo(d, fx)), ny = hn::Neg(hn::PromoteTo(d, fy)), nz = hn::Neg(hn::PromoteTo(d, fz));
  if (!k.unit_spacing) {
    nx = hn::Div(nx, hn::Set(d, k.spacing[0]));
    ny = hn::Div(ny, hn::Set(d, k.spacing[1]));
    nz = hn::Div(nz, hn::Set(d, k.spacing[2]));
  }
  V len = hn::Sqrt(hn::Add(hn::Add(hn::Mul(nx, nx), hn::Mul(ny, ny)), hn::Mul(nz, nz)));
  len = hn::IfThenElse(hn::And(hn::Gt(len, zero), hn::Lt(len, hn::Set(d, std::numeric_limits<double>::infinity()))), len, one);
  nx = hn::Div(nx, len), ny = hn::Div(ny, len), nz = hn::Div(nz, len);
  // ShadeNormalRef: turned to the viewer, diffuse and the tabulated specular power, depth cue.
  const auto away = hn::Lt(Dot(d, nx, ny, nz, k.viewer), zero);
  nx = hn::IfThenElse(away, hn::Neg(nx), nx), ny = hn::IfThenElse(away, hn::Neg(ny), ny), nz = hn::IfThenElse(away, hn::Neg(nz), nz);
  const V lit = Dot(d, nx, ny, nz, k.light);
  const V diff = hn::IfThenElseZero(hn::Lt(zero, lit), lit);  // std::max(0.0, lit)
  const V x = hn::Mul(Unit(d, Dot(d, nx, ny, nz, k.half)), hn::Set(d, double(PixelShading::kPow)));
  const auto i = hn::DemoteTo(di, x);  // truncation, as static_cast<int>
  const auto p0 = hn::GatherIndex(df, k.pow, i), p1 = hn::GatherIndex(df, k.pow + 1, i);
  const V power = hn::Add(hn::PromoteTo(d, p0), hn::Mul(hn::Sub(x, hn::PromoteTo(d, i)), hn::PromoteTo(d, hn::Sub(p1, p0))));
  const V spec = hn::IfThenElseZero(hn::Gt(diff, zero), hn::Mul(hn::Set(d, k.specular), power));
  const V depth = Unit(d, hn::Mul(hn::Sub(hn::PromoteTo(d, hn::LoadU(df, t)), hn::Set(d, k.t_near)), hn::Set(d, k.inv_depth)));
  const V cue = hn::Sub(one, hn::Mul(hn::Set(d, k.depth_cue), depth));
  const V lighting = hn::Add(hn::Set(d, k.ambient), hn::Mul(hn::Set(d, k.diffuse), diff));
  auto packed = hn::Zero(du);
  for (int c = 0; c < 3; ++c) {
    const V linear = hn::Mul(cue, hn::Add(hn::Mul(hn::Set(d, k.material[c]), lighting), spec));
    const auto index = hn::DemoteTo(di, hn::Mul(Unit(d, linear), hn::Set(d, double(PixelShading::kSrgb))));
    packed = hn::Or(packed, hn::ShiftLeftSame(hn::GatherIndex(du, k.srgb, index), 8 * c));
  }
  hn::StoreU(hn::IfThenElse(is_hit, packed, hn::Set(du, k.background)), du, rgb);
}

void ShadePixelsImpl(const PixelShading& k, const std::uint8_t* HWY_RESTRICT hit, const float* HWY_RESTRICT normal,
                     const float* HWY_RESTRICT t, std::size_t count, std::uint32_t* HWY_RESTRICT rgb) {
  const std::size_t n = hn::Lanes(D());
  std::size_t x = 0;
  for (; x + n <= count; x += n) ShadeVector(k, hit + x, normal + 3 * x, t + x, rgb + x);
  for (; x < count; ++x) rgb[x] = hit[x] == 1 ? ShadePixelRef(k, normal + 3 * x, t[x]) : k.background;  // the reference's bits
}

}  // namespace HWY_NAMESPACE
}  // namespace pcube::simd
HWY_AFTER_NAMESPACE();
