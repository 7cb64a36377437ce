// SPDX-License-Identifier: MIT
//
// The order of a step, in one place: skin → proxies and broadphase → per substep (prepare →
// forces → integrate → limits → collide) → output. The stages are in stages/, solvers/ and
// collision/; this file only sequences them, times them and handles divergence, the first
// step's ease-in from the bind pose and the overstretch watch.
#include <algorithm>
#include <chrono>
#include <cmath>

#include "clothsim/skinning.h"
#include "collision/contact_response.h"
#include "detail/profile_zone.h"
#include "simulation.h"

namespace clothsim::detail {

namespace {

using Clock = std::chrono::steady_clock;
double micros(Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double, std::micro>(b - a).count(); }

// A frame hitch is split into more substeps over the same motion, or clamped.
struct FramePlan {
  int splits = 1;
  Real dt = 0;  // simulated seconds
};

FramePlan plan_frame(Real dt, const GarmentSettings& s, std::uint32_t& warnings) {
  FramePlan plan{1, dt};
  if (dt <= s.max_dt) return plan;
  if (s.dt_policy == DtPolicy::kClamp) {
    plan.dt = s.max_dt;
    warnings |= kWarnDtClamped;
    return plan;
  }
  // In double and clamped before the cast: dt / max_dt can overflow float (and int).
  const double wanted = std::ceil(static_cast<double>(dt) / s.max_dt);
  plan.splits = static_cast<int>(std::min(wanted, static_cast<double>(s.max_dt_splits) + 1));
  warnings |= kWarnDtSplit;
  if (plan.splits > s.max_dt_splits) {
    plan.splits = s.max_dt_splits;
    plan.dt = s.max_dt * Real(plan.splits);
    warnings |= kWarnDtClamped;
  }
  return plan;
}

IndexRange all(std::size_t n) { return IndexRange{0, n}; }

// Once a frame, the moving surfaces the loose cloth keeps out of: the body's skin skinned with
// this step's matrices, and each inner garment's output now (it stepped first; its rest shape
// before its first step) seen from this garment's origin. Sets which of them the cloth can reach.
void begin_surfaces(Simulation& m, Real dt, bool& body_collide, bool& layers_collide) {
  const SpringNetwork& net = m.asset->network;
  const GarmentSettings& s = m.settings;
  SimulationState& st = m.state;
  body_collide = layers_collide = false;
  if (!s.collision.enabled || net.dynamic_count == 0 || (!m.body_mesh && m.inner_layers.empty())) return;
  const Aabb cloth = particle_bounds(0, net.dynamic_count, st.x.data(), st.v.data(), dt, s.gravity.norm(), 0);
  if (m.body_mesh) {
    skin_linear_blend(Span<const Transform>(m.scratch.skin.data(), m.asset->joint_count), m.body_mesh->weights,
                      m.body_mesh->positions, {}, m.body_surface.start_frame(), {});
    body_collide = m.body_surface.finish_frame(s.collision.thickness, cloth);
  }
  for (Simulation::InnerLayer& layer : m.inner_layers) {
    const SimulationState& under = layer.garment->state;
    const Vec3 shift = (under.origin - st.origin).cast<Real>();  // the difference in double
    const std::vector<Vec3>& from = under.initialized ? under.positions : layer.garment->asset->mesh.positions;
    std::vector<Vec3>& to = layer.surface.start_frame();
    for (std::size_t i = 0; i < to.size(); ++i) to[i] = from[i] + shift;
    layer.active = layer.surface.finish_frame(s.collision.thickness, cloth);
    layers_collide = layers_collide || layer.active;
  }
}

// The substeps of one frame; returns the collide stage's time (µs).
double run_substeps(Simulation& m, Real frame_dt, int substeps, bool collide, bool body_collide, bool layers_collide,
                    bool world_collide, std::uint32_t& warnings) {
  const StageInput in = m.input();
  const GarmentSettings& s = m.settings;
  const SpringNetwork& net = m.asset->network;
  SimulationState& st = m.state;
  StepScratch& scratch = m.scratch;
  const std::size_t nd = net.dynamic_count, nk = net.particle_count() - nd;
  const Real h = frame_dt / Real(substeps);
  const SReal h_sim = SReal(frame_dt) / SReal(substeps);
  const bool windy = s.wind.active() && nd > 0;
  const bool self_collide = s.self_collision.enabled && nd > 0;
  // Self-collision tests the paths since it last ran (at first the step's start): from the
  // substep's start when that was on the substep before, else from where it kept them, which it
  // copies only when its next run may skip substeps.
  const SelfCollisionSettings& self = s.self_collision;
  const auto self_interval = [&] { return st.self_touching ? self.substep_interval : std::max(self.substep_interval, self.clear_interval); };
  if (self_collide && self_interval() > 1) std::copy(st.x.begin(), st.x.end(), scratch.self_start.begin());
  int self_ran = 0;  // substeps done when it last ran
  SubstepContext ctx;
  ctx.network = &net;
  ctx.cooked = m.cooked.get();
  ctx.settings = &s;
  ctx.h = h_sim;
  ctx.x = st.x.data();
  ctx.v = st.v.data();
  ctx.x_start = scratch.x_start.data();
  ctx.kinematic_end = scratch.kinematic_end.data();
  ctx.kinematic_velocity = scratch.kinematic_velocity.data();
  ctx.acceleration = windy ? scratch.acceleration.data() : nullptr;
  ctx.contact_normals = collide ? st.contact_normals.data() : nullptr;
  ctx.held = collide ? &scratch.held : nullptr;
  ctx.jobs = m.jobs;
  std::uint32_t clamped = 0;
  double collide_us = 0;
  for (int k = 0; k < substeps; ++k) {
    const ProfileZone substep_zone("clothsim.substep");
    const Real a0 = Real(k) / Real(substeps), a1 = Real(k + 1) / Real(substeps);
    zone_begin("clothsim.solve");
    prepare_substep(in, all(nk), a1, h_sim, st, scratch);
    if (windy)
      external_accelerations(in, m.wind, static_cast<Real>(st.time) + a0 * frame_dt, all(nd), all(net.triangles.size()), st,
                             scratch);
    ctx.velocity_is_physical = st.velocity_is_physical;
    m.solver->substep(ctx);
    st.velocity_is_physical = false;
    m.stats.solver_iterations += m.solver->iterations_run;
    m.stats.refactors += m.solver->refactors;
    if (!m.solver->converged) warnings |= kWarnSolverNotConverged;
    zone_end("clothsim.solve");
    zone_begin("clothsim.limits");
    apply_limits(in, m.solver->projected_tethers ? IndexRange{} : all(net.tethers.size()), all(m.cooked->limited.size()), a1, h_sim, st);
    clamped = std::max(clamped, m.solver->clamped_speeds ? m.solver->speeds_clamped : clamp_speeds(in, all(nd), st));
    zone_end("clothsim.limits");
    if (collide) {
      const ProfileZone collide_zone("clothsim.collide");
      const auto tc = Clock::now();
      m.collision.place_substep(a0, a1);
      m.collision.collide(net, st.x.data(), st.v.data(), scratch.x_start.data(), h, s, scratch.held, st.contact_normals,
                          m.stats, warnings);
      collide_us += micros(tc, Clock::now());
    }
    if (body_collide) {
      const ProfileZone body_zone("clothsim.body_collide");
      const auto tc = Clock::now();
      m.stats.body_contacts +=
          m.body_surface.collide(net, st.x.data(), st.v.data(), scratch.x_start.data(), a0, a1, h, s.collision, m.stats.body_tests);
      collide_us += micros(tc, Clock::now());
    }
    if (layers_collide) {
      const ProfileZone layers_zone("clothsim.layers_collide");
      const auto tc = Clock::now();
      for (Simulation::InnerLayer& layer : m.inner_layers)
        if (layer.active)
          m.stats.layer_contacts += layer.surface.collide(net, st.x.data(), st.v.data(), scratch.x_start.data(), a0, a1, h,
                                                          s.collision, m.stats.layer_tests);
      collide_us += micros(tc, Clock::now());
    }
    if (world_collide) {
      const ProfileZone world_zone("clothsim.world_collide");
      const auto tc = Clock::now();
      m.stats.world_contacts += m.world_contacts.collide(net, st.x.data(), st.v.data(), scratch.x_start.data(), h, s.collision, m.stats);
      collide_us += micros(tc, Clock::now());
    }
    if (self_collide && (k + 1 - self_ran >= self_interval() || k + 1 == substeps)) {
      const ProfileZone self_zone("clothsim.self_collide");
      const auto tc = Clock::now();
      const SVec3* path_start = self_ran == k ? scratch.x_start.data() : scratch.self_start.data();
      const SReal path_h = h_sim * SReal(k + 1 - self_ran);  // the substeps since it last ran
      const std::uint32_t contacts = m.self_collision.collide(net, st.x.data(), st.v.data(), path_start, path_h, self);
      m.stats.self_contacts += contacts;
      ++m.stats.self_runs;
      st.self_touching = contacts > 0;
      self_ran = k + 1;
      if (self_interval() > 1 && k + 1 < substeps) std::copy(st.x.begin(), st.x.end(), scratch.self_start.begin());
      collide_us += micros(tc, Clock::now());
    }
  }
  if (clamped > 0) warnings |= kWarnSpeedClamped;
  // Divergence: most of the cloth at the speed limit (the non-finite case is checked after).
  if (nd > 0 && clamped * 4 > nd && std::isfinite(s.max_speed)) warnings |= kWarnUnstableReset;
  return collide_us;
}

// The pose a fraction w of the way from the bind pose to the target, by local transforms (a
// model-space blend would stretch the bones), in the target's world frame.
const Pose& blend_from_bind(Simulation& m, Real w) {
  StepScratch& s = m.scratch;
  const std::vector<JointTransform>& bind = m.cooked->bind_local;
  for (std::size_t j = 0; j < bind.size(); ++j) {
    s.ease_local[j].translation = bind[j].translation + w * (s.ease_target[j].translation - bind[j].translation);
    s.ease_local[j].rotation = bind[j].rotation.slerp(w, s.ease_target[j].rotation);
    s.ease_local[j].scale = bind[j].scale + w * (s.ease_target[j].scale - bind[j].scale);
  }
  local_to_model(m.asset->joint_parents, s.ease_local, s.ease_pose.joints);
  return s.ease_pose;
}

// The target of the ease-in (scratch.ease_target) is the bind pose itself, to float precision.
bool at_bind_pose(const Simulation& m) {
  const std::vector<JointTransform>& bind = m.cooked->bind_local;
  for (std::size_t j = 0; j < bind.size(); ++j) {
    const JointTransform& t = m.scratch.ease_target[j];
    const Real size = std::max(Real(1), bind[j].translation.norm());
    if ((t.translation - bind[j].translation).norm() > Real(1e-5) * size || t.rotation.angularDistance(bind[j].rotation) > Real(1e-5) ||
        (t.scale - bind[j].scale).norm() > Real(1e-5))
      return false;
  }
  return true;
}

// The strain check runs every 1/6 of overstretch_frames (a sixth of its cost; the warning comes
// within those frames of the limit, never later): each check above the limit counts the steps
// since the last one.
void watch_overstretch(Simulation& m, std::uint32_t& warnings) {
  SimulationState& st = m.state;
  const GarmentSettings& s = m.settings;
  const std::uint32_t every = static_cast<std::uint32_t>(std::max(1, s.overstretch_frames / 6));
  if (st.overstretch_countdown > 0) {
    --st.overstretch_countdown;
  } else {
    st.overstretch_countdown = every - 1;
    st.overstretched_steps = overstretched(m.input(), s.overstretch_limit, st) ? st.overstretched_steps + every : 0;
  }
  if (st.overstretched_steps >= static_cast<std::uint32_t>(s.overstretch_frames)) warnings |= kWarnOverstretched;
}

void output(Simulation& m, Real dt) {
  const StageInput in = m.input();
  for_each_chunk(m.jobs, m.asset->vertex_count(), kVertexGrain, [&](IndexRange r) { write_output(in, r, dt, m.state); });
  for_each_chunk(m.jobs, m.asset->mesh.triangles.size(), kVertexGrain, [&](IndexRange r) { face_normals(in, r, m.state, m.scratch); });
  for_each_chunk(m.jobs, m.cooked->normal_block_begin.size() - 1, kVertexGrain / SimulationAsset::kNormalBlock,
                 [&](IndexRange r) { vertex_normals(in, r, m.scratch, m.state); });
}

}  // namespace

Status create(Simulation& m, const GarmentSettings& settings) {
  allocate(*m.asset, *m.cooked, m.state, m.scratch);
  if (Status s = m.collision.init(*m.asset, *m.cooked); !s) return s;
  if (Status s = configure(m, settings); !s) return s;
  return {};
}

Status configure(Simulation& m, const GarmentSettings& s) {
  if (Status st = m.collision.configure(s); !st) return st;
  const bool new_solver = !m.solver || s.integrator != m.settings.integrator;
  m.settings = s;
  if (new_solver) m.solver = make_solver(s.integrator, m.asset->network, *m.cooked);
  m.solver->configure(s);
  if (s.self_collision.enabled && !m.self_collision.ready(s.self_collision)) m.self_collision.init(m.asset->network, s.self_collision);
  m.wind = WindField(s.wind);
  m.stable_step = m.cooked->stable_step / std::sqrt(s.stiffness_scale);
  return {};
}

// One step to `pose`: what step() runs after the ease-in, if any.
StepResult advance(Simulation& m, const Pose& pose, Real dt) {
  const auto t0 = Clock::now();
  const GarmentSettings& s = m.settings;
  SimulationState& st = m.state;
  const StageInput in = m.input();
  const SpringNetwork& net = m.asset->network;
  StepResult result;
  std::uint32_t warnings = kWarnNone;
  const FramePlan plan = plan_frame(dt, s, warnings);
  const bool first_step = !st.initialized;  // no previous pose: nothing moves this step
  if (first_step) reset(m, pose);
  if (pose.origin != st.origin) move_origin(m, pose.origin);
  m.stats = StepStats{};

  // Skin: every vertex on the step after a reset, whose particles then take their targets' velocity.
  zone_begin("clothsim.skin");
  const bool after_reset = st.just_reset && !first_step;
  skin_matrices(in, pose, m.scratch);
  if (after_reset) {
    skin_all_targets(in, m.scratch, st);
  } else {
    for_each_chunk(m.jobs, m.cooked->skin_every_step.size(), kVertexGrain, [&](IndexRange r) { skin_targets(in, m.scratch, r, {}, st); });
    for_each_chunk(m.jobs, m.cooked->normal_every_step.size(), kVertexGrain, [&](IndexRange r) { skin_targets(in, m.scratch, {}, r, st); });
  }
  if (after_reset) {
    start_with_target_velocity(in, all(net.dynamic_count), plan.dt, st);
    st.just_reset = false;
    st.velocity_is_physical = true;
  }
  const auto t_skin = Clock::now();
  zone_end("clothsim.skin");

  // Proxies move from where they were to where the pose puts them; inertia scaling carries a
  // share (1 − scale) of the character's world motion at once (particles, targets, proxies' start).
  zone_begin("clothsim.proxies");
  const bool collide = s.collision.enabled && s.collision.proxies && !m.collision.idle();
  m.collision.begin_frame(st.proxy_world);
  place_proxies(in, pose, st);
  m.collision.end_frame(st.proxy_world);
  if (s.inertia_scale < 1) {
    const Transform carry = interpolate_transform(Transform::Identity(), pose.world * st.world_prev.inverse(), 1 - s.inertia_scale);
    carry_world_motion(in, carry, st);
    m.collision.carry_start(carry);
    m.body_surface.carry_start(carry);
    for (Simulation::InnerLayer& layer : m.inner_layers) layer.surface.carry_start(carry);
  }
  if (collide) m.collision.broadphase(net, st.x.data(), st.v.data(), plan.dt, s, warnings);
  const bool world_collide = s.collision.enabled && m.world != nullptr && !m.world->empty() && net.dynamic_count > 0 &&
                             m.world_contacts.begin_frame(*m.world, st.origin, net, st.x.data(), st.v.data(), plan.dt, s);
  if (after_reset || first_step) forget_surface_motion(m);
  bool body_collide = false, layers_collide = false;
  begin_surfaces(m, plan.dt, body_collide, layers_collide);
  const auto t_proxies = Clock::now();
  zone_end("clothsim.proxies");

  const int substeps = s.substeps * plan.splits;
  if (integrator_info(s.integrator)->conditionally_stable && plan.dt / Real(substeps) > m.stable_step)
    warnings |= kWarnExplicitUnstable;
  const double collide_us = run_substeps(m, plan.dt, substeps, collide, body_collide, layers_collide, world_collide, warnings);
  m.stats.substeps = static_cast<std::uint32_t>(substeps);
  if (!state_finite(in, st)) warnings |= kWarnUnstableReset;
  if (warnings & kWarnUnstableReset) reset(m, pose);
  if (s.overstretch_limit > 0) watch_overstretch(m, warnings);
  const auto t_solve = Clock::now();

  zone_begin("clothsim.output");
  output(m, plan.dt);  // tight vertices' velocities from the last targets
  std::copy(st.skinned.begin(), st.skinned.end(), st.skinned_prev.begin());
  st.world_prev = pose.world;
  st.time += plan.dt;
  const auto t_end = Clock::now();
  zone_end("clothsim.output");

  m.timings.skin_us = micros(t0, t_skin);
  m.timings.proxies_us = micros(t_skin, t_proxies);
  m.timings.collide_us = collide_us;
  m.timings.solve_us = micros(t_proxies, t_solve) - collide_us;
  m.timings.normals_us = micros(t_solve, t_end);
  m.timings.total_us = micros(t0, t_end);
  result.warnings = warnings;
  return result;
}

StepResult step(Simulation& m, const Pose& pose, Real dt, JobSystem* jobs) {
  const ProfileZone step_zone("clothsim.step");
  // Threads pay only where XPBD's pass is split into parts (SpringNetworkSettings::solver_parts):
  // elsewhere the hand-overs cost more than they share (docs/performance.md).
  const bool split = jobs != nullptr && m.settings.integrator == Integrator::kXpbd && m.cooked->xpbd(m.asset->network).part_count() > 1;
  m.jobs = split ? jobs : nullptr;
  std::uint32_t eased = kWarnNone;
  if (!m.state.initialized && needs_ease_in(m, pose)) {
    const ProfileZone ease_zone("clothsim.ease_in");
    eased = ease_in(m);
  }
  StepResult result = advance(m, pose, dt);
  result.warnings |= eased;
  m.jobs = nullptr;  // only this step may use the caller's job system
  return result;
}

bool needs_ease_in(Simulation& m, const Pose& pose) {
  if (!(m.settings.ease_in > 0) || m.cooked->bind_local.empty()) return false;
  model_to_local(m.asset->joint_parents, pose.joints, m.scratch.ease_target);
  m.scratch.ease_pose.world = pose.world;
  m.scratch.ease_pose.origin = pose.origin;
  return !at_bind_pose(m);
}

std::uint32_t ease_in(Simulation& m) {
  constexpr Real kFrame = Real(1.0 / 60.0);
  const int frames = std::max(1, static_cast<int>(std::ceil(m.settings.ease_in / kFrame - Real(1e-3))));
  reset(m, blend_from_bind(m, 0));
  const double time = m.state.time;  // the pre-roll happens before the caller's clock starts
  std::uint32_t warnings = kWarnNone;
  for (int f = 1; f <= frames; ++f) {
    const Real s = Real(f) / Real(frames);
    warnings |= advance(m, blend_from_bind(m, s * s * (3 - 2 * s)), kFrame).warnings;
  }
  m.state.time = time;
  m.state.overstretched_steps = m.state.overstretch_countdown = 0;  // the caller's frames are what count
  return warnings & kWarnUnstableReset;  // the rest are about frames the caller never asked for
}

void reset(Simulation& m, const Pose& pose) {
  const StageInput in = m.input();
  SimulationState& st = m.state;
  const SpringNetwork& net = m.asset->network;
  skin_matrices(in, pose, m.scratch);
  skin_all_targets(in, m.scratch, st);
  for (std::size_t p = 0; p < net.particle_count(); ++p) {
    st.x[p] = st.skinned[net.particle_vertex[p]].cast<SReal>();
    st.v[p].setZero();
  }
  std::copy(st.skinned.begin(), st.skinned.end(), st.skinned_prev.begin());
  place_proxies(in, pose, st);
  std::fill(st.contact_normals.begin(), st.contact_normals.end(), Vec3::Zero());  // contacts of a state left behind
  m.scratch.held.clear();
  st.world_prev = pose.world;
  st.origin = pose.origin;
  st.initialized = true;
  st.just_reset = true;
  st.velocity_is_physical = true;
  st.self_touching = true;
  st.overstretched_steps = st.overstretch_countdown = 0;
  write_output(in, all(m.asset->vertex_count()), 0, st);
}

// Everything the state holds in coordinates relative to the origin, moved to `origin`'s: the
// difference is taken in double, and what is stored in float stays small when the origin follows
// the character.
void move_origin(Simulation& m, const DVec3& origin) {
  SimulationState& st = m.state;
  const DVec3 shift = st.origin - origin;
  const SVec3 by = shift.cast<SReal>();
  const Vec3 by_float = shift.cast<Real>();
  for (SVec3& x : st.x) x += by;
  for (std::vector<Vec3>* points : {&st.skinned, &st.skinned_prev, &st.positions})
    for (Vec3& p : *points) p += by_float;
  for (std::vector<Transform>* placements : {&st.proxy_world, &st.world_proxies})
    for (Transform& t : *placements) t.pretranslate(by_float);
  st.world_prev.pretranslate(by_float);
  st.origin = origin;
  forget_surface_motion(m);
}

void forget_surface_motion(Simulation& m) {
  m.body_surface.forget_motion();
  for (Simulation::InnerLayer& layer : m.inner_layers) layer.surface.forget_motion();
}

void teleport(Simulation& m, const Pose& pose) {
  const StageInput in = m.input();
  SimulationState& st = m.state;
  const SpringNetwork& net = m.asset->network;
  if (pose.origin != st.origin) move_origin(m, pose.origin);
  const Transform delta = pose.world * st.world_prev.inverse();
  const Eigen::Transform<SReal, 3, Eigen::Affine> carry = delta.cast<SReal>();
  const Eigen::Matrix<SReal, 3, 3> r = interpolate_transform(Transform::Identity(), delta, 1).linear().cast<SReal>();
  for (std::size_t p = 0; p < net.dynamic_count; ++p) {
    st.x[p] = carry * st.x[p];
    st.v[p] = r * st.v[p];
  }
  skin_matrices(in, pose, m.scratch);
  skin_all_targets(in, m.scratch, st);
  for (std::size_t q = net.dynamic_count; q < net.particle_count(); ++q) {
    st.x[q] = st.skinned[net.particle_vertex[q]].cast<SReal>();
    st.v[q] = r * st.v[q];
  }
  std::copy(st.skinned.begin(), st.skinned.end(), st.skinned_prev.begin());
  place_proxies(in, pose, st);
  std::fill(st.contact_normals.begin(), st.contact_normals.end(), Vec3::Zero());
  m.scratch.held.clear();
  forget_surface_motion(m);
  st.world_prev = pose.world;
  output(m, 0);
}

}  // namespace clothsim::detail
