// One peer of pcube for bench/peers/peers.py: the mesh route — the isosurface extracted once
// (Flying Edges, VTK, by peers.py) and ray traced with Embree 3 (Debian libembree-dev), 16-ray
// packets (rtcIntersect16, 4×4 pixels) on all threads, one orthographic ray per pixel, the
// geometric normal shaded with a headlight.
//
// Usage: embree_frame MESH CX CY CZ DX DY DZ UX UY UZ PIXEL SIZE FRAMES OUT.pgm
//   MESH: int32 vertex count, int32 triangle count, float32 x y z per vertex (world space),
//   uint32 a b c per triangle. (CX, CY, CZ): world point at the image centre; (DX, DY, DZ) view
//   direction; (UX, UY, UZ) image up; PIXEL: world size of a pixel.
// Prints "frames_ms t1 t2 ...", "bvh_ms t" and "threads n"; writes the last frame (8-bit
// luminance, row 0 on top) to OUT.pgm.
#include <embree3/rtcore.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <thread>
#include <vector>

namespace {

using Clock = std::chrono::steady_clock;
double Ms(Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double, std::milli>(b - a).count(); }

struct Vec {
  double x, y, z;
};
Vec Cross(Vec a, Vec b) { return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x}; }
Vec Unit(Vec a) {
  const double n = std::sqrt(a.x * a.x + a.y * a.y + a.z * a.z);
  return {a.x / n, a.y / n, a.z / n};
}

[[noreturn]] void Fail(const char* what) {
  std::fprintf(stderr, "embree_frame: %s\n", what);
  std::exit(2);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 15) Fail("usage: embree_frame MESH CX CY CZ DX DY DZ UX UY UZ PIXEL SIZE FRAMES OUT.pgm");
  const Vec centre{std::atof(argv[2]), std::atof(argv[3]), std::atof(argv[4])};
  const Vec f = Unit({std::atof(argv[5]), std::atof(argv[6]), std::atof(argv[7])});
  Vec up = Unit({std::atof(argv[8]), std::atof(argv[9]), std::atof(argv[10])});
  const double pixel = std::atof(argv[11]);
  const int size = std::atoi(argv[12]), frames = std::atoi(argv[13]);
  if (!(pixel > 0) || size < 4 || size > 4096 || size % 4 != 0 || frames < 1) Fail("bad arguments (size: a multiple of 4)");
  const Vec right = Unit(Cross(f, up));
  up = Cross(right, f);

  std::FILE* in = std::fopen(argv[1], "rb");
  if (!in) Fail("cannot open the mesh");
  std::int32_t counts[2];
  if (std::fread(counts, sizeof counts, 1, in) != 1 || counts[0] < 3 || counts[1] < 1) Fail("bad mesh header");
  RTCDevice device = rtcNewDevice(nullptr);
  if (!device) Fail("rtcNewDevice failed");
  RTCScene scene = rtcNewScene(device);
  RTCGeometry mesh = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
  auto* vertices = static_cast<float*>(rtcSetNewGeometryBuffer(mesh, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float),
                                                               static_cast<std::size_t>(counts[0])));
  auto* triangles = static_cast<std::uint32_t*>(rtcSetNewGeometryBuffer(
      mesh, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(std::uint32_t), static_cast<std::size_t>(counts[1])));
  if (std::fread(vertices, 3 * sizeof(float), counts[0], in) != static_cast<std::size_t>(counts[0]) ||
      std::fread(triangles, 3 * sizeof(std::uint32_t), counts[1], in) != static_cast<std::size_t>(counts[1])) {
    Fail("truncated mesh");
  }
  std::fclose(in);
  for (std::int64_t i = 0; i < 3 * static_cast<std::int64_t>(counts[1]); ++i)
    if (triangles[i] >= static_cast<std::uint32_t>(counts[0])) Fail("triangle index out of range");
  const auto b0 = Clock::now();
  rtcCommitGeometry(mesh);
  rtcAttachGeometry(scene, mesh);
  rtcReleaseGeometry(mesh);
  rtcCommitScene(scene);
  const double bvh_ms = Ms(b0, Clock::now());

  // pcube's orthographic rays: pixel (px, py) starts at origin + right·px·pixel − up·py·pixel.
  const double back = 1e4 * pixel * size;
  const Vec origin{centre.x - f.x * back - (right.x * (size - 1) - up.x * (size - 1)) * 0.5 * pixel,
                   centre.y - f.y * back - (right.y * (size - 1) - up.y * (size - 1)) * 0.5 * pixel,
                   centre.z - f.z * back - (right.z * (size - 1) - up.z * (size - 1)) * 0.5 * pixel};
  std::vector<unsigned char> image(static_cast<std::size_t>(size) * size);
  const int blocks_x = size / 4, blocks = blocks_x * (size / 4);
  const int threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  auto render = [&] {
    std::atomic<int> next{0};
    auto worker = [&] {
      RTCIntersectContext context;
      rtcInitIntersectContext(&context);
      alignas(64) RTCRayHit16 rh;
      alignas(64) int valid[16];
      for (int b; (b = next.fetch_add(1)) < blocks;) {
        const int bx = (b % blocks_x) * 4, by = (b / blocks_x) * 4;
        for (int i = 0; i < 16; ++i) {
          const double px = bx + (i & 3), py = by + (i >> 2);
          valid[i] = -1;
          rh.ray.org_x[i] = static_cast<float>(origin.x + (right.x * px - up.x * py) * pixel);
          rh.ray.org_y[i] = static_cast<float>(origin.y + (right.y * px - up.y * py) * pixel);
          rh.ray.org_z[i] = static_cast<float>(origin.z + (right.z * px - up.z * py) * pixel);
          rh.ray.dir_x[i] = static_cast<float>(f.x);
          rh.ray.dir_y[i] = static_cast<float>(f.y);
          rh.ray.dir_z[i] = static_cast<float>(f.z);
          rh.ray.tnear[i] = 0;
          rh.ray.tfar[i] = std::numeric_limits<float>::infinity();
          rh.ray.time[i] = 0;
          rh.ray.mask[i] = ~0u;
          rh.ray.id[i] = static_cast<unsigned>(i);
          rh.ray.flags[i] = 0;
          rh.hit.geomID[i] = RTC_INVALID_GEOMETRY_ID;
          rh.hit.instID[0][i] = RTC_INVALID_GEOMETRY_ID;
        }
        rtcIntersect16(valid, scene, &context, &rh);
        for (int i = 0; i < 16; ++i) {
          unsigned char v = 0;
          if (rh.hit.geomID[i] != RTC_INVALID_GEOMETRY_ID) {
            const double nx = rh.hit.Ng_x[i], ny = rh.hit.Ng_y[i], nz = rh.hit.Ng_z[i];
            const double n = std::sqrt(nx * nx + ny * ny + nz * nz);
            const double lambert = n > 0 ? std::fabs(nx * f.x + ny * f.y + nz * f.z) / n : 0;
            v = static_cast<unsigned char>(std::lround(255 * (0.1 + 0.9 * lambert)));
          }
          image[static_cast<std::size_t>(by + (i >> 2)) * size + bx + (i & 3)] = v;
        }
      }
    };
    std::vector<std::thread> pool;
    for (int t = 1; t < threads; ++t) pool.emplace_back(worker);
    worker();
    for (auto& t : pool) t.join();
  };
  std::printf("frames_ms");
  for (int n = 0; n < frames; ++n) {
    const auto t0 = Clock::now();
    render();
    std::printf(" %.3f", Ms(t0, Clock::now()));
  }
  std::printf("\nbvh_ms %.1f\nthreads %d\n", bvh_ms, threads);
  std::FILE* out = std::fopen(argv[14], "wb");
  if (!out) Fail("cannot write the image");
  std::fprintf(out, "P5\n%d %d\n255\n", size, size);
  std::fwrite(image.data(), 1, image.size(), out);
  std::fclose(out);
  rtcReleaseScene(scene);
  rtcReleaseDevice(device);
  return 0;
}
