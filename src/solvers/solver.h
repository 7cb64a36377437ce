// SPDX-License-Identifier: MIT
//
// Integrators of the spring network (internal). One Solver per Garment; it owns its scratch,
// allocated at creation, so substep() never allocates.
#pragma once

#include <cstdint>
#include <memory>

#include "clothsim/garment.h"
#include "clothsim/spring_network.h"

namespace clothsim::detail {

/// What one substep sees. Particle arrays cover every particle; kinematic ones (index >=
/// dynamic_count) are at their substep-start targets on entry and must be at `kinematic_end` on exit.
struct SubstepContext {
  const SpringNetwork* network = nullptr;
  const GarmentSettings* settings = nullptr;
  Real h = 0;                         ///< Substep length (s).
  Vec3* x = nullptr;                  ///< Positions, updated in place.
  Vec3* v = nullptr;                  ///< Velocities, updated in place.
  const Vec3* x_start = nullptr;      ///< Positions at substep start (a copy).
  const Vec3* kinematic_end = nullptr;   ///< Per kinematic particle: target at substep end.
  const Vec3* kinematic_velocity = nullptr;  ///< Per kinematic particle: velocity over the substep.
  const Vec3* acceleration = nullptr; ///< Per dynamic particle external acceleration, or null = gravity only.
};

class Solver {
 public:
  virtual ~Solver() = default;
  virtual void substep(const SubstepContext& ctx) = 0;
  /// Velocities were set from outside (reset, teleport, set_velocities): not the solver's own.
  virtual void on_state_changed() {}
  std::uint32_t iterations_run = 0;  ///< Of the last substep (CG / local-global), else 0.
  bool converged = true;             ///< False when CG hit its cap above tolerance.
};

std::unique_ptr<Solver> make_solver(Integrator integrator, const SpringNetwork& network);

// --- shared kernels --------------------------------------------------------------------------

/// External acceleration of dynamic particle p.
inline Vec3 external_acceleration(const SubstepContext& c, std::uint32_t p) {
  return c.acceleration != nullptr ? c.acceleration[p] : c.settings->gravity;
}

/// f += spring and bending forces at positions x (every kind; stiffness × scale).
void accumulate_internal_forces(const SpringNetwork& net, const Vec3* x, Real stiffness_scale, Vec3* f);
/// f += dihedral bending forces only, f = −k·C·∇C.
void accumulate_dihedral_forces(const SpringNetwork& net, const Vec3* x, Real stiffness_scale, Vec3* f);

/// Puts kinematic particles on their end targets with their substep velocity.
void finish_kinematic(const SubstepContext& c);

}  // namespace clothsim::detail
