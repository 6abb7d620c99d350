// A brick's sample box and its checks (brick.h).
#include "pcube/brick.h"

#include <algorithm>
#include <cmath>
#include <string>

namespace pcube {

IndexBox BrickSamples(const GridBrick& b) {
  const bool quadratic = b.filter == Filter::kQuadratic;
  IndexBox s;
  for (int a = 0; a < 3; ++a) {
    s.lo[a] = std::max<std::int64_t>(b.cubes.lo[a] - 1, 0);
    s.hi[a] = std::min<std::int64_t>(b.cubes.hi[a] + (quadratic ? 1 : 2), b.grid[a]);
  }
  return s;
}

Status CheckBrick(const GridBrick& b, const Volume* samples) {
  const char* axes = "xyz";
  for (int a = 0; a < 3; ++a) {
    const std::int64_t n = CubeCount(b.filter, b.grid[a]);
    if (b.cubes.lo[a] < 0 || b.cubes.hi[a] > n || b.cubes.lo[a] >= b.cubes.hi[a]) {
      return Status::Error(std::string("brick: cubes ") + std::to_string(b.cubes.lo[a]) + ".." + std::to_string(b.cubes.hi[a]) +
                           " along " + axes[a] + " are not a non-empty range of the grid's " + std::to_string(n) + " cubes");
    }
  }
  if (!(std::isfinite(b.value_min) && std::isfinite(b.value_max) && b.value_min <= b.value_max)) {
    return Status::Error("brick: the grid's value range must be finite, min ≤ max");
  }
  if (samples != nullptr && samples->dims() != BrickSamples(b).size()) {
    const auto want = BrickSamples(b).size();
    return Status::Error("brick: " + samples->name() + " holds " + std::to_string(samples->dims()[0]) + "x" +
                         std::to_string(samples->dims()[1]) + "x" + std::to_string(samples->dims()[2]) + " samples, its cubes need " +
                         std::to_string(want[0]) + "x" + std::to_string(want[1]) + "x" + std::to_string(want[2]) + " (BrickSamples)");
  }
  return Status();
}

}  // namespace pcube
