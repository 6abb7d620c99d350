// The scalar reference kernel: plain loops over the paper's equations, in float or double.
#include <memory>

#include "pcube/internal/exact_roots.h"
#include "pcube/kernel.h"
#include "pcube/internal/kernel_reference.h"

namespace pcube {
namespace {

// 1D monomial matrices M[coefficient][sample] in cube-centred coordinates u ∈ [-½, ½].
// Quadratic: f(u) = (P0 + 6P1 + P2)/8 + (P2 - P0)/2 · u + ((P0 + P2)/2 - P1) · u².
constexpr double kQuadraticM[3][3] = {{0.125, 0.75, 0.125}, {-0.5, 0.0, 0.5}, {0.5, -1.0, 0.5}};
// Trilinear: f(u) = (P0 + P1)/2 + (P1 - P0) · u.
constexpr double kTrilinearM[3][3] = {{0.5, 0.5, 0.0}, {-1.0, 1.0, 0.0}, {0.0, 0.0, 0.0}};

// Powers x(t)^i, i = 0..2, of x(t) = e + d·t as polynomials in t (coefficients low first).
template <typename T>
void AxisPowers(T e, T d, T p[3][3]) {
  p[0][0] = 1, p[0][1] = 0, p[0][2] = 0;
  p[1][0] = e, p[1][1] = d, p[1][2] = 0;
  p[2][0] = e * e, p[2][1] = 2 * e * d, p[2][2] = d * d;
}

template <typename T>
class ScalarKernel final : public CubeKernel<T> {
 public:
  std::string Name() const override { return "scalar"; }
  void CubeCoefficients(Filter f, const T* support, T* s) const override { CubeCoefficientsRef(f, support, s); }
  void CubeCoefficientsInLanes(Filter f, const T* support, std::size_t count, T* s) const override {
    for (std::size_t l = 0; l < count; ++l) {
      T p[kSupport], out[kSupport];
      for (int a = 0; a < kSupport; ++a) p[a] = support[a * kCubeLanes + l];
      CubeCoefficientsRef(f, p, out);
      for (int a = 0; a < kSupport; ++a) s[a * kCubeLanes + l] = out[a];
    }
  }
  void RayPolynomialsInLanes(const T* s, const std::int32_t* lane, const Segment<T>* seg, std::size_t count, T* c) const override {
    for (std::size_t r = 0; r < count; ++r) {
      T own[kSupport];
      LaneCoefficients(s, lane[r], own);
      RayPolynomialFromSegmentRef(own, seg[r], c + r * kRayCoefficients);
    }
  }
  void RayPolynomialsFromK(const T* s, const T* const* k, std::size_t count, T* c) const override {
    for (std::size_t r = 0; r < count; ++r) RayPolynomialFromKRef(s, k[r], c + r * kRayCoefficients);
  }
  void RayPolynomialsFromSegments(const T* s, const Segment<T>* seg, std::size_t count, T* c) const override {
    for (std::size_t r = 0; r < count; ++r) RayPolynomialFromSegmentRef(s, seg[r], c + r * kRayCoefficients);
  }
  void FirstCrossings(const T* c, std::size_t count, int steps, T* tau, int* step) const override {
    for (std::size_t r = 0; r < count; ++r) {
      tau[r] = FirstCrossingRef(c + r * kRayCoefficients, steps, step ? step + r : nullptr);
    }
  }
  void FirstCrossingsDirect(const T* s, const Segment<T>* seg, std::size_t count, int steps, T* tau, int* step) const override {
    for (std::size_t r = 0; r < count; ++r) tau[r] = FirstCrossingDirectRef(s, seg[r], steps, step ? step + r : nullptr);
  }
  void ExactFirstCrossings(const T* c, std::size_t count, T* tau) const override {
    for (std::size_t r = 0; r < count; ++r) tau[r] = ExactFirstCrossingOutOfLine(c + r * kRayCoefficients);
  }
  void ExactCrossingsInLanes(const T* s, const std::int32_t* lane, const Segment<T>* seg, std::size_t count, T* tau) const override {
    for (std::size_t r = 0; r < count; ++r) {
      T own[kSupport], c[kRayCoefficients];
      LaneCoefficients(s, lane[r], own);
      RayPolynomialFromSegmentRef(own, seg[r], c);
      tau[r] = ExactFirstCrossingOutOfLine(c);
    }
  }
  void Gradients(const T* s, const Point3<T>* local, std::size_t count, Point3<T>* grad) const override {
    for (std::size_t r = 0; r < count; ++r) GradientRef(s, local[r].v, grad[r].v);
  }
  void Evaluate(const T* s, const Point3<T>* local, std::size_t count, T* value) const override {
    for (std::size_t r = 0; r < count; ++r) value[r] = EvaluateRef(s, local[r].v);
  }
  void GradientsInLanes(const T* s, const std::int32_t* lane, const Point3<T>* local, std::size_t count,
                        Point3<T>* grad) const override {
    for (std::size_t r = 0; r < count; ++r) {
      T own[kSupport];
      LaneCoefficients(s, lane[r], own);
      GradientRef(own, local[r].v, grad[r].v);
    }
  }
  void BrickNetRanges(Filter f, int edge, const T* samples, const std::uint8_t* rows, T* scratch, T* lo, T* hi) const override {
    BrickNetRangesRef(f, edge, samples, rows, scratch, lo, hi);
  }
  void ShadePixels(const PixelShading& k, const std::uint8_t* hit, const float* normal, const float* t, std::size_t count,
                   std::uint32_t* rgb) const override {
    for (std::size_t x = 0; x < count; ++x) rgb[x] = hit[x] == 1 ? ShadePixelRef(k, normal + 3 * x, t[x]) : k.background;
  }

 private:
  // The S of the cube in lane l of S in lanes.
  static void LaneCoefficients(const T* s, std::int32_t l, T* own) {
    for (int a = 0; a < kSupport; ++a) own[a] = s[a * kCubeLanes + l];
  }
};

}  // namespace

template <typename T>
void CubeCoefficientsRef(Filter f, const T* support, T* s) {
  const auto& m = f == Filter::kQuadratic ? kQuadraticM : kTrilinearM;
  // Separable: transform along x, then y, then z (3 passes of 9 three-term dot products).
  T a[kSupport], b[kSupport];
  for (int z = 0; z < 3; ++z)
    for (int y = 0; y < 3; ++y)
      for (int i = 0; i < 3; ++i) {
        const T* p = support + 3 * y + 9 * z;
        a[i + 3 * y + 9 * z] = static_cast<T>(m[i][0]) * p[0] + static_cast<T>(m[i][1]) * p[1] + static_cast<T>(m[i][2]) * p[2];
      }
  for (int z = 0; z < 3; ++z)
    for (int j = 0; j < 3; ++j)
      for (int x = 0; x < 3; ++x) {
        const T* p = a + x + 9 * z;
        b[x + 3 * j + 9 * z] = static_cast<T>(m[j][0]) * p[0] + static_cast<T>(m[j][1]) * p[3] + static_cast<T>(m[j][2]) * p[6];
      }
  for (int k = 0; k < 3; ++k)
    for (int y = 0; y < 3; ++y)
      for (int x = 0; x < 3; ++x) {
        const T* p = b + x + 3 * y;
        s[x + 3 * y + 9 * k] = static_cast<T>(m[k][0]) * p[0] + static_cast<T>(m[k][1]) * p[9] + static_cast<T>(m[k][2]) * p[18];
      }
}

template <typename T>
void RayKTable(const Segment<T>& seg, T* k) {
  // K_ijkn = coefficient of t^n in x(t)^i y(t)^j z(t)^k: product of three degree-≤2 polynomials.
  T px[3][3], py[3][3], pz[3][3];
  AxisPowers(seg.entry[0], seg.delta[0], px);
  AxisPowers(seg.entry[1], seg.delta[1], py);
  AxisPowers(seg.entry[2], seg.delta[2], pz);
  for (int n = 0; n < kKTableSize; ++n) k[n] = 0;
  for (int kk = 0; kk < 3; ++kk)
    for (int j = 0; j < 3; ++j) {
      T yz[5] = {0, 0, 0, 0, 0};
      for (int a = 0; a < 3; ++a)
        for (int b = 0; b < 3; ++b) yz[a + b] += py[j][a] * pz[kk][b];
      for (int i = 0; i < 3; ++i) {
        const int ijk = i + 3 * j + 9 * kk;
        for (int a = 0; a < 3; ++a)
          for (int b = 0; b < 5; ++b) {
            // Terms with a + b > i + j + kk vanish identically; the row stores n < width only.
            if (a + b < KRow(ijk).width) k[KRow(ijk).offset + a + b] += px[i][a] * yz[b];
          }
      }
    }
}

template <typename T>
void RayPolynomialFromKRef(const T* s, const T* k, T* c) {
  // Row by row: row ijk holds K_ijk0..K_ijk(width-1); C_n sums in ijk order as eq. (6) reads.
  T acc[8] = {};
  for (int ijk = 0; ijk < kSupport; ++ijk) {
    const KRowPlace row = KRow(ijk);
    const T* kr = k + row.offset;
    for (int n = 0; n < row.width; ++n) acc[n] += s[ijk] * kr[n];
  }
  for (int n = 0; n < kRayCoefficients; ++n) c[n] = acc[n];
}

template <typename T>
void RayPolynomialFromSegmentRef(const T* s, const Segment<T>& seg, T* c) {
  T px[3][3], py[3][3], pz[3][3];
  AxisPowers(seg.entry[0], seg.delta[0], px);
  AxisPowers(seg.entry[1], seg.delta[1], py);
  AxisPowers(seg.entry[2], seg.delta[2], pz);
  for (int n = 0; n < kRayCoefficients; ++n) c[n] = 0;
  for (int k = 0; k < 3; ++k) {
    T b[5] = {0, 0, 0, 0, 0};  // B_k(t) = Σ_j A_jk(t) y(t)^j, degree ≤ 4
    for (int j = 0; j < 3; ++j) {
      T a[3] = {0, 0, 0};  // A_jk(t) = Σ_i S_ijk x(t)^i, degree ≤ 2
      for (int i = 0; i < 3; ++i) {
        const T sv = s[i + 3 * j + 9 * k];
        for (int q = 0; q < 3; ++q) a[q] += sv * px[i][q];
      }
      for (int q = 0; q < 3; ++q)
        for (int r = 0; r < 3; ++r) b[q + r] += a[q] * py[j][r];
    }
    for (int q = 0; q < 5; ++q)
      for (int r = 0; r < 3; ++r) c[q + r] += b[q] * pz[k][r];
  }
}

template <typename T>
T EvaluateRayPolynomial(const T* c, T t) {
  T h = c[kRayDegree];
  for (int n = kRayDegree - 1; n >= 0; --n) h = h * t + c[n];
  return h;
}

// Eq. (3)–(4) for any way of evaluating h - iso at t: the samples t_n = n/steps (t_steps = 1),
// the first n with h(t_n) ≥ 0, the linear refinement between t_{n-1} and t_n.
template <typename T, typename H>
T SampledCrossing(const H& h_at, int steps, int* step) {
  if (step) *step = -1;
  T prev = h_at(T(0));
  if (prev >= 0) {
    if (step) *step = 0;
    return 0;
  }
  const T dt = T(1) / static_cast<T>(steps);
  for (int n = 1; n <= steps; ++n) {
    const T t = n == steps ? T(1) : static_cast<T>(n) * dt;
    const T h = h_at(t);
    if (h >= 0) {
      if (step) *step = n;
      const T t0 = static_cast<T>(n - 1) * dt;
      return t0 + (t - t0) * (-prev / (h - prev));  // eq. (4)
    }
    prev = h;
  }
  return static_cast<T>(kNoCrossing);
}

template <typename T>
T FirstCrossingRef(const T* c, int steps, int* step) {
  // h(0) = C_0 exactly; the other samples by Horner (eq. 3).
  return SampledCrossing<T>([c](T t) { return t == T(0) ? c[0] : EvaluateRayPolynomial(c, t); }, steps, step);
}

template <typename T>
T FirstCrossingDirectRef(const T* s, const Segment<T>& seg, int steps, int* step) {
  return SampledCrossing<T>(
      [&](T t) {
        const T u[3] = {seg.entry[0] + t * seg.delta[0], seg.entry[1] + t * seg.delta[1], seg.entry[2] + t * seg.delta[2]};
        return EvaluateRef(s, u);
      },
      steps, step);
}

template <typename T>
T EvaluateRef(const T* s, const T* u) {
  const T x[3] = {1, u[0], u[0] * u[0]}, y[3] = {1, u[1], u[1] * u[1]}, z[3] = {1, u[2], u[2] * u[2]};
  T h = 0;
  for (int k = 0; k < 3; ++k)
    for (int j = 0; j < 3; ++j)
      for (int i = 0; i < 3; ++i) h += s[i + 3 * j + 9 * k] * x[i] * y[j] * z[k];
  return h;
}

template <typename T>
void GradientRef(const T* s, const T* u, T* g) {
  // Eq. (5): ∂/∂x Σ S_ijk x^i y^j z^k = Σ i S_ijk x^(i-1) y^j z^k, and likewise for y, z.
  const T p[3][3] = {{1, u[0], u[0] * u[0]}, {1, u[1], u[1] * u[1]}, {1, u[2], u[2] * u[2]}};
  const T dp[3][3] = {{0, 1, 2 * u[0]}, {0, 1, 2 * u[1]}, {0, 1, 2 * u[2]}};
  g[0] = g[1] = g[2] = 0;
  for (int k = 0; k < 3; ++k)
    for (int j = 0; j < 3; ++j)
      for (int i = 0; i < 3; ++i) {
        const T sv = s[i + 3 * j + 9 * k];
        g[0] += sv * dp[0][i] * p[1][j] * p[2][k];
        g[1] += sv * p[0][i] * dp[1][j] * p[2][k];
        g[2] += sv * p[0][i] * p[1][j] * dp[2][k];
      }
}

template <typename T>
std::unique_ptr<CubeKernel<T>> MakeScalarKernel() {
  return std::make_unique<ScalarKernel<T>>();
}

#define PCUBE_INSTANTIATE(T)                                                     \
  template void CubeCoefficientsRef<T>(Filter, const T*, T*);                    \
  template void RayKTable<T>(const Segment<T>&, T*);                             \
  template void RayPolynomialFromKRef<T>(const T*, const T*, T*);                \
  template void RayPolynomialFromSegmentRef<T>(const T*, const Segment<T>&, T*); \
  template T FirstCrossingRef<T>(const T*, int, int*);                           \
  template T FirstCrossingDirectRef<T>(const T*, const Segment<T>&, int, int*);  \
  template T EvaluateRef<T>(const T*, const T*);                                 \
  template void GradientRef<T>(const T*, const T*, T*);                          \
  template T EvaluateRayPolynomial<T>(const T*, T);                              \
  template std::unique_ptr<CubeKernel<T>> MakeScalarKernel<T>();
PCUBE_INSTANTIATE(float)
PCUBE_INSTANTIATE(double)
#undef PCUBE_INSTANTIATE

Kernels ScalarKernels() { return {MakeScalarKernel<float>(), MakeScalarKernel<double>()}; }

}  // namespace pcube
