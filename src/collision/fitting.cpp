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

}  // namespace

std::vector<ColliderProxy> fit_proxies(const Body& body, const ProxyFitSettings& settings) {
  std::vector<ColliderProxy> out;
  if (!settings.enabled) return out;
  const Skeleton& skel = body.skeleton;
  const std::size_t nj = skel.joint_count();
  const std::vector<Vec3>& pos = body.skin.mesh.positions;
  if (nj == 0 || body.skin.weights.size() != pos.size()) return out;

  std::vector<std::vector<std::uint32_t>> owned(nj);
  for (std::size_t v = 0; v < pos.size(); ++v) {
    const SkinWeights& w = body.skin.weights[v];
    std::size_t best = 0;
    for (std::size_t k = 1; k < kMaxInfluences; ++k)
      if (w.weights[k] > w.weights[best]) best = k;
    if (w.weights[best] >= settings.min_weight && w.joints[best] < nj)
      owned[w.joints[best]].push_back(static_cast<std::uint32_t>(v));
  }

  std::vector<std::int32_t> fitted(nj, -1);
  std::vector<Real> t_lo(nj), t_hi(nj);
  for (std::size_t j = 0; j < nj; ++j) {
    const std::vector<std::uint32_t>& ids = owned[j];
    if (static_cast<int>(ids.size()) < settings.min_vertices) continue;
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
    Real ra = percentile(settings.tapered && !r_lo.empty() ? r_lo : r_all, settings.radius_percentile) + settings.inflate;
    Real rb = percentile(settings.tapered && !r_hi.empty() ? r_hi : r_all, settings.radius_percentile) + settings.inflate;
    if (!(ra > Real(1e-4)) || !(rb > Real(1e-4))) continue;
    // Segment between the cap centres, inside the trimmed extent.
    Real s0 = t0 + ra, s1 = t1 - rb;
    if (s1 < s0) s0 = s1 = Real(0.5) * (t0 + t1);
    const Vec3 a = mean + s0 * axis, b = mean + s1 * axis;

    ColliderProxy proxy;
    proxy.name = "fit:" + skel.names[j];
    proxy.joint = static_cast<std::int32_t>(j);
    proxy.fitted = true;
    const Real half = Real(0.5) * (s1 - s0);
    if (half < Real(1e-4)) {
      proxy.shape = ColliderShape::sphere(std::max(ra, rb));
    } else if (settings.tapered && std::abs(ra - rb) > Real(1e-4)) {
      proxy.shape = ColliderShape::tapered_capsule(ra, rb, half);
    } else {
      proxy.shape = ColliderShape::capsule(std::max(ra, rb), half);
    }
    // Shape frame in model space (+Y along the axis), then into the joint's frame.
    Transform model = Transform::Identity();
    const Vec3 e1 = any_perpendicular(axis), e2 = e1.cross(axis);
    model.linear().col(0) = e1;
    model.linear().col(1) = axis;
    model.linear().col(2) = e2;
    model.translation() = Real(0.5) * (a + b);
    proxy.local = skel.inverse_bind[j] * model;
    fitted[j] = static_cast<std::int32_t>(out.size());
    out.push_back(std::move(proxy));
  }

  if (settings.joint_spheres) {
    // A sphere at each joint that joins two fitted bones, sized by the vertices the two share.
    for (std::size_t j = 0; j < nj; ++j) {
      const std::int32_t parent = skel.parents[j];
      if (parent < 0 || fitted[j] < 0 || fitted[static_cast<std::size_t>(parent)] < 0) continue;
      const Vec3 centre = skel.inverse_bind[j].inverse().translation();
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
      const Real r = percentile(dist, settings.radius_percentile) + settings.inflate;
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
  return out;
}

}  // namespace clothsim
