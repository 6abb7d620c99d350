// The real scanned volumes in ../shared/data (when present): each reads with the dimensions,
// type and spacing its README states, and renders its scene with hits on the isosurface.
// Missing data is reported as a skipped test that says which file was not found.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>
#include <cstdlib>
#include <string>

#include "pcube/io.h"
#include "pcube/parallel.h"
#include "pcube/kernel_registry.h"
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
  auto frame = renderer.Render(o, KernelsNamed("auto"), *executor);
  ASSERT_TRUE(frame.ok()) << frame.status().message();
  EXPECT_GT(frame->stats.relevant_rays, 128 * 128 / 20);
  // Each crossing (caps excluded) lies on the isosurface: its distance to it, |h − iso| / |∇h|
  // with h re-evaluated by eq. (1a) and ∇h by central differences, is what the sampled roots'
  // linear refinement (eq. 4) leaves — a few thousandths of a voxel at most.
  std::vector<double> distance;
  for (std::size_t p = 0; p < frame->hit.size(); p += 5) {
    if (frame->hit[p] != 1) continue;
    const float* x = &frame->position[3 * p];
    const double h = EvaluateFieldDirect(volume.value(), Filter::kQuadratic, x[0], x[1], x[2]);
    double g2 = 0;
    for (int a = 0; a < 3; ++a) {
      double lo[3] = {x[0], x[1], x[2]}, hi[3] = {x[0], x[1], x[2]};
      lo[a] -= 1e-3, hi[a] += 1e-3;
      const double g = (EvaluateFieldDirect(volume.value(), Filter::kQuadratic, hi[0], hi[1], hi[2]) -
                        EvaluateFieldDirect(volume.value(), Filter::kQuadratic, lo[0], lo[1], lo[2])) /
                       2e-3;
      g2 += g * g;
    }
    distance.push_back(std::fabs(h - d.iso) / std::max(std::sqrt(g2), 1e-12));
  }
  ASSERT_GT(distance.size(), 200u);
  std::sort(distance.begin(), distance.end());
  const double median = distance[distance.size() / 2], p99 = distance[distance.size() * 99 / 100];
  std::printf("%s: %zu hits, distance median %.2e p99 %.2e max %.2e\n", d.file, distance.size(), median, p99, distance.back());
  EXPECT_LT(median, 1e-3);
  EXPECT_LT(p99, 1e-2);
  EXPECT_LT(distance.back(), 0.05);
}

INSTANTIATE_TEST_SUITE_P(
    Volumes, SharedData,
    ::testing::Values(
        Dataset{"unc-cthead/unc-cthead.nrrd", {256, 256, 99}, SampleType::kUInt16, {1, 1, 2}, 500, {0, 1, 0}, {0, 0, -1}},
        Dataset{"unc-cthead-paperlike/unc-cthead-paperlike.nrrd",
                {256, 256, 197},
                SampleType::kUInt8,
                {1, 1, 1},
                40,
                {0, 1, 0},
                {0, 0, -1}},
        Dataset{"unc-mrbrain/unc-mrbrain.nrrd", {256, 256, 109}, SampleType::kUInt16, {1, 1, 2}, 1400, {1, 0, 0}, {0, -1, 0}},
        Dataset{
            "vtkjs-lidc2/vtkjs-lidc2.nrrd", {256, 256, 133}, SampleType::kUInt8, {1.40625, 1.40625, 2.5}, 60, {0, 1, 0}, {0, 0, -1}},
        Dataset{"vtk-headsq/vtk-headsq.nrrd", {64, 64, 93}, SampleType::kInt16, {3.2, 3.2, 1.5}, 1000, {0, 1, 0}, {0, 0, 1}},
        Dataset{
            "volpack-brainsmall/volpack-brainsmall.nrrd", {128, 128, 84}, SampleType::kUInt8, {2, 2, 2.6}, 40, {1, 0, 0}, {0, -1, 0}}),
    [](const ::testing::TestParamInfo<Dataset>& param) {
      std::string n = param.param.file;
      n = n.substr(0, n.find('/'));
      for (char& c : n)
        if (c == '-') c = '_';
      return n;
    });

}  // namespace
}  // namespace pcube
