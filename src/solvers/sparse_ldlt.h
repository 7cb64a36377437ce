// SPDX-License-Identifier: MIT
//
// Fast mass-spring's sparse LDLᵀ (internal). The symbolic half (pattern, AMD permutation,
// elimination tree: LdltPattern, cooked once per asset) is shared; the numeric half (LdltFactor,
// per Garment) refactors in place, without allocating, whenever the substep or the stiffness
// scale changes. It performs Eigen's SimplicialLDLT arithmetic in the same order (assembly as
// setFromTriplets sums duplicates, the up-looking factorisation, the triangular solves), so its
// results are Eigen's to the bit; Eigen's own factorize() allocates, which a step must not.
#pragma once

#include <Eigen/Core>

#include <vector>

#include "clothsim/spring_network.h"
#include "simulation_asset.h"

namespace clothsim::detail {

/// Rows of three (x, y, z) for every dynamic particle.
using Dense3 = Eigen::Matrix<double, Eigen::Dynamic, 3>;

class LdltFactor {
 public:
  /// Sizes every buffer for the pattern (allocates; once per Garment).
  void init(const LdltPattern& pattern);
  /// A = M + h²·scale·Σ k·(spring Laplacian), then its LDLᵀ. False when a pivot is zero.
  bool factorize(const LdltPattern& pattern, const SpringNetwork& net, const std::vector<Spring>& springs, double h2,
                 double scale);
  /// x = A⁻¹·b (x and b must differ).
  void solve(const LdltPattern& pattern, const Dense3& b, Dense3& x);
  /// out = A·in.
  void multiply(const LdltPattern& pattern, const Dense3& in, Dense3& out) const;

 private:
  std::vector<double> m_a;      // A's values, in LdltPattern::a_rows order
  std::vector<int> m_li;        // L's row indices and values, column i at [l_begin[i], l_begin[i + 1])
  std::vector<double> m_lx, m_d;
  std::vector<double> m_y;      // factorisation work
  std::vector<int> m_stack, m_tags, m_count;
  Dense3 m_work;                // solve work
};

}  // namespace clothsim::detail
