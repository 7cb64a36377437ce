// SPDX-License-Identifier: MIT
#include "clothsim/simplify.h"

#include <algorithm>
#include <cmath>

#include "clothsim/spatial_index.h"
#include "remesh.h"

namespace clothsim {

Result<TriangleMesh> simplify_mesh(const TriangleMesh& mesh, const SimplifySettings& settings) {
  if (Status s = validate_mesh(mesh); !s) return make_error(s.error().code, "simplify: " + s.message());
  if (settings.target_vertices < 16 || settings.relax_iterations < 0)
    return make_error(ErrorCode::kInvalidArgument, "simplify: target_vertices must be >= 16 and relax_iterations >= 0");
  if (settings.target_vertices >= mesh.positions.size()) return mesh;
  // The collapse threshold for about the target: vertex count falls roughly as the square of
  // the edge length, so start there and bisect on the length.
  Real mean = 0;
  const std::vector<Edge> edges = unique_edges(mesh.triangles);
  for (const Edge& e : edges) mean += (mesh.positions[e.b] - mesh.positions[e.a]).norm();
  mean /= Real(std::max<std::size_t>(edges.size(), 1));
  const auto collapsed = [&](Real length) {
    TriangleMesh m = mesh;
    m.colors.clear();
    detail::collapse_short_edges(m, length);
    return m;
  };
  Real lo = 0, hi = mean * std::sqrt(Real(mesh.positions.size()) / Real(settings.target_vertices)) * 2;
  TriangleMesh best = collapsed(hi);
  const auto miss = [&](const TriangleMesh& m) {
    const auto n = static_cast<double>(m.positions.size()), target = static_cast<double>(settings.target_vertices);
    return std::abs(n - target) / target;
  };
  for (int it = 0; it < 12 && miss(best) > 0.05; ++it) {
    const Real mid = Real(0.5) * (lo + hi);
    TriangleMesh m = collapsed(mid);
    (m.positions.size() > settings.target_vertices ? lo : hi) = mid;
    if (miss(m) < miss(best)) best = std::move(m);
  }
  const TriangleBvh surface(mesh.positions, mesh.triangles);
  detail::flip_to_delaunay(best);
  detail::relax_tangentially(best, settings.relax_iterations, [&](Vec3& p) { p = surface.closest_point(p).point; });
  return best;
}

}  // namespace clothsim
