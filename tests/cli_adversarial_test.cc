// The pcube program against hostile input, as an attacker would try it: numbers at the edge of
// the arithmetic, outputs that name inputs, devices, FIFOs and links, signals during a write,
// too little memory, options that only fail late, and headers that a lax parser would accept.
// Each case must end in exit 2 with one message naming the option or file (or a correct image),
// with nothing the user had overwritten and no file left behind.
#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstring>
#include <nlohmann/json.hpp>
#include <thread>

#include "cli_fixture.h"
#include "pcube/io.h"

namespace pcube {
namespace {

void WriteBytes(const std::string& path, const std::string& bytes) { std::ofstream(path, std::ios::binary) << bytes; }

void WriteFloats(const std::string& path, const std::vector<float>& v) {
  std::ofstream(path, std::ios::binary).write(reinterpret_cast<const char*>(v.data()), static_cast<std::streamsize>(4 * v.size()));
}

class Adversarial : public CliTest {
 protected:
  // Runs a case that must be refused: exit 2, `message` in stderr, and the folder as it was.
  void ExpectRefused(const std::string& args, const std::string& message) {
    const std::vector<std::string> before = Outputs();
    const CliRun r = Pcube(args);
    EXPECT_EQ(r.code, 2) << args << "\n" << r.err;
    EXPECT_NE(r.err.find(message), std::string::npos) << args << "\nstderr: " << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << "one message: " << r.err;
    EXPECT_EQ(Outputs(), before) << args;
  }
  nlohmann::json Stats(const std::string& args) {
    const CliRun r = Pcube(args + " --stats " + Path("s.json"));
    EXPECT_EQ(r.code, 0) << args << "\n" << r.err;
    return r.code == 0 ? nlohmann::json::parse(Slurp(Path("s.json"))) : nlohmann::json();
  }
  // A detached NRRD header h.nhdr naming d.raw (4³ uint8 ramp) beside it.
  void DetachedVolume() {
    std::string data;
    for (int i = 0; i < 64; ++i) data += static_cast<char>(4 * i);
    WriteBytes(Path("d.raw"), data);
    WriteBytes(Path("h.nhdr"), "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 4 4 4\nencoding: raw\ndata file: d.raw\n");
    WriteBytes(Path("m.mhd"), "NDims = 3\nDimSize = 4 4 4\nElementType = MET_UCHAR\nElementDataFile = d.raw\n");
  }
};

TEST_F(Adversarial, IsovaluesFarOutsideTheDataReturnAtOnce) {
  // These spun forever in the octree's code search (a double above 2^53 does not change when
  // decremented). Above the data nothing is hit; below it every ray hits the domain's face.
  for (const char* iso : {"1e12", "1e16", "1e300", "1.7e308"}) {
    const auto j = Stats(std::string("render ml:9 --size 16 --iso ") + iso);
    EXPECT_EQ(j["relevant_rays"], 0) << iso;
  }
  const auto below = Stats("render ml:9 --size 16 --iso -1e300");
  const auto just_below = Stats("render ml:9 --size 16 --iso -2");
  EXPECT_GT(below["relevant_rays"].get<int>(), 0);
  EXPECT_EQ(below["relevant_rays"], just_below["relevant_rays"]);
  std::string bytes(64, '\x10');
  WriteBytes(Path("u8.raw"), bytes);
  EXPECT_EQ(Stats("render " + Path("u8.raw") + " --dims 4,4,4 --size 8 --iso 1e16")["relevant_rays"], 0);
  EXPECT_EQ(Pcube("verify ml:9 --size 16 --iso 1e300").code, 0);
}

TEST_F(Adversarial, ValuesBeyondFloatRangeAreRefusedOrRenderedInDouble) {
  std::vector<float> centre(27, 0.f);
  centre[13] = 3e38f;
  WriteFloats(Path("c.raw"), centre);
  const std::string c = "render " + Path("c.raw") + " --dims 3,3,3 --type float32 --iso 1.5e38 --filter trilinear --size 16";
  for (const char* kernel : {"auto", "scalar"}) {
    ExpectRefused(c + " --kernel " + kernel, "beyond the float kernels' limit of 1e+30");
    const auto d = Stats(c + " --kernel " + kernel + " --precision double");
    EXPECT_GT(d["relevant_rays"].get<int>(), 0) << kernel;
  }
  // ±3e38 at iso 0: every kernel agrees with the scalar double reference, hit for hit.
  std::vector<float> alternating(512);
  for (std::size_t i = 0; i < alternating.size(); ++i) alternating[i] = (i * 7 % 5 < 2) ? 3e38f : -3e38f;
  WriteFloats(Path("pm.raw"), alternating);
  const std::string pm = "render " + Path("pm.raw") + " --dims 8,8,8 --type float32 --iso 0 --size 32";
  ExpectRefused(pm, "use --precision double");
  const auto ref = Stats(pm + " --precision double --kernel scalar");
  const auto simd = Stats(pm + " --precision double");
  EXPECT_GT(ref["relevant_rays"].get<int>(), 100);
  EXPECT_EQ(simd["relevant_rays"], ref["relevant_rays"]);
  // The prefilter's coefficients of 2e38 samples would overflow float32.
  WriteFloats(Path("big.raw"), std::vector<float>(512, 2e38f));
  ExpectRefused("render " + Path("big.raw") + " --dims 8,8,8 --type float32 --iso 1e38 --prefilter --kernel scalar", "--prefilter");
  // Tiny values: below the float floor, refused rather than flushed to zero.
  WriteFloats(Path("tiny.raw"), std::vector<float>{0, 1e-35f, 0, 1e-35f, 0, 1e-35f, 0, 1e-35f});
  ExpectRefused("render " + Path("tiny.raw") + " --dims 2,2,2 --type float32 --iso 5e-36", "floor");
  EXPECT_EQ(Pcube("render " + Path("tiny.raw") + " --dims 2,2,2 --type float32 --iso 5e-36 --precision double").code, 0);
}

TEST_F(Adversarial, TheSpacingsScaleChangesNothing) {
  const std::string base = "render ml:15 --size 40 --kernel scalar --out " + Path("a.png") + " --aov " + Path("a.nrrd");
  ASSERT_EQ(Pcube(base).code, 0);
  const std::string image = Slurp(Path("a.png"));
  auto aov = ReadNrrd(Path("a.nrrd"));
  ASSERT_TRUE(aov.ok());
  const double t = aov->AtIndex(8 * (20 * 40 + 20) + 1);
  for (const char* spacing : {"1e300,1e300,1e300", "1e40,1e40,1e40", "1e-300,1e-300,1e-300"}) {
    ASSERT_EQ(Pcube(base + " --spacing " + spacing).code, 0) << spacing;
    EXPECT_EQ(Slurp(Path("a.png")), image) << spacing;
    auto scaled = ReadNrrd(Path("a.nrrd"));
    ASSERT_TRUE(scaled.ok());
    EXPECT_EQ(scaled->AtIndex(8 * (20 * 40 + 20) + 1), t) << spacing;  // t in units of the largest spacing
    EXPECT_NE(Slurp(Path("a.nrrd")).find("pcube_length_unit:="), std::string::npos);
  }
  ExpectRefused("render ml:15 --spacing 1,1,1e-7", "--spacing");
  WriteBytes(Path("s.nhdr"), "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 2 2 2\nspacings: 1 1 1e-9\nencoding: raw\n\n12345678");
  ExpectRefused("render " + Path("s.nhdr"), "s.nhdr: spacing");
}

TEST_F(Adversarial, OutputsThatAreInputsOrEachOtherAreRefused) {
  DetachedVolume();
  const std::string data = Slurp(Path("d.raw"));
  fs::create_hard_link(Path("d.raw"), Path("hard.raw"));
  fs::create_symlink(Path("d.raw"), Path("soft.raw"));
  for (const char* option : {"--out", "--aov", "--stats"}) {
    for (const char* header : {"h.nhdr", "m.mhd"}) {
      for (const char* name : {"d.raw", "hard.raw", "soft.raw", "./d.raw"}) {
        ExpectRefused("render " + Path(header) + " " + option + " " + Path(name), "is the input file");
      }
      ExpectRefused("render " + Path(header) + " " + option + " " + Path(header), "is the input file");
    }
  }
  EXPECT_EQ(Slurp(Path("d.raw")), data);
  fs::create_directory(Path("d"));
  ExpectRefused("render ml:9 --out " + Path("d/a.png") + " --aov " + Path("d/./a.png"), "name the same file");
  ExpectRefused("render ml:9 --stats " + Path("d//s") + " --out " + Path("d/s"), "name the same file");
  ExpectRefused("render ml:9 --out " + Path("d/../d/a.png") + " --stats " + Path("d/a.png"), "name the same file");
  WriteBytes(Path("d/keep.png"), "precious");
  fs::create_symlink(Path("d/keep.png"), Path("d/link.png"));
  ExpectRefused("render ml:9 --out " + Path("d/keep.png") + " --aov " + Path("d/link.png"), "name the same file");
  fs::create_hard_link(Path("d/keep.png"), Path("d/hard.png"));  // another name, the same inode
  ExpectRefused("render ml:9 --out " + Path("d/keep.png") + " --stats " + Path("d/hard.png"), "name the same file");
  EXPECT_EQ(Slurp(Path("d/keep.png")), "precious");
}

TEST_F(Adversarial, AReplacedFileKeepsItsPermissions) {
  WriteBytes(Path("a.png"), "old");
  fs::permissions(Path("a.png"), fs::perms::owner_read | fs::perms::owner_write | fs::perms::group_read);  // 0640
  const CliRun r = Pcube("render ml:9 --size 16 --out " + Path("a.png"));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(Slurp(Path("a.png")), "old");
  EXPECT_EQ(fs::status(Path("a.png")).permissions() & fs::perms::all,
            fs::perms::owner_read | fs::perms::owner_write | fs::perms::group_read);
  const CliRun fresh = Pcube("render ml:9 --size 16 --out " + Path("b.png"));  // a new file: 0666 less the umask
  ASSERT_EQ(fresh.code, 0) << fresh.err;
  const mode_t mask = ::umask(0);
  ::umask(mask);
  EXPECT_EQ(static_cast<mode_t>(fs::status(Path("b.png")).permissions() & fs::perms::all), 0666 & ~mask);
}

TEST_F(Adversarial, ARenameThatFailsIsReportedAndLeavesNothingBehind) {
  // In a sticky world-writable folder, a user may create files and write to a world-writable
  // file of another user's but not rename over it: every check before the rename passes and
  // the rename itself fails (EPERM). Needs root to give the file to another user; the run
  // itself is unprivileged.
  if (::geteuid() != 0) GTEST_SKIP() << "needs root to set up another user's file";
  fs::create_directory(Path("sticky"));
  WriteBytes(Path("sticky/out.png"), "theirs");
  fs::permissions(Path("sticky"), fs::perms::all | fs::perms::sticky_bit);
  fs::permissions(Path("sticky/out.png"), fs::perms::owner_read | fs::perms::owner_write | fs::perms::group_read |
                                              fs::perms::group_write | fs::perms::others_read | fs::perms::others_write);
  const CliRun run = PcubeUnprivileged("render ml:9 --size 16 --out " + Path("sticky/out.png"), /*hand_over=*/false);
  EXPECT_EQ(run.code, 2) << run.err;
  EXPECT_NE(run.err.find("cannot replace the file"), std::string::npos) << run.err;
  EXPECT_EQ(Slurp(Path("sticky/out.png")), "theirs");
  std::vector<std::string> left;
  for (const auto& e : fs::directory_iterator(Path("sticky"))) left.push_back(e.path().filename().string());
  EXPECT_EQ(left, std::vector<std::string>{"out.png"}) << "a temporary file was left behind";
}

TEST_F(Adversarial, DevicesFifosAndLinksAreNeverReplaced) {
  ASSERT_EQ(::mkfifo(Path("fifo").c_str(), 0600), 0);
  ExpectRefused("render ml:9 --size 8 --out " + Path("fifo"), "not a regular file");
  EXPECT_TRUE(fs::is_fifo(Path("fifo")));
  fs::create_symlink(Path("missing.png"), Path("dangling.png"));
  ExpectRefused("render ml:9 --size 8 --out " + Path("dangling.png"), "symbolic link to a file that does not exist");
  // A link to a regular file is written through: the target is replaced, the link stays.
  WriteBytes(Path("target.png"), "old");
  fs::create_symlink(Path("target.png"), Path("link.png"));
  ASSERT_EQ(Pcube("render ml:9 --size 8 --out " + Path("link.png")).code, 0);
  EXPECT_TRUE(fs::is_symlink(Path("link.png")));
  EXPECT_EQ(Slurp(Path("target.png")).substr(1, 3), "PNG");
  EXPECT_EQ(Outputs(), (std::vector<std::string>{"dangling.png", "fifo", "link.png", "target.png"}));  // no temporaries
  if (geteuid() != 0) GTEST_SKIP() << "not root: character devices (mknod) not tested";
  for (const auto& [name, minor] : {std::pair{"null", 3}, {"full", 7}}) {
    ASSERT_EQ(::mknod(Path(name).c_str(), S_IFCHR | 0666, makedev(1, minor)), 0) << std::strerror(errno);
    ExpectRefused(std::string("render ml:9 --size 8 --out ") + Path(name), "not a regular file");
    struct stat st {};
    ASSERT_EQ(::lstat(Path(name).c_str(), &st), 0);
    EXPECT_TRUE(S_ISCHR(st.st_mode)) << name << " was replaced";
  }
}

TEST_F(Adversarial, TheMemoryLimitHoldsToTheByte) {
  // The two checks (frame buffers before reading, the whole run after) refuse a limit one byte
  // below what they say they need and accept exactly that: the limit is a limit, not a hint.
  auto needed = [](const std::string& message) {
    const std::size_t open = message.find('(', message.find("needs about"));
    const std::size_t close = message.find(" bytes)", open);
    return close == std::string::npos || open == std::string::npos ? 0ULL : std::stoull(message.substr(open + 1, close - open - 1));
  };
  const std::string run = "render ml:33 --size 64 --max-memory ";
  const CliRun first = Pcube(run + "1K");
  ASSERT_EQ(first.code, 2);
  ASSERT_NE(first.err.find("--size 64x64 needs"), std::string::npos) << first.err;
  const unsigned long long frame = needed(first.err);
  ASSERT_GT(frame, 64ULL * 64 * 32);
  EXPECT_EQ(Pcube(run + std::to_string(frame - 1)).err.find("--size 64x64 needs"), 0u + std::string("pcube render: ").size());
  const CliRun second = Pcube(run + std::to_string(frame));
  ASSERT_EQ(second.code, 2);
  ASSERT_NE(second.err.find("this run ("), std::string::npos) << second.err;
  const unsigned long long whole = needed(second.err);
  ASSERT_GT(whole, frame);
  const CliRun below = Pcube(run + std::to_string(whole - 1));
  EXPECT_EQ(below.code, 2);
  EXPECT_NE(below.err.find("this run ("), std::string::npos) << below.err;
  const CliRun exact = Pcube(run + std::to_string(whole));
  EXPECT_EQ(exact.code, 0) << exact.err;
  // The units are powers of 1024: the whole run fits in ceil(whole / 1 KiB) K but not in one K
  // less, in 2M but not in 1M (it needs about 1.9 MiB), and in 1G, 1GiB and 1T.
  ASSERT_GT(whole, 1048576u);
  ASSERT_LT(whole, 2097152u);
  const unsigned long long kib = (whole + 1023) / 1024;
  EXPECT_EQ(Pcube(run + std::to_string(kib) + "K").code, 0);
  if (whole % 1024 != 0) {
    EXPECT_EQ(Pcube(run + std::to_string(kib - 1) + "K").code, 2);
  }
  EXPECT_EQ(Pcube(run + "2M").code, 0);
  EXPECT_EQ(Pcube(run + "1M").code, 2);
  for (const char* fits : {"1G", "1GiB", "1GB", "1T", "8388608T", "8589934592G"}) EXPECT_EQ(Pcube(run + fits).code, 0) << fits;
  for (const char* overflows : {"8388609T", "8589934593G"}) {  // beyond 2^63 bytes: refused, never wrapped
    const CliRun r = Pcube(run + overflows);
    EXPECT_EQ(r.code, 2) << overflows;
    EXPECT_NE(r.err.find("--max-memory"), std::string::npos) << r.err;
  }
}

TEST_F(Adversarial, AFailingRunLeavesNoFileBehind) {
  ExpectRefused("render ml:9 --size 8 --out " + Path("o.png") + " --stats /proc/x.json", "--stats /proc/x.json");
  ExpectRefused("render ml:9 --size 8000 --aov " + Path("a.nrrd") + " --out " + Path("o.png") + " --max-memory 1G",
                "--size 8000x8000 needs");
  ExpectRefused("render ml:9 --size 64 --rays quantized --zoom 1e5 --max-memory 1G", "tables");
  ExpectRefused("render ml:9 --max-memory 12Q", "--max-memory");
  // A file name that is not UTF-8 goes into the statistics JSON replaced, not as an exception.
  const std::string odd = Path("h\xff\xfe.nhdr");
  DetachedVolume();
  fs::copy_file(Path("h.nhdr"), odd);
  ASSERT_EQ(Pcube("render '" + odd + "' --size 8 --out " + Path("o.png") + " --stats " + Path("s.json")).code, 0);
  EXPECT_TRUE(nlohmann::json::accept(Slurp(Path("s.json"))));
}

// Starts pcube writing a large AOV, interrupts it with `sig` once its temporary file exists, and
// returns how it ended; `left` gets what is in the folder then.
int InterruptWrite(const std::string& dir, int sig, bool* seen_temp) {
  const std::string aov = dir + "/big.nrrd", png = dir + "/big.png";
  const pid_t pid = ::fork();
  if (pid == 0) {
    const int null = ::open("/dev/null", O_WRONLY);
    ::dup2(null, 1);
    ::dup2(null, 2);
    ::execl(PCUBE_CLI, "pcube", "render", "ml:9", "--size", "3000", "--threads", "1", "--aov", aov.c_str(), "--out", png.c_str(),
            static_cast<char*>(nullptr));
    ::_exit(127);
  }
  *seen_temp = false;
  int status = 0;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  while (std::chrono::steady_clock::now() < deadline) {
    for (const auto& e : fs::directory_iterator(dir))
      if (e.path().filename().string().find(".pcube-tmp-") != std::string::npos) *seen_temp = true;
    if (*seen_temp) {
      ::kill(pid, sig);
      break;
    }
    if (::waitpid(pid, &status, WNOHANG) == pid) return status;
    std::this_thread::sleep_for(std::chrono::microseconds(200));
  }
  if (!*seen_temp) ::kill(pid, SIGKILL);
  ::waitpid(pid, &status, 0);
  return status;
}

TEST_F(Adversarial, SignalsDuringTheWriteRemoveTheTemporaryFiles) {
  for (int sig : {SIGINT, SIGTERM}) {
    bool seen = false;
    const int status = InterruptWrite(dir_, sig, &seen);
    ASSERT_TRUE(seen) << "the write finished before a temporary file was seen";
    // Either the signal ended it (temporaries removed, no output), or it came while the
    // outputs were being renamed into place, which it waits for (both outputs complete).
    const std::vector<std::string> left = Outputs();
    if (WIFSIGNALED(status)) {
      EXPECT_EQ(WTERMSIG(status), sig);
      EXPECT_TRUE(left.empty() || left == (std::vector<std::string>{"big.nrrd", "big.png"})) << left.size();
    }
    for (const std::string& name : left) EXPECT_EQ(name.find("pcube-tmp"), std::string::npos) << name;
    for (const std::string& name : left) fs::remove(Path(name));
  }
}

TEST_F(Adversarial, BadCameraAndClippingInputIsRefusedNamingTheOption) {
  const std::string out = " --size 16 --out " + Path("x.png") + " --aov " + Path("x.nrrd");
  const std::string persp = "render ml:9 --camera perspective" + out;
  ExpectRefused("render ml:9 --camera fisheye" + out, "--camera: unknown camera 'fisheye'");
  ExpectRefused(persp + " --eye nan,0,0", "--eye");
  ExpectRefused(persp + " --eye 1,2", "--eye");
  for (const char* fov : {"0", "-3", "180", "181", "nan"}) ExpectRefused(persp + " --fov " + fov, "--fov");
  ExpectRefused(persp + " --near -1", "--near");
  ExpectRefused(persp + " --up 0,2,0", "--up: the up vector is parallel to the view direction");
  ExpectRefused(persp + " --look-at 1,2,3", "--look-at: needs --eye");
  ExpectRefused(persp + " --eye 1,2,3 --look-at 1,2,3", "--look-at: the point must differ from --eye");
  ExpectRefused(persp + " --eye 0,0,0 --look-at 1,2,3 --dir 1,0,0", "--look-at: give either --dir or --look-at");
  ExpectRefused(persp + " --rays quantized", "--rays quantized: the paper's quantized rays need an orthographic view");
  ExpectRefused("render ml:9" + out + " --eye 1,2,3", "--eye: applies to --camera perspective only");
  ExpectRefused("render ml:9" + out + " --fov 40", "--fov: applies to --camera perspective only");
  ExpectRefused("render ml:9" + out + " --near 2", "--near: applies to --camera perspective only");
  ExpectRefused(persp + " --clip-box 0,0,5,9,9,4", "--clip-box: x0,y0,z0,x1,y1,z1 must have x0 < x1");
  ExpectRefused(persp + " --clip-box 0,0,0,9,9", "--clip-box: expected 6 finite numbers");
  ExpectRefused(persp + " --clip-box 0,0,0,9,9,inf", "--clip-box");
  ExpectRefused(persp + " --clip-plane 0,0,0,1", "--clip-plane: the normal a,b,c must not be zero");
  ExpectRefused(persp + " --clip-plane 1,0,0", "--clip-plane: expected 4 finite numbers");
  std::string seven;
  for (int i = 0; i < 7; ++i) seven += " --clip-plane 1,0,0," + std::to_string(i);
  ExpectRefused(persp + seven, "--clip-plane: at most 6 planes");
}

TEST_F(Adversarial, OptionsAreCheckedBeforeTheInputIsRead) {
  // Each bad option is named although the input does not exist (or would take long to build).
  const std::string missing = Path("nothere.nrrd");
  for (const auto& [args, message] :
       std::vector<std::pair<std::string, std::string>>{{"--zoom -1", "--zoom"},
                                                        {"--dir 0,0,0", "--dir"},
                                                        {"--kernel warp9", "--kernel"},
                                                        {"--prefilter --filter trilinear", "--prefilter"},
                                                        {"--type float32", "--dims"},
                                                        {"--max-memory lots", "--max-memory"},
                                                        {"--up 0,1,0", "parallel"},
                                                        {"--out " + Path("no/x.png"), "does not exist"},
                                                        {"--spacing 1,0,1", "--spacing"}}) {
    ExpectRefused("render " + missing + " " + args, message);
    ExpectRefused("render ml:300 " + args, message);
  }
  ExpectRefused("verify " + missing + " --against warp9", "--against");
}

TEST_F(Adversarial, HeadersAreParsedStrictly) {
  DetachedVolume();
  const std::string nrrd = "NRRD0004\ntype: uchar\ndimension: 3\n";
  const std::string mhd = "NDims = 3\nElementType = MET_UCHAR\n";
  const std::vector<std::pair<std::string, std::string>> cases = {
      {nrrd + "sizes: 4 4 4\nsizes: 8 8 8\nencoding: raw\ndata file: d.raw\n", "field 'sizes' appears twice"},
      {nrrd + "type: uchar\nsizes: 4 4 4\nencoding: raw\ndata file: d.raw\n", "field 'type' appears twice"},
      {nrrd + "sizes: 8e0 0x8 8.0\nencoding: raw\ndata file: d.raw\n", "field 'sizes' must hold 3 positive integers"},
      {nrrd + "sizes: 4 4 4\nencoding: raw\nbyte skip: 1x\ndata file: d.raw\n", "'byte skip' must be an integer"},
      {nrrd + "sizes: 4 4 4\nencoding: raw\nline skip: two\ndata file: d.raw\n", "'line skip' must be an integer"},
      {nrrd + "sizes: 4 4 4\nencoding: gzip\nbyte skip: 2\ndata file: d.raw\n", "'byte skip' with gzip encoding"},
      {nrrd + "sizes: 4 4 4\nencoding: raw\ndata file: nothere.raw\n", "data file '" + Path("nothere.raw") + "' not found"},
      {nrrd + "sizes: 4 4 4\nencoding: raw\ndata file: sub\n", "is a folder"},
      {nrrd + "sizes: 4 4 4\nencoding: raw\ndata file: fifo\n", "is not a regular file"},
      {nrrd + "sizes: 3 1 1\nencoding: ascii\n\n300 0 0\n", "ascii sample 0 '300' is outside the range of uint8"},
      {nrrd + "sizes: 3 1 1\nencoding: ascii\n\n0 -5 0\n", "ascii sample 1 '-5' is outside the range"},
      {nrrd + "sizes: 3 1 1\nencoding: ascii\n\n0 0 0.5\n", "ascii sample 2 '0.5' is not an integer"},
      {"NRRD0004\ntype: float\ndimension: 3\nsizes: 2 1 1\nencoding: ascii\n\n1 inf\n", "ascii sample 1 'inf' is not a finite number"},
      {mhd + "DimSize = 4 4 4\nDimSize = 8 8 8\nElementDataFile = d.raw\n", "field 'dimsize' appears twice"},
      {mhd + "DimSize = 4 4 4\nHeaderSize = -2\nElementDataFile = d.raw\n", "HeaderSize must be an integer ≥ -1, got '-2'"},
      {mhd + "DimSize = 4 4 4\nHeaderSize = abc\nElementDataFile = d.raw\n", "HeaderSize must be an integer"},
      {mhd + "DimSize = 4 4 4\nCompressedData = maybe\nElementDataFile = d.raw\n", "CompressedData must be True or False"},
  };
  fs::create_directory(Path("sub"));
  ASSERT_EQ(::mkfifo(Path("fifo").c_str(), 0600), 0);
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const bool is_mhd = cases[i].first.rfind("NDims", 0) == 0;
    const std::string name = "case" + std::to_string(i) + (is_mhd ? ".mhd" : ".nhdr");
    WriteBytes(Path(name), cases[i].first);
    ExpectRefused("render " + Path(name), name + ": ");
    ExpectRefused("render " + Path(name), cases[i].second);
  }
  // 1.2 MB of comments: no line is long, so the header is read.
  std::string comments = "NRRD0004\n";
  for (int i = 0; i < 1200; ++i) comments += "# " + std::string(1000, 'c') + "\n";
  WriteBytes(Path("long.nhdr"), comments + "type: uchar\ndimension: 3\nsizes: 4 4 4\nencoding: raw\ndata file: d.raw\n");
  EXPECT_EQ(Pcube("info " + Path("long.nhdr")).code, 0);
  WriteBytes(Path("line.nhdr"), "NRRD0004\n# " + std::string(1100000, 'c') + "\n");
  ExpectRefused("info " + Path("line.nhdr"), "longer than 1 MiB");
}

}  // namespace
}  // namespace pcube
