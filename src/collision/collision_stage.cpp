// SPDX-License-Identifier: MIT
#include "collision/collision_stage.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <type_traits>

#include "collision/contact_response.h"
#include "detail/bits.h"
#include "detail/closest_point.h"

namespace clothsim::detail {

namespace {
// The shapes the edge pass pushes springs out of.
bool round_shape(const ColliderShape& shape) {
  return shape.type == ShapeType::kSphere || shape.type == ShapeType::kCapsule || shape.type == ShapeType::kTaperedCapsule;
}

Real uniform_scale(const Transform& t) { return t.linear().col(0).norm(); }

Aabb bounds_of(const ColliderShape& shape, const PlacedShape& p, const Transform& t) {
  Aabb box;
  switch (shape.type) {
    case ShapeType::kSphere:
    case ShapeType::kCapsule:
    case ShapeType::kTaperedCapsule:
    case ShapeType::kCylinder: {
      const Real r = std::max(p.radius, p.radius_top);
      box.grow(p.bottom);
      box.grow(p.top);
      box.min.array() -= r;
      box.max.array() += r;
      break;
    }
    case ShapeType::kBox:
      for (int i = 0; i < 8; ++i) {
        const Vec3 corner((i & 1) ? shape.half_extents.x() : -shape.half_extents.x(),
                          (i & 2) ? shape.half_extents.y() : -shape.half_extents.y(),
                          (i & 4) ? shape.half_extents.z() : -shape.half_extents.z());
        box.grow(t * corner);
      }
      break;
    case ShapeType::kConvex:
      for (const Vec3& q : shape.points) box.grow(t * q);
      break;
    case ShapeType::kPlane:
      break;  // unbounded: handled outside the broadphase
  }
  return box;
}

// Sphere tracing along a segment in the shape's frame: the first point at the surface.
bool sphere_trace(const PlacedShape& shape, const Vec3& from, const Vec3& to, Vec3& hit) {
  const Vec3 seg = to - from;
  const Real len = seg.norm();
  if (!(len > 0)) return false;
  Real t = 0;
  for (int i = 0; i < 48; ++i) {
    const Vec3 p = from + (t / len) * seg;
    const Real d = distance_to(shape, p).distance;
    if (d <= Real(1e-5)) {
      hit = p;
      return true;
    }
    t += d;
    if (t > len) return false;
  }
  return false;
}

}  // namespace

Transform interpolate_transform(const Transform& a, const Transform& b, Real alpha) {
  if (alpha <= 0) return a;
  if (alpha >= 1) return b;
  const Real s = (1 - alpha) * uniform_scale(a) + alpha * uniform_scale(b);
  Transform out = Transform::Identity();
  out.linear() = rotation_of(a).slerp(alpha, rotation_of(b)).toRotationMatrix() * s;
  out.translation() = (1 - alpha) * a.translation() + alpha * b.translation();
  return out;
}

Status CollisionStage::init(const GarmentAsset& asset, const SimulationAsset& cooked) {
  m_proxies = &asset.proxies;
  m_cooked = &cooked;
  const std::size_t np = asset.proxies.size();
  const std::size_t nc = asset.network.cluster_begin.empty() ? 0 : asset.network.cluster_begin.size() - 1;
  m_idle = np == 0 || asset.network.dynamic_count == 0;
  m_start.assign(np, Transform::Identity());
  m_end.assign(np, Transform::Identity());
  m_sub.resize(np);
  m_proxy_boxes.resize(np);
  m_cluster_boxes.resize(nc);
  m_pairs.reserve(np * nc);
  m_candidate_begin.assign(nc + 1, 0);
  m_candidates.reserve(np * nc);
  m_active.assign(np, 0);
  for (std::size_t i = 0; i < np; ++i) {
    m_sub[i].local = place_shape(asset.proxies[i].shape, Transform::Identity());
    if (asset.proxies[i].shape.type == ShapeType::kPlane) m_planes.push_back(static_cast<std::uint32_t>(i));
  }
  if (m_idle) return {};
  m_edge_masks = np <= 64;
  if (m_edge_masks) {
    m_near.assign(asset.network.dynamic_count, 0);
    m_round.assign(nc, 0);
    m_moved.assign(asset.network.dynamic_count, 0);
  }
  return m_fcl.init(asset.proxies, nc);
}

Status CollisionStage::configure(const GarmentSettings& settings) {
  if (m_idle || m_fcl.narrowphase_enabled()) return {};
  bool needed = settings.collision.path == CollisionPath::kFclOnly;
  for (const ColliderProxy& p : *m_proxies) needed |= !p.shape.closed_form();
  return needed ? m_fcl.enable_narrowphase() : Status{};
}

void CollisionStage::begin_frame(Span<const Transform> start) { std::copy(start.begin(), start.end(), m_start.begin()); }
void CollisionStage::end_frame(Span<const Transform> end) { std::copy(end.begin(), end.end(), m_end.begin()); }

void CollisionStage::carry_start(const Transform& carry) {
  for (std::size_t i = 0; i < m_start.size(); ++i)
    if ((*m_proxies)[i].joint >= 0) m_start[i] = carry * m_start[i];  // world colliders stay in the world
}

void CollisionStage::broadphase(const SpringNetwork& net, const SVec3* x, const SVec3* v, Real dt,
                                const GarmentSettings& settings, std::uint32_t& warnings) {
  const std::vector<ColliderProxy>& proxies = *m_proxies;
  const std::size_t nc = m_cluster_boxes.size();
  const Real thickness = settings.collision.thickness;
  // Swept proxy bounds over the frame (start ∪ end, plus a share of the travel for rotations).
  for (std::size_t i = 0; i < proxies.size(); ++i) {
    if (proxies[i].shape.type == ShapeType::kPlane) continue;
    Aabb box = bounds_of(proxies[i].shape, place_shape(proxies[i].shape, m_start[i]), m_start[i]);
    box.grow(bounds_of(proxies[i].shape, place_shape(proxies[i].shape, m_end[i]), m_end[i]));
    const Real travel = (m_end[i].translation() - m_start[i].translation()).norm();
    box.min.array() -= thickness + Real(0.25) * travel;
    box.max.array() += thickness + Real(0.25) * travel;
    m_proxy_boxes[i] = box;
  }
  // Cluster bounds now, grown by how far its particles can travel this frame.
  const Real g = settings.gravity.norm();
  for (std::size_t c = 0; c < nc; ++c) m_cluster_boxes[c] = cluster_bounds(net, c, x, v, dt, g, thickness);
  if (!m_fcl.overlapping_pairs(m_proxy_boxes, m_cluster_boxes, m_pairs)) warnings |= kWarnCollisionBackend;
  // Planes: any cluster whose box reaches below the plane (plus thickness).
  std::fill(m_active.begin(), m_active.end(), std::uint8_t{0});
  std::fill(m_candidate_begin.begin(), m_candidate_begin.end(), 0u);
  m_candidates.clear();
  std::size_t next_pair = 0;
  for (std::size_t c = 0; c < nc; ++c) {
    m_candidate_begin[c] = static_cast<std::uint32_t>(m_candidates.size());
    for (; next_pair < m_pairs.size() && m_pairs[next_pair].cluster == c; ++next_pair) {
      m_candidates.push_back(m_pairs[next_pair].proxy);
      m_active[m_pairs[next_pair].proxy] = 1;
    }
    for (std::uint32_t k : m_planes) {
      const Transform& t0 = m_start[k];
      const Transform& t1 = m_end[k];
      bool reach = false;
      for (const Transform* t : {&t0, &t1}) {
        const Vec3 n = (t->linear() * Vec3::UnitY()).normalized();
        const Vec3 o = t->translation();
        // Lowest corner of the box along n.
        const Vec3 low((n.x() >= 0 ? m_cluster_boxes[c].min.x() : m_cluster_boxes[c].max.x()),
                       (n.y() >= 0 ? m_cluster_boxes[c].min.y() : m_cluster_boxes[c].max.y()),
                       (n.z() >= 0 ? m_cluster_boxes[c].min.z() : m_cluster_boxes[c].max.z()));
        reach |= (low - o).dot(n) < thickness;
      }
      if (reach && m_candidates.size() < m_candidates.capacity()) {
        m_candidates.push_back(k);
        m_active[k] = 1;
      }
    }
  }
  m_candidate_begin[nc] = static_cast<std::uint32_t>(m_candidates.size());
  // The edge pass's masks: each cluster's round candidates, bit k for proxy k.
  for (std::size_t c = 0; c < nc && m_edge_masks; ++c) {
    m_round[c] = 0;
    for (std::uint32_t ci = m_candidate_begin[c]; ci < m_candidate_begin[c + 1]; ++ci)
      if (round_shape(proxies[m_candidates[ci]].shape)) m_round[c] |= std::uint64_t(1) << m_candidates[ci];
  }
}

void CollisionStage::place_substep(Real alpha0, Real alpha1) {
  const std::vector<ColliderProxy>& proxies = *m_proxies;
  for (std::size_t i = 0; i < proxies.size(); ++i) {
    if (!m_active[i]) continue;
    Sub& s = m_sub[i];
    s.t_start = interpolate_transform(m_start[i], m_end[i], alpha0);
    s.t_end = interpolate_transform(m_start[i], m_end[i], alpha1);
    s.inv_start = s.t_start.inverse();
    s.inv_end = s.t_end.inverse();
    s.start = place_shape(proxies[i].shape, s.t_start);
    s.end = place_shape(proxies[i].shape, s.t_end);
    s.scale = uniform_scale(s.t_end);
    const ColliderShape& sh = proxies[i].shape;
    s.unbounded = sh.type == ShapeType::kPlane;
    s.thin = s.scale * (sh.type == ShapeType::kBox ? sh.half_extents.minCoeff() : std::min(sh.radius, sh.radius_top));
    // Bounding sphere of the shape, and how far its points can have moved: the centre's travel
    // plus the rotation's chord at the bounding radius.
    Real local_radius = 0;
    switch (sh.type) {
      case ShapeType::kBox:
        local_radius = sh.half_extents.norm();
        break;
      case ShapeType::kConvex:
        for (const Vec3& q : sh.points) local_radius = std::max(local_radius, q.norm());
        break;
      default:
        local_radius = sh.half_height + std::max(sh.radius, sh.radius_top);
        break;
    }
    s.radius = s.scale * local_radius;
    s.round = round_shape(sh);
    s.round_radius = std::max(s.end.radius, s.end.radius_top);
    s.axis = s.end.top - s.end.bottom;
    s.inv_axis2 = s.axis.squaredNorm() > 0 ? 1 / s.axis.squaredNorm() : Real(0);
    s.centre = s.t_end.translation();
    const Real angle = rotation_of(s.t_start).angularDistance(rotation_of(s.t_end));
    s.motion =
        (s.t_end.translation() - s.t_start.translation()).norm() + 2 * s.radius * std::sin(std::min(angle, kPi) / 2);
  }
}

bool CollisionStage::contact_closed_form(std::size_t k, const Vec3& x0, const Vec3& x1, Real thickness, bool ccd,
                                         Vec3& target, Vec3& normal) const {
  const Sub& s = m_sub[k];
  const SurfaceDistance d1 = distance_to(s.end, x1);
  if (ccd) {
    // Relative motion in the proxy's frame: did the particle pass through it this substep?
    const Vec3 l0 = s.inv_start * x0, l1 = s.inv_end * x1;
    const Real len2 = (l1 - l0).squaredNorm();
    if (len2 > s.thin * s.thin) {
      const Real d0 = distance_to(s.local, l0).distance;
      const Real d1_local = d1.distance / s.scale;
      Vec3 hit;
      if (d0 > 0 && std::sqrt(len2) > d0 + std::max(d1_local, Real(0)) && sphere_trace(s.local, l0, l1, hit)) {
        const Vec3 nl = distance_to(s.local, hit).normal;
        normal = (s.t_end.linear() * nl).normalized();
        target = s.t_end * hit + thickness * normal;
        return true;
      }
    }
  }
  if (d1.distance < thickness) {
    normal = d1.normal;
    target = x1 + (thickness - d1.distance) * d1.normal;
    return true;
  }
  return false;
}

bool CollisionStage::contact_fcl(std::size_t k, const Vec3& x0, const Vec3& x1, Real thickness, bool ccd, Vec3& target,
                                 Vec3& normal, bool& failed) {
  const Sub& s = m_sub[k];
  SurfaceDistance d1;
  if (!m_fcl.point_distance(k, s.t_end, x1, d1)) {
    failed = true;
    return false;
  }
  if (ccd && d1.distance >= thickness) {
    const Vec3 l0 = s.inv_start * x0, l1 = s.inv_end * x1;
    if ((l1 - l0).squaredNorm() > s.thin * s.thin) {
      bool hit = false;
      Real time = 1;
      // FCL's conservative advancement allocates internally; it runs only for fast relative motion.
      if (!m_fcl.point_sweep(k, s.t_start, s.t_end, x0, x1, hit, time)) {
        failed = true;
        return false;
      }
      if (hit) {
        const Vec3 p = x0 + time * (x1 - x0);
        SurfaceDistance dh;
        const Transform th = interpolate_transform(s.t_start, s.t_end, time);
        if (m_fcl.point_distance(k, th, p, dh)) {
          // Carry the contact point with the proxy to the end of the substep.
          const Vec3 local = th.inverse() * (p + (thickness - dh.distance) * dh.normal);
          normal = (s.t_end.linear() * (th.linear().inverse() * dh.normal)).normalized();
          target = s.t_end * local;
          return true;
        }
      }
    }
  }
  if (d1.distance < thickness) {
    normal = d1.normal;
    target = x1 + (thickness - d1.distance) * d1.normal;
    return true;
  }
  return false;
}

namespace {
// The edge pass's masks see edges up to this many times their rest length, and particles that
// moved up to the thickness since their mask was made; longer edges and farther moves test every
// candidate.
constexpr Real kMaskedStretch = Real(1.5);
// Masks pay where a cluster has several round candidates (three or more: on s3-legs' two they
// cost more than they save, measured).
bool several(std::uint64_t mask) {
  mask &= mask - 1;
  mask &= mask - 1;
  return mask != 0;
}
}  // namespace

inline void CollisionStage::note_near(std::uint32_t p, std::uint32_t k, const Vec3& x, Real d2, Real thickness) {
  // An edge touching the shape at its point nearest the axis has its nearer end within
  // sqrt(r² + l²) ≤ r + l² / 2r of the axis, l the length of the edge on that side.
  const Sub& s = m_sub[k];
  const Real span = kMaskedStretch * m_cooked->edge_reach[p];
  const Real r = s.round_radius + thickness;
  const Real extra = span * span / (2 * r) + thickness;
  const Real sphere = s.radius + thickness + extra;  // the axis is within s.radius − round_radius of the centre
  if (d2 > sphere * sphere) return;
  const Real near = r + extra;
  const Real along = std::clamp((x - s.end.bottom).dot(s.axis) * s.inv_axis2, Real(0), Real(1));
  if ((x - s.end.bottom - along * s.axis).squaredNorm() < near * near) m_near[p] |= std::uint64_t(1) << k;
}

inline bool CollisionStage::edge_masks_hold(std::uint32_t owner, std::uint32_t other, bool same_cluster, Real length2,
                                            Real thickness) const {
  // Between two particles of the cluster either end may be the nearer, with half the edge on its
  // side; else only the owner's mask is known, with the whole edge on its side.
  const auto holds = [&](std::uint32_t p, Real side2) {
    const Real cap = kMaskedStretch * m_cooked->edge_reach[p];
    return m_moved[p] <= thickness && side2 <= cap * cap;
  };
  return same_cluster ? holds(owner, Real(0.25) * length2) && holds(other, Real(0.25) * length2) : holds(owner, length2);
}

// Particle tests alone let an edge pass through a round proxy and leave its two particles on
// either side, each pushed back out on its own side while the spring pulls it in. Each
// structural and shear edge is therefore also pushed out of the spheres and (tapered) capsules near it,
// the correction shared by the two particles by their inverse masses and edge parameter. With
// masks (at most 64 proxies, a cluster with several round candidates) an edge is tested only
// against the proxies its particles came near, in the candidates' order, and against every later
// candidate once it has moved too far for them.
// Flattened: GCC otherwise calls closest_points_on_segments out of line here (+10 % instructions).
#if defined(__GNUC__)
[[gnu::flatten]]
#endif
void CollisionStage::collide_edges(const SpringNetwork& net, SVec3* x, SVec3* v, Real inv_h, Real thickness,
                                   StepStats& stats) {
  const std::size_t nc = m_cluster_boxes.size();
  const std::uint32_t nd = net.dynamic_count;
  const bool masks = m_edge_masks;
  for (std::size_t c = 0; c < nc; ++c) {
    const std::uint32_t first = m_candidate_begin[c], last = m_candidate_begin[c + 1];
    if (first == last) continue;
    const std::uint64_t round = masks ? m_round[c] : ~std::uint64_t{0};
    if (round == 0) continue;
    const bool cluster_masks = masks && several(round);
    // Two copies of the loop: without masks it is the plain edge pass.
    const auto edges = [&](auto with_masks) {
      constexpr bool kMasks = decltype(with_masks)::value;
      for (std::uint32_t e = m_cooked->cluster_edge_begin[c]; e < m_cooked->cluster_edge_begin[c + 1]; ++e) {
        const std::uint32_t a = m_cooked->cluster_edges[e].a, b = m_cooked->cluster_edges[e].b;
        const Real wa = net.inv_mass[a], wb = net.inv_mass[b];
        // Masks that hold limit the tests to the proxies in them until the edge moves too far; most
        // edges are then near no proxy and cost two loads and a length.
        std::uint64_t masked = 0;
        bool limited = false;
        std::uint32_t owner = a, other = b;
        bool same_cluster = false;
        if (kMasks) {
          if (!(wa > 0)) std::swap(owner, other);
          same_cluster = other < nd && other >= net.cluster_begin[c] && other < net.cluster_begin[c + 1];
          limited = edge_masks_hold(owner, other, same_cluster, static_cast<Real>((x[b] - x[a]).squaredNorm()), thickness);
          if (limited) {
            masked = (m_near[owner] | (same_cluster ? m_near[other] : 0)) & round;
            if (masked == 0) continue;
          }
        }
        Vec3 xa = x[a].cast<Real>(), xb = x[b].cast<Real>();
        Vec3 mid = Real(0.5) * (xa + xb);
        Real half = Real(0.5) * (xb - xa).norm();
        for (std::uint32_t ci = first; ci < last; ++ci) {
          const std::uint32_t k = m_candidates[ci];
          const Sub& sub = m_sub[k];
          if (!sub.round || (kMasks && limited && ((masked >> k) & 1) == 0)) continue;
          const PlacedShape& shape = sub.end;
          const Vec3& axis = sub.axis;
          // The edge's bounding sphere against the shape's axis inflated by its larger radius.
          const Real along = std::clamp((mid - shape.bottom).dot(axis) * sub.inv_axis2, Real(0), Real(1));
          const Real reach = sub.round_radius + thickness + half;
          if ((mid - shape.bottom - along * axis).squaredNorm() > reach * reach) continue;
          Real s = 0, t = 0;
          closest_points_on_segments(xa, xb, shape.bottom, shape.top, Real(1e-12), s, t);
          if (s <= 0 || s >= 1) continue;  // an end point: the particle test's case
          const Vec3 p = xa + s * (xb - xa), q = shape.bottom + t * axis;
          const Real radius = (shape.type == ShapeType::kTaperedCapsule ? shape.radius + t * (shape.radius_top - shape.radius) : shape.radius) + thickness;
          const Vec3 d = p - q;
          const Real dist2 = d.squaredNorm();
          ++stats.proxy_tests;
          if (dist2 >= radius * radius || dist2 < Real(1e-24)) continue;
          const Real dist = std::sqrt(dist2);
          const Vec3 n = d / dist;
          const Real w = (1 - s) * (1 - s) * wa + s * s * wb;
          if (!(w > 0)) continue;  // both ends held: the particle tests' business
          // Near a held end the free end would move depth / s (a lever): capped at twice the depth,
          // or a contact close to a pinned corner flings its partner metres away in one substep.
          const Real depth = radius - dist;
          const Real lever = std::max((1 - s) * wa, s * wb) / w;
          const Real lambda = depth / w * std::min(Real(1), 2 / lever);
          const SVec3 da = ((1 - s) * wa * lambda * n).cast<SReal>(), db = (s * wb * lambda * n).cast<SReal>();
          x[a] += da;
          x[b] += db;
          v[a] += da * SReal(inv_h);
          v[b] += db * SReal(inv_h);
          if (m_masks_used) {
            if (a < nd) m_moved[a] += static_cast<Real>(da.cwiseAbs().sum());
            if (b < nd) m_moved[b] += static_cast<Real>(db.cwiseAbs().sum());
          }
          // Later proxies see the moved edge.
          xa = x[a].cast<Real>(), xb = x[b].cast<Real>();
          mid = Real(0.5) * (xa + xb);
          half = Real(0.5) * (xb - xa).norm();
          if (kMasks) limited = limited && edge_masks_hold(owner, other, same_cluster, 4 * half * half, thickness);
        }
      }
    };
    if (cluster_masks)
      edges(std::true_type{});
    else
      edges(std::false_type{});
  }
}

void CollisionStage::collide(const SpringNetwork& net, SVec3* x, SVec3* v, const SVec3* x_start, SReal h,
                             const GarmentSettings& settings, const HeldContacts& held, Span<Vec3> contact_normals,
                             StepStats& stats, std::uint32_t& warnings) {
  const std::vector<ColliderProxy>& proxies = *m_proxies;
  const CollisionSettings& cs = settings.collision;
  const bool fcl_only = cs.path == CollisionPath::kFclOnly;
  const bool ccd = cs.continuous;
  const Real thickness = cs.thickness;
  const Real mu_s = cs.static_friction, mu_k = cs.kinetic_friction;
  const Real inv_h = static_cast<Real>(1 / h);
  const bool edges = cs.edges && !fcl_only;
  const bool masks = edges && m_edge_masks;
  if (masks) {
    std::fill(m_near.begin(), m_near.end(), std::uint64_t{0});
    std::fill(m_moved.begin(), m_moved.end(), Real(0));
  }
  m_masks_used = false;
  bool failed = false;
  std::fill(contact_normals.begin(), contact_normals.end(), Vec3::Zero());
  const std::size_t nc = m_cluster_boxes.size();
  for (std::size_t c = 0; c < nc; ++c) {
    const std::uint32_t first = m_candidate_begin[c], last = m_candidate_begin[c + 1];
    if (first == last) continue;
    const bool cluster_masks = masks && several(m_round[c]);
    m_masks_used = m_masks_used || cluster_masks;
    // Two copies of the loop: without masks it is the plain particle pass.
    const auto particles = [&](auto with_masks) {
      constexpr bool kMasks = decltype(with_masks)::value;
      for (std::uint32_t p = net.cluster_begin[c]; p < net.cluster_begin[c + 1]; ++p) {
        // Queries run in float (the shapes' precision); corrections go back onto the double state.
        const Vec3 x0 = x_start[p].cast<Real>();
        Vec3 x1 = x[p].cast<Real>();
        const Real travel = (x1 - x0).norm();
        for (std::uint32_t ci = first; ci < last; ++ci) {
          const std::uint32_t k = m_candidates[ci];
          const Sub& s = m_sub[k];
          ++stats.proxy_tests;
          // Swept test only when the relative motion could cross the proxy's thinnest part.
          const bool swept = ccd && !s.unbounded && travel + s.motion > s.thin;
          // Outside the bounding sphere by more than anything moved: no contact possible.
          if (!s.unbounded) {
            const Real reach = s.radius + thickness + (swept ? travel + s.motion : Real(0));
            const Real d2 = (x1 - s.centre).squaredNorm();
            if (kMasks && s.round) note_near(p, k, x1, d2, thickness);
            if (d2 > reach * reach) continue;
          }
          Vec3 target, n;
          const bool closed = !fcl_only && proxies[k].shape.closed_form();
          const bool contact = closed ? contact_closed_form(k, x0, x1, thickness, swept, target, n)
                                      : contact_fcl(k, x0, x1, thickness, swept, target, n, failed);
          if (!contact) continue;
          ++stats.contacts;
          contact_normals[p] = n;
          // Motion of the proxy surface at the contact point over this substep.
          const Vec3 surface_start = s.t_start * (s.inv_end * target);
          const Vec3 surface_motion = target - surface_start;
          const Vec3 before = x1;
          x1 = respond_to_contact(x[p], v[p], x0, x1, target, n, surface_motion, held.depth[p], mu_s, mu_k, inv_h);
          if (kMasks) m_moved[p] += (x1 - before).cwiseAbs().sum();  // ≥ the distance, without a root
        }
      }
    };
    if (cluster_masks)
      particles(std::true_type{});
    else
      particles(std::false_type{});
  }
  if (edges) collide_edges(net, x, v, inv_h, thickness, stats);
  if (failed) warnings |= kWarnCollisionBackend;
  std::uint32_t active = 0;
  for (std::uint8_t a : m_active) active += a;
  stats.proxies_active = std::max(stats.proxies_active, active);
}

}  // namespace clothsim::detail
