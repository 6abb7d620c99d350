// Frames that must not change by accident: five built-in scenes rendered by the pcube program
// with the scalar reference kernel (the same arithmetic on every x86-64 CPU), each reduced to one
// FNV-1a hash of its PNG, its AOV file and its counters (relevant rays, ray-cube pairs, pairs
// bounded, and every TraversalWork counter). The expected hashes were computed by the program as
// it was before the API and CLI reshaping of 2026-12-16 (tests/golden_frames.py, run on that
// build), so this test shows that the reshaping changed no image, AOV or statistic. A change
// that alters pictures on purpose recomputes them with tests/golden_frames.py and says so.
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
      {"ml --size 96", 0xccb0de3438e08b7eULL},
      {"ml:33 --size 80x64 --rays quantized --roots sampled --crossing polynomial --dir 1,2,3", 0x8a56f68324754838ULL},
      {"blocks --size 72 --filter trilinear --dir 0.3,1,0.2 --threads 2 --tile 16", 0x1ff9f27e4dfe72feULL},
      {"sphere --size 64 --precision double --leaf 4 --prefilter", 0x9462c965d79f7d16ULL},
      {"blocks:40 --size 64 --roots sampled --bound-skip on --no-occlusion --dir -1,0.5,0.25", 0xb8e71ca2c99e192aULL},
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
