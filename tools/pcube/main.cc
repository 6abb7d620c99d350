// pcube: command-line front end. `pcube render`, `pcube verify`, `pcube info`; see README.md.
#include "command_line.h"
#include "pcube/output_files.h"

int main(int argc, char** argv) {
  using namespace pcube::cli;
  pcube::InstallOutputSignalCleanup();  // SIGINT/SIGTERM while writing: no temporary file left
  auto cl = MakeCommandLine(WantsHelpAll(argc, argv));
  if (const auto code = ParseCommandLine(*cl, argc, argv)) return *code;
  return RunCommandLine(*cl);
}
