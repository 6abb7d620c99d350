// NRRD reader (teem's format, NRRD0001–NRRD0005): attached and detached headers, raw, gzip and
// ascii encodings, little and big endian.
#include <cmath>
#include <cstring>
#include <limits>
#include <fstream>
#include <map>
#include <sstream>

#include "io_common.h"

namespace pcube {
namespace {

using detail::Fail;

bool NrrdType(const std::string& t, SampleType* out) {
  // clang-format off
  static const std::map<std::string, SampleType> kTypes = {
      {"uchar", SampleType::kUInt8},          {"unsigned char", SampleType::kUInt8},
      {"uint8", SampleType::kUInt8},          {"uint8_t", SampleType::kUInt8},
      {"ushort", SampleType::kUInt16},        {"unsigned short", SampleType::kUInt16},
      {"unsigned short int", SampleType::kUInt16}, {"uint16", SampleType::kUInt16},
      {"uint16_t", SampleType::kUInt16},      {"short", SampleType::kInt16},
      {"short int", SampleType::kInt16},      {"signed short", SampleType::kInt16},
      {"signed short int", SampleType::kInt16}, {"int16", SampleType::kInt16},
      {"int16_t", SampleType::kInt16},        {"float", SampleType::kFloat32}};
  // clang-format on
  auto it = kTypes.find(t);
  if (it == kTypes.end()) return false;
  *out = it->second;
  return true;
}

// Parses "(a,b,c) (d,e,f) (g,h,i)" into the lengths of the three vectors.
bool SpaceDirections(const std::string& s, std::array<double, 3>* spacing) {
  std::vector<double> lengths;
  std::size_t pos = 0;
  while (pos < s.size()) {
    if (s[pos] == ' ' || s[pos] == '\t') {
      ++pos;
      continue;
    }
    if (s[pos] != '(') return false;  // "none" (a non-spatial axis) or stray text
    const std::size_t end = s.find(')', pos);
    if (end == std::string::npos) return false;
    std::vector<double> v;
    if (!detail::ParseReals(s.substr(pos + 1, end - pos - 1), 3, &v)) return false;
    lengths.push_back(std::hypot(v[0], v[1], v[2]));
    pos = end + 1;
  }
  if (lengths.size() != 3) return false;
  *spacing = {lengths[0], lengths[1], lengths[2]};
  return true;
}

// Parses `count` ascii samples (separated by blanks, line breaks or commas) into native-order
// sample bytes. Each must be a value the type holds exactly: integers in the type's range for
// the integer types (300 or -5 for uint8, 0.5 anywhere, are errors, not clamped or rounded), a
// finite number within float32's range for float. Nothing but blanks may follow the last one.
void AsciiSamples(const std::string& path, const std::vector<std::uint8_t>& text, SampleType type, std::uint64_t count,
                  std::uint8_t* out) {
  std::int64_t lo = 0, hi = 0;
  switch (type) {
    case SampleType::kUInt8: lo = 0, hi = 255; break;
    case SampleType::kUInt16: lo = 0, hi = 65535; break;
    case SampleType::kInt16: lo = -32768, hi = 32767; break;
    case SampleType::kFloat32: break;
  }
  const std::string type_name(SampleTypeName(type));
  std::size_t pos = 0;
  auto separator = [](std::uint8_t c) {
    return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == ',' || c == '\f' || c == '\v';
  };
  std::string token;
  for (std::uint64_t i = 0; i <= count; ++i) {
    while (pos < text.size() && separator(text[pos])) ++pos;
    if (i == count) {
      if (pos < text.size()) Fail(path, "ascii data holds more than the " + std::to_string(count) + " samples the header declares");
      break;
    }
    if (pos >= text.size()) Fail(path, "ascii data ends after " + std::to_string(i) + " of " + std::to_string(count) + " samples");
    token.clear();
    while (pos < text.size() && !separator(text[pos]) && token.size() <= 64) token += static_cast<char>(text[pos++]);
    const std::string shown = "ascii sample " + std::to_string(i) + " '" + token.substr(0, 40) + "'";
    if (type == SampleType::kFloat32) {
      double v = 0;
      if (!detail::ParseReal(token, &v)) Fail(path, shown + " is not a finite number");
      if (std::fabs(v) > static_cast<double>(std::numeric_limits<float>::max())) Fail(path, shown + " is beyond float32's range");
      const float f = static_cast<float>(v);
      std::memcpy(out + 4 * i, &f, 4);
      continue;
    }
    std::int64_t v = 0;
    if (!detail::ParseInteger(token, std::numeric_limits<std::int64_t>::min() / 10, std::numeric_limits<std::int64_t>::max() / 10,
                              &v)) {
      Fail(path, shown + " is not an integer (type " + type_name + ")");
    }
    if (v < lo || v > hi)
      Fail(path, shown + " is outside the range of " + type_name + " (" + std::to_string(lo) + ".." + std::to_string(hi) + ")");
    if (type == SampleType::kUInt8) {
      out[i] = static_cast<std::uint8_t>(v);
    } else if (type == SampleType::kUInt16) {
      const auto u = static_cast<std::uint16_t>(v);
      std::memcpy(out + 2 * i, &u, 2);
    } else {
      const auto u = static_cast<std::int16_t>(v);
      std::memcpy(out + 2 * i, &u, 2);
    }
  }
}

Volume ReadNrrdImpl(const std::string& path, const ReadOptions& options) {
  // The header is text ending at the first empty line (or at the end of a detached header).
  detail::HeaderLines lines(path);
  std::string line;
  if (!lines.Next(&line, "not a NRRD header") || line.rfind("NRRD000", 0) != 0 || line.size() != 8 || line[7] < '1' || line[7] > '5') {
    Fail(path, "not a NRRD file (missing the NRRD0001..NRRD0005 magic line)");
  }
  detail::HeaderFields fields(path);
  std::uint64_t data_offset = 0;
  bool blank_found = false;
  while (lines.Next(&line, "no empty line between the header and the data")) {
    if (line.empty()) {
      blank_found = true;
      data_offset = lines.offset();
      break;
    }
    if (line[0] == '#') continue;
    if (line.find(":=") != std::string::npos) continue;  // key/value pairs carry no layout
    const std::size_t colon = line.find(": ");
    if (colon == std::string::npos) Fail(path, "malformed header line '" + line.substr(0, 80) + "' (expected 'field: value')");
    std::string name = detail::Lower(detail::Trim(line.substr(0, colon)));
    if (name == "datafile") name = "data file";  // the spec's two spellings of one field
    if (name == "lineskip") name = "line skip";
    if (name == "byteskip") name = "byte skip";
    fields.Add(name, detail::Trim(line.substr(colon + 2)), lines.line_number());
  }
  auto field = [&](const std::string& name) { return fields.Find(name); };
  const std::string* type_s = field("type");
  if (!type_s) Fail(path, "missing field 'type'");
  SampleType type;
  if (!NrrdType(detail::Lower(*type_s), &type)) {
    Fail(path, "unsupported type '" + *type_s + "' (supported: uint8, uint16, int16, float)");
  }
  const std::string* dim_s = field("dimension");
  if (!dim_s) Fail(path, "missing field 'dimension'");
  if (*dim_s != "3") Fail(path, "dimension " + *dim_s + " is not supported (volumes must have dimension 3)");
  const std::string* sizes_s = field("sizes");
  if (!sizes_s) Fail(path, "missing field 'sizes'");
  std::vector<std::int64_t> sizes;
  if (!detail::ParseIntegers(*sizes_s, 3, 1, std::int64_t{1} << 53, &sizes)) {
    Fail(path, "field 'sizes' must hold 3 positive integers, got '" + *sizes_s + "'");
  }
  const std::array<std::int64_t, 3> dims{sizes[0], sizes[1], sizes[2]};
  const std::uint64_t bytes = detail::CheckedBytes(path, dims, type, options.max_voxels);
  std::array<double, 3> spacing{1, 1, 1};
  const std::string* sp = field("spacings");
  const std::string* sd = field("space directions");
  if (sp && sd) Fail(path, "fields 'spacings' and 'space directions' are both given (the NRRD format allows one)");
  if (sp) {
    std::vector<double> v;
    if (!detail::ParseReals(*sp, 3, &v)) Fail(path, "field 'spacings' must hold 3 finite numbers, got '" + *sp + "'");
    spacing = {v[0], v[1], v[2]};
  } else if (sd) {
    if (!SpaceDirections(*sd, &spacing)) Fail(path, "cannot parse 'space directions: " + *sd + "' (expected three (x,y,z) vectors)");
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
  constexpr std::int64_t kMaxSkip = std::int64_t{1} << 50;
  if (const std::string* s = field("line skip"); s && !detail::ParseInteger(*s, 0, kMaxSkip, &line_skip)) {
    Fail(path, "'line skip' must be an integer ≥ 0, got '" + *s + "'");
  }
  if (const std::string* s = field("byte skip"); s && !detail::ParseInteger(*s, -1, kMaxSkip, &byte_skip)) {
    Fail(path, "'byte skip' must be an integer ≥ -1, got '" + *s + "'");
  }
  if (byte_skip != 0 && encoding != kRaw) {
    Fail(path, std::string("'byte skip' with ") + (encoding == kGzip ? "gzip" : "ascii") + " encoding is not supported");
  }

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
      if (data_size < bytes)
        Fail(data_path, "truncated data: need " + std::to_string(bytes) + " bytes, the file has " + std::to_string(data_size));
      offset = data_size - bytes;
    }
    return detail::ReadRawVolume(path, data_path, offset, dims, type, spacing, big_endian, options.region);
  } else {
    if (data_offset > data_size) Fail(data_path, "truncated: no data after the header");
    std::vector<std::uint8_t> stored = detail::ReadBytes(data_path, data_offset, data_size - data_offset);
    if (encoding == kGzip) {
      raw = detail::Inflate(data_path, stored.data(), stored.size(), bytes);
    } else {
      const std::uint64_t count = bytes / SampleBytes(type);
      // Every sample takes at least one character and one separator: check that before
      // allocating what the header claims.
      if (stored.size() / 2 + 1 < count) {
        Fail(data_path, "ascii data too short: " + std::to_string(stored.size()) + " bytes cannot hold the " + std::to_string(count) +
                            " samples the header declares");
      }
      raw.resize(bytes);
      AsciiSamples(data_path, stored, type, count, raw.data());
      big_endian = false;  // values were parsed to native (little-endian) order
    }
  }
  Volume v = detail::MakeVolume(path, dims, type, spacing, big_endian, std::move(raw));
  v.set_source_files(data_path == path ? std::vector<std::string>{path} : std::vector<std::string>{path, data_path});
  return detail::CutRegion(path, options.region, std::move(v));  // read whole, then cut
}

}  // namespace

Result<Volume> ReadNrrd(const std::string& path, const ReadOptions& options) {
  return detail::Guarded(path, [&] { return ReadNrrdImpl(path, options); });
}

}  // namespace pcube
