// SPDX-License-Identifier: MIT
//
// The solver state's scalar type (internal), shared by the solvers, the collision stage and the
// per-frame state. The particle state is double: a substep's displacement (h²·g is 4e-8 m at
// 256 substeps) must not vanish against a position's magnitude (float resolves 1.2e-7 m at 1 m,
// 7.6e-6 m at 100 m). Assets, poses and the API stay in float.
#pragma once

#include <Eigen/Core>

namespace clothsim::detail {

using SReal = double;
using SVec3 = Eigen::Matrix<SReal, 3, 1>;

}  // namespace clothsim::detail
