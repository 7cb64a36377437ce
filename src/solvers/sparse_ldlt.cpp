// SPDX-License-Identifier: MIT
#include "solvers/sparse_ldlt.h"

#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>

#include <algorithm>

namespace clothsim::detail {

namespace {

using SparseMatrix = Eigen::SparseMatrix<double>;

// One contribution to A in assembly order: the masses first, then each spring's four entries.
struct Contribution {
  int row, col, code;  // code: −1 − p for particle p's mass, else the spring's index
};

std::vector<Contribution> assembly(const SpringNetwork& net, const std::vector<Spring>& springs) {
  const int nd = static_cast<int>(net.dynamic_count);
  std::vector<Contribution> out;
  out.reserve(static_cast<std::size_t>(nd) + 4 * springs.size());
  for (int p = 0; p < nd; ++p) out.push_back({p, p, -1 - p});
  for (std::size_t s = 0; s < springs.size(); ++s) {
    const int a = static_cast<int>(springs[s].a), b = static_cast<int>(springs[s].b), code = static_cast<int>(s);
    const bool da = a < nd, db = b < nd;
    if (da) out.push_back({a, a, code});
    if (db) out.push_back({b, b, code});
    if (da && db) {
      out.push_back({a, b, code});
      out.push_back({b, a, code});
    }
  }
  return out;
}

}  // namespace

LdltPattern cook_ldlt_pattern(const SpringNetwork& net, const std::vector<Spring>& springs, std::vector<int> perm) {
  LdltPattern out;
  const int n = static_cast<int>(net.dynamic_count);
  out.n = n;
  if (n == 0) return out;
  // A's entries in compressed columns, rows ascending, each entry's terms in assembly order.
  std::vector<Contribution> terms = assembly(net, springs);
  std::stable_sort(terms.begin(), terms.end(),
                   [](const Contribution& p, const Contribution& q) { return p.col != q.col ? p.col < q.col : p.row < q.row; });
  out.a_begin.assign(static_cast<std::size_t>(n) + 1, 0);
  std::vector<Eigen::Triplet<double>> ids;  // A with each entry's index as its value
  for (std::size_t i = 0; i < terms.size(); ++i) {
    const bool first = i == 0 || terms[i].row != terms[i - 1].row || terms[i].col != terms[i - 1].col;
    if (first) {
      ids.emplace_back(terms[i].row, terms[i].col, double(out.a_rows.size()));
      out.a_rows.push_back(terms[i].row);
      out.term_begin.push_back(static_cast<int>(out.terms.size()));
      ++out.a_begin[static_cast<std::size_t>(terms[i].col) + 1];
    }
    out.terms.push_back(terms[i].code);
  }
  out.term_begin.push_back(static_cast<int>(out.terms.size()));
  for (int j = 0; j < n; ++j) out.a_begin[std::size_t(j) + 1] += out.a_begin[std::size_t(j)];
  SparseMatrix a(n, n);
  a.setFromTriplets(ids.begin(), ids.end());

  // The permutation Eigen's SimplicialLDLT would choose, then its permuted upper triangle.
  Eigen::PermutationMatrix<Eigen::Dynamic, Eigen::Dynamic, int> p(n);
  if (perm.empty()) {
    Eigen::SimplicialLDLT<SparseMatrix> analysis;
    analysis.analyzePattern(a);
    if (analysis.permutationP().size() == n)
      p = analysis.permutationP();
    else
      p.setIdentity();
    out.perm.assign(p.indices().data(), p.indices().data() + n);
  } else {
    out.perm = std::move(perm);
    for (int i = 0; i < n; ++i) p.indices()[i] = out.perm[static_cast<std::size_t>(i)];
  }
  SparseMatrix ap(n, n);
  ap.selfadjointView<Eigen::Upper>() = a.selfadjointView<Eigen::Lower>().twistedBy(p);
  ap.makeCompressed();
  out.ap_begin.assign(ap.outerIndexPtr(), ap.outerIndexPtr() + n + 1);
  out.ap_rows.assign(ap.innerIndexPtr(), ap.innerIndexPtr() + ap.nonZeros());
  for (Eigen::Index k = 0; k < ap.nonZeros(); ++k) out.ap_source.push_back(static_cast<int>(ap.valuePtr()[k]));

  // Elimination tree and column counts of L (Eigen's analyzePattern_preordered).
  out.parent.assign(std::size_t(n), -1);
  std::vector<int> tags(static_cast<std::size_t>(n)), count(static_cast<std::size_t>(n), 0);
  for (int k = 0; k < n; ++k) {
    tags[std::size_t(k)] = k;
    for (int q = out.ap_begin[std::size_t(k)]; q < out.ap_begin[std::size_t(k) + 1]; ++q)
      for (int i = out.ap_rows[std::size_t(q)]; i < k && tags[std::size_t(i)] != k; i = out.parent[std::size_t(i)]) {
        if (out.parent[std::size_t(i)] == -1) out.parent[std::size_t(i)] = k;
        ++count[std::size_t(i)];
        tags[std::size_t(i)] = k;
      }
  }
  out.l_begin.assign(std::size_t(n) + 1, 0);
  for (int k = 0; k < n; ++k) out.l_begin[std::size_t(k) + 1] = out.l_begin[std::size_t(k)] + count[std::size_t(k)];
  return out;
}

void LdltFactor::init(const LdltPattern& pattern) {
  const std::size_t n = static_cast<std::size_t>(pattern.n);
  m_a.resize(pattern.a_rows.size());
  m_li.resize(static_cast<std::size_t>(pattern.l_begin.empty() ? 0 : pattern.l_begin.back()));
  m_lx.resize(m_li.size());
  m_d.resize(n);
  m_y.resize(n);
  m_stack.resize(n);
  m_tags.resize(n);
  m_count.resize(n);
  m_work.resize(pattern.n, 3);
}

bool LdltFactor::factorize(const LdltPattern& pt, const SpringNetwork& net, const std::vector<Spring>& springs, double h2,
                           double scale) {
  // A's values: each entry's terms summed left to right, as setFromTriplets sums duplicates.
  for (int j = 0; j < pt.n; ++j)
    for (int e = pt.a_begin[std::size_t(j)]; e < pt.a_begin[std::size_t(j) + 1]; ++e) {
      const bool diagonal = pt.a_rows[std::size_t(e)] == j;
      const auto term = [&](int code) {
        if (code < 0) return double(net.mass[std::size_t(-1 - code)]);
        const double k = h2 * springs[std::size_t(code)].stiffness * scale;
        return diagonal ? k : -k;
      };
      double v = term(pt.terms[std::size_t(pt.term_begin[std::size_t(e)])]);
      for (int t = pt.term_begin[std::size_t(e)] + 1; t < pt.term_begin[std::size_t(e) + 1]; ++t) v += term(pt.terms[std::size_t(t)]);
      m_a[std::size_t(e)] = v;
    }
  // Up-looking LDLᵀ, row k of L by a sparse triangular solve (Eigen's factorize_preordered).
  const int n = pt.n;
  for (int k = 0; k < n; ++k) {
    m_y[std::size_t(k)] = 0;
    int top = n;
    m_tags[std::size_t(k)] = k;
    m_count[std::size_t(k)] = 0;
    for (int q = pt.ap_begin[std::size_t(k)]; q < pt.ap_begin[std::size_t(k) + 1]; ++q) {
      int i = pt.ap_rows[std::size_t(q)];
      if (i > k) continue;
      m_y[std::size_t(i)] += m_a[std::size_t(pt.ap_source[std::size_t(q)])];
      int len = 0;
      for (; m_tags[std::size_t(i)] != k; i = pt.parent[std::size_t(i)]) {
        m_stack[std::size_t(len++)] = i;
        m_tags[std::size_t(i)] = k;
      }
      while (len > 0) m_stack[std::size_t(--top)] = m_stack[std::size_t(--len)];
    }
    double d = m_y[std::size_t(k)];
    m_y[std::size_t(k)] = 0;
    for (; top < n; ++top) {
      const int i = m_stack[std::size_t(top)];
      const double yi = m_y[std::size_t(i)];
      m_y[std::size_t(i)] = 0;
      const double l_ki = yi / m_d[std::size_t(i)];
      const int p2 = pt.l_begin[std::size_t(i)] + m_count[std::size_t(i)];
      int q = pt.l_begin[std::size_t(i)];
      for (; q < p2; ++q) m_y[std::size_t(m_li[std::size_t(q)])] -= m_lx[std::size_t(q)] * yi;
      d -= l_ki * yi;
      m_li[std::size_t(q)] = k;
      m_lx[std::size_t(q)] = l_ki;
      ++m_count[std::size_t(i)];
    }
    m_d[std::size_t(k)] = d;
    if (d == 0) return false;
  }
  return true;
}

void LdltFactor::solve(const LdltPattern& pt, const Dense3& b, Dense3& x) {
  const int n = pt.n;
  for (int i = 0; i < n; ++i) m_work.row(pt.perm[std::size_t(i)]) = b.row(i);
  for (int c = 0; c < 3; ++c) {
    for (int i = 0; i < n; ++i) {  // L (unit lower), column by column
      const double t = m_work(i, c);
      if (t == 0) continue;
      for (int q = pt.l_begin[std::size_t(i)]; q < pt.l_begin[std::size_t(i) + 1]; ++q)
        m_work(m_li[std::size_t(q)], c) -= t * m_lx[std::size_t(q)];
    }
  }
  for (int i = 0; i < n; ++i) m_work.row(i) /= m_d[std::size_t(i)];
  for (int c = 0; c < 3; ++c)
    for (int i = n - 1; i >= 0; --i) {  // Lᵀ (unit upper), row by row
      double t = m_work(i, c);
      for (int q = pt.l_begin[std::size_t(i)]; q < pt.l_begin[std::size_t(i) + 1]; ++q)
        t -= m_lx[std::size_t(q)] * m_work(m_li[std::size_t(q)], c);
      m_work(i, c) = t;
    }
  for (int i = 0; i < n; ++i) x.row(i) = m_work.row(pt.perm[std::size_t(i)]);
}

void LdltFactor::multiply(const LdltPattern& pt, const Dense3& in, Dense3& out) const {
  out.setZero();
  for (int j = 0; j < pt.n; ++j)
    for (int e = pt.a_begin[std::size_t(j)]; e < pt.a_begin[std::size_t(j) + 1]; ++e)
      out.row(pt.a_rows[std::size_t(e)]) += m_a[std::size_t(e)] * in.row(j);
}

}  // namespace clothsim::detail
