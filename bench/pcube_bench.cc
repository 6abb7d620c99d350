// pcube_bench: every kernel per Highway target beside the scalar reference, and whole frames of
// the paper's scenes. Kernel rows count (ray, cube) pairs as items; frame rows count frames.
// Counters: GFLOPs (useful floating-point operations per second, defined per row below) and
// peak_fraction (the share of this core's FMA peak, measured at start-up by an FMA-only loop
// on the best target). Real volumes come from $PCUBE_DATA (default ../shared/data); a missing
// one is reported and its rows are skipped.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <map>
#include <functional>
#include <memory>
#include <optional>
#include <random>
#include <string>
#include <thread>
#include <vector>

#ifdef __linux__
#include <sched.h>
#endif

#include "pcube/aligned.h"
#include "pcube/io.h"
#include "pcube/kernel.h"
#include "pcube/kernel_registry.h"
#include "pcube/parallel.h"
#include "pcube/prefilter.h"
#include "pcube/render.h"
#include "simd_bench.h"
#include "pcube/internal/simd_kernels.h"
#include "pcube/internal/kernel_reference.h"
#include "pcube/internal/octree.h"

namespace pcube {
namespace {

constexpr std::size_t kPairs = 4096;
constexpr int kSteps = 16;
// Useful operations per pair: eq. (6) is 27·7 multiply-adds; eq. (3) by Horner is 6
// multiply-adds per sample, kSteps samples.
constexpr double kFlopsC = 2.0 * kSupport * kRayCoefficients;
constexpr double kFlopsCrossing = 2.0 * 6 * kSteps;

double g_peak_flops = 0;  // FLOP/s of the FMA-only loop on the best target

struct Choice {
  std::string label;  // "reference" or a target name
  std::int64_t bit;   // 0 for the reference
};

std::vector<Choice> Choices() {
  std::vector<Choice> out = {{"reference", 0}};
  const std::int64_t supported = simd::SupportedTargetBits();
  for (const auto& t : simd::CompiledTargets())
    if ((supported & t.bit) != 0) out.push_back({t.name, t.bit});
  return out;
}

std::unique_ptr<CubeKernel<float>> KernelFor(const Choice& c) {
  return c.bit == 0 ? MakeScalarKernel<float>() : simd::MakeKernelF(c.bit);
}

// Inputs as a renderer meets them: a cube of 16-bit data minus an isovalue, rays through it.
struct Inputs {
  std::vector<float> support = std::vector<float>(kSupport), s = std::vector<float>(kSupport);
  // kCubeLanes cubes' supports in lanes (kernel.h): the one above and its variations.
  AlignedVector<float> lanes_support = AlignedVector<float>(kLanesSize), lanes_s = AlignedVector<float>(kLanesSize);
  // Their S in lanes (the reference's), and each pair's lane as the object walk queues them:
  // grouped by cube in lane order, about 1.1 pairs a cube.
  AlignedVector<float> lanes_cube_s = AlignedVector<float>(kLanesSize);
  std::vector<std::int32_t> lane = std::vector<std::int32_t>(kPairs);
  AlignedVector<float> k = AlignedVector<float>(kPairs * kKTableSize);
  AlignedVector<float> k_rows = AlignedVector<float>(kPairs * 7 * 32, 0.f);
  std::vector<const float*> kp, kp_rows;
  std::vector<Segment<float>> seg;
  std::vector<float> c = std::vector<float>(kPairs * kRayCoefficients), tau = std::vector<float>(kPairs);
  Inputs() {
    std::mt19937 rng(1);
    std::uniform_real_distribution<double> u(-0.6, 0.6), val(0, 4000);
    std::normal_distribution<double> nd(0, 1);
    for (auto& x : support) x = static_cast<float>(val(rng) - 2000);
    for (int a = 0; a < kSupport; ++a)
      for (int l = 0; l < kCubeLanes; ++l)
        lanes_support[a * kCubeLanes + l] = support[static_cast<std::size_t>(a)] + static_cast<float>(l);
    CubeCoefficientsRef(Filter::kQuadratic, support.data(), s.data());
    KernelsNamed("scalar").f->CubeCoefficientsInLanes(Filter::kQuadratic, lanes_support.data(), kCubeLanes, lanes_cube_s.data());
    for (std::size_t r = 0; r < kPairs; ++r) lane[r] = static_cast<std::int32_t>((r % 18) * 8 / 9);
    while (seg.size() < kPairs) {
      double q[3] = {u(rng), u(rng), u(rng)}, d[3] = {nd(rng), nd(rng), nd(rng)}, s0, s1;
      if (!CubeInterval(q, d, &s0, &s1)) continue;
      Segment<float> sg;
      for (int i = 0; i < 3; ++i) sg.entry[i] = float(q[i] + s0 * d[i]), sg.delta[i] = float((s1 - s0) * d[i]);
      const std::size_t r = seg.size();
      seg.push_back(sg);
      RayKTable(sg, &k[r * kKTableSize]);
      kp.push_back(&k[r * kKTableSize]);
      for (int ijk = 0; ijk < kSupport; ++ijk)
        for (int n = 0; n < kRayCoefficients; ++n) k_rows[r * 224 + n * 32 + ijk] = KEntry(&k[r * kKTableSize], ijk, n);
      kp_rows.push_back(&k_rows[r * 224]);
    }
  }
};

void Rates(benchmark::State& state, double items, double flops_per_item) {
  state.SetItemsProcessed(static_cast<std::int64_t>(items));
  const double flops = items * flops_per_item;
  state.counters["GFLOPs"] = benchmark::Counter(flops * 1e-9, benchmark::Counter::kIsRate);
  if (g_peak_flops > 0) state.counters["peak_fraction"] = benchmark::Counter(flops / g_peak_flops, benchmark::Counter::kIsRate);
}

// One kernel row: `items` units of work per iteration (pairs, or cubes for S), `body` timed,
// `prepare` run once before timing.
using KernelBody = void (*)(const CubeKernel<float>&, Inputs&);
void RegisterKernelRow(const std::string& name, const Choice& choice, double items, double flops_per_item, KernelBody body,
                       KernelBody prepare = nullptr) {
  benchmark::RegisterBenchmark(name.c_str(), [=](benchmark::State& state) {
    Inputs in;
    auto k = KernelFor(choice);
    if (prepare) prepare(*k, in);
    for (auto _ : state) {
      body(*k, in);
      benchmark::DoNotOptimize(in.c.data());
      benchmark::DoNotOptimize(in.tau.data());
    }
    Rates(state, items * static_cast<double>(state.iterations()), flops_per_item);
  });
}

void RegisterKernels() {
  for (const Choice& choice : Choices()) {
    const std::string l = choice.label;
    const double pairs = static_cast<double>(kPairs);
    RegisterKernelRow("CubeCoefficients/" + l, choice, 256, 2.0 * 3 * 27 * 3,  // separable form
                      [](const CubeKernel<float>& k, Inputs& in) {
                        for (std::size_t i = 0; i < 256; ++i) k.CubeCoefficients(Filter::kQuadratic, in.support.data(), in.s.data());
                        benchmark::DoNotOptimize(in.s.data());
                      });
    // The frame's S (exact rays): a batch's cubes as the vector lanes, 16 cubes a call.
    RegisterKernelRow("CubeCoefficientsInLanes/" + l, choice, 256, 2.0 * 3 * 27 * 3, [](const CubeKernel<float>& k, Inputs& in) {
      for (std::size_t i = 0; i < 256; i += kCubeLanes) {
        k.CubeCoefficientsInLanes(Filter::kQuadratic, in.lanes_support.data(), kCubeLanes, in.lanes_s.data());
        benchmark::DoNotOptimize(in.lanes_s.data());
      }
    });
    RegisterKernelRow("RayPolynomialsFromK/" + l, choice, pairs, kFlopsC, [](const CubeKernel<float>& k, Inputs& in) {
      k.RayPolynomialsFromK(in.s.data(), in.kp.data(), kPairs, in.c.data());
    });
    RegisterKernelRow("RayPolynomialsFromSegments/" + l, choice, pairs, kFlopsC, [](const CubeKernel<float>& k, Inputs& in) {
      k.RayPolynomialsFromSegments(in.s.data(), in.seg.data(), kPairs, in.c.data());
    });
    RegisterKernelRow(
        "FirstCrossings16/" + l, choice, pairs, kFlopsCrossing,
        [](const CubeKernel<float>& k, Inputs& in) { k.FirstCrossings(in.c.data(), kPairs, kSteps, in.tau.data(), nullptr); },
        [](const CubeKernel<float>& k, Inputs& in) { k.RayPolynomialsFromK(in.s.data(), in.kp.data(), kPairs, in.c.data()); });
    // The paper's hot path per (ray, cube) pair: C_n from the quantized K, then the crossing.
    RegisterKernelRow("CnAndCrossing/" + l, choice, pairs, kFlopsC + kFlopsCrossing, [](const CubeKernel<float>& k, Inputs& in) {
      k.RayPolynomialsFromK(in.s.data(), in.kp.data(), kPairs, in.c.data());
      k.FirstCrossings(in.c.data(), kPairs, kSteps, in.tau.data(), nullptr);
    });
    // The same C_n + polynomial path with C_n by contraction of each ray's segment (the exact
    // rays' path, and quantized rays' in exact-roots mode): needs full vectors of rays per cube.
    RegisterKernelRow("CnFromSegmentsAndCrossing/" + l, choice, pairs, kFlopsC + kFlopsCrossing,
                      [](const CubeKernel<float>& k, Inputs& in) {
                        k.RayPolynomialsFromSegments(in.s.data(), in.seg.data(), kPairs, in.c.data());
                        k.FirstCrossings(in.c.data(), kPairs, kSteps, in.tau.data(), nullptr);
                      });
    // The renderer's default: the same sampled crossing straight from eq. (1b), no C_n.
    RegisterKernelRow("DirectCrossing/" + l, choice, pairs, kFlopsC + kFlopsCrossing, [](const CubeKernel<float>& k, Inputs& in) {
      k.FirstCrossingsDirect(in.s.data(), in.seg.data(), kPairs, kSteps, in.tau.data(), nullptr);
    });
    if (choice.bit != 0) {
      benchmark::RegisterBenchmark(("RayPolynomialsFromKRows/" + l).c_str(), [choice](benchmark::State& state) {
        Inputs in;
        for (auto _ : state) {
          simd::RayPolynomialsFromKRows(choice.bit, in.s.data(), in.kp_rows.data(), kPairs, in.c.data());
          benchmark::DoNotOptimize(in.c.data());
        }
        Rates(state, double(kPairs) * static_cast<double>(state.iterations()), kFlopsC);
      });
      benchmark::RegisterBenchmark(("FmaPeak/" + l).c_str(), [choice](benchmark::State& state) {
        float sink = 0;
        double flops = 0;
        for (auto _ : state) flops += simd::FmaLoop(choice.bit, 1 << 20, &sink);
        benchmark::DoNotOptimize(sink);
        state.counters["GFLOPs"] = benchmark::Counter(flops * 1e-9, benchmark::Counter::kIsRate);
      });
    }
  }
}

// The best target's FMA-only loop, timed once at start-up (about 0.2 s).
void MeasurePeak() {
  const std::vector<Choice> choices = Choices();  // the reference, then the supported targets, best first
  if (choices.size() < 2) return;
  const std::int64_t best = choices[1].bit;
  float sink = 0;
  simd::FmaLoop(best, 1 << 20, &sink);  // warm-up
  const auto t0 = std::chrono::steady_clock::now();
  double flops = 0;
  for (int i = 0; i < 16; ++i) flops += simd::FmaLoop(best, 1 << 20, &sink);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  g_peak_flops = flops / seconds;
  benchmark::DoNotOptimize(sink);
  benchmark::AddCustomContext("fma_peak_gflops", std::to_string(g_peak_flops * 1e-9));
}

// Renders one frame into `frame`; on failure marks the row as skipped with the message and
// returns false. Returns the frame's wall time in milliseconds through `ms` when given.
// The median of a sample (the upper one of the two middle values; 0 for none).
double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[v.size() / 2];
}

// Rows render with the best kernels this CPU runs ("auto") unless they name others.
bool RenderOrSkip(benchmark::State& state, Renderer& renderer, const RenderOptions& o, TileExecutor& executor, Frame* frame,
                  double* ms = nullptr, const Kernels& kernels = KernelsNamed("auto")) {
  const auto t0 = std::chrono::steady_clock::now();
  const Status st = renderer.Render(o, kernels, executor, frame);
  if (ms) *ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  if (!st.ok()) state.SkipWithError(st.message().c_str());
  return st.ok();
}

// A warm-up frame (buffers, tables, workers and octrees exist before timing), then the timed
// loop; returns the mean frame time in ms, or a negative value when a frame failed (row skipped).
double MeanFrameMs(benchmark::State& state, Renderer& renderer, const RenderOptions& o, TileExecutor& executor, Frame* frame,
                   const Kernels& kernels = KernelsNamed("auto")) {
  if (!RenderOrSkip(state, renderer, o, executor, frame, nullptr, kernels)) return -1;
  double total_ms = 0;
  for (auto _ : state) {
    double ms = 0;
    if (!RenderOrSkip(state, renderer, o, executor, frame, &ms, kernels)) return -1;
    total_ms += ms;
  }
  return total_ms / static_cast<double>(state.iterations());
}

struct Scene {
  std::string name, file;  // file empty: built-in `name`
  double iso;
  Vec3 dir, up;
};

// The scenes' front views (../shared/data/README.md), shared by the rows below.
const Scene kMl{"ml", "", 0.5, {0, 1, 0}, {0, 0, 1}};
const Scene kHeadFace{"head-face", "unc-cthead-paperlike/unc-cthead-paperlike.nrrd", 40, {0, 1, 0}, {0, 0, -1}};
const Scene kHeadSkull{"head-skull", "unc-cthead-paperlike/unc-cthead-paperlike.nrrd", 90, {0, 1, 0}, {0, 0, -1}};
const Scene kBrain{"brain", "unc-mrbrain/unc-mrbrain.nrrd", 1400, {1, 0, 0}, {0, -1, 0}};

// The scene's view at size² with every other option at its default.
RenderOptions SceneOptions(const Scene& scene, int size) {
  RenderOptions o;
  o.iso = scene.iso;
  o.camera.dir = scene.dir;
  o.camera.up = scene.up;
  o.camera.width = o.camera.height = size;
  return o;
}

std::string DataDir() {
  const char* env = std::getenv("PCUBE_DATA");
  return env ? env : PCUBE_DEFAULT_DATA;
}

// The scene's volume: a built-in (empty `file`) or a file under DataDir(); null with a note on
// stderr naming the rows (`rows`) that are then skipped.
// The octrees the rows render with are built outside the timed frames, by the best kernels
// (the same codes as the reference's, sooner).
const Kernels* BestKernels() { return &KernelsNamed("auto"); }

std::shared_ptr<Volume> LoadSceneVolume(const std::string& name, const std::string& file, const char* rows) {
  if (file.empty()) return std::make_shared<Volume>(MakeBuiltin(name).value());
  auto v = ReadVolumeFile(DataDir() + "/" + file);
  if (!v.ok()) {
    std::fprintf(stderr, "pcube_bench: %s not available (%s); its %s rows are skipped\n", name.c_str(), v.status().message().c_str(),
                 rows);
    return nullptr;
  }
  return std::make_shared<Volume>(std::move(v).value());
}

// One frame of each scene at the paper's settings (16 steps, 64² sub-positions, 64² rays), per
// kernel ("scalar" reference or "auto" = the best target) and thread count (1 or all).
void RegisterFrames() {
  const Scene scenes[] = {kMl, kHeadFace, kHeadSkull, kBrain};
  for (const Scene& scene : scenes) {
    auto volume = LoadSceneVolume(scene.name, scene.file, "frame");
    if (!volume) continue;
    auto renderer = std::make_shared<Renderer>(*volume);
    // Built once per volume, outside the timed frames.
    renderer->BuildAcceleration(Filter::kQuadratic, RenderOptions().leaf_edge, BestKernels());
    // Sampled (the paper's 16 steps) against exact first crossings, one thread, best kernel;
    // Marschner–Lobb also from above (the sweep's view), where rays graze the ripples' crests
    // and a third of the pairs cross: the case that costs exact mode the most.
    std::vector<Scene> root_views = {scene};
    if (scene.name == "ml") root_views.push_back({"ml-above", "", 0.5, {0, 0.5, -1}, {0, 1, 0}});
    for (const Scene& view : root_views) {
      for (const char* roots : {"sampled", "exact"}) {
        const std::string name = "Roots/" + view.name + "/512/" + roots;
        benchmark::RegisterBenchmark(name.c_str(),
                                     [=](benchmark::State& state) {
                                       RenderOptions o = SceneOptions(view, 512);
                                       o.roots = std::string(roots) == "exact" ? Roots::kExact : Roots::kSampled;
                                       o.rays = RayMode::kQuantized;
                                       auto executor = MakeTileExecutor(1);
                                       Frame frame;
                                       // Warm-up: buffers, tables and workers exist before timing.
                                       if (!RenderOrSkip(state, *renderer, o, *executor, &frame)) return;
                                       for (auto _ : state) {
                                         if (!RenderOrSkip(state, *renderer, o, *executor, &frame)) return;
                                       }
                                       (void)volume;
                                       state.counters["relevant_rays"] = static_cast<double>(frame.stats.relevant_rays);
                                       state.counters["ray_cube_pairs"] = static_cast<double>(frame.stats.ray_cube_pairs);
                                       state.SetLabel(frame.stats.kernel);
                                     })
            ->UseRealTime()
            ->Unit(benchmark::kMillisecond);
      }
    }
    for (int size : {256, 512}) {
      for (const char* kernel : {"scalar", "auto"}) {
        for (int threads : {1, 0}) {
          const std::string name = "Frame/" + scene.name + "/" + std::to_string(size) + "/" + kernel + "/" +
                                   (threads == 1 ? std::string("1thread") : std::string("allthreads"));
          benchmark::RegisterBenchmark(name.c_str(),
                                       [=](benchmark::State& state) {
                                         RenderOptions o = SceneOptions(scene, size);
                                         const Kernels& kernels = KernelsNamed(kernel);
                                         o.rays = RayMode::kQuantized;  // the paper's settings, as README.md's frame table states
                                         o.roots = Roots::kSampled;
                                         auto executor = MakeTileExecutor(threads);
                                         Frame frame;
                                         // Warm-up: buffers, tables and workers exist before timing.
                                         if (!RenderOrSkip(state, *renderer, o, *executor, &frame, nullptr, kernels)) return;
                                         for (auto _ : state) {
                                           if (!RenderOrSkip(state, *renderer, o, *executor, &frame, nullptr, kernels)) return;
                                         }
                                         (void)volume;
                                         const FrameStats& last = frame.stats;
                                         state.counters["relevant_rays"] = static_cast<double>(last.relevant_rays);
                                         state.counters["ray_cube_pairs"] = static_cast<double>(last.ray_cube_pairs);
                                         state.counters["threads"] = last.threads;
                                         state.SetLabel(last.kernel);
                                         state.SetItemsProcessed(state.iterations());
                                       })
              ->UseRealTime()
              ->MeasureProcessCPUTime()
              ->Unit(benchmark::kMillisecond);
        }
      }
    }
  }
}

// What each skip saves (every skip has a switch and a row): one thread, 512², exact rays,
// 16 sampled steps. Each scene's first row keeps every skip on; a row that turns one off reports
// `skip_speedup` = its mean time ÷ the time with the skip on, measured earlier in the same run
// (the `all` row, or for the Bernstein bound the `bound-on` row with the same kernel).
void RegisterSkips() {
  const Scene scenes[] = {kMl, kHeadFace, kBrain};
  struct Variant {
    const char* name;
    const char* baseline;  // the row whose time is the skip's "on" time
    void (*set)(RenderOptions&);
    const char* kernel = "auto";
  };
  const Variant variants[] = {
      {"all", nullptr, [](RenderOptions&) {}},
      {"no-occlusion", "all", [](RenderOptions& o) { o.experimental.occlusion = false; }},
      {"no-cull-inside", "all", [](RenderOptions& o) { o.experimental.cull_inside = false; }},
      {"leaf1", "all", [](RenderOptions& o) { o.leaf_edge = 1; }},  // the paper's one-cube leaves
      {"eager-coefficients", "all", [](RenderOptions& o) { o.experimental.lazy_coefficients = false; }},
      {"cube-by-cube", "all", [](RenderOptions& o) { o.experimental.brick_pixels = false; }},
      {"bound-on-simd", nullptr, [](RenderOptions& o) { o.experimental.bound_skip = BoundSkip::kOn; }},
      {"bound-off-simd", "bound-on-simd", [](RenderOptions& o) { o.experimental.bound_skip = BoundSkip::kOff; }},
      {"bound-on-scalar", nullptr, [](RenderOptions& o) { o.experimental.bound_skip = BoundSkip::kOn; }, "scalar"},
      {"bound-off-scalar", "bound-on-scalar", [](RenderOptions& o) { o.experimental.bound_skip = BoundSkip::kOff; }, "scalar"},
  };
  for (const Scene& scene : scenes) {
    auto volume = LoadSceneVolume(scene.name, scene.file, "skip");
    if (!volume) continue;
    auto renderer = std::make_shared<Renderer>(*volume);
    auto times = std::make_shared<std::map<std::string, double>>();
    for (const Variant& variant : variants) {
      const std::string name = "Skips/" + scene.name + "/512/" + variant.name;
      benchmark::RegisterBenchmark(
          name.c_str(),
          [=](benchmark::State& state) {
            RenderOptions o = SceneOptions(scene, 512);
            o.roots = Roots::kSampled;  // the settings of README's skip table; the Bernstein rows need sampled pairs
            variant.set(o);
            auto executor = MakeTileExecutor(1);
            Frame frame;
            const double mean = MeanFrameMs(state, *renderer, o, *executor, &frame, KernelsNamed(variant.kernel));
            if (mean < 0) return;
            (void)volume;
            (*times)[variant.name] = mean;
            if (variant.baseline && times->count(variant.baseline))
              state.counters["skip_speedup"] = mean / times->at(variant.baseline);
            state.counters["pairs"] = static_cast<double>(frame.stats.ray_cube_pairs);
            state.counters["pairs_bounded"] = static_cast<double>(frame.stats.pairs_bounded);
            state.counters["nodes_occluded"] = static_cast<double>(frame.stats.work.nodes_occluded);
            state.SetLabel(frame.stats.kernel);
          })
          ->UseRealTime()
          ->Unit(benchmark::kMillisecond);
    }
  }
}

// Thread scaling: the same frame with 1..N threads (N = this machine's cores), rows in that
// order so that each row's `speedup` counter divides the 1-thread row's time, measured earlier in
// the same run, by its own: the median over the 1-thread row's repetitions of their mean frame
// times (one slow repetition does not move it) over this repetition's mean. Tile size: the
// default (64). Quantized rays, as parallel/README.md's measurements.
void RegisterScaling() {
  const std::pair<const Scene*, int> cases[] = {{&kHeadFace, 512}, {&kMl, 512}, {&kMl, 768}};
  const int max_threads = DefaultThreadCount();
  for (const auto& [scene, size] : cases) {
    auto volume = LoadSceneVolume(scene->name, scene->file, "scaling");
    if (!volume) continue;
    auto renderer = std::make_shared<Renderer>(*volume);
    renderer->BuildAcceleration(Filter::kQuadratic, RenderOptions().leaf_edge, BestKernels());
    auto one_thread_ms = std::make_shared<std::vector<double>>();  // the 1-thread row's repetitions
    for (int threads = 1; threads <= max_threads; ++threads) {
      const std::string name = "Scaling/" + scene->name + "/" + std::to_string(size) + "/threads:" + std::to_string(threads);
      benchmark::RegisterBenchmark(name.c_str(),
                                   [=, scene = scene, size = size](benchmark::State& state) {
                                     RenderOptions o = SceneOptions(*scene, size);
                                     o.rays = RayMode::kQuantized;
                                     auto executor = MakeTileExecutor(threads);
                                     Frame frame;
                                     const double mean = MeanFrameMs(state, *renderer, o, *executor, &frame);
                                     if (mean < 0) return;
                                     (void)volume;
                                     if (threads == 1) one_thread_ms->push_back(mean);
                                     if (!one_thread_ms->empty()) state.counters["speedup"] = Median(*one_thread_ms) / mean;
                                     state.counters["max_tile_ms"] = frame.stats.max_tile_ms;
                                     state.counters["mean_tile_ms"] = frame.stats.mean_tile_ms;
                                     state.SetLabel(frame.stats.kernel);
                                   })
          ->UseRealTime()
          ->MeasureProcessCPUTime()
          ->Unit(benchmark::kMillisecond);
    }
  }
}

// Two ways of rendering a scene, A and B, frame for frame in turn inside one timed iteration:
// on a shared machine whose speed drifts within seconds, consecutive rows can disagree by more
// than the difference measured, while alternating frames see the same conditions. Counters:
// a_ms and b_ms (medians over the iterations) and ratio (median of the per-iteration b/a).
struct Way {
  std::shared_ptr<Renderer> renderer;
  RenderOptions options;
  int threads;
  std::shared_ptr<const Volume> volume;  // the renderer's volume, kept alive with the row
  std::string kernel = "auto";
  // Odd iterations render at options.iso + iso_step: every frame at another isovalue than the
  // one before (what keeps per-isovalue state from frame to frame then gains nothing).
  double iso_step = 0;
  // B only: rendered a second time right after the first, with the caches the first left
  // (counters b_repeated_ms and repeated_ratio, of that frame over A's).
  bool repeat = false;
};
// `make` gives the two ways when the row first runs: a large built-in volume is made (and its
// octree built) only when its row is selected.
void RegisterAlternatingMade(const std::string& name, std::function<std::pair<Way, Way>()> make, bool speedup = false) {
  auto made = std::make_shared<std::optional<std::pair<Way, Way>>>();
  benchmark::RegisterBenchmark(name.c_str(),
                               [=](benchmark::State& state) {
                                 if (!made->has_value()) *made = make();
                                 const Way& a = (*made)->first;
                                 const Way& b = (*made)->second;
                                 auto ea = MakeTileExecutor(a.threads), eb = MakeTileExecutor(b.threads);
                                 Frame fa, fb;
                                 const Kernels &ka = KernelsNamed(a.kernel), &kb = KernelsNamed(b.kernel);
                                 // Warm-up: buffers, tables and workers exist.
                                 if (!RenderOrSkip(state, *a.renderer, a.options, *ea, &fa, nullptr, ka)) return;
                                 if (!RenderOrSkip(state, *b.renderer, b.options, *eb, &fb, nullptr, kb)) return;
                                 std::vector<double> ta, tb, ratio, inverse, tiles_a, tiles_b, tb_repeated, ratio_repeated;
                                 RenderOptions oa = a.options, ob = b.options;
                                 for (auto _ : state) {
                                   const bool odd = ta.size() % 2 == 0;  // the warm-up frames were at options.iso
                                   oa.iso = a.options.iso + (odd ? a.iso_step : 0);
                                   ob.iso = b.options.iso + (odd ? b.iso_step : 0);
                                   double ma = 0, mb = 0;
                                   if (!RenderOrSkip(state, *a.renderer, oa, *ea, &fa, &ma, ka)) return;
                                   if (!RenderOrSkip(state, *b.renderer, ob, *eb, &fb, &mb, kb)) return;
                                   if (b.repeat) {
                                     double mr = 0;
                                     if (!RenderOrSkip(state, *b.renderer, ob, *eb, &fb, &mr, kb)) return;
                                     tb_repeated.push_back(mr), ratio_repeated.push_back(mr / ma);
                                   }
                                   ta.push_back(ma), tb.push_back(mb), ratio.push_back(mb / ma), inverse.push_back(ma / mb);
                                   tiles_a.push_back(fa.stats.traverse_ms + fa.stats.shade_ms);
                                   tiles_b.push_back(fb.stats.traverse_ms + fb.stats.shade_ms);
                                 }
                                 state.counters["a_ms"] = Median(ta);
                                 state.counters["b_ms"] = Median(tb);
                                 state.counters["ratio"] = Median(ratio);
                                 if (speedup) state.counters["speedup"] = Median(inverse);
                                 if (b.repeat) {
                                   state.counters["b_repeated_ms"] = Median(tb_repeated);
                                   state.counters["repeated_ratio"] = Median(ratio_repeated);
                                 }
                                 // The tiles' own time summed over the frame (traversal + shading, without the serial part).
                                 state.counters["a_tiles_ms"] = Median(tiles_a);
                                 state.counters["b_tiles_ms"] = Median(tiles_b);
                                 state.SetLabel(fb.stats.kernel);
                               })
      ->UseRealTime()
      ->Unit(benchmark::kMillisecond);
}
void RegisterAlternating(const std::string& name, const Way& a, const Way& b, bool speedup = false) {
  RegisterAlternatingMade(
      name, [=] { return std::make_pair(a, b); }, speedup);
}

// Alternating rows (512², one thread unless named, exact rays, pcube's defaults):
//   Alternating/prefilter/<scene>: A the samples, B --prefilter's coefficients (ratio: the
//     prefilter's frame cost);
//   Alternating/float32/<scene> (integer scans): A the samples, B the same values stored as
//     float32 (ratio: what the coefficients' type alone costs);
//   Alternating/threads/<scene>/<size>: A one thread, B all threads (ratio: the inverse of the
//     speedup; `speedup` = 1/ratio is reported too);
//   Alternating/leaf:<N>/<scene>/<size>: A one-cube octree leaves (the paper's), B bricks of N³
//     cubes whose cubes are tested from their samples, N = 4 and 8, at 512² and 128² (ratio: what
//     the brick's 1/57 or 1/455 of the octree costs a frame, full size and zoomed out; the
//     bricks' cube verdicts, found by the first frame, are kept: what exploring a scan at one
//     isovalue costs);
//   Alternating/leaf-new-iso:4/<scene>/<size>: the same with every frame at another isovalue
//     than the frame before (iso and iso + 1e-4·max(1, |iso|) in turn), so that each bricked
//     frame finds its verdicts anew (what dragging the isovalue costs);
//   Alternating/roots/<scene>: A sampled roots (the paper's 16 steps), B exact roots (ratio: what
//     never missing a thin surface costs);
//   Alternating/pixels/<scene>: A 512², B 128² of the same view, also on ml:512 (ratio: the small frame's share,
//     a frame should cost what its pixels cost, not its voxels; B is rendered twice, and
//     repeated_ratio is the second 128² frame's share, its caches warm);
//   Alternating/bound/<scene>/<kernel>: sampled roots, A without the Bernstein-bound skip, B with
//     it (ratio: what deciding pairs by their bound saves, or costs, with the scalar reference and
//     with the best kernel — README's reason for `--bound-skip auto`);
//   Alternating/camera/<scene>: A the orthographic view, B the perspective view along the same
//     axis (its default eye, 30° field of view; ratio: what projecting every box from the eye and
//     ordering the children per node cost);
//   Alternating/walk/<scene>/<size>: A the object-order walk (--walk cubes), B the image-order
//     walk (--walk rays), at 512², 256², 192², 128², 96² and 64² (ratio below 1: the rays are faster —
//     where --walk auto should take them, render.h's kRayWalkCubeArea).
void RegisterAlternatingRows() {
  for (const Scene& scene : {kMl, kHeadFace, kHeadSkull, kBrain}) {
    auto volume = LoadSceneVolume(scene.name, scene.file, "alternating");
    if (!volume) continue;
    auto renderer = std::make_shared<Renderer>(*volume);
    for (int leaf : {1, 4, 8}) renderer->BuildAcceleration(Filter::kQuadratic, leaf, BestKernels());
    for (int leaf : {4, 8})
      for (int size : {512, 128}) {
        RenderOptions one = SceneOptions(scene, size), brick = one;
        one.leaf_edge = 1, brick.leaf_edge = leaf;
        RegisterAlternating("Alternating/leaf:" + std::to_string(leaf) + "/" + scene.name + "/" + std::to_string(size),
                            {renderer, one, 1, volume}, {renderer, brick, 1, volume});
        if (leaf != 4) continue;
        const double step = 1e-4 * std::max(1.0, std::fabs(one.iso));
        RegisterAlternating("Alternating/leaf-new-iso:4/" + scene.name + "/" + std::to_string(size),
                            {renderer, one, 1, volume, "auto", step}, {renderer, brick, 1, volume, "auto", step});
      }
    for (int size : {512, 256, 192, 128, 96, 64}) {
      RenderOptions cubes = SceneOptions(scene, size), rays = cubes;
      cubes.walk = Walk::kCubes, rays.walk = Walk::kRays;
      RegisterAlternating("Alternating/walk/" + scene.name + "/" + std::to_string(size), {renderer, cubes, 1, volume},
                          {renderer, rays, 1, volume});
    }
    RenderOptions one = SceneOptions(scene, 512);
    RenderOptions sampled = one, exact = one;
    sampled.roots = Roots::kSampled, exact.roots = Roots::kExact;
    RegisterAlternating("Alternating/roots/" + scene.name, {renderer, sampled, 1, volume}, {renderer, exact, 1, volume});
    RenderOptions perspective = one;
    perspective.camera.kind = CameraKind::kPerspective;
    RegisterAlternating("Alternating/camera/" + scene.name, {renderer, one, 1, volume}, {renderer, perspective, 1, volume});
    RenderOptions unbounded = sampled, bounded = sampled;
    unbounded.experimental.bound_skip = BoundSkip::kOff, bounded.experimental.bound_skip = BoundSkip::kOn;
    for (const std::string kernel : {"scalar", "auto"})
      RegisterAlternating("Alternating/bound/" + scene.name + "/" + kernel, {renderer, unbounded, 1, volume, kernel},
                          {renderer, bounded, 1, volume, kernel});
  }
  // Pixels, not voxels: the same view at 512² (A) and 128² (B); ratio is the small frame's share
  // right after a 512² frame (the caches full of the large frame's buffers), repeated_ratio that
  // of a 128² frame right after another.
  const Scene ml256{"ml:256", "", 0.5, {0, 1, 0}, {0, 0, 1}};
  for (const Scene& scene : {kHeadFace, kHeadSkull, kBrain, ml256}) {
    auto volume = LoadSceneVolume(scene.name, scene.file, "alternating");
    if (!volume) continue;
    auto renderer = std::make_shared<Renderer>(*volume);
    renderer->BuildAcceleration(Filter::kQuadratic, RenderOptions().leaf_edge, BestKernels());
    const RenderOptions large = SceneOptions(scene, 512), small = SceneOptions(scene, 128);
    RegisterAlternating("Alternating/pixels/" + scene.name, {renderer, large, 1, volume},
                        {renderer, small, 1, volume, "auto", 0, true});
  }
  // A built-in volume at 512³ (0.5 GB of float32, a 0.6 GB octree; about a minute to make),
  // made only when the row runs.
  const Scene ml512{"ml:512", "", 0.5, {0, 1, 0}, {0, 0, 1}};
  RegisterAlternatingMade("Alternating/pixels/" + ml512.name, [ml512] {
    auto volume = LoadSceneVolume(ml512.name, ml512.file, "alternating");
    auto renderer = std::make_shared<Renderer>(*volume);
    renderer->BuildAcceleration(Filter::kQuadratic, RenderOptions().leaf_edge, BestKernels());
    return std::make_pair(Way{renderer, SceneOptions(ml512, 512), 1, volume},
                          Way{renderer, SceneOptions(ml512, 128), 1, volume, "auto", 0, true});
  });
  const Scene scenes[] = {kMl, kHeadFace, kBrain};
  for (const Scene& scene : scenes) {
    auto volume = LoadSceneVolume(scene.name, scene.file, "alternating");
    if (!volume) continue;
    auto plain = std::make_shared<Renderer>(*volume);
    auto coefficients = std::make_shared<Volume>(PrefilterQuadratic(*volume));
    auto prefiltered = std::make_shared<Renderer>(*coefficients);
    plain->BuildAcceleration(Filter::kQuadratic, RenderOptions().leaf_edge, BestKernels());
    prefiltered->BuildAcceleration(Filter::kQuadratic, RenderOptions().leaf_edge, BestKernels());
    const RenderOptions o = SceneOptions(scene, 512);
    RegisterAlternating("Alternating/prefilter/" + scene.name, {plain, o, 1, volume}, {prefiltered, o, 1, coefficients});
    if (volume->type() != SampleType::kFloat32) {
      // The same samples stored as float32: how much of the prefilter's cost is its type.
      auto as_float = std::make_shared<Volume>(volume->dims(), SampleType::kFloat32, volume->spacing());
      const auto& d = volume->dims();
      for (std::int64_t k = 0; k < d[2]; ++k)
        for (std::int64_t j = 0; j < d[1]; ++j)
          for (std::int64_t i = 0; i < d[0]; ++i) as_float->Set(i, j, k, volume->At(i, j, k));
      auto float_renderer = std::make_shared<Renderer>(*as_float);
      float_renderer->BuildAcceleration(Filter::kQuadratic, RenderOptions().leaf_edge, BestKernels());
      RegisterAlternating("Alternating/float32/" + scene.name, {plain, o, 1, volume}, {float_renderer, o, 1, as_float});
    }
    if (scene.name == "brain") continue;
    for (int size : scene.name == "ml" ? std::vector<int>{512, 768} : std::vector<int>{512}) {
      const RenderOptions os = SceneOptions(scene, size);
      RegisterAlternating("Alternating/threads/" + scene.name + "/" + std::to_string(size), {plain, os, 1, volume},
                          {plain, os, DefaultThreadCount(), volume}, true);
    }
  }
}

// OctreeBuild/<scene>/leaf:<N>/<kernel>: building the min-max octree (once per volume and
// filter, before the first frame), its leaves' net ranges through the scalar reference
// ("scalar") or the best kernel ("auto", what Renderer::Render hands it). Counter: bytes.
void RegisterOctreeBuild() {
  for (const Scene& scene : {kHeadFace, kBrain}) {
    auto volume = LoadSceneVolume(scene.name, scene.file, "octree build");
    if (!volume) continue;
    for (int leaf : {1, 4})
      for (const char* kernel : {"scalar", "auto"}) {
        const std::string name = "OctreeBuild/" + scene.name + "/leaf:" + std::to_string(leaf) + "/" + kernel;
        benchmark::RegisterBenchmark(name.c_str(),
                                     [=](benchmark::State& state) {
                                       const Kernels& kernels = KernelsNamed(kernel);
                                       std::size_t bytes = 0;
                                       for (auto _ : state) {
                                         const MinMaxOctree octree(*volume, Filter::kQuadratic, leaf, &kernels);
                                         bytes = octree.bytes();
                                         benchmark::DoNotOptimize(bytes);
                                       }
                                       state.counters["bytes"] = static_cast<double>(bytes);
                                       state.SetLabel(kernels.f->Name());
                                     })
            ->Iterations(3)
            ->UseRealTime()
            ->Unit(benchmark::kMillisecond);
      }
  }
}

// Efficiency/<scene>: the frame against its own arithmetic, 512²,
// one thread, the scene's default options, the best kernels ("auto"). In each iteration, one
// after the other: the frame; its arithmetic at full batches — the frame's ray-cube pairs
// through the kernel's crossing (exact roots: ExactCrossingsInLanes, each pair in its cube's
// lane as the walk queues them, the frame's call; sampled: FirstCrossingsDirect; batches of
// 4096 pairs) and its cubes
// with S computed through CubeCoefficientsInLanes (16 a call), on the kernel rows' inputs; and the same
// frame with the scalar reference. Counters (medians): frame_ms, floor_ms (that arithmetic),
// ratio = frame_ms / floor_ms (target ≤ 2), scalar_ms and simd_speedup = scalar_ms / frame_ms
// (target ≥ 4), pairs, cubes.
void RegisterEfficiency() {
  for (const Scene& scene : {kHeadFace, kHeadSkull, kBrain, kMl}) {
    auto volume = LoadSceneVolume(scene.name, scene.file, "efficiency");
    if (!volume) continue;
    auto renderer = std::make_shared<Renderer>(*volume);
    renderer->BuildAcceleration(Filter::kQuadratic, RenderOptions().leaf_edge, BestKernels());
    benchmark::RegisterBenchmark(
        ("Efficiency/" + scene.name + "/512").c_str(),
        [=](benchmark::State& state) {
          const RenderOptions o = SceneOptions(scene, 512);
          const Kernels& best = KernelsNamed("auto");
          const Kernels& scalar = KernelsNamed("scalar");
          auto executor = MakeTileExecutor(1);
          Frame frame, reference;
          if (!RenderOrSkip(state, *renderer, o, *executor, &frame, nullptr, best)) return;  // warm-up
          if (!RenderOrSkip(state, *renderer, o, *executor, &reference, nullptr, scalar)) return;
          Inputs in;
          std::vector<double> frame_ms, floor_ms, scalar_ms, ratio, speedup;
          for (auto _ : state) {
            double ms = 0, ref_ms = 0;
            if (!RenderOrSkip(state, *renderer, o, *executor, &frame, &ms, best)) return;
            const std::int64_t pairs = frame.stats.ray_cube_pairs, cubes = frame.stats.work.cubes_visited;
            const auto t0 = std::chrono::steady_clock::now();
            for (std::int64_t done = 0; done < pairs; done += static_cast<std::int64_t>(kPairs)) {
              const auto n = static_cast<std::size_t>(std::min<std::int64_t>(static_cast<std::int64_t>(kPairs), pairs - done));
              if (o.roots == Roots::kExact) {  // C_n from each pair's segment and its cube's lane, and its exact first crossing
                best.f->ExactCrossingsInLanes(in.lanes_cube_s.data(), in.lane.data(), in.seg.data(), n, in.tau.data());
              } else {
                best.f->FirstCrossingsDirect(in.s.data(), in.seg.data(), n, o.steps, in.tau.data(), nullptr);
              }
              benchmark::DoNotOptimize(in.tau.data());
            }
            for (std::int64_t c = 0; c < cubes; c += kCubeLanes) {
              best.f->CubeCoefficientsInLanes(Filter::kQuadratic, in.lanes_support.data(), kCubeLanes, in.lanes_s.data());
              benchmark::DoNotOptimize(in.lanes_s.data());
            }
            const double floor = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
            if (!RenderOrSkip(state, *renderer, o, *executor, &reference, &ref_ms, scalar)) return;
            frame_ms.push_back(ms), floor_ms.push_back(floor), scalar_ms.push_back(ref_ms);
            ratio.push_back(ms / floor), speedup.push_back(ref_ms / ms);
          }
          (void)volume;
          state.counters["frame_ms"] = Median(frame_ms);
          state.counters["floor_ms"] = Median(floor_ms);
          state.counters["ratio"] = Median(ratio);
          state.counters["scalar_ms"] = Median(scalar_ms);
          state.counters["simd_speedup"] = Median(speedup);
          state.counters["pairs"] = static_cast<double>(frame.stats.ray_cube_pairs);
          state.counters["cubes"] = static_cast<double>(frame.stats.work.cubes_visited);
          state.SetLabel(frame.stats.kernel);
        })
        ->UseRealTime()
        ->Unit(benchmark::kMillisecond);
  }
}

// Twins/<scene>/512: two independent one-thread frames at once, each on its own thread with
// its own renderer (16 frames each per iteration), against one of them alone in the same
// iteration. twins_ms / alone_ms says what a second busy core costs the calling thread's core
// (shared caches, memory, clocks); only the calling thread's frames are timed, so a slower other
// core does not show here — Cores/* times each core on its own.
void RegisterTwins() {
  const Scene& scene = kMl;
  auto volume = LoadSceneVolume(scene.name, scene.file, "twins");
  if (!volume || DefaultThreadCount() < 2) return;
  auto first = std::make_shared<Renderer>(*volume), second = std::make_shared<Renderer>(*volume);
  first->BuildAcceleration(Filter::kQuadratic, RenderOptions().leaf_edge, BestKernels());
  second->BuildAcceleration(Filter::kQuadratic, RenderOptions().leaf_edge, BestKernels());
  benchmark::RegisterBenchmark("Twins/ml/512",
                               [=](benchmark::State& state) {
                                 const RenderOptions o = SceneOptions(scene, 512);
                                 constexpr int kFrames = 16;
                                 // Runs on two threads at once: returns the first failure instead of reporting it to `state`.
                                 auto frames = [&](Renderer& r, std::vector<double>* ms) {
                                   auto executor = MakeTileExecutor(1);
                                   Frame f;
                                   PCUBE_RETURN_IF_ERROR(r.Render(o, KernelsNamed("auto"), *executor, &f));
                                   for (int i = 0; i < kFrames; ++i) {
                                     PCUBE_RETURN_IF_ERROR(r.Render(o, KernelsNamed("auto"), *executor, &f));
                                     ms->push_back(f.stats.traverse_ms + f.stats.shade_ms);
                                   }
                                   return Status();
                                 };
                                 std::vector<double> alone, twins;
                                 for (auto _ : state) {
                                   Status mine = frames(*first, &alone), theirs;
                                   std::vector<double> other;
                                   std::thread partner([&] { theirs = frames(*second, &other); });
                                   if (mine.ok()) mine = frames(*first, &twins);
                                   partner.join();
                                   if (!mine.ok() || !theirs.ok()) {
                                     state.SkipWithError((mine.ok() ? theirs : mine).message().c_str());
                                     return;
                                   }
                                 }
                                 (void)volume;
                                 state.counters["alone_ms"] = Median(alone);
                                 state.counters["twins_ms"] = Median(twins);
                                 state.counters["ratio"] = Median(twins) / Median(alone);
                               })
      ->UseRealTime()
      ->Unit(benchmark::kMillisecond);
}

// Cores/<scene>/<size>: each iteration renders a 1-thread frame pinned to each CPU the process
// may use, in turn, then an all-threads frame (unpinned): on a machine whose cores differ in
// speed — this 2-core VM's two vCPUs at times differ by 10% or more on the CT head — the
// speedup over "one thread" depends on which core the 1-thread row happened to run on. Counters
// (medians over the iterations): cpu<k>_ms, all_ms; speedup_fastest = the fastest core's time
// over all_ms (the plain speedup when the 1-thread row lands on that core); speedup_mean = the
// cores' harmonic-mean 1-thread time over all_ms (their mean speed); efficiency = the time the
// cores' summed speeds allow, 1 / Σ(1/cpu<k>_ms), over all_ms. Linux only (sched affinity).
#ifdef __linux__
// The CPUs this process may run on (empty if unknown), and pinning the calling thread to one of
// them (cpu < 0: back to all of them).
std::vector<int> AllowedCpus() {
  cpu_set_t allowed;
  std::vector<int> cpus;
  if (sched_getaffinity(0, sizeof allowed, &allowed) != 0) return cpus;
  for (int c = 0; c < CPU_SETSIZE; ++c)
    if (CPU_ISSET(c, &allowed)) cpus.push_back(c);
  return cpus;
}
void PinThisThread(int cpu, const std::vector<int>& allowed) {
  cpu_set_t set;
  CPU_ZERO(&set);
  if (cpu >= 0) {
    CPU_SET(cpu, &set);
  } else {
    for (int c : allowed) CPU_SET(c, &set);
  }
  sched_setaffinity(0, sizeof set, &set);
}

void RegisterCores() {
  const std::vector<int> cpus = AllowedCpus();
  if (cpus.size() < 2 || cpus.size() > 16) return;
  const std::pair<const Scene*, int> cases[] = {{&kHeadFace, 512}, {&kMl, 512}};
  for (const auto& [scene, size] : cases) {
    auto volume = LoadSceneVolume(scene->name, scene->file, "cores");
    if (!volume) continue;
    auto renderer = std::make_shared<Renderer>(*volume);
    renderer->BuildAcceleration(Filter::kQuadratic, RenderOptions().leaf_edge, BestKernels());
    const std::string name = "Cores/" + scene->name + "/" + std::to_string(size);
    benchmark::RegisterBenchmark(name.c_str(),
                                 [=, scene = scene, size = size](benchmark::State& state) {
                                   const RenderOptions o = SceneOptions(*scene, size);
                                   auto one = MakeTileExecutor(1);
                                   auto all = MakeTileExecutor(static_cast<int>(cpus.size()));
                                   Frame f1, fa;
                                   // The all-threads frame first: oneTBB's workers are created unpinned, before any pinning.
                                   if (!RenderOrSkip(state, *renderer, o, *all, &fa)) return;
                                   if (!RenderOrSkip(state, *renderer, o, *one, &f1)) return;
                                   std::vector<std::vector<double>> core_ms(cpus.size());
                                   std::vector<double> all_ms;
                                   for (auto _ : state) {
                                     for (std::size_t k = 0; k < cpus.size(); ++k) {
                                       PinThisThread(cpus[k], cpus);
                                       double ms = 0;
                                       const bool ok = RenderOrSkip(state, *renderer, o, *one, &f1, &ms);
                                       PinThisThread(-1, cpus);
                                       if (!ok) return;
                                       core_ms[k].push_back(ms);
                                     }
                                     double ms = 0;
                                     if (!RenderOrSkip(state, *renderer, o, *all, &fa, &ms)) return;
                                     all_ms.push_back(ms);
                                   }
                                   const double all_median = Median(all_ms);
                                   double fastest = 1e300, rate = 0;
                                   for (std::size_t k = 0; k < cpus.size(); ++k) {
                                     const double m = Median(core_ms[k]);
                                     state.counters["cpu" + std::to_string(cpus[k]) + "_ms"] = m;
                                     fastest = std::min(fastest, m);
                                     rate += 1 / m;
                                   }
                                   (void)volume;
                                   state.counters["all_ms"] = all_median;
                                   state.counters["speedup_fastest"] = fastest / all_median;
                                   state.counters["speedup_mean"] = static_cast<double>(cpus.size()) / rate / all_median;
                                   state.counters["efficiency"] = 1 / rate / all_median;
                                   state.SetLabel(fa.stats.kernel);
                                 })
        ->UseRealTime()
        ->Unit(benchmark::kMillisecond);
  }
}

// Machine/cache-sharing/<MB>: is a line that one CPU has cached served to another from a shared
// cache? A dependent pointer chase through <MB> in random line order, timed per read on the
// first allowed CPU (cold, then again: its own caches) and then on the second (after the
// first): `other_ns` near `again_ns` means a shared last-level cache; near `cold_ns`, the
// second CPU fetches from memory (this VM: parallel/README.md). Diagnostic, not pcube's speed.
void RegisterCacheSharing() {
  const std::vector<int> cpus = AllowedCpus();
  if (cpus.size() < 2) return;
  for (int mb : {4}) {
    const std::string name = "Machine/cache-sharing/" + std::to_string(mb) + "MB";
    benchmark::RegisterBenchmark(name.c_str(),
                                 [=](benchmark::State& state) {
                                   const std::size_t lines = static_cast<std::size_t>(mb) << 14;  // 64-byte lines
                                   std::vector<std::uint64_t> next(lines * 8);
                                   std::vector<std::uint32_t> order(lines);
                                   for (std::size_t i = 0; i < lines; ++i) order[i] = static_cast<std::uint32_t>(i);
                                   std::mt19937_64 rng(7);
                                   std::shuffle(order.begin(), order.end(), rng);
                                   for (std::size_t i = 0; i < lines; ++i) next[order[i] * 8] = order[(i + 1) % lines] * 8;
                                   std::vector<char> flush(std::size_t{256} << 20, 1);
                                   auto chase_on = [&](int cpu) {
                                     double ns = 0;
                                     std::thread t([&] {
                                       PinThisThread(cpu, cpus);
                                       std::uint64_t p = order[0] * 8;
                                       const auto t0 = std::chrono::steady_clock::now();
                                       for (std::size_t i = 0; i < lines; ++i) p = next[p];
                                       ns = std::chrono::duration<double, std::nano>(std::chrono::steady_clock::now() - t0).count() /
                                            static_cast<double>(lines);
                                       benchmark::DoNotOptimize(p);
                                     });
                                     t.join();
                                     return ns;
                                   };
                                   std::vector<double> cold, again, other;
                                   for (auto _ : state) {
                                     for (std::size_t i = 0; i < flush.size(); i += 64)
                                       flush[i] = static_cast<char>(flush[i] + 1);  // evict
                                     cold.push_back(chase_on(cpus[0]));
                                     again.push_back(chase_on(cpus[0]));
                                     other.push_back(chase_on(cpus[1]));
                                   }
                                   state.counters["cold_ns"] = Median(cold);
                                   state.counters["again_ns"] = Median(again);
                                   state.counters["other_ns"] = Median(other);
                                 })
        ->Unit(benchmark::kMillisecond)
        ->Iterations(5);
  }
}
#else
void RegisterCores() {}
void RegisterCacheSharing() {}
#endif

// The paper's Table 1 and Table 2: each row renders a rotation of 36 views (10° steps about the
// scene's up axis, from the front view of ../shared/data/README.md) and reports the mean, min
// and max frame time in seconds, as the paper's columns, beside the paper's own numbers.
// Settings "paper": the paper's parameters (16 steps, 64² sub-positions, 64² quantized rays) run
// as the paper does — scalar reference kernel, C_n then h(t). "pcube": pcube's defaults — exact
// roots, exact rays (faster and more accurate than quantized ones here), the best kernel.
// A missing dataset is replaced by a synthetic stand-in of the same size, labelled as such.
void RegisterTables() {
  struct PaperRow {
    const char* scene;
    const char* file;
    double iso;
    Vec3 dir, up;
    double mean[3], min[3], max[3];  // at 256², 512², 768² (Table 1)
    double relevant_k, total_k;      // Table 2 at 512² (thousands); 0 if not in it
    double zoom;                     // framing: the front view's relevant rays at 512² match Table 2's (the paper's
                                     // framing is not stated; pcube's default fits the bounding sphere, ~2.6× fewer)
  };
  // One scene per row, by hand:
  // clang-format off
  const PaperRow rows[] = {
      {"head-face", "unc-cthead-paperlike/unc-cthead-paperlike.nrrd", 40, {0, 1, 0}, {0, 0, -1},
       {0.61, 1.6, 2.9}, {0.51, 1.2, 2.2}, {0.76, 2, 3.8}, 158, 728, 1.62},
      {"head-skull", "unc-cthead-paperlike/unc-cthead-paperlike.nrrd", 90, {0, 1, 0}, {0, 0, -1},
       {0.51, 1.0, 1.9}, {0.42, 0.8, 1.3}, {0.59, 1.3, 2.8}, 0, 0, 1.62},
      {"brain", "unc-mrbrain/unc-mrbrain.nrrd", 1400, {1, 0, 0}, {0, -1, 0},
       {0.74, 1.7, 3.9}, {0.49, 1.1, 3.6}, {0.88, 2.1, 4.5}, 123, 901, 1.69},
      {"ml", "", 0.5, {0, 1, 0}, {0, 0, 1}, {0.22, 0.8, 1.9}, {0.12, 0.4, 1.2}, {0.28, 1, 2.7}, 123, 972, 1.6},
  };
  // clang-format on
  const int sizes[3] = {256, 512, 768};
  for (const PaperRow& row : rows) {
    std::shared_ptr<Volume> volume;
    std::string source = "built-in ml:41";
    double iso = row.iso;
    if (std::string(row.file).empty()) {
      volume = std::make_shared<Volume>(MakeBuiltin("ml").value());
    } else {
      auto v = ReadVolumeFile(DataDir() + "/" + row.file);
      if (v.ok()) {
        volume = std::make_shared<Volume>(std::move(v).value());
        source = row.file;
      } else {
        // Stand-in of the paper's size class: a smooth radial field, iso 0.5.
        std::fprintf(stderr, "pcube_bench: %s not found (%s); Table rows use a synthetic stand-in\n", row.scene,
                     v.status().message().c_str());
        const std::array<std::int64_t, 3> dims = std::string(row.scene) == "brain" ? std::array<std::int64_t, 3>{256, 256, 109}
                                                                                   : std::array<std::int64_t, 3>{256, 256, 197};
        auto stand = std::make_shared<Volume>(dims, SampleType::kFloat32, std::array<double, 3>{1, 1, 1});
        for (std::int64_t k = 0; k < dims[2]; ++k)
          for (std::int64_t j = 0; j < dims[1]; ++j)
            for (std::int64_t i = 0; i < dims[0]; ++i) {
              const double hz = 0.5 * static_cast<double>(dims[2]);
              const double x = (static_cast<double>(i) - 128.0) / 128, y = (static_cast<double>(j) - 128.0) / 128,
                           z = (static_cast<double>(k) - hz) / hz;
              stand->Set(i, j, k, 1 - std::sqrt(x * x + y * y + z * z));
            }
        volume = stand;
        source = "synthetic stand-in (dataset not found)";
        iso = 0.5;
      }
    }
    auto renderer = std::make_shared<Renderer>(*volume);
    renderer->BuildAcceleration(Filter::kQuadratic, RenderOptions().leaf_edge, BestKernels());
    for (int s = 0; s < 3; ++s) {
      for (const char* settings : {"paper", "pcube"}) {
        for (int threads : {1, 0}) {
          const std::string name = std::string("Table1/") + row.scene + "/" + std::to_string(sizes[s]) + "/" + settings + "/" +
                                   (threads == 1 ? "1thread" : "allthreads");
          benchmark::RegisterBenchmark(name.c_str(),
                                       [=](benchmark::State& state) {
                                         RenderOptions o;
                                         o.iso = iso;
                                         o.camera.dir = row.dir;
                                         o.camera.up = row.up;
                                         o.camera.width = o.camera.height = sizes[s];
                                         o.camera.zoom = row.zoom;
                                         const bool paper = std::string(settings) == "paper";
                                         if (paper) {
                                           o.roots = Roots::kSampled;
                                           o.crossing = Crossing::kPolynomial;
                                           o.rays = RayMode::kQuantized;
                                         }
                                         const Kernels& kernels = KernelsNamed(paper ? "scalar" : "auto");
                                         auto executor = MakeTileExecutor(threads);
                                         Frame frame;
                                         if (!RenderOrSkip(state, *renderer, o, *executor, &frame, nullptr, kernels))
                                           return;  // warm-up
                                         double sum = 0, lo = 1e300, hi = 0;
                                         FrameStats front;
                                         int frames = 0;
                                         for (auto _ : state) {
                                           for (int view = 0; view < 36; ++view) {
                                             o.camera.azimuth_deg = 10.0 * view;
                                             double ms = 0;
                                             if (!RenderOrSkip(state, *renderer, o, *executor, &frame, &ms, kernels)) return;
                                             const double sec = ms * 1e-3;
                                             if (view == 0) front = frame.stats;
                                             sum += sec, lo = std::min(lo, sec), hi = std::max(hi, sec), ++frames;
                                           }
                                         }
                                         (void)volume;
                                         state.counters["mean_s"] = sum / frames;
                                         state.counters["min_s"] = lo;
                                         state.counters["max_s"] = hi;
                                         state.counters["paper_mean_s"] = row.mean[s];
                                         state.counters["paper_min_s"] = row.min[s];
                                         state.counters["paper_max_s"] = row.max[s];
                                         state.counters["speedup_mean"] = row.mean[s] / (sum / frames);
                                         state.counters["threads"] = front.threads;
                                         state.counters["zoom"] = row.zoom;
                                         // Table 2 (front view).
                                         state.counters["relevant_rays"] = static_cast<double>(front.relevant_rays);
                                         state.counters["ray_cube_pairs"] = static_cast<double>(front.ray_cube_pairs);
                                         if (row.relevant_k > 0) {
                                           state.counters["paper_relevant_rays"] = row.relevant_k * 1000;
                                           state.counters["paper_ray_cube_pairs"] = row.total_k * 1000;
                                         }
                                         state.SetLabel(front.kernel + " | " + source);
                                       })
              ->Iterations(1)
              ->UseRealTime()
              ->Unit(benchmark::kMillisecond);
        }
      }
    }
  }
}

}  // namespace
}  // namespace pcube

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  pcube::MeasurePeak();
  pcube::RegisterKernels();
  pcube::RegisterFrames();
  pcube::RegisterScaling();
  pcube::RegisterSkips();
  pcube::RegisterAlternatingRows();
  pcube::RegisterEfficiency();
  pcube::RegisterOctreeBuild();
  pcube::RegisterTwins();
  pcube::RegisterCores();
  pcube::RegisterCacheSharing();
  pcube::RegisterTables();
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
