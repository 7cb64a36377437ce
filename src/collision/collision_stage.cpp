// SPDX-License-Identifier: MIT
#include "collision/collision_stage.h"

#include <algorithm>
#include <cmath>
#include <limits>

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
  m_wide_edges = edge_filter_available();
  if (m_wide_edges) init_edge_filter(asset.network);
  m_edge_moves.assign(nc, 0);
  return m_fcl.init(asset.proxies, nc);
}

void CollisionStage::init_edge_filter(const SpringNetwork& net) {
  const std::size_t nc = m_cluster_boxes.size(), np = net.inv_mass.size();  // particles
  const std::vector<Edge>& edges = m_cooked->cluster_edges;
  const std::vector<std::uint32_t>& edge_begin = m_cooked->cluster_edge_begin;
  m_points.assign(np, FloatPoint{});
  m_outer_begin.assign(1, 0);
  m_outer.clear();
  std::uint32_t most_edges = 0;
  for (std::size_t c = 0; c < nc; ++c) {
    const std::size_t from = m_outer.size();
    for (std::uint32_t e = edge_begin[c]; e < edge_begin[c + 1]; ++e)
      for (std::uint32_t p : {edges[e].a, edges[e].b})
        if (p < net.cluster_begin[c] || p >= net.cluster_begin[c + 1]) m_outer.push_back(p);
    std::sort(m_outer.begin() + from, m_outer.end());
    m_outer.erase(std::unique(m_outer.begin() + from, m_outer.end()), m_outer.end());
    m_outer_begin.push_back(static_cast<std::uint32_t>(m_outer.size()));
    most_edges = std::max(most_edges, edge_begin[c + 1] - edge_begin[c]);
  }
  m_particle_edge_begin.assign(np + 1, 0);
  for (const Edge& e : edges) ++m_particle_edge_begin[e.a + 1], ++m_particle_edge_begin[e.b + 1];
  for (std::size_t p = 0; p < np; ++p) m_particle_edge_begin[p + 1] += m_particle_edge_begin[p];
  m_particle_edges.resize(m_particle_edge_begin[np]);
  std::vector<std::uint32_t> next(m_particle_edge_begin.begin(), m_particle_edge_begin.end() - 1);
  for (std::uint32_t e = 0; e < edges.size(); ++e)  // ascending within each particle's list
    for (std::uint32_t p : {edges[e].a, edges[e].b}) m_particle_edges[next[p]++] = e;
  m_round_axes.reserve(m_proxies->size());  // a cluster's round candidates
  m_round_slots.reserve(m_proxies->size());
  m_kept_edges.resize(most_edges);
  m_kept_shapes.resize(most_edges);
  m_retest.assign((most_edges + 63) / 64, 0);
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

void direct_overlapping_pairs(Span<const Aabb> proxy_boxes, Span<const Aabb> cluster_boxes,
                              std::vector<ClusterProxyPair>& pairs) {
  pairs.clear();
  for (std::size_t c = 0; c < cluster_boxes.size(); ++c)
    for (std::size_t i = 0; i < proxy_boxes.size(); ++i)
      if (proxy_boxes[i].overlaps(cluster_boxes[c]))
        pairs.push_back({static_cast<std::uint32_t>(c), static_cast<std::uint32_t>(i)});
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
  // A character's few dozen proxies against its clusters: every pair tested directly costs a
  // fraction of updating and walking FCL's two trees (which pay off for many more).
  if (m_proxy_boxes.size() * nc <= kDirectBroadphasePairs) {
    direct_overlapping_pairs(m_proxy_boxes, m_cluster_boxes, m_pairs);
  } else if (!m_fcl.overlapping_pairs(m_proxy_boxes, m_cluster_boxes, m_pairs)) {
    warnings |= kWarnCollisionBackend;
  }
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

Real CollisionStage::axis_distance2(const Sub& s, const Vec3& p) {
  const Vec3 d = p - s.end.bottom;
  const Real along = std::clamp(d.dot(s.axis) * s.inv_axis2, Real(0), Real(1));
  return (d - along * s.axis).squaredNorm();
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

std::size_t CollisionStage::filter_cluster_edges(const SpringNetwork& net, std::size_t c, Real thickness) {
  // The box of the cluster's edges: its own particles and those outside it that its edges reach.
  Eigen::Array4f lo = Eigen::Array4f::Constant(std::numeric_limits<float>::max()), hi = -lo;
  const auto grow = [&](std::uint32_t p) {
    const Eigen::Map<const Eigen::Array4f, Eigen::Aligned16> q(&m_points[p].x);
    lo = lo.min(q);
    hi = hi.max(q);
  };
  for (std::uint32_t p = net.cluster_begin[c]; p < net.cluster_begin[c + 1]; ++p) grow(p);
  for (std::uint32_t o = m_outer_begin[c]; o < m_outer_begin[c + 1]; ++o) grow(m_outer[o]);
  m_round_slots.clear();
  m_round_axes.clear();
  for (std::uint32_t ci = m_candidate_begin[c]; ci < m_candidate_begin[c + 1]; ++ci) {
    const Sub& sub = m_sub[m_candidates[ci]];
    const Real reach = sub.round_radius + thickness;
    if (!sub.round || segment_clear_of_box(sub.end.bottom, sub.end.top, lo.head<3>(), hi.head<3>(), reach)) continue;
    m_round_slots.push_back(ci);
    m_round_axes.push_back(RoundAxis{sub.end.bottom, sub.axis, sub.inv_axis2, reach});
  }
  const std::uint32_t edge_begin = m_cooked->cluster_edge_begin[c], count = m_cooked->cluster_edge_begin[c + 1] - edge_begin;
  std::fill(m_retest.begin(), m_retest.begin() + (count + 63) / 64, std::uint64_t{0});
  if (m_round_axes.empty()) return 0;
  return filter_edges(m_cooked->cluster_edges.data() + edge_begin, count, m_points.data(), m_round_axes.data(),
                      m_round_axes.size(), m_kept_edges.data(), m_kept_shapes.data());
}

// Particle tests alone let an edge pass through a round proxy and leave its two particles on
// either side, each pushed back out on its own side while the spring pulls it in. Each
// structural and shear edge is therefore also pushed out of the spheres and (tapered) capsules
// near it, the correction shared by the two particles by their inverse masses and edge parameter.
// With AVX2 a cluster's round candidates are first kept only where they come near the box of its
// edges, then filter_edges rules out, eight edges at a time, the pairs of edges and candidates
// that cannot touch. The exact test runs in the same order on the pairs left, and on every
// candidate of an edge that a contact moved after the filter read it: the bits of testing every pair.
// Flattened: GCC otherwise calls closest_points_on_segments out of line here (+10 % instructions).
#if defined(__GNUC__)
[[gnu::flatten]]
#endif
void CollisionStage::collide_edges(const SpringNetwork& net, SVec3* x, SVec3* v, Real inv_h, Real thickness,
                                   StepStats& stats) {
  const std::size_t nc = m_cluster_boxes.size();
  const Edge* edges = m_cooked->cluster_edges.data();
  if (m_wide_edges) points_to_float(x, m_points.size(), m_points.data());
  for (std::size_t c = 0; c < nc; ++c) {
    const std::uint32_t first = m_candidate_begin[c], last = m_candidate_begin[c + 1];
    const std::uint32_t edge_begin = m_cooked->cluster_edge_begin[c], edge_end = m_cooked->cluster_edge_begin[c + 1];
    std::size_t round = 0;
    for (std::uint32_t ci = first; ci < last; ++ci) round += m_sub[m_candidates[ci]].round ? 1 : 0;
    if (round == 0 || edge_begin == edge_end) continue;
    // Where many edges were pushed out last time (the drape lying on its sphere), their retests
    // cost more than the filter saves: the plain pass (the same bits either way).
    const bool filtered = m_wide_edges && round <= 64 && 8 * m_edge_moves[c] <= edge_end - edge_begin;
    const std::size_t kept = filtered ? filter_cluster_edges(net, c, thickness) : 0;
    // Edge e against candidates: all of them (every), or those in `shapes` (bit j: m_round_slots[j])
    // and, once the edge has moved, every later one. Returns whether it moved.
    const auto collide_edge = [&](std::uint32_t e, bool every, std::uint64_t shapes) {
      const std::uint32_t a = edges[e].a, b = edges[e].b;
      const Real wa = net.inv_mass[a], wb = net.inv_mass[b];
      Vec3 xa = x[a].cast<Real>(), xb = x[b].cast<Real>();
      Vec3 mid = Real(0.5) * (xa + xb);
      Real half = Real(0.5) * (xb - xa).norm();
      // The exact test against candidate ci; true when it moved the edge.
      const auto push_out = [&](std::uint32_t ci) {
        const Sub& sub = m_sub[m_candidates[ci]];
        if (!sub.round) return false;
        const PlacedShape& shape = sub.end;
        const Vec3& axis = sub.axis;
        // The edge's bounding sphere against the shape's axis inflated by its larger radius.
        const Real reach = sub.round_radius + thickness + half;
        if (axis_distance2(sub, mid) > reach * reach) return false;
        Real s = 0, t = 0;
        closest_points_on_segments(xa, xb, shape.bottom, shape.top, Real(1e-12), s, t);
        if (s <= 0 || s >= 1) return false;  // an end point: the particle test's case
        const Vec3 p = xa + s * (xb - xa), q = shape.bottom + t * axis;
        const Real radius = (shape.type == ShapeType::kTaperedCapsule ? shape.radius + t * (shape.radius_top - shape.radius) : shape.radius) + thickness;
        const Vec3 d = p - q;
        const Real dist2 = d.squaredNorm();
        ++stats.proxy_tests;
        if (dist2 >= radius * radius || dist2 < Real(1e-24)) return false;
        const Real dist = std::sqrt(dist2);
        const Vec3 n = d / dist;
        const Real w = (1 - s) * (1 - s) * wa + s * s * wb;
        if (!(w > 0)) return false;  // both ends held: the particle tests' business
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
        // Later proxies see the moved edge.
        xa = x[a].cast<Real>(), xb = x[b].cast<Real>();
        mid = Real(0.5) * (xa + xb);
        half = Real(0.5) * (xb - xa).norm();
        return true;
      };
      bool moved = false;
      if (every) {
        for (std::uint32_t ci = first; ci < last; ++ci) moved = push_out(ci) || moved;
        return moved;
      }
      for (; shapes != 0 && !moved; shapes &= shapes - 1) {
        const std::uint32_t ci = m_round_slots[lowest_set_bit(shapes)];
        if (!push_out(ci)) continue;
        moved = true;
        for (std::uint32_t later = ci + 1; later < last; ++later) push_out(later);
      }
      return moved;
    };
    // After a push-out, later clusters' boxes and filters read the edge's particles where they are
    // now, and this cluster's later edges on them test every candidate.
    std::uint32_t moves = 0;
    const auto moved = [&](std::uint32_t e) {
      ++moves;
      if (!m_wide_edges) return;
      for (const std::uint32_t p : {edges[e].a, edges[e].b}) {
        points_to_float(x + p, 1, &m_points[p]);
        for (std::uint32_t i = m_particle_edge_begin[p]; filtered && i < m_particle_edge_begin[p + 1]; ++i) {
          const std::uint32_t later = m_particle_edges[i];
          if (later > e && later < edge_end) m_retest[(later - edge_begin) / 64] |= std::uint64_t(1) << ((later - edge_begin) % 64);
        }
      }
    };
    if (!filtered) {
      for (std::uint32_t e = edge_begin; e < edge_end; ++e)
        if (collide_edge(e, true, 0)) moved(e);
    } else {
      // The kept edges and the retests, merged in the edges' order (offsets in the cluster).
      const std::uint32_t count = edge_end - edge_begin, words = (count + 63) / 64;
      const auto next_retest = [&](std::uint32_t from) {
        std::uint32_t w = from / 64;
        if (w >= words) return count;
        std::uint64_t bits = m_retest[w] & (~std::uint64_t{0} << (from % 64));
        while (bits == 0) {
          if (++w == words) return count;
          bits = m_retest[w];
        }
        return static_cast<std::uint32_t>(w * 64 + lowest_set_bit(bits));
      };
      std::size_t next_kept = 0;
      for (std::uint32_t from = 0;;) {
        const std::uint32_t ek = next_kept < kept ? m_kept_edges[next_kept] : count, er = next_retest(from);
        const std::uint32_t e = std::min(ek, er);
        if (e >= count) break;
        const std::uint64_t shapes = ek == e ? m_kept_shapes[next_kept++] : 0;
        from = e + 1;
        if (collide_edge(edge_begin + e, er == e, shapes)) moved(edge_begin + e);
      }
    }
    m_edge_moves[c] = moves;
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
  bool failed = false;
  std::fill(contact_normals.begin(), contact_normals.end(), Vec3::Zero());
  const std::size_t nc = m_cluster_boxes.size();
  for (std::size_t c = 0; c < nc; ++c) {
    const std::uint32_t first = m_candidate_begin[c], last = m_candidate_begin[c + 1];
    if (first == last) continue;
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
          if ((x1 - s.centre).squaredNorm() > reach * reach) continue;
        }
        // The same against a round shape's axis inflated by its larger radius (a long capsule's
        // bounding sphere is loose), with a 10 ppm spare so that what it skips is surely beyond the
        // thickness: the same contacts, without the closest point.
        if (s.round) {
          const Real reach = (s.round_radius + thickness + (swept ? travel + s.motion : Real(0))) * Real(1.00001);
          if (axis_distance2(s, x1) > reach * reach) continue;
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
        x1 = respond_to_contact(x[p], v[p], x0, x1, target, n, surface_motion, held.depth[p], mu_s, mu_k, inv_h);
      }
    }
  }
  if (edges) collide_edges(net, x, v, inv_h, thickness, stats);
  if (failed) warnings |= kWarnCollisionBackend;
  std::uint32_t active = 0;
  for (std::uint8_t a : m_active) active += a;
  stats.proxies_active = std::max(stats.proxies_active, active);
}

}  // namespace clothsim::detail
