// Min-max octree (§4.3): bounds are conservative at every level, for every type and filter.
#include <gtest/gtest.h>

#include <random>

#include "pcube/filter.h"
#include "pcube/kernel_registry.h"
#include "pcube/internal/kernel_reference.h"
#include "pcube/internal/octree.h"
#include "test_util.h"

namespace pcube {
namespace {

// Checks that the field at random points of every cube lies inside the bounds of the cube's leaf
// and of all its ancestors: culling by [lo, hi] can never drop a cube that holds the isovalue.
void CheckBounds(const Volume& v, Filter f, std::uint32_t seed, int leaf_edge = 1) {
  const MinMaxOctree octree(v, f, leaf_edge);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-0.5, 0.5);
  const auto& d = v.dims();
  for (std::int64_t k = 0; k < CubeCount(f, d[2]); ++k)
    for (std::int64_t j = 0; j < CubeCount(f, d[1]); ++j)
      for (std::int64_t i = 0; i < CubeCount(f, d[0]); ++i) {
        for (int s = 0; s < 6; ++s) {
          const double off = CubeCentreOffset(f);
          // Corners and faces included: u = ±½ with probability.
          const double c[3] = {static_cast<double>(i) + off, static_cast<double>(j) + off, static_cast<double>(k) + off};
          double p[3] = {c[0] + u(rng), c[1] + u(rng), c[2] + u(rng)};
          if (s == 0) p[0] = c[0] - 0.5, p[1] = c[1] + 0.5, p[2] = c[2] - 0.5;
          const double h = EvaluateFieldDirect(v, f, p[0], p[1], p[2]);
          for (int level = 0; level < octree.levels(); ++level) {
            double lo, hi;
            const std::int64_t e = leaf_edge;
            octree.Bounds(level, (i / e) >> level, (j / e) >> level, (k / e) >> level, &lo, &hi);
            ASSERT_LE(lo, h + 1e-9 * std::max(1.0, std::fabs(h))) << "level " << level << " cube " << i << "," << j << "," << k;
            ASSERT_GE(hi, h - 1e-9 * std::max(1.0, std::fabs(h))) << "level " << level << " cube " << i << "," << j << "," << k;
          }
        }
      }
}

TEST(MinMaxOctree, BoundsNeverExcludeTheFieldOnRandomVolumes) {
  std::uint32_t seed = 30;
  for (Filter f : {Filter::kQuadratic, Filter::kTrilinear}) {
    CheckBounds(test::RandomVolume({9, 7, 5}, SampleType::kUInt8, 0, 255, seed), f, seed + 1);
    CheckBounds(test::RandomVolume({5, 8, 6}, SampleType::kUInt16, 0, 65535, seed + 2), f, seed + 3);
    CheckBounds(test::RandomVolume({6, 6, 7}, SampleType::kInt16, -32768, 32767, seed + 4), f, seed + 5);
    // Float: codes are rounded outward, never inward.
    CheckBounds(test::RandomVolume({7, 5, 6}, SampleType::kFloat32, -1e3, 2e4, seed + 6), f, seed + 7);
    CheckBounds(test::RandomVolume({4, 4, 4}, SampleType::kFloat32, 0.1, 0.1000001, seed + 8), f, seed + 9);
    seed += 10;
  }
}

TEST(MinMaxOctree, ByteCodesAreTheSixteenBitCodes) {
  // Integer samples spanning ≤ 255 keep their codes as bytes. The same samples as 16-bit ones with
  // one more value at the far corner (span 256: 16-bit codes, the same offset and scale) give
  // every leaf away from that corner the same codes, in twice the storage.
  const Volume v8 = test::RandomVolume({21, 18, 15}, SampleType::kUInt8, 0, 255, 44);
  Volume v16(v8.dims(), SampleType::kUInt16, v8.spacing());
  const auto& d = v8.dims();
  for (std::int64_t k = 0; k < d[2]; ++k)
    for (std::int64_t j = 0; j < d[1]; ++j)
      for (std::int64_t i = 0; i < d[0]; ++i) v16.Set(i, j, k, v8.At(i, j, k));
  v16.Set(d[0] - 1, d[1] - 1, d[2] - 1, 256);
  for (Filter f : {Filter::kQuadratic, Filter::kTrilinear})
    for (int leaf : {1, 4}) {
      const MinMaxOctree bytes(v8, f, leaf), wide(v16, f, leaf);
      ASSERT_EQ(bytes.sample_min(), wide.sample_min());
      EXPECT_TRUE(bytes.byte_codes());
      EXPECT_FALSE(wide.byte_codes());
      EXPECT_LT(bytes.bytes(), wide.bytes());
      if (leaf == 1) {
        EXPECT_LT(static_cast<double>(bytes.bytes()), 0.55 * static_cast<double>(wide.bytes()));
      }
      const auto& n = bytes.LevelDims(0);
      std::int64_t compared = 0;
      for (std::int64_t z = 0; z < n[2]; ++z)
        for (std::int64_t y = 0; y < n[1]; ++y)
          for (std::int64_t x = 0; x < n[0]; ++x) {
            // Leaves holding a cube whose support may reach the corner sample are left out.
            const std::int64_t c[3] = {x, y, z};
            bool near_corner = true;
            for (int a = 0; a < 3; ++a) near_corner &= (c[a] + 1) * leaf > CubeCount(f, d[a]) - 3;
            if (near_corner) continue;
            std::uint32_t lo, hi, wlo, whi;
            bytes.Codes(0, x, y, z, &lo, &hi);
            wide.Codes(0, x, y, z, &wlo, &whi);
            ASSERT_EQ(lo, wlo) << "leaf " << x << "," << y << "," << z;
            ASSERT_EQ(hi, whi) << "leaf " << x << "," << y << "," << z;
            ++compared;
          }
      EXPECT_GT(compared, n[0] * n[1] * n[2] / 2);
    }
}

TEST(MinMaxOctree, BrickedLeavesBoundEveryCubeTheyHold) {
  // Leaves of 2³, 4³ and 8³ cubes (grids not multiples of the brick, so edge bricks are cut).
  std::uint32_t seed = 70;
  for (Filter f : {Filter::kQuadratic, Filter::kTrilinear}) {
    for (int leaf : {2, 4, 8}) {
      CheckBounds(test::RandomVolume({11, 9, 7}, SampleType::kUInt16, 0, 65535, seed), f, seed + 1, leaf);
      CheckBounds(test::RandomVolume({10, 6, 13}, SampleType::kFloat32, -5, 5, seed + 2), f, seed + 3, leaf);
      seed += 4;
    }
  }
  // And a leaf of 4³ cubes takes 1/64 of the leaf storage.
  const Volume v = test::RandomVolume({64, 64, 64}, SampleType::kUInt8, 0, 255, 80);
  EXPECT_LT(MinMaxOctree(v, Filter::kQuadratic, 4).bytes() * 40, MinMaxOctree(v, Filter::kQuadratic, 1).bytes());
  EXPECT_LT(MinMaxOctree(v, Filter::kQuadratic, 4).bytes(), v.byte_size() / 10);
}

TEST(MinMaxOctree, BrickBoundsAreTheSameWithEveryKernel) {
  // The leaves' bounds come from the kernel's BrickNetRanges when the octree is given kernels
  // (Renderer::Render gives its own) — bricked leaves, and one-cube leaves of integer samples
  // (found 8³ cubes at a time): every compiled target must give the scalar reference's codes,
  // at every level, for integer (float kernels) and float32 samples (double kernels).
  std::uint32_t seed = 90;
  for (SampleType type : {SampleType::kUInt16, SampleType::kFloat32}) {
    const Volume v = test::RandomVolume({19, 12, 10}, type, type == SampleType::kFloat32 ? -3 : 0,
                                        type == SampleType::kFloat32 ? 3 : 4000, seed++);
    for (Filter f : {Filter::kQuadratic, Filter::kTrilinear})
      for (int leaf : {1, 2, 4, 8}) {
        const MinMaxOctree reference(v, f, leaf);
        for (const KernelTarget& t : KernelTargets()) {
          if (!t.supported) continue;
          const std::string& name = t.name;
          const Kernels kernels = MakeKernels(name).value();
          const MinMaxOctree octree(v, f, leaf, &kernels);
          ASSERT_EQ(octree.levels(), reference.levels());
          for (int level = 0; level < octree.levels(); ++level) {
            const auto d = octree.LevelDims(level);
            for (std::int64_t k = 0; k < d[2]; ++k)
              for (std::int64_t j = 0; j < d[1]; ++j)
                for (std::int64_t i = 0; i < d[0]; ++i) {
                  std::uint32_t lo, hi, rlo, rhi;
                  octree.Codes(level, i, j, k, &lo, &hi);
                  reference.Codes(level, i, j, k, &rlo, &rhi);
                  ASSERT_EQ(lo, rlo) << name << " leaf " << leaf << " level " << level;
                  ASSERT_EQ(hi, rhi) << name << " leaf " << leaf << " level " << level;
                }
          }
        }
      }
  }
}

// fn(i, j, k, lo, hi) for every cube's leaf bound (one-cube leaves).
template <class F>
void ForEachLeafBound(const MinMaxOctree& octree, const F& fn) {
  const auto dims = octree.LevelDims(0);
  for (std::int64_t k = 0; k < dims[2]; ++k)
    for (std::int64_t j = 0; j < dims[1]; ++j)
      for (std::int64_t i = 0; i < dims[0]; ++i) {
        double lo, hi;
        octree.Bounds(0, i, j, k, &lo, &hi);
        fn(i, j, k, lo, hi);
      }
}

TEST(MinMaxOctree, ControlNetBoundsAreTightAtTheCubeCorners) {
  // The leaf bound is the range of the cube's Bézier net: conservative (checked above on random
  // volumes) and reached at some corner of the cube, where the patch meets its net — so no
  // tighter per-cube interval bound exists for the maximum or minimum attained at corners. On
  // random data the net's range is also strictly inside the support's range for most cubes.
  const Volume v = test::RandomVolume({8, 7, 6}, SampleType::kUInt16, 0, 65535, 91);
  const MinMaxOctree octree(v, Filter::kQuadratic);
  int tighter = 0, cubes = 0;
  ForEachLeafBound(octree, [&](std::int64_t i, std::int64_t j, std::int64_t k, double lo, double hi) {
    double smin = 1e300, smax = -1e300, cmin = 1e300, cmax = -1e300;
    for (int c = -1; c <= 1; ++c)
      for (int b = -1; b <= 1; ++b)
        for (int a = -1; a <= 1; ++a) {
          const double s = v.AtClamped(i + a, j + b, k + c);
          smin = std::min(smin, s), smax = std::max(smax, s);
        }
    for (int c = 0; c < 8; ++c) {  // the field at the 8 corners lies inside the bound
      const double h = EvaluateFieldDirect(v, Filter::kQuadratic, double(i) + ((c & 1) ? 0.5 : -0.5),
                                           double(j) + ((c & 2) ? 0.5 : -0.5), double(k) + ((c & 4) ? 0.5 : -0.5));
      cmin = std::min(cmin, h), cmax = std::max(cmax, h);
    }
    EXPECT_LE(lo, cmin + 1e-9);
    EXPECT_GE(hi, cmax - 1e-9);
    EXPECT_GE(lo, smin);
    EXPECT_LE(hi, smax);
    tighter += hi < smax || lo > smin;
    ++cubes;
  });
  EXPECT_GT(tighter, cubes * 9 / 10);
}

TEST(MinMaxOctree, HalvedNetsAreTighterThanTheNetAndStillHoldTheField) {
  // The leaves bound each cube by the nets of its eight half-size sub-cubes (filter.h,
  // kHalvedNet): inside the range of the cube's own 27-point net, strictly inside it for many
  // cubes of random data, and never excluding the field (9³ points per cube, double).
  const Volume v = test::RandomVolume({9, 8, 7}, SampleType::kUInt16, 0, 65535, 93);
  const MinMaxOctree octree(v, Filter::kQuadratic);
  int tighter = 0, cubes = 0;
  ForEachLeafBound(octree, [&](std::int64_t i, std::int64_t j, std::int64_t k, double lo, double hi) {
    // The 27-point net, from its definition: ((P(c-1)+P(c))/2, P(c), (P(c)+P(c+1))/2) per axis.
    double nlo = 1e300, nhi = -1e300;
    const double wt[3][3] = {{0.5, 0.5, 0}, {0, 1, 0}, {0, 0.5, 0.5}};
    for (int qz = 0; qz < 3; ++qz)
      for (int qy = 0; qy < 3; ++qy)
        for (int qx = 0; qx < 3; ++qx) {
          double p = 0;
          for (int c = 0; c < 3; ++c)
            for (int b = 0; b < 3; ++b)
              for (int a = 0; a < 3; ++a) p += wt[qx][a] * wt[qy][b] * wt[qz][c] * v.AtClamped(i + a - 1, j + b - 1, k + c - 1);
          nlo = std::min(nlo, p), nhi = std::max(nhi, p);
        }
    EXPECT_GE(lo, std::floor(nlo));
    EXPECT_LE(hi, std::ceil(nhi));
    tighter += hi < std::floor(nhi) || lo > std::ceil(nlo);
    ++cubes;
    for (int c = 0; c <= 8; ++c)
      for (int b = 0; b <= 8; ++b)
        for (int a = 0; a <= 8; ++a) {
          const double h = EvaluateFieldDirect(v, Filter::kQuadratic, double(i) - 0.5 + a / 8.0, double(j) - 0.5 + b / 8.0,
                                               double(k) - 0.5 + c / 8.0);
          EXPECT_GE(h, lo - 1e-6) << i << "," << j << "," << k;
          EXPECT_LE(h, hi + 1e-6) << i << "," << j << "," << k;
        }
  });
  EXPECT_GT(tighter, cubes / 2);
}

TEST(MinMaxOctree, LeafBoundsEqualTheControlNetOfEachSupport) {
  // The octree computes the nets 8³ cubes at a time (integer samples) or row by row (float32);
  // ControlNetRange (filter.h) from a gathered support. Both must give every leaf the same
  // codes, for both filters and every sample type (the 11×10×9 grid spans two 8³ blocks per axis, the second cut).
  std::uint32_t seed = 120;
  for (Filter f : {Filter::kQuadratic, Filter::kTrilinear}) {
    for (SampleType t : {SampleType::kUInt8, SampleType::kUInt16, SampleType::kInt16, SampleType::kFloat32}) {
      const Volume v = test::RandomVolume({11, 10, 9}, t, t == SampleType::kInt16 ? -3000 : 0, 3000, seed++);
      const MinMaxOctree octree(v, f);
      for (std::int64_t k = 0; k < CubeCount(f, 9); ++k)
        for (std::int64_t j = 0; j < CubeCount(f, 10); ++j)
          for (std::int64_t i = 0; i < CubeCount(f, 11); ++i) {
            double support[kSupport], lo, hi;
            GatherSupport(v, f, i, j, k, 0.0, support);
            ControlNetRange(f, support, &lo, &hi);
            std::uint32_t clo, chi;
            octree.Codes(0, i, j, k, &clo, &chi);
            EXPECT_EQ(clo, octree.LowCode(lo)) << i << "," << j << "," << k;
            EXPECT_EQ(chi, octree.HighCode(hi)) << i << "," << j << "," << k;
          }
    }
  }
}

TEST(MinMaxOctree, IntegerBoundsAreExactAndLevelsCoverTheGrid) {
  Volume v({10, 3, 1}, SampleType::kUInt16, {1, 1, 1});
  v.Set(4, 1, 0, 4000);
  const MinMaxOctree octree(v, Filter::kQuadratic);
  double lo, hi;
  // Cube 3's support holds voxel (4, 1, 0) diagonally: its control net's largest point is
  // (P3 + P4)/2 along x times (P0 + P1)/2 along y, 4000/4 = 1000 — which is also the field's
  // value at the cube's corner (3.5, 0.5, z): the bound is exact. The paper's support bound
  // would say 4000.
  octree.Bounds(0, 3, 0, 0, &lo, &hi);
  EXPECT_EQ(lo, 0);
  EXPECT_EQ(hi, 1000);
  EXPECT_DOUBLE_EQ(EvaluateFieldDirect(v, Filter::kQuadratic, 3.5, 0.5, 0.0), 1000.0);
  // The voxel's own cube: the 27-point net holds P4 itself (4000); the halved net's largest
  // point is the patch at the cube's middle, (6/8)² · 4000 = 2250 (z is one clamped slice):
  // the field's maximum there, so this bound is exact too.
  octree.Bounds(0, 4, 1, 0, &lo, &hi);
  EXPECT_EQ(hi, 2250);
  EXPECT_DOUBLE_EQ(EvaluateFieldDirect(v, Filter::kQuadratic, 4.0, 1.0, 0.0), 2250.0);
  octree.Bounds(0, 6, 0, 0, &lo, &hi);  // cube 6's support (5..7) does not hold it
  EXPECT_EQ(hi, 0);
  EXPECT_EQ(octree.LevelDims(0)[0], 10);
  EXPECT_EQ(octree.LevelDims(octree.levels() - 1), (std::array<std::int64_t, 3>{1, 1, 1}));
  // 4 bytes per node: level sizes 10·3·1, 5·2·1, 3·1·1, 2·1·1, 1.
  EXPECT_GE(octree.bytes(), 4u * (30 + 10 + 3 + 2 + 1));
  const MinMaxOctree tri(v, Filter::kTrilinear);
  EXPECT_EQ(tri.LevelDims(0)[0], 9);
  EXPECT_EQ(tri.LevelDims(0)[2], 0);  // a single slice has no trilinear cells
}

}  // namespace
}  // namespace pcube

namespace pcube {
namespace {

TEST(MinMaxOctree, CodesOfExtremeValuesStayInTheirRangeAndReturn) {
  // A double code above 2^53 does not change when decremented: the search for the isovalue's
  // code spun forever for isovalues like 1e12 on 8-bit data or 1e300 on float data.
  const Volume u8 = test::RandomVolume({5, 4, 3}, SampleType::kUInt8, 0, 255, 7);
  const Volume f32 = test::RandomVolume({5, 4, 3}, SampleType::kFloat32, -1, 1, 8);
  for (const Volume* v : {&u8, &f32}) {
    const MinMaxOctree octree(*v, Filter::kQuadratic);
    ASSERT_TRUE(octree.samples_finite());
    for (double iso : {1e12, 1e16, 1e300, 1.7976931348623157e308}) EXPECT_EQ(octree.IsoCode(iso), 65536u) << iso;
    for (double iso : {-1e12, -1e300, -1.7976931348623157e308}) EXPECT_EQ(octree.IsoCode(iso), 0u) << iso;
    EXPECT_EQ(octree.IsoCode(std::nan("")), 0u);
    EXPECT_EQ(octree.LowCode(1e300), 65535);
    EXPECT_EQ(octree.HighCode(-1e300), 0);
    EXPECT_EQ(octree.HighCode(1e300), 65535);
    EXPECT_EQ(octree.LowCode(-1e300), 0);
    // Inside the range the codes still meet their contract.
    const double mid = 0.5 * (octree.sample_min() + octree.sample_max());
    EXPECT_GE(octree.CodeValue(octree.IsoCode(mid)), mid);
    EXPECT_LT(octree.CodeValue(octree.IsoCode(mid) - 1), mid);
  }
  Volume nan({2, 2, 2}, SampleType::kFloat32, {1, 1, 1});
  nan.Set(1, 1, 1, std::nan(""));
  EXPECT_FALSE(MinMaxOctree(nan, Filter::kQuadratic).samples_finite());
}

TEST(MinMaxOctree, CodesMeetTheirContractsAtEveryCodeBoundary) {
  // value(c) = offset + scale·c. LowCode(x) is the largest code with value ≤ x, HighCode(x) the
  // smallest with value ≥ x, IsoCode(x) the smallest with value ≥ x (65536 above them all) — also
  // one ulp either side of each code's value, where the quotient (x − offset)/scale rounds onto
  // the neighbouring integer and only the correction loops get the code right.
  const Volume f32 = test::RandomVolume({5, 4, 3}, SampleType::kFloat32, -0.7, 0.9, 11);
  const Volume u16 = test::RandomVolume({5, 4, 3}, SampleType::kUInt16, 3, 65000, 12);
  for (const Volume* v : {&f32, &u16}) {
    const MinMaxOctree octree(*v, Filter::kQuadratic);
    int checked = 0;
    for (std::uint32_t k = 1; k < 65535; k += (v == &u16 ? 1 : 3)) {
      const double value = octree.CodeValue(k);
      for (double x : {value, std::nextafter(value, -1e300), std::nextafter(value, 1e300)}) {
        if (x < octree.CodeValue(0) || x > octree.CodeValue(65535)) continue;
        const std::uint16_t lo = octree.LowCode(x), hi = octree.HighCode(x);
        const std::uint32_t iso = octree.IsoCode(x);
        ASSERT_LE(octree.CodeValue(lo), x) << k;
        if (lo < 65535) {
          ASSERT_GT(octree.CodeValue(lo + 1u), x) << k;
        }
        ASSERT_GE(octree.CodeValue(hi), x) << k;
        if (hi > 0) {
          ASSERT_LT(octree.CodeValue(hi - 1u), x) << k;
        }
        ASSERT_GE(octree.CodeValue(iso), x) << k;
        if (iso > 0) {
          ASSERT_LT(octree.CodeValue(iso - 1), x) << k;
        }
        ++checked;
      }
    }
    EXPECT_GT(checked, 50000);
  }
}

// The test presets build with PCUBE_DCHECKS: an invariant broken inside core stops the program
// with the condition named, instead of reading past a buffer.
#if defined(PCUBE_DCHECKS)
TEST(DebugChecks, ABrickOfAnUnsupportedEdgeStopsTheReference) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  std::vector<float> samples(5 * 5 * 5, 1.0f), scratch(BrickScratchSize(8)), lo(27), hi(27);
  EXPECT_DEATH(BrickNetRangesRef<float>(Filter::kQuadratic, 3, samples.data(), nullptr, scratch.data(), lo.data(), hi.data()),
               "PCUBE_DCHECK\\(edge == 2");
}
#endif

}  // namespace
}  // namespace pcube
