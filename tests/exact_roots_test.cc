// Exact first crossings (pcube/exact_roots.h): constructed polynomials, thin features that the
// paper's sampling misses, and random volumes against an independent fine march of eq. (1a).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>

#include "pcube/camera.h"
#include "pcube/internal/exact_roots.h"
#include "pcube/io.h"
#include "pcube/kernel.h"
#include "pcube/prefilter.h"
#include "pcube/kernel_registry.h"
#include "pcube/render.h"
#include "pcube/internal/kernel_reference.h"
#include "test_util.h"

namespace pcube {
namespace {

// Monomial coefficients of Π (t - r_i) · scale, degree ≤ 6.
std::vector<double> FromRoots(std::vector<double> roots, double scale) {
  std::vector<double> c(7, 0.0);
  c[0] = scale;
  for (double r : roots) {
    for (int n = 6; n >= 1; --n) c[n] = c[n - 1] - r * c[n];
    c[0] = -r * c[0];
  }
  return c;
}

TEST(ExactRoots, BernsteinFormEvaluatesTheSamePolynomial) {
  std::mt19937 rng(90);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int trial = 0; trial < 200; ++trial) {
    double c[7], b[7];
    for (double& x : c) x = u(rng);
    MonomialToBernstein(c, b);
    EXPECT_NEAR(b[0], c[0], 1e-14);  // B(0) = h(0)
    double sum = 0;
    for (double x : c) sum += x;
    EXPECT_NEAR(b[6], sum, 1e-13);  // B(1) = h(1)
    const double t = 0.37;
    const double binom[7] = {1, 6, 15, 20, 15, 6, 1};
    double bern = 0;
    for (int k = 0; k <= 6; ++k) bern += binom[k] * std::pow(t, k) * std::pow(1 - t, 6 - k) * b[k];
    EXPECT_NEAR(bern, EvaluateRayPolynomial(c, t), 1e-13);
  }
}

TEST(ExactRoots, FindsTheFirstCrossingOfConstructedPolynomials) {
  // h = -(t-0.3)(t-0.31)(...) variants; h - iso ≥ 0 between the two close roots.
  const auto narrow = FromRoots({0.3, 0.31}, -1.0);  // above iso only on [0.3, 0.31]
  EXPECT_NEAR(ExactFirstCrossingRef(narrow.data()), 0.3, 1e-10);
  double tau_sampled = FirstCrossingRef(narrow.data(), 16);
  EXPECT_EQ(tau_sampled, kNoCrossing);               // between samples 4/16 and 5/16: the paper misses it
  const auto touch = FromRoots({0.55, 0.55}, -1.0);  // -(t-0.55)²: touches iso at 0.55
  EXPECT_NEAR(ExactFirstCrossingRef(touch.data()), 0.55, 1e-6);
  // Touches with exact coefficients, where h = 0 only at r and rounding decides the sign of
  // every Bernstein coefficient near it (which used to lose the touch in two cases of three):
  // found within twice √(64ε·Σ|c| / |h″|) of r (the band, loosened by the hull), in double and float.
  for (double r : {0.5, 0.25, 0.75, 0.125, 0.375, 0.3}) {
    const double c[7] = {-r * r, 2 * r, -1, 0, 0, 0, 0};
    float f[7];
    for (int i = 0; i < 7; ++i) f[i] = static_cast<float>(c[i]);
    const double mag = r * r + 2 * r + 1;
    EXPECT_NEAR(ExactFirstCrossingRef(c), r, 2 * std::sqrt(64 * 2.2e-16 * mag / 2) + 1e-12) << r;
    EXPECT_NEAR(ExactFirstCrossingRef(f), r, 2 * std::sqrt(64 * 1.2e-7 * mag / 2) + 1e-6) << r;
  }
  const auto at_end = FromRoots({1.0}, 1.0);  // t - 1: reaches iso at t = 1 exactly
  EXPECT_NEAR(ExactFirstCrossingRef(at_end.data()), 1.0, 1e-10);
  const auto never = FromRoots({1.2, -0.4}, 1.0);  // (t-1.2)(t+0.4) < 0 on [0,1]
  EXPECT_EQ(ExactFirstCrossingRef(never.data()), kNoCrossing);
  const auto above = FromRoots({-0.1}, 1.0);  // t + 0.1 ≥ 0 at entry
  EXPECT_EQ(ExactFirstCrossingRef(above.data()), 0.0);
  const auto several = FromRoots({0.2, 0.4, 0.6, 0.8, 0.9, 0.95}, -1.0);  // sign changes at each
  EXPECT_NEAR(ExactFirstCrossingRef(several.data()), 0.2, 1e-10);
  // Float: within the stated 2^-20 in t.
  float nf[7];
  for (int i = 0; i < 7; ++i) nf[i] = static_cast<float>(narrow[i]);
  EXPECT_NEAR(ExactFirstCrossingRef(nf), 0.3f, 4.0f / (1 << 20));
}

// Newton in a bracket with one crossing converges in a few steps in float, also when the step
// near the root rounds to t itself (which once counted as leaving the bracket and bisected away:
// 16–25 steps on the CT head's quadratics, whose coefficients are in the tens). Quadratics and
// cubics with one root in (0, 1) at the magnitudes of 8-bit data minus an isovalue.
TEST(ExactRoots, NewtonConvergesInAFewStepsInFloat) {
  std::mt19937 rng(92);
  std::uniform_real_distribution<double> root(0.02, 0.98), scale(0.01, 30), bend(-0.4, 0.4);
  const float tol = ExactRootTolerance<float>::kT;
  int worst = 0, total = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    const double r = root(rng), k = scale(rng), a = bend(rng), b = trial % 2 ? bend(rng) : 0.0;
    // k (t − r)(1 + a t + b t²): one root at r in [0, 1] (1 + a t + b t² > 0 there).
    const auto cd = FromRoots({r}, k);
    double c2[7] = {};
    for (int i = 0; i < 2; ++i) {
      c2[i] += cd[i];
      c2[i + 1] += a * cd[i];
      c2[i + 2] += b * cd[i];
    }
    float c[7], bern[7];
    for (int i = 0; i < 7; ++i) c[i] = static_cast<float>(c2[i]);
    MonomialToBernstein(c, bern);
    int steps = 0;
    const float t = detail::NewtonInBracket(c, 0.0f, 1.0f, tol, bern[0], bern[6], &steps);
    EXPECT_NEAR(t, r, 2 * tol + 1e-6 * r) << "trial " << trial;
    worst = std::max(worst, steps);
    total += steps;
  }
  EXPECT_LE(worst, 8);
  EXPECT_LE(total, 2000 * 5);
}

TEST(ExactRoots, RandomPolynomialsAgreeWithAFineScan) {
  // The first sign change found by scanning 200 000 points is never before the exact answer by
  // more than the scan step, and never missed.
  std::mt19937 rng(91);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int trial = 0; trial < 300; ++trial) {
    double c[7];
    for (double& x : c) x = u(rng);
    c[0] = -std::fabs(c[0]) - 1e-3;
    const double exact = ExactFirstCrossingRef(c);
    double scan = kNoCrossing;
    const int n = 200000;
    for (int i = 1; i <= n; ++i) {
      if (EvaluateRayPolynomial(c, double(i) / n) >= 0) {
        scan = double(i) / n;
        break;
      }
    }
    if (scan == kNoCrossing) {
      // Only a touch narrower than the scan step may be found without the scan seeing it.
      if (exact != kNoCrossing) {
        EXPECT_GT(EvaluateRayPolynomial(c, exact), -1e-9);
      }
      continue;
    }
    ASSERT_NE(exact, kNoCrossing) << trial;
    EXPECT_LE(exact, scan + 1e-12);
    EXPECT_GE(exact, scan - 1.0 / n - 1e-12);
  }
}

TEST(ExactRoots, ThinFeaturesThatSamplingMissesAreFound) {
  // A peak, a ridge and a sheet (one bright voxel, a line and a plane of them) with the
  // isovalue just below each one's filtered maximum: the surfaces are thin shells, about a
  // hundredth of a voxel across, that 16 samples per cube step over on most rays.
  struct Feature {
    const char* name;
    int kind;  // 0 peak, 1 ridge along x, 2 sheet y = 4
  };
  for (const Feature& feature : {Feature{"peak", 0}, Feature{"ridge", 1}, Feature{"sheet", 2}}) {
    Volume v({9, 9, 9}, SampleType::kFloat32, {1, 1, 1});
    for (int k = 0; k < 9; ++k)
      for (int j = 0; j < 9; ++j)
        for (int i = 0; i < 9; ++i) {
          // 1000 on the feature and 600 beside it at y + 1: the filtered maximum then lies off
          // the cube's centre along the view (y), between two of the 16 sample points.
          const bool on = feature.kind == 0 ? (i == 4 && k == 4) : feature.kind == 1 ? (k == 4) : true;
          if (on && j == 4) v.Set(i, j, k, 1000);
          if (on && j == 5) v.Set(i, j, k, 600);
        }
    // The maximum along y through the feature's voxel (x, z at the voxel centre).
    double peak = 0;
    for (int s = 0; s <= 2000; ++s) peak = std::max(peak, EvaluateFieldDirect(v, Filter::kQuadratic, 4, 3.5 + s / 1000.0, 4));
    Renderer r(v);
    RenderOptions o;
    o.iso = peak - 0.02;  // {h ≥ iso} is then a shell about 0.01 voxel thick
    o.rays = RayMode::kExact;
    o.camera.width = o.camera.height = 64;
    o.camera.dir = {0.02, 1, 0.03};
    o.camera.zoom = feature.kind == 0 ? 100 : 25;  // ≈ 0.0025 / 0.01 voxel per pixel at the centre
    o.roots = Roots::kSampled;
    auto sampled = r.Render(o, KernelsNamed("auto"));
    o.roots = Roots::kExact;
    auto exact = r.Render(o, KernelsNamed("auto"));
    ASSERT_TRUE(sampled.ok() && exact.ok());
    std::int64_t exact_hits = 0, sampled_hits = 0, only_sampled = 0;
    for (std::size_t p = 0; p < exact->hit.size(); ++p) {
      exact_hits += exact->hit[p] != 0;
      sampled_hits += sampled->hit[p] != 0;
      only_sampled += sampled->hit[p] && !exact->hit[p];
      if (exact->hit[p]) {
        const float* x = &exact->position[3 * p];
        EXPECT_NEAR(EvaluateFieldDirect(v, Filter::kQuadratic, x[0], x[1], x[2]), o.iso, 1e-4 * o.iso) << feature.name;
      }
    }
    EXPECT_GT(exact_hits, 10) << feature.name;
    EXPECT_LT(2 * sampled_hits, exact_hits) << feature.name << ": sampling should miss most of the thin shell";
    EXPECT_EQ(only_sampled, 0) << feature.name;
  }
}

TEST(ExactRoots, RandomVolumesMissNothingAgainstAFineMarch) {
  // Exact rays and exact roots against a march of eq. (1a) along each pixel's ray in steps of
  // 1/400 voxel (double): every pixel the march finds, exact mode finds, at the same t within
  // the march's step; pixels only exact mode finds must touch iso within a narrow band.
  for (std::uint32_t seed : {92u, 93u}) {
    const Volume v = test::RandomVolume({6, 6, 6}, SampleType::kFloat32, 0, 1, seed);
    Renderer r(v);
    RenderOptions o;
    o.iso = 0.62;
    o.rays = RayMode::kExact;
    o.roots = Roots::kExact;
    o.precision = Precision::kDouble;
    o.camera.width = o.camera.height = 40;
    o.camera.dir = {0.4, 1, 0.25};
    auto f = r.Render(o, KernelsNamed("auto"));
    ASSERT_TRUE(f.ok());
    const View& view = f->view;
    int march_hits = 0;
    for (int py = 0; py < f->height; ++py)
      for (int px = 0; px < f->width; ++px) {
        const std::size_t p = static_cast<std::size_t>(py) * f->width + px;
        double t_hit = -1;
        const double dt = 1.0 / 400;
        // The march starts exactly where the ray enters the domain [-½, 5½]³ (a ray entering
        // above iso hits there) and ends where it leaves.
        const Vec3 o0 = view.RayPoint(px, py, 0);
        const double centre[3] = {o0[0] - 2.5, o0[1] - 2.5, o0[2] - 2.5}, half[3] = {3, 3, 3};
        double t0, t1;
        if (!BoxInterval(centre, view.dir.data(), half, &t0, &t1)) continue;
        for (double t = t0; t <= t1; t += dt) {
          const Vec3 q = view.RayPoint(px, py, t);
          if (EvaluateFieldDirect(v, Filter::kQuadratic, q[0], q[1], q[2]) >= o.iso) {
            t_hit = t;
            break;
          }
        }
        if (t_hit >= 0) {
          ++march_hits;
          ASSERT_TRUE(f->hit[p]) << "missed pixel " << px << "," << py;
          EXPECT_LE(f->t[p], t_hit + 1e-6);
          if (f->t[p] < t_hit - dt - 1e-6) {
            // Earlier than the march: a sliver the march stepped over; it must be a crossing.
            const float* x = &f->position[3 * p];
            EXPECT_NEAR(EvaluateFieldDirect(v, Filter::kQuadratic, x[0], x[1], x[2]), o.iso, 1e-5);
          }
        } else if (f->hit[p]) {
          const float* x = &f->position[3 * p];
          EXPECT_NEAR(EvaluateFieldDirect(v, Filter::kQuadratic, x[0], x[1], x[2]), o.iso, 1e-3);
        }
      }
    EXPECT_GT(march_hits, 100);
  }
}

// Exact roots with each path they combine with: exact and quantized rays, the quadratic and the
// trilinear filter, and a prefiltered volume (whose coefficients the field is made of). Exact
// rays: every pixel a march of eq. (1a) in steps of 1/60 voxel finds is hit no later than the
// march (within a step), and every hit off the domain faces lies on the isosurface within
// 1e-4 of the data range. Quantized rays: near the exact-ray frame (coverage on 0.5% of the
// hits; positions within 0.05 voxel but for 5% of grazing hits, all within 0.5).
// The float pipeline's exact roots against the double pipeline's (the scalar reference in
// double): where both hit the surface (caps aside), the hit points agree to 1e-5 voxel at the
// 99th percentile, and coverage differs on at most 0.1% of the hit pixels (rays grazing a
// surface, where one rounding finds a double root the other does not).
TEST(ExactRoots, FloatHitsLieWithin1e5VoxelOfTheDoubleFrame) {
  struct Case {
    const char* name;
    double iso;
    Vec3 dir;
  };
  for (const Case& c : {Case{"ml:41", 0.5, Vec3{0.2, 0.5, -1}}, Case{"sphere:33", 0.5, Vec3{-0.3, 0.5, 1}},
                        Case{"blocks:40", 100, Vec3{0.7, 0.2, 1}}}) {
    Result<Volume> v = MakeBuiltin(c.name);
    ASSERT_TRUE(v.ok()) << v.status().message();
    Renderer r(v.value());
    RenderOptions o;
    o.iso = c.iso;
    o.roots = Roots::kExact;
    o.rays = RayMode::kExact;
    o.camera.width = o.camera.height = 160;
    o.camera.dir = c.dir;
    o.precision = Precision::kFloat;
    auto single = r.Render(o, KernelsNamed("auto"));
    o.precision = Precision::kDouble;
    auto twice = r.Render(o, KernelsNamed("scalar"));
    ASSERT_TRUE(single.ok() && twice.ok());
    std::vector<double> distance;
    std::int64_t hits = 0, coverage = 0;
    for (std::size_t p = 0; p < single->hit.size(); ++p) {
      hits += twice->hit[p] != 0;
      coverage += (single->hit[p] != 0) != (twice->hit[p] != 0);
      if (single->hit[p] != 1 || twice->hit[p] != 1) continue;
      double d2 = 0;
      for (int a = 0; a < 3; ++a) {
        const double d = static_cast<double>(single->position[3 * p + a]) - static_cast<double>(twice->position[3 * p + a]);
        d2 += d * d;
      }
      distance.push_back(std::sqrt(d2));
    }
    ASSERT_GT(distance.size(), 1000u) << c.name;
    std::sort(distance.begin(), distance.end());
    const double p99 = distance[distance.size() * 99 / 100];
    std::printf("%s: %zu surface hits, float vs double: median %.2e p99 %.2e max %.2e voxel; coverage differs on %lld\n", c.name,
                distance.size(), distance[distance.size() / 2], p99, distance.back(), static_cast<long long>(coverage));
    EXPECT_LE(p99, 1e-5) << c.name;
    EXPECT_LE(coverage, hits / 1000) << c.name;
  }
}

TEST(ExactRoots, EveryFilterRayModeAndPrefilterAgreeWithAFineMarch) {
  // A wavy blob well inside the domain (no caps): 5 − |p − c| plus ripples of 0.8.
  Volume ml({14, 14, 14}, SampleType::kFloat32, {1, 1, 1});
  for (int k = 0; k < 14; ++k)
    for (int j = 0; j < 14; ++j)
      for (int i = 0; i < 14; ++i) {
        const double x = i - 6.5, y = j - 6.5, z = k - 6.5;
        ml.Set(i, j, k, 5 - std::sqrt(x * x + y * y + z * z) + 0.8 * std::sin(1.3 * x) * std::sin(1.1 * y) * std::sin(0.9 * z));
      }
  const Volume prefiltered = PrefilterQuadratic(ml);
  struct Combo {
    const Volume* volume;
    Filter filter;
    const char* name;
  };
  for (const Combo& combo : {Combo{&ml, Filter::kQuadratic, "quadratic"}, Combo{&ml, Filter::kTrilinear, "trilinear"},
                             Combo{&prefiltered, Filter::kQuadratic, "prefiltered"}}) {
    const Volume& v = *combo.volume;
    const VolumeStats stats = ComputeStats(v);
    Renderer r(v);
    RenderOptions o;
    o.iso = 0;
    o.filter = combo.filter;
    o.roots = Roots::kExact;
    o.precision = Precision::kDouble;
    o.camera.width = o.camera.height = 80;
    o.camera.dir = {0.4, 1, 0.25};
    o.rays = RayMode::kExact;
    auto exact = r.Render(o, KernelsNamed("auto"));
    ASSERT_TRUE(exact.ok()) << exact.status().message();
    const Frame& f = exact.value();
    const double dt = 1.0 / 60;
    int march_hits = 0, on_surface = 0;
    for (int py = 0; py < f.height; ++py)
      for (int px = 0; px < f.width; ++px) {
        const std::size_t p = static_cast<std::size_t>(py) * f.width + px;
        const Vec3 o0 = f.view.RayPoint(px, py, 0);
        double centre[3], half[3], t0, t1;
        for (int a = 0; a < 3; ++a) {
          const double lo = DomainLow(o.filter), hi = DomainHigh(o.filter, v.dims()[a]);
          centre[a] = o0[a] - 0.5 * (lo + hi), half[a] = 0.5 * (hi - lo);
        }
        double t_hit = -1;
        if (BoxInterval(centre, f.view.dir.data(), half, &t0, &t1)) {
          for (double t = t0; t <= t1; t += dt) {
            const Vec3 q = f.view.RayPoint(px, py, t);
            if (EvaluateFieldDirect(v, o.filter, q[0], q[1], q[2]) >= o.iso) {
              t_hit = t;
              break;
            }
          }
        }
        if (t_hit >= 0) {
          ++march_hits;
          ASSERT_TRUE(f.hit[p]) << combo.name << ": missed pixel " << px << "," << py;
          EXPECT_LE(f.t[p], t_hit + 1e-5) << combo.name;
        }
        if (f.hit[p] == 1) {
          const float* x = &f.position[3 * p];
          EXPECT_NEAR(EvaluateFieldDirect(v, o.filter, x[0], x[1], x[2]), o.iso, 1e-4 * (stats.max - stats.min))
              << combo.name << " pixel " << px << "," << py;
          ++on_surface;
        }
      }
    EXPECT_GT(march_hits, 200) << combo.name;
    EXPECT_GT(on_surface, 100) << combo.name;

    o.rays = RayMode::kQuantized;
    auto quantized = r.Render(o, KernelsNamed("auto"));
    ASSERT_TRUE(quantized.ok());
    const test::FrameDiff d = test::DiffFrames(f, quantized.value(), 0.05);
    EXPECT_LE(d.coverage, d.hits / 200 + 1) << combo.name;
    EXPECT_LE(d.far, d.hits / 20 + 1) << combo.name << " worst " << d.worst;
    EXPECT_LT(d.worst, 0.5) << combo.name;
  }
}

}  // namespace
}  // namespace pcube
