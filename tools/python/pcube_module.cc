// The Python module `pcube` (pybind11): numpy volumes in, images and hit buffers out.
//
// A Volume wraps a numpy array without copying it (pcube::Volume::Borrow, the array kept alive
// by the volume); a Renderer holds the volume and its octree; render() takes the CLI's render
// options by keyword and parses them with the CLI's own parser (tools/pcube), so that every
// option, default and message is the one `pcube render` has, and returns the frame's buffers as
// numpy arrays that view the frame (no copy) and its --stats JSON as a dict. The GIL is released
// while a frame renders.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cmath>
#include <cstring>
#include <map>
#include <set>
#include <memory>
#include <mutex>
#include <sstream>
#include <string>
#include <vector>

#include "cli.h"
#include "option_list.h"
#include "pcube/io.h"
#include "pcube/kernel_registry.h"
#include "pcube/parallel.h"
#include "pcube/render.h"

namespace py = pybind11;

namespace pcube::python {
namespace {

[[noreturn]] void ThrowValue(const std::string& message) { throw py::value_error(message); }

// A number as the CLI reads it back exactly (17 significant digits).
std::string Number(double v) {
  std::ostringstream s;
  s.precision(17);
  s << v;
  return s.str();
}

// A keyword argument as the CLI option's text: a sequence becomes "a,b,c", `size` (w, h) "WxH".
std::string OptionText(const std::string& key, const py::handle& value) {
  if (py::isinstance<py::str>(value)) return value.cast<std::string>();
  if (py::isinstance<py::bool_>(value)) ThrowValue(key + ": expected a value, got a bool");
  if (py::isinstance<py::int_>(value)) return std::to_string(value.cast<long long>());
  if (py::isinstance<py::float_>(value)) return Number(value.cast<double>());
  if (py::isinstance<py::sequence>(value)) {
    std::string text;
    const std::string separator = key == "size" ? "x" : ",";
    for (const py::handle item : value.cast<py::sequence>()) {
      if (!text.empty()) text += separator;
      text += py::isinstance<py::int_>(item) ? std::to_string(item.cast<long long>()) : Number(item.cast<double>());
    }
    return text;
  }
  return py::str(value).cast<std::string>();
}

using cli::ViewOf;

class PyVolume {
 public:
  // A C-contiguous numpy array of uint8, uint16, int16 or float32, shape (nz, ny, nx).
  PyVolume(const py::array& array, const std::array<double, 3>& spacing) : array_(array) {
    const py::dtype dtype = array.dtype();
    SampleType type;
    if (dtype.is(py::dtype::of<std::uint8_t>())) {
      type = SampleType::kUInt8;
    } else if (dtype.is(py::dtype::of<std::uint16_t>())) {
      type = SampleType::kUInt16;
    } else if (dtype.is(py::dtype::of<std::int16_t>())) {
      type = SampleType::kInt16;
    } else if (dtype.is(py::dtype::of<float>())) {
      type = SampleType::kFloat32;
    } else {
      ThrowValue("Volume: dtype " + py::str(static_cast<const py::handle&>(dtype)).cast<std::string>() +
                 " is not supported (uint8, uint16, int16 or float32, in native byte order)");
    }
    if (array.ndim() != 3) ThrowValue("Volume: the array must have 3 dimensions (nz, ny, nx), not " + std::to_string(array.ndim()));
    if (array.size() == 0) ThrowValue("Volume: the array is empty");
    if (!(array.flags() & py::array::c_style)) {
      ThrowValue("Volume: the array must be C-contiguous (numpy.ascontiguousarray makes a contiguous copy)");
    }
    if (Status s = CheckSpacing(spacing); !s.ok()) ThrowValue("Volume: " + s.message());
    if (type == SampleType::kFloat32) {
      const float* p = static_cast<const float*>(array.data());
      for (py::ssize_t i = 0; i < array.size(); ++i)
        if (!std::isfinite(p[i])) {
          const auto x = i % array.shape(2), y = (i / array.shape(2)) % array.shape(1), z = i / (array.shape(2) * array.shape(1));
          ThrowValue("Volume: the array has a NaN or infinite sample at [" + std::to_string(z) + ", " + std::to_string(y) + ", " +
                     std::to_string(x) + "] (z, y, x)");
        }
    }
    // The array stays alive while any pcube::Volume made from it does; its reference is dropped
    // under the GIL, whichever thread drops the last volume.
    PyObject* held = array.ptr();
    Py_INCREF(held);
    std::shared_ptr<const void> owner(held, [](const void* o) {
      if (!Py_IsInitialized()) return;  // the interpreter has ended: nothing left to release
      py::gil_scoped_acquire gil;
      Py_DECREF(static_cast<PyObject*>(const_cast<void*>(o)));
    });
    const std::array<std::int64_t, 3> dims{array.shape(2), array.shape(1), array.shape(0)};
    auto v = Volume::Borrow(dims, type, spacing, array.data(), static_cast<std::size_t>(array.nbytes()), std::move(owner));
    if (!v.ok()) ThrowValue("Volume: " + v.status().message());
    volume_ = std::make_shared<Volume>(std::move(v).value());
    volume_->set_name("numpy array");
  }
  // A volume read by pcube: its samples are exposed as an array that keeps it alive.
  explicit PyVolume(Volume&& read) : volume_(std::make_shared<Volume>(std::move(read))) {}

  const std::shared_ptr<Volume>& volume() const { return volume_; }
  Volume View() const { return ViewOf(volume_); }
  py::object array() {
    if (!array_) {
      const auto& d = volume_->dims();
      const std::vector<py::ssize_t> shape{d[2], d[1], d[0]};
      auto* keep = new std::shared_ptr<Volume>(volume_);
      py::capsule base(keep, [](void* p) { delete static_cast<std::shared_ptr<Volume>*>(p); });
      py::dtype dtype = volume_->type() == SampleType::kUInt8    ? py::dtype::of<std::uint8_t>()
                        : volume_->type() == SampleType::kUInt16 ? py::dtype::of<std::uint16_t>()
                        : volume_->type() == SampleType::kInt16  ? py::dtype::of<std::int16_t>()
                                                                 : py::dtype::of<float>();
      array_ = py::array(dtype, shape, volume_->bytes(), base);
    }
    return array_;
  }

 private:
  py::object array_;  // the wrapped array, or (read volumes) a view made on first use; null until then
  std::shared_ptr<Volume> volume_;
};

// The CLI's render options from keyword arguments, each given to the `pcube render` option of
// its name (--k, underscores as dashes) as that option's own parse would: the text added as the
// option's result and its callback run, which converts, validates and stores it in the flags.
// True is a flag given, False or None an option left out, a list of clip_planes one
// --clip-plane each. `fixed`: options the caller sets itself (the renderer's filter and iso).
// Then the CLI's ParseRenderOptions checks and converts them, with its messages.
// render()'s keyword arguments as the render subcommand's options (cli::RenderOptionList).
class KeywordParser {
 public:
  Status Parse(const py::kwargs& kwargs, const cli::OptionPairs& fixed, cli::RenderSetup* setup) {
    cli::OptionPairs options;
    auto add = [&](const std::string& option, const std::string& text) -> Status {
      if (!list_.Has(option)) return Status::Error(option.substr(2) + ": not an option of render() (see help(pcube.Renderer))");
      options.emplace_back(option, text);
      return Status();
    };
    for (const auto& [key_handle, value] : kwargs) {
      const std::string key = key_handle.cast<std::string>();
      for (const char* f : {"filter", "prefilter", "iso"})
        if (key == f) return Status::Error(key + ": set when the Renderer is made or as render()'s first argument");
      for (const char* f : {"out", "aov", "stats", "frames", "input", "dims", "type", "endian", "allow_outside_data"})
        if (key == f) return Status::Error(key + ": not a render() option (the frame is returned; read volumes with pcube.read)");
      std::string option = "--" + key;
      for (char& c : option)
        if (c == '_') c = '-';
      if (key == "clip_planes" || key == "clip_plane") {
        for (const py::handle plane : value.cast<py::sequence>()) PCUBE_RETURN_IF_ERROR(add("--clip-plane", OptionText(key, plane)));
        continue;
      }
      if (value.is_none() || (py::isinstance<py::bool_>(value) && !value.cast<bool>())) continue;
      PCUBE_RETURN_IF_ERROR(add(option, py::isinstance<py::bool_>(value) ? "" : OptionText(key, value)));
    }
    options.insert(options.end(), fixed.begin(), fixed.end());
    return list_.Parse(options, setup);
  }

 private:
  cli::RenderOptionList list_;
};

py::object JsonToPython(const std::string& text) {
  // Made once and never destroyed: a static py::object would be released after the interpreter.
  static const py::object* loads = new py::object(py::module_::import("json").attr("loads"));
  return (*loads)(text);
}

// What a frame's --stats JSON is made of, kept with the frame and turned into the dict on the
// first access of Frame.stats (building it costs more than a call may).
struct StatsSource {
  cli::RenderSetup setup;
  std::size_t octree_bytes = 0;
};

class PyFrame {
 public:
  PyFrame(std::shared_ptr<Frame> frame, std::shared_ptr<StatsSource> source) : frame_(std::move(frame)), source_(std::move(source)) {}
  // A view of one of the frame's buffers, which the array keeps alive.
  template <typename T>
  py::array View(const T* data, std::vector<py::ssize_t> shape) const {
    auto* keep = new std::shared_ptr<Frame>(frame_);
    py::capsule base(keep, [](void* p) { delete static_cast<std::shared_ptr<Frame>*>(p); });
    return py::array_t<T>(shape, data, base);
  }
  py::array image() const { return View(frame_->rgb.data(), {frame_->height, frame_->width, 3}); }
  py::array hit() const { return View(frame_->hit.data(), {frame_->height, frame_->width}); }
  py::array t() const { return View(frame_->t.data(), {frame_->height, frame_->width}); }
  py::array position() const { return View(frame_->position.data(), {frame_->height, frame_->width, 3}); }
  py::array normal() const { return View(frame_->normal.data(), {frame_->height, frame_->width, 3}); }
  py::object stats() {
    if (!stats_) {
      stats_ = JsonToPython(cli::StatsJsonText(source_->setup, *frame_, {frame_->stats.total_ms}, source_->octree_bytes));
      source_.reset();
    }
    return stats_;
  }
  py::bytes Png() const {
    auto png = EncodePng(frame_->width, frame_->height, frame_->rgb.data(), frame_->rgb.size());
    if (!png.ok()) ThrowValue(png.status().message());
    return py::bytes(reinterpret_cast<const char*>(png->data()), png->size());
  }

 private:
  std::shared_ptr<Frame> frame_;
  std::shared_ptr<StatsSource> source_;
  py::object stats_;
};

class PyRenderer {
 public:
  PyRenderer(std::shared_ptr<PyVolume> volume, const std::string& filter, bool prefilter) : source_(std::move(volume)) {
    auto parsed = ParseFilter(filter);
    if (!parsed.ok()) ThrowValue("filter: " + parsed.status().message());
    filter_ = filter;
    prefilter_ = prefilter;
    base_.volume = source_->View();
    base_.prefilter = prefilter;
    if (prefilter) {
      if (parsed.value() != Filter::kQuadratic) ThrowValue("--prefilter: applies to the quadratic filter only");
      Status s;
      {
        py::gil_scoped_release release;
        s = cli::PrefilterSetupVolume(&base_);
      }
      if (!s.ok()) ThrowValue(s.message());
      base_.volume = ViewOf(std::make_shared<Volume>(std::move(base_.volume)));  // the coefficients, shared
    }
    renderer_ = std::make_unique<Renderer>(base_.volume);
    // The octree of the default leaf size now, with the best kernels (the same codes as any
    // kernel's), so that the first frame costs what the others do.
    py::gil_scoped_release building;
    renderer_->BuildAcceleration(parsed.value(), RenderOptions().leaf_edge, &KernelsNamed("auto"));
  }

  PyFrame Render(double iso, const py::kwargs& kwargs) {
    auto source = std::make_shared<StatsSource>();
    std::shared_ptr<Frame> frame = RenderFrame(iso, kwargs, &source->setup, &source->octree_bytes);
    source->setup.volume = source_->View();  // the stats name the samples the user gave
    return PyFrame(std::move(frame), std::move(source));
  }

  // The frame of `iso` and the keyword options; *setup: the options as parsed.
  std::shared_ptr<Frame> RenderFrame(double iso, const py::kwargs& kwargs, cli::RenderSetup* out, std::size_t* octree_bytes) {
    // One parser per renderer: building the command line's hundred-odd options would cost each
    // call more than the call may.
    if (!parser_) parser_ = std::make_unique<KeywordParser>();
    cli::RenderSetup& setup = *out;
    setup.kernels = kernels_, setup.kernel_name = kernel_name_;  // ParseRenderOptions makes new ones only for another name
    Status s = parser_->Parse(kwargs, {{"--iso", Number(iso)}, {"--filter", filter_}}, &setup);
    if (!s.ok()) ThrowValue(s.message());
    kernels_ = setup.kernels, kernel_name_ = setup.kernel_name;
    setup.iso_source = "given";
    setup.prefilter = prefilter_;
    setup.volume = base_.volume;  // a view: no copy
    if (!(s = cli::CheckRunMemory(setup, 1)).ok()) ThrowValue(s.message());
    auto frame = std::make_shared<Frame>();
    {
      py::gil_scoped_release while_rendering;
      std::lock_guard<std::mutex> lock(mutex_);  // a Renderer's frames must not overlap
      *octree_bytes = renderer_->BuildAcceleration(setup.options.filter, setup.options.leaf_edge, &setup.kernels);
      s = renderer_->Render(setup.options, setup.kernels, Executor(setup.threads), frame.get());
    }
    if (!s.ok()) ThrowValue(s.message());
    return frame;
  }

  std::shared_ptr<PyVolume> volume() const { return source_; }

 private:
  // One executor per thread count, kept: making a TBB arena per frame would cost each call.
  TileExecutor& Executor(int threads) {
    auto& e = executors_[threads];
    if (!e) e = MakeTileExecutor(threads);
    return *e;
  }

  std::shared_ptr<PyVolume> source_;
  std::string filter_;
  bool prefilter_ = false;
  cli::RenderSetup base_;  // the volume the renderer holds (the coefficients with prefilter)
  std::unique_ptr<Renderer> renderer_;
  std::map<int, std::unique_ptr<TileExecutor>> executors_;
  std::unique_ptr<KeywordParser> parser_;
  Kernels kernels_;  // the last frame's, and their name
  std::string kernel_name_;
  std::mutex mutex_;
};

std::shared_ptr<PyVolume> Read(const std::string& path, const py::kwargs& layout) {
  cli::InputOptions in;
  in.input = path;
  for (const auto& [key_handle, value] : layout) {
    const std::string key = key_handle.cast<std::string>();
    if (key == "dims") {
      in.dims = OptionText(key, value);
    } else if (key == "type") {
      in.type = value.cast<std::string>();
    } else if (key == "endian") {
      in.endian = value.cast<std::string>();
    } else if (key == "spacing") {
      in.spacing = OptionText(key, value);
    } else if (key == "allow_outside_data") {
      in.allow_outside_data = value.cast<bool>();
    } else if (key == "frame") {
      in.frame = value.cast<std::int64_t>();
    } else if (key == "series") {
      in.series = value.cast<std::string>();
    } else {
      ThrowValue("read: unknown argument '" + key + "' (dims, type, endian, spacing, allow_outside_data, frame, series)");
    }
  }
  cli::InputPlan plan;
  if (Status s = cli::ParseInputOptions(in, &plan); !s.ok()) ThrowValue(s.message());
  Result<Volume> v = Status::Error("");
  {
    py::gil_scoped_release release;
    v = cli::LoadInput(plan);
  }
  if (!v.ok()) {
    PyErr_SetString(PyExc_OSError, v.status().message().c_str());
    throw py::error_already_set();
  }
  return std::make_shared<PyVolume>(std::move(v).value());
}

// `pcube verify` on a volume: the frame of `kernel` (a keyword option, default auto) against
// that of `against`, the figures VerifyFigures holds and both frame times.
py::dict Verify(const std::shared_ptr<PyVolume>& volume, double iso, const std::string& against, double tolerance, std::string filter,
                bool prefilter, const py::kwargs& kwargs) {
  if (Status s = cli::CheckVerifyFlags({against, tolerance}); !s.ok()) ThrowValue(s.message());
  PyRenderer renderer(volume, filter, prefilter);
  py::kwargs reference_options;
  for (const auto& [key, value] : kwargs) reference_options[key] = value;
  reference_options["kernel"] = against;
  cli::RenderSetup test_setup, reference_setup;
  std::size_t bytes = 0;
  const auto test = renderer.RenderFrame(iso, kwargs, &test_setup, &bytes);
  const auto reference = renderer.RenderFrame(iso, reference_options, &reference_setup, &bytes);
  const cli::VerifyFigures v = cli::CompareFrames(*reference, *test, tolerance);
  py::dict d;
  d["kernel"] = test->stats.kernel;
  d["against"] = reference->stats.kernel;
  d["reference_hits"] = v.reference_hits;
  d["hits"] = v.hits;
  d["coverage_differs"] = v.coverage;
  d["common_hits"] = v.common_hits;
  d["positions_beyond_tolerance"] = v.far;
  d["position_max"] = v.position_max;
  d["position_p99"] = v.position_p99;
  d["position_rms"] = v.position_rms;
  d["normal_max_deg"] = v.normal_max_deg;
  d["normal_p99_deg"] = v.normal_p99_deg;
  d["pixels_differ"] = v.pixels_differ;
  d["max_pixel_difference"] = v.max_pixel;
  d["ms"] = test->stats.total_ms;
  d["against_ms"] = reference->stats.total_ms;
  d["tolerance"] = tolerance;
  d["pass"] = v.pass;
  return d;
}

}  // namespace
}  // namespace pcube::python

PYBIND11_MODULE(pcube, m) {
  using namespace pcube;
  using namespace pcube::python;
  m.doc() =
      "pcube: isosurfaces of volume data with the C1 quadratic B-spline parametric cubes of Mora, Jessel and Caubet "
      "(Eurographics 2001). Volume wraps a numpy array, Renderer renders it, Frame holds the image and hit buffers.";
  m.attr("__version__") = PCUBE_VERSION;
  py::class_<PyVolume, std::shared_ptr<PyVolume>>(m, "Volume", R"doc(
A volume of samples on a regular grid, wrapping a numpy array without copying it.

Volume(array, spacing=(1, 1, 1)): `array` is a C-contiguous numpy array of uint8, uint16, int16
or float32 with shape (nz, ny, nx): numpy's last axis is pcube's x, the fastest in memory, so
sample array[k, j, i] is voxel (i, j, k). `spacing` is (sx, sy, sz), the voxel size along x, y, z.
The array is kept alive by the volume and must not be resized; changing its values changes what
later frames show (build a new Renderer: the octree holds bounds of the old values). Other
dtypes, arrays that are not C-contiguous, NaN or infinite samples and empty arrays raise
ValueError.)doc")
      .def(py::init<const py::array&, const std::array<double, 3>&>(), py::arg("array"),
           py::arg("spacing") = std::array<double, 3>{1, 1, 1})
      .def_property_readonly("array", &PyVolume::array, "the samples as numpy (nz, ny, nx), the same memory: no copy")
      .def_property_readonly(
          "dims", [](const PyVolume& v) { return v.volume()->dims(); }, "(nx, ny, nz)")
      .def_property_readonly(
          "spacing", [](const PyVolume& v) { return v.volume()->spacing(); }, "(sx, sy, sz)")
      .def_property_readonly("dtype", [](const PyVolume& v) { return std::string(SampleTypeName(v.volume()->type())); })
      .def("__repr__", [](const PyVolume& v) {
        const auto& d = v.volume()->dims();
        return "<pcube.Volume " + std::to_string(d[0]) + "x" + std::to_string(d[1]) + "x" + std::to_string(d[2]) + " " +
               std::string(SampleTypeName(v.volume()->type())) + ">";
      });
  m.def("read", &Read, py::arg("path"), R"doc(
read(path, dims=None, type="uint8", endian="little", spacing=None, allow_outside_data=False,
     frame=0, series=None) -> Volume

Reads a volume file (.nrrd, .nhdr, .mhd, .mha, .nii, .nii.gz, .hdr/.img; raw with
dims=(x, y, z)), a DICOM series (its folder or one slice; series="UID" picks one of several),
or makes a built-in volume ("ml", "ml:64", "blocks", "sphere"). frame: the volume of a 4-D
NIfTI file. Bad arguments raise ValueError, a file that cannot
be read OSError, each with pcube's message.)doc");
  py::class_<PyFrame>(m, "Frame", R"doc(
One rendered frame. Every array views the frame's own memory (no copy) and keeps it alive.
image: (H, W, 3) uint8 sRGB. hit: (H, W) uint8, 0 miss, 1 surface, 2-4 a cap on a face of the
domain or the clip box perpendicular to x/y/z, 5 a cap at the near depth, 6+i a cap on clip
plane i. t: (H, W) float32, the ray parameter of the hit. position, normal: (H, W, 3) float32,
the hit point and the unit gradient in index coordinates. t, position and normal are 0 where
nothing was hit. stats: the dict `pcube render --stats` writes.)doc")
      .def_property_readonly("image", &PyFrame::image)
      .def_property_readonly("hit", &PyFrame::hit)
      .def_property_readonly("t", &PyFrame::t)
      .def_property_readonly("position", &PyFrame::position)
      .def_property_readonly("normal", &PyFrame::normal)
      .def_property_readonly("stats", &PyFrame::stats, "the --stats JSON of `pcube render` as a dict (made on first access)")
      .def("png", &PyFrame::Png, "the image as PNG bytes (the encoder `pcube render --out` uses)");
  py::class_<PyRenderer>(m, "Renderer", R"doc(
Renderer(volume, filter="quadratic", prefilter=False): holds the volume (alive) and its octree,
built here for the default leaf size (another leaf= builds its own on first use) and kept. prefilter=True renders the
interpolating spline (the coefficients are computed here, once).

render(iso, **options) -> Frame takes every option of `pcube render` by keyword, named as on
the command line without the dashes (underscores for dashes): size=512 or (width, height),
dir=(x, y, z), up=, azimuth=, elevation=, zoom=, camera="perspective", eye=, look_at=, fov=,
near=, clip_box=(x0, y0, z0, x1, y1, z1), clip_planes=[(a, b, c, d), ...], rays=, walk=, roots=,
crossing=, steps=, precision=, kernel="auto", threads=0 (all cores), tile=, leaf=, light=,
material=, background=, depth_cue=, max_memory=, and the experimental switches. A bad option
raises ValueError with the CLI's message. The GIL is released while the frame renders; one
Renderer renders one frame at a time (other threads wait), separate Renderers in parallel.)doc")
      .def(py::init<std::shared_ptr<PyVolume>, const std::string&, bool>(), py::arg("volume"), py::arg("filter") = "quadratic",
           py::arg("prefilter") = false)
      .def("render", &PyRenderer::Render, py::arg("iso"))
      .def_property_readonly("volume", &PyRenderer::volume);
  m.def("verify", &Verify, py::arg("volume"), py::arg("iso"), py::arg("against") = "scalar", py::arg("tolerance") = 1e-4,
        py::arg("filter") = "quadratic", py::arg("prefilter") = false, R"doc(
verify(volume, iso, against="scalar", tolerance=1e-4, filter="quadratic", prefilter=False, **options) -> dict

`pcube verify`: the frame of options["kernel"] (default auto, the best SIMD target) against the
frame of `against`, with the render options of Renderer.render. Returns the figures the CLI
prints: hits, coverage differences, hit-position and normal differences, pixel differences,
both frame times, and pass (coverage and positions beyond `tolerance` voxels each on at most
0.05% of the hits + 1).)doc");
  m.def(
      "targets",
      [] {
        py::list out;
        for (const KernelTarget& t : KernelTargets()) {
          py::dict d;
          d["name"] = t.name;
          d["supported"] = t.supported;
          out.append(d);
        }
        return out;
      },
      "the compiled Highway targets, best first, and whether this CPU runs them (kernel= takes the names)");
}
