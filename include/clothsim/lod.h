// SPDX-License-Identifier: MIT
//
// Level of detail: several simulation resolutions of one garment, one of them simulated at a
// time, one render mesh drawn on whichever is active. At bind time every level's rest vertices
// are embedded in every other level's rest mesh, so a switch carries positions and velocities
// across along the cloth's current surface and the render mesh does not jump.
#pragma once

#include <cstddef>
#include <memory>
#include <vector>

#include "clothsim/asset.h"
#include "clothsim/assert.h"
#include "clothsim/garment.h"
#include "clothsim/render_mesh.h"
#include "clothsim/result.h"

namespace clothsim {

struct LodSettings {
  GarmentSettings garment;     ///< Every level's.
  RenderMeshSettings render;   ///< For the render mesh on each level, and each level on the others.
  /// Steps over which the render mesh blends from where the old level drew it to where the new
  /// one does (0: at once). The levels draw a fold a few millimetres apart (a coarse mesh cuts
  /// its curves); the blend spreads that over the steps instead of one visible pop.
  int blend_steps = 4;
};

class GarmentLod {
 public:
  /// `levels`: assets of one garment at different resolutions, in one bind frame and on one
  /// skeleton (simplify_mesh of the same mesh, each through build_garment), in any order; `render`
  /// is drawn on each. Level 0 is active first. Errors: no level, a null level, levels on
  /// different skeletons, a level (or the render mesh) that does not lie on another
  /// (embed_render_mesh's errors), Garment::create's errors.
  static Result<GarmentLod> create(std::vector<std::shared_ptr<const GarmentAsset>> levels, const TriangleMesh& render,
                                   const LodSettings& settings = {});

  /// Steps the active level to `pose` and draws the render mesh on it (blended after a switch).
  StepResult step(const Pose& pose, Real dt);

  /// Makes `level` the active one from now. After a step, its loose particles take the active
  /// level's positions and velocities at the points they are embedded at, its skinned vertices
  /// the last pose, and the render mesh is redrawn on it; its proxies and contacts start afresh
  /// at that pose (each level keeps its own clock); the drawn mesh stays where it was and blends
  /// over settings.blend_steps.
  /// Before the first step it only chooses where to start. Allocates nothing.
  Status set_level(std::size_t level);
  std::size_t level() const { return m_active; }
  std::size_t level_count() const { return m_levels.size(); }

  /// The level a budget allows: the one with the most vertices not above `max_vertices` (the
  /// smallest level when none fits).
  std::size_t level_for_budget(std::size_t max_vertices) const;
  /// The level for a camera `distance` away when the largest level is wanted up to
  /// `full_detail_distance`: a budget that falls with the garment's screen area, the largest
  /// level's vertex count × (full_detail_distance / distance)².
  std::size_t level_for_distance(Real distance, Real full_detail_distance) const;

  /// The active level's garment, and any level's (to set colliders, layers or settings on each).
  const Garment& garment() const { return m_levels[m_active].garment; }
  Garment& level_garment(std::size_t level) {
    CLOTHSIM_ASSERT(level < m_levels.size(), "no such level");
    return m_levels[level].garment;
  }
  /// The render mesh on the active level, unblended.
  const RenderMesh& render() const { return m_levels[m_active].render; }
  /// The render mesh as drawn (render mesh order, relative to garment().origin()): render()'s,
  /// blended for settings.blend_steps steps after a switch.
  Span<const Vec3> positions() const { return m_blend_left > 0 ? Span<const Vec3>(m_drawn) : render().positions(); }
  Span<const Vec3> normals() const { return m_blend_left > 0 ? Span<const Vec3>(m_drawn_normals) : render().normals(); }

 private:
  struct Level {
    Garment garment;
    RenderMesh render;
    /// Per other level k (index k; empty for itself): this level's rest vertices on level k's mesh.
    std::vector<std::vector<EmbeddedPoint>> on_level;
  };
  GarmentLod() = default;
  /// m_drawn = the active render mesh + steps_left / blend_steps of the blend.
  void draw_blended(int steps_left);

  std::vector<Level> m_levels;
  std::size_t m_active = 0;
  bool m_stepped = false;
  int m_blend_steps = 0, m_blend_left = 0;
  std::vector<Vec3> m_blend, m_blend_normals;    ///< Old level's drawing minus the new one's, at the switch.
  std::vector<Vec3> m_drawn, m_drawn_normals;    ///< The blended drawing.
  Pose m_last_pose;
  std::vector<Vec3> m_positions, m_normals, m_velocities;  ///< Switch scratch, sized for the largest level.
};

}  // namespace clothsim
