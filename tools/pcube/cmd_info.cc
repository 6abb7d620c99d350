// `pcube info`: what a volume holds (dimensions, type, spacing, value range and percentiles) and
// what the renderer builds from it (octree size per filter); for NIfTI and DICOM also what the
// reader found (Volume::facts: format, stored type, orientation, series, modality).
#include <cstdio>

#include "cli.h"
#include "pcube/kernel_registry.h"
#include "pcube/internal/octree.h"

namespace pcube::cli {

int RunInfo(const InputOptions& in, const InfoFlags& flags) {
  if (flags.targets) {
    // Compiled Highway targets, best first, and whether this CPU runs them; "auto" picks the
    // first supported one.
    std::printf("kernel      compiled  supported\n");
    std::printf("%-11s %-9s %s\n", "scalar", "yes", "yes (reference)");
    std::string best;
    for (const KernelTarget& t : KernelTargets()) {
      std::printf("%-11s %-9s %s\n", t.name.c_str(), "yes", t.supported ? "yes" : "no");
      if (best.empty() && t.supported) best = t.name;
    }
    std::printf("auto = %s\n", best.empty() ? "scalar" : best.c_str());
    return kExitOk;
  }
  auto volume = LoadInput(in);
  if (!volume.ok()) {
    std::fprintf(stderr, "pcube info: %s\n", volume.status().message().c_str());
    return kExitBadInput;
  }
  const Volume& v = volume.value();
  const VolumeStats s = ComputeStats(v);
  const auto& d = v.dims();
  const auto& sp = v.spacing();
  std::printf("volume:      %s\n", v.name().c_str());
  std::printf("dimensions:  %lld x %lld x %lld (%lld voxels)\n", static_cast<long long>(d[0]), static_cast<long long>(d[1]),
              static_cast<long long>(d[2]), static_cast<long long>(v.voxel_count()));
  std::printf("type:        %s (%zu bytes)\n", std::string(SampleTypeName(v.type())).c_str(), v.byte_size());
  std::printf("spacing:     %g %g %g\n", sp[0], sp[1], sp[2]);
  // What the reader found beside the samples (format, stored type, orientation, series, ...).
  for (const auto& [key, value] : v.facts()) {
    if (!value.empty()) std::printf("%-12s %s\n", (key + ":").c_str(), value.c_str());
  }
  std::printf("range:       %g .. %g, mean %g\n", s.min, s.max, s.mean);
  std::printf("percentiles: 1%% %g, 5%% %g, 25%% %g, 50%% %g, 75%% %g, 95%% %g, 99%% %g\n", s.percentiles[0], s.percentiles[1],
              s.percentiles[2], s.percentiles[3], s.percentiles[4], s.percentiles[5], s.percentiles[6]);
  std::printf("otsu:        %g (default isovalue for files)\n", s.otsu);
  for (Filter f : {Filter::kQuadratic, Filter::kTrilinear}) {
    for (int leaf : {4, 1}) {
      const MinMaxOctree octree(v, f, leaf);
      std::printf("octree (%s, leaves of %d³ cubes): %zu bytes, %d levels, %.3fx the volume\n", std::string(FilterName(f)).c_str(),
                  leaf, octree.bytes(), octree.levels(), static_cast<double>(octree.bytes()) / static_cast<double>(v.byte_size()));
    }
  }
  return kExitOk;
}

}  // namespace pcube::cli
