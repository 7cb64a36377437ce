// SPDX-License-Identifier: MIT
//
// A Garment's per-instance data (internal), split by lifetime:
// - SimulationState: what the next step depends on (saved and restored by save_state); changing
//   integrator or settings keeps it whole, so a switch equals a fresh instance of the new
//   integrator restored from the state saved at the switch;
// - StepScratch: what a step recomputes before it reads it (sized at creation: step() does not
//   allocate), including the depths a solver held contacts off within one substep.
// Particle arrays are in the asset's particle order (dynamic particles first), in the solver's
// double precision; the rest is in garment vertex order, in float.
#pragma once

#include <cstdint>
#include <vector>

#include "clothsim/garment.h"
#include "clothsim/skinning.h"
#include "detail/scalar.h"

namespace clothsim::detail {

struct SimulationState {
  std::vector<SVec3> x, v;                         ///< Particles.
  std::vector<Vec3> skinned, skinned_prev;         ///< Targets at this and the last pose.
  std::vector<Transform> world_proxies;            ///< Placements set by Garment::set_world_proxy.
  /// Per dynamic particle, the outward normal of its contact in the last substep (zero: none).
  /// The collision stage writes it; the implicit solvers read it to keep contacts out of their solve.
  std::vector<Vec3> contact_normals;
  Transform world_prev = Transform::Identity();    ///< Character → world at the last pose.
  DVec3 origin = DVec3::Zero();                    ///< Pose::origin the coordinates here are relative to.
  double time = 0;                                 ///< Simulated seconds.
  bool initialized = false;      ///< False until the first step (or reset) has placed the cloth.
  bool just_reset = false;       ///< The next step starts the particles with their targets' velocity.
  bool velocity_is_physical = true;  ///< Velocities set from outside since the last substep (Verlet's half step).
  bool self_touching = true;     ///< Self-collision's last run resolved a contact (or none has run since a reset).
  std::uint32_t overstretched_steps = 0;   ///< Steps in a row with a strain above overstretch_limit.
  std::uint32_t overstretch_countdown = 0; ///< Steps until the next strain check.

  std::vector<Transform> proxy_world;              ///< Each proxy's shape → world at the last pose.

  // What the caller reads, refreshed by every step, reset, teleport and restore.
  std::vector<Vec3> positions, normals, velocities;  ///< Garment vertex order.
  std::vector<Vec3> skinned_normals;                 ///< Skinned body normals of the backstop vertices.
};

/// Contact depths a solver held off within a substep (fast mass-spring holds contact particles
/// out of its global step); the collision stage of the same substep counts them as pressed in
/// for friction. Cleared at the start of every substep, whatever the integrator, so nothing of
/// one substep's hold reaches the next (or another integrator after a switch).
struct HeldContacts {
  std::vector<Real> depth;                 ///< Per dynamic particle, 0 when not held.
  std::vector<std::uint32_t> particles;    ///< Those with depth > 0 (capacity: every dynamic particle).
  void hold(std::uint32_t p, Real d) {
    depth[p] = d;
    particles.push_back(p);
  }
  void clear() {
    for (std::uint32_t p : particles) depth[p] = 0;
    particles.clear();
  }
};

/// A face normal (x, y, z) and a fourth float that is not used: one SSE register in the output stage.
struct alignas(16) FaceNormal {
  Real n[4];
};

struct StepScratch {
  std::vector<SVec3> x_start;             ///< Particles at the substep's start.
  std::vector<SVec3> self_start;          ///< Particles where self-collision last ran (when it may skip substeps).
  std::vector<SVec3> acceleration;        ///< Per dynamic particle: gravity + wind (only with wind).
  std::vector<SVec3> kinematic_end;       ///< Per kinematic particle: target at the substep's end.
  std::vector<SVec3> kinematic_velocity;  ///< Per kinematic particle: velocity over the substep.
  std::vector<Transform> skin;            ///< Per joint, plus the identity slot for world-fixed vertices.
  std::vector<DualQuat> dual_quats;
  /// Per triangle, |n| = 2·area, then one zero normal (the padding of the output's face table).
  std::vector<FaceNormal> face_normals;
  HeldContacts held;
  /// The ease-in's blend (sized only for assets with a skeleton): the target pose's local
  /// transforms, the blend's, and the blended pose.
  std::vector<JointTransform> ease_target, ease_local;
  Pose ease_pose;
};

struct SimulationAsset;

/// Sizes the state and scratch for an asset (not filled: the first step or reset places them).
void allocate(const GarmentAsset& asset, const SimulationAsset& cooked, SimulationState& state, StepScratch& scratch);

}  // namespace clothsim::detail
