// SPDX-License-Identifier: MIT
//
// Debug drawing, the engine's way (as Jolt's DebugRenderer): the engine implements DebugRenderer
// over its own line and triangle batches, and Garment::debug_draw hands it what was asked for:
// the collider proxies, the springs, the contacts of the last substep, the regions. Nothing is
// drawn, and nothing costs, unless the caller asks. Colours are 8-bit RGBA.
#pragma once

#include <cstdint>

#include "clothsim/types.h"

namespace clothsim {

struct DebugColor {
  std::uint8_t r = 255, g = 255, b = 255, a = 255;
};

/// What the library draws with. draw_line and draw_triangle are required; the round shapes have
/// wire defaults built from draw_line (rings and ribs) that a renderer may replace with solids.
class DebugRenderer {
 public:
  virtual ~DebugRenderer() = default;
  virtual void draw_line(const Vec3& from, const Vec3& to, DebugColor color) = 0;
  /// Counter-clockwise seen from the front.
  virtual void draw_triangle(const Vec3& a, const Vec3& b, const Vec3& c, DebugColor color) = 0;
  virtual void draw_sphere(const Vec3& centre, Real radius, DebugColor color);
  /// A capsule whose segment runs from `bottom` to `top`, with a radius at each end (a tapered
  /// capsule when they differ).
  virtual void draw_capsule(const Vec3& bottom, const Vec3& top, Real radius_bottom, Real radius_top, DebugColor color);
  virtual void draw_cylinder(const Vec3& bottom, const Vec3& top, Real radius, DebugColor color);
};

/// What Garment::debug_draw draws, each in its own colour (debug_colors below).
struct DebugDrawSettings {
  bool proxies = true;     ///< Every collider proxy at its last placement (planes, boxes and hulls as lines).
  bool springs = false;    ///< The structural springs, one line each.
  bool contacts = false;   ///< Each particle in contact at the last substep: a line along the contact normal.
  bool regions = false;    ///< Each garment triangle, coloured by its loosest vertex: tight, control, loose.
  /// The edges of each pair of garment triangles that cross each other (self_intersections in
  /// metrics.h; found when drawn, O(n log n)).
  bool self_intersections = false;
  Real contact_length = Real(0.03);  ///< Length of a contact's normal line (m).
};

namespace debug_colors {
constexpr DebugColor kProxy{230, 120, 30, 255};
constexpr DebugColor kWorldProxy{120, 120, 120, 255};
constexpr DebugColor kSpring{25, 25, 25, 255};
constexpr DebugColor kContact{220, 20, 60, 255};
constexpr DebugColor kTight{50, 100, 230, 255};
constexpr DebugColor kControl{240, 205, 25, 255};
constexpr DebugColor kLoose{50, 190, 75, 255};
constexpr DebugColor kSelfIntersection{235, 0, 235, 255};
}  // namespace debug_colors

}  // namespace clothsim
