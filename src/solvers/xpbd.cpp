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

class XpbdSolver : public Solver {
 public:
  explicit XpbdSolver(const SpringNetwork& net)
      : m_lambda(net.structural.size() + net.shear.size() + net.bend.size() + net.dihedral.size(), 0) {}

  void substep(const SubstepContext& c) override {
    const SpringNetwork& net = *c.network;
    const Real h = c.h;
    const Real damping_factor = 1 / (1 + c.settings->linear_damping * h);  // implicit linear damping
    for (std::uint32_t p = 0; p < net.dynamic_count; ++p) {
      c.v[p] = (c.v[p] + h * external_acceleration(c, p)) * damping_factor;
      c.x[p] += h * c.v[p];
    }
    finish_kinematic(c);  // kinematic particles at their end targets while constraints are solved

    const int iterations = c.settings->iterations;
    const Real inv_h2 = 1 / (h * h);
    const Real scale = c.settings->stiffness_scale;
    std::fill(m_lambda.begin(), m_lambda.end(), Real(0));  // λ accumulates within one substep
    const Real* w = net.inv_mass.data();
    Vec3* x = c.x;
    for (int it = 0; it < iterations; ++it) {
      Real* lambda = m_lambda.data();
      for (const std::vector<Spring>* springs : {&net.structural, &net.shear, &net.bend}) {
        for (const Spring& s : *springs) {
          const Real wsum = w[s.a] + w[s.b];
          const Vec3 d = x[s.b] - x[s.a];
          const Real l = d.norm();
          Real& lam = *lambda++;
          if (!(l > Real(1e-12))) continue;
          const Real alpha = inv_h2 / (s.stiffness * scale);  // α̃ = α / h²
          const Real dl = (-(l - s.rest_length) - alpha * lam) / (wsum + alpha);
          lam += dl;
          const Vec3 corr = (dl / l) * d;
          x[s.a] -= w[s.a] * corr;
          x[s.b] += w[s.b] * corr;
        }
      }
      for (const DihedralBend& b : net.dihedral) {
        Real& lam = *lambda++;
        const DihedralGradient g = dihedral_gradient(x[b.a], x[b.b], x[b.c], x[b.d]);
        if (!g.valid) continue;
        const Real cval = wrap_angle(g.angle - b.rest_angle);
        const Real denom = w[b.a] * g.g[0].squaredNorm() + w[b.b] * g.g[1].squaredNorm() +
                           w[b.c] * g.g[2].squaredNorm() + w[b.d] * g.g[3].squaredNorm();
        const Real alpha = inv_h2 / (b.stiffness * scale);
        if (!(denom + alpha > 0)) continue;
        const Real dl = (-cval - alpha * lam) / (denom + alpha);
        lam += dl;
        x[b.a] += (w[b.a] * dl) * g.g[0];
        x[b.b] += (w[b.b] * dl) * g.g[1];
        x[b.c] += (w[b.c] * dl) * g.g[2];
        x[b.d] += (w[b.d] * dl) * g.g[3];
      }
    }
    const Real inv_h = 1 / h;
    for (std::uint32_t p = 0; p < net.dynamic_count; ++p) c.v[p] = (c.x[p] - c.x_start[p]) * inv_h;
  }

 private:
  std::vector<Real> m_lambda;
};

}  // namespace

std::unique_ptr<Solver> make_xpbd_solver(const SpringNetwork& net) { return std::make_unique<XpbdSolver>(net); }

}  // namespace clothsim::detail
