// pcube_resampled: the reconstruction filters on a real volume, where no analytic surface exists.
// Each filter — the paper's quadratic B-spline, trilinear, and the interpolating quadratic spline
// of --prefilter — renders the CT head (8-bit, 256×256×197), and each hit is measured against a
// reference isosurface:
//   distance ≈ |f(p) − iso| / |∇f(p)|  (first order, in the reference's voxels),
//   normal error = angle between the hit's normal and ∇f(p).
// 1. Against a finer scan: the filters render a coarse scan (spacing 2: every other voxel, the
//    ¼ ½ ¼ average, or — band-limited — the head smoothed by a Gaussian of σ fine voxels and then
//    every other voxel) and f is the fine volume it was taken from, reconstructed by the
//    interpolating quadratic, trilinear and the interpolating cubic spline (three references, so
//    that the ranking is seen not to come from the reference's filter).
// 2. Against the samples' own band-limited reading: the filters render the head as recorded and f
//    is the interpolating cubic B-spline of the same samples (what a finely resampled volume
//    converges to under that reconstruction, evaluated exactly).
// Prints Markdown tables (bench/resampled.md).
//
//   pcube_resampled [--size N] [--frames N] [--iso V]      (PCUBE_DATA: folder of the shared volumes)
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <string>
#include <tuple>
#include <vector>

#include "pcube/io.h"
#include "pcube/kernel_registry.h"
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
            for (int dx = -1; dx <= 1; ++dx)
              sum += w[dx + 1] * w[dy + 1] * w[dz + 1] * fine.AtClamped(2 * i + dx, 2 * j + dy, 2 * k + dz);
        out.Set(i, j, k, fine.type() == SampleType::kFloat32 ? sum : std::round(sum));
      }
  return out;
}

// The fine volume smoothed by a Gaussian of standard deviation sigma (fine voxels), separable,
// truncated at 4σ, clamped at the border, in float32 (no rounding). Sampled every other voxel it
// is a band-limited object scanned at twice the spacing: what is left of the error is the
// reconstruction filter's, not detail that the coarse grid cannot hold.
Volume GaussianSmoothed(const Volume& in, double sigma) {
  const auto d = in.dims();
  const int radius = static_cast<int>(std::ceil(4 * sigma));
  std::vector<double> w(2 * radius + 1);
  double total = 0;
  for (int r = -radius; r <= radius; ++r) total += w[r + radius] = std::exp(-0.5 * r * r / (sigma * sigma));
  for (double& x : w) x /= total;
  Volume a(d, SampleType::kFloat32, in.spacing()), b(d, SampleType::kFloat32, in.spacing());
  for (std::int64_t k = 0; k < d[2]; ++k)
    for (std::int64_t j = 0; j < d[1]; ++j)
      for (std::int64_t i = 0; i < d[0]; ++i) a.Set(i, j, k, in.At(i, j, k));
  for (int axis = 0; axis < 3; ++axis) {
    const Volume& src = axis == 1 ? b : a;
    Volume& dst = axis == 1 ? a : b;
    for (std::int64_t k = 0; k < d[2]; ++k)
      for (std::int64_t j = 0; j < d[1]; ++j)
        for (std::int64_t i = 0; i < d[0]; ++i) {
          double sum = 0;
          for (int r = -radius; r <= radius; ++r)
            sum += w[r + radius] * src.AtClamped(i + (axis == 0) * r, j + (axis == 1) * r, k + (axis == 2) * r);
          dst.Set(i, j, k, sum);
        }
  }
  return b;  // x into b, y into a, z into b
}

// The interpolating cubic B-spline of a volume's samples, clamped at the border like the
// renderer's fields: coefficients c solve (c[i−1] + 4 c[i] + c[i+1]) / 6 = P[i] along each axis
// (tridiagonal, solved exactly per line), and the field at x is Σ c[i] β3(x − i). One order above
// every filter measured here and interpolating: the reference for "the surface the samples
// describe" when no finer scan exists (a band-limited reading of the samples, evaluated exactly
// rather than resampled onto a finer grid). Only this tool needs it, so it lives here.
class CubicSplineField {
 public:
  explicit CubicSplineField(const Volume& v) : d_(v.dims()), c_(static_cast<std::size_t>(d_[0] * d_[1] * d_[2])) {
    for (std::int64_t k = 0; k < d_[2]; ++k)
      for (std::int64_t j = 0; j < d_[1]; ++j)
        for (std::int64_t i = 0; i < d_[0]; ++i) c_[Index(i, j, k)] = static_cast<float>(v.At(i, j, k));
    const std::int64_t stride[3] = {1, d_[0], d_[0] * d_[1]};
    std::vector<double> line, diag;
    for (int axis = 0; axis < 3; ++axis) {
      const std::int64_t n = d_[axis];
      const int u = axis == 0 ? 1 : 0, w = axis == 2 ? 1 : 2;  // the two other axes
      for (std::int64_t b = 0; b < d_[w]; ++b)
        for (std::int64_t a = 0; a < d_[u]; ++a) {
          const std::int64_t base = a * stride[u] + b * stride[w];
          line.assign(static_cast<std::size_t>(n), 0);
          for (std::int64_t i = 0; i < n; ++i) line[i] = c_[static_cast<std::size_t>(base + i * stride[axis])];
          Solve(&line, &diag);
          for (std::int64_t i = 0; i < n; ++i) c_[static_cast<std::size_t>(base + i * stride[axis])] = static_cast<float>(line[i]);
        }
    }
  }
  double operator()(double x, double y, double z) const {
    const double p[3] = {x, y, z};
    std::int64_t at[3][4];
    double wt[3][4];
    for (int a = 0; a < 3; ++a) {
      const double f = std::floor(p[a]), t = p[a] - f;
      const double s = 1 - t;
      wt[a][0] = s * s * s / 6;
      wt[a][1] = (3 * t * t * t - 6 * t * t + 4) / 6;
      wt[a][2] = (-3 * t * t * t + 3 * t * t + 3 * t + 1) / 6;
      wt[a][3] = t * t * t / 6;
      for (int m = 0; m < 4; ++m) at[a][m] = std::clamp(static_cast<std::int64_t>(f) - 1 + m, std::int64_t{0}, d_[a] - 1);
    }
    double sum = 0;
    for (int k = 0; k < 4; ++k)
      for (int j = 0; j < 4; ++j) {
        double row = 0;
        for (int i = 0; i < 4; ++i) row += wt[0][i] * c_[Index(at[0][i], at[1][j], at[2][k])];
        sum += wt[1][j] * wt[2][k] * row;
      }
    return sum;
  }
  const std::array<std::int64_t, 3>& dims() const { return d_; }

 private:
  std::size_t Index(std::int64_t i, std::int64_t j, std::int64_t k) const {
    return static_cast<std::size_t>(i + d_[0] * (j + d_[1] * k));
  }
  // (c[i−1] + 4 c[i] + c[i+1]) / 6 = P[i], with c[−1] = c[0] and c[n] = c[n−1]: forward
  // elimination and back substitution (Thomas), in place.
  static void Solve(std::vector<double>* pv, std::vector<double>* dv) {
    std::vector<double>& p = *pv;
    std::vector<double>& d = *dv;
    const std::size_t n = p.size();
    if (n == 1) return;  // c = P
    d.assign(n, 0);
    for (double& x : p) x *= 6;
    // Rows: (5, 1) first, (1, 4, 1) inside, (1, 5) last.
    d[0] = 5;
    for (std::size_t i = 1; i < n; ++i) {
      const double m = 1 / d[i - 1];
      d[i] = (i + 1 == n ? 5 : 4) - m;
      p[i] -= m * p[i - 1];
    }
    p[n - 1] /= d[n - 1];
    for (std::size_t i = n - 1; i-- > 0;) p[i] = (p[i] - p[i + 1]) / d[i];
  }

  std::array<std::int64_t, 3> d_;
  std::vector<float> c_;
};

// Self-check of a cubic reference: it must pass through the samples it was built from (to the
// float32 coefficients' rounding), at 4096 voxels spread over the volume.
bool PassesThroughSamples(const CubicSplineField& cubic, const Volume& v) {
  const auto& d = v.dims();
  double worst = 0, range = 0;
  for (std::int64_t n = 0; n < 4096; ++n) {
    const std::int64_t i = (n * 7919) % d[0], j = (n * 104729) % d[1], k = (n * 1299709) % d[2];
    worst = std::max(worst, std::fabs(cubic(static_cast<double>(i), static_cast<double>(j), static_cast<double>(k)) - v.At(i, j, k)));
    range = std::max(range, std::fabs(v.At(i, j, k)));
  }
  if (worst <= 1e-5 * std::max(range, 1.0)) return true;
  std::fprintf(stderr, "pcube_resampled: the cubic reference misses the samples by %g; not measuring\n", worst);
  return false;
}

// A reference surface: the isovalue of a field over index space [lo, hi_n] per axis, where
// `scale` maps the frame's index coordinates into the field's (2 for a coarse scan of it).
struct Reference {
  std::function<double(double, double, double)> field;
  std::array<std::int64_t, 3> dims;
  double low;  // the field's domain: [low, dims − 1 + (−low)] per axis
  double scale;
  const char* name;
};

struct Row {
  double ms = 0, median = 0, p99 = 0, normal_median = 0, normal_p99 = 0;
  std::int64_t hits = 0, measured = 0;
};

// Distance and normal error of every hit (caps left out) against the reference's isosurface.
void Measure(const Frame& f, const Reference& ref, double iso, Row* row) {
  std::vector<double> dist, angle;
  for (std::size_t p = 0; p < f.hit.size(); ++p) {
    if (f.hit[p] != 1) continue;
    ++row->hits;
    double q[3];
    for (int a = 0; a < 3; ++a) q[a] = ref.scale * f.position[3 * p + a];
    bool inside = true;
    for (int a = 0; a < 3; ++a) inside &= q[a] >= ref.low + 1e-3 && q[a] <= static_cast<double>(ref.dims[a] - 1) - ref.low - 1e-3;
    if (!inside) continue;
    const double h = ref.field(q[0], q[1], q[2]) - iso;
    double g[3], len = 0;
    for (int a = 0; a < 3; ++a) {
      double u[3] = {q[0], q[1], q[2]}, v[3] = {q[0], q[1], q[2]};
      u[a] += 1e-3, v[a] -= 1e-3;
      g[a] = (ref.field(u[0], u[1], u[2]) - ref.field(v[0], v[1], v[2])) / 2e-3;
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

// A sampled volume as a reference: its field under one of the renderer's filters.
Reference SampledReference(const Volume& v, Filter filter, double scale, const char* name) {
  const Volume* vp = &v;
  return {[vp, filter](double x, double y, double z) { return EvaluateFieldDirect(*vp, filter, x, y, z); }, v.dims(),
          DomainLow(filter), scale, name};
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
  auto executor = MakeTileExecutor(1);
  // Renders `volume` under `filter` `frames` times after a warm-up (which builds the octree);
  // returns the last frame and the median time.
  auto render = [&](const Volume& volume, Filter filter, Frame* f, double* ms) {
    Renderer renderer(volume);
    RenderOptions o;
    o.iso = iso;
    o.filter = filter;
    o.roots = Roots::kExact;
    o.camera.dir = {0, 1, 0};
    o.camera.up = {0, 0, -1};
    o.camera.width = o.camera.height = size;
    std::vector<double> times;
    for (int k = 0; k <= frames; ++k) {
      const auto t0 = std::chrono::steady_clock::now();
      if (!renderer.Render(o, KernelsNamed("auto"), *executor, f).ok()) return false;
      if (k > 0) times.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    }
    *ms = Percentile(times, 0.5);
    return true;
  };
  struct Variant {
    const char* name;
    const Volume* volume;
    Filter filter;
  };
  auto print_rows = [&](const std::string& scan, const Variant(&variants)[3], const std::vector<Reference>& refs) {
    for (const Variant& v : variants) {
      Frame f;
      double ms = 0;
      if (!render(*v.volume, v.filter, &f, &ms)) return false;
      for (const Reference& ref : refs) {
        std::fprintf(stderr, "[%s: %s against %s]\n", scan.c_str(), v.name, ref.name);
        Row row;
        row.ms = ms;
        Measure(f, ref, iso, &row);
        std::printf("| %s | %s | %.1f | %s | %lld | %.3f | %.3f | %.2f | %.2f |\n", scan.c_str(), v.name, row.ms, ref.name,
                    static_cast<long long>(row.hits), row.median, row.p99, row.normal_median, row.normal_p99);
      }
    }
    return true;
  };
  constexpr const char* kPaper = "quadratic B-spline (paper)";
  constexpr const char* kTrilinear = "trilinear";
  constexpr const char* kInterpolating = "interpolating quadratic (--prefilter)";

  // 1. Against a finer scan. The coarse scans: every other voxel, the ¼ ½ ¼ average, and
  // band-limited ones (the head smoothed, then every other voxel), measured against the fine
  // volume they were taken from (the smoothed head for the band-limited ones: the smoothing is
  // part of the object there, and what is left is the filters' error, not detail the coarse grid
  // cannot hold). One scan at a time, so that only one set of references is in memory.
  std::printf(
      "CT head (`unc-cthead-paperlike`, iso %g), %d² front view (dir 0,1,0, up 0,0,-1), exact rays and roots, "
      "one thread, median of %d frames (frame times of one run, one after another: a noisy machine ranks them "
      "only roughly; `pcube_bench --benchmark_filter=Alternating/prefilter` measures the prefilter's cost).\n\n"
      "**Against a finer scan.** The coarse volume has half the resolution (spacing 2). Distance from each hit to "
      "the fine volume's isosurface, in fine voxels (|f − iso| / |∇f|, f the fine volume's field under the "
      "reference filter), and normal error. The band-limited scans are measured against the smoothed fine "
      "volume they were sampled from.\n\n",
      iso, size, frames);
  std::printf(
      "| coarse scan | filter on the coarse volume | frame ms | reference | hits | distance median | distance p99 | normal median (°) "
      "| normal p99 (°) |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|\n");
  for (int scan = 0; scan < 6; ++scan) {
    static constexpr double kSigma[6] = {0, 0, 0.75, 1.0, 1.5, 2.0};
    std::string name = scan == 0 ? "every other voxel" : scan == 1 ? "¼ ½ ¼ average" : "";
    Volume smooth;
    if (scan >= 2) {
      char band[96];
      std::snprintf(band, sizeof band, "band-limited: Gaussian σ = %g fine voxel, then every other voxel", kSigma[scan]);
      name = band;
      smooth = GaussianSmoothed(fine.value(), kSigma[scan]);
    }
    const Volume& reference = scan >= 2 ? smooth : fine.value();
    const Volume coarse = Subsample(reference, scan == 1), coefficients = PrefilterQuadratic(coarse);
    const Volume reference_coefficients = PrefilterQuadratic(reference);
    const CubicSplineField cubic(reference);
    if (!PassesThroughSamples(cubic, reference)) return 1;
    const std::vector<Reference> refs = {
        SampledReference(reference_coefficients, Filter::kQuadratic, 2, "fine, interpolating quadratic"),
        SampledReference(reference, Filter::kTrilinear, 2, "fine, trilinear"),
        {std::cref(cubic), cubic.dims(), 0, 2, "fine, interpolating cubic"}};
    const Variant variants[3] = {{kPaper, &coarse, Filter::kQuadratic},
                                 {kTrilinear, &coarse, Filter::kTrilinear},
                                 {kInterpolating, &coefficients, Filter::kQuadratic}};
    if (!print_rows(name, variants, refs)) return 1;
  }

  // 2. Against the samples' own band-limited reading. The head as recorded, rendered by each
  // filter, and each hit measured against the isosurface of the interpolating cubic B-spline of
  // the same samples — the reference a finely resampled volume would approach, evaluated
  // exactly — in voxels.
  std::printf(
      "\n**Against the samples' interpolating cubic spline.** The head at its own resolution, rendered by each "
      "filter; distance from each hit to the isosurface of the interpolating cubic B-spline of the same samples "
      "(the surface a finely resampled volume converges to under that reconstruction), in voxels.\n\n");
  std::printf(
      "| volume | filter | frame ms | reference | hits | distance median | distance p99 | normal median (°) | normal p99 (°) |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|\n");
  {
    const Volume coefficients = PrefilterQuadratic(fine.value());
    const CubicSplineField cubic(fine.value());
    if (!PassesThroughSamples(cubic, fine.value())) return 1;
    const std::vector<Reference> refs = {{std::cref(cubic), cubic.dims(), 0, 1, "same samples, interpolating cubic"}};
    const Variant variants[3] = {{kPaper, &fine.value(), Filter::kQuadratic},
                                 {kTrilinear, &fine.value(), Filter::kTrilinear},
                                 {kInterpolating, &coefficients, Filter::kQuadratic}};
    if (!print_rows("head as recorded", variants, refs)) return 1;
  }
  return 0;
}
