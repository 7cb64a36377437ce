// SPDX-License-Identifier: MIT
#include "clothsim/skin_transfer.h"

#include <algorithm>
#include <cmath>
#include <string>

namespace clothsim {

namespace {

// "Is the garment in centimetres?" when a unit change explains its size: a garment spans
// 0.08-1.5 of its body's extent (a collar to a gown); one outside that range which a factor of
// 10, 100 or 1000 would bring inside it gets the factor nearest a typical 0.4.
std::string units_hint(Real garment_size, Real body_size) {
  if (!(garment_size > 0 && body_size > 0)) return "";
  constexpr double kMin = 0.08, kMax = 1.5, kTypical = 0.4;
  const double ratio = double(garment_size) / double(body_size);
  if (ratio >= kMin && ratio <= kMax) return "";
  static const char* const names[] = {"decimetres", "centimetres", "millimetres"};
  int best = -1;
  double best_miss = 0, factor = 1;
  for (int u = 0; u < 3; ++u) {
    factor *= 10;
    const double fixed = ratio > kMax ? ratio / factor : ratio * factor;
    const double miss = std::abs(std::log(fixed / kTypical));
    if (fixed >= kMin && fixed <= kMax && (best < 0 || miss < best_miss)) best = u, best_miss = miss;
  }
  if (best < 0) return "";
  const std::string times = std::to_string(best == 0 ? 10 : best == 1 ? 100 : 1000);
  return ratio > kMax ? "the garment is ~" + times + "x too big for the body: is it in " + names[best] + " (import it with that unit)? "
                      : "the garment is ~" + times + "x too small for the body: is the body in " + names[best] + "? ";
}

// Weighted sum of several weight sets, reduced to the 4 largest.
SkinWeights blend(const SkinWeights* const* sets, const Real* factors, std::size_t count) {
  std::uint16_t joints[kMaxInfluences * 16];
  Real weights[kMaxInfluences * 16];
  std::size_t n = 0;
  for (std::size_t i = 0; i < count && n + kMaxInfluences <= kMaxInfluences * 16; ++i)
    for (int k = 0; k < kMaxInfluences; ++k) {
      const Real w = sets[i]->weights[static_cast<std::size_t>(k)] * factors[i];
      if (w <= 0) continue;
      joints[n] = sets[i]->joints[static_cast<std::size_t>(k)];
      weights[n] = w;
      ++n;
    }
  return make_skin_weights(joints, weights, n, sets[0]->joints[0]);
}

// Laplacian smoothing along the garment's edges: each pass blends a vertex's weights with up to
// 15 neighbours' (the blend's limit), so skinned folds do not crease.
void smooth_weights(const TriangleMesh& garment, const SkinTransferSettings& settings, std::vector<SkinWeights>& weights) {
  const std::size_t n = garment.positions.size();
  const VertexAdjacency adj = vertex_adjacency(unique_edges(garment.triangles), n);
  std::vector<SkinWeights> next(n);
  std::vector<const SkinWeights*> sets;
  std::vector<Real> factors;
  for (int pass = 0; pass < settings.smoothing_passes; ++pass) {
    for (std::size_t v = 0; v < n; ++v) {
      const std::uint32_t deg = adj.begin[v + 1] - adj.begin[v];
      if (deg == 0) {
        next[v] = weights[v];
        continue;
      }
      sets.assign(1, &weights[v]);
      factors.assign(1, 1 - settings.smoothing_strength);
      const std::uint32_t take = std::min<std::uint32_t>(deg, 15);
      for (std::uint32_t k = 0; k < take; ++k) {
        sets.push_back(&weights[adj.neighbours[adj.begin[v] + k]]);
        factors.push_back(settings.smoothing_strength / Real(take));
      }
      next[v] = blend(sets.data(), factors.data(), sets.size());
    }
    weights.swap(next);
  }
}

// Every weight on a joint the garment may not follow moved to the joint's nearest allowed
// ancestor (merged with a weight already there); a joint with no allowed ancestor keeps its own.
void follow_allowed_joints(const Skeleton& skeleton, const std::vector<std::uint8_t>& allowed, std::vector<SkinWeights>& weights) {
  std::vector<std::uint16_t> target(allowed.size());
  for (std::size_t j = 0; j < allowed.size(); ++j) {
    std::int32_t a = static_cast<std::int32_t>(j);
    while (a >= 0 && !allowed[static_cast<std::size_t>(a)]) a = skeleton.parents[static_cast<std::size_t>(a)];
    target[j] = static_cast<std::uint16_t>(a >= 0 ? a : static_cast<std::int32_t>(j));
  }
  for (SkinWeights& w : weights) {
    std::uint16_t joints[kMaxInfluences];
    bool moved = false;
    for (int k = 0; k < kMaxInfluences; ++k) {
      const std::uint16_t j = w.joints[static_cast<std::size_t>(k)];
      joints[k] = j < target.size() ? target[j] : j;
      moved = moved || (joints[k] != j && w.weights[static_cast<std::size_t>(k)] > 0);
    }
    if (moved) w = make_skin_weights(joints, w.weights.data(), kMaxInfluences, joints[0]);  // the others keep their bits
  }
}

}  // namespace

std::vector<std::uint32_t> nearest_vertices_brute_force(Span<const Vec3> body, Span<const Vec3> garment) {
  std::vector<std::uint32_t> out(garment.size(), 0);
  for (std::size_t i = 0; i < garment.size(); ++i) {
    Real best = std::numeric_limits<Real>::infinity();
    for (std::size_t j = 0; j < body.size(); ++j) {
      const Real d2 = (body[j] - garment[i]).squaredNorm();
      if (d2 < best) {
        best = d2;
        out[i] = static_cast<std::uint32_t>(j);
      }
    }
  }
  return out;
}

Result<SkinTransfer> transfer_skin_weights(const BodySurface& surface, const TriangleMesh& garment,
                                           const SkinTransferSettings& settings, const std::vector<ClosestPoint>* closest) {
  const Body& body = surface.body();
  const TriangleBvh& body_index = surface.index();
  if (garment.positions.empty()) return make_error(ErrorCode::kInvalidArgument, "garment has no vertices");
  if (body.skin.weights.size() != body.skin.mesh.positions.size() || body.skin.weights.empty())
    return make_error(ErrorCode::kInvalidArgument, "body has no skin weights");
  if (!(settings.search_radius >= 0))
    return make_error(ErrorCode::kInvalidArgument, "skin transfer search_radius must be >= 0 (0: half the body's size)");
  if (settings.smoothing_passes < 0 || !(settings.smoothing_strength >= 0 && settings.smoothing_strength <= 1))
    return make_error(ErrorCode::kInvalidArgument, "skin transfer smoothing must be >= 0 passes with strength in [0, 1]");
  if (closest != nullptr && closest->size() != garment.positions.size())
    return make_error(ErrorCode::kInvalidArgument, "precomputed closest points do not match the garment");
  const std::size_t joints = body.skeleton.joint_count();
  if (!settings.follow_joints.empty() && settings.follow_joints.size() != joints)
    return make_error(ErrorCode::kInvalidArgument, "skin transfer follow_joints has " + std::to_string(settings.follow_joints.size()) +
                                                       " entries for a body of " + std::to_string(joints) + " joints");

  const std::size_t n = garment.positions.size();
  SkinTransfer out;
  out.weights.resize(n);
  out.body_point.resize(n);
  const std::vector<SkinWeights>& bw = body.skin.weights;

  // The seed's nearest-vertex mode: a BVH over point "triangles" finds the nearest vertex exactly.
  TriangleBvh vertex_index;
  if (settings.mode == TransferMode::kNearestVertex) {
    std::vector<Triangle> points(body.skin.mesh.positions.size());
    for (std::size_t v = 0; v < points.size(); ++v) {
      const auto i = static_cast<std::uint32_t>(v);
      points[v] = Triangle{{i, i, i}};
    }
    vertex_index = TriangleBvh(body.skin.mesh.positions, points);
  }

  const Real body_size = compute_bounds(body.skin.mesh.positions).extent().maxCoeff();
  const Real radius = settings.search_radius > 0 ? settings.search_radius : Real(0.5) * body_size;
  std::size_t far_count = 0;
  std::size_t first_far = 0;
  for (std::size_t v = 0; v < n; ++v) {
    const Vec3& p = garment.positions[v];
    if (settings.mode == TransferMode::kNearestVertex) {
      const ClosestPoint cp = vertex_index.closest_point(p, radius);
      if (!cp.found()) {
        if (far_count++ == 0) first_far = v;
        continue;
      }
      out.weights[v] = bw[cp.triangle];
      out.body_point[v] = cp;  // triangle = body vertex index here
      continue;
    }
    const ClosestPoint cp = closest != nullptr ? (*closest)[v] : body_index.closest_point(p, radius);
    if (!cp.found() || cp.distance > radius) {
      if (far_count++ == 0) first_far = v;
      continue;
    }
    const Triangle& tri = body_index.triangles()[cp.triangle];
    const SkinWeights* sets[3] = {&bw[tri.v[0]], &bw[tri.v[1]], &bw[tri.v[2]]};
    const Real f[3] = {cp.barycentric[0], cp.barycentric[1], cp.barycentric[2]};
    out.weights[v] = blend(sets, f, 3);
    out.body_point[v] = cp;
  }
  if (far_count > 0)
    return make_error(ErrorCode::kInvalidArgument,
                      "garment vertex " + std::to_string(first_far) + " is farther than " +
                          std::to_string(radius) + " m from the body (" + std::to_string(far_count) +
                          " such vertices); " + units_hint(compute_bounds(garment.positions).extent().maxCoeff(), body_size) +
                          "move the garment onto the body or raise transfer.search_radius");

  if (!settings.follow_joints.empty()) follow_allowed_joints(body.skeleton, settings.follow_joints, out.weights);
  if (settings.smoothing_passes > 0) smooth_weights(garment, settings, out.weights);
  return out;
}

}  // namespace clothsim
