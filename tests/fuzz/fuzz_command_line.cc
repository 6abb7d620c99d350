// Fuzz target of the pcube command line (fuzz_targets.h): any argv either parses into options
// that ValidateOptions accepts or is refused with exit code 2 — never a crash or an exception
// that escapes. Nothing is loaded or rendered: the readers have their own targets.
#include <cstdlib>
#include <string>
#include <vector>

#include "command_line.h"
#include "pcube/render.h"
#include "fuzz_targets.h"

namespace pcube::fuzz {

int FuzzCommandLine(const std::uint8_t* data, std::size_t size) {
  std::vector<std::string> args{"pcube"};
  std::string current;
  for (std::size_t i = 0; i < size && args.size() < 64; ++i) {
    const char ch = static_cast<char>(data[i]);
    if (ch == '\n') {
      args.push_back(current);
      current.clear();
    } else {
      current += ch;
    }
  }
  if (!current.empty()) args.push_back(current);
  // --help prints and --version does not exist; keep the fuzzer from spending its time there.
  for (const std::string& a : args)
    if (a == "-h" || a == "--help" || a.rfind("--help", 0) == 0) return 0;
  std::vector<const char*> argv;
  for (const std::string& a : args) argv.push_back(a.c_str());

  auto cl = cli::MakeCommandLine();
  const auto code = cli::ParseCommandLine(*cl, static_cast<int>(argv.size()), argv.data());
  if (code) {
    if (*code != cli::kExitBadInput && *code != cli::kExitOk) std::abort();
    return 0;
  }
  // Options that parse must be options the renderer accepts; a refusal must say why, naming
  // an option or the input.
  auto check = [](const cli::InputOptions& in, const cli::RenderFlags& flags, CLI::App& app) {
    cli::RenderSetup setup;
    const Status s = cli::ParseRenderOptions(in, flags, app, &setup);
    if (s.ok()) {
      if (!ValidateOptions(setup.options).ok()) std::abort();
    } else if (s.message().empty()) {
      std::abort();
    }
  };
  if (cl->render->parsed()) check(cl->render_in, cl->render_flags, *cl->render);
  if (cl->verify->parsed()) check(cl->verify_in, cl->verify_flags, *cl->verify);
  return 0;
}

}  // namespace pcube::fuzz
