// SPDX-License-Identifier: MIT
#include "collision/surface_contacts.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include "collision/contact_response.h"
#include "detail/closest_point.h"
#include "detail/median_split_tree.h"
#include "detail/mesh_boundary.h"

namespace clothsim::detail {

namespace {

constexpr std::uint32_t kLeafSize = 4;
constexpr int kMaxDepth = 64;
constexpr Real kShallowDepth = Real(0.002);

// Squared distance from p to the box (0 inside it).
Real squared_distance(const Aabb& b, const Vec3& p) {
  const Vec3 d = (b.min - p).cwiseMax(p - b.max).cwiseMax(Vec3::Zero());
  return d.squaredNorm();
}

// Written out: Eigen's array form (Aabb::overlaps) costs twice the instructions in the traversal.
bool overlap(const Aabb& a, const Aabb& b) {
  return a.min.x() <= b.max.x() && b.min.x() <= a.max.x() && a.min.y() <= b.max.y() && b.min.y() <= a.max.y() &&
         a.min.z() <= b.max.z() && b.min.z() <= a.max.z();
}

}  // namespace

// Top-down median splits of the rest triangles' centres along their box's longest axis: a skin
// moves with its bones and a garment with the skin, so the tree stays tight in every pose.
void SurfaceContacts::init(Span<const Vec3> rest, Span<const Triangle> triangles, bool open, Real depth) {
  m_triangles.assign(triangles.begin(), triangles.end());
  m_depth = depth;
  m_open = open;
  m_nodes.clear();
  m_have_start = false;
  forget_faces();
  const std::size_t n = m_triangles.size();
  m_start.assign(rest.size(), Vec3::Zero());
  m_end.assign(rest.size(), Vec3::Zero());
  m_order.resize(n);
  m_triangle_box.resize(n);
  m_boundary.assign(n, 0);
  for (FaceCache& c : m_face_cache) c.faces.assign(n, Face{}), c.made.assign(n, 0);
  if (n == 0) return;
  m_vertex_normal.assign(open ? rest.size() : 0, Vec3::Zero());
  if (open) m_boundary = boundary_bits(m_triangles, rest.size());
  std::vector<Vec3> centre(n);
  for (std::size_t t = 0; t < n; ++t) {
    const Triangle& tri = m_triangles[t];
    centre[t] = (rest[tri.v[0]] + rest[tri.v[1]] + rest[tri.v[2]]) / 3;
  }
  build_median_split_tree(centre, kLeafSize, m_order, m_nodes, [](Node&, std::uint32_t, std::uint32_t) {});
}

void SurfaceContacts::carry_start(const Transform& carry) {
  if (!m_have_start) return;
  for (Vec3& p : m_end) p = carry * p;  // m_end is the next frame's start until start_frame
  forget_faces();
}

// Each triangle's box over the frame (its corners at the start and the end), grown by `margin`;
// the nodes' boxes from their children's, children first (they come after their parent).
void SurfaceContacts::refit(Real margin) {
  for (std::size_t k = 0; k < m_order.size(); ++k) {
    const Triangle& t = m_triangles[m_order[k]];
    Aabb& b = m_triangle_box[k];
    b = Aabb{};
    for (std::uint32_t c : t.v) {
      b.grow(m_start[c]);
      b.grow(m_end[c]);
    }
    b.min.array() -= margin;
    b.max.array() += margin;
  }
  for (std::size_t i = m_nodes.size(); i-- > 0;) {
    Node& node = m_nodes[i];
    node.box = Aabb{};
    if (node.count > 0) {
      for (std::uint32_t k = node.first; k < node.first + node.count; ++k) node.box.grow(m_triangle_box[k]);
    } else {
      node.box.grow(m_nodes[node.first].box);
      node.box.grow(m_nodes[node.right].box);
    }
  }
}

std::vector<Vec3>& SurfaceContacts::start_frame() {
  std::swap(m_start, m_end);  // last frame's end (carried) is this one's start
  forget_faces();
  return m_end;
}

void SurfaceContacts::forget_faces() {
  for (FaceCache& c : m_face_cache) c.alpha = -1;
}

const SurfaceContacts::Face& SurfaceContacts::face(int instant, std::uint32_t triangle) {
  FaceCache& c = m_face_cache[instant];
  Face& f = c.faces[triangle];
  if (c.made[triangle]) return f;
  c.made[triangle] = 1;
  const Triangle& t = m_triangles[triangle];
  for (int k = 0; k < 3; ++k) f.p[k] = lerp(m_start[t.v[k]], m_end[t.v[k]], c.alpha);
  f.n = (f.p[1] - f.p[0]).cross(f.p[2] - f.p[0]);
  const Real length = f.n.norm();
  f.valid = length > Real(1e-20);
  if (f.valid) f.n /= length;
  return f;
}

bool SurfaceContacts::finish_frame(Real thickness, const Aabb& cloth) {
  if (!m_have_start) std::copy(m_end.begin(), m_end.end(), m_start.begin());
  m_have_start = true;
  if (m_nodes.empty()) return false;
  refit(thickness);
  if (m_open) {  // each corner's normal: the sum of its faces' now
    std::fill(m_vertex_normal.begin(), m_vertex_normal.end(), Vec3::Zero());
    for (const Triangle& t : m_triangles) {
      const Vec3 n = (m_end[t.v[1]] - m_end[t.v[0]]).cross(m_end[t.v[2]] - m_end[t.v[0]]);
      const Real length = n.norm();
      if (!(length > Real(1e-20))) continue;
      for (std::uint32_t c : t.v) m_vertex_normal[c] += n / length;
    }
  }
  return overlap(m_nodes[0].box, cloth);
}

// Particle p against the surface at this substep, once; true when it was moved.
bool SurfaceContacts::resolve(std::uint32_t p, SVec3* x, SVec3* v, const SVec3* x_start, Real a1, Real inv_h,
                              const CollisionSettings& settings, std::uint64_t& tests) {
  // The full depth on the frame's last substep, whose result is the output; 2 mm before it (the
  // crossing test keeps particles out between, and the full depth costs its reach's triangles).
  const Real depth = a1 >= 1 ? m_depth : std::min(m_depth, kShallowDepth);
  const Real thickness = settings.thickness, reach = thickness + depth;
  std::uint32_t stack[kMaxDepth];
  const Vec3 x0 = x_start[p].cast<Real>(), x1 = x[p].cast<Real>();
  // Candidates: the triangles whose boxes over the frame (grown by the thickness) its path this
  // substep reaches, grown by 2 mm (what it can cross, or be near), and those that may hold a
  // point nearer to it than `reach` and than the nearest so far (what it can be under): a
  // best-first walk, the nearer child first.
  Aabb path;
  const Real shallow = std::min(depth, kShallowDepth);
  path.min = x0.cwiseMin(x1).array() - shallow;
  path.max = x0.cwiseMax(x1).array() + shallow;
  const bool deep = depth > shallow;  // else the path's boxes are all it needs
  const auto wanted = [&](const Aabb& box, Real nearest_so_far) {
    if (overlap(box, path)) return true;
    if (!deep) return false;
    const Real bound = std::min(nearest_so_far, reach);
    return squared_distance(box, x1) < bound * bound;
  };
  // The face its path went through first, and the nearest point of the surface now.
  Real cross_tau = 2, cross_s1 = 0, nearest = std::numeric_limits<Real>::infinity();
  Vec3 cross_n = Vec3::Zero(), cross_motion = Vec3::Zero(), near_point = Vec3::Zero(), near_n = Vec3::Zero(),
       near_motion = Vec3::Zero();
  bool near_boundary = false;  // the nearest point is on the boundary of an open surface
  int top = 0;
  stack[top++] = 0;
  while (top > 0) {
    const Node& node = m_nodes[stack[--top]];
    if (!wanted(node.box, nearest)) continue;
    if (node.count == 0) {
      if (top + 2 > kMaxDepth) continue;  // deeper than a median split of 2^32 triangles goes
      const bool left_first =
          !deep || squared_distance(m_nodes[node.first].box, x1) <= squared_distance(m_nodes[node.right].box, x1);
      stack[top++] = left_first ? node.right : node.first;
      stack[top++] = left_first ? node.first : node.right;
      continue;
    }
    for (std::uint32_t k = node.first; k < node.first + node.count; ++k) {
      if (!wanted(m_triangle_box[k], nearest)) continue;
      ++tests;
      const std::uint32_t triangle = m_order[k];
      const Triangle& t = m_triangles[triangle];
      const Face& f1 = face(1, triangle);
      if (!f1.valid) continue;
      const Real s1 = (x1 - f1.p[0]).dot(f1.n);
      if (s1 >= reach) continue;  // clear in front of its plane: neither crossed nor near enough to count
      const Face& f0 = face(0, triangle);
      const Vec3 n0 = f0.valid ? f0.n : f1.n;
      const Real s0 = (x0 - f0.p[0]).dot(n0);
      if (s0 >= 0 && s1 < 0 && crossed_face(x0, x1, f0.p, f1.p, s0, s1)) {
        const Real tau = s0 / (s0 - s1);
        if (tau < cross_tau) {
          cross_tau = tau;
          cross_s1 = s1;
          cross_n = f1.n;
          cross_motion = ((f1.p[0] - f0.p[0]) + (f1.p[1] - f0.p[1]) + (f1.p[2] - f0.p[2])) / 3;
        }
      }
      if (-s1 >= reach) continue;  // too far behind its plane to be the nearest one within reach
      Vec3 bary;
      const Vec3 q = closest_point_on_triangle(x1, f1.p[0], f1.p[1], f1.p[2], bary);
      const Real d = (x1 - q).norm();
      if (d < nearest) {
        nearest = d;
        near_point = q;
        near_n = f1.n;
        if (m_open) {  // an open surface: the side by its smooth normal there
          const Vec3 smooth = bary[0] * m_vertex_normal[t.v[0]] + bary[1] * m_vertex_normal[t.v[1]] + bary[2] * m_vertex_normal[t.v[2]];
          const Real length = smooth.norm();
          if (length > Real(1e-6)) near_n = smooth / length;
        }
        near_motion = bary[0] * (f1.p[0] - f0.p[0]) + bary[1] * (f1.p[1] - f0.p[1]) + bary[2] * (f1.p[2] - f0.p[2]);
        near_boundary = on_boundary(m_boundary[triangle], bary);
      }
    }
  }
  // Behind the nearest triangle within reach: inside, whichever face it came through (a face
  // of a fold it crossed may not be the one it is under). Else through a face it went: back in
  // front of that one. Else near the surface: `thickness` off it.
  const Vec3 off = x1 - near_point;
  const bool within = nearest < reach;
  Vec3 target, normal, motion;
  if (within && off.dot(near_n) < 0 && !near_boundary) {
    normal = near_n;
    target = near_point + thickness * normal;
    motion = near_motion;
  } else if (cross_tau <= 1) {
    normal = cross_n;
    target = x1 + (thickness - cross_s1) * cross_n;
    motion = cross_motion;
  } else if (within && nearest < thickness) {
    normal = nearest > Real(1e-7) ? Vec3(off / nearest) : near_n;
    target = near_point + thickness * normal;
    motion = near_motion;
  } else {
    return false;
  }
  respond_to_contact(x[p], v[p], x0, x1, target, normal, motion, 0, settings.static_friction, settings.kinetic_friction,
                     inv_h);
  return true;
}

// Each particle resolved; on an open surface once more when it was moved: pushed out along one
// face's normal at a crease of a garment, it can still be behind the next face (a frame later it
// was out, but layer_penetrations saw it in).
std::uint32_t SurfaceContacts::collide(const SpringNetwork& net, SVec3* x, SVec3* v, const SVec3* x_start, Real a0, Real a1,
                                       Real h, const CollisionSettings& settings, std::uint64_t& tests) {
  const Real inv_h = 1 / h;
  // The faces at a0: the last substep's end ones when it ended at a0.
  if (m_face_cache[1].alpha == a0) std::swap(m_face_cache[0], m_face_cache[1]);
  for (int instant = 0; instant < 2; ++instant) {
    FaceCache& c = m_face_cache[instant];
    const Real alpha = instant == 0 ? a0 : a1;
    if (c.alpha == alpha) continue;
    c.alpha = alpha;
    std::fill(c.made.begin(), c.made.end(), std::uint8_t{0});
  }
  std::uint32_t contacts = 0;
  for (std::uint32_t p = 0; p < net.dynamic_count; ++p)
    if (resolve(p, x, v, x_start, a1, inv_h, settings, tests)) {
      ++contacts;
      if (m_open) (void)resolve(p, x, v, x_start, a1, inv_h, settings, tests);
    }
  return contacts;
}

}  // namespace clothsim::detail
