// clothsim — real-time garments on skinned characters.
// SPDX-License-Identifier: MIT
//
// Scalar and vector types used across the library, and a minimal non-owning span.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cstddef>
#include <cstdint>
#include <type_traits>
#include <vector>

namespace clothsim {

/// The scalar of assets, poses and the API (float, as in game engines). The solver's particle
/// state is double (src/detail/scalar.h says why).
using Real = float;
using Vec2 = Eigen::Matrix<Real, 2, 1>;
using Vec3 = Eigen::Matrix<Real, 3, 1>;
using Vec4 = Eigen::Matrix<Real, 4, 1>;
using Mat3 = Eigen::Matrix<Real, 3, 3>;
using Mat4 = Eigen::Matrix<Real, 4, 4>;
using Quat = Eigen::Quaternion<Real>;
/// A world position in double: the origin the float coordinates of a large world are relative to.
using DVec3 = Eigen::Matrix<double, 3, 1>;
/// Rigid or affine 3D transform (joint transforms may carry scale).
using Transform = Eigen::Transform<Real, 3, Eigen::Affine>;
// Arrays of Vec3 are tightly packed xyz floats (vertex buffers, raw loops rely on it).
static_assert(sizeof(Vec3) == 3 * sizeof(Real), "Vec3 must be 3 packed scalars");

constexpr Real kPi = Real(3.14159265358979323846);

/// Triangle as three vertex indices.
struct Triangle {
  std::uint32_t v[3];
};

/// Non-owning view of a contiguous array (C++17 stand-in for std::span).
template <class T>
class Span {
 public:
  constexpr Span() = default;
  constexpr Span(T* data, std::size_t size) : m_data(data), m_size(size) {}
  template <class U, class = std::enable_if_t<std::is_convertible_v<U (*)[], T (*)[]>>>
  Span(std::vector<U>& v) : m_data(v.data()), m_size(v.size()) {}  // NOLINT: implicit by design
  template <class U, class = std::enable_if_t<std::is_convertible_v<const U (*)[], T (*)[]>>>
  Span(const std::vector<U>& v) : m_data(v.data()), m_size(v.size()) {}  // NOLINT

  constexpr T* data() const { return m_data; }
  constexpr std::size_t size() const { return m_size; }
  constexpr bool empty() const { return m_size == 0; }
  constexpr T& operator[](std::size_t i) const { return m_data[i]; }
  constexpr T* begin() const { return m_data; }
  constexpr T* end() const { return m_data + m_size; }

 private:
  T* m_data = nullptr;
  std::size_t m_size = 0;
};

/// True when every coefficient of an Eigen object is finite.
template <class Derived>
inline bool all_finite(const Eigen::DenseBase<Derived>& m) {
  return m.allFinite();
}

/// The library's range for transforms, poses and solver state (m, m/s, or unitless): beyond it
/// float skinning overflows to infinity and FCL asserts, and nothing in a game scene is that far.
constexpr double kMaxMagnitude = 1e15;
/// Mesh coordinates stop earlier: beyond 1e9 m float cross products and squared lengths overflow.
constexpr double kMaxMeshCoordinate = 1e9;

/// True when every coefficient is finite and below `limit` in magnitude (NaN fails).
template <class Derived>
inline bool all_finite_below(const Eigen::MatrixBase<Derived>& m, double limit) {
  return m.allFinite() && double(m.cwiseAbs().maxCoeff()) < limit;  // maxCoeff may skip NaN: finiteness first
}

}  // namespace clothsim
