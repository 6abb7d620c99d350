// Perspective cameras and clipping: every hit against an independent re-trace of its pixel's
// ray (the AOV contract: the View's origin, dir, du, dv, near and kept half-spaces, and eq. 1a
// evaluated straight from the samples, in double), caps on cut faces, the walk's results for
// any tile size and thread count, and the refusals.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "pcube/camera.h"
#include "pcube/filter.h"
#include "pcube/io.h"
#include "pcube/kernel_registry.h"
#include "pcube/parallel.h"
#include "pcube/render.h"
#include "pcube/internal/synthetic.h"
#include "test_util.h"

namespace pcube {
namespace {

// A rippled ball of radius ~5 in a 16³ grid: `sign` +1 for material inside (a solid to look at
// and cut), −1 for a cavity (the walls around an eye inside it).
Volume RippledBall(double sign) {
  Volume v({16, 16, 16}, SampleType::kFloat32, {1, 1, 1});
  for (int k = 0; k < 16; ++k)
    for (int j = 0; j < 16; ++j)
      for (int i = 0; i < 16; ++i) {
        const double x = i - 7.5, y = j - 7.5, z = k - 7.3;
        const double r = std::sqrt(x * x + y * y + z * z);
        v.Set(i, j, k, sign * (5 - r + 0.7 * std::sin(1.3 * x) * std::sin(1.1 * y) * std::sin(0.9 * z)));
      }
  return v;
}

struct Retrace {
  bool hit = false;
  bool cap = false;  // at the start of the kept interval
  Vec3 position{};
};

// The first point of pixel (px, py)'s ray at or past its start where h ≥ iso, from the camera
// contract alone: the ray (camera.h's two formulas), cut to the domain, the kept half-spaces
// and (perspective) t ≥ near; then a march of 1/40 voxel and 80 bisections of the step that
// crosses.
Retrace RetracePixel(const Volume& v, Filter filter, double iso, const View& view, const std::vector<ClipPlane>& keep, int px,
                     int py) {
  Vec3 o, d;
  if (view.kind == CameraKind::kPerspective) {
    o = view.origin;
    for (int a = 0; a < 3; ++a) d[a] = view.dir[a] + px * view.du[a] + py * view.dv[a];
  } else {
    for (int a = 0; a < 3; ++a) o[a] = view.origin[a] + px * view.du[a] + py * view.dv[a];
    d = view.dir;
  }
  double t0 = view.kind == CameraKind::kPerspective ? view.near : -1e300, t1 = 1e300;
  for (int a = 0; a < 3; ++a) {
    const double lo = DomainLow(filter), hi = DomainHigh(filter, v.dims()[a]);
    if (d[a] == 0) {
      if (o[a] < lo || o[a] > hi) return {};
      continue;
    }
    double ta = (lo - o[a]) / d[a], tb = (hi - o[a]) / d[a];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta), t1 = std::min(t1, tb);
  }
  for (const ClipPlane& p : keep) {
    const double f = p.a * o[0] + p.b * o[1] + p.c * o[2] + p.d, s = p.a * d[0] + p.b * d[1] + p.c * d[2];
    if (s == 0) {
      if (f < 0) return {};
      continue;
    }
    if (s > 0) t0 = std::max(t0, -f / s);
    if (s < 0) t1 = std::min(t1, -f / s);
  }
  if (!(t0 < t1)) return {};
  auto point = [&](double t) {
    Vec3 p;
    for (int a = 0; a < 3; ++a) {
      p[a] = std::clamp(o[a] + t * d[a], DomainLow(filter), DomainHigh(filter, v.dims()[a]));
    }
    return p;
  };
  auto h = [&](double t) {
    const Vec3 p = point(t);
    return EvaluateFieldDirect(v, filter, p[0], p[1], p[2]) - iso;
  };
  Retrace r;
  if (h(t0) >= 0) {
    r.hit = r.cap = true;
    r.position = point(t0);
    return r;
  }
  const double length = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
  const double dt = 1.0 / (40 * length);
  for (double a = t0; a < t1; a += dt) {
    double b = std::min(a + dt, t1);
    if (h(b) < 0) continue;
    for (int i = 0; i < 80; ++i) {
      const double m = 0.5 * (a + b);
      (h(m) >= 0 ? b : a) = m;
    }
    r.hit = true;
    r.position = point(b);
    return r;
  }
  return r;
}

// The box as the six half-spaces it keeps, then the planes (what the AOV's pcube_clip lists).
std::vector<ClipPlane> KeptHalfSpaces(const CameraParams& c) {
  std::vector<ClipPlane> keep;
  if (c.clip_box) {
    for (int a = 0; a < 3; ++a) {
      ClipPlane lo, hi;
      (a == 0 ? lo.a : a == 1 ? lo.b : lo.c) = 1;
      lo.d = -c.clip_box->lo[a];
      (a == 0 ? hi.a : a == 1 ? hi.b : hi.c) = -1;
      hi.d = c.clip_box->hi[a];
      keep.push_back(lo);
      keep.push_back(hi);
    }
  }
  keep.insert(keep.end(), c.clip_planes.begin(), c.clip_planes.end());
  return keep;
}

struct Scene {
  const char* name;
  double sign;  // RippledBall's
  RenderOptions options;
};

std::vector<Scene> Scenes() {
  std::vector<Scene> scenes;
  RenderOptions o;
  o.iso = 0;
  o.rays = RayMode::kExact;
  o.roots = Roots::kExact;
  o.precision = Precision::kFloat;
  o.camera.width = o.camera.height = 96;
  o.camera.kind = CameraKind::kPerspective;
  o.camera.dir = {0.3, 1, -0.4};
  o.camera.zoom = 1.8;  // the ball, not its grid's bounding sphere, fills most of the image
  scenes.push_back({"perspective, outside", 1, o});
  RenderOptions inside = o;
  inside.camera.eye = Vec3{7.4, 7.6, 7.2};
  inside.camera.dir = {1, 0.3, 0.2};
  inside.camera.fov_deg = 100;
  inside.camera.zoom = 1;
  scenes.push_back({"perspective, inside a cavity", -1, inside});
  RenderOptions cut = o;
  cut.camera.clip_planes = {{1, 0.4, -0.2, -8}};  // keeps x + 0.4y − 0.2z ≥ 8, the far side: the cut faces the eye
  cut.camera.dir = {1, 0.5, 0.3};
  scenes.push_back({"perspective, outside, clip plane", 1, cut});
  RenderOptions inside_cut = inside;
  inside_cut.camera.clip_box = ClipBox{{2, 2, 2}, {14, 14, 9}};
  inside_cut.camera.near = 3.5;  // at the image's edges the near plane lies in the wall
  inside_cut.camera.clip_planes = {{0.2, 1, 0, -6}};
  scenes.push_back({"perspective, inside, clip box, plane and near", -1, inside_cut});
  RenderOptions ortho = o;
  ortho.camera.kind = CameraKind::kOrthographic;
  ortho.camera.clip_box = ClipBox{{-1, 7.6, -1}, {16, 16, 16}};  // keeps y ≥ 7.6: the cut faces the view
  scenes.push_back({"orthographic, clip box", 1, ortho});
  RenderOptions trilinear = cut;
  trilinear.filter = Filter::kTrilinear;
  scenes.push_back({"perspective, clip plane, trilinear", 1, trilinear});
  return scenes;
}

TEST(Camera, HitsLieWithin1e5VoxelOfAnIndependentRetrace) {
  for (const Scene& scene : Scenes()) {
    const Volume v = RippledBall(scene.sign);
    Renderer r(v);
    auto f = r.Render(scene.options, KernelsNamed("auto"));
    ASSERT_TRUE(f.ok()) << scene.name << ": " << f.status().message();
    const std::vector<ClipPlane> keep = KeptHalfSpaces(scene.options.camera);
    std::vector<double> distance;
    std::int64_t hits = 0, coverage = 0, caps = 0, cap_mismatch = 0;
    for (int py = 0; py < f->height; ++py)
      for (int px = 0; px < f->width; ++px) {
        const std::size_t p = static_cast<std::size_t>(py) * f->width + px;
        const Retrace ref = RetracePixel(v, scene.options.filter, scene.options.iso, f->view, keep, px, py);
        hits += ref.hit;
        if (ref.hit != (f->hit[p] != 0)) {
          ++coverage;
          continue;
        }
        if (!ref.hit) continue;
        caps += ref.cap;
        cap_mismatch += ref.cap != (f->hit[p] >= 2);
        double d2 = 0;
        for (int a = 0; a < 3; ++a) d2 += std::pow(f->position[3 * p + a] - ref.position[a], 2);
        distance.push_back(std::sqrt(d2));
      }
    ASSERT_GT(distance.size(), 1000u) << scene.name;
    std::sort(distance.begin(), distance.end());
    const double p99 = distance[distance.size() * 99 / 100];
    std::printf("%s: %zu hits (%lld caps), against the re-trace: median %.2e p99 %.2e max %.2e voxel; coverage differs on %lld\n",
                scene.name, distance.size(), static_cast<long long>(caps), distance[distance.size() / 2], p99, distance.back(),
                static_cast<long long>(coverage));
    EXPECT_LE(p99, 1e-5) << scene.name;
    EXPECT_LE(coverage, hits / 500 + 2) << scene.name;
    EXPECT_LE(cap_mismatch, caps / 500 + 2) << scene.name;
  }
}

TEST(Camera, CutFacesAreCapsShadedWithTheirNormals) {
  // The solid ball cut by a plane facing the eye: the cut's pixels are caps of that plane (hit
  // value 6), lie on the plane, and are shaded as a flat face (one colour up to the depth cue,
  // which is off here) — the plane's normal, not the field's gradient.
  const Volume v = RippledBall(1);
  Renderer r(v);
  RenderOptions o = Scenes()[2].options;
  o.shading.depth_cue = 0;
  auto f = r.Render(o, KernelsNamed("auto"));
  ASSERT_TRUE(f.ok());
  const ClipPlane& plane = o.camera.clip_planes[0];
  int caps = 0;
  const std::uint8_t* colour = nullptr;
  for (std::size_t p = 0; p < f->hit.size(); ++p) {
    if (f->hit[p] != 6) continue;
    ++caps;
    const float* x = &f->position[3 * p];
    EXPECT_NEAR(plane.a * x[0] + plane.b * x[1] + plane.c * x[2] + plane.d, 0, 1e-4);
    EXPECT_GE(EvaluateFieldDirect(v, o.filter, x[0], x[1], x[2]), o.iso - 1e-4);
    if (colour == nullptr) colour = &f->rgb[3 * p];
    for (int i = 0; i < 3; ++i) EXPECT_EQ(f->rgb[3 * p + i], colour[i]);
  }
  EXPECT_GT(caps, 500);
  // Inside the cavity, near 3.5: where the near plane lies in the wall, caps of it (5).
  const Volume cavity = RippledBall(-1);
  Renderer inside_renderer(cavity);
  auto inside = inside_renderer.Render(Scenes()[3].options, KernelsNamed("auto"));
  ASSERT_TRUE(inside.ok());
  int near_caps = 0;
  for (std::uint8_t h : inside->hit) near_caps += h == 5;
  EXPECT_GT(near_caps, 100);
}

TEST(Camera, EveryCapLiesOnTheSurfaceItNames) {
  // A cap's hit value names the surface its ray entered the kept domain through; its position
  // lies on that surface. The blocks' crossings lie on cube faces, where a first crossing at a
  // cube's entry inside the domain is no cap (value 1): flagging by "at a cube's entry" instead of
  // "at the kept domain's entry" would mark those.
  Result<Volume> blocks = MakeBuiltin("blocks:40");
  ASSERT_TRUE(blocks.ok());
  Renderer r(blocks.value());
  for (Filter filter : {Filter::kQuadratic, Filter::kTrilinear})
    for (const Vec3& dir : {Vec3{1, 0, 0}, Vec3{0.3, 1, 0.2}, Vec3{-1, -0.5, 0.25}}) {
      RenderOptions o;
      o.iso = 100;
      o.filter = filter;
      o.camera.width = o.camera.height = 80;
      o.camera.dir = dir;
      o.camera.up = std::fabs(dir[2]) < 0.9 ? Vec3{0, 0, 1} : Vec3{0, 1, 0};
      o.camera.clip_box = ClipBox{{3, 2, 4}, {37, 38, 33}};
      o.camera.clip_planes = {{1, 1, 0, -30}};
      for (CameraKind kind : {CameraKind::kOrthographic, CameraKind::kPerspective}) {
        o.camera.kind = kind;
        auto f = r.Render(o, KernelsNamed("auto"));
        ASSERT_TRUE(f.ok());
        int caps = 0, surface = 0;
        for (std::size_t p = 0; p < f->hit.size(); ++p) {
          const std::uint8_t h = f->hit[p];
          surface += h == 1;
          if (h < 2) continue;
          ++caps;
          const float* x = &f->position[3 * p];
          if (h <= 4) {
            const int a = h - 2;
            const double lo = std::max(DomainLow(filter), o.camera.clip_box->lo[a]);
            const double hi = std::min(DomainHigh(filter, 40), o.camera.clip_box->hi[a]);
            EXPECT_LE(std::min(std::fabs(x[a] - lo), std::fabs(x[a] - hi)), 1e-3) << "pixel " << p << " axis " << a;
          } else {
            ASSERT_EQ(h, 6);
            EXPECT_NEAR((x[0] + x[1] - 30) / std::sqrt(2.0), 0, 1e-3) << "pixel " << p;
          }
        }
        EXPECT_GT(caps, 50);
        EXPECT_GT(surface, 50);
      }
    }
}

TEST(Camera, IdenticalForAnyTileSizeAndThreadCount) {
  for (const Scene& scene : Scenes()) {
    const Volume v = RippledBall(scene.sign);
    Renderer r(v);
    RenderOptions o = scene.options;
    o.camera.width = o.camera.height = 64;
    for (int leaf : {1, 4}) {
      o.leaf_edge = leaf;
      o.tile = 64;
      auto reference = r.Render(o, KernelsNamed("auto"));
      ASSERT_TRUE(reference.ok());
      Frame f;
      // Tiles of one pixel put a tile edge beside every pixel: each box's footprint must still
      // reach every pixel whose ray crosses it.
      for (const auto& [threads, tile] : {std::pair{1, 1}, {3, 7}, {2, 32}, {1, 96}}) {
        {
          o.tile = tile;
          ASSERT_TRUE(r.Render(o, KernelsNamed("auto"), *MakeTileExecutor(threads), &f).ok());
          EXPECT_TRUE(test::SameFrame(reference.value(), f))
              << scene.name << ", leaf " << leaf << ", " << threads << " threads, tile " << tile;
          EXPECT_EQ(reference->stats.ray_cube_pairs, f.stats.ray_cube_pairs) << scene.name;
          EXPECT_EQ(reference->stats.relevant_rays, f.stats.relevant_rays) << scene.name;
        }
      }
    }
  }
}

TEST(Camera, SkipsChangeWorkButNotPixels) {
  // Occlusion and inside culling, with the eye's per-node order and the clipping's culls: the
  // same frame without them (a wrong child order or a wrong cull would change pixels).
  std::int64_t visited_on = 0, visited_off = 0;
  for (const Scene& scene : Scenes()) {
    const Volume v = RippledBall(scene.sign);
    Renderer r(v);
    RenderOptions o = scene.options;
    auto on = r.Render(o, KernelsNamed("auto"));
    o.experimental.occlusion = false;
    o.experimental.cull_inside = false;
    auto off = r.Render(o, KernelsNamed("auto"));
    ASSERT_TRUE(on.ok() && off.ok());
    EXPECT_TRUE(test::SameFrame(on.value(), off.value())) << scene.name;
    EXPECT_LE(on->stats.work.cubes_visited, off->stats.work.cubes_visited) << scene.name;
    visited_on += on->stats.work.cubes_visited, visited_off += off->stats.work.cubes_visited;
  }
  EXPECT_LT(visited_on, visited_off);
}

TEST(Camera, PerspectiveFramesTheBoundingSphereAndPointsTheRays) {
  // Without an eye: on the axis through the domain's centre, at the distance where the
  // bounding sphere fills the shorter side; the direction through the image centre is the view
  // axis, with unit depth per t.
  const Volume v = MakeMarschnerLobb(21);
  CameraParams c;
  c.kind = CameraKind::kPerspective;
  c.dir = {0, 1, 0};
  c.width = 101, c.height = 61;
  c.fov_deg = 40;
  auto view = MakeView(v, c);
  ASSERT_TRUE(view.ok());
  const double radius = std::sqrt(3.0) * 10.5, pi = std::acos(-1.0);
  const double distance = radius / std::sin(20 * pi / 180);  // the height is the shorter side
  EXPECT_NEAR(view->origin[0], 10, 1e-9);
  EXPECT_NEAR(view->origin[1], 10 - distance, 1e-9);
  EXPECT_NEAR(view->origin[2], 10, 1e-9);
  const Vec3 centre = view->RayDirection(50, 30);
  EXPECT_NEAR(centre[0], 0, 1e-12);
  EXPECT_NEAR(centre[1], 1, 1e-12);
  EXPECT_NEAR(centre[2], 0, 1e-12);
  // The top row's centre ray leaves the axis by half the vertical field of view (less half a pixel).
  const Vec3 top = view->RayDirection(50, 0);
  EXPECT_NEAR(std::atan2(top[2], top[1]) * 180 / pi, std::atan(std::tan(20 * pi / 180) * 60 / 61) * 180 / pi, 1e-9);
  EXPECT_NEAR(view->near, distance - 10.5, 1e-9);  // the domain's nearest face
  // An eye inside: near 0.
  c.eye = Vec3{10, 10, 10};
  EXPECT_EQ(MakeView(v, c)->near, 0);
  // look_at gives the direction.
  c.look_at = Vec3{10, 10, 30};
  c.up = {0, 1, 0};
  ASSERT_TRUE(MakeView(v, c).ok());
  const Vec3 up = MakeView(v, c)->RayDirection(50, 30);
  EXPECT_NEAR(up[0], 0, 1e-12);
  EXPECT_NEAR(up[1], 0, 1e-12);
  EXPECT_NEAR(up[2], 1, 1e-12);
}

TEST(Camera, BadCameraInputIsRefusedNamingTheOption) {
  const Volume v = MakeMarschnerLobb(9);
  auto refused = [&](CameraParams c, const char* option) {
    auto view = MakeView(v, c);
    ASSERT_FALSE(view.ok()) << option;
    EXPECT_NE(view.status().message().find(option), std::string::npos) << view.status().message();
    EXPECT_FALSE(ValidateCamera(c).ok()) << option;
  };
  CameraParams p;
  p.kind = CameraKind::kPerspective;
  CameraParams c = p;
  c.eye = Vec3{std::nan(""), 0, 0};
  refused(c, "--eye");
  for (double fov : {0.0, -5.0, 180.0, 200.0, std::nan("")}) {
    c = p;
    c.fov_deg = fov;
    refused(c, "--fov");
  }
  c = p;
  c.near = -1;
  refused(c, "--near");
  c = p;
  c.look_at = Vec3{1, 2, 3};
  refused(c, "--look-at");  // without an eye
  c.eye = Vec3{1, 2, 3};
  refused(c, "--look-at");  // at the eye
  c = p;
  c.up = {0, 2, 0};
  refused(c, "--up");
  c = p;
  c.clip_box = ClipBox{{0, 0, 5}, {9, 9, 4}};
  refused(c, "--clip-box");
  c = p;
  c.clip_planes = {{0, 0, 0, 1}};
  refused(c, "--clip-plane");
  c.clip_planes = std::vector<ClipPlane>(7, ClipPlane{1, 0, 0, 0});
  refused(c, "--clip-plane");
  CameraParams o;  // orthographic: the perspective settings are refused
  o.eye = Vec3{1, 2, 3};
  refused(o, "--eye");
  o = CameraParams();
  o.near = 2;
  refused(o, "--near");
  // The paper's quantized rays need an orthographic view.
  RenderOptions ro;
  ro.camera = p;
  ro.rays = RayMode::kQuantized;
  const Status s = ValidateOptions(ro);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("--rays quantized"), std::string::npos);
}

}  // namespace
}  // namespace pcube
