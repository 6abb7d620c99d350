// The pcube program run as a user would (std::system, output captured): the fixture of the CLI
// tests, each in a fresh folder.
#pragma once

#include <gtest/gtest.h>
#include <grp.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "test_util.h"

namespace pcube {

struct CliRun {
  int code;
  std::string out, err;
};

inline std::string Slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

namespace fs = std::filesystem;

class CliTest : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = test::TempDir(::testing::UnitTest::GetInstance()->current_test_info()->name()); }
  void TearDown() override { fs::remove_all(dir_); }
  std::string Path(const std::string& name) const { return dir_ + "/" + name; }
  CliRun Pcube(const std::string& args) const {
    const std::string cmd = std::string(PCUBE_CLI) + " " + args + " >" + Path("stdout") + " 2>" + Path("stderr");
    const int status = std::system(cmd.c_str());
    return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, Slurp(Path("stdout")), Slurp(Path("stderr"))};
  }
  // Runs pcube as an unprivileged user, so that permissions apply: as root (CI), in a forked
  // child that drops every privilege before exec, running as `nobody` (65534) — after handing
  // it the folder and everything in it (hand_over), or only the captured streams; otherwise as
  // Pcube does. Fails the test if the privileges cannot be dropped.
  CliRun PcubeUnprivileged(const std::string& args, bool hand_over = true) const {
    if (::geteuid() != 0) return Pcube(args);
    constexpr uid_t kNobody = 65534;
    if (hand_over) {
      for (const auto& e : fs::recursive_directory_iterator(dir_)) {
        if (::lchown(e.path().c_str(), kNobody, kNobody) != 0) ADD_FAILURE() << "chown " << e.path();
      }
      if (::chown(dir_.c_str(), kNobody, kNobody) != 0) ADD_FAILURE() << "chown " << dir_;
    }
    for (const char* stream : {"stdout", "stderr"}) {
      std::ofstream(Path(stream)).close();
      if (::chown(Path(stream).c_str(), kNobody, kNobody) != 0) ADD_FAILURE() << "chown " << stream;
    }
    // The build folder may be closed to other users (a checkout under /root): then a copy of
    // the program in the test's own folder runs instead (it links only system libraries).
    int code = RunAsNobody(PCUBE_CLI, args);
    if (code == kNotExecutable) {
      const std::string copy = Path(".pcube-unprivileged");
      fs::copy_file(PCUBE_CLI, copy, fs::copy_options::overwrite_existing);
      fs::permissions(copy, fs::perms::owner_all | fs::perms::group_read | fs::perms::group_exec | fs::perms::others_read |
                                fs::perms::others_exec);
      code = RunAsNobody(copy, args);
      fs::remove(copy);
    }
    EXPECT_NE(code, kNotExecutable) << "the program cannot be run as an unprivileged user";
    EXPECT_NE(code, kCannotDrop) << "could not drop root's privileges";
    return {code, Slurp(Path("stdout")), Slurp(Path("stderr"))};
  }
  static constexpr int kCannotDrop = 126, kNotExecutable = 125;
  // Forks; the child drops to nobody and runs `program args` with the streams captured.
  int RunAsNobody(const std::string& program, const std::string& args) const {
    constexpr uid_t kNobody = 65534;
    const std::string cmd = program + " " + args + " >" + Path("stdout") + " 2>" + Path("stderr");
    const pid_t child = ::fork();
    if (child == 0) {
      if (::setgroups(0, nullptr) != 0 || ::setgid(kNobody) != 0 || ::setuid(kNobody) != 0 || ::geteuid() == 0) _exit(kCannotDrop);
      if (::access(program.c_str(), X_OK) != 0) _exit(kNotExecutable);
      ::execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
      _exit(127);
    }
    int status = 0;
    if (child < 0 || ::waitpid(child, &status, 0) != child) ADD_FAILURE() << "fork/wait failed";
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }
  // Files in the folder besides the captured streams.
  std::vector<std::string> Outputs() const {
    std::vector<std::string> names;
    for (const auto& e : fs::directory_iterator(dir_)) {
      const std::string n = e.path().filename().string();
      if (n != "stdout" && n != "stderr") names.push_back(n);
    }
    std::sort(names.begin(), names.end());
    return names;
  }
  std::string dir_;
};

}  // namespace pcube
