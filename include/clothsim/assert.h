// SPDX-License-Identifier: MIT
//
// Contract checks for programming errors (not for user input, which gets a Result error).
// The handler is replaceable, like Jolt's AssertFailed: tests install one that throws.
#pragma once

namespace clothsim {

/// Called when a CLOTHSIM_ASSERT fails. The default handler aborts without printing.
using AssertHandler = void (*)(const char* expression, const char* message, const char* file, int line);

/// Installs a handler (nullptr restores the default) and returns the previous one.
AssertHandler set_assert_handler(AssertHandler handler);

namespace detail {
void assert_failed(const char* expression, const char* message, const char* file, int line);
}  // namespace detail

}  // namespace clothsim

#if defined(CLOTHSIM_ENABLE_ASSERTS) || !defined(NDEBUG)
#define CLOTHSIM_ASSERT(cond, msg)                                             \
  do {                                                                         \
    if (!(cond)) ::clothsim::detail::assert_failed(#cond, msg, __FILE__, __LINE__); \
  } while (false)
#else
#define CLOTHSIM_ASSERT(cond, msg) \
  do {                             \
  } while (false)
#endif
