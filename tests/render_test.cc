// Whole frames: hits lie on the isosurface, on their own pixel's ray, in front-to-back order;
// quantized rays stay within their stated bound of exact rays; results do not depend on tiles
// or threads; anisotropic spacing renders in world proportions.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <cstring>
#include <random>
#include <vector>

#include "pcube/io.h"
#include "pcube/parallel.h"
#include "pcube/internal/quantization.h"
#include "pcube/kernel_registry.h"
#include "pcube/render.h"
#include "pcube/internal/synthetic.h"
#include "test_util.h"

namespace pcube {
namespace {

RenderOptions Options(double iso, int size, RayMode rays, Precision precision = Precision::kDouble) {
  RenderOptions o;
  o.iso = iso;
  o.rays = rays;
  o.precision = precision;
  o.camera.width = o.camera.height = size;
  o.camera.dir = {0.3, 1, 0.45};
  o.camera.up = {0, 0, 1};
  return o;
}

bool OnDomainBoundary(const Volume& v, Filter f, const float* p, double eps) {
  for (int a = 0; a < 3; ++a) {
    if (std::fabs(p[a] - DomainLow(f)) < eps || std::fabs(p[a] - DomainHigh(f, v.dims()[a])) < eps) return true;
  }
  return false;
}

// Every hit: on the pixel's ray, and h(p) = iso within `tol` (or at the domain boundary with
// h ≥ iso). Returns the largest |h - iso| seen off the boundary.
double CheckHits(const Volume& v, const RenderOptions& o, const Frame& f, double tol) {
  double worst = 0;
  int hits = 0;
  for (int py = 0; py < f.height; ++py)
    for (int px = 0; px < f.width; ++px) {
      const std::size_t p = static_cast<std::size_t>(py) * f.width + px;
      if (!f.hit[p]) continue;
      ++hits;
      const float* pos = &f.position[3 * p];
      const Vec3 expect = f.view.RayPoint(px, py, f.t[p]);
      for (int a = 0; a < 3; ++a) EXPECT_NEAR(pos[a], expect[a], 1e-3);
      const double h = EvaluateFieldDirect(v, o.filter, pos[0], pos[1], pos[2]);
      if (OnDomainBoundary(v, o.filter, pos, 1e-3) && h >= o.iso - tol) continue;
      worst = std::max(worst, std::fabs(h - o.iso));
      EXPECT_NEAR(h, o.iso, tol) << "pixel " << px << "," << py;
      const float* n = &f.normal[3 * p];
      EXPECT_NEAR(n[0] * n[0] + n[1] * n[1] + n[2] * n[2], 1.0, 1e-4);
    }
  EXPECT_GT(hits, f.width * f.height / 20);
  return worst;
}

TEST(Render, ExactRayHitsLieOnTheIsosurface) {
  // Marschner–Lobb (values in [0, 1]): the sampled crossing with linear refinement (eq. 4) is
  // within 2e-3 of iso at 16 steps per cube, and within 5e-5 at 128 steps (error ∝ 1/N²).
  const Volume ml = MakeMarschnerLobb(21);
  Renderer r(ml);
  for (Filter f : {Filter::kQuadratic, Filter::kTrilinear}) {
    RenderOptions o = Options(0.5, 96, RayMode::kExact);
    o.filter = f;
    o.roots = Roots::kSampled;
    auto frame = r.Render(o, KernelsNamed("auto"));
    ASSERT_TRUE(frame.ok()) << frame.status().message();
    const double w16 = CheckHits(ml, o, frame.value(), 2e-3);
    o.steps = 128;
    frame = r.Render(o, KernelsNamed("auto"));
    ASSERT_TRUE(frame.ok());
    const double w128 = CheckHits(ml, o, frame.value(), 5e-5);
    EXPECT_LT(w128, w16 / 20) << FilterName(f);
  }
}

TEST(Render, TrilinearNormalsInterpolateTheCornerGradients) {
  // For the trilinear filter the normal is the trilinear interpolation, at the hit, of the
  // central-difference gradients at its cell's 8 corners (the paper's ray-casting comparison),
  // normalized: checked at every crossing against CentralDifference evaluated here.
  const Volume v = test::RandomVolume({9, 8, 7}, SampleType::kUInt8, 0, 255, 57);
  Renderer r(v);
  for (Precision prec : {Precision::kDouble, Precision::kFloat}) {
    RenderOptions o = Options(128, 64, RayMode::kExact, prec);
    o.filter = Filter::kTrilinear;
    auto frame = r.Render(o, KernelsNamed("auto"));
    ASSERT_TRUE(frame.ok()) << frame.status().message();
    const Frame& f = frame.value();
    int checked = 0;
    for (std::size_t p = 0; p < f.hit.size(); ++p) {
      if (f.hit[p] != 1) continue;  // caps have the face's normal
      const float* x = &f.position[3 * p];
      std::int64_t c[3];
      double w[3][2];
      for (int a = 0; a < 3; ++a) {
        c[a] = std::clamp<std::int64_t>(static_cast<std::int64_t>(std::floor(x[a])), 0, v.dims()[a] - 2);
        const double u = x[a] - static_cast<double>(c[a]);
        w[a][0] = 1 - u, w[a][1] = u;
      }
      Vec3 g{0, 0, 0};
      for (int k = 0; k < 2; ++k)
        for (int j = 0; j < 2; ++j)
          for (int i = 0; i < 2; ++i) {
            const auto cd = CentralDifference(v, c[0] + i, c[1] + j, c[2] + k);
            for (int a = 0; a < 3; ++a) g[a] += w[0][i] * w[1][j] * w[2][k] * cd[a];
          }
      const double len = std::sqrt(g[0] * g[0] + g[1] * g[1] + g[2] * g[2]);
      if (len < 1) continue;  // a flat spot: its direction is ill-conditioned
      const Vec3 n{f.normal[3 * p], f.normal[3 * p + 1], f.normal[3 * p + 2]};
      EXPECT_LT(AngleDegrees(n, {g[0] / len, g[1] / len, g[2] / len}), 1e-2) << "pixel " << p;
      ++checked;
    }
    EXPECT_GT(checked, 500);
  }
}

TEST(Render, LinearFieldRendersItsPlaneExactly) {
  // The quadratic spline reproduces linear fields, so with exact rays the hits lie on the plane
  // x + 2y + 3z = iso to rounding, in float as well as double.
  Volume ramp({12, 10, 8}, SampleType::kFloat32, {1, 1, 1});
  for (int k = 0; k < 8; ++k)
    for (int j = 0; j < 10; ++j)
      for (int i = 0; i < 12; ++i) ramp.Set(i, j, k, i + 2.0 * j + 3.0 * k);
  Renderer r(ramp);
  for (Precision prec : {Precision::kDouble, Precision::kFloat}) {
    RenderOptions o = Options(20.0, 80, RayMode::kExact, prec);
    auto frame = r.Render(o, KernelsNamed("auto"));
    ASSERT_TRUE(frame.ok());
    const Frame& f = frame.value();
    int interior = 0;
    for (std::size_t p = 0; p < f.hit.size(); ++p) {
      if (!f.hit[p]) continue;
      const float* x = &f.position[3 * p];
      if (x[0] < 0.5 || x[1] < 0.5 || x[2] < 0.5 || x[0] > 10.5 || x[1] > 8.5 || x[2] > 6.5) continue;  // clamped border
      ++interior;
      EXPECT_NEAR(x[0] + 2 * x[1] + 3 * x[2], 20.0, prec == Precision::kDouble ? 1e-4 : 2e-3);
      const double norm = std::sqrt(14.0);
      EXPECT_NEAR(f.normal[3 * p + 0], 1 / norm, 1e-3);
      EXPECT_NEAR(f.normal[3 * p + 1], 2 / norm, 1e-3);
      EXPECT_NEAR(f.normal[3 * p + 2], 3 / norm, 1e-3);
    }
    EXPECT_GT(interior, 500);
  }
}

TEST(Render, QuantizedRaysStayWithinTheirBoundOfExactRays) {
  // 64×64 sub-positions and 64×64 precomputed rays (the paper's setting). Bound: coverage differs
  // on at most 0.5% of the hit pixels, and the hit position error is at most 0.05 voxel at the
  // 99th percentile (the ray table's spacing is hexagon width / 64, a few hundredths of a voxel).
  const Volume ml = MakeMarschnerLobb(41);
  Renderer r(ml);
  RenderOptions o = Options(0.5, 160, RayMode::kExact);
  auto exact = r.Render(o, KernelsNamed("auto"));
  o.rays = RayMode::kQuantized;
  auto quant = r.Render(o, KernelsNamed("auto"));
  ASSERT_TRUE(exact.ok() && quant.ok());
  const Frame &e = exact.value(), &q = quant.value();
  std::int64_t mismatch = 0, hits = 0;
  std::vector<double> err;
  for (std::size_t p = 0; p < e.hit.size(); ++p) {
    hits += e.hit[p] != 0;
    if ((e.hit[p] != 0) != (q.hit[p] != 0)) {
      ++mismatch;
      continue;
    }
    if (!e.hit[p]) continue;
    double d2 = 0;
    for (int a = 0; a < 3; ++a) d2 += std::pow(e.position[3 * p + a] - q.position[3 * p + a], 2);
    err.push_back(std::sqrt(d2));
  }
  std::sort(err.begin(), err.end());
  EXPECT_LE(mismatch, hits / 200) << mismatch << " of " << hits;
  EXPECT_LT(err[err.size() * 99 / 100], 0.05);
  EXPECT_LT(err[err.size() / 2], 0.01);
}

TEST(Render, NoMissedOrExtraHitsAgainstBruteForceMarching) {
  // On a smooth field, exact rays at 32 steps agree with an independent fine march of eq. (1a)
  // along each pixel's ray (step 1/200 voxel): same coverage except grazing silhouette pixels
  // (≤ 1%), and the same t within 0.01.
  Result<Volume> sphere = MakeBuiltin("sphere:16");
  ASSERT_TRUE(sphere.ok());
  const Volume& v = sphere.value();
  Renderer r(v);
  RenderOptions o = Options(0.5, 48, RayMode::kExact);
  o.steps = 32;
  auto frame = r.Render(o, KernelsNamed("auto"));
  ASSERT_TRUE(frame.ok());
  const Frame& f = frame.value();
  const View& view = f.view;
  int mismatch = 0, hits = 0;
  for (int py = 0; py < f.height; ++py)
    for (int px = 0; px < f.width; ++px) {
      // March from t_near to t_far inside the domain.
      bool found = false;
      double t_hit = 0;
      const double dt = 1.0 / 200;
      for (double t = view.t_near; t < view.t_far && !found; t += dt) {
        const Vec3 p = view.RayPoint(px, py, t);
        bool inside = true;
        for (int a = 0; a < 3; ++a) inside &= p[a] >= -0.5 && p[a] <= static_cast<double>(v.dims()[a]) - 0.5;
        if (inside && EvaluateFieldDirect(v, Filter::kQuadratic, p[0], p[1], p[2]) >= o.iso) found = true, t_hit = t;
      }
      const std::size_t p = static_cast<std::size_t>(py) * f.width + px;
      hits += found;
      if (found != static_cast<bool>(f.hit[p])) {
        ++mismatch;
        continue;
      }
      if (found) {
        EXPECT_NEAR(f.t[p], t_hit, 0.01);
      }
    }
  EXPECT_GT(hits, 100);
  EXPECT_LE(mismatch, hits / 100);
}

TEST(Render, FrontToBackTakesTheNearerSurfaceFromBothSides) {
  // Two slabs at y ≈ 3 and y ≈ 12: looking along +y hits the first, along -y the second.
  Volume v({8, 16, 8}, SampleType::kUInt8, {1, 1, 1});
  for (int k = 0; k < 8; ++k)
    for (int i = 0; i < 8; ++i) v.Set(i, 3, k, 200), v.Set(i, 12, k, 200);
  Renderer r(v);
  for (double sign : {1.0, -1.0}) {
    RenderOptions o = Options(50, 32, RayMode::kQuantized);
    o.camera.dir = {0, sign, 0};
    auto frame = r.Render(o, KernelsNamed("auto"));
    ASSERT_TRUE(frame.ok());
    const Frame& f = frame.value();
    int hits = 0;
    for (std::size_t p = 0; p < f.hit.size(); ++p) {
      if (!f.hit[p]) continue;
      ++hits;
      const double y = f.position[3 * p + 1];
      if (sign > 0) {
        EXPECT_LT(y, 3.0) << "looking along +y the slab at y=3 is in front";
      } else {
        EXPECT_GT(y, 12.0) << "looking along -y the slab at y=12 is in front";
      }
    }
    EXPECT_GT(hits, 50);
  }
}

TEST(Render, RaysEnteringAboveTheIsovalueHitAtTheDomainBoundary) {
  Volume v({5, 5, 5}, SampleType::kUInt8, {1, 1, 1});
  for (int k = 0; k < 5; ++k)
    for (int j = 0; j < 5; ++j)
      for (int i = 0; i < 5; ++i) v.Set(i, j, k, 10);
  Renderer r(v);
  RenderOptions o = Options(5, 40, RayMode::kExact);
  auto frame = r.Render(o, KernelsNamed("auto"));
  ASSERT_TRUE(frame.ok());
  int hits = 0;
  for (std::size_t p = 0; p < frame->hit.size(); ++p) {
    if (!frame->hit[p]) continue;
    ++hits;
    EXPECT_TRUE(OnDomainBoundary(v, Filter::kQuadratic, &frame->position[3 * p], 1e-4));
  }
  EXPECT_GT(hits, 100);
}

// 20 − (world distance from the centre) sampled with spacing 2 along `wide` and 1 along the
// other axes (33 voxels, 17 along `wide`): the world-space sphere of radius 10 at iso 10 (an
// ellipsoid in index space).
Volume AnisotropicSphere(int wide = 2) {
  std::array<std::int64_t, 3> dims{33, 33, 33};
  std::array<double, 3> spacing{1, 1, 1};
  dims[wide] = 17, spacing[wide] = 2;
  Volume v(dims, SampleType::kFloat32, spacing);
  for (int k = 0; k < dims[2]; ++k)
    for (int j = 0; j < dims[1]; ++j)
      for (int i = 0; i < dims[0]; ++i) {
        const int c[3] = {i, j, k};
        double r2 = 0;
        for (int a = 0; a < 3; ++a) {
          const double w = spacing[a] * (c[a] - (dims[a] - 1) / 2.0);
          r2 += w * w;
        }
        v.Set(i, j, k, 20.0 - std::sqrt(r2));
      }
  return v;
}

TEST(Render, AnisotropicSpacingRendersInWorldProportions) {
  // A world-space sphere of radius 10 sampled with spacing (1, 1, 2): seen along x and along z
  // it must have the same silhouette area (in voxels it is an ellipsoid).
  const Volume v = AnisotropicSphere();
  Renderer r(v);
  int hits[2] = {0, 0};
  for (int view = 0; view < 2; ++view) {
    RenderOptions o = Options(10.0, 96, RayMode::kQuantized);
    o.camera.dir = view == 0 ? Vec3{1, 0, 0} : Vec3{0, 0, 1};
    o.camera.up = view == 0 ? Vec3{0, 0, 1} : Vec3{0, 1, 0};
    auto frame = r.Render(o, KernelsNamed("auto"));
    ASSERT_TRUE(frame.ok());
    for (auto h : frame->hit) hits[view] += h != 0;
  }
  EXPECT_GT(hits[0], 500);
  EXPECT_NEAR(hits[0], hits[1], 0.03 * hits[0]);
}

// The world-space sphere of radius 10 sampled with spacing 2 along `wide`, seen obliquely: each
// hit's colour is the shading of the sphere's own outward normal (world position minus the
// centre, normalised), not of the index-space gradient (which tilts towards that axis by the
// factor 4 of the squared spacing ratio).
void ExpectWorldNormalShading(int wide) {
  const Volume v = AnisotropicSphere(wide);
  Renderer r(v);
  RenderOptions o = Options(10.0, 96, RayMode::kExact);
  o.camera.dir = {0.5, 0.4, -0.8};
  o.camera.up = {0, 0, 1};
  auto frame = r.Render(o, KernelsNamed("auto"));
  ASSERT_TRUE(frame.ok());
  const Frame& f = frame.value();
  const FrameShader shader(o.shading, f.view);
  int checked = 0, off = 0, worst = 0;
  for (std::size_t p = 0; p < f.hit.size(); ++p) {
    if (f.hit[p] != 1) continue;
    const float* x = &f.position[3 * p];
    Vec3 n{};
    for (int a = 0; a < 3; ++a) n[a] = a == wide ? 2.0 * (x[a] - 8.0) : x[a] - 16.0;
    const double len = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    for (double& c : n) c /= len;
    unsigned char expect[3];
    shader.ShadeHit(n, f.t[p], expect);
    int d = 0;
    for (int c = 0; c < 3; ++c) d = std::max(d, std::abs(int(expect[c]) - int(f.rgb[3 * p + c])));
    worst = std::max(worst, d);
    off += d > 3;
    ++checked;
  }
  EXPECT_GT(checked, 500);
  EXPECT_LE(off, checked / 100) << "worst " << worst;
  // An orthographic view of a sphere is a disc: the hit pixels' second moments are equal along
  // every image axis (an ellipse would mean rays not perpendicular to the image plane in world
  // space, or pixels not square in it).
  double n = 0, mx = 0, my = 0, sxx = 0, syy = 0, sxy = 0;
  for (int py = 0; py < f.height; ++py)
    for (int px = 0; px < f.width; ++px)
      if (f.hit[static_cast<std::size_t>(py) * f.width + px]) n += 1, mx += px, my += py;
  mx /= n, my /= n;
  for (int py = 0; py < f.height; ++py)
    for (int px = 0; px < f.width; ++px)
      if (f.hit[static_cast<std::size_t>(py) * f.width + px]) {
        sxx += (px - mx) * (px - mx), syy += (py - my) * (py - my), sxy += (px - mx) * (py - my);
      }
  const double mean = 0.5 * (sxx + syy), spread = std::sqrt(0.25 * (sxx - syy) * (sxx - syy) + sxy * sxy);
  EXPECT_LT(spread / mean, 0.02) << "eigenvalues " << mean + spread << ", " << mean - spread;
}

TEST(Render, AnisotropicVolumesAreShadedWithWorldNormals) {
  // The wide axis last (the view's spacings (½, ½, 1)) and first ((1, ½, ½): a unit spacing on
  // one axis is not a unit spacing).
  for (int wide : {2, 0}) {
    SCOPED_TRACE(wide);
    ExpectWorldNormalShading(wide);
  }
}

// Bitwise equal where defined: hit flags and colours everywhere, t, position, normal at hits.
TEST(Render, IdenticalForAnyTileSizeAndThreadCount) {
  const Volume ml = MakeMarschnerLobb(25);
  Renderer r(ml);
  Frame reused;
  for (RayMode rays : {RayMode::kQuantized, RayMode::kExact}) {
    RenderOptions o = Options(0.5, 100, rays, Precision::kFloat);
    auto reference = r.Render(o, KernelsNamed("auto"));
    ASSERT_TRUE(reference.ok());
    for (int threads : {1, 2, 3, 8}) {
      // Tiles of 1 and 2 pixels put a tile edge beside every pixel: each node and cube must
      // still reach every pixel its rays (or, quantized, its dilated pixel lists) cross.
      for (int tile : {1, 2, 7, 32, 64, 100}) {
        if (tile < 7 && threads > 2) continue;
        o.tile = tile;
        auto executor = MakeTileExecutor(threads);
        ASSERT_TRUE(r.Render(o, KernelsNamed("auto"), *executor, &reused).ok());  // one Frame reused across all renders
        EXPECT_TRUE(test::SameFrame(reference.value(), reused)) << threads << " threads, tile " << tile;
        EXPECT_EQ(reference->stats.ray_cube_pairs, reused.stats.ray_cube_pairs);
        EXPECT_EQ(reference->stats.relevant_rays, reused.stats.relevant_rays);
      }
    }
  }
}

TEST(Render, StatisticsAreConsistent) {
  const Volume ml = MakeMarschnerLobb(41);
  Renderer r(ml);
  RenderOptions o = Options(0.5, 128, RayMode::kQuantized);
  auto frame = r.Render(o, ScalarKernels());
  ASSERT_TRUE(frame.ok());
  const FrameStats& s = frame->stats;
  std::int64_t hits = 0;
  for (auto h : frame->hit) hits += h != 0;
  EXPECT_EQ(s.relevant_rays, hits);
  EXPECT_GE(s.ray_cube_pairs, s.relevant_rays);
  EXPECT_GT(s.work.cubes_visited, 0);
  EXPECT_GT(s.work.cubes_culled + s.work.nodes_culled, 0);
  EXPECT_LE(s.work.cubes_visited, ml.voxel_count());
  EXPECT_EQ(s.kernel, "scalar");
  // A higher isovalue than the maximum culls everything at the root.
  o.iso = 2.0;
  frame = r.Render(o, KernelsNamed("auto"));
  ASSERT_TRUE(frame.ok());
  EXPECT_EQ(frame->stats.ray_cube_pairs, 0);
  EXPECT_EQ(frame->stats.work.nodes_culled, frame->stats.tiles);  // each tile culls the root
}

TEST(Render, InsideCullingDoesNotChangeTheImage) {
  Result<Volume> blocks = MakeBuiltin("blocks:32");
  ASSERT_TRUE(blocks.ok());
  Renderer r(blocks.value());
  RenderOptions o = Options(100, 96, RayMode::kExact);
  // Occlusion skipping off: behind the blocks' faces it skips most of the interiors too (their
  // footprints are all hit by then), which would hide what this skip does alone.
  o.experimental.occlusion = false;
  o.leaf_edge = 1;  // the interiors' nodes down to single cubes (bricks decide their cubes inside)
  auto on = r.Render(o, KernelsNamed("auto"));
  o.experimental.cull_inside = false;
  auto off = r.Render(o, KernelsNamed("auto"));
  ASSERT_TRUE(on.ok() && off.ok());
  EXPECT_EQ(on->hit, off->hit);
  for (std::size_t p = 0; p < on->t.size(); ++p) EXPECT_NEAR(on->t[p], off->t[p], 1e-4);
  // And the skip happened: the blocks' solid interiors are culled as nodes, so more nodes are
  // culled and fewer cubes and nodes entered than with the switch off.
  EXPECT_GT(on->stats.work.nodes_culled, off->stats.work.nodes_culled + 100);
  EXPECT_LT(on->stats.work.nodes_visited, off->stats.work.nodes_visited);
  EXPECT_LE(on->stats.ray_cube_pairs, off->stats.ray_cube_pairs);
}

TEST(Quantization, PixelListsHoldEveryPixelWhoseRayCrossesTheCube) {
  // The list of a sub-position must hold every pixel whose ray crosses the cube for *any*
  // centre projection inside the sub-position's cell, not only for the cell's centre
  // (QuantizedRays' dilation): with lists of the centre alone, neighbouring cubes' rounding
  // points apart and leaves rows of unhit pixels along the hexagon's edges. Checked from the
  // definition, by testing each pixel's ray against the cube [-½, ½]³ at centres across the cell.
  const Volume v = MakeMarschnerLobb(9);
  int checked = 0;
  for (const Vec3& dir : {Vec3{0.3, 1, 0.45}, Vec3{1, 0, 0}, Vec3{-0.7, 0.2, -1}}) {
    CameraParams cam;
    cam.dir = dir;
    cam.up = {0, 0, 1};
    cam.width = cam.height = 96;
    cam.zoom = 1.7;
    auto view = MakeView(v, cam);
    ASSERT_TRUE(view.ok());
    const int sub = 8;
    QuantizedRays<double> tables(view.value(), sub, 16, false);
    const double half[3] = {0.5, 0.5, 0.5};
    for (int qb = 0; qb < sub; ++qb)
      for (int qa = 0; qa < sub; ++qa)
        for (double ua : {0.02, 0.5, 0.98})
          for (double ub : {0.02, 0.5, 0.98}) {
            const double fa = (qa + ua) / sub, fb = (qb + ub) / sub;
            const QuantizedRays<double>::PixelEntry *begin, *end;
            tables.Pixels(fa, fb, &begin, &end);
            for (int db = -8; db <= 8; ++db)
              for (int da = -8; da <= 8; ++da) {
                double q[3], s0, s1;
                for (int i = 0; i < 3; ++i) q[i] = (da - fa) * view->du[i] + (db - fb) * view->dv[i];
                if (!BoxInterval(q, view->dir.data(), half, &s0, &s1) || s1 - s0 < 1e-9) continue;
                ++checked;
                const bool listed = std::any_of(begin, end, [&](const auto& e) { return e.da == da && e.db == db; });
                ASSERT_TRUE(listed) << "pixel (" << da << ", " << db << ") of sub-position (" << qa << ", " << qb << ") at (" << fa
                                    << ", " << fb << ")";
              }
          }
  }
  EXPECT_GT(checked, 10000);
}

TEST(Render, RejectsBadOptionsWithMessages) {
  const Volume ml = MakeMarschnerLobb(9);
  Renderer r(ml);
  RenderOptions o;
  o.iso = std::nan("");
  EXPECT_NE(r.Render(o, KernelsNamed("auto")).status().message().find("--iso"), std::string::npos);
  o = RenderOptions();
  o.steps = 0;
  EXPECT_NE(r.Render(o, KernelsNamed("auto")).status().message().find("--steps"), std::string::npos);
  o = RenderOptions();
  o.camera.up = o.camera.dir;
  EXPECT_NE(r.Render(o, KernelsNamed("auto")).status().message().find("parallel"), std::string::npos);
  o = RenderOptions();
  o.camera.width = 0;
  EXPECT_NE(r.Render(o, KernelsNamed("auto")).status().message().find("--size"), std::string::npos);
  o = RenderOptions();
  o.precision = Precision::kDouble;  // kernels without a double one
  EXPECT_NE(r.Render(o, Kernels{ScalarKernels().f, nullptr}).status().message().find("--precision double"), std::string::npos);
}

}  // namespace
}  // namespace pcube

namespace pcube {
namespace {

TEST(Camera, AngleDegreesResolvesTinyAngles) {
  // 2·asin(|a − b|/2): a rotation by 1e-7 rad reads as such (acos(a·b) would say 0 or 0.02°
  // once the vectors went through float), right angles and opposite vectors exactly.
  const double eps = 1e-7;
  EXPECT_NEAR(AngleDegrees({1, 0, 0}, {std::cos(eps), std::sin(eps), 0}), eps * 180 / M_PI, 1e-12);
  EXPECT_NEAR(AngleDegrees({1, 0, 0}, {0, 1, 0}), 90.0, 1e-12);
  EXPECT_NEAR(AngleDegrees({0, 0, 1}, {0, 0, -1}), 180.0, 1e-12);
  const Vec3 n{0.3, -0.4, std::sqrt(1 - 0.25)};
  const Vec3 nf{double(float(n[0])), double(float(n[1])), double(float(n[2]))};  // as stored in a Frame
  EXPECT_LT(AngleDegrees(n, nf), 1e-5);
  EXPECT_EQ(AngleDegrees(n, n), 0.0);
}

TEST(Shading, HandComputedColours) {
  // Camera looking down -z (right x, up y), depth range [10, 20], default material
  // (0.93, 0.86, 0.74), ambient 0.18, diffuse 0.72, specular 0.28, shininess 24, depth cue 0.45.
  // Colour = cue · (material · (ambient + diffuse · n·l) + specular · (n·h)^24), cue = 1 − 0.45 ·
  // depth; 8-bit values from the sRGB formula 1.055 x^(1/2.4) − 0.055.
  View view;
  view.right = {1, 0, 0}, view.up = {0, 1, 0}, view.forward = {0, 0, -1};
  view.t_near = 10, view.t_far = 20;
  ShadingParams p;
  p.light = {0, 0, 1};  // towards the viewer: l = v = h = +z
  const double s60 = std::sqrt(3.0) / 2;
  struct Case {
    Vec3 light, n;
    double t;
    std::array<double, 3> linear;
    std::array<int, 3> srgb;
  };
  const double spec60 = 0.28 * std::pow(0.5, 24);  // n·h = cos 60°
  const double c225 = std::cos(M_PI / 8);          // the half vector of l at 45° and v
  const Case cases[] = {
      // Facing the light at the near plane: 0.93·0.9 + 0.28 etc., red and green clipped to 1.
      {{0, 0, 1}, {0, 0, 1}, 10, {1.117, 1.054, 0.946}, {255, 255, 249}},
      // 60° off the light at half depth: cue 0.775, n·l = 0.5.
      {{0, 0, 1},
       {s60, 0, 0.5},
       15,
       {0.775 * (0.93 * 0.54 + spec60), 0.775 * (0.86 * 0.54 + spec60), 0.775 * (0.74 * 0.54 + spec60)},
       {168, 162, 151}},
      // The same normal facing away: shaded two-sided, the same colour.
      {{0, 0, 1},
       {-s60, 0, -0.5},
       15,
       {0.775 * (0.93 * 0.54 + spec60), 0.775 * (0.86 * 0.54 + spec60), 0.775 * (0.74 * 0.54 + spec60)},
       {168, 162, 151}},
      // Beyond the far plane: the depth cue stops at 0.55.
      {{0, 0, 1},
       {s60, 0, 0.5},
       25,
       {0.55 * (0.93 * 0.54 + spec60), 0.55 * (0.86 * 0.54 + spec60), 0.55 * (0.74 * 0.54 + spec60)},
       {143, 138, 129}},
      // Light at 45°, normal along the half vector (22.5°): full specular, n·l = cos 22.5°.
      {{1, 0, 1},
       {std::sin(M_PI / 8), 0, c225},
       10,
       {0.93 * (0.18 + 0.72 * c225) + 0.28, 0.86 * (0.18 + 0.72 * c225) + 0.28, 0.74 * (0.18 + 0.72 * c225) + 0.28},
       {255, 255, 244}},
  };
  for (const Case& c : cases) {
    p.light = c.light;
    const auto linear = Shade(p, view, c.n, c.t);
    const FrameShader shader(p, view);
    unsigned char fast[3];
    shader.ShadeHit(c.n, c.t, fast);
    for (int i = 0; i < 3; ++i) {
      EXPECT_NEAR(linear[i], c.linear[i], 1e-12) << "t " << c.t << " channel " << i;
      EXPECT_EQ(int(ToSrgb8(linear[i])), c.srgb[i]) << "t " << c.t << " channel " << i;
      EXPECT_NEAR(int(fast[i]), c.srgb[i], 1) << "t " << c.t << " channel " << i;
    }
  }
  EXPECT_EQ(int(ToSrgb8(0.0)), 0);
  EXPECT_EQ(int(ToSrgb8(0.0031308)), 10);  // the linear segment's end: 12.92 · 0.0031308 · 255
  EXPECT_EQ(int(ToSrgb8(0.5)), 188);       // 1.055 · 0.5^(1/2.4) − 0.055 = 0.7354
}

TEST(Shading, FrameShaderAgreesWithTheExactFormulaWithinOneStep) {
  // The table-driven shader against Shade + ToSrgb8 over random normals and depths.
  const Volume v = MakeMarschnerLobb(9);
  CameraParams cam;
  cam.dir = {0.2, 1, -0.3};
  auto view = MakeView(v, cam);
  ASSERT_TRUE(view.ok());
  // Shininess 24, 5, 24 again on one thread: the cached power table follows each change.
  for (double shininess : {24.0, 5.0, 24.0, 80.0}) {
    ShadingParams p;
    p.shininess = shininess;
    FrameShader shader(p, view.value());
    std::mt19937 rng(60);
    std::normal_distribution<double> nd(0, 1);
    std::uniform_real_distribution<double> ut(view->t_near, view->t_far);
    int specular = 0;
    for (int i = 0; i < 20000; ++i) {
      Vec3 n{nd(rng), nd(rng), nd(rng)};
      const double len = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
      for (double& x : n) x /= len;
      const double t = ut(rng);
      unsigned char fast[3];
      shader.ShadeHit(n, t, fast);
      const auto exact = Shade(p, view.value(), n, t);
      for (int c = 0; c < 3; ++c) EXPECT_NEAR(int(fast[c]), int(ToSrgb8(exact[c])), 1) << "shininess " << shininess;
      ShadingParams matte = p;
      matte.specular = 0;
      specular += ToSrgb8(exact[0]) - ToSrgb8(Shade(matte, view.value(), n, t)[0]) > 2;
    }
    EXPECT_GT(specular, 50) << "the specular term must matter for the check to see the power table";
  }
}

}  // namespace
}  // namespace pcube

namespace pcube {
namespace {

TEST(Render, OcclusionSkipsWorkButNotPixels) {
  // Skipping nodes whose footprint is all hit removes only pairs whose pixel is already done,
  // so the frame is bitwise the same and the ray-cube pairs do not change either.
  Result<Volume> blocks = MakeBuiltin("blocks:40");
  ASSERT_TRUE(blocks.ok());
  Renderer r(blocks.value());
  for (RayMode rays : {RayMode::kQuantized, RayMode::kExact}) {
    RenderOptions o = Options(100, 120, rays, Precision::kFloat);
    auto on = r.Render(o, KernelsNamed("auto"));
    o.experimental.occlusion = false;
    auto off = r.Render(o, KernelsNamed("auto"));
    ASSERT_TRUE(on.ok() && off.ok());
    EXPECT_TRUE(test::SameFrame(on.value(), off.value()));
    EXPECT_EQ(on->stats.ray_cube_pairs, off->stats.ray_cube_pairs);
    EXPECT_GT(on->stats.work.nodes_occluded, 0);
    EXPECT_EQ(off->stats.work.nodes_occluded, 0);
  }
}

TEST(Render, BernsteinBoundSkipsSamplingButNotPixels) {
  // Sampled roots with and without deciding pairs by their Bernstein range first. With the
  // polynomial crossing the samples are the same Horner values, so the frame is bitwise the
  // same; with the direct crossing the entry test moves from eq. (1b) at the entry to C_0, so
  // only pixels within rounding of the isovalue at an entry may differ (≤ 0.05% of hits,
  // positions within 1e-4 voxel).
  const Volume ml = MakeMarschnerLobb(41);
  Result<Volume> blocks = MakeBuiltin("blocks:40");
  ASSERT_TRUE(blocks.ok());
  for (const Volume* v : {&ml, static_cast<const Volume*>(&blocks.value())}) {
    Renderer r(*v);
    for (RayMode rays : {RayMode::kQuantized, RayMode::kExact}) {
      for (Crossing crossing : {Crossing::kPolynomial, Crossing::kDirect}) {
        RenderOptions o = Options(v == &ml ? 0.5 : 100, 120, rays, Precision::kFloat);
        o.roots = Roots::kSampled;
        o.crossing = crossing;
        o.experimental.bound_skip = BoundSkip::kOn;
        auto on = r.Render(o, KernelsNamed("auto"));
        o.experimental.bound_skip = BoundSkip::kOff;
        auto off = r.Render(o, KernelsNamed("auto"));
        ASSERT_TRUE(on.ok() && off.ok());
        EXPECT_GT(on->stats.pairs_bounded, on->stats.ray_cube_pairs / 2);  // most pairs need no sampling
        EXPECT_EQ(off->stats.pairs_bounded, 0);
        if (crossing == Crossing::kPolynomial) {
          EXPECT_TRUE(test::SameFrame(on.value(), off.value()));
          EXPECT_EQ(on->stats.ray_cube_pairs, off->stats.ray_cube_pairs);
        } else {
          const test::FrameDiff d = test::DiffFrames(on.value(), off.value(), 1e-4);
          EXPECT_LE(d.coverage, d.hits / 2000 + 1);
          EXPECT_LE(d.far, d.hits / 2000 + 1);
        }
      }
    }
  }
  // kAuto: on for the scalar reference, off for a SIMD kernel.
  Renderer r(ml);
  RenderOptions o = Options(0.5, 64, RayMode::kExact, Precision::kFloat);
  o.roots = Roots::kSampled;
  auto scalar = r.Render(o, ScalarKernels());
  auto simd = r.Render(o, KernelsNamed("auto"));
  ASSERT_TRUE(scalar.ok() && simd.ok());
  EXPECT_GT(scalar->stats.pairs_bounded, 0);
  if (simd->stats.kernel != "scalar") {
    EXPECT_EQ(simd->stats.pairs_bounded, 0);
  }
}

TEST(Render, QuantizedTablesAreReusedOnlyForTheSameViewGeometry) {
  // The tables depend on du, dv, dir and the three sizes: the same orientation and zoom reuse
  // them (even from another origin), anything else rebuilds, and a renderer that reused its
  // tables draws the same frame as a fresh one.
  const Volume ml = MakeMarschnerLobb(21);
  RenderOptions o = Options(0.5, 64, RayMode::kQuantized, Precision::kFloat);
  auto view = MakeView(ml, o.camera);
  ASSERT_TRUE(view.ok());
  QuantizedRays<float> tables;
  EXPECT_TRUE(tables.Build(view.value(), 16, 16, false));
  EXPECT_FALSE(tables.Build(view.value(), 16, 16, false));
  View moved = view.value();
  moved.origin[0] += 3.25;  // origin only: same tables
  EXPECT_FALSE(tables.Build(moved, 16, 16, false));
  EXPECT_TRUE(tables.Build(view.value(), 16, 16, true));  // K tables wanted now
  EXPECT_TRUE(tables.Build(view.value(), 32, 16, true));  // sub-positions
  EXPECT_TRUE(tables.Build(view.value(), 32, 8, true));   // ray table
  RenderOptions zoomed = o;
  zoomed.camera.zoom = 1.5;
  auto zoomed_view = MakeView(ml, zoomed.camera);
  ASSERT_TRUE(zoomed_view.ok());
  EXPECT_TRUE(tables.Build(zoomed_view.value(), 32, 8, true));

  Renderer reused(ml);
  ASSERT_TRUE(reused.Render(o, KernelsNamed("auto")).ok());
  auto again = reused.Render(o, KernelsNamed("auto"));            // reuses the tables
  ASSERT_TRUE(reused.Render(zoomed, KernelsNamed("auto")).ok());  // rebuilds
  auto back = reused.Render(o, KernelsNamed("auto"));             // rebuilds for the first view
  Renderer fresh(ml);
  auto expect = fresh.Render(o, KernelsNamed("auto"));
  ASSERT_TRUE(again.ok() && back.ok() && expect.ok());
  EXPECT_TRUE(test::SameFrame(again.value(), expect.value()));
  EXPECT_TRUE(test::SameFrame(back.value(), expect.value()));
}

TEST(Render, EightBitSamplesGiveTheImageOfTheSameValuesInSixteenBits) {
  // 8-bit volumes take each cube's support, P - iso, from a 256-entry table; 16-bit ones convert
  // every sample (as bricks do for both). The same values must give the same frame, bit for bit,
  // at an isovalue that is no sample value and at one that is.
  Result<Volume> blocks = MakeBuiltin("blocks:40");
  ASSERT_TRUE(blocks.ok());
  ASSERT_EQ(blocks->type(), SampleType::kUInt8);
  Volume wide(blocks->dims(), SampleType::kUInt16, blocks->spacing());
  const auto& d = blocks->dims();
  for (std::int64_t k = 0; k < d[2]; ++k)
    for (std::int64_t j = 0; j < d[1]; ++j)
      for (std::int64_t i = 0; i < d[0]; ++i) wide.Set(i, j, k, blocks->At(i, j, k));
  Renderer narrow_renderer(blocks.value()), wide_renderer(wide);
  for (double iso : {100.3, 100.0})
    for (Precision precision : {Precision::kFloat, Precision::kDouble})
      for (int leaf : {1, 4}) {
        RenderOptions o = Options(iso, 90, RayMode::kExact, precision);
        o.camera.dir = {0.3, 1, 0.45};
        o.leaf_edge = leaf;
        auto a = narrow_renderer.Render(o, KernelsNamed("auto"));
        auto b = wide_renderer.Render(o, KernelsNamed("auto"));
        ASSERT_TRUE(a.ok() && b.ok());
        EXPECT_GT(a->stats.relevant_rays, 500);
        EXPECT_TRUE(test::SameFrame(a.value(), b.value())) << "iso " << iso << " leaf " << leaf;
      }
}

TEST(Render, CoefficientsOnlyForCubesWithPendingRays) {
  // S is computed lazily: cubes reached with no pending ray in their footprint are counted idle
  // and skipped. Computing S for them too changes nothing in the image. Bricks of small cubes
  // reach their cubes through their pending pixels' rays (ProcessBrickPixels): none is idle, and
  // the eager frame (the experimental walk, cube by cube) computes S for the same cubes with
  // pairs plus its idle ones.
  Result<Volume> blocks = MakeBuiltin("blocks:40");
  ASSERT_TRUE(blocks.ok());
  Renderer r(blocks.value());
  for (int leaf : {1, 4}) {
    RenderOptions o = Options(100, 100, RayMode::kExact, Precision::kFloat);
    o.leaf_edge = leaf;
    auto lazy = r.Render(o, KernelsNamed("auto"));
    o.experimental.lazy_coefficients = false;
    auto eager = r.Render(o, KernelsNamed("auto"));
    ASSERT_TRUE(lazy.ok() && eager.ok());
    EXPECT_TRUE(test::SameFrame(lazy.value(), eager.value()));
    if (leaf == 1) {
      EXPECT_GT(lazy->stats.work.cubes_idle, 0);
    } else {
      EXPECT_EQ(lazy->stats.work.cubes_idle, 0);
      EXPECT_GT(eager->stats.work.cubes_idle, 0);
    }
    EXPECT_EQ(lazy->stats.work.cubes_eager, 0);
    EXPECT_EQ(eager->stats.work.cubes_eager, eager->stats.work.cubes_idle);
    EXPECT_EQ(eager->stats.work.cubes_visited, lazy->stats.work.cubes_visited);
  }
}

TEST(Render, DirectAndPolynomialCrossingsAgree) {
  // Eq. (1b) sampled directly and C_n then eq. (3): the same samples, so the same image up to
  // rounding (coverage on ≤ 0.05% of hit pixels, positions within 1e-4 voxel elsewhere).
  const Volume ml = MakeMarschnerLobb(41);
  Renderer r(ml);
  for (RayMode rays : {RayMode::kQuantized, RayMode::kExact}) {
    RenderOptions o = Options(0.5, 160, rays, Precision::kFloat);
    o.crossing = Crossing::kPolynomial;
    auto poly = r.Render(o, ScalarKernels());
    o.crossing = Crossing::kDirect;
    auto direct = r.Render(o, ScalarKernels());
    ASSERT_TRUE(poly.ok() && direct.ok());
    const test::FrameDiff d = test::DiffFrames(poly.value(), direct.value(), 1e-4);
    EXPECT_LE(d.coverage, d.hits / 2000 + 1);
    EXPECT_LE(d.far, d.hits / 2000 + 1);
  }
}

}  // namespace
}  // namespace pcube

namespace pcube {
namespace {

// The frame's counters always; with `work`, also what the tiles did (TraversalWork), which is
// the same for any thread count but depends on the tile size.
void ExpectSameCounters(const FrameStats& a, const FrameStats& b, bool work, const std::string& what) {
  EXPECT_EQ(a.relevant_rays, b.relevant_rays) << what;
  EXPECT_EQ(a.ray_cube_pairs, b.ray_cube_pairs) << what;
  EXPECT_EQ(a.pairs_bounded, b.pairs_bounded) << what;
  if (!work) return;
  EXPECT_EQ(a.work.cubes_visited, b.work.cubes_visited) << what;
  EXPECT_EQ(a.work.cubes_culled, b.work.cubes_culled) << what;
  EXPECT_EQ(a.work.cubes_idle, b.work.cubes_idle) << what;
  EXPECT_EQ(a.work.pairs_discarded, b.work.pairs_discarded) << what;
  EXPECT_EQ(a.work.nodes_visited, b.work.nodes_visited) << what;
  EXPECT_EQ(a.work.nodes_culled, b.work.nodes_culled) << what;
  EXPECT_EQ(a.work.nodes_outside, b.work.nodes_outside) << what;
  EXPECT_EQ(a.work.nodes_occluded, b.work.nodes_occluded) << what;
  EXPECT_EQ(a.tiles, b.tiles) << what;
}

TEST(Render, FrameBuffersStartOnCacheLines) {
  // With 64-pixel tiles and a width that is a multiple of 64, every tile's row segment of every
  // buffer (1, 3, 4 or 12 bytes per pixel) starts and ends on a cache line when the buffer does:
  // parallel tiles then never write to one line (no false sharing on the frame buffer).
  Result<Volume> ml = MakeBuiltin("ml:17");
  ASSERT_TRUE(ml.ok());
  Renderer r(ml.value());
  Frame f;
  ASSERT_TRUE(r.Render(Options(0.5, 128, RayMode::kExact), KernelsNamed("auto"), *MakeTileExecutor(2), &f).ok());
  const auto line = [](const void* p) { return reinterpret_cast<std::uintptr_t>(p) % 64; };
  EXPECT_EQ(line(f.hit.data()), 0u);
  EXPECT_EQ(line(f.t.data()), 0u);
  EXPECT_EQ(line(f.position.data()), 0u);
  EXPECT_EQ(line(f.normal.data()), 0u);
  EXPECT_EQ(line(f.rgb.data()), 0u);
}

TEST(Render, StatisticsAreDeterministicAndTilesAddUp) {
  // The frame's counters are the same for any tile size and thread count; the work counters are
  // the same for any thread count at a given tile size; per-tile counters and work add up to the
  // frame's. Sampled roots with the Bernstein bound on, so that pairs_bounded counts something
  // (crossings found per cube), and exact roots (crossings found per batch of pairs, some of
  // them queued behind a hit and discarded).
  Result<Volume> blocks = MakeBuiltin("blocks:48");
  ASSERT_TRUE(blocks.ok());
  Renderer r(blocks.value());
  for (Roots roots : {Roots::kSampled, Roots::kExact}) {
    RenderOptions o = Options(100, 150, roots == Roots::kSampled ? RayMode::kQuantized : RayMode::kExact, Precision::kFloat);
    o.roots = roots;
    o.experimental.bound_skip = BoundSkip::kOn;  // the bound decides sampled pairs
    const Frame reference = r.Render(o, KernelsNamed("auto")).value();
    EXPECT_EQ(reference.stats.pairs_bounded > 0, roots == Roots::kSampled);
    EXPECT_EQ(reference.stats.work.pairs_discarded > 0, roots == Roots::kExact);
    EXPECT_GT(reference.stats.relevant_rays, 0);
    for (int tile : {16, 33, 64, 150}) {
      o.tile = tile;
      const std::string what = std::string(roots == Roots::kSampled ? "sampled" : "exact") + " roots, tile " + std::to_string(tile);
      Frame first;
      ASSERT_TRUE(r.Render(o, KernelsNamed("auto"), *MakeTileExecutor(1), &first).ok());
      ExpectSameCounters(reference.stats, first.stats, false, what);
      FrameStats sum;
      for (const auto& ts : first.tile_stats) sum.Add(ts);
      sum.tiles = first.stats.tiles;
      ExpectSameCounters(sum, first.stats, true, "tile sums, " + what);
      for (int threads : {2, 3, 8}) {
        Frame f;
        ASSERT_TRUE(r.Render(o, KernelsNamed("auto"), *MakeTileExecutor(threads), &f).ok());
        ExpectSameCounters(first.stats, f.stats, true, std::to_string(threads) + " threads, " + what);
        EXPECT_GT(f.stats.max_tile_ms, 0);
        EXPECT_LE(f.stats.mean_tile_ms, f.stats.max_tile_ms);
      }
    }
  }
}

TEST(Render, ExactRaysVisitOnlyCubesOverPixelCentres) {
  // A pixel's own ray crosses a cube only where the pixel's centre lies in the cube's
  // projection, so with exact rays a footprint needs no margin beyond rounding: zoomed out, where
  // a cube is a fraction of a pixel, the walk reaches few cubes without a pending ray (with the
  // quantized rays' half-pixel margin every cube reached would cover some pixel centre). The
  // object-order walk (`auto` marches rays this far out), with one-cube leaves, whose footprints
  // the walk tests, and bricks, whose cubes' footprints the batcher's pass over their pixels
  // tests: a cube holding no pixel centre counts as outside the tile, not idle, either way.
  const Volume ml = MakeMarschnerLobb(41);
  Renderer r(ml);
  for (int leaf : {1, 4})
    for (int size : {24, 64}) {
      RenderOptions o = Options(0.5, size, RayMode::kExact, Precision::kFloat);
      o.walk = Walk::kCubes;
      o.leaf_edge = leaf;
      auto f = r.Render(o, KernelsNamed("auto"));
      ASSERT_TRUE(f.ok());
      EXPECT_GT(f->stats.work.cubes_visited, 0);
      // (Half a pixel of margin: more idle cubes than visited ones at both sizes.)
      EXPECT_LE(4 * f->stats.work.cubes_idle, f->stats.work.cubes_visited) << "leaf " << leaf << ", " << size << "²";
    }
}

TEST(Render, BatchedPairsCountWhatThePerCubeWalkComputes) {
  // Exact roots find crossings a batch of pairs at a time, and pairs queued behind a hit on
  // their pixel are discarded; sampled roots with the direct crossing find them per cube, with
  // nothing queued behind a hit. On these smooth volumes sampling finds every first crossing in
  // the same cube as the exact roots (the same hit pixels; not so on the blocks, whose crossings
  // lie on cube faces), so the pairs up to each pixel's hit are the same: ray_cube_pairs must
  // agree, and the discarded pairs are counted apart.
  for (const char* name : {"sphere:33", "sphere:20", "ml:41"}) {
    Result<Volume> v = MakeBuiltin(name);
    ASSERT_TRUE(v.ok());
    Renderer r(v.value());
    RenderOptions o = Options(0.5, 160, RayMode::kExact, Precision::kFloat);
    o.roots = Roots::kSampled;
    o.crossing = Crossing::kDirect;
    o.experimental.bound_skip = BoundSkip::kOff;
    auto sampled = r.Render(o, KernelsNamed("auto"));
    o.roots = Roots::kExact;
    auto exact = r.Render(o, KernelsNamed("auto"));
    ASSERT_TRUE(sampled.ok() && exact.ok());
    const test::FrameDiff d = test::DiffFrames(sampled.value(), exact.value(), 0.05);
    EXPECT_EQ(d.coverage, 0) << name;
    EXPECT_EQ(sampled->stats.ray_cube_pairs, exact->stats.ray_cube_pairs) << name;
    EXPECT_EQ(sampled->stats.work.pairs_discarded, 0) << name;
    EXPECT_GT(exact->stats.work.pairs_discarded, 0) << name;
  }
}

}  // namespace
}  // namespace pcube

namespace pcube {
namespace {

TEST(Render, BrickedLeavesCullAPlateauOneCodeUnderIso) {
  // 16-bit samples of 40000 around a block of 40002, iso 40000.7: a cube of 40000s has its net's
  // top one code under iso, where a one-cube leaf's code culls it; a brick's cube, decided from
  // P − iso in float (40000 − 40000.7 rounds to −0.69999999), must be culled too — the same pairs
  // for every leaf size, precision and walk.
  Volume plateau({30, 28, 26}, SampleType::kUInt16, {1, 1, 1});
  for (std::int64_t k = 0; k < 26; ++k)
    for (std::int64_t j = 0; j < 28; ++j)
      for (std::int64_t i = 0; i < 30; ++i) {
        const bool block = i >= 9 && i < 21 && j >= 8 && j < 20 && k >= 7 && k < 19;
        plateau.Set(i, j, k, block ? 40002 : 40000);
      }
  Renderer r(plateau);
  for (Precision precision : {Precision::kFloat, Precision::kDouble})
    for (Walk walk : {Walk::kCubes, Walk::kRays}) {
      RenderOptions o = Options(40000.7, 96, RayMode::kExact, precision);
      o.camera.dir = {0.3, 1, 0.45};
      o.walk = walk;
      o.leaf_edge = 1;
      auto one = r.Render(o, KernelsNamed("auto"));
      ASSERT_TRUE(one.ok());
      EXPECT_GT(one->stats.relevant_rays, 500);
      for (int leaf : {2, 4, 8}) {
        o.leaf_edge = leaf;
        auto bricks = r.Render(o, KernelsNamed("auto"));
        ASSERT_TRUE(bricks.ok());
        EXPECT_TRUE(test::SameFrame(one.value(), bricks.value())) << "leaf " << leaf;
        EXPECT_EQ(one->stats.ray_cube_pairs, bricks->stats.ray_cube_pairs)
            << "leaf " << leaf << (precision == Precision::kFloat ? " float" : " double") << " walk " << WalkName(walk);
      }
    }
}

TEST(Render, BrickedLeavesGiveTheSameImage) {
  // Leaves of 1, 2, 4 and 8 cubes per edge: the cubes are still tested one by one against the
  // range of their own control net, by the same rule as a one-cube leaf. With exact rays the frame is bitwise the same (a pixel's first
  // hit does not depend on the order of cubes off its ray). Quantized rays can reach a pixel from
  // two neighbouring cubes (dilated lists), and a brick visits its cubes in another valid
  // front-to-back order than the octree, so there the first claim may differ by the
  // quantization error: coverage on ≤ 0.2% of hits, positions within 0.05 voxel but for 1% of
  // grazing hits (all within 0.25).
  Result<Volume> blocks = MakeBuiltin("blocks:45");
  ASSERT_TRUE(blocks.ok());
  Renderer r(blocks.value());
  // Views along each octant's diagonal sign pattern, so that every axis is walked both ways
  // (the cubes of a brick front to back along −x, −y and −z too).
  // Isovalue 100.5: one code below it is 100, the top of many cubes' nets (the blocks' 0 and 200
  // average to it), where a brick's cube must be culled as the one-cube leaf's code culls it.
  for (const Vec3& dir : {Vec3{0.3, 1, 0.45}, Vec3{-0.45, -1, -0.3}, Vec3{-1, 0.35, -0.2}})
    for (const auto& [rays, iso] :
         {std::pair{RayMode::kQuantized, 100.0}, std::pair{RayMode::kExact, 100.0}, std::pair{RayMode::kExact, 100.5}}) {
      RenderOptions o = Options(iso, 110, rays, Precision::kFloat);
      o.camera.dir = dir;
      o.leaf_edge = 1;
      auto reference = r.Render(o, KernelsNamed("auto"));
      ASSERT_TRUE(reference.ok());
      for (int leaf : {2, 4, 8}) {
        o.leaf_edge = leaf;
        auto f = r.Render(o, KernelsNamed("auto"));
        ASSERT_TRUE(f.ok());
        if (rays == RayMode::kExact) {
          EXPECT_TRUE(test::SameFrame(reference.value(), f.value()))
              << "leaf " << leaf << " dir " << dir[0] << "," << dir[1] << "," << dir[2];
          EXPECT_EQ(reference->stats.ray_cube_pairs, f->stats.ray_cube_pairs);
          continue;
        }
        const test::FrameDiff d = test::DiffFrames(reference.value(), f.value(), 0.05);
        EXPECT_LE(d.coverage, d.hits / 500 + 1) << "leaf " << leaf;
        EXPECT_LE(d.far, d.hits / 100 + 1) << "leaf " << leaf << " worst " << d.worst;
        EXPECT_LT(d.worst, 0.25) << "leaf " << leaf;
      }
    }
  RenderOptions bad;
  bad.leaf_edge = 3;
  EXPECT_NE(r.Render(bad, KernelsNamed("auto")).status().message().find("--leaf"), std::string::npos);
}

TEST(Render, BrickedLeavesKeepTheDomainsCaps) {
  // Marschner–Lobb at a low isovalue: the field lies above it over much of the domain's faces, so
  // many cubes there are wholly above the isovalue and are kept only because they touch the
  // boundary (a ray entering there hits the face: a cap). Bricks must keep them as one-cube
  // leaves do — whole rows of a brick can consist of such cubes.
  const Volume ml = MakeMarschnerLobb(33);
  Renderer r(ml);
  for (const Vec3& dir : {Vec3{0.3, 1, 0.45}, Vec3{-1, -0.2, 0.1}}) {
    RenderOptions o = Options(0.15, 96, RayMode::kExact, Precision::kFloat);
    o.camera.dir = dir;
    auto reference = r.Render(o, KernelsNamed("auto"));
    ASSERT_TRUE(reference.ok());
    std::int64_t caps = 0;
    for (std::uint8_t h : reference->hit) caps += h >= 2;
    EXPECT_GT(caps, 96 * 96 / 10);  // the test is about caps: there must be many
    for (int leaf : {2, 4, 8}) {
      o.leaf_edge = leaf;
      auto f = r.Render(o, KernelsNamed("auto"));
      ASSERT_TRUE(f.ok());
      EXPECT_TRUE(test::SameFrame(reference.value(), f.value())) << "leaf " << leaf;
    }
  }
}

}  // namespace
}  // namespace pcube

namespace pcube {
namespace {

TEST(Render, ValuesBeyondThePrecisionsLimitsAreRefusedWithTheirRange) {
  // The float kernels form P − iso and grow it by at most a few thousand: M = max |P − iso|
  // must lie in [1e-30, 1e30] for float, [1e-150, 1e150] for double.
  EXPECT_TRUE(CheckValueRange("v", -1e29, 1e29, 0, Precision::kFloat).ok());
  const Status big = CheckValueRange("v", -3e38, 3e38, 0, Precision::kFloat);
  ASSERT_FALSE(big.ok());
  EXPECT_NE(big.message().find("v: values -3e+38 .. 3e+38"), std::string::npos) << big.message();
  EXPECT_NE(big.message().find("--precision double"), std::string::npos);
  EXPECT_TRUE(CheckValueRange("v", -3e38, 3e38, 0, Precision::kDouble).ok());
  EXPECT_FALSE(CheckValueRange("v", 0, 1e-35, 5e-36, Precision::kFloat).ok());
  EXPECT_TRUE(CheckValueRange("v", 0, 1e-35, 5e-36, Precision::kDouble).ok());
  EXPECT_FALSE(CheckValueRange("v", 0, 1e200, 0, Precision::kDouble).ok());
  // An isovalue far outside the data is moved next to it: the far isovalue itself is no reason
  // to refuse (nothing is hit above the data, everything below it).
  EXPECT_TRUE(CheckValueRange("v", 0, 1, 1e300, Precision::kFloat).ok());
  EXPECT_TRUE(CheckValueRange("v", 0, 1, -1e300, Precision::kFloat).ok());
  EXPECT_EQ(EffectiveIsovalue(0.25, 0, 1), 0.25);
  EXPECT_EQ(EffectiveIsovalue(1e300, 0, 1), 2);
  EXPECT_EQ(EffectiveIsovalue(-1e300, 0, 1), -1);
  EXPECT_GT(EffectiveIsovalue(1e300, 1e38, 1e38), 1e38);  // a constant volume: still above it
  EXPECT_LT(EffectiveIsovalue(-1e300, 1e38, 1e38), 1e38);
  EXPECT_EQ(EffectiveIsovalue(5, 0, 0), 1);

  Volume v({3, 3, 3}, SampleType::kFloat32, {1, 1, 1});
  v.set_name("centre");
  v.Set(1, 1, 1, 3e38);
  RenderOptions o;
  o.iso = 1.5e38;
  o.camera.width = o.camera.height = 16;
  Renderer renderer(v);
  auto refused = renderer.Render(o, KernelsNamed("auto"));
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(refused.status().message().find("centre: values 0 .. 3e+38"), std::string::npos) << refused.status().message();
  o.precision = Precision::kDouble;
  auto rendered = renderer.Render(o, KernelsNamed("auto"));
  ASSERT_TRUE(rendered.ok()) << rendered.status().message();
  for (std::size_t p = 0; p < rendered->hit.size(); ++p) {
    if (!rendered->hit[p]) continue;
    for (int i = 0; i < 3; ++i) EXPECT_TRUE(std::isfinite(rendered->normal[3 * p + i]));
  }
  Volume nan({2, 2, 2}, SampleType::kFloat32, {1, 1, 1});
  nan.set_name("nan");
  nan.Set(0, 1, 0, std::nan(""));
  Renderer nan_renderer(nan);
  auto nan_frame = nan_renderer.Render(o, KernelsNamed("auto"));
  ASSERT_FALSE(nan_frame.ok());
  EXPECT_NE(nan_frame.status().message().find("nan: the volume has NaN or infinite samples"), std::string::npos);
}

TEST(Render, TheSpacingsScaleDividesOut) {
  const Volume ml = MakeMarschnerLobb(13);
  RenderOptions o;
  o.camera.width = o.camera.height = 24;
  o.camera.dir = {0.3, 1, 0.2};
  Renderer r0(ml);
  auto reference = r0.Render(o, ScalarKernels());
  ASSERT_TRUE(reference.ok());
  for (double scale : {1e300, 1e-300, 1e40}) {
    Volume scaled = MakeMarschnerLobb(13);
    scaled.set_spacing({2 * scale, scale, scale});
    Volume unit = MakeMarschnerLobb(13);
    unit.set_spacing({2, 1, 1});
    Renderer rs(scaled), ru(unit);
    auto a = rs.Render(o, ScalarKernels()), b = ru.Render(o, ScalarKernels());
    ASSERT_TRUE(a.ok() && b.ok()) << scale;
    EXPECT_EQ(a->rgb, b->rgb) << scale;
    EXPECT_EQ(a->t, b->t) << scale;
    EXPECT_DOUBLE_EQ(a->view.length_unit, 2 * scale);
  }
  Volume flat = MakeMarschnerLobb(13);
  flat.set_spacing({1, 1, 1e-7});
  Renderer rf(flat);
  auto refused = rf.Render(o, ScalarKernels());
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(refused.status().message().find("differ by more than"), std::string::npos) << refused.status().message();
}

TEST(Shading, NaNNeverBecomesATableIndex) {
  EXPECT_EQ(ToSrgb8(std::nan("")), 0);
  View view;
  view.forward = {0, 1, 0}, view.right = {1, 0, 0}, view.up = {0, 0, 1};
  view.t_near = 0, view.t_far = 1;
  const FrameShader shader(ShadingParams(), view);
  unsigned char rgb[3] = {7, 7, 7};
  const double nan = std::nan("");
  shader.ShadeHit({nan, nan, nan}, nan, rgb);  // crashed: NaN cast to a table index
  shader.ShadeHit({0, -1, 0}, nan, rgb);       // a NaN depth counts as the nearest
  unsigned char near[3];
  shader.ShadeHit({0, -1, 0}, 0, near);
  EXPECT_EQ(std::vector<int>(rgb, rgb + 3), std::vector<int>(near, near + 3));
}

// Every option enum's name parses back to it; any other name (another case, empty, a prefix)
// is refused with the choices listed, never mapped to a default.
template <typename E, typename NameFn, typename ParseFn>
void ExpectNamesRoundTrip(std::initializer_list<E> values, NameFn name, ParseFn parse) {
  for (E e : values) {
    const std::string text(name(e));
    auto back = parse(text);
    ASSERT_TRUE(back.ok()) << text;
    EXPECT_EQ(back.value(), e) << text;
    for (const std::string& bad :
         {std::string(), text.substr(0, 1), text + "x", std::string(1, static_cast<char>(std::toupper(text[0]))) + text.substr(1)}) {
      auto refused = parse(bad);
      EXPECT_FALSE(refused.ok()) << "'" << bad << "'";
      if (!refused.ok()) {
        EXPECT_NE(refused.status().message().find("'" + bad + "'"), std::string::npos) << refused.status().message();
        EXPECT_NE(refused.status().message().find(text), std::string::npos) << refused.status().message();
      }
    }
  }
}

TEST(Options, EnumNamesParseBackAndNothingElseDoes) {
  ExpectNamesRoundTrip({Filter::kQuadratic, Filter::kTrilinear}, FilterName, ParseFilter);
  ExpectNamesRoundTrip({RayMode::kQuantized, RayMode::kExact}, RayModeName, ParseRayMode);
  ExpectNamesRoundTrip({Precision::kFloat, Precision::kDouble}, PrecisionName, ParsePrecision);
  ExpectNamesRoundTrip({Crossing::kPolynomial, Crossing::kDirect}, CrossingName, ParseCrossing);
  ExpectNamesRoundTrip({Roots::kSampled, Roots::kExact}, RootsName, ParseRoots);
  ExpectNamesRoundTrip({BoundSkip::kAuto, BoundSkip::kOn, BoundSkip::kOff}, BoundSkipName, ParseBoundSkip);
  EXPECT_EQ(ParseBoundSkip("sometimes").status().message(), "unknown bound-skip setting 'sometimes' (choose auto, on or off)");
}

// A moved-from Renderer refuses to render with a message; the one it was moved to renders.
TEST(Render, AMovedFromRendererRefusesWithAMessage) {
  const Volume v = MakeMarschnerLobb(17);
  Renderer first(v);
  RenderOptions o;
  o.camera.width = o.camera.height = 32;
  Renderer second(std::move(first));
  auto moved_from = first.Render(o);  // NOLINT(bugprone-use-after-move): the case under test
  ASSERT_FALSE(moved_from.ok());
  EXPECT_NE(moved_from.status().message().find("moved from"), std::string::npos);
  auto frame = second.Render(o);
  ASSERT_TRUE(frame.ok()) << frame.status().message();
  EXPECT_GT(frame->stats.relevant_rays, 0);
}

}  // namespace
}  // namespace pcube
