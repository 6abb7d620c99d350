#include "test_util.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

namespace pcube::test {

FrameDiff DiffFrames(const Frame& a, const Frame& b, double tol) {
  FrameDiff d;
  for (std::size_t p = 0; p < a.hit.size(); ++p) {
    const bool ha = a.hit[p] != 0, hb = b.hit[p] != 0;
    d.hits += ha;
    if (ha != hb) {
      ++d.coverage;
      continue;
    }
    if (!ha) continue;
    double d2 = 0;
    for (int k = 0; k < 3; ++k) d2 += std::pow(double(a.position[3 * p + k]) - double(b.position[3 * p + k]), 2);
    const double dist = std::sqrt(d2);
    d.far += dist > tol;
    d.worst = std::max(d.worst, dist);
  }
  return d;
}

std::string TempDir(const std::string& name) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("pcube-test-" + std::to_string(::getpid()) + "-" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir.string();
}

}  // namespace pcube::test
