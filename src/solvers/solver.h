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

/// The solver keeps particle state in double: a substep's displacement (h²·g is 4e-8 m at 256
/// substeps) must not vanish against a position's magnitude (float resolves 1.2e-7 m at 1 m,
/// 7.6e-6 m at 100 m). Assets and the API stay in float.
using SReal = double;
using SVec3 = Eigen::Matrix<SReal, 3, 1>;

/// What one substep sees. Particle arrays cover every particle; kinematic ones (index >=
/// dynamic_count) are at their substep-start targets on entry and must be at `kinematic_end` on exit.
struct SubstepContext {
  const SpringNetwork* network = nullptr;
  const GarmentSettings* settings = nullptr;
  SReal h = 0;                         ///< Substep length (s).
  SVec3* x = nullptr;                  ///< Positions, updated in place.
  SVec3* v = nullptr;                  ///< Velocities, updated in place.
  const SVec3* x_start = nullptr;      ///< Positions at substep start (a copy).
  const SVec3* kinematic_end = nullptr;   ///< Per kinematic particle: target at substep end.
  const SVec3* kinematic_velocity = nullptr;  ///< Per kinematic particle: velocity over the substep.
  const SVec3* acceleration = nullptr; ///< Per dynamic particle external acceleration, or null = gravity only.
  /// Per dynamic particle: the outward normal of its contact in the last substep (zero: none),
  /// or null without colliders. Implicit Euler keeps such a particle from being solved into it.
  const Vec3* contact_normals = nullptr;
  /// Per dynamic particle (with contact_normals): a solver that holds a particle out of its
  /// contact sets this to the depth it held off, so friction still feels that normal force, and
  /// zeroes the entries it set in the substep before.
  Real* held_depth = nullptr;
  /// True when the velocities were set from outside (reset, set_velocities) since the last
  /// substep, not made by an integrator: Verlet then takes a half step first.
  bool velocity_is_physical = false;
};

class Solver {
 public:
  virtual ~Solver() = default;
  virtual void substep(const SubstepContext& ctx) = 0;
  std::uint32_t iterations_run = 0;  ///< Of the last substep (CG / local-global), else 0.
  bool converged = true;             ///< False when CG hit its cap above tolerance.
};

std::unique_ptr<Solver> make_solver(Integrator integrator, const SpringNetwork& network);

// --- shared kernels --------------------------------------------------------------------------

/// External acceleration of dynamic particle p.
inline SVec3 external_acceleration(const SubstepContext& c, std::uint32_t p) {
  return c.acceleration != nullptr ? c.acceleration[p] : SVec3(c.settings->gravity.cast<SReal>());
}

/// f += spring and bending forces at positions x (every kind; stiffness × scale).
void accumulate_internal_forces(const SpringNetwork& net, const SVec3* x, SReal stiffness_scale, SVec3* f);
/// f += dihedral bending forces only, f = −k·C·∇C.
void accumulate_dihedral_forces(const SpringNetwork& net, const SVec3* x, SReal stiffness_scale, SVec3* f);

/// Puts kinematic particles on their end targets with their substep velocity.
void finish_kinematic(const SubstepContext& c);

}  // namespace clothsim::detail
