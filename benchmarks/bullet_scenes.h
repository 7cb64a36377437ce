// SPDX-License-Identifier: MIT
//
// The standard scenes (benchmark-scenes.md) in Bullet's btSoftBody, stepped in the same process
// as clothsim's so that every clothsim figure has a peer figure to divide by.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "clothsim/types.h"

namespace clothsim::bench {

class BulletScene {
 public:
  virtual ~BulletScene() = default;
  /// Advances to time t (s) by one step of dt (moving pins and kinematic legs first).
  virtual void step(double t, double dt) = 0;
  /// Node positions in the same order as the clothsim scene's vertices.
  virtual void positions(std::vector<Vec3>& out) const = 0;
  /// Deepest penetration (m) of a node into the scene's analytic colliders (0 without any).
  virtual Real penetration() const = 0;
};

/// Bullet's version of a scene with `passes` position iterations (nullptr for scenes Bullet does
/// not have, e.g. `character`). `mesh_positions` / `triangles` are the clothsim scene's mesh.
std::unique_ptr<BulletScene> make_bullet_scene(const std::string& scene, int passes, const std::vector<Vec3>& mesh_positions,
                                               const std::vector<Triangle>& triangles);

bool bullet_available();

}  // namespace clothsim::bench
