// SPDX-License-Identifier: MIT
#include "clothsim/lod.h"

#include <algorithm>
#include <string>

#include "detail/embedded_points.h"

namespace clothsim {

Result<GarmentLod> GarmentLod::create(std::vector<std::shared_ptr<const GarmentAsset>> levels, const TriangleMesh& render,
                                      const LodSettings& settings) {
  if (settings.blend_steps < 0) return make_error(ErrorCode::kInvalidArgument, "lod: blend_steps must be >= 0");
  if (levels.empty()) return make_error(ErrorCode::kInvalidArgument, "lod: no level");
  for (std::size_t i = 0; i < levels.size(); ++i) {
    if (!levels[i]) return make_error(ErrorCode::kInvalidArgument, "lod: level " + std::to_string(i) + " is null");
    if (levels[i]->joint_count != levels[0]->joint_count)
      return make_error(ErrorCode::kInvalidArgument, "lod: level " + std::to_string(i) + " has " +
                                                         std::to_string(levels[i]->joint_count) + " joints, level 0 has " +
                                                         std::to_string(levels[0]->joint_count));
  }
  GarmentLod lod;
  std::size_t largest = 0;
  RenderMeshSettings flat = settings.render;  // the carry between levels interpolates on flat triangles
  flat.curved = false;
  for (std::size_t i = 0; i < levels.size(); ++i) {
    Result<Garment> garment = Garment::create(levels[i], settings.garment);
    if (!garment) return make_error(garment.error().code, "lod: level " + std::to_string(i) + ": " + garment.message());
    Result<RenderMesh> drawn = RenderMesh::create(levels[i], render, settings.render);
    if (!drawn) return make_error(drawn.error().code, "lod: level " + std::to_string(i) + ": " + drawn.message());
    Level level{std::move(garment.value()), std::move(drawn.value()), {}};
    level.on_level.resize(levels.size());
    for (std::size_t k = 0; k < levels.size(); ++k) {
      if (k == i) continue;
      Result<std::vector<EmbeddedPoint>> on = embed_render_mesh(*levels[k], levels[i]->mesh, flat);
      if (!on)
        return make_error(on.error().code, "lod: level " + std::to_string(i) + " on level " + std::to_string(k) + ": " + on.message());
      level.on_level[k] = std::move(on.value());
    }
    largest = std::max(largest, levels[i]->vertex_count());
    lod.m_levels.push_back(std::move(level));
  }
  lod.m_positions.resize(largest);
  lod.m_normals.resize(largest);
  lod.m_velocities.resize(largest);
  lod.m_last_pose.joints.reserve(levels[0]->joint_count);
  lod.m_blend_steps = settings.blend_steps;
  for (std::vector<Vec3>* drawn : {&lod.m_blend, &lod.m_blend_normals, &lod.m_drawn, &lod.m_drawn_normals})
    drawn->resize(render.positions.size());
  return lod;
}

StepResult GarmentLod::step(const Pose& pose, Real dt) {
  Level& active = m_levels[m_active];
  const StepResult r = active.garment.step(pose, dt);
  if (!r.ok()) return r;
  (void)active.render.update(active.garment);  // its own garment: cannot fail
  if (m_blend_left > 0) draw_blended(--m_blend_left);
  m_last_pose.joints.assign(pose.joints.begin(), pose.joints.end());
  m_last_pose.world = pose.world;
  m_last_pose.origin = pose.origin;
  m_stepped = true;
  return r;
}

Status GarmentLod::set_level(std::size_t level) {
  if (level >= m_levels.size())
    return make_error(ErrorCode::kInvalidArgument, "lod: no level " + std::to_string(level) + " (there are " +
                                                       std::to_string(m_levels.size()) + ")");
  if (level == m_active) return {};
  if (m_stepped) {
    const Garment& from = m_levels[m_active].garment;
    Level& to = m_levels[level];
    const Span<const EmbeddedPoint> on(to.on_level[m_active]);
    const std::size_t n = on.size();
    detail::interpolate_embedded(on, from.positions(), from.normals(), Span<Vec3>(m_positions.data(), n),
                                 Span<Vec3>(m_normals.data(), n));
    detail::interpolate_embedded_values(on, from.velocities(), Span<Vec3>(m_velocities.data(), n));
    // Skinned vertices from the last pose, then the loose particles where the active level's cloth is.
    if (Status s = to.garment.reset(m_last_pose); !s) return s;
    if (Status s = to.garment.set_positions(Span<const Vec3>(m_positions.data(), n)); !s) return s;
    if (Status s = to.garment.set_velocities(Span<const Vec3>(m_velocities.data(), n)); !s) return s;
    (void)to.render.update(to.garment);
    // The drawing keeps where the old level put it (its blend, if one was running, included)
    // and moves to the new level's over the next steps.
    const Span<const Vec3> old_x = positions(), old_n = normals();
    const Span<const Vec3> new_x = to.render.positions(), new_n = to.render.normals();
    for (std::size_t v = 0; v < m_blend.size(); ++v) {
      m_blend[v] = old_x[v] - new_x[v];
      m_blend_normals[v] = old_n[v] - new_n[v];
    }
    m_active = level;
    m_blend_left = m_blend_steps;
    if (m_blend_left > 0) draw_blended(m_blend_left);
    return {};
  }
  m_active = level;
  return {};
}

void GarmentLod::draw_blended(int steps_left) {
  const Real w = Real(steps_left) / Real(m_blend_steps);
  const Span<const Vec3> x = render().positions(), n = render().normals();
  for (std::size_t v = 0; v < m_drawn.size(); ++v) {
    m_drawn[v] = x[v] + w * m_blend[v];
    m_drawn_normals[v] = (n[v] + w * m_blend_normals[v]).normalized();
  }
}

std::size_t GarmentLod::level_for_budget(std::size_t max_vertices) const {
  std::size_t best = 0, smallest = 0;
  bool fits = false;
  for (std::size_t i = 0; i < m_levels.size(); ++i) {
    const std::size_t n = m_levels[i].garment.asset().vertex_count();
    if (n < m_levels[smallest].garment.asset().vertex_count()) smallest = i;
    if (n <= max_vertices && (!fits || n > m_levels[best].garment.asset().vertex_count())) best = i, fits = true;
  }
  return fits ? best : smallest;
}

std::size_t GarmentLod::level_for_distance(Real distance, Real full_detail_distance) const {
  std::size_t largest = 0;
  for (const Level& l : m_levels) largest = std::max(largest, l.garment.asset().vertex_count());
  if (!(distance > full_detail_distance)) return level_for_budget(largest);
  const double ratio = double(full_detail_distance) / double(distance);
  return level_for_budget(static_cast<std::size_t>(double(largest) * ratio * ratio));
}

}  // namespace clothsim
