// pcube_resampled: the reconstruction filters on a real volume against a finer sampling of the
// same object. The CT head (8-bit, 256×256×197) is the fine reference; every other voxel of it
// (128×128×99, spacing 2) is what a coarser scan would have recorded. Each filter renders the
// coarse volume (quadratic B-spline — the paper's —, trilinear, and the interpolating quadratic
// spline of --prefilter), and each hit is measured against the isosurface of the fine volume:
//   distance ≈ |f(p) − iso| / |∇f(p)|  (first order, in fine voxels),
// normal error = angle between the hit's normal and ∇f(p), with f reconstructed from the fine
// samples by the interpolating spline (the smooth reference) and, as a check that the ranking does
// not come from that choice, by trilinear interpolation. Prints a Markdown table.
//
//   pcube_resampled [--size N] [--frames N] [--iso V]      (PCUBE_DATA: folder of the shared volumes)
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <tuple>
#include <vector>

#include "pcube/io.h"
#include "pcube/parallel.h"
#include "pcube/prefilter.h"
#include "pcube/render.h"

namespace pcube {
namespace {

double Percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<std::size_t>(q * static_cast<double>(v.size())))];
}

// The coarse scan, spacing doubled, coarse voxel i centred where fine voxel 2i is: point samples
// (every other voxel), or the fine voxels' average over the coarse voxel's footprint (weights
// ¼, ½, ¼ per axis around 2i: a detector that integrates over twice the fine width), rounded to
// the fine type.
Volume Subsample(const Volume& fine, bool average) {
  const auto& d = fine.dims();
  const std::array<std::int64_t, 3> c{(d[0] + 1) / 2, (d[1] + 1) / 2, (d[2] + 1) / 2};
  const auto& s = fine.spacing();
  Volume out(c, fine.type(), {2 * s[0], 2 * s[1], 2 * s[2]});
  constexpr double w[3] = {0.25, 0.5, 0.25};
  for (std::int64_t k = 0; k < c[2]; ++k)
    for (std::int64_t j = 0; j < c[1]; ++j)
      for (std::int64_t i = 0; i < c[0]; ++i) {
        if (!average) {
          out.Set(i, j, k, fine.At(2 * i, 2 * j, 2 * k));
          continue;
        }
        double sum = 0;
        for (int dz = -1; dz <= 1; ++dz)
          for (int dy = -1; dy <= 1; ++dy)
            for (int dx = -1; dx <= 1; ++dx) sum += w[dx + 1] * w[dy + 1] * w[dz + 1] * fine.AtClamped(2 * i + dx, 2 * j + dy, 2 * k + dz);
        out.Set(i, j, k, fine.type() == SampleType::kFloat32 ? sum : std::round(sum));
      }
  return out;
}

struct Reference {
  const Volume* samples;  // the fine volume, or its interpolating-spline coefficients
  Filter filter;
  const char* name;
};

struct Row {
  double ms = 0, median = 0, p99 = 0, normal_median = 0, normal_p99 = 0;
  std::int64_t hits = 0, measured = 0;
};

// Distance and normal error of every hit (caps left out) against the reference's isosurface.
void Measure(const Frame& f, const Reference& ref, double iso, Row* row) {
  std::vector<double> dist, angle;
  const auto& d = ref.samples->dims();
  for (std::size_t p = 0; p < f.hit.size(); ++p) {
    if (f.hit[p] != 1) continue;
    ++row->hits;
    // Coarse index → fine index: x_fine = 2 · x_coarse.
    double q[3];
    for (int a = 0; a < 3; ++a) q[a] = 2.0 * f.position[3 * p + a];
    bool inside = true;
    for (int a = 0; a < 3; ++a) inside &= q[a] >= DomainLow(ref.filter) + 1e-3 && q[a] <= DomainHigh(ref.filter, d[a]) - 1e-3;
    if (!inside) continue;
    const double h = EvaluateFieldDirect(*ref.samples, ref.filter, q[0], q[1], q[2]) - iso;
    double g[3], len = 0;
    for (int a = 0; a < 3; ++a) {
      double u[3] = {q[0], q[1], q[2]}, v[3] = {q[0], q[1], q[2]};
      u[a] += 1e-3, v[a] -= 1e-3;
      g[a] = (EvaluateFieldDirect(*ref.samples, ref.filter, u[0], u[1], u[2]) -
              EvaluateFieldDirect(*ref.samples, ref.filter, v[0], v[1], v[2])) / 2e-3;
      len += g[a] * g[a];
    }
    len = std::sqrt(len);
    if (len < 1e-6) continue;
    ++row->measured;
    dist.push_back(std::fabs(h) / len);
    // The frame's normal is the index-space gradient of the coarse field: the fine gradient has
    // the same direction (isotropic spacing), and the outward normal points against it.
    angle.push_back(AngleDegrees({f.normal[3 * p], f.normal[3 * p + 1], f.normal[3 * p + 2]}, {g[0] / len, g[1] / len, g[2] / len}));
  }
  row->median = Percentile(dist, 0.5);
  row->p99 = Percentile(dist, 0.99);
  row->normal_median = Percentile(angle, 0.5);
  row->normal_p99 = Percentile(angle, 0.99);
}

}  // namespace
}  // namespace pcube

int main(int argc, char** argv) {
  using namespace pcube;
  int size = 512, frames = 5;
  double iso = 40;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string a = argv[i];
    if (a == "--size") size = std::atoi(argv[i + 1]);
    else if (a == "--frames") frames = std::atoi(argv[i + 1]);
    else if (a == "--iso") iso = std::atof(argv[i + 1]);
    else {
      std::fprintf(stderr, "usage: pcube_resampled [--size N] [--frames N] [--iso V]\n");
      return 2;
    }
  }
  if (size < 16 || size > 4096 || frames < 1 || frames > 1000 || !std::isfinite(iso)) {
    std::fprintf(stderr, "pcube_resampled: --size 16..4096, --frames 1..1000, finite --iso\n");
    return 2;
  }
  const char* env = std::getenv("PCUBE_DATA");
  const std::string path = std::string(env ? env : PCUBE_DEFAULT_DATA) + "/unc-cthead-paperlike/unc-cthead-paperlike.nrrd";
  auto fine = ReadVolumeFile(path);
  if (!fine.ok()) {
    std::fprintf(stderr, "pcube_resampled: the CT head was not found (%s); nothing to measure\n", fine.status().message().c_str());
    return 1;
  }
  const Volume fine_coefficients = PrefilterQuadratic(fine.value());
  const Reference refs[] = {{&fine_coefficients, Filter::kQuadratic, "fine, interpolating spline"},
                            {&fine.value(), Filter::kTrilinear, "fine, trilinear"}};
  std::printf("CT head (`unc-cthead-paperlike`, iso %g): coarse volume = half the resolution (spacing 2), %d² front view "
              "(dir 0,1,0, up 0,0,-1), exact rays and roots, one thread, median of %d frames. Distance from each hit to the "
              "fine volume's isosurface, in fine voxels (|f − iso| / |∇f|), and normal error.\n\n",
              iso, size, frames);
  std::printf("| coarse scan | filter on the coarse volume | frame ms | reference | hits | distance median | distance p99 | normal median (°) | normal p99 (°) |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|\n");
  auto executor = MakeTileExecutor(1);
  struct Variant {
    const char* name;
    const Volume* volume;
    Filter filter;
    const char* scan;
  };
  std::vector<Variant> variants;
  const Volume point = Subsample(fine.value(), false), point_coefficients = PrefilterQuadratic(point);
  const Volume box = Subsample(fine.value(), true), box_coefficients = PrefilterQuadratic(box);
  for (const auto& [scan, vol, coefficients] : {std::tuple{"every other voxel", &point, &point_coefficients},
                                                std::tuple{"¼ ½ ¼ average", &box, &box_coefficients}}) {
    variants.push_back({"quadratic B-spline (paper)", vol, Filter::kQuadratic, scan});
    variants.push_back({"trilinear", vol, Filter::kTrilinear, scan});
    variants.push_back({"interpolating quadratic (--prefilter)", coefficients, Filter::kQuadratic, scan});
  }
  for (const Variant& v : variants) {
    Renderer renderer(*v.volume);
    RenderOptions o;
    o.iso = iso;
    o.filter = v.filter;
    o.roots = Roots::kExact;
    o.camera.dir = {0, 1, 0};
    o.camera.up = {0, 0, -1};
    o.camera.width = o.camera.height = size;
    Frame f;
    std::vector<double> ms;
    for (int k = 0; k <= frames; ++k) {  // the first frame warms up (and builds the octree)
      const auto t0 = std::chrono::steady_clock::now();
      if (!renderer.Render(o, *executor, &f).ok()) return 1;
      if (k > 0) ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    }
    for (const Reference& ref : refs) {
      std::fprintf(stderr, "[%s against %s]\n", v.name, ref.name);
      Row row;
      row.ms = Percentile(ms, 0.5);
      Measure(f, ref, iso, &row);
      std::printf("| %s | %s | %.1f | %s | %lld | %.3f | %.3f | %.2f | %.2f |\n", v.scan, v.name, row.ms, ref.name,
                  static_cast<long long>(row.hits), row.median, row.p99, row.normal_median, row.normal_p99);
    }
  }
  return 0;
}
