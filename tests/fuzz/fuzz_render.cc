// Fuzz target of the whole render path (fuzz_targets.h) on tiny volumes with extreme but
// finite samples, isovalues and spacings: Renderer::Render either refuses with a message or
// returns a frame that a double-precision check accepts — every output finite, every crossing
// bracketing the isovalue along its ray within one sampling step, every cap at or above it, and
// the hit pixels those of the scalar double-precision reference but for a few grazing ones.
// Never a crash, a hang or a NaN.
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>

#include "fuzz_targets.h"
#include "pcube/filter.h"
#include "pcube/kernel_registry.h"
#include "pcube/prefilter.h"
#include "pcube/render.h"

namespace pcube::fuzz {
namespace {

struct Bytes {
  const std::uint8_t* data;
  std::size_t size, pos = 0;
  std::uint8_t Next() { return pos < size ? data[pos++] : 0; }
  float NextFloat() {
    std::uint32_t bits = 0;
    for (int i = 0; i < 4; ++i) bits = bits << 8 | Next();
    float f;
    std::memcpy(&f, &bits, 4);
    return std::isfinite(f) ? f : 0.f;  // the readers refuse NaN and Inf; extreme finite values stay
  }
};

void Check(bool condition) {
  if (!condition) std::abort();
}

}  // namespace

int FuzzRender(const std::uint8_t* data, std::size_t size) {
  Bytes in{data, size};
  const std::array<std::int64_t, 3> dims{1 + in.Next() % 5, 1 + in.Next() % 5, 1 + in.Next() % 5};
  const std::uint8_t flags = in.Next();
  constexpr SampleType kTypes[] = {SampleType::kUInt8, SampleType::kUInt16, SampleType::kInt16, SampleType::kFloat32};
  const SampleType type = kTypes[flags % 4];
  // Spacings: powers of two over most of double's range, so any scale and up to large ratios.
  std::array<double, 3> spacing{};
  for (double& s : spacing) s = std::ldexp(1.0, (static_cast<int>(in.Next()) - 128) * 7);
  Volume volume(dims, type, spacing);
  volume.set_name("fuzz");
  for (VoxelIndex i = 0; i < volume.voxel_count(); ++i) {
    double v = type == SampleType::kFloat32 ? in.NextFloat() : static_cast<double>(in.Next() << 8 | in.Next());
    if (type == SampleType::kUInt8) v = std::fmod(v, 256);
    if (type == SampleType::kInt16) v -= 32768;
    volume.Set(i % dims[0], (i / dims[0]) % dims[1], i / (dims[0] * dims[1]), v);
  }
  RenderOptions o;
  o.iso = in.NextFloat();
  o.filter = (flags & 4) ? Filter::kTrilinear : Filter::kQuadratic;
  o.roots = (flags & 8) ? Roots::kExact : Roots::kSampled;
  o.rays = (flags & 16) ? RayMode::kQuantized : RayMode::kExact;
  o.precision = (flags & 32) ? Precision::kDouble : Precision::kFloat;
  o.steps = 1 + in.Next() % 16;
  o.camera.width = 12, o.camera.height = 10;
  o.camera.dir = {static_cast<double>(in.Next() % 5) - 2, static_cast<double>(in.Next() % 5) - 2, 1};
  o.camera.up = {0, 1, 0};
  o.camera.zoom = 0.5 + in.Next() / 64.0;
  o.tile = 1 + in.Next() % 16;
  const bool prefilter = (flags & 128) && o.filter == Filter::kQuadratic;
  const Volume field = prefilter ? PrefilterQuadratic(volume) : Volume();
  const Volume& rendered = prefilter ? field : volume;

  Renderer renderer(rendered);
  static const Kernels scalar = ScalarKernels();
  static const Kernels best = MakeKernels("auto").value();
  auto frame = renderer.Render(o, (flags & 64) ? scalar : best);
  if (!frame.ok()) {
    Check(!frame.status().message().empty());
    return 0;
  }
  RenderOptions reference_options = o;
  reference_options.precision = Precision::kDouble;
  Renderer reference_renderer(rendered);
  auto reference = reference_renderer.Render(reference_options, scalar);
  Check(reference.ok());  // double accepts whatever float accepts

  const Frame& f = frame.value();
  double lo = 1e300, hi = -1e300;
  for (VoxelIndex i = 0; i < rendered.voxel_count(); ++i)
    lo = std::min(lo, rendered.AtIndex(i)), hi = std::max(hi, rendered.AtIndex(i));
  const double iso = EffectiveIsovalue(o.iso, lo, hi);
  const double m = std::max(hi - iso, iso - lo);
  const double eps = (o.precision == Precision::kDouble ? 1e-9 : 1e-3) * m;
  Vec3 d = f.view.dir;
  const double dn = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
  for (double& x : d) x /= dn;
  const double step = 2.0 / o.steps + 0.06;  // a cube's longest chord is √3 < 2; quantized rays err by ≤ 0.05
  std::int64_t hits = 0, ref_hits = 0, differ = 0;
  for (std::size_t p = 0; p < f.hit.size(); ++p) {
    hits += f.hit[p] != 0;
    ref_hits += reference->hit[p] != 0;
    differ += (f.hit[p] != 0) != (reference->hit[p] != 0);
    if (!f.hit[p]) continue;
    Check(std::isfinite(f.t[p]));
    Vec3 pos{};
    double n2 = 0;
    for (int i = 0; i < 3; ++i) {
      pos[i] = f.position[3 * p + i];
      Check(std::isfinite(f.position[3 * p + i]) && std::isfinite(f.normal[3 * p + i]));
      n2 += double(f.normal[3 * p + i]) * f.normal[3 * p + i];
    }
    Check(std::fabs(n2 - 1) < 1e-3);
    auto h = [&](double s) {
      return EvaluateFieldDirect(rendered, o.filter, pos[0] + s * d[0], pos[1] + s * d[1], pos[2] + s * d[2]);
    };
    if (f.hit[p] >= 2) {
      Check(std::max(h(0), h(step)) >= iso - eps);  // a cap: entered at or above the isovalue
    } else {
      Check(std::min(h(-step), h(0)) <= iso + eps && std::max(h(0), h(step)) >= iso - eps);
    }
  }
  Check(differ <= 2 + ref_hits / 10);
  (void)hits;
  return 0;
}

}  // namespace pcube::fuzz
