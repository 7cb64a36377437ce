// SPDX-License-Identifier: MIT
//
// The integrate stage (internal): one Solver per Garment, made from the integrator registry
// (registry.cpp). A solver reads the shared network and cooked asset and owns only its scratch,
// sized at creation, so substep() never allocates; it keeps nothing between substeps that a
// saved state would need (see simulation_state.h).
#pragma once

#include <cstdint>
#include <memory>

#include "clothsim/garment.h"
#include "clothsim/spring_network.h"
#include "detail/parallel.h"
#include "detail/scalar.h"
#include "simulation_asset.h"
#include "simulation_state.h"

namespace clothsim::detail {

/// What one substep sees. Particle arrays cover every particle; kinematic ones (index >=
/// dynamic_count) are at their substep-start targets on entry and must be at `kinematic_end` on exit.
struct SubstepContext {
  const SpringNetwork* network = nullptr;
  const SimulationAsset* cooked = nullptr;
  const GarmentSettings* settings = nullptr;
  SReal h = 0;                         ///< Substep length (s).
  SVec3* x = nullptr;                  ///< Positions, updated in place.
  SVec3* v = nullptr;                  ///< Velocities, updated in place.
  const SVec3* x_start = nullptr;      ///< Positions at substep start (a copy).
  const SVec3* kinematic_end = nullptr;   ///< Per kinematic particle: target at substep end.
  const SVec3* kinematic_velocity = nullptr;  ///< Per kinematic particle: velocity over the substep.
  const SVec3* acceleration = nullptr; ///< Per dynamic particle external acceleration, or null = gravity only.
  /// Per dynamic particle, the normal of its contact in the last substep (zero: none), or null
  /// when nothing collides. The implicit solvers keep such particles from being solved into it.
  const Vec3* contact_normals = nullptr;
  /// Where a solver that holds contacts out of its solve records the depths it held (with contact_normals).
  HeldContacts* held = nullptr;
  /// True when the velocities were set from outside (reset, set_velocities) since the last
  /// substep, not made by an integrator: Verlet then takes a half step first.
  bool velocity_is_physical = false;
  /// Where the solver may share its loops (null or one thread: it runs them itself). Any job
  /// system gives the same bits.
  JobSystem* jobs = nullptr;
};

class Solver {
 public:
  virtual ~Solver() = default;
  virtual void substep(const SubstepContext& ctx) = 0;
  /// New settings (also right after creation): size what they need, outside the step.
  virtual void configure(const GarmentSettings&) {}
  std::uint32_t iterations_run = 0;  ///< Of the last substep (CG / local-global), else 0.
  std::uint32_t refactors = 0;       ///< Numeric refactorisations in the last substep (fast mass-spring).
  bool converged = true;             ///< False when CG hit its cap above tolerance.
  /// True when the last substep projected the tethers itself (and, with clamped_speeds, then
  /// clamped the speeds, speeds_clamped of them): the limits stage skips what it did.
  bool projected_tethers = false, clamped_speeds = false;
  std::uint32_t speeds_clamped = 0;
};

/// A registered integrator's solver for one Garment.
std::unique_ptr<Solver> make_solver(Integrator integrator, const SpringNetwork& network, const SimulationAsset& cooked);

// --- shared kernels --------------------------------------------------------------------------

/// External acceleration of dynamic particle p.
inline SVec3 external_acceleration(const SubstepContext& c, std::uint32_t p) {
  return c.acceleration != nullptr ? c.acceleration[p] : SVec3(c.settings->gravity.cast<SReal>());
}

/// f += forces of `springs` (the cooked array of every kind) and the network's dihedral bending
/// at positions x (stiffness × scale).
void accumulate_internal_forces(const SpringNetwork& net, Span<const Spring> springs, const SVec3* x, SReal stiffness_scale,
                                SVec3* f);
/// f += dihedral bending forces only, f = −k·C·∇C.
void accumulate_dihedral_forces(const SpringNetwork& net, const SVec3* x, SReal stiffness_scale, SVec3* f);

/// Puts kinematic particles on their end targets with their substep velocity.
void finish_kinematic(const SubstepContext& c);

}  // namespace clothsim::detail
