// SPDX-License-Identifier: MIT
#include "clothsim/detail/render_keep_out.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>
#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "clothsim/garment.h"
#include "clothsim/render_mesh.h"
#include "detail/bits.h"
#include "detail/grouping.h"
#include "detail/median_split_tree.h"

namespace clothsim::detail {

RenderKeepOut::RenderKeepOut(const GarmentAsset& asset, Span<const EmbeddedPoint> points) {
  const TriangleMesh& sim = asset.mesh;
  const std::size_t nt = sim.triangles.size();
  // Only triangles with a loose corner: a tight region's vertices follow the skin, as its
  // simulated vertices do, and may be inside a proxy (an approximation of that skin).
  const SpringNetwork& net = asset.network;
  std::vector<std::uint32_t> kept;
  std::vector<Vec3> centre;
  for (std::size_t t = 0; t < nt; ++t) {
    const Triangle& tri = sim.triangles[t];
    if (!net.is_dynamic_vertex(tri.v[0]) && !net.is_dynamic_vertex(tri.v[1]) && !net.is_dynamic_vertex(tri.v[2])) continue;
    kept.push_back(static_cast<std::uint32_t>(t));
    centre.push_back((sim.positions[tri.v[0]] + sim.positions[tri.v[1]] + sim.positions[tri.v[2]]) / Real(3));
  }
  struct Node {
    std::uint32_t first = 0, count = 0, right = 0;
  };
  std::vector<Node> nodes;
  build_median_split_tree(centre, kChunkTriangles, m_chunk_triangles, nodes, [](Node&, std::uint32_t, std::uint32_t) {});
  for (const Node& node : nodes)
    if (node.count > 0) m_chunk_begin.push_back(node.first);  // the leaves
  std::sort(m_chunk_begin.begin(), m_chunk_begin.end());
  for (std::uint32_t& t : m_chunk_triangles) t = kept[t];
  m_chunk_begin.push_back(static_cast<std::uint32_t>(kept.size()));
  m_chunk_boxes.resize(m_chunk_begin.size() - 1);
  m_chunk_vertex_begin.assign(1, 0);
  m_chunk_corners.resize(3 * m_chunk_triangles.size());
  for (std::size_t chunk = 0; chunk + 1 < m_chunk_begin.size(); ++chunk) {  // each chunk's vertices, once
    const std::size_t first = m_chunk_vertices.size();
    for (std::uint32_t slot = m_chunk_begin[chunk]; slot < m_chunk_begin[chunk + 1]; ++slot)
      for (int c = 0; c < 3; ++c) {
        const std::uint32_t v = sim.triangles[m_chunk_triangles[slot]].v[c];
        const auto at = std::find(m_chunk_vertices.begin() + std::ptrdiff_t(first), m_chunk_vertices.end(), v);
        m_chunk_corners[3 * slot + std::size_t(c)] = static_cast<std::uint8_t>(at - m_chunk_vertices.begin() - std::ptrdiff_t(first));
        if (at == m_chunk_vertices.end()) m_chunk_vertices.push_back(v);
      }
    m_chunk_vertex_begin.push_back(static_cast<std::uint32_t>(m_chunk_vertices.size()));
  }
  m_chunk_spheres.resize(m_chunk_boxes.size());
  m_chunk_lane_begin.assign(1, 0);
  for (std::size_t chunk = 0; chunk + 1 < m_chunk_vertex_begin.size(); ++chunk) {
    const std::uint32_t count = m_chunk_vertex_begin[chunk + 1] - m_chunk_vertex_begin[chunk];
    m_chunk_lane_begin.push_back(m_chunk_lane_begin.back() + (count + 3) / 4 * 4);
  }
  m_lanes.resize(3 * std::size_t(m_chunk_lane_begin.back()));
  Groups drawn = group_by_key(points.size(), nt, [&](std::size_t v, auto emit) {
    emit(points[v].triangle, static_cast<std::uint32_t>(v));
  });
  m_drawn_begin = std::move(drawn.begin);
  m_drawn = std::move(drawn.values);
  m_triangle_lift.assign(nt, 0);
  for (const EmbeddedPoint& e : points) {
    assert(e.corner[0] == sim.triangles[e.triangle].v[0] && e.corner[2] == sim.triangles[e.triangle].v[2]);
    m_triangle_lift[e.triangle] = std::max(m_triangle_lift[e.triangle], std::abs(e.offset));
  }
  m_triangle_reach.resize(nt);
  for (std::size_t t = 0; t < nt; ++t) {
    const Triangle& tri = sim.triangles[t];
    Real edge = 0;
    for (int k = 0; k < 3; ++k) edge = std::max(edge, (sim.positions[tri.v[(k + 1) % 3]] - sim.positions[tri.v[k]]).norm());
    m_triangle_reach[t] = m_triangle_lift[t] + edge;
  }
  m_edges2.resize(3 * nt);
  m_ask_base.assign(m_chunk_triangles.size() + 4, 0);  // padded for four-lane loads
  m_ask_per_radius.assign(m_chunk_triangles.size() + 4, 0);
  m_kept.resize(std::min<std::size_t>(64, asset.proxies.size()));
  m_near_slot.assign(nt, -1);
  m_near.reserve(nt);
}

// The clearance of `width` (a multiple of 4) points given as x, y, z rows: apply's, four at a time.
void RenderKeepOut::round_clearances(const KeepOutProxy& k, const Real* lanes, std::uint32_t width, Real* out) {
#if defined(__SSE2__)
  const __m128 sx = _mm_set1_ps(k.start.x()), sy = _mm_set1_ps(k.start.y()), sz = _mm_set1_ps(k.start.z());
  const __m128 ax = _mm_set1_ps(k.axis.x()), ay = _mm_set1_ps(k.axis.y()), az = _mm_set1_ps(k.axis.z());
  const __m128 r0 = _mm_set1_ps(k.start_radius), dr = _mm_set1_ps(k.radius_change), inv = _mm_set1_ps(k.inv_taper2);
  const __m128 b = _mm_set1_ps(k.start_radius * k.radius_change), zero = _mm_setzero_ps(), one = _mm_set1_ps(1);
  for (std::uint32_t j = 0; j < width; j += 4) {
    const __m128 dx = _mm_sub_ps(_mm_loadu_ps(lanes + j), sx), dy = _mm_sub_ps(_mm_loadu_ps(lanes + width + j), sy),
                 dz = _mm_sub_ps(_mm_loadu_ps(lanes + 2 * width + j), sz);
    const __m128 along = _mm_add_ps(_mm_add_ps(_mm_mul_ps(dx, ax), _mm_mul_ps(dy, ay)), _mm_mul_ps(dz, az));
    const __m128 tau = _mm_min_ps(_mm_max_ps(_mm_mul_ps(_mm_add_ps(along, b), inv), zero), one);
    const __m128 ex = _mm_sub_ps(dx, _mm_mul_ps(tau, ax)), ey = _mm_sub_ps(dy, _mm_mul_ps(tau, ay)), ez = _mm_sub_ps(dz, _mm_mul_ps(tau, az));
    const __m128 rho = _mm_add_ps(r0, _mm_mul_ps(tau, dr));
    const __m128 e2 = _mm_add_ps(_mm_add_ps(_mm_mul_ps(ex, ex), _mm_mul_ps(ey, ey)), _mm_mul_ps(ez, ez));
    _mm_storeu_ps(out + j, _mm_sub_ps(e2, _mm_mul_ps(rho, rho)));
  }
#else
  for (std::uint32_t j = 0; j < width; ++j) out[j] = round_clearance(k, Vec3(lanes[j], lanes[width + j], lanes[2 * width + j]), 0);
#endif
}

// Min over τ of |p − c(τ)|² − (ρ(τ) + grow)², < 0 inside the round proxy grown by `grow`, without
// a square root.
Real RenderKeepOut::round_clearance(const KeepOutProxy& k, const Vec3& p, Real grow) {
  const Vec3 d = p - k.start;
  const Real r0 = k.start_radius + grow;
  const Real tau = std::clamp((d.dot(k.axis) + r0 * k.radius_change) * k.inv_taper2, Real(0), Real(1));
  const Real rho = r0 + tau * k.radius_change;
  return (d - tau * k.axis).squaredNorm() - rho * rho;
}

void RenderKeepOut::apply(const Garment& garment, bool flat, Span<const EmbeddedPoint> points, Span<Vec3> positions) {
  const std::vector<ColliderProxy>& proxies = garment.asset().proxies;
  const Span<const Transform> placement = garment.proxy_transforms();
  const Span<const Vec3> x = garment.positions();
  const std::vector<Triangle>& triangles = garment.asset().mesh.triangles;
  // Which drawn vertices a proxy can reach, mostly without testing them. On a flat triangle a
  // drawn vertex is p = Σ wᵢxᵢ lifted by its |offset| b along a unit normal, and for any point c,
  // |p − c|² = Σ wᵢ|xᵢ − c|² − Σᵢ<ⱼ wᵢwⱼ|xᵢ − xⱼ|² >= min |xᵢ − c|² − f·l², with f = Σᵢ<ⱼ wᵢwⱼ
  // (<= 1/3, its spread) and l the triangle's longest edge now: a chord dips into a ball by its
  // sagitta, not by its length. A round proxy is the union of balls B(c(τ), ρ(τ)) along its axis
  // (a tapered capsule's radius linear in τ, <= R), so with each corner's clearance
  // min over τ of |xᵢ − c(τ)|² − ρ(τ)² (a convex quadratic in τ), p + lift is outside when the
  // least clearance >= f·l² + b(2R + b). A plane: least signed distance >= b (it is affine).
  // Another shape: p is within √f·l of a corner (the same identity with c = p), so >= √f·l + b.
  // A triangle is tested with f = 1/3 and its largest b; then a drawn vertex of a triangle that
  // fails, with its own weights and b: the same identity over the corners' clearances vᵢ gives
  // Σ wᵢvᵢ − Σᵢ<ⱼ wᵢwⱼ|xᵢ − xⱼ|² >= b(2R + b) (a plane: Σ wᵢvᵢ >= b). Curved patches bulge beyond their triangle and a learned detail moves a
  // drawn vertex by up to its triangle's longest rest edge: for those, within l + |offset| + that
  // edge of a corner, and no test per drawn vertex.
  constexpr Real kSpare = Real(1e-5);  // 10 µm for rounding
  const auto longest2 = [&](std::uint32_t t) {  // the triangle's longest edge now, squared
    const Real* e = &m_edges2[3 * std::size_t(t)];
    return std::max({e[0], e[1], e[2]});
  };
  const auto reach = [&](std::uint32_t t) { return m_triangle_reach[t] + std::sqrt(longest2(t)) + kSpare; };  // not flat
  for (std::size_t slot = 0; slot < m_chunk_triangles.size(); ++slot) {
    const std::uint32_t t = m_chunk_triangles[slot];
    const Vec3 &a = x[triangles[t].v[0]], &b = x[triangles[t].v[1]], &c = x[triangles[t].v[2]];
    Real* e = &m_edges2[3 * std::size_t(t)];
    e[0] = (b - a).squaredNorm(), e[1] = (c - b).squaredNorm(), e[2] = (a - c).squaredNorm();
    // A round proxy asks l²/3 + b(2R + b) (flat) or d(2R + d) (not flat): a base and a part per R.
    const Real lift = flat ? m_triangle_lift[t] + kSpare : reach(t);
    m_ask_base[slot] = flat ? longest2(t) / 3 + lift * lift : lift * lift;
    m_ask_per_radius[slot] = 2 * lift;
  }
  Aabb garment_box;
  for (std::size_t chunk = 0; chunk + 1 < m_chunk_begin.size(); ++chunk) {
    Aabb box;
    const std::uint32_t first = m_chunk_vertex_begin[chunk], count = m_chunk_vertex_begin[chunk + 1] - first;
    Real* lanes = &m_lanes[3 * std::size_t(m_chunk_lane_begin[chunk])];
    const std::uint32_t width = m_chunk_lane_begin[chunk + 1] - m_chunk_lane_begin[chunk];
    for (std::uint32_t j = 0; j < width; ++j) {  // the chunk's vertices as x, y, z rows, the last repeated to fill four lanes
      const Vec3& v = x[m_chunk_vertices[first + std::min(j, count - 1)]];
      box.grow(v);
      lanes[j] = v.x(), lanes[width + j] = v.y(), lanes[2 * width + j] = v.z();
    }
    Real grow = 0;  // flat: the drawn vertices are in the corners' hull, lifted
    for (std::uint32_t slot = m_chunk_begin[chunk]; slot < m_chunk_begin[chunk + 1]; ++slot) {
      const std::uint32_t t = m_chunk_triangles[slot];
      grow = std::max(grow, flat ? m_triangle_lift[t] + kSpare : reach(t));
    }
    box.min.array() -= grow;
    box.max.array() += grow;
    m_chunk_boxes[chunk] = box;
    m_chunk_spheres[chunk] = {box.center(), Real(0.5) * box.extent().norm()};
    garment_box.grow(box);
  }
  // Round: round_clearance (< 0 inside the proxy grown by `grow`). Else the signed distance.
  const auto clearance = [](const KeepOutProxy& k, const Vec3& p, Real grow = 0) -> Real {
    return k.round ? round_clearance(k, p, grow) : distance_to(k.placed, p).distance - grow;
  };
  // What a triangle's least corner clearance must be for none of its drawn vertices to be inside
  // a plane or another shape (a round one: m_ask_base and m_ask_per_radius).
  const auto asked_of_triangle = [&](const KeepOutProxy& k, std::uint32_t t) {
    if (!flat) return reach(t);
    const Real b = m_triangle_lift[t] + kSpare;  // the spread at its most, 1/3
    return k.plane ? b : std::sqrt(longest2(t) / 3) + b;
  };
  // The two deepest of `mask`'s proxies q is in (depth 0: none).
  struct Deepest {
    Real depth[2] = {0, 0};
    Vec3 normal[2] = {Vec3::Zero(), Vec3::Zero()};
    std::size_t proxy = 0;  ///< The deepest.
  };
  const auto deepest = [&](const Vec3& q, std::uint64_t mask, Deepest& in) {
    for (; mask != 0; mask &= mask - 1) {
      const std::size_t j = lowest_set_bit(mask);
      const KeepOutProxy& k = m_kept[j];
      if (k.round && clearance(k, q) >= 0) continue;  // outside: no need of the surface's closest point
      const SurfaceDistance d = distance_to(k.placed, q);
      if (-d.distance > in.depth[0]) {
        in.depth[1] = in.depth[0], in.normal[1] = in.normal[0];
        in.depth[0] = -d.distance, in.normal[0] = d.normal, in.proxy = j;
      } else if (-d.distance > in.depth[1]) {
        in.depth[1] = -d.distance, in.normal[1] = d.normal;
      }
    }
    return in.depth[0] > 0;
  };
  const auto depth_at = [&](const Vec3& q, std::uint64_t mask) {
    Deepest in;
    deepest(q, mask, in);
    return in.depth[0];
  };
  // Proxies in groups of 64, a bit each: the closed-form ones whose box meets the garment's; per
  // proxy the chunks whose box it meets and their triangles not clear of it; then the drawn
  // vertices of those triangles, each against the proxies it is not clear of.
  for (std::size_t group = 0; group < proxies.size(); group += 64) {
    const std::size_t end = std::min(proxies.size(), group + 64);
    m_near.clear();
    for (std::size_t i = group; i < end; ++i) {
      if (!proxies[i].shape.closed_form()) continue;
      KeepOutProxy& k = m_kept[i - group];
      const PlacedShape& p = k.placed = place_shape(proxies[i].shape, placement[i]);
      k.plane = p.type == ShapeType::kPlane;
      k.round = p.type == ShapeType::kSphere || p.type == ShapeType::kCapsule || p.type == ShapeType::kTaperedCapsule;
      const Real top_radius = p.type == ShapeType::kSphere ? p.radius : p.radius_top;
      if (k.plane) {
        k.box.min.setConstant(-std::numeric_limits<Real>::infinity());
        k.box.max.setConstant(std::numeric_limits<Real>::infinity());
      } else {
        const Real side = std::max(p.radius, top_radius);
        k.box.min = p.bottom.cwiseMin(p.top).array() - side;
        k.box.max = p.bottom.cwiseMax(p.top).array() + side;
      }
      if (!k.box.overlaps(garment_box)) continue;
      if (k.round) {  // one ball: a sphere, or a tapered capsule whose larger end holds the other
        const bool one_ball = p.type == ShapeType::kSphere || (p.type == ShapeType::kTaperedCapsule && p.tapered.one_sphere);
        const bool top = one_ball && top_radius > p.radius;
        k.start = top ? p.top : p.bottom;
        k.start_radius = top ? top_radius : p.radius;
        k.axis = one_ball ? Vec3::Zero() : Vec3(p.top - p.bottom);
        k.radius_change = one_ball ? Real(0) : top_radius - p.radius;
        k.largest_radius = std::max(p.radius, top_radius);
        k.inv_taper2 = one_ball ? Real(0) : 1 / (k.axis.squaredNorm() - k.radius_change * k.radius_change);
      }
      const std::uint8_t bit = static_cast<std::uint8_t>(i - group);
      for (std::size_t chunk = 0; chunk + 1 < m_chunk_begin.size(); ++chunk) {
        if (!k.box.overlaps(m_chunk_boxes[chunk])) continue;
        if (clearance(k, m_chunk_spheres[chunk].centre, m_chunk_spheres[chunk].radius) >= 0) continue;  // clear of the whole chunk
        alignas(16) Real corner[kChunkCorners + 3];
        const std::uint32_t first = m_chunk_vertex_begin[chunk];
        if (k.round)
          round_clearances(k, &m_lanes[3 * std::size_t(m_chunk_lane_begin[chunk])], m_chunk_lane_begin[chunk + 1] - m_chunk_lane_begin[chunk], corner);
        else
          for (std::uint32_t j = first; j < m_chunk_vertex_begin[chunk + 1]; ++j) corner[j - first] = clearance(k, x[m_chunk_vertices[j]]);
        // The chunk's triangles whose least corner clearance is below what they are asked (bit j: slot begin + j).
        const std::uint32_t begin = m_chunk_begin[chunk], count = m_chunk_begin[chunk + 1] - begin;
        alignas(16) Real least[kChunkTriangles];
        for (std::uint32_t j = 0; j < count; ++j) {
          const std::uint8_t* c = &m_chunk_corners[3 * std::size_t(begin + j)];
          least[j] = std::min({corner[c[0]], corner[c[1]], corner[c[2]]});
        }
        for (std::uint32_t j = count; j % 4 != 0; ++j) least[j] = std::numeric_limits<Real>::infinity();
        std::uint32_t near_mask = 0;
        if (k.round) {
#if defined(__SSE2__)
          const __m128 radius = _mm_set1_ps(k.largest_radius);
          for (std::uint32_t j = 0; j < count; j += 4) {  // the ask arrays are padded by 4
            const __m128 ask = _mm_add_ps(_mm_loadu_ps(&m_ask_base[begin + j]), _mm_mul_ps(_mm_loadu_ps(&m_ask_per_radius[begin + j]), radius));
            near_mask |= std::uint32_t(_mm_movemask_ps(_mm_cmplt_ps(_mm_load_ps(least + j), ask))) << j;
          }
          near_mask &= (std::uint32_t(1) << count) - 1;
#else
          for (std::uint32_t j = 0; j < count; ++j)
            if (least[j] < m_ask_base[begin + j] + m_ask_per_radius[begin + j] * k.largest_radius) near_mask |= std::uint32_t(1) << j;
#endif
        } else {
          for (std::uint32_t j = 0; j < count; ++j)
            if (least[j] < asked_of_triangle(k, m_chunk_triangles[begin + j])) near_mask |= std::uint32_t(1) << j;
        }
        for (; near_mask != 0; near_mask &= near_mask - 1) {
          const std::uint32_t slot = begin + static_cast<std::uint32_t>(lowest_set_bit(near_mask));
          const std::uint8_t* c = &m_chunk_corners[3 * std::size_t(slot)];
          const std::uint32_t t = m_chunk_triangles[slot];
          if (m_near_slot[t] < 0) m_near_slot[t] = static_cast<std::int32_t>(m_near.size()), m_near.push_back({t});
          NearTriangle& near = m_near[std::size_t(m_near_slot[t])];
          near.proxies |= std::uint64_t(1) << bit;
          if (near.count < 4) {
            near.proxy[near.count] = bit;
            for (int j = 0; j < 3; ++j) near.clearance[near.count][j] = corner[c[j]];
            ++near.count;
          }
        }
      }
    }
    for (const NearTriangle& near : m_near) {
      const std::uint32_t t = near.triangle;
      m_near_slot[t] = -1;
      Vec3 corner;     // the fallback's: the triangle's corner least deep in its proxies,
      Real least = -1;  // and how deep (-1: not found yet)
      for (std::uint32_t i = m_drawn_begin[t]; i < m_drawn_begin[t + 1]; ++i) {
        std::uint64_t tested = near.proxies;
        if (flat) {
          const EmbeddedPoint& drawn = points[m_drawn[i]];
          const Real* w = drawn.weight;
          const Real* e = &m_edges2[3 * std::size_t(t)];
          const Real spread = w[0] * w[1] * e[0] + w[1] * w[2] * e[1] + w[2] * w[0] * e[2];  // Σᵢ<ⱼ wᵢwⱼ|xᵢ − xⱼ|²
          const Real b = std::abs(drawn.offset) + kSpare;
          for (int s = 0; s < near.count; ++s) {
            const KeepOutProxy& k = m_kept[near.proxy[s]];
            const Real* v = near.clearance[s];
            const bool clear = k.round   ? w[0] * v[0] + w[1] * v[1] + w[2] * v[2] - spread >= b * (2 * k.largest_radius + b)
                               : k.plane ? w[0] * v[0] + w[1] * v[1] + w[2] * v[2] >= b
                                         : std::min({v[0], v[1], v[2]}) >= std::sqrt(spread) + b;
            if (clear) tested &= ~(std::uint64_t(1) << near.proxy[s]);
          }
        }
        Vec3& p = positions[m_drawn[i]];
        // Out of the deepest proxy it is in, or where two overlap at a crease (normals less than
        // 90° apart) out of both at once: pushed out of one alone it lands in the other, and back,
        // converging slowly (16 such passes left the poncho's drawn vertices 3.5 mm in). Again,
        // against the triangle's other proxies, while it moves.
        bool inside = false;
        for (int pass = 0; tested != 0 && pass < 4; ++pass) {
          Deepest in;
          if (!(inside = deepest(p, tested, in))) break;
          Vec3 step = in.depth[0] * in.normal[0];
          tested = near.proxies & ~(std::uint64_t(1) << in.proxy);  // on its surface now
          const Real c = in.normal[0].dot(in.normal[1]), det = 1 - c * c;
          if (in.depth[1] > 0 && c <= 0) break;  // squeezed between them: pushing out of one pushes into the other
          if (in.depth[1] > 0 && det > Real(1e-3)) {  // a crease: the least move with nᵢ·step = depthᵢ for both
            const Real a0 = (in.depth[0] - c * in.depth[1]) / det, a1 = (in.depth[1] - c * in.depth[0]) / det;
            if (a0 > 0 && a1 > 0) step = a0 * in.normal[0] + a1 * in.normal[1], tested = near.proxies;  // else out of the deeper is out of both
          }
          p += step;
        }
        if (inside && depth_at(p, near.proxies) > 0) {
          // Still in: squeezed where two proxies' normals oppose (pushed out of one, into the
          // other), whose way out is along them, not across. Back towards the triangle's corner least deep in them (the simulation keeps
          // corners out), as far as brings it no deeper than that corner (bisection).
          if (least < 0) {  // once per triangle
            corner = x[triangles[t].v[0]];
            least = depth_at(corner, near.proxies);
            for (int k = 1; k < 3 && least > 0; ++k)
              if (const Real d = depth_at(x[triangles[t].v[k]], near.proxies); d < least) least = d, corner = x[triangles[t].v[k]];
          }
          Real towards = 0, out = 1;  // fractions of the way from p to the corner
          for (int halving = 0; halving < 6; ++halving) {
            const Real mid = Real(0.5) * (towards + out);
            (depth_at(p + mid * (corner - p), near.proxies) > least ? towards : out) = mid;
          }
          p += out * (corner - p);
        }
      }
    }
  }
}

}  // namespace clothsim::detail
