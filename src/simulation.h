// SPDX-License-Identifier: MIT
//
// One simulated garment (internal; Garment's implementation): the shared asset and its cooked
// part, this instance's settings, state and scratch, and the stage objects that keep scratch
// of their own (the solver, the collision stage). pipeline.cpp runs its steps.
#pragma once

#include <memory>

#include "clothsim/garment.h"
#include "collision/collision_stage.h"
#include "collision/self_collision.h"
#include "collision/surface_contacts.h"
#include "collision/world_contacts.h"
#include "detail/simd_lanes.h"
#include "simulation_asset.h"
#include "simulation_state.h"
#include "solvers/solver.h"
#include "stages/stages.h"
#include "wind_field.h"

namespace clothsim::detail {

struct Simulation {
  std::shared_ptr<const GarmentAsset> asset;
  std::shared_ptr<const SimulationAsset> cooked;
  GarmentSettings settings;
  SimulationState state;
  StepScratch scratch;
  std::unique_ptr<Solver> solver;
  CollisionStage collision;
  std::shared_ptr<const BodyColliderMesh> body_mesh;  ///< Garment::set_body_collider (null: none).
  SurfaceContacts body_surface;
  /// A garment under this one in an outfit (Garment::set_inner_layers), inner first.
  struct InnerLayer {
    const Simulation* garment = nullptr;
    SurfaceContacts surface;
    bool active = false;  // this frame: within reach of the cloth
  };
  std::vector<InnerLayer> inner_layers;
  SelfCollision self_collision;
  const WorldColliders* world = nullptr;  ///< The caller's (Garment::set_world_colliders).
  WorldContacts world_contacts;
  WindField wind;
  Real stable_step = 0;  ///< Explicit integrators' stable substep at the settings' stiffness (s).
  StageTimings timings;
  StepStats stats;
  JobSystem* jobs = nullptr;  ///< Of the step being run (null: this thread only).
  bool avx2 = avx2_kernels_available();  ///< Read once, when the garment is made (as the solver's).

  StageInput input() const { return StageInput{*asset, *cooked, settings, avx2 && settings.kernels != KernelPath::kScalar}; }
};

/// Garment::debug_draw (debug_draw.cpp).
void debug_draw(const Simulation& sim, DebugRenderer& renderer, const DebugDrawSettings& what);

/// Sizes everything for the asset (cooked already) and applies the settings (validated).
Status create(Simulation& sim, const GarmentSettings& settings);
/// New settings between steps; a new integrator gets a new solver, the state is kept whole.
Status configure(Simulation& sim, const GarmentSettings& settings);

/// The stages of one step, in order (the caller validated pose and dt); the first step after
/// create() eases in first (settings.ease_in).
StepResult step(Simulation& sim, const Pose& pose, Real dt, JobSystem* jobs = nullptr);
/// Every particle on its skinned position at `pose`, at rest; contacts forgotten.
void reset(Simulation& sim, const Pose& pose);
/// True when `pose` is worth easing into (ease_in > 0, a skeleton, not the bind pose); then
/// ease_in() settles into it: from a reset at the bind pose, steps of 1/60 s over
/// settings.ease_in. Returns kWarnUnstableReset if a pre-roll step reset.
bool needs_ease_in(Simulation& sim, const Pose& pose);
std::uint32_t ease_in(Simulation& sim);
/// The cloth carried rigidly with the character's world transform to `pose`.
void teleport(Simulation& sim, const Pose& pose);
/// Re-expresses the state relative to a new Pose::origin (no physical change).
void move_origin(Simulation& sim, const DVec3& origin);
/// The body's and the inner layers' motion over the next frame is not swept (see SurfaceContacts).
void forget_surface_motion(Simulation& sim);

/// The state as bytes (state_io.cpp), and back: an error leaves the simulation untouched.
Status save_state(const Simulation& sim, std::vector<std::uint8_t>& out);
Status restore_state(Simulation& sim, Span<const std::uint8_t> data);

}  // namespace clothsim::detail
