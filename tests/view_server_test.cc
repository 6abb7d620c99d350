// `pcube view`'s HTTP API (tools/view): a server on an ephemeral loopback port, asked as the
// page asks, and its frames compared with what `pcube render` makes of the command line each
// frame reports.
#include <httplib.h>
#include <nlohmann/json.hpp>

#include <csignal>
#include <cstdio>
#include <numeric>
#include <thread>

#include "cli_fixture.h"
#include "frame_request.h"
#include "pcube/io.h"
#include "view_server.h"

namespace pcube {
namespace {

class ViewServerTest : public CliTest {
 protected:
  void SetUp() override {
    CliTest::SetUp();
    view::ViewScene scene;
    auto volume = MakeBuiltin("ml:21");
    ASSERT_TRUE(volume.ok());
    scene.volume = std::move(volume).value();
    scene.input = "ml:21";
    scene.options = {{"--iso", "0.5"}, {"--size", "64x48"}, {"--threads", "1"}};
    scene.iso_source = "given";
    scene.memory_limit = 1ull << 30;
    server_ = std::make_unique<view::ViewServer>(std::move(scene));
    auto port = server_->Bind("127.0.0.1", 0);
    ASSERT_TRUE(port.ok()) << port.status().message();
    port_ = port.value();
    serving_ = std::thread([this] { server_->Serve(); });
  }
  void TearDown() override {
    if (server_) server_->Stop();
    if (serving_.joinable()) serving_.join();
    CliTest::TearDown();
  }
  httplib::Result Get(const std::string& target) const {
    httplib::Client client("127.0.0.1", port_);
    client.set_read_timeout(60);
    return client.Get(target.c_str());
  }
  // The pixels of `png`, and of `pcube render` run with the command line a frame reported.
  std::vector<std::uint8_t> Pixels(const std::string& png, int* w, int* h) const { return test::DecodePng(png, w, h); }
  std::vector<std::uint8_t> RenderCommand(const std::string& command, int* w, int* h) const {
    const std::string prefix = "pcube render ", suffix = " --out pcube.png";
    EXPECT_EQ(command.rfind(prefix, 0), 0u) << command;
    EXPECT_EQ(command.substr(command.size() - suffix.size()), suffix) << command;
    const std::string args = command.substr(prefix.size(), command.size() - prefix.size() - suffix.size());
    const CliRun r = Pcube("render " + args + " --out " + Path("render.png"));
    EXPECT_EQ(r.code, 0) << r.err;
    return test::DecodePng(Slurp(Path("render.png")), w, h);
  }

  std::unique_ptr<view::ViewServer> server_;
  std::thread serving_;
  int port_ = 0;
};

TEST_F(ViewServerTest, AFrameIsThePictureItsCommandLineRenders) {
  for (const std::string query : {"azimuth=30&elevation=-20&zoom=1.5", "iso=0.3&filter=trilinear&roots=sampled&size=40",
                                  "filter=prefiltered&camera=perspective&azimuth=200", "preview=1&size=200x120&threads=0",
                                  "zoom=0.1&size=64", "size=12&camera=perspective"}) {
    SCOPED_TRACE(query);
    auto res = Get("/api/frame?" + query);
    ASSERT_TRUE(res);
    ASSERT_EQ(res->status, 200) << res->body;
    EXPECT_EQ(res->get_header_value("Content-Type"), "image/png");
    const auto stats = nlohmann::json::parse(res->get_header_value("X-Pcube-Stats"));
    int w = 0, h = 0, rw = 0, rh = 0;
    const auto served = Pixels(res->body, &w, &h);
    ASSERT_GT(w, 0) << "not a PNG";
    EXPECT_EQ(w, stats["width"].get<int>());
    EXPECT_EQ(h, stats["height"].get<int>());
    const auto rendered = RenderCommand(stats["command"].get<std::string>(), &rw, &rh);
    EXPECT_EQ(rw, w);
    EXPECT_EQ(rh, h);
    EXPECT_TRUE(served == rendered) << stats["command"];
    EXPECT_GT(stats["relevant_rays"].get<std::int64_t>(), 0);
    // A small image, where a cube covers a fraction of a pixel: in perspective (bricks do not
    // decide their pixels together) --walk auto marches the rays; orthographic and zoomed out,
    // ml:21's surface crosses too few leaves per pixel for them (FrameWalkOf): the bricks' walk.
    EXPECT_EQ(stats["walk"], query == "size=12&camera=perspective" ? "rays" : "cubes");
  }
  // The preview is each side / 4 (rounded up) of the size asked for.
  auto res = Get("/api/frame?preview=1&size=200x122");
  ASSERT_TRUE(res);
  const auto stats = nlohmann::json::parse(res->get_header_value("X-Pcube-Stats"));
  EXPECT_EQ(stats["width"], 50);
  EXPECT_EQ(stats["height"], 31);
  EXPECT_EQ(stats["preview"], true);
}

TEST_F(ViewServerTest, BadRequestsGet400WithTheReasonAndTheServerKeepsServing) {
  const std::vector<std::pair<std::string, std::string>> bad = {
      {"iso=nan", "iso=nan: expected a decimal number"},
      {"iso=1e999", "iso=1e999: expected a finite number"},
      {"zoom=-1e999", "zoom=-1e999: expected a finite number"},
      {"azimuth=inf", "azimuth=inf"},
      {"zoom=0", "zoom=0: must be greater than 0"},
      {"zoom=-2", "zoom=-2"},
      {"size=4097", "each side must be between 1 and 4096"},
      {"size=0", "size=0: expected N or WxH"},
      {"size=64x", "expected N or WxH"},
      {"size=99999999999999999999", "size="},
      {"filter=cubic", "choose quadratic, trilinear or prefiltered"},
      {"roots=all", "roots=all"},
      {"camera=fisheye", "camera=fisheye"},
      {"threads=100000", "threads=100000: must be between 0 and"},
      {"threads=-1", "threads=-1"},
      {"preview=yes", "preview=yes"},
      {"iso=1&iso=2", "given twice"},
      {"input=/etc/passwd", "unknown parameter"},
      {"out=/tmp/x.png", "unknown parameter"},
      {"fov=400&camera=perspective", "--fov"},
      {"iso=0x10", "expected a decimal number"},
      {"iso=%201", "expected a decimal number"},
  };
  for (const auto& [query, message] : bad) {
    SCOPED_TRACE(query);
    auto res = Get("/api/frame?" + query);
    ASSERT_TRUE(res);
    EXPECT_EQ(res->status, 400);
    EXPECT_NE(res->body.find(message), std::string::npos) << res->body;
    auto good = Get("/api/frame?azimuth=10");
    ASSERT_TRUE(good);
    EXPECT_EQ(good->status, 200) << good->body;
  }
}

TEST_F(ViewServerTest, ServesOnlyThePageAndTheApiToThisServersOwnName) {
  for (const char* path : {"/", "/viewer.js", "/viewer.css", "/api/info"}) {
    auto res = Get(path);
    ASSERT_TRUE(res);
    EXPECT_EQ(res->status, 200) << path;
    EXPECT_EQ(res->get_header_value("X-Content-Type-Options"), "nosniff");
    EXPECT_NE(res->get_header_value("Content-Security-Policy").find("default-src 'self'"), std::string::npos);
  }
  for (const char* path : {"/../../etc/passwd", "/etc/passwd", "/api/volume", "/index.html/.."}) {
    auto res = Get(path);
    ASSERT_TRUE(res);
    EXPECT_EQ(res->status, 404) << path;
  }
  // A page of another site reaching 127.0.0.1 through its own name (DNS rebinding) is refused.
  httplib::Client client("127.0.0.1", port_);
  auto res = client.Get("/api/info", {{"Host", "attacker.example:" + std::to_string(port_)}});
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 403);
  res = client.Get("/api/info", {{"Host", "localhost:" + std::to_string(port_)}});
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 200);
}

TEST_F(ViewServerTest, InfoDescribesTheVolumeAndTheStartingView) {
  auto res = Get("/api/info");
  ASSERT_TRUE(res);
  const auto info = nlohmann::json::parse(res->body);
  EXPECT_EQ(info["dims"], nlohmann::json({21, 21, 21}));
  const auto histogram = info["histogram"].get<std::vector<std::int64_t>>();
  EXPECT_EQ(histogram.size(), 1024u);
  EXPECT_EQ(std::accumulate(histogram.begin(), histogram.end(), std::int64_t{0}), 21 * 21 * 21);
  EXPECT_LT(info["min"].get<double>(), info["max"].get<double>());
  EXPECT_EQ(info["start"]["iso"], 0.5);
  EXPECT_EQ(info["start"]["width"], 64);
  EXPECT_EQ(info["start"]["height"], 48);
  EXPECT_EQ(info["start"]["filter"], "quadratic");
  EXPECT_EQ(info["start"]["threads"], 1);
}

TEST_F(ViewServerTest, TwoClientsAtOnceEachGetTheirOwnFrames) {
  // The frames of two clients asking at the same time, over and over, are those each gets
  // alone (frames are rendered one at a time: two at once would share the renderer's buffers).
  constexpr int kFrames = 24;
  auto target = [](int i) { return "/api/frame?size=120x100&threads=1&azimuth=" + std::to_string(15 * i); };
  std::vector<std::string> alone(kFrames);
  for (int i = 0; i < kFrames; ++i) alone[i] = Get(target(i))->body;
  std::vector<std::string> together(kFrames);
  std::vector<int> status(kFrames, 0);
  auto client = [&](int first) {
    httplib::Client c("127.0.0.1", port_);
    c.set_read_timeout(60);
    for (int i = first; i < kFrames; i += 2) {
      auto res = c.Get(target(i).c_str());
      if (res) status[i] = res->status, together[i] = res->body;
    }
  };
  std::thread a(client, 0), b(client, 1);
  a.join();
  b.join();
  for (int i = 0; i < kFrames; ++i) {
    EXPECT_EQ(status[i], 200) << i;
    EXPECT_TRUE(together[i] == alone[i]) << i;
  }
  EXPECT_FALSE(alone[0] == alone[1]);
}

TEST(FrameRequest, NumbersAndWordsReadBackAsTheyWereMeant) {
  for (double v : {0.0, 30.0, -0.1, 1e-7, 123456.789, 1e300, 0.30000000000000004})
    EXPECT_EQ(std::strtod(view::ShortestNumber(v).c_str(), nullptr), v) << view::ShortestNumber(v);
  EXPECT_EQ(view::ShortestNumber(30), "30");
  EXPECT_EQ(view::ShortestNumber(-0.1), "-0.1");
  EXPECT_EQ(view::ShellQuote("../data/head.nrrd"), "../data/head.nrrd");
  EXPECT_EQ(view::ShellQuote("my scan.nrrd"), "'my scan.nrrd'");
  EXPECT_EQ(view::ShellQuote("it's;rm -rf ~"), "'it'\\''s;rm -rf ~'");
  EXPECT_EQ(view::ShellQuote(""), "''");
  EXPECT_TRUE(view::IsLoopbackHost("127.0.0.1"));
  EXPECT_TRUE(view::IsLoopbackHost("::1"));
  EXPECT_FALSE(view::IsLoopbackHost("0.0.0.0"));
  EXPECT_FALSE(view::IsLoopbackHost("192.168.1.2"));
  cli::RenderOptionList list;
  auto r = view::ParseFrameRequest({{"azimuth", "45"}, {"filter", "prefiltered"}}, {{"--iso", "40"}, {"--dims", "4,4,4"}},
                                   "my scan.raw", false, 2, list);
  ASSERT_TRUE(r.ok()) << r.status().message();
  EXPECT_EQ(r->command,
            "pcube render 'my scan.raw' --iso 40 --dims 4,4,4 --azimuth 45 --filter quadratic --size 512 --prefilter --out pcube.png");
  EXPECT_TRUE(r->prefiltered);
  // An orthographic frame drops the command line's perspective settings.
  r = view::ParseFrameRequest({{"camera", "orthographic"}}, {{"--camera", "perspective"}, {"--fov", "50"}}, "ml", false, 2, list);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->command, "pcube render ml --camera orthographic --size 512 --out pcube.png");
}

// The program: bad options refused before anything is served; SIGINT and SIGTERM stop it.
TEST_F(CliTest, ViewRefusesWhatItCannotServeAndStopsOnSignals) {
  for (const auto& [args, message] : std::vector<std::pair<std::string, std::string>>{
           {"view ml --out a.png", "--out: pcube view shows its frames in the page"},
           {"view ml --frames 3", "--frames"},
           {"view ml --port 70000", "--port 70000: must be between 0 and 65535"},
           {"view ml --host ''", "--host: empty"},
           {"view " + Path("missing.nrrd"), "missing.nrrd"},
           {"view ml --zoom -1", "--zoom"},
           {"view ml --filter trilinear --prefilter", "--prefilter: applies to the quadratic filter only"}}) {
    const CliRun r = Pcube(args);
    EXPECT_EQ(r.code, 2) << args;
    EXPECT_NE(r.err.find(message), std::string::npos) << r.err;
    EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << "one line: " << r.err;
  }
  // A port another program holds: refused with the address, nothing served.
  httplib::Server holder;
  const int taken = holder.bind_to_any_port("127.0.0.1");
  ASSERT_GT(taken, 0);
  // (under `timeout`: a server that did bind would serve until stopped)
  const std::string busy_cmd = "timeout 20 " + std::string(PCUBE_CLI) + " view ml:9 --port " + std::to_string(taken) + " 2>" +
                               Path("busy");
  const int busy_status = std::system(busy_cmd.c_str());
  EXPECT_EQ(WIFEXITED(busy_status) ? WEXITSTATUS(busy_status) : -1, 2);
  EXPECT_NE(Slurp(Path("busy")).find("--port " + std::to_string(taken) + ": cannot listen there"), std::string::npos)
      << Slurp(Path("busy"));
  for (int signal : {SIGINT, SIGTERM}) {
    const std::string out = Path("view.out");
    const std::string cmd = std::string(PCUBE_CLI) + " view ml:9 --port 0 >" + out + " 2>&1 & echo $!";
    FILE* p = ::popen(cmd.c_str(), "r");
    ASSERT_NE(p, nullptr);
    int pid = 0;
    ASSERT_EQ(std::fscanf(p, "%d", &pid), 1);
    ::pclose(p);
    std::string text;
    for (int i = 0; i < 300 && text.find("http://") == std::string::npos; ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
      text = Slurp(out);
    }
    ASSERT_NE(text.find("http://127.0.0.1:"), std::string::npos) << text;
    const int port = std::atoi(text.c_str() + text.find("127.0.0.1:") + 10);
    httplib::Client client("127.0.0.1", port);
    auto res = client.Get("/api/frame?size=16");
    ASSERT_TRUE(res);
    EXPECT_EQ(res->status, 200);
    ::kill(pid, signal);
    bool gone = false;
    for (int i = 0; i < 250 && !gone; ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
      gone = ::kill(pid, 0) != 0 || Slurp(out).find("stopped") != std::string::npos;
    }
    EXPECT_TRUE(gone) << "still running after the signal";
    EXPECT_NE(Slurp(out).find("pcube view: stopped"), std::string::npos) << Slurp(out);
    if (!gone) ::kill(pid, SIGKILL);
  }
}

}  // namespace
}  // namespace pcube
