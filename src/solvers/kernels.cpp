// SPDX-License-Identifier: MIT
#include <cmath>

#include "detail/dihedral.h"
#include "solvers/solver.h"

namespace clothsim::detail {

void accumulate_internal_forces(const SpringNetwork& net, Span<const Spring> springs, const SVec3* x, SReal scale, SVec3* f) {
  for (const Spring& s : springs) {
    const SVec3 d = x[s.b] - x[s.a];
    const SReal l = d.norm();
    if (!(l > SReal(1e-12))) continue;
    const SVec3 force = (s.stiffness * scale * (l - s.rest_length) / l) * d;  // pulls a toward b when stretched
    f[s.a] += force;
    f[s.b] -= force;
  }
  accumulate_dihedral_forces(net, x, scale, f);
}

void accumulate_dihedral_forces(const SpringNetwork& net, const SVec3* x, SReal scale, SVec3* f) {
  for (const DihedralBend& b : net.dihedral) {
    const DihedralGradient g = dihedral_gradient(x[b.a], x[b.b], x[b.c], x[b.d]);
    if (!g.valid) continue;
    const SReal c = wrap_angle(g.angle - b.rest_angle);
    const SReal k = -b.stiffness * scale * c;  // f = −k C ∇C
    f[b.a] += k * g.g[0];
    f[b.b] += k * g.g[1];
    f[b.c] += k * g.g[2];
    f[b.d] += k * g.g[3];
  }
}

void finish_kinematic(const SubstepContext& c) {
  const SpringNetwork& net = *c.network;
  const std::size_t n = net.particle_count();
  for (std::size_t p = net.dynamic_count; p < n; ++p) {
    c.x[p] = c.kinematic_end[p - net.dynamic_count];
    c.v[p] = c.kinematic_velocity[p - net.dynamic_count];
  }
}

}  // namespace clothsim::detail
