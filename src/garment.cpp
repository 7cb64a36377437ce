// SPDX-License-Identifier: MIT
//
// Per instance and per frame: Garment::create, step, reset, teleport.
#include "clothsim/garment.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <limits>

#include "collision/collision_stage.h"
#include "serialize.h"
#include "solvers/solver.h"
#include "wind_field.h"

namespace clothsim {

const char* to_string(Integrator integrator) {
  switch (integrator) {
    case Integrator::kExplicitEuler: return "explicit-euler";
    case Integrator::kSymplecticEuler: return "symplectic-euler";
    case Integrator::kVerlet: return "verlet";
    case Integrator::kXpbd: return "xpbd";
    case Integrator::kImplicitEuler: return "implicit-euler";
    case Integrator::kFastMassSpring: return "fast-mass-spring";
  }
  return "unknown";
}

bool integrator_from_string(const std::string& name, Integrator& out) {
  for (Integrator i : {Integrator::kExplicitEuler, Integrator::kSymplecticEuler, Integrator::kVerlet, Integrator::kXpbd,
                       Integrator::kImplicitEuler, Integrator::kFastMassSpring})
    if (name == to_string(i)) {
      out = i;
      return true;
    }
  return false;
}

Status validate_settings(const GarmentSettings& s) {
  const auto bad = [](const char* what) { return make_error(ErrorCode::kInvalidArgument, what); };
  const auto finite_ge0 = [](Real x) { return std::isfinite(x) && x >= 0; };
  if (s.substeps < 1 || s.substeps > 1000) return bad("substeps must be in [1, 1000]");
  if (s.iterations < 1 || s.iterations > 100000) return bad("iterations must be in [1, 100000]");
  if (!s.gravity.allFinite()) return bad("gravity must be finite");
  if (!finite_ge0(s.linear_damping)) return bad("linear_damping must be finite and >= 0 (1/s)");
  if (!s.wind.velocity.allFinite()) return bad("wind velocity must be finite");
  if (!finite_ge0(s.wind.gust_amplitude) || !finite_ge0(s.wind.gust_frequency) || !finite_ge0(s.wind.turbulence) ||
      !(std::isfinite(s.wind.turbulence_scale) && s.wind.turbulence_scale > 0))
    return bad("wind gusts and turbulence must be finite and >= 0 (turbulence_scale > 0)");
  if (!finite_ge0(s.wind.air_density) || !finite_ge0(s.wind.drag_coefficient) || !std::isfinite(s.wind.lift_coefficient))
    return bad("wind air density and coefficients must be finite (density, drag >= 0)");
  if (!(std::isfinite(s.stiffness_scale) && s.stiffness_scale > 0)) return bad("stiffness_scale must be finite and > 0");
  if (!(s.inertia_scale >= 0 && s.inertia_scale <= 1)) return bad("inertia_scale must be in [0, 1]");
  if (!(std::isfinite(s.max_dt) && s.max_dt > 0)) return bad("max_dt must be finite and > 0");
  if (s.max_dt_splits < 1 || s.max_dt_splits > 64) return bad("max_dt_splits must be in [1, 64]");
  if (!(s.max_speed > 0)) return bad("max_speed must be > 0 (infinity disables)");
  if (!finite_ge0(s.thickness)) return bad("thickness must be finite and >= 0 (m)");
  if (!finite_ge0(s.static_friction) || !finite_ge0(s.kinetic_friction)) return bad("friction must be finite and >= 0");
  if (!(std::isfinite(s.cg_tolerance) && s.cg_tolerance > 0)) return bad("cg_tolerance must be finite and > 0");
  if (s.kernels != KernelPath::kAuto && s.kernels != KernelPath::kScalar) return bad("kernels must be kAuto or kScalar");
  return {};
}

namespace {

using Clock = std::chrono::steady_clock;
double micros(Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double, std::micro>(b - a).count(); }

}  // namespace

struct Garment::Impl {
  std::shared_ptr<const GarmentAsset> asset;
  GarmentSettings settings;
  std::unique_ptr<detail::Solver> solver;
  detail::WindField wind;
  detail::CollisionStage collision;
  Real stable_step = std::numeric_limits<Real>::infinity();

  // Garment vertex order.
  std::vector<Vec3> out_positions, out_normals, out_velocities, skinned, skinned_prev, skinned_normals;
  // Skinning: one matrix per joint plus the identity slot for world-fixed vertices.
  std::vector<Transform> skin;
  std::vector<DualQuat> dual_quats;
  // Particle order, in the solver's double precision.
  std::vector<detail::SVec3> x, v, x_start, acceleration, kinematic_end, kinematic_velocity;
  std::vector<std::uint32_t> limited;  // dynamic particles with a max distance or a backstop
  // Vertices whose skinned position (or skinned body normal) a step needs: tight vertices,
  // kinematic particles and limited particles; the rest are skinned on reset and teleport only.
  std::vector<std::uint32_t> skin_every_step, normal_every_step;
  // Normals without scattered writes: independent face normals, then a gather per vertex.
  std::vector<Vec3> face_normals;
  std::vector<std::uint32_t> vertex_face_begin, vertex_faces;
  // Proxies.
  std::vector<Transform> proxy_world, world_collider;

  Transform world_prev = Transform::Identity();
  bool initialized = false;
  bool just_reset = false;  // the next step starts the particles with their targets' velocity
  bool velocity_is_physical = true;  // see SubstepContext::velocity_is_physical
  double time = 0;
  StageTimings timings;
  StepStats stats;

  const SpringNetwork& net() const { return asset->network; }

  void configure(const GarmentSettings& s) {
    const bool new_solver = !solver || s.integrator != settings.integrator;
    settings = s;
    if (new_solver) solver = detail::make_solver(s.integrator, net());
    wind = detail::WindField(s.wind);
    stable_step = explicit_stable_step(net(), s.stiffness_scale);
  }

  // Skins every vertex (reset, teleport) or only what a step needs.
  void skin_pose(const Pose& pose, bool every_vertex) {
    const GarmentAsset& a = *asset;
    compute_skin_matrices(a.inverse_bind, pose, Span<Transform>(skin.data(), a.joint_count));
    skin[a.joint_count] = Transform::Identity();
    const bool dqs = settings.skinning == SkinningMethod::kDualQuaternion;
    if (dqs)
      for (std::size_t j = 0; j < skin.size(); ++j) dual_quats[j] = DualQuat::from_transform(skin[j]);
    if (every_vertex) {
      if (dqs)
        skin_dual_quaternion(dual_quats, a.skin, a.mesh.positions, a.bind_body_normals, skinned, skinned_normals);
      else
        skin_linear_blend(skin, a.skin, a.mesh.positions, a.bind_body_normals, skinned, skinned_normals);
      return;
    }
    if (dqs) {
      skin_dual_quaternion_subset(dual_quats, a.skin, a.mesh.positions, {}, skin_every_step, skinned, {});
      skin_dual_quaternion_subset(dual_quats, a.skin, a.mesh.positions, a.bind_body_normals, normal_every_step, skinned,
                                  skinned_normals);
    } else {
      skin_linear_blend_subset(skin, a.skin, a.mesh.positions, {}, skin_every_step, skinned, {});
      skin_linear_blend_subset(skin, a.skin, a.mesh.positions, a.bind_body_normals, normal_every_step, skinned,
                               skinned_normals);
    }
  }

  void place_proxies(const Pose& pose) {
    const std::vector<ColliderProxy>& proxies = asset->proxies;
    for (std::size_t i = 0; i < proxies.size(); ++i)
      proxy_world[i] = proxies[i].joint < 0 ? world_collider[i]
                                            : pose.world * pose.joints[static_cast<std::size_t>(proxies[i].joint)] * proxies[i].local;
  }

  void write_output(Real dt) {
    const SpringNetwork& n = net();
    const std::size_t nv = out_positions.size();
    const Real inv_dt = dt > 0 ? 1 / dt : Real(0);
    for (std::size_t vtx = 0; vtx < nv; ++vtx) {
      const std::int32_t p = n.vertex_particle[vtx];
      if (p >= 0) {
        out_positions[vtx] = x[static_cast<std::size_t>(p)].cast<Real>();
        out_velocities[vtx] = v[static_cast<std::size_t>(p)].cast<Real>();
      } else {
        out_positions[vtx] = skinned[vtx];
        out_velocities[vtx] = (skinned[vtx] - skinned_prev[vtx]) * inv_dt;
      }
    }
  }

  void reset_to(const Pose& pose) {
    skin_pose(pose, true);
    const SpringNetwork& n = net();
    for (std::size_t p = 0; p < n.particle_count(); ++p) {
      x[p] = skinned[n.particle_vertex[p]].cast<detail::SReal>();
      v[p].setZero();
    }
    std::copy(skinned.begin(), skinned.end(), skinned_prev.begin());
    place_proxies(pose);
    collision.set_frame_end(proxy_world);
    collision.collapse_motion();
    world_prev = pose.world;
    initialized = true;
    just_reset = true;
    velocity_is_physical = true;
    write_output(0);
  }

  void compute_wind(Real t) {
    const SpringNetwork& n = net();
    const detail::SVec3 g = settings.gravity.cast<detail::SReal>();
    for (std::uint32_t p = 0; p < n.dynamic_count; ++p) acceleration[p] = g;
    for (const Triangle& tri : n.triangles) {
      const Vec3 a = x[tri.v[0]].cast<Real>(), b = x[tri.v[1]].cast<Real>(), c = x[tri.v[2]].cast<Real>();
      const Vec3 centre = (a + b + c) / 3;
      const Vec3 tri_velocity = ((v[tri.v[0]] + v[tri.v[1]] + v[tri.v[2]]) / 3).cast<Real>();
      const detail::SVec3 f =
          (triangle_aerodynamic_force(wind.settings(), wind.at(centre, t) - tri_velocity, (b - a).cross(c - a)) / 3).cast<detail::SReal>();
      for (std::uint32_t q : tri.v)
        if (q < n.dynamic_count) acceleration[q] += detail::SReal(n.inv_mass[q]) * f;
    }
  }

  // Tethers, max distance and backstop, then the speed clamp; a projection Δx changes v by Δx/h.
  std::uint32_t apply_limits(Real alpha, Real h) {
    const SpringNetwork& n = net();
    const RegionMap& r = asset->regions;
    using detail::SReal;
    using detail::SVec3;
    const SReal inv_h = 1 / SReal(h);
    if (settings.enable_tethers)
      for (const Tether& t : n.tethers) {
        const SVec3 d = x[t.particle] - x[t.anchor];
        const SReal l2 = d.squaredNorm(), max_l = t.max_length;
        if (l2 <= max_l * max_l) continue;
        const SVec3 target = x[t.anchor] + d * (max_l / std::sqrt(l2));
        v[t.particle] += (target - x[t.particle]) * inv_h;
        x[t.particle] = target;
      }
    if (settings.enable_max_distance || settings.enable_backstop)
      for (std::uint32_t p : limited) {
        const std::uint32_t vtx = n.particle_vertex[p];
        const SVec3 anchor = (skinned_prev[vtx] + alpha * (skinned[vtx] - skinned_prev[vtx])).cast<SReal>();
        SVec3 pos = x[p];
        const SReal max_d = r.max_distance[vtx];
        if (settings.enable_max_distance && std::isfinite(max_d)) {
          const SVec3 d = pos - anchor;
          const SReal l2 = d.squaredNorm();
          if (l2 > max_d * max_d) pos = anchor + d * (max_d / std::sqrt(l2));
        }
        const Backstop& b = r.backstop[vtx];
        if (settings.enable_backstop && b.radius > 0) {
          const SVec3 normal = skinned_normals[vtx].cast<SReal>();
          const SVec3 centre = anchor - SReal(b.offset + b.radius) * normal;
          const SVec3 d = pos - centre;
          const SReal l2 = d.squaredNorm(), radius = b.radius;
          if (l2 < radius * radius) {
            const SReal l = std::sqrt(l2);
            pos = centre + (l > 1e-12 ? SVec3(d * (radius / l)) : SVec3(radius * normal));
          }
        }
        v[p] += (pos - x[p]) * inv_h;
        x[p] = pos;
      }
    std::uint32_t clamped = 0;
    const SReal vmax = settings.max_speed, vmax2 = vmax * vmax;
    for (std::uint32_t p = 0; p < n.dynamic_count; ++p) {
      const SReal s2 = v[p].squaredNorm();
      if (s2 > vmax2) {
        v[p] *= vmax / std::sqrt(s2);
        ++clamped;
      }
    }
    return clamped;
  }

  void compute_normals() {
    const std::vector<Triangle>& tris = asset->mesh.triangles;
    for (std::size_t t = 0; t < tris.size(); ++t) {
      const Vec3& a = out_positions[tris[t].v[0]];
      face_normals[t] = (out_positions[tris[t].v[1]] - a).cross(out_positions[tris[t].v[2]] - a);  // |n| = 2·area
    }
    for (std::size_t v = 0; v < out_normals.size(); ++v) {
      Vec3 n = Vec3::Zero();
      for (std::uint32_t k = vertex_face_begin[v]; k < vertex_face_begin[v + 1]; ++k) n += face_normals[vertex_faces[k]];
      const Real len2 = n.squaredNorm();
      if (len2 > Real(1e-30) && len2 <= std::numeric_limits<Real>::max())
        out_normals[v] = n / std::sqrt(len2);
      else if (n.allFinite() && len2 > 0)  // huge geometry: the square overflowed, rescale first
        out_normals[v] = (n / n.cwiseAbs().maxCoeff()).normalized();
      else  // degenerate, or a cross product that overflowed itself: no direction to give
        out_normals[v].setZero();
    }
  }

  // Finite in double is not enough: the output is float, and a state beyond ~1e38 would reach
  // the user as infinity.
  bool state_finite() const {
    for (std::uint32_t p = 0; p < net().dynamic_count; ++p)
      if (!all_finite_below(x[p], kMaxMagnitude) || !all_finite_below(v[p], kMaxMagnitude)) return false;
    return true;
  }
};

Garment::Garment(std::unique_ptr<Impl> impl) : m_impl(std::move(impl)) {}
Garment::Garment(Garment&&) noexcept = default;
Garment& Garment::operator=(Garment&&) noexcept = default;
Garment::~Garment() = default;

Result<Garment> Garment::create(std::shared_ptr<const GarmentAsset> asset, const GarmentSettings& settings) {
  if (!asset) return make_error(ErrorCode::kInvalidArgument, "Garment::create: asset is null");
  if (Status s = validate_settings(settings); !s) return s.error();
  auto impl = std::make_unique<Impl>();
  impl->asset = std::move(asset);
  const GarmentAsset& a = *impl->asset;
  const std::size_t nv = a.vertex_count();
  const std::size_t np = a.network.particle_count();
  const std::size_t nk = np - a.network.dynamic_count;
  if (a.skin.size() != nv || a.bind_body_normals.size() != nv || a.network.vertex_particle.size() != nv ||
      a.inverse_bind.size() != a.joint_count)
    return make_error(ErrorCode::kInvalidArgument, "Garment::create: the asset is inconsistent (not made by build_*)");
  impl->configure(settings);
  for (std::vector<Vec3>* buf : {&impl->out_positions, &impl->out_normals, &impl->out_velocities, &impl->skinned,
                                 &impl->skinned_prev, &impl->skinned_normals})
    buf->assign(nv, Vec3::Zero());
  impl->skin.assign(a.joint_count + 1, Transform::Identity());
  impl->dual_quats.assign(a.joint_count + 1, DualQuat{});
  for (std::vector<detail::SVec3>* buf : {&impl->x, &impl->v, &impl->x_start}) buf->assign(np, detail::SVec3::Zero());
  impl->acceleration.assign(a.network.dynamic_count, detail::SVec3::Zero());
  impl->kinematic_end.assign(nk, detail::SVec3::Zero());
  impl->kinematic_velocity.assign(nk, detail::SVec3::Zero());
  for (std::uint32_t p = 0; p < a.network.dynamic_count; ++p) {
    const std::uint32_t vtx = a.network.particle_vertex[p];
    if (std::isfinite(a.regions.max_distance[vtx]) || a.regions.backstop[vtx].radius > 0) impl->limited.push_back(p);
  }
  // Skin subsets: the limited particles (normals too where a backstop needs them), the kinematic
  // ones and the tight vertices (not particles). Only the positions' subset carries the last two.
  for (std::uint32_t p : impl->limited) {
    const std::uint32_t vtx = a.network.particle_vertex[p];
    if (a.regions.backstop[vtx].radius > 0)
      impl->normal_every_step.push_back(vtx);
    else
      impl->skin_every_step.push_back(vtx);
  }
  for (std::size_t p = a.network.dynamic_count; p < np; ++p) impl->skin_every_step.push_back(a.network.particle_vertex[p]);
  for (std::uint32_t vtx = 0; vtx < nv; ++vtx)
    if (a.network.vertex_particle[vtx] < 0) impl->skin_every_step.push_back(vtx);
  impl->proxy_world.assign(a.proxies.size(), Transform::Identity());
  impl->world_collider.resize(a.proxies.size());
  for (std::size_t i = 0; i < a.proxies.size(); ++i) impl->world_collider[i] = a.proxies[i].local;
  if (Status s = impl->collision.init(a); !s) return s.error();
  // Rest state until the first step resets to its pose.
  for (std::size_t p = 0; p < np; ++p) impl->x[p] = a.network.rest_positions[p].cast<detail::SReal>();
  impl->face_normals.resize(a.mesh.triangles.size());
  impl->vertex_face_begin.assign(nv + 1, 0);
  for (const Triangle& t : a.mesh.triangles)
    for (std::uint32_t v : t.v) ++impl->vertex_face_begin[v + 1];
  for (std::size_t v = 0; v < nv; ++v) impl->vertex_face_begin[v + 1] += impl->vertex_face_begin[v];
  impl->vertex_faces.resize(impl->vertex_face_begin[nv]);
  std::vector<std::uint32_t> fill(impl->vertex_face_begin.begin(), impl->vertex_face_begin.end() - 1);
  for (std::size_t t = 0; t < a.mesh.triangles.size(); ++t)
    for (std::uint32_t v : a.mesh.triangles[t].v) impl->vertex_faces[fill[v]++] = static_cast<std::uint32_t>(t);
  impl->out_positions = a.mesh.positions;
  impl->skinned = a.mesh.positions;
  impl->skinned_prev = a.mesh.positions;
  impl->compute_normals();
  return Garment(std::move(impl));
}

Status Garment::set_settings(const GarmentSettings& settings) {
  if (Status s = validate_settings(settings); !s) return s;
  m_impl->configure(settings);
  return {};
}

const GarmentSettings& Garment::settings() const { return m_impl->settings; }
const GarmentAsset& Garment::asset() const { return *m_impl->asset; }
const std::shared_ptr<const GarmentAsset>& Garment::shared_asset() const { return m_impl->asset; }

StepResult Garment::step(const Pose& pose, Real dt) {
  Impl& m = *m_impl;
  const auto t0 = Clock::now();
  StepResult result;
  if (!validate_pose(pose, m.asset->joint_count)) {  // allocates only on this error path
    result.status = StepStatus::kInvalidPose;
    result.message = "pose: wrong joint count, or a transform not finite or beyond 1e15 (see validate_pose)";
    return result;
  }
  if (!(std::isfinite(dt) && dt > 0)) {
    result.status = StepStatus::kInvalidDt;
    result.message = "dt must be finite and > 0";
    return result;
  }
  const GarmentSettings& s = m.settings;
  std::uint32_t warnings = kWarnNone;
  // A frame hitch: split into more substeps over the same motion, or clamp.
  int splits = 1;
  Real sim_dt = dt;
  if (dt > s.max_dt) {
    if (s.dt_policy == DtPolicy::kSplit) {
      // In double and clamped before the cast: dt / max_dt can overflow float (and int).
      const double wanted = std::ceil(static_cast<double>(dt) / s.max_dt);
      splits = static_cast<int>(std::min(wanted, static_cast<double>(s.max_dt_splits) + 1));
      warnings |= kWarnDtSplit;
      if (splits > s.max_dt_splits) {
        splits = s.max_dt_splits;
        sim_dt = s.max_dt * Real(splits);
        warnings |= kWarnDtClamped;
      }
    } else {
      sim_dt = s.max_dt;
      warnings |= kWarnDtClamped;
    }
  }
  const bool first_step = !m.initialized;  // no previous pose: nothing moves this step
  if (first_step) m.reset_to(pose);
  m.stats = StepStats{};

  // Skin: targets for tight vertices, control points, max distances and backstops (every vertex
  // on the step after a reset, whose particles take their targets' velocity).
  m.skin_pose(pose, m.just_reset && !first_step);
  const auto t_skin = Clock::now();

  const SpringNetwork& net = m.net();
  // After a reset the cloth moves with the character: the particles take their targets' velocity.
  if (m.just_reset && !first_step) {
    for (std::uint32_t p = 0; p < net.dynamic_count; ++p) {
      const std::uint32_t vtx = net.particle_vertex[p];
      m.v[p] = ((m.skinned[vtx] - m.skinned_prev[vtx]) / sim_dt).cast<detail::SReal>();
    }
    m.just_reset = false;
    m.velocity_is_physical = true;
  }
  // Proxies follow their joints; the broadphase decides which clusters each can reach.
  const bool collide = s.enable_collision && !m.collision.idle();
  m.place_proxies(pose);
  m.collision.set_frame_end(m.proxy_world);
  // Inertia scale: a share (1 − scale) of the character's world motion carries everything at once
  // (particles, the targets' and the proxies' start), so only the rest of it is felt as motion.
  if (s.inertia_scale < 1) {
    const Transform carry = detail::interpolate_transform(Transform::Identity(), pose.world * m.world_prev.inverse(),
                                                          1 - s.inertia_scale);
    const Eigen::Transform<detail::SReal, 3, Eigen::Affine> carry_sim = carry.cast<detail::SReal>();
    const std::uint16_t world_slot = static_cast<std::uint16_t>(m.asset->joint_count);  // pinned in the world: stays
    for (std::size_t p = 0; p < net.particle_count(); ++p) {
      if (p >= net.dynamic_count && m.asset->skin[net.particle_vertex[p]].joints[0] == world_slot) continue;
      m.x[p] = carry_sim * m.x[p];
      m.v[p] = carry_sim.linear() * m.v[p];
    }
    for (std::size_t v = 0; v < m.skinned_prev.size(); ++v)
      if (m.asset->skin[v].joints[0] != world_slot) m.skinned_prev[v] = carry * m.skinned_prev[v];
    m.collision.carry_start(carry);
  }
  if (collide) m.collision.broadphase(net, m.x.data(), m.v.data(), sim_dt, s, warnings);
  const auto t_proxies = Clock::now();

  const int substeps = s.substeps * splits;
  const Real h = sim_dt / Real(substeps);
  const detail::SReal h_sim = detail::SReal(sim_dt) / detail::SReal(substeps);
  const bool explicit_integrator = s.integrator == Integrator::kExplicitEuler ||
                                   s.integrator == Integrator::kSymplecticEuler || s.integrator == Integrator::kVerlet;
  if (explicit_integrator && h > m.stable_step) warnings |= kWarnExplicitUnstable;
  const bool windy = s.wind.active() && net.dynamic_count > 0;
  const std::size_t nd = net.dynamic_count;
  std::uint32_t clamped = 0;
  double collide_us = 0;
  detail::SubstepContext ctx;
  ctx.network = &net;
  ctx.settings = &s;
  ctx.h = h_sim;
  ctx.x = m.x.data();
  ctx.v = m.v.data();
  ctx.x_start = m.x_start.data();
  ctx.kinematic_end = m.kinematic_end.data();
  ctx.kinematic_velocity = m.kinematic_velocity.data();
  ctx.acceleration = windy ? m.acceleration.data() : nullptr;
  ctx.contact_normals = collide ? m.collision.contact_normals() : nullptr;
  ctx.held_depth = collide ? m.collision.held_depth() : nullptr;
  for (int k = 0; k < substeps; ++k) {
    const Real a0 = Real(k) / Real(substeps), a1 = Real(k + 1) / Real(substeps);
    for (std::size_t q = nd; q < net.particle_count(); ++q) {
      const std::uint32_t vtx = net.particle_vertex[q];
      const detail::SVec3 end = (m.skinned_prev[vtx] + a1 * (m.skinned[vtx] - m.skinned_prev[vtx])).cast<detail::SReal>();
      m.kinematic_velocity[q - nd] = (end - m.x[q]) / h_sim;
      m.kinematic_end[q - nd] = end;
    }
    std::copy(m.x.begin(), m.x.end(), m.x_start.begin());
    if (windy) m.compute_wind(static_cast<Real>(m.time) + a0 * sim_dt);
    ctx.velocity_is_physical = m.velocity_is_physical;
    m.solver->substep(ctx);
    m.velocity_is_physical = false;
    m.stats.solver_iterations += m.solver->iterations_run;
    if (!m.solver->converged) warnings |= kWarnSolverNotConverged;
    clamped = std::max(clamped, m.apply_limits(a1, h));
    if (collide) {
      const auto tc = Clock::now();
      m.collision.place_substep(a0, a1);
      m.collision.collide(net, m.x.data(), m.v.data(), m.x_start.data(), h, s, m.stats, warnings);
      collide_us += micros(tc, Clock::now());
    }
  }
  m.stats.substeps = static_cast<std::uint32_t>(substeps);
  if (clamped > 0) warnings |= kWarnSpeedClamped;
  // Divergence: non-finite state, or most of the cloth at the speed limit.
  if (!m.state_finite() || (nd > 0 && clamped * 4 > nd && std::isfinite(s.max_speed))) {
    warnings |= kWarnUnstableReset;
    m.reset_to(pose);
  }
  const auto t_solve = Clock::now();

  m.write_output(sim_dt);  // uses skinned_prev for the tight vertices' velocities
  std::copy(m.skinned.begin(), m.skinned.end(), m.skinned_prev.begin());
  m.compute_normals();
  const auto t_end = Clock::now();
  m.world_prev = pose.world;
  m.time += sim_dt;

  m.timings.skin_us = micros(t0, t_skin);
  m.timings.proxies_us = micros(t_skin, t_proxies);
  m.timings.collide_us = collide_us;
  m.timings.solve_us = micros(t_proxies, t_solve) - collide_us;
  m.timings.normals_us = micros(t_solve, t_end);
  m.timings.total_us = micros(t0, t_end);
  result.warnings = warnings;
  return result;
}

Status Garment::reset(const Pose& pose) {
  if (Status s = validate_pose(pose, m_impl->asset->joint_count); !s) return s;
  m_impl->reset_to(pose);
  m_impl->compute_normals();
  return {};
}

Status Garment::teleport(const Pose& pose) {
  Impl& m = *m_impl;
  if (Status s = validate_pose(pose, m.asset->joint_count); !s) return s;
  if (!m.initialized) return reset(pose);
  const Transform delta = pose.world * m.world_prev.inverse();
  const Eigen::Transform<detail::SReal, 3, Eigen::Affine> carry = delta.cast<detail::SReal>();
  const Eigen::Matrix<detail::SReal, 3, 3> r =
      detail::interpolate_transform(Transform::Identity(), delta, 1).linear().cast<detail::SReal>();
  const SpringNetwork& net = m.net();
  for (std::size_t p = 0; p < net.dynamic_count; ++p) {
    m.x[p] = carry * m.x[p];
    m.v[p] = r * m.v[p];
  }
  m.skin_pose(pose, true);
  for (std::size_t q = net.dynamic_count; q < net.particle_count(); ++q) {
    m.x[q] = m.skinned[net.particle_vertex[q]].cast<detail::SReal>();
    m.v[q] = r * m.v[q];
  }
  std::copy(m.skinned.begin(), m.skinned.end(), m.skinned_prev.begin());
  m.place_proxies(pose);
  m.collision.set_frame_end(m.proxy_world);
  m.collision.collapse_motion();
  m.world_prev = pose.world;
  m.write_output(0);
  m.compute_normals();
  return {};
}

Span<const Vec3> Garment::positions() const { return m_impl->out_positions; }
Span<const Vec3> Garment::normals() const { return m_impl->out_normals; }
Span<const Vec3> Garment::velocities() const { return m_impl->out_velocities; }
Span<const Vec3> Garment::skinned_positions() const { return m_impl->skinned; }

namespace {
Status copy_strided(const std::vector<Vec3>& src, void* dst, std::size_t stride, std::size_t capacity) {
  if (dst == nullptr) return make_error(ErrorCode::kInvalidArgument, "destination is null");
  if (stride < 3 * sizeof(float)) return make_error(ErrorCode::kInvalidArgument, "stride must be >= 12 bytes");
  if (src.empty()) return {};
  if (capacity < (src.size() - 1) * stride + 3 * sizeof(float))
    return make_error(ErrorCode::kInvalidArgument, "destination is too small for " + std::to_string(src.size()) + " vertices");
  auto* out = static_cast<unsigned char*>(dst);
  for (std::size_t i = 0; i < src.size(); ++i) {
    const float xyz[3] = {src[i].x(), src[i].y(), src[i].z()};
    std::memcpy(out + i * stride, xyz, sizeof(xyz));
  }
  return {};
}
}  // namespace

Status Garment::copy_positions(void* dst, std::size_t stride_bytes, std::size_t capacity_bytes) const {
  return copy_strided(m_impl->out_positions, dst, stride_bytes, capacity_bytes);
}
Status Garment::copy_normals(void* dst, std::size_t stride_bytes, std::size_t capacity_bytes) const {
  return copy_strided(m_impl->out_normals, dst, stride_bytes, capacity_bytes);
}

Status Garment::set_velocities(Span<const Vec3> velocities) {
  Impl& m = *m_impl;
  if (velocities.size() != m.out_positions.size())
    return make_error(ErrorCode::kInvalidArgument, "set_velocities needs one velocity per garment vertex");
  for (const Vec3& vel : velocities)
    if (!vel.allFinite()) return make_error(ErrorCode::kInvalidArgument, "set_velocities: non-finite velocity");
  const SpringNetwork& net = m.net();
  for (std::uint32_t p = 0; p < net.dynamic_count; ++p) m.v[p] = velocities[net.particle_vertex[p]].cast<detail::SReal>();
  m.just_reset = false;  // the caller's velocities win over "move with the character"
  m.velocity_is_physical = true;
  m.write_output(0);
  return {};
}

Status Garment::set_world_collider(std::size_t proxy, const Transform& shape_to_world) {
  Impl& m = *m_impl;
  if (proxy >= m.asset->proxies.size()) return make_error(ErrorCode::kInvalidArgument, "no such proxy");
  if (m.asset->proxies[proxy].joint >= 0)
    return make_error(ErrorCode::kInvalidArgument, "proxy is bound to a joint; it follows the pose");
  if (!shape_to_world.matrix().allFinite()) return make_error(ErrorCode::kInvalidArgument, "non-finite transform");
  m.world_collider[proxy] = shape_to_world;
  return {};
}

// --- saved state --------------------------------------------------------------------------------

namespace {

constexpr std::uint32_t kStateMagic = detail::make_tag("CLST");
constexpr std::uint32_t kStateVersion = 1;

// What ties a state to its asset: the sizes, and a hash of the rest shape and the springs.
std::uint64_t asset_fingerprint(const GarmentAsset& a) {
  std::vector<std::uint8_t> bytes;
  detail::ByteWriter w(bytes, 0, 0);
  for (std::size_t n : {a.vertex_count(), a.network.particle_count(), std::size_t(a.network.dynamic_count), a.proxies.size(),
                        a.joint_count, a.network.spring_count()})
    w.u64(n);
  for (const Vec3& p : a.network.rest_positions)
    for (int c = 0; c < 3; ++c) w.f32(p[c]);
  return detail::fnv1a(bytes.data(), bytes.size());
}

template <class V>
void write_vectors(detail::ByteWriter& w, const std::vector<V>& values) {
  w.u32(static_cast<std::uint32_t>(values.size()));
  for (const V& v : values)
    for (int c = 0; c < 3; ++c) {
      if constexpr (std::is_same_v<typename V::Scalar, double>)
        w.f64(v[c]);
      else
        w.f32(v[c]);
    }
}

// Reads exactly `expected` vectors (a size mismatch is another asset or a corrupt file).
template <class V>
bool read_vectors(detail::ByteReader& r, std::size_t expected, std::vector<V>& values) {
  constexpr std::size_t bytes = 3 * sizeof(typename V::Scalar);
  if (r.count(bytes) != expected || !r.ok()) return false;
  values.resize(expected);
  for (V& v : values)
    for (int c = 0; c < 3; ++c) {
      if constexpr (std::is_same_v<typename V::Scalar, double>)
        v[c] = r.f64();
      else
        v[c] = r.f32();
    }
  return r.ok();
}

void write_transform(detail::ByteWriter& w, const Transform& t) {
  for (int i = 0; i < 12; ++i) w.f32(t.matrix()(i % 3, i / 3));
}
Transform read_transform(detail::ByteReader& r) {
  Transform t = Transform::Identity();
  for (int i = 0; i < 12; ++i) t.matrix()(i % 3, i / 3) = r.f32();
  return t;
}

bool read_transforms(detail::ByteReader& r, std::size_t expected, std::vector<Transform>& out) {
  if (r.count(48) != expected || !r.ok()) return false;
  out.resize(expected);
  for (Transform& t : out) t = read_transform(r);
  return r.ok();
}

}  // namespace

Status Garment::save_state(std::vector<std::uint8_t>& out) const {
  const Impl& m = *m_impl;
  out.clear();
  detail::ByteWriter w(out, kStateMagic, kStateVersion);
  w.begin_section(detail::make_tag("ASST"));
  w.u64(asset_fingerprint(*m.asset));
  w.end_section();
  w.begin_section(detail::make_tag("PART"));
  write_vectors(w, m.x);
  write_vectors(w, m.v);
  w.end_section();
  w.begin_section(detail::make_tag("TARG"));
  write_vectors(w, m.skinned);
  write_vectors(w, m.skinned_prev);
  write_vectors(w, m.out_velocities);
  w.end_section();
  w.begin_section(detail::make_tag("PROX"));
  const Span<const Transform> end = m.collision.end_transforms();
  w.u32(static_cast<std::uint32_t>(end.size()));
  for (const Transform& t : end) write_transform(w, t);
  w.u32(static_cast<std::uint32_t>(m.world_collider.size()));
  for (const Transform& t : m.world_collider) write_transform(w, t);
  w.u32(static_cast<std::uint32_t>(m.proxy_world.size()));
  for (const Transform& t : m.proxy_world) write_transform(w, t);
  w.end_section();
  w.begin_section(detail::make_tag("CONT"));
  const Span<const Vec3> contacts = m.collision.contacts();
  write_vectors(w, std::vector<Vec3>(contacts.begin(), contacts.end()));
  w.end_section();
  w.begin_section(detail::make_tag("CLCK"));
  w.f64(m.time);
  write_transform(w, m.world_prev);
  w.u8(m.initialized ? 1 : 0);
  w.u8(m.just_reset ? 1 : 0);
  w.u8(m.velocity_is_physical ? 1 : 0);
  w.end_section();
  w.finish();
  return {};
}

Status Garment::restore_state(Span<const std::uint8_t> data) {
  Impl& m = *m_impl;
  detail::ByteReader r(data.data(), data.size());
  if (Status s = r.open(kStateMagic, kStateVersion, "garment state"); !s) return s;
  const GarmentAsset& a = *m.asset;
  const std::size_t nv = a.vertex_count(), np = a.network.particle_count(), nproxy = a.proxies.size();
  std::vector<detail::SVec3> x, v;
  std::vector<Vec3> skinned, skinned_prev, velocities, contacts;
  std::vector<Transform> end, world_collider, proxy_world;
  Transform world_prev = Transform::Identity();
  double time = 0;
  std::uint8_t flags[3] = {0, 0, 0};
  // Each of the six sections exactly once, the asset's first.
  const std::uint32_t tags[6] = {detail::make_tag("ASST"), detail::make_tag("PART"), detail::make_tag("TARG"),
                                 detail::make_tag("PROX"), detail::make_tag("CONT"), detail::make_tag("CLCK")};
  unsigned seen = 0;
  std::uint32_t tag = 0;
  while (r.next_section(tag)) {
    const int k = static_cast<int>(std::find(tags, tags + 6, tag) - tags);
    if (k == 6 || (seen >> k & 1u) || (k > 0 && !(seen & 1u))) break;
    bool ok = true;
    switch (k) {
      case 0:
        if (r.u64() != asset_fingerprint(a)) return make_error(ErrorCode::kInvalidArgument, "garment state: saved from another asset");
        break;
      case 1: ok = read_vectors(r, np, x) && read_vectors(r, np, v); break;
      case 2: ok = read_vectors(r, nv, skinned) && read_vectors(r, nv, skinned_prev) && read_vectors(r, nv, velocities); break;
      case 3:
        ok = read_transforms(r, nproxy, end) && read_transforms(r, nproxy, world_collider) &&
             read_transforms(r, nproxy, proxy_world);
        break;
      case 4: ok = read_vectors(r, a.network.dynamic_count, contacts); break;
      default:
        time = r.f64();
        world_prev = read_transform(r);
        for (std::uint8_t& f : flags) f = r.u8();
    }
    if (!ok || !r.end_section()) break;
    seen |= 1u << k;
  }
  if (!r.ok() || seen != 0x3f) return make_error(ErrorCode::kParseError, "garment state: corrupt or incomplete");
  m.x = std::move(x);
  m.v = std::move(v);
  m.skinned = std::move(skinned);
  m.skinned_prev = std::move(skinned_prev);
  m.collision.restore(end, contacts);
  m.world_collider = std::move(world_collider);
  m.proxy_world = std::move(proxy_world);
  m.time = time;
  m.world_prev = world_prev;
  m.initialized = flags[0] != 0;
  m.just_reset = flags[1] != 0;
  m.velocity_is_physical = flags[2] != 0;
  m.write_output(0);
  m.out_velocities = std::move(velocities);
  m.compute_normals();
  return {};
}

Span<const Transform> Garment::proxy_transforms() const { return m_impl->proxy_world; }
const StageTimings& Garment::timings() const { return m_impl->timings; }
const StepStats& Garment::stats() const { return m_impl->stats; }
double Garment::time() const { return m_impl->time; }

}  // namespace clothsim
