// libFuzzer entry point: compiled once per target with PCUBE_FUZZ_TARGET naming the function
// of fuzz_targets.h (preset `fuzz`, clang -fsanitize=fuzzer,address,undefined).
#include "fuzz_targets.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return pcube::fuzz::PCUBE_FUZZ_TARGET(data, size);
}
