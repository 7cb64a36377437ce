// SPDX-License-Identifier: MIT
//
// Procedural cloth for the benchmark scenes: grids and tubes.
#include <cmath>

#include "scenes.h"

namespace clothsim::scenes {

TriangleMesh make_grid(int rows, int columns, const Vec3& origin, const Vec3& u, const Vec3& v) {
  TriangleMesh m;
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < columns; ++c)
      m.positions.push_back(origin + (Real(c) / Real(columns - 1)) * u + (Real(r) / Real(rows - 1)) * v);
  const auto id = [&](int r, int c) { return static_cast<std::uint32_t>(r * columns + c); };
  for (int r = 0; r + 1 < rows; ++r)
    for (int c = 0; c + 1 < columns; ++c) {
      m.triangles.push_back({{id(r, c), id(r, c + 1), id(r + 1, c + 1)}});
      m.triangles.push_back({{id(r, c), id(r + 1, c + 1), id(r + 1, c)}});
    }
  return m;
}

TriangleMesh make_tube(int around, int rings, Real radius, Real y_top, Real height) {
  TriangleMesh m;
  for (int r = 0; r < rings; ++r)
    for (int k = 0; k < around; ++k) {
      const Real phi = 2 * kPi * Real(k) / Real(around);
      m.positions.push_back(Vec3(radius * std::cos(phi), y_top - height * Real(r) / Real(rings - 1), radius * std::sin(phi)));
    }
  const auto id = [&](int r, int k) { return static_cast<std::uint32_t>(r * around + (k % around)); };
  for (int r = 0; r + 1 < rings; ++r)
    for (int k = 0; k < around; ++k) {
      // Outward: going down the rings and around with increasing angle.
      m.triangles.push_back({{id(r, k), id(r, k + 1), id(r + 1, k + 1)}});
      m.triangles.push_back({{id(r, k), id(r + 1, k + 1), id(r + 1, k)}});
    }
  return m;
}

}  // namespace clothsim::scenes
