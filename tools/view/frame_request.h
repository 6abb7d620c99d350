// What a frame request of `pcube view` asks for (GET /api/frame?iso=…&azimuth=…): its
// parameters checked one by one, merged into the command line's render options, and the
// `pcube render` command line that makes the same image. No HTTP here: the server hands the
// query's (name, value) pairs in, and a bad one comes back as a Status whose message the page
// shows (HTTP 400).
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "option_list.h"
#include "pcube/status.h"

namespace pcube::view {

// Largest image side a request may ask for, and the reduction of a preview (each side / 4).
inline constexpr int kMaxImageSide = 4096;
inline constexpr int kPreviewDivisor = 4;

// The frame as the page shows it. filter: "quadratic", "trilinear" or "prefiltered" (the
// quadratic filter over the interpolating spline's coefficients, --prefilter).
struct FrameRequest {
  cli::OptionPairs options;  // the command line's render options with the request's applied
  bool prefiltered = false;
  bool preview = false;  // the reduced image shown while the input moves
  std::string command;   // `pcube render …` for this very image
};

// Parameters a request may carry, and what each takes.
struct RequestParameter {
  const char* name;
  const char* takes;
};
const std::vector<RequestParameter>& FrameParameters();

// `base`: the command line's render options (as typed, without --prefilter); `input`: INPUT
// as typed; `prefiltered`: the filter choice when the request names none; `max_threads`: the
// most --threads a request may ask for (0 is always allowed: every core); `render_options`
// tells flags from options with a value for the command line.
Result<FrameRequest> ParseFrameRequest(const std::vector<std::pair<std::string, std::string>>& query, const cli::OptionPairs& base,
                                       const std::string& input, bool prefiltered, int max_threads,
                                       const cli::RenderOptionList& render_options);

// `text` quoted for a POSIX shell where it needs quoting.
std::string ShellQuote(const std::string& text);
// The shortest decimal text that reads back as `v`.
std::string ShortestNumber(double v);

}  // namespace pcube::view
