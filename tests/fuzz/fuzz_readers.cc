// Fuzz targets of the volume readers (fuzz_targets.h). A reader either returns a volume that
// matches what it promises or an error that names the file; anything else is a bug.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string_view>

#include "fuzz_targets.h"
#include "pcube/io.h"

namespace pcube::fuzz {
namespace {

void WriteFile(const std::string& path, std::string_view bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

// Writes the header (and the detached data after "@@data@@") and returns the header's path.
std::string WriteHeaderAndData(const std::uint8_t* data, std::size_t size, const char* header_name) {
  const std::string_view all(reinterpret_cast<const char*>(data), size);
  const std::string_view mark = "\n@@data@@\n";
  const std::size_t split = all.find(mark);
  const std::string header = ScratchFolder() + "/" + header_name;
  const std::string detached = ScratchFolder() + "/d.raw";
  WriteFile(header, all.substr(0, split));
  if (split != std::string_view::npos) {
    WriteFile(detached, all.substr(split + mark.size()));
  } else {
    std::remove(detached.c_str());
  }
  return header;
}

// What a successful read must satisfy whatever the input was.
void CheckVolume(const Result<Volume>& v) {
  if (!v.ok()) {
    // Every error names the file it is about.
    if (v.status().message().find(ScratchFolder()) == std::string::npos) std::abort();
    return;
  }
  std::uint64_t voxels = 1;
  for (std::int64_t d : v->dims()) {
    if (d < 1) std::abort();
    voxels *= static_cast<std::uint64_t>(d);
  }
  if (v->byte_size() != voxels * SampleBytes(v->type())) std::abort();
  for (double s : v->spacing())
    if (!(s > 0) || !std::isfinite(s)) std::abort();
  // Touch every sample: a wrong size would show up under AddressSanitizer.
  double sum = 0;
  for (std::uint64_t i = 0; i < voxels; ++i) sum += v->AtIndex(static_cast<std::int64_t>(i));
  if (!std::isfinite(sum)) std::abort();  // NaN and Inf samples are rejected by the readers
}

}  // namespace

const std::string& ScratchFolder() {
  static const std::string folder = [] {
    const char* base = std::getenv("TMPDIR");
    std::string pattern = std::string(base && *base ? base : "/tmp") + "/pcube-fuzz-XXXXXX";
    if (!mkdtemp(pattern.data())) std::abort();
    static const std::string keep = pattern;
    std::atexit([] {
      std::error_code ec;
      std::filesystem::remove_all(keep, ec);
    });
    return pattern;
  }();
  return folder;
}

int FuzzNrrd(const std::uint8_t* data, std::size_t size) {
  const std::string path = WriteHeaderAndData(data, size, "in.nrrd");
  CheckVolume(ReadNrrd(path));
  return 0;
}

int FuzzMetaImage(const std::uint8_t* data, std::size_t size) {
  const std::string path = WriteHeaderAndData(data, size, "in.mhd");
  CheckVolume(ReadMetaImage(path));
  return 0;
}

int FuzzNifti(const std::uint8_t* data, std::size_t size) {
  // gzip input (1f 8b) as .nii.gz, so that the compressed path is fuzzed too.
  const bool gz = size >= 2 && data[0] == 0x1f && data[1] == 0x8b;
  const std::string path = ScratchFolder() + (gz ? "/in.nii.gz" : "/in.nii");
  std::remove((ScratchFolder() + (gz ? "/in.nii" : "/in.nii.gz")).c_str());
  WriteFile(path, std::string_view(reinterpret_cast<const char*>(data), size));
  CheckVolume(ReadNifti(path));
  return 0;
}

int FuzzDicom(const std::uint8_t* data, std::size_t size) {
  // Up to 8 files of one folder, split by "@@file@@" lines, read as a series.
  const std::string folder = ScratchFolder() + "/dicom";
  std::error_code ec;
  std::filesystem::remove_all(folder, ec);
  std::filesystem::create_directories(folder);
  std::string_view rest(reinterpret_cast<const char*>(data), size);
  const std::string_view mark = "\n@@file@@\n";
  for (int i = 0; i < 8 && !rest.empty(); ++i) {
    const std::size_t split = rest.find(mark);
    WriteFile(folder + "/s" + std::to_string(i) + ".dcm", rest.substr(0, split));
    rest = split == std::string_view::npos ? std::string_view() : rest.substr(split + mark.size());
  }
  CheckVolume(ReadDicom(folder));
  return 0;
}

int FuzzRaw(const std::uint8_t* data, std::size_t size) {
  if (size < 8) return 0;
  RawLayout layout;
  for (int a = 0; a < 3; ++a) layout.dims[a] = 1 + data[a] % 64;
  constexpr SampleType kTypes[] = {SampleType::kUInt8, SampleType::kUInt16, SampleType::kInt16, SampleType::kFloat32};
  layout.type = kTypes[data[3] % 4];
  layout.big_endian = data[4] & 1;
  layout.spacing = {1.0 + data[5] / 16.0, 1.0 + data[6] / 16.0, 1.0 + data[7] / 16.0};
  const std::string path = ScratchFolder() + "/in.raw";
  WriteFile(path, std::string_view(reinterpret_cast<const char*>(data + 8), size - 8));
  CheckVolume(ReadRaw(path, layout));
  return 0;
}

}  // namespace pcube::fuzz
