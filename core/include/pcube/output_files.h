// Output files that cannot destroy what the user has. An output is resolved and checked before
// anything is rendered (ResolveOutput: a regular file or a new name in an existing, writable
// folder; never a device, FIFO, socket, folder or dangling link; never the input or another
// output, CheckOutputsDistinct), and all outputs of a run are written together
// (WriteOutputsTogether): each to a fresh temporary file beside its target, created with
// O_CREAT|O_EXCL (so no link is followed), and renamed into place only once every one is
// complete. A failure or a signal (InstallOutputSignalCleanup) removes the temporary files and
// leaves every target as it was.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "pcube/status.h"

namespace pcube {

struct OutputTarget {
  std::string option;    // the option that names it ("--out"), for messages
  std::string path;      // as given
  std::string resolved;  // absolute, without links, "." or "..": the file that is replaced or created
  bool exists = false;   // resolved names an existing regular file (then dev and ino identify it)
  std::uint64_t dev = 0, ino = 0;
};

// Resolves and checks `path` for writing. Messages name the option and the path.
Result<OutputTarget> ResolveOutput(const std::string& option, const std::string& path);
// Fails when two outputs are one file (by resolved name, or by device and inode: hard links), or
// an output is one of `inputs` (the volume's source files).
Status CheckOutputsDistinct(const std::vector<OutputTarget>& outputs, const std::vector<std::string>& inputs);

struct OutputContent {
  const OutputTarget* target;
  const std::vector<std::uint8_t>* bytes;
};
// Writes every output or none (see above). A target replaced keeps its permission bits; a new
// one gets 0666 less the umask.
Status WriteOutputsTogether(const std::vector<OutputContent>& outputs);

// SIGINT, SIGTERM, SIGHUP and SIGQUIT remove the temporary files of a write in progress, then
// end the process as the signal would have. Idempotent; for programs (the pcube CLI). Signals
// the process was started ignoring stay ignored.
void InstallOutputSignalCleanup();

}  // namespace pcube
