// SPDX-License-Identifier: MIT
//
// Per-instance settings of a Garment: the integrator (from the registry of integrators), its
// substeps and iterations, forces, limits and collision. Plain structs with defaults and units;
// validate_settings checks every field.
#pragma once

#include <cstdint>
#include <limits>
#include <string>

#include "clothsim/forces.h"
#include "clothsim/result.h"
#include "clothsim/skinning.h"
#include "clothsim/types.h"

namespace clothsim {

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

/// What "iterations" (the --iterations flag, the bench's column) means for an integrator.
enum class IterationsMeaning {
  kNone,                  ///< Not used (reported as 1).
  kConstraintPasses,      ///< XpbdSettings::passes.
  kConjugateGradientCap,  ///< ImplicitEulerSettings::max_cg_iterations.
  kLocalGlobal,           ///< FastMassSpringSettings::iterations.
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

/// Which kernels a Garment runs. kAuto's SIMD kernels give the scalar ones' bits
/// (tests/test_golden.cpp); kScalar exists to record and compare, and for CPUs where a wide kernel
/// is not wanted.
enum class KernelPath {
  kAuto,    ///< The widest kernels this CPU runs (AVX2 on x86-64), unless CLOTHSIM_NO_AVX2 is set.
  kScalar,  ///< The scalar reference kernels.
  /// XPBD's constraint passes on float positions (relative to a point of the cloth, so the same
  /// resolution anywhere), eight constraints at a time with AVX2; the state stays double between
  /// substeps. Faster, and not the reference's bits: within the tolerances of tests/test_solvers.cpp's
  /// Xpbd.FloatPasses* and Origin.* tests. Its AVX2 and scalar float kernels give the same bits. Other
  /// integrators, and XPBD with dihedral bending, run as kAuto.
  kFloat,
};

enum class DtPolicy {
  kSplit,  ///< A frame longer than max_dt is split into up to max_dt_splits steps, then clamped.
  kClamp,  ///< A frame longer than max_dt is simulated as max_dt.
};

enum class CollisionPath {
  kClosedForm,  ///< Closed-form queries for round shapes, FCL for boxes and convex hulls.
  kFclOnly,     ///< FCL narrowphase for every shape (for measurement).
};

struct XpbdSettings {
  int passes = 2;  ///< Constraint passes per substep. >= 1.
};

struct ImplicitEulerSettings {
  int max_cg_iterations = 10;     ///< Conjugate-gradient iterations per substep at most. >= 1.
  Real cg_tolerance = Real(1e-5); ///< CG stops below this relative residual. > 0.
};

struct FastMassSpringSettings {
  int iterations = 2;  ///< Local/global iterations per substep. >= 1.
};

/// Collisions of the loose particles with the asset's proxies.
struct CollisionSettings {
  bool enabled = true;  ///< Off: no contacts of any kind (proxies, body surface, inner layers, world colliders).
  /// The asset's proxies. Off with a body collider (Garment::set_body_collider) to keep the cloth
  /// out of the skin alone.
  bool proxies = true;
  CollisionPath path = CollisionPath::kClosedForm;
  bool continuous = true;  ///< Swept tests against moving proxies (no tunnelling).
  /// Also push structural and shear edges out of spheres and (tapered) capsules, so that an edge
  /// cannot pass through a proxy and leave its two particles held on either side of it. It stops
  /// the s2-drape overstretch at one substep; off by default because it costs 1.7–2× the
  /// collision stage on bodies with AVX2, more without (benchmarks/results/README.md).
  bool edges = false;
  Real thickness = Real(0.005);  ///< m kept between particles and proxy surfaces. >= 0.
  Real static_friction = Real(0.5);
  Real kinetic_friction = Real(0.3);
};

/// Collisions of the loose cloth with itself: each dynamic particle is kept `thickness` from the
/// garment's own loose triangles that do not contain it, on the side it started the substep on
/// (so a particle that crossed a triangle within a substep is put back). Off by default: a
/// garment that cannot touch itself pays nothing for it. Resolved after the body's contacts in
/// every substep, for every integrator.
struct SelfCollisionSettings {
  bool enabled = false;
  Real thickness = Real(0.004);  ///< m kept between a particle and a triangle. > 0.
  /// Pairs closer than this (m) in the rest shape are never tested: cloth authored touching
  /// itself (a seam, a fold) stays as it was made. 0 = 2 × thickness. >= 0.
  Real rest_exclusion = 0;
  /// Between layers of the cloth: the share of the sliding motion a contact removes, up to this
  /// multiple of its push-out (position-based Coulomb friction). >= 0.
  Real friction = Real(0.3);
  /// Edges against edges too (two edges can pass through each other with no corner crossing a
  /// face): the closest points of two edges kept the thickness apart, swept. For piles and
  /// cloth folding in wind; it costs 1.7× the stage on the walking character, 2.7× on s4-pile.
  bool edges = false;
  /// Runs on every this-many-th substep and on the step's last, each time over the particles'
  /// paths since it last ran (the tests are continuous, so a crossing in between is still
  /// found). 1 = every substep; the step's substep count = once a step (a pile needs every
  /// substep: docs/self-collision.md measures what each costs and crosses). >= 1.
  int substep_interval = 1;
  /// While the cloth is clear of itself (the stage's last run resolved no contact), it runs on
  /// every this-many-th substep instead (and the step's last), until a run finds a contact. The
  /// walking character's skirt touches itself in 1 % of its runs: at 4 substeps it then costs
  /// about a third, and still never crosses itself; a pile or a cape folding in the wind touches
  /// itself in nearly every run and keeps `substep_interval`. Cloth that flaps in and out of
  /// contact crosses itself more (docs/self-collision.md): 1 = never skip. >= 1.
  int clear_interval = 4;
};

struct GarmentSettings {
  Integrator integrator = Integrator::kXpbd;
  int substeps = 4;  ///< Sub-steps per step(), every integrator. >= 1.
  XpbdSettings xpbd;
  ImplicitEulerSettings implicit_euler;
  FastMassSpringSettings fast_mass_spring;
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
  CollisionSettings collision;
  SelfCollisionSettings self_collision;
  /// s. The first step after create() (and reset(pose, ResetMode::kEaseIn)) settles the garment
  /// from the bind pose it was made in into the given pose: an internal pre-roll of this long, in
  /// 1/60 s steps, blending the joints' local transforms, before the step returns. A clip that
  /// starts mid-stride then does not catch the garment. 0 = off (the first step starts at
  /// rest on the given pose). Ignored by assets without a skeleton (build_cloth). In [0, 10].
  Real ease_in = Real(0.5);
  /// kWarnOverstretched once the worst structural strain |l/l0 − 1| has stayed above this for
  /// `overstretch_frames` steps in a row: a garment caught on the body, which no setting of the
  /// solver will free. Checked every overstretch_frames / 6 steps (one pass over the structural
  /// springs), so the warning may come up to that many steps early. 0 = no check.
  Real overstretch_limit = Real(0.5);
  int overstretch_frames = 30;  ///< >= 1.
};

/// Checks every field (ranges, finiteness) and returns a readable reason.
Status validate_settings(const GarmentSettings& settings);

/// The iteration count of the settings' integrator (its IterationsMeaning); 1 for explicit ones.
int iterations(const GarmentSettings& settings);
/// Sets the iteration count of the settings' integrator (ignored by explicit ones).
void set_iterations(GarmentSettings& settings, int iterations);

}  // namespace clothsim
