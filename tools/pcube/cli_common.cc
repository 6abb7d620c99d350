// Input loading and option parsing for the pcube CLI.
#include <cmath>
#include <filesystem>

#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <limits>

#include "cli.h"

namespace pcube::cli {

void InputOptions::Add(CLI::App* app) {
  app->add_option("input", input,
                  "volume file (.nrrd .nhdr .mhd .mha .nii .nii.gz .hdr/.img, a DICOM folder or slice, or raw with --dims) or "
                  "built-in: ml[:N], blocks[:N], sphere[:N]")
      ->capture_default_str();
  app->add_option("--dims", dims, "raw input: X,Y,Z samples");
  app->add_option("--type", type, "raw input: uint8|uint16|int16|float32")->capture_default_str();
  app->add_option("--endian", endian, "raw input: little|big")->capture_default_str();
  app->add_option("--spacing", spacing, "voxel spacing sx,sy,sz (raw input; overrides a file's)");
  app->add_flag("--allow-outside-data", allow_outside_data, "let a detached header name data files outside its own folder");
  app->add_option("--frame", frame, "4-D NIfTI: which 3-D volume to read (from 0)")->capture_default_str();
  app->add_option("--series", series, "DICOM folder: the Series Instance UID to read (default: the largest series)");
}

Status ParseNumbers(const std::string& option, const std::string& text, std::size_t n, const char* names, double* out) {
  const std::string expected = option + ": expected " + std::to_string(n) + " finite numbers " + names + ", got '" + text + "'";
  std::vector<double> v;
  std::string t = text;
  for (char& c : t)
    if (c == ',') c = ' ';
  std::size_t pos = 0;
  while (pos < t.size()) {
    while (pos < t.size() && t[pos] == ' ') ++pos;
    if (pos >= t.size()) break;
    std::size_t used = 0;
    try {
      v.push_back(std::stod(t.substr(pos), &used));
    } catch (...) {
      return Status::Error(expected);
    }
    pos += used;
    if (pos < t.size() && t[pos] != ' ') return Status::Error(expected);
  }
  if (v.size() != n) return Status::Error(expected);
  for (double x : v)
    if (!std::isfinite(x)) return Status::Error(expected);
  std::copy(v.begin(), v.end(), out);
  return Status();
}

Status ParseVec3(const std::string& option, const std::string& text, std::array<double, 3>* out) {
  return ParseNumbers(option, text, 3, "x,y,z", out->data());
}

Status ParseSize(const std::string& text, int* width, int* height) {
  const std::size_t x = text.find_first_of("xX");
  auto parse = [](const std::string& s, int* out) {
    if (s.empty() || s.size() > 6 || s.find_first_not_of("0123456789") != std::string::npos) return false;
    *out = std::stoi(s);
    return *out >= 1 && *out <= 16384;
  };
  bool ok = x == std::string::npos ? parse(text, width) && parse(text, height)
                                   : parse(text.substr(0, x), width) && parse(text.substr(x + 1), height);
  if (!ok) return Status::Error("--size: expected N or WxH with sizes from 1 to 16384, got '" + text + "'");
  return Status();
}

Status ParseByteSize(const std::string& option, const std::string& text, std::uint64_t* bytes) {
  const Status bad = Status::Error(option + ": expected a size in bytes such as 4G, 512M or 1000000, got '" + text + "'");
  std::size_t digits = 0;
  while (digits < text.size() && text[digits] >= '0' && text[digits] <= '9') ++digits;
  if (digits == 0 || digits > 15) return bad;
  std::uint64_t value = std::stoull(text.substr(0, digits));
  std::string unit = text.substr(digits);
  for (char& c : unit) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  if (unit.size() > 1 && (unit.substr(1) == "B" || unit.substr(1) == "IB")) unit = unit.substr(0, 1);
  int shift = 0;
  if (unit == "K") shift = 10;
  else if (unit == "M") shift = 20;
  else if (unit == "G") shift = 30;
  else if (unit == "T") shift = 40;
  else if (!unit.empty() && unit != "B") return bad;
  if (shift > 0 && value > (std::uint64_t{1} << (63 - shift))) return bad;
  value <<= shift;
  if (value == 0) return Status::Error(option + ": must be more than 0 bytes");
  *bytes = value;
  return Status();
}

std::uint64_t DefaultMemoryLimit() {
  std::uint64_t limit = std::numeric_limits<std::uint64_t>::max();
  const long pages = sysconf(_SC_PHYS_PAGES), page = sysconf(_SC_PAGESIZE);
  if (pages > 0 && page > 0) limit = static_cast<std::uint64_t>(pages) * static_cast<std::uint64_t>(page);
  for (int resource : {RLIMIT_AS, RLIMIT_DATA}) {
    struct rlimit r {};
    if (getrlimit(resource, &r) == 0 && r.rlim_cur != RLIM_INFINITY) limit = std::min<std::uint64_t>(limit, r.rlim_cur);
  }
  return limit / 4 * 3;
}

std::string ByteText(std::uint64_t bytes) {
  char text[64];
  const double b = static_cast<double>(bytes);
  if (bytes >= (std::uint64_t{1} << 30)) std::snprintf(text, sizeof text, "%.2f GiB", b / 1073741824.0);
  else if (bytes >= (std::uint64_t{1} << 20)) std::snprintf(text, sizeof text, "%.1f MiB", b / 1048576.0);
  else std::snprintf(text, sizeof text, "%llu bytes", static_cast<unsigned long long>(bytes));
  return text;
}

Status ParseInputOptions(const InputOptions& o, InputPlan* out) {
  out->input = o.input;
  out->allow_outside_data = o.allow_outside_data;
  if (o.frame < 0) return Status::Error("--frame: must be 0 or more, got " + std::to_string(o.frame));
  out->frame = o.frame;
  out->series = o.series;
  if (o.input.empty()) return Status::Error("input: empty name (give a volume file or a built-in: ml[:N], blocks[:N], sphere[:N])");
  if (!o.spacing.empty()) {
    PCUBE_RETURN_IF_ERROR(ParseVec3("--spacing", o.spacing, &out->spacing));
    if (Status c = CheckSpacing(out->spacing); !c.ok()) return Status::Error("--spacing: " + c.message());
    out->spacing_given = true;
  }
  const bool raw_options = o.type != "uint8" || o.endian != "little";
  if (o.dims.empty()) {
    if (raw_options) return Status::Error("--type and --endian describe headerless raw input: give --dims too");
    return Status();
  }
  out->raw = true;
  RawLayout& layout = out->layout;
  std::array<double, 3> d{};
  PCUBE_RETURN_IF_ERROR(ParseVec3("--dims", o.dims, &d));
  for (int a = 0; a < 3; ++a) {
    if (d[a] < 1 || d[a] != std::floor(d[a]) || d[a] > 1e9)
      return Status::Error("--dims: expected three positive integers, got '" + o.dims + "'");
    layout.dims[a] = static_cast<std::int64_t>(d[a]);
  }
  if (!ParseSampleType(o.type, &layout.type))
    return Status::Error("--type: expected uint8|uint16|int16|float32, got '" + o.type + "'");
  if (o.endian != "little" && o.endian != "big") return Status::Error("--endian: expected little|big, got '" + o.endian + "'");
  layout.big_endian = o.endian == "big";
  layout.spacing = out->spacing;
  return Status();
}

Result<Volume> LoadInput(const InputPlan& plan, RegionRequest* region) {
  namespace fs = std::filesystem;
  if (plan.raw) return ReadRaw(plan.input, plan.layout, region);
  std::error_code ec;
  const bool exists = fs::exists(fs::symlink_status(plan.input, ec));
  if (!exists) {
    const std::string base = plan.input.substr(0, plan.input.find(':'));
    if (base == "ml" || base == "blocks" || base == "sphere") {
      auto v = MakeBuiltin(plan.input, region);
      if (v.ok() && plan.spacing_given) v->set_spacing(plan.spacing);
      return v;
    }
    return Status::Error(plan.input + ": file not found (and not a built-in volume: ml[:N], blocks[:N], sphere[:N])");
  }
  ReadOptions ro;
  ro.allow_outside_data_files = plan.allow_outside_data;
  ro.frame = plan.frame;
  ro.series = plan.series;
  ro.region = region;
  Result<Volume> volume = ReadVolumeFile(plan.input, ro);
  if (volume.ok() && plan.spacing_given) volume->set_spacing(plan.spacing);
  return volume;
}

double MedianOf(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n == 0 ? 0 : n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

Volume ViewOf(const std::shared_ptr<const Volume>& volume) {
  // Borrow fails only for samples that do not match their dimensions: a Volume's always do.
  auto v = Volume::Borrow(volume->dims(), volume->type(), volume->spacing(), volume->bytes(), volume->byte_size(), volume);
  v->set_name(volume->name());
  v->set_source_files(volume->source_files());
  v->set_facts(volume->facts());
  return std::move(v).value();
}

Result<Volume> LoadInput(const InputOptions& o) {
  InputPlan plan;
  PCUBE_RETURN_IF_ERROR(ParseInputOptions(o, &plan));
  return LoadInput(plan);
}

}  // namespace pcube::cli
