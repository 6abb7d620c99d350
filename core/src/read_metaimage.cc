// MetaImage reader (ITK's .mhd/.mha): "Key = Value" header, raw or zlib-compressed samples,
// data in the same file (ElementDataFile = LOCAL) or in one detached file.
#include <algorithm>
#include <cmath>
#include <map>

#include <filesystem>

#include "io_common.h"

namespace pcube {
namespace {

using detail::Fail;

// MetaImage booleans: True/False (any case; 1/0 and yes/no as some writers spell them).
bool Boolean(const std::string& path, const char* key, const std::string& v) {
  const std::string l = detail::Lower(v);
  if (l == "true" || l == "1" || l == "yes") return true;
  if (l == "false" || l == "0" || l == "no") return false;
  Fail(path, std::string(key) + " must be True or False, got '" + v + "'");
}

Volume ReadMetaImageImpl(const std::string& path, const ReadOptions& options) {
  const std::uint64_t file_size = detail::FileSize(path);
  detail::HeaderLines lines(path);
  detail::HeaderFields fields(path);
  std::string line;
  std::uint64_t data_offset = 0;
  bool have_data_file = false;
  while (lines.Next(&line, "missing field 'ElementDataFile' before the data")) {
    if (detail::Trim(line).empty()) continue;
    const std::size_t eq = line.find('=');
    if (eq == std::string::npos) Fail(path, "malformed header line '" + line.substr(0, 80) + "' (expected 'Key = Value')");
    const std::string key = detail::Lower(detail::Trim(line.substr(0, eq)));
    fields.Add(key, detail::Trim(line.substr(eq + 1)), lines.line_number());
    if (key == "elementdatafile") {  // always the last header line
      have_data_file = true;
      data_offset = lines.offset();
      break;
    }
  }
  if (!have_data_file) Fail(path, "missing field 'ElementDataFile' (not a MetaImage header?)");
  auto field = [&](const std::string& name) { return fields.Find(name); };
  if (const std::string* ot = field("objecttype"); ot && detail::Lower(*ot) != "image") {
    Fail(path, "ObjectType '" + *ot + "' is not supported (expected Image)");
  }
  const std::string* nd = field("ndims");
  if (!nd) Fail(path, "missing field 'NDims'");
  if (*nd != "3") Fail(path, "NDims " + *nd + " is not supported (volumes must have 3 dimensions)");
  if (const std::string* ch = field("elementnumberofchannels"); ch && *ch != "1") {
    Fail(path, "ElementNumberOfChannels " + *ch + " is not supported (scalar volumes only)");
  }
  const std::string* ds = field("dimsize");
  if (!ds) Fail(path, "missing field 'DimSize'");
  std::vector<std::int64_t> sizes;
  if (!detail::ParseIntegers(*ds, 3, 1, std::int64_t{1} << 53, &sizes)) {
    Fail(path, "DimSize must hold 3 positive integers, got '" + *ds + "'");
  }
  const std::array<std::int64_t, 3> dims{sizes[0], sizes[1], sizes[2]};
  const std::string* et = field("elementtype");
  if (!et) Fail(path, "missing field 'ElementType'");
  SampleType type;
  const std::string etu = detail::Trim(*et);
  if (etu == "MET_UCHAR") type = SampleType::kUInt8;
  else if (etu == "MET_USHORT") type = SampleType::kUInt16;
  else if (etu == "MET_SHORT") type = SampleType::kInt16;
  else if (etu == "MET_FLOAT") type = SampleType::kFloat32;
  else Fail(path, "unsupported ElementType '" + etu + "' (supported: MET_UCHAR, MET_USHORT, MET_SHORT, MET_FLOAT)");
  const std::uint64_t bytes = detail::CheckedBytes(path, dims, type, options.max_voxels);
  std::array<double, 3> spacing{1, 1, 1};
  const std::string* sp = field("elementspacing");
  if (!sp) sp = field("elementsize");
  if (sp) {
    std::vector<double> v;
    if (!detail::ParseReals(*sp, 3, &v)) Fail(path, "ElementSpacing must hold 3 finite numbers, got '" + *sp + "'");
    spacing = {v[0], v[1], v[2]};
  }
  bool big_endian = false;
  const std::string* bo = field("elementbyteordermsb");
  const std::string* bo2 = field("binarydatabyteordermsb");
  if (bo && bo2 && Boolean(path, "ElementByteOrderMSB", *bo) != Boolean(path, "BinaryDataByteOrderMSB", *bo2)) {
    Fail(path, "ElementByteOrderMSB and BinaryDataByteOrderMSB disagree");
  }
  if (!bo) bo = bo2;
  if (bo) big_endian = Boolean(path, "ElementByteOrderMSB", *bo);
  if (const std::string* bin = field("binarydata"); bin && !Boolean(path, "BinaryData", *bin)) {
    Fail(path, "BinaryData = False (ASCII MetaImage) is not supported");
  }
  const std::string* cd = field("compresseddata");
  const bool compressed = cd && Boolean(path, "CompressedData", *cd);
  std::int64_t header_size = 0;
  if (const std::string* hs = field("headersize"); hs && !detail::ParseInteger(*hs, -1, std::int64_t{1} << 50, &header_size)) {
    Fail(path, "HeaderSize must be an integer ≥ -1, got '" + *hs + "'");
  }
  if (compressed && header_size != 0) Fail(path, "HeaderSize with CompressedData = True is not supported");

  const std::string& df = *field("elementdatafile");
  std::string data_path = path;
  if (detail::Lower(df) == "local") {
    if (data_offset > file_size) Fail(path, "truncated: no data after the header");
  } else {
    if (detail::Lower(df).rfind("list", 0) == 0 || df.find('%') != std::string::npos) {
      Fail(path, "multi-file ElementDataFile '" + df + "' is not supported");
    }
    data_path = detail::ResolveDataFile(path, df, options.allow_outside_data_files);
    data_offset = 0;
  }
  const std::uint64_t data_size = detail::FileSize(data_path);
  std::vector<std::uint8_t> raw;
  if (compressed) {
    std::uint64_t stored_size = data_size - std::min(data_offset, data_size);
    if (const std::string* cs = field("compresseddatasize")) {
      std::int64_t size = 0;
      if (!detail::ParseInteger(*cs, 0, std::int64_t{1} << 50, &size)) {
        Fail(path, "CompressedDataSize must be an integer ≥ 0, got '" + *cs + "'");
      }
      const auto declared = static_cast<std::uint64_t>(size);
      if (declared > stored_size) Fail(data_path, "truncated data: CompressedDataSize " + *cs + " exceeds the bytes present");
      stored_size = declared;
    }
    std::vector<std::uint8_t> stored = detail::ReadBytes(data_path, data_offset, stored_size);
    raw = detail::Inflate(data_path, stored.data(), stored.size(), bytes);
  } else {
    std::uint64_t offset = data_offset;
    if (header_size == -1) {
      if (data_size < bytes) Fail(data_path, "truncated data: need " + std::to_string(bytes) + " bytes");
      offset = data_size - bytes;
    } else if (header_size > 0) {
      offset += static_cast<std::uint64_t>(header_size);
    }
    return detail::ReadRawVolume(path, data_path, offset, dims, type, spacing, big_endian, options.region);
  }
  Volume v = detail::MakeVolume(path, dims, type, spacing, big_endian, std::move(raw));
  v.set_source_files(data_path == path ? std::vector<std::string>{path} : std::vector<std::string>{path, data_path});
  return detail::CutRegion(path, options.region, std::move(v));  // read whole, then cut
}

}  // namespace

Result<Volume> ReadMetaImage(const std::string& path, const ReadOptions& options) {
  return detail::Guarded(path, [&] { return ReadMetaImageImpl(path, options); });
}

Result<Volume> ReadRaw(const std::string& path, const RawLayout& layout, RegionRequest* region) {
  return detail::Guarded(path, [&] {
    const std::uint64_t bytes = detail::CheckedBytes(path, layout.dims, layout.type, std::int64_t{1} << 34);
    const std::uint64_t size = detail::FileSize(path);
    if (size != bytes) {
      detail::Fail(path, "file size " + std::to_string(size) + " bytes does not match --dims " + std::to_string(layout.dims[0]) + "," +
                             std::to_string(layout.dims[1]) + "," + std::to_string(layout.dims[2]) + " of " +
                             std::string(SampleTypeName(layout.type)) + " (" + std::to_string(bytes) + " bytes)");
    }
    return detail::ReadRawVolume(path, path, 0, layout.dims, layout.type, layout.spacing, layout.big_endian, region);
  });
}

Result<Volume> ReadVolumeFile(const std::string& path, const ReadOptions& options) {
  const std::string lower = detail::Lower(path);
  auto ends = [&](const char* ext) {
    const std::string e(ext);
    return lower.size() >= e.size() && lower.compare(lower.size() - e.size(), e.size(), e) == 0;
  };
  if (ends(".nrrd") || ends(".nhdr")) return ReadNrrd(path, options);
  if (ends(".mhd") || ends(".mha")) return ReadMetaImage(path, options);
  if (ends(".nii") || ends(".nii.gz") || ends(".hdr") || ends(".img") || ends(".hdr.gz") || ends(".img.gz"))
    return ReadNifti(path, options);
  std::error_code ec;
  if (ends(".dcm") || std::filesystem::is_directory(path, ec)) return ReadDicom(path, options);
  try {
    const std::uint64_t size = detail::FileSize(path);
    const auto head = detail::ReadBytes(path, 0, std::min<std::uint64_t>(size, 132));
    const std::string text(head.begin(), head.end());
    if (text.rfind("NRRD", 0) == 0) return ReadNrrd(path, options);
    if (text.size() == 132 && text.compare(128, 4, "DICM") == 0) return ReadDicom(path, options);
  } catch (const detail::ReadError& e) {
    return Status::Error(e.what());
  }
  return Status::Error(path +
                       ": unknown volume format (expected .nrrd, .nhdr, .mhd, .mha, .nii, .nii.gz, .hdr/.img, a DICOM file or folder; "
                       "for headerless raw data give --dims and --type)");
}

}  // namespace pcube
