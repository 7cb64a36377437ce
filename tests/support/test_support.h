// SPDX-License-Identifier: MIT
//
// Helpers shared by the tests: the shared data folder and small procedural bodies.
#pragma once

#include <cstdlib>
#include <filesystem>
#include <string>

#include "clothsim/clothsim.h"

namespace clothsim::test {

/// ../shared/data (configured at build time), or $CLOTHSIM_DATA_DIR.
inline std::filesystem::path data_dir() {
  if (const char* env = std::getenv("CLOTHSIM_DATA_DIR")) return env;
  return CLOTHSIM_TEST_DATA_DIR;
}

/// A file under the data folder, or an empty path when the folder is absent.
inline std::filesystem::path data_file(const std::string& relative) {
  const std::filesystem::path p = data_dir() / relative;
  return std::filesystem::exists(p) ? p : std::filesystem::path();
}

#define CLOTHSIM_REQUIRE_DATA(var, relative)                                                     \
  const std::filesystem::path var = ::clothsim::test::data_file(relative);                      \
  if (var.empty()) GTEST_SKIP() << "shared data not found: " << (::clothsim::test::data_dir() / relative) \
                                << " (set CLOTHSIM_DATA_DIR to the shared data folder)"

/// A vertical cylinder body (radius r, from y0 to y1) bound to a chain of `joints` joints
/// spaced evenly along it, weights blended linearly between neighbouring joints.
inline Body make_cylinder_body(int joints, Real radius = 0.1f, Real y0 = 0, Real y1 = 1, int around = 24, int rings = 21) {
  Body body;
  for (int j = 0; j < joints; ++j) {
    JointTransform local;
    local.translation = j == 0 ? Vec3(0, y0, 0) : Vec3(0, (y1 - y0) / Real(std::max(1, joints - 1)), 0);
    body.skeleton.add_joint("joint" + std::to_string(j), j - 1, local, Transform::Identity());
  }
  bind_at_rest_pose(body.skeleton);
  for (int r = 0; r < rings; ++r) {
    const Real s = Real(r) / Real(rings - 1);
    const Real y = y0 + s * (y1 - y0);
    for (int k = 0; k < around; ++k) {
      const Real a = 2 * kPi * Real(k) / Real(around);
      body.skin.mesh.positions.push_back(Vec3(radius * std::cos(a), y, radius * std::sin(a)));
      const Real f = s * Real(std::max(1, joints - 1));
      const int j0 = std::min(joints - 1, static_cast<int>(f));
      const int j1 = std::min(joints - 1, j0 + 1);
      const Real w1 = f - Real(j0);
      const std::uint16_t ids[2] = {static_cast<std::uint16_t>(j0), static_cast<std::uint16_t>(j1)};
      const Real ws[2] = {1 - w1, w1};
      body.skin.weights.push_back(make_skin_weights(ids, ws, 2));
    }
  }
  for (int r = 0; r + 1 < rings; ++r)
    for (int k = 0; k < around; ++k) {
      const auto id = [&](int rr, int kk) { return static_cast<std::uint32_t>(rr * around + (kk % around)); };
      body.skin.mesh.triangles.push_back({{id(r, k), id(r + 1, k + 1), id(r, k + 1)}});
      body.skin.mesh.triangles.push_back({{id(r, k), id(r + 1, k), id(r + 1, k + 1)}});
    }
  return body;
}

/// A flat square grid in the x–z plane at height y (n × n vertices, side length `size`).
inline TriangleMesh make_square(int n, Real size, Real y) {
  TriangleMesh m;
  for (int r = 0; r < n; ++r)
    for (int c = 0; c < n; ++c)
      m.positions.push_back(Vec3(size * (Real(c) / Real(n - 1) - Real(0.5)), y, size * (Real(r) / Real(n - 1) - Real(0.5))));
  for (int r = 0; r + 1 < n; ++r)
    for (int c = 0; c + 1 < n; ++c) {
      const auto id = [&](int rr, int cc) { return static_cast<std::uint32_t>(rr * n + cc); };
      m.triangles.push_back({{id(r, c), id(r + 1, c + 1), id(r, c + 1)}});
      m.triangles.push_back({{id(r, c), id(r + 1, c), id(r + 1, c + 1)}});
    }
  return m;
}

}  // namespace clothsim::test
