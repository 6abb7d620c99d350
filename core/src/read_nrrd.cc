// NRRD reader (teem's format, NRRD0001–NRRD0005): attached and detached headers, raw, gzip and
// ascii encodings, little and big endian.
#include <cmath>
#include <fstream>
#include <map>
#include <sstream>

#include "io_common.h"

namespace pcube {
namespace {

using detail::Fail;

bool NrrdType(const std::string& t, SampleType* out) {
  static const std::map<std::string, SampleType> kTypes = {
      {"uchar", SampleType::kUInt8},          {"unsigned char", SampleType::kUInt8},
      {"uint8", SampleType::kUInt8},          {"uint8_t", SampleType::kUInt8},
      {"ushort", SampleType::kUInt16},        {"unsigned short", SampleType::kUInt16},
      {"unsigned short int", SampleType::kUInt16}, {"uint16", SampleType::kUInt16},
      {"uint16_t", SampleType::kUInt16},      {"short", SampleType::kInt16},
      {"short int", SampleType::kInt16},      {"signed short", SampleType::kInt16},
      {"signed short int", SampleType::kInt16}, {"int16", SampleType::kInt16},
      {"int16_t", SampleType::kInt16},        {"float", SampleType::kFloat32}};
  auto it = kTypes.find(t);
  if (it == kTypes.end()) return false;
  *out = it->second;
  return true;
}

// Parses "(a,b,c) (d,e,f) (g,h,i)" into the lengths of the three vectors.
bool SpaceDirections(const std::string& s, std::array<double, 3>* spacing) {
  std::vector<double> lengths;
  std::size_t pos = 0;
  while ((pos = s.find('(', pos)) != std::string::npos) {
    const std::size_t end = s.find(')', pos);
    if (end == std::string::npos) return false;
    std::vector<double> v;
    if (!detail::ParseNumbers(s.substr(pos + 1, end - pos - 1), &v) || v.size() != 3) return false;
    lengths.push_back(std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]));
    pos = end + 1;
  }
  if (lengths.size() != 3) return false;
  *spacing = {lengths[0], lengths[1], lengths[2]};
  return true;
}

Volume ReadNrrdImpl(const std::string& path, const ReadOptions& options) {
  const std::uint64_t file_size = detail::FileSize(path);
  // The header is text ending at the first empty line (or at the end of a detached header).
  const std::uint64_t head_bytes = std::min<std::uint64_t>(file_size, 1 << 20);
  std::vector<std::uint8_t> head = detail::ReadBytes(path, 0, head_bytes);
  std::string text(head.begin(), head.end());
  if (text.rfind("NRRD000", 0) != 0 || text.size() < 8 || text[7] < '1' || text[7] > '5') {
    Fail(path, "not a NRRD file (missing the NRRD0001..NRRD0005 magic line)");
  }
  std::map<std::string, std::string> fields;
  std::size_t pos = text.find('\n');
  if (pos == std::string::npos) Fail(path, "header ends after the magic line");
  ++pos;
  std::uint64_t data_offset = 0;
  bool blank_found = false;
  while (pos < text.size()) {
    std::size_t end = text.find('\n', pos);
    if (end == std::string::npos) {
      if (head_bytes < file_size) Fail(path, "header line longer than 1 MiB or header without an end");
      end = text.size();
    }
    std::string line = text.substr(pos, end - pos);
    if (!line.empty() && line.back() == '\r') line.pop_back();
    pos = end + 1;
    if (line.empty()) {
      blank_found = true;
      data_offset = pos;
      break;
    }
    if (line[0] == '#') continue;
    if (line.find(":=") != std::string::npos) continue;  // key/value pairs carry no layout
    const std::size_t colon = line.find(": ");
    if (colon == std::string::npos) Fail(path, "malformed header line '" + line + "' (expected 'field: value')");
    fields[detail::Lower(detail::Trim(line.substr(0, colon)))] = detail::Trim(line.substr(colon + 2));
  }
  auto field = [&](const std::string& name) -> const std::string* {
    auto it = fields.find(name);
    return it == fields.end() ? nullptr : &it->second;
  };
  const std::string* type_s = field("type");
  if (!type_s) Fail(path, "missing field 'type'");
  SampleType type;
  if (!NrrdType(detail::Lower(*type_s), &type)) {
    Fail(path, "unsupported type '" + *type_s + "' (supported: uint8, uint16, int16, float)");
  }
  const std::string* dim_s = field("dimension");
  if (!dim_s) Fail(path, "missing field 'dimension'");
  if (detail::Trim(*dim_s) != "3") Fail(path, "dimension " + *dim_s + " is not supported (volumes must have dimension 3)");
  const std::string* sizes_s = field("sizes");
  if (!sizes_s) Fail(path, "missing field 'sizes'");
  std::vector<double> sizes;
  if (!detail::ParseNumbers(*sizes_s, &sizes) || sizes.size() != 3) Fail(path, "field 'sizes' must hold 3 integers, got '" + *sizes_s + "'");
  std::array<std::int64_t, 3> dims{};
  for (int a = 0; a < 3; ++a) {
    if (!(sizes[a] >= 1) || sizes[a] > 9.0e15 || sizes[a] != std::floor(sizes[a])) {
      Fail(path, "field 'sizes' must hold positive integers, got '" + *sizes_s + "'");
    }
    dims[a] = static_cast<std::int64_t>(sizes[a]);
  }
  const std::uint64_t bytes = detail::CheckedBytes(path, dims, type, options.max_voxels);
  std::array<double, 3> spacing{1, 1, 1};
  if (const std::string* sp = field("spacings")) {
    std::vector<double> v;
    if (!detail::ParseNumbers(*sp, &v) || v.size() != 3) Fail(path, "field 'spacings' must hold 3 numbers, got '" + *sp + "'");
    spacing = {v[0], v[1], v[2]};
  } else if (const std::string* sd = field("space directions")) {
    if (!SpaceDirections(*sd, &spacing)) Fail(path, "cannot parse 'space directions: " + *sd + "'");
  }
  const std::string* enc_s = field("encoding");
  if (!enc_s) Fail(path, "missing field 'encoding'");
  const std::string enc = detail::Lower(*enc_s);
  enum { kRaw, kGzip, kAscii } encoding;
  if (enc == "raw") encoding = kRaw;
  else if (enc == "gzip" || enc == "gz") encoding = kGzip;
  else if (enc == "ascii" || enc == "text" || enc == "txt") encoding = kAscii;
  else Fail(path, "unsupported encoding '" + *enc_s + "' (supported: raw, gzip, ascii)");
  bool big_endian = false;
  if (const std::string* e = field("endian")) {
    const std::string el = detail::Lower(*e);
    if (el == "big") big_endian = true;
    else if (el != "little") Fail(path, "field 'endian' must be 'little' or 'big', got '" + *e + "'");
  } else if (SampleBytes(type) > 1 && encoding != kAscii) {
    Fail(path, "missing field 'endian' (required for multi-byte samples)");
  }
  std::int64_t line_skip = 0, byte_skip = 0;
  if (const std::string* s = field("line skip")) line_skip = std::atoll(s->c_str());
  if (const std::string* s = field("byte skip")) byte_skip = std::atoll(s->c_str());
  if (line_skip < 0) Fail(path, "'line skip' must be ≥ 0");
  if (byte_skip < -1) Fail(path, "'byte skip' must be ≥ -1");

  std::string data_path = path;
  const std::string* df = field("data file");
  if (!df) df = field("datafile");
  if (df) {
    if (df->rfind("LIST", 0) == 0 || df->find(' ') != std::string::npos) {
      Fail(path, "multi-file data ('data file: " + *df + "') is not supported");
    }
    data_path = detail::ResolveDataFile(path, *df, options.allow_outside_data_files);
    data_offset = 0;
  } else if (!blank_found) {
    Fail(path, "header has no empty line before the data and names no data file");
  }
  const std::uint64_t data_size = detail::FileSize(data_path);
  // line skip: skip whole lines of the data file first.
  if (line_skip > 0) {
    std::ifstream in(data_path, std::ios::binary);
    in.seekg(static_cast<std::streamoff>(data_offset));
    std::string skipped;
    for (std::int64_t i = 0; i < line_skip; ++i) {
      if (!std::getline(in, skipped)) Fail(data_path, "'line skip' passes the end of the file");
    }
    data_offset = static_cast<std::uint64_t>(in.tellg());
  }
  std::vector<std::uint8_t> raw;
  if (encoding == kRaw) {
    std::uint64_t offset = data_offset + static_cast<std::uint64_t>(std::max<std::int64_t>(byte_skip, 0));
    if (byte_skip == -1) {
      if (data_size < bytes) Fail(data_path, "truncated data: need " + std::to_string(bytes) + " bytes, the file has " + std::to_string(data_size));
      offset = data_size - bytes;
    }
    raw = detail::ReadBytes(data_path, offset, bytes);
  } else {
    if (byte_skip == -1) Fail(path, "'byte skip: -1' is only valid with raw encoding");
    if (data_offset > data_size) Fail(data_path, "truncated: no data after the header");
    std::vector<std::uint8_t> stored = detail::ReadBytes(data_path, data_offset, data_size - data_offset);
    if (encoding == kGzip) {
      raw = detail::Inflate(data_path, stored.data(), stored.size(), bytes);
      if (byte_skip > 0) Fail(path, "'byte skip' with gzip encoding is not supported");
    } else {
      const std::string txt(stored.begin(), stored.end());
      std::istringstream in(txt);
      const std::uint64_t count = bytes / SampleBytes(type);
      // Every sample takes at least one character and one separator: check that before
      // allocating what the header claims.
      if (stored.size() / 2 + 1 < count) {
        Fail(data_path, "ascii data too short: " + std::to_string(stored.size()) + " bytes cannot hold the " +
                            std::to_string(count) + " samples the header declares");
      }
      raw.resize(bytes);
      Volume scratch({1, 1, 1}, type, {1, 1, 1});
      for (std::uint64_t i = 0; i < count; ++i) {
        double v;
        if (!(in >> v)) Fail(data_path, "ascii data ends after " + std::to_string(i) + " of " + std::to_string(count) + " samples");
        scratch.Set(0, 0, 0, v);
        if (type == SampleType::kFloat32 && !std::isfinite(v)) Fail(data_path, "NaN or Inf in ascii data at sample " + std::to_string(i));
        std::memcpy(&raw[i * SampleBytes(type)], scratch.bytes(), SampleBytes(type));
      }
      big_endian = false;  // values were parsed to native (little-endian) order
    }
  }
  Volume v = detail::MakeVolume(path, dims, type, spacing, big_endian, std::move(raw));
  return v;
}

}  // namespace

Result<Volume> ReadNrrd(const std::string& path, const ReadOptions& options) {
  return detail::Guarded(path, [&] { return ReadNrrdImpl(path, options); });
}

}  // namespace pcube
