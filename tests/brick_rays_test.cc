// A brick's pending pixels decided together (core/src/brick_rays.h, FrameWalk::ProcessBrickPixels):
// each pixel's word holds every cube of the brick its ray crosses and none it passes far from,
// for views along, between and off the axes, either sign, and unequal spacings; and frames
// walked that way are bitwise those of the cube by cube walk, with the same pairs, cubes and
// batches.
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "brick_rays.h"
#include "pair_segment.h"
#include "pcube/io.h"
#include "pcube/kernel_registry.h"
#include "pcube/render.h"
#include "pcube/internal/synthetic.h"
#include "test_util.h"

namespace pcube {
namespace {

int MirroredBit(int i, int j, int k, const int flip[3]) {
  const int c[3] = {i, j, k};
  int m[3];
  for (int a = 0; a < 3; ++a) m[a] = flip[a] ? 3 - c[a] : c[a];
  return m[0] + 4 * (m[1] + 4 * m[2]);
}

TEST(BrickRays, MirroringMovesEachCubeToItsMirrorAndBack) {
  for (int f = 0; f < 8; ++f) {
    const int flip[3] = {f & 1, (f >> 1) & 1, f >> 2};
    for (int w = 0; w < 64; ++w) {
      const std::uint64_t bit = std::uint64_t{1} << w;
      const std::uint64_t mirrored = MirrorBrickBits(bit, flip);
      EXPECT_EQ(mirrored, std::uint64_t{1} << MirroredBit(w & 3, (w >> 2) & 3, w >> 4, flip)) << f << " " << w;
      EXPECT_EQ(MirrorBrickBits(mirrored, flip), bit);
    }
  }
  EXPECT_EQ(std::popcount(BrickBox(4, 4, 4)), 64);
  EXPECT_EQ(BrickBox(1, 2, 3), 0x0000001100110011ull);  // i = 0, j < 2, k < 3
  EXPECT_EQ(std::popcount(BrickBox(3, 1, 2)), 6);
}

TEST(BrickRays, RowsAndTheirCubesConvertBothWays) {
  std::mt19937_64 rng(11);
  for (int n = 0; n < 2000; ++n) {
    // Sparse and dense words: a few cubes, or most of them.
    std::uint64_t cubes = rng() & rng() & rng();
    if (n % 2 == 1) cubes = ~cubes;
    std::uint32_t rows = 0;
    for (int w = 0; w < 64; ++w)
      if ((cubes >> w) & 1) rows |= 1u << (w / 4);  // cube i + 4·(j + 4·k) lies in row j + 4·k
    EXPECT_EQ(RowsOfCubes(cubes), rows) << std::hex << cubes;
    std::uint64_t row_cubes = 0;
    for (int r = 0; r < 16; ++r)
      if ((rows >> r) & 1) row_cubes |= std::uint64_t{0xF} << (4 * r);
    EXPECT_EQ(CubesOfRows(rows), row_cubes) << std::hex << rows;
    EXPECT_EQ(CubesOfRows(rows | 0xFFFF0000u), row_cubes);  // bits above the 16 rows are ignored
  }
}

TEST(BrickRays, EachPixelsWordHoldsTheCubesItsRayCrosses) {
  const std::array<std::int64_t, 3> dims{40, 40, 40};
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> where(8, 30), offset(-5, 7);
  int crossed = 0, near = 0, checked = 0;
  const Vec3 dirs[] = {{0, 1, 0}, {1, 0, 0},      {0, 0, -1},       {0, -1, 0},   {-1, -1, -1},
                       {1, 1, 0}, {0.3, 1, -0.4}, {-0.7, 0.2, 0.5}, {1e-4, 1, 0}, {0.5, -1e-3, 1}};
  for (const std::array<double, 3>& spacing : {std::array<double, 3>{1, 1, 1}, std::array<double, 3>{1, 1, 2.5}})
    for (const Vec3& dir : dirs) {
      CameraParams cam;
      cam.dir = dir;
      cam.up = std::fabs(dir[2]) > 0.9 ? Vec3{0, 1, 0} : Vec3{0, 0, 1};
      cam.width = cam.height = 96;
      const View view = MakeView(dims, spacing, "bricks", cam).value();
      const OrthographicRays rays(view);
      const int flip[3] = {view.dir[0] < 0, view.dir[1] < 0, view.dir[2] < 0};
      const BrickRayTables tables(view.du.data(), view.dv.data(), view.dir.data(), flip);
      for (int trial = 0; trial < 40; ++trial) {
        double a0, b0, t0;
        view.Project({where(rng), where(rng), where(rng)}, &a0, &b0, &t0);
        const BrickRayTables::Brick brick(tables, a0, b0, flip);
        for (int sample = 0; sample < 60; ++sample) {
          const int px = static_cast<int>(std::floor(a0 + offset(rng))), py = static_cast<int>(std::floor(b0 + offset(rng)));
          const std::uint64_t word = brick.Cubes(px, py);
          for (int k = 0; k < 4; ++k)
            for (int j = 0; j < 4; ++j)
              for (int i = 0; i < 4; ++i) {
                double q[3];
                const int c[3] = {i, j, k};
                for (int a = 0; a < 3; ++a) q[a] = (px - a0) * view.du[a] + (py - b0) * view.dv[a] - c[a];
                double s0, s1;
                const bool in = CubeIntervalInverse(q, rays.inv_dir, &s0, &s1);
                static constexpr double kWide[3] = {0.55, 0.55, 0.55};
                const bool close = BoxIntervalInverse(q, rays.inv_dir, kWide, &s0, &s1);
                const bool set = (word >> MirroredBit(i, j, k, flip)) & 1;
                ++checked;
                if (in) {
                  ++crossed;
                  ASSERT_TRUE(set) << "pixel " << px << "," << py << " cube " << i << j << k << " dir " << dir[0] << "," << dir[1]
                                   << "," << dir[2] << " spacing z " << spacing[2];
                }
                if (set) {
                  near += !in;
                  ASSERT_TRUE(close) << "pixel " << px << "," << py << " cube " << i << j << k << " dir " << dir[0] << "," << dir[1]
                                     << "," << dir[2];
                }
              }
        }
      }
    }
  EXPECT_GT(crossed, checked / 100);  // the pixels around a brick meet many of its cubes
  EXPECT_LT(near, crossed / 4);       // and the words are not much wider than the crossings
}

// The brick walk's frame against the cube by cube walk's (ExperimentalOptions::brick_pixels), for
// every crossing stage: bitwise the same image and AOVs, pairs, relevant rays, cubes with an S and
// pairs discarded (the same batches; pairs decided by the Bernstein bound too); only the footprint
// tests' counters differ, which shows the brick walk ran.
TEST(BrickRays, FramesAreTheCubeByCubeWalksBitwise) {
  struct Scene {
    const char* volume;
    double iso;
    Vec3 dir;
    int size;
    int tile;
    Precision precision;
    void (*set)(RenderOptions&) = [](RenderOptions&) {};
  };
  const Scene scenes[] = {
      {"ml:41", 0.5, {0, 1, 0}, 96, 64, Precision::kFloat},         // along an axis; 41 cubes: partial bricks
      {"ml:41", 0.5, {-0.3, 1, -0.45}, 72, 16, Precision::kFloat},  // small tiles cut the bricks
      {"blocks:40", 100, {1, -0.5, 0.25}, 90, 64, Precision::kDouble},
      {"sphere:48", 0.5, {-1, -1, -1}, 100, 32, Precision::kFloat},
      {"ml:41", 0.4, {0, 0, -1}, 60, 64, Precision::kDouble},
      // The crossings per cube (sampled roots, the direct crossing) and per batch (polynomial).
      {"ml:41", 0.5, {0.4, -1, 0.2}, 80, 32, Precision::kFloat, [](RenderOptions& o) { o.roots = Roots::kSampled; }},
      {"blocks:40",
       100,
       {-1, 0.3, 0.6},
       80,
       64,
       Precision::kFloat,
       [](RenderOptions& o) {
         o.roots = Roots::kSampled;
         o.experimental.bound_skip = BoundSkip::kOn;
       }},
      {"sphere:48",
       0.5,
       {0.2, 0.5, -1},
       90,
       64,
       Precision::kDouble,
       [](RenderOptions& o) {
         o.roots = Roots::kSampled;
         o.crossing = Crossing::kPolynomial;
       }},
  };
  for (const Scene& scene : scenes) {
    Result<Volume> v = MakeBuiltin(scene.volume);
    ASSERT_TRUE(v.ok());
    Renderer renderer(v.value());
    RenderOptions o;
    o.iso = scene.iso;
    o.camera.dir = scene.dir;
    o.camera.up = std::fabs(scene.dir[2]) > 0.9 ? Vec3{0, 1, 0} : Vec3{0, 0, 1};
    o.camera.width = o.camera.height = scene.size;
    o.tile = scene.tile;
    o.precision = scene.precision;
    o.walk = Walk::kCubes;
    scene.set(o);
    const std::string what = std::string(scene.volume) + " " + std::to_string(scene.size);
    for (const char* kernel : {"scalar", "auto"}) {
      auto bricks = renderer.Render(o, KernelsNamed(kernel));
      RenderOptions cubes = o;
      cubes.experimental.brick_pixels = false;
      auto by_cube = renderer.Render(cubes, KernelsNamed(kernel));
      ASSERT_TRUE(bricks.ok() && by_cube.ok()) << what;
      EXPECT_GT(bricks->stats.relevant_rays, 100) << what;
      EXPECT_TRUE(test::SameFrame(bricks.value(), by_cube.value())) << what << " " << kernel;
      const FrameStats &a = bricks->stats, &b = by_cube->stats;
      EXPECT_EQ(a.relevant_rays, b.relevant_rays) << what;
      EXPECT_EQ(a.ray_cube_pairs, b.ray_cube_pairs) << what;
      EXPECT_EQ(a.work.cubes_visited, b.work.cubes_visited) << what;
      EXPECT_EQ(a.work.pairs_discarded, b.work.pairs_discarded) << what;
      EXPECT_EQ(a.pairs_bounded, b.pairs_bounded) << what;
      EXPECT_EQ(a.work.cubes_idle, 0) << what;
      EXPECT_LT(a.work.nodes_outside + a.work.nodes_occluded, b.work.nodes_outside + b.work.nodes_occluded) << what;
    }
  }
}

}  // namespace
}  // namespace pcube
