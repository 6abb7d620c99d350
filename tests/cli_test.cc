// The pcube program: exit codes (0 ok, 2 bad usage or input), messages on stderr that name the
// option or file, outputs (PNG, AOV NRRD, stats JSON), and no partial or clobbered files.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>

#include "pcube/filter.h"
#include "pcube/io.h"
#include "pcube/prefilter.h"
#include "pcube/internal/synthetic.h"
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
  // PNG: the signature, then IHDR with the width and height (big-endian) and 8-bit RGB.
  const std::string png = Slurp(Path("a.png"));
  ASSERT_GT(png.size(), 33u);
  EXPECT_EQ(png.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
  EXPECT_EQ(png.substr(12, 4), "IHDR");
  auto be32 = [&](std::size_t at) {
    return (std::uint32_t(std::uint8_t(png[at])) << 24) | (std::uint32_t(std::uint8_t(png[at + 1])) << 16) |
           (std::uint32_t(std::uint8_t(png[at + 2])) << 8) | std::uint32_t(std::uint8_t(png[at + 3]));
  };
  EXPECT_EQ(be32(16), 48u);
  EXPECT_EQ(be32(20), 40u);
  EXPECT_EQ(png[24], 8);  // bit depth
  EXPECT_EQ(png[25], 2);  // colour type RGB
  int png_w = 0, png_h = 0;
  const std::vector<std::uint8_t> image = test::DecodePng(png, &png_w, &png_h);
  ASSERT_EQ(png_w, 48);
  ASSERT_EQ(png_h, 40);
  // AOV: float NRRD 8 × W × H with the ray frame in its header.
  auto aov = ReadNrrd(Path("a.nrrd"));
  ASSERT_TRUE(aov.ok()) << aov.status().message();
  EXPECT_EQ(aov->dims(), (std::array<std::int64_t, 3>{8, 48, 40}));
  const std::string header = Slurp(Path("a.nrrd")).substr(0, 2000);
  for (const char* key :
       {"pcube_ray_origin:=", "pcube_ray_du:=", "pcube_ray_dv:=", "pcube_ray_dir:=", "pcube_iso:=0.5", "pcube_filter:=quadratic",
        "pcube_rays:=exact", "pcube_length_unit:=1", "pcube_steps:=8", "pcube_crossing:=", "pcube_precision:=float"}) {
    EXPECT_NE(header.find(key), std::string::npos) << key;
  }
  // The ray frame: position = origin + px·du + py·dv + t·dir, and h = iso there (eq. 1a).
  auto vec3 = [&](const std::string& key) {
    const std::size_t at = header.find(key + ":=");
    std::istringstream in(at == std::string::npos ? "" : header.substr(at + key.size() + 2));
    Vec3 v{std::nan(""), std::nan(""), std::nan("")};
    in >> v[0] >> v[1] >> v[2];
    return v;
  };
  const Vec3 origin = vec3("pcube_ray_origin"), du = vec3("pcube_ray_du"), dv = vec3("pcube_ray_dv"), dir = vec3("pcube_ray_dir");
  const Volume ml = MakeMarschnerLobb(21);
  int hits = 0;
  for (std::int64_t p = 0; p < 48 * 40; ++p) {
    const double hit = aov->AtIndex(8 * p);
    ASSERT_TRUE(hit == 0 || hit == 1);
    if (hit == 0) continue;
    ++hits;
    const double t = aov->AtIndex(8 * p + 1);
    const double px = static_cast<double>(p % 48), py = static_cast<double>(p / 48);
    double pos[3];
    for (int a = 0; a < 3; ++a) {
      pos[a] = aov->AtIndex(8 * p + 2 + a);
      EXPECT_NEAR(pos[a], origin[a] + px * du[a] + py * dv[a] + t * dir[a], 1e-3) << "pixel " << p << " axis " << a;
    }
    // h = iso up to eq. (4)'s linear refinement over 8 steps on ML's ripples; at a domain face
    // (a ray entering above iso) h ≥ iso.
    const double h = EvaluateFieldDirect(ml, Filter::kQuadratic, pos[0], pos[1], pos[2]);
    bool face = false;
    for (double x : pos) face |= std::fabs(x + 0.5) < 1e-3 || std::fabs(x - 20.5) < 1e-3;
    if (face) {
      EXPECT_GE(h, 0.5 - 0.03) << "pixel " << p;
    } else {
      EXPECT_NEAR(h, 0.5, 0.03) << "pixel " << p;
    }
    const double n2 = std::pow(aov->AtIndex(8 * p + 5), 2) + std::pow(aov->AtIndex(8 * p + 6), 2) +
                      std::pow(aov->AtIndex(8 * p + 7), 2);
    EXPECT_NEAR(n2, 1.0, 1e-4);
  }
  EXPECT_GT(hits, 100);
  // The image and the AOV describe the same pixels, row by row: a miss is the background
  // colour (the default 0.08, 0.09, 0.12 in sRGB), a hit is shaded.
  const ShadingParams shading;
  const std::uint8_t bg[3] = {ToSrgb8(shading.background[0]), ToSrgb8(shading.background[1]), ToSrgb8(shading.background[2])};
  int shaded = 0;
  for (std::int64_t p = 0; p < 48 * 40; ++p) {
    const bool is_bg = image[3 * p] == bg[0] && image[3 * p + 1] == bg[1] && image[3 * p + 2] == bg[2];
    if (aov->AtIndex(8 * p) == 0) {
      EXPECT_TRUE(is_bg) << "pixel " << p;
    } else {
      shaded += !is_bg;
    }
  }
  EXPECT_EQ(shaded, hits);
  const auto j = nlohmann::json::parse(Slurp(Path("a.json")));
  // Every key the README's "Statistics JSON" documents.
  for (const char* key : {"frames_ms",   "median_ms",    "relevant_rays", "ray_cube_pairs", "pairs_bounded", "pairs_per_relevant_ray",
                          "work",        "octree_bytes", "volume_bytes",  "table_bytes",    "phases_ms",     "tiles",
                          "max_tile_ms", "mean_tile_ms", "kernel",        "threads",        "input",         "dims",
                          "spacing",     "options",      "walk"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
  for (const char* key : {"cubes_visited", "cubes_culled", "cubes_idle", "cubes_eager", "nodes_visited", "nodes_culled",
                          "nodes_outside_tile", "nodes_occluded"}) {
    EXPECT_TRUE(j["work"].contains(key)) << "work." << key;
  }
  EXPECT_EQ(j["input"], "ml:21");
  EXPECT_EQ(j["dims"], (std::vector<int>{21, 21, 21}));
  EXPECT_EQ(j["volume_bytes"], 21 * 21 * 21 * 4);
  EXPECT_EQ(j["tiles"], 1);
  EXPECT_NEAR(j["pairs_per_relevant_ray"].get<double>(), j["ray_cube_pairs"].get<double>() / hits, 1e-6);
  EXPECT_EQ(j["frames_ms"].size(), 2u);
  EXPECT_EQ(j["relevant_rays"].get<int>(), hits);
  EXPECT_EQ(j["kernel"], "scalar");
  EXPECT_EQ(j["threads"], 1);
  EXPECT_EQ(j["options"]["steps"], 8);
  EXPECT_GT(j["work"]["cubes_visited"].get<long long>(), 0);
  // Bricks of 4³ cubes (the default): a node above the leaves holds 8 of them, 512 cubes.
  EXPECT_GT(j["work"]["nodes_visited"].get<long long>(), 0);
  EXPECT_GE(j["work"]["nodes_visited"].get<long long>(), j["work"]["cubes_visited"].get<long long>() / 512);
  EXPECT_EQ(Outputs(), (std::vector<std::string>{"a.json", "a.nrrd", "a.png"}));  // no temporaries left
}

TEST_F(CliTest, PerspectiveAovsLetAnyoneRetraceEveryPixel) {
  // The AOV contract for a perspective view from inside the volume, clipped: every ray starts at
  // pcube_ray_origin, the hit lies at origin + t·(dir + px·du + py·dv) with t ≥ pcube_near, and
  // inside every half-space pcube_clip lists; the statistics report the camera as used. (The
  // input after --clip-plane is the input: each --clip-plane takes one plane.)
  const CliRun r = Pcube(
      "render --clip-plane 1,0,0,-6 ml:21 --camera perspective --eye 10,9,10 --dir 0.2,1,0.1 --fov 70 --near 0.5"
      " --clip-box 1,2,1,19,19,19 --size 40x32 --aov " +
      Path("p.nrrd") + " --stats " + Path("p.json"));
  ASSERT_EQ(r.code, 0) << r.err;
  auto aov = ReadNrrd(Path("p.nrrd"));
  ASSERT_TRUE(aov.ok()) << aov.status().message();
  const std::string header = Slurp(Path("p.nrrd")).substr(0, 3000);
  auto value = [&](const std::string& key) {
    const std::size_t at = header.find(key + ":=");
    EXPECT_NE(at, std::string::npos) << key;
    return at == std::string::npos ? std::string() : header.substr(at + key.size() + 2, header.find('\n', at) - at - key.size() - 2);
  };
  auto vec3 = [&](const std::string& key) {
    std::istringstream in(value(key));
    Vec3 v{std::nan(""), std::nan(""), std::nan("")};
    in >> v[0] >> v[1] >> v[2];
    return v;
  };
  EXPECT_EQ(value("pcube_camera"), "perspective");
  const Vec3 origin = vec3("pcube_ray_origin"), du = vec3("pcube_ray_du"), dv = vec3("pcube_ray_dv"), dir = vec3("pcube_ray_dir");
  EXPECT_NEAR(origin[0], 10, 1e-12);
  EXPECT_NEAR(origin[1], 9, 1e-12);
  const double near = std::stod(value("pcube_near"));
  EXPECT_NEAR(near, 0.5, 1e-12);
  std::vector<std::array<double, 4>> planes;
  std::istringstream clip(value("pcube_clip"));
  for (std::string part; std::getline(clip, part, ';');) {
    std::istringstream in(part);
    std::array<double, 4> p{};
    in >> p[0] >> p[1] >> p[2] >> p[3];
    planes.push_back(p);
  }
  ASSERT_EQ(planes.size(), 7u);  // the box's six faces, then the plane
  EXPECT_EQ(planes[6], (std::array<double, 4>{1, 0, 0, -6}));
  int hits = 0;
  for (std::int64_t p = 0; p < 40 * 32; ++p) {
    if (aov->AtIndex(8 * p) == 0) continue;
    ++hits;
    const double t = aov->AtIndex(8 * p + 1), px = static_cast<double>(p % 40), py = static_cast<double>(p / 40);
    EXPECT_GE(t, near - 1e-6);
    double pos[3];
    for (int a = 0; a < 3; ++a) {
      pos[a] = aov->AtIndex(8 * p + 2 + a);
      EXPECT_NEAR(pos[a], origin[a] + t * (dir[a] + px * du[a] + py * dv[a]), 1e-4) << "pixel " << p << " axis " << a;
    }
    for (const auto& h : planes) EXPECT_GE(h[0] * pos[0] + h[1] * pos[1] + h[2] * pos[2] + h[3], -1e-4) << "pixel " << p;
  }
  EXPECT_GT(hits, 200);
  const auto j = nlohmann::json::parse(Slurp(Path("p.json")));
  const auto& o = j["options"];
  EXPECT_EQ(o["camera"], "perspective");
  EXPECT_EQ(o["eye"], (std::vector<double>{10, 9, 10}));
  EXPECT_EQ(o["fov"], 70.0);
  EXPECT_EQ(o["near"], 0.5);
  EXPECT_EQ(o["clip_box"], (std::vector<double>{1, 2, 1, 19, 19, 19}));
  EXPECT_EQ(o["clip_planes"], nlohmann::json::parse("[[1.0, 0.0, 0.0, -6.0]]"));
  // An orthographic AOV says so, and has no near.
  ASSERT_EQ(Pcube("render ml:9 --size 8 --aov " + Path("o.nrrd")).code, 0);
  const std::string ortho = Slurp(Path("o.nrrd")).substr(0, 2000);
  EXPECT_NE(ortho.find("pcube_camera:=orthographic\n"), std::string::npos);
  EXPECT_EQ(ortho.find("pcube_near"), std::string::npos);
  EXPECT_EQ(ortho.find("pcube_clip"), std::string::npos);
}

TEST_F(CliTest, PrefilterRendersTheInterpolatingSpline) {
  // --prefilter: the surface is the iso-level of the spline through the samples (eq. 1a over
  // PrefilterQuadratic's coefficients), not of the approximating B-spline of the samples.
  const CliRun r = Pcube("render ml:21 --prefilter --kernel scalar --size 48 --roots exact --dir 0,0.3,-1 --up 0,1,0 --aov " +
                         Path("p.nrrd") + " --stats " + Path("p.json"));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("prefilter: interpolating quadratic B-spline coefficients"), std::string::npos) << r.out;
  EXPECT_EQ(nlohmann::json::parse(Slurp(Path("p.json")))["options"]["prefilter"], true);
  auto aov = ReadNrrd(Path("p.nrrd"));
  ASSERT_TRUE(aov.ok()) << aov.status().message();
  const Volume ml = MakeMarschnerLobb(21);
  const Volume coefficients = PrefilterQuadratic(ml);
  int crossings = 0, off_plain = 0;
  for (std::int64_t p = 0; p < 48 * 48; ++p) {
    if (aov->AtIndex(8 * p) == 0) continue;
    const double x = aov->AtIndex(8 * p + 2), y = aov->AtIndex(8 * p + 3), z = aov->AtIndex(8 * p + 4);
    bool face = false;
    for (double c : {x, y, z}) face |= std::fabs(c + 0.5) < 1e-3 || std::fabs(c - 20.5) < 1e-3;
    if (face) continue;
    ++crossings;
    EXPECT_NEAR(EvaluateFieldDirect(coefficients, Filter::kQuadratic, x, y, z), 0.5, 1e-4) << "pixel " << p;
    off_plain += std::fabs(EvaluateFieldDirect(ml, Filter::kQuadratic, x, y, z) - 0.5) > 0.01;
  }
  EXPECT_GT(crossings, 200);
  EXPECT_GT(off_plain, crossings / 4) << "the unfiltered field should not pass through these hits";
  const CliRun trilinear = Pcube("render ml:21 --prefilter --filter trilinear --size 16 --out " + Path("t.png"));
  EXPECT_EQ(trilinear.code, 2);
  EXPECT_NE(trilinear.err.find("--prefilter: applies to the quadratic filter only"), std::string::npos) << trilinear.err;
  EXPECT_FALSE(fs::exists(Path("t.png")));
}

TEST_F(CliTest, CameraAndShadingOptionsDoWhatTheySay) {
  // The ray frame in the AOV header: --azimuth turns dir about up by the right-hand rule,
  // --elevation tilts it towards −up, --zoom 2 halves the pixel step.
  auto ray_frame = [&](const std::string& options) {
    const CliRun r = Pcube("render ml:9 --size 8 --dir 0,1,0 --up 0,0,1 " + options + " --aov " + Path("f.nrrd"));
    EXPECT_EQ(r.code, 0) << r.err;
    const std::string header = Slurp(Path("f.nrrd")).substr(0, 1500);
    std::array<Vec3, 2> out{};
    const char* keys[2] = {"pcube_ray_dir:=", "pcube_ray_du:="};
    for (int i = 0; i < 2; ++i) {
      std::istringstream in(header.substr(std::min(header.size(), header.find(keys[i]) + std::strlen(keys[i]))));
      in >> out[i][0] >> out[i][1] >> out[i][2];
    }
    return out;
  };
  const auto plain = ray_frame("");
  const auto turned = ray_frame("--azimuth 90");
  const auto tilted = ray_frame("--elevation 30");
  const auto zoomed = ray_frame("--zoom 2");
  const Vec3 expect_dir[3] = {{0, 1, 0}, {-1, 0, 0}, {0, std::sqrt(3.0) / 2, -0.5}};
  const std::array<Vec3, 2>* frames[3] = {&plain, &turned, &tilted};
  for (int f = 0; f < 3; ++f)
    for (int a = 0; a < 3; ++a) EXPECT_NEAR((*frames[f])[0][a], expect_dir[f][a], 1e-6) << "view " << f << " axis " << a;
  EXPECT_GT(plain[1][0], 0.1);  // right = dir × up = +x
  for (int a = 0; a < 3; ++a) EXPECT_NEAR(zoomed[1][a], 0.5 * plain[1][a], 1e-6);

  // Shading: light from behind the surface leaves only the ambient term, so with no depth cue
  // every hit is material · ambient (0, 0.18, 0) and every miss the background (1, 0, 0).
  const CliRun r = Pcube("render ml:17 --size 32 --light 0,0,-1 --material 0,1,0 --background 1,0,0 --depth-cue 0 --aov " +
                         Path("s.nrrd") + " --out " + Path("s.png"));
  ASSERT_EQ(r.code, 0) << r.err;
  auto aov = ReadNrrd(Path("s.nrrd"));
  ASSERT_TRUE(aov.ok());
  int w = 0, h = 0;
  const auto image = test::DecodePng(Slurp(Path("s.png")), &w, &h);
  ASSERT_EQ(w * h, 32 * 32);
  const int ambient = ToSrgb8(0.18);
  int hits = 0;
  for (int p = 0; p < 32 * 32; ++p) {
    const bool hit = aov->AtIndex(8 * p) != 0;
    hits += hit;
    const int expect[3] = {hit ? 0 : 255, hit ? ambient : 0, 0};
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(image[3 * p + c], expect[c], 1) << "pixel " << p << " channel " << c;
  }
  EXPECT_GT(hits, 100);
}

TEST_F(CliTest, EveryRenderOptionReachesTheRenderer) {
  // Each option set away from its default is the value the frame was rendered with (the
  // statistics' "options" echo RenderOptions), and the switches change the work they name.
  auto stats = [&](const std::string& options) {
    const CliRun r = Pcube("render ml:17 --size 40x24 --stats " + Path("o.json") + " " + options);
    EXPECT_EQ(r.code, 0) << options << ": " << r.err;
    return nlohmann::json::parse(Slurp(Path("o.json")));
  };
  const auto j = stats(
      "--threads 2 --tile 16 --leaf 2 --no-occlusion --no-cull-inside --eager-coefficients --bound-skip off "
      "--rays quantized --subdivisions 16 --ray-table 32 --precision double --crossing polynomial --steps 12 --roots sampled "
      "--kernel scalar --filter trilinear --iso 0.4 --zoom 1.5 --dir 0.2,1,0.1 --up 0,0,1 --frames 3");
  const auto& o = j["options"];
  EXPECT_EQ(o["tile"], 16);
  EXPECT_EQ(o["leaf"], 2);
  EXPECT_EQ(o["occlusion"], false);
  EXPECT_EQ(o["cull_inside"], false);
  EXPECT_EQ(o["bound_skip"], "off");
  EXPECT_EQ(o["rays"], "quantized");
  EXPECT_EQ(o["subdivisions"], 16);
  EXPECT_EQ(o["ray_table"], 32);
  EXPECT_EQ(o["precision"], "double");
  EXPECT_EQ(o["crossing"], "polynomial");
  EXPECT_EQ(o["steps"], 12);
  EXPECT_EQ(o["roots"], "sampled");
  EXPECT_EQ(o["kernel"], "scalar");
  EXPECT_EQ(o["filter"], "trilinear");
  EXPECT_EQ(o["iso"], 0.4);
  EXPECT_EQ(o["iso_source"], "given");
  EXPECT_EQ(o["zoom"], 1.5);
  EXPECT_EQ(o["dir"], (std::vector<double>{0.2, 1, 0.1}));
  EXPECT_EQ(o["frames"], 3);
  EXPECT_EQ(j["frames_ms"].size(), 3u);
  EXPECT_EQ(j["threads"], 2);
  EXPECT_EQ(j["kernel"], "scalar");
  EXPECT_EQ(j["tiles"], 3 * 2);  // 40x24 in tiles of 16
  EXPECT_EQ(j["dims"], (std::vector<int>{17, 17, 17}));
  EXPECT_GT(j["table_bytes"].get<long long>(), 0);          // quantized rays build tables
  EXPECT_EQ(j["work"]["nodes_occluded"], 0);                // --no-occlusion
  EXPECT_GT(j["work"]["cubes_eager"].get<long long>(), 0);  // --eager-coefficients
  EXPECT_EQ(j["pairs_bounded"], 0);                         // --bound-skip off
  EXPECT_EQ(o["walk"], "auto");
  EXPECT_EQ(j["walk"], "cubes");  // quantized rays take the object order
  const auto rays = stats("--walk rays --kernel scalar --dir 0.2,1,0.1");
  EXPECT_EQ(rays["options"]["walk"], "rays");
  EXPECT_EQ(rays["walk"], "rays");
  EXPECT_EQ(rays["work"]["pairs_discarded"], 0);            // one pair per ray per batch
  const auto d = stats("--kernel scalar --dir 0.2,1,0.1");  // the defaults, on the same view
  EXPECT_EQ(d["ray_cube_pairs"], rays["ray_cube_pairs"]);   // either walk finds the same pairs
  EXPECT_EQ(d["options"]["tile"], 64);
  EXPECT_EQ(d["options"]["rays"], "exact");
  EXPECT_EQ(d["options"]["filter"], "quadratic");
  EXPECT_EQ(d["table_bytes"], 0);
  EXPECT_GT(d["work"]["nodes_occluded"].get<long long>(), 0);
  EXPECT_EQ(d["work"]["cubes_eager"], 0);
  EXPECT_EQ(d["options"]["roots"], "exact");
  EXPECT_EQ(d["pairs_bounded"], 0);  // the bound decides sampled pairs only
  const auto sampled = stats("--kernel scalar --dir 0.2,1,0.1 --roots sampled");
  EXPECT_GT(sampled["pairs_bounded"].get<long long>(), 0);  // auto: on for the scalar kernel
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
  std::ofstream(Path("double.nrrd"))
      << "NRRD0004\ntype: double\ndimension: 3\nsizes: 1 1 1\nendian: little\nencoding: raw\n\n12345678";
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
      {"render --filter cubic" + out, "--filter: unknown filter 'cubic' (choose quadratic or trilinear)"},
      {"render --rays Exact" + out, "--rays: unknown ray mode 'Exact' (choose quantized or exact)"},
      {"render --precision half" + out, "--precision: unknown precision 'half'"},
      {"render --crossing none" + out, "--crossing: unknown crossing 'none'"},
      {"render --roots" + std::string(" ''") + out, "--roots: unknown root finder ''"},
      {"render --bound-skip maybe" + out, "--bound-skip: unknown bound-skip setting 'maybe' (choose auto, on or off)"},
      {"render --walk spiral" + out, "--walk: unknown walk 'spiral' (choose auto, rays or cubes)"},
      {"render --walk rays --rays quantized" + out, "--walk rays: the paper's quantized rays come from the object-order walk"},
      {"verify --filter cubic", "--filter: unknown filter"},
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

// The switches that only measure a skip (ExperimentalOptions) stay out of --help; --help-all
// lists them, and both forms accept them.
TEST_F(CliTest, ExperimentalSwitchesAreListedByHelpAllOnly) {
  const CliRun help = Pcube("render --help"), all = Pcube("render --help-all");
  EXPECT_EQ(help.code, 0);
  EXPECT_EQ(all.code, 0);
  for (const char* option : {"--no-cull-inside", "--no-occlusion", "--eager-coefficients", "--cube-by-cube", "--bound-skip"}) {
    EXPECT_EQ(help.out.find(option), std::string::npos) << option;
    EXPECT_NE(all.out.find(option), std::string::npos) << option;
  }
  EXPECT_NE(help.out.find("--leaf"), std::string::npos);  // a measured choice, not an experiment
  EXPECT_NE(all.out.find("Experimental"), std::string::npos);
  EXPECT_EQ(Pcube("render ml:9 --size 8 --no-occlusion --bound-skip on").code, 0);
}

TEST_F(CliTest, FilesWithoutIsoRenderAtOtsusThreshold) {
  // Two overlapping classes of 8-bit samples, 90% uniform in [0, 60] and 10% in [40, 255]:
  // Otsu's threshold (the t maximising w0·w1·(m0 − m1)² over the split samples ≤ t | > t),
  // found here by brute force over every integer split, is far from the mean.
  std::mt19937 rng(5);
  std::vector<std::uint8_t> samples(16 * 16 * 16);
  for (std::size_t i = 0; i < samples.size(); ++i) {
    samples[i] = static_cast<std::uint8_t>(i % 10 ? rng() % 61 : 40 + rng() % 216);
  }
  std::ofstream file(Path("two.nrrd"), std::ios::binary);
  file << "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 16 16 16\nencoding: raw\n\n";
  file.write(reinterpret_cast<const char*>(samples.data()), static_cast<std::streamsize>(samples.size()));
  file.close();
  double best = -1, threshold = 0, mean = 0;
  for (auto s : samples) mean += s;
  mean /= static_cast<double>(samples.size());
  for (int t = 0; t < 255; ++t) {
    double w0 = 0, s0 = 0, w1 = 0, s1 = 0;
    for (auto s : samples) (s <= t ? w0 : w1) += 1, (s <= t ? s0 : s1) += s;
    if (w0 == 0 || w1 == 0) continue;
    const double between = w0 * w1 * std::pow(s0 / w0 - s1 / w1, 2);
    if (between > best) best = between, threshold = t + 0.5;
  }
  ASSERT_GT(std::fabs(threshold - mean), 10.0);
  const CliRun r = Pcube("render " + Path("two.nrrd") + " --size 8 --stats " + Path("s.json"));
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(Slurp(Path("s.json")));
  // The isovalue splits the samples into Otsu's two classes: above every sample of the lower
  // class (≤ threshold − ½), at or below every sample of the upper one.
  const double iso = j["options"]["iso"].get<double>();
  EXPECT_GT(iso, threshold - 0.5) << "mean " << mean;
  EXPECT_LE(iso, threshold + 0.5) << "mean " << mean;
  EXPECT_EQ(j["options"]["iso_source"], "Otsu threshold; set --iso");
  const CliRun info = Pcube("info " + Path("two.nrrd"));
  ASSERT_EQ(info.code, 0) << info.err;
  const std::size_t at = info.out.find("otsu:");
  ASSERT_NE(at, std::string::npos) << info.out;
  EXPECT_NEAR(std::stod(info.out.substr(at + 5)), iso, 1e-3 * iso) << info.out;
}

TEST_F(CliTest, EveryRangeIsCheckedAtBothEnds) {
  // Each bounded option: its limits are accepted, one step beyond either is refused with exit 2
  // and a message naming it (README, "Command line").
  struct Range {
    const char* option;
    const char* lowest;
    const char* below;
    const char* highest;  // nullptr: the upper limit is too costly to render here
    const char* above;
  };
  const Range ranges[] = {{"--steps", "1", "0", "65536", "65537"},
                          {"--subdivisions", "1", "0", "1024", "1025"},
                          {"--ray-table", "1", "0", "4096", "4097"},
                          {"--tile", "1", "0", "16384", "16385"},
                          {"--frames", "1", "0", nullptr, "100001"},
                          {"--threads", "0", "-1", nullptr, "1025"},
                          {"--depth-cue", "0", "-0.001", "1", "1.001"},
                          {"--material", "0,0,0", "0,-0.001,0", "1,1,1", "1,1.001,1"},
                          {"--background", "0,0,0", "-0.001,0,0", "1,1,1", "1,1,1.001"},
                          {"--zoom", "1e-9", "0", "1e6", "1.000001e6"},
                          {"--size", "1", "0", nullptr, "16385"}};
  for (const Range& r : ranges) {
    for (const char* ok : {r.lowest, r.highest}) {
      if (ok == nullptr) continue;
      const CliRun run = Pcube(std::string("render ml:9 ") + (r.option == std::string("--size") ? "" : "--size 8 ") + r.option + " " +
                               ok);
      EXPECT_EQ(run.code, 0) << r.option << " " << ok << ": " << run.err;
    }
    for (const char* bad : {r.below, r.above}) {
      const CliRun run = Pcube(std::string("render ml:9 ") + (r.option == std::string("--size") ? "" : "--size 8 ") + r.option + "=" +
                               bad);
      EXPECT_EQ(run.code, 2) << r.option << " " << bad;
      EXPECT_NE(run.err.find(r.option), std::string::npos) << r.option << " " << bad << ": " << run.err;
    }
  }
}

TEST_F(CliTest, UnwritableOutputsAreRefusedBeforeRendering) {
  // A second output that cannot be written must not leave the first one behind. Run as an
  // unprivileged user (root may write anywhere).
  fs::create_directory(Path("locked"));
  fs::permissions(Path("locked"), fs::perms::owner_read | fs::perms::owner_exec);
  std::ofstream(Path("readonly.json")) << "{}";
  fs::permissions(Path("readonly.json"), fs::perms::owner_read);
  const CliRun a = PcubeUnprivileged("render ml:9 --size 16 --out " + Path("a.png") + " --stats " + Path("locked/s.json"));
  EXPECT_EQ(a.code, 2);
  EXPECT_NE(a.err.find("cannot create a file in folder"), std::string::npos) << a.err;
  EXPECT_NE(a.err.find("Permission denied"), std::string::npos) << a.err;
  const CliRun b = PcubeUnprivileged("render ml:9 --size 16 --out " + Path("a.png") + " --stats " + Path("readonly.json"));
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
  // FAIL is exit 1: with --tolerance 0 every hit position that differs by rounding counts, and
  // the SIMD kernels (FMA, other summation orders) differ from the reference by rounding on
  // nearly every pixel. The reference against itself is bitwise equal and passes even so.
  const CliRun strict = Pcube("verify ml:21 --size 64 --iso 0.45 --tolerance 0");
  EXPECT_EQ(strict.code, 1) << strict.out << strict.err;
  EXPECT_NE(strict.out.find("result:          FAIL"), std::string::npos) << strict.out;
  const CliRun same = Pcube("verify ml:21 --size 64 --iso 0.45 --tolerance 0 --kernel scalar");
  EXPECT_EQ(same.code, 0) << same.out << same.err;
  EXPECT_NE(same.out.find("0 beyond 0\n"), std::string::npos) << same.out;
  for (const char* t : {"-1", "nan", "1e9"}) {
    const CliRun r2 = Pcube(std::string("verify ml:21 --size 64 --tolerance ") + t);
    EXPECT_EQ(r2.code, 2) << t;
    EXPECT_NE(r2.err.find("--tolerance"), std::string::npos) << r2.err;
  }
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

// NIfTI and DICOM through the program: what `pcube info` reports of them, --frame and
// --series, and a render of a 4-D file's second volume (Debian's nibabel and pydicom test files).
TEST_F(CliTest, InfoAndRenderReadNiftiAndDicom) {
  const std::string nibabel = "/usr/lib/python3/dist-packages/nibabel/tests/data";
  if (!fs::exists(nibabel + "/example4d.nii.gz")) GTEST_SKIP() << "python3-nibabel's test data missing (tools/setup.sh installs it)";
  const CliRun r = Pcube("info " + nibabel + "/example4d.nii.gz --frame 1");
  ASSERT_EQ(r.code, 0) << r.err;
  for (const char* line :
       {"128 x 96 x 24", "format:      NIfTI-1, gzip", "stored as:   INT16 → int16", "frames:      2 volumes; volume 1 read",
        "qform:       Scanner Anat: i Right-to-Left, j Posterior-to-Anterior, k Inferior-to-Superior", "spacing:     2 2 2.2"})
    EXPECT_NE(r.out.find(line), std::string::npos) << line << "\n" << r.out;
  const CliRun frame = Pcube("render " + nibabel + "/example4d.nii.gz --frame 1 --size 48 --out " + Path("f.png"));
  EXPECT_EQ(frame.code, 0) << frame.err;
  const CliRun beyond = Pcube("render " + nibabel + "/example4d.nii.gz --frame 2 --out " + Path("g.png"));
  EXPECT_EQ(beyond.code, 2);
  EXPECT_NE(beyond.err.find("--frame 2: the file holds 2 volumes"), std::string::npos) << beyond.err;
  EXPECT_FALSE(fs::exists(Path("g.png")));
  const CliRun negative = Pcube("info ml --frame -1");
  EXPECT_EQ(negative.code, 2);
  EXPECT_NE(negative.err.find("--frame: must be 0 or more"), std::string::npos) << negative.err;
  const std::string pydicom = "/usr/lib/python3/dist-packages/pydicom/data/test_files";
  if (!fs::exists(pydicom + "/CT_small.dcm")) GTEST_SKIP() << "python3-pydicom's test files missing";
  fs::create_directories(Path("ct"));
  fs::copy_file(pydicom + "/CT_small.dcm", Path("ct/CT_small.dcm"));
  const CliRun slice = Pcube("render " + Path("ct") + " --out " + Path("s.png"));
  EXPECT_EQ(slice.code, 2);
  EXPECT_NE(slice.err.find("is one 2-D image (CT_small.dcm): pcube renders volumes"), std::string::npos) << slice.err;
  EXPECT_EQ(slice.err.find('\n'), slice.err.size() - 1) << "one line";
}

TEST_F(CliTest, RawInputWithExplicitLayout) {
  std::vector<std::uint8_t> bytes(6 * 5 * 4 * 2);
  for (std::size_t i = 0; i < bytes.size(); i += 2) bytes[i] = static_cast<std::uint8_t>(i % 200);  // big-endian high byte
  std::ofstream(Path("v.raw"), std::ios::binary)
      .write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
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
