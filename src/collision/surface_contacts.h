// SPDX-License-Identifier: MIT
//
// The stage that keeps loose particles outside a moving triangle surface (internal): the body's
// skinned mesh (body_collider.h) and the garments under this one in an outfit (outfit.h). A
// hierarchy built once over the surface's rest triangles is refitted once a frame to each
// triangle's box over the frame (where it was at the last frame and where it is now). Each
// substep, a particle is tested against the triangles its path reaches, as they are at that
// instant (the surface's motion over the frame taken as linear): put back in front of a face it
// went through, out from behind the nearest triangle (inside the body, under the inner garment),
// and `thickness` off the surface, with the proxies' friction relative to the moving surface.
// The surface is one-sided: its triangles face outwards. On an open surface (a garment) a
// particle nearest to its boundary is only kept off it, never pushed through, and the side is
// taken along the smooth normal at the nearest point.
#pragma once

#include <cstdint>
#include <vector>

#include "clothsim/garment.h"
#include "detail/scalar.h"

namespace clothsim::detail {

class SurfaceContacts {
 public:
  /// Builds the hierarchy over `triangles` at `rest` (wound outwards); `open` marks its boundary.
  /// A particle up to `depth` (m) beyond the thickness behind the surface is still seen and
  /// pushed out on the frame's last substep (its tests reach that far around its path; the
  /// substeps before it reach 2 mm at most); a deeper one is not.
  void init(Span<const Vec3> rest, Span<const Triangle> triangles, bool open, Real depth);
  bool empty() const { return m_nodes.empty(); }

  /// The next frame starts from where the surface is then (no sweep): after a reset, a teleport,
  /// a restored state or a moved origin, when where it was last is not where the cloth saw it.
  void forget_motion() { m_have_start = false; }
  /// Moves the surface's start of frame with the cloth (inertia scaling's carried world motion).
  void carry_start(const Transform& carry);

  /// Once per frame: the positions to fill with the surface's vertices now (simulation frame),
  /// then finish_frame. Returns whether the surface over the frame comes within reach of `cloth`
  /// (the loose particles' bounds over the frame).
  std::vector<Vec3>& start_frame();
  bool finish_frame(Real thickness, const Aabb& cloth);

  /// One substep from fraction a0 to a1 of the frame. Returns the contacts resolved.
  std::uint32_t collide(const SpringNetwork& net, SVec3* x, SVec3* v, const SVec3* x_start, Real a0, Real a1, Real h,
                        const CollisionSettings& settings, std::uint64_t& tests);

 private:
  struct Node {
    Aabb box;
    std::uint32_t first = 0;  // leaf: its first slot in m_order; inner node: its left child
    std::uint32_t count = 0;  // leaf: triangle count; 0 for an inner node
    std::uint32_t right = 0;  // inner node: its right child
  };
  // A surface triangle at one instant of the frame: corners, unit normal (valid false when it
  // has no area).
  struct Face {
    Vec3 p[3];
    Vec3 n;
    bool valid = false;
  };
  // Each triangle's face at the substep's start (0) and end (1), made when a particle first needs
  // it: the layer under a poncho is tested about 16 times a triangle a substep. The end's faces
  // become the next substep's start's.
  struct FaceCache {
    std::vector<Face> faces;
    std::vector<std::uint8_t> made;  // per triangle: its face is at `alpha`
    Real alpha = -1;                 // the instant its faces are at (-1: none)
  };
  void refit(Real margin);
  void forget_faces();
  const Face& face(int instant, std::uint32_t triangle);
  bool resolve(std::uint32_t p, SVec3* x, SVec3* v, const SVec3* x_start, Real a1, Real inv_h,
               const CollisionSettings& settings, std::uint64_t& tests);

  std::vector<Triangle> m_triangles;
  std::vector<std::uint8_t> m_boundary;  // per triangle: bit k for edge (v[k], v[k+1]), bit 3+k for vertex v[k]
  std::vector<Vec3> m_start, m_end;      // vertices at the frame's start and end (simulation frame)
  bool m_have_start = false;
  bool m_open = false;
  Real m_depth = 0;
  // Open surfaces: per vertex the sum of its faces' unit normals at the frame's end. Which side a
  // particle is on is taken along their interpolation at its nearest point, as
  // layer_penetrations does: at the edge of a sharp fold one face's normal would say "in front"
  // where the other says "behind".
  std::vector<Vec3> m_vertex_normal;
  std::vector<Node> m_nodes;           // depth first: every child after its parent
  std::vector<std::uint32_t> m_order;  // triangles, leaf by leaf
  std::vector<Aabb> m_triangle_box;    // per slot of m_order, over the frame
  FaceCache m_face_cache[2];           // the substep's start and end
};

}  // namespace clothsim::detail
