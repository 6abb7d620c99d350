// File access, inflate (zlib), byte order and validation shared by the volume readers.
#include "io_common.h"

#include <zlib.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstdlib>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace pcube::detail {

std::string Trim(const std::string& s) {
  std::size_t a = 0, b = s.size();
  while (a < b && std::isspace(static_cast<unsigned char>(s[a]))) ++a;
  while (b > a && std::isspace(static_cast<unsigned char>(s[b - 1]))) --b;
  return s.substr(a, b - a);
}

std::string Lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

std::uint64_t FileSize(const std::string& path) {
  std::error_code ec;
  const auto status = std::filesystem::status(path, ec);
  if (ec || !std::filesystem::exists(status)) Fail(path, "file not found");
  if (!std::filesystem::is_regular_file(status)) Fail(path, "not a regular file");
  const auto size = std::filesystem::file_size(path, ec);
  if (ec) Fail(path, "cannot read the file size: " + ec.message());
  return size;
}

std::vector<std::uint8_t> ReadBytes(const std::string& path, std::uint64_t offset, std::uint64_t count) {
  const std::uint64_t size = FileSize(path);
  if (offset > size || count > size - offset) {
    Fail(path, "truncated data: expected " + std::to_string(count) + " bytes at offset " + std::to_string(offset) + ", the file has " +
                   std::to_string(size > offset ? size - offset : 0));
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) Fail(path, "cannot open for reading");
  in.seekg(static_cast<std::streamoff>(offset));
  std::vector<std::uint8_t> bytes(count);
  in.read(reinterpret_cast<char*>(bytes.data()), static_cast<std::streamsize>(count));
  if (static_cast<std::uint64_t>(in.gcount()) != count) Fail(path, "read error (file shorter than it claims)");
  return bytes;
}

std::vector<std::uint8_t> Inflate(const std::string& path, const std::uint8_t* data, std::size_t size, std::uint64_t expected) {
  z_stream zs{};
  if (inflateInit2(&zs, 15 + 32) != Z_OK) Fail(path, "zlib initialisation failed");  // 32: gzip or zlib
  std::vector<std::uint8_t> out;
  out.reserve(static_cast<std::size_t>(std::min<std::uint64_t>(expected, 4 * static_cast<std::uint64_t>(size) + 65536)));
  zs.next_in = const_cast<Bytef*>(data);
  std::size_t consumed_total = 0;
  int ret = Z_OK;
  std::uint8_t buffer[1 << 16];
  while (true) {
    const std::size_t chunk_in = std::min<std::size_t>(size - consumed_total, 1u << 30);
    zs.avail_in = static_cast<uInt>(chunk_in);
    zs.next_in = const_cast<Bytef*>(data + consumed_total);
    zs.next_out = buffer;
    zs.avail_out = sizeof(buffer);
    ret = inflate(&zs, Z_NO_FLUSH);
    consumed_total += chunk_in - zs.avail_in;
    const std::size_t produced = sizeof(buffer) - zs.avail_out;
    if (out.size() + produced > expected) {
      inflateEnd(&zs);
      Fail(path, "compressed data decode to more than the " + std::to_string(expected) + " bytes the header declares");
    }
    out.insert(out.end(), buffer, buffer + produced);
    if (ret == Z_STREAM_END) {
      // Concatenated gzip members: continue with the next one if input remains.
      if (consumed_total < size && out.size() < expected) {
        inflateReset(&zs);
        continue;
      }
      break;
    }
    if (ret != Z_OK && ret != Z_BUF_ERROR) {
      const std::string msg = zs.msg ? zs.msg : "error " + std::to_string(ret);
      inflateEnd(&zs);
      Fail(path, "corrupt compressed data (" + msg + ")");
    }
    if (ret == Z_BUF_ERROR && consumed_total >= size && produced == 0) break;  // input ended early
  }
  inflateEnd(&zs);
  if (out.size() != expected) {
    Fail(path,
         "truncated data: decompressed " + std::to_string(out.size()) + " bytes, the header declares " + std::to_string(expected));
  }
  return out;
}

std::uint64_t CheckedBytes(const std::string& path, const std::array<std::int64_t, 3>& dims, SampleType type,
                           std::int64_t max_voxels) {
  std::uint64_t voxels = 1;
  for (std::int64_t d : dims) {
    if (d < 1) Fail(path, "sizes must be positive, got " + std::to_string(d));
    if (voxels > static_cast<std::uint64_t>(max_voxels) / static_cast<std::uint64_t>(d)) {
      Fail(path, "sizes " + std::to_string(dims[0]) + " " + std::to_string(dims[1]) + " " + std::to_string(dims[2]) +
                     " are too large (over " + std::to_string(max_voxels) + " voxels)");
    }
    voxels *= static_cast<std::uint64_t>(d);
  }
  return voxels * SampleBytes(type);
}

Volume MakeVolume(const std::string& path, const std::array<std::int64_t, 3>& dims, SampleType type,
                  const std::array<double, 3>& spacing, bool big_endian, std::vector<std::uint8_t> raw,
                  const std::array<std::int64_t, 3>& origin) {
  for (int a = 0; a < 3; ++a) {
    if (!(spacing[a] > 0) || !std::isfinite(spacing[a])) {
      Fail(path, "spacing must be positive and finite, got " + std::to_string(spacing[a]) + " on axis " + std::to_string(a));
    }
  }
  Volume v(dims, type, spacing);
  const std::size_t bytes = SampleBytes(type);
  if (raw.size() != v.byte_size()) Fail(path, "internal size mismatch");
  if (big_endian && bytes > 1) {
    for (std::size_t i = 0; i < raw.size(); i += bytes) std::reverse(raw.begin() + i, raw.begin() + i + bytes);
  }
  if (type == SampleType::kFloat32) {
    const std::size_t n = raw.size() / 4;
    for (std::size_t i = 0; i < n; ++i) {
      float f;
      std::memcpy(&f, &raw[4 * i], 4);
      if (!std::isfinite(f)) {
        const std::int64_t x = origin[0] + static_cast<std::int64_t>(i) % dims[0];
        const std::int64_t y = origin[1] + (static_cast<std::int64_t>(i) / dims[0]) % dims[1];
        const std::int64_t z = origin[2] + static_cast<std::int64_t>(i) / (dims[0] * dims[1]);
        Fail(path, std::string(std::isnan(f) ? "NaN" : "Inf") + " sample at voxel (" + std::to_string(x) + ", " + std::to_string(y) +
                       ", " + std::to_string(z) + ")");
      }
    }
  }
  std::memcpy(v.bytes(), raw.data(), raw.size());
  v.set_name(path);
  return v;
}

IndexBox RequestedBox(const std::string& path, RegionRequest* region, const std::array<std::int64_t, 3>& dims) {
  IndexBox whole;
  whole.hi = dims;
  if (region == nullptr) return whole;
  region->grid = dims;
  Result<IndexBox> box = region->box(dims);
  if (!box.ok()) throw ReadError(box.status().message());
  for (int a = 0; a < 3; ++a) {
    if (box->lo[a] < 0 || box->hi[a] > dims[a] || box->lo[a] >= box->hi[a]) Fail(path, "the part asked for lies outside the volume");
  }
  return box.value();
}

std::vector<std::uint8_t> ReadBoxBytes(const std::string& path, std::uint64_t offset, const std::array<std::int64_t, 3>& dims,
                                       SampleType type, const IndexBox& box) {
  const std::uint64_t sample = SampleBytes(type);
  const std::uint64_t whole = static_cast<std::uint64_t>(dims[0] * dims[1] * dims[2]) * sample;
  const std::uint64_t size = FileSize(path);
  if (offset > size || size - offset < whole) {
    Fail(path,
         "truncated data: need " + std::to_string(whole) + " bytes, the file has " + std::to_string(size - std::min(size, offset)));
  }
  const auto n = box.size();
  std::vector<std::uint8_t> out(static_cast<std::size_t>(n[0] * n[1] * n[2]) * sample);
  std::ifstream in(path, std::ios::binary);
  if (!in) Fail(path, "cannot open for reading");
  const std::uint64_t row = static_cast<std::uint64_t>(n[0]) * sample;
  std::uint8_t* dst = out.data();
  for (std::int64_t k = box.lo[2]; k < box.hi[2]; ++k)
    for (std::int64_t j = box.lo[1]; j < box.hi[1]; ++j, dst += row) {
      const std::uint64_t at = offset + static_cast<std::uint64_t>(LinearIndex(dims, box.lo[0], j, k)) * sample;
      in.seekg(static_cast<std::streamoff>(at));
      in.read(reinterpret_cast<char*>(dst), static_cast<std::streamsize>(row));
      if (!in) Fail(path, "read error at byte " + std::to_string(at));
    }
  return out;
}

Volume ReadRawVolume(const std::string& path, const std::string& data_path, std::uint64_t offset,
                     const std::array<std::int64_t, 3>& dims, SampleType type, const std::array<double, 3>& spacing, bool big_endian,
                     RegionRequest* region) {
  Volume v;
  if (region != nullptr) {
    const IndexBox box = RequestedBox(path, region, dims);
    v = MakeVolume(path, box.size(), type, spacing, big_endian, ReadBoxBytes(data_path, offset, dims, type, box), box.lo);
  } else {
    const std::uint64_t bytes = static_cast<std::uint64_t>(dims[0] * dims[1] * dims[2]) * SampleBytes(type);
    v = MakeVolume(path, dims, type, spacing, big_endian, ReadBytes(data_path, offset, bytes));
  }
  v.set_source_files(data_path == path ? std::vector<std::string>{path} : std::vector<std::string>{path, data_path});
  return v;
}

Volume CutRegion(const std::string& path, RegionRequest* region, Volume v) {
  if (region == nullptr) return v;
  return CropVolume(v, RequestedBox(path, region, v.dims()));
}

Result<Volume> CutRegion(const std::string& path, RegionRequest* region, Result<Volume> v) {
  if (!v.ok()) return v;
  return Guarded(path, [&] { return CutRegion(path, region, std::move(v).value()); });
}

Volume CropVolume(const Volume& v, const IndexBox& box) {
  Volume out(box.size(), v.type(), v.spacing());
  const std::size_t sample = SampleBytes(v.type());
  const auto n = box.size();
  const std::size_t row = static_cast<std::size_t>(n[0]) * sample;
  std::uint8_t* dst = out.bytes();
  for (std::int64_t k = box.lo[2]; k < box.hi[2]; ++k)
    for (std::int64_t j = box.lo[1]; j < box.hi[1]; ++j, dst += row)
      std::memcpy(dst, v.bytes() + static_cast<std::size_t>(v.Index(box.lo[0], j, k)) * sample, row);
  out.set_name(v.name());
  out.set_source_files(v.source_files());
  out.set_facts(v.facts());
  return out;
}

std::string ResolveDataFile(const std::string& header_path, const std::string& name, bool allow_outside) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::path(header_path).parent_path();
  const fs::path given(name);
  const fs::path full = given.is_absolute() ? given : dir / given;
  std::error_code ec;
  const auto status = fs::status(full, ec);  // follows links; opens nothing (a FIFO would block)
  if (!fs::exists(status)) Fail(header_path, "data file '" + full.string() + "' not found");
  if (fs::is_directory(status)) Fail(header_path, "data file '" + full.string() + "' is a folder, not a file");
  if (!fs::is_regular_file(status)) {
    Fail(header_path, "data file '" + full.string() + "' is not a regular file (a device, FIFO or socket)");
  }
  if (!allow_outside) {
    // Both exist now: canonical paths resolve every link, so a link inside the folder that
    // points outside it counts as outside.
    const fs::path base = fs::canonical(dir.empty() ? fs::path(".") : dir, ec);
    std::error_code ec2;
    const fs::path target = fs::canonical(full, ec2);
    const auto rel = target.lexically_relative(base);
    if (ec || ec2 || rel.empty() || *rel.begin() == ".." || rel.is_absolute()) {
      Fail(header_path, "data file '" + name + "' lies outside the header's folder (allow it explicitly with --allow-outside-data)");
    }
  }
  return full.string();
}

}  // namespace pcube::detail

namespace pcube::detail {

bool ParseInteger(const std::string& text, std::int64_t lo, std::int64_t hi, std::int64_t* out) {
  std::size_t i = 0;
  const bool negative = !text.empty() && text[0] == '-';
  if (negative) i = 1;
  if (i >= text.size() || text.size() - i > 18) return false;  // 18 digits cannot overflow int64
  std::int64_t v = 0;
  for (; i < text.size(); ++i) {
    if (text[i] < '0' || text[i] > '9') return false;
    v = 10 * v + (text[i] - '0');
  }
  if (negative) v = -v;
  if (v < lo || v > hi) return false;
  *out = v;
  return true;
}

bool ParseReal(const std::string& text, double* out) {
  if (text.empty() || text.size() > 64) return false;
  for (char c : text)
    if (!((c >= '0' && c <= '9') || c == '-' || c == '+' || c == '.' || c == 'e' || c == 'E')) return false;
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(text.c_str(), &end);
  if (end != text.c_str() + text.size() || !std::isfinite(v) || errno == ERANGE) return false;
  *out = v;
  return true;
}

namespace {
std::vector<std::string> Tokens(const std::string& text) {
  std::vector<std::string> out;
  std::string cur;
  for (char c : text) {
    if (c == ' ' || c == '\t' || c == ',') {
      if (!cur.empty()) out.push_back(cur), cur.clear();
    } else {
      cur += c;
    }
  }
  if (!cur.empty()) out.push_back(cur);
  return out;
}
}  // namespace

bool ParseIntegers(const std::string& text, std::size_t count, std::int64_t lo, std::int64_t hi, std::vector<std::int64_t>* out) {
  const auto tokens = Tokens(text);
  if (tokens.size() != count) return false;
  out->assign(count, 0);
  for (std::size_t i = 0; i < count; ++i)
    if (!ParseInteger(tokens[i], lo, hi, &(*out)[i])) return false;
  return true;
}

bool ParseReals(const std::string& text, std::size_t count, std::vector<double>* out) {
  const auto tokens = Tokens(text);
  if (tokens.size() != count) return false;
  out->assign(count, 0);
  for (std::size_t i = 0; i < count; ++i)
    if (!ParseReal(tokens[i], &(*out)[i])) return false;
  return true;
}

HeaderLines::HeaderLines(const std::string& path) : path_(path), size_(FileSize(path)) {
  in_.open(path, std::ios::binary);
  if (!in_) Fail(path, "cannot open for reading");
}

bool HeaderLines::Next(std::string* line, const char* binary_means) {
  line->clear();
  if (offset_ >= size_) return false;
  ++line_number_;
  bool binary = false;
  std::streambuf* buf = in_.rdbuf();
  while (true) {
    const int c = buf->sbumpc();
    if (c == std::char_traits<char>::eof()) {
      if (offset_ < size_) Fail(path_, "read error in the header");
      break;
    }
    ++offset_;
    if (c == '\n') break;
    if (c == 0 || (c < 32 && c != '\t' && c != '\r')) binary = true;
    if (binary && line->size() > 4096) break;  // the caller decides what binary bytes mean
    if (line->size() >= kMaxHeaderLine) {
      Fail(path_, "header line " + std::to_string(line_number_) + " is longer than 1 MiB");
    }
    if (offset_ > kMaxHeaderBytes) Fail(path_, "header longer than 64 MiB");
    line->push_back(static_cast<char>(c));
  }
  if (binary) Fail(path_, std::string("binary data at header line ") + std::to_string(line_number_) + " (" + binary_means + ")");
  if (!line->empty() && line->back() == '\r') line->pop_back();
  return true;
}

void HeaderFields::Add(const std::string& name, const std::string& value, int line) {
  if (Find(name)) Fail(path_, "field '" + name + "' appears twice (again on line " + std::to_string(line) + ")");
  fields_.emplace_back(name, value);
}

const std::string* HeaderFields::Find(const std::string& name) const {
  for (const auto& [k, v] : fields_)
    if (k == name) return &v;
  return nullptr;
}

}  // namespace pcube::detail
