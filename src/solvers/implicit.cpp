// SPDX-License-Identifier: MIT
//
// Backward Euler (Baraff & Witkin 1998): one Newton step per substep,
//   (M(1 + c·h) + h²·K) Δv = h·(f(x) − h·K·v),   K = −∂f/∂x (compressive terms clamped: SPD),
// solved matrix-free by Jacobi-preconditioned conjugate gradients over the dynamic particles.
// Stable for stiff springs at large steps; dihedral bending enters explicitly through f.
#include <algorithm>
#include <cmath>
#include <vector>

#include "solvers/solver.h"

namespace clothsim::detail {

namespace {

// Symmetric 3×3 block H = k·[max(0, 1 − L/l)·(I − n nᵀ) + n nᵀ], stored as 6 values.
struct SpringBlock {
  Real xx, xy, xz, yy, yz, zz;
  Vec3 apply(const Vec3& p) const {
    return Vec3(xx * p.x() + xy * p.y() + xz * p.z(), xy * p.x() + yy * p.y() + yz * p.z(),
                xz * p.x() + yz * p.y() + zz * p.z());
  }
};

class ImplicitSolver : public Solver {
 public:
  explicit ImplicitSolver(const SpringNetwork& net) {
    const std::size_t n = net.particle_count();
    for (const std::vector<Spring>* s : {&net.structural, &net.shear, &net.bend})
      m_springs.insert(m_springs.end(), s->begin(), s->end());
    m_blocks.resize(m_springs.size());
    m_force.resize(n);
    m_b.resize(n);
    m_r.resize(n);
    m_z.resize(n);
    m_p.resize(n);
    m_q.resize(n);
    m_dv.assign(n, Vec3::Zero());
    m_diag.resize(n);
    m_kv.resize(n);
  }

  void on_state_changed() override { std::fill(m_dv.begin(), m_dv.end(), Vec3::Zero()); }

  void substep(const SubstepContext& c) override {
    const SpringNetwork& net = *c.network;
    const std::uint32_t nd = net.dynamic_count;
    const Real h = c.h, h2 = h * h;
    const Real scale = c.settings->stiffness_scale;
    const Real damp = 1 + c.settings->linear_damping * h;
    // Kinematic particles move at their substep velocity: known Δv = 0 for them.
    for (std::size_t p = nd; p < net.particle_count(); ++p) c.v[p] = c.kinematic_velocity[p - nd];

    // Forces at x and the spring blocks.
    std::fill(m_force.begin(), m_force.end(), Vec3::Zero());
    accumulate_internal_forces(net, c.x, scale, m_force.data());
    for (std::size_t s = 0; s < m_springs.size(); ++s) {
      const Spring& sp = m_springs[s];
      const Vec3 d = c.x[sp.b] - c.x[sp.a];
      const Real l = d.norm();
      const Real k = sp.stiffness * scale;
      SpringBlock& blk = m_blocks[s];
      if (!(l > Real(1e-12))) {
        blk = {k, 0, 0, k, 0, k};
        continue;
      }
      const Vec3 n = d / l;
      const Real t = std::max(Real(0), 1 - sp.rest_length / l);  // transverse stiffness (clamped)
      // k·[t·I + (1 − t)·n nᵀ]
      const Real a = k * (1 - t);
      blk = {k * t + a * n.x() * n.x(), a * n.x() * n.y(), a * n.x() * n.z(),
             k * t + a * n.y() * n.y(), a * n.y() * n.z(), k * t + a * n.z() * n.z()};
    }
    // b = h·(f − h·K·v) on dynamic particles; K·v uses every particle's velocity.
    apply_k(c.v, m_kv.data(), nd, /*include_kinematic=*/true);
    for (std::uint32_t p = 0; p < nd; ++p) {
      const Real m = net.mass[p];
      const Vec3 f = m_force[p] + m * external_acceleration(c, p) - c.settings->linear_damping * m * c.v[p];
      m_b[p] = h * (f - h * m_kv[p]);
    }
    // Jacobi preconditioner.
    for (std::uint32_t p = 0; p < nd; ++p) m_diag[p] = Vec3::Constant(net.mass[p] * damp);
    for (std::size_t s = 0; s < m_springs.size(); ++s) {
      const Spring& sp = m_springs[s];
      const Vec3 dg(h2 * m_blocks[s].xx, h2 * m_blocks[s].yy, h2 * m_blocks[s].zz);
      if (sp.a < nd) m_diag[sp.a] += dg;
      if (sp.b < nd) m_diag[sp.b] += dg;
    }

    // Preconditioned CG on A·Δv = b, warm-started from the last Δv.
    const auto apply_a = [&](const Vec3* in, Vec3* out) {
      apply_k(in, out, nd, /*include_kinematic=*/false);
      for (std::uint32_t p = 0; p < nd; ++p) out[p] = net.mass[p] * damp * in[p] + h2 * out[p];
    };
    apply_a(m_dv.data(), m_q.data());
    double b_norm2 = 0, rz = 0;
    for (std::uint32_t p = 0; p < nd; ++p) {
      m_r[p] = m_b[p] - m_q[p];
      m_z[p] = m_r[p].cwiseQuotient(m_diag[p]);
      m_p[p] = m_z[p];
      b_norm2 += m_b[p].squaredNorm();
      rz += m_r[p].dot(m_z[p]);
    }
    const double tol2 = double(c.settings->cg_tolerance) * double(c.settings->cg_tolerance) * std::max(b_norm2, 1e-30);
    iterations_run = 0;
    converged = false;
    for (int it = 0; it < c.settings->iterations; ++it) {
      double r2 = 0;
      for (std::uint32_t p = 0; p < nd; ++p) r2 += m_r[p].squaredNorm();
      if (r2 <= tol2) {
        converged = true;
        break;
      }
      apply_a(m_p.data(), m_q.data());
      double pq = 0;
      for (std::uint32_t p = 0; p < nd; ++p) pq += m_p[p].dot(m_q[p]);
      if (!(pq > 0)) break;  // breakdown (A not SPD in floating point): keep what we have
      const Real alpha = static_cast<Real>(rz / pq);
      double rz_new = 0;
      for (std::uint32_t p = 0; p < nd; ++p) {
        m_dv[p] += alpha * m_p[p];
        m_r[p] -= alpha * m_q[p];
        m_z[p] = m_r[p].cwiseQuotient(m_diag[p]);
        rz_new += m_r[p].dot(m_z[p]);
      }
      const Real beta = static_cast<Real>(rz_new / rz);
      rz = rz_new;
      for (std::uint32_t p = 0; p < nd; ++p) m_p[p] = m_z[p] + beta * m_p[p];
      ++iterations_run;
    }
    if (!converged) {
      double r2 = 0;
      for (std::uint32_t p = 0; p < nd; ++p) r2 += m_r[p].squaredNorm();
      converged = r2 <= tol2;
    }
    for (std::uint32_t p = 0; p < nd; ++p) {
      c.v[p] += m_dv[p];
      c.x[p] += h * c.v[p];
    }
    finish_kinematic(c);
  }

 private:
  // out = K·in over springs, on dynamic rows; kinematic columns are read only when asked.
  void apply_k(const Vec3* in, Vec3* out, std::uint32_t nd, bool include_kinematic) const {
    for (std::uint32_t p = 0; p < nd; ++p) out[p].setZero();
    for (std::size_t s = 0; s < m_springs.size(); ++s) {
      const Spring& sp = m_springs[s];
      const Vec3 pa = sp.a < nd || include_kinematic ? in[sp.a] : Vec3::Zero();
      const Vec3 pb = sp.b < nd || include_kinematic ? in[sp.b] : Vec3::Zero();
      const Vec3 hd = m_blocks[s].apply(pa - pb);
      if (sp.a < nd) out[sp.a] += hd;
      if (sp.b < nd) out[sp.b] -= hd;
    }
  }

  std::vector<Spring> m_springs;
  std::vector<SpringBlock> m_blocks;
  std::vector<Vec3> m_force, m_b, m_r, m_z, m_p, m_q, m_dv, m_diag, m_kv;
};

}  // namespace

std::unique_ptr<Solver> make_implicit_solver(const SpringNetwork& net) { return std::make_unique<ImplicitSolver>(net); }

}  // namespace clothsim::detail
