// The command line as an object (tools/pcube/command_line.h): each CommandLine owns the options
// its parse fills, so one made or parsed later changes nothing in another.
#include <gtest/gtest.h>

#include "command_line.h"

namespace pcube::cli {
namespace {

TEST(CommandLine, EachParseKeepsItsOwnOptions) {
  auto a = MakeCommandLine();
  const char* args_a[] = {"pcube", "render", "ml:9", "--leaf", "2", "--filter", "trilinear", "--no-occlusion"};
  ASSERT_FALSE(ParseCommandLine(*a, 8, args_a).has_value());
  auto b = MakeCommandLine();  // made after a's parse
  const char* args_b[] = {"pcube", "verify", "ml:9", "--rays", "quantized"};
  ASSERT_FALSE(ParseCommandLine(*b, 5, args_b).has_value());

  RenderSetup sa, sb;
  ASSERT_TRUE(ParseRenderOptions(a->render_in, a->render_flags, *a->render, &sa).ok());
  ASSERT_TRUE(ParseRenderOptions(b->verify_in, b->verify_flags, *b->verify, &sb).ok());
  EXPECT_EQ(sa.options.leaf_edge, 2);
  EXPECT_EQ(sa.options.filter, Filter::kTrilinear);
  EXPECT_FALSE(sa.options.experimental.occlusion);
  EXPECT_EQ(sa.options.rays, RayMode::kExact);
  EXPECT_EQ(sb.options.leaf_edge, 4);  // the default
  EXPECT_EQ(sb.options.filter, Filter::kQuadratic);
  EXPECT_TRUE(sb.options.experimental.occlusion);
  EXPECT_EQ(sb.options.rays, RayMode::kQuantized);
  // verify's options are its own: render's flags in b were never touched.
  EXPECT_EQ(b->render_flags.rays, "exact");
}

}  // namespace
}  // namespace pcube::cli
