// Built-in synthetic volumes: Marschner–Lobb, a block scene with flat plateaus and sharp edges,
// and a smooth radial field.
#include <cmath>
#include <vector>
#include <random>
#include <algorithm>
#include <cstdlib>

#include "pcube/io.h"
#include "pcube/internal/synthetic.h"

namespace pcube {
namespace {

struct Parsed {
  std::string base;
  int n = 0;
  bool ok = false;
};

Parsed ParseName(const std::string& name) {
  Parsed p;
  const std::size_t colon = name.find(':');
  p.base = name.substr(0, colon);
  if (p.base != "ml" && p.base != "blocks" && p.base != "sphere") return p;
  p.n = p.base == "ml" ? 41 : p.base == "blocks" ? 64 : 32;
  if (colon != std::string::npos) {
    const std::string digits = name.substr(colon + 1);
    char* end = nullptr;
    const long v = std::strtol(digits.c_str(), &end, 10);
    if (digits.empty() || *end != '\0' || v < 2 || v > 1024) return p;
    p.n = static_cast<int>(v);
  }
  p.ok = true;
  return p;
}

}  // namespace

double MarschnerLobb(double x, double y, double z) {
  // Marschner & Lobb (1994): fM = 6, α = 0.25 on [-1, 1]³.
  constexpr double kFm = 6, kAlpha = 0.25;
  const double pi = std::acos(-1.0);
  const double r = std::sqrt(x * x + y * y);
  const double rho_r = std::cos(2 * pi * kFm * std::cos(pi * r / 2));
  return (1 - std::sin(pi * z / 2) + kAlpha * (1 + rho_r)) / (2 * (1 + kAlpha));
}

namespace {

// The samples of `box` of a built-in volume, value(i, j, k) at the whole volume's index: a
// region's samples are exactly the whole volume's there.
template <typename F>
Volume FillBox(SampleType type, const IndexBox& box, F&& value) {
  Volume v(box.size(), type, {1, 1, 1});
  for (std::int64_t k = box.lo[2]; k < box.hi[2]; ++k)
    for (std::int64_t j = box.lo[1]; j < box.hi[1]; ++j)
      for (std::int64_t i = box.lo[0]; i < box.hi[0]; ++i)
        v.Set(i - box.lo[0], j - box.lo[1], k - box.lo[2], value(static_cast<int>(i), static_cast<int>(j), static_cast<int>(k)));
  return v;
}

IndexBox Cube(int n) {
  IndexBox b;
  b.hi = {n, n, n};
  return b;
}

Volume MarschnerLobbBox(int n, const IndexBox& box) {
  const double h = 2.0 / (n - 1);  // sample i at -1 + 2i/(N-1)
  Volume v = FillBox(SampleType::kFloat32, box, [h](int i, int j, int k) {
    return static_cast<double>(static_cast<float>(MarschnerLobb(-1 + i * h, -1 + j * h, -1 + k * h)));
  });
  v.set_name("ml:" + std::to_string(n));
  return v;
}

}  // namespace

Volume MakeMarschnerLobb(int n) { return MarschnerLobbBox(n, Cube(n)); }

bool IsBuiltinName(const std::string& name) { return ParseName(name).ok; }

std::vector<std::string> BuiltinNames() { return {"ml[:N]", "blocks[:N]", "sphere[:N]"}; }

double BuiltinIsovalue(const std::string& name) {
  const Parsed p = ParseName(name);
  return p.base == "blocks" ? 100.0 : 0.5;
}

Result<Volume> MakeBuiltin(const std::string& name, RegionRequest* region) {
  const Parsed p = ParseName(name);
  if (!p.ok) return Status::Error(name + ": unknown built-in volume (choose ml[:N], blocks[:N] or sphere[:N], N in 2..1024)");
  const int n = p.n;
  IndexBox box = Cube(n);
  if (region != nullptr) {
    region->grid = box.hi;
    Result<IndexBox> asked = region->box(box.hi);
    if (!asked.ok()) return asked.status();
    for (int a = 0; a < 3; ++a)
      if (asked->lo[a] < 0 || asked->hi[a] > n || asked->lo[a] >= asked->hi[a])
        return Status::Error(name + ": the part asked for lies outside the volume");
    box = asked.value();
  }
  if (p.base == "ml") return MarschnerLobbBox(n, box);
  if (p.base == "sphere") {
    // f = 1 - |p - c| / (N/2): a cone of constant slope, isosurface 0.5 a sphere of radius N/4.
    const double c = 0.5 * (n - 1);
    Volume v = FillBox(SampleType::kFloat32, box, [c, n](int i, int j, int k) {
      const double r = std::sqrt((i - c) * (i - c) + (j - c) * (j - c) + (k - c) * (k - c));
      return static_cast<double>(static_cast<float>(1 - r / (0.5 * n)));
    });
    v.set_name("sphere:" + std::to_string(n));
    return v;
  }
  // blocks: uint8, background 0; a plateau slab of 200 with a stair of steps on top, a ball of
  // 150, and a one-voxel plate of 255 (a feature thinner than the filter's support).
  auto in = [n](int a, double lo, double hi) { return a >= lo * n && a < hi * n; };
  const double c = 0.5 * (n - 1);
  Volume v = FillBox(SampleType::kUInt8, box, [&](int i, int j, int k) {
    double value = 0;
    if (in(i, 0.1, 0.9) && in(j, 0.1, 0.9) && in(k, 0.1, 0.3)) value = 200;
    // Stairs: four steps rising along x.
    for (int s = 0; s < 4; ++s)
      if (in(i, 0.1 + 0.2 * s, 0.9) && in(j, 0.15, 0.45) && in(k, 0.3, 0.3 + 0.08 * (s + 1))) value = 200;
    const double di = i - 0.7 * n, dj = j - 0.7 * n, dk = k - 0.55 * n;
    if (di * di + dj * dj + dk * dk < (0.15 * n) * (0.15 * n)) value = 150;
    if (j == static_cast<int>(c) + n / 8 && in(i, 0.2, 0.5) && in(k, 0.3, 0.8)) value = 255;
    return value;
  });
  v.set_name("blocks:" + std::to_string(n));
  return v;
}

Volume MakeSmoothNoise(const std::array<std::int64_t, 3>& dims, SampleType type, double lo, double hi, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  const std::size_t n = static_cast<std::size_t>(dims[0] * dims[1] * dims[2]);
  std::vector<double> a(n);
  for (double& x : a) x = u(rng);
  // Three passes of a 3-tap box filter per axis (clamped at the edges): a smooth field with
  // curvature everywhere, resolved by a march of a few dozen steps per voxel.
  for (int pass = 0; pass < 3; ++pass)
    for (int axis = 0; axis < 3; ++axis) {
      std::vector<double> b(n);
      for (std::int64_t k = 0; k < dims[2]; ++k)
        for (std::int64_t j = 0; j < dims[1]; ++j)
          for (std::int64_t i = 0; i < dims[0]; ++i) {
            std::int64_t c[3] = {i, j, k};
            double sum = 0;
            for (int d = -1; d <= 1; ++d) {
              std::int64_t q[3] = {i, j, k};
              q[axis] = std::clamp<std::int64_t>(c[axis] + d, 0, dims[axis] - 1);
              sum += a[static_cast<std::size_t>(LinearIndex(dims, q[0], q[1], q[2]))];
            }
            b[static_cast<std::size_t>(LinearIndex(dims, i, j, k))] = sum / 3;
          }
      a.swap(b);
    }
  const auto [mn, mx] = std::minmax_element(a.begin(), a.end());
  const double span = *mx > *mn ? *mx - *mn : 1.0;
  Volume v(dims, type, {1, 1, 1});
  for (std::int64_t k = 0; k < dims[2]; ++k)
    for (std::int64_t j = 0; j < dims[1]; ++j)
      for (std::int64_t i = 0; i < dims[0]; ++i) {
        const double x = lo + (hi - lo) * (a[static_cast<std::size_t>(LinearIndex(dims, i, j, k))] - *mn) / span;
        v.Set(i, j, k, type == SampleType::kFloat32 ? x : std::round(x));
      }
  v.set_name("smooth noise (seed " + std::to_string(seed) + ")");
  return v;
}

}  // namespace pcube
