// SPDX-License-Identifier: MIT
//
// A body's bind-pose surface with the closest-point index over it, built together so that the
// two cannot disagree: what region classification and skin transfer query.
#pragma once

#include "clothsim/body.h"
#include "clothsim/spatial_index.h"

namespace clothsim {

class BodySurface {
 public:
  /// Indexes the body's skin mesh. The body must outlive the BodySurface (it is not copied).
  explicit BodySurface(const Body& body) : m_body(&body), m_index(body.skin.mesh.positions, body.skin.mesh.triangles) {}

  const Body& body() const { return *m_body; }
  const TriangleBvh& index() const { return m_index; }

 private:
  const Body* m_body;
  TriangleBvh m_index;
};

}  // namespace clothsim
