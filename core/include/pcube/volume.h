// A scalar volume: typed samples on a regular grid, x fastest, with per-axis spacing.
// Voxel (i,j,k) lies at index coordinates (i,j,k) and at world position (i·sx, j·sy, k·sz).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <memory>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "pcube/status.h"

namespace pcube {

enum class SampleType { kUInt8, kUInt16, kInt16, kFloat32 };

std::size_t SampleBytes(SampleType type);
std::string_view SampleTypeName(SampleType type);  // "uint8", "uint16", "int16", "float32"
// Parses the names above; returns false for anything else.
bool ParseSampleType(std::string_view name, SampleType* type);

// Index of a voxel in the linear array; 64-bit so that 2048³ volumes cannot overflow.
using VoxelIndex = std::int64_t;
// i + X·(j + Y·k) for a grid of dims {X, Y, Z}, x fastest, in 64-bit arithmetic.
constexpr VoxelIndex LinearIndex(const std::array<std::int64_t, 3>& dims, std::int64_t i, std::int64_t j, std::int64_t k) {
  return i + dims[0] * (j + dims[1] * k);
}

class Volume {
 public:
  Volume() = default;
  // Allocates zeroed samples. Dimensions must be ≥ 1 and spacing > 0 (checked by readers).
  Volume(std::array<std::int64_t, 3> dims, SampleType type, std::array<double, 3> spacing);
  // Wraps `size` bytes at `samples` (dims' samples of `type`, x fastest, little-endian, suitably
  // aligned for the type) without copying them: `owner` keeps them alive for as long as this
  // volume or a copy of it lives (the Python module's numpy arrays). Fails for dimensions
  // below 1, a size that does not match them, or a null or misaligned pointer. Set() writes
  // into the wrapped memory.
  static Result<Volume> Borrow(std::array<std::int64_t, 3> dims, SampleType type, std::array<double, 3> spacing, const void* samples,
                               std::size_t size, std::shared_ptr<const void> owner);
  Volume(const Volume& other);
  Volume& operator=(const Volume& other);
  Volume(Volume&& other) noexcept = default;
  Volume& operator=(Volume&& other) noexcept = default;
  // Whether the samples are wrapped memory (Borrow) rather than the volume's own.
  bool borrowed() const { return owner_ != nullptr; }

  const std::array<std::int64_t, 3>& dims() const { return dims_; }
  const std::array<double, 3>& spacing() const { return spacing_; }
  SampleType type() const { return type_; }
  VoxelIndex voxel_count() const { return dims_[0] * dims_[1] * dims_[2]; }
  std::size_t byte_size() const { return size_; }
  // Free-form description (source file or built-in name), shown by `pcube info`.
  const std::string& name() const { return name_; }
  void set_name(std::string name) { name_ = std::move(name); }
  void set_spacing(std::array<double, 3> s) { spacing_ = s; }
  // The files the samples were read from (a header and its data file, or one file); empty for
  // built-in and computed volumes. Outputs are checked against them (output_files.h).
  const std::vector<std::string>& source_files() const { return source_files_; }
  void set_source_files(std::vector<std::string> files) { source_files_ = std::move(files); }
  // What the reader found beside the samples, for `pcube info`: ("format", "NIfTI-1, .nii.gz"),
  // ("orientation", …), ("series", …), in the reader's order.
  using Facts = std::vector<std::pair<std::string, std::string>>;
  const Facts& facts() const { return facts_; }
  void set_facts(Facts facts) { facts_ = std::move(facts); }

  VoxelIndex Index(std::int64_t i, std::int64_t j, std::int64_t k) const { return LinearIndex(dims_, i, j, k); }
  // Sample value as double (slow path: tests, statistics, readers).
  double At(std::int64_t i, std::int64_t j, std::int64_t k) const { return AtIndex(Index(i, j, k)); }
  double AtIndex(VoxelIndex index) const;
  // Sample at (i,j,k) with each index clamped to the grid: the edge extension of the field.
  double AtClamped(std::int64_t i, std::int64_t j, std::int64_t k) const;
  void Set(std::int64_t i, std::int64_t j, std::int64_t k, double value);

  std::uint8_t* bytes() { return data_; }
  const std::uint8_t* bytes() const { return data_; }

  // Calls f(const T* samples) with the samples' C++ type: the one switch over SampleType.
  template <typename F>
  decltype(auto) Visit(F&& f) const {
    switch (type_) {
      case SampleType::kUInt8: return f(reinterpret_cast<const std::uint8_t*>(data_));
      case SampleType::kUInt16: return f(reinterpret_cast<const std::uint16_t*>(data_));
      case SampleType::kInt16: return f(reinterpret_cast<const std::int16_t*>(data_));
      case SampleType::kFloat32: break;
    }
    return f(reinterpret_cast<const float*>(data_));
  }

 private:
  std::array<std::int64_t, 3> dims_{0, 0, 0};
  std::array<double, 3> spacing_{1, 1, 1};
  SampleType type_ = SampleType::kUInt8;
  std::vector<std::uint8_t> own_;      // the samples, unless borrowed
  std::shared_ptr<const void> owner_;  // what keeps borrowed samples alive
  std::uint8_t* data_ = nullptr;       // own_.data() or the borrowed samples (a moved vector keeps its buffer)
  std::size_t size_ = 0;
  std::string name_;
  std::vector<std::string> source_files_;
  Facts facts_;
};

// Value statistics for `pcube info` and default isovalues.
struct VolumeStats {
  double min = 0, max = 0, mean = 0;
  std::array<double, 7> percentiles{};  // 1, 5, 25, 50, 75, 95, 99
  double otsu = 0;                      // Otsu's threshold over the histogram: a default isovalue for scans
  std::vector<std::int64_t> histogram;  // kStatsBins counts over [min, max] (exact bins for 8-bit data)
  static constexpr int kStatsBins = 1024;
};
VolumeStats ComputeStats(const Volume& volume);

}  // namespace pcube
