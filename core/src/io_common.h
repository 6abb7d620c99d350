// Shared helpers of the readers: the internal error type, file access and sample decoding.
// Internal header (not installed).
#pragma once

#include <cstdint>
#include <fstream>
#include <new>
#include <stdexcept>
#include <string>
#include <vector>

#include "pcube/io.h"
#include "pcube/volume.h"

namespace pcube::detail {

// Thrown inside the readers only; the public functions turn it into a Status.
struct ReadError : std::runtime_error {
  using std::runtime_error::runtime_error;
};
[[noreturn]] inline void Fail(const std::string& path, const std::string& problem) { throw ReadError(path + ": " + problem); }

// Runs a reader body and turns its ReadError (or an allocation failure) into a Status.
template <typename F>
Result<Volume> Guarded(const std::string& path, F&& body) {
  try {
    return body();
  } catch (const ReadError& e) {
    return Status::Error(e.what());
  } catch (const std::bad_alloc&) {
    return Status::Error(path + ": out of memory while reading");
  }
}

std::string Trim(const std::string& s);
std::string Lower(std::string s);
// Size of a regular file, or an error naming it.
std::uint64_t FileSize(const std::string& path);
// Reads `count` bytes at `offset` (count checked against the file size first).
std::vector<std::uint8_t> ReadBytes(const std::string& path, std::uint64_t offset, std::uint64_t count);
// Inflates a gzip or zlib stream to exactly `expected` bytes; output grows with the stream, so a
// header that claims a huge size cannot make us allocate it before the data are there.
std::vector<std::uint8_t> Inflate(const std::string& path, const std::uint8_t* data, std::size_t size, std::uint64_t expected);
// Product of dims as bytes with overflow and limit checks.
std::uint64_t CheckedBytes(const std::string& path, const std::array<std::int64_t, 3>& dims, SampleType type, std::int64_t max_voxels);
// Fills a volume from raw sample bytes in the given byte order; rejects NaN/Inf floats.
// `origin`: the whole file's index of the first sample (a region's), for the message.
Volume MakeVolume(const std::string& path, const std::array<std::int64_t, 3>& dims, SampleType type,
                  const std::array<double, 3>& spacing, bool big_endian, std::vector<std::uint8_t> raw,
                  const std::array<std::int64_t, 3>& origin = {0, 0, 0});
// The box `region` asks for of a volume of `dims` (checked to lie inside them; `grid` set), or
// the whole volume when region is null.
IndexBox RequestedBox(const std::string& path, RegionRequest* region, const std::array<std::int64_t, 3>& dims);
// The samples of `box` of a raw volume of `dims` whose first sample is at `offset`: its rows
// read one at a time (count checked against the file size first).
std::vector<std::uint8_t> ReadBoxBytes(const std::string& path, std::uint64_t offset, const std::array<std::int64_t, 3>& dims,
                                       SampleType type, const IndexBox& box);
// A header's raw samples, `dims` of them from `offset` in `data_path`: all, or with a region
// only its box's rows (ReadBoxBytes). Source files: the header and, if another, its data file.
Volume ReadRawVolume(const std::string& path, const std::string& data_path, std::uint64_t offset,
                     const std::array<std::int64_t, 3>& dims, SampleType type, const std::array<double, 3>& spacing, bool big_endian,
                     RegionRequest* region);
// The samples of `box` (inside v's dims) as a volume of their own, with v's name, spacing,
// source files and facts.
Volume CropVolume(const Volume& v, const IndexBox& box);
// A volume read whole with the part a region asks for cut out of it (compressed and ascii data,
// NIfTI, DICOM); `v` itself when region is null (or, for the Result, when v failed).
Volume CutRegion(const std::string& path, RegionRequest* region, Volume v);
Result<Volume> CutRegion(const std::string& path, RegionRequest* region, Result<Volume> v);
// Resolves a detached data file relative to the header's folder, enforcing the folder rule.
std::string ResolveDataFile(const std::string& header_path, const std::string& name, bool allow_outside);
// Strict field parsers: the whole text is one decimal integer (optional '-', digits only: no
// '+', exponent, hex, fraction or trailing text) within [lo, hi]; or one finite decimal real
// (no hex, inf or nan); or exactly `count` of them separated by blanks or commas.
bool ParseInteger(const std::string& text, std::int64_t lo, std::int64_t hi, std::int64_t* out);
bool ParseReal(const std::string& text, double* out);
bool ParseIntegers(const std::string& text, std::size_t count, std::int64_t lo, std::int64_t hi, std::vector<std::int64_t>* out);
bool ParseReals(const std::string& text, std::size_t count, std::vector<double>* out);

// Text header lines read from a file one at a time, without its line break (a trailing CR
// dropped): each at most kMaxHeaderLine bytes and the header at most kMaxHeaderBytes, so
// neither a long comment block nor binary data without a line break is a problem.
inline constexpr std::size_t kMaxHeaderLine = std::size_t{1} << 20;
inline constexpr std::uint64_t kMaxHeaderBytes = std::uint64_t{64} << 20;
class HeaderLines {
 public:
  explicit HeaderLines(const std::string& path);
  // False at the end of the file. Fails on an overlong line, or binary bytes in one (`binary`
  // names what such a file lacks, for the message).
  bool Next(std::string* line, const char* binary_means);
  std::uint64_t offset() const { return offset_; }  // bytes read so far
  int line_number() const { return line_number_; }

 private:
  std::string path_;
  std::ifstream in_;
  std::uint64_t size_ = 0, offset_ = 0;
  int line_number_ = 0;
};

// A header's fields by lower-case name; a second occurrence of one fails, naming it.
class HeaderFields {
 public:
  explicit HeaderFields(std::string path) : path_(std::move(path)) {}
  void Add(const std::string& name, const std::string& value, int line);
  const std::string* Find(const std::string& name) const;

 private:
  std::string path_;
  std::vector<std::pair<std::string, std::string>> fields_;
};

}  // namespace pcube::detail
