// SPDX-License-Identifier: MIT
//
// The stepping API. Bind time: build_garment / build_cloth make an immutable, shareable
// GarmentAsset. Per instance: Garment::create(asset, settings). Per frame: step(pose, dt), then
// read positions() and normals() in the garment's own vertex order.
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

#include "clothsim/body.h"
#include "clothsim/colliders.h"
#include "clothsim/forces.h"
#include "clothsim/mesh.h"
#include "clothsim/pose.h"
#include "clothsim/regions.h"
#include "clothsim/result.h"
#include "clothsim/skin_transfer.h"
#include "clothsim/skinning.h"
#include "clothsim/spring_network.h"

namespace clothsim {

namespace detail {
struct SimulationAsset;
}  // namespace detail

// ---------------------------------------------------------------------------------------------
// Bind time

struct BuildSettings {
  RegionSettings regions;
  SkinTransferSettings transfer;
  SpringNetworkSettings springs;
  ProxyFitSettings fitting;
  /// Loose vertices take their skinning from the control points they hang from: the nearest
  /// one's weights at the boundary, blending over `loose_weight_blend` metres of geodesic distance
  /// into the mean of the region's control points. false keeps the body-surface weights.
  bool loose_weights_from_control_points = true;
  Real loose_weight_blend = Real(0.1);
  /// Hand-made proxies (bound to joints of the body, or world colliders with joint = -1).
  std::vector<ColliderProxy> proxies;
  /// Degenerate triangles are dropped when their area is below this (m²).
  Real degenerate_area = Real(1e-12);
};

/// A pin for build_cloth: fixes a vertex in the world, or to a moving frame (pose joint `frame`).
struct Pin {
  static constexpr std::int32_t kWorld = -1;
  std::uint32_t vertex = 0;
  std::int32_t frame = kWorld;
};

/// Everything bind time computes; immutable once built and shared between instances.
struct GarmentAsset {
  TriangleMesh mesh;                     ///< Rest (bind-pose) garment, degenerate triangles removed.
  std::size_t joint_count = 0;           ///< A Pose for this asset has this many joints.
  std::vector<Transform> inverse_bind;   ///< Per joint (identity frames for build_cloth).
  /// Per garment vertex. Joint index == joint_count means "fixed in the world" (identity).
  std::vector<SkinWeights> skin;
  std::vector<Vec3> bind_body_normals;   ///< Per vertex: body normal at its bound point (backstop direction).
  RegionMap regions;
  SpringNetwork network;
  std::vector<ColliderProxy> proxies;
  /// Per joint, its parent or -1 (the body skeleton's; all -1 for build_cloth frames).
  std::vector<std::int32_t> joint_parents;
  std::vector<std::string> warnings;
  /// What the per-frame side derives from the rest once, shared by every Garment of the asset
  /// (build_* and load_asset cook it; after editing an asset, call cook_asset).
  std::shared_ptr<const detail::SimulationAsset> cooked;

  std::size_t vertex_count() const { return mesh.positions.size(); }
};

/// (Re)cooks `asset.cooked` from the rest of the asset: call it after editing an asset that
/// build_* or load_asset made (Garment::create refuses an asset whose sizes no longer match).
Status cook_asset(GarmentAsset& asset);

/// Dresses a garment on a body. The garment must be in the body's bind pose and frame.
Result<std::shared_ptr<const GarmentAsset>> build_garment(const Body& body, const TriangleMesh& garment,
                                                          const BuildSettings& settings = {});

/// A cloth without a body: every vertex is simulated except the pins. Frame pins follow
/// pose.world × pose.joints[frame] × rest position; the asset expects poses with
/// (largest frame + 1) joints (zero when every pin is a world pin).
Result<std::shared_ptr<const GarmentAsset>> build_cloth(const TriangleMesh& mesh, const std::vector<Pin>& pins,
                                                        const BuildSettings& settings = {});

/// Strands without triangles (ropes, chains, hair): one structural spring per edge, pins as in
/// build_cloth. Needs settings.springs.total_mass > 0 (spread evenly over the free vertices).
/// With no edges at all, every vertex is a free particle.
Result<std::shared_ptr<const GarmentAsset>> build_strands(const std::vector<Vec3>& positions, const std::vector<Edge>& edges,
                                                          const std::vector<Pin>& pins, const BuildSettings& settings);

// ---------------------------------------------------------------------------------------------
// Per instance

/// Integrator names, identical in flags, JSON and CSV (see to_string / integrator_from_string).
enum class Integrator {
  kExplicitEuler,    ///< The seed's. Conditionally stable: h < ≈ 2·sqrt(m/k).
  kSymplecticEuler,  ///< Semi-implicit Euler; same stability limit, no energy drift.
  kVerlet,           ///< Störmer–Verlet with Jakobsen-style projection of limits and contacts.
  kXpbd,             ///< Extended position-based dynamics, compliance from stiffness (Macklin 2016/2019).
  kImplicitEuler,    ///< Backward Euler, one Newton step solved by conjugate gradients (Baraff & Witkin 1998).
  kFastMassSpring,   ///< Local/global iterations on a prefactored sparse Cholesky (Liu et al. 2013).
};
const char* to_string(Integrator integrator);
/// Parses an integrator name; false if unknown.
bool integrator_from_string(const std::string& name, Integrator& out);

/// What GarmentSettings::iterations means for an integrator.
enum class IterationsMeaning {
  kNone,                  ///< Not used (reported as 1).
  kConstraintPasses,      ///< Constraint passes per substep.
  kConjugateGradientCap,  ///< Most conjugate-gradient iterations per substep.
  kLocalGlobal,           ///< Local/global iterations per substep.
};

struct IntegratorInfo {
  Integrator integrator;
  const char* name;               ///< As in flags, JSON and CSV.
  IterationsMeaning iterations;
  bool conditionally_stable;      ///< Explicit: stable only below explicit_stable_step.
};
/// Every integrator, in the order the programs list them (the registry, src/solvers/registry.cpp).
Span<const IntegratorInfo> integrators();
/// The registry's row for an integrator, or null for a value outside the enum.
const IntegratorInfo* integrator_info(Integrator integrator);

enum class DtPolicy {
  kSplit,  ///< A frame longer than max_dt is split into up to max_dt_splits steps, then clamped.
  kClamp,  ///< A frame longer than max_dt is simulated as max_dt.
};

/// Which kernels a Garment runs. Every SIMD kernel gives the scalar one's bits (tests/test_golden.cpp);
/// kScalar exists to record and compare, and for CPUs where a wide kernel is not wanted.
enum class KernelPath {
  kAuto,    ///< The widest kernels this CPU runs (AVX2 on x86-64), unless CLOTHSIM_NO_AVX2 is set.
  kScalar,  ///< The scalar reference kernels.
};

enum class CollisionPath {
  kClosedForm,  ///< Closed-form queries for round shapes, FCL for boxes and convex hulls.
  kFclOnly,     ///< FCL narrowphase for every shape (for measurement).
};

struct GarmentSettings {
  Integrator integrator = Integrator::kXpbd;
  int substeps = 4;    ///< Sub-steps per step(), every integrator. >= 1.
  int iterations = 2;  ///< Constraint passes (XPBD), CG cap (implicit), local/global (FMS). >= 1.
  Vec3 gravity = Vec3(0, Real(-9.81), 0);  ///< m/s²
  Real linear_damping = Real(0.2);  ///< 1/s: dv/dt = −linear_damping·v. >= 0.
  WindSettings wind;                ///< Off when its velocity is zero.
  Real stiffness_scale = 1;         ///< Multiplies every spring's stiffness. > 0.
  Real inertia_scale = 1;           ///< Share of the character's world motion the cloth feels, in [0, 1].
  SkinningMethod skinning = SkinningMethod::kLinearBlend;
  KernelPath kernels = KernelPath::kAuto;
  Real max_dt = Real(1.0 / 15.0);   ///< s; longer frames are split or clamped (flagged).
  DtPolicy dt_policy = DtPolicy::kSplit;
  int max_dt_splits = 4;
  Real max_speed = Real(50);        ///< m/s clamp per particle; infinity disables.
  bool enable_tethers = true;
  bool enable_max_distance = true;
  bool enable_backstop = true;
  // Collision
  bool enable_collision = true;
  CollisionPath collision_path = CollisionPath::kClosedForm;
  bool continuous_collision = true;  ///< Swept tests against moving proxies (no tunnelling).
  /// Also push structural and shear edges out of spheres and (tapered) capsules, so that an edge
  /// cannot pass through a proxy and leave its two particles held on either side of it. It stops
  /// the s2-drape overstretch at one substep; off by default because it costs 3–4.5× the
  /// collision stage on bodies (README, Kernels).
  bool edge_collision = false;
  Real thickness = Real(0.005);      ///< m kept between particles and proxy surfaces.
  Real static_friction = Real(0.5);
  Real kinetic_friction = Real(0.3);
  /// Implicit Euler: CG stops at this relative residual (or after `iterations`).
  Real cg_tolerance = Real(1e-5);
};

/// Checks every field (ranges, finiteness) and returns a readable reason.
Status validate_settings(const GarmentSettings& settings);

// ---------------------------------------------------------------------------------------------
// Per frame

enum class StepStatus {
  kOk,
  kInvalidPose,  ///< Wrong joint count or non-finite transforms; the state is untouched.
  kInvalidDt,    ///< dt non-finite or <= 0; the state is untouched.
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
};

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

  /// Advances by dt seconds to `pose`. The first step after create() starts from reset(pose).
  StepResult step(const Pose& pose, Real dt);
  /// Puts every particle on its skinned position at `pose`, at rest.
  Status reset(const Pose& pose);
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
  /// reset or teleport for the others (free particles of a cloth need no target).
  Span<const Vec3> skinned_positions() const;
  /// Copies xyz floats into `dst`, one vertex every `stride_bytes` (>= 12); `capacity_bytes` bounds dst.
  Status copy_positions(void* dst, std::size_t stride_bytes, std::size_t capacity_bytes) const;
  Status copy_normals(void* dst, std::size_t stride_bytes, std::size_t capacity_bytes) const;
  /// Overrides simulated particle velocities (garment order; tight entries ignored).
  Status set_velocities(Span<const Vec3> velocities);

  /// Saves everything later steps depend on (particles, targets, proxy placement, contacts,
  /// world colliders, clock; not the settings) into `out` (replaced). restore_state on any Garment
  /// of the same asset then continues bit for bit as this one would: replay, rollback, streaming.
  Status save_state(std::vector<std::uint8_t>& out) const;
  /// Restores a saved state. Errors (the state is then untouched): another asset, another format
  /// version, corrupt or truncated data.
  Status restore_state(Span<const std::uint8_t> data);

  /// Places world collider `proxy` (an asset proxy with joint = -1) for the next step.
  Status set_world_collider(std::size_t proxy, const Transform& shape_to_world);
  /// Shape → world transform of each proxy at the last step.
  Span<const Transform> proxy_transforms() const;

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
