// Measurement helpers of the SIMD layer for pcube_bench (not part of the rendering API):
// an FMA-only loop that measures this core's peak, and the kernel-layout variants that lost
// (kept so that simd/README.md's numbers can be reproduced).
#pragma once

#include <cstddef>
#include <cstdint>

namespace pcube::simd {

// Runs `iterations` rounds of 8 independent vector FMA chains on `target`; returns the number
// of floating-point operations done (2 per lane per FMA), for FLOP/s = result / seconds.
double FmaLoop(std::int64_t target, std::int64_t iterations, float* sink);

// Variant "rows": C_n as 7 dot products of length 27 (padded to 32) with a horizontal sum each,
// K stored as 7 rows of 32 (k_rows[r] → 224 floats). Same result as RayPolynomialsFromK.
void RayPolynomialsFromKRows(std::int64_t target, const float* s, const float* const* k_rows, std::size_t count, float* c);

}  // namespace pcube::simd
