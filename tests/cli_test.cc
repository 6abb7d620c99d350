// The pcube program: exit codes (0 ok, 2 bad usage or input), messages on stderr that name the
// option or file, outputs (PNG, AOV NRRD, stats JSON), and no partial or clobbered files.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>

#include "pcube/io.h"
#include "cli_fixture.h"
#include "test_util.h"

namespace pcube {
namespace {

namespace fs = std::filesystem;

TEST_F(CliTest, RenderWritesImageAovAndStats) {
 const CliRun r = Pcube("render ml:21 --kernel scalar --size 48x40 --steps 8 --out " + Path("a.png") + " --aov " + Path("a.nrrd") +
                      " --stats " + Path("a.json") + " --frames 2 --threads 1");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("frame time: median"), std::string::npos);
  EXPECT_NE(r.out.find("relevant rays"), std::string::npos);
  EXPECT_EQ(Slurp(Path("a.png")).substr(1, 3), "PNG");
  // AOV: float NRRD 8 × W × H with the ray frame in its header.
  auto aov = ReadNrrd(Path("a.nrrd"));
  ASSERT_TRUE(aov.ok()) << aov.status().message();
  EXPECT_EQ(aov->dims(), (std::array<std::int64_t, 3>{8, 48, 40}));
  const std::string header = Slurp(Path("a.nrrd")).substr(0, 800);
  for (const char* key : {"pcube_ray_origin:=", "pcube_ray_du:=", "pcube_ray_dv:=", "pcube_ray_dir:=", "pcube_iso:=0.5",
                          "pcube_filter:=quadratic", "pcube_rays:=exact"}) {
    EXPECT_NE(header.find(key), std::string::npos) << key;
  }
  int hits = 0;
  for (std::int64_t p = 0; p < 48 * 40; ++p) {
    const double hit = aov->AtIndex(8 * p);
    ASSERT_TRUE(hit == 0 || hit == 1);
    if (hit == 0) continue;
    ++hits;
    const double n2 = std::pow(aov->AtIndex(8 * p + 5), 2) + std::pow(aov->AtIndex(8 * p + 6), 2) + std::pow(aov->AtIndex(8 * p + 7), 2);
    EXPECT_NEAR(n2, 1.0, 1e-4);
  }
  EXPECT_GT(hits, 100);
  const auto j = nlohmann::json::parse(Slurp(Path("a.json")));
  for (const char* key : {"frames_ms", "median_ms", "relevant_rays", "ray_cube_pairs", "work", "octree_bytes",
                          "kernel", "threads", "options"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
  EXPECT_EQ(j["frames_ms"].size(), 2u);
  EXPECT_EQ(j["relevant_rays"].get<int>(), hits);
  EXPECT_EQ(j["kernel"], "scalar");
  EXPECT_EQ(j["threads"], 1);
  EXPECT_EQ(j["options"]["steps"], 8);
  EXPECT_GT(j["work"]["cubes_visited"].get<long long>(), 0);
  EXPECT_GE(j["work"]["nodes_visited"].get<long long>(), j["work"]["cubes_visited"].get<long long>() / 8);
  EXPECT_EQ(Outputs(), (std::vector<std::string>{"a.json", "a.nrrd", "a.png"}));  // no temporaries left
}

TEST_F(CliTest, BadUsageAndBadInputExitWithTwoAndWriteNothing) {
  std::ofstream(Path("keep.png")) << "precious";
  std::ofstream(Path("bad.nrrd")) << "NRRD0004\ntype: ushort\ndimension: 3\nsizes: 4 4 4\nendian: little\nencoding: raw\n\nshort";
  {
    std::ofstream nan(Path("nan.nrrd"), std::ios::binary);
    nan << "NRRD0004\ntype: float\ndimension: 3\nsizes: 2 1 1\nendian: little\nencoding: raw\n\n";
    const float samples[2] = {0.f, std::numeric_limits<float>::quiet_NaN()};
    nan.write(reinterpret_cast<const char*>(samples), sizeof(samples));
  }
  std::ofstream(Path("huge.nrrd")) << "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 100000 100000 100000\nencoding: raw\n\nx";
  std::ofstream(Path("double.nrrd")) << "NRRD0004\ntype: double\ndimension: 3\nsizes: 1 1 1\nendian: little\nencoding: raw\n\n12345678";
  const std::string out = " --out " + Path("keep.png") + " --stats " + Path("s.json");
  const struct {
    std::string args, message;
  } cases[] = {
      {"render --steps abc" + out, "--steps"},
      {"render --iso nan" + out, "--iso"},
      {"render --size 0" + out, "--size"},
      {"render --size 20000x10" + out, "--size"},
      {"render --dir 0,0,0" + out, "--dir"},
      {"render --up 0,2,0" + out, "parallel"},
      {"render --filter cubic" + out, "--filter"},
      {"render --kernel warp9" + out, "--kernel"},
      {"render --depth-cue -1" + out, "--depth-cue"},
      {"render --material 1,2,0" + out, "--material"},
      {"render " + Path("nothere.nrrd") + out, "nothere.nrrd: file not found"},
      {"render " + Path("bad.nrrd") + out, "bad.nrrd: truncated"},
      {"render ml:0" + out, "ml:0"},
      {"render --out " + Path("no/such/dir/x.png"), "does not exist"},
      {"render " + Path("bad.nrrd") + " --out " + Path("bad.nrrd"), "is the input file"},
      {"frobnicate", "frobnicate"},
      {"info " + Path("nothere.mhd"), "nothere.mhd"},
      {"render --dims 4,4 " + Path("bad.nrrd"), "--dims"},
      {"render --zoom 1e9" + out, "--zoom"},
      {"render --zoom 0" + out, "--zoom"},
      {"render --size 0x5" + out, "--size"},
      {"render --iso inf" + out, "--iso"},
      {"render --steps 0" + out, "--steps"},
      {"render --leaf 3" + out, "--leaf"},
      {"render " + Path("nan.nrrd") + out, "nan.nrrd: NaN sample at voxel (1, 0, 0)"},
      {"render " + Path("huge.nrrd") + out, "huge.nrrd: sizes 100000 100000 100000 are too large"},
      {"render " + Path("double.nrrd") + out, "unsupported type 'double'"},
      {"render --out " + Path("keep.png") + " --stats " + Path("keep.png"), "name the same file"},
      {"render --out " + dir_, "is a folder"},
  };
  for (const auto& c : cases) {
    const CliRun r = Pcube(c.args);
    EXPECT_EQ(r.code, 2) << c.args << "\n" << r.err;
    EXPECT_NE(r.err.find(c.message), std::string::npos) << c.args << "\nstderr: " << r.err;
    EXPECT_EQ(Slurp(Path("keep.png")), "precious") << c.args;
    EXPECT_EQ(Outputs(), (std::vector<std::string>{"bad.nrrd", "double.nrrd", "huge.nrrd", "keep.png", "nan.nrrd"})) << c.args;
  }
}

TEST_F(CliTest, UnwritableOutputsAreRefusedBeforeRendering) {
  // A second output that cannot be written must not leave the first one behind. Root may write
  // anywhere, so there the check cannot be exercised.
  if (geteuid() == 0) GTEST_SKIP() << "running as root: permissions do not apply";
  fs::create_directory(Path("locked"));
  fs::permissions(Path("locked"), fs::perms::owner_read | fs::perms::owner_exec);
  std::ofstream(Path("readonly.json")) << "{}";
  fs::permissions(Path("readonly.json"), fs::perms::owner_read);
  const CliRun a = Pcube("render ml:9 --size 16 --out " + Path("a.png") + " --stats " + Path("locked/s.json"));
  EXPECT_EQ(a.code, 2);
  EXPECT_NE(a.err.find("is not writable"), std::string::npos) << a.err;
  const CliRun b = Pcube("render ml:9 --size 16 --out " + Path("a.png") + " --stats " + Path("readonly.json"));
  EXPECT_EQ(b.code, 2);
  EXPECT_NE(b.err.find("existing file is not writable"), std::string::npos) << b.err;
  EXPECT_FALSE(fs::exists(Path("a.png")));
  EXPECT_EQ(Slurp(Path("readonly.json")), "{}");
  fs::permissions(Path("locked"), fs::perms::owner_all);
}

TEST_F(CliTest, VerifyComparesSimdWithTheReference) {
  const CliRun r = Pcube("verify ml:21 --size 64 --iso 0.45");
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("against scalar"), std::string::npos);
  EXPECT_NE(r.out.find("iso 0.45 (given)"), std::string::npos);
  EXPECT_NE(r.out.find("coverage differs on"), std::string::npos);
  EXPECT_NE(r.out.find("result:          PASS"), std::string::npos);
  const CliRun bad = Pcube("verify ml:21 --size 64 --kernel nope");
  EXPECT_EQ(bad.code, 2);
}

TEST_F(CliTest, InfoDescribesAVolume) {
  const CliRun r = Pcube("info ml:17");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("17 x 17 x 17"), std::string::npos);
  EXPECT_NE(r.out.find("float32"), std::string::npos);
  EXPECT_NE(r.out.find("percentiles"), std::string::npos);
  EXPECT_NE(r.out.find("octree (quadratic, leaves of 4³ cubes)"), std::string::npos);
  const CliRun t = Pcube("info --targets");
  EXPECT_EQ(t.code, 0);
  EXPECT_NE(t.out.find("scalar"), std::string::npos);
  EXPECT_NE(t.out.find("auto = "), std::string::npos);
}

TEST_F(CliTest, RawInputWithExplicitLayout) {
  std::vector<std::uint8_t> bytes(6 * 5 * 4 * 2);
  for (std::size_t i = 0; i < bytes.size(); i += 2) bytes[i] = static_cast<std::uint8_t>(i % 200);  // big-endian high byte
  std::ofstream(Path("v.raw"), std::ios::binary).write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  const CliRun r = Pcube("info " + Path("v.raw") + " --dims 6,5,4 --type uint16 --endian big --spacing 1,1,2.5");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("6 x 5 x 4"), std::string::npos);
  EXPECT_NE(r.out.find("spacing:     1 1 2.5"), std::string::npos);
  EXPECT_NE(r.out.find("uint16"), std::string::npos);
  // Each sample is (i % 200) · 256 read big-endian; read little-endian it would be i % 200.
  EXPECT_NE(r.out.find("range:       0 .. 50688,"), std::string::npos) << r.out;
  const CliRun little = Pcube("info " + Path("v.raw") + " --dims 6,5,4 --type uint16 --endian little");
  ASSERT_EQ(little.code, 0) << little.err;
  EXPECT_NE(little.out.find("range:       0 .. 198,"), std::string::npos) << little.out;
  const CliRun bad = Pcube("info " + Path("v.raw") + " --dims 6,5,5 --type uint16");
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.err.find("does not match --dims"), std::string::npos);
}

}  // namespace
}  // namespace pcube
