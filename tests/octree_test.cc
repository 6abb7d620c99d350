// Min-max octree (§4.3): bounds are conservative at every level, for every type and filter.
#include <gtest/gtest.h>

#include <random>

#include "pcube/filter.h"
#include "pcube/octree.h"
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

TEST(MinMaxOctree, IntegerBoundsAreExactAndLevelsCoverTheGrid) {
  Volume v({10, 3, 1}, SampleType::kUInt16, {1, 1, 1});
  v.Set(4, 1, 0, 4000);
  const MinMaxOctree octree(v, Filter::kQuadratic);
  double lo, hi;
  octree.Bounds(0, 3, 0, 0, &lo, &hi);  // cube 3's support holds voxel 4
  EXPECT_EQ(lo, 0);
  EXPECT_EQ(hi, 4000);
  octree.Bounds(0, 6, 0, 0, &lo, &hi);  // cube 6's support (5..7) does not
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
