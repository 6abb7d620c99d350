// `pcube view`'s HTTP server (cpp-httplib): the page (page/, compiled into the program), the
// volume's description (GET /api/info) and its frames (GET /api/frame?…, PNG), rendered on
// request with the command line's render options and the request's parameters
// (frame_request.h). It serves the one volume it was given and never a path from a request;
// frames are rendered one at a time, in the order the requests arrive, by any number of pages.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "option_list.h"
#include "pcube/status.h"
#include "pcube/volume.h"

namespace pcube::view {

// What the server shows: the volume as read, and the command line that named it.
struct ViewScene {
  Volume volume;                   // the samples (the prefiltered coefficients are made on first use)
  std::string input;               // INPUT as typed: the equivalent command lines name it
  cli::OptionPairs options;        // the render options as typed, with the isovalue resolved, no --prefilter
  bool prefiltered = false;        // --prefilter: the page starts on the prefiltered filter
  std::string iso_source;          // "given", "Otsu threshold; set --iso", ...
  std::uint64_t memory_limit = 0;  // --max-memory: each frame is held to it
};

class ViewServer {
 public:
  explicit ViewServer(ViewScene scene);
  ~ViewServer();
  ViewServer(const ViewServer&) = delete;
  ViewServer& operator=(const ViewServer&) = delete;

  // Listens on host:port (port 0: a free port, which is returned). `loopback`: accept only
  // requests whose Host header names a loopback address (no DNS rebinding), as for 127.0.0.1.
  Result<int> Bind(const std::string& host, int port);
  // Serves until Stop() (from any thread, or before Serve).
  void Serve();
  void Stop();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Whether `host` is a loopback address (127.0.0.0/8, ::1, localhost).
bool IsLoopbackHost(const std::string& host);

}  // namespace pcube::view
