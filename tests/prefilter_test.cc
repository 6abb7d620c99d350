// Interpolating quadratic spline (pcube/prefilter.h): the prefiltered field passes through every
// sample, reproduces quadratic polynomials away from the border, stays C1, and the octree over
// the coefficients still bounds the field.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "pcube/filter.h"
#include "pcube/kernel.h"
#include "pcube/internal/octree.h"
#include "pcube/prefilter.h"
#include "pcube/internal/kernel_reference.h"
#include "test_util.h"

namespace pcube {
namespace {

TEST(Prefilter, ReproducesEverySampleAtVoxelCentres) {
  for (SampleType type : {SampleType::kUInt8, SampleType::kUInt16, SampleType::kInt16, SampleType::kFloat32}) {
    const double hi = type == SampleType::kUInt8 ? 255 : type == SampleType::kFloat32 ? 1 : 30000;
    const Volume v = test::RandomVolume({9, 7, 8}, type, 0, hi, 100);
    const Volume c = PrefilterQuadratic(v);
    ASSERT_EQ(c.type(), SampleType::kFloat32);
    ASSERT_EQ(c.dims(), v.dims());
    for (int k = 0; k < 8; ++k)
      for (int j = 0; j < 7; ++j)
        for (int i = 0; i < 9; ++i) {
          const double p = v.At(i, j, k), h = EvaluateFieldDirect(c, Filter::kQuadratic, i, j, k);
          EXPECT_NEAR(h, p, 1e-5 * std::max(1.0, std::fabs(p)) + 1e-5 * hi) << i << "," << j << "," << k;
        }
  }
}

TEST(Prefilter, ReproducesQuadraticPolynomialsAwayFromTheBorder) {
  // q(x,y,z) = 0.3x² - 0.2xy + 0.1z² + y - 2: the interpolating quadratic spline of its samples
  // is q itself; the clamped boundary's influence decays as |√8 - 3|^d ≈ 0.17^d, so at 8 voxels
  // from the border it is below 1e-6 of the values.
  const int n = 24;
  Volume v({n, n, n}, SampleType::kFloat32, {1, 1, 1});
  auto q = [](double x, double y, double z) { return 0.3 * x * x - 0.2 * x * y + 0.1 * z * z + y - 2; };
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) v.Set(i, j, k, q(i, j, k));
  const Volume c = PrefilterQuadratic(v);
  std::mt19937 rng(101);
  std::uniform_real_distribution<double> u(8, n - 9);
  for (int trial = 0; trial < 500; ++trial) {
    const double x = u(rng), y = u(rng), z = u(rng);
    EXPECT_NEAR(EvaluateFieldDirect(c, Filter::kQuadratic, x, y, z), q(x, y, z), 1e-4) << x << "," << y << "," << z;
  }
}

TEST(Prefilter, StaysC1AcrossCubeFaces) {
  const Volume c = PrefilterQuadratic(test::RandomVolume({7, 6, 5}, SampleType::kUInt16, 0, 65535, 102));
  std::mt19937 rng(103);
  std::uniform_real_distribution<double> u(-0.5, 0.5);
  for (int trial = 0; trial < 300; ++trial) {
    const std::int64_t a[3] = {1 + trial % 4, 1 + trial % 3, 1 + trial % 2};
    const int axis = trial % 3;
    std::int64_t b[3] = {a[0], a[1], a[2]};
    b[axis] += 1;
    double p[3] = {static_cast<double>(a[0]) + u(rng), static_cast<double>(a[1]) + u(rng), static_cast<double>(a[2]) + u(rng)};
    p[axis] = static_cast<double>(a[axis]) + 0.5;
    double ga[3], gb[3], sa[kSupport], sb[kSupport], pa[kSupport], pb[kSupport];
    GatherSupport(c, Filter::kQuadratic, a[0], a[1], a[2], 0.0, pa);
    GatherSupport(c, Filter::kQuadratic, b[0], b[1], b[2], 0.0, pb);
    CubeCoefficientsRef(Filter::kQuadratic, pa, sa);
    CubeCoefficientsRef(Filter::kQuadratic, pb, sb);
    double la[3], lb[3];
    for (int i = 0; i < 3; ++i) la[i] = p[i] - static_cast<double>(a[i]), lb[i] = p[i] - static_cast<double>(b[i]);
    GradientRef(sa, la, ga);
    GradientRef(sb, lb, gb);
    EXPECT_NEAR(EvaluateRef(sa, la), EvaluateRef(sb, lb), 1e-6 * 65535);
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(ga[i], gb[i], 1e-6 * 65535);
  }
}

TEST(Prefilter, OctreeOverTheCoefficientsBoundsTheField) {
  // The coefficients overshoot the samples' range; bounds taken over the coefficients (what the
  // renderer builds from the prefiltered volume) still enclose the field everywhere.
  const Volume v = test::RandomVolume({9, 8, 7}, SampleType::kUInt8, 0, 255, 104);
  const Volume c = PrefilterQuadratic(v);
  const VolumeStats sv = ComputeStats(v), sc = ComputeStats(c);
  EXPECT_LT(sc.min, sv.min);  // overshoot below
  EXPECT_GT(sc.max, sv.max);  // and above
  for (int leaf : {1, 4}) {
    const MinMaxOctree octree(c, Filter::kQuadratic, leaf);
    std::mt19937 rng(105);
    std::uniform_real_distribution<double> u(-0.5, 0.5);
    for (std::int64_t k = 0; k < 7; ++k)
      for (std::int64_t j = 0; j < 8; ++j)
        for (std::int64_t i = 0; i < 9; ++i)
          for (int s = 0; s < 4; ++s) {
            const double h = EvaluateFieldDirect(c, Filter::kQuadratic, static_cast<double>(i) + u(rng),
                                                 static_cast<double>(j) + u(rng), static_cast<double>(k) + u(rng));
            for (int level = 0; level < octree.levels(); ++level) {
              double lo, hi;
              octree.Bounds(level, (i / leaf) >> level, (j / leaf) >> level, (k / leaf) >> level, &lo, &hi);
              ASSERT_LE(lo, h + 1e-3);
              ASSERT_GE(hi, h - 1e-3);
            }
          }
  }
}

}  // namespace
}  // namespace pcube
