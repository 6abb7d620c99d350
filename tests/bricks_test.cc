// Distributed frames in one process (core/include/pcube/brick.h, parallel/mpi/include/pcube/bricks.h):
// a volume cut into bricks by the k-d split, each brick rendered from its own samples by a
// Renderer over the brick, the bricks' hits composited in visibility order and shaded — the
// whole volume's frame bit for bit, for every filter, walk, leaf size, camera, clipping and
// brick count; the split, the packing and the reading of a brick's samples.
#include <gtest/gtest.h>
#include <zlib.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <functional>
#include <string>
#include <vector>

#include "pcube/bricks.h"
#include "pcube/io.h"
#include "pcube/kernel_registry.h"
#include "pcube/render.h"
#include "pcube/internal/synthetic.h"
#include "test_util.h"

namespace pcube {
namespace {

// The samples of `box` of `v` as a volume of their own.
Volume Crop(const Volume& v, const IndexBox& box) {
  Volume out(box.size(), v.type(), v.spacing());
  for (std::int64_t k = box.lo[2]; k < box.hi[2]; ++k)
    for (std::int64_t j = box.lo[1]; j < box.hi[1]; ++j)
      for (std::int64_t i = box.lo[0]; i < box.hi[0]; ++i) out.Set(i - box.lo[0], j - box.lo[1], k - box.lo[2], v.At(i, j, k));
  out.set_name(v.name());
  return out;
}

IndexBox CubesOf(Filter f, const std::array<std::int64_t, 3>& dims) {
  IndexBox b;
  for (int a = 0; a < 3; ++a) b.hi[a] = CubeCount(f, dims[a]);
  return b;
}

// The frame of `whole` as `count` bricks would give it: each rendered alone, composited, shaded.
Frame BrickedFrame(const Volume& whole, const RenderOptions& opt, int count, const Kernels& kernels) {
  double lo = 1e300, hi = -1e300;
  for (VoxelIndex i = 0; i < whole.voxel_count(); ++i) lo = std::min(lo, whole.AtIndex(i)), hi = std::max(hi, whole.AtIndex(i));
  // Odd counts cut across the view (pcube_mpi's split), even ones along the longest axes.
  const Vec3 forward = count % 2 == 1 ? MakeView(whole, opt.camera).value().forward : Vec3{0, 0, 0};
  const BrickSplit split(CubesOf(opt.filter, whole.dims()), count, forward);
  std::vector<std::vector<std::uint8_t>> hits;
  Frame any;
  for (const IndexBox& cubes : split.bricks()) {
    GridBrick brick{opt.filter, whole.dims(), cubes, lo, hi};
    const Volume samples = Crop(whole, BrickSamples(brick));
    Renderer renderer(samples, brick);
    auto frame = renderer.Render(opt, kernels);
    EXPECT_TRUE(frame.ok()) << frame.status().message();
    if (!frame.ok()) return Frame();
    hits.emplace_back();
    PackHits(frame.value(), &hits.back());
    any = std::move(frame).value();
  }
  std::vector<PackedHits> order;
  for (int b : split.VisibilityOrder(any.view, CubeCentreOffset(opt.filter))) {
    order.push_back({hits[static_cast<std::size_t>(b)].data(), hits[static_cast<std::size_t>(b)].size()});
  }
  Frame out;
  out.width = any.width, out.height = any.height, out.view = any.view;
  EXPECT_TRUE(CompositeHits(order, &out).ok());
  ShadeFrame(opt.shading, &out);
  return out;
}

// Bitwise: hit flags and rgb everywhere, t, position and normal where hit.
void ExpectSameFrame(const Frame& a, const Frame& b, const std::string& what) {
  ASSERT_EQ(a.width, b.width) << what;
  ASSERT_EQ(a.height, b.height) << what;
  int differing = 0;
  const std::size_t n = static_cast<std::size_t>(a.width) * a.height;
  for (std::size_t p = 0; p < n; ++p) {
    bool same = a.hit[p] == b.hit[p] && std::memcmp(&a.rgb[3 * p], &b.rgb[3 * p], 3) == 0;
    if (same && a.hit[p]) {
      same = std::memcmp(&a.t[p], &b.t[p], sizeof(float)) == 0 &&
             std::memcmp(&a.position[3 * p], &b.position[3 * p], 3 * sizeof(float)) == 0 &&
             std::memcmp(&a.normal[3 * p], &b.normal[3 * p], 3 * sizeof(float)) == 0;
    }
    differing += same ? 0 : 1;
  }
  EXPECT_EQ(differing, 0) << what << ": pixels that differ from the whole volume's frame";
}

struct Case {
  std::string name;
  std::function<void(RenderOptions&)> set;
};

TEST(Bricks, CompositedBricksAreTheWholeFrameBitwise) {
  std::vector<std::pair<std::string, Volume>> volumes;
  volumes.emplace_back("ml:27", MakeMarschnerLobb(27));
  volumes.emplace_back("blocks:36", MakeBuiltin("blocks:36").value());
  Volume noise = MakeSmoothNoise({30, 22, 17}, SampleType::kUInt16, 0, 4000, 7);
  noise.set_spacing({1, 1, 2});
  volumes.emplace_back("noise16", std::move(noise));
  const std::vector<Case> cases = {
      {"axis",
       [](RenderOptions& o) {
         o.camera.dir = {0, 1, 0};
       }},
      {"oblique",
       [](RenderOptions& o) {
         o.camera.dir = {1, -2, 0.7};
       }},
      {"back",
       [](RenderOptions& o) {
         o.camera.dir = {-1, -0.3, -0.6};
       }},
      {"rays", [](RenderOptions& o) { o.walk = Walk::kRays; }},
      {"cubes-leaf1", [](RenderOptions& o) { o.walk = Walk::kCubes, o.leaf_edge = 1; }},
      {"rays-leaf8", [](RenderOptions& o) { o.walk = Walk::kRays, o.leaf_edge = 8; }},
      {"trilinear", [](RenderOptions& o) { o.filter = Filter::kTrilinear; }},
      {"sampled-quantized", [](RenderOptions& o) { o.roots = Roots::kSampled, o.rays = RayMode::kQuantized; }},
      {"double", [](RenderOptions& o) { o.precision = Precision::kDouble; }},
      {"perspective", [](RenderOptions& o) { o.camera.kind = CameraKind::kPerspective; }},
      {"inside",
       [](RenderOptions& o) {  // the eye inside the volume: rays start in the bricks
         o.camera.kind = CameraKind::kPerspective;
         o.camera.eye = Vec3{9, 8, 10};
         o.camera.look_at = Vec3{20, 12, 6};
       }},
      {"clipped",
       [](RenderOptions& o) {
         o.camera.clip_box = ClipBox{{3, 2.5, 1}, {20, 18, 13.5}};
         o.camera.clip_planes = {{1, 1, 0.5, -12}};
       }},
  };
  const Kernels kernels = MakeKernels("auto").value();
  for (const auto& [name, volume] : volumes) {
    Renderer whole(volume);
    for (const Case& c : cases) {
      RenderOptions opt;
      opt.camera.width = opt.camera.height = 72;
      opt.iso = name == "blocks:36" ? 100 : name == "noise16" ? 2100 : 0.5;
      c.set(opt);
      auto expected = whole.Render(opt, kernels);
      ASSERT_TRUE(expected.ok()) << expected.status().message();
      ASSERT_GT(expected->stats.relevant_rays, 100) << name << " " << c.name << ": a frame with too little to compare";
      for (int count : {2, 3, 5, 8}) {
        ExpectSameFrame(BrickedFrame(volume, opt, count, kernels), expected.value(),
                        name + " " + c.name + " in " + std::to_string(count) + " bricks");
      }
    }
  }
}

// A volume above the isovalue everywhere: the whole frame shows the domain's faces as caps (hit
// 2, 3, 4) — and no brick may show its inner faces so.
TEST(Bricks, NoCapsAtTheBricksInnerFaces) {
  Volume solid({20, 20, 20}, SampleType::kUInt8, {1, 1, 1});
  for (VoxelIndex i = 0; i < solid.voxel_count(); ++i) solid.bytes()[i] = 50;
  for (std::int64_t k = 8; k < 12; ++k) solid.Set(10, 10, k, 200);  // something inside, out of view
  RenderOptions opt;
  opt.iso = 30;
  opt.camera.dir = {1, 0.4, 0.2};
  opt.camera.width = opt.camera.height = 64;
  const Kernels kernels = MakeKernels("auto").value();
  auto expected = Renderer(solid).Render(opt, kernels);
  ASSERT_TRUE(expected.ok());
  int caps = 0;
  for (std::uint8_t h : expected->hit) caps += h >= 2 && h <= 4;
  ASSERT_GT(caps, 1000);
  for (int count : {2, 4, 8}) ExpectSameFrame(BrickedFrame(solid, opt, count, kernels), expected.value(), std::to_string(count));
}

TEST(Bricks, TheSplitCoversTheCubesOnceInBalancedBoxes) {
  IndexBox cubes;
  cubes.hi = {97, 40, 23};
  for (int count : {1, 2, 3, 4, 5, 7, 8, 16}) {
    const BrickSplit split(cubes, count);
    ASSERT_EQ(static_cast<int>(split.bricks().size()), count);
    std::vector<int> owner(97 * 40 * 23, 0);
    std::int64_t smallest = 1 << 30, largest = 0;
    for (const IndexBox& b : split.bricks()) {
      ASSERT_FALSE(b.empty());
      const auto s = b.size();
      smallest = std::min(smallest, s[0] * s[1] * s[2]), largest = std::max(largest, s[0] * s[1] * s[2]);
      for (std::int64_t k = b.lo[2]; k < b.hi[2]; ++k)
        for (std::int64_t j = b.lo[1]; j < b.hi[1]; ++j)
          for (std::int64_t i = b.lo[0]; i < b.hi[0]; ++i) owner[static_cast<std::size_t>(i + 97 * (j + 40 * k))]++;
    }
    for (int o : owner) ASSERT_EQ(o, 1) << count << " bricks";
    EXPECT_LE(static_cast<double>(largest), 1.1 * static_cast<double>(smallest) + 2000) << count << " bricks";
  }
  IndexBox thin;
  thin.hi = {2, 1, 1};
  EXPECT_EQ(BrickSplit(thin, 4).bricks().size(), 2u);             // no box of less than a cube
  EXPECT_EQ(BrickSplit(thin, 4, {1, 0, 0}).bricks().size(), 2u);  // along the view if nothing else
}

// Cut across the view: bricks side by side in the image, each with a part of its pixels.
TEST(Bricks, TheSplitCutsAcrossTheView) {
  IndexBox brain;
  brain.hi = {256, 256, 109};
  const auto cut_axis = [](const BrickSplit& s) {
    const auto& b = s.bricks();
    for (int a = 0; a < 3; ++a)
      if (b[0].lo[a] != b[1].lo[a]) return a;
    return -1;
  };
  EXPECT_EQ(cut_axis(BrickSplit(brain, 2)), 0);             // no view: the first longest axis
  EXPECT_EQ(cut_axis(BrickSplit(brain, 2, {1, 0, 0})), 1);  // looking along x: cut y
  EXPECT_EQ(cut_axis(BrickSplit(brain, 2, {0, -3, 0})), 0);
  EXPECT_EQ(cut_axis(BrickSplit(brain, 2, {0.6, 0.8, 0})), 0);  // x spans 0.8 of its length, y 0.6
  const BrickSplit eight(brain, 8, {1, 0, 0});
  for (const IndexBox& b : eight.bricks()) EXPECT_EQ(b.size()[0], 256) << "x is never cut";
}

TEST(Bricks, TheVisibilityOrderPutsTheSideTheRaysComeFromFirst) {
  IndexBox cubes;
  cubes.hi = {40, 10, 10};
  const BrickSplit split(cubes, 2);  // x: [0, 20) and [20, 40)
  Volume v({40, 10, 10}, SampleType::kUInt8, {1, 1, 1});
  CameraParams cam;
  cam.dir = {1, 0.1, 0};
  cam.up = {0, 0, 1};
  EXPECT_EQ(split.VisibilityOrder(MakeView(v, cam).value(), 0), (std::vector<int>{0, 1}));
  cam.dir = {-1, 0.1, 0};
  EXPECT_EQ(split.VisibilityOrder(MakeView(v, cam).value(), 0), (std::vector<int>{1, 0}));
  cam.kind = CameraKind::kPerspective;
  cam.eye = Vec3{30, 5, 5};  // inside the high brick, looking at the low one
  cam.look_at = Vec3{0, 5, 5};
  EXPECT_EQ(split.VisibilityOrder(MakeView(v, cam).value(), 0), (std::vector<int>{1, 0}));
  cam.eye = Vec3{10, 5, 5};  // inside the low one, looking at the high one
  cam.look_at = Vec3{40, 5, 5};
  EXPECT_EQ(split.VisibilityOrder(MakeView(v, cam).value(), 0), (std::vector<int>{0, 1}));
}

// A frame of 9 × 7 with hits at the given pixels (flag 1, or 3 for the last), t and the rest
// made from the pixel index.
Frame FrameWithHits(const std::vector<std::size_t>& pixels, float t_scale) {
  Frame f;
  f.width = 9, f.height = 7;
  const std::size_t n = 63;
  f.hit.assign(n, 0), f.t.assign(n, -1), f.position.assign(3 * n, -1), f.normal.assign(3 * n, -1);
  for (std::size_t p : pixels) {
    f.hit[p] = p == pixels.back() ? 3 : 1;
    f.t[p] = t_scale * static_cast<float>(p);
    for (int c = 0; c < 3; ++c) f.position[3 * p + c] = static_cast<float>(p + c), f.normal[3 * p + c] = -static_cast<float>(c);
  }
  return f;
}

TEST(Bricks, HitsPackIntoTheirRectangleAndCompositeBackExactly) {
  const Frame f = FrameWithHits({12, 13, 40}, 0.25f);
  std::vector<std::uint8_t> bytes;
  PackHits(f, &bytes);
  std::int32_t rect[4];
  std::memcpy(rect, bytes.data(), sizeof rect);
  EXPECT_EQ(rect[0], 3);  // pixels 12 and 13: (3, 1), (4, 1); 40: (4, 4)
  EXPECT_EQ(rect[1], 1);
  EXPECT_EQ(rect[2], 5);
  EXPECT_EQ(rect[3], 5);
  EXPECT_EQ(bytes.size(), 16u + 2 * 4 * 29);
  Frame g;
  g.width = 9, g.height = 7;
  ASSERT_TRUE(CompositeHits({{bytes.data(), bytes.size()}}, &g).ok());
  for (std::size_t p = 0; p < 63; ++p) {
    ASSERT_EQ(g.hit[p], f.hit[p]) << p;
    if (!f.hit[p]) continue;
    EXPECT_EQ(g.t[p], f.t[p]);
    for (int c = 0; c < 3; ++c) {
      EXPECT_EQ(g.position[3 * p + c], f.position[3 * p + c]);
      EXPECT_EQ(g.normal[3 * p + c], f.normal[3 * p + c]);
    }
  }
  // Bytes that are not a frame's packed hits are refused, and nothing is composited from them.
  EXPECT_FALSE(CompositeHits({{bytes.data(), bytes.size() - 1}}, &g).ok());
  EXPECT_FALSE(CheckPackedHits({bytes.data(), bytes.size()}, 4, 7).ok());  // the rectangle leaves the frame
  EXPECT_FALSE(CheckPackedHits({bytes.data(), 3}, 9, 7).ok());
  std::vector<std::uint8_t> none;
  PackHits(FrameWithHits({}, 1), &none);
  EXPECT_EQ(none.size(), 16u);
  EXPECT_TRUE(CheckPackedHits({none.data(), none.size()}, 9, 7).ok());
}

// Later bricks fill only what earlier ones left: the order decides a pixel both hit, not t.
TEST(Bricks, TheFirstBrickInTheOrderWinsAPixel) {
  const Frame near = FrameWithHits({20, 21}, 2.0f), far = FrameWithHits({21, 22}, 0.5f);  // far's t is the smaller
  std::vector<std::uint8_t> a, b;
  PackHits(near, &a);
  PackHits(far, &b);
  Frame f;
  f.width = 9, f.height = 7;
  ASSERT_TRUE(CompositeHits({{a.data(), a.size()}, {b.data(), b.size()}}, &f).ok());
  EXPECT_EQ(f.t[20], near.t[20]);
  EXPECT_EQ(f.t[21], near.t[21]);
  EXPECT_EQ(f.t[22], far.t[22]);
  EXPECT_EQ(f.hit[23], 0);
}

TEST(Bricks, ShadingAFrameAgainGivesItsOwnColours) {
  RenderOptions opt;
  opt.camera.width = opt.camera.height = 48;
  opt.camera.dir = {1, 2, -1};
  opt.camera.clip_planes = {{1, 0, 0, -10}};
  auto frame = Renderer(MakeMarschnerLobb(21)).Render(opt);
  ASSERT_TRUE(frame.ok());
  Frame again = frame.value();
  std::fill(again.rgb.begin(), again.rgb.end(), 7);
  EXPECT_EQ(ShadeFrame(opt.shading, &again), frame->stats.relevant_rays);
  EXPECT_TRUE(std::equal(again.rgb.begin(), again.rgb.end(), frame->rgb.begin()));
}

TEST(Bricks, ARendererOverABrickRefusesWhatDoesNotFitIt) {
  const Volume ml = MakeMarschnerLobb(17);
  GridBrick brick{Filter::kQuadratic, ml.dims(), {}, 0, 1};
  brick.cubes.lo = {0, 0, 8}, brick.cubes.hi = {17, 17, 17};
  const Volume samples = Crop(ml, BrickSamples(brick));
  EXPECT_EQ(BrickSamples(brick).lo[2], 7);
  EXPECT_EQ(BrickSamples(brick).hi[2], 17);
  RenderOptions opt;
  opt.filter = Filter::kTrilinear;
  auto wrong_filter = Renderer(samples, brick).Render(opt);
  ASSERT_FALSE(wrong_filter.ok());
  EXPECT_NE(wrong_filter.status().message().find("--filter trilinear"), std::string::npos) << wrong_filter.status().message();
  Renderer over(samples, brick);
  EXPECT_EQ(over.BuildAcceleration(Filter::kTrilinear), 0u);  // not its filter: nothing built
  EXPECT_GT(over.BuildAcceleration(Filter::kQuadratic), 0u);
  auto wrong_samples = Renderer(ml, brick).Render(RenderOptions());
  ASSERT_FALSE(wrong_samples.ok());
  EXPECT_NE(wrong_samples.status().message().find("BrickSamples"), std::string::npos) << wrong_samples.status().message();
  GridBrick outside = brick;
  outside.cubes.hi[2] = 18;
  EXPECT_FALSE(CheckBrick(outside).ok());
  GridBrick trilinear = brick;
  trilinear.filter = Filter::kTrilinear;
  EXPECT_EQ(BrickSamples(trilinear).hi[2], 17);  // cells up to 15, their gradients to sample 17 (cut)
  trilinear.cubes.hi = {10, 16, 12};
  EXPECT_EQ(BrickSamples(trilinear).hi[0], 12);  // cells up to 9: samples up to 10, gradients 11
}

// A region of a file is the same samples as the whole file there, by offset for raw data.
TEST(Bricks, ARegionReadsTheSamplesTheWholeFileHasThere) {
  const Volume v = MakeSmoothNoise({13, 11, 9}, SampleType::kInt16, -3000, 3000, 3);
  std::vector<std::uint8_t> raw(v.bytes(), v.bytes() + v.byte_size());
  const std::string dir = ::testing::TempDir();
  const std::string header = "NRRD0004\ntype: short\ndimension: 3\nsizes: 13 11 9\nendian: little\n";
  {
    std::ofstream f(dir + "region.nrrd", std::ios::binary);
    f << header << "encoding: raw\n\n";
    f.write(reinterpret_cast<const char*>(raw.data()), static_cast<std::streamsize>(raw.size()));
    uLongf packed_size = compressBound(static_cast<uLong>(raw.size()));
    std::vector<Bytef> packed(packed_size);
    ASSERT_EQ(compress2(packed.data(), &packed_size, raw.data(), static_cast<uLong>(raw.size()), 6), Z_OK);
    std::ofstream z(dir + "region-z.nrrd", std::ios::binary);  // read whole, then cut
    z << header << "encoding: gzip\n\n";
    z.write(reinterpret_cast<const char*>(packed.data()), static_cast<std::streamsize>(packed_size));
    std::ofstream m(dir + "region.mhd");
    m << "NDims = 3\nDimSize = 13 11 9\nElementType = MET_SHORT\nElementDataFile = region.raw\n";
    std::ofstream r(dir + "region.raw", std::ios::binary);
    r.write(reinterpret_cast<const char*>(raw.data()), static_cast<std::streamsize>(raw.size()));
  }
  IndexBox box;
  box.lo = {2, 3, 1}, box.hi = {11, 7, 9};
  const Volume expected = Crop(v, box);
  auto check = [&](const std::string& what, Result<Volume> got, const RegionRequest& region) {
    ASSERT_TRUE(got.ok()) << what << ": " << got.status().message();
    EXPECT_EQ(region.grid, v.dims()) << what;
    ASSERT_EQ(got->dims(), expected.dims()) << what;
    EXPECT_EQ(std::memcmp(got->bytes(), expected.bytes(), expected.byte_size()), 0) << what;
  };
  RegionRequest region;
  region.box = [&](const std::array<std::int64_t, 3>&) -> Result<IndexBox> { return box; };
  ReadOptions ro;
  ro.region = &region;
  check("nrrd", ReadNrrd(dir + "region.nrrd", ro), region);
  check("nrrd gzip", ReadNrrd(dir + "region-z.nrrd", ro), region);
  check("metaimage", ReadMetaImage(dir + "region.mhd", ro), region);
  check("by extension", ReadVolumeFile(dir + "region.mhd", ro), region);
  RawLayout layout;
  layout.dims = {13, 11, 9}, layout.type = SampleType::kInt16;
  check("raw", ReadRaw(dir + "region.raw", layout, &region), region);
  // The whole-file builtin and the region of it.
  IndexBox ml_box;
  ml_box.lo = {4, 0, 10}, ml_box.hi = {20, 9, 21};
  RegionRequest ml_region;
  ml_region.box = [&](const std::array<std::int64_t, 3>&) -> Result<IndexBox> { return ml_box; };
  auto part = MakeBuiltin("ml:21", &ml_region);
  ASSERT_TRUE(part.ok());
  const Volume whole_ml = Crop(MakeMarschnerLobb(21), ml_box);
  EXPECT_EQ(std::memcmp(part->bytes(), whole_ml.bytes(), whole_ml.byte_size()), 0);
  // Outside the file, and a refusal of the box function, are the reader's errors.
  IndexBox out = box;
  out.hi[0] = 14;
  region.box = [&](const std::array<std::int64_t, 3>&) -> Result<IndexBox> { return out; };
  auto bad = ReadNrrd(dir + "region.nrrd", ro);
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.status().message().find("outside the volume"), std::string::npos);
  region.box = [&](const std::array<std::int64_t, 3>&) -> Result<IndexBox> { return Status::Error("no brick for you"); };
  auto refused = ReadMetaImage(dir + "region.mhd", ro);
  ASSERT_FALSE(refused.ok());
  EXPECT_EQ(refused.status().message(), "no brick for you");
}

}  // namespace
}  // namespace pcube
