// core without Highway: this program links pcube_core alone (no simd/, no parallel/), so a core
// that reached for a Highway kernel, or for the registry that names them, would not link. The
// renderer takes the scalar reference kernels it is handed and finds the Marschner–Lobb surface.
#include <gtest/gtest.h>

#include "pcube/io.h"
#include "pcube/render.h"

namespace pcube {
namespace {

TEST(CoreOnly, RendersWithTheKernelsItIsHanded) {
  auto ml = MakeBuiltin("ml:17");
  ASSERT_TRUE(ml.ok());
  Renderer renderer(ml.value());
  RenderOptions options;
  options.camera.width = options.camera.height = 48;
  auto serial = MakeSerialExecutor();
  auto frame = renderer.Render(options, ScalarKernels(), *serial);
  ASSERT_TRUE(frame.ok()) << frame.status().message();
  EXPECT_EQ(frame->stats.kernel, "scalar");
  EXPECT_GT(frame->stats.relevant_rays, 300);  // 430 of the 2304 pixels hit
  // A frame whose precision has no kernel is refused with a message, not rendered.
  options.precision = Precision::kDouble;
  const Kernels float_only{ScalarKernels().f, nullptr};
  const auto refused = renderer.Render(options, float_only, *serial);
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(refused.status().message().find("--precision double"), std::string::npos);
}

}  // namespace
}  // namespace pcube
