// Helpers shared by the tests: seeded random volumes and small utilities.
#pragma once

#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "pcube/render.h"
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

// How two frames differ: pixels whose hit/miss differs, and among pixels hit in both, how many
// positions lie farther apart than `tol` (index units) and the largest distance.
struct FrameDiff {
  std::int64_t hits = 0;      // hit pixels of the first frame
  std::int64_t coverage = 0;  // pixels hit in one frame only
  std::int64_t far = 0;       // common hits farther apart than tol
  double worst = 0;           // largest distance between common hits
};
FrameDiff DiffFrames(const Frame& a, const Frame& b, double tol);
// Whether two frames have the same hit flags and image, and bitwise the same t, position and
// normal on every hit pixel.
bool SameFrame(const Frame& a, const Frame& b);

// An 8-bit RGB PNG decoded by libpng (rows top first); empty with width = height = 0 when the
// bytes are not a PNG.
std::vector<std::uint8_t> DecodePng(const std::string& bytes, int* width, int* height);

// A fresh empty folder under the system temp directory.
std::string TempDir(const std::string& name);

}  // namespace pcube::test
