// SPDX-License-Identifier: MIT
//
// XPBD (Macklin, Müller, Chentanez 2016) with small steps (Macklin et al. 2019): compliance
// α = 1/k, so stiffness means the same at any frame rate or substep count.
#include <algorithm>
#include <cmath>
#include <vector>

#include "solvers/dihedral.h"
#include "solvers/solver.h"

namespace clothsim::detail {

namespace {

// A distance constraint as the kernel reads it: 16 bytes, every kind in one array.
struct DistanceConstraint {
  std::uint32_t a, b;
  float rest;
  float compliance;  // 1 / stiffness (m/N)
};

// Gauss–Seidel order with independent neighbours: constraints are greedily coloured so that no two
// of one colour share a particle, and run block by block of 256 particles (dynamic particles are
// spatially clustered), colour by colour within a block. Consecutive constraints then do not wait
// on each other's writes, so the CPU overlaps their square roots and divisions (sorted by particle
// alone, each waited on the one before: 2.3× slower), and a block's particles stay in cache.
void order_by_colour(std::vector<DistanceConstraint>& constraints, std::size_t particles, const std::vector<std::uint32_t>& band) {
  std::vector<std::uint64_t> used(particles, 0);  // colours (< 64) already touching each particle
  std::vector<std::uint8_t> colour(constraints.size(), 63);
  for (std::size_t i = 0; i < constraints.size(); ++i) {
    const std::uint64_t taken = used[constraints[i].a] | used[constraints[i].b];
    int c = 0;
    while (c < 63 && (taken >> c) & 1u) ++c;
    colour[i] = static_cast<std::uint8_t>(c);
    used[constraints[i].a] |= std::uint64_t(1) << c;
    used[constraints[i].b] |= std::uint64_t(1) << c;
  }
  std::vector<std::size_t> order(constraints.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  const auto block = [&](std::size_t i) { return band.empty() ? constraints[i].a >> 8 : std::min(band[constraints[i].a], band[constraints[i].b]); };
  std::stable_sort(order.begin(), order.end(), [&](std::size_t p, std::size_t q) {
    if (block(p) != block(q)) return block(p) < block(q);
    return colour[p] != colour[q] ? colour[p] < colour[q] : constraints[p].a < constraints[q].a;
  });
  std::vector<DistanceConstraint> sorted(constraints.size());
  for (std::size_t i = 0; i < order.size(); ++i) sorted[i] = constraints[order[i]];
  constraints.swap(sorted);
}

class XpbdSolver : public Solver {
 public:
  explicit XpbdSolver(const SpringNetwork& net) {
    for (const std::vector<Spring>* springs : {&net.structural, &net.shear, &net.bend})
      for (const Spring& s : *springs) m_constraints.push_back({s.a, s.b, s.rest_length, 1 / s.stiffness});
    // Sweep outward from the pins: a correction travels a whole hanging column in one pass.
    std::vector<std::uint32_t> band;
    if (!net.tethers.empty()) {
      Real spacing = 0;
      for (const Spring& sp : net.structural) spacing += sp.rest_length / Real(net.structural.size());
      band.assign(net.particle_count(), 0);
      for (const Tether& t : net.tethers) {
        const double hops = spacing > 0 ? static_cast<double>(t.max_length) / spacing : 0;  // clamped before the cast
        band[t.particle] = 1 + static_cast<std::uint32_t>(std::clamp(hops, 0.0, 1e6));
      }
    }
    order_by_colour(m_constraints, net.particle_count(), band);
    m_inv_mass.assign(net.inv_mass.begin(), net.inv_mass.end());
    m_alpha.resize(m_constraints.size());
    m_inv_denominator.resize(m_constraints.size());
    m_lambda.resize(m_constraints.size() + net.dihedral.size());
  }

  void substep(const SubstepContext& c) override {
    const SpringNetwork& net = *c.network;
    const SReal h = c.h;
    const SReal damping_factor = 1 / (1 + c.settings->linear_damping * h);  // implicit, on the old velocity only
    for (std::uint32_t p = 0; p < net.dynamic_count; ++p) {
      c.v[p] = c.v[p] * damping_factor + h * external_acceleration(c, p);
      c.x[p] += h * c.v[p];
    }
    finish_kinematic(c);  // kinematic particles at their end targets while constraints are solved

    prepare(h, c.settings->stiffness_scale);
    const int iterations = c.settings->iterations;
    if (iterations == 1 && net.dihedral.empty()) {
      project_distances_once(c.x);  // small steps: λ is 0 at the start of the only pass
    } else {
      std::fill(m_lambda.begin(), m_lambda.end(), SReal(0));
      for (int it = 0; it < iterations; ++it) {
        project_distances(c.x);
        if (!net.dihedral.empty()) project_bending(net, c.x, h, c.settings->stiffness_scale);
      }
    }
    const SReal inv_h = 1 / h;
    for (std::uint32_t p = 0; p < net.dynamic_count; ++p) c.v[p] = (c.x[p] - c.x_start[p]) * inv_h;
  }

 private:
  // α̃ = α / h² and 1 / (w_a + w_b + α̃) per constraint, recomputed only when h or the scale changes.
  void prepare(SReal h, Real scale) {
    if (h == m_prepared_h && scale == m_prepared_scale) return;
    const SReal inv_h2 = 1 / (h * h);
    for (std::size_t i = 0; i < m_constraints.size(); ++i) {
      const DistanceConstraint& k = m_constraints[i];
      const SReal alpha = SReal(k.compliance) / SReal(scale) * inv_h2;
      m_alpha[i] = alpha;
      m_inv_denominator[i] = 1 / (m_inv_mass[k.a] + m_inv_mass[k.b] + alpha);
    }
    m_prepared_h = h;
    m_prepared_scale = scale;
  }

  void project_distances_once(SVec3* x) const {
    const DistanceConstraint* k = m_constraints.data();
    const SReal* w = m_inv_mass.data();
    const SReal* inv_den = m_inv_denominator.data();
    for (std::size_t i = 0, n = m_constraints.size(); i < n; ++i) {
      const DistanceConstraint& ci = k[i];
      const SVec3 d = x[ci.b] - x[ci.a];
      const SReal l2 = d.squaredNorm();
      if (!(l2 > 1e-24)) continue;
      const SReal l = std::sqrt(l2);
      const SReal dl = (SReal(ci.rest) - l) * inv_den[i];
      const SVec3 corr = d * (dl / l);
      x[ci.a] -= w[ci.a] * corr;
      x[ci.b] += w[ci.b] * corr;
    }
  }

  void project_distances(SVec3* x) {
    const DistanceConstraint* k = m_constraints.data();
    const SReal* w = m_inv_mass.data();
    const SReal* inv_den = m_inv_denominator.data();
    const SReal* alpha = m_alpha.data();
    SReal* lambda = m_lambda.data();
    for (std::size_t i = 0, n = m_constraints.size(); i < n; ++i) {
      const DistanceConstraint& ci = k[i];
      const SVec3 d = x[ci.b] - x[ci.a];
      const SReal l2 = d.squaredNorm();
      if (!(l2 > 1e-24)) continue;
      const SReal l = std::sqrt(l2);
      const SReal dl = (SReal(ci.rest) - l - alpha[i] * lambda[i]) * inv_den[i];
      lambda[i] += dl;
      const SVec3 corr = d * (dl / l);
      x[ci.a] -= w[ci.a] * corr;
      x[ci.b] += w[ci.b] * corr;
    }
  }

  void project_bending(const SpringNetwork& net, SVec3* x, SReal h, Real scale) {
    const SReal inv_h2 = 1 / (h * h);
    SReal* lambda = m_lambda.data() + m_constraints.size();
    const SReal* w = m_inv_mass.data();
    for (const DihedralBend& b : net.dihedral) {
      SReal& lam = *lambda++;
      const DihedralGradient g = dihedral_gradient(x[b.a], x[b.b], x[b.c], x[b.d]);
      if (!g.valid) continue;
      const SReal cval = wrap_angle(g.angle - b.rest_angle);
      const SReal denom = w[b.a] * g.g[0].squaredNorm() + w[b.b] * g.g[1].squaredNorm() + w[b.c] * g.g[2].squaredNorm() +
                          w[b.d] * g.g[3].squaredNorm();
      const SReal alpha = inv_h2 / (SReal(b.stiffness) * scale);
      if (!(denom + alpha > 0)) continue;
      const SReal dl = (-cval - alpha * lam) / (denom + alpha);
      lam += dl;
      x[b.a] += (w[b.a] * dl) * g.g[0];
      x[b.b] += (w[b.b] * dl) * g.g[1];
      x[b.c] += (w[b.c] * dl) * g.g[2];
      x[b.d] += (w[b.d] * dl) * g.g[3];
    }
  }

  std::vector<DistanceConstraint> m_constraints;
  std::vector<SReal> m_inv_mass, m_alpha, m_inv_denominator, m_lambda;
  SReal m_prepared_h = -1;
  Real m_prepared_scale = -1;
};

}  // namespace

std::unique_ptr<Solver> make_xpbd_solver(const SpringNetwork& net) { return std::make_unique<XpbdSolver>(net); }

}  // namespace clothsim::detail
