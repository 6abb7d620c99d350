// Render options given as (option, text) pairs instead of an argv — the Python module's keyword
// arguments, the viewer's request parameters — parsed by the render subcommand's own CLI11
// options and ParseRenderOptions, so that every default, check and message is the program's.
#pragma once

#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "cli.h"

namespace pcube::cli {

struct CommandLine;
using OptionPairs = std::vector<std::pair<std::string, std::string>>;  // {"--zoom", "2"}, {"--prefilter", ""}

class RenderOptionList {
 public:
  RenderOptionList();
  ~RenderOptionList();
  RenderOptionList(const RenderOptionList&) = delete;
  RenderOptionList& operator=(const RenderOptionList&) = delete;

  // Whether `option` ("--zoom") is one of `pcube render`'s (a flag: `*flag` set).
  bool Has(const std::string& option, bool* flag = nullptr) const;
  // Parses `options` in order (a flag's text is ignored; an option given twice keeps the last,
  // --clip-plane each) into *setup as ParseRenderOptions does, without reading the input.
  // `setup`'s kernels are kept when the kernel name is unchanged.
  Status Parse(const OptionPairs& options, RenderSetup* setup);

 private:
  std::unique_ptr<CommandLine> cl_;  // made once: building the hundred-odd options costs more than a parse
  std::map<std::string, CLI::Option*> options_;
};

}  // namespace pcube::cli
