// SPDX-License-Identifier: MIT
//
// External forces: gravity and a wind velocity field acting through per-triangle drag and lift.
// A scene without wind never runs the aerodynamic pass.
#pragma once

#include <cstdint>

#include "clothsim/types.h"

namespace clothsim {

struct WindSettings {
  Vec3 velocity = Vec3::Zero();     ///< m/s, the mean wind.
  Real gust_amplitude = 0;          ///< Fraction of |velocity| added by slow gusts (0 = none).
  Real gust_frequency = Real(0.5);  ///< Hz.
  Real turbulence = 0;              ///< Fraction of |velocity| of spatial variation (0 = none).
  Real turbulence_scale = Real(0.5);  ///< m, size of a turbulent eddy.
  std::uint32_t seed = 1;           ///< Phases of gusts and turbulence (deterministic).
  Real air_density = Real(1.225);   ///< kg/m³
  Real drag_coefficient = Real(1.0);
  Real lift_coefficient = Real(0.3);

  /// Whether the aerodynamic pass runs at all (gusts and turbulence scale the mean wind).
  bool active() const { return !velocity.isZero(0); }
};

/// The wind velocity at point p and time t (deterministic for a seed).
Vec3 wind_velocity_at(const WindSettings& wind, const Vec3& p, Real t);

/// Aerodynamic force on one triangle (split evenly over its vertices by the caller):
/// drag along the relative wind and lift across it, both proportional to the area facing the wind,
/// so a triangle edge-on to the wind feels nothing.
/// `relative_wind` = wind − triangle velocity; `area_normal` = (b − a) × (c − a) (its length is 2·area).
Vec3 triangle_aerodynamic_force(const WindSettings& wind, const Vec3& relative_wind, const Vec3& area_normal);

}  // namespace clothsim
