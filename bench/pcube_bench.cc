// pcube_bench: the scalar reference kernel per (ray, cube) pair, and whole frames of the
// paper's scenes. Items are (ray, cube) pairs for kernel rows and frames for frame rows.
// Real volumes come from $PCUBE_DATA (default ../shared/data); a missing one is reported and
// its rows are skipped with a message.
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <filesystem>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "pcube/io.h"
#include "pcube/kernel.h"
#include "pcube/parallel.h"
#include "pcube/render.h"

namespace pcube {
namespace {

constexpr std::size_t kPairs = 4096;

// Random cubes and rays as a renderer would meet them: 16-bit-range support, random segments.
template <typename T>
struct KernelInputs {
  std::vector<T> s = std::vector<T>(kSupport);
  std::vector<T> k;
  std::vector<const T*> kp;
  std::vector<Segment<T>> seg;
  std::vector<T> c = std::vector<T>(kPairs * kRayCoefficients), tau = std::vector<T>(kPairs);
  KernelInputs() {
    std::mt19937 rng(1);
    std::uniform_real_distribution<double> u(-0.5, 0.5), val(-500, 500);
    T support[kSupport];
    for (auto& x : support) x = static_cast<T>(val(rng));
    CubeCoefficientsRef(Filter::kQuadratic, support, s.data());
    k.resize(kPairs * kKTableSize);
    for (std::size_t r = 0; r < kPairs; ++r) {
      Segment<T> sg;
      for (int i = 0; i < 3; ++i) sg.entry[i] = static_cast<T>(u(rng)), sg.delta[i] = static_cast<T>(u(rng));
      seg.push_back(sg);
      RayKTable(sg, &k[r * kKTableSize]);
      kp.push_back(&k[r * kKTableSize]);
    }
  }
};

template <typename T>
void BM_RayPolynomialsFromK(benchmark::State& state) {
  KernelInputs<T> in;
  auto kernel = MakeScalarKernel<T>();
  for (auto _ : state) {
    kernel->RayPolynomialsFromK(in.s.data(), in.kp.data(), kPairs, in.c.data());
    benchmark::DoNotOptimize(in.c.data());
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * kPairs));
}

template <typename T>
void BM_RayPolynomialsFromSegments(benchmark::State& state) {
  KernelInputs<T> in;
  auto kernel = MakeScalarKernel<T>();
  for (auto _ : state) {
    kernel->RayPolynomialsFromSegments(in.s.data(), in.seg.data(), kPairs, in.c.data());
    benchmark::DoNotOptimize(in.c.data());
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * kPairs));
}

template <typename T>
void BM_FirstCrossings(benchmark::State& state) {
  KernelInputs<T> in;
  auto kernel = MakeScalarKernel<T>();
  kernel->RayPolynomialsFromSegments(in.s.data(), in.seg.data(), kPairs, in.c.data());
  for (auto _ : state) {
    kernel->FirstCrossings(in.c.data(), kPairs, 16, in.tau.data(), nullptr);
    benchmark::DoNotOptimize(in.tau.data());
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * kPairs));
}

BENCHMARK_TEMPLATE(BM_RayPolynomialsFromK, float)->Name("RayPolynomialsFromK/reference/float");
BENCHMARK_TEMPLATE(BM_RayPolynomialsFromK, double)->Name("RayPolynomialsFromK/reference/double");
BENCHMARK_TEMPLATE(BM_RayPolynomialsFromSegments, float)->Name("RayPolynomialsFromSegments/reference/float");
BENCHMARK_TEMPLATE(BM_FirstCrossings, float)->Name("FirstCrossings16/reference/float");

struct Scene {
  std::string name, file;  // file empty: built-in `name`
  double iso;
  Vec3 dir, up;
};

std::string DataDir() {
  const char* env = std::getenv("PCUBE_DATA");
  return env ? env : PCUBE_DEFAULT_DATA;
}

// One frame of a scene at the paper's settings (16 steps, 64² subdivisions, 64² rays).
void RegisterFrames() {
  const Scene scenes[] = {
      {"ml", "", 0.5, {0, 1, 0}, {0, 0, 1}},
      {"head-face", "unc-cthead-paperlike/unc-cthead-paperlike.nrrd", 40, {0, 1, 0}, {0, 0, -1}},
      {"head-skull", "unc-cthead-paperlike/unc-cthead-paperlike.nrrd", 90, {0, 1, 0}, {0, 0, -1}},
      {"brain", "unc-mrbrain/unc-mrbrain.nrrd", 1400, {1, 0, 0}, {0, -1, 0}},
  };
  for (const Scene& scene : scenes) {
    std::shared_ptr<Volume> volume;
    if (scene.file.empty()) {
      volume = std::make_shared<Volume>(MakeBuiltin(scene.name).value());
    } else {
      const std::string path = DataDir() + "/" + scene.file;
      auto v = ReadVolumeFile(path);
      if (!v.ok()) {
        std::fprintf(stderr, "pcube_bench: %s not available (%s); its frame rows are skipped\n", scene.name.c_str(),
                     v.status().message().c_str());
        continue;
      }
      volume = std::make_shared<Volume>(std::move(v).value());
    }
    auto renderer = std::make_shared<Renderer>(*volume);
    renderer->Octree(Filter::kQuadratic);  // built once per volume, outside the timed frames
    for (int size : {256, 512}) {
      for (int threads : {1, 0}) {
        const std::string name = "Frame/" + scene.name + "/" + std::to_string(size) + "/" +
                                 (threads == 1 ? std::string("1thread") : std::string("allthreads"));
        benchmark::RegisterBenchmark(name.c_str(), [=](benchmark::State& state) {
          RenderOptions o;
          o.iso = scene.iso;
          o.camera.dir = scene.dir;
          o.camera.up = scene.up;
          o.camera.width = o.camera.height = size;
          auto executor = MakeTileExecutor(threads);
          Frame frame;
          for (auto _ : state) {
            const Status s = renderer->Render(o, *executor, &frame);
            if (!s.ok()) {
              state.SkipWithError(s.message().c_str());
              return;
            }
          }
          const FrameStats& last = frame.stats;
          (void)volume;
          state.counters["relevant_rays"] = static_cast<double>(last.relevant_rays);
          state.counters["ray_cube_pairs"] = static_cast<double>(last.ray_cube_pairs);
          state.counters["threads"] = last.threads;
          state.SetItemsProcessed(state.iterations());
        })->UseRealTime()->MeasureProcessCPUTime()->Unit(benchmark::kMillisecond);
      }
    }
  }
}

}  // namespace
}  // namespace pcube

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  pcube::RegisterFrames();
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
