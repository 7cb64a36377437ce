// SPDX-License-Identifier: MIT
//
// Garment::debug_draw and the wire defaults of DebugRenderer's round shapes.
#include "clothsim/debug_draw.h"

#include <algorithm>
#include <array>
#include <cmath>

#include "clothsim/colliders.h"
#include "clothsim/metrics.h"
#include "simulation.h"

namespace clothsim {

namespace {

constexpr int kRingSegments = 24;

// Two unit vectors perpendicular to `axis` and to each other.
void basis(const Vec3& axis, Vec3& u, Vec3& w) {
  u = any_perpendicular(axis);
  w = axis.cross(u);
}

// An arc of `turn` (2π: a ring) around `axis` through centre + radius·u.
void arc(DebugRenderer& r, const Vec3& centre, const Vec3& u, const Vec3& w, Real radius, Real turn, DebugColor color) {
  const int segments = std::max(2, static_cast<int>(std::ceil(kRingSegments * turn / (2 * kPi))));
  Vec3 prev = centre + radius * u;
  for (int k = 1; k <= segments; ++k) {
    const Real a = turn * Real(k) / Real(segments);
    const Vec3 next = centre + radius * (std::cos(a) * u + std::sin(a) * w);
    r.draw_line(prev, next, color);
    prev = next;
  }
}

// Rings at both ends and four ribs between them (a cylinder, or a capsule's body).
void tube(DebugRenderer& r, const Vec3& bottom, const Vec3& top, Real r0, Real r1, DebugColor color, Vec3& u, Vec3& w) {
  const Vec3 d = top - bottom;
  const Vec3 axis = d.norm() > 0 ? Vec3(d.normalized()) : Vec3(Vec3::UnitY());
  basis(axis, u, w);
  arc(r, bottom, u, w, r0, 2 * kPi, color);
  arc(r, top, u, w, r1, 2 * kPi, color);
  for (const Vec3& side : {u, w, Vec3(-u), Vec3(-w)}) r.draw_line(bottom + r0 * side, top + r1 * side, color);
}

void draw_box(DebugRenderer& r, const Transform& t, const Vec3& half, DebugColor color) {
  const auto corner = [&](int i) {
    return t * Vec3((i & 1) ? half.x() : -half.x(), (i & 2) ? half.y() : -half.y(), (i & 4) ? half.z() : -half.z());
  };
  for (int i = 0; i < 8; ++i)
    for (int bit : {1, 2, 4})
      if ((i & bit) == 0) r.draw_line(corner(i), corner(i | bit), color);
}

void draw_proxy(DebugRenderer& r, const ColliderShape& shape, const Transform& t, DebugColor color) {
  const Vec3 bottom = t * Vec3(0, -shape.half_height, 0), top = t * Vec3(0, shape.half_height, 0);
  switch (shape.type) {
    case ShapeType::kSphere: r.draw_sphere(t.translation(), shape.radius, color); break;
    case ShapeType::kCapsule: r.draw_capsule(bottom, top, shape.radius, shape.radius, color); break;
    case ShapeType::kTaperedCapsule: r.draw_capsule(bottom, top, shape.radius, shape.radius_top, color); break;
    case ShapeType::kCylinder: r.draw_cylinder(bottom, top, shape.radius, color); break;
    case ShapeType::kPlane:  // a 2 m square of the plane and its outward normal
      draw_box(r, t, Vec3(1, 0, 1), color);
      r.draw_line(t.translation(), t * Vec3(0, Real(0.25), 0), color);
      break;
    case ShapeType::kBox: draw_box(r, t, shape.half_extents, color); break;
    case ShapeType::kConvex:  // each hull point as a small cross
      for (const Vec3& p : shape.points)
        for (int axis = 0; axis < 3; ++axis) {
          const Vec3 e = Real(0.01) * Vec3::Unit(axis);
          r.draw_line(t * (p - e), t * (p + e), color);
        }
      break;
  }
}

DebugColor region_color(VertexClass c) {
  switch (c) {
    case VertexClass::kTight: return debug_colors::kTight;
    case VertexClass::kControl: return debug_colors::kControl;
    case VertexClass::kLoose: break;
  }
  return debug_colors::kLoose;
}

}  // namespace

void DebugRenderer::draw_sphere(const Vec3& centre, Real radius, DebugColor color) {
  for (int axis = 0; axis < 3; ++axis) {
    Vec3 u, w;
    basis(Vec3::Unit(axis), u, w);
    arc(*this, centre, u, w, radius, 2 * kPi, color);
  }
}

void DebugRenderer::draw_capsule(const Vec3& bottom, const Vec3& top, Real radius_bottom, Real radius_top, DebugColor color) {
  Vec3 u, w;
  tube(*this, bottom, top, radius_bottom, radius_top, color, u, w);
  const Vec3 axis = u.cross(w);
  // Half rings over each cap, in two planes.
  for (const Vec3& side : {u, w}) {
    arc(*this, top, side, axis, radius_top, kPi, color);
    arc(*this, bottom, side, Vec3(-axis), radius_bottom, kPi, color);
  }
}

void DebugRenderer::draw_cylinder(const Vec3& bottom, const Vec3& top, Real radius, DebugColor color) {
  Vec3 u, w;
  tube(*this, bottom, top, radius, radius, color, u, w);
}

namespace detail {

void debug_draw(const Simulation& m, DebugRenderer& r, const DebugDrawSettings& what) {
  const GarmentAsset& asset = *m.asset;
  const SimulationState& st = m.state;
  const Span<const Vec3> x = st.initialized ? Span<const Vec3>(st.positions) : Span<const Vec3>(asset.mesh.positions);
  if (what.proxies)
    for (std::size_t i = 0; i < asset.proxies.size() && i < st.proxy_world.size(); ++i)
      draw_proxy(r, asset.proxies[i].shape, st.proxy_world[i],
                 asset.proxies[i].joint == kWorldJoint ? debug_colors::kWorldProxy : debug_colors::kProxy);
  const SpringNetwork& net = asset.network;
  if (what.springs)
    for (const Spring& s : net.structural) r.draw_line(x[net.particle_vertex[s.a]], x[net.particle_vertex[s.b]], debug_colors::kSpring);
  if (what.contacts && st.initialized)
    for (std::size_t p = 0; p < st.contact_normals.size(); ++p)
      if (st.contact_normals[p] != Vec3::Zero()) {
        const Vec3& at = x[net.particle_vertex[p]];
        r.draw_line(at, at + what.contact_length * st.contact_normals[p], debug_colors::kContact);
      }
  if (what.regions)
    for (const Triangle& t : asset.mesh.triangles) {
      const VertexClass c = std::max({asset.regions.vertex_class[t.v[0]], asset.regions.vertex_class[t.v[1]],
                                      asset.regions.vertex_class[t.v[2]]});  // kTight < kControl < kLoose
      r.draw_triangle(x[t.v[0]], x[t.v[1]], x[t.v[2]], region_color(c));
    }
  if (what.self_intersections)
    for (const std::array<std::uint32_t, 2>& pair : self_intersecting_pairs(x, asset.mesh.triangles))
      for (std::uint32_t t : pair) {
        const Triangle& tri = asset.mesh.triangles[t];
        for (int k = 0; k < 3; ++k) r.draw_line(x[tri.v[k]], x[tri.v[(k + 1) % 3]], debug_colors::kSelfIntersection);
      }
}

}  // namespace detail

}  // namespace clothsim
