// `pcube verify`: renders the same frame with the scalar reference and with a SIMD kernel
// (--kernel, default the best this CPU runs) and reports where they differ — the check a user
// runs on a new CPU. Exit 0 when the differences are within the documented bounds, 1 if not.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "cli.h"
#include "pcube/kernel_registry.h"
#include "pcube/parallel.h"

namespace pcube::cli {
namespace {

double Percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<std::size_t>(q * static_cast<double>(v.size())))];
}

}  // namespace

VerifyFigures CompareFrames(const Frame& ref, const Frame& test, double position_tolerance) {
  VerifyFigures v;
  std::vector<double> pos, angle;
  for (std::size_t p = 0; p < ref.hit.size(); ++p) {
    v.reference_hits += ref.hit[p] != 0;
    v.hits += test.hit[p] != 0;
    int pd = 0;
    for (int c = 0; c < 3; ++c) pd = std::max(pd, std::abs(int(ref.rgb[3 * p + c]) - int(test.rgb[3 * p + c])));
    v.pixels_differ += pd > 0;
    v.max_pixel = std::max(v.max_pixel, pd);
    if ((ref.hit[p] != 0) != (test.hit[p] != 0)) {
      ++v.coverage;
      continue;
    }
    if (!ref.hit[p]) continue;
    double d2 = 0;
    Vec3 nr, nt;
    for (int a = 0; a < 3; ++a) {
      d2 += std::pow(double(ref.position[3 * p + a]) - test.position[3 * p + a], 2);
      nr[a] = ref.normal[3 * p + a], nt[a] = test.normal[3 * p + a];
    }
    pos.push_back(std::sqrt(d2));
    v.far += pos.back() > position_tolerance;
    angle.push_back(AngleDegrees(nr, nt));
  }
  double rms = 0;
  for (double d : pos) rms += d * d;
  v.common_hits = static_cast<std::int64_t>(pos.size());
  v.position_rms = pos.empty() ? 0 : std::sqrt(rms / static_cast<double>(pos.size()));
  v.position_max = pos.empty() ? 0.0 : *std::max_element(pos.begin(), pos.end());
  v.position_p99 = Percentile(pos, 0.99);
  v.normal_max_deg = angle.empty() ? 0.0 : *std::max_element(angle.begin(), angle.end());
  v.normal_p99_deg = Percentile(angle, 0.99);
  const std::int64_t allowed = v.reference_hits / 2000 + 1;
  v.pass = v.coverage <= allowed && v.far <= allowed;
  return v;
}

Status CheckVerifyFlags(const VerifyFlags& verify) {
  if (Status s = CheckKernel(verify.against); !s.ok()) {
    std::string why = s.message();
    if (why.rfind("--kernel: ", 0) == 0) why = why.substr(10);
    return Status::Error("--against: " + why);
  }
  if (!(verify.position_tolerance >= 0 && verify.position_tolerance <= 1e3)) {
    return Status::Error("--tolerance: must be a distance in voxels from 0 to 1000");
  }
  return Status();
}

int RunVerify(const InputOptions& in, const RenderFlags& flags, const VerifyFlags& verify, const CLI::App& app) {
  const std::string& against = verify.against;
  const double position_tolerance = verify.position_tolerance;
  RenderSetup setup;
  Status s = CheckVerifyFlags(verify);
  if (s.ok() && app.count("--out") + app.count("--aov") + app.count("--stats") > 0) {
    s = Status::Error("--out, --aov and --stats: verify writes no files (render them with 'pcube render')");
  }
  if (s.ok()) s = BuildRenderSetup(in, flags, app, 2, &setup);
  if (!s.ok()) {
    std::fprintf(stderr, "pcube verify: %s\n", s.message().c_str());
    return kExitBadInput;
  }
  RenderOptions opt = setup.options;
  auto reference = MakeKernels(against);  // checked above
  if (!reference.ok()) {
    std::fprintf(stderr, "pcube verify: --against: %s\n", reference.status().message().c_str());
    return kExitBadInput;
  }
  auto executor = MakeTileExecutor(setup.threads);
  Renderer renderer(setup.volume);
  renderer.BuildAcceleration(opt.filter, opt.leaf_edge, &setup.kernels);  // every kernel gives the same codes
  Frame ref, test;
  double ref_ms = 1e300, test_ms = 1e300;
  for (int i = 0; i < setup.frames; ++i) {  // best of --frames for the timing line
    if (!(s = renderer.Render(opt, reference.value(), *executor, &ref)).ok()) {
      std::fprintf(stderr, "pcube verify: %s\n", s.message().c_str());
      return kExitBadInput;
    }
    if (!(s = renderer.Render(opt, setup.kernels, *executor, &test)).ok()) {
      std::fprintf(stderr, "pcube verify: %s\n", s.message().c_str());
      return kExitBadInput;
    }
    ref_ms = std::min(ref_ms, ref.stats.total_ms);
    test_ms = std::min(test_ms, test.stats.total_ms);
  }
  const VerifyFigures v = CompareFrames(ref, test, position_tolerance);
  std::printf("verify: %s against %s on %s, %dx%d, iso %g (%s), %s filter, %s rays, %s\n", test.stats.kernel.c_str(),
              ref.stats.kernel.c_str(), setup.volume.name().c_str(), ref.width, ref.height, opt.iso, setup.iso_source.c_str(),
              std::string(FilterName(opt.filter)).c_str(), opt.rays == RayMode::kExact ? "exact" : "quantized",
              opt.precision == Precision::kDouble ? "double" : "float");
  std::printf("hit pixels:      %lld (reference) and %lld; coverage differs on %lld (%.4f%% of hits)\n",
              static_cast<long long>(v.reference_hits), static_cast<long long>(v.hits), static_cast<long long>(v.coverage),
              v.reference_hits ? 100.0 * static_cast<double>(v.coverage) / static_cast<double>(v.reference_hits) : 0.0);
  std::printf("hit position:    max %.3g, p99 %.3g, rms %.3g voxel over %lld common hits; %lld beyond %g\n", v.position_max,
              v.position_p99, v.position_rms, static_cast<long long>(v.common_hits), static_cast<long long>(v.far),
              position_tolerance);
  std::printf("normal:          max %.3g, p99 %.3g degrees\n", v.normal_max_deg, v.normal_p99_deg);
  std::printf("pixel value:     %lld pixels differ, by at most %d/255\n", static_cast<long long>(v.pixels_differ), v.max_pixel);
  std::printf("frame time:      %s %.2f ms, %s %.2f ms (%.2fx), best of %d\n", ref.stats.kernel.c_str(), ref_ms,
              test.stats.kernel.c_str(), test_ms, test_ms > 0 ? ref_ms / test_ms : 0.0, setup.frames);
  std::printf("result:          %s (bounds: coverage and positions beyond %g voxel each on at most 0.05%% of hits + 1)\n",
              v.pass ? "PASS" : "FAIL", position_tolerance);
  return v.pass ? kExitOk : kExitFailure;
}

}  // namespace pcube::cli
