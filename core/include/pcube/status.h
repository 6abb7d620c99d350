// Error results at the library boundary: a Status carries a message that names the file or
// option and the problem; Result<T> is a value or a Status. No exception escapes the public API.
// Both are [[nodiscard]]: a call whose Status is dropped does not compile without a warning.
#pragma once

#include <optional>
#include <string>
#include <utility>

namespace pcube {

class [[nodiscard]] Status {
 public:
  Status() = default;  // OK
  static Status Error(std::string message) { return Status(std::move(message)); }
  bool ok() const { return !message_.has_value(); }
  const std::string& message() const {
    static const std::string kOk = "ok";
    return message_ ? *message_ : kOk;
  }

 private:
  explicit Status(std::string m) : message_(std::move(m)) {}
  std::optional<std::string> message_;
};

template <typename T>
class [[nodiscard]] Result {
 public:
  Result(T value) : value_(std::move(value)) {}          // NOLINT(runtime/explicit)
  Result(Status status) : status_(std::move(status)) {}  // NOLINT(runtime/explicit)
  bool ok() const { return value_.has_value(); }
  const Status& status() const { return status_; }
  const T& value() const& { return *value_; }
  T& value() & { return *value_; }
  T&& value() && { return std::move(*value_); }
  const T* operator->() const { return &*value_; }
  T* operator->() { return &*value_; }

 private:
  std::optional<T> value_;
  Status status_;
};

}  // namespace pcube

// Returns the Status of `expr` from the enclosing function when it is an error:
//   PCUBE_RETURN_IF_ERROR(ParseVec3("--dir", text, &dir));
#define PCUBE_RETURN_IF_ERROR(expr)                                                        \
  do {                                                                                     \
    if (::pcube::Status pcube_status_ = (expr); !pcube_status_.ok()) return pcube_status_; \
  } while (false)
