// Separable exact quadratic B-spline prefilter (see pcube/prefilter.h).
#include "pcube/prefilter.h"

#include <vector>

namespace pcube {
namespace {

// Solves the line in place: rows (1, 6, 1)/8 with the clamped first and last rows (7, 1)/8 and
// (1, 7)/8. Forward elimination (causal) then back substitution (anti-causal).
void SolveLine(double* p, std::int64_t n, std::vector<double>& upper) {
  if (n == 1) return;  // c = P: a single sample's spline is constant
  upper.resize(static_cast<std::size_t>(n));
  // Row i: a c[i-1] + b c[i] + a c[i+1] = 8 P[i] with a = 1, b = 6 (7 on the end rows).
  double b0 = 7.0;
  upper[0] = 1.0 / b0;
  p[0] = 8.0 * p[0] / b0;
  for (std::int64_t i = 1; i < n; ++i) {
    const double b = (i == n - 1) ? 7.0 : 6.0;
    const double denom = b - upper[static_cast<std::size_t>(i - 1)];
    upper[static_cast<std::size_t>(i)] = 1.0 / denom;
    p[i] = (8.0 * p[i] - p[i - 1]) / denom;
  }
  for (std::int64_t i = n - 2; i >= 0; --i) p[i] -= upper[static_cast<std::size_t>(i)] * p[i + 1];
}

}  // namespace

Volume PrefilterQuadratic(const Volume& samples) {
  const auto& d = samples.dims();
  const VoxelIndex count = samples.voxel_count();
  std::vector<double> c(static_cast<std::size_t>(count));
  samples.Visit([&](const auto* p) {
    for (VoxelIndex i = 0; i < count; ++i) c[static_cast<std::size_t>(i)] = static_cast<double>(p[i]);
  });
  std::vector<double> line, upper;
  const std::int64_t stride[3] = {1, d[0], d[0] * d[1]};
  for (int axis = 0; axis < 3; ++axis) {
    const std::int64_t n = d[axis];
    line.resize(static_cast<std::size_t>(n));
    const int a1 = (axis + 1) % 3, a2 = (axis + 2) % 3;
    for (std::int64_t v = 0; v < d[a2]; ++v)
      for (std::int64_t u = 0; u < d[a1]; ++u) {
        const std::int64_t base = u * stride[a1] + v * stride[a2];
        for (std::int64_t i = 0; i < n; ++i) line[static_cast<std::size_t>(i)] = c[static_cast<std::size_t>(base + i * stride[axis])];
        SolveLine(line.data(), n, upper);
        for (std::int64_t i = 0; i < n; ++i) c[static_cast<std::size_t>(base + i * stride[axis])] = line[static_cast<std::size_t>(i)];
      }
  }
  Volume out(d, SampleType::kFloat32, samples.spacing());
  auto* f = reinterpret_cast<float*>(out.bytes());
  for (VoxelIndex i = 0; i < count; ++i) f[i] = static_cast<float>(c[static_cast<std::size_t>(i)]);
  out.set_name(samples.name() + " (prefiltered)");
  return out;
}

}  // namespace pcube
