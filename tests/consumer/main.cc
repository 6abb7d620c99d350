// The README's library example, built by the install test against the installed package:
// read a volume (or make a built-in one), render its isosurface on all cores with the best SIMD
// kernel, write the picture and use the frame's buffers.
#include <cstdio>
#include <cstdlib>

#include "pcube/io.h"
#include "pcube/kernel_registry.h"
#include "pcube/parallel.h"
#include "pcube/render.h"

int main(int argc, char** argv) {
  auto volume = argc > 1 ? pcube::ReadVolumeFile(argv[1]) : pcube::MakeBuiltin("ml");
  auto kernels = pcube::MakeKernels("auto");  // the best SIMD target this CPU runs
  if (!volume.ok() || !kernels.ok()) return 2;
  pcube::RenderOptions options;  // 512², exact roots, quadratic filter
  options.iso = argc > 2 ? std::atof(argv[2]) : 0.5;
  pcube::Renderer renderer(volume.value());
  auto executor = pcube::MakeTileExecutor(0);  // 0: all cores
  auto frame = renderer.Render(options, kernels.value(), *executor);
  if (!frame.ok()) return std::fprintf(stderr, "%s\n", frame.status().message().c_str()), 1;
  long hits = 0;
  for (std::uint8_t h : frame->hit) hits += h != 0;  // frame->t, position, normal: per pixel
  std::printf("%ld of %d pixels hit, kernel %s\n", hits, frame->width * frame->height, frame->stats.kernel.c_str());
  return pcube::WritePng("isosurface.png", frame->width, frame->height, frame->rgb).ok() && hits > 0 ? 0 : 1;
}
