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

template <class T>
class [[nodiscard]] Result {
 public:
  Result(T value) : m_state(std::move(value)) {}  // NOLINT: implicit by design
  Result(Error error) : m_state(std::move(error)) {}  // NOLINT

  bool ok() const { return m_state.index() == 0; }
  explicit operator bool() const { return ok(); }

  T& value() & {
    CLOTHSIM_ASSERT(ok(), "Result::value() on an error");
    return std::get<0>(m_state);
  }
  const T& value() const& {
    CLOTHSIM_ASSERT(ok(), "Result::value() on an error");
    return std::get<0>(m_state);
  }
  T&& value() && {
    CLOTHSIM_ASSERT(ok(), "Result::value() on an error");
    return std::get<0>(std::move(m_state));
  }
  T* operator->() { return &value(); }
  const T* operator->() const { return &value(); }
  T& operator*() & { return value(); }
  const T& operator*() const& { return value(); }

  const Error& error() const {
    CLOTHSIM_ASSERT(!ok(), "Result::error() on a value");
    return std::get<1>(m_state);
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
    CLOTHSIM_ASSERT(!m_ok, "Result::error() on success");
    return m_error;
  }
  const std::string& message() const { return m_error.message; }

 private:
  Error m_error;
  bool m_ok = true;
};

using Status = Result<void>;

}  // namespace clothsim
