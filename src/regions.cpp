// SPDX-License-Identifier: MIT
#include "clothsim/regions.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "clothsim/colliders.h"
#include "detail/union_find.h"

namespace clothsim {

std::size_t RegionMap::count(VertexClass c) const {
  return static_cast<std::size_t>(std::count(vertex_class.begin(), vertex_class.end(), c));
}

std::size_t RegionMap::sleeve_count() const {
  return static_cast<std::size_t>(std::count_if(sleeve_joint.begin(), sleeve_joint.end(), [](std::int32_t j) { return j >= 0; }));
}

namespace {

constexpr Real kInf = std::numeric_limits<Real>::infinity();

// Vertex adjacency over the edges of the selected triangles.
VertexAdjacency adjacency(const TriangleMesh& mesh, const std::vector<std::uint8_t>& triangle_selected) {
  std::vector<Triangle> tris;
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t)
    if (triangle_selected[t]) tris.push_back(mesh.triangles[t]);
  return vertex_adjacency(unique_edges(tris), mesh.positions.size());
}

// Connected components of the loose vertices (through loose edges).
std::vector<std::vector<std::uint32_t>> loose_components(const VertexAdjacency& loose_adj, const RegionMap& map) {
  const std::size_t n = map.vertex_class.size();
  std::vector<std::int32_t> component(n, -1);
  std::vector<std::vector<std::uint32_t>> members;
  for (std::size_t v = 0; v < n; ++v) {
    if (map.vertex_class[v] != VertexClass::kLoose || component[v] >= 0) continue;
    const auto c = static_cast<std::int32_t>(members.size());
    members.emplace_back();
    std::vector<std::uint32_t> stack{static_cast<std::uint32_t>(v)};
    component[v] = c;
    while (!stack.empty()) {
      const std::uint32_t u = stack.back();
      stack.pop_back();
      members.back().push_back(u);
      for (std::uint32_t k = loose_adj.begin[u]; k < loose_adj.begin[u + 1]; ++k) {
        const std::uint32_t w = loose_adj.neighbours[k];
        if (component[w] < 0 && map.vertex_class[w] == VertexClass::kLoose) {
          component[w] = c;
          stack.push_back(w);
        }
      }
    }
  }
  return members;
}

// How a loose component wraps the bone segment a → b: its mean and largest distance from the
// axis, or false when it does not wrap it (mostly outside the segment, covering too little of
// the turn around it, or off its centre).
bool wraps_segment(const TriangleMesh& garment, const std::vector<std::uint32_t>& comp, const Vec3& a, const Vec3& b,
                   Real min_coverage, Real& radial_mean, Real& radial_max) {
  constexpr int kBins = 16;
  const Vec3 axis = b - a;
  const Real len = axis.norm();
  if (len < Real(1e-4)) return false;
  const Vec3 u = axis / len;
  const Vec3 e1 = any_perpendicular(u), e2 = u.cross(e1);
  int inside = 0;
  bool bins[kBins] = {};
  Vec3 radial_sum = Vec3::Zero();
  radial_max = 0;
  radial_mean = 0;
  for (std::uint32_t v : comp) {
    const Vec3 d = garment.positions[v] - a;
    const Real t = d.dot(u) / len;
    if (t >= 0 && t <= 1) ++inside;
    const Vec3 r = d - d.dot(u) * u;
    radial_sum += r;
    const Real rn = r.norm();
    radial_max = std::max(radial_max, rn);
    radial_mean += rn;
    const Real angle = std::atan2(r.dot(e2), r.dot(e1));
    const int bin = static_cast<int>((angle + kPi) / (2 * kPi) * kBins);
    bins[std::clamp(bin, 0, kBins - 1)] = true;
  }
  radial_mean /= Real(comp.size());
  const Real inside_fraction = Real(inside) / Real(comp.size());
  int covered = 0;
  for (bool b2 : bins) covered += b2 ? 1 : 0;
  const Real coverage = Real(covered) / kBins;
  const Real off_centre = (radial_sum / Real(comp.size())).norm();
  return inside_fraction >= Real(0.9) && coverage >= min_coverage && off_centre <= Real(0.3) * radial_mean;
}

// Sleeves: connected loose components that wrap a bone segment, centred on it (the
// tightest-wrapping bone wins); their max distance becomes the bounding cylinder's cross-section.
void detect_sleeves(const Body& body, const TriangleMesh& garment, const VertexAdjacency& loose_adj,
                    const RegionSettings& settings, RegionMap& map) {
  const Skeleton& skel = body.skeleton;
  const std::size_t joints = skel.joint_count();
  if (joints < 2) return;
  std::vector<Vec3> origin(joints);  // bind-pose joint origins (model space)
  for (std::size_t j = 0; j < joints; ++j) origin[j] = skel.inverse_bind[j].inverse().translation();
  for (const std::vector<std::uint32_t>& comp : loose_components(loose_adj, map)) {
    if (comp.size() < 8) continue;
    Real best_score = kInf, best_radius = 0;
    std::int32_t best_joint = -1;
    for (std::size_t child = 1; child < joints; ++child) {
      const std::int32_t parent = skel.parents[child];
      Real mean = 0, max = 0;
      if (parent < 0 || !wraps_segment(garment, comp, origin[static_cast<std::size_t>(parent)], origin[child],
                                       settings.sleeve_min_coverage, mean, max))
        continue;
      if (mean < best_score) {
        best_score = mean;
        best_joint = parent;
        best_radius = max;
      }
    }
    if (best_joint < 0) continue;
    for (std::uint32_t v : comp) {
      map.sleeve_joint[v] = best_joint;
      map.max_distance[v] = 2 * best_radius;  // anywhere inside the cross-section: swing around the limb
    }
  }
}

// Connected components of tight triangles (sharing a vertex); those below `fraction` of the piece
// of cloth they lie on (its connected component) turn loose unless every vertex of a triangle was
// painted tight.
void drop_small_tight_islands(const TriangleMesh& garment, const std::vector<PaintedClass>& painted, Real fraction,
                              detail::UnionFind& pieces, std::vector<std::uint8_t>& tight) {
  const std::size_t nt = garment.triangles.size(), nv = garment.positions.size();
  detail::UnionFind islands(nv);
  for (std::size_t t = 0; t < nt; ++t)
    if (tight[t]) islands.join(garment.triangles[t]);
  std::vector<std::uint32_t> island_size(nv, 0), piece_size(nv, 0);
  for (std::size_t t = 0; t < nt; ++t) {
    ++piece_size[pieces.root(garment.triangles[t].v[0])];
    if (tight[t]) ++island_size[islands.root(garment.triangles[t].v[0])];
  }
  for (std::size_t t = 0; t < nt; ++t) {
    const std::uint32_t v0 = garment.triangles[t].v[0];
    if (!tight[t] || double(island_size[islands.root(v0)]) >= double(fraction) * double(piece_size[pieces.root(v0)])) continue;
    bool painted_tight = !painted.empty();
    for (std::uint32_t v : garment.triangles[t].v) painted_tight &= !painted.empty() && painted[v] == PaintedClass::kTight;
    if (!painted_tight) tight[t] = 0;
  }
}

// A piece of cloth with no tight polygon (after small islands are dropped) hangs on nothing and
// falls off the body: its polygons closest to the body are made tight until `anchor` of the piece
// is. A close-fitting garment whose gap is even everywhere (jeans 2 cm off the legs) has no
// polygon under the seed's threshold. Painted loose polygons stay loose.
void anchor_free_pieces(const TriangleMesh& garment, const std::vector<PaintedClass>& painted, const std::vector<Real>& distance,
                        Real anchor, detail::UnionFind& pieces, std::vector<std::uint8_t>& tight) {
  const std::size_t nt = garment.triangles.size(), nv = garment.positions.size();
  std::vector<std::vector<std::uint32_t>> members(nv);
  for (std::size_t t = 0; t < nt; ++t) members[pieces.root(garment.triangles[t].v[0])].push_back(static_cast<std::uint32_t>(t));
  for (std::vector<std::uint32_t>& piece : members) {
    if (piece.empty()) continue;
    std::size_t have = 0;
    for (std::uint32_t t : piece) have += tight[t];
    if (have > 0) continue;
    const auto want = static_cast<std::size_t>(std::ceil(double(anchor) * double(piece.size())));
    std::sort(piece.begin(), piece.end(), [&](std::uint32_t a, std::uint32_t b) { return distance[a] < distance[b]; });
    for (std::size_t k = 0; k < piece.size() && have < want; ++k) {
      const std::uint32_t t = piece[k];
      bool painted_loose = false;
      for (std::uint32_t v : garment.triangles[t].v) painted_loose |= !painted.empty() && painted[v] == PaintedClass::kLoose;
      if (tight[t] || painted_loose) continue;
      tight[t] = 1;
      ++have;
    }
  }
}

}  // namespace

namespace {

Status validate_region_settings(const RegionSettings& settings, std::size_t vertices) {
  if (!(settings.tight_factor >= 0) || !(settings.tight_floor >= 0) || !std::isfinite(settings.tight_factor) ||
      !std::isfinite(settings.tight_floor))
    return make_error(ErrorCode::kInvalidArgument, "tight_factor and tight_floor must be finite and >= 0");
  if (!(settings.free_piece_anchor >= 0) || !(settings.free_piece_anchor <= 1))
    return make_error(ErrorCode::kInvalidArgument, "free_piece_anchor must be in [0, 1]");
  if (!(settings.max_distance_scale >= 0))
    return make_error(ErrorCode::kInvalidArgument, "max_distance_scale must be >= 0 (infinity disables)");
  if (!(settings.backstop_radius >= 0) || !std::isfinite(settings.backstop_radius) || !std::isfinite(settings.backstop_margin))
    return make_error(ErrorCode::kInvalidArgument, "backstop radius must be finite and >= 0");
  if (!settings.painted.empty() && settings.painted.size() != vertices)
    return make_error(ErrorCode::kInvalidArgument, "painted mask has " + std::to_string(settings.painted.size()) +
                                                       " entries for " + std::to_string(vertices) + " garment vertices");
  return {};
}

// Painted mask: the explicit array, or the vertex colours' red channel.
std::vector<PaintedClass> painted_mask(const TriangleMesh& garment, const RegionSettings& settings) {
  std::vector<PaintedClass> painted = settings.painted;
  const std::size_t n = garment.positions.size();
  if (painted.empty() && settings.use_vertex_colors && garment.colors.size() == n) {
    painted.resize(n);
    for (std::size_t v = 0; v < n; ++v) {
      const Real r = garment.colors[v].x();
      painted[v] = r < Real(0.25) ? PaintedClass::kTight : (r > Real(0.75) ? PaintedClass::kLoose : PaintedClass::kAuto);
    }
  }
  return painted;
}

// The seed's rule on polygons (a painted loose vertex makes its polygon loose, three painted tight
// ones make it tight), then small tight islands turn loose.
void classify_triangles(const TriangleMesh& garment, const std::vector<PaintedClass>& painted, const RegionSettings& settings,
                        RegionMap& map) {
  const std::size_t nt = garment.triangles.size();
  std::vector<Real> tri_distance(nt);
  double sum = 0;
  for (std::size_t t = 0; t < nt; ++t) {
    const Triangle& tri = garment.triangles[t];
    tri_distance[t] = (map.body_distance[tri.v[0]] + map.body_distance[tri.v[1]] + map.body_distance[tri.v[2]]) / 3;
    sum += tri_distance[t];
  }
  map.mean_distance = static_cast<Real>(sum / double(nt));
  map.threshold = std::max(settings.tight_factor * map.mean_distance, settings.tight_floor);
  map.triangle_tight.resize(nt);
  for (std::size_t t = 0; t < nt; ++t) {
    bool tight = tri_distance[t] < map.threshold;
    if (!painted.empty()) {
      bool any_loose = false, all_tight = true;
      for (std::uint32_t v : garment.triangles[t].v) {
        any_loose |= painted[v] == PaintedClass::kLoose;
        all_tight &= painted[v] == PaintedClass::kTight;
      }
      if (any_loose)
        tight = false;
      else if (all_tight)
        tight = true;
    }
    map.triangle_tight[t] = tight ? 1 : 0;
  }
  detail::UnionFind pieces(garment.positions.size());  // the garment's pieces of cloth
  for (const Triangle& t : garment.triangles) pieces.join(t);
  if (settings.min_tight_island > 0) drop_small_tight_islands(garment, painted, settings.min_tight_island, pieces, map.triangle_tight);
  if (settings.free_piece_anchor > 0) anchor_free_pieces(garment, painted, tri_distance, settings.free_piece_anchor, pieces, map.triangle_tight);
}

// Vertex classes from their polygons: tight and loose neighbours make a control point; a vertex
// painted tight is never simulated freely (on a loose polygon it is pinned).
void classify_vertices(const TriangleMesh& garment, const std::vector<PaintedClass>& painted, RegionMap& map) {
  const std::size_t n = garment.positions.size();
  std::vector<std::uint8_t> in_tight(n, 0), in_loose(n, 0);
  for (std::size_t t = 0; t < garment.triangles.size(); ++t)
    for (std::uint32_t v : garment.triangles[t].v) (map.triangle_tight[t] ? in_tight : in_loose)[v] = 1;
  map.vertex_class.resize(n);
  for (std::size_t v = 0; v < n; ++v) {
    if (in_loose[v] && in_tight[v])
      map.vertex_class[v] = VertexClass::kControl;
    else if (in_loose[v])
      map.vertex_class[v] = VertexClass::kLoose;
    else
      map.vertex_class[v] = VertexClass::kTight;  // tight, or in no triangle at all (skinned)
    if (!painted.empty() && painted[v] == PaintedClass::kTight && map.vertex_class[v] == VertexClass::kLoose)
      map.vertex_class[v] = VertexClass::kControl;
  }
}

// Backstops: a sphere whose surface sits `margin` above the body, behind each loose vertex.
void place_backstops(const BodySurface& surface, const TriangleMesh& garment, const RegionSettings& settings, RegionMap& map) {
  const std::size_t n = garment.positions.size();
  map.backstop.assign(n, Backstop{});
  if (!(settings.backstop_radius > 0)) return;
  const std::vector<Vec3>& bp = surface.body().skin.mesh.positions;
  for (std::size_t v = 0; v < n; ++v) {
    if (map.vertex_class[v] != VertexClass::kLoose || !map.body_point[v].found()) continue;
    const Triangle& tri = surface.index().triangles()[map.body_point[v].triangle];
    const Vec3 face_n = (bp[tri.v[1]] - bp[tri.v[0]]).cross(bp[tri.v[2]] - bp[tri.v[0]]);
    const Real side = (garment.positions[v] - map.body_point[v].point).dot(face_n);
    const Real signed_distance = side >= 0 ? map.body_distance[v] : -map.body_distance[v];
    map.backstop[v].offset = std::max(Real(0), signed_distance - settings.backstop_margin);
    map.backstop[v].radius = settings.backstop_radius;
  }
}

}  // namespace

Result<RegionMap> classify_regions(const BodySurface& surface, const TriangleMesh& garment, const RegionSettings& settings) {
  const std::size_t n = garment.positions.size();
  const std::size_t nt = garment.triangles.size();
  if (n == 0 || nt == 0) return make_error(ErrorCode::kInvalidArgument, "garment has no vertices or triangles");
  if (surface.index().triangle_count() == 0) return make_error(ErrorCode::kInvalidArgument, "body has no triangles");
  if (Status s = validate_region_settings(settings, n); !s) return s.error();

  RegionMap map;
  map.body_point.resize(n);
  map.body_distance.resize(n);
  std::uint32_t hint = std::numeric_limits<std::uint32_t>::max();  // neighbouring vertices: neighbouring answers
  for (std::size_t v = 0; v < n; ++v) {
    map.body_point[v] = surface.index().closest_point(garment.positions[v], std::numeric_limits<Real>::infinity(), hint);
    map.body_distance[v] = map.body_point[v].distance;
    hint = map.body_point[v].triangle;
  }
  const std::vector<PaintedClass> painted = painted_mask(garment, settings);
  classify_triangles(garment, painted, settings, map);
  classify_vertices(garment, painted, map);

  // Max distance: grows with the geodesic distance from the nearest control point.
  std::vector<std::uint8_t> loose_tri(nt), is_control(n);
  for (std::size_t t = 0; t < nt; ++t) loose_tri[t] = map.triangle_tight[t] ? 0 : 1;
  const VertexAdjacency loose_adj = adjacency(garment, loose_tri);
  for (std::size_t v = 0; v < n; ++v) is_control[v] = map.vertex_class[v] == VertexClass::kControl ? 1 : 0;
  Geodesics geodesics = geodesic_distances(loose_adj, garment.positions, is_control);
  map.control_distance = std::move(geodesics.distance);
  map.nearest_control = std::move(geodesics.nearest_source);
  map.max_distance.assign(n, 0);
  for (std::size_t v = 0; v < n; ++v)
    if (map.vertex_class[v] == VertexClass::kLoose)
      map.max_distance[v] = std::isfinite(settings.max_distance_scale) && std::isfinite(map.control_distance[v])
                                ? settings.max_distance_scale * map.control_distance[v]
                                : kInf;
  map.sleeve_joint.assign(n, -1);
  if (settings.detect_sleeves) detect_sleeves(surface.body(), garment, loose_adj, settings, map);
  place_backstops(surface, garment, settings, map);
  return map;
}

}  // namespace clothsim
