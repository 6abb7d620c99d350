// Kernels by name (pcube/kernel_registry.h): the scalar reference (core) or a Highway target.
#include <algorithm>
#include <cctype>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <mutex>

#include "pcube/kernel_registry.h"
#include "pcube/internal/simd_kernels.h"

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
  for (const auto& t : simd::CompiledTargets()) out.push_back({t.name, (supported & t.bit) != 0});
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
  const std::int64_t supported_bits = simd::SupportedTargetBits();
  for (const simd::CompiledTarget& t : simd::CompiledTargets()) {
    const bool supported = (supported_bits & t.bit) != 0;
    if (name == "auto" || name == "simd") {
      if (supported) return MakeSimd<T>(t.bit);
      continue;
    }
    if (name != t.name) continue;
    if (!supported)
      return Status::Error("--kernel: target '" + std::string(t.name) + "' is compiled but this CPU does not support it");
    return MakeSimd<T>(t.bit);
  }
  if (name == "auto") return MakeScalarKernel<T>();  // no SIMD target runs here
  if (name == "simd") return Status::Error("--kernel: no compiled SIMD target runs on this CPU");
  return Status::Error("--kernel: unknown kernel '" + requested + "' (choose " + KernelNames() + ")");
}

Result<Kernels> MakeKernels(const std::string& name) {
  auto f = MakeKernel<float>(name);
  if (!f.ok()) return f.status();
  auto d = MakeKernel<double>(name);
  if (!d.ok()) return d.status();
  return Kernels{std::move(f).value(), std::move(d).value()};
}

const Kernels& KernelsNamed(const std::string& name) {
  static std::mutex mutex;
  static std::map<std::string, Kernels> made;
  const std::lock_guard<std::mutex> lock(mutex);
  auto it = made.find(name);
  if (it == made.end()) {
    auto kernels = MakeKernels(name);
    if (!kernels.ok()) {
      std::fprintf(stderr, "kernels '%s': %s\n", name.c_str(), kernels.status().message().c_str());
      std::abort();
    }
    it = made.emplace(name, std::move(kernels).value()).first;
  }
  return it->second;
}

Status CheckKernel(const std::string& name) {
  auto made = MakeKernel<float>(name);
  return made.ok() ? Status() : made.status();
}

template Result<std::unique_ptr<CubeKernel<float>>> MakeKernel<float>(const std::string&);
template Result<std::unique_ptr<CubeKernel<double>>> MakeKernel<double>(const std::string&);

}  // namespace pcube
