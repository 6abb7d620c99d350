// `pcube view`: loads the volume once, then serves the viewer (view_server.h) on a local port
// until SIGINT or SIGTERM, which stop it cleanly: the signals are blocked in every thread and
// taken by one waiting thread, which stops the server.
#include <pthread.h>

#include <atomic>
#include <csignal>
#include <cstdio>
#include <thread>

#include "cli.h"
#include "frame_request.h"
#include "view_server.h"

namespace pcube::cli {

int RunView(const InputOptions& in, const RenderFlags& flags, const ViewFlags& view, const CLI::App& app) {
  auto fail = [](const std::string& message) {
    std::fprintf(stderr, "pcube view: %s\n", message.c_str());
    return kExitBadInput;
  };
  for (const char* option : {"--out", "--aov", "--stats", "--frames"})
    if (app.count(option) > 0)
      return fail(std::string(option) +
                  ": pcube view shows its frames in the page (save the image there, or copy its pcube render command)");
  if (view.port < 0 || view.port > 65535) return fail("--port " + std::to_string(view.port) + ": must be between 0 and 65535");
  if (view.host.empty()) return fail("--host: empty (give an address, e.g. 127.0.0.1)");
  // Every option checked as render checks it (--prefilter with its filter among them), then the
  // samples read as they are: the page switches to the prefiltered coefficients on request.
  RenderSetup setup;
  if (Status s = ParseRenderOptions(in, flags, app, &setup); !s.ok()) return fail(s.message());
  RenderFlags read = flags;
  read.prefilter = false;
  if (Status s = BuildRenderSetup(in, read, app, 1, &setup); !s.ok()) return fail(s.message());

  view::ViewScene scene;
  scene.volume = std::move(setup.volume);
  scene.input = in.input;
  scene.prefiltered = flags.prefilter;
  scene.iso_source = setup.iso_source;
  scene.memory_limit = setup.memory_limit;
  // The render options as typed, in their order; the isovalue as resolved, so that every
  // frame's command line says it.
  for (const CLI::Option* o : app.get_options()) {
    if (o->count() == 0 || o->get_lnames().empty()) continue;
    const std::string name = "--" + o->get_lnames().front();
    if (name == "--port" || name == "--host" || name == "--prefilter" || name == "--iso" || name == "--help") continue;
    if (o->get_expected_min() == 0) {
      scene.options.emplace_back(name, "");
      continue;
    }
    for (const std::string& r : o->results()) scene.options.emplace_back(name, r);
  }
  scene.options.insert(scene.options.begin(), {"--iso", view::ShortestNumber(setup.options.iso)});

  // Blocked before any thread starts, so that every thread inherits the mask.
  sigset_t stop_signals;
  sigemptyset(&stop_signals);
  sigaddset(&stop_signals, SIGINT);
  sigaddset(&stop_signals, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &stop_signals, nullptr);

  view::ViewServer server(std::move(scene));
  auto port = server.Bind(view.host, view.port);
  if (!port.ok()) return fail(port.status().message());
  if (!view::IsLoopbackHost(view.host)) {
    std::fprintf(stderr,
                 "pcube view: warning: listening on %s: anyone who can reach this address sees the volume and can make this "
                 "machine render (no password, no encryption)\n",
                 view.host.c_str());
  }
  const bool v6 = view.host.find(':') != std::string::npos && view.host.front() != '[';
  std::printf("pcube view: %s on http://%s%s%s:%d/ (Ctrl-C stops)\n", in.input.c_str(), v6 ? "[" : "", view.host.c_str(),
              v6 ? "]" : "", port.value());
  std::fflush(stdout);

  std::atomic<bool> signalled{false};
  std::thread waiter([&] {
    int signal = 0;
    sigwait(&stop_signals, &signal);
    signalled = true;
    server.Stop();
  });
  server.Serve();
  if (!signalled) pthread_kill(waiter.native_handle(), SIGTERM);  // Serve ended by itself: release the waiter
  waiter.join();
  std::printf("pcube view: stopped\n");
  return kExitOk;
}

}  // namespace pcube::cli
