// Highway code used only by pcube_bench: the FMA peak loop and the losing "rows" layout of
// eq. (6). See simd_bench.h and simd/README.md.
#ifndef HWY_DISABLED_TARGETS
#define HWY_DISABLED_TARGETS (HWY_SVE | HWY_SVE2 | HWY_SVE_256 | HWY_SVE2_128 | HWY_RVV)
#endif

#include <cstring>

#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "simd_bench.cc"
#include "hwy/foreach_target.h"  // IWYU pragma: keep
#include "hwy/highway.h"
#include "pcube/kernel.h"
#include "simd_bench.h"

HWY_BEFORE_NAMESPACE();
namespace pcube::simd {
namespace HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

// 8 chains: enough to cover 2 FMA ports × 4 cycles of latency on current x86 cores.
double FmaLoopImpl(std::int64_t iterations, float* sink) {
  const hn::ScalableTag<float> d;
  auto a0 = hn::Set(d, 1.0f), a1 = hn::Set(d, 1.1f), a2 = hn::Set(d, 1.2f), a3 = hn::Set(d, 1.3f);
  auto a4 = hn::Set(d, 1.4f), a5 = hn::Set(d, 1.5f), a6 = hn::Set(d, 1.6f), a7 = hn::Set(d, 1.7f);
  const auto m = hn::Set(d, 0.999999f), c = hn::Set(d, 1e-7f);
  for (std::int64_t i = 0; i < iterations; ++i) {
    a0 = hn::MulAdd(a0, m, c), a1 = hn::MulAdd(a1, m, c), a2 = hn::MulAdd(a2, m, c), a3 = hn::MulAdd(a3, m, c);
    a4 = hn::MulAdd(a4, m, c), a5 = hn::MulAdd(a5, m, c), a6 = hn::MulAdd(a6, m, c), a7 = hn::MulAdd(a7, m, c);
  }
  const auto sum = hn::Add(hn::Add(hn::Add(a0, a1), hn::Add(a2, a3)), hn::Add(hn::Add(a4, a5), hn::Add(a6, a7)));
  *sink = hn::GetLane(hn::SumOfLanes(d, sum));
  return 2.0 * 8.0 * static_cast<double>(hn::Lanes(d)) * static_cast<double>(iterations);
}

void KRowsImpl(const float* s, const float* const* k_rows, std::size_t count, float* c) {
  const hn::ScalableTag<float> d;
  const std::size_t n = hn::Lanes(d);
  HWY_ALIGN float s32[32] = {};
  std::memcpy(s32, s, kSupport * sizeof(float));
  for (std::size_t r = 0; r < count; ++r) {
    for (int m = 0; m < kRayCoefficients; ++m) {
      const float* row = k_rows[r] + m * 32;
      auto acc = hn::Zero(d);
      for (std::size_t i = 0; i < 32; i += n) acc = hn::MulAdd(hn::Load(d, s32 + i), hn::LoadU(d, row + i), acc);
      c[r * kRayCoefficients + m] = hn::GetLane(hn::SumOfLanes(d, acc));
    }
  }
}

}  // namespace HWY_NAMESPACE
}  // namespace pcube::simd
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace pcube::simd {
HWY_EXPORT(FmaLoopImpl);
HWY_EXPORT(KRowsImpl);

// Runs one target's code by mocking the supported set around a dynamic dispatch (the libjxl
// benchmark pattern); benchmarks call this outside their timed loops or accept its cost.
double FmaLoop(std::int64_t target, std::int64_t iterations, float* sink) {
  hwy::SetSupportedTargetsForTest(target);
  const double flops = HWY_DYNAMIC_DISPATCH(FmaLoopImpl)(iterations, sink);
  hwy::SetSupportedTargetsForTest(0);
  return flops;
}

void RayPolynomialsFromKRows(std::int64_t target, const float* s, const float* const* k_rows, std::size_t count, float* c) {
  hwy::SetSupportedTargetsForTest(target);
  HWY_DYNAMIC_DISPATCH(KRowsImpl)(s, k_rows, count, c);
  hwy::SetSupportedTargetsForTest(0);
}

}  // namespace pcube::simd
#endif
