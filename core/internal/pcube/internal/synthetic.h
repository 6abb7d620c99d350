// Synthetic volumes for the tests, benchmarks and the built-in scenes (io.h, MakeBuiltin);
// not installed.
#pragma once

#include <array>
#include <cstdint>

#include "pcube/volume.h"

namespace pcube {

// Seeded smooth random field (uniform noise, three 3-tap box passes per axis) spanning exactly
// [lo, hi], rounded for integer types: the stress tests' and pcube_numerics' synthetic data.
Volume MakeSmoothNoise(const std::array<std::int64_t, 3>& dims, SampleType type, double lo, double hi, std::uint32_t seed);

// Marschner–Lobb test signal at (x,y,z) in [-1,1]³ with fM = 6, α = 0.25.
double MarschnerLobb(double x, double y, double z);
Volume MakeMarschnerLobb(int n);

}  // namespace pcube
