// SPDX-License-Identifier: MIT
#include "clothsim/forces.h"

#include "wind_field.h"

#include <cmath>

namespace clothsim {

namespace {

// splitmix64: a deterministic stream of phases from the seed.
std::uint64_t splitmix(std::uint64_t& state) {
  std::uint64_t z = (state += 0x9e3779b97f4a7c15ull);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return z ^ (z >> 31);
}

Real phase(std::uint64_t& state) { return Real(double(splitmix(state) >> 11) * (2.0 * kPi / 9007199254740992.0)); }

}  // namespace

namespace detail {

WindField::WindField(const WindSettings& settings) : m_settings(settings), m_speed(settings.velocity.norm()) {
  std::uint64_t state = settings.seed;
  for (Real& ph : m_gust_phase) ph = phase(state);
  for (int c = 0; c < 3; ++c)
    for (int i = 0; i < 2; ++i) {
      const Real a = phase(state), b = phase(state) / 2;
      m_turb_dir[c][i] = Vec3(std::cos(a) * std::sin(b), std::cos(b), std::sin(a) * std::sin(b));
      m_turb_phase[c][i] = phase(state);
    }
}

Vec3 WindField::at(const Vec3& p, Real t) const {
  const WindSettings& w = m_settings;
  Vec3 v = w.velocity;
  if (w.gust_amplitude != 0) {
    const Real om = 2 * kPi * w.gust_frequency;
    const Real g = Real(0.6) * std::sin(om * t + m_gust_phase[0]) + Real(0.4) * std::sin(Real(2.3) * om * t + m_gust_phase[1]);
    v *= 1 + w.gust_amplitude * g;
  }
  if (w.turbulence != 0 && w.turbulence_scale > 0) {
    // Two travelling waves per component, advected with the mean wind.
    const Real k = 2 * kPi / w.turbulence_scale;
    Vec3 turb = Vec3::Zero();
    for (int c = 0; c < 3; ++c)
      for (int i = 0; i < 2; ++i)
        turb[c] += Real(0.5) * std::sin(k * (m_turb_dir[c][i].dot(p) - m_speed * t) + m_turb_phase[c][i]);
    v += w.turbulence * m_speed * turb;
  }
  return v;
}

}  // namespace detail

Vec3 wind_velocity_at(const WindSettings& wind, const Vec3& p, Real t) { return detail::WindField(wind).at(p, t); }

Vec3 triangle_aerodynamic_force(const WindSettings& wind, const Vec3& relative_wind, const Vec3& area_normal) {
  const Real n_len = area_normal.norm();
  const Real speed2 = relative_wind.squaredNorm();
  if (!(n_len > 0) || !(speed2 > 0)) return Vec3::Zero();
  const Real speed = std::sqrt(speed2);
  const Vec3 dir = relative_wind / speed;
  Vec3 n = area_normal / n_len;
  Real cos_theta = n.dot(dir);
  if (cos_theta < 0) {
    n = -n;
    cos_theta = -cos_theta;
  }
  const Real area = Real(0.5) * n_len;
  const Real q = Real(0.5) * wind.air_density * speed2 * area * cos_theta;  // dynamic pressure × facing area
  // Drag along the wind; lift across it (in the plane of n and the wind), |lift| ∝ cos·sin.
  return q * (wind.drag_coefficient * dir + wind.lift_coefficient * (n - cos_theta * dir));
}

}  // namespace clothsim
