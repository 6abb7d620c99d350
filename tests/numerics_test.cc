// Numerical stress and property tests (docs/numerics.md states the bounds and why they hold):
//   * whole frames against an independent double-precision march of eq. (1a) along every
//     pixel's ray, for view directions along the axes, the cube edges' diagonals and the body
//     diagonals (the template hexagon's degenerate cases: rays in cube faces, along edges,
//     through corners), on 8- and 16-bit data with isovalues near the extremes, equal to voxel
//     values, in flat regions, on 0/65535 checkerboards and constant volumes;
//   * zero-length and corner/edge segments through every kernel;
//   * index arithmetic of a 2048³ grid (no 32-bit overflow) without allocating one.
//
// The property checked on frames (exact roots): with δ = 1e-3 of the data range,
//   missed:   no pixel without a hit whose ray reaches h ≥ iso + δ;
//   extra:    no hit on a ray whose h stays below iso − δ;
//   first:    no sample before the hit's t (less one march step) with h ≥ iso + δ;
//   on it:    |h(hit) − iso| ≤ δ, or the hit is a cap on the domain boundary with h ≥ iso − δ.
// Everything inside the band ±δ is rounding (float h carries ~1e-6·Σ|P − iso|) or the march's
// own sampling (≤ Δ²/8 · |h''| between its samples).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "pcube/camera.h"
#include "pcube/io.h"
#include "pcube/kernel.h"
#include "pcube/kernel_registry.h"
#include "pcube/internal/octree.h"
#include "pcube/render.h"
#include "pcube/internal/kernel_reference.h"
#include "pcube/internal/synthetic.h"
#include "test_util.h"

namespace pcube {
namespace {

struct Scene {
  std::string name;
  Volume volume;
  double iso;
  std::vector<Vec3> dirs;
  int min_hits = 20;  // per 32² frame: the scene is not vacuous
};

// The degenerate directions of the template hexagon, and one generic.
const std::vector<Vec3> kAllDirs = {{1, 0, 0},  {0, 1, 0}, {0, 0, 1},   {0, 0, -1},        {1, 1, 0},
                                    {1, -1, 0}, {1, 1, 1}, {-1, 1, -1}, {0.31, 0.83, 0.47}};
const std::vector<Vec3> kFewDirs = {{0, 1, 0}, {1, 1, 0}, {1, 1, 1}};

Volume SmoothVolume(std::array<std::int64_t, 3> dims, SampleType type, double lo, double hi, std::uint32_t seed) {
  return MakeSmoothNoise(dims, type, lo, hi, seed);
}

std::pair<double, double> Range(const Volume& v) {
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (VoxelIndex i = 0; i < v.voxel_count(); ++i) lo = std::min(lo, v.AtIndex(i)), hi = std::max(hi, v.AtIndex(i));
  return {lo, hi};
}

std::vector<Scene> Scenes() {
  std::vector<Scene> s;
  {
    Volume v = SmoothVolume({18, 16, 14}, SampleType::kUInt8, 0, 255, 1);
    const double iso = v.At(9, 8, 7);  // exactly a voxel's value
    s.push_back({"8-bit, iso on a voxel value", std::move(v), iso, kAllDirs});
  }
  {
    Volume v = SmoothVolume({16, 14, 18}, SampleType::kUInt16, 0, 65535, 2);
    // Near the top of the 16-bit range: the 97th percentile of the samples (float h there
    // carries the largest absolute rounding, ~1e-7 · 27 · 65535).
    std::vector<double> values;
    for (VoxelIndex i = 0; i < v.voxel_count(); ++i) values.push_back(v.AtIndex(i));
    std::sort(values.begin(), values.end());
    const double iso = values[values.size() * 97 / 100] + 0.5;
    s.push_back({"16-bit, iso at the 97th percentile", std::move(v), iso, kAllDirs});
  }
  {
    Volume v = SmoothVolume({14, 14, 14}, SampleType::kUInt16, 0, 65535, 3);
    s.push_back({"16-bit, iso 0.5% above the minimum", std::move(v), 65535 * 0.005, kFewDirs});
  }
  {
    // Flat regions: a plateau of 100 inside 20, iso just above and exactly at the plateau.
    Volume v({16, 16, 16}, SampleType::kUInt8, {1, 1, 1});
    for (int k = 0; k < 16; ++k)
      for (int j = 0; j < 16; ++j)
        for (int i = 0; i < 16; ++i) v.Set(i, j, k, (i > 3 && i < 12 && j > 2 && j < 13 && k > 4 && k < 11) ? 100 : 20);
    Volume w = v;
    s.push_back({"plateau, iso just above it", std::move(v), 100.0 - 0.5, kFewDirs});
    s.push_back({"plateau, iso equal to it", std::move(w), 100.0, kFewDirs});
  }
  {
    Volume v({12, 12, 12}, SampleType::kUInt16, {1, 1, 1});
    for (int k = 0; k < 12; ++k)
      for (int j = 0; j < 12; ++j)
        for (int i = 0; i < 12; ++i) v.Set(i, j, k, (i + j + k) % 2 ? 65535 : 0);
    Volume w = v;
    s.push_back({"checkerboard 0/65535, iso at the middle", std::move(v), 32767.5, kFewDirs});
    // The field never reaches 65535 inside; only caps at corner voxels of 65535 can hit.
    s.push_back({"checkerboard 0/65535, iso at the maximum", std::move(w), 65535, kFewDirs, 0});
  }
  return s;
}

struct MarchResult {
  bool inside = false;                                        // the ray crosses the domain
  double max_g = -std::numeric_limits<double>::infinity();    // max of h − iso along the ray
  double t_strong = std::numeric_limits<double>::infinity();  // first t with h − iso ≥ δ
};

// Independent reference: eq. (1a) straight from the samples, in double, every 1/32 voxel
// along the ray inside the domain (and at its exit).
MarchResult March(const Volume& v, Filter f, const View& view, int px, int py, double iso, double delta) {
  MarchResult m;
  double q[3], d[3], h[3];
  const Vec3 o = view.RayPoint(px, py, 0);
  for (int a = 0; a < 3; ++a) {
    const double lo = DomainLow(f), hi = DomainHigh(f, v.dims()[a]);
    q[a] = o[a] - 0.5 * (lo + hi);
    h[a] = 0.5 * (hi - lo);
    d[a] = view.dir[a];
  }
  double s0, s1;
  if (!BoxInterval(q, d, h, &s0, &s1)) return m;
  m.inside = true;
  const double len = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
  const int n = std::max(1, static_cast<int>(std::ceil((s1 - s0) * len * 32)));
  for (int i = 0; i <= n; ++i) {
    const double t = s0 + (s1 - s0) * i / n;
    Vec3 p = view.RayPoint(px, py, t);
    for (int a = 0; a < 3; ++a) p[a] = std::clamp(p[a], DomainLow(f), DomainHigh(f, v.dims()[a]));
    const double g = EvaluateFieldDirect(v, f, p[0], p[1], p[2]) - iso;
    m.max_g = std::max(m.max_g, g);
    if (g >= delta && t < m.t_strong) m.t_strong = t;
  }
  return m;
}

bool OnBoundary(const Volume& v, Filter f, const float* p) {
  for (int a = 0; a < 3; ++a)
    if (std::fabs(p[a] - DomainLow(f)) < 1e-3 || std::fabs(p[a] - DomainHigh(f, v.dims()[a])) < 1e-3) return true;
  return false;
}

struct Violations {
  int missed = 0, extra = 0, late = 0, off_surface = 0, hits = 0;
};

Violations CheckFrame(const Scene& scene, const Frame& fr, double delta) {
  Violations bad;
  const Volume& v = scene.volume;
  const double march_step = 1.0 / 32;
  for (int py = 0; py < fr.height; ++py)
    for (int px = 0; px < fr.width; ++px) {
      const std::size_t p = static_cast<std::size_t>(py) * fr.width + px;
      const MarchResult m = March(v, Filter::kQuadratic, fr.view, px, py, scene.iso, delta);
      const bool hit = fr.hit[p] != 0;
      bad.hits += hit;
      if (!hit) {
        bad.missed += m.inside && m.max_g >= delta;
        continue;
      }
      if (!m.inside || m.max_g < -delta) {
        ++bad.extra;
        continue;
      }
      if (m.t_strong < fr.t[p] - 2 * march_step) ++bad.late;  // an earlier crossing was skipped
      const float* pos = &fr.position[3 * p];
      const double g = EvaluateFieldDirect(v, Filter::kQuadratic, pos[0], pos[1], pos[2]) - scene.iso;
      const bool cap = OnBoundary(v, Filter::kQuadratic, pos) && g >= -delta;
      if (!cap && std::fabs(g) > delta) ++bad.off_surface;
    }
  return bad;
}

TEST(Stress, FramesMissNothingAlongDegenerateDirections) {
  for (const Scene& scene : Scenes()) {
    const auto [lo, hi] = Range(scene.volume);
    const double delta = 1e-3 * std::max(hi - lo, 1.0);
    Renderer renderer(scene.volume);
    for (const Vec3& dir : scene.dirs) {
      for (const auto& [precision, kernel] : {std::pair{Precision::kFloat, "auto"}, std::pair{Precision::kDouble, "scalar"}}) {
        RenderOptions o;
        o.iso = scene.iso;
        o.roots = Roots::kExact;
        o.precision = precision;
        o.camera.width = o.camera.height = 32;
        o.camera.dir = dir;
        o.camera.up = std::fabs(dir[2]) > 0.9 ? Vec3{0, 1, 0} : Vec3{0, 0, 1};
        auto frame = renderer.Render(o, KernelsNamed(kernel));
        ASSERT_TRUE(frame.ok()) << frame.status().message();
        const Violations bad = CheckFrame(scene, frame.value(), delta);
        const std::string where = scene.name + ", dir " + std::to_string(dir[0]) + "," + std::to_string(dir[1]) + "," +
                                  std::to_string(dir[2]) + ", " + kernel;
        EXPECT_GE(bad.hits, scene.min_hits) << where;
        EXPECT_EQ(bad.missed, 0) << where;
        EXPECT_EQ(bad.extra, 0) << where;
        EXPECT_EQ(bad.late, 0) << where;
        EXPECT_EQ(bad.off_surface, 0) << where;
      }
    }
  }
}

TEST(Stress, ConstantVolumesHitEverywhereOrNowhere) {
  Volume v({9, 7, 8}, SampleType::kInt16, {1, 1, 1});
  for (int k = 0; k < 8; ++k)
    for (int j = 0; j < 7; ++j)
      for (int i = 0; i < 9; ++i) v.Set(i, j, k, -7);
  Renderer renderer(v);
  for (const Vec3& dir : kAllDirs) {
    RenderOptions o;
    o.camera.width = o.camera.height = 24;
    o.camera.dir = dir;
    o.camera.up = std::fabs(dir[2]) > 0.9 ? Vec3{0, 1, 0} : Vec3{0, 0, 1};
    // iso equal to the constant: h − iso is exactly 0 (S of a constant support minus iso is
    // exactly zero), so every ray that meets the domain hits where it enters, on a face.
    o.iso = -7;
    auto at = renderer.Render(o, KernelsNamed("auto"));
    ASSERT_TRUE(at.ok());
    int inside = 0;
    for (int py = 0; py < 24; ++py)
      for (int px = 0; px < 24; ++px) {
        const std::size_t p = static_cast<std::size_t>(py) * 24 + px;
        const MarchResult m = March(v, Filter::kQuadratic, at->view, px, py, o.iso, 1e-9);
        inside += m.inside;
        if (!at->hit[p]) continue;
        EXPECT_TRUE(OnBoundary(v, Filter::kQuadratic, &at->position[3 * p]));
        const float* nrm = &at->normal[3 * p];
        EXPECT_NEAR(nrm[0] * nrm[0] + nrm[1] * nrm[1] + nrm[2] * nrm[2], 1.0, 1e-4);
      }
    EXPECT_GT(inside, 50);
    // Pixels whose centre ray only grazes the domain's edge may go either way.
    EXPECT_NEAR(static_cast<double>(at->stats.relevant_rays), inside, 0.1 * inside) << dir[0] << dir[1] << dir[2];
    // Above the constant: no hit, and the root of the octree culls everything.
    o.iso = -6.5;
    auto above = renderer.Render(o, KernelsNamed("auto"));
    ASSERT_TRUE(above.ok());
    EXPECT_EQ(above->stats.relevant_rays, 0);
    EXPECT_EQ(above->stats.work.cubes_visited, 0);
  }
}

TEST(Property, FastPathsAgreeWithTheDoubleReferenceOnRandomScenes) {
  // Seeded random scenes (type, size, range, isovalue, view direction): the float fast path
  // (best SIMD target) against the double scalar reference, both with exact rays and roots.
  // A pixel may differ in hit/miss only if the ray's largest h − iso (double march) lies in the
  // band ±δ, δ = 1e-3 R; common hits agree within 1e-4 voxel.
  std::mt19937 rng(2026);
  constexpr SampleType kTypes[] = {SampleType::kUInt8, SampleType::kUInt16, SampleType::kInt16, SampleType::kFloat32};
  std::uniform_int_distribution<int> size(6, 14), type(0, 3);
  std::normal_distribution<double> normal(0, 1);
  std::uniform_real_distribution<double> unit(0, 1);
  int differing = 0, common = 0;
  for (int trial = 0; trial < 12; ++trial) {
    const SampleType t = kTypes[type(rng)];
    const double lo = t == SampleType::kInt16 ? -30000 : t == SampleType::kFloat32 ? -1 : 0;
    const double hi = t == SampleType::kUInt8 ? 255 : t == SampleType::kFloat32 ? 1 : 30000;
    const std::array<std::int64_t, 3> dims{size(rng), size(rng), size(rng)};
    Volume v = SmoothVolume(dims, t, lo, hi, static_cast<std::uint32_t>(rng()));
    std::vector<double> values;
    for (VoxelIndex i = 0; i < v.voxel_count(); ++i) values.push_back(v.AtIndex(i));
    std::sort(values.begin(), values.end());
    double iso = values[static_cast<std::size_t>((0.2 + 0.6 * unit(rng)) * static_cast<double>(values.size() - 1))];
    if (trial % 3 != 0) iso += 0.37 * (hi - lo) / 255;  // else exactly a voxel's value
    Vec3 dir{normal(rng), normal(rng), normal(rng)};
    if (trial % 4 == 1) dir = {0, 0, 1};  // along an axis: rays in cube faces
    const Scene scene{"random", std::move(v), iso, {dir}};
    const auto [vlo, vhi] = Range(scene.volume);
    const double delta = 1e-3 * std::max(vhi - vlo, 1e-6);
    Renderer renderer(scene.volume);
    RenderOptions o;
    o.iso = iso;
    o.roots = Roots::kExact;
    o.camera.width = o.camera.height = 28;
    o.camera.dir = dir;
    o.camera.up = std::fabs(dir[2]) > 0.9 * std::sqrt(dir[0] * dir[0] + dir[1] * dir[1] + dir[2] * dir[2]) ? Vec3{0, 1, 0}
                                                                                                           : Vec3{0, 0, 1};
    o.precision = Precision::kDouble;
    auto ref = renderer.Render(o, ScalarKernels());
    o.precision = Precision::kFloat;
    auto fast = renderer.Render(o, KernelsNamed("auto"));
    ASSERT_TRUE(ref.ok() && fast.ok());
    for (int py = 0; py < 28; ++py)
      for (int px = 0; px < 28; ++px) {
        const std::size_t p = static_cast<std::size_t>(py) * 28 + px;
        if ((ref->hit[p] != 0) != (fast->hit[p] != 0)) {
          ++differing;
          const MarchResult m = March(scene.volume, Filter::kQuadratic, ref->view, px, py, iso, delta);
          EXPECT_LE(std::fabs(m.max_g), delta) << "trial " << trial << " pixel " << px << "," << py;
          continue;
        }
        if (!ref->hit[p]) continue;
        ++common;
        for (int a = 0; a < 3; ++a) EXPECT_NEAR(fast->position[3 * p + a], ref->position[3 * p + a], 1e-4) << "trial " << trial;
      }
  }
  EXPECT_GT(common, 1000);
  EXPECT_LE(differing, common / 1000 + 2);
}

template <typename T>
void CheckDegenerateSegments(const CubeKernel<T>& k) {
  // Zero-length segments (a ray touching a cube at one point: h is constant along it), and
  // segments along an edge and through two corners. Reference: h in double from the same S.
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-0.5, 0.5), val(-1, 1);
  const double eps = std::numeric_limits<T>::epsilon();
  int checked = 0;
  for (int trial = 0; trial < 60; ++trial) {
    T support[kSupport], s[kSupport];
    for (T& x : support) x = static_cast<T>(trial % 3 == 0 ? std::round(val(rng) * 3) : val(rng));
    k.CubeCoefficients(Filter::kQuadratic, support, s);
    double mag = 0;
    for (T x : s) mag += std::fabs(static_cast<double>(x));
    std::vector<Segment<T>> segs;
    for (int r = 0; r < 9; ++r) {
      Segment<T> seg{};
      for (int a = 0; a < 3; ++a) seg.entry[a] = static_cast<T>(r < 8 ? ((r >> a) & 1 ? 0.5 : -0.5) : u(rng));
      segs.push_back(seg);  // a corner (r < 8) or an inside point, zero length
    }
    Segment<T> edge{{T(0.5), T(-0.5), T(-0.5)}, {T(0), T(0), T(1)}};
    Segment<T> diagonal{{T(-0.5), T(-0.5), T(-0.5)}, {T(1), T(1), T(1)}};
    segs.push_back(edge);
    segs.push_back(diagonal);
    const std::size_t n = segs.size();
    std::vector<T> tau_direct(n), tau_poly(n), tau_exact(n), c(n * kRayCoefficients);
    std::vector<int> step_direct(n), step_poly(n);
    k.FirstCrossingsDirect(s, segs.data(), n, 16, tau_direct.data(), step_direct.data());
    k.RayPolynomialsFromSegments(s, segs.data(), n, c.data());
    k.FirstCrossings(c.data(), n, 16, tau_poly.data(), step_poly.data());
    k.ExactFirstCrossings(c.data(), n, tau_exact.data());
    double sd[kSupport];
    for (int i = 0; i < kSupport; ++i) sd[i] = static_cast<double>(s[i]);
    const double band = 64 * eps * mag;
    for (std::size_t r = 0; r < n; ++r) {
      auto h_at = [&](double t) {
        const double p[3] = {segs[r].entry[0] + t * double(segs[r].delta[0]), segs[r].entry[1] + t * double(segs[r].delta[1]),
                             segs[r].entry[2] + t * double(segs[r].delta[2])};
        return EvaluateRef(sd, p);
      };
      if (r < 9) {  // zero length: a hit at t = 0 exactly when h(entry) ≥ iso
        const double h0 = h_at(0);
        if (std::fabs(h0) <= band) continue;
        ++checked;
        const T expect = h0 >= 0 ? T(0) : static_cast<T>(kNoCrossing);
        EXPECT_EQ(tau_direct[r], expect) << "r=" << r << " h=" << h0;
        EXPECT_EQ(tau_poly[r], expect) << "r=" << r << " h=" << h0;
        EXPECT_EQ(tau_exact[r], expect) << "r=" << r << " h=" << h0;
        continue;
      }
      // Edge and diagonal: the exact crossing is a root of h (or t = 0 with h(0) ≥ 0), and h
      // stays below the band before it.
      const double t = tau_exact[r];
      if (t == kNoCrossing) {
        for (int i = 0; i <= 256; ++i) EXPECT_LT(h_at(i / 256.0), band) << "missed, r=" << r;
        continue;
      }
      ++checked;
      EXPECT_TRUE(t == 0 ? h_at(0) >= -band : std::fabs(h_at(t)) <= 1e-3 * mag + band) << "r=" << r << " t=" << t;
      for (int i = 0; i < 256 && i / 256.0 < t - 1e-3; ++i) EXPECT_LT(h_at(i / 256.0), band) << "r=" << r;
    }
  }
  EXPECT_GT(checked, 300);
}

TEST(Stress, DegenerateSegmentsInEveryKernel) {
  CheckDegenerateSegments(*MakeScalarKernel<float>());
  CheckDegenerateSegments(*MakeScalarKernel<double>());
  for (const KernelTarget& t : KernelTargets()) {
    if (!t.supported) continue;
    SCOPED_TRACE(t.name);
    CheckDegenerateSegments(*MakeKernel<float>(t.name).value());
    CheckDegenerateSegments(*MakeKernel<double>(t.name).value());
  }
}

TEST(Stress, IndexArithmeticOf2048CubedGridsIsSixtyFourBit) {
  // 2048³ voxels = 2³³: every linear index and octree slot must be computed in 64 bits. The
  // layout is planned without allocating (8 GiB of samples, 16 GiB of leaves).
  const std::array<std::int64_t, 3> dims{2048, 2048, 2048};
  EXPECT_EQ(LinearIndex(dims, 2047, 2047, 2047), (std::int64_t{1} << 33) - 1);
  EXPECT_EQ(LinearIndex(dims, 0, 0, 1024), std::int64_t{1} << 32);
  EXPECT_EQ(LinearIndex({4096, 4096, 4096}, 4095, 4095, 4095), (std::int64_t{1} << 36) - 1);
  for (int leaf : {1, 2, 4, 8}) {
    const auto layout = MinMaxOctree::Plan(dims, leaf);
    const std::int64_t per_axis = 2048 / leaf;
    ASSERT_EQ(layout.dims[0][0], per_axis);
    EXPECT_EQ(layout.slots[0], per_axis * per_axis * per_axis);  // powers of two: no padding
    EXPECT_EQ(layout.dims.back(), (std::array<std::int64_t, 3>{1, 1, 1}));
    EXPECT_EQ(MinMaxOctree::Slot(layout.bricks[0], 0, per_axis - 1, per_axis - 1, per_axis - 1), layout.slots[0] - 1);
    // Distinct slots inside the storage for nodes near the far corner and across brick rows.
    std::vector<std::int64_t> seen;
    for (std::int64_t z : {per_axis - 2, per_axis - 1})
      for (std::int64_t y : {std::int64_t{0}, per_axis - 1})
        for (std::int64_t x : {std::int64_t{7}, std::int64_t{8}, per_axis - 1}) {
          const std::int64_t s = MinMaxOctree::Slot(layout.bricks[0], 0, x, y, z);
          EXPECT_GE(s, 0);
          EXPECT_LT(s, layout.slots[0]);
          seen.push_back(s);
        }
    std::sort(seen.begin(), seen.end());
    EXPECT_EQ(std::adjacent_find(seen.begin(), seen.end()), seen.end());
  }
  // An odd size pads its bricks but never loses a node.
  const auto odd = MinMaxOctree::Plan({2049, 2047, 2049}, 1);
  EXPECT_EQ(odd.dims[0], (std::array<std::int64_t, 3>{2049, 2047, 2049}));
  EXPECT_LT(MinMaxOctree::Slot(odd.bricks[0], 0, 2048, 2046, 2048), odd.slots[0]);
  EXPECT_GE(odd.slots[0], std::int64_t{2049} * 2047 * 2049);
}

}  // namespace
}  // namespace pcube
