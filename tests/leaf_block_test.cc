// A bricked leaf's cubes (core/src/leaf_block.h): their supports and control-net ranges, found
// for the whole brick at once, are exactly those of each cube on its own (GatherSupport and
// ControlNetRange), for both filters, every brick size, every sample type and both precisions,
// in bricks cut by the grid's edge.
#include <gtest/gtest.h>

#include "leaf_block.h"
#include "pcube/filter.h"
#include "test_util.h"

namespace pcube {
namespace {

template <typename T>
void CheckBricks(const Volume& v, Filter f, int edge, double iso) {
  const auto& d = v.dims();
  const std::int64_t cubes[3] = {CubeCount(f, d[0]), CubeCount(f, d[1]), CubeCount(f, d[2])};
  LeafBlock<T> block;
  const auto kernel = MakeScalarKernel<T>();
  for (std::int64_t z = 0; z * edge < cubes[2]; ++z)
    for (std::int64_t y = 0; y * edge < cubes[1]; ++y)
      for (std::int64_t x = 0; x * edge < cubes[0]; ++x) {
        block.Fill(v, f, *kernel, x * edge, y * edge, z * edge, edge, iso);
        for (int k = 0; k < edge && z * edge + k < cubes[2]; ++k)
          for (int j = 0; j < edge && y * edge + j < cubes[1]; ++j)
            for (int i = 0; i < edge && x * edge + i < cubes[0]; ++i) {
              T own[kSupport], from_block[kSupport], lo, hi;
              GatherSupport(v, f, x * edge + i, y * edge + j, z * edge + k, iso, own);
              ControlNetRange(f, own, &lo, &hi);
              block.Support(i, j, k, from_block);
              for (int s = 0; s < kSupport; ++s) ASSERT_EQ(own[s], from_block[s]) << "slot " << s;
              // Equal as numbers (a zero's sign may differ: ControlNetRange adds a zero-weighted product).
              ASSERT_TRUE(block.lo(i, j, k) == lo && block.hi(i, j, k) == hi)
                  << FilterName(f) << " edge " << edge << " cube " << x * edge + i << "," << y * edge + j << "," << z * edge + k
                  << ": " << block.lo(i, j, k) << ".." << block.hi(i, j, k) << " against " << lo << ".." << hi;
            }
      }
}

TEST(LeafBlock, BricksGiveEachCubeItsOwnSupportAndNetRange) {
  std::uint32_t seed = 400;
  for (Filter f : {Filter::kQuadratic, Filter::kTrilinear})
    for (int edge : {2, 4, 8}) {
      // Grids that are not multiples of the brick (edge bricks cut), one of them thinner than a brick.
      const Volume u8 = test::RandomVolume({11, 9, 7}, SampleType::kUInt8, 0, 255, seed++);
      const Volume u16 = test::RandomVolume({10, 3, 13}, SampleType::kUInt16, 0, 65535, seed++);
      const Volume f32 = test::RandomVolume({9, 10, 6}, SampleType::kFloat32, -5, 5, seed++);
      CheckBricks<float>(u8, f, edge, 100.5);
      CheckBricks<double>(u8, f, edge, 100.5);
      CheckBricks<float>(u16, f, edge, 3e4);
      CheckBricks<float>(f32, f, edge, 0.3);
      CheckBricks<double>(f32, f, edge, 0.3);
    }
}

}  // namespace
}  // namespace pcube
