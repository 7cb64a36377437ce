// SPDX-License-Identifier: MIT
//
// Grouping items by key into compressed rows (internal): the count / prefix-sum / fill pattern
// behind every "items of each vertex / cluster / particle" table of the library.
#pragma once

#include <cstdint>
#include <vector>

namespace clothsim::detail {

/// Group k's values are values[begin[k]] up to values[begin[k + 1]], in the order they were emitted.
struct Groups {
  std::vector<std::uint32_t> begin;  ///< key_count + 1 offsets
  std::vector<std::uint32_t> values;
};

/// `emit_all(i, emit)` calls emit(key, value) for each group item i adds a value to (keys below
/// key_count; none, one or several per item); it is called twice per item, so it must be pure.
template <class EmitAll>
Groups group_by_key(std::size_t item_count, std::size_t key_count, EmitAll emit_all) {
  Groups g;
  g.begin.assign(key_count + 1, 0);
  for (std::size_t i = 0; i < item_count; ++i) emit_all(i, [&](std::size_t key, std::uint32_t) { ++g.begin[key + 1]; });
  for (std::size_t k = 0; k < key_count; ++k) g.begin[k + 1] += g.begin[k];
  g.values.resize(g.begin[key_count]);
  std::vector<std::uint32_t> fill(g.begin.begin(), g.begin.end() - 1);
  for (std::size_t i = 0; i < item_count; ++i)
    emit_all(i, [&](std::size_t key, std::uint32_t value) { g.values[fill[key]++] = value; });
  return g;
}

}  // namespace clothsim::detail
