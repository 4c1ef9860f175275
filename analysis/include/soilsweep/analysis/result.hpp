#pragma once
// Errors as values for the analysis library: a function that can fail on user input (a missing or
// unreadable database, a sweep that is not there) returns Result<T>; the caller (cli/) prints the
// one-line message and exits with `code`. Nothing here throws across the library's boundary.
#include <optional>
#include <string>
#include <utility>
#include <variant>

namespace soilsweep::analysis {

struct Error {
  std::string message;  // one line naming the input (file, option, field) and what was expected
  int code = 1;         // the process exit status the command should end with
};

template <class T>
class [[nodiscard]] Result {
 public:
  Result(T value) : v_(std::move(value)) {}  // NOLINT: implicit, as std::expected
  Result(Error e) : v_(std::move(e)) {}      // NOLINT
  bool ok() const { return v_.index() == 0; }
  explicit operator bool() const { return ok(); }
  T& value() & { return std::get<0>(v_); }
  const T& value() const& { return std::get<0>(v_); }
  T&& value() && { return std::get<0>(std::move(v_)); }
  T& operator*() & { return value(); }
  const T& operator*() const& { return value(); }
  T* operator->() { return &value(); }
  const T* operator->() const { return &value(); }
  const Error& error() const { return std::get<1>(v_); }

 private:
  std::variant<T, Error> v_;
};

// A Result without a value: std::nullopt on success.
using Status = std::optional<Error>;

}  // namespace soilsweep::analysis
