// Helpers shared by the tests: seeded random volumes and small utilities.
#pragma once

#include <cstdint>
#include <random>
#include <string>

#include "pcube/volume.h"

namespace pcube::test {

// Volume of the given type with uniform random samples in [lo, hi] (integers for integer types).
inline Volume RandomVolume(std::array<std::int64_t, 3> dims, SampleType type, double lo, double hi, std::uint32_t seed,
                           std::array<double, 3> spacing = {1, 1, 1}) {
  Volume v(dims, type, spacing);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(lo, hi);
  for (std::int64_t k = 0; k < dims[2]; ++k)
    for (std::int64_t j = 0; j < dims[1]; ++j)
      for (std::int64_t i = 0; i < dims[0]; ++i) v.Set(i, j, k, u(rng));
  return v;
}

// A fresh empty folder under the system temp directory.
std::string TempDir(const std::string& name);

}  // namespace pcube::test
