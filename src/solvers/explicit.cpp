// SPDX-License-Identifier: MIT
//
// Force-based explicit integrators: the seed's explicit Euler, symplectic Euler and Störmer–Verlet.
// All three are conditionally stable: h below about 2·sqrt(m/k) (explicit_stable_step).
#include <vector>

#include "solvers/solver.h"

namespace clothsim::detail {

namespace {

class ExplicitSolver : public Solver {
 public:
  enum class Kind { kEuler, kSymplectic, kVerlet };
  ExplicitSolver(Kind kind, const SpringNetwork& net, const SimulationAsset& cooked)
      : m_kind(kind), m_springs(cooked.springs), m_force(net.particle_count()) {}

  void substep(const SubstepContext& c) override {
    const SpringNetwork& net = *c.network;
    const SReal h = c.h;
    const SReal damping = c.settings->linear_damping;
    for (SVec3& f : m_force) f.setZero();
    accumulate_internal_forces(net, m_springs, c.x, c.settings->stiffness_scale, m_force.data());
    for (std::uint32_t p = 0; p < net.dynamic_count; ++p) {
      const SVec3 a = net.inv_mass[p] * m_force[p] + external_acceleration(c, p) - damping * c.v[p];
      switch (m_kind) {
        case Kind::kEuler:  // x and v both from the start of the step
          c.x[p] += h * c.v[p];
          c.v[p] += h * a;
          break;
        case Kind::kSymplectic:  // velocity first, then position with the new velocity
          c.v[p] += h * a;
          c.x[p] += h * c.v[p];
          break;
        case Kind::kVerlet:
          // Position Verlet x(n+1) = 2x(n) − x(n−1) + a·h², carried as the half-step velocity
          // v(n+½) = (x(n+1) − x(n)) / h. From a physical velocity the first half step is h/2, so a
          // uniform acceleration is integrated exactly: x0 + v0·t + ½·a·t².
          c.v[p] += (c.velocity_is_physical ? SReal(0.5) : SReal(1)) * h * a;
          c.x[p] += h * c.v[p];
          break;
      }
    }
    finish_kinematic(c);
  }

 private:
  Kind m_kind;
  const std::vector<Spring>& m_springs;  // the asset's, shared
  std::vector<SVec3> m_force;
};

}  // namespace

std::unique_ptr<Solver> make_explicit_solver(Integrator integrator, const SpringNetwork& net, const SimulationAsset& cooked) {
  const ExplicitSolver::Kind kind = integrator == Integrator::kExplicitEuler     ? ExplicitSolver::Kind::kEuler
                                    : integrator == Integrator::kSymplecticEuler ? ExplicitSolver::Kind::kSymplectic
                                                                                 : ExplicitSolver::Kind::kVerlet;
  return std::make_unique<ExplicitSolver>(kind, net, cooked);
}

}  // namespace clothsim::detail
