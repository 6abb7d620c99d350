// ParseFrameRequest (frame_request.h): every request parameter checked before it reaches the
// render options, so that a request can only ask for what the command line could.
#include "frame_request.h"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <algorithm>
#include <set>

namespace pcube::view {
namespace {

Status Bad(const std::string& name, const std::string& value, const std::string& why) {
  std::string shown = value.size() > 40 ? value.substr(0, 40) + "…" : value;
  for (char& c : shown)
    if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) c = '?';  // the message goes into a page
  return Status::Error(name + "=" + shown + ": " + why);
}

// A finite decimal number and nothing else ("1e400", "nan", "0x10", " 1" refused).
Status ParseFinite(const std::string& name, const std::string& value, double* out) {
  if (value.empty() || value.size() > 64 || value.find_first_not_of("0123456789+-.eE") != std::string::npos)
    return Bad(name, value, "expected a decimal number");
  errno = 0;
  char* end = nullptr;
  const double v = std::strtod(value.c_str(), &end);
  if (end != value.c_str() + value.size()) return Bad(name, value, "expected a decimal number");
  if (!std::isfinite(v) || errno == ERANGE) return Bad(name, value, "expected a finite number");
  *out = v;
  return Status();
}

Status ParseInteger(const std::string& name, const std::string& value, int lo, int hi, int* out) {
  if (value.empty() || value.size() > 9 || value.find_first_not_of("0123456789") != std::string::npos)
    return Bad(name, value, "expected a whole number");
  const int v = std::atoi(value.c_str());
  if (v < lo || v > hi) return Bad(name, value, "must be between " + std::to_string(lo) + " and " + std::to_string(hi));
  *out = v;
  return Status();
}

Status ParseChoice(const std::string& name, const std::string& value, const std::vector<std::string>& choices) {
  for (const std::string& c : choices)
    if (value == c) return Status();
  std::string list;
  for (std::size_t i = 0; i < choices.size(); ++i) list += (i ? (i + 1 == choices.size() ? " or " : ", ") : "") + choices[i];
  return Bad(name, value, "choose " + list);
}

// Sets `option` in `options`: replaces it where the command line gave it, else appends.
void SetOption(cli::OptionPairs* options, const std::string& option, const std::string& text) {
  for (auto& [o, t] : *options)
    if (o == option) {
      t = text;
      return;
    }
  options->emplace_back(option, text);
}

void RemoveOption(cli::OptionPairs* options, const std::string& option) {
  std::erase_if(*options, [&](const auto& p) { return p.first == option; });
}

}  // namespace

const std::vector<RequestParameter>& FrameParameters() {
  static const std::vector<RequestParameter> parameters = {
      {"iso", "a finite number"},
      {"azimuth", "degrees about the up vector"},
      {"elevation", "degrees towards -up"},
      {"zoom", "a magnification > 0"},
      {"fov", "perspective: vertical field of view, degrees"},
      {"size", "N or WxH, at most 4096 a side"},
      {"filter", "quadratic, trilinear or prefiltered"},
      {"roots", "exact or sampled"},
      {"camera", "orthographic or perspective"},
      {"threads", "0 (every core) up to the cores of the machine"},
      {"preview", "1: the reduced image (each side / 4), 0: the full one"},
  };
  return parameters;
}

std::string ShortestNumber(double v) {
  char text[32];
  // From as many digits as the integer part has, so that %g writes 30 and not 3e+01.
  const int integer_digits = std::fabs(v) >= 1 ? static_cast<int>(std::floor(std::log10(std::fabs(v)))) + 1 : 1;
  for (int digits = std::min(17, integer_digits); digits <= 17; ++digits) {
    std::snprintf(text, sizeof text, "%.*g", digits, v);
    if (std::strtod(text, nullptr) == v) break;
  }
  return text;
}

std::string ShellQuote(const std::string& text) {
  if (!text.empty() &&
      text.find_first_not_of("ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789_./:,=+-@%") == std::string::npos)
    return text;
  std::string quoted = "'";
  for (char c : text) quoted += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return quoted + "'";
}

Result<FrameRequest> ParseFrameRequest(const std::vector<std::pair<std::string, std::string>>& query, const cli::OptionPairs& base,
                                       const std::string& input, bool prefiltered, int max_threads,
                                       const cli::RenderOptionList& render_options) {
  FrameRequest r;
  r.options = base;
  r.prefiltered = prefiltered;
  std::set<std::string> seen;
  int width = 0, height = 0;
  for (const auto& [name, value] : query) {
    if (!seen.insert(name).second) return Bad(name, value, "given twice");
    if (name == "iso" || name == "azimuth" || name == "elevation" || name == "zoom" || name == "fov") {
      double v = 0;
      PCUBE_RETURN_IF_ERROR(ParseFinite(name, value, &v));
      if (name == "zoom" && !(v > 0)) return Bad(name, value, "must be greater than 0");
      SetOption(&r.options, "--" + name, ShortestNumber(v));
    } else if (name == "size") {
      if (value.size() > 16 || !cli::ParseSize(value, &width, &height).ok())
        return Bad(name, value, "expected N or WxH (whole numbers)");
      if (width < 1 || height < 1 || width > kMaxImageSide || height > kMaxImageSide)
        return Bad(name, value, "each side must be between 1 and " + std::to_string(kMaxImageSide));
    } else if (name == "filter") {
      PCUBE_RETURN_IF_ERROR(ParseChoice(name, value, {"quadratic", "trilinear", "prefiltered"}));
      r.prefiltered = value == "prefiltered";
      SetOption(&r.options, "--filter", value == "trilinear" ? "trilinear" : "quadratic");
    } else if (name == "roots") {
      PCUBE_RETURN_IF_ERROR(ParseChoice(name, value, {"exact", "sampled"}));
      SetOption(&r.options, "--roots", value);
    } else if (name == "camera") {
      PCUBE_RETURN_IF_ERROR(ParseChoice(name, value, {"orthographic", "perspective"}));
      SetOption(&r.options, "--camera", value);
    } else if (name == "threads") {
      int threads = 0;
      PCUBE_RETURN_IF_ERROR(ParseInteger(name, value, 0, max_threads, &threads));
      SetOption(&r.options, "--threads", value);
    } else if (name == "preview") {
      PCUBE_RETURN_IF_ERROR(ParseChoice(name, value, {"0", "1"}));
      r.preview = value == "1";
    } else {
      std::string known;
      for (const RequestParameter& p : FrameParameters()) known += (known.empty() ? "" : ", ") + std::string(p.name);
      return Bad(name, value, "unknown parameter (known: " + known + ")");
    }
  }
  if (seen.count("size") == 0) {
    // The command line's --size, or render's default.
    std::string size = "512";
    for (const auto& [o, t] : r.options)
      if (o == "--size") size = t;
    if (!cli::ParseSize(size, &width, &height).ok()) return Status::Error("--size " + size + ": expected N or WxH");
  }
  if (r.preview) {
    width = std::max(1, (width + kPreviewDivisor - 1) / kPreviewDivisor);
    height = std::max(1, (height + kPreviewDivisor - 1) / kPreviewDivisor);
  }
  SetOption(&r.options, "--size", width == height ? std::to_string(width) : std::to_string(width) + "x" + std::to_string(height));
  // --prefilter follows the filter choice; perspective-only settings leave with an orthographic camera.
  RemoveOption(&r.options, "--prefilter");
  if (r.prefiltered) {
    SetOption(&r.options, "--filter", "quadratic");
    r.options.emplace_back("--prefilter", "");
  }
  std::string camera = "orthographic";
  for (const auto& [o, t] : r.options)
    if (o == "--camera") camera = t;
  if (camera != "perspective")
    for (const char* o : {"--fov", "--eye", "--look-at", "--near"}) RemoveOption(&r.options, o);
  r.command = "pcube render " + ShellQuote(input);
  for (const auto& [o, t] : r.options) {
    bool flag = false;
    render_options.Has(o, &flag);
    r.command += " " + o;
    if (!flag) r.command += " " + (t.empty() ? std::string("''") : ShellQuote(t));
  }
  r.command += " --out pcube.png";
  return r;
}

}  // namespace pcube::view
