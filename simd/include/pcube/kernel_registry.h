// Kernels by name, for callers that hand the renderer its kernels (pcube/kernel.h, Kernels):
// "scalar" (the reference), "simd" or "auto" (the best Highway target this CPU supports), or a
// Highway target by name ("avx3", "avx2", "sse4", "ssse3", "hwy_scalar").
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "pcube/kernel.h"
#include "pcube/status.h"

namespace pcube {

// Fails with a message naming --kernel for unknown names and for targets this CPU does not run.
template <typename T>
Result<std::unique_ptr<CubeKernel<T>>> MakeKernel(const std::string& name);
Result<Kernels> MakeKernels(const std::string& name);  // both precisions
std::string KernelNames();                             // for help texts: "scalar|simd|auto|avx3|..."
Status CheckKernel(const std::string& name);           // whether MakeKernel would succeed
// MakeKernels(name), made once per name and kept, for programs that render many frames with
// kernels they name in their own code (benchmarks, tests): aborts, printing the message, when
// the name fails (a user's name goes through MakeKernels). Thread-safe.
const Kernels& KernelsNamed(const std::string& name);

// The Highway targets compiled into this build, best first, and whether this CPU runs them.
struct KernelTarget {
  std::string name;  // "avx3", "avx2", ...: what MakeKernel takes
  bool supported;
};
std::vector<KernelTarget> KernelTargets();

}  // namespace pcube
