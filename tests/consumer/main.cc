// Renders a small Marschner–Lobb frame through the installed public API; exits 0 when it hits.
#include <cstdio>

#include "pcube/io.h"
#include "pcube/kernel_registry.h"
#include "pcube/parallel.h"
#include "pcube/render.h"

int main() {
  auto volume = pcube::MakeBuiltin("ml:17");
  if (!volume.ok()) return 1;
  pcube::Renderer renderer(volume.value());
  pcube::RenderOptions options;
  options.camera.width = options.camera.height = 64;
  auto kernels = pcube::MakeKernels("auto");  // the best SIMD target this CPU runs
  if (!kernels.ok()) return 1;
  auto executor = pcube::MakeTileExecutor(2);
  auto frame = renderer.Render(options, kernels.value(), *executor);
  if (!frame.ok()) {
    std::fprintf(stderr, "%s\n", frame.status().message().c_str());
    return 1;
  }
  std::printf("consumer: %lld relevant rays, kernel %s\n", static_cast<long long>(frame->stats.relevant_rays),
              frame->stats.kernel.c_str());
  return frame->stats.relevant_rays > 0 ? 0 : 1;
}
