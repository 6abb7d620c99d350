// The real scanned volumes in ../shared/data (when present): each reads with the dimensions,
// type and spacing its README states, and renders its scene with hits on the isosurface.
// Missing data is reported as a skipped test that says which file was not found.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <string>

#include "pcube/io.h"
#include "pcube/parallel.h"
#include "pcube/render.h"

namespace pcube {
namespace {

struct Dataset {
  const char* file;
  std::array<std::int64_t, 3> dims;
  SampleType type;
  std::array<double, 3> spacing;
  double iso;
  Vec3 dir, up;
};

void PrintTo(const Dataset& d, std::ostream* os) { *os << d.file; }

std::string DataDir() {
  const char* env = std::getenv("PCUBE_DATA");
  return env ? env : PCUBE_DEFAULT_DATA;
}

class SharedData : public ::testing::TestWithParam<Dataset> {};

TEST_P(SharedData, ReadsAndRendersItsScene) {
  const Dataset& d = GetParam();
  const std::string path = DataDir() + "/" + d.file;
  auto volume = ReadVolumeFile(path);
  if (!volume.ok() && volume.status().message().find("file not found") != std::string::npos) {
    GTEST_SKIP() << "real dataset not found: " << path << " (set PCUBE_DATA to its folder)";
  }
  ASSERT_TRUE(volume.ok()) << volume.status().message();
  EXPECT_EQ(volume->dims(), d.dims);
  EXPECT_EQ(volume->type(), d.type);
  EXPECT_EQ(volume->spacing(), d.spacing);
  Renderer renderer(volume.value());
  RenderOptions o;
  o.iso = d.iso;
  o.camera.dir = d.dir;
  o.camera.up = d.up;
  o.camera.width = o.camera.height = 128;
  auto executor = MakeTileExecutor(0);
  auto frame = renderer.Render(o, *executor);
  ASSERT_TRUE(frame.ok()) << frame.status().message();
  EXPECT_GT(frame->stats.relevant_rays, 128 * 128 / 20);
  // Hits lie on the isosurface within the quantized path's error (a few hundredths of a voxel
  // times the local gradient): check the field against iso relative to the data's range.
  const VolumeStats s = ComputeStats(volume.value());
  int checked = 0, close = 0;
  for (std::size_t p = 0; p < frame->hit.size(); p += 7) {
    if (!frame->hit[p]) continue;
    const float* x = &frame->position[3 * p];
    const double h = EvaluateFieldDirect(volume.value(), Filter::kQuadratic, x[0], x[1], x[2]);
    ++checked;
    close += std::fabs(h - d.iso) < 0.02 * (s.max - s.min);
  }
  EXPECT_GT(checked, 50);
  EXPECT_GE(close, checked * 95 / 100);
}

INSTANTIATE_TEST_SUITE_P(
    Volumes, SharedData,
    ::testing::Values(
        Dataset{"unc-cthead/unc-cthead.nrrd", {256, 256, 99}, SampleType::kUInt16, {1, 1, 2}, 500, {0, 1, 0}, {0, 0, -1}},
        Dataset{"unc-cthead-paperlike/unc-cthead-paperlike.nrrd", {256, 256, 197}, SampleType::kUInt8, {1, 1, 1}, 40, {0, 1, 0}, {0, 0, -1}},
        Dataset{"unc-mrbrain/unc-mrbrain.nrrd", {256, 256, 109}, SampleType::kUInt16, {1, 1, 2}, 1400, {1, 0, 0}, {0, -1, 0}},
        Dataset{"vtkjs-lidc2/vtkjs-lidc2.nrrd", {256, 256, 133}, SampleType::kUInt8, {1.40625, 1.40625, 2.5}, 60, {0, 1, 0}, {0, 0, -1}},
        Dataset{"vtk-headsq/vtk-headsq.nrrd", {64, 64, 93}, SampleType::kInt16, {3.2, 3.2, 1.5}, 1000, {0, 1, 0}, {0, 0, 1}},
        Dataset{"volpack-brainsmall/volpack-brainsmall.nrrd", {128, 128, 84}, SampleType::kUInt8, {2, 2, 2.6}, 40, {1, 0, 0}, {0, -1, 0}}),
    [](const ::testing::TestParamInfo<Dataset>& param) {
      std::string n = param.param.file;
      n = n.substr(0, n.find('/'));
      for (char& c : n) if (c == '-') c = '_';
      return n;
    });

}  // namespace
}  // namespace pcube
