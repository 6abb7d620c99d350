// pcube_numerics: the float error of every stage against double precision, and the effect of
// the formulations docs/numerics.md discusses. Prints the Markdown tables quoted there.
//
//   pcube_numerics [--pairs N] [--seed S]      (PCUBE_DATA: folder of the shared volumes)
//
// Stage study: random (ray, cube) pairs through cubes whose support straddles the isovalue
// (the only cubes that matter), rays of random direction and offset. Reference: the same
// formulas in double. Variants in float:
//   pcube      P − iso formed in double and rounded once, cube-centred u ∈ [−½, ½],
//              C_n by contraction of the segment, h by Horner (the renderer's choice);
//   iso after  S and C from the raw samples, iso subtracted from C_0 at the end;
//   corner     the paper's corner coordinates t ∈ [0, 1]³ instead of centred ones;
//   K table    C_n = Σ S K (eq. 6) from the ray's K table instead of contraction;
//   direct     h at the samples by eq. (1b) at x(t) (the default crossing), no C_n;
//   Bernstein  h at the samples by de Casteljau on the Bernstein form of C.
// Errors are relative to the data range R (max − min of the volume); first-crossing errors
// in t (the cube's segment is t ∈ [0, 1]) and in voxels; normals in degrees.
// Frame study: whole 256² frames, float against double (exact rays, exact roots).
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>
#include <vector>

#include "pcube/camera.h"
#include "pcube/internal/exact_roots.h"
#include "pcube/io.h"
#include "pcube/kernel.h"
#include "pcube/kernel_registry.h"
#include "pcube/parallel.h"
#include "pcube/render.h"
#include "pcube/internal/kernel_reference.h"
#include "pcube/internal/synthetic.h"

namespace pcube {
namespace {

constexpr double kPi = 3.14159265358979323846;

struct Case {
  std::string name;
  Volume volume;
  double iso;
  Vec3 dir{0, 1, 0}, up{0, 0, 1};
};

// Angle between unit vectors (pcube/camera.h's AngleDegrees: accurate for tiny angles).
double AngleDegrees(const double* a, const double* b) { return pcube::AngleDegrees({a[0], a[1], a[2]}, {b[0], b[1], b[2]}); }

// Quantiles of |errors|.
struct Spread {
  std::vector<double> v;
  void Add(double x) { v.push_back(std::fabs(x)); }
  double Q(double q) {
    if (v.empty()) return 0;
    std::sort(v.begin(), v.end());
    return v[std::min(v.size() - 1, static_cast<std::size_t>(q * static_cast<double>(v.size())))];
  }
  double Max() { return v.empty() ? 0 : *std::max_element(v.begin(), v.end()); }
};

// The corner-coordinate monomial matrix of the paper (§2): f(t) = ((P0+P2)/2 − P1) t² +
// (P1 − P0) t + (P0+P1)/2 with t = u + ½.
template <typename T>
void CornerCoefficients(const T* p, T* s) {
  constexpr double m[3][3] = {{0.5, 0.5, 0.0}, {-1.0, 1.0, 0.0}, {0.5, -1.0, 0.5}};
  T a[kSupport], b[kSupport];
  for (int z = 0; z < 3; ++z)
    for (int y = 0; y < 3; ++y)
      for (int i = 0; i < 3; ++i) {
        const T* q = p + 3 * y + 9 * z;
        a[i + 3 * y + 9 * z] = T(m[i][0]) * q[0] + T(m[i][1]) * q[1] + T(m[i][2]) * q[2];
      }
  for (int z = 0; z < 3; ++z)
    for (int j = 0; j < 3; ++j)
      for (int x = 0; x < 3; ++x) {
        const T* q = a + x + 9 * z;
        b[x + 3 * j + 9 * z] = T(m[j][0]) * q[0] + T(m[j][1]) * q[3] + T(m[j][2]) * q[6];
      }
  for (int k = 0; k < 3; ++k)
    for (int y = 0; y < 3; ++y)
      for (int x = 0; x < 3; ++x) {
        const T* q = b + x + 3 * y;
        s[x + 3 * y + 9 * k] = T(m[k][0]) * q[0] + T(m[k][1]) * q[9] + T(m[k][2]) * q[18];
      }
}

template <typename T>
T DeCasteljau(const T* b, T t) {
  T w[kRayCoefficients];
  for (int i = 0; i < kRayCoefficients; ++i) w[i] = b[i];
  for (int r = 1; r < kRayCoefficients; ++r)
    for (int i = 0; i < kRayCoefficients - r; ++i) w[i] = (1 - t) * w[i] + t * w[i + 1];
  return w[0];
}

std::pair<double, double> DataRange(const Volume& v) {
  double lo = 1e300, hi = -1e300;
  for (VoxelIndex i = 0; i < v.voxel_count(); ++i) lo = std::min(lo, v.AtIndex(i)), hi = std::max(hi, v.AtIndex(i));
  return {lo, hi};
}

constexpr int kSteps = 16;
enum Variant { kPcube, kIsoAfter, kCorner, kKTable, kDirect, kBernstein, kVariants };
const char* kVariantNames[kVariants] = {"pcube", "iso after", "corner", "K table", "direct", "Bernstein"};

struct StageErrors {
  Spread s, k, c;                       // pcube variant's S, K, C_n (÷ R, K absolute)
  Spread h[kVariants], tau[kVariants];  // h at the samples ÷ R; sampled τ where the step agrees
  int step_mismatch[kVariants] = {};
  Spread tau_exact, pos_exact, normal;  // exact first root; its point in voxels; ∇ angle
  int pairs = 0, crossings = 0;
};

void StageStudy(const Case& cs, int pairs, std::mt19937& rng, StageErrors* e) {
  const Volume& v = cs.volume;
  const auto [lo, hi] = DataRange(v);
  const double range = std::max(hi - lo, 1e-30);
  const auto& d = v.dims();
  std::uniform_int_distribution<std::int64_t> cx(0, d[0] - 1), cy(0, d[1] - 1), cz(0, d[2] - 1);
  std::normal_distribution<double> normal(0, 1);
  std::uniform_real_distribution<double> offset(-0.6, 0.6);
  int tries = 0;
  while (e->pairs < pairs && ++tries < 200 * pairs) {
    const std::int64_t ci = cx(rng), cj = cy(rng), ck = cz(rng);
    double pd[kSupport], raw_d[kSupport];
    GatherSupport(v, Filter::kQuadratic, ci, cj, ck, cs.iso, pd);
    GatherSupport(v, Filter::kQuadratic, ci, cj, ck, 0.0, raw_d);
    const auto [mn, mx] = std::minmax_element(pd, pd + kSupport);
    if (!(*mn < 0 && *mx >= 0)) continue;  // the cube cannot hold the isovalue
    double q[3], dir[3], s0, s1;
    for (int a = 0; a < 3; ++a) q[a] = offset(rng), dir[a] = normal(rng);
    if (!CubeInterval(q, dir, &s0, &s1)) continue;
    Segment<double> seg_d;
    for (int a = 0; a < 3; ++a) seg_d.entry[a] = q[a] + s0 * dir[a], seg_d.delta[a] = (s1 - s0) * dir[a];
    Segment<float> seg_f;
    for (int a = 0; a < 3; ++a) seg_f.entry[a] = float(seg_d.entry[a]), seg_f.delta[a] = float(seg_d.delta[a]);
    const double seg_len = std::sqrt(seg_d.delta[0] * seg_d.delta[0] + seg_d.delta[1] * seg_d.delta[1] +
                                     seg_d.delta[2] * seg_d.delta[2]);
    ++e->pairs;

    // Double reference.
    double sd[kSupport], cd[kRayCoefficients], kd[kKTableSize];
    CubeCoefficientsRef(Filter::kQuadratic, pd, sd);
    RayPolynomialFromSegmentRef(sd, seg_d, cd);
    RayKTable(seg_d, kd);
    int step_d = -1;
    FirstCrossingRef(cd, kSteps, &step_d);

    // Float variants: C (when the variant has one) and h at the samples.
    float pf[kSupport], rawf[kSupport], sf[kSupport], kf[kKTableSize];
    for (int i = 0; i < kSupport; ++i) pf[i] = float(pd[i]), rawf[i] = float(raw_d[i]);
    CubeCoefficientsRef(Filter::kQuadratic, pf, sf);
    RayKTable(seg_f, kf);
    for (int i = 0; i < kSupport; ++i) e->s.Add((sf[i] - sd[i]) / range);
    for (int i = 0; i < kKTableSize; ++i) e->k.Add(kf[i] - kd[i]);
    float c[kVariants][kRayCoefficients];
    RayPolynomialFromSegmentRef(sf, seg_f, c[kPcube]);
    {
      float sr[kSupport];
      CubeCoefficientsRef(Filter::kQuadratic, rawf, sr);
      RayPolynomialFromSegmentRef(sr, seg_f, c[kIsoAfter]);
      c[kIsoAfter][0] = c[kIsoAfter][0] - float(cs.iso);
    }
    {
      float sc[kSupport];
      CornerCoefficients(pf, sc);
      Segment<float> corner = seg_f;
      for (int a = 0; a < 3; ++a) corner.entry[a] = float(seg_d.entry[a] + 0.5);
      RayPolynomialFromSegmentRef(sc, corner, c[kCorner]);
    }
    RayPolynomialFromKRef(sf, kf, c[kKTable]);
    for (int n = 0; n < kRayCoefficients; ++n) e->c.Add((c[kPcube][n] - cd[n]) / range);
    float bern[kRayCoefficients];
    MonomialToBernstein(c[kPcube], bern);

    for (int var = 0; var < kVariants; ++var) {
      auto h_at = [&](float t) -> float {
        if (var == kDirect) {
          const float u[3] = {seg_f.entry[0] + t * seg_f.delta[0], seg_f.entry[1] + t * seg_f.delta[1],
                              seg_f.entry[2] + t * seg_f.delta[2]};
          return EvaluateRef(sf, u);
        }
        if (var == kBernstein) return DeCasteljau(bern, t);
        return EvaluateRayPolynomial(c[var], t);
      };
      for (int n = 0; n <= kSteps; ++n) {
        const double t = double(n) / kSteps;
        e->h[var].Add((h_at(float(t)) - EvaluateRayPolynomial(cd, t)) / range);
      }
      // Sampled first crossing (eq. 3–4) with this variant's h.
      int step = -1;
      float prev = h_at(0), tau = -1;
      if (prev >= 0) step = 0, tau = 0;
      for (int n = 1; n <= kSteps && step < 0; ++n) {
        const float t = float(n) / kSteps, h = h_at(t);
        if (h >= 0) step = n, tau = float(n - 1) / kSteps + (1.0f / kSteps) * (-prev / (h - prev));
        prev = h;
      }
      if (step != step_d) {
        ++e->step_mismatch[var];
      } else if (step > 0) {
        e->tau[var].Add(tau - FirstCrossingRef(cd, kSteps));
      }
    }
    // Exact first root, its point and the normal there.
    const double td = ExactFirstCrossingRef(cd);
    const float tf = ExactFirstCrossingRef(c[kPcube]);
    if (td >= 0 && tf >= 0) {
      ++e->crossings;
      e->tau_exact.Add(tf - td);
      e->pos_exact.Add((tf - td) * seg_len);
      const double ud[3] = {seg_d.entry[0] + td * seg_d.delta[0], seg_d.entry[1] + td * seg_d.delta[1],
                            seg_d.entry[2] + td * seg_d.delta[2]};
      const float uf[3] = {float(ud[0]), float(ud[1]), float(ud[2])};
      double gd[3];
      float gf[3];
      GradientRef(sd, ud, gd);
      GradientRef(sf, uf, gf);
      const double nd = std::sqrt(gd[0] * gd[0] + gd[1] * gd[1] + gd[2] * gd[2]);
      const double nf = std::sqrt(double(gf[0]) * gf[0] + double(gf[1]) * gf[1] + double(gf[2]) * gf[2]);
      if (nd > 1e-9 * range && nf > 0) {
        const double a[3] = {gd[0] / nd, gd[1] / nd, gd[2] / nd}, b[3] = {gf[0] / nf, gf[1] / nf, gf[2] / nf};
        e->normal.Add(AngleDegrees(a, b));
      }
    }
  }
}

struct FrameErrors {
  double coverage = 0, pos_p99 = 0, pos_max = 0, normal_p99 = 0, normal_max = 0;
  std::int64_t hits = 0;
};

FrameErrors FrameStudy(const Case& cs) {
  RenderOptions o;
  o.iso = cs.iso;
  o.roots = Roots::kExact;
  o.camera.width = o.camera.height = 256;
  o.camera.dir = cs.dir;
  o.camera.up = cs.up;
  auto executor = MakeTileExecutor(0);
  Renderer r(cs.volume);
  o.precision = Precision::kDouble;
  auto ref = r.Render(o, KernelsNamed("scalar"), *executor);
  o.precision = Precision::kFloat;
  auto test = r.Render(o, KernelsNamed("auto"), *executor);
  FrameErrors fe;
  if (!ref.ok() || !test.ok()) return fe;
  Spread pos, nrm;
  std::int64_t differ = 0;
  for (std::size_t p = 0; p < ref->hit.size(); ++p) {
    const bool a = ref->hit[p] != 0, b = test->hit[p] != 0;
    fe.hits += a;
    if (a != b) {
      ++differ;
      continue;
    }
    if (!a) continue;
    double d2 = 0, na[3], nb[3];
    for (int i = 0; i < 3; ++i) {
      const double dp = double(ref->position[3 * p + i]) - test->position[3 * p + i];
      d2 += dp * dp;
      na[i] = ref->normal[3 * p + i], nb[i] = test->normal[3 * p + i];
    }
    pos.Add(std::sqrt(d2));
    nrm.Add(AngleDegrees(na, nb));
  }
  fe.coverage = fe.hits ? 100.0 * double(differ) / double(fe.hits) : 0;
  fe.pos_p99 = pos.Q(0.99);
  fe.pos_max = pos.Max();
  fe.normal_p99 = nrm.Q(0.99);
  fe.normal_max = nrm.Max();
  return fe;
}

double Percentile(const Volume& v, double q) {
  std::vector<double> s;
  for (VoxelIndex i = 0; i < v.voxel_count(); ++i) s.push_back(v.AtIndex(i));
  std::sort(s.begin(), s.end());
  return s[static_cast<std::size_t>(q * static_cast<double>(s.size() - 1))];
}

std::vector<Case> Cases() {
  std::vector<Case> cases;
  const char* env = std::getenv("PCUBE_DATA");
  const std::string data = env ? env : PCUBE_DEFAULT_DATA;
  if (auto head = ReadVolumeFile(data + "/unc-cthead-paperlike/unc-cthead-paperlike.nrrd"); head.ok()) {
    cases.push_back({"CT head, 8-bit, iso 40 (face)", std::move(head).value(), 40, {0, 1, 0}, {0, 0, -1}});
  } else {
    std::fprintf(stderr, "pcube_numerics: CT head not found (%s); its rows are left out\n", head.status().message().c_str());
  }
  if (auto brain = ReadVolumeFile(data + "/unc-mrbrain/unc-mrbrain.nrrd"); brain.ok()) {
    cases.push_back({"MR brain, 16-bit, iso 1400", std::move(brain).value(), 1400, {1, 0, 0}, {0, -1, 0}});
  } else {
    std::fprintf(stderr, "pcube_numerics: MR brain not found (%s); its rows are left out\n", brain.status().message().c_str());
  }
  Volume s16 = MakeSmoothNoise({48, 48, 48}, SampleType::kUInt16, 0, 65535, 5);
  const double p50 = Percentile(s16, 0.5), p995 = Percentile(s16, 0.995), p005 = Percentile(s16, 0.005);
  Volume s16b = s16, s16c = s16;
  cases.push_back({"synthetic 16-bit, full range, iso at the median", std::move(s16), p50 + 0.5});
  cases.push_back({"synthetic 16-bit, iso at the 99.5th percentile", std::move(s16b), p995 + 0.5});
  cases.push_back({"synthetic 16-bit, iso at the 0.5th percentile", std::move(s16c), p005 + 0.5});
  // Flat regions: a plateau of 60000 with a gentle ramp, iso 2 above the plateau.
  Volume flat({48, 48, 48}, SampleType::kUInt16, {1, 1, 1});
  for (int k = 0; k < 48; ++k)
    for (int j = 0; j < 48; ++j)
      for (int i = 0; i < 48; ++i) {
        const double r = std::sqrt((i - 24.0) * (i - 24.0) + (j - 24.0) * (j - 24.0) + (k - 24.0) * (k - 24.0));
        flat.Set(i, j, k, r < 14 ? 60000 + std::round(4 * std::max(0.0, 6 - r)) : 60000 - std::round(300 * (r - 14)));
      }
  cases.push_back({"16-bit plateau at 60000, iso 60002 (flat region)", std::move(flat), 60002});
  return cases;
}

}  // namespace
}  // namespace pcube

int main(int argc, char** argv) {
  using namespace pcube;
  int pairs = 20000;
  unsigned seed = 1;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--pairs" && i + 1 < argc) pairs = std::atoi(argv[++i]);
    else if (a == "--seed" && i + 1 < argc) seed = static_cast<unsigned>(std::atoi(argv[++i]));
    else {
      std::fprintf(stderr, "usage: pcube_numerics [--pairs N] [--seed S]\n");
      return 2;
    }
  }
  if (pairs < 100 || pairs > 10000000) {
    std::fprintf(stderr, "pcube_numerics: --pairs must be between 100 and 1e7\n");
    return 2;
  }
  std::vector<Case> cases = Cases();
  std::printf("## Stages, float against double (%d (ray, cube) pairs per case through active cubes, %d steps)\n\n", pairs, kSteps);
  std::printf(
      "| case | S max/R | K max | C_n max/R | h p99/R | h max/R | sampled τ p99 | step differs | exact τ max | exact point max "
      "(voxel) | normal p99 (°) | normal max (°) |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  std::vector<StageErrors> all(cases.size());
  for (std::size_t i = 0; i < cases.size(); ++i) {
    std::fprintf(stderr, "[%zu/%zu] %s\n", i + 1, cases.size(), cases[i].name.c_str());
    std::mt19937 rng(seed + static_cast<unsigned>(i));
    StageErrors& e = all[i];
    StageStudy(cases[i], pairs, rng, &e);
    std::printf("| %s | %.1e | %.1e | %.1e | %.1e | %.1e | %.1e | %.3f%% | %.1e | %.1e | %.1e | %.1e |\n", cases[i].name.c_str(),
                e.s.Max(), e.k.Max(), e.c.Max(), e.h[kPcube].Q(0.99), e.h[kPcube].Max(), e.tau[kPcube].Q(0.99),
                100.0 * e.step_mismatch[kPcube] / std::max(e.pairs, 1), e.tau_exact.Max(), e.pos_exact.Max(), e.normal.Q(0.99),
                e.normal.Max());
  }
  std::printf("\n## Formulations: h error at the samples (max/R) and sampled first-crossing step mismatches\n\n");
  std::printf("| case |");
  for (const char* n : kVariantNames) std::printf(" %s |", n);
  std::printf("\n|---|");
  for (int v = 0; v < kVariants; ++v) std::printf("---|");
  std::printf("\n");
  for (std::size_t i = 0; i < cases.size(); ++i) {
    std::printf("| %s |", cases[i].name.c_str());
    for (int v = 0; v < kVariants; ++v) {
      std::printf(" %.1e, %.2f%% |", all[i].h[v].Max(), 100.0 * all[i].step_mismatch[v] / std::max(all[i].pairs, 1));
    }
    std::printf("\n");
  }
  std::printf("\n## Whole frames, float (auto kernel) against double (scalar), 256², exact rays and roots\n\n");
  std::printf(
      "| case | hits | coverage differs | position p99 (voxel) | position max | normal p99 (°) | normal max (°) "
      "|\n|---|---|---|---|---|---|---|\n");
  for (const Case& c : cases) {
    const FrameErrors f = FrameStudy(c);
    std::printf("| %s | %lld | %.3f%% | %.1e | %.1e | %.1e | %.1e |\n", c.name.c_str(), static_cast<long long>(f.hits), f.coverage,
                f.pos_p99, f.pos_max, f.normal_p99, f.normal_max);
  }
  return 0;
}
