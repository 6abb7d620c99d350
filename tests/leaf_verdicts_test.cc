// The verdicts on the cubes of bricked leaves, kept from frame to frame (core/src/leaf_verdicts.h):
// a Renderer that keeps them renders what a fresh one renders, whatever came before — other
// isovalues, views, walks, tile sizes, precisions, leaf sizes, cameras and clippings — and a
// repeated frame at the same isovalue finds no control net again; and the bit count the slots use.
#include <gtest/gtest.h>

#include <atomic>
#include <bit>
#include <functional>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "leaf_verdicts.h"
#include "pcube/io.h"
#include "pcube/kernel.h"
#include "pcube/kernel_registry.h"
#include "pcube/parallel.h"
#include "pcube/render.h"
#include "pcube/internal/synthetic.h"
#include "test_util.h"

namespace pcube {
namespace {

struct Step {
  std::string name;
  std::function<void(RenderOptions&)> set;
};

RenderOptions Base(double iso) {
  RenderOptions o;
  o.iso = iso;
  o.leaf_edge = 4;
  o.camera.width = o.camera.height = 96;
  o.camera.dir = {0.3, 1, 0.45};
  o.walk = Walk::kCubes;
  return o;
}

// Each step's frame from the one Renderer that rendered all steps before it, against a fresh
// Renderer's: bitwise the same frame, and the same pairs and culled cubes (the verdicts decide
// both).
void ExpectFreshFrames(const Volume& v, double iso, double other_iso) {
  const std::vector<Step> steps = {
      {"cubes", [](RenderOptions&) {}},
      // The object walk found only the rows with pending pixels; the rays need every row.
      {"rays, another view",
       [](RenderOptions& o) {
         o.walk = Walk::kRays, o.camera.dir = {-1, 0.35, -0.2};
       }},
      {"cubes, small tiles", [](RenderOptions& o) { o.tile = 16; }},
      {"another isovalue", [other_iso](RenderOptions& o) { o.iso = other_iso, o.walk = Walk::kRays; }},
      {"back to the first",
       [](RenderOptions& o) {
         o.camera.dir = {-0.45, -1, -0.3};
       }},
      {"double", [](RenderOptions& o) { o.precision = Precision::kDouble, o.walk = Walk::kRays; }},
      {"float again, zoomed", [](RenderOptions& o) { o.camera.zoom = 2.5; }},
      {"leaves of 2", [](RenderOptions& o) { o.leaf_edge = 2; }},
      {"leaves of 8", [](RenderOptions& o) { o.leaf_edge = 8; }},
      {"leaves of 4 again, rays", [](RenderOptions& o) { o.walk = Walk::kRays; }},
      {"perspective from inside",
       [](RenderOptions& o) {
         o.camera.kind = CameraKind::kPerspective;
         o.camera.eye = Vec3{20, 2, 18};
         o.camera.look_at = Vec3{20, 30, 18};
       }},
      {"clipped, rays",
       [](RenderOptions& o) {
         o.walk = Walk::kRays;
         o.camera.clip_box = ClipBox{{6, 5, 4}, {30, 28, 26}};
       }},
      {"clipped, cubes",
       [](RenderOptions& o) {
         o.camera.clip_box = ClipBox{{6, 5, 4}, {30, 28, 26}};
       }},
  };
  Renderer kept(v);
  for (const Step& step : steps) {
    RenderOptions o = Base(iso);
    step.set(o);
    const Kernels kernels = KernelsNamed("auto");
    auto again = kept.Render(o, kernels);
    Renderer fresh(v);
    auto first = fresh.Render(o, kernels);
    ASSERT_TRUE(again.ok() && first.ok()) << step.name << ": " << again.status().message() << first.status().message();
    EXPECT_GT(first->stats.relevant_rays, 0) << step.name;
    EXPECT_TRUE(test::SameFrame(first.value(), again.value())) << step.name;
    EXPECT_EQ(first->stats.ray_cube_pairs, again->stats.ray_cube_pairs) << step.name;
    EXPECT_EQ(first->stats.work.cubes_culled, again->stats.work.cubes_culled) << step.name;
    EXPECT_EQ(first->stats.work.cubes_visited, again->stats.work.cubes_visited) << step.name;
  }
}

TEST(LeafVerdicts, AKeepingRendererRendersWhatAFreshOneRenders) {
  // A smooth 8-bit volume (its faces cut the surface: leaves above iso at the faces), the
  // Marschner–Lobb float volume, and 8-bit noise, whose leaves nearly all straddle iso: more than
  // the quarter that gets a slot.
  ExpectFreshFrames(MakeSmoothNoise({40, 36, 34}, SampleType::kUInt8, 0, 255, 7), 128, 100);
  ExpectFreshFrames(MakeMarschnerLobb(41), 0.5, 0.3);
  ExpectFreshFrames(test::RandomVolume({40, 36, 34}, SampleType::kUInt8, 0, 255, 8), 128, 140);
}

// The scalar reference, counting the control nets it finds.
class CountingKernel final : public CubeKernel<float> {
 public:
  std::string Name() const override { return "counting " + ref_->Name(); }
  void CubeCoefficients(Filter f, const float* support, float* s) const override { ref_->CubeCoefficients(f, support, s); }
  void CubeCoefficientsInLanes(Filter f, const float* support, std::size_t count, float* s) const override {
    ref_->CubeCoefficientsInLanes(f, support, count, s);
  }
  void RayPolynomialsFromK(const float* s, const float* const* k, std::size_t count, float* c) const override {
    ref_->RayPolynomialsFromK(s, k, count, c);
  }
  void RayPolynomialsFromSegments(const float* s, const Segment<float>* seg, std::size_t count, float* c) const override {
    ref_->RayPolynomialsFromSegments(s, seg, count, c);
  }
  void RayPolynomialsInLanes(const float* s, const std::int32_t* lane, const Segment<float>* seg, std::size_t count,
                             float* c) const override {
    ref_->RayPolynomialsInLanes(s, lane, seg, count, c);
  }
  void FirstCrossings(const float* c, std::size_t count, int steps, float* tau, int* step) const override {
    ref_->FirstCrossings(c, count, steps, tau, step);
  }
  void FirstCrossingsDirect(const float* s, const Segment<float>* seg, std::size_t count, int steps, float* tau,
                            int* step) const override {
    ref_->FirstCrossingsDirect(s, seg, count, steps, tau, step);
  }
  void ExactFirstCrossings(const float* c, std::size_t count, float* tau) const override { ref_->ExactFirstCrossings(c, count, tau); }
  void ExactCrossingsInLanes(const float* s, const std::int32_t* lane, const Segment<float>* seg, std::size_t count,
                             float* tau) const override {
    ref_->ExactCrossingsInLanes(s, lane, seg, count, tau);
  }
  void Gradients(const float* s, const Point3<float>* local, std::size_t count, Point3<float>* grad) const override {
    ref_->Gradients(s, local, count, grad);
  }
  void GradientsInLanes(const float* s, const std::int32_t* lane, const Point3<float>* local, std::size_t count,
                        Point3<float>* grad) const override {
    ref_->GradientsInLanes(s, lane, local, count, grad);
  }
  void Evaluate(const float* s, const Point3<float>* local, std::size_t count, float* value) const override {
    ref_->Evaluate(s, local, count, value);
  }
  void BrickNetRanges(Filter f, int edge, const float* samples, const std::uint8_t* rows, float* scratch, float* lo,
                      float* hi) const override {
    nets_.fetch_add(1, std::memory_order_relaxed);
    ref_->BrickNetRanges(f, edge, samples, rows, scratch, lo, hi);
  }
  void ShadePixels(const PixelShading& k, const std::uint8_t* hit, const float* normal, const float* t, std::size_t count,
                   std::uint32_t* rgb) const override {
    ref_->ShadePixels(k, hit, normal, t, count, rgb);
  }
  int TakeNets() const { return nets_.exchange(0); }

 private:
  std::unique_ptr<CubeKernel<float>> ref_ = MakeScalarKernel<float>();
  mutable std::atomic<int> nets_{0};
};

// The first frame finds its leaves' nets; the same frame again, and the rays after the rays,
// find none; a new isovalue finds them anew. With all threads, too: the tiles share the slots.
void RepeatedFramesFindNoControlNetAgain(const Volume& v) {
  auto counting = std::make_shared<CountingKernel>();
  const Kernels kernels{counting, ScalarKernels().d};
  for (int threads : {1, 0}) {
    Renderer r(v);
    r.BuildAcceleration(Filter::kQuadratic, 4, &kernels);
    counting->TakeNets();
    auto executor = threads == 1 ? MakeSerialExecutor() : MakeTileExecutor(threads);
    RenderOptions o = Base(0.5);
    auto frame = [&](const RenderOptions& opt) {
      Frame f;
      EXPECT_TRUE(r.Render(opt, kernels, *executor, &f).ok());
      EXPECT_GT(f.stats.relevant_rays, 0);
      return counting->TakeNets();
    };
    EXPECT_GT(frame(o), 0);
    EXPECT_EQ(frame(o), 0);
    o.walk = Walk::kRays;
    o.camera.dir = {-1, 0.35, -0.2};
    EXPECT_GT(frame(o), 0);  // rows the object walk's view did not need
    EXPECT_EQ(frame(o), 0);
    o.iso = 0.6;
    EXPECT_GT(frame(o), 0);
    EXPECT_EQ(frame(o), 0);
  }
}

TEST(LeafVerdicts, ARepeatedFrameFindsNoControlNetAgain) {
  // A sphere inside the grid: every leaf a walk enters straddles iso and has a slot; the
  // Marschner–Lobb volume, whose faces cut the surface: the walks also enter leaves above iso
  // at the faces, which have slots too.
  for (const char* name : {"sphere:48", "ml"}) {
    SCOPED_TRACE(name);
    RepeatedFramesFindNoControlNetAgain(MakeBuiltin(name).value());
  }
}

// The slots' rank and the culled cubes' count: every bit counted, whatever the word.
TEST(LeafVerdicts, CountBitsCountsTheSetBitsOfAnyWord) {
  EXPECT_EQ(CountBits(0), 0);
  EXPECT_EQ(CountBits(~std::uint64_t{0}), 64);
  for (int b = 0; b < 64; ++b) {
    EXPECT_EQ(CountBits(std::uint64_t{1} << b), 1) << b;
    EXPECT_EQ(CountBits(~std::uint64_t{0} >> b), 64 - b) << b;
  }
  std::mt19937_64 random(5);
  for (int i = 0; i < 1000; ++i) {
    const std::uint64_t w = random() & random();
    EXPECT_EQ(CountBits(w), std::popcount(w)) << w;
  }
}

}  // namespace
}  // namespace pcube
