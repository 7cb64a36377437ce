// SPDX-License-Identifier: MIT
//
// Proxy fitting from a body's skin: per joint, the bind-pose vertices it dominates give an axis
// (principal component) and radii (a robust percentile), then joints between fitted bones get
// spheres like the seed's knees.
#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>

#include "clothsim/colliders.h"

namespace clothsim {

namespace {

Real percentile(std::vector<Real>& values, Real q) {
  if (values.empty()) return 0;
  const std::size_t k = std::min(values.size() - 1, static_cast<std::size_t>(q * Real(values.size() - 1) + Real(0.5)));
  std::nth_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(k), values.end());
  return values[k];
}

// Which joint dominates each vertex (its largest weight, when at least min_weight).
std::vector<std::vector<std::uint32_t>> dominated_vertices(const Body& body, const ProxyFitSettings& settings) {
  const std::size_t nj = body.skeleton.joint_count();
  std::vector<std::vector<std::uint32_t>> owned(nj);
  for (std::size_t v = 0; v < body.skin.weights.size(); ++v) {
    const SkinWeights& w = body.skin.weights[v];
    std::size_t best = 0;
    for (std::size_t k = 1; k < kMaxInfluences; ++k)
      if (w.weights[k] > w.weights[best]) best = k;
    if (w.weights[best] >= settings.min_weight && w.joints[best] < nj) owned[w.joints[best]].push_back(static_cast<std::uint32_t>(v));
  }
  return owned;
}

// A (tapered) capsule or sphere along the principal axis of the vertices joint j dominates; false
// when they are too few or too thin.
bool fit_bone(const Body& body, std::size_t j, const std::vector<std::uint32_t>& ids, const ProxyFitSettings& settings,
              ColliderProxy& proxy) {
  const std::vector<Vec3>& pos = body.skin.mesh.positions;
  if (static_cast<int>(ids.size()) < settings.min_vertices) return false;
  Vec3 mean = Vec3::Zero();
  for (std::uint32_t v : ids) mean += pos[v];
  mean /= Real(ids.size());
  Mat3 cov = Mat3::Zero();
  for (std::uint32_t v : ids) cov += (pos[v] - mean) * (pos[v] - mean).transpose();
  Eigen::SelfAdjointEigenSolver<Mat3> eig(cov);
  const Vec3 axis = eig.eigenvectors().col(2).normalized();  // largest spread
  std::vector<Real> along(ids.size());
  for (std::size_t i = 0; i < ids.size(); ++i) along[i] = (pos[ids[i]] - mean).dot(axis);
  std::vector<Real> sorted = along;
  const Real t0 = percentile(sorted, settings.axis_trim);
  const Real t1 = percentile(sorted, 1 - settings.axis_trim);
  // Radii of the two end thirds (one radius when not tapered), as distances from the axis.
  std::vector<Real> r_lo, r_hi, r_all;
  const Real third = (t1 - t0) / 3;
  for (std::size_t i = 0; i < ids.size(); ++i) {
    const Vec3 d = pos[ids[i]] - mean;
    const Real r = (d - d.dot(axis) * axis).norm();
    r_all.push_back(r);
    if (along[i] <= t0 + third) r_lo.push_back(r);
    if (along[i] >= t1 - third) r_hi.push_back(r);
  }
  const Real r0 = percentile(settings.tapered && !r_lo.empty() ? r_lo : r_all, settings.radius_percentile) + settings.inflate;
  const Real r1 = percentile(settings.tapered && !r_hi.empty() ? r_hi : r_all, settings.radius_percentile) + settings.inflate;
  if (!(r0 > Real(1e-4)) || !(r1 > Real(1e-4))) return false;
  // Segment between the cap centres, inside the trimmed extent.
  Real s0 = t0 + r0, s1 = t1 - r1;
  if (s1 < s0) s0 = s1 = Real(0.5) * (t0 + t1);
  const Vec3 a = mean + s0 * axis, b = mean + s1 * axis;
  proxy.name = "fit:" + body.skeleton.names[j];
  proxy.joint = static_cast<std::int32_t>(j);
  proxy.fitted = true;
  const Real half = Real(0.5) * (s1 - s0);
  if (half < Real(1e-4))
    proxy.shape = ColliderShape::sphere(std::max(r0, r1));
  else if (settings.tapered && std::abs(r0 - r1) > Real(1e-4))
    proxy.shape = ColliderShape::tapered_capsule(r0, r1, half);
  else
    proxy.shape = ColliderShape::capsule(std::max(r0, r1), half);
  // Shape frame in model space (+Y along the axis), then into the joint's frame.
  Transform model = Transform::Identity();
  const Vec3 e1 = any_perpendicular(axis), e2 = e1.cross(axis);
  model.linear().col(0) = e1;
  model.linear().col(1) = axis;
  model.linear().col(2) = e2;
  model.translation() = Real(0.5) * (a + b);
  proxy.local = body.skeleton.inverse_bind[j] * model;
  return true;
}

// The radius of joint q's fitted bone at its end nearer `centre` (model space).
Real bone_end_radius(const Skeleton& skel, std::size_t q, const ColliderProxy& bone, const Vec3& centre) {
  const Transform model = skel.inverse_bind[q].inverse() * bone.local;
  const Vec3 bottom = model * Vec3(0, -bone.shape.half_height, 0), top = model * Vec3(0, bone.shape.half_height, 0);
  const Real top_radius = bone.shape.type == ShapeType::kTaperedCapsule ? bone.shape.radius_top : bone.shape.radius;
  return (bottom - centre).squaredNorm() <= (top - centre).squaredNorm() ? bone.shape.radius : top_radius;
}

// A sphere at each joint that joins two fitted bones, sized by the vertices the two share. Where
// that is more than 1.5 times the thicker of the two bones there, the skin weights blend over a
// long stretch (CesiumMan's right shoulder: 11.9 cm against bones of 1.9 and 6.2 cm) and the
// shared vertices lie far along the bones, not around the joint: the sphere gets the bone's
// radius instead, or it reaches the torso and pinches the cloth between them. (The mannequin's
// torso joints are up to 1.33 times their bones, its oval cross-section: kept.)
void fit_joint_spheres(const Body& body, const std::vector<std::int32_t>& bone, const ProxyFitSettings& settings,
                       std::vector<ColliderProxy>& out) {
  const Skeleton& skel = body.skeleton;
  const std::vector<Vec3>& pos = body.skin.mesh.positions;
  for (std::size_t j = 0; j < skel.joint_count(); ++j) {
    const std::int32_t parent = skel.parents[j];
    if (parent < 0 || bone[j] < 0 || bone[static_cast<std::size_t>(parent)] < 0) continue;
    const Vec3 centre = skel.inverse_bind[j].inverse().translation();
    const Real limb = std::max(bone_end_radius(skel, j, out[static_cast<std::size_t>(bone[j])], centre),
                               bone_end_radius(skel, static_cast<std::size_t>(parent),
                                               out[static_cast<std::size_t>(bone[static_cast<std::size_t>(parent)])], centre));
    std::vector<Real> dist;
    for (std::size_t v = 0; v < pos.size(); ++v) {
      const SkinWeights& w = body.skin.weights[v];
      Real wj = 0, wp = 0;
      for (std::size_t k = 0; k < kMaxInfluences; ++k) {
        if (w.joints[k] == j) wj += w.weights[k];
        if (w.joints[k] == static_cast<std::uint32_t>(parent)) wp += w.weights[k];
      }
      if (wj >= Real(0.2) && wp >= Real(0.2)) dist.push_back((pos[v] - centre).norm());
    }
    if (static_cast<int>(dist.size()) < settings.min_vertices / 2) continue;
    Real r = percentile(dist, settings.radius_percentile) + settings.inflate;
    if (r > Real(1.5) * limb) r = limb;
    if (!(r > Real(1e-4))) continue;
    ColliderProxy sphere;
    sphere.name = "fit:" + skel.names[j] + ":joint";
    sphere.joint = static_cast<std::int32_t>(j);
    sphere.fitted = true;
    sphere.shape = ColliderShape::sphere(r);
    Transform model = Transform::Identity();
    model.translation() = centre;
    sphere.local = skel.inverse_bind[j] * model;
    out.push_back(std::move(sphere));
  }
}

}  // namespace

Result<std::vector<ColliderProxy>> fit_proxies(const Body& body, const ProxyFitSettings& settings) {
  std::vector<ColliderProxy> out;
  if (!settings.enabled) return out;
  const std::size_t nj = body.skeleton.joint_count();
  if (nj == 0 || body.skin.weights.size() != body.skin.mesh.positions.size() || body.skin.weights.empty())
    return make_error(ErrorCode::kInvalidArgument, "fit_proxies: the body has no joints or no skin weights");
  const std::vector<std::vector<std::uint32_t>> owned = dominated_vertices(body, settings);
  std::vector<std::int32_t> bone(nj, -1);  // joint → its fitted bone in `out`
  for (std::size_t j = 0; j < nj; ++j) {
    ColliderProxy proxy;
    if (!fit_bone(body, j, owned[j], settings, proxy)) continue;
    bone[j] = static_cast<std::int32_t>(out.size());
    out.push_back(std::move(proxy));
  }
  if (out.empty())
    return make_error(ErrorCode::kInvalidArgument,
                      "fit_proxies: no joint dominates " + std::to_string(settings.min_vertices) +
                          " or more vertices with a weight of at least " + std::to_string(settings.min_weight) +
                          ": nothing to fit (lower min_vertices or min_weight, or list proxies by hand)");
  if (settings.joint_spheres) fit_joint_spheres(body, bone, settings, out);
  return out;
}

}  // namespace clothsim
