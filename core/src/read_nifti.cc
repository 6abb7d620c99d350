// NIfTI-1 and NIfTI-2 (.nii, .nii.gz, .hdr/.img, and ANALYZE 7.5 .hdr/.img) with nifticlib
// (Debian's libnifti2-dev, whose nifti2_io reads both versions). The header is read and
// checked first; only then one 3-D volume of the samples (ReadOptions::frame of a 4-D file),
// after its size has been held to the file's (a header cannot make pcube allocate more than
// the file could hold). scl_slope/scl_inter are applied (the samples become float32); the
// qform and sform orientations are recorded as facts for `pcube info`.
#include <nifti2_io.h>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <memory>

#include "io_common.h"

namespace pcube {
namespace {

using detail::Fail;

struct NiftiFree {
  void operator()(nifti_image* n) const { nifti_image_free(n); }
};

bool EndsWith(const std::string& s, const std::string& e) {
  return s.size() >= e.size() && s.compare(s.size() - e.size(), e.size(), e) == 0;
}

// The samples of the datatype as stored, if pcube holds them as they are.
bool NativeType(int datatype, SampleType* type) {
  switch (datatype) {
    case DT_UINT8: *type = SampleType::kUInt8; return true;
    case DT_INT16: *type = SampleType::kInt16; return true;
    case DT_UINT16: *type = SampleType::kUInt16; return true;
    case DT_FLOAT32: *type = SampleType::kFloat32; return true;
    default: return false;
  }
}

// One stored sample as double, for the types converted to float32.
bool StoredValue(int datatype, const std::uint8_t* p, double* v) {
  auto get = [&](auto t) {
    std::memcpy(&t, p, sizeof t);
    *v = static_cast<double>(t);
    return true;
  };
  switch (datatype) {
    case DT_UINT8: return get(std::uint8_t{});
    case DT_INT8: return get(std::int8_t{});
    case DT_INT16: return get(std::int16_t{});
    case DT_UINT16: return get(std::uint16_t{});
    case DT_INT32: return get(std::int32_t{});
    case DT_UINT32: return get(std::uint32_t{});
    case DT_INT64: return get(std::int64_t{});
    case DT_UINT64: return get(std::uint64_t{});
    case DT_FLOAT32: return get(float{});
    case DT_FLOAT64: return get(double{});
    default: return false;
  }
}

std::string Number(double v) {
  char text[32];
  std::snprintf(text, sizeof text, "%.9g", v);
  return text;
}

// "i: Left-to-Right, j: Posterior-to-Anterior, k: Inferior-to-Superior" for an index-to-world matrix.
std::string AxesText(const nifti_dmat44& m) {
  int i = 0, j = 0, k = 0;
  nifti_dmat44_to_orientation(m, &i, &j, &k);
  return std::string("i ") + nifti_orientation_string(i) + ", j " + nifti_orientation_string(j) + ", k " + nifti_orientation_string(k);
}

}  // namespace

Result<Volume> ReadNifti(const std::string& path, const ReadOptions& options) {
  Result<Volume> whole = detail::Guarded(path, [&]() -> Result<Volume> {
    detail::FileSize(path);    // a regular file that exists, or the reader's own message
    nifti_set_debug_level(0);  // nifticlib prints its own complaints otherwise; ours name the file
    std::unique_ptr<nifti_image, NiftiFree> nim(nifti_image_read(path.c_str(), 0));
    if (!nim) Fail(path, "not a readable NIfTI or ANALYZE header (nifticlib could not read it, or its image file is missing)");
    const nifti_image& n = *nim;
    if (n.dim[0] < 1 || n.dim[0] > 7) Fail(path, "dim[0] = " + std::to_string(n.dim[0]) + " (must be 1 to 7)");
    for (int a = 5; a <= n.dim[0]; ++a)
      if (n.dim[a] > 1) Fail(path, "a " + std::to_string(n.dim[0]) + "-D image: pcube reads 3-D volumes and 4-D series of them");
    const std::array<std::int64_t, 3> dims{n.nx, n.ny, n.nz};
    if (n.nx < 2 || n.ny < 2 || n.nz < 2) {
      Fail(path, "a " + std::to_string(n.nx) + "×" + std::to_string(n.ny) + "×" + std::to_string(n.nz) +
                     " image is not a volume (every axis needs 2 samples or more; pcube renders 3-D volumes)");
    }
    const std::int64_t frames = n.dim[0] >= 4 ? std::max<std::int64_t>(1, n.nt) : 1;
    if (options.frame < 0 || options.frame >= frames) {
      Fail(path, "--frame " + std::to_string(options.frame) + ": the file holds " + std::to_string(frames) + " volume" +
                     (frames == 1 ? "" : "s") + " (0 to " + std::to_string(frames - 1) + ")");
    }
    SampleType stored = SampleType::kFloat32;
    const bool native = NativeType(n.datatype, &stored);
    double probe = 0;
    const std::uint8_t zero[8] = {};
    if (!native && !StoredValue(n.datatype, zero, &probe)) {
      Fail(path, std::string("datatype ") + nifti_datatype_string(n.datatype) +
                     " is not a scalar pcube reads (integers of 8 to 64 bits, float32, float64)");
    }
    if (n.nbyper < 1 || n.nbyper > 8) Fail(path, "bytes per voxel " + std::to_string(n.nbyper) + " for a scalar type");
    // One volume's bytes, against what the file can hold: uncompressed, the image file from the
    // data offset on; gzip, deflate's largest ratio (1032:1) of the compressed size.
    const std::uint64_t volume_bytes = detail::CheckedBytes(path, dims, SampleType::kUInt8, options.max_voxels) *
                                       static_cast<std::uint64_t>(n.nbyper);
    const std::string image_file = n.iname != nullptr ? n.iname : path;
    const std::uint64_t image_size = detail::FileSize(image_file);
    const std::uint64_t needed = volume_bytes * static_cast<std::uint64_t>(options.frame + 1);
    const bool compressed = EndsWith(detail::Lower(image_file), ".gz");
    const std::uint64_t offset = n.iname_offset > 0 ? static_cast<std::uint64_t>(n.iname_offset) : 0;
    if (!compressed && (image_size < offset || image_size - offset < needed)) {
      Fail(image_file, "holds " + std::to_string(image_size < offset ? 0 : image_size - offset) + " bytes of samples after offset " +
                           std::to_string(offset) + ", the header needs " + std::to_string(needed) + " (truncated file?)");
    }
    if (compressed && needed / 1032 > image_size) {
      Fail(image_file, "the header declares " + std::to_string(needed) + " bytes of samples, more than its " +
                           std::to_string(image_size) + " compressed bytes can hold");
    }
    std::array<double, 3> spacing{std::fabs(n.dx), std::fabs(n.dy), std::fabs(n.dz)};
    Volume::Facts facts;
    for (int a = 0; a < 3; ++a) {
      if (!std::isfinite(spacing[a])) Fail(path, "pixdim[" + std::to_string(a + 1) + "] is not finite");
      if (spacing[a] == 0) {
        spacing[a] = 1;
        facts.emplace_back("spacing", "pixdim[" + std::to_string(a + 1) + "] is 0: 1 used (give --spacing to set it)");
      }
    }
    // One volume, in the machine's byte order.
    std::int64_t select[8] = {0, -1, -1, -1, frames > 1 ? options.frame : -1, -1, -1, -1};
    void* data = nullptr;
    const std::int64_t got = nifti_read_collapsed_image(nim.get(), select, &data);
    std::unique_ptr<void, decltype(&std::free)> samples(data, &std::free);
    if (got < 0 || data == nullptr || static_cast<std::uint64_t>(got) != volume_bytes) {
      Fail(image_file, "could not read the samples (truncated or corrupt data)");
    }
    const auto* bytes = static_cast<const std::uint8_t*>(data);
    const bool scaled = n.scl_slope != 0 && std::isfinite(n.scl_slope) && std::isfinite(n.scl_inter) &&
                        !(n.scl_slope == 1 && n.scl_inter == 0);
    if (n.scl_slope != 0 && (!std::isfinite(n.scl_slope) || !std::isfinite(n.scl_inter))) {
      Fail(path, "scl_slope or scl_inter is not finite");
    }
    Volume v;
    if (native && !scaled) {
      v = detail::MakeVolume(path, dims, stored, spacing, false, std::vector<std::uint8_t>(bytes, bytes + volume_bytes));
    } else {
      v = Volume(dims, SampleType::kFloat32, spacing);
      auto* out = reinterpret_cast<float*>(v.bytes());
      const double slope = scaled ? n.scl_slope : 1, inter = scaled ? n.scl_inter : 0;
      const std::int64_t count = n.nx * n.ny * n.nz;
      for (std::int64_t i = 0; i < count; ++i) {
        double x = 0;
        StoredValue(n.datatype, bytes + i * n.nbyper, &x);
        x = x * slope + inter;
        if (!std::isfinite(x) || std::fabs(x) > std::numeric_limits<float>::max()) {
          Fail(path, "sample " + std::to_string(i) + " (" + Number(x) + " after scaling) does not fit float32");
        }
        out[i] = static_cast<float>(x);
      }
    }
    // The version as stored (nifti_image_read reports NIfTI-2 files in NIfTI-1 terms).
    int version = 1;
    std::free(nifti_read_header(path.c_str(), &version, 0));
    const bool pair = n.nifti_type == NIFTI_FTYPE_NIFTI1_2 || n.nifti_type == NIFTI_FTYPE_NIFTI2_2 || image_file != path;
    const std::string kind = n.nifti_type == NIFTI_FTYPE_ANALYZE
                                 ? "ANALYZE 7.5 (.hdr/.img)"
                                 : "NIfTI-" + std::to_string(version == 2 ? 2 : 1) + (pair ? " (.hdr/.img)" : "");
    facts.insert(facts.begin(), {"format", kind + (compressed ? ", gzip" : "")});
    std::string stored_text = nifti_datatype_string(n.datatype);
    if (scaled) stored_text += ", scl_slope " + Number(n.scl_slope) + ", scl_inter " + Number(n.scl_inter) + " applied";
    facts.emplace_back("stored as", stored_text + " → " + std::string(SampleTypeName(v.type())));
    if (frames > 1) {
      facts.emplace_back("frames", std::to_string(frames) + " volumes; volume " + std::to_string(options.frame) + " read (--frame N)");
    }
    facts.emplace_back(
        "qform", std::string(nifti_xform_string(n.qform_code)) + (n.qform_code > 0 ? ": " + AxesText(n.qto_xyz) : std::string()));
    facts.emplace_back(
        "sform", std::string(nifti_xform_string(n.sform_code)) + (n.sform_code > 0 ? ": " + AxesText(n.sto_xyz) : std::string()));
    v.set_name(path);
    std::vector<std::string> files{path};
    if (image_file != path) files.push_back(image_file);
    v.set_source_files(files);
    v.set_facts(std::move(facts));
    return v;
  });
  return detail::CutRegion(path, options.region, std::move(whole));  // read whole, then cut
}

}  // namespace pcube
