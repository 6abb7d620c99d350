// The filter (paper §2–§3): closed form, partition of unity, linear reproduction, C1 continuity,
// and the monomial coefficients S_ijk (eq. 1b) against direct evaluation (eq. 1a).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "pcube/filter.h"
#include "pcube/kernel.h"
#include "pcube/internal/kernel_reference.h"
#include "support_gather.h"
#include "test_util.h"

namespace pcube {
namespace {

TEST(Filter1D, MatchesThePapersClosedForm) {
  // f(t) = ((P0+P2)/2 - P1) t² + (P1 - P0) t + (P0+P1)/2, t = u + ½ ∈ [0, 1].
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> val(-100, 100), tt(0, 1);
  for (int trial = 0; trial < 1000; ++trial) {
    const double p0 = val(rng), p1 = val(rng), p2 = val(rng), t = tt(rng);
    const auto w = FilterWeights(Filter::kQuadratic, t - 0.5);
    const double ours = w[0] * p0 + w[1] * p1 + w[2] * p2;
    const double paper = ((p0 + p2) / 2 - p1) * t * t + (p1 - p0) * t + (p0 + p1) / 2;
    EXPECT_NEAR(ours, paper, 1e-12 * 300);
  }
  // Ends: f(0) = (P0+P1)/2 = P(i-½), f(1) = (P1+P2)/2; the voxel centre is (P0 + 6P1 + P2)/8.
  const auto w0 = FilterWeights(Filter::kQuadratic, -0.5), w1 = FilterWeights(Filter::kQuadratic, 0.5),
             wc = FilterWeights(Filter::kQuadratic, 0.0);
  EXPECT_DOUBLE_EQ(w0[0], 0.5);
  EXPECT_DOUBLE_EQ(w0[1], 0.5);
  EXPECT_DOUBLE_EQ(w0[2], 0.0);
  EXPECT_DOUBLE_EQ(w1[1], 0.5);
  EXPECT_DOUBLE_EQ(w1[2], 0.5);
  EXPECT_DOUBLE_EQ(wc[0], 0.125);
  EXPECT_DOUBLE_EQ(wc[1], 0.75);
  EXPECT_DOUBLE_EQ(wc[2], 0.125);
}

TEST(Filter1D, PartitionOfUnityAndNonNegativeWeights) {
  for (Filter f : {Filter::kQuadratic, Filter::kTrilinear}) {
    for (int i = 0; i <= 100; ++i) {
      const double u = -0.5 + i / 100.0;
      const auto w = FilterWeights(f, u);
      EXPECT_NEAR(w[0] + w[1] + w[2], 1.0, 1e-15);
      for (double x : w) EXPECT_GE(x, 0.0);
    }
  }
}

TEST(Filter3D, ReproducesLinearFieldsExactlyAndIsNotInterpolating) {
  // The spline of a linear ramp is the ramp; but at a voxel centre of a peak it returns
  // (P(i-1) + 6P(i) + P(i+1))/8 per axis, not P(i).
  Volume ramp({6, 7, 8}, SampleType::kFloat32, {1, 1, 1});
  for (int k = 0; k < 8; ++k)
    for (int j = 0; j < 7; ++j)
      for (int i = 0; i < 6; ++i) ramp.Set(i, j, k, 1.5 * i - 2.0 * j + 0.25 * k + 3);
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> ux(0.5, 4.5), uy(0.5, 5.5), uz(0.5, 6.5);
  for (int trial = 0; trial < 200; ++trial) {
    const double x = ux(rng), y = uy(rng), z = uz(rng);
    EXPECT_NEAR(EvaluateFieldDirect(ramp, Filter::kQuadratic, x, y, z), 1.5 * x - 2.0 * y + 0.25 * z + 3, 1e-12);
    EXPECT_NEAR(EvaluateFieldDirect(ramp, Filter::kTrilinear, x, y, z), 1.5 * x - 2.0 * y + 0.25 * z + 3, 1e-12);
  }
  Volume peak({3, 3, 3}, SampleType::kFloat32, {1, 1, 1});
  peak.Set(1, 1, 1, 512);
  EXPECT_NEAR(EvaluateFieldDirect(peak, Filter::kQuadratic, 1, 1, 1), 512.0 * 0.75 * 0.75 * 0.75, 1e-9);
  EXPECT_NEAR(EvaluateFieldDirect(peak, Filter::kTrilinear, 1, 1, 1), 512.0, 1e-12);
}

// h and ∇h on either side of a cube face, from each side's own S (eq. 1b, 5).
template <typename T>
void FieldFromCube(const Volume& v, Filter f, const std::int64_t c[3], const double p[3], double* h, double g[3]) {
  T support[kSupport], s[kSupport], local[3], grad[3];
  GatherSupport(v, f, c[0], c[1], c[2], 0.0, support);
  CubeCoefficientsRef(f, support, s);
  for (int a = 0; a < 3; ++a) local[a] = static_cast<T>(p[a] - (static_cast<double>(c[a]) + CubeCentreOffset(f)));
  *h = static_cast<double>(EvaluateRef(s, local));
  GradientRef(s, local, grad);
  for (int a = 0; a < 3; ++a) g[a] = static_cast<double>(grad[a]);
}

TEST(Filter3D, QuadraticIsC1AcrossCubeFaces) {
  const Volume v = test::RandomVolume({7, 6, 5}, SampleType::kUInt16, 0, 65535, 3);
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> u(-0.5, 0.5);
  for (int axis = 0; axis < 3; ++axis) {
    for (int trial = 0; trial < 300; ++trial) {
      std::int64_t a[3] = {1 + trial % 4, 1 + trial % 3, 1 + trial % 2};
      std::int64_t b[3] = {a[0], a[1], a[2]};
      b[axis] += 1;
      double p[3] = {static_cast<double>(a[0]) + u(rng), static_cast<double>(a[1]) + u(rng), static_cast<double>(a[2]) + u(rng)};
      p[axis] = static_cast<double>(a[axis]) + 0.5;  // the shared face
      double ha, hb, ga[3], gb[3];
      FieldFromCube<double>(v, Filter::kQuadratic, a, p, &ha, ga);
      FieldFromCube<double>(v, Filter::kQuadratic, b, p, &hb, gb);
      EXPECT_NEAR(ha, hb, 1e-9 * 65535);
      for (int i = 0; i < 3; ++i) EXPECT_NEAR(ga[i], gb[i], 1e-9 * 65535) << "axis " << axis << " component " << i;
    }
  }
}

TEST(Filter3D, TrilinearIsC0ButNotC1) {
  // The comparison filter is continuous but its gradient jumps across faces.
  const Volume v = test::RandomVolume({5, 5, 5}, SampleType::kFloat32, 0, 1, 5);
  double max_jump = 0;
  for (int trial = 0; trial < 50; ++trial) {
    const std::int64_t a[3] = {1, 1 + trial % 2, 1}, b[3] = {2, 1 + trial % 2, 1};
    const double p[3] = {2.0, 1.3 + 0.01 * trial, 1.7};
    double ha, hb, ga[3], gb[3];
    FieldFromCube<double>(v, Filter::kTrilinear, a, p, &ha, ga);
    FieldFromCube<double>(v, Filter::kTrilinear, b, p, &hb, gb);
    EXPECT_NEAR(ha, hb, 1e-12);
    max_jump = std::max(max_jump, std::fabs(ga[0] - gb[0]));
  }
  EXPECT_GT(max_jump, 1e-3);
}

TEST(CubeCoefficients, MonomialFormEqualsDirectEvaluation) {
  // Eq. (1b) from S equals eq. (1a) on random volumes of every type, including border cubes
  // whose support is clamped.
  for (SampleType type : {SampleType::kUInt8, SampleType::kUInt16, SampleType::kInt16, SampleType::kFloat32}) {
    const double hi = type == SampleType::kUInt8 ? 255 : type == SampleType::kFloat32 ? 1 : 30000;
    const Volume v = test::RandomVolume({5, 4, 6}, type, 0, hi, 6);
    std::mt19937 rng(7);
    for (Filter f : {Filter::kQuadratic, Filter::kTrilinear}) {
      for (int trial = 0; trial < 400; ++trial) {
        std::int64_t c[3];
        double p[3];
        for (int a = 0; a < 3; ++a) {
          c[a] = static_cast<std::int64_t>(rng() % static_cast<std::uint32_t>(CubeCount(f, v.dims()[a])));
          p[a] = static_cast<double>(c[a]) + CubeCentreOffset(f) + std::uniform_real_distribution<double>(-0.5, 0.5)(rng);
        }
        double h, g[3];
        FieldFromCube<double>(v, f, c, p, &h, g);
        EXPECT_NEAR(h, EvaluateFieldDirect(v, f, p[0], p[1], p[2]), 1e-12 * hi);
      }
    }
  }
}

TEST(CubeCoefficients, GradientMatchesFiniteDifferences) {
  const Volume v = test::RandomVolume({6, 6, 6}, SampleType::kFloat32, -1, 1, 8);
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> u(-0.45, 0.45);
  for (int trial = 0; trial < 300; ++trial) {
    const std::int64_t c[3] = {1 + trial % 4, 1 + (trial / 4) % 4, 2};
    const double p[3] = {static_cast<double>(c[0]) + u(rng), static_cast<double>(c[1]) + u(rng), static_cast<double>(c[2]) + u(rng)};
    double h, g[3];
    FieldFromCube<double>(v, Filter::kQuadratic, c, p, &h, g);
    const double e = 1e-6;
    for (int a = 0; a < 3; ++a) {
      double pp[3] = {p[0], p[1], p[2]}, pm[3] = {p[0], p[1], p[2]};
      pp[a] += e;
      pm[a] -= e;
      const double fd = (EvaluateFieldDirect(v, Filter::kQuadratic, pp[0], pp[1], pp[2]) -
                         EvaluateFieldDirect(v, Filter::kQuadratic, pm[0], pm[1], pm[2])) /
                        (2 * e);
      EXPECT_NEAR(g[a], fd, 1e-7);
    }
  }
}

TEST(CubeCoefficients, FieldStaysWithinSupportRange) {
  // Non-negative weights summing to one: h inside a cube lies within its 27 voxels' [min, max].
  const Volume v = test::RandomVolume({4, 4, 4}, SampleType::kUInt8, 0, 255, 10);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-0.5, 3.5);
  for (int trial = 0; trial < 2000; ++trial) {
    const double x = u(rng), y = u(rng), z = u(rng);
    const std::int64_t c[3] = {CubeOf(Filter::kQuadratic, x, 4), CubeOf(Filter::kQuadratic, y, 4), CubeOf(Filter::kQuadratic, z, 4)};
    double lo = 1e9, hi = -1e9;
    for (int k = -1; k <= 1; ++k)
      for (int j = -1; j <= 1; ++j)
        for (int i = -1; i <= 1; ++i) {
          const double s = v.AtClamped(c[0] + i, c[1] + j, c[2] + k);
          lo = std::min(lo, s), hi = std::max(hi, s);
        }
    const double h = EvaluateFieldDirect(v, Filter::kQuadratic, x, y, z);
    EXPECT_GE(h, lo - 1e-9);
    EXPECT_LE(h, hi + 1e-9);
  }
}

TEST(Filter, CornerGradientsAreTheCentralDifferencesAtTheCellCorners) {
  // The trilinear normals' one gather of 4³ samples gives exactly CentralDifference at each of
  // the cell's 8 corners, for every sample type, for every cell of the grid (whose corners'
  // neighbours are clamped at every edge).
  for (SampleType type : {SampleType::kUInt8, SampleType::kUInt16, SampleType::kInt16, SampleType::kFloat32}) {
    const double lo = type == SampleType::kInt16 ? -30000 : 0, hi = type == SampleType::kUInt8 ? 255 : 30000;
    const Volume v = test::RandomVolume({5, 4, 3}, type, lo, hi, 31);
    for (std::int64_t k = 0; k < 2; ++k)
      for (std::int64_t j = 0; j < 3; ++j)
        for (std::int64_t i = 0; i < 4; ++i) {
          std::array<double, 3> g[8];
          CornerGradients(v, i, j, k, g);
          for (int c = 0; c < 2; ++c)
            for (int b = 0; b < 2; ++b)
              for (int a = 0; a < 2; ++a) {
                const auto want = CentralDifference(v, i + a, j + b, k + c);
                for (int axis = 0; axis < 3; ++axis)
                  ASSERT_EQ(g[a + 2 * b + 4 * c][axis], want[axis])
                      << "cell " << i << "," << j << "," << k << " corner " << a << b << c;
              }
        }
  }
}

// GatherSupport gives every cube the samples its definition names: slot a + 3b + 9c holds
// P(SupportStart + (a, b, c)) − iso with each index clamped to the grid (rows past the trilinear
// filter's two are zero), rounded once from double — for the cubes of a small grid of each
// sample type, the faces' clamped ones and the interior's unclamped rows alike.
template <typename T>
void ExpectSupportsAreTheClampedSamples(Filter f, SampleType type) {
  const Volume v = test::RandomVolume({7, 6, 5}, type, type == SampleType::kInt16 ? -3000 : 0, 3000, 43);
  const double iso = 100.3;
  const auto& d = v.dims();
  const int w = SupportWidth(f);
  for (std::int64_t k = 0; k < CubeCount(f, d[2]); ++k)
    for (std::int64_t j = 0; j < CubeCount(f, d[1]); ++j)
      for (std::int64_t i = 0; i < CubeCount(f, d[0]); ++i) {
        T got[kSupport];
        GatherSupport(v, f, i, j, k, iso, got);
        for (int c = 0; c < 3; ++c)
          for (int b = 0; b < 3; ++b)
            for (int a = 0; a < 3; ++a) {
              const T want = a < w && b < w && c < w
                                 ? static_cast<T>(v.AtClamped(SupportStart(f, i) + a, SupportStart(f, j) + b, SupportStart(f, k) + c) -
                                                  iso)
                                 : T(0);
              ASSERT_EQ(got[a + 3 * b + 9 * c], want)
                  << SampleTypeName(type) << " cube " << i << "," << j << "," << k << " slot " << a + 3 * b + 9 * c;
            }
      }
}

TEST(GatherSupport, EveryCubeGetsItsClampedSamples) {
  for (Filter f : {Filter::kQuadratic, Filter::kTrilinear})
    for (SampleType type : {SampleType::kUInt8, SampleType::kUInt16, SampleType::kInt16, SampleType::kFloat32}) {
      ExpectSupportsAreTheClampedSamples<float>(f, type);
      ExpectSupportsAreTheClampedSamples<double>(f, type);
    }
}

// The renderer's 8-bit gather (a table of P − iso per byte value, and rows read without clamped
// indices away from the grid's faces, as 4-byte words where a sample follows each row) gives
// every cube's support exactly as GatherSupport does: each cube of a small grid, the faces'
// clamped ones and those whose rows end at the grid's last column included, both filters and
// precisions.
template <typename T>
void ExpectByteSupportsAreGatherSupports(Filter f) {
  const Volume v = test::RandomVolume({7, 6, 5}, SampleType::kUInt8, 0, 255, 41);
  const double iso = 100.3;
  T values[256];
  for (int b = 0; b < 256; ++b) values[b] = static_cast<T>(static_cast<double>(b) - iso);
  const auto& d = v.dims();
  for (std::int64_t k = 0; k < CubeCount(f, d[2]); ++k)
    for (std::int64_t j = 0; j < CubeCount(f, d[1]); ++j)
      for (std::int64_t i = 0; i < CubeCount(f, d[0]); ++i) {
        T bytes[kSupport], want[kSupport];
        GatherByteSupport(v, f, i, j, k, values, bytes);
        GatherSupport(v, f, i, j, k, iso, want);
        for (int a = 0; a < kSupport; ++a) ASSERT_EQ(bytes[a], want[a]) << "cube " << i << "," << j << "," << k << " slot " << a;
      }
}

TEST(GatherSupport, TheByteTableGivesEveryCubesSupport) {
  for (Filter f : {Filter::kQuadratic, Filter::kTrilinear}) {
    ExpectByteSupportsAreGatherSupports<float>(f);
    ExpectByteSupportsAreGatherSupports<double>(f);
  }
}

// The gathers into a batch's lane write each cube's support at stride kCubeLanes, exactly as the
// cube's own gathers give it, and nothing in the other lanes: every cube of a small grid (the
// faces' clamped ones included), both filters and precisions, 8-bit and 16-bit samples.
template <typename T>
void ExpectLaneSupportsAreGatherSupports(Filter f, SampleType type) {
  const Volume v = test::RandomVolume({7, 6, 5}, type, 0, 255, 43);
  const double iso = 100.3;
  T values[256];
  for (int b = 0; b < 256; ++b) values[b] = static_cast<T>(static_cast<double>(b) - iso);
  const auto& d = v.dims();
  const int lane = 5;
  for (std::int64_t k = 0; k < CubeCount(f, d[2]); ++k)
    for (std::int64_t j = 0; j < CubeCount(f, d[1]); ++j)
      for (std::int64_t i = 0; i < CubeCount(f, d[0]); ++i) {
        std::vector<T> lanes(kLanesSize, T(-7));
        if (type == SampleType::kUInt8) {
          GatherByteSupportInLane(v, f, i, j, k, values, lanes.data() + lane);
        } else {
          GatherSupportInLane(v, f, i, j, k, iso, lanes.data() + lane);
        }
        T want[kSupport];
        GatherSupport(v, f, i, j, k, iso, want);
        for (int a = 0; a < kSupport; ++a)
          for (int l = 0; l < kCubeLanes; ++l)
            ASSERT_EQ(lanes[static_cast<std::size_t>(a * kCubeLanes + l)], l == lane ? want[a] : T(-7))
                << "cube " << i << "," << j << "," << k << " slot " << a << " lane " << l;
      }
}

TEST(GatherSupport, TheLaneGathersGiveEveryCubesSupportInItsLane) {
  for (Filter f : {Filter::kQuadratic, Filter::kTrilinear})
    for (SampleType type : {SampleType::kUInt8, SampleType::kUInt16}) {
      ExpectLaneSupportsAreGatherSupports<float>(f, type);
      ExpectLaneSupportsAreGatherSupports<double>(f, type);
    }
}

}  // namespace
}  // namespace pcube
