// pcube: command-line front end. `pcube render`, `pcube info`; see README.md.
#include <cstdio>
#include <exception>
#include <string>

#include "cli.h"

int main(int argc, char** argv) {
  using namespace pcube::cli;
  CLI::App app{"pcube: isosurfaces of volume data with parametric cubes (Mora, Jessel, Caubet 2001)"};
  app.require_subcommand(1);
  InputOptions render_in, info_in;
  auto* render = app.add_subcommand("render", "render an isosurface");
  render_in.Add(render);
  AddRenderOptions(render);
  InputOptions verify_in;
  std::string against = "scalar";
  auto* verify = app.add_subcommand("verify", "render with the scalar reference and a SIMD kernel (--kernel) and compare");
  verify_in.Add(verify);
  AddRenderOptions(verify);
  verify->add_option("--against", against, "reference kernel")->capture_default_str();
  auto* info = app.add_subcommand("info", "describe a volume");
  info_in.Add(info);
  bool targets = false;
  info->add_flag("--targets", targets, "list the compiled and supported kernels");
  if (argc > 1 && argv[1][0] != '-' && std::string(argv[1]) != "render" && std::string(argv[1]) != "info" &&
      std::string(argv[1]) != "verify") {
    std::fprintf(stderr, "pcube: unknown command '%s' (choose render, verify or info; see 'pcube --help')\n", argv[1]);
    return kExitBadInput;
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);  // --help
    std::fprintf(stderr, "pcube: %s\n(run 'pcube --help' or 'pcube render --help')\n", e.what());
    return kExitBadInput;
  }
  try {
    if (render->parsed()) return RunRender(render_in, render);
    if (verify->parsed()) return RunVerify(verify_in, verify, against);
    return RunInfo(info_in, targets);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "pcube: internal error: %s\n", e.what());
    return kExitFailure;
  }
}
