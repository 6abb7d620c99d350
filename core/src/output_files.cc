// Output files that cannot destroy what the user has (see pcube/output_files.h).
#include "pcube/output_files.h"

#include <fcntl.h>
#include <limits.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdlib>
#include <cstring>

namespace pcube {
namespace {

std::string Describe(const OutputTarget& t) { return t.option + " " + t.path; }

std::string RealPath(const std::string& path, int* error) {
  char buffer[PATH_MAX];
  if (::realpath(path.c_str(), buffer) == nullptr) {
    *error = errno;
    return {};
  }
  *error = 0;
  return buffer;
}

std::string FolderOf(const std::string& resolved) {
  const std::size_t slash = resolved.rfind('/');
  return slash == 0 ? "/" : resolved.substr(0, slash);
}

// Temporary files of a write in progress, for the signal handler: fixed storage, published
// slot by slot with atomics, so that the handler (which may run on any thread) reads only
// complete paths and calls nothing but unlink, signal and raise.
constexpr int kTempSlots = 16;
struct TempSlot {
  std::atomic<int> used{0};
  char path[PATH_MAX];
};
TempSlot g_temps[kTempSlots];
std::atomic<int> g_deferring{0};  // a temporary file is being created or renamed: a signal waits
std::atomic<int> g_pending_signal{0};

int RegisterTemp(const std::string& path) {
  if (path.size() >= PATH_MAX) return -1;
  for (int i = 0; i < kTempSlots; ++i) {
    int expected = 0;
    if (g_temps[i].used.compare_exchange_strong(expected, 2)) {  // 2: being filled
      std::memcpy(g_temps[i].path, path.c_str(), path.size() + 1);
      g_temps[i].used.store(1);
      return i;
    }
  }
  return -1;  // more outputs than slots: written without signal cleanup
}
void ReleaseTemp(int slot) {
  if (slot >= 0) g_temps[slot].used.store(0);
}

void RemoveTempsAndDie(int sig) {
  for (TempSlot& t : g_temps)
    if (t.used.load() == 1) ::unlink(t.path);
  ::signal(sig, SIG_DFL);
  ::raise(sig);
}

extern "C" void OnSignal(int sig) {
  if (g_deferring.load() > 0) {  // let the creation (or the renames) finish first
    g_pending_signal.store(sig);
    return;
  }
  RemoveTempsAndDie(sig);
}

// While one lives, a cleanup signal waits; at its end a waiting signal is acted on. Spans the
// steps between which a signal would leave a file behind unrecorded (create, then register) or
// the outputs half renamed.
struct DeferSignals {
  DeferSignals() { g_deferring.fetch_add(1); }
  ~DeferSignals() {
    if (g_deferring.fetch_sub(1) == 1) {
      if (const int sig = g_pending_signal.exchange(0)) RemoveTempsAndDie(sig);
    }
  }
};

constexpr int kCleanupSignals[] = {SIGINT, SIGTERM, SIGHUP, SIGQUIT};

// A fresh temporary file beside `target` (O_CREAT|O_EXCL through mkostemp: an existing name or
// link there makes it pick another name, never follow it).
int CreateTemp(const OutputTarget& target, std::string* temp_path, std::string* error) {
  const std::string folder = FolderOf(target.resolved);
  std::string base = target.resolved.substr(target.resolved.rfind('/') + 1);
  if (base.size() > 200) base.resize(200);  // room for the suffix within NAME_MAX
  std::string name = (folder == "/" ? "" : folder) + "/" + base + ".pcube-tmp-XXXXXX";
  std::vector<char> buffer(name.begin(), name.end());
  buffer.push_back('\0');
  const int fd = ::mkostemp(buffer.data(), O_CLOEXEC);
  if (fd < 0) {
    *error = Describe(target) + ": cannot create a file in folder '" + folder + "' (" + std::strerror(errno) + ")";
    return -1;
  }
  *temp_path = buffer.data();
  return fd;
}

bool WriteAll(int fd, const std::uint8_t* data, std::size_t size) {
  while (size > 0) {
    const ssize_t n = ::write(fd, data, size > (1u << 30) ? (1u << 30) : size);
    if (n < 0) {
      if (errno == EINTR) continue;
      return false;
    }
    data += n;
    size -= static_cast<std::size_t>(n);
  }
  return true;
}

}  // namespace

Result<OutputTarget> ResolveOutput(const std::string& option, const std::string& path) {
  OutputTarget t;
  t.option = option;
  t.path = path;
  const std::string who = option + " " + path;
  if (path.empty()) return Status::Error(option + ": empty path");
  if (path.find('\0') != std::string::npos) return Status::Error(option + ": the path holds a NUL byte");
  if (path.back() == '/') return Status::Error(who + ": names a folder, not a file");
  struct stat st {};
  int error = 0;
  if (::lstat(path.c_str(), &st) == 0) {
    if (S_ISLNK(st.st_mode)) {
      t.resolved = RealPath(path, &error);
      if (error == ENOENT) return Status::Error(who + ": is a symbolic link to a file that does not exist");
      if (error != 0) return Status::Error(who + ": cannot resolve the symbolic link (" + std::strerror(error) + ")");
      if (::stat(t.resolved.c_str(), &st) != 0) return Status::Error(who + ": cannot examine '" + t.resolved + "'");
    } else {
      t.resolved = RealPath(path, &error);
      if (error != 0) return Status::Error(who + ": cannot resolve the path (" + std::strerror(error) + ")");
    }
    if (S_ISDIR(st.st_mode)) return Status::Error(who + ": is a folder");
    if (!S_ISREG(st.st_mode)) {
      return Status::Error(who + ": is not a regular file (a device, FIFO or socket); pcube writes only regular files");
    }
    if (::access(t.resolved.c_str(), W_OK) != 0) return Status::Error(who + ": existing file is not writable");
    t.exists = true;
    t.dev = static_cast<std::uint64_t>(st.st_dev);
    t.ino = static_cast<std::uint64_t>(st.st_ino);
  } else if (errno == ENOENT) {
    const std::size_t slash = path.rfind('/');
    const std::string folder = slash == std::string::npos ? "." : slash == 0 ? "/" : path.substr(0, slash);
    const std::string base = slash == std::string::npos ? path : path.substr(slash + 1);
    if (base == "." || base == "..") return Status::Error(who + ": names a folder, not a file");
    const std::string real_folder = RealPath(folder, &error);
    if (error != 0) return Status::Error(who + ": folder '" + folder + "' does not exist");
    t.resolved = (real_folder == "/" ? "" : real_folder) + "/" + base;
  } else if (errno == ENOTDIR) {
    return Status::Error(who + ": a part of the path is not a folder");
  } else {
    return Status::Error(who + ": cannot examine the path (" + std::strerror(errno) + ")");
  }
  // Whether a file can be made in the folder is learnt by making one (access() says yes to root
  // on read-only mounts and in /proc): created with O_EXCL, removed at once.
  std::string temp, message;
  {
    DeferSignals defer;
    const int fd = CreateTemp(t, &temp, &message);
    if (fd < 0) return Status::Error(message);
    ::close(fd);
    ::unlink(temp.c_str());
  }
  return t;
}

Status CheckOutputsDistinct(const std::vector<OutputTarget>& outputs, const std::vector<std::string>& inputs) {
  for (std::size_t i = 0; i < outputs.size(); ++i)
    for (std::size_t j = i + 1; j < outputs.size(); ++j) {
      const OutputTarget &a = outputs[i], &b = outputs[j];
      if (a.resolved == b.resolved || (a.exists && b.exists && a.dev == b.dev && a.ino == b.ino)) {
        return Status::Error(Describe(a) + " and " + Describe(b) + " name the same file");
      }
    }
  for (const std::string& input : inputs) {
    struct stat st {};
    const bool have = ::stat(input.c_str(), &st) == 0;
    int error = 0;
    const std::string real = RealPath(input, &error);
    for (const OutputTarget& o : outputs) {
      const bool same_inode = have && o.exists && o.dev == static_cast<std::uint64_t>(st.st_dev) &&
                              o.ino == static_cast<std::uint64_t>(st.st_ino);
      if (same_inode || (error == 0 && real == o.resolved)) {
        return Status::Error(Describe(o) + ": is the input file '" + input + "'; refusing to overwrite it");
      }
    }
  }
  return Status();
}

Status WriteOutputsTogether(const std::vector<OutputContent>& outputs) {
  struct Pending {
    const OutputContent* content;
    std::string temp;
    int slot = -1;
  };
  std::vector<Pending> pending;
  pending.reserve(outputs.size());
  auto abandon = [&pending](const std::string& message) {
    for (Pending& p : pending) {
      ::unlink(p.temp.c_str());
      ReleaseTemp(p.slot);
    }
    return Status::Error(message);
  };
  const mode_t mask = ::umask(0);
  ::umask(mask);
  for (const OutputContent& o : outputs) {
    const OutputTarget& target = *o.target;
    std::string temp, message;
    int fd = -1;
    {
      DeferSignals defer;
      fd = CreateTemp(target, &temp, &message);
      if (fd >= 0) pending.push_back({&o, temp, RegisterTemp(temp)});
    }
    if (fd < 0) return abandon(message);
    struct stat st {};
    if (target.exists && ::stat(target.resolved.c_str(), &st) == 0 && S_ISREG(st.st_mode)) {
      (void)::fchown(fd, st.st_uid, st.st_gid);  // best effort: root replacing another user's file
      (void)::fchmod(fd, st.st_mode & 07777);
    } else {
      (void)::fchmod(fd, 0666 & ~mask);
    }
    const bool written = WriteAll(fd, o.bytes->data(), o.bytes->size()) && ::fsync(fd) == 0;
    const int write_errno = errno;
    if (::close(fd) != 0 || !written) {
      return abandon(Describe(target) + ": write failed (" + std::strerror(written ? errno : write_errno) + ")");
    }
  }
  // Every output is complete: check the targets once more (nothing became a folder or a device
  // meanwhile), then rename them into place with signals held back.
  for (const Pending& p : pending) {
    struct stat st {};
    const OutputTarget& target = *p.content->target;
    if (::lstat(target.resolved.c_str(), &st) == 0 && !S_ISREG(st.st_mode)) {
      return abandon(Describe(target) + ": is no longer a regular file");
    }
  }
  std::string failure;
  {
    DeferSignals defer;
    for (Pending& p : pending) {
      if (failure.empty() && ::rename(p.temp.c_str(), p.content->target->resolved.c_str()) != 0) {
        failure = Describe(*p.content->target) + ": cannot replace the file (" + std::strerror(errno) + ")";
      }
      if (!failure.empty()) ::unlink(p.temp.c_str());
      ReleaseTemp(p.slot);
    }
  }
  return failure.empty() ? Status() : Status::Error(failure);
}

void InstallOutputSignalCleanup() {
  struct sigaction action {};
  action.sa_handler = OnSignal;
  sigemptyset(&action.sa_mask);
  for (int sig : kCleanupSignals) {
    struct sigaction current {};
    // A signal the process was started ignoring (nohup, a background job) stays ignored.
    if (::sigaction(sig, nullptr, &current) == 0 && current.sa_handler == SIG_IGN) continue;
    ::sigaction(sig, &action, nullptr);
  }
}

}  // namespace pcube
