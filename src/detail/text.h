// SPDX-License-Identifier: MIT
//
// Small text helpers: the plain-text readers' (OBJ, .mhclo) strict numbers, words and errors that
// name the file, and the names of length units in messages.
#pragma once

#include <cmath>
#include <cstdlib>
#include <sstream>
#include <string>
#include <vector>

#include "clothsim/result.h"
#include "clothsim/types.h"

namespace clothsim::detail {

/// The length unit `decades` powers of ten below a metre (1 dm, 2 cm, 3 mm), or null.
inline const char* unit_decades_name(int decades) {
  return decades == 1 ? "dm" : decades == 2 ? "cm" : decades == 3 ? "mm" : nullptr;
}

inline Error file_error(const std::string& file, ErrorCode code, const std::string& what) {
  return make_error(code, "'" + file + "': " + what);
}

inline Error line_error(const std::string& file, std::size_t line, const std::string& what) {
  return file_error(file, ErrorCode::kParseError, "line " + std::to_string(line) + ": " + what);
}

/// A finite number of magnitude <= 1e15 filling the whole token.
inline bool parse_real(const std::string& token, Real& out) {
  char* end = nullptr;
  const double v = std::strtod(token.c_str(), &end);
  if (end == token.c_str() || *end != '\0' || !std::isfinite(v) || std::fabs(v) > 1e15) return false;
  out = static_cast<Real>(v);
  return true;
}

/// An integer at the start of the token, ending it or followed by '/' (OBJ's v/vt/vn).
inline bool parse_index(const std::string& token, long& out) {
  char* end = nullptr;
  out = std::strtol(token.c_str(), &end, 10);
  return end != token.c_str() && (*end == '\0' || *end == '/');
}

inline std::vector<std::string> split_words(const std::string& line) {
  std::istringstream in(line);
  std::vector<std::string> out;
  for (std::string t; in >> t;) out.push_back(t);
  return out;
}

}  // namespace clothsim::detail
