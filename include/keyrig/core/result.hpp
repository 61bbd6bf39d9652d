// keyrig/core/result.hpp — errors for bad data (files, tracker streams, user options).
//
// Policy (see STYLE.md §4): caller bugs are asserted; bad data returns Result<T>. No exception
// crosses the library API. `Error::where` locates the problem in the input, for example
// `walk.glb: /skins/0/joints/3` or `clip.json: /frames/12/points/4`.
#pragma once

#include <cassert>
#include <string>
#include <utility>
#include <variant>

namespace keyrig {

// Closed set of error kinds. The CLI maps them to named exit codes.
enum class ErrorCode {
  InvalidArgument,  // an option or parameter out of its documented range
  Parse,            // syntax: malformed JSON, truncated binary, not a number
  Format,           // well-formed but violates the format (wrong count, bad index, NaN)
  Unsupported,      // valid input that keyrig does not handle (e.g. non-uniform joint scale)
  Limit,            // exceeds a limit from io/limits.hpp
  NotFound,         // a named joint, keypoint or animation does not exist
  Io,               // the file system refused (missing file, cannot write)
};

const char* to_string(ErrorCode code);

struct Error {
  ErrorCode code = ErrorCode::Format;
  std::string message;  // what was expected and what was found
  std::string where;    // file and location inside it; may be empty

  // "where: message" (or just the message when `where` is empty): one line for users.
  std::string to_string() const;
};

[[nodiscard]] inline Error make_error(ErrorCode code, std::string message, std::string where = {}) {
  return Error{code, std::move(message), std::move(where)};
}

// A value or an Error. Replace with std::expected once we move to C++23.
template <class T>
class [[nodiscard]] Result {
 public:
  Result(T value) : v_(std::move(value)) {}      // NOLINT(google-explicit-constructor)
  Result(Error error) : v_(std::move(error)) {}  // NOLINT(google-explicit-constructor)

  bool ok() const { return v_.index() == 0; }
  explicit operator bool() const { return ok(); }

  T& value() & { assert(ok()); return std::get<0>(v_); }
  const T& value() const& { assert(ok()); return std::get<0>(v_); }
  T&& value() && { assert(ok()); return std::get<0>(std::move(v_)); }
  T* operator->() { return &value(); }
  const T* operator->() const { return &value(); }
  T& operator*() & { return value(); }
  const T& operator*() const& { return value(); }

  const Error& error() const { assert(!ok()); return std::get<1>(v_); }

 private:
  std::variant<T, Error> v_;
};

struct Ok {};
using Status = Result<Ok>;

}  // namespace keyrig

// Propagate an error from an expression returning Result<...>.
#define KEYRIG_TRY_STATUS(expr)                       \
  do {                                                \
    auto keyrig_try_result_ = (expr);                 \
    if (!keyrig_try_result_) return keyrig_try_result_.error(); \
  } while (0)
