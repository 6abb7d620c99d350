// pcube: command-line front end. `pcube render`, `pcube verify`, `pcube info`; see README.md.
#include "command_line.h"

int main(int argc, char** argv) {
  using namespace pcube::cli;
  auto cl = MakeCommandLine();
  if (const auto code = ParseCommandLine(*cl, argc, argv)) return *code;
  return RunCommandLine(*cl);
}
