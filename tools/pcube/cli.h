// Shared pieces of the pcube command-line program: input loading and option parsing helpers.
#pragma once

#include <CLI/CLI.hpp>

#include <array>
#include <string>

#include "pcube/io.h"
#include "pcube/render.h"
#include "pcube/volume.h"

namespace pcube::cli {

// Exit codes: 0 success, 2 bad usage or bad input, 1 anything else.
inline constexpr int kExitOk = 0, kExitFailure = 1, kExitBadInput = 2;

// Options that say how to read INPUT (a file or a built-in name).
struct InputOptions {
  std::string input = "ml";
  std::string dims, type = "uint8", endian = "little", spacing;
  bool allow_outside_data = false;
  void Add(CLI::App* app);
};
// Loads the volume or returns a Status naming the file and the problem.
Result<Volume> LoadInput(const InputOptions& o);

// "x,y,z" → three finite numbers; the option name goes into the message.
Status ParseVec3(const std::string& option, const std::string& text, std::array<double, 3>* out);
// "N" or "WxH".
Status ParseSize(const std::string& text, int* width, int* height);
// Fails when the folder of `path` does not exist or `path` is the input (never overwritten).
Status CheckOutputPath(const std::string& option, const std::string& path, const std::string& input);

// The parsed render options and the loaded volume, shared by `render` and `verify`.
struct RenderSetup {
  RenderOptions options;
  Volume volume;
  std::string iso_source;
  int threads = 0, frames = 1;
  double prefilter_ms = 0;        // --prefilter: time and memory of the coefficient volume
  std::size_t prefilter_bytes = 0;
};
// The options come from the variables AddRenderOptions bound; `app` is the parsed subcommand.
// ParseRenderOptions checks and converts them without touching the input; BuildRenderSetup
// does that, then loads the volume (and prefilters it with --prefilter).
Status ParseRenderOptions(const InputOptions& in, const CLI::App& app, RenderSetup* out);
Status BuildRenderSetup(const InputOptions& in, const CLI::App& app, RenderSetup* out);

int RunRender(const InputOptions& in, CLI::App* app);
int RunVerify(const InputOptions& in, CLI::App* app, const std::string& against);
void AddRenderOptions(CLI::App* app);
void ResetRenderOptions();  // back to the defaults before a new parse
int RunInfo(const InputOptions& in, bool targets);

}  // namespace pcube::cli
