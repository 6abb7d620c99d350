// The pcube program's command line as an object: built, parsed and run by main(), and parsed
// (without running) by the command-line fuzzer (tests/fuzz). One instance per parse, so nothing
// a previous parse set leaks into the next.
#pragma once

#include <memory>
#include <optional>
#include <string>

#include "cli.h"

namespace pcube::cli {

// Each subcommand's options live in their own structs, bound by MakeCommandLine.
struct CommandLine {
  CLI::App app{"pcube: isosurfaces of volume data with parametric cubes (Mora, Jessel, Caubet 2001)"};
  InputOptions render_in, verify_in, info_in, view_in;
  RenderFlags render_flags, verify_flags, view_flags;
  VerifyFlags verify_only;
  ViewFlags view_only;
  InfoFlags info_flags;
  CLI::App* render = nullptr;
  CLI::App* verify = nullptr;
  CLI::App* info = nullptr;
  CLI::App* view = nullptr;
};

// The subcommands render, verify, info and view with all their options at their defaults.
// `experimental`: list the ExperimentalOptions switches in the help (--help-all).
std::unique_ptr<CommandLine> MakeCommandLine(bool experimental = false);
// Parses argv. Returns an exit code when the program should stop here (help printed: 0; bad
// usage, message on stderr: 2), nothing when a subcommand is ready to run. --help-all is
// --help with the experimental switches listed.
std::optional<int> ParseCommandLine(CommandLine& cl, int argc, const char* const* argv);
// Whether argv asks for --help-all (main() then makes the command line with `experimental`).
bool WantsHelpAll(int argc, const char* const* argv);
// Runs the parsed subcommand; internal errors become exit code 1 with a message.
int RunCommandLine(CommandLine& cl);

}  // namespace pcube::cli
