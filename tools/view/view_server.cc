// ViewServer (view_server.h).
#include "view_server.h"

#include <httplib.h>
#include <nlohmann/json.hpp>

#include <atomic>
#include <chrono>
#include <map>
#include <mutex>
#include <thread>

#include "cli.h"
#include "frame_request.h"
#include "pcube/io.h"
#include "pcube/parallel.h"
#include "pcube/prefilter.h"
#include "pcube/render.h"
#include "view_page.h"

namespace pcube::view {
namespace {

int Cores() { return static_cast<int>(std::max(1u, std::thread::hardware_concurrency())); }

}  // namespace

bool IsLoopbackHost(const std::string& host) {
  return host == "localhost" || host == "::1" || host == "[::1]" || host.rfind("127.", 0) == 0;
}

struct ViewServer::Impl {
  explicit Impl(ViewScene s)
      : scene(std::move(s)),
        samples(std::make_shared<const Volume>(std::move(scene.volume))),
        sample_renderer(std::make_unique<Renderer>(*samples)) {}

  ViewScene scene;
  std::shared_ptr<const Volume> samples, coefficients;  // coefficients: made on the first prefiltered frame
  std::unique_ptr<Renderer> sample_renderer, coefficient_renderer;
  std::map<int, std::unique_ptr<TileExecutor>> executors;  // one per thread count: an arena per frame would cost each
  cli::RenderOptionList option_list;
  cli::RenderSetup setup;  // the last frame's, whose kernels the next reuses
  pcube::Frame frame;
  std::mutex mutex;  // one frame at a time
  httplib::Server http;
  int port = 0;
  bool loopback = true;
  std::string info;  // GET /api/info
  std::atomic<bool> stop_requested{false}, serving{false};

  Status Describe();
  void ServeFrame(const httplib::Request& req, httplib::Response& res);
  bool HostAllowed(const httplib::Request& req) const;
};

Status ViewServer::Impl::Describe() {
  cli::RenderSetup base;
  PCUBE_RETURN_IF_ERROR(option_list.Parse(scene.options, &base));
  const RenderOptions& o = base.options;
  const VolumeStats stats = ComputeStats(*samples);
  const auto& d = samples->dims();
  nlohmann::json j;
  j["input"] = samples->name();
  j["dims"] = {d[0], d[1], d[2]};
  j["spacing"] = samples->spacing();
  j["type"] = SampleTypeName(samples->type());
  j["integer_samples"] = samples->type() != SampleType::kFloat32;
  j["min"] = stats.min;
  j["max"] = stats.max;
  j["histogram"] = stats.histogram;
  j["iso_source"] = scene.iso_source;
  j["cores"] = Cores();
  j["max_size"] = kMaxImageSide;
  j["preview_divisor"] = kPreviewDivisor;
  j["start"] = {{"iso", o.iso},
                {"azimuth", o.camera.azimuth_deg},
                {"elevation", o.camera.elevation_deg},
                {"zoom", o.camera.zoom},
                {"fov", o.camera.fov_deg},
                {"width", o.camera.width},
                {"height", o.camera.height},
                {"filter", scene.prefiltered ? "prefiltered" : std::string(FilterName(o.filter))},
                {"roots", RootsName(o.roots)},
                {"camera", CameraKindName(o.camera.kind)},
                {"threads", base.threads}};
  info = j.dump(-1, ' ', true, nlohmann::json::error_handler_t::replace);
  return Status();
}

bool ViewServer::Impl::HostAllowed(const httplib::Request& req) const {
  if (!loopback) return true;
  const std::string host = req.get_header_value("Host");
  const std::string p = ":" + std::to_string(port);
  for (const char* name : {"127.0.0.1", "localhost", "[::1]"})
    if (host == std::string(name) + p) return true;
  return false;
}

void ViewServer::Impl::ServeFrame(const httplib::Request& req, httplib::Response& res) {
  auto bad = [&](const std::string& message) {
    res.status = 400;
    res.set_content(message, "text/plain; charset=utf-8");
  };
  const std::vector<std::pair<std::string, std::string>> query(req.params.begin(), req.params.end());
  std::lock_guard<std::mutex> lock(mutex);
  auto request = ParseFrameRequest(query, scene.options, scene.input, scene.prefiltered, Cores(), option_list);
  if (!request.ok()) return bad(request.status().message());
  Status s = option_list.Parse(request->options, &setup);
  if (!s.ok()) return bad(s.message());
  if (request->prefiltered && !coefficients) {
    cli::RenderSetup prefilter;
    prefilter.volume = cli::ViewOf(samples);
    if (!(s = cli::PrefilterSetupVolume(&prefilter)).ok()) return bad(s.message());
    coefficients = std::make_shared<const Volume>(std::move(prefilter.volume));
    coefficient_renderer = std::make_unique<Renderer>(*coefficients);
  }
  setup.volume = cli::ViewOf(request->prefiltered ? coefficients : samples);
  setup.prefilter = false;  // the coefficients exist: nothing more to hold to the limit for them
  setup.memory_limit = scene.memory_limit;
  if (!(s = cli::CheckRunMemory(setup, 1)).ok()) return bad(s.message());
  Renderer& renderer = request->prefiltered ? *coefficient_renderer : *sample_renderer;
  renderer.BuildAcceleration(setup.options.filter, setup.options.leaf_edge, &setup.kernels);
  auto& executor = executors[setup.threads];
  if (!executor) executor = MakeTileExecutor(setup.threads);
  if (!(s = renderer.Render(setup.options, setup.kernels, *executor, &frame)).ok()) return bad(s.message());
  const auto t0 = std::chrono::steady_clock::now();
  auto png = EncodePng(frame.width, frame.height, frame.rgb.data(), frame.rgb.size(), PngEncoding::kFast);
  if (!png.ok()) return bad(png.status().message());
  const double encode_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  const FrameStats& st = frame.stats;
  nlohmann::json j = {{"frame_ms", st.total_ms},
                      {"encode_ms", encode_ms},
                      {"width", frame.width},
                      {"height", frame.height},
                      {"preview", request->preview},
                      {"iso", setup.options.iso},
                      {"relevant_rays", st.relevant_rays},
                      {"ray_cube_pairs", st.ray_cube_pairs},
                      {"kernel", st.kernel},
                      {"walk", WalkName(st.walk)},
                      {"threads", st.threads},
                      {"command", request->command}};
  res.set_header("X-Pcube-Stats", j.dump(-1, ' ', true, nlohmann::json::error_handler_t::replace));
  res.set_content(reinterpret_cast<const char*>(png->data()), png->size(), "image/png");
}

ViewServer::ViewServer(ViewScene scene) : impl_(std::make_unique<Impl>(std::move(scene))) {
  Impl& m = *impl_;
  // SO_REUSEADDR only: httplib's default adds SO_REUSEPORT, with which a second server (or any
  // program of this user) could bind the same port and take part of the page's requests.
  m.http.set_socket_options([](socket_t sock) {
    int yes = 1;
    setsockopt(sock, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof yes);
  });
  m.http.set_keep_alive_timeout(2);
  m.http.set_read_timeout(5);
  m.http.set_payload_max_length(4096);  // requests are GETs: nothing to upload
  m.http.set_pre_routing_handler([&m](const httplib::Request& req, httplib::Response& res) {
    // Another site's page reaching this server through a name it resolves to 127.0.0.1 sends
    // its own name as Host: refused.
    if (m.HostAllowed(req)) return httplib::Server::HandlerResponse::Unhandled;
    res.status = 403;
    res.set_content("pcube view: Host '" + req.get_header_value("Host") + "' is not this server's loopback address",
                    "text/plain; charset=utf-8");
    return httplib::Server::HandlerResponse::Handled;
  });
  m.http.set_post_routing_handler([](const httplib::Request&, httplib::Response& res) {
    res.set_header("Cache-Control", "no-store");
    res.set_header("X-Content-Type-Options", "nosniff");
    res.set_header("Referrer-Policy", "no-referrer");
    res.set_header("Content-Security-Policy",
                   "default-src 'self'; img-src 'self' blob: data:; frame-ancestors 'none'; form-action 'none'");
  });
  m.http.set_exception_handler([](const httplib::Request&, httplib::Response& res, std::exception_ptr e) {
    std::string what = "unknown error";
    try {
      std::rethrow_exception(e);
    } catch (const std::bad_alloc&) {
      what = "out of memory (lower the image size)";
    } catch (const std::exception& x) {
      what = x.what();
    } catch (...) {
    }
    res.status = 500;
    res.set_content("pcube view: " + what, "text/plain; charset=utf-8");
  });
  for (const PageFile& f : PageFiles()) {
    m.http.Get(f.path,
               [&f](const httplib::Request&, httplib::Response& res) { res.set_content(f.content.data(), f.content.size(), f.type); });
  }
  m.http.Get("/api/info", [&m](const httplib::Request&, httplib::Response& res) { res.set_content(m.info, "application/json"); });
  m.http.Get("/api/frame", [&m](const httplib::Request& req, httplib::Response& res) { m.ServeFrame(req, res); });
}

ViewServer::~ViewServer() { Stop(); }

Result<int> ViewServer::Bind(const std::string& host, int port) {
  Impl& m = *impl_;
  PCUBE_RETURN_IF_ERROR(m.Describe());
  if (port < 0 || port > 65535) return Status::Error("--port " + std::to_string(port) + ": must be between 0 and 65535");
  const std::string address = host == "[::1]" ? "::1" : host;
  const int bound = port == 0 ? m.http.bind_to_any_port(address) : (m.http.bind_to_port(address, port) ? port : -1);
  if (bound < 0)
    return Status::Error("--host " + host + " --port " + std::to_string(port) +
                         ": cannot listen there (address in use, or not one of this machine's)");
  m.port = bound;
  m.loopback = IsLoopbackHost(host);
  return bound;
}

void ViewServer::Serve() {
  Impl& m = *impl_;
  m.serving = true;
  if (!m.stop_requested) m.http.listen_after_bind();
  m.serving = false;
}

void ViewServer::Stop() {
  // httplib's stop() acts only once the listen loop runs: a Stop that comes while Serve is
  // starting waits for it, and one before Serve makes Serve return at once.
  Impl& m = *impl_;
  m.stop_requested = true;
  while (m.serving) {
    if (m.http.is_running()) {
      m.http.stop();
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
}

}  // namespace pcube::view
