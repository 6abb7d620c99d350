// pcube_fuzz_replay TARGET PATH...: runs every file under the PATHs (folders are walked) through
// one fuzz target, so the kept corpus and every crasher found so far are regression tests in
// builds without libFuzzer. Exit 0 when all inputs pass; a failing input aborts (its name is
// printed first).
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <string>
#include <vector>

#include "fuzz_targets.h"

int main(int argc, char** argv) {
  using Target = int (*)(const std::uint8_t*, std::size_t);
  const std::map<std::string, Target> targets = {{"nrrd", pcube::fuzz::FuzzNrrd},    {"metaimage", pcube::fuzz::FuzzMetaImage},
                                                 {"raw", pcube::fuzz::FuzzRaw},      {"nifti", pcube::fuzz::FuzzNifti},
                                                 {"dicom", pcube::fuzz::FuzzDicom},  {"command_line", pcube::fuzz::FuzzCommandLine},
                                                 {"render", pcube::fuzz::FuzzRender}};
  if (argc < 3 || !targets.count(argv[1])) {
    std::fprintf(stdout, "usage: pcube_fuzz_replay nrrd|metaimage|raw|command_line PATH...\n");
    return 2;
  }
  const Target target = targets.at(argv[1]);
  std::vector<std::filesystem::path> files;
  for (int i = 2; i < argc; ++i) {
    const std::filesystem::path p(argv[i]);
    if (std::filesystem::is_directory(p)) {
      for (const auto& e : std::filesystem::recursive_directory_iterator(p))
        if (e.is_regular_file()) files.push_back(e.path());
    } else if (std::filesystem::is_regular_file(p)) {
      files.push_back(p);
    } else {
      std::fprintf(stdout, "pcube_fuzz_replay: %s: not found\n", argv[i]);
      return 2;
    }
  }
  std::sort(files.begin(), files.end());
  if (files.empty()) {
    std::fprintf(stdout, "pcube_fuzz_replay: no inputs under the given paths\n");
    return 2;
  }
  for (const auto& f : files) {
    std::ifstream in(f, std::ios::binary);
    const std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    std::fprintf(stdout, "%s\n", f.string().c_str());
    std::fflush(stdout);
    target(bytes.data(), bytes.size());
  }
  std::fprintf(stdout, "%zu inputs passed\n", files.size());
  return 0;
}
