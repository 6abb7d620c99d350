// pcube_sweep: run time against error. For each scene and each setting (one knob changed at a
// time from the paper's defaults: steps per cube, ray quantization, precision, root finding,
// filter) it renders the front view, takes the median of --frames frame times, and compares the
// AOV with a converged reference (double precision, exact rays, exact roots, same filter):
// coverage mismatch, hit position error (RMS, p99, max, voxels), normal error (degrees), PSNR of
// the shaded image. For Marschner–Lobb it also compares both filters with the analytic function's
// own isosurface. Writes one CSV line per setting and prints progress on stderr.
//
//   pcube_sweep [--size N] [--frames N] [--out sweep.csv]
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include "pcube/io.h"
#include "pcube/kernel_registry.h"
#include "pcube/parallel.h"
#include "pcube/prefilter.h"
#include "pcube/render.h"
#include "pcube/internal/synthetic.h"

namespace pcube {
namespace {

struct Scene {
  std::string name, file;
  double iso;
  Vec3 dir, up;
};

struct Errors {
  double mismatch = 0;                           // share of the compared pixels whose hit/miss differs
  double rms = 0, median = 0, p99 = 0, max = 0;  // hit position error, voxels, over pixels hit in both
  double normal_median = 0, normal_p99 = 0;      // degrees
  double psnr = 0;                               // dB, shaded images (all pixels)
};

double Percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<std::size_t>(q * static_cast<double>(v.size())))];
}

// `skip_caps`: leave out pixels where either frame hit a cap (Frame::hit ≥ 2) — used against the
// analytic surface, where the filters' domains differ by half a voxel at the faces and a cap is
// the domain's face, not the isosurface.
Errors Compare(const Frame& f, const Frame& ref, bool skip_caps) {
  Errors e;
  std::int64_t mismatch = 0, compared = 0;
  std::vector<double> pos, ang;
  double sq = 0;
  for (std::size_t p = 0; p < f.hit.size(); ++p) {
    for (int c = 0; c < 3; ++c) sq += std::pow(double(f.rgb[3 * p + c]) - double(ref.rgb[3 * p + c]), 2);
    if (skip_caps && (f.hit[p] >= 2 || ref.hit[p] >= 2)) continue;
    ++compared;
    const bool a = f.hit[p] != 0, b = ref.hit[p] != 0;
    if (a != b) {
      ++mismatch;
      continue;
    }
    if (!a) continue;
    double d2 = 0;
    Vec3 nf, nr;
    for (int k = 0; k < 3; ++k) {
      d2 += std::pow(double(f.position[3 * p + k]) - ref.position[3 * p + k], 2);
      nf[k] = f.normal[3 * p + k], nr[k] = ref.normal[3 * p + k];
    }
    pos.push_back(std::sqrt(d2));
    ang.push_back(AngleDegrees(nf, nr));
  }
  e.mismatch = compared ? static_cast<double>(mismatch) / static_cast<double>(compared) : 0;
  double s = 0;
  for (double d : pos) s += d * d;
  e.rms = pos.empty() ? 0 : std::sqrt(s / static_cast<double>(pos.size()));
  e.median = Percentile(pos, 0.5);
  e.p99 = Percentile(pos, 0.99);
  e.max = pos.empty() ? 0 : *std::max_element(pos.begin(), pos.end());
  e.normal_median = Percentile(ang, 0.5);
  e.normal_p99 = Percentile(ang, 0.99);
  const double mse = sq / (3.0 * static_cast<double>(f.hit.size()));
  e.psnr = mse > 0 ? 10 * std::log10(255.0 * 255.0 / mse) : 99;
  return e;
}

// The analytic Marschner–Lobb isosurface along each pixel's ray (index coordinates of an N³
// grid, sample i at -1 + 2i/(N-1)): a march of 1/200 voxel, then bisection. Returns a frame with
// hit (2 where the ray enters above iso), position and the function's unit gradient filled.
Frame AnalyticMarschnerLobb(const Frame& like, int n, double iso) {
  Frame out = like;
  const View& v = like.view;
  const double h = 2.0 / (n - 1);
  auto field = [&](const Vec3& q) { return MarschnerLobb(-1 + h * q[0], -1 + h * q[1], -1 + h * q[2]); };
  for (int py = 0; py < like.height; ++py)
    for (int px = 0; px < like.width; ++px) {
      const std::size_t p = static_cast<std::size_t>(py) * like.width + px;
      out.hit[p] = 0;
      const Vec3 o = v.RayPoint(px, py, 0);
      // The trilinear domain [0, n-1]³: both filters are compared where the function is sampled.
      const double c[3] = {o[0] - 0.5 * (n - 1), o[1] - 0.5 * (n - 1), o[2] - 0.5 * (n - 1)};
      const double half[3] = {0.5 * (n - 1), 0.5 * (n - 1), 0.5 * (n - 1)};
      double t0, t1;
      if (!BoxInterval(c, v.dir.data(), half, &t0, &t1)) continue;
      const double dt = 1.0 / 200 / std::sqrt(v.dir[0] * v.dir[0] + v.dir[1] * v.dir[1] + v.dir[2] * v.dir[2]);
      double prev_t = t0;
      if (field(v.RayPoint(px, py, t0)) >= iso) {
        out.hit[p] = 2;  // a cap: entered at or above iso
        const Vec3 q = v.RayPoint(px, py, t0);
        for (int k = 0; k < 3; ++k) out.position[3 * p + k] = static_cast<float>(q[k]);
        continue;
      }
      for (double t = t0 + dt; t <= t1; t += dt) {
        if (field(v.RayPoint(px, py, t)) < iso) {
          prev_t = t;
          continue;
        }
        double lo = prev_t, hi = t;
        for (int it = 0; it < 40; ++it) {
          const double m = 0.5 * (lo + hi);
          (field(v.RayPoint(px, py, m)) >= iso ? hi : lo) = m;
        }
        out.hit[p] = 1;
        const Vec3 q = v.RayPoint(px, py, hi);
        for (int k = 0; k < 3; ++k) out.position[3 * p + k] = static_cast<float>(q[k]);
        // The analytic normal: the function's gradient (central differences of 1e-4 voxel),
        // normalized; index and [-1,1]³ coordinates differ by a uniform scale.
        double g[3], len = 0;
        for (int k = 0; k < 3; ++k) {
          Vec3 a = q, b = q;
          a[k] += 1e-4, b[k] -= 1e-4;
          g[k] = field(a) - field(b);
          len += g[k] * g[k];
        }
        len = std::sqrt(len);
        for (int k = 0; k < 3; ++k) out.normal[3 * p + k] = static_cast<float>(len > 0 ? g[k] / len : 0);
        break;
      }
    }
  return out;
}

std::string Describe(const RenderOptions& o, const std::string& filter) {
  return filter + "," + std::to_string(o.steps) + "," +
         (o.rays == RayMode::kExact ? std::string("exact") : std::to_string(o.ray_table) + "^2") + "," +
         (o.precision == Precision::kDouble ? "double" : "float") + "," + (o.roots == Roots::kExact ? "exact" : "sampled");
}

}  // namespace
}  // namespace pcube

int main(int argc, char** argv) {
  using namespace pcube;
  int size = 256, frames = 3;
  std::string out_path = "sweep.csv";
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string a = argv[i];
    if (a == "--size") size = std::atoi(argv[i + 1]);
    else if (a == "--frames") frames = std::atoi(argv[i + 1]);
    else if (a == "--out") out_path = argv[i + 1];
    else {
      std::fprintf(stderr, "pcube_sweep: unknown option %s\n", a.c_str());
      return 2;
    }
  }
  if (size < 16 || size > 4096 || frames < 1 || frames > 1000) {
    std::fprintf(stderr, "pcube_sweep: --size 16..4096, --frames 1..1000\n");
    return 2;
  }
  const char* env = std::getenv("PCUBE_DATA");
  const std::string data = env ? env : PCUBE_DEFAULT_DATA;
  const Scene scenes[] = {
      {"ml", "", 0.5, {0, 0.5, -1}, {0, 1, 0}},  // from above: most rays meet the ripples, not a cap
      {"head-face", data + "/unc-cthead-paperlike/unc-cthead-paperlike.nrrd", 40, {0, 1, 0}, {0, 0, -1}},
      {"brain", data + "/unc-mrbrain/unc-mrbrain.nrrd", 1400, {1, 0, 0}, {0, -1, 0}},
  };
  std::FILE* csv = std::fopen((out_path + ".tmp").c_str(), "w");
  if (!csv) {
    std::fprintf(stderr, "pcube_sweep: cannot write %s\n", out_path.c_str());
    return 2;
  }
  std::fprintf(csv,
               "scene,filter,steps,rays,precision,roots,median_ms,mismatch,pos_rms,pos_p99,pos_max,normal_p99_deg,psnr_db,"
               "analytic_mismatch,analytic_median,analytic_p99,analytic_normal_median_deg\n");
  auto executor = MakeTileExecutor(1);
  for (const Scene& sc : scenes) {
    Result<Volume> vol = sc.file.empty() ? MakeBuiltin("ml") : ReadVolumeFile(sc.file);
    if (!vol.ok()) {
      std::fprintf(stderr, "pcube_sweep: %s not found (%s); scene skipped\n", sc.name.c_str(), vol.status().message().c_str());
      continue;
    }
    Renderer plain(vol.value());
    const auto tp = std::chrono::steady_clock::now();
    const Volume coefficients = PrefilterQuadratic(vol.value());
    std::fprintf(stderr, "[%s] prefilter: %.1f ms, %zu bytes\n", sc.name.c_str(),
                 std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - tp).count(), coefficients.byte_size());
    Renderer prefiltered(coefficients);
    for (const std::string variant : {"quadratic", "trilinear", "quadratic+prefilter"}) {
      const Filter filter = variant == "trilinear" ? Filter::kTrilinear : Filter::kQuadratic;
      Renderer& renderer = variant == "quadratic+prefilter" ? prefiltered : plain;
      RenderOptions base;
      base.iso = sc.iso;
      base.filter = filter;
      base.rays = RayMode::kQuantized;  // the paper's settings are the base of the sweep
      base.camera.dir = sc.dir;
      base.camera.up = sc.up;
      base.camera.width = base.camera.height = size;
      // Converged reference for this filter: double, exact rays, exact roots.
      RenderOptions ref_opt = base;
      ref_opt.precision = Precision::kDouble;
      ref_opt.rays = RayMode::kExact;
      ref_opt.roots = Roots::kExact;
      Frame ref;
      if (!renderer.Render(ref_opt, KernelsNamed("auto"), *executor, &ref).ok()) return 1;
      Frame truth;
      if (sc.name == "ml") truth = AnalyticMarschnerLobb(ref, 41, sc.iso);
      std::vector<RenderOptions> settings;
      for (int steps : {2, 4, 8, 16, 32, 64}) {
        if (variant == "quadratic+prefilter" && steps != 16) continue;  // the variant: paper settings
        RenderOptions o = base;
        o.steps = steps;
        settings.push_back(o);
      }
      for (int rays : {16, 32, 128}) {
        if (variant == "quadratic+prefilter") break;
        RenderOptions o = base;
        o.ray_table = rays;
        o.subdivisions = rays;
        settings.push_back(o);
      }
      RenderOptions exact_rays = base;
      exact_rays.rays = RayMode::kExact;
      settings.push_back(exact_rays);
      RenderOptions dbl = base;
      dbl.precision = Precision::kDouble;
      settings.push_back(dbl);
      RenderOptions roots = base;
      roots.roots = Roots::kExact;
      settings.push_back(roots);
      settings.push_back(ref_opt);
      for (std::size_t i = 0; i < settings.size(); ++i) {
        const RenderOptions& o = settings[i];
        std::fprintf(stderr, "[%s %s %zu/%zu] %s\n", sc.name.c_str(), variant.c_str(), i + 1, settings.size(),
                     Describe(o, variant).c_str());
        Frame f;
        std::vector<double> ms;
        for (int k = 0; k < frames + 1; ++k) {  // the first frame warms up
          const auto t0 = std::chrono::steady_clock::now();
          if (!renderer.Render(o, KernelsNamed("auto"), *executor, &f).ok()) return 1;
          if (k > 0) ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
        }
        const Errors e = Compare(f, ref, false);
        char analytic[128] = ",,,";  // only Marschner–Lobb has an analytic surface
        if (sc.name == "ml") {
          const Errors a = Compare(f, truth, true);
          std::snprintf(analytic, sizeof(analytic), "%.6f,%.6g,%.6g,%.4g", a.mismatch, a.median, a.p99, a.normal_median);
        }
        std::fprintf(csv, "%s,%s,%.4f,%.6f,%.6g,%.6g,%.6g,%.4f,%.2f,%s\n", sc.name.c_str(), Describe(o, variant).c_str(),
                     Percentile(ms, 0.5), e.mismatch, e.rms, e.p99, e.max, e.normal_p99, e.psnr, analytic);
        std::fflush(csv);
      }
    }
  }
  std::fclose(csv);
  std::rename((out_path + ".tmp").c_str(), out_path.c_str());
  std::fprintf(stderr, "pcube_sweep: wrote %s\n", out_path.c_str());
  return 0;
}
