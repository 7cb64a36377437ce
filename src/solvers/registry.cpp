// SPDX-License-Identifier: MIT
//
// The integrator registry: one row per integrator. Adding one is its enum value (garment.h), its
// solver file, a row here and its test; the programs and tests list integrators from here.
#include <iterator>

#include "solvers/solver.h"

namespace clothsim {

namespace detail {
std::unique_ptr<Solver> make_explicit_solver(Integrator integrator, const SpringNetwork& net, const SimulationAsset& cooked);
std::unique_ptr<Solver> make_xpbd_solver(Integrator integrator, const SpringNetwork& net, const SimulationAsset& cooked);
std::unique_ptr<Solver> make_implicit_solver(Integrator integrator, const SpringNetwork& net, const SimulationAsset& cooked);
std::unique_ptr<Solver> make_fast_mass_spring_solver(Integrator integrator, const SpringNetwork& net,
                                                     const SimulationAsset& cooked);
}  // namespace detail

namespace {

using Factory = std::unique_ptr<detail::Solver> (*)(Integrator, const SpringNetwork&, const detail::SimulationAsset&);

struct Registration {
  IntegratorInfo info;
  Factory make;
};

const Registration kRegistry[] = {
    {{Integrator::kExplicitEuler, "explicit-euler", IterationsMeaning::kNone, true}, &detail::make_explicit_solver},
    {{Integrator::kSymplecticEuler, "symplectic-euler", IterationsMeaning::kNone, true}, &detail::make_explicit_solver},
    {{Integrator::kVerlet, "verlet", IterationsMeaning::kNone, true}, &detail::make_explicit_solver},
    {{Integrator::kXpbd, "xpbd", IterationsMeaning::kConstraintPasses, false}, &detail::make_xpbd_solver},
    {{Integrator::kImplicitEuler, "implicit-euler", IterationsMeaning::kConjugateGradientCap, false},
     &detail::make_implicit_solver},
    {{Integrator::kFastMassSpring, "fast-mass-spring", IterationsMeaning::kLocalGlobal, false},
     &detail::make_fast_mass_spring_solver},
};

const Registration* find(Integrator integrator) {
  for (const Registration& r : kRegistry)
    if (r.info.integrator == integrator) return &r;
  return nullptr;
}

}  // namespace

Span<const IntegratorInfo> integrators() {
  static const std::vector<IntegratorInfo> infos = [] {
    std::vector<IntegratorInfo> out;
    for (const Registration& r : kRegistry) out.push_back(r.info);
    return out;
  }();
  return infos;
}

const IntegratorInfo* integrator_info(Integrator integrator) {
  const Registration* r = find(integrator);
  return r != nullptr ? &r->info : nullptr;
}

const char* to_string(Integrator integrator) {
  const IntegratorInfo* info = integrator_info(integrator);
  return info != nullptr ? info->name : "unknown";
}

bool integrator_from_string(const std::string& name, Integrator& out) {
  for (const Registration& r : kRegistry)
    if (name == r.info.name) {
      out = r.info.integrator;
      return true;
    }
  return false;
}

namespace detail {
std::unique_ptr<Solver> make_solver(Integrator integrator, const SpringNetwork& net, const SimulationAsset& cooked) {
  const Registration* r = find(integrator);
  return r != nullptr ? r->make(integrator, net, cooked) : nullptr;
}
}  // namespace detail

}  // namespace clothsim
