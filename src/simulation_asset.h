// SPDX-License-Identifier: MIT
//
// The cooked simulation asset (internal): everything the per-frame side derives from a
// GarmentAsset alone, made once and shared, read-only, by every Garment of that asset (Jolt's
// SoftBodySharedSettings after Optimize()). The parts only one integrator needs (XPBD's colour
// order, fast mass-spring's symbolic factorisation) are cooked by the first Garment that uses
// that integrator, so a scene pays only for what it runs.
#pragma once

#include <cstdint>
#include <memory>
#include <mutex>
#include <vector>

#include "clothsim/garment.h"
#include "clothsim/spring_network.h"

namespace clothsim::detail {

/// A value made on first use, once, by whichever thread asks first.
template <class T>
class Lazy {
 public:
  template <class Make>
  const T& get(Make&& make) const {
    std::call_once(m_once, [&] {
      if (!m_value) m_value = std::make_unique<const T>(make());
    });
    return *m_value;
  }
  /// Sets the value before the object is shared (a loaded asset's cooked parts).
  void set(T value) { m_value = std::make_unique<const T>(std::move(value)); }
  bool has() const { return m_value != nullptr; }

 private:
  mutable std::once_flag m_once;
  mutable std::unique_ptr<const T> m_value;
};

/// A distance constraint as XPBD's kernel reads it: 16 bytes, every spring kind in one array.
struct DistanceConstraint {
  std::uint32_t a, b;
  float rest;
  float compliance;  ///< 1 / stiffness (m/N)
};

/// The greedy colouring's overflow colour (a particle in more than 63 constraints): one by one.
constexpr std::uint8_t kSequentialRun = 0;
/// No two constraints of the run share a particle: the wide kernel may batch them.
constexpr std::uint8_t kIndependentRun = 1;
/// One end of each constraint is kinematic and is not written (a pass split into parts, whose
/// pins several parts may read at once): one by one.
constexpr std::uint8_t kPinnedRun = 2;

/// XPBD's distance constraints in Gauss–Seidel colour order (xpbd.cpp says why this order).
struct XpbdLayout {
  /// Position of each constraint in SimulationAsset::springs (how the order was made).
  std::vector<std::uint32_t> order;
  std::vector<DistanceConstraint> constraints;
  /// Runs: run r is [run_begin[r], run_begin[r + 1]). Built as runs of one block and colour in
  /// the sweep order, then regrouped by dependency depth (the same bits: regroup_by_depth).
  std::vector<std::uint32_t> run_begin;
  /// How each run is projected (kIndependentRun, kSequentialRun, kPinnedRun).
  std::vector<std::uint8_t> run_kind;
  /// Per particle, the inverse mass in the kernel's precision.
  std::vector<double> inv_mass;
  /// The pass in parts, for threads: part p is runs [part_run_begin[p], part_run_begin[p + 1]),
  /// and the parts are projected at once: no particle written by one part is touched by another.
  /// The runs from part_run_begin.back() on are the constraints between parts, projected after
  /// them. SpringNetworkSettings::solver_parts asks for the parts; 1 (the default) keeps one.
  std::vector<std::uint32_t> part_run_begin;
  std::size_t part_count() const { return part_run_begin.size() - 1; }
  /// Per part, the dynamic particles it predicts before its runs and finishes after the pass
  /// (velocity, tethers, speed clamp): part p has part_particles[part_particle_begin[p] ..
  /// part_particle_begin[p + 1]), ascending. Every dynamic particle is in one part: the one whose
  /// runs touch it, else the first. When the tethers are independent
  /// (SimulationAsset::tethers_independent), the tethers of a part's particles, in order, likewise.
  /// Derived from the runs (derive_xpbd_part_members), not saved.
  std::vector<std::uint32_t> part_particles, part_particle_begin;
  std::vector<Tether> part_tethers;
  std::vector<std::uint32_t> part_tether_begin;
};

/// The fewest dynamic particles in a part of the XPBD layout (about 10 µs of one pass).
constexpr std::size_t kParticlesPerPart = 2048;

/// The symbolic half of fast mass-spring's sparse LDLᵀ of A = M + h²·Σ k·(spring Laplacian),
/// over the dynamic particles (sparse_ldlt.h): everything but the values.
struct LdltPattern {
  int n = 0;
  /// A's full symmetric pattern in compressed columns, rows ascending (Eigen's setFromTriplets).
  std::vector<int> a_begin, a_rows;
  /// The terms summed into each entry of A, in the order the assembly adds them: a diagonal
  /// entry starts with its particle's mass (code −1 − p), then + h²·k of each spring s (code s);
  /// an off-diagonal entry sums − h²·k of each spring joining the two (code s).
  std::vector<int> term_begin, terms;
  /// The fill-reducing permutation (AMD): row i of the system is row perm[i] of the permuted one.
  std::vector<int> perm;
  /// The permuted matrix's upper triangle in compressed columns; each value is A's entry ap_source.
  std::vector<int> ap_begin, ap_rows, ap_source;
  /// Elimination tree and the column starts of L (from its column counts).
  std::vector<int> parent, l_begin;
};

struct SimulationAsset {
  /// Every spring kind in one array, in the network's order: structural [0, shear_begin),
  /// shear [shear_begin, bend_begin), distance bending [bend_begin, size).
  std::vector<Spring> springs;
  std::uint32_t shear_begin = 0, bend_begin = 0;
  /// Structural and shear springs grouped by the cluster of their first dynamic particle, for
  /// the collision stage's edge pass: cluster c has [cluster_edge_begin[c], cluster_edge_begin[c + 1]).
  std::vector<Edge> cluster_edges;
  std::vector<std::uint32_t> cluster_edge_begin;
  /// Triangles around each garment vertex, for smooth normals without scattered writes, in
  /// blocks of kNormalBlock vertices summed side by side: row k of block b, at
  /// normal_block_begin[b] + kNormalBlock·k, holds each vertex's k-th triangle, or triangle_count
  /// (whose face normal is zero) past the vertex's last.
  static constexpr std::size_t kNormalBlock = 4;
  std::vector<std::uint32_t> normal_block_begin, normal_block_faces;
  /// The rest mesh's smooth normals and velocities (zero): a new Garment's output before its
  /// first step, which it then need not fill itself.
  std::vector<Vec3> rest_normals, rest_velocities;
  /// Dynamic particles with a max distance or a backstop.
  std::vector<std::uint32_t> limited;
  /// The tethers' particles strictly increase and every anchor is kinematic (as build_* make
  /// them): no tether reads what another writes, so the limits stage may project four at once.
  bool tethers_independent = false;
  /// Garment vertices whose skinned position a step needs (tight vertices, kinematic particles,
  /// limited particles without a backstop), and those that also need the skinned body normal
  /// (backstops); the rest are skinned on reset and teleport only.
  std::vector<std::uint32_t> skin_every_step, normal_every_step;
  /// Explicit integrators' stable substep at stiffness scale 1 (s; infinity without springs):
  /// the stable step at scale k is this / sqrt(k) (explicit_stable_step).
  Real stable_step = 0;
  /// The bind pose as local (parent-relative) joint transforms, for the ease-in from it; empty
  /// for an asset without a skeleton (every joint a root at the identity: build_cloth's).
  std::vector<JointTransform> bind_local;
  /// Sizes of the GarmentAsset it was cooked from (Garment::create checks them).
  std::size_t vertex_count = 0, triangle_count = 0, particle_count = 0, proxy_count = 0;

  const XpbdLayout& xpbd(const SpringNetwork& net) const;
  const LdltPattern& fast_mass_spring(const SpringNetwork& net) const;

  Lazy<XpbdLayout> xpbd_part;
  Lazy<LdltPattern> fast_mass_spring_part;
  /// A loaded asset's saved fill-reducing permutation (checked): the pattern is made from it on
  /// first use, without the ordering's cost.
  std::vector<int> saved_fast_mass_spring_permutation;
};

/// Cooks everything but the integrator parts (they cook on first use, or a loaded asset sets them).
std::shared_ptr<SimulationAsset> cook_simulation_asset(const GarmentAsset& asset);
/// True when `cooked` was made from an asset of these sizes.
bool matches(const SimulationAsset& cooked, const GarmentAsset& asset);

XpbdLayout cook_xpbd_layout(const SpringNetwork& net, const std::vector<Spring>& springs);
/// Fills the layout's part members from its runs (a cooked or a loaded layout).
void derive_xpbd_part_members(const SpringNetwork& net, bool tethers_independent, XpbdLayout& layout);
/// With `perm` empty, computes the permutation (AMD); a loaded asset passes its saved one.
LdltPattern cook_ldlt_pattern(const SpringNetwork& net, const std::vector<Spring>& springs, std::vector<int> perm = {});

}  // namespace clothsim::detail
