// pcube_mpi: `mpirun -np N pcube_mpi render VOLUME [the options of pcube render]`. Sort-last
// distribution: the grid's cubes are cut into N bricks (a k-d split by cube count,
// parallel/mpi/include/pcube/bricks.h); each rank reads only its brick's samples (raw data by
// offset), builds its own octree over its cubes and renders them into the whole view
// (core/include/pcube/brick.h); rank 0 gathers the bounding rectangle of every rank's hits,
// composites them front to back, shades the frame and writes the outputs that `pcube render`
// writes, the same bit for bit. Every failure is agreed on by all ranks before anyone goes on
// (AgreeStatus): all exit 2 with the failing rank's message (printed once, by rank 0), and no
// output is written.
#include <mpi.h>
#include <nlohmann/json.hpp>
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <exception>
#include <new>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "cli.h"
#include "pcube/bricks.h"
#include "pcube/brick.h"
#include "pcube/io.h"
#include "pcube/mpi_frame.h"
#include "pcube/parallel.h"
#include "pcube/render.h"

namespace pcube::cli {
namespace {

using Clock = std::chrono::steady_clock;
double Ms(Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double, std::milli>(b - a).count(); }

// The peak resident memory of this process (getrusage: KiB on Linux), in bytes.
std::uint64_t PeakResidentBytes() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<std::uint64_t>(u.ru_maxrss) * 1024;
}

// A stage's exceptions as its status: a rank must never leave the others waiting in a collective.
template <typename F>
Status Guarded(F&& stage) {
  try {
    return stage();
  } catch (const std::bad_alloc&) {
    return Status::Error("out of memory (lower --size, or use more ranks)");
  } catch (const std::exception& e) {
    return Status::Error(std::string("internal error: ") + e.what());
  }
}

// What one rank did in the last frame, gathered at rank 0 (GatherValues), in this order.
enum RankValue {
  kRenderMs,
  kSendMs,
  kBytesSent,
  kOctreeBytes,
  kVerdictBytes,
  kSampleBytes,
  kPeakBytes,
  kHitPixels,
  kPairs,
  kCubeLo,
  kCubeHi = kCubeLo + 3,
  kRankValues = kCubeHi + 3
};

class MpiRender {
 public:
  MpiRender(MPI_Comm comm, const InputOptions& in, const RenderFlags& flags, const CLI::App& render)
      : comm_(comm), in_(in), flags_(flags), app_(render) {
    MPI_Comm_rank(comm, &rank_);
    MPI_Comm_size(comm, &size_);
  }
  int Run();

 private:
  Status Parse();
  Status Load();
  Status RenderFrame(Frame* composite, std::vector<double>* mine);
  void Report(const Frame& composite, const std::vector<double>& frames_ms, const std::vector<double>& ranks) const;
  std::string StatsText(const Frame& composite, const std::vector<double>& frames_ms, const std::vector<double>& ranks) const;
  int Fail(const Status& s) const {
    if (rank_ == 0) std::fprintf(stderr, "pcube_mpi render: %s\n", s.message().c_str());
    return kExitBadInput;
  }

  MPI_Comm comm_;
  int rank_ = 0, size_ = 1;
  const InputOptions& in_;
  const RenderFlags& flags_;
  const CLI::App& app_;
  RenderSetup setup_;
  GridBrick brick_;
  std::optional<BrickSplit> split_;
  std::optional<Renderer> renderer_;
  std::unique_ptr<TileExecutor> executor_;
  std::size_t octree_bytes_ = 0;
  Frame frame_;  // this rank's brick
  // Its packed hits and, at rank 0, the others' (kept from frame to frame: no page faults).
  std::vector<std::uint8_t> packed_;
  std::vector<std::vector<std::uint8_t>> received_;
  double composite_ms_ = 0;
};

// The render options, checked as `pcube render` checks them. Only rank 0 writes, so only it
// resolves the outputs (the others may not even see its folders).
Status MpiRender::Parse() {
  if (flags_.prefilter) {
    return Status::Error(
        "--prefilter: not under MPI: the interpolating spline is global (every coefficient depends on its whole row of "
        "samples), and pcube_mpi does not solve it per brick; prefilter once and render the coefficients");
  }
  RenderFlags flags = flags_;
  std::set<std::string> given;
  for (const CLI::Option* o : app_.get_options())
    if (o->count() > 0) given.insert(o->get_name());
  if (rank_ != 0) {
    for (const char* name : {"--out", "--aov", "--stats"}) given.erase(name);
    flags.out.clear(), flags.aov.clear(), flags.stats.clear();
  }
  PCUBE_RETURN_IF_ERROR(ParseRenderOptions(in_, flags, OptionsGiven(given), &setup_));
  const bool builtin = IsBuiltinName(in_.input);
  if (app_.count("--iso") > 0) {
    setup_.iso_source = "given";
  } else if (builtin && !setup_.input.raw) {
    setup_.options.iso = BuiltinIsovalue(in_.input);
    setup_.iso_source = "built-in default";
  } else {
    return Status::Error(
        "--iso: pcube_mpi needs the isovalue of a file (pcube render's default, Otsu's threshold, needs the "
        "whole volume's histogram, which no rank holds)");
  }
  return Status();
}

// This rank's brick: the split made from the file's dims as soon as its header is read, then
// only the brick's samples read; the grid's value range from all ranks.
Status MpiRender::Load() {
  const Filter filter = setup_.options.filter;
  RegionRequest region;
  region.box = [&](const std::array<std::int64_t, 3>& dims) -> Result<IndexBox> {
    IndexBox cubes;
    for (int a = 0; a < 3; ++a) {
      cubes.hi[a] = CubeCount(filter, dims[a]);
      if (cubes.hi[a] < 1) return Status::Error(in_.input + ": no cubes along an axis of one sample (the trilinear filter's cells)");
    }
    // Cut across the view where the volume allows (BrickSplit): its direction needs no samples.
    auto view = MakeView(dims, {1, 1, 1}, in_.input, setup_.options.camera);
    split_.emplace(cubes, size_, view.ok() ? view->forward : Vec3{0, 0, 0});
    if (static_cast<int>(split_->bricks().size()) < size_) {
      return Status::Error(in_.input + ": its " + std::to_string(cubes.hi[0]) + "x" + std::to_string(cubes.hi[1]) + "x" +
                           std::to_string(cubes.hi[2]) + " cubes cannot be cut into " + std::to_string(size_) +
                           " bricks (use fewer ranks)");
    }
    brick_.filter = filter;
    brick_.grid = dims;
    brick_.cubes = split_->bricks()[static_cast<std::size_t>(rank_)];
    return BrickSamples(brick_);
  };
  auto volume = LoadInput(setup_.input, &region);
  if (!volume.ok()) return volume.status();
  setup_.volume = std::move(volume).value();
  PCUBE_RETURN_IF_ERROR(CheckOutputsDistinct(setup_.outputs, setup_.volume.source_files()));
  PCUBE_RETURN_IF_ERROR(CheckRunMemory(setup_, 1));  // this rank's brick, octree and frame
  double lo = 0, hi = 0;
  setup_.volume.Visit([&](const auto* p) {
    lo = hi = static_cast<double>(p[0]);
    for (VoxelIndex i = 0; i < setup_.volume.voxel_count(); ++i)
      lo = std::min(lo, static_cast<double>(p[i])), hi = std::max(hi, static_cast<double>(p[i]));
  });
  brick_.value_min = lo, brick_.value_max = hi;
  return Status();
}

// One frame: each rank renders its brick, then sends the rectangle of its hits to rank 0, which
// composites them in the view's visibility order and shades the result.
Status MpiRender::RenderFrame(Frame* composite, std::vector<double>* mine) {
  const auto t0 = Clock::now();
  Status s = Guarded([&] { return renderer_->Render(setup_.options, setup_.kernels, *executor_, &frame_); });
  PCUBE_RETURN_IF_ERROR(AgreeStatus(comm_, s));
  const auto t1 = Clock::now();
  s = Guarded([&] {
    PackHits(frame_, &packed_);
    return Status();
  });
  PCUBE_RETURN_IF_ERROR(AgreeStatus(comm_, s));
  GatherBytes(comm_, packed_, &received_);
  const auto t2 = Clock::now();
  if (rank_ == 0) {
    s = Guarded([&] {
      std::vector<PackedHits> order;
      for (int b : split_->VisibilityOrder(frame_.view, CubeCentreOffset(setup_.options.filter))) {
        const auto& bytes = b == 0 ? packed_ : received_[static_cast<std::size_t>(b)];
        order.push_back({bytes.data(), bytes.size()});
      }
      composite->width = frame_.width, composite->height = frame_.height, composite->view = frame_.view;
      PCUBE_RETURN_IF_ERROR(CompositeHits(order, composite));
      composite->stats = frame_.stats;
      composite->stats.relevant_rays = ShadeFrame(setup_.options.shading, composite);
      return Status();
    });
  }
  composite_ms_ = Ms(t1, Clock::now());
  PCUBE_RETURN_IF_ERROR(AgreeStatus(comm_, s));
  std::vector<double>& v = *mine;
  v.assign(kRankValues, 0);
  v[kRenderMs] = Ms(t0, t1);
  v[kSendMs] = Ms(t1, t2);
  v[kBytesSent] = static_cast<double>(packed_.size());
  v[kOctreeBytes] = static_cast<double>(octree_bytes_);
  v[kVerdictBytes] = static_cast<double>(frame_.stats.verdict_bytes);
  v[kSampleBytes] = static_cast<double>(setup_.volume.byte_size());
  v[kPeakBytes] = static_cast<double>(PeakResidentBytes());
  v[kHitPixels] = static_cast<double>(frame_.stats.relevant_rays);
  v[kPairs] = static_cast<double>(frame_.stats.ray_cube_pairs);
  for (int a = 0; a < 3; ++a)
    v[kCubeLo + a] = static_cast<double>(brick_.cubes.lo[a]), v[kCubeHi + a] = static_cast<double>(brick_.cubes.hi[a]);
  return Status();
}

std::string MpiRender::StatsText(const Frame& composite, const std::vector<double>& frames_ms,
                                 const std::vector<double>& ranks) const {
  auto j = nlohmann::json::parse(StatsJsonText(setup_, composite, frames_ms, octree_bytes_));
  // The whole grid's, not rank 0's brick's; the counters are the ranks' sums (each brick
  // counts the pairs of its own cubes, also behind another brick's hits).
  j["dims"] = {brick_.grid[0], brick_.grid[1], brick_.grid[2]};
  j["volume_bytes"] = static_cast<std::uint64_t>(brick_.grid[0] * brick_.grid[1] * brick_.grid[2]) * SampleBytes(setup_.volume.type());
  double pairs = 0, octree = 0, verdicts = 0;
  nlohmann::json per_rank = nlohmann::json::array();
  for (int r = 0; r < size_; ++r) {
    const double* v = &ranks[static_cast<std::size_t>(r) * kRankValues];
    pairs += v[kPairs], octree += v[kOctreeBytes], verdicts += v[kVerdictBytes];
    per_rank.push_back({{"rank", r},
                        {"cubes_lo", {v[kCubeLo], v[kCubeLo + 1], v[kCubeLo + 2]}},
                        {"cubes_hi", {v[kCubeHi], v[kCubeHi + 1], v[kCubeHi + 2]}},
                        {"render_ms", v[kRenderMs]},
                        {"send_ms", v[kSendMs]},
                        {"bytes_sent", v[kBytesSent]},
                        {"sample_bytes", v[kSampleBytes]},
                        {"octree_bytes", v[kOctreeBytes]},
                        {"verdict_bytes", v[kVerdictBytes]},
                        {"peak_resident_bytes", v[kPeakBytes]},
                        {"hit_pixels", v[kHitPixels]},
                        {"ray_cube_pairs", v[kPairs]}});
  }
  j["ray_cube_pairs"] = static_cast<std::int64_t>(pairs);
  j["pairs_per_relevant_ray"] = composite.stats.relevant_rays ? pairs / static_cast<double>(composite.stats.relevant_rays) : 0.0;
  j["octree_bytes"] = static_cast<std::uint64_t>(octree);
  j["verdict_bytes"] = static_cast<std::uint64_t>(verdicts);
  j["mpi"] = {{"ranks", size_},
              {"split", "k-d by cube count, cut across the view"},
              {"composite", "direct send to rank 0, front to back"},
              {"composite_ms", composite_ms_},
              {"per_rank", per_rank}};
  return j.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) + "\n";
}

void MpiRender::Report(const Frame& composite, const std::vector<double>& frames_ms, const std::vector<double>& ranks) const {
  const RenderOptions& opt = setup_.options;
  const auto& g = brick_.grid;
  std::printf("%s %lldx%lldx%lld %s, iso %g (%s), %dx%d, %s filter, walk %s, kernel %s, %d rank%s (k-d split by cube count)\n",
              in_.input.c_str(), static_cast<long long>(g[0]), static_cast<long long>(g[1]), static_cast<long long>(g[2]),
              std::string(SampleTypeName(setup_.volume.type())).c_str(), opt.iso, setup_.iso_source.c_str(), composite.width,
              composite.height, std::string(FilterName(opt.filter)).c_str(), std::string(WalkName(frame_.stats.walk)).c_str(),
              frame_.stats.kernel.c_str(), size_, size_ == 1 ? "" : "s");
  std::printf("frame time: median %.2f ms over %d frame%s (render, gather, composite and shading); relevant rays %lld\n",
              MedianOf(frames_ms), setup_.frames, setup_.frames == 1 ? "" : "s",
              static_cast<long long>(composite.stats.relevant_rays));
  for (int r = 0; r < size_; ++r) {
    const double* v = &ranks[static_cast<std::size_t>(r) * kRankValues];
    std::printf(
        "rank %d: cubes [%g,%g)x[%g,%g)x[%g,%g), samples %s, octree %s, verdicts %s, render %.2f ms, sent %.0f bytes, "
        "peak memory %s\n",
        r, v[kCubeLo], v[kCubeHi], v[kCubeLo + 1], v[kCubeHi + 1], v[kCubeLo + 2], v[kCubeHi + 2],
        ByteText(static_cast<std::uint64_t>(v[kSampleBytes])).c_str(), ByteText(static_cast<std::uint64_t>(v[kOctreeBytes])).c_str(),
        ByteText(static_cast<std::uint64_t>(v[kVerdictBytes])).c_str(), v[kRenderMs], v[kBytesSent],
        ByteText(static_cast<std::uint64_t>(v[kPeakBytes])).c_str());
  }
}

int MpiRender::Run() {
  Status s = Guarded([&] { return Parse(); });
  if (!(s = AgreeStatus(comm_, s)).ok()) return Fail(s);
  s = Guarded([&] { return Load(); });
  if (!(s = AgreeStatus(comm_, s)).ok()) return Fail(s);
  double range[2] = {brick_.value_min, -brick_.value_max};  // one MIN reduction for both ends
  MPI_Allreduce(MPI_IN_PLACE, range, 2, MPI_DOUBLE, MPI_MIN, comm_);
  brick_.value_min = range[0], brick_.value_max = -range[1];
  s = Guarded([&] {
    executor_ = MakeTileExecutor(setup_.threads);
    renderer_.emplace(setup_.volume, brick_);
    octree_bytes_ = renderer_->BuildAcceleration(setup_.options.filter, setup_.options.leaf_edge, &setup_.kernels);
    return Status();
  });
  if (!(s = AgreeStatus(comm_, s)).ok()) return Fail(s);
  Frame composite;
  std::vector<double> mine, frames_ms;
  for (int f = 0; f < setup_.frames; ++f) {
    MPI_Barrier(comm_);
    const auto t0 = Clock::now();
    if (!(s = RenderFrame(&composite, &mine)).ok()) return Fail(s);
    frames_ms.push_back(Ms(t0, Clock::now()));
  }
  const std::vector<double> ranks = GatherValues(comm_, mine);
  if (rank_ == 0) {
    Report(composite, frames_ms, ranks);
    s = Guarded([&] { return WriteRenderOutputs(setup_, composite, [&] { return StatsText(composite, frames_ms, ranks); }); });
  }
  if (!(s = AgreeStatus(comm_, s)).ok()) return Fail(s);
  return kExitOk;
}

int Main(int argc, char** argv, MPI_Comm comm) {
  int rank = 0;
  MPI_Comm_rank(comm, &rank);
  CLI::App app{"pcube_mpi: the isosurface of a volume rendered by bricks over MPI (mpirun -np N pcube_mpi render ...)"};
  app.require_subcommand(1);
  CLI::App* render = app.add_subcommand("render", "render an isosurface; the options and outputs of pcube render");
  InputOptions in;
  in.Add(render);
  RenderFlags flags;
  AddRenderOptions(render, &flags, false);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {  // every rank parses the same arguments: all fail alike
    if (e.get_exit_code() == 0) return rank == 0 ? app.exit(e) : 0;
    if (rank == 0) std::fprintf(stderr, "pcube_mpi: %s\n(run 'pcube_mpi render --help')\n", e.what());
    return kExitBadInput;
  }
  return MpiRender(comm, in, flags, *render).Run();
}

}  // namespace
}  // namespace pcube::cli

int main(int argc, char** argv) {
  MPI_Init(&argc, &argv);
  const int rc = pcube::cli::Main(argc, argv, MPI_COMM_WORLD);
  MPI_Finalize();
  return rc;
}
