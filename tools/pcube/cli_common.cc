// Input loading and option parsing for the pcube CLI.
#include <cmath>
#include <filesystem>

#include <unistd.h>

#include "cli.h"

namespace pcube::cli {

void InputOptions::Add(CLI::App* app) {
  app->add_option("input", input, "volume file (.nrrd .nhdr .mhd .mha, or raw with --dims) or built-in: ml[:N], blocks[:N], sphere[:N]")
      ->capture_default_str();
  app->add_option("--dims", dims, "raw input: X,Y,Z samples");
  app->add_option("--type", type, "raw input: uint8|uint16|int16|float32")->capture_default_str();
  app->add_option("--endian", endian, "raw input: little|big")->capture_default_str();
  app->add_option("--spacing", spacing, "voxel spacing sx,sy,sz (raw input; overrides a file's)");
  app->add_flag("--allow-outside-data", allow_outside_data,
                "let a detached header name data files outside its own folder");
}

Status ParseVec3(const std::string& option, const std::string& text, std::array<double, 3>* out) {
  std::vector<double> v;
  std::string t = text;
  for (char& c : t) if (c == ',') c = ' ';
  std::size_t pos = 0;
  while (pos < t.size()) {
    while (pos < t.size() && t[pos] == ' ') ++pos;
    if (pos >= t.size()) break;
    std::size_t used = 0;
    try {
      v.push_back(std::stod(t.substr(pos), &used));
    } catch (...) {
      return Status::Error(option + ": expected three numbers x,y,z, got '" + text + "'");
    }
    pos += used;
    if (pos < t.size() && t[pos] != ' ') return Status::Error(option + ": expected three numbers x,y,z, got '" + text + "'");
  }
  if (v.size() != 3 || !std::isfinite(v[0]) || !std::isfinite(v[1]) || !std::isfinite(v[2])) {
    return Status::Error(option + ": expected three finite numbers x,y,z, got '" + text + "'");
  }
  *out = {v[0], v[1], v[2]};
  return Status();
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

Status CheckOutputPath(const std::string& option, const std::string& path, const std::string& input) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (path.empty()) return Status::Error(option + ": empty path");
  if (fs::exists(input, ec) && fs::equivalent(path, input, ec)) {
    return Status::Error(option + " " + path + ": refusing to overwrite the input volume");
  }
  if (fs::is_directory(path, ec)) return Status::Error(option + " " + path + ": is a directory");
  const fs::path dir = fs::path(path).parent_path();
  if (!dir.empty() && !fs::is_directory(dir, ec)) {
    return Status::Error(option + " " + path + ": folder '" + dir.string() + "' does not exist");
  }
  // Checked before rendering so that an unwritable second output cannot leave the first one
  // written and the run failed.
  if (access(dir.empty() ? "." : dir.c_str(), W_OK | X_OK) != 0) {
    return Status::Error(option + " " + path + ": folder '" + (dir.empty() ? std::string(".") : dir.string()) + "' is not writable");
  }
  if (fs::exists(path, ec) && access(path.c_str(), W_OK) != 0) {
    return Status::Error(option + " " + path + ": existing file is not writable");
  }
  return Status();
}

Result<Volume> LoadInput(const InputOptions& o) {
  namespace fs = std::filesystem;
  std::array<double, 3> spacing{1, 1, 1};
  if (!o.spacing.empty()) {
    Status s = ParseVec3("--spacing", o.spacing, &spacing);
    if (!s.ok()) return s;
    for (double v : spacing)
      if (!(v > 0)) return Status::Error("--spacing: values must be positive, got '" + o.spacing + "'");
  }
  std::error_code ec;
  const bool is_file = fs::exists(o.input, ec);
  Result<Volume> volume = Status::Error("");
  if (!o.dims.empty()) {
    RawLayout layout;
    std::array<double, 3> d{};
    Status s = ParseVec3("--dims", o.dims, &d);
    if (!s.ok()) return s;
    for (int a = 0; a < 3; ++a) {
      if (d[a] < 1 || d[a] != std::floor(d[a]) || d[a] > 1e9) return Status::Error("--dims: expected three positive integers, got '" + o.dims + "'");
      layout.dims[a] = static_cast<std::int64_t>(d[a]);
    }
    if (!ParseSampleType(o.type, &layout.type)) return Status::Error("--type: expected uint8|uint16|int16|float32, got '" + o.type + "'");
    if (o.endian != "little" && o.endian != "big") return Status::Error("--endian: expected little|big, got '" + o.endian + "'");
    layout.big_endian = o.endian == "big";
    layout.spacing = spacing;
    return ReadRaw(o.input, layout);
  }
  if (!is_file) {
    const std::string base = o.input.substr(0, o.input.find(':'));
    if (base == "ml" || base == "blocks" || base == "sphere") return MakeBuiltin(o.input);
    return Status::Error(o.input + ": file not found (and not a built-in volume: ml[:N], blocks[:N], sphere[:N])");
  }
  ReadOptions ro;
  ro.allow_outside_data_files = o.allow_outside_data;
  volume = ReadVolumeFile(o.input, ro);
  if (volume.ok() && !o.spacing.empty()) volume->set_spacing(spacing);
  return volume;
}

}  // namespace pcube::cli
