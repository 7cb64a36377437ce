// SPDX-License-Identifier: MIT
//
// Bit scans (internal): C++17 has no std::countr_zero.
#pragma once

#include <cstddef>
#include <cstdint>

#if defined(_MSC_VER)
#include <intrin.h>
#endif

namespace clothsim::detail {

/// Index of the lowest set bit of a non-zero mask.
inline std::size_t lowest_set_bit(std::uint64_t mask) {
#if defined(_MSC_VER)
  unsigned long index = 0;
  _BitScanForward64(&index, mask);
  return index;
#else
  return static_cast<std::size_t>(__builtin_ctzll(mask));
#endif
}

}  // namespace clothsim::detail
