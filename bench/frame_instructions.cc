// pcube_frame_instructions: frames rendered with core alone (the scalar reference kernels, one
// thread), for bench/instruction_counts.py to run under Valgrind's callgrind, which counts the
// instructions (and simulates the caches and branches) of every function: numbers that do not
// move with a shared machine's load, as frame times do.
// Highway's library cannot run under this Valgrind (its start-up timer uses RDTSCP), so the
// program links only pcube_core; the walk, batching and hit stages are the frames' own, the
// kernels the scalar reference's.
//
//   pcube_frame_instructions INPUT ISO SIZE FRAMES [DIR [UP]]
//
// INPUT: a volume file or a built-in name (ml, ml:N, blocks, sphere); DIR and UP as x,y,z
// (default 0,1,0 and 0,0,1). Prints the frames' hit pixels, so that no frame is optimized away.
#include <cstdio>
#include <cstdlib>
#include <string>

#include "pcube/io.h"
#include "pcube/kernel.h"
#include "pcube/render.h"

namespace {

bool ParseVector(const char* text, pcube::Vec3* v) {
  char tail = 0;
  return std::sscanf(text, "%lf,%lf,%lf%c", &(*v)[0], &(*v)[1], &(*v)[2], &tail) == 3;
}

int Fail(const std::string& what) {
  std::fprintf(stderr, "pcube_frame_instructions: %s\n", what.c_str());
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace pcube;
  if (argc < 5 || argc > 7) return Fail("usage: pcube_frame_instructions INPUT ISO SIZE FRAMES [DIR [UP]]");
  const std::string input = argv[1];
  char* end = nullptr;
  RenderOptions options;
  options.iso = std::strtod(argv[2], &end);
  if (*end != 0) return Fail("ISO: not a number: " + std::string(argv[2]));
  const long size = std::strtol(argv[3], &end, 10);
  if (*end != 0 || size < 1 || size > 16384) return Fail("SIZE: not an image size in 1..16384: " + std::string(argv[3]));
  const long frames = std::strtol(argv[4], &end, 10);
  if (*end != 0 || frames < 1 || frames > 1000) return Fail("FRAMES: not a count in 1..1000: " + std::string(argv[4]));
  options.camera.width = options.camera.height = static_cast<int>(size);
  if (argc > 5 && !ParseVector(argv[5], &options.camera.dir)) return Fail("DIR: not x,y,z: " + std::string(argv[5]));
  if (argc > 6 && !ParseVector(argv[6], &options.camera.up)) return Fail("UP: not x,y,z: " + std::string(argv[6]));
  Result<Volume> volume = IsBuiltinName(input) ? MakeBuiltin(input) : ReadVolumeFile(input);
  if (!volume.ok()) return Fail(volume.status().message());
  Renderer renderer(volume.value());
  const Kernels kernels = ScalarKernels();  // one set for every frame: the kept verdicts stay
  std::int64_t hits = 0;
  for (long f = 0; f < frames; ++f) {
    Result<Frame> frame = renderer.Render(options, kernels);
    if (!frame.ok()) return Fail(frame.status().message());
    for (std::uint8_t h : frame.value().hit) hits += h != 0;
  }
  std::printf("%lld hit pixels in %ld frames\n", static_cast<long long>(hits), frames);
  return 0;
}
