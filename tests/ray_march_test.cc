// The image-order walk (core/src/ray_march.h) against the object-order walk: the same pairs in
// the same order along every ray, so bitwise the same frames and counters, for every filter,
// precision, root finder, crossing, kernel, leaf size, camera and clipping; and the choice
// --walk auto makes. And the pair both walks form (pair_segment.h) against an independent
// interval.
#include <gtest/gtest.h>

#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <functional>
#include <random>
#include <string>
#include <vector>

#include "pcube/io.h"
#include "pcube/kernel_registry.h"
#include "pcube/parallel.h"
#include "pcube/render.h"
#include "pcube/internal/synthetic.h"
#include "pair_segment.h"
#include "test_util.h"

namespace pcube {
namespace {

struct Setting {
  std::string name;
  std::function<void(RenderOptions&)> set;
};

std::vector<Setting> Settings() {
  return {
      {"default", [](RenderOptions&) {}},
      {"double", [](RenderOptions& o) { o.precision = Precision::kDouble; }},
      {"trilinear", [](RenderOptions& o) { o.filter = Filter::kTrilinear; }},
      {"sampled", [](RenderOptions& o) { o.roots = Roots::kSampled; }},
      {"sampled-polynomial",
       [](RenderOptions& o) {
         o.roots = Roots::kSampled;
         o.crossing = Crossing::kPolynomial;
       }},
      {"sampled-bound",
       [](RenderOptions& o) {
         o.roots = Roots::kSampled;
         o.experimental.bound_skip = BoundSkip::kOn;
       }},
      {"leaf1", [](RenderOptions& o) { o.leaf_edge = 1; }},  // the default: 4
      {"leaf2", [](RenderOptions& o) { o.leaf_edge = 2; }},
      {"leaf8", [](RenderOptions& o) { o.leaf_edge = 8; }},
      {"trilinear-leaf1",
       [](RenderOptions& o) {
         o.filter = Filter::kTrilinear;
         o.leaf_edge = 1;
       }},
      // Along an axis, every ray runs in a plane of cube faces or between them: ties in the DDA.
      {"axis",
       [](RenderOptions& o) {
         o.camera.dir = {0, 1, 0};
       }},
      {"axis-zoomed",
       [](RenderOptions& o) {
         o.camera.dir = {0, 0, -1};
         o.camera.up = {0, 1, 0};
         o.camera.zoom = 2.5;
       }},
      {"zoomed-out", [](RenderOptions& o) { o.camera.zoom = 0.3; }},
      {"perspective", [](RenderOptions& o) { o.camera.kind = CameraKind::kPerspective; }},
      {"perspective-inside",
       [](RenderOptions& o) {
         o.camera.kind = CameraKind::kPerspective;
         o.camera.eye = Vec3{10, 11, 12};
         o.camera.fov_deg = 70;
       }},
      {"perspective-leaf1",
       [](RenderOptions& o) {
         o.camera.kind = CameraKind::kPerspective;
         o.camera.azimuth_deg = 40;
         o.leaf_edge = 1;
       }},
      {"clip-plane",
       [](RenderOptions& o) {
         o.camera.clip_planes = {{1, 1, 0, -22}};
       }},
      {"clip-box",
       [](RenderOptions& o) {
         o.camera.clip_box = ClipBox{{3, 4, 5}, {19, 17, 20}};
       }},
  };
}

// Each walk renders the frame; they must agree bitwise, counters included.
void ExpectSameWalks(Renderer& r, RenderOptions o, const Kernels& kernels, const std::string& what) {
  o.walk = Walk::kCubes;
  auto cubes = r.Render(o, kernels);
  ASSERT_TRUE(cubes.ok()) << what << ": " << cubes.status().message();
  o.walk = Walk::kRays;
  auto rays = r.Render(o, kernels);
  ASSERT_TRUE(rays.ok()) << what << ": " << rays.status().message();
  EXPECT_EQ(cubes->stats.walk, Walk::kCubes);
  EXPECT_EQ(rays->stats.walk, Walk::kRays);
  EXPECT_GT(cubes->stats.relevant_rays, 0) << what;
  EXPECT_TRUE(test::SameFrame(cubes.value(), rays.value())) << what;
  EXPECT_EQ(cubes->stats.relevant_rays, rays->stats.relevant_rays) << what;
  EXPECT_EQ(cubes->stats.ray_cube_pairs, rays->stats.ray_cube_pairs) << what;
  EXPECT_EQ(cubes->stats.pairs_bounded, rays->stats.pairs_bounded) << what;
  // One pair per ray per batch: none is queued behind a hit, and every S is one pair's.
  EXPECT_EQ(rays->stats.work.pairs_discarded, 0) << what;
  EXPECT_EQ(rays->stats.work.cubes_visited, rays->stats.ray_cube_pairs) << what;
}

TEST(RayMarch, FindsTheObjectOrderWalksPairsBitwise) {
  const Volume ml = MakeMarschnerLobb(25);
  const Volume noise = MakeSmoothNoise({23, 19, 27}, SampleType::kUInt8, 0, 255, 7);  // the 8-bit path
  struct Case {
    const Volume* volume;
    double iso;
  };
  for (const Case& c : {Case{&ml, 0.5}, Case{&noise, 128}}) {
    Renderer r(*c.volume);
    for (const Setting& s : Settings())
      for (const char* kernel : {"scalar", "auto"}) {
        RenderOptions o;
        o.iso = c.iso;
        o.camera.width = 72, o.camera.height = 60;
        o.camera.dir = {0.3, 1, 0.45};
        o.camera.up = {0, 0, 1};
        s.set(o);
        ExpectSameWalks(r, o, KernelsNamed(kernel), c.volume->name() + " " + s.name + " " + kernel);
      }
  }
}

// A thin shell that sampling steps over: the rays must meet every cube the object order meets.
TEST(RayMarch, FindsThinFeaturesAndTheDomainsCaps) {
  Volume v({21, 21, 21}, SampleType::kFloat32, {1, 1, 1});
  for (int z = 0; z < 21; ++z)
    for (int y = 0; y < 21; ++y)
      for (int x = 0; x < 21; ++x) v.Set(x, y, z, (x == 10 || z >= 18) ? 1.0 : 0.0);
  Renderer r(v);
  for (double iso : {0.3, 0.9}) {
    RenderOptions o;
    o.iso = iso;
    o.camera.width = o.camera.height = 50;
    o.camera.dir = {1, 0.2, 0.1};
    o.camera.up = {0, 0, 1};
    ExpectSameWalks(r, o, KernelsNamed("auto"), "slab iso " + std::to_string(iso));
    o.walk = Walk::kRays;
    auto f = r.Render(o, KernelsNamed("auto"));
    ASSERT_TRUE(f.ok());
    int caps = 0;
    for (std::uint8_t h : f->hit) caps += h >= 2;
    EXPECT_GT(caps, 0) << "the slab z ≥ 18 reaches the top face: its rays enter above iso";
  }
}

// Material everywhere: every ray hits where it enters the domain, in its first cube — also the
// rays that enter a hair's breadth from a cube's edge, whose first cube they cross for a sliver.
TEST(RayMarch, EveryRayHitsItsFirstCubeAtTheDomainsFace) {
  Volume v({48, 40, 44}, SampleType::kUInt8, {1, 1, 1});
  for (int z = 0; z < 44; ++z)
    for (int y = 0; y < 40; ++y)
      for (int x = 0; x < 48; ++x) v.Set(x, y, z, 200 + (x * 7 + y * 3 + z) % 50);
  Renderer r(v);
  for (CameraKind kind : {CameraKind::kOrthographic, CameraKind::kPerspective}) {
    RenderOptions o;
    o.iso = 100;
    o.camera.kind = kind;
    o.camera.width = o.camera.height = 160;
    o.camera.dir = {0.61, 0.93, -0.37};
    o.camera.up = {0, 0, 1};
    ExpectSameWalks(r, o, KernelsNamed("auto"), std::string("solid ") + std::string(CameraKindName(kind)));
  }
}

TEST(RayMarch, IdenticalForAnyTileSizeAndThreadCount) {
  const Volume ml = MakeMarschnerLobb(25);
  Renderer r(ml);
  for (CameraKind kind : {CameraKind::kOrthographic, CameraKind::kPerspective}) {
    RenderOptions o;
    o.walk = Walk::kRays;
    o.camera.kind = kind;
    o.camera.width = o.camera.height = 90;
    o.camera.dir = {0.3, 1, 0.45};
    o.camera.up = {0, 0, 1};
    o.leaf_edge = 4;  // the leaves' verdicts are shared by the tiles and threads
    auto reference = r.Render(o, KernelsNamed("auto"));
    ASSERT_TRUE(reference.ok());
    Frame reused;
    for (int threads : {1, 2, 3})
      for (int tile : {1, 7, 32, 90}) {
        o.tile = tile;
        ASSERT_TRUE(r.Render(o, KernelsNamed("auto"), *MakeTileExecutor(threads), &reused).ok());
        EXPECT_TRUE(test::SameFrame(reference.value(), reused)) << threads << " threads, tile " << tile;
        EXPECT_EQ(reference->stats.ray_cube_pairs, reused.stats.ray_cube_pairs);
        // The rays' work does not depend on the tiles either: each ray is marched on its own.
        EXPECT_EQ(reference->stats.work.nodes_visited, reused.stats.work.nodes_visited);
        EXPECT_EQ(reference->stats.work.cubes_culled, reused.stats.work.cubes_culled);
      }
  }
}

// kAuto: the object order for quantized rays; for exact rays the rays once a cube's footprint
// covers less than kRayWalkCubeArea, or kRayWalkBrickCubeArea where bricks decide their pixels —
// and there only where the surface's leaves number kRayWalkSurfaceLeaves per pixel or more.
TEST(RayMarch, AutoTakesTheRaysWhereCubesCoverLessThanAFractionOfAPixel) {
  const Volume ml = MakeMarschnerLobb(41);
  Renderer r(ml);
  std::int64_t surface_leaves = -1;
  auto walk_at = [&](int size, RayMode rays, CameraKind kind, Walk asked, int leaf = 4) {
    RenderOptions o;
    o.leaf_edge = leaf;
    o.rays = rays;
    o.walk = asked;
    o.camera.kind = kind;
    o.camera.width = o.camera.height = size;
    auto view = MakeView(ml, o.camera);
    EXPECT_TRUE(view.ok());
    auto f = r.Render(o, KernelsNamed("auto"));
    EXPECT_TRUE(f.ok());
    surface_leaves = f->stats.surface_leaves;
    const Walk chosen = FrameWalkOf(o, view.value(), surface_leaves);
    EXPECT_EQ(f->stats.walk, chosen);
    return chosen;
  };
  // 41 cubes across the bounding sphere's diameter (√3 · 41): a cube about 0.24 px wide (0.057 px²)
  // at 17², 0.25 px (0.064 px²) at 18², 2 px (4 px²) at 140², 0.62 px (0.38 px²) at 44², 0.46 px
  // (0.22 px²) at 33², 0.35 px (0.12 px²) at 24². Its surface crosses 482 of its 11³ leaves of 4³:
  // 13 per pixel at 6², 7.5 at 8².
  EXPECT_EQ(walk_at(6, RayMode::kExact, CameraKind::kOrthographic, Walk::kAuto), Walk::kRays);
  EXPECT_EQ(surface_leaves, 482);
  EXPECT_EQ(walk_at(8, RayMode::kExact, CameraKind::kOrthographic, Walk::kAuto), Walk::kCubes);     // too few leaves
  EXPECT_EQ(walk_at(17, RayMode::kExact, CameraKind::kOrthographic, Walk::kAuto), Walk::kCubes);    // for the rays
  EXPECT_EQ(walk_at(17, RayMode::kExact, CameraKind::kOrthographic, Walk::kAuto, 1), Walk::kRays);  // one-cube leaves
  EXPECT_EQ(surface_leaves, -1);                                                                    // keep no verdicts
  EXPECT_EQ(walk_at(18, RayMode::kExact, CameraKind::kOrthographic, Walk::kAuto), Walk::kCubes);    // bricks of pixels
  EXPECT_EQ(walk_at(140, RayMode::kExact, CameraKind::kOrthographic, Walk::kAuto), Walk::kCubes);
  EXPECT_EQ(walk_at(44, RayMode::kExact, CameraKind::kOrthographic, Walk::kAuto), Walk::kCubes);
  EXPECT_EQ(walk_at(24, RayMode::kExact, CameraKind::kOrthographic, Walk::kAuto), Walk::kCubes);    // bricks of pixels
  EXPECT_EQ(walk_at(24, RayMode::kExact, CameraKind::kOrthographic, Walk::kAuto, 1), Walk::kRays);  // one-cube leaves
  EXPECT_EQ(walk_at(33, RayMode::kExact, CameraKind::kOrthographic, Walk::kAuto, 1), Walk::kRays);
  EXPECT_EQ(walk_at(44, RayMode::kExact, CameraKind::kOrthographic, Walk::kAuto, 1), Walk::kCubes);
  EXPECT_EQ(walk_at(6, RayMode::kQuantized, CameraKind::kOrthographic, Walk::kAuto), Walk::kCubes);
  EXPECT_EQ(walk_at(18, RayMode::kExact, CameraKind::kPerspective, Walk::kAuto), Walk::kRays);
  EXPECT_EQ(walk_at(140, RayMode::kExact, CameraKind::kPerspective, Walk::kAuto), Walk::kCubes);
  EXPECT_EQ(walk_at(140, RayMode::kExact, CameraKind::kOrthographic, Walk::kRays), Walk::kRays);
  EXPECT_EQ(walk_at(18, RayMode::kExact, CameraKind::kOrthographic, Walk::kCubes), Walk::kCubes);
}

// Degenerate grids: one sample along an axis has no trilinear cubes (and no octree levels);
// a single voxel is one quadratic cube. Both walks agree; nothing is read out of bounds.
TEST(RayMarch, DegenerateGridsRenderAsTheObjectOrderDoes) {
  Volume flat({1, 9, 7}, SampleType::kFloat32, {1, 1, 1});
  Volume voxel({1, 1, 1}, SampleType::kFloat32, {1, 1, 1});
  voxel.Set(0, 0, 0, 1);
  for (int y = 0; y < 9; ++y)
    for (int z = 0; z < 7; ++z) flat.Set(0, y, z, y * 0.1);
  Renderer rf(flat), rv(voxel);
  for (Filter filter : {Filter::kTrilinear, Filter::kQuadratic}) {
    RenderOptions o;
    o.iso = 0.5;
    o.filter = filter;
    o.camera.width = o.camera.height = 24;
    o.camera.dir = {0.3, 1, 0.45};
    o.walk = Walk::kCubes;
    auto cubes = rf.Render(o);
    o.walk = Walk::kRays;
    auto rays = rf.Render(o);
    ASSERT_TRUE(cubes.ok() && rays.ok());
    EXPECT_TRUE(test::SameFrame(cubes.value(), rays.value())) << FilterName(filter);
    EXPECT_EQ(filter == Filter::kTrilinear ? 0 : 1, rays->stats.relevant_rays > 0) << FilterName(filter);
    auto one = rv.Render(o);
    o.walk = Walk::kCubes;
    auto one_cubes = rv.Render(o);
    ASSERT_TRUE(one.ok() && one_cubes.ok());
    EXPECT_TRUE(test::SameFrame(one.value(), one_cubes.value())) << FilterName(filter);
  }
}

TEST(RayMarch, QuantizedRaysRefuseTheRays) {
  RenderOptions o;
  o.rays = RayMode::kQuantized;
  o.walk = Walk::kRays;
  const Status s = ValidateOptions(o);
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.message().rfind("--walk rays: ", 0), 0u) << s.message();
  EXPECT_EQ(ParseWalk("diagonal").status().message(), "unknown walk 'diagonal' (choose auto, rays or cubes)");
  for (Walk w : {Walk::kAuto, Walk::kRays, Walk::kCubes}) EXPECT_EQ(ParseWalk(WalkName(w)).value(), w);
}

// An orthographic pixel's ray against a cube: OrthographicPair's interval is the one where the
// ray lies in the cube, found again in long double one axis at a time (an axis the ray does not
// move along bounds the pixels instead), for views along an axis, between two and oblique, and
// pixels around the cube's projection (those just past its faces included).
TEST(PairSegment, OrthographicIntervalIsWhereTheRayIsInTheCube) {
  const std::array<std::int64_t, 3> dims{24, 24, 24};
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> centre(4, 20);
  int crossed = 0, missed = 0;
  for (const Vec3& dir : {Vec3{0, 1, 0}, Vec3{1, 0, 0}, Vec3{1, 1, 0}, Vec3{0.3, 1, -0.4}}) {
    CameraParams cam;
    cam.dir = dir;
    cam.up = std::fabs(dir[2]) > 0.9 ? Vec3{0, 1, 0} : Vec3{0, 0, 1};
    cam.width = cam.height = 64;
    const View view = MakeView(dims, {1, 1, 1}, "pairs", cam).value();
    const KeptRegion kept(view, DomainBox(Filter::kQuadratic, dims));
    const OrthographicRays rays(view);
    for (int trial = 0; trial < 300; ++trial) {
      double ac, bc, tc;
      view.Project({centre(rng), centre(rng), centre(rng)}, &ac, &bc, &tc);
      for (int py = static_cast<int>(bc) - 2; py <= static_cast<int>(bc) + 2; ++py)
        for (int px = static_cast<int>(ac) - 2; px <= static_cast<int>(ac) + 2; ++px) {
          long double lo = -1e30L, hi = 1e30L;
          bool still_outside = false;
          for (int i = 0; i < 3; ++i) {
            const long double q = (static_cast<long double>(px) - ac) * view.du[i] + (static_cast<long double>(py) - bc) * view.dv[i];
            if (view.dir[i] == 0) {
              still_outside |= std::fabs(q) > 0.5L;
              continue;
            }
            long double a = (-0.5L - q) / view.dir[i], b = (0.5L - q) / view.dir[i];
            if (a > b) std::swap(a, b);
            lo = std::max(lo, a), hi = std::min(hi, b);
          }
          double s0, s1;
          Segment<float> seg;
          const bool found = OrthographicPair(rays, view, kept, px, py, ac, bc, tc, &s0, &s1, &seg);
          const long double length = still_outside ? -1 : hi - lo;
          if (std::fabs(length) < 1e-9L) continue;  // grazing: either answer is within rounding
          ASSERT_EQ(found, length > 0) << "pixel " << px << "," << py << " dir " << dir[0] << "," << dir[1] << "," << dir[2];
          if (!found) {
            ++missed;
            continue;
          }
          ++crossed;
          EXPECT_NEAR(s0, static_cast<double>(lo), 1e-9);
          EXPECT_NEAR(s1, static_cast<double>(hi), 1e-9);
        }
    }
  }
  EXPECT_GT(crossed, 1000);  // both outcomes are exercised
  EXPECT_GT(missed, 1000);
}

// The branch-free entry and exit (the bricks' pixels decide their pairs by it) against the
// comparing one camera.h keeps for every other caller: the same verdict for every ray, and the
// same interval, bit for bit, where the ray crosses — for directions with every sign on every
// axis, zero components included, and offsets inside, near and far outside the cube.
TEST(PairSegment, BranchFreeEntryAndExitAreTheComparingOnes) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> offset(-1.2, 1.2), component(-1, 1);
  int crossed = 0, missed = 0;
  for (int view = 0; view < 64; ++view) {
    View v;  // only its direction matters here
    for (int i = 0; i < 3; ++i) {
      const int sign = view >> (2 * i) & 3;  // 0: still (a quarter of the axes), 1: +, 2: −, 3: either
      v.dir[i] = sign == 0 ? 0.0 : sign == 1 ? std::fabs(component(rng)) : sign == 2 ? -std::fabs(component(rng)) : component(rng);
    }
    if (v.dir[0] == 0 && v.dir[1] == 0 && v.dir[2] == 0) continue;
    const OrthographicRays rays(v);
    for (int trial = 0; trial < 500; ++trial) {
      const double q[3] = {offset(rng), offset(rng), offset(rng)};
      double a0 = 0, a1 = 0, b0 = 0, b1 = 0;
      const bool comparing = CubeIntervalInverse(q, rays.inv_dir, &a0, &a1);
      ASSERT_EQ(CubeEntryExit(rays, q, &b0, &b1), comparing) << "view " << view << " trial " << trial;
      if (!comparing) {
        ++missed;
        continue;
      }
      ++crossed;
      ASSERT_EQ(std::bit_cast<std::uint64_t>(a0), std::bit_cast<std::uint64_t>(b0)) << "view " << view;
      ASSERT_EQ(std::bit_cast<std::uint64_t>(a1), std::bit_cast<std::uint64_t>(b1)) << "view " << view;
    }
  }
  EXPECT_GT(crossed, 5000);
  EXPECT_GT(missed, 5000);
}

}  // namespace
}  // namespace pcube
