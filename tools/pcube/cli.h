// Shared pieces of the pcube command-line program: input loading and option parsing helpers.
#pragma once

#include <CLI/CLI.hpp>

#include <array>
#include <functional>
#include <memory>
#include <set>
#include <string>

#include "pcube/io.h"
#include "pcube/output_files.h"
#include "pcube/render.h"
#include "pcube/volume.h"

namespace pcube::cli {

// Exit codes: 0 success, 2 bad usage or bad input, 1 anything else.
inline constexpr int kExitOk = 0, kExitFailure = 1, kExitBadInput = 2;

// Options that say how to read INPUT (a file or a built-in name).
struct InputOptions {
  std::string input = "ml";
  std::string dims, type = "uint8", endian = "little", spacing;
  bool allow_outside_data = false;
  std::int64_t frame = 0;  // 4-D NIfTI: the volume read
  std::string series;      // DICOM: the series read
  void Add(CLI::App* app);
};
// The input options checked and converted (nothing read yet).
struct InputPlan {
  std::string input;
  bool raw = false;  // --dims given: a headerless file
  RawLayout layout;  // raw: dims, type, endian, spacing
  bool spacing_given = false;
  std::array<double, 3> spacing{1, 1, 1};
  bool allow_outside_data = false;
  std::int64_t frame = 0;
  std::string series;
};
Status ParseInputOptions(const InputOptions& o, InputPlan* out);
// Loads the volume or returns a Status naming the file and the problem.
// With a region (io.h): only its box of samples (pcube_mpi's bricks).
Result<Volume> LoadInput(const InputPlan& plan, RegionRequest* region = nullptr);
Result<Volume> LoadInput(const InputOptions& o);
// A Volume of the same samples, name, source files and facts that copies nothing when copied (it
// shares the samples and keeps them alive): what setups and renderers hold (the Python module,
// the viewer).
Volume ViewOf(const std::shared_ptr<const Volume>& volume);

// "a,b,c,..." → exactly n finite numbers (`names` describes them in the message, "x,y,z").
Status ParseNumbers(const std::string& option, const std::string& text, std::size_t n, const char* names, double* out);
// "x,y,z" → three finite numbers; the option name goes into the message.
Status ParseVec3(const std::string& option, const std::string& text, std::array<double, 3>* out);
// "N" or "WxH".
Status ParseSize(const std::string& text, int* width, int* height);
// "4G", "512M", "64k", "1T" (powers of 1024, an optional "B" or "iB" after the letter) or plain bytes.
Status ParseByteSize(const std::string& option, const std::string& text, std::uint64_t* bytes);
// Three quarters of the smaller of physical memory and the address-space and data limits
// (ulimit -v, -d): the default of --max-memory.
std::uint64_t DefaultMemoryLimit();
// "1.5 GiB"-style text for messages.
std::string ByteText(std::uint64_t bytes);
// The median of frame times (the mean of the middle two for an even count; 0 for none).
double MedianOf(std::vector<double> values);

// What `pcube render` and `pcube verify` were told, as typed: AddRenderOptions binds one of
// these per subcommand (each CommandLine its own, so nothing a parse set outlives it) and
// ParseRenderOptions turns it into a RenderSetup. The defaults are RenderOptions' own, typed.
struct RenderFlags {
  static const RenderOptions& Defaults() {
    static const RenderOptions defaults;
    return defaults;
  }
  double iso = 0;
  std::string size = "512", dir = "0,1,0", up = "0,0,1";
  std::string camera{CameraKindName(Defaults().camera.kind)}, eye, look_at, clip_box;
  double fov = Defaults().camera.fov_deg, near = 0;
  std::vector<std::string> clip_planes;
  double azimuth = Defaults().camera.azimuth_deg, elevation = Defaults().camera.elevation_deg, zoom = Defaults().camera.zoom;
  std::string filter{FilterName(Defaults().filter)}, rays{RayModeName(Defaults().rays)};
  std::string precision{PrecisionName(Defaults().precision)}, kernel = "auto";
  std::string crossing{CrossingName(Defaults().crossing)}, roots{RootsName(Defaults().roots)};
  std::string walk{WalkName(Defaults().walk)};
  int steps = Defaults().steps, subdivisions = Defaults().subdivisions, ray_table = Defaults().ray_table, threads = 0,
      tile = Defaults().tile, frames = 1, leaf = Defaults().leaf_edge;
  bool prefilter = false;
  std::string out, aov, stats, max_memory;
  std::string light, material, background;
  double depth_cue = 0;
  // ExperimentalOptions (render.h): listed by --help-all only.
  bool no_cull_inside = !Defaults().experimental.cull_inside, no_occlusion = !Defaults().experimental.occlusion,
       eager_coefficients = !Defaults().experimental.lazy_coefficients, cube_by_cube = !Defaults().experimental.brick_pixels;
  std::string bound_skip{BoundSkipName(Defaults().experimental.bound_skip)};
};

// The parsed render options and the loaded volume, shared by `render` and `verify`.
struct RenderSetup {
  RenderOptions options;
  Kernels kernels;          // --kernel, made once the name checked out
  std::string kernel_name;  // --kernel as given
  InputPlan input;
  Volume volume;
  std::string iso_source;
  int threads = 0, frames = 1;
  bool prefilter = false;
  std::uint64_t memory_limit = 0;     // --max-memory or DefaultMemoryLimit()
  std::vector<OutputTarget> outputs;  // --out, --aov, --stats as given (resolved and checked)
  std::string out, aov, stats;        // their paths ("" when not given)
  double prefilter_ms = 0;            // --prefilter: time and memory of the coefficient volume
  std::size_t prefilter_bytes = 0;
};
// Binds `flags` to the render options of `app`; `experimental`: list the ExperimentalOptions
// switches in the help (--help-all) instead of hiding them (they are accepted either way).
void AddRenderOptions(CLI::App* app, RenderFlags* flags, bool experimental);
// `app` is the parsed subcommand (which options were given). ParseRenderOptions checks and
// converts every option, alone and in combination, and resolves the outputs, without reading
// the input; BuildRenderSetup does that, then loads the volume, checks the outputs against its
// files, prefilters it with --prefilter and holds the run to the memory limit. `frame_copies`:
// frames held at once (verify: 2).
Status ParseRenderOptions(const InputOptions& in, const RenderFlags& flags, const CLI::App& app, RenderSetup* out);
// Which options a parse was given: CLI11's counts (the program), or a set of option names (the
// Python module, which fills the flags through the same options without an argv).
class OptionsGiven {
 public:
  explicit OptionsGiven(const CLI::App& app) : app_(&app) {}
  explicit OptionsGiven(std::set<std::string> names) : names_(std::move(names)) {}
  bool operator()(const std::string& option) const { return app_ != nullptr ? app_->count(option) > 0 : names_.count(option) > 0; }

 private:
  const CLI::App* app_ = nullptr;
  std::set<std::string> names_;
};
Status ParseRenderOptions(const InputOptions& in, const RenderFlags& flags, const OptionsGiven& given, RenderSetup* out);
Status BuildRenderSetup(const InputOptions& in, const RenderFlags& flags, const CLI::App& app, int frame_copies, RenderSetup* out);
// BuildRenderSetup's steps after the volume is in out->volume (the Python module's entry, whose
// volumes come from numpy): the isovalue (Otsu's threshold unless `iso_set`), the memory limit,
// and the prefilter.
Status FinishRenderSetup(bool iso_set, int frame_copies, RenderSetup* out);
// Its two parts: the run's memory (volume, octree, tables, `frame_copies` frames, outputs)
// against the limit, and --prefilter's coefficients replacing out->volume.
Status CheckRunMemory(const RenderSetup& setup, int frame_copies);
Status PrefilterSetupVolume(RenderSetup* out);
// The --stats JSON of a run's last frame (README, "Statistics").
std::string StatsJsonText(const RenderSetup& setup, const Frame& frame, const std::vector<double>& frames_ms,
                          std::size_t octree_bytes);

// `pcube verify`'s own options beside the render ones.
struct VerifyFlags {
  std::string against = "scalar";
  double position_tolerance = 1e-4;  // voxels
};
// What `pcube verify` reports of a frame (`test`) against the reference frame (`ref`): hit
// pixels, coverage differences, hit positions and normals over the common hits, pixel values,
// and whether coverage and positions beyond `position_tolerance` each differ on at most 0.05%
// of the reference's hits (+1).
struct VerifyFigures {
  std::int64_t reference_hits = 0, hits = 0, coverage = 0, common_hits = 0, far = 0, pixels_differ = 0;
  int max_pixel = 0;
  double position_max = 0, position_p99 = 0, position_rms = 0, normal_max_deg = 0, normal_p99_deg = 0;
  bool pass = false;
};
VerifyFigures CompareFrames(const Frame& ref, const Frame& test, double position_tolerance);

// --against names a kernel this CPU runs, --tolerance lies in [0, 1000] voxels.
Status CheckVerifyFlags(const VerifyFlags& verify);

// `pcube info`'s.
struct InfoFlags {
  bool targets = false;
};

// `pcube view`'s own options beside the render ones.
struct ViewFlags {
  int port = 8765;
  std::string host = "127.0.0.1";
};

// Writes the outputs a render's setup asks for (--out PNG, --aov NRRD, --stats: stats_text(),
// called only then) all together (output_files.h: none or all of them); prints what it wrote.
Status WriteRenderOutputs(const RenderSetup& setup, const Frame& frame, const std::function<std::string()>& stats_text);
int RunRender(const InputOptions& in, const RenderFlags& flags, const CLI::App& app);
// tools/view/cmd_view.cc: serves the viewer until SIGINT or SIGTERM.
int RunView(const InputOptions& in, const RenderFlags& flags, const ViewFlags& view, const CLI::App& app);
int RunVerify(const InputOptions& in, const RenderFlags& flags, const VerifyFlags& verify, const CLI::App& app);
int RunInfo(const InputOptions& in, const InfoFlags& flags);

}  // namespace pcube::cli
