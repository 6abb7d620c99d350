// Volume file formats (NRRD, MetaImage, headerless raw), the built-in synthetic volumes, and
// the outputs (PNG image, AOV NRRD). Every error names the file and the problem.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "pcube/brick.h"
#include "pcube/status.h"
#include "pcube/volume.h"

namespace pcube {

// Options for headerless raw files (and the data-file checks of detached headers).
struct RawLayout {
  std::array<std::int64_t, 3> dims{0, 0, 0};
  SampleType type = SampleType::kUInt8;
  bool big_endian = false;
  std::array<double, 3> spacing{1, 1, 1};
};

// Reading part of a volume (a brick's samples, pcube_mpi). The reader calls `box` with the
// file's dims once the header is read, keeps only the samples of the box it returns (which must
// lie inside them), and sets `grid` to the dims. Raw data (NRRD's raw encoding, uncompressed
// MetaImage, headerless files) is read by offset, the box's rows only, never the whole file;
// compressed or ascii data and the other formats (NIfTI, DICOM) are read whole, then cut.
struct RegionRequest {
  std::function<Result<IndexBox>(const std::array<std::int64_t, 3>& dims)> box;
  std::array<std::int64_t, 3> grid{0, 0, 0};
};

struct ReadOptions {
  // Detached NRRD/MetaImage headers may only name data files in their own folder unless this
  // is set: pcube may run as a backend on headers it did not write.
  bool allow_outside_data_files = false;
  // Upper bound on the samples a header may declare (guards against absurd sizes).
  std::int64_t max_voxels = std::int64_t{1} << 34;
  // 4-D files (NIfTI): which 3-D volume to read.
  std::int64_t frame = 0;
  // DICOM folders: the Series Instance UID to read (empty: the series with the most files).
  std::string series;
  // Only part of the volume (above); null: all of it.
  RegionRequest* region = nullptr;
};

// NRRD (NRRD0001..NRRD0005): attached or detached ("data file:"), raw/gzip/ascii encodings,
// both endians; types uint8, uint16, int16, float32 (and their NRRD aliases); dimension 3.
Result<Volume> ReadNrrd(const std::string& path, const ReadOptions& options = {});
// MetaImage .mhd (detached, ElementDataFile) or .mha (ElementDataFile = LOCAL), raw or zlib.
Result<Volume> ReadMetaImage(const std::string& path, const ReadOptions& options = {});
// Headerless samples, x fastest; the file size must match the layout exactly.
Result<Volume> ReadRaw(const std::string& path, const RawLayout& layout, RegionRequest* region = nullptr);
// NIfTI-1/NIfTI-2 .nii, .nii.gz, .hdr/.img (and ANALYZE 7.5) with nifticlib: one 3-D volume
// (options.frame of a 4-D file), scl_slope/scl_inter applied (float32 then), pixdim as spacing;
// the format, stored type and qform/sform orientations as Volume::facts.
Result<Volume> ReadNifti(const std::string& path, const ReadOptions& options = {});
// A DICOM series with GDCM: `path` is its folder or one of its slice files. Slices ordered by
// position along the slice normal, spacing from the positions and Pixel Spacing, rescale
// applied, MONOCHROME1 inverted; irregular stacks (gantry tilt, missing or repeated slices,
// mixed sizes or orientations), single 2-D images, colour and multi-frame files refused with the
// reason. Series, modality, slice count and orientation as Volume::facts.
Result<Volume> ReadDicom(const std::string& path, const ReadOptions& options = {});
// Chooses the reader by extension: .nrrd/.nhdr → NRRD, .mhd/.mha → MetaImage, .nii, .nii.gz,
// .hdr, .img → NIfTI, .dcm or a folder or a file with DICOM's "DICM" preamble → DICOM.
Result<Volume> ReadVolumeFile(const std::string& path, const ReadOptions& options = {});

// Built-in volumes, by name: "ml" or "ml:N" (Marschner–Lobb, N³, default 41, iso 0.5),
// "blocks" or "blocks:N" (flat plateaus with sharp edges, uint8, default 64³, iso 100),
// "sphere" or "sphere:N" (smooth radial field, float32, default 32³, iso 0.5).
bool IsBuiltinName(const std::string& name);
// With a region: only its box's samples are computed (the same values as the whole volume's).
Result<Volume> MakeBuiltin(const std::string& name, RegionRequest* region = nullptr);
double BuiltinIsovalue(const std::string& name);
std::vector<std::string> BuiltinNames();

// Writes one file atomically, with the checks and temporary file of output_files.h (a regular
// file or a new name; renamed into place when complete), so a failure never leaves a partial
// output and never truncates an existing file.
Status WriteFileAtomic(const std::string& path, const std::vector<std::uint8_t>& bytes);

// 8-bit RGB PNG (libpng), rows top to bottom: `size` = 3·width·height bytes at `rgb`. kSmall:
// libpng's default filters and deflate level (files); kFast: the Sub filter and deflate level 1
// (pcube view's frames: faster to encode, somewhat larger).
enum class PngEncoding { kSmall, kFast };
Result<std::vector<std::uint8_t>> EncodePng(int width, int height, const std::uint8_t* rgb, std::size_t size,
                                            PngEncoding encoding = PngEncoding::kSmall);
Status WritePng(const std::string& path, int width, int height, const std::uint8_t* rgb, std::size_t size);
template <class Allocator>  // any std::vector of bytes (Frame::rgb is cache-line aligned)
Status WritePng(const std::string& path, int width, int height, const std::vector<std::uint8_t, Allocator>& rgb) {
  return WritePng(path, width, height, rgb.data(), rgb.size());
}

// Float NRRD with the given sizes (fastest first) and key/value lines, little-endian raw.
// NrrdFloatHeader is its header (line breaks in keys and values become spaces); the samples
// follow it.
std::vector<std::uint8_t> NrrdFloatHeader(const std::vector<std::int64_t>& sizes,
                                          const std::vector<std::pair<std::string, std::string>>& key_values);
Status WriteNrrdFloat(const std::string& path, const std::vector<std::int64_t>& sizes, const std::vector<float>& data,
                      const std::vector<std::pair<std::string, std::string>>& key_values);

}  // namespace pcube
