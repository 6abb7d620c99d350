// Kernels by name: the scalar reference (this layer) or a Highway target (simd/).
#include <algorithm>
#include <cctype>

#include "pcube/kernel.h"
#include "pcube/simd_kernels.h"

namespace pcube {
namespace {

template <typename T>
std::unique_ptr<CubeKernel<T>> MakeSimd(std::int64_t target) {
  if constexpr (sizeof(T) == 4) {
    return simd::MakeKernelF(target);
  } else {
    return simd::MakeKernelD(target);
  }
}

}  // namespace

std::vector<KernelTarget> KernelTargets() {
  std::vector<KernelTarget> out;
  const std::int64_t supported = simd::SupportedTargetBits();
  for (const auto& t : simd::CompiledTargets()) out.push_back({t.name, t.bit, (supported & t.bit) != 0});
  return out;
}

std::string KernelNames() {
  std::string names = "scalar|simd|auto";
  for (const auto& t : simd::CompiledTargets()) names += std::string("|") + t.name;
  return names;
}

template <typename T>
Result<std::unique_ptr<CubeKernel<T>>> MakeKernel(const std::string& requested) {
  std::string name = requested;
  std::transform(name.begin(), name.end(), name.begin(), [](unsigned char c) { return std::tolower(c); });
  if (name == "scalar") return MakeScalarKernel<T>();
  const auto targets = KernelTargets();
  for (const KernelTarget& t : targets) {
    if (name == "auto" || name == "simd") {
      if (t.supported) return MakeSimd<T>(t.bit);
      continue;
    }
    if (name != t.name) continue;
    if (!t.supported) return Status::Error("--kernel: target '" + t.name + "' is compiled but this CPU does not support it");
    return MakeSimd<T>(t.bit);
  }
  if (name == "auto") return MakeScalarKernel<T>();  // no SIMD target runs here
  if (name == "simd") return Status::Error("--kernel: no compiled SIMD target runs on this CPU");
  return Status::Error("--kernel: unknown kernel '" + requested + "' (choose " + KernelNames() + ")");
}

Status CheckKernel(const std::string& name) {
  auto made = MakeKernel<float>(name);
  return made.ok() ? Status() : made.status();
}

template Result<std::unique_ptr<CubeKernel<float>>> MakeKernel<float>(const std::string&);
template Result<std::unique_ptr<CubeKernel<double>>> MakeKernel<double>(const std::string&);

}  // namespace pcube
