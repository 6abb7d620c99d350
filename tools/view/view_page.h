// The viewer's page (tools/view/page/), compiled into the program by embed_page.cmake: served
// as it is, with no network access and no build step.
#pragma once

#include <string_view>
#include <vector>

namespace pcube::view {

struct PageFile {
  const char* path;  // "/", "/viewer.js", ...
  const char* type;  // its Content-Type
  std::string_view content;
};
const std::vector<PageFile>& PageFiles();

}  // namespace pcube::view
