// SPDX-License-Identifier: MIT
//
// Result<T>: a value or a readable error, for everything that can fail on user input
// (import, build, settings). The library never throws across its API.
#pragma once

#include <string>
#include <utility>
#include <variant>

#include "clothsim/assert.h"

namespace clothsim {

enum class ErrorCode {
  kInvalidArgument,  ///< A caller-supplied value is out of range, non-finite or inconsistent.
  kIoError,          ///< A file could not be read.
  kParseError,       ///< A file was read but its content is not a valid asset.
  kUnsupported,      ///< Valid input that this version cannot handle.
};

struct Error {
  ErrorCode code = ErrorCode::kInvalidArgument;
  std::string message;
};

inline Error make_error(ErrorCode code, std::string message) { return Error{code, std::move(message)}; }

namespace detail {
/// Result::value() on an error, or error() on a value: a programming error, checked in every
/// build. It prints the error's message to stderr, calls the assert handler (assert.h) and aborts;
/// it never returns and never throws (unless an installed handler does).
[[noreturn]] void value_of_error(const Error& error);
[[noreturn]] void error_of_value();
}  // namespace detail

/// A value or an error. Reading the value of an error (or the error of a value) is a programming
/// error that stops the program with the error's message, in every build: test ok() first.
template <class T>
class [[nodiscard]] Result {
 public:
  Result(T value) : m_state(std::move(value)) {}  // NOLINT: implicit by design
  Result(Error error) : m_state(std::move(error)) {}  // NOLINT

  bool ok() const { return m_state.index() == 0; }
  explicit operator bool() const { return ok(); }

  T& value() & {
    if (!ok()) detail::value_of_error(*std::get_if<1>(&m_state));
    return *std::get_if<0>(&m_state);
  }
  const T& value() const& {
    if (!ok()) detail::value_of_error(*std::get_if<1>(&m_state));
    return *std::get_if<0>(&m_state);
  }
  T&& value() && {
    if (!ok()) detail::value_of_error(*std::get_if<1>(&m_state));
    return std::move(*std::get_if<0>(&m_state));
  }
  T* operator->() { return &value(); }
  const T* operator->() const { return &value(); }
  T& operator*() & { return value(); }
  const T& operator*() const& { return value(); }

  const Error& error() const {
    if (ok()) detail::error_of_value();
    return *std::get_if<1>(&m_state);
  }
  /// The error message, or an empty string when ok.
  const std::string& message() const {
    static const std::string kEmpty;
    return ok() ? kEmpty : std::get<1>(m_state).message;
  }

 private:
  std::variant<T, Error> m_state;
};

/// Result without a value: success, or an error.
template <>
class [[nodiscard]] Result<void> {
 public:
  Result() = default;
  Result(Error error) : m_error(std::move(error)), m_ok(false) {}  // NOLINT

  bool ok() const { return m_ok; }
  explicit operator bool() const { return m_ok; }
  const Error& error() const {
    if (m_ok) detail::error_of_value();
    return m_error;
  }
  const std::string& message() const { return m_error.message; }

 private:
  Error m_error;
  bool m_ok = true;
};

using Status = Result<void>;

}  // namespace clothsim
