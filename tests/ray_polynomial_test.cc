// The ray polynomial (eq. 2, 3, 6) and the first crossing (eq. 4), through the kernel interface.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "pcube/camera.h"
#include "pcube/kernel.h"
#include "pcube/internal/kernel_reference.h"
#include "test_util.h"

namespace pcube {
namespace {

// A random ray through cube c: random direction, random offset; returns false if it misses.
bool RandomSegment(std::mt19937& rng, Segment<double>* seg) {
  std::normal_distribution<double> n(0, 1);
  std::uniform_real_distribution<double> u(-0.6, 0.6);
  double d[3] = {n(rng), n(rng), n(rng)}, q[3] = {u(rng), u(rng), u(rng)}, s0, s1;
  if (!CubeInterval(q, d, &s0, &s1)) return false;
  for (int i = 0; i < 3; ++i) {
    seg->entry[i] = q[i] + s0 * d[i];
    seg->delta[i] = (s1 - s0) * d[i];
  }
  return true;
}

TEST(RayPolynomial, BothPathsEqualDirect27VoxelEvaluation) {
  // h(t) = Σ C_n t^n with C from K (quantized path) and from the segment (exact path) equals
  // eq. (1a) evaluated from the samples at x(t), in double within 1e-12 relative to the data range.
  const Volume v = test::RandomVolume({6, 6, 6}, SampleType::kUInt16, 0, 65535, 21);
  auto kernel = MakeScalarKernel<double>();
  std::mt19937 rng(22);
  int tested = 0;
  for (Filter f : {Filter::kQuadratic, Filter::kTrilinear}) {
    for (int trial = 0; trial < 500; ++trial) {
      Segment<double> seg;
      if (!RandomSegment(rng, &seg)) continue;
      const std::int64_t c[3] = {trial % 5, (trial / 5) % 5, (trial / 25) % 5};
      const double iso = 30000;
      double support[kSupport], s[kSupport], k[kKTableSize], c_k[kRayCoefficients], c_s[kRayCoefficients];
      GatherSupport(v, f, c[0], c[1], c[2], iso, support);
      kernel->CubeCoefficients(f, support, s);
      RayKTable(seg, k);
      const double* kp = k;
      kernel->RayPolynomialsFromK(s, &kp, 1, c_k);
      kernel->RayPolynomialsFromSegments(s, &seg, 1, c_s);
      for (int i = 0; i <= 10; ++i) {
        const double t = i / 10.0;
        double p[3];
        for (int a = 0; a < 3; ++a) p[a] = static_cast<double>(c[a]) + CubeCentreOffset(f) + seg.entry[a] + t * seg.delta[a];
        const double direct = EvaluateFieldDirect(v, f, p[0], p[1], p[2]) - iso;
        EXPECT_NEAR(EvaluateRayPolynomial(c_k, t), direct, 1e-12 * 65535);
        EXPECT_NEAR(EvaluateRayPolynomial(c_s, t), direct, 1e-12 * 65535);
      }
      ++tested;
    }
  }
  EXPECT_GT(tested, 500);
}

TEST(RayPolynomial, AxisAlignedRaysHaveDegreeTwo) {
  // Along an axis only one coordinate varies: h is quadratic in t and C_3..C_6 vanish.
  const Volume v = test::RandomVolume({3, 3, 3}, SampleType::kFloat32, -1, 1, 23);
  double support[kSupport], s[kSupport], c[kRayCoefficients];
  GatherSupport(v, Filter::kQuadratic, 1, 1, 1, 0.0, support);
  CubeCoefficientsRef(Filter::kQuadratic, support, s);
  const Segment<double> seg{{-0.5, 0.1, -0.2}, {1.0, 0.0, 0.0}};
  RayPolynomialFromSegmentRef(s, seg, c);
  for (int n = 3; n < kRayCoefficients; ++n) EXPECT_EQ(c[n], 0.0);
}

TEST(FirstCrossing, FindsTheFirstSampledCrossingAndRefinesLinearly) {
  auto kernel = MakeScalarKernel<double>();
  // h(t) - iso = t - 0.3 (linear): the refinement (eq. 4) is exact.
  const double linear[7] = {-0.3, 1, 0, 0, 0, 0, 0};
  double tau;
  kernel->FirstCrossings(linear, 1, 16, &tau, nullptr);
  EXPECT_NEAR(tau, 0.3, 1e-15);
  // Starts above: hit at entry.
  const double above[7] = {0.1, -1, 0, 0, 0, 0, 0};
  kernel->FirstCrossings(above, 1, 16, &tau, nullptr);
  EXPECT_EQ(tau, 0.0);
  // Never reaches: no crossing.
  const double below[7] = {-0.1, 0, -1, 0, 0, 0, 0};
  kernel->FirstCrossings(below, 1, 16, &tau, nullptr);
  EXPECT_EQ(tau, kNoCrossing);
  // Two crossings (t = 0.2 and 0.7 of (t-0.2)(0.7-t)): the first is taken. Linear refinement
  // errs by at most Δt²/8 · |h''| / |h'| = (1/16)²/8 · 2/0.5 ≈ 2e-3 here.
  const double bump[7] = {-0.14, 0.9, -1, 0, 0, 0, 0};
  kernel->FirstCrossings(bump, 1, 16, &tau, nullptr);
  EXPECT_NEAR(tau, 0.2, 2e-3);
  // A bump narrower than one step is missed by sampling (the paper's limitation).
  const double narrow[7] = {-0.3599, 1.2, -1.0, 0, 0, 0, 0};  // -(t-0.59)(t-0.61), between samples
  kernel->FirstCrossings(narrow, 1, 4, &tau, nullptr);
  EXPECT_EQ(tau, kNoCrossing);
  // Exactly on a sample: h(t_n) = iso counts as a hit (Threshold ≤ h(t_n)).
  const double on_sample[7] = {-0.25, 1, 0, 0, 0, 0, 0};
  kernel->FirstCrossings(on_sample, 1, 4, &tau, nullptr);
  EXPECT_DOUBLE_EQ(tau, 0.25);
}

TEST(FirstCrossing, RefinedCrossingConvergesQuadraticallyInTheStepCount) {
  // For a smooth h the linear refinement's error shrinks as 1/N²: check N = 8 → 64.
  const double c[7] = {-0.4, 0.3, 0.8, -0.2, 0.1, 0.05, -0.02};
  // Reference root by bisection.
  double lo = 0, hi = 1;
  for (int i = 0; i < 200; ++i) {
    const double m = 0.5 * (lo + hi);
    (EvaluateRayPolynomial(c, m) >= 0 ? hi : lo) = m;
  }
  const double e8 = std::fabs(FirstCrossingRef(c, 8) - lo), e64 = std::fabs(FirstCrossingRef(c, 64) - lo);
  EXPECT_LT(e64, e8 / 30);
  EXPECT_LT(e64, 1e-4);
}

TEST(Kernel, FloatMatchesDoubleWithinStatedBound) {
  // Float S and C against double on 16-bit data near the isovalue: |ΔC| ≤ 1e-6 · Σ|P - iso|.
  const Volume v = test::RandomVolume({5, 5, 5}, SampleType::kUInt16, 1000, 1100, 24);
  std::mt19937 rng(25);
  for (int trial = 0; trial < 300; ++trial) {
    Segment<double> seg;
    if (!RandomSegment(rng, &seg)) continue;
    Segment<float> segf;
    for (int i = 0; i < 3; ++i) segf.entry[i] = static_cast<float>(seg.entry[i]), segf.delta[i] = static_cast<float>(seg.delta[i]);
    double sd[kSupport], sdd[kSupport], cd[kRayCoefficients];
    float sf[kSupport], sff[kSupport], cf[kRayCoefficients];
    GatherSupport(v, Filter::kQuadratic, 2, 2, 2, 1050.0, sd);
    GatherSupport(v, Filter::kQuadratic, 2, 2, 2, 1050.0, sf);
    double scale = 0;
    for (double x : sd) scale += std::fabs(x);
    CubeCoefficientsRef(Filter::kQuadratic, sd, sdd);
    CubeCoefficientsRef(Filter::kQuadratic, sf, sff);
    RayPolynomialFromSegmentRef(sdd, seg, cd);
    RayPolynomialFromSegmentRef(sff, segf, cf);
    for (int n = 0; n < kRayCoefficients; ++n) EXPECT_NEAR(cf[n], cd[n], 1e-6 * scale);
  }
}

}  // namespace
}  // namespace pcube
