// SPDX-License-Identifier: MIT
//
// The spring network of a garment's loose regions: flat arrays of small POD constraints per kind
// (Jolt-style), over a compact particle index space in which the dynamic particles come first
// and the kinematic ones (control points, pins) after them.
#pragma once

#include <cstdint>
#include <limits>
#include <vector>

#include "clothsim/mesh.h"
#include "clothsim/regions.h"
#include "clothsim/result.h"

namespace clothsim {

/// Hooke spring between particles a and b.
struct Spring {
  std::uint32_t a, b;
  Real rest_length;  ///< m
  Real stiffness;    ///< N/m
};

/// Long-range attachment (Kim, Chentanez, Müller 2012): `particle` may not be farther than
/// `max_length` from `anchor` (a kinematic particle). Stops super-elastic stretch.
struct Tether {
  std::uint32_t particle, anchor;
  Real max_length;
};

/// Dihedral-angle bending across the edge (a, b) with wings c and d.
struct DihedralBend {
  std::uint32_t a, b, c, d;
  Real rest_angle;  ///< radians, 0 = flat
  Real stiffness;   ///< N·m/rad
};

enum class BendModel {
  kNone,
  kDistance,  ///< Springs between the opposite vertices of two triangles sharing an edge.
  kDihedral,  ///< Dihedral-angle constraint (projected by XPBD/Verlet, explicit force elsewhere).
};

struct SpringNetworkSettings {
  Real density = Real(0.2);  ///< kg/m² (cotton ≈ 0.1–0.3); mass = density × area share.
  /// kg; when > 0 the mass is spread evenly over the dynamic particles instead (benchmark scenes).
  Real total_mass = 0;
  std::vector<Real> vertex_mass_scale;  ///< Optional per garment vertex multiplier (empty = 1).
  Real structural_stiffness = Real(1e4);  ///< N/m, structural springs (the mesh's edges).
  Real shear_stiffness = Real(1e3);       ///< N/m, quad diagonals.
  Real bend_stiffness = Real(10);         ///< N/m, distance bending springs (BendModel::kDistance).
  Real dihedral_stiffness = Real(10);     ///< N·m/rad, dihedral bending (BendModel::kDihedral).
  std::vector<Real> vertex_stiffness_scale;  ///< Optional per garment vertex multiplier (mean of the endpoints).
  BendModel bend = BendModel::kDistance;
  bool tethers = true;
  /// Tether length = (1 + tether_slack) × geodesic rest distance to the anchor.
  Real tether_slack = 0;
  /// Dynamic particles are ordered in spatial clusters of at most this many (cache locality and
  /// the collision broadphase).
  int cluster_size = 64;
  /// XPBD's constraint pass in this many parts (1–64) that threads project at once
  /// (Garment::step with a JobSystem), each of them at least 2048 dynamic particles (fewer
  /// parts on a smaller garment). 1 keeps the pass whole. The constraints between parts are
  /// projected after them, and those seams converge more slowly: on s1-flag-128 at 4 substeps,
  /// 4 parts give 2.2× the max strain of 1 (docs/performance.md). Any thread count gives the
  /// same bits for a given count of parts.
  int solver_parts = 1;
};

struct SpringNetwork {
  std::uint32_t dynamic_count = 0;              ///< Particles [0, dynamic_count) have inverse mass > 0.
  std::vector<std::uint32_t> particle_vertex;   ///< Particle → garment vertex.
  std::vector<std::int32_t> vertex_particle;    ///< Garment vertex → particle, or -1 (tight).
  std::vector<Vec3> rest_positions;             ///< Per particle.
  std::vector<Real> mass;                       ///< kg per particle (kinematic ones keep their share).
  std::vector<Real> inv_mass;                   ///< 0 for kinematic particles.
  std::vector<Spring> structural, shear, bend;
  std::vector<Tether> tethers;
  std::vector<DihedralBend> dihedral;
  std::vector<Triangle> triangles;              ///< Loose triangles in particle indices (wind, strain).
  std::uint32_t solver_parts = 1;               ///< SpringNetworkSettings::solver_parts, as asked.
  /// Cluster c holds dynamic particles [cluster_begin[c], cluster_begin[c + 1]).
  std::vector<std::uint32_t> cluster_begin;

  std::size_t particle_count() const { return particle_vertex.size(); }
  /// Whether garment vertex v is a dynamic particle (loose cloth), not tight or a control point.
  bool is_dynamic_vertex(std::uint32_t v) const {
    const std::int32_t p = vertex_particle[v];
    return p >= 0 && static_cast<std::uint32_t>(p) < dynamic_count;
  }
  std::size_t spring_count() const { return structural.size() + shear.size() + bend.size(); }
};

/// Builds the network over the triangles whose `include[t]` is non-zero (all when empty).
/// `kinematic[v]` marks garment vertices that are simulated with zero inverse mass (control points,
/// pins). Vertices touched by no included triangle are not particles.
/// Dynamic particles are ordered cluster by cluster (a k-d split of the rest positions).
Result<SpringNetwork> build_spring_network(const TriangleMesh& garment, Span<const std::uint8_t> include,
                                           Span<const std::uint8_t> kinematic, const SpringNetworkSettings& settings);

/// The same for strands (ropes, chains, hair): structural springs on the given edges, no shear or
/// bending. Masses come from `settings.total_mass` (required, > 0) spread evenly, times
/// `vertex_mass_scale`.
Result<SpringNetwork> build_spring_network_from_edges(Span<const Vec3> positions, Span<const Edge> edges,
                                                      Span<const std::uint8_t> kinematic,
                                                      const SpringNetworkSettings& settings);

/// Explicit integrators are stable for h below about 2 / ω_max with ω_max² bounded by the largest
/// (Σ stiffness of a particle's springs × 2) / mass (Gershgorin). Returns that step in seconds
/// (infinity without springs). `stiffness_scale` multiplies every spring.
Real explicit_stable_step(const SpringNetwork& network, Real stiffness_scale = 1);

}  // namespace clothsim
