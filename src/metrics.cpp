// SPDX-License-Identifier: MIT
#include "clothsim/metrics.h"

#include <cmath>
#include <cstring>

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

Real max_penetration(const Garment& garment) {
  const GarmentAsset& asset = garment.asset();
  const SpringNetwork& net = asset.network;
  const Span<const Vec3> x = garment.positions();
  const Span<const Transform> placement = garment.proxy_transforms();
  Real deepest = 0;
  for (std::size_t i = 0; i < asset.proxies.size(); ++i) {
    const ColliderShape& shape = asset.proxies[i].shape;
    const PlacedShape placed = place_shape(shape, placement[i]);
    for (std::uint32_t p = 0; p < net.dynamic_count; ++p) {
      const Vec3& q = x[net.particle_vertex[p]];
      Real d = 0;
      if (shape.closed_form()) {
        d = distance_to(placed, q).distance;
      } else if (const Result<SurfaceDistance> r = signed_distance(shape, placement[i], q); r) {
        d = r->distance;
      }
      deepest = std::max(deepest, -d);
    }
  }
  return deepest;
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
