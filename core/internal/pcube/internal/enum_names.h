// One table of names per option enum, for its Name and Parse functions (render.h, filter.h):
// a name not in the table is refused with the choices listed, never mapped to a default.
#pragma once

#include <array>
#include <string>
#include <string_view>
#include <utility>

#include "pcube/status.h"

namespace pcube::internal {

template <typename E, std::size_t N>
using EnumNames = std::array<std::pair<E, std::string_view>, N>;

template <typename E, std::size_t N>
std::string_view EnumName(const EnumNames<E, N>& names, E value) {
  for (const auto& [e, name] : names)
    if (e == value) return name;
  return "?";
}

// `what` names the thing in the message: "unknown filter 'cubic' (choose quadratic or trilinear)".
template <typename E, std::size_t N>
Result<E> ParseEnum(const EnumNames<E, N>& names, std::string_view what, std::string_view text) {
  std::string choices;
  for (std::size_t i = 0; i < N; ++i) {
    if (names[i].second == text) return names[i].first;
    choices += std::string(i == 0 ? "" : i + 1 == N ? " or " : ", ") + std::string(names[i].second);
  }
  return Status::Error("unknown " + std::string(what) + " '" + std::string(text) + "' (choose " + choices + ")");
}

}  // namespace pcube::internal
