// The Highway implementations of the kernel interface (core/include/pcube/kernel.h), one per
// compiled target. MakeKernel (pcube/kernel_registry.h) chooses among them by name; most callers
// want that.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "pcube/kernel.h"

namespace pcube::simd {

struct CompiledTarget {
  std::int64_t bit;  // Highway's target bit (HWY_AVX3, ...)
  const char* name;  // lowercase: "avx3", "avx2", "sse4", "ssse3", "hwy_scalar"
};
// Targets compiled into this build, best first.
std::vector<CompiledTarget> CompiledTargets();
// Highway's bitfield of the targets this CPU supports.
std::int64_t SupportedTargetBits();
// A kernel running the given target's code, or nullptr when that target was not compiled.
// The caller checks SupportedTargetBits(): running an unsupported target faults.
std::unique_ptr<CubeKernel<float>> MakeKernelF(std::int64_t target);
std::unique_ptr<CubeKernel<double>> MakeKernelD(std::int64_t target);

}  // namespace pcube::simd
