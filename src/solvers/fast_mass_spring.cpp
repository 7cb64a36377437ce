// SPDX-License-Identifier: MIT
//
// Fast mass-spring (Liu, Bargteil, O'Brien, Kavan 2013): implicit Euler as the minimisation of
//   ½/h²·|x − y|²_M + Σ ½·k·|x_a − x_b − d_s|²,
// alternating a local step (each spring's rest-length direction d_s) and a global step, the
// constant sparse system (M + h²·L)·x = M·y + h²·(J·d + kinematic terms), prefactored once with
// Eigen's SimplicialLDLT and refactored only when h or the stiffness scale changes.
//
// Contacts: the global step, left alone, pulls particles resting on a proxy into it for the
// push-out to undo, step after step, until the skirt hangs caught on the legs at 8–12× its
// rest length. So the last global step of a substep holds every particle that was in contact in
// the last substep and that the springs would pull into it: its normal coordinate stays where
// inertia alone puts it (Baraff & Witkin 1998, §5), and the held system is solved by a few
// conjugate-gradient iterations preconditioned with the same factorisation. No contact, no
// extra cost.
#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>

#include <algorithm>
#include <cmath>
#include <vector>

#include "solvers/solver.h"

namespace clothsim::detail {

namespace {

using SparseMatrix = Eigen::SparseMatrix<SReal>;
using Dense3 = Eigen::Matrix<SReal, Eigen::Dynamic, 3>;

class FastMassSpringSolver : public Solver {
 public:
  explicit FastMassSpringSolver(const SpringNetwork& net) {
    for (const std::vector<Spring>* s : {&net.structural, &net.shear, &net.bend})
      m_springs.insert(m_springs.end(), s->begin(), s->end());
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
    if (h != m_factored_h || scale != m_factored_scale) factor(net, h, scale);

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
    for (int it = 0; it < c.settings->iterations; ++it) {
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
      solve(m_rhs, m_solution);
      if (c.contact_normals != nullptr && it + 1 == c.settings->iterations) hold_contacts(c);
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

  void factor(const SpringNetwork& net, SReal h, SReal scale) {
    const Eigen::Index nd = net.dynamic_count;
    std::vector<Eigen::Triplet<SReal>> entries;
    entries.reserve(static_cast<std::size_t>(nd) + 4 * m_springs.size());
    for (Eigen::Index p = 0; p < nd; ++p) entries.emplace_back(p, p, net.mass[static_cast<std::size_t>(p)]);
    const SReal h2 = h * h;
    for (const Spring& sp : m_springs) {
      const SReal k = h2 * sp.stiffness * scale;
      const bool da = sp.a < net.dynamic_count, db = sp.b < net.dynamic_count;
      if (da) entries.emplace_back(sp.a, sp.a, k);
      if (db) entries.emplace_back(sp.b, sp.b, k);
      if (da && db) {
        entries.emplace_back(sp.a, sp.b, -k);
        entries.emplace_back(sp.b, sp.a, -k);
      }
    }
    m_a.resize(nd, nd);
    m_a.setFromTriplets(entries.begin(), entries.end());
    if (!m_analyzed) {
      m_ldlt.analyzePattern(m_a);
      m_analyzed = true;
    }
    m_ldlt.factorize(m_a);
    m_factored_h = h;
    m_factored_scale = scale;
    // Permutation as plain indices for the allocation-free solve.
    m_perm.resize(static_cast<std::size_t>(nd));
    const bool permuted = m_ldlt.permutationP().size() == nd;
    for (Eigen::Index i = 0; i < nd; ++i)
      m_perm[static_cast<std::size_t>(i)] = permuted ? m_ldlt.permutationP().indices()[i] : i;
  }

  // x = A⁻¹·b with A = Pᵀ L D Lᵀ P, without temporaries.
  void solve(const Dense3& b, Dense3& x) {
    const Eigen::Index nd = b.rows();
    for (Eigen::Index i = 0; i < nd; ++i) m_scratch.row(m_perm[static_cast<std::size_t>(i)]) = b.row(i);
    m_ldlt.matrixL().solveInPlace(m_scratch);
    for (Eigen::Index i = 0; i < nd; ++i) m_scratch.row(i) /= m_ldlt.vectorD()[i];
    m_ldlt.matrixU().solveInPlace(m_scratch);
    for (Eigen::Index i = 0; i < nd; ++i) x.row(i) = m_scratch.row(m_perm[static_cast<std::size_t>(i)]);
  }

  void apply_a(const Dense3& in, Dense3& out) const {
    out.setZero();
    for (Eigen::Index j = 0; j < m_a.outerSize(); ++j)
      for (SparseMatrix::InnerIterator it(m_a, j); it; ++it) out.row(it.row()) += it.value() * in.row(j);
  }

  // Removes the normal component of the held particles' rows.
  void filter(Dense3& m) const {
    for (const Held& k : m_constrained)
      m.row(k.particle) -= m.row(k.particle).dot(k.normal.transpose()) * k.normal.transpose();
  }

  // m_solution = A⁻¹·m_rhs on entry. Holds the contact particles that it moves deeper along
  // their normals than their inertial prediction y, at y's normal coordinate, and re-solves.
  void hold_contacts(const SubstepContext& c) {
    const std::uint32_t nd = c.network->dynamic_count;
    if (c.held_depth != nullptr)
      for (const Held& k : m_constrained) c.held_depth[k.particle] = 0;  // the last substep's, read by its collide()
    m_constrained.clear();
    for (std::uint32_t p = 0; p < nd; ++p) {
      const SVec3 n = c.contact_normals[p].cast<SReal>();
      if (n.squaredNorm() == 0) continue;
      const SReal into = (m_solution.row(p).transpose() - m_y[p]).dot(n);
      if (into >= 0) continue;
      m_constrained.push_back({p, n});
      m_solution.row(p) -= into * n.transpose();
      if (c.held_depth != nullptr) c.held_depth[p] = Real(-into);
    }
    if (m_constrained.empty()) return;
    // Preconditioned CG on the held system, from the projected solution.
    apply_a(m_solution, m_a_direction);
    m_residual = m_rhs - m_a_direction;
    filter(m_residual);
    solve(m_residual, m_z);
    filter(m_z);
    m_direction = m_z;
    SReal rz = (m_residual.array() * m_z.array()).sum();
    const SReal rz0 = rz;
    for (int it = 0; it < kContactIterations && rz > kContactTolerance * rz0; ++it) {
      apply_a(m_direction, m_a_direction);
      const SReal curvature = (m_direction.array() * m_a_direction.array()).sum();
      if (!(curvature > 0)) break;
      const SReal alpha = rz / curvature;
      m_solution += alpha * m_direction;
      if (it + 1 == kContactIterations) break;
      m_residual -= alpha * m_a_direction;
      filter(m_residual);
      solve(m_residual, m_z);
      filter(m_z);
      const SReal rz_next = (m_residual.array() * m_z.array()).sum();
      m_direction = m_z + (rz_next / rz) * m_direction;
      rz = rz_next;
    }
  }

  // Measured on s2-drape, s3-legs and character: 1–2 iterations let the drape slide off its
  // sphere, 3 and more hold it; runs to a tolerance went to 6 and more for no better strain.
  static constexpr int kContactIterations = 4;
  static constexpr SReal kContactTolerance = 1e-8;

  std::vector<Spring> m_springs;
  SparseMatrix m_a;  // the system matrix, for the contact solve's products
  Eigen::SimplicialLDLT<SparseMatrix> m_ldlt;
  bool m_analyzed = false;
  SReal m_factored_h = -1, m_factored_scale = -1;
  std::vector<Eigen::Index> m_perm;
  Dense3 m_rhs, m_solution, m_scratch, m_residual, m_z, m_direction, m_a_direction;
  std::vector<Held> m_constrained;
  std::vector<SVec3> m_y, m_d, m_force;
};

}  // namespace

std::unique_ptr<Solver> make_fast_mass_spring_solver(const SpringNetwork& net) {
  return std::make_unique<FastMassSpringSolver>(net);
}

}  // namespace clothsim::detail
