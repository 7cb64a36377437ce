// SPDX-License-Identifier: MIT
//
// Backward Euler (Baraff & Witkin 1998): one Newton step per substep,
//   (M(1 + c·h) + h²·K) Δv = h·(f(x) − h·K·v),   K = −∂f/∂x (compressive terms clamped: SPD),
// solved matrix-free by Jacobi-preconditioned conjugate gradients over the dynamic particles.
// Stable for stiff springs at large steps; dihedral bending enters explicitly through f.
#include <algorithm>
#include <cmath>
#include <vector>

#include "detail/conjugate_gradient.h"
#include "solvers/solver.h"

namespace clothsim::detail {

namespace {

// Symmetric 3×3 block H = k·[max(0, 1 − L/l)·(I − n nᵀ) + n nᵀ], stored as 6 values.
struct SpringBlock {
  SReal xx, xy, xz, yy, yz, zz;
  SVec3 apply(const SVec3& p) const {
    return SVec3(xx * p.x() + xy * p.y() + xz * p.z(), xy * p.x() + yy * p.y() + yz * p.z(),
                xz * p.x() + yz * p.y() + zz * p.z());
  }
};

class ImplicitSolver : public Solver {
 public:
  ImplicitSolver(const SpringNetwork& net, const SimulationAsset& cooked) : m_springs(cooked.springs) {
    const std::size_t n = net.particle_count();
    m_blocks.resize(m_springs.size());
    m_force.resize(n);
    m_b.resize(n);
    m_r.resize(n);
    m_z.resize(n);
    m_p.resize(n);
    m_q.resize(n);
    m_dv.assign(n, SVec3::Zero());
    m_diag.resize(n);
    m_kv.resize(n);
    m_constrained.reserve(net.dynamic_count);  // filled per substep without allocating
  }

  void substep(const SubstepContext& c) override {
    const SpringNetwork& net = *c.network;
    const std::uint32_t nd = net.dynamic_count;
    const SReal h = c.h, h2 = h * h;
    const SReal scale = c.settings->stiffness_scale;
    const SReal damp = 1 + c.settings->linear_damping * h;
    // Kinematic particles move at their substep velocity: known Δv = 0 for them.
    for (std::size_t p = nd; p < net.particle_count(); ++p) c.v[p] = c.kinematic_velocity[p - nd];

    // Forces at x and the spring blocks.
    std::fill(m_force.begin(), m_force.end(), SVec3::Zero());
    accumulate_internal_forces(net, m_springs, c.x, scale, m_force.data());
    const Spring* springs = m_springs.data();
    const std::size_t spring_count = m_springs.size();
    SpringBlock* blocks = m_blocks.data();
    for (std::size_t s = 0; s < spring_count; ++s) {
      const Spring& sp = springs[s];
      const SVec3 d = c.x[sp.b] - c.x[sp.a];
      const SReal l = d.norm();
      const SReal k = sp.stiffness * scale;
      SpringBlock& blk = blocks[s];
      if (!(l > SReal(1e-12))) {
        blk = {k, 0, 0, k, 0, k};
        continue;
      }
      const SVec3 n = d / l;
      const SReal t = std::max(SReal(0), 1 - sp.rest_length / l);  // transverse stiffness (clamped)
      // k·[t·I + (1 − t)·n nᵀ]
      const SReal a = k * (1 - t);
      blk = {k * t + a * n.x() * n.x(), a * n.x() * n.y(), a * n.x() * n.z(),
             k * t + a * n.y() * n.y(), a * n.y() * n.z(), k * t + a * n.z() * n.z()};
    }
    // b = h·(f − h·K·v) on dynamic particles; K·v uses every particle's velocity.
    apply_k(c.v, m_kv.data(), nd, /*include_kinematic=*/true);
    for (std::uint32_t p = 0; p < nd; ++p) {
      const SReal m = net.mass[p];
      const SVec3 f = m_force[p] + m * external_acceleration(c, p) - c.settings->linear_damping * m * c.v[p];
      m_b[p] = h * (f - h * m_kv[p]);
    }
    // Jacobi preconditioner.
    for (std::uint32_t p = 0; p < nd; ++p) m_diag[p] = SVec3::Constant(net.mass[p] * damp);
    for (std::size_t s = 0; s < spring_count; ++s) {
      const Spring& sp = springs[s];
      const SVec3 dg(h2 * blocks[s].xx, h2 * blocks[s].yy, h2 * blocks[s].zz);
      if (sp.a < nd) m_diag[sp.a] += dg;
      if (sp.b < nd) m_diag[sp.b] += dg;
    }

    // Contacts (Baraff & Witkin 1998, §5): a particle that touched a proxy in the last substep
    // and is pushed into it keeps its normal velocity; the filter removes the normal component
    // from every CG vector, so the solve cannot pull it into the proxy for the push-out to undo.
    m_constrained.clear();
    if (c.contact_normals != nullptr)
      for (std::uint32_t p = 0; p < nd; ++p) {
        const SVec3 n = c.contact_normals[p].cast<SReal>();
        if (n.squaredNorm() > 0 && m_b[p].dot(n) < 0) m_constrained.push_back({p, n});
      }
    // Preconditioned CG on A·Δv = b from Δv = 0: truncated early, CG leaves the slow modes
    // under-corrected, which damps; warm-starting from the last Δv instead re-injects their
    // stale error and went unstable on 64×64 flags at 40 iterations.
    std::fill(m_dv.begin(), m_dv.end(), SVec3::Zero());
    double b_norm2 = 0;
    for (std::uint32_t p = 0; p < nd; ++p) b_norm2 += m_b[p].squaredNorm();
    const double tol = c.settings->implicit_euler.cg_tolerance;
    const double tol2 = tol * tol * std::max(b_norm2, 1e-30);
    const CgOps ops{*this, net, nd, damp, h2};
    const CgResult cg = conjugate_gradient(ops, m_b, m_dv, m_r, m_z, m_p, m_q, c.settings->implicit_euler.max_cg_iterations,
                                           [&](const std::vector<SVec3>& r, double, double) { return ops.dot(r, r) <= tol2; });
    iterations_run = static_cast<std::uint32_t>(cg.iterations);
    converged = cg.converged;
    for (std::uint32_t p = 0; p < nd; ++p) {
      c.v[p] += m_dv[p];
      c.x[p] += h * c.v[p];
    }
    finish_kinematic(c);
  }

 private:
  // The CG's vectors over the dynamic particles: A = M·(1 + c·h) + h²·K, the Jacobi
  // preconditioner, and the contact filter.
  struct CgOps {
    const ImplicitSolver& s;
    const SpringNetwork& net;
    std::uint32_t nd;
    SReal damp, h2;
    using V = std::vector<SVec3>;
    // Every loop reads its vectors through local pointers (see apply_k).
    void apply(const V& in, V& out) const {
      s.apply_k(in.data(), out.data(), nd, /*include_kinematic=*/false);
      const Real* mass = net.mass.data();
      const SVec3* i = in.data();
      SVec3* o = out.data();
      for (std::uint32_t p = 0; p < nd; ++p) o[p] = mass[p] * damp * i[p] + h2 * o[p];
    }
    void precondition(const V& in, V& out) const {
      const SVec3 *i = in.data(), *diag = s.m_diag.data();
      SVec3* o = out.data();
      for (std::uint32_t p = 0; p < nd; ++p) o[p] = i[p].cwiseQuotient(diag[p]);
    }
    void filter(V& v) const {
      for (const Constraint& k : s.m_constrained) v[k.particle] -= v[k.particle].dot(k.normal) * k.normal;
    }
    double dot(const V& a, const V& b) const {
      const SVec3 *pa = a.data(), *pb = b.data();
      double sum = 0;
      for (std::uint32_t p = 0; p < nd; ++p) sum += pa[p].dot(pb[p]);
      return sum;
    }
    void copy(const V& from, V& to) const { std::copy(from.begin(), from.begin() + nd, to.begin()); }
    void add_scaled(V& y, double a, const V& v) const {
      SVec3* py = y.data();
      const SVec3* pv = v.data();
      for (std::uint32_t p = 0; p < nd; ++p) py[p] += a * pv[p];
    }
    void sub_scaled(V& y, double a, const V& v) const { add_scaled(y, -a, v); }
    void advance(V& x, V& r, V& z, double a, const V& dir, const V& q, bool precondition) const {
      if (!precondition) {
        add_scaled(x, a, dir);
        sub_scaled(r, a, q);
        return;
      }
      SVec3 *px = x.data(), *pr = r.data(), *pz = z.data();
      const SVec3 *pd = dir.data(), *pq = q.data(), *diag = s.m_diag.data();
      for (std::uint32_t p = 0; p < nd; ++p) {
        px[p] += a * pd[p];
        pr[p] -= a * pq[p];
        pz[p] = pr[p].cwiseQuotient(diag[p]);
      }
    }
    void z_plus_scaled(const V& z, double a, V& p_out) const {
      const SVec3* pz = z.data();
      SVec3* po = p_out.data();
      for (std::uint32_t p = 0; p < nd; ++p) po[p] = pz[p] + a * po[p];
    }
  };

  // out = K·in over springs, on dynamic rows; kinematic columns are read only when asked.
  // The arrays are read through local pointers: Eigen's stores may alias anything, and the
  // springs sit behind a reference, so the compiler would reload both every spring (5-8 %).
  void apply_k(const SVec3* in, SVec3* out, std::uint32_t nd, bool include_kinematic) const {
    for (std::uint32_t p = 0; p < nd; ++p) out[p].setZero();
    const Spring* springs = m_springs.data();
    const SpringBlock* blocks = m_blocks.data();
    const std::size_t count = m_springs.size();
    for (std::size_t s = 0; s < count; ++s) {
      const Spring& sp = springs[s];
      const SVec3 pa = sp.a < nd || include_kinematic ? in[sp.a] : SVec3::Zero();
      const SVec3 pb = sp.b < nd || include_kinematic ? in[sp.b] : SVec3::Zero();
      const SVec3 hd = blocks[s].apply(pa - pb);
      if (sp.a < nd) out[sp.a] += hd;
      if (sp.b < nd) out[sp.b] -= hd;
    }
  }

  struct Constraint {
    std::uint32_t particle;
    SVec3 normal;
  };
  const std::vector<Spring>& m_springs;  // the asset's, shared
  std::vector<SpringBlock> m_blocks;
  std::vector<Constraint> m_constrained;
  std::vector<SVec3> m_force, m_b, m_r, m_z, m_p, m_q, m_dv, m_diag, m_kv;
};

}  // namespace

std::unique_ptr<Solver> make_implicit_solver(Integrator, const SpringNetwork& net, const SimulationAsset& cooked) {
  return std::make_unique<ImplicitSolver>(net, cooked);
}

}  // namespace clothsim::detail
