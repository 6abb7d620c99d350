#include "test_util.h"

#include <cstring>

#include <png.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

namespace pcube::test {

bool SameFrame(const Frame& a, const Frame& b) {
  if (a.hit != b.hit || a.rgb != b.rgb) return false;
  for (std::size_t p = 0; p < a.hit.size(); ++p) {
    if (!a.hit[p]) continue;
    if (std::memcmp(&a.t[p], &b.t[p], sizeof(float)) != 0 ||
        std::memcmp(&a.position[3 * p], &b.position[3 * p], 3 * sizeof(float)) != 0 ||
        std::memcmp(&a.normal[3 * p], &b.normal[3 * p], 3 * sizeof(float)) != 0) {
      return false;
    }
  }
  return true;
}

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

std::vector<std::uint8_t> DecodePng(const std::string& bytes, int* width, int* height) {
  png_image image{};
  image.version = PNG_IMAGE_VERSION;
  *width = *height = 0;
  if (!png_image_begin_read_from_memory(&image, bytes.data(), bytes.size())) return {};
  image.format = PNG_FORMAT_RGB;
  std::vector<std::uint8_t> rgb(PNG_IMAGE_SIZE(image));
  if (!png_image_finish_read(&image, nullptr, rgb.data(), 0, nullptr)) return {};
  *width = static_cast<int>(image.width), *height = static_cast<int>(image.height);
  return rgb;
}

std::string TempDir(const std::string& name) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("pcube-test-" + std::to_string(::getpid()) + "-" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir.string();
}

}  // namespace pcube::test
