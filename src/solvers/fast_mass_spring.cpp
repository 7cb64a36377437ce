// SPDX-License-Identifier: MIT
//
// Fast mass-spring (Liu, Bargteil, O'Brien, Kavan 2013): implicit Euler as the minimisation of
//   ½/h²·|x − y|²_M + Σ ½·k·|x_a − x_b − d_s|²,
// alternating a local step (each spring's rest-length direction d_s) and a global step, the
// constant sparse system (M + h²·L)·x = M·y + h²·(J·d + kinematic terms), prefactored once with
// a sparse LDLᵀ (sparse_ldlt.h) whose symbolic half is cooked once per asset; the numeric half is
// refactored in place, without allocating, only when h or the stiffness scale changes.
//
// Contacts: the global step, left alone, pulls particles resting on a proxy into it for the
// push-out to undo, step after step, until the skirt hangs caught on the legs at 8–12× its
// rest length. So the last global step of a substep holds every particle that was in contact in
// the last substep and that the springs would pull into it: its normal coordinate stays where
// inertia alone puts it (Baraff & Witkin 1998, §5), and the held system is solved by a few
// conjugate-gradient iterations preconditioned with the same factorisation. No contact, no
// extra cost.
#include <algorithm>
#include <cmath>
#include <vector>

#include "detail/conjugate_gradient.h"
#include "solvers/solver.h"
#include "solvers/sparse_ldlt.h"

namespace clothsim::detail {

namespace {

class FastMassSpringSolver : public Solver {
 public:
  FastMassSpringSolver(const SpringNetwork& net, const SimulationAsset& cooked)
      : m_springs(cooked.springs), m_pattern(cooked.fast_mass_spring(net)) {
    m_factor.init(m_pattern);
    const Eigen::Index nd = net.dynamic_count;
    for (Dense3* m : {&m_rhs, &m_solution, &m_scratch, &m_residual, &m_z, &m_direction, &m_a_direction})
      m->resize(nd, 3);
    m_constrained.reserve(net.dynamic_count);  // filled per global step without allocating
    m_y.resize(net.dynamic_count);
    m_d.resize(m_springs.size());
    m_force.resize(net.particle_count());
  }

  void substep(const SubstepContext& c) override {
    const SpringNetwork& net = *c.network;
    const std::uint32_t nd = net.dynamic_count;
    if (nd == 0) {
      finish_kinematic(c);
      return;
    }
    const SReal h = c.h, h2 = h * h;
    const SReal scale = c.settings->stiffness_scale;
    refactors = 0;
    if (h != m_factored_h || scale != m_factored_scale) {
      m_factor.factorize(m_pattern, net, m_springs, h2, scale);
      m_factored_h = h;
      m_factored_scale = scale;
      refactors = 1;
    }

    // Inertial prediction y (with implicit linear damping) and the dihedral bending force, which
    // is not in the constant matrix and enters explicitly.
    const SReal damping_factor = 1 / (1 + c.settings->linear_damping * h);
    for (std::uint32_t p = 0; p < nd; ++p) m_y[p] = c.x[p] + h * damping_factor * c.v[p] + h2 * external_acceleration(c, p);
    finish_kinematic(c);
    const bool bending = !net.dihedral.empty();
    if (bending) {
      std::fill(m_force.begin(), m_force.end(), SVec3::Zero());
      accumulate_dihedral_forces(net, c.x, scale, m_force.data());
    }
    for (std::uint32_t p = 0; p < nd; ++p) c.x[p] = m_y[p];

    iterations_run = 0;
    for (int it = 0; it < c.settings->fast_mass_spring.iterations; ++it) {
      // Local step: each spring's ideal vector at its rest length.
      for (std::size_t s = 0; s < m_springs.size(); ++s) {
        const Spring& sp = m_springs[s];
        const SVec3 d = c.x[sp.a] - c.x[sp.b];
        const SReal l = d.norm();
        m_d[s] = l > SReal(1e-12) ? SVec3(d * (sp.rest_length / l)) : SVec3((net.rest_positions[sp.a] - net.rest_positions[sp.b]).cast<SReal>());
      }
      // Global step right-hand side.
      for (std::uint32_t p = 0; p < nd; ++p) {
        const SVec3 r = net.mass[p] * m_y[p] + (bending ? SVec3(h2 * m_force[p]) : SVec3::Zero());
        m_rhs.row(p) = r.transpose();
      }
      for (std::size_t s = 0; s < m_springs.size(); ++s) {
        const Spring& sp = m_springs[s];
        const SReal k = h2 * sp.stiffness * scale;
        if (sp.a < nd) m_rhs.row(sp.a) += (k * (m_d[s] + (sp.b < nd ? SVec3::Zero() : SVec3(c.x[sp.b])))).transpose();
        if (sp.b < nd) m_rhs.row(sp.b) += (k * (-m_d[s] + (sp.a < nd ? SVec3::Zero() : SVec3(c.x[sp.a])))).transpose();
      }
      m_factor.solve(m_pattern, m_rhs, m_solution);
      if (c.contact_normals != nullptr && it + 1 == c.settings->fast_mass_spring.iterations) hold_contacts(c);
      for (std::uint32_t p = 0; p < nd; ++p) c.x[p] = m_solution.row(p).transpose();
      ++iterations_run;
    }
    const SReal inv_h = 1 / h;
    for (std::uint32_t p = 0; p < nd; ++p) c.v[p] = (c.x[p] - c.x_start[p]) * inv_h;
  }

 private:
  struct Held {  // a particle whose normal coordinate the contact solve keeps
    std::uint32_t particle;
    SVec3 normal;
  };

  // Removes the normal component of the held particles' rows.
  void filter(Dense3& m) const {
    for (const Held& k : m_constrained)
      m.row(k.particle) -= m.row(k.particle).dot(k.normal.transpose()) * k.normal.transpose();
  }

  // m_solution = A⁻¹·m_rhs on entry. Holds the contact particles that it moves deeper along
  // their normals than their inertial prediction y, at y's normal coordinate, and re-solves.
  void hold_contacts(const SubstepContext& c) {
    const std::uint32_t nd = c.network->dynamic_count;
    m_constrained.clear();
    for (std::uint32_t p = 0; p < nd; ++p) {
      const SVec3 n = c.contact_normals[p].cast<SReal>();
      if (n.squaredNorm() == 0) continue;
      const SReal into = (m_solution.row(p).transpose() - m_y[p]).dot(n);
      if (into >= 0) continue;
      m_constrained.push_back({p, n});
      m_solution.row(p) -= into * n.transpose();
      if (c.held != nullptr) c.held->hold(p, Real(-into));
    }
    if (m_constrained.empty()) return;
    // Preconditioned CG on the held system, from the projected solution.
    const CgOps ops{*this};
    conjugate_gradient(ops, m_rhs, m_solution, m_residual, m_z, m_direction, m_a_direction, kContactIterations,
                       [](const Dense3&, double rz, double rz0) { return rz <= kContactTolerance * rz0; });
  }

  // The held system's vectors: A, its LDLᵀ as the preconditioner, and the contact filter.
  struct CgOps {
    FastMassSpringSolver& s;
    void apply(const Dense3& in, Dense3& out) const { s.m_factor.multiply(s.m_pattern, in, out); }
    void precondition(const Dense3& in, Dense3& out) const { s.m_factor.solve(s.m_pattern, in, out); }
    void filter(Dense3& m) const { s.filter(m); }
    double dot(const Dense3& a, const Dense3& b) const { return (a.array() * b.array()).sum(); }
    void copy(const Dense3& from, Dense3& to) const { to = from; }
    void add_scaled(Dense3& y, double a, const Dense3& v) const { y += a * v; }
    void sub_scaled(Dense3& y, double a, const Dense3& v) const { y -= a * v; }
    void advance(Dense3& x, Dense3& r, Dense3& z, double a, const Dense3& p, const Dense3& q, bool precondition_z) const {
      add_scaled(x, a, p);
      sub_scaled(r, a, q);
      if (precondition_z) precondition(r, z);
    }
    void z_plus_scaled(const Dense3& z, double a, Dense3& p) const { p = z + a * p; }
  };

  // Measured on s2-drape, s3-legs and character: 1–2 iterations let the drape slide off its
  // sphere, 3 and more hold it; runs to a tolerance went to 6 and more for no better strain.
  static constexpr int kContactIterations = 4;
  static constexpr SReal kContactTolerance = 1e-8;

  const std::vector<Spring>& m_springs;  // the asset's, shared
  const LdltPattern& m_pattern;
  LdltFactor m_factor;
  SReal m_factored_h = -1, m_factored_scale = -1;
  Dense3 m_rhs, m_solution, m_scratch, m_residual, m_z, m_direction, m_a_direction;
  std::vector<Held> m_constrained;
  std::vector<SVec3> m_y, m_d, m_force;
};

}  // namespace

std::unique_ptr<Solver> make_fast_mass_spring_solver(Integrator, const SpringNetwork& net, const SimulationAsset& cooked) {
  return std::make_unique<FastMassSpringSolver>(net, cooked);
}

}  // namespace clothsim::detail
