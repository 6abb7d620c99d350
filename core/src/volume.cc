// Volume storage, typed access and value statistics.
#include "pcube/volume.h"

#include <algorithm>
#include <cmath>

namespace pcube {

std::size_t SampleBytes(SampleType type) {
  switch (type) {
    case SampleType::kUInt8: return 1;
    case SampleType::kUInt16:
    case SampleType::kInt16: return 2;
    case SampleType::kFloat32: return 4;
  }
  return 1;
}

std::string_view SampleTypeName(SampleType type) {
  switch (type) {
    case SampleType::kUInt8: return "uint8";
    case SampleType::kUInt16: return "uint16";
    case SampleType::kInt16: return "int16";
    case SampleType::kFloat32: return "float32";
  }
  return "?";
}

bool ParseSampleType(std::string_view name, SampleType* type) {
  for (SampleType t : {SampleType::kUInt8, SampleType::kUInt16, SampleType::kInt16, SampleType::kFloat32}) {
    if (name == SampleTypeName(t)) {
      *type = t;
      return true;
    }
  }
  return false;
}

Volume::Volume(std::array<std::int64_t, 3> dims, SampleType type, std::array<double, 3> spacing)
    : dims_(dims), spacing_(spacing), type_(type), own_(static_cast<std::size_t>(dims[0] * dims[1] * dims[2]) * SampleBytes(type)) {
  data_ = own_.data();
  size_ = own_.size();
}

Result<Volume> Volume::Borrow(std::array<std::int64_t, 3> dims, SampleType type, std::array<double, 3> spacing, const void* samples,
                              std::size_t size, std::shared_ptr<const void> owner) {
  for (std::int64_t n : dims)
    if (n < 1 || n > (std::int64_t{1} << 40)) return Status::Error("every dimension must be at least 1");
  std::uint64_t bytes = SampleBytes(type);
  bool overflow = false;
  for (std::int64_t n : dims) overflow |= __builtin_mul_overflow(bytes, static_cast<std::uint64_t>(n), &bytes);
  if (overflow || bytes != size) return Status::Error("the samples' size does not match the dimensions and type");
  if (samples == nullptr || reinterpret_cast<std::uintptr_t>(samples) % SampleBytes(type) != 0) {
    return Status::Error("the samples must be aligned to their type's size");
  }
  Volume v;
  v.dims_ = dims, v.spacing_ = spacing, v.type_ = type;
  v.data_ = static_cast<std::uint8_t*>(const_cast<void*>(samples));
  v.size_ = size;
  v.owner_ = owner != nullptr ? std::move(owner) : std::make_shared<int>(0);
  return v;
}

Volume::Volume(const Volume& other)
    : dims_(other.dims_),
      spacing_(other.spacing_),
      type_(other.type_),
      own_(other.own_),
      owner_(other.owner_),
      size_(other.size_),
      name_(other.name_),
      source_files_(other.source_files_),
      facts_(other.facts_) {
  data_ = owner_ != nullptr ? other.data_ : own_.data();
}

Volume& Volume::operator=(const Volume& other) {
  if (this != &other) *this = Volume(other);
  return *this;
}

double Volume::AtIndex(VoxelIndex index) const {
  return Visit([index](const auto* p) { return static_cast<double>(p[index]); });
}

double Volume::AtClamped(std::int64_t i, std::int64_t j, std::int64_t k) const {
  i = std::clamp<std::int64_t>(i, 0, dims_[0] - 1);
  j = std::clamp<std::int64_t>(j, 0, dims_[1] - 1);
  k = std::clamp<std::int64_t>(k, 0, dims_[2] - 1);
  return At(i, j, k);
}

void Volume::Set(std::int64_t i, std::int64_t j, std::int64_t k, double value) {
  const VoxelIndex idx = Index(i, j, k);
  switch (type_) {
    case SampleType::kUInt8: data_[idx] = static_cast<std::uint8_t>(std::clamp(std::lround(value), 0L, 255L)); return;
    case SampleType::kUInt16: {
      const auto v = static_cast<std::uint16_t>(std::clamp(std::lround(value), 0L, 65535L));
      std::memcpy(&data_[2 * idx], &v, 2);
      return;
    }
    case SampleType::kInt16: {
      const auto v = static_cast<std::int16_t>(std::clamp(std::lround(value), -32768L, 32767L));
      std::memcpy(&data_[2 * idx], &v, 2);
      return;
    }
    case SampleType::kFloat32: {
      const auto v = static_cast<float>(value);
      std::memcpy(&data_[4 * idx], &v, 4);
      return;
    }
  }
}

VolumeStats ComputeStats(const Volume& volume) {
  VolumeStats s;
  const VoxelIndex n = volume.voxel_count();
  if (n == 0) return s;
  double lo = 1e300, hi = -1e300, sum = 0;
  volume.Visit([&](const auto* p) {
    for (VoxelIndex i = 0; i < n; ++i) {
      const double v = static_cast<double>(p[i]);
      lo = std::min(lo, v);
      hi = std::max(hi, v);
      sum += v;
    }
  });
  s.min = lo;
  s.max = hi;
  s.mean = sum / static_cast<double>(n);
  // Histogram with 1024 bins for percentiles and Otsu's threshold (exact bins for 8-bit data).
  constexpr int kBins = VolumeStats::kStatsBins;
  std::vector<std::int64_t>& hist = s.histogram;
  hist.assign(kBins, 0);
  const double width = hi > lo ? (hi - lo) / kBins : 1.0;
  volume.Visit([&](const auto* p) {
    for (VoxelIndex i = 0; i < n; ++i) {
      int b = static_cast<int>((static_cast<double>(p[i]) - lo) / width);
      hist[std::clamp(b, 0, kBins - 1)]++;
    }
  });
  const double fractions[7] = {0.01, 0.05, 0.25, 0.5, 0.75, 0.95, 0.99};
  std::int64_t acc = 0;
  int f = 0;
  for (int b = 0; b < kBins && f < 7; ++b) {
    acc += hist[b];
    while (f < 7 && static_cast<double>(acc) >= fractions[f] * static_cast<double>(n)) {
      s.percentiles[f++] = lo + (b + 0.5) * width;
    }
  }
  // Otsu: the split maximising the between-class variance.
  double total_mean = 0;
  for (int b = 0; b < kBins; ++b) total_mean += b * static_cast<double>(hist[b]);
  double w0 = 0, sum0 = 0, best = -1;
  int best_b = kBins / 2;
  for (int b = 0; b < kBins - 1; ++b) {
    w0 += static_cast<double>(hist[b]);
    sum0 += b * static_cast<double>(hist[b]);
    const double w1 = static_cast<double>(n) - w0;
    if (w0 == 0 || w1 == 0) continue;
    const double m0 = sum0 / w0, m1 = (total_mean - sum0) / w1;
    const double between = w0 * w1 * (m0 - m1) * (m0 - m1);
    if (between > best) {
      best = between;
      best_b = b;
    }
  }
  s.otsu = lo + (best_b + 1) * width;
  return s;
}

}  // namespace pcube
