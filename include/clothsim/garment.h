// SPDX-License-Identifier: MIT
//
// The stepping API. Bind time (asset.h): build_garment / build_cloth make an immutable,
// shareable GarmentAsset. Per instance: Garment::create(asset, settings) (settings.h). Per frame:
// step(pose, dt), then read positions() and normals() in the garment's own vertex order.
//
// Thread safety: a GarmentAsset is read-only and may be shared by any number of Garments;
// different Garments may be stepped from different threads at once. One Garment is not
// thread-safe. After its first two steps, step() does not allocate.
#pragma once

#include <cstdint>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "clothsim/asset.h"
#include "clothsim/body_collider.h"
#include "clothsim/debug_draw.h"
#include "clothsim/job_system.h"
#include "clothsim/pose.h"
#include "clothsim/result.h"
#include "clothsim/settings.h"
#include "clothsim/world_colliders.h"

namespace clothsim {

// ---------------------------------------------------------------------------------------------
// Per frame

enum class StepStatus {
  kOk,
  kInvalidPose,  ///< Wrong joint count or non-finite transforms; the state is untouched.
  kInvalidDt,    ///< dt non-finite or <= 0; the state is untouched.
};

/// How Garment::reset places the cloth.
enum class ResetMode : std::uint8_t {
  kSnap,    ///< On its skinned position at the pose, at rest.
  kEaseIn,  ///< Settled from the bind pose into the pose (GarmentSettings::ease_in).
};

/// Warning flags of one step (bitwise or).
enum StepWarning : std::uint32_t {
  kWarnNone = 0,
  kWarnDtClamped = 1u << 0,          ///< dt above max_dt was clamped.
  kWarnDtSplit = 1u << 1,            ///< dt above max_dt was split into several steps.
  kWarnExplicitUnstable = 1u << 2,   ///< An explicit integrator ran above its stable step.
  kWarnUnstableReset = 1u << 3,      ///< The state diverged; the garment was reset to its skinned pose.
  kWarnSpeedClamped = 1u << 4,       ///< Some particle hit max_speed.
  kWarnCollisionBackend = 1u << 5,   ///< The FCL backend reported an error (caught; contacts skipped).
  kWarnSolverNotConverged = 1u << 6, ///< CG stopped at its iteration cap above tolerance.
  kWarnOverstretched = 1u << 7,      ///< Strain above overstretch_limit for overstretch_frames steps: caught.
};
/// The warning's name as the programs print it (e.g. "unstable-reset"); "" for none or a mix.
const char* to_string(StepWarning warning);
/// The names of every warning set in `warnings`, lowest bit first.
std::vector<std::string> warning_names(std::uint32_t warnings);

struct StepResult {
  StepStatus status = StepStatus::kOk;
  std::uint32_t warnings = kWarnNone;
  const char* message = "";  ///< Static text describing an error status.

  bool ok() const { return status == StepStatus::kOk; }
  bool has(StepWarning w) const { return (warnings & w) != 0; }
};

/// Wall-clock time of each stage of the last step, microseconds.
struct StageTimings {
  double skin_us = 0;
  double proxies_us = 0;  ///< Moving proxies and the broadphase.
  double solve_us = 0;    ///< Forces, integration, springs and limits.
  double collide_us = 0;
  double normals_us = 0;
  double total_us = 0;
};

/// Counters of the last step.
struct StepStats {
  std::uint32_t substeps = 0;
  std::uint32_t proxies_active = 0;     ///< Proxies that passed the broadphase for some cluster.
  std::uint64_t proxy_tests = 0;        ///< Particle–proxy tests run.
  std::uint32_t contacts = 0;           ///< Particle–proxy contacts resolved (all substeps).
  std::uint32_t self_contacts = 0;      ///< Particle–triangle self-collision contacts resolved (all substeps).
  std::uint32_t self_runs = 0;          ///< Substeps self-collision ran on (SelfCollisionSettings::clear_interval skips some).
  std::uint64_t world_tests = 0;        ///< Particle–world-collider tests run (set_world_colliders).
  std::uint32_t world_contacts = 0;     ///< Particle–world-collider contacts resolved (all substeps).
  std::uint64_t body_tests = 0;         ///< Particle–body-triangle tests run (set_body_collider).
  std::uint32_t body_contacts = 0;      ///< Particle–body-surface contacts resolved (all substeps).
  std::uint64_t layer_tests = 0;        ///< Particle–inner-layer-triangle tests run (set_inner_layers).
  std::uint32_t layer_contacts = 0;     ///< Particle–inner-layer contacts resolved (all substeps).
  std::uint32_t solver_iterations = 0;  ///< CG or local/global iterations actually run.
  std::uint32_t refactors = 0;          ///< Numeric refactorisations (fast mass-spring, when h or the stiffness changed).
};

class Garment {
 public:
  static Result<Garment> create(std::shared_ptr<const GarmentAsset> asset, const GarmentSettings& settings = {});

  Garment(Garment&&) noexcept;
  Garment& operator=(Garment&&) noexcept;
  ~Garment();

  /// Changes settings between steps (validated; the state is kept).
  Status set_settings(const GarmentSettings& settings);
  const GarmentSettings& settings() const;
  const GarmentAsset& asset() const;
  const std::shared_ptr<const GarmentAsset>& shared_asset() const;

  /// Advances by dt seconds to `pose`. The first step after create() starts from
  /// reset(pose, ResetMode::kEaseIn), or from reset(pose) with settings.ease_in = 0.
  StepResult step(const Pose& pose, Real dt);
  /// The same step with its stages shared over `jobs` (job_system.h): the same bits as step(pose,
  /// dt) for any job system and thread count. Only a garment built with its XPBD pass in parts
  /// (SpringNetworkSettings::solver_parts > 1) and stepped with XPBD shares anything; any other
  /// runs on the calling thread, as step(pose, dt) does. To spread many garments over threads,
  /// use CrowdStepper (crowd.h).
  StepResult step(const Pose& pose, Real dt, JobSystem& jobs);
  /// kSnap puts every particle on its skinned position at `pose`, at rest. kEaseIn settles the
  /// garment into `pose` from the bind pose over settings.ease_in seconds (an internal pre-roll,
  /// about 60 steps a second of it) and costs as much.
  Status reset(const Pose& pose, ResetMode mode = ResetMode::kSnap);
  /// Moves the cloth rigidly with the character's world transform to `pose` (no sweep, no
  /// explosion), keeping its shape and velocities (rotated).
  Status teleport(const Pose& pose);

  /// Current positions and normals in the garment's vertex order (world space).
  Span<const Vec3> positions() const;
  Span<const Vec3> normals() const;
  /// Particle velocities in the garment's vertex order (tight vertices: skinned velocity, 0 at reset).
  Span<const Vec3> velocities() const;
  /// Skinned (target) positions, garment vertex order: at the last pose for the vertices a step
  /// skins (tight, control points, particles with a max distance or backstop), at the last
  /// reset or teleport for the others (free particles of a cloth need no target); the rest pose
  /// before the first step or reset.
  Span<const Vec3> skinned_positions() const;
  /// The Pose::origin of the last step, reset or teleport: what positions(), normals' frame,
  /// skinned_positions() and proxy_transforms() are relative to (zero until then).
  DVec3 origin() const;
  /// World positions in double (origin() + positions()), garment vertex order; `out` must have
  /// one entry per vertex.
  Status copy_world_positions(Span<DVec3> out) const;
  /// Copies xyz floats into `dst`, one vertex every `stride_bytes` (>= 12); `capacity_bytes` bounds dst.
  Status copy_positions(void* dst, std::size_t stride_bytes, std::size_t capacity_bytes) const;
  Status copy_normals(void* dst, std::size_t stride_bytes, std::size_t capacity_bytes) const;
  /// Overrides simulated particle velocities (garment order; tight entries ignored). An error
  /// before the first step or reset, which would put every particle at rest anyway.
  Status set_velocities(Span<const Vec3> velocities);
  /// Overrides simulated particle positions (garment order, relative to origin(); tight and
  /// skinned entries ignored), velocities kept: a level-of-detail switch (lod.h), an editor's
  /// drag. The same error before the first step or reset.
  Status set_positions(Span<const Vec3> positions);

  /// Saves everything later steps depend on (particles, targets, proxy placement, contacts,
  /// world colliders, clock; not the settings) into `out` (replaced). restore_state on any Garment
  /// of the same asset then continues bit for bit as this one would: replay, rollback, streaming.
  /// An error before the first step or reset: a new garment has no state of its own yet.
  Status save_state(std::vector<std::uint8_t>& out) const;
  /// Restores a saved state. Errors (the state is then untouched): another asset, another format
  /// version, corrupt or truncated data.
  Status restore_state(Span<const std::uint8_t> data);

  /// Places proxy `proxy` of the asset, one in the world (joint = kWorldJoint), for the next step,
  /// relative to origin(); the garment carries it when a later pose moves the origin.
  Status set_world_proxy(std::size_t proxy, const Transform& shape_to_world);
  /// The scene's world colliders this garment collides with from its next step (null: none).
  /// Not owned: `world` must outlive the garment or be replaced first, and must not change
  /// while the garment steps. Any number of garments may share one set.
  void set_world_colliders(const WorldColliders* world);
  const WorldColliders* world_colliders() const;
  /// The body's own skinned surface as a collider from the next step (null: none;
  /// body_collider.h), beside the proxies or, with collision.proxies off, instead of them. It is
  /// skinned with each step's pose; its motion over the first step after a reset, a teleport, a
  /// restored state or a moved origin is not swept. Fails when it was made for a skeleton with
  /// another joint count than the asset's.
  Status set_body_collider(std::shared_ptr<const BodyColliderMesh> body);
  const std::shared_ptr<const BodyColliderMesh>& body_collider() const;
  /// The garments under this one in an outfit, inner first (outfit.h steps them for you): from
  /// its next step this garment's loose particles stay collision.thickness outside their
  /// current triangles, whose motion since the last step is swept; one way, they are not pushed.
  /// Each inner garment's outside is the side away from the body it was built on. They must
  /// outlive this garment (or be replaced first), be stepped before it every frame, and none is
  /// this garment. An empty span removes them all.
  Status set_inner_layers(Span<const Garment* const> inner);
  /// Shape → world transform of each proxy at the last step.
  Span<const Transform> proxy_transforms() const;

  /// Hands `renderer` the proxies, springs, contacts and regions `what` asks for, at the last
  /// step (debug_draw.h). Costs nothing unless called; allocates nothing.
  void debug_draw(DebugRenderer& renderer, const DebugDrawSettings& what = {}) const;

  const StageTimings& timings() const;
  const StepStats& stats() const;
  /// Time simulated so far (s).
  double time() const;

 private:
  struct Impl;
  explicit Garment(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> m_impl;
};

}  // namespace clothsim
