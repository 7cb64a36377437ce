// SPDX-License-Identifier: MIT
#include "clothsim/body_collider.h"

#include <cmath>
#include <string>
#include <utility>

namespace clothsim {

Result<std::shared_ptr<const BodyColliderMesh>> make_body_collider(const Body& body) {
  if (Status s = validate_skinned_mesh(body.skin, body.skeleton.joint_count()); !s)
    return make_error(s.error().code, "make_body_collider: " + s.message());
  auto mesh = std::make_shared<BodyColliderMesh>();
  const TriangleMesh& skin = body.skin.mesh;
  mesh->positions = skin.positions;
  mesh->weights = body.skin.weights;
  mesh->joint_count = body.skeleton.joint_count();
  mesh->triangles.reserve(skin.triangles.size());
  // Six times the enclosed volume (divergence theorem): negative for a skin wound inside out.
  double volume6 = 0;
  for (const Triangle& t : skin.triangles) {
    const Vec3 &a = skin.positions[t.v[0]], &b = skin.positions[t.v[1]], &c = skin.positions[t.v[2]];
    if ((b - a).cross(c - a).squaredNorm() <= Real(1e-24)) continue;
    mesh->triangles.push_back(t);
    volume6 += a.cast<double>().dot(b.cast<double>().cross(c.cast<double>()));
  }
  if (mesh->triangles.empty()) return make_error(ErrorCode::kInvalidArgument, "make_body_collider: the body's skin has no triangle of non-zero area");
  if (volume6 < 0)
    for (Triangle& t : mesh->triangles) std::swap(t.v[1], t.v[2]);
  return std::shared_ptr<const BodyColliderMesh>(std::move(mesh));
}

Status validate_body_collider(const BodyColliderMesh& mesh) {
  const auto fail = [](const std::string& why) { return make_error(ErrorCode::kInvalidArgument, "body collider: " + why); };
  if (mesh.weights.size() != mesh.positions.size())
    return fail(std::to_string(mesh.weights.size()) + " weight sets for " + std::to_string(mesh.positions.size()) + " positions");
  for (const Vec3& p : mesh.positions)
    if (!all_finite_below(p, kMaxMagnitude)) return fail("a position is not finite (or beyond 1e15)");
  for (const Triangle& t : mesh.triangles)
    for (std::uint32_t v : t.v)
      if (v >= mesh.positions.size()) return fail("a triangle names vertex " + std::to_string(v) + " of " + std::to_string(mesh.positions.size()));
  for (const SkinWeights& w : mesh.weights)
    for (int k = 0; k < kMaxInfluences; ++k)
      if (!std::isfinite(w.weights[k])) {
        return fail("a weight is not finite");
      } else if (w.weights[k] != 0 && w.joints[k] >= mesh.joint_count)
        return fail("a weight names joint " + std::to_string(w.joints[k]) + " of " + std::to_string(mesh.joint_count));
  return {};
}

}  // namespace clothsim
