// Shared helpers of the readers: the internal error type, file access and sample decoding.
// Internal header (not installed).
#pragma once

#include <cstdint>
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
[[noreturn]] inline void Fail(const std::string& path, const std::string& problem) {
  throw ReadError(path + ": " + problem);
}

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
std::vector<std::uint8_t> Inflate(const std::string& path, const std::uint8_t* data, std::size_t size,
                                  std::uint64_t expected);
// Product of dims as bytes with overflow and limit checks.
std::uint64_t CheckedBytes(const std::string& path, const std::array<std::int64_t, 3>& dims, SampleType type,
                           std::int64_t max_voxels);
// Fills a volume from raw sample bytes in the given byte order; rejects NaN/Inf floats.
Volume MakeVolume(const std::string& path, const std::array<std::int64_t, 3>& dims, SampleType type,
                  const std::array<double, 3>& spacing, bool big_endian, std::vector<std::uint8_t> raw);
// Resolves a detached data file relative to the header's folder, enforcing the folder rule.
std::string ResolveDataFile(const std::string& header_path, const std::string& name, bool allow_outside);
// Parses "a b c" (or "a,b,c") into numbers; false on anything else.
bool ParseNumbers(const std::string& s, std::vector<double>* out);

}  // namespace pcube::detail
