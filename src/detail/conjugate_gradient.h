// SPDX-License-Identifier: MIT
//
// Preconditioned conjugate gradients with a filter (internal): solves A·x = b within the
// subspace the filter projects onto (Baraff & Witkin 1998, §5: particles held at a contact keep
// their normal coordinate). Implicit Euler runs it with a Jacobi preconditioner, fast mass-spring
// with its LDLᵀ factorisation, each over its own vector type.
//
// `Ops` provides, for vectors V over the system's rows:
//   apply(in, out)        out = A·in
//   precondition(in, out) out = M⁻¹·in
//   filter(v)             v projected onto the solution subspace
//   dot(a, b)             Σ a·b (double)
//   copy(from, to)
//   add_scaled(y, s, v)   y += s·v          sub_scaled(y, s, v)   y −= s·v
//   z_plus_scaled(z, s, p) p = z + s·p
//   advance(x, r, z, s, p, q, precondition)
//                         x += s·p, r −= s·q, then z = M⁻¹·r when asked: one pass over the
//                         rows where M is diagonal (Jacobi), which matters once the vectors
//                         outgrow the cache (128² flag: 1.2× slower unfused)
#pragma once

namespace clothsim::detail {

struct CgResult {
  int iterations = 0;
  bool converged = false;
};

/// From x as given, at most `max_iterations`; stops when `done(r, rz, rz0)` (r the residual,
/// rz = r·M⁻¹r now and at the start), and reports whether it was done at the end. r, z, p and q
/// are scratch. No new search direction is made after the last iteration (it would cost a
/// preconditioner application for nothing).
template <class V, class Ops, class Done>
CgResult conjugate_gradient(const Ops& ops, const V& b, V& x, V& r, V& z, V& p, V& q, int max_iterations, Done done) {
  ops.apply(x, q);
  ops.copy(b, r);
  ops.sub_scaled(r, 1.0, q);
  ops.filter(r);
  ops.precondition(r, z);
  ops.filter(z);
  ops.copy(z, p);
  double rz = ops.dot(r, z);
  const double rz0 = rz;
  CgResult out;
  for (int it = 0; it < max_iterations; ++it) {
    if (done(r, rz, rz0)) {
      out.converged = true;
      break;
    }
    ops.apply(p, q);
    ops.filter(q);
    const double pq = ops.dot(p, q);
    if (!(pq > 0)) break;  // breakdown (A not SPD in floating point): keep what we have
    const double alpha = rz / pq;
    const bool last = it + 1 == max_iterations;
    ops.advance(x, r, z, alpha, p, q, !last);
    ++out.iterations;
    if (last) break;
    ops.filter(z);
    const double rz_new = ops.dot(r, z);
    ops.z_plus_scaled(z, rz_new / rz, p);
    rz = rz_new;
  }
  if (!out.converged) out.converged = done(r, rz, rz0);
  return out;
}

}  // namespace clothsim::detail
