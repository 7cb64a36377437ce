// SPDX-License-Identifier: MIT
//
// Library version.
#pragma once

#define CLOTHSIM_VERSION_MAJOR 0
#define CLOTHSIM_VERSION_MINOR 1
#define CLOTHSIM_VERSION_PATCH 0

namespace clothsim {

/// "major.minor.patch" of the library that was linked.
const char* version_string();

}  // namespace clothsim
