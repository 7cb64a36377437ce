// SPDX-License-Identifier: MIT
#include "clothsim/fitting.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>

#include "clothsim/landmarks.h"
#include "clothsim/spatial_index.h"
#include "clothsim/winding_number.h"
#include "detail/text.h"

namespace clothsim {

namespace {

using Clock = std::chrono::steady_clock;

struct Opening {
  std::vector<std::uint32_t> vertices;
  Vec3 center = Vec3::Zero();
  Real radius = 0;
  std::string name = "other";
  std::vector<Vec3> target;  // polyline on the body the centre is drawn to; empty: not matched
};

void describe(Opening& o, const std::vector<Vec3>& x) {
  o.center.setZero();
  for (std::uint32_t v : o.vertices) o.center += x[v];
  o.center /= Real(o.vertices.size());
  o.radius = 0;
  for (std::uint32_t v : o.vertices) o.radius += (x[v] - o.center).norm();
  o.radius /= Real(o.vertices.size());
}

Vec3 closest_on_segment(const Vec3& a, const Vec3& b, const Vec3& p) {
  const Vec3 ab = b - a;
  const Real l2 = ab.squaredNorm();
  const Real t = l2 > 0 ? std::clamp((p - a).dot(ab) / l2, Real(0), Real(1)) : Real(0);
  return a + t * ab;
}

Vec3 closest_on_polyline(const std::vector<Vec3>& line, const Vec3& p) {
  if (line.size() == 1) return line[0];
  Vec3 best = line[0];
  Real best_d = std::numeric_limits<Real>::infinity();
  for (std::size_t i = 0; i + 1 < line.size(); ++i) {
    const Vec3 q = closest_on_segment(line[i], line[i + 1], p);
    const Real d = (q - p).squaredNorm();
    if (d < best_d) {
      best_d = d;
      best = q;
    }
  }
  return best;
}

// Names the openings by where they sit on the garment (upright, facing the body's way) and
// gives the matched ones their body polylines. Lateral pairs: sleeves (upper part) or trouser
// cuffs (lower third); central loops: the highest is the neck when there are sleeves, else a
// waist; the lowest central loop of a top is its hem.
void classify(std::vector<Opening>& openings, const Aabb& box, const BodyLandmarks* lm, std::vector<std::string>& warnings) {
  const Real width = std::max(box.extent().x(), Real(1e-9)), height = std::max(box.extent().y(), Real(1e-9));
  const Real mid_x = box.center().x();
  std::vector<std::size_t> central, lateral;
  for (std::size_t i = 0; i < openings.size(); ++i) {
    const Real off = std::abs(openings[i].center.x() - mid_x) / width;
    if (off < Real(0.12)) central.push_back(i);
    else if (off > Real(0.2)) lateral.push_back(i);
  }
  bool sleeves = false, cuffs = false;
  std::vector<std::uint8_t> paired(openings.size(), 0);
  for (std::size_t a : lateral)
    for (std::size_t b : lateral) {
      if (paired[a] || paired[b] || a == b) continue;
      const Opening &l = openings[a], &r = openings[b];
      if (l.center.x() <= mid_x || r.center.x() >= mid_x) continue;  // a on +X, b on −X
      if (std::abs(l.center.y() - r.center.y()) > Real(0.1) * height) continue;
      if (std::max(l.radius, r.radius) > Real(1.6) * std::min(l.radius, r.radius)) continue;
      paired[a] = paired[b] = 1;
      const bool low = (Real(0.5) * (l.center.y() + r.center.y()) - box.min.y()) < height / 3;
      (low ? cuffs : sleeves) = true;
      openings[a].name = low ? "cuff_left" : "sleeve_left";
      openings[b].name = low ? "cuff_right" : "sleeve_right";
      if (lm) {  // body side 0 is +X, as opening a is
        // A leg's line goes on from the ankle down to the floor: trousers may reach it.
        const auto leg = [&](int side) {
          const Vec3& ankle = lm->ankle[side];
          return std::vector<Vec3>{lm->hip[side], lm->knee[side], ankle, Vec3(ankle.x(), lm->floor, ankle.z())};
        };
        const auto arm = [&](int side) { return std::vector<Vec3>{lm->shoulder[side], lm->elbow[side], lm->hand[side]}; };
        openings[a].target = low ? leg(0) : arm(0);
        openings[b].target = low ? leg(1) : arm(1);
        if (low && !lm->has_legs) {
          openings[a].target.clear();
          openings[b].target.clear();
          warnings.push_back("fit: the body's skeleton has no legs found: trouser cuffs left unmatched");
        }
      }
    }
  std::sort(central.begin(), central.end(), [&](std::size_t a, std::size_t b) { return openings[a].center.y() > openings[b].center.y(); });
  if (central.empty()) return;
  // The top is a collar with sleeves, a trousers' waist with cuffs, and taken to be a waist
  // with neither (a skirt, a tube).
  Opening& top = openings[central.front()];
  top.name = sleeves ? "neck" : "waist";
  if (!sleeves && !cuffs) warnings.push_back("fit: no sleeves or trouser cuffs found: the top opening is taken to be a waist");
  if (lm) {
    const Vec3 pelvis = lm->pelvis_position;
    if (sleeves)  // a collar rings the neck a little above the neck joint: a point, so that it
                  // sets the garment's height where the sleeves slide along hanging arms
      top.target = {lm->neck_position + Real(0.1) * (lm->head_position - lm->neck_position)};
    else
      top.target = {pelvis, pelvis + Vec3(0, (cuffs ? Real(0.12) : Real(0.25)) * lm->height, 0)};
  }
  if (central.size() > 1 && !cuffs) openings[central.back()].name = "hem";
}

// Least-squares similarity (uniform scale s, translation t) taking points c to q, with a weak
// prior pulling s to s0 (weighed by `prior`, in the points' squared units).
void solve_similarity(const std::vector<Vec3>& c, const std::vector<Vec3>& q, const std::vector<Real>& w, Real s0,
                      Real prior, Real& s, Vec3& t, Real s1 = 0, Real prior1 = 0) {
  Vec3 cm = Vec3::Zero(), qm = Vec3::Zero();
  Real total = 0;
  for (std::size_t i = 0; i < c.size(); ++i) {
    cm += w[i] * c[i];
    qm += w[i] * q[i];
    total += w[i];
  }
  cm /= total;
  qm /= total;
  Real num = prior * s0 + prior1 * s1, den = prior + prior1;
  for (std::size_t i = 0; i < c.size(); ++i) {
    num += w[i] * (c[i] - cm).dot(q[i] - qm);
    den += w[i] * (c[i] - cm).squaredNorm();
  }
  s = den > 0 ? std::max(num / den, Real(1e-3) * s0) : s0;
  t = qm - s * cm;
}

bool is_sleeve(const std::string& name) { return name == "sleeve_left" || name == "sleeve_right"; }

// Garments are often made with the arms lower or higher than the body holds them (an A-pose
// shirt on a T-pose robot): each sleeve is swung about the body's shoulder onto its arm, fully
// beyond the shoulder and fading to nothing across the torso's last fifth, so that the cloth
// bends at the shoulder instead of being dragged there by the drape.
void swing_sleeves(std::vector<Vec3>& x, const std::vector<Opening>& openings, const BodyLandmarks& lm) {
  for (const Opening& o : openings) {
    if (!is_sleeve(o.name) || o.target.size() < 2) continue;
    const int side = o.name == "sleeve_left" ? 0 : 1;
    const Vec3 pivot = lm.shoulder[side];
    Vec3 c = Vec3::Zero();
    for (std::uint32_t v : o.vertices) c += x[v];
    c /= Real(o.vertices.size());
    const Vec3 from = c - pivot;
    const Real reach = from.norm();
    if (!(reach > 0)) continue;
    // Where the arm line is as far from the shoulder as the sleeve's end is now.
    Vec3 to = o.target.back() - pivot;
    Real along = 0;
    for (std::size_t i = 0; i + 1 < o.target.size(); ++i) {
      const Real l = (o.target[i + 1] - o.target[i]).norm();
      if (along + l >= reach && l > 0) {
        to = o.target[i] + (reach - along) / l * (o.target[i + 1] - o.target[i]) - pivot;
        break;
      }
      along += l;
    }
    const Quat full = Quat::FromTwoVectors(from, to);
    const Vec3 axis_x = Vec3::UnitX() * (side == 0 ? Real(1) : Real(-1));
    const Real torso = std::abs(pivot.x() - lm.neck_position.x());
    for (Vec3& p : x) {
      const Real out = (p - lm.neck_position).dot(axis_x);  // lateral, toward this sleeve
      const Real u = std::clamp((out - Real(0.8) * torso) / (Real(0.2) * torso), Real(0), Real(1));
      if (u <= 0) continue;
      const Real weight = u * u * (3 - 2 * u);
      p = pivot + Quat::Identity().slerp(weight, full) * (p - pivot);
    }
  }
}
// Whether the polyline passes through the loop: the loop seen along the polyline's direction at
// its point nearest the loop's centre winds around that point.
bool loop_surrounds(const std::vector<Vec3>& loop, const std::vector<Vec3>& line, const Vec3& center) {
  const Vec3 q = closest_on_polyline(line, center);
  Vec3 axis = Vec3::UnitY();
  for (std::size_t i = 0; i + 1 < line.size(); ++i)
    if ((closest_on_segment(line[i], line[i + 1], center) - q).squaredNorm() < Real(1e-12) && (line[i + 1] - line[i]).squaredNorm() > 0) {
      axis = (line[i + 1] - line[i]).normalized();
      break;
    }
  const Vec3 u = axis.unitOrthogonal(), w = axis.cross(u);
  Real turns = 0;
  for (std::size_t i = 0; i < loop.size(); ++i) {
    const Vec3 a = loop[i] - q, b = loop[(i + 1) % loop.size()] - q;
    const Real a0 = std::atan2(a.dot(w), a.dot(u)), b0 = std::atan2(b.dot(w), b.dot(u));
    Real d = b0 - a0;
    if (d > kPi) d -= 2 * kPi;
    if (d < -kPi) d += 2 * kPi;
    turns += d;
  }
  return std::abs(turns) > kPi;  // about ±2π when around, 0 when not
}

// Mean distance of the points from their centre across the vertical axis (xz): a girth that a
// deep chest (a robot's) counts as much as a wide one.
Real mean_radius(const std::vector<Vec3>& band) {
  if (band.empty()) return 0;
  Vec3 c = Vec3::Zero();
  for (const Vec3& p : band) c += p;
  c /= Real(band.size());
  Real r = 0;
  for (const Vec3& p : band) r += std::hypot(p.x() - c.x(), p.z() - c.z());
  return r / Real(band.size());
}

// The torso's girth against the garment's at a sixth, a third and half of the way up from its
// hem: the scale at which the garment is 8 % bigger around than the body at the tightest of
// them. Openings on limbs fix the scale only across the limbs (a sleeve slides along its arm),
// so this is what sets it along them.
struct Girth {
  std::vector<Real> garment_y, garment_radius;  // the bands, in the garment's frame
};

Girth garment_girth(const std::vector<Vec3>& x, const std::vector<Opening>& openings, const Aabb& box) {
  Girth g;
  Real top = -std::numeric_limits<Real>::infinity(), bottom = std::numeric_limits<Real>::infinity();
  for (const Opening& o : openings)
    if (o.name == "neck" || o.name == "hem" || o.name == "waist") {
      top = std::max(top, o.center.y());
      bottom = std::min(bottom, o.center.y());
    }
  if (!(top > bottom)) return g;
  for (const Real f : {Real(1) / 6, Real(1) / 3, Real(1) / 2}) {
    const Real y = bottom + f * (top - bottom);
    std::vector<Vec3> band;
    const Real half = Real(0.03) * box.extent().y();
    for (const Vec3& p : x)
      if (std::abs(p.y() - y) < half) band.push_back(p);
    const Real r = mean_radius(band);
    if (band.size() < 8 || !(r > 0)) continue;
    g.garment_y.push_back(y);
    g.garment_radius.push_back(r);
  }
  return g;
}

Real body_girth(const Body& body, const BodyLandmarks& lm, Real y) {
  std::vector<Vec3> band;
  const Real half = Real(0.02) * lm.height;
  for (std::size_t v = 0; v < body.skin.mesh.positions.size(); ++v) {
    const Vec3& p = body.skin.mesh.positions[v];
    if (std::abs(p.y() - y) >= half) continue;
    const SkinWeights& w = body.skin.weights[v];
    const std::size_t k = static_cast<std::size_t>(std::max_element(w.weights.begin(), w.weights.end()) - w.weights.begin());
    if (k < w.joints.size() && w.joints[k] < lm.arm_side.size() && lm.arm_side[w.joints[k]] != 0) continue;
    band.push_back(p);
  }
  return band.size() >= 8 ? mean_radius(band) : Real(0);
}

struct EdgeRest {
  std::uint32_t a, b;
  Real rest;
};

// Edges the push-out left longer than the drape's bound allows by 5 % more: where the garment
// is too small for the body, not just drawn tight.
std::size_t overstretched(const std::vector<Vec3>& x, const std::vector<EdgeRest>& edges, Real max_stretch) {
  std::size_t n = 0;
  for (const EdgeRest& e : edges) n += (x[e.b] - x[e.a]).norm() > (1 + max_stretch + Real(0.05)) * e.rest;
  return n;
}

// A garment already fitted, as a surface the next one of an outfit stays outside of: its
// triangles, each with its normal turned away from the body.
struct Layer {
  TriangleBvh surface;
  std::vector<Vec3> outward;
};

Layer make_layer(const TriangleMesh& fitted, const TriangleBvh& body) {
  Layer layer{TriangleBvh(fitted.positions, fitted.triangles), {}};
  layer.outward.reserve(fitted.triangles.size());
  for (const Triangle& t : fitted.triangles) {
    const Vec3 &a = fitted.positions[t.v[0]], &b = fitted.positions[t.v[1]], &c = fitted.positions[t.v[2]];
    Vec3 n = (b - a).cross(c - a);
    n = n.squaredNorm() > 0 ? n.normalized() : Vec3::UnitY();
    const Vec3 centre = (a + b + c) / 3;
    const ClosestPoint cp = body.closest_point(centre);
    if (cp.found() && (centre - cp.point).dot(n) < 0) n = -n;
    layer.outward.push_back(n);
  }
  return layer;
}

// The drape: openings drawn to their landmarks, edges kept within max_stretch of their rest
// length, the body's inside pushed out to the clearance. A vertex is looked up on the body only
// when it may have reached it: its distance at the last look-up, less how far it has moved
// since, is below the clearance.
struct Drape {
  const TriangleBvh& surface;
  const WindingNumber& winding;
  const FitSettings& settings;
  std::vector<Vec3>& x;
  std::vector<EdgeRest>& edges;
  std::vector<Opening>& openings;
  std::vector<Real> free;  // distance known to be clear of the body
  std::vector<std::uint32_t> hint;
  const std::vector<Layer>& layers;  // inner garments of an outfit
  Real layer_band;  // how far below an inner garment a vertex is still taken to be under it
  Real height;      // the body's: sets where a face's side is trusted

  enum class Contact { kClear, kNear, kInside };
  struct Push {
    Contact contact;
    Real clear;  // distance from the body p is now known to keep
  };

  // Moves p out of the body to the clearance when it is inside or closer.
  Push push_out(Vec3& p, std::uint32_t& hint_triangle) const {
    const Real clearance = settings.clearance;
    const ClosestPoint cp = surface.closest_point(p, std::numeric_limits<Real>::infinity(), hint_triangle);
    if (!cp.found()) return {Contact::kClear, std::numeric_limits<Real>::infinity()};
    hint_triangle = cp.triangle;
    const std::vector<Vec3>& bp = surface.positions();
    const Triangle& t = surface.triangles()[cp.triangle];
    Vec3 n = (bp[t.v[1]] - bp[t.v[0]]).cross(bp[t.v[2]] - bp[t.v[0]]);
    n = n.squaredNorm() > 0 ? n.normalized() : Vec3::UnitY();
    // Off the middle of an outer face and close to it, the face's side tells; elsewhere (edges,
    // corners, far away) the winding number does.
    const bool on_face = cp.barycentric.minCoeff() > Real(1e-3) && cp.distance < Real(0.006) * height;
    const bool in = on_face ? (p - cp.point).dot(n) < 0 : winding.at(p) > Real(0.5);
    if (in) {
      p = cp.point + clearance * n;  // onto the body's outer surface
      return {Contact::kInside, 0};
    }
    if (cp.distance < clearance) {
      const Vec3 away = cp.distance > 0 ? Vec3((p - cp.point) / cp.distance) : n;
      p = cp.point + clearance * away;
      return {Contact::kNear, clearance};
    }
    return {Contact::kClear, cp.distance};
  }

  // One iteration; returns the largest motion of a vertex and counts the ones found inside.
  Real iterate(std::size_t& inside) {
    const std::vector<Vec3> before = x;
    for (Opening& o : openings) {
      if (o.target.empty()) continue;
      Vec3 c = Vec3::Zero();
      for (std::uint32_t v : o.vertices) c += x[v];
      c /= Real(o.vertices.size());
      // Drawn until its landmark is well inside it (a limb is rarely centred on its bone: a
      // tighter pull would fight the push-out).
      const Vec3 off = closest_on_polyline(o.target, c) - c;
      const Real d = off.norm(), band = Real(0.25) * o.radius;
      if (d <= band) continue;
      const Vec3 pull = Real(0.3) * (d - band) / d * off;
      for (std::uint32_t v : o.vertices) x[v] += pull;
    }
    const Real hi = 1 + settings.max_stretch, lo = Real(0.9);
    for (int pass = 0; pass < 2; ++pass)
      for (const EdgeRest& e : edges) {
        const Vec3 d = x[e.b] - x[e.a];
        const Real l = d.norm();
        if (!(l > 0)) continue;
        const Real target = std::clamp(l, lo * e.rest, hi * e.rest);
        if (target == l) continue;
        const Vec3 corr = Real(0.5) * (l - target) / l * d;
        x[e.a] += corr;
        x[e.b] -= corr;
      }
    inside = 0;
    const Real clearance = settings.clearance;
    for (std::size_t v = 0; v < x.size(); ++v) {
      free[v] -= (x[v] - before[v]).norm();
      if (free[v] > clearance) continue;
      // Re-tested after a push: in a crease (an armpit) the push off one surface can land
      // inside the other.
      for (int attempt = 0; attempt < 4; ++attempt) {
        const Push push = push_out(x[v], hint[v]);
        if (attempt == 0) inside += push.contact == Contact::kInside;
        free[v] = push.clear;
        if (push.contact == Contact::kClear) break;
      }
    }
    for (const Layer& layer : layers)
      for (std::size_t v = 0; v < x.size(); ++v) inside += push_off_layer(layer, x[v]);
    Real motion = 0;
    for (std::size_t v = 0; v < x.size(); ++v) motion = std::max(motion, (x[v] - before[v]).norm());
    return motion;
  }

  // Lifts p along the inner garment's outward normal to the clearance above it; true when it was
  // under it.
  bool push_off_layer(const Layer& layer, Vec3& p) const {
    const ClosestPoint cp = layer.surface.closest_point(p, layer_band);
    if (!cp.found()) return false;
    const Vec3& n = layer.outward[cp.triangle];
    const Real height_above = (p - cp.point).dot(n);
    if (height_above >= settings.clearance) return false;
    p += (settings.clearance - height_above) * n;
    return height_above < 0;
  }
};

// The body's triangles that face the outside: just off their front, the winding number says
// outside. Bodies made of overlapping meshes (a robot's plates, a mannequin's limbs) have faces
// buried in other meshes; cloth pushed onto those would still be inside.
TriangleBvh outer_surface(const TriangleMesh& body, const WindingNumber& winding, Real height) {
  const Real off = Real(1e-3) * height;
  std::vector<Triangle> outer;
  for (const Triangle& t : body.triangles) {
    const Vec3 &a = body.positions[t.v[0]], &b = body.positions[t.v[1]], &c = body.positions[t.v[2]];
    const Vec3 n = (b - a).cross(c - a);
    if (!(n.squaredNorm() > 0)) continue;
    if (winding.at((a + b + c) / 3 + off * n.normalized()) < Real(0.5)) outer.push_back(t);
  }
  return TriangleBvh(body.positions, outer);
}

const char* units_name(int k) {
  const char* name = detail::unit_decades_name(k);
  return name ? name : "other units";
}

Result<FittedGarment> fit_one(const Body& body, const TriangleMesh& garment, const FitSettings& settings,
                              Span<const TriangleMesh> inner) {
  const auto start = Clock::now();
  if (Status s = validate_mesh(garment); !s) return make_error(s.error().code, "fit: garment: " + s.message());
  if (body.skin.mesh.triangles.empty()) return make_error(ErrorCode::kInvalidArgument, "fit: the body has no skin triangles");
  if (!(settings.clearance >= 0) || !(settings.max_stretch >= 0) || !(settings.max_grading >= 1) || settings.max_iterations < 1 ||
      !(settings.made_for_height > 0) || !(settings.settle_distance > 0))
    return make_error(ErrorCode::kInvalidArgument,
                      "fit: settings out of range (clearance, max_stretch >= 0; max_grading >= 1; max_iterations >= 1; "
                      "made_for_height, settle_distance > 0)");
  FittedGarment out;
  FitReport& report = out.report;
  std::vector<Vec3> x = garment.positions;
  const Aabb body_box = compute_bounds(body.skin.mesh.positions);
  const Real body_height = body_box.extent().y();

  // Units: garments are made for people, 0.15 to 2.5 m from top to bottom (a hat to a gown).
  // A height a power of ten or more away from 0.6 m names the likely units; the body's own size
  // does not enter (a robot of 4.5 m wears a garment in cm that would look like dm on a person).
  const Real read_height = compute_bounds(x).extent().y();
  const Real decades = std::log10(std::max(read_height, Real(1e-12)) / Real(0.6));
  if (std::abs(decades) > Real(0.7) && !settings.placement) {
    const int k = static_cast<int>(std::lround(decades));
    const std::string what = k > 0 ? std::string("likely in ") + units_name(k) : std::string("likely in metres read as smaller units");
    char tall[64];
    std::snprintf(tall, sizeof tall, "%.3g m tall as read", double(read_height));
    report.warnings.push_back("fit: the garment is " + std::string(tall) + ": " + what +
                              (settings.rescale_units ? " (rescaled)" : " (not rescaled)"));
    if (settings.rescale_units) report.unit_scale = static_cast<Real>(std::pow(10.0, -k));
  }
  for (Vec3& p : x) p *= report.unit_scale;

  // Openings, named against the body's landmarks.
  std::vector<Opening> openings;
  for (std::vector<std::uint32_t>& loop : boundary_loops(garment)) {
    Opening o;
    o.vertices = std::move(loop);
    describe(o, x);
    openings.push_back(std::move(o));
  }
  Result<BodyLandmarks> lm = find_landmarks(body);
  classify(openings, compute_bounds(x), lm ? &lm.value() : nullptr, report.warnings);

  // Registration: a placement, landmark pairs, or the openings against their polylines.
  const Real s0 = body_height / settings.made_for_height;
  Real s = s0;
  Vec3 t = Vec3::Zero();
  const Real half = Real(0.5) * compute_bounds(x).extent().y();
  if (settings.placement) {
    report.registration = "placement";
    for (Vec3& p : x) p = *settings.placement * p;
    s = 1;
  } else if (!settings.landmarks.empty()) {
    report.registration = "landmarks";
    std::vector<Vec3> c, q;
    for (const FitLandmark& l : settings.landmarks) {
      c.push_back(l.garment * report.unit_scale);
      q.push_back(l.body);
    }
    solve_similarity(c, q, std::vector<Real>(c.size(), Real(1)), s0, c.size() == 1 ? Real(1) : Real(1e-6) * half * half, s, t);
  } else {
    std::vector<std::size_t> matched;
    for (std::size_t i = 0; i < openings.size(); ++i)
      if (!openings[i].target.empty()) matched.push_back(i);
    if (matched.empty()) {
      if (openings.empty())
        return make_error(ErrorCode::kInvalidArgument,
                          "fit: the garment has no openings (boundary loops) to place it by: give FitSettings::landmarks "
                          "(--fit-landmark) or a placement");
      return make_error(ErrorCode::kInvalidArgument,
                        std::string("fit: found no body landmarks to match the garment's openings to") +
                            (lm ? "" : " (" + lm.message() + ")") + ": give FitSettings::landmarks (--fit-landmark)");
    }
    report.registration = "openings";
    // Iterated closest points: each opening's target is the point of its polyline nearest to
    // where the current transform puts it; seeded at the polylines' ends nearest the torso.
    // Sleeves weigh a quarter: they are swung onto the arms afterwards.
    std::vector<Vec3> c, q;
    std::vector<Real> w;
    for (std::size_t i : matched) {
      c.push_back(openings[i].center);
      q.push_back(openings[i].target.front());
      w.push_back(is_sleeve(openings[i].name) ? Real(0.25) : Real(1));
    }
    const Real prior = Real(0.1) * Real(matched.size()) * half * half;
    const Girth girth = garment_girth(x, openings, compute_bounds(x));
    solve_similarity(c, q, w, s0, prior, s, t);
    for (int it = 0; it < 30; ++it) {
      for (std::size_t k = 0; k < matched.size(); ++k) q[k] = closest_on_polyline(openings[matched[k]].target, s * c[k] + t);
      Real s_girth = 0, w_girth = 0;
      for (std::size_t b = 0; b < girth.garment_y.size(); ++b) {
        const Real r = body_girth(body, lm.value(), s * girth.garment_y[b] + t.y());
        const Real sb = Real(1.08) * r / girth.garment_radius[b];
        if (r > 0 && sb > s_girth) {
          s_girth = sb;
          w_girth = Real(matched.size()) * girth.garment_radius[b] * girth.garment_radius[b];
        }
      }
      solve_similarity(c, q, w, s0, prior, s, t, s_girth, w_girth);
    }
  }
  if (!settings.placement)
    for (Vec3& p : x) p = s * p + t;
  if (report.registration == "openings") swing_sleeves(x, openings, lm.value());
  report.scale = s;
  report.translation = t;

  // The drape, with grading rounds when the garment stays inside.
  std::vector<EdgeRest> edges;
  for (const Edge& e : unique_edges(Span<const Triangle>(garment.triangles.data(), garment.triangles.size())))
    edges.push_back({e.a, e.b, (x[e.b] - x[e.a]).norm()});
  const WindingNumber winding(body.skin.mesh.positions, body.skin.mesh.triangles);
  const TriangleBvh surface = outer_surface(body.skin.mesh, winding, body_height);
  std::vector<Layer> layers;
  for (const TriangleMesh& m : inner) layers.push_back(make_layer(m, surface));
  Drape drape{surface,
              winding,
              settings,
              x,
              edges,
              openings,
              std::vector<Real>(x.size(), 0),
              std::vector<std::uint32_t>(x.size(), std::numeric_limits<std::uint32_t>::max()),
              layers,
              std::max(4 * settings.clearance, Real(0.02) * body_height),
              body_height};
  std::size_t inside = 0;
  for (int round = 0;; ++round) {
    report.settled = false;
    // A grading round starts from a nearly fitted garment: a quarter of the iterations.
    const int iterations = round == 0 ? settings.max_iterations : std::max(1, settings.max_iterations / 4);
    for (int it = 0; it < iterations; ++it) {
      const Real motion = drape.iterate(inside);
      ++report.iterations;
      if (inside == 0 && motion < settings.settle_distance && it >= 5) {
        report.settled = true;
        break;
      }
    }
    if ((inside == 0 && overstretched(x, edges, settings.max_stretch) * 20 <= edges.size()) ||
        report.grading * Real(1.02) > settings.max_grading + Real(1e-6))
      break;
    report.grading *= Real(1.02);
    for (EdgeRest& e : edges) e.rest *= Real(1.02);
  }

  // The report, measured on the result.
  for (std::size_t v = 0; v < x.size(); ++v) {
    const ClosestPoint cp = surface.closest_point(x[v]);
    if (winding.at(x[v]) > Real(0.5)) {
      ++report.inside_vertices;
      report.max_depth = std::max(report.max_depth, cp.distance);
    } else {
      report.mean_gap += cp.distance;
      report.max_gap = std::max(report.max_gap, cp.distance);
    }
  }
  for (const Layer& layer : layers)
    for (const Vec3& p : x) {
      const ClosestPoint cp = layer.surface.closest_point(p, drape.layer_band);
      report.under_inner_vertices += cp.found() && (p - cp.point).dot(layer.outward[cp.triangle]) < 0;
    }
  const std::size_t outside = x.size() - report.inside_vertices;
  if (outside > 0) report.mean_gap /= Real(outside);
  for (const EdgeRest& e : edges) {
    const Real authored = e.rest / report.grading;
    const Real strain = authored > 0 ? std::abs((x[e.b] - x[e.a]).norm() / authored - 1) : Real(0);
    report.mean_stretch += strain;
    report.max_stretch = std::max(report.max_stretch, strain);
  }
  if (!edges.empty()) report.mean_stretch /= Real(edges.size());
  for (Opening& o : openings) {
    describe(o, x);
    FitOpening f;
    f.name = o.name;
    f.center = o.center;
    f.radius = o.radius;
    f.vertex_count = o.vertices.size();
    f.matched = !o.target.empty();
    f.error = f.matched ? (closest_on_polyline(o.target, o.center) - o.center).norm() : Real(0);
    if (f.matched) {
      std::vector<Vec3> loop;
      for (std::uint32_t v : o.vertices) loop.push_back(x[v]);
      f.surrounds_landmark = loop_surrounds(loop, o.target, o.center);
    }
    report.openings.push_back(f);
  }
  if (!report.settled) report.warnings.push_back("fit: stopped at max_iterations before the cloth settled");
  if (report.grading > 1) {
    char grown[128];
    std::snprintf(grown, sizeof grown, "fit: the garment is small for this body: grown ×%.2f to fit", double(report.grading));
    report.warnings.push_back(grown);
  }
  report.seconds = std::chrono::duration<double>(Clock::now() - start).count();
  report.overstretched_edges = overstretched(x, edges, settings.max_stretch);
  if (report.inside_vertices > x.size() / 50 || report.overstretched_edges * 20 > edges.size())
    return make_error(ErrorCode::kInvalidArgument,
                      "fit: the garment is too small for this body: " + std::to_string(report.inside_vertices) + " of " +
                          std::to_string(x.size()) + " vertices stay inside it, " + std::to_string(report.overstretched_edges) +
                          " of " + std::to_string(edges.size()) + " edges stretched over " +
                          std::to_string(static_cast<int>(std::lround(100 * (settings.max_stretch + Real(0.05))))) +
                          " % after " + std::to_string(report.iterations) + " iterations" +
                          (settings.max_grading > 1 ? " and grading to ×" + std::to_string(report.grading)
                                                    : "; allow grading (FitSettings::max_grading, e.g. 1.3)"));
  out.mesh = garment;
  out.mesh.positions = std::move(x);
  return out;
}

}  // namespace

Result<FittedGarment> fit_garment(const Body& body, const TriangleMesh& garment, const FitSettings& settings) {
  return fit_one(body, garment, settings, {});
}

Result<FittedGarment> fit_garment(const Body& body, const TriangleMesh& garment, Span<const TriangleMesh> inner,
                                  const FitSettings& settings) {
  return fit_one(body, garment, settings, inner);
}

Result<std::vector<FittedGarment>> fit_outfit(const Body& body, Span<const TriangleMesh> garments, const FitSettings& settings) {
  std::vector<FittedGarment> out;
  std::vector<TriangleMesh> inner;
  for (std::size_t i = 0; i < garments.size(); ++i) {
    Result<FittedGarment> fitted = fit_one(body, garments[i], settings, Span<const TriangleMesh>(inner.data(), inner.size()));
    if (!fitted) return make_error(fitted.error().code, "garment " + std::to_string(i) + " of the outfit: " + fitted.message());
    inner.push_back(fitted->mesh);
    out.push_back(std::move(fitted.value()));
  }
  return out;
}

}  // namespace clothsim
