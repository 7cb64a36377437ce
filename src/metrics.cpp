// SPDX-License-Identifier: MIT
#include "clothsim/metrics.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <tuple>
#include <vector>

#include "clothsim/spatial_index.h"
#include "clothsim/winding_number.h"
#include "detail/mesh_boundary.h"

namespace clothsim {

StrainStats structural_strain(const GarmentAsset& asset, Span<const Vec3> positions) {
  StrainStats out;
  const SpringNetwork& net = asset.network;
  if (net.structural.empty() || positions.size() != asset.vertex_count()) return out;
  double sum = 0;
  std::size_t count = 0;
  for (const Spring& s : net.structural) {
    if (!(s.rest_length > 0)) continue;
    const Vec3& a = positions[net.particle_vertex[s.a]];
    const Vec3& b = positions[net.particle_vertex[s.b]];
    const Real strain = std::abs((a - b).norm() / s.rest_length - 1);
    if (!std::isfinite(strain)) return {std::numeric_limits<Real>::quiet_NaN(), std::numeric_limits<Real>::quiet_NaN()};
    out.max = std::max(out.max, strain);
    sum += strain;
    ++count;
  }
  out.mean = count > 0 ? static_cast<Real>(sum / double(count)) : Real(0);
  return out;
}

namespace {

// Each of `count` points (point(i)) inside the garment's proxies at its last step, by its depth:
// found(i, depth) for every proxy it is inside.
template <class Point, class Found>
void depths_in_proxies(const Garment& garment, std::size_t count, Point point, Found found) {
  const GarmentAsset& asset = garment.asset();
  const Span<const Transform> placement = garment.proxy_transforms();
  for (std::size_t i = 0; i < asset.proxies.size(); ++i) {
    const ColliderShape& shape = asset.proxies[i].shape;
    const PlacedShape placed = place_shape(shape, placement[i]);
    // Only points inside count: a round shape's query runs only for points in its bounding sphere.
    const Vec3 centre = detail::bounding_centre(placed);
    const Real bound = detail::bounding_radius(placed);
    for (std::size_t k = 0; k < count; ++k) {
      const Vec3& q = point(k);
      if ((q - centre).squaredNorm() > bound * bound) continue;
      Real d = 0;
      if (shape.closed_form()) {
        d = distance_to(placed, q).distance;
      } else if (const Result<SurfaceDistance> r = signed_distance(shape, placement[i], q); r) {
        d = r->distance;
      }
      if (d < 0) found(k, -d);
    }
  }
}

// The deepest of them.
template <class Point>
Real deepest_in_proxies(const Garment& garment, std::size_t count, Point point) {
  Real deepest = 0;
  depths_in_proxies(garment, count, point, [&](std::size_t, Real depth) { deepest = std::max(deepest, depth); });
  return deepest;
}

}  // namespace

Real max_penetration(const Garment& garment) {
  const SpringNetwork& net = garment.asset().network;
  const Span<const Vec3> x = garment.positions();
  return deepest_in_proxies(garment, net.dynamic_count, [&](std::size_t p) -> const Vec3& { return x[net.particle_vertex[p]]; });
}

Real max_penetration(const Garment& garment, Span<const Vec3> points) {
  return deepest_in_proxies(garment, points.size(), [&](std::size_t k) -> const Vec3& { return points[k]; });
}

void penetration_depths(const Garment& garment, Span<const Vec3> points, Span<Real> depths) {
  if (depths.size() != points.size()) return;
  std::fill(depths.begin(), depths.end(), Real(0));
  depths_in_proxies(garment, points.size(), [&](std::size_t k) -> const Vec3& { return points[k]; },
                    [&](std::size_t k, Real depth) { depths[k] = std::max(depths[k], depth); });
}

Real rms_velocity(const Garment& garment) {
  const SpringNetwork& net = garment.asset().network;
  const Span<const Vec3> v = garment.velocities();
  if (net.dynamic_count == 0) return 0;
  double sum = 0;
  for (std::uint32_t p = 0; p < net.dynamic_count; ++p) sum += v[net.particle_vertex[p]].squaredNorm();
  return static_cast<Real>(std::sqrt(sum / double(net.dynamic_count)));
}

double mechanical_energy(const Garment& garment) {
  const GarmentAsset& asset = garment.asset();
  const SpringNetwork& net = asset.network;
  const Span<const Vec3> x = garment.positions();
  const Span<const Vec3> v = garment.velocities();
  const Vec3 g = garment.settings().gravity;
  const Real scale = garment.settings().stiffness_scale;
  double e = 0;
  for (std::uint32_t p = 0; p < net.dynamic_count; ++p) {
    const std::uint32_t vtx = net.particle_vertex[p];
    e += 0.5 * double(net.mass[p]) * double(v[vtx].squaredNorm()) - double(net.mass[p]) * double(g.dot(x[vtx]));
  }
  for (const std::vector<Spring>* springs : {&net.structural, &net.shear, &net.bend})
    for (const Spring& s : *springs) {
      const double stretch = double((x[net.particle_vertex[s.a]] - x[net.particle_vertex[s.b]]).norm()) - double(s.rest_length);
      e += 0.5 * double(s.stiffness * scale) * stretch * stretch;
    }
  return e;
}

std::uint64_t hash_positions(Span<const Vec3> positions) {
  std::uint64_t h = 1469598103934665603ull;
  for (const Vec3& p : positions)
    for (int c = 0; c < 3; ++c) {
      std::uint32_t bits;
      const float f = p[c];
      std::memcpy(&bits, &f, sizeof(bits));
      for (int b = 0; b < 4; ++b) {
        h ^= (bits >> (8 * b)) & 0xffu;
        h *= 1099511628211ull;
      }
    }
  return h;
}

}  // namespace clothsim

namespace clothsim {

namespace {

using DVec3 = Eigen::Vector3d;

// Whether segment p→q passes through the inside of triangle (a, b, c): both ends strictly on
// opposite sides of its plane and the crossing strictly inside it (signed volumes).
bool segment_crosses(const DVec3& p, const DVec3& q, const DVec3& a, const DVec3& b, const DVec3& c) {
  const auto volume = [](const DVec3& w, const DVec3& x, const DVec3& y, const DVec3& z) { return (x - w).cross(y - w).dot(z - w); };
  const double sp = volume(a, b, c, p), sq = volume(a, b, c, q);
  if (!((sp > 0 && sq < 0) || (sp < 0 && sq > 0))) return false;
  const double u = volume(p, q, a, b), v = volume(p, q, b, c), w = volume(p, q, c, a);
  return (u > 0 && v > 0 && w > 0) || (u < 0 && v < 0 && w < 0);
}

bool triangles_cross(const DVec3* s, const DVec3* t) {
  for (int k = 0; k < 3; ++k)
    if (segment_crosses(s[k], s[(k + 1) % 3], t[0], t[1], t[2]) || segment_crosses(t[k], t[(k + 1) % 3], s[0], s[1], s[2]))
      return true;
  return false;
}

bool share_vertex(const Triangle& a, const Triangle& b) {
  for (std::uint32_t i : a.v)
    for (std::uint32_t j : b.v)
      if (i == j) return true;
  return false;
}

}  // namespace

// A uniform grid of the triangles' boxes (cell = their mean size); each pair is tested in the
// one cell that holds the low corner of its boxes' overlap, so it is found once.
std::vector<std::array<std::uint32_t, 2>> self_intersecting_pairs(Span<const Vec3> positions, Span<const Triangle> triangles) {
  std::vector<std::array<std::uint32_t, 2>> pairs;
  const std::size_t n = triangles.size();
  if (n < 2) return pairs;
  std::vector<Aabb> boxes(n);
  double size = 0;
  for (std::size_t t = 0; t < n; ++t) {
    for (std::uint32_t v : triangles[t].v) {
      if (v >= positions.size() || !positions[v].allFinite()) return pairs;
      boxes[t].grow(positions[v]);
    }
    size += double(boxes[t].extent().maxCoeff()) / double(n);
  }
  if (!(size > 0)) return pairs;
  const double inv = 1 / size;
  const auto cell = [inv](Real x) { return static_cast<std::int64_t>(std::floor(double(x) * inv)); };
  struct Entry {
    std::int64_t i, j, k;
    std::uint32_t triangle;
    bool operator<(const Entry& o) const { return std::tie(i, j, k, triangle) < std::tie(o.i, o.j, o.k, o.triangle); }
  };
  std::vector<Entry> entries;
  for (std::size_t t = 0; t < n; ++t) {
    const Aabb& b = boxes[t];
    for (std::int64_t i = cell(b.min.x()); i <= cell(b.max.x()); ++i)
      for (std::int64_t j = cell(b.min.y()); j <= cell(b.max.y()); ++j)
        for (std::int64_t k = cell(b.min.z()); k <= cell(b.max.z()); ++k) entries.push_back({i, j, k, static_cast<std::uint32_t>(t)});
  }
  std::sort(entries.begin(), entries.end());
  for (std::size_t first = 0, last = 0; first < entries.size(); first = last) {
    const Entry& e = entries[first];
    for (last = first; last < entries.size() && entries[last].i == e.i && entries[last].j == e.j && entries[last].k == e.k;) ++last;
    for (std::size_t x = first; x < last; ++x)
      for (std::size_t y = x + 1; y < last; ++y) {
        const std::uint32_t a = entries[x].triangle, b = entries[y].triangle;
        if (!boxes[a].overlaps(boxes[b]) || share_vertex(triangles[a], triangles[b])) continue;
        const Vec3 low = boxes[a].min.cwiseMax(boxes[b].min);
        if (cell(low.x()) != e.i || cell(low.y()) != e.j || cell(low.z()) != e.k) continue;  // counted in another cell
        DVec3 s[3], t[3];
        for (int k = 0; k < 3; ++k) {
          s[k] = positions[triangles[a].v[k]].cast<double>();
          t[k] = positions[triangles[b].v[k]].cast<double>();
        }
        if (triangles_cross(s, t)) pairs.push_back({std::min(a, b), std::max(a, b)});
      }
  }
  return pairs;
}

std::size_t self_intersections(Span<const Vec3> positions, Span<const Triangle> triangles) {
  return self_intersecting_pairs(positions, triangles).size();
}

std::size_t self_intersections(const Garment& garment) {
  return self_intersections(garment.positions(), garment.asset().mesh.triangles);
}

Real max_body_penetration(const Garment& garment, Span<const Vec3> body_positions, Span<const Triangle> body_triangles) {
  if (body_triangles.empty()) return 0;
  const WindingNumber inside(body_positions, body_triangles);
  const TriangleBvh nearest(body_positions, body_triangles);
  const SpringNetwork& net = garment.asset().network;
  const Span<const Vec3> x = garment.positions();
  Real deepest = 0;
  for (std::uint32_t p = 0; p < net.dynamic_count; ++p) {
    const Vec3& q = x[net.particle_vertex[p]];
    if (inside.at(q) > Real(0.5)) deepest = std::max(deepest, nearest.closest_point(q).distance);
  }
  return deepest;
}

std::size_t layer_penetrations(const Garment& outer, const Garment& inner, Real thickness) {
  const GarmentAsset& a = inner.asset();
  const Span<const Vec3> x = inner.positions();
  const std::vector<Triangle> outward = detail::wound_away_from_body(a);
  if (outward.empty()) return 0;
  const std::vector<std::uint8_t> boundary = detail::boundary_bits(outward, x.size());
  const TriangleBvh nearest(x, outward);
  // The side is taken along the surface's normal at the nearest point, interpolated from its
  // corners' (each the sum of the faces' around it): at an edge of a sharp fold one face's
  // normal says "behind" for a point just outside the other.
  std::vector<Vec3> vertex_normal(x.size(), Vec3::Zero());
  for (const Triangle& t : outward) {
    const Vec3 n = (x[t.v[1]] - x[t.v[0]]).cross(x[t.v[2]] - x[t.v[0]]).normalized();
    if (!n.allFinite()) continue;
    for (std::uint32_t c : t.v) vertex_normal[c] += n;
  }
  const Vec3 shift = (inner.origin() - outer.origin()).cast<Real>();
  std::size_t count = 0;
  for (const Vec3& p : outer.positions()) {
    const Vec3 q = p - shift;  // in inner's frame
    const ClosestPoint cp = nearest.closest_point(q);
    if (!cp.found() || detail::on_boundary(boundary[cp.triangle], cp.barycentric)) continue;
    const Triangle& t = outward[cp.triangle];
    const Vec3 n = interpolate(vertex_normal, t, cp.barycentric);
    const Real length = n.norm();
    if (length > 0 && (q - cp.point).dot(n) / length < -thickness) ++count;
  }
  return count;
}

}  // namespace clothsim
