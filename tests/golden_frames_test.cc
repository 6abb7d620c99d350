// Frames that must not change by accident: five built-in scenes rendered by the pcube program
// with the scalar reference kernel (the same arithmetic on every x86-64 CPU), each reduced to one
// FNV-1a hash of its PNG, its AOV file and its counters (relevant rays, ray-cube pairs, pairs
// bounded, and every TraversalWork counter). The first five hashes were computed by the program
// as it was before the API and CLI reshaping of 2026-12-16 and recomputed when the AOV header
// gained pcube_camera (the PNGs, the AOV samples and the counters were checked unchanged: the
// old hashes come back with that one header line removed); the last two, perspective views with
// clipping, were added then. When the default leaf size became 4 (2026-12-17) the scenes that
// had used the default were pinned to --leaf 1, their hashes unchanged; the two with --leaf 4
// hold the default's. When batches began to wait for their cubes to fill the S lanes
// (PairBatch::Full, 2026-12-18), four hashes were recomputed: the PNGs, AOV samples, relevant
// rays and ray-cube pairs were checked unchanged against the build before; the walk's work
// counters (cubes visited, nodes occluded, pairs discarded) moved with the hits written later.
// When bricks of small cubes began to decide their pixels together (ProcessBrickPixels,
// 2026-12-18), the sphere's hash was recomputed: PNG, AOV file, relevant rays, ray-cube pairs,
// cubes visited and pairs discarded unchanged; cubes culled and nodes occluded moved, since rows
// and cubes no longer have footprint tests of their own.
// A change that alters pictures on purpose recomputes them with tests/golden_frames.py and says
// so.
#include <gtest/gtest.h>

#include <cstdint>
#include <map>
#include <nlohmann/json.hpp>
#include <string>

#include "cli_fixture.h"

namespace pcube {
namespace {

std::uint64_t Fnv1a(const std::string& bytes, std::uint64_t h) {
  for (unsigned char c : bytes) h = (h ^ c) * 0x100000001b3ULL;
  return h;
}

// The counters as "name=value;" in a fixed order: the frame's, then work's by name.
std::string Counters(const nlohmann::json& stats) {
  std::string text;
  for (const char* key : {"relevant_rays", "ray_cube_pairs", "pairs_bounded"})
    text += std::string(key) + "=" + std::to_string(stats[key].get<std::int64_t>()) + ";";
  std::map<std::string, std::int64_t> work;
  for (const auto& [key, value] : stats["work"].items()) work[key] = value.get<std::int64_t>();
  for (const auto& [key, value] : work) text += key + "=" + std::to_string(value) + ";";
  return text;
}

TEST_F(CliTest, GoldenFramesAreUnchanged) {
  const struct {
    const char* args;
    std::uint64_t hash;
  } scenes[] = {
      {"ml --size 96 --leaf 1", 0x2ad0f9ed33f4a739ULL},
      {"ml:33 --size 80x64 --rays quantized --roots sampled --crossing polynomial --dir 1,2,3 --leaf 1", 0x6584fb4860b9418cULL},
      {"blocks --size 72 --filter trilinear --dir 0.3,1,0.2 --threads 2 --tile 16 --leaf 1", 0x5e1ab09407f8a19cULL},
      {"sphere --size 64 --precision double --leaf 4 --prefilter", 0x46ca30f068616511ULL},
      {"blocks:40 --size 64 --roots sampled --bound-skip on --no-occlusion --dir -1,0.5,0.25 --leaf 1", 0x1475386f688bb064ULL},
      {"ml:33 --size 72x56 --camera perspective --dir 1,2,-1 --fov 40 --clip-plane 1,0.5,0,-14 --leaf 1", 0xde67b63b04421734ULL},
      {"blocks:40 --size 64 --camera perspective --eye 20,20,20 --dir 1,0.2,0.3 --fov 90 --near 1 --clip-box 0,0,0,39,39,26 --leaf 4",
       0x4a2a4391b6db845fULL},
  };
  for (const auto& scene : scenes) {
    const std::string out = " --kernel scalar --out " + Path("g.png") + " --aov " + Path("g.nrrd") + " --stats " + Path("g.json");
    const CliRun r = Pcube(std::string("render ") + scene.args + out);
    ASSERT_EQ(r.code, 0) << scene.args << "\n" << r.err;
    const auto stats = nlohmann::json::parse(Slurp(Path("g.json")));
    std::uint64_t h = 0xcbf29ce484222325ULL;
    h = Fnv1a(Slurp(Path("g.png")), h);
    h = Fnv1a(Slurp(Path("g.nrrd")), h);
    h = Fnv1a(Counters(stats), h);
    EXPECT_EQ(h, scene.hash) << scene.args << "\ncounters: " << Counters(stats);
  }
}

}  // namespace
}  // namespace pcube
