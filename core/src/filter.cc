// Filter weights, support gathering and direct (eq. 1a) evaluation of the field.
#include "pcube/filter.h"
#include "pcube/internal/enum_names.h"
#include "pcube/kernel.h"
#include "support_gather.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <limits>

namespace pcube {

namespace {
constexpr internal::EnumNames<Filter, 2> kFilters{{{Filter::kQuadratic, "quadratic"}, {Filter::kTrilinear, "trilinear"}}};
}  // namespace

std::string_view FilterName(Filter f) { return internal::EnumName(kFilters, f); }
Result<Filter> ParseFilter(std::string_view name) { return internal::ParseEnum(kFilters, "filter", name); }

std::array<double, 3> FilterWeights(Filter f, double u) {
  if (f == Filter::kQuadratic) {
    // §2 with t = u + ½: B-spline of the control points (P(c-1)+P(c))/2, P(c), (P(c)+P(c+1))/2.
    return {0.5 * (0.5 - u) * (0.5 - u), 0.75 - u * u, 0.5 * (0.5 + u) * (0.5 + u)};
  }
  return {0.5 - u, 0.5 + u, 0.0};
}

namespace {

// A cube's support in GatherSupport's layout, value(samples, index) giving each sample's P - iso:
// row starts of the support, then three (or two) samples per row; the clamped indices make
// border cubes repeat edge samples, as the field's definition asks.
template <std::ptrdiff_t stride, typename T, typename Sample, typename Value>
void GatherRows(const Volume& v, Filter f, std::int64_t ci, std::int64_t cj, std::int64_t ck, const Sample* p, const Value& value,
                T* out) {
  const auto& d = v.dims();
  const int w = SupportWidth(f);
  std::int64_t ix[3], iy[3], iz[3];
  for (int a = 0; a < 3; ++a) {
    ix[a] = std::clamp<std::int64_t>(SupportStart(f, ci) + a, 0, d[0] - 1);
    iy[a] = std::clamp<std::int64_t>(SupportStart(f, cj) + a, 0, d[1] - 1);
    iz[a] = std::clamp<std::int64_t>(SupportStart(f, ck) + a, 0, d[2] - 1);
  }
  for (int c = 0; c < 3; ++c) {
    for (int b = 0; b < 3; ++b) {
      T* row = out + (3 * b + 9 * c) * stride;
      if (b >= w || c >= w) {
        row[0] = row[stride] = row[2 * stride] = 0;
        continue;
      }
      const Sample* src = p + d[0] * (iy[b] + d[1] * iz[c]);
      row[0] = value(src, ix[0]);
      row[stride] = value(src, ix[1]);
      row[2 * stride] = w == 3 ? value(src, ix[2]) : T(0);
    }
  }
}

// A cube's support as GatherRows gives it, for a quadratic cube away from the grid's faces
// (nearly every cube): its 3×3 rows of three samples read without clamped indices. Returns
// false, writing nothing, for any other cube.
template <std::ptrdiff_t stride, typename T, typename Sample, typename Value>
bool GatherInteriorRows(const Volume& v, Filter f, std::int64_t ci, std::int64_t cj, std::int64_t ck, const Sample* p,
                        const Value& value, T* out) {
  const auto& d = v.dims();
  if (f != Filter::kQuadratic || ci < 1 || cj < 1 || ck < 1 || ci + 1 >= d[0] || cj + 1 >= d[1] || ck + 1 >= d[2]) return false;
  const Sample* first = p + (ci - 1) + d[0] * ((cj - 1) + d[1] * (ck - 1));
  for (int c = 0; c < 3; ++c)
    for (int b = 0; b < 3; ++b) {
      const Sample* row = first + d[0] * (b + d[1] * c);
      T* o = out + (3 * b + 9 * c) * stride;
      o[0] = value(row, 0), o[stride] = value(row, 1), o[2 * stride] = value(row, 2);
    }
  return true;
}

// The gathers with value a at out[a · stride].
template <std::ptrdiff_t stride, typename T>
void GatherSupportAt(const Volume& v, Filter f, std::int64_t ci, std::int64_t cj, std::int64_t ck, double iso, T* out) {
  v.Visit([&](const auto* p) {
    // P - iso in double, then rounded once: exact for 8/16-bit data and float isovalues.
    auto value = [iso](const auto* src, std::int64_t i) { return static_cast<T>(static_cast<double>(src[i]) - iso); };
    if (!GatherInteriorRows<stride>(v, f, ci, cj, ck, p, value, out)) GatherRows<stride>(v, f, ci, cj, ck, p, value, out);
  });
}
// An interior cube of an 8-bit volume with a sample past its rows' ends (ci + 2 < dims[0]):
// each row's three samples in one 4-byte load, taken apart by shifts, instead of three byte
// loads. Returns false, writing nothing, for any other cube.
template <std::ptrdiff_t stride, typename T>
bool GatherInteriorByteWords(const Volume& v, Filter f, std::int64_t ci, std::int64_t cj, std::int64_t ck, const T* values, T* out) {
  const auto& d = v.dims();
  if (f != Filter::kQuadratic || ci < 1 || cj < 1 || ck < 1 || ci + 2 >= d[0] || cj + 1 >= d[1] || ck + 1 >= d[2]) return false;
  const std::uint8_t* first = v.bytes() + (ci - 1) + d[0] * ((cj - 1) + d[1] * (ck - 1));
  for (int c = 0; c < 3; ++c)
    for (int b = 0; b < 3; ++b) {
      std::uint32_t word;
      std::memcpy(&word, first + d[0] * (b + d[1] * c), sizeof word);
      if constexpr (std::endian::native == std::endian::big) word = __builtin_bswap32(word);
      T* o = out + (3 * b + 9 * c) * stride;
      o[0] = values[word & 0xFF], o[stride] = values[(word >> 8) & 0xFF], o[2 * stride] = values[(word >> 16) & 0xFF];
    }
  return true;
}

template <std::ptrdiff_t stride, typename T>
void GatherByteSupportAt(const Volume& v, Filter f, std::int64_t ci, std::int64_t cj, std::int64_t ck, const T* values, T* out) {
  if (GatherInteriorByteWords<stride>(v, f, ci, cj, ck, values, out)) return;
  auto value = [values](const std::uint8_t* src, std::int64_t i) { return values[src[i]]; };
  if (!GatherInteriorRows<stride>(v, f, ci, cj, ck, v.bytes(), value, out))
    GatherRows<stride>(v, f, ci, cj, ck, v.bytes(), value, out);
}

}  // namespace

template <typename T>
void GatherSupport(const Volume& v, Filter f, std::int64_t ci, std::int64_t cj, std::int64_t ck, double iso, T* out) {
  GatherSupportAt<1>(v, f, ci, cj, ck, iso, out);
}
template <typename T>
void GatherSupportInLane(const Volume& v, Filter f, std::int64_t ci, std::int64_t cj, std::int64_t ck, double iso, T* lane) {
  GatherSupportAt<kCubeLanes>(v, f, ci, cj, ck, iso, lane);
}
template <typename T>
void GatherByteSupport(const Volume& v, Filter f, std::int64_t ci, std::int64_t cj, std::int64_t ck, const T* values, T* out) {
  GatherByteSupportAt<1>(v, f, ci, cj, ck, values, out);
}
template <typename T>
void GatherByteSupportInLane(const Volume& v, Filter f, std::int64_t ci, std::int64_t cj, std::int64_t ck, const T* values, T* lane) {
  GatherByteSupportAt<kCubeLanes>(v, f, ci, cj, ck, values, lane);
}

template <typename T>
void ControlNetRange(Filter f, const T* support, T* lo, T* hi) {
  if (f == Filter::kTrilinear) {
    *lo = *hi = support[0];
    for (int c = 0; c < 2; ++c)
      for (int b = 0; b < 2; ++b)
        for (int a = 0; a < 2; ++a) {
          const T v = support[a + 3 * b + 9 * c];
          *lo = std::min(*lo, v), *hi = std::max(*hi, v);
        }
    return;
  }
  // One axis at a time: the halved net's points (kHalvedNet) along x, then y, then z.
  constexpr int q_n = kHalvedNetPoints;
  T x[9 * q_n], y[3 * q_n * q_n];
  for (int r = 0; r < 9; ++r) {  // r = b + 3c
    const T* p = support + 3 * r;
    for (int q = 0; q < q_n; ++q)
      x[q_n * r + q] = T(kHalvedNet[q][0]) * p[0] + T(kHalvedNet[q][1]) * p[1] + T(kHalvedNet[q][2]) * p[2];
  }
  for (int c = 0; c < 3; ++c)
    for (int a = 0; a < q_n; ++a) {
      const T* p = x + a + 3 * q_n * c;  // rows b = 0, 1, 2 at stride q_n
      for (int q = 0; q < q_n; ++q)
        y[a + q_n * q + q_n * q_n * c] = T(kHalvedNet[q][0]) * p[0] + T(kHalvedNet[q][1]) * p[q_n] + T(kHalvedNet[q][2]) * p[2 * q_n];
    }
  *lo = std::numeric_limits<T>::infinity(), *hi = -std::numeric_limits<T>::infinity();
  for (int ab = 0; ab < q_n * q_n; ++ab) {
    const T* p = y + ab;  // rows c = 0, 1, 2 at stride q_n²
    for (int q = 0; q < q_n; ++q) {
      const T v = T(kHalvedNet[q][0]) * p[0] + T(kHalvedNet[q][1]) * p[q_n * q_n] + T(kHalvedNet[q][2]) * p[2 * q_n * q_n];
      *lo = std::min(*lo, v), *hi = std::max(*hi, v);
    }
  }
}

template void ControlNetRange<float>(Filter, const float*, float*, float*);
template void ControlNetRange<double>(Filter, const double*, double*, double*);

template void GatherSupport<float>(const Volume&, Filter, std::int64_t, std::int64_t, std::int64_t, double, float*);
template void GatherSupport<double>(const Volume&, Filter, std::int64_t, std::int64_t, std::int64_t, double, double*);
template void GatherSupportInLane<float>(const Volume&, Filter, std::int64_t, std::int64_t, std::int64_t, double, float*);
template void GatherSupportInLane<double>(const Volume&, Filter, std::int64_t, std::int64_t, std::int64_t, double, double*);
template void GatherByteSupport<float>(const Volume&, Filter, std::int64_t, std::int64_t, std::int64_t, const float*, float*);
template void GatherByteSupport<double>(const Volume&, Filter, std::int64_t, std::int64_t, std::int64_t, const double*, double*);
template void GatherByteSupportInLane<float>(const Volume&, Filter, std::int64_t, std::int64_t, std::int64_t, const float*, float*);
template void GatherByteSupportInLane<double>(const Volume&, Filter, std::int64_t, std::int64_t, std::int64_t, const double*, double*);

std::int64_t CubeOf(Filter f, double p, std::int64_t n) {
  const std::int64_t cubes = CubeCount(f, n);
  const auto c = static_cast<std::int64_t>(std::floor(p - CubeCentreOffset(f) + 0.5));
  return std::clamp<std::int64_t>(c, 0, cubes - 1);
}

double EvaluateFieldDirect(const Volume& v, Filter f, double x, double y, double z) {
  const auto& d = v.dims();
  const double p[3] = {x, y, z};
  std::int64_t c[3];
  std::array<double, 3> w[3];
  for (int a = 0; a < 3; ++a) {
    c[a] = CubeOf(f, p[a], d[a]);
    w[a] = FilterWeights(f, p[a] - (static_cast<double>(c[a]) + CubeCentreOffset(f)));
  }
  // Eq. (1a): Q along x, R along y, h along z.
  const int n = SupportWidth(f);
  double h = 0;
  for (int k = 0; k < n; ++k) {
    double r = 0;
    for (int j = 0; j < n; ++j) {
      double q = 0;
      for (int i = 0; i < n; ++i) {
        q += w[0][i] * v.AtClamped(SupportStart(f, c[0]) + i, SupportStart(f, c[1]) + j, SupportStart(f, c[2]) + k);
      }
      r += w[1][j] * q;
    }
    h += w[2][k] * r;
  }
  return h;
}

std::array<double, 3> CentralDifference(const Volume& v, std::int64_t i, std::int64_t j, std::int64_t k) {
  return {0.5 * (v.AtClamped(i + 1, j, k) - v.AtClamped(i - 1, j, k)), 0.5 * (v.AtClamped(i, j + 1, k) - v.AtClamped(i, j - 1, k)),
          0.5 * (v.AtClamped(i, j, k + 1) - v.AtClamped(i, j, k - 1))};
}

void CornerGradients(const Volume& v, std::int64_t i, std::int64_t j, std::int64_t k, std::array<double, 3> out[8]) {
  const auto& d = v.dims();
  // Clamped grid positions i−1 … i+2 per axis, and the 4³ block of samples (x fastest).
  std::int64_t at[3][4];
  const std::int64_t base[3] = {i, j, k};
  for (int a = 0; a < 3; ++a)
    for (int m = 0; m < 4; ++m) at[a][m] = std::clamp<std::int64_t>(base[a] - 1 + m, 0, d[a] - 1);
  double block[4][4][4];  // [z][y][x]
  v.Visit([&](const auto* samples) {
    for (int z = 0; z < 4; ++z)
      for (int y = 0; y < 4; ++y) {
        const auto* row = samples + LinearIndex(d, 0, at[1][y], at[2][z]);
        for (int x = 0; x < 4; ++x) block[z][y][x] = static_cast<double>(row[at[0][x]]);
      }
  });
  for (int c = 0; c < 2; ++c)
    for (int b = 0; b < 2; ++b)
      for (int a = 0; a < 2; ++a) {
        const int x = a + 1, y = b + 1, z = c + 1;
        out[a + 2 * b + 4 * c] = {0.5 * (block[z][y][x + 1] - block[z][y][x - 1]), 0.5 * (block[z][y + 1][x] - block[z][y - 1][x]),
                                  0.5 * (block[z + 1][y][x] - block[z - 1][y][x])};
      }
}

}  // namespace pcube
