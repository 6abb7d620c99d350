// Building, parsing and dispatching the pcube command line (see command_line.h).
#include "command_line.h"

#include <cstdio>
#include <exception>
#include <new>
#include <string_view>

namespace pcube::cli {

std::unique_ptr<CommandLine> MakeCommandLine(bool experimental) {
  auto cl = std::make_unique<CommandLine>();
  CLI::App& app = cl->app;
  app.require_subcommand(1);
  // --help-all: main() has made this command line with `experimental`; here it is --help.
  app.set_help_all_flag("--help-all", "help, with the experimental switches that measure a skip");
  cl->render = app.add_subcommand("render", "render an isosurface");
  cl->render_in.Add(cl->render);
  AddRenderOptions(cl->render, &cl->render_flags, experimental);
  cl->verify = app.add_subcommand("verify", "render with the scalar reference and a SIMD kernel (--kernel) and compare");
  cl->verify_in.Add(cl->verify);
  AddRenderOptions(cl->verify, &cl->verify_flags, experimental);
  cl->verify->add_option("--against", cl->verify_only.against, "reference kernel")->capture_default_str();
  cl->verify
      ->add_option("--tolerance", cl->verify_only.position_tolerance,
                   "hit positions farther apart than this (voxels) count as differing")
      ->capture_default_str();
  cl->info = app.add_subcommand("info", "describe a volume");
  cl->info_in.Add(cl->info);
  cl->info->add_flag("--targets", cl->info_flags.targets, "list the compiled and supported kernels");
  cl->view = app.add_subcommand("view", "explore a volume in the browser: a local HTTP server and its page (Ctrl-C stops it)");
  cl->view_in.Add(cl->view);
  AddRenderOptions(cl->view, &cl->view_flags, experimental);
  cl->view->add_option("--port", cl->view_only.port, "TCP port to listen on (0: any free port)")->capture_default_str();
  cl->view->add_option("--host", cl->view_only.host, "address to listen on (anything but loopback: reachable by others)")
      ->capture_default_str();
  return cl;
}

std::optional<int> ParseCommandLine(CommandLine& cl, int argc, const char* const* argv) {
  if (argc > 1 && argv[1][0] != '-') {
    const std::string command = argv[1];
    if (command != "render" && command != "info" && command != "verify" && command != "view") {
      std::fprintf(stderr, "pcube: unknown command '%s' (choose render, verify, info or view; see 'pcube --help')\n", argv[1]);
      return kExitBadInput;
    }
  }
  try {
    cl.app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return cl.app.exit(e);  // --help
    std::fprintf(stderr, "pcube: %s\n(run 'pcube --help' or 'pcube render --help')\n", e.what());
    return kExitBadInput;
  }
  return std::nullopt;
}

bool WantsHelpAll(int argc, const char* const* argv) {
  for (int i = 1; i < argc; ++i)
    if (std::string_view(argv[i]) == "--help-all") return true;
  return false;
}

int RunCommandLine(CommandLine& cl) {
  try {
    if (cl.render->parsed()) return RunRender(cl.render_in, cl.render_flags, *cl.render);
    if (cl.verify->parsed()) return RunVerify(cl.verify_in, cl.verify_flags, cl.verify_only, *cl.verify);
    if (cl.view->parsed()) return RunView(cl.view_in, cl.view_flags, cl.view_only, *cl.view);
    return RunInfo(cl.info_in, cl.info_flags);
  } catch (const std::bad_alloc&) {
    // The memory limit (--max-memory) is checked before anything large is allocated; this is
    // what is left: the system refused less than the limit allows.
    std::fprintf(stderr,
                 "pcube: out of memory: the system refused an allocation below the --max-memory limit "
                 "(lower --size or --max-memory); no output was written\n");
    return kExitBadInput;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "pcube: internal error: %s\n", e.what());
    return kExitFailure;
  }
}

}  // namespace pcube::cli
