// `pcube render`: renders a volume's isosurface, prints the frame time and key statistics, and
// writes the image (PNG), the AOV buffer (NRRD) and the statistics (JSON) on request.
#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <sstream>
#include <thread>

#include "cli.h"
#include "pcube/io.h"
#include "pcube/kernel_registry.h"
#include "pcube/parallel.h"
#include "pcube/prefilter.h"
#include "pcube/render.h"

namespace pcube::cli {
namespace {

std::string Join(const std::array<double, 3>& v) {
  std::ostringstream s;
  s.precision(9);
  s << v[0] << ' ' << v[1] << ' ' << v[2];
  return s.str();
}

// The kept region as the half-spaces a·x + b·y + c·z + d ≥ 0 (index coordinates) that re-trace
// it: the clip box's six faces first, then the clip planes, "a b c d;a b c d;...".
std::string ClipText(const View& v) {
  std::vector<std::array<double, 4>> planes;
  for (int a = 0; a < 3 && v.has_clip_box; ++a) {
    planes.push_back({a == 0 ? 1.0 : 0.0, a == 1 ? 1.0 : 0.0, a == 2 ? 1.0 : 0.0, -v.keep_lo[a]});
    planes.push_back({a == 0 ? -1.0 : 0.0, a == 1 ? -1.0 : 0.0, a == 2 ? -1.0 : 0.0, v.keep_hi[a]});
  }
  for (const ClipPlane& p : v.planes) planes.push_back({p.a, p.b, p.c, p.d});
  std::ostringstream s;
  s.precision(17);
  for (std::size_t i = 0; i < planes.size(); ++i) {
    s << (i ? ";" : "") << planes[i][0] << ' ' << planes[i][1] << ' ' << planes[i][2] << ' ' << planes[i][3];
  }
  return s.str();
}

// The AOV file: NrrdFloatHeader, then 8 floats per pixel, fastest: hit, t, position xyz,
// normal xyz (index coordinates; zeros where nothing was hit), little-endian.
std::vector<std::uint8_t> EncodeAov(const Frame& f, const std::vector<std::pair<std::string, std::string>>& keys) {
  std::vector<std::uint8_t> bytes = NrrdFloatHeader({8, f.width, f.height}, keys);
  const std::size_t n = static_cast<std::size_t>(f.width) * f.height;
  const std::size_t head = bytes.size();
  bytes.resize(head + 8 * sizeof(float) * n, 0);
  for (std::size_t p = 0; p < n; ++p) {
    if (!f.hit[p]) continue;
    float o[8] = {1, f.t[p], 0, 0, 0, 0, 0, 0};
    for (int i = 0; i < 3; ++i) o[2 + i] = f.position[3 * p + i], o[5 + i] = f.normal[3 * p + i];
    std::memcpy(&bytes[head + 8 * sizeof(float) * p], o, sizeof o);  // x86/ARM: little-endian
  }
  return bytes;
}

// Bytes the outputs add on top of the frame: the AOV (32 per pixel, and its header), the PNG
// (the raw rows and deflate's worst-case growth), the statistics.
std::uint64_t OutputBytes(const RenderSetup& s, int width, int height) {
  const auto pixels = static_cast<std::uint64_t>(width) * static_cast<std::uint64_t>(height);
  std::uint64_t b = 1 << 20;
  if (!s.aov.empty()) b += 32 * pixels + 4096;
  if (!s.out.empty()) b += 3 * pixels + 3 * pixels / 64 + static_cast<std::uint64_t>(height) + 65536;
  return b;
}

// Holds `need` to the memory limit; the message names `what` needs it.
Status CheckMemory(const RenderSetup& s, std::uint64_t need, const std::string& what) {
  if (need <= s.memory_limit) return Status();
  return Status::Error(what + " needs about " + ByteText(need) + " (" + std::to_string(need) + " bytes), over the memory limit of " +
                       ByteText(s.memory_limit) + " (--max-memory; default: 3/4 of the memory this process may use)");
}

}  // namespace

void AddRenderOptions(CLI::App* app, RenderFlags* flags, bool experimental) {
  RenderFlags& g = *flags;
  app->add_option("--iso", g.iso, "isovalue (default: 0.5 for ml/sphere, 100 for blocks, Otsu's threshold for files)");
  app->add_option("--size", g.size, "image size N or WxH")->capture_default_str();
  app->add_option("--dir", g.dir, "view direction x,y,z (world space)")->capture_default_str();
  app->add_option("--up", g.up, "image up vector x,y,z")->capture_default_str();
  app->add_option("--azimuth", g.azimuth, "rotate the view about up (degrees)");
  app->add_option("--elevation", g.elevation, "tilt the view towards -up (degrees)");
  app->add_option("--zoom", g.zoom, "magnification (1: whole volume in view)")->capture_default_str();
  app->add_option("--camera", g.camera, "orthographic|perspective")->capture_default_str();
  app->add_option("--eye", g.eye, "perspective: eye position x,y,z (world space; default: on the view axis, framing the volume)");
  app->add_option("--look-at", g.look_at, "perspective: look at point x,y,z (world space, with --eye; replaces --dir)");
  app->add_option("--fov", g.fov, "perspective: vertical field of view (degrees)")->capture_default_str();
  app->add_option("--near", g.near,
                  "perspective: nearest depth shown along the view axis (world units; default: the volume's nearest, 0 inside)");
  app->add_option("--clip-box", g.clip_box, "keep only the box x0,y0,z0,x1,y1,z1 (index coordinates)");
  app->add_option("--clip-plane", g.clip_planes, "keep a·x + b·y + c·z + d ≥ 0: a,b,c,d (index coordinates; up to 6 times)")
      ->expected(1)
      ->allow_extra_args(false)  // one plane per --clip-plane: the input after it is not a plane
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  app->add_option("--filter", g.filter, "quadratic|trilinear")->capture_default_str();
  app->add_option("--rays", g.rays, "exact (each pixel's own ray) or quantized (the paper's precomputed rays)")->capture_default_str();
  app->add_option("--precision", g.precision, "float|double")->capture_default_str();
  app->add_option("--crossing", g.crossing, "polynomial (C_n, then h(t): the paper) or direct (eq. 1b at the samples)")
      ->capture_default_str();
  app->add_option("--roots", g.roots, "exact (Bernstein subdivision: misses no crossing) or sampled (the paper's steps)")
      ->capture_default_str();
  app->add_option(
         "--walk", g.walk,
         "rays (image order: each pixel's ray through the octree), cubes (object order: the paper's walk) or auto "
         "(rays where a cube covers under 0.06 square pixels, 0.3 where bricks cannot decide their pixels together, else cubes)")
      ->capture_default_str();
  app->add_option("--steps", g.steps, "samples per cube along a ray")->capture_default_str();
  app->add_option("--subdivisions", g.subdivisions, "sub-pixel positions per axis (pixel lists)")->capture_default_str();
  app->add_option("--ray-table", g.ray_table, "precomputed rays per axis")->capture_default_str();
  app->add_option("--kernel", g.kernel, "kernel: " + KernelNames())->capture_default_str();
  app->add_option("--threads", g.threads, "worker threads (0: all cores)")->capture_default_str();
  app->add_option("--tile", g.tile, "tile edge in pixels")->capture_default_str();
  app->add_option("--leaf", g.leaf,
                  "octree leaves of N³ cubes: 4 (bricks: 1/57 of the paper's octree), 2, 8, or 1 (the paper's: one a cube)")
      ->capture_default_str();
  app->add_option("--frames", g.frames, "render this many frames and report their times")->capture_default_str();
  app->add_flag("--prefilter", g.prefilter, "interpolating quadratic spline: prefilter the samples into B-spline coefficients");
  app->add_option("--out", g.out, "write the shaded image (PNG)");
  app->add_option("--aov", g.aov, "write the AOV buffer (NRRD float, 8×W×H)");
  app->add_option("--stats", g.stats, "write the frame statistics (JSON)");
  app->add_option("--max-memory", g.max_memory,
                  "refuse runs that would need more memory: bytes, or 512M, 4G ... (default: 3/4 of what this process may use)");
  app->add_option("--light", g.light, "direction towards the light in camera space right,up,back");
  app->add_option("--material", g.material, "surface colour r,g,b in [0,1]");
  app->add_option("--background", g.background, "background colour r,g,b in [0,1]");
  app->add_option("--depth-cue", g.depth_cue, "darkening of the far side in [0,1]");
  // The switches that measure a skip (ExperimentalOptions): same images, slower frames.
  const std::string group = experimental ? "Experimental (measure what a skip saves; same image)" : "";
  app->add_flag("--no-cull-inside", g.no_cull_inside, "do not skip interior octree nodes that lie above the isovalue")->group(group);
  app->add_flag("--no-occlusion", g.no_occlusion, "do not skip nodes whose footprint is already all hit")->group(group);
  app->add_flag("--eager-coefficients", g.eager_coefficients,
                "compute S for every cube reached, not only for cubes with a pending ray")
      ->group(group);
  app->add_flag("--cube-by-cube", g.cube_by_cube,
                "small cubes' bricks: test each row's and cube's footprint, not each pending pixel's word of crossed cubes")
      ->group(group);
  app->add_option("--bound-skip", g.bound_skip,
                  "sampled roots: decide pairs by their Bernstein bound before sampling (auto: for the scalar kernel)")
      ->capture_default_str()
      ->group(group);
}

// "--filter: unknown filter 'x' (choose ...)": the library's refusal, named after the option.
template <typename E>
Status ParseNamed(const char* option, Result<E> parsed, E* out) {
  if (!parsed.ok()) return Status::Error(std::string(option) + ": " + parsed.status().message());
  *out = parsed.value();
  return Status();
}

// The camera kind, the perspective settings and the clipping; perspective settings with an
// orthographic camera are refused (by ValidateCamera, and --fov here: it has a default).
Status ParseCameraOptions(const RenderFlags& g, const OptionsGiven& given, CameraParams* cam) {
  PCUBE_RETURN_IF_ERROR(ParseNamed("--camera", ParseCameraKind(g.camera), &cam->kind));
  if (given("--eye")) {
    Vec3 eye;
    PCUBE_RETURN_IF_ERROR(ParseVec3("--eye", g.eye, &eye));
    cam->eye = eye;
  }
  if (given("--look-at")) {
    if (given("--dir")) return Status::Error("--look-at: give either --dir or --look-at, not both");
    Vec3 at;
    PCUBE_RETURN_IF_ERROR(ParseVec3("--look-at", g.look_at, &at));
    cam->look_at = at;
  }
  if (given("--fov") && cam->kind != CameraKind::kPerspective) return Status::Error("--fov: applies to --camera perspective only");
  cam->fov_deg = g.fov;
  if (given("--near")) cam->near = g.near;
  if (given("--clip-box")) {
    double b[6];
    PCUBE_RETURN_IF_ERROR(ParseNumbers("--clip-box", g.clip_box, 6, "x0,y0,z0,x1,y1,z1", b));
    cam->clip_box = ClipBox{{b[0], b[1], b[2]}, {b[3], b[4], b[5]}};
  }
  cam->clip_planes.clear();
  for (const std::string& text : g.clip_planes) {
    double p[4];
    PCUBE_RETURN_IF_ERROR(ParseNumbers("--clip-plane", text, 4, "a,b,c,d", p));
    cam->clip_planes.push_back({p[0], p[1], p[2], p[3]});
  }
  return Status();
}

Status ParseRenderOptions(const InputOptions& in, const RenderFlags& g, const CLI::App& app, RenderSetup* out) {
  return ParseRenderOptions(in, g, OptionsGiven(app), out);
}

Status ParseRenderOptions(const InputOptions& in, const RenderFlags& g, const OptionsGiven& given, RenderSetup* out) {
  RenderOptions& opt = out->options;
  PCUBE_RETURN_IF_ERROR(ParseSize(g.size, &opt.camera.width, &opt.camera.height));
  PCUBE_RETURN_IF_ERROR(ParseVec3("--dir", g.dir, &opt.camera.dir));
  PCUBE_RETURN_IF_ERROR(ParseVec3("--up", g.up, &opt.camera.up));
  if (!g.light.empty()) PCUBE_RETURN_IF_ERROR(ParseVec3("--light", g.light, &opt.shading.light));
  if (!g.material.empty()) PCUBE_RETURN_IF_ERROR(ParseVec3("--material", g.material, &opt.shading.material));
  if (!g.background.empty()) PCUBE_RETURN_IF_ERROR(ParseVec3("--background", g.background, &opt.shading.background));
  if (given("--depth-cue")) {
    if (!(g.depth_cue >= 0 && g.depth_cue <= 1)) return Status::Error("--depth-cue: must be between 0 and 1");
    opt.shading.depth_cue = g.depth_cue;
  }
  for (const auto& c : {opt.shading.material, opt.shading.background}) {
    for (double x : c)
      if (!(x >= 0 && x <= 1)) return Status::Error("--material/--background: colour components must be in [0, 1]");
  }
  if (g.frames < 1 || g.frames > 100000) return Status::Error("--frames: must be between 1 and 100000");
  if (g.threads < 0 || g.threads > 1024) return Status::Error("--threads: must be between 0 and 1024");
  opt.camera.azimuth_deg = g.azimuth;
  opt.camera.elevation_deg = g.elevation;
  opt.camera.zoom = g.zoom;
  PCUBE_RETURN_IF_ERROR(ParseCameraOptions(g, given, &opt.camera));
  PCUBE_RETURN_IF_ERROR(ParseNamed("--filter", ParseFilter(g.filter), &opt.filter));
  PCUBE_RETURN_IF_ERROR(ParseNamed("--rays", ParseRayMode(g.rays), &opt.rays));
  PCUBE_RETURN_IF_ERROR(ParseNamed("--precision", ParsePrecision(g.precision), &opt.precision));
  PCUBE_RETURN_IF_ERROR(ParseNamed("--crossing", ParseCrossing(g.crossing), &opt.crossing));
  PCUBE_RETURN_IF_ERROR(ParseNamed("--roots", ParseRoots(g.roots), &opt.roots));
  PCUBE_RETURN_IF_ERROR(ParseNamed("--walk", ParseWalk(g.walk), &opt.walk));
  PCUBE_RETURN_IF_ERROR(ParseNamed("--bound-skip", ParseBoundSkip(g.bound_skip), &opt.experimental.bound_skip));
  opt.steps = g.steps;
  opt.subdivisions = g.subdivisions;
  opt.ray_table = g.ray_table;
  opt.tile = g.tile;
  opt.leaf_edge = g.leaf;
  opt.experimental.cull_inside = !g.no_cull_inside;
  opt.experimental.occlusion = !g.no_occlusion;
  opt.experimental.lazy_coefficients = !g.eager_coefficients;
  opt.experimental.brick_pixels = !g.cube_by_cube;
  // Validate the volume-independent options before loading a (possibly large) volume.
  const bool iso_given = given("--iso");
  opt.iso = iso_given ? g.iso : 0.0;
  PCUBE_RETURN_IF_ERROR(ValidateOptions(opt));
  if (out->kernel_name != g.kernel || out->kernels.f == nullptr) {  // a setup reused for many frames keeps its kernels
    auto kernels = MakeKernels(g.kernel);
    if (!kernels.ok()) return kernels.status();
    out->kernels = std::move(kernels).value();
    out->kernel_name = g.kernel;
  }
  if (g.prefilter && opt.filter != Filter::kQuadratic) return Status::Error("--prefilter: applies to the quadratic filter only");
  out->prefilter = g.prefilter;
  PCUBE_RETURN_IF_ERROR(ParseInputOptions(in, &out->input));
  out->memory_limit = DefaultMemoryLimit();
  if (!g.max_memory.empty()) PCUBE_RETURN_IF_ERROR(ParseByteSize("--max-memory", g.max_memory, &out->memory_limit));
  // Outputs: resolved and checked now (a regular file or a new name in a writable folder), and
  // against each other and the input path; against the input's data files once it is read.
  out->out = g.out, out->aov = g.aov, out->stats = g.stats;
  out->outputs.clear();
  for (const auto& [name, path] : {std::pair{"--out", g.out}, {"--aov", g.aov}, {"--stats", g.stats}}) {
    if (!given(name)) continue;
    auto target = ResolveOutput(name, path);
    if (!target.ok()) return target.status();
    out->outputs.push_back(std::move(target).value());
  }
  std::vector<std::string> inputs;
  std::error_code ec;
  if (std::filesystem::exists(std::filesystem::symlink_status(in.input, ec))) inputs.push_back(in.input);
  PCUBE_RETURN_IF_ERROR(CheckOutputsDistinct(out->outputs, inputs));
  out->threads = g.threads;
  out->frames = g.frames;
  return Status();
}

Status BuildRenderSetup(const InputOptions& in, const RenderFlags& flags, const CLI::App& app, int frame_copies, RenderSetup* out) {
  PCUBE_RETURN_IF_ERROR(ParseRenderOptions(in, flags, app, out));
  const RenderOptions& opt = out->options;
  // What the frame buffers and outputs alone need is known before anything is read.
  const std::uint64_t per_frame = FrameBufferBytes(opt.camera.width, opt.camera.height);
  PCUBE_RETURN_IF_ERROR(
      CheckMemory(*out, per_frame * static_cast<std::uint64_t>(frame_copies) + OutputBytes(*out, opt.camera.width, opt.camera.height),
                  "--size " + std::to_string(opt.camera.width) + "x" + std::to_string(opt.camera.height)));
  auto volume = LoadInput(out->input);
  if (!volume.ok()) return volume.status();
  out->volume = std::move(volume).value();
  PCUBE_RETURN_IF_ERROR(CheckOutputsDistinct(out->outputs, out->volume.source_files()));
  const bool iso_given = app.count("--iso") > 0;
  if (!iso_given && IsBuiltinName(in.input)) {
    out->options.iso = BuiltinIsovalue(in.input);
    out->iso_source = "built-in default";
  }
  return FinishRenderSetup(iso_given || IsBuiltinName(in.input), frame_copies, out);
}

Status FinishRenderSetup(bool iso_set, int frame_copies, RenderSetup* out) {
  if (out->iso_source.empty()) out->iso_source = "given";
  if (!iso_set) {
    out->options.iso = ComputeStats(out->volume).otsu;
    out->iso_source = "Otsu threshold; set --iso";
  }
  PCUBE_RETURN_IF_ERROR(CheckRunMemory(*out, frame_copies));
  return out->prefilter ? PrefilterSetupVolume(out) : Status();
}

Status CheckRunMemory(const RenderSetup& s, int frame_copies) {
  const RenderOptions& opt = s.options;
  const int threads = s.threads > 0 ? s.threads : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  auto memory = EstimateFrameMemory(s.volume, opt, threads, false);
  if (!memory.ok()) return memory.status();
  const std::uint64_t voxels = static_cast<std::uint64_t>(s.volume.voxel_count());
  const std::uint64_t prefilter_bytes = s.prefilter ? 12 * voxels : 0;  // double solve + float32 result
  const std::uint64_t need = s.volume.byte_size() + prefilter_bytes + memory->octree + memory->tables + memory->tiles +
                             memory->frame * static_cast<std::uint64_t>(frame_copies) +
                             OutputBytes(s, opt.camera.width, opt.camera.height);
  return CheckMemory(s, need,
                     "this run (volume " + ByteText(s.volume.byte_size()) + ", octree " + ByteText(memory->octree) + ", frame " +
                         ByteText(memory->frame) + ", tables " + ByteText(memory->tables) + ")");
}

Status PrefilterSetupVolume(RenderSetup* out) {
  // The solve's inverse has row sums of at most 2 per axis ((6 - 2)/8 is the diagonal's
  // dominance), so coefficients stay within 8 times the samples' magnitude: refuse what
  // float32 coefficients could not hold.
  double magnitude = 0;
  out->volume.Visit([&](const auto* p) {
    for (VoxelIndex i = 0; i < out->volume.voxel_count(); ++i) magnitude = std::max(magnitude, std::fabs(static_cast<double>(p[i])));
  });
  if (magnitude > 4e37) {
    char text[64];
    std::snprintf(text, sizeof text, "%g", magnitude);
    return Status::Error("--prefilter: " + out->volume.name() + " holds values up to " + text +
                         ", whose coefficients could overflow float32 (supported: |value| ≤ 4e37)");
  }
  const auto t0 = std::chrono::steady_clock::now();
  Volume coefficients = PrefilterQuadratic(out->volume);
  out->prefilter_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  out->prefilter_bytes = coefficients.byte_size();
  out->volume = std::move(coefficients);
  return Status();
}

std::string StatsJsonText(const RenderSetup& setup, const Frame& frame, const std::vector<double>& frames_ms,
                          std::size_t octree_bytes) {
  const RenderOptions& opt = setup.options;
  const Volume* volume = &setup.volume;
  const FrameStats& st = frame.stats;
  const auto& d = volume->dims();
  const std::string& iso_source = setup.iso_source;
  const std::string filter(FilterName(opt.filter)), rays(RayModeName(opt.rays)), precision(PrecisionName(opt.precision)),
      crossing(CrossingName(opt.crossing)), roots(RootsName(opt.roots)), bound_skip(BoundSkipName(opt.experimental.bound_skip));
  const double median = MedianOf(frames_ms);
  nlohmann::json j;
  j["input"] = volume->name();
  j["dims"] = {d[0], d[1], d[2]};
  j["spacing"] = {volume->spacing()[0], volume->spacing()[1], volume->spacing()[2]};
  j["frames_ms"] = frames_ms;
  j["median_ms"] = median;
  j["relevant_rays"] = st.relevant_rays;
  j["ray_cube_pairs"] = st.ray_cube_pairs;
  j["pairs_bounded"] = st.pairs_bounded;
  j["pairs_per_relevant_ray"] = st.relevant_rays ? static_cast<double>(st.ray_cube_pairs) / static_cast<double>(st.relevant_rays)
                                                 : 0.0;
  // What the tiles did: depends on the tile size (render.h, TraversalWork), unlike the counters above.
  j["work"] = {{"cubes_visited", st.work.cubes_visited},     {"cubes_culled", st.work.cubes_culled},
               {"cubes_idle", st.work.cubes_idle},           {"cubes_eager", st.work.cubes_eager},
               {"pairs_discarded", st.work.pairs_discarded}, {"nodes_visited", st.work.nodes_visited},
               {"nodes_culled", st.work.nodes_culled},       {"nodes_outside_tile", st.work.nodes_outside},
               {"nodes_occluded", st.work.nodes_occluded}};
  j["octree_bytes"] = octree_bytes;
  j["volume_bytes"] = volume->byte_size();
  j["table_bytes"] = st.table_bytes;
  j["verdict_bytes"] = st.verdict_bytes;
  j["surface_leaves"] = st.surface_leaves;
  j["phases_ms"] = {{"setup", st.setup_ms}, {"traversal", st.traverse_ms}, {"shading", st.shade_ms}};
  j["tiles"] = st.tiles;
  j["max_tile_ms"] = st.max_tile_ms;
  j["mean_tile_ms"] = st.mean_tile_ms;
  j["kernel"] = st.kernel;
  j["walk"] = WalkName(st.walk);
  j["threads"] = st.threads;
  // clang-format off
  j["options"] = {{"iso", opt.iso}, {"iso_source", iso_source}, {"width", frame.width}, {"height", frame.height},
                  {"dir", opt.camera.dir}, {"up", opt.camera.up}, {"azimuth", opt.camera.azimuth_deg},
                  {"elevation", opt.camera.elevation_deg}, {"zoom", opt.camera.zoom}, {"filter", filter},
                  {"rays", rays}, {"walk", WalkName(opt.walk)}, {"precision", precision}, {"crossing", crossing}, {"roots", roots}, {"steps", opt.steps},
                  {"subdivisions", opt.subdivisions}, {"ray_table", opt.ray_table}, {"kernel", setup.kernel_name},
                  {"tile", opt.tile}, {"leaf", opt.leaf_edge}, {"prefilter", setup.prefilter},
                  {"cull_inside", opt.experimental.cull_inside}, {"occlusion", opt.experimental.occlusion},
                  {"bound_skip", bound_skip}, {"frames", setup.frames}};
  // clang-format on
  const View& v = frame.view;
  j["options"]["camera"] = CameraKindName(v.kind);
  if (v.perspective()) {
    const auto& sp = volume->spacing();
    j["options"]["eye"] = {v.origin[0] * sp[0], v.origin[1] * sp[1], v.origin[2] * sp[2]};  // world, as used
    j["options"]["fov"] = opt.camera.fov_deg;
    j["options"]["near"] = v.near * v.length_unit;
    if (opt.camera.look_at) j["options"]["look_at"] = *opt.camera.look_at;
  }
  j["options"]["clip_box"] = nullptr;
  if (opt.camera.clip_box) {
    const ClipBox& b = *opt.camera.clip_box;
    j["options"]["clip_box"] = {b.lo[0], b.lo[1], b.lo[2], b.hi[0], b.hi[1], b.hi[2]};
  }
  j["options"]["clip_planes"] = nlohmann::json::array();
  for (const ClipPlane& p : opt.camera.clip_planes) j["options"]["clip_planes"].push_back({p.a, p.b, p.c, p.d});
  // File names need not be UTF-8: invalid bytes become U+FFFD rather than an exception.
  return j.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) + "\n";
}

Status WriteRenderOutputs(const RenderSetup& setup, const Frame& frame, const std::function<std::string()>& stats_text) {
  const RenderOptions& opt = setup.options;
  const std::string filter(FilterName(opt.filter)), rays(RayModeName(opt.rays)), precision(PrecisionName(opt.precision)),
      crossing(CrossingName(opt.crossing)), roots(RootsName(opt.roots));
  // Every output is produced in memory first and written together at the end (output_files.h):
  // a run that fails leaves no file behind, and replaces none.
  std::vector<std::uint8_t> png, aov, stats;
  if (!setup.out.empty()) {
    auto encoded = EncodePng(frame.width, frame.height, frame.rgb.data(), frame.rgb.size());
    if (!encoded.ok()) return Status::Error("--out " + setup.out + ": " + encoded.status().message());
    png = std::move(encoded).value();
  }
  if (!setup.aov.empty()) {
    const View& v = frame.view;
    std::ostringstream iso, unit;
    iso.precision(17);
    iso << opt.iso;
    unit.precision(17);
    unit << v.length_unit;
    std::vector<std::pair<std::string, std::string>> keys = {{"pcube_camera", std::string(CameraKindName(v.kind))}};
    // clang-format off
    keys.insert(keys.end(), {{"pcube_ray_origin", Join(v.origin)}, {"pcube_ray_du", Join(v.du)}, {"pcube_ray_dv", Join(v.dv)},
                             {"pcube_ray_dir", Join(v.dir)}, {"pcube_length_unit", unit.str()}, {"pcube_iso", iso.str()},
                             {"pcube_filter", filter}, {"pcube_rays", rays}, {"pcube_steps", std::to_string(opt.steps)},
                             {"pcube_crossing", crossing}, {"pcube_roots", roots}, {"pcube_precision", precision}});
    // clang-format on
    if (v.perspective()) {
      std::ostringstream near;
      near.precision(17);
      near << v.near;
      keys.push_back({"pcube_near", near.str()});
    }
    if (v.clipped) keys.push_back({"pcube_clip", ClipText(v)});
    aov = EncodeAov(frame, keys);
  }
  if (!setup.stats.empty()) {
    const std::string text = stats_text();
    stats.assign(text.begin(), text.end());
  }
  std::vector<OutputContent> contents;
  for (const OutputTarget& t : setup.outputs) {
    contents.push_back({&t, t.option == "--out" ? &png : t.option == "--aov" ? &aov : &stats});
  }
  PCUBE_RETURN_IF_ERROR(WriteOutputsTogether(contents));
  for (const OutputTarget& t : setup.outputs) std::printf("wrote %s\n", t.path.c_str());
  if (setup.out.empty()) std::printf("no --out given: image not written\n");
  return Status();
}

int RunRender(const InputOptions& in, const RenderFlags& flags, const CLI::App& app) {
  auto fail = [](const Status& s) {
    std::fprintf(stderr, "pcube render: %s\n", s.message().c_str());
    return kExitBadInput;
  };
  RenderSetup setup;
  Status s = BuildRenderSetup(in, flags, app, 1, &setup);
  if (!s.ok()) return fail(s);
  RenderOptions& opt = setup.options;
  const std::string& iso_source = setup.iso_source;
  const Volume* volume = &setup.volume;
  auto executor = MakeTileExecutor(setup.threads);
  Renderer renderer(*volume);
  // Built with the frame's kernels (their BrickNetRanges), as Render would: the same codes, sooner.
  const std::size_t octree_bytes = renderer.BuildAcceleration(opt.filter, opt.leaf_edge, &setup.kernels);
  std::vector<double> frames_ms;
  Frame frame;
  for (int i = 0; i < setup.frames; ++i) {
    if (!(s = renderer.Render(opt, setup.kernels, *executor, &frame)).ok()) return fail(s);
    frames_ms.push_back(frame.stats.total_ms);
  }
  const double median = MedianOf(frames_ms);
  const auto [fastest, slowest] = std::minmax_element(frames_ms.begin(), frames_ms.end());
  const FrameStats& st = frame.stats;
  const std::string filter(FilterName(opt.filter)), rays(RayModeName(opt.rays)), precision(PrecisionName(opt.precision)),
      crossing(CrossingName(opt.crossing)), roots(RootsName(opt.roots)), bound_skip(BoundSkipName(opt.experimental.bound_skip));
  const auto& d = volume->dims();
  std::printf("%s %lldx%lldx%lld %s, iso %g (%s), %dx%d, %s filter, %s rays, walk %s, %s, kernel %s, %d thread%s\n",
              volume->name().c_str(), static_cast<long long>(d[0]), static_cast<long long>(d[1]), static_cast<long long>(d[2]),
              std::string(SampleTypeName(volume->type())).c_str(), opt.iso, iso_source.c_str(), frame.width, frame.height,
              filter.c_str(), rays.c_str(), std::string(WalkName(st.walk)).c_str(), precision.c_str(), st.kernel.c_str(), st.threads,
              st.threads == 1 ? "" : "s");
  if (setup.prefilter) {
    std::printf("prefilter: interpolating quadratic B-spline coefficients in %.1f ms, %zu bytes (float32)\n", setup.prefilter_ms,
                setup.prefilter_bytes);
  }
  std::printf("frame time: median %.2f ms over %d frame%s (min %.2f, max %.2f); setup %.2f ms, traversal %.2f ms, shading %.2f ms\n",
              median, setup.frames, setup.frames == 1 ? "" : "s", *fastest, *slowest, st.setup_ms, st.traverse_ms, st.shade_ms);
  std::printf(
      "relevant rays %lld, ray-cube pairs %lld (%.2f per relevant ray, %lld decided by the bound); work of %d tiles: "
      "cubes visited %lld, nodes and cubes culled %lld, occluded %lld; octree %zu bytes, verdicts %zu bytes\n",
      static_cast<long long>(st.relevant_rays), static_cast<long long>(st.ray_cube_pairs),
      st.relevant_rays ? static_cast<double>(st.ray_cube_pairs) / static_cast<double>(st.relevant_rays) : 0.0,
      static_cast<long long>(st.pairs_bounded), st.tiles, static_cast<long long>(st.work.cubes_visited),
      static_cast<long long>(st.work.cubes_culled + st.work.nodes_culled), static_cast<long long>(st.work.nodes_occluded),
      octree_bytes, st.verdict_bytes);

  if (!(s = WriteRenderOutputs(setup, frame, [&] { return StatsJsonText(setup, frame, frames_ms, octree_bytes); })).ok())
    return fail(s);
  return kExitOk;
}

}  // namespace pcube::cli
