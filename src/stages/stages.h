// SPDX-License-Identifier: MIT
//
// The stages of a step (internal), in the order pipeline.cpp runs them:
//   skin → proxies (placement, inertia carry, broadphase) → per substep [prepare → forces →
//   integrate (solvers/) → limits → collide with the proxies, the world colliders and itself
//   (collision/)] → output.
// Each is a function over (asset, settings, state, scratch); the loops run over index ranges so
// that they can be split across threads. No stage allocates.
#pragma once

#include <cmath>
#include <cstdint>

#include "clothsim/garment.h"
#include "detail/parallel.h"
#include "simulation_asset.h"
#include "simulation_state.h"
#include "wind_field.h"

namespace clothsim::detail {

/// What every stage reads.
struct StageInput {
  const GarmentAsset& asset;
  const SimulationAsset& cooked;
  const GarmentSettings& settings;
  bool wide_kernels = false;  ///< The AVX2 kernels run: this CPU has them and settings.kernels is not kScalar.
};

// --- skin.cpp --------------------------------------------------------------------------------
/// The skinning matrices of `pose` (and dual quaternions when the settings skin with them).
void skin_matrices(const StageInput& in, const Pose& pose, StepScratch& scratch);
/// Skinned targets (and body normals) of the vertices a step needs: cooked.skin_every_step[range]
/// and cooked.normal_every_step[range] (positions only, then with normals).
void skin_targets(const StageInput& in, const StepScratch& scratch, IndexRange positions, IndexRange with_normals,
                  SimulationState& state);
/// Every vertex (reset, teleport, the step after a reset).
void skin_all_targets(const StageInput& in, const StepScratch& scratch, SimulationState& state);
/// After a reset the cloth moves with the character: dynamic particles take their targets' velocity.
void start_with_target_velocity(const StageInput& in, IndexRange particles, Real dt, SimulationState& state);

// --- proxies.cpp -----------------------------------------------------------------------------
/// Each proxy's shape → world transform at `pose` (world proxies where the caller placed them).
void place_proxies(const StageInput& in, const Pose& pose, SimulationState& state);
/// Carries particles and last targets by `carry` (the share of the character's world motion that
/// inertia scaling takes out of the simulation); pins fixed in the world stay.
void carry_world_motion(const StageInput& in, const Transform& carry, SimulationState& state);

// --- substep.cpp -----------------------------------------------------------------------------
/// Kinematic particles' targets and velocities over the substep ending at frame fraction `alpha`,
/// the substep's start positions, and no held contacts yet.
void prepare_substep(const StageInput& in, IndexRange kinematic, Real alpha, SReal h, const SimulationState& state,
                     StepScratch& scratch);

// --- forces.cpp ------------------------------------------------------------------------------
/// Per dynamic particle, gravity plus the wind's drag and lift at time t (only when windy).
void external_accelerations(const StageInput& in, const WindField& wind, Real t, IndexRange particles,
                            IndexRange triangles, const SimulationState& state, StepScratch& scratch);

// --- limits.cpp ------------------------------------------------------------------------------
/// Tethers, max distance and backstop at frame fraction `alpha`; a projection Δx changes v by Δx/h.
void apply_limits(const StageInput& in, IndexRange tethers, IndexRange limited, Real alpha, SReal h, SimulationState& state);
/// Tethers [0, count): a particle farther than max_length from its anchor is put back at that
/// distance, and its velocity changed by Δx/h. `wide` (AVX2, four at a time, the same bits) only
/// for independent tethers (SimulationAsset::tethers_independent).
void project_tethers(const Tether* tethers, std::size_t count, bool wide, SReal inv_h, SVec3* x, SVec3* v);
/// A speed above vmax scaled down to it; true when it was. Shared by the limits stage and the
/// solvers that clamp in their own last loop, so both give the same bits.
inline bool clamp_speed(SVec3& v, SReal vmax) {
  const SReal s2 = v.squaredNorm();
  if (!(s2 > vmax * vmax)) return false;
  v *= vmax / std::sqrt(s2);
  return true;
}
/// Clamps speeds to max_speed; returns how many particles it clamped.
std::uint32_t clamp_speeds(const StageInput& in, IndexRange particles, SimulationState& state);
/// False when a particle left the library's range (non-finite, or beyond what float output holds).
bool state_finite(const StageInput& in, const SimulationState& state);
/// True when some structural spring's strain |l/l0 − 1| is above `limit`.
bool overstretched(const StageInput& in, Real limit, const SimulationState& state);

// --- output.cpp ------------------------------------------------------------------------------
/// Positions and velocities in garment vertex order (tight vertices from their targets).
void write_output(const StageInput& in, IndexRange vertices, Real dt, SimulationState& state);
/// Smooth normals of the output positions in two passes (the second reads the first's results):
/// face normals, then a gather per vertex, so that no write is scattered. The second runs over
/// blocks of SimulationAsset::kNormalBlock vertices.
void face_normals(const StageInput& in, IndexRange triangles, const SimulationState& state, StepScratch& scratch);
void vertex_normals(const StageInput& in, IndexRange blocks, const StepScratch& scratch, SimulationState& state);
/// Both passes over the whole garment, on the calling thread.
void all_normals(const StageInput& in, StepScratch& scratch, SimulationState& state);

}  // namespace clothsim::detail
