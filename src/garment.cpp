// SPDX-License-Identifier: MIT
//
// Per instance: Garment::create, the settings, and the calls that reach the pipeline
// (pipeline.cpp) and the saved state (state_io.cpp).
#include "clothsim/garment.h"

#include <cmath>
#include <string>

#include "detail/copy_strided.h"
#include "detail/mesh_boundary.h"
#include "simulation.h"

namespace clothsim {

Status cook_asset(GarmentAsset& asset) {
  if (Status s = validate_asset(asset); !s) return s;
  asset.cooked = detail::cook_simulation_asset(asset);
  return {};
}

struct Garment::Impl : detail::Simulation {};

Garment::Garment(std::unique_ptr<Impl> impl) : m_impl(std::move(impl)) {}
Garment::Garment(Garment&&) noexcept = default;
Garment& Garment::operator=(Garment&&) noexcept = default;
Garment::~Garment() = default;

Result<Garment> Garment::create(std::shared_ptr<const GarmentAsset> asset, const GarmentSettings& settings) {
  if (!asset) return make_error(ErrorCode::kInvalidArgument, "Garment::create: asset is null");
  if (Status s = validate_settings(settings); !s) return s.error();
  const GarmentAsset& a = *asset;
  auto impl = std::make_unique<Impl>();
  if (a.cooked) {  // validated when it was cooked
    if (!detail::matches(*a.cooked, a))
      return make_error(ErrorCode::kInvalidArgument, "Garment::create: the asset changed after it was cooked (call cook_asset)");
    impl->cooked = a.cooked;
  } else {  // made by hand without cooking: this garment cooks a private copy
    if (Status s = validate_asset(a); !s) return make_error(s.error().code, "Garment::create: " + s.message());
    impl->cooked = detail::cook_simulation_asset(a);
  }
  impl->asset = std::move(asset);
  if (Status s = detail::create(*impl, settings); !s) return s.error();
  return Garment(std::move(impl));
}

Status Garment::set_settings(const GarmentSettings& settings) {
  if (Status s = validate_settings(settings); !s) return s;
  return detail::configure(*m_impl, settings);
}

const GarmentSettings& Garment::settings() const { return m_impl->settings; }
const GarmentAsset& Garment::asset() const { return *m_impl->asset; }
const std::shared_ptr<const GarmentAsset>& Garment::shared_asset() const { return m_impl->asset; }

namespace {

StepResult checked_step(detail::Simulation& m, const Pose& pose, Real dt, JobSystem* jobs) {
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
  return detail::step(m, pose, dt, jobs);
}

}  // namespace

StepResult Garment::step(const Pose& pose, Real dt) { return checked_step(*m_impl, pose, dt, nullptr); }

StepResult Garment::step(const Pose& pose, Real dt, JobSystem& jobs) { return checked_step(*m_impl, pose, dt, &jobs); }

Status Garment::reset(const Pose& pose, ResetMode mode) {
  if (Status s = validate_pose(pose, m_impl->asset->joint_count); !s) return s;
  if (mode == ResetMode::kEaseIn && detail::needs_ease_in(*m_impl, pose)) {
    detail::ease_in(*m_impl);
    return {};
  }
  detail::reset(*m_impl, pose);
  const detail::StageInput in = m_impl->input();
  detail::all_normals(in, m_impl->scratch, m_impl->state);
  return {};
}

Status Garment::teleport(const Pose& pose) {
  if (Status s = validate_pose(pose, m_impl->asset->joint_count); !s) return s;
  if (!m_impl->state.initialized) return reset(pose);
  detail::teleport(*m_impl, pose);
  return {};
}

// Before the first step or reset, the rest pose (the asset's own arrays: nothing to copy).
Span<const Vec3> Garment::positions() const {
  return m_impl->state.initialized ? Span<const Vec3>(m_impl->state.positions) : Span<const Vec3>(m_impl->asset->mesh.positions);
}
Span<const Vec3> Garment::normals() const {
  return m_impl->state.initialized ? Span<const Vec3>(m_impl->state.normals) : Span<const Vec3>(m_impl->cooked->rest_normals);
}
Span<const Vec3> Garment::velocities() const {
  return m_impl->state.initialized ? Span<const Vec3>(m_impl->state.velocities) : Span<const Vec3>(m_impl->cooked->rest_velocities);
}
Span<const Vec3> Garment::skinned_positions() const {
  return m_impl->state.initialized ? Span<const Vec3>(m_impl->state.skinned) : Span<const Vec3>(m_impl->asset->mesh.positions);
}

DVec3 Garment::origin() const { return m_impl->state.origin; }

Status Garment::copy_world_positions(Span<DVec3> out) const {
  const Span<const Vec3> x = positions();
  if (out.size() != x.size())
    return make_error(ErrorCode::kInvalidArgument, "copy_world_positions: " + std::to_string(out.size()) + " entries for " +
                                                       std::to_string(x.size()) + " vertices");
  const DVec3 o = m_impl->state.origin;
  for (std::size_t v = 0; v < x.size(); ++v) out[v] = o + x[v].cast<double>();
  return {};
}

Status Garment::copy_positions(void* dst, std::size_t stride_bytes, std::size_t capacity_bytes) const {
  return detail::copy_strided(positions(), dst, stride_bytes, capacity_bytes);
}
Status Garment::copy_normals(void* dst, std::size_t stride_bytes, std::size_t capacity_bytes) const {
  return detail::copy_strided(normals(), dst, stride_bytes, capacity_bytes);
}

namespace {

// set_velocities' and set_positions' input: after the first step or reset (which would overwrite
// it: `first_step` says how), one finite value per garment vertex.
Status check_particle_override(const detail::SimulationState& st, Span<const Vec3> values, const char* call, const char* what,
                               const char* first_step) {
  if (!st.initialized)
    return make_error(ErrorCode::kInvalidArgument, std::string(call) + ": the garment has not stepped or been reset yet (the first step " +
                                                       first_step + ", which would overwrite them)");
  if (values.size() != st.positions.size())
    return make_error(ErrorCode::kInvalidArgument, std::string(call) + " needs one " + what + " per garment vertex");
  for (const Vec3& value : values)
    if (!value.allFinite()) return make_error(ErrorCode::kInvalidArgument, std::string(call) + ": non-finite " + what);
  return {};
}

}  // namespace

Status Garment::set_velocities(Span<const Vec3> velocities) {
  detail::SimulationState& st = m_impl->state;
  if (Status s = check_particle_override(st, velocities, "set_velocities", "velocity", "starts from rest"); !s) return s;
  const SpringNetwork& net = m_impl->asset->network;
  for (std::uint32_t p = 0; p < net.dynamic_count; ++p) st.v[p] = velocities[net.particle_vertex[p]].cast<detail::SReal>();
  st.just_reset = false;  // the caller's velocities win over "move with the character"
  st.velocity_is_physical = true;
  detail::write_output(m_impl->input(), {0, st.positions.size()}, 0, st);
  return {};
}

Status Garment::set_positions(Span<const Vec3> positions) {
  detail::SimulationState& st = m_impl->state;
  if (Status s = check_particle_override(st, positions, "set_positions", "position", "places every particle"); !s) return s;
  const SpringNetwork& net = m_impl->asset->network;
  for (std::uint32_t p = 0; p < net.dynamic_count; ++p) {
    const std::uint32_t vtx = net.particle_vertex[p];
    st.x[p] = positions[vtx].cast<detail::SReal>();
    st.positions[vtx] = positions[vtx];
  }
  st.self_touching = true;  // the cloth moved outside the solver: self-collision looks again at once
  const detail::StageInput in = m_impl->input();
  detail::all_normals(in, m_impl->scratch, st);
  return {};
}

Status Garment::set_world_proxy(std::size_t proxy, const Transform& shape_to_world) {
  const GarmentAsset& a = *m_impl->asset;
  if (proxy >= a.proxies.size()) return make_error(ErrorCode::kInvalidArgument, "no such proxy");
  if (a.proxies[proxy].joint != kWorldJoint)
    return make_error(ErrorCode::kInvalidArgument, "proxy is bound to a joint; it follows the pose");
  if (!shape_to_world.matrix().allFinite()) return make_error(ErrorCode::kInvalidArgument, "non-finite transform");
  m_impl->state.world_proxies[proxy] = shape_to_world;
  return {};
}

void Garment::set_world_colliders(const WorldColliders* world) { m_impl->world = world; }
const WorldColliders* Garment::world_colliders() const { return m_impl->world; }

Status Garment::set_body_collider(std::shared_ptr<const BodyColliderMesh> body) {
  if (body) {
    if (Status s = validate_body_collider(*body); !s) return s;
    if (body->joint_count != m_impl->asset->joint_count)
      return make_error(ErrorCode::kInvalidArgument, "set_body_collider: made for " + std::to_string(body->joint_count) +
                                                         " joints, the garment's skeleton has " +
                                                         std::to_string(m_impl->asset->joint_count));
    // 2 mm beyond the thickness: the crossing test keeps particles out, and more depth costs
    // (benchmarks/results/2026-12-24-body-collider.md).
    m_impl->body_surface.init(body->positions, body->triangles, false, Real(0.002));
  }
  m_impl->body_mesh = std::move(body);
  return {};
}
const std::shared_ptr<const BodyColliderMesh>& Garment::body_collider() const { return m_impl->body_mesh; }

Status Garment::set_inner_layers(Span<const Garment* const> inner) {
  for (std::size_t i = 0; i < inner.size(); ++i) {
    if (inner[i] == nullptr) return make_error(ErrorCode::kInvalidArgument, "set_inner_layers: layer " + std::to_string(i) + " is null");
    if (inner[i] == this) return make_error(ErrorCode::kInvalidArgument, "set_inner_layers: a garment cannot be under itself");
    for (std::size_t j = 0; j < i; ++j)
      if (inner[j] == inner[i])
        return make_error(ErrorCode::kInvalidArgument, "set_inner_layers: layer " + std::to_string(i) + " is listed twice");
  }
  m_impl->inner_layers.clear();
  m_impl->inner_layers.resize(inner.size());
  for (std::size_t i = 0; i < inner.size(); ++i) {
    detail::Simulation::InnerLayer& layer = m_impl->inner_layers[i];
    layer.garment = inner[i]->m_impl.get();
    const GarmentAsset& a = *layer.garment->asset;
    // 5 cm: a particle can come under an inner garment without crossing it, through its hem as
    // the hem moves over it; anything behind its cloth is under it, and is put back out (at 2
    // and 3 cm a cape still ended 1-2 vertices under a tube on the walking mannequin).
    layer.surface.init(a.mesh.positions, detail::wound_away_from_body(a), true, Real(0.05));
  }
  return {};
}

Status Garment::save_state(std::vector<std::uint8_t>& out) const { return detail::save_state(*m_impl, out); }
Status Garment::restore_state(Span<const std::uint8_t> data) { return detail::restore_state(*m_impl, data); }

Span<const Transform> Garment::proxy_transforms() const { return m_impl->state.proxy_world; }
void Garment::debug_draw(DebugRenderer& renderer, const DebugDrawSettings& what) const { detail::debug_draw(*m_impl, renderer, what); }
const StageTimings& Garment::timings() const { return m_impl->timings; }
const StepStats& Garment::stats() const { return m_impl->stats; }
double Garment::time() const { return m_impl->state.time; }

}  // namespace clothsim
