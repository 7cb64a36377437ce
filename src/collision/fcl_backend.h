// SPDX-License-Identifier: MIT
//
// The one door to FCL (internal). Every FCL call of the library sits in fcl_backend.cpp, which
// catches FCL's exceptions and reports them as a failed call (a step warning upstream).
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "clothsim/colliders.h"
#include "clothsim/mesh.h"

namespace clothsim::detail {

struct ClusterProxyPair {
  std::uint32_t cluster, proxy;
};

class FclBackend {
 public:
  FclBackend();
  ~FclBackend();
  FclBackend(FclBackend&&) noexcept;
  FclBackend& operator=(FclBackend&&) noexcept;

  /// Creates the broadphase objects: one box per proxy, one per cluster.
  Status init(const std::vector<ColliderProxy>& proxies, std::size_t cluster_count);
  /// Creates the narrowphase geometry (one per proxy; a tapered capsule's is a polytope), once:
  /// only a Garment that can query FCL's narrowphase pays for it.
  Status enable_narrowphase();
  bool narrowphase_enabled() const;

  /// Broadphase through FCL's dynamic AABB trees: every (cluster, proxy) whose boxes overlap, in a
  /// deterministic order, into `pairs` (capacity reserved by init: no allocation here).
  bool overlapping_pairs(Span<const Aabb> proxy_boxes, Span<const Aabb> cluster_boxes,
                         std::vector<ClusterProxyPair>& pairs);

  /// Signed distance of a point to proxy `proxy` placed at `shape_to_world` (FCL narrowphase).
  bool point_distance(std::size_t proxy, const Transform& shape_to_world, const Vec3& p, SurfaceDistance& out);

  /// Continuous collision: a point moving p0 → p1 against proxy `proxy` moving t0 → t1.
  /// `hit` tells whether they meet; `time` is the fraction of the motion at first contact.
  bool point_sweep(std::size_t proxy, const Transform& t0, const Transform& t1, const Vec3& p0, const Vec3& p1,
                   bool& hit, Real& time);

 private:
  struct Impl;
  std::unique_ptr<Impl> m_impl;
};

/// One-off signed distance through FCL (builds the geometry per call; the oracle for tests).
Result<SurfaceDistance> fcl_signed_distance_once(const ColliderShape& shape, const Transform& shape_to_world,
                                                 const Vec3& p);

}  // namespace clothsim::detail
