// SPDX-License-Identifier: MIT
#include "clothsim/builtin_garments.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "clothsim/landmarks.h"
#include "offset_surface.h"

namespace clothsim {

namespace {

// Joints near the pelvis in the hierarchy (arms are farther), and the spine up to below the neck:
// their vertices form the torso's sections.
std::vector<std::uint8_t> torso_region(const Skeleton& skel, std::int32_t hip, std::int32_t neck) {
  std::vector<std::uint8_t> in(skel.joint_count(), 0);
  for (std::int32_t j = hip; j >= 0; j = skel.parents[static_cast<std::size_t>(j)]) in[static_cast<std::size_t>(j)] = 1;
  // A long spine (the dwarf's five joints, BCN_Epileptic's spine beside its legs' branch) leaves
  // the chest more than two joints from the pelvis.
  for (std::int32_t j = neck < 0 ? -1 : skel.parents[static_cast<std::size_t>(neck)]; j >= 0 && !in[static_cast<std::size_t>(j)];
       j = skel.parents[static_cast<std::size_t>(j)])
    in[static_cast<std::size_t>(j)] = 1;
  for (std::size_t j = 0; j < skel.joint_count(); ++j) {
    int depth = 0;
    for (std::int32_t a = static_cast<std::int32_t>(j); a >= 0 && depth <= 2; a = skel.parents[static_cast<std::size_t>(a)], ++depth)
      if (a == hip) {
        in[j] = 1;
        break;
      }
  }
  return in;
}

// The body around its hip joint: the vertical axis through the hip, and the body's radius about it
// per angle at any height (the outermost crossing of the plane with the hip region's triangles,
// so any mesh density works). Arms are outside the torso region and do not count.
class BodySections {
 public:
  BodySections(const Body& body, const BodyLandmarks& landmarks, int around) : m_body(body), m_around(around) {
    height = landmarks.height;
    hip = landmarks.pelvis_position;
    const std::vector<std::uint8_t> region = torso_region(body.skeleton, landmarks.pelvis, landmarks.neck);
    m_use.resize(body.skin.mesh.positions.size());
    for (std::size_t v = 0; v < m_use.size(); ++v) {
      const SkinWeights& w = body.skin.weights[v];
      m_use[v] = w.joints[0] < region.size() && region[w.joints[0]] ? 1 : 0;
    }
  }

  // Angle of bin k, from −π.
  Real angle(int k) const { return -kPi + 2 * kPi * Real(k) / Real(m_around); }

  std::vector<Real> at(Real y) const {
    const int n = m_around;
    std::vector<Real> r(static_cast<std::size_t>(n), 0);
    const std::vector<Vec3>& pos = m_body.skin.mesh.positions;
    const auto record = [&](const Vec3& p) {
      const Real dx = p.x() - hip.x(), dz = p.z() - hip.z();
      const Real a = std::atan2(dz, dx);
      const int bin = static_cast<int>(std::floor((a + kPi) / (2 * kPi) * Real(n) + Real(0.5))) % n;
      r[static_cast<std::size_t>(bin)] = std::max(r[static_cast<std::size_t>(bin)], std::sqrt(dx * dx + dz * dz));
    };
    for (const Triangle& t : m_body.skin.mesh.triangles) {
      if (!m_use[t.v[0]] && !m_use[t.v[1]] && !m_use[t.v[2]]) continue;
      Vec3 cut[2];
      int found = 0;
      for (int k = 0; k < 3 && found < 2; ++k) {
        const Vec3& a = pos[t.v[k]];
        const Vec3& b = pos[t.v[(k + 1) % 3]];
        if ((a.y() - y) * (b.y() - y) > 0 || a.y() == b.y()) continue;
        cut[found++] = a + (y - a.y()) / (b.y() - a.y()) * (b - a);
      }
      if (found < 2) continue;
      for (int k = 0; k <= 4; ++k) record(cut[0] + (Real(k) / 4) * (cut[1] - cut[0]));
    }
    // Fill empty bins from their neighbours, then smooth once.
    for (int pass = 0; pass < n; ++pass) {
      bool empty = false;
      for (int k = 0; k < n; ++k)
        if (r[static_cast<std::size_t>(k)] == 0) {
          empty = true;
          r[static_cast<std::size_t>(k)] = std::max(r[static_cast<std::size_t>((k + 1) % n)], r[static_cast<std::size_t>((k + n - 1) % n)]);
        }
      if (!empty) break;
    }
    std::vector<Real> smooth(r);
    for (int k = 0; k < n; ++k)
      smooth[static_cast<std::size_t>(k)] = std::max(r[static_cast<std::size_t>(k)], Real(0.5) * (r[static_cast<std::size_t>((k + 1) % n)] +
                                                                                                 r[static_cast<std::size_t>((k + n - 1) % n)]));
    return smooth;
  }

  Vec3 point(int k, Real radius, Real y) const {
    return Vec3(hip.x() + radius * std::cos(angle(k)), y, hip.z() + radius * std::sin(angle(k)));
  }

  Real height = 0;
  Vec3 hip = Vec3::Zero();

 private:
  const Body& m_body;
  int m_around;
  std::vector<std::uint8_t> m_use;
};

Real mean(const std::vector<Real>& v) {
  Real s = 0;
  for (Real x : v) s += x;
  return v.empty() ? 0 : s / Real(v.size());
}

// A closed band of `rings` × `around` vertices (rings downward), triangulated outward.
void close_band(TriangleMesh& m, int rings, int around, bool wrap) {
  const auto id = [&](int r, int k) { return static_cast<std::uint32_t>(r * around + (k % around)); };
  for (int r = 0; r + 1 < rings; ++r)
    for (int k = 0; k < (wrap ? around : around - 1); ++k) {
      m.triangles.push_back({{id(r, k), id(r, k + 1), id(r + 1, k + 1)}});
      m.triangles.push_back({{id(r, k), id(r + 1, k + 1), id(r + 1, k)}});
    }
}

Result<BodyLandmarks> section_landmarks(const Body& body, const SectionGarmentOptions& o) {
  if (o.around < 8 || o.rings < 3) return make_error(ErrorCode::kInvalidArgument, "a built-in garment needs >= 8 around and >= 3 rings");
  return find_landmarks(body);
}

}  // namespace

Result<TriangleMesh> make_skirt(const Body& body, const SectionGarmentOptions& o) {
  const Result<BodyLandmarks> lm = section_landmarks(body, o);
  if (!lm) return lm.error();
  const BodySections sections(body, lm.value(), o.around);
  const Real y_top = sections.hip.y() + 0.03f * sections.height;
  const Real length = o.length > 0 ? o.length : 0.26f * sections.height;
  const std::vector<Real> top = sections.at(y_top);
  const Real mean_top = mean(top);
  if (!(mean_top > 0)) return make_error(ErrorCode::kInvalidArgument, "skirt: found no body surface around the hips");
  const Real hem = o.hem_flare * mean_top;
  TriangleMesh m;
  for (int i = 0; i < o.rings; ++i) {
    const Real s = Real(i) / Real(o.rings - 1);
    const Real y = y_top - s * length;
    const std::vector<Real> ring = sections.at(y);
    for (int k = 0; k < o.around; ++k) {
      const Real base = (1 - s) * (top[static_cast<std::size_t>(k)] + o.offset) + s * hem;
      // Below the waist the section includes the legs: keep clear of them, more toward the hem.
      const Real r = std::max(base, ring[static_cast<std::size_t>(k)] + o.offset + Real(0.04) * sections.height * s);
      m.positions.push_back(sections.point(k, r, y));
    }
  }
  close_band(m, o.rings, o.around, true);
  return m;
}

Result<TriangleMesh> make_torso_tube(const Body& body, const SectionGarmentOptions& o) {
  const Result<BodyLandmarks> lm = section_landmarks(body, o);
  if (!lm) return lm.error();
  const BodySections sections(body, lm.value(), o.around);
  // From the chest (below the arms) down past the hips: hugging at the top, 3 cm off below.
  const Real y_top = sections.hip.y() + 0.24f * sections.height;
  const Real y_bottom = sections.hip.y() - 0.06f * sections.height;
  TriangleMesh m;
  std::vector<Real> ring;
  for (int i = 0; i < o.rings; ++i) {
    const Real s = Real(i) / Real(o.rings - 1);
    const Real y = y_top + s * (y_bottom - y_top);
    // Below a torso that ends above y_bottom (the raylib robot's legs leave its hips' mesh at the
    // hip joint), the tube goes on straight down from its last section.
    if (std::vector<Real> here = sections.at(y); mean(here) > 0 || i == 0) ring = std::move(here);
    if (!(mean(ring) > 0)) return make_error(ErrorCode::kInvalidArgument, "tube: found no body surface around the torso");
    // The top two rings hug the chest closely (the tight band the rest hangs from).
    const Real offset = i < 2 ? Real(0.5) * o.offset : o.offset + Real(0.02) * sections.height * std::min(Real(1), 3 * s);
    for (int k = 0; k < o.around; ++k) m.positions.push_back(sections.point(k, ring[static_cast<std::size_t>(k)] + offset, y));
  }
  close_band(m, o.rings, o.around, true);
  return m;
}

Result<TriangleMesh> make_cape(const Body& body, const SectionGarmentOptions& o) {
  const Result<BodyLandmarks> lm = section_landmarks(body, o);
  if (!lm) return lm.error();
  const int around = o.around;
  const BodySections sections(body, lm.value(), around);
  // Across the back (the −Z side, glTF's back), from the shoulder blades down to the knees.
  const Real y_top = sections.hip.y() + 0.27f * sections.height;
  const Real y_bottom = sections.hip.y() - 0.30f * sections.height;
  const std::vector<Real> top = sections.at(y_top);
  if (!(mean(top) > 0)) return make_error(ErrorCode::kInvalidArgument, "cape: found no body surface at the shoulders");
  const int first = around / 12, columns = around / 3 + 1;  // angles −150° … −30°
  // About twice the skirt's length: twice its rows keep the cells about square (1 × 5 cm slivers,
  // from finer columns and the skirt's rows, pleated within a column and crossed themselves).
  const int rings = 2 * o.rings - 1;
  TriangleMesh m;
  for (int i = 0; i < rings; ++i) {
    const Real s = Real(i) / Real(rings - 1);
    const Real y = y_top + s * (y_bottom - y_top);
    const std::vector<Real> ring = sections.at(y);
    for (int c = 0; c < columns; ++c) {
      const int k = first + c;
      const Real hang = top[static_cast<std::size_t>(k)] + (i < 2 ? Real(0.5) : Real(1)) * o.offset + Real(0.03) * sections.height * s;
      const Real r = std::max(hang, ring[static_cast<std::size_t>(k)] + o.offset + Real(0.03) * sections.height * std::min(Real(1), 4 * s));
      m.positions.push_back(sections.point(k, r, y));
    }
  }
  close_band(m, rings, columns, false);
  return m;
}


namespace {

struct OffsetScale {
  Real spacing, tight, loose;
};

OffsetScale offset_scale(const BodyLandmarks& lm, const OffsetGarmentOptions& o) {
  return {o.spacing > 0 ? o.spacing : lm.height / 70, o.tight_offset > 0 ? o.tight_offset : std::min(Real(0.002) * lm.height, Real(0.004)),
          o.loose_offset > 0 ? o.loose_offset : Real(0.015) * lm.height};
}

Real ramp(Real x) { return std::clamp(x, Real(0), Real(1)); }

Result<TriangleMesh> offset_garment(const Body& body, detail::OffsetSurfaceSpec& spec, const BodyLandmarks& lm) {
  spec.arm_side = lm.arm_side;
  return detail::offset_surface(body, spec);
}

}  // namespace

Result<TriangleMesh> make_tshirt(const Body& body, const OffsetGarmentOptions& o) {
  const Result<BodyLandmarks> found = find_landmarks(body);
  if (!found) return found.error();
  const BodyLandmarks& lm = found.value();
  const OffsetScale sc = offset_scale(lm, o);
  // Tight over the shoulders (the yoke the rest hangs from), loosening down to the hem at the
  // hips and out along the sleeves, which end halfway from the shoulder to the elbow.
  const Real y_yoke = std::min(lm.shoulder[0].y(), lm.shoulder[1].y()) - Real(0.03) * lm.height;
  const Real y_hem = lm.pelvis_position.y() + Real(0.02) * lm.height;  // above the thighs' reach
  const Real y_neck = lm.neck_position.y() + Real(0.2) * (lm.head_position.y() - lm.neck_position.y());
  if (!(y_yoke > y_hem) || !(y_neck > y_yoke)) return make_error(ErrorCode::kInvalidArgument, "tshirt: the shoulders are not between the hips and the neck");
  const Real centre = lm.neck_position.x(), reach = lm.torso_half_width;
  const Real sleeve = Real(0.5) * std::max((lm.elbow[0] - lm.shoulder[0]).norm(), (lm.elbow[1] - lm.shoulder[1]).norm());
  detail::OffsetSurfaceSpec spec;
  spec.spacing = sc.spacing;
  spec.max_offset = sc.loose;
  spec.offset = [=](const Vec3& p) {
    const Real down = ramp((y_yoke - p.y()) / (y_yoke - y_hem));
    const Real out = Real(0.7) * ramp((std::abs(p.x() - centre) - reach) / std::max(sleeve, sc.spacing));
    return sc.tight + (sc.loose - sc.tight) * std::max(down, out);
  };
  spec.cuts.push_back({Vec3(0, y_hem, 0), Vec3(0, -1, 0), -1});
  spec.cuts.push_back({Vec3(0, y_neck, 0), Vec3(0, 1, 0), -1});
  const Aabb bounds = compute_bounds(body.skin.mesh.positions);
  spec.box = bounds;
  spec.box.min.y() = y_hem;
  spec.box.max.y() = y_neck;
  for (int side = 0; side < 2; ++side) {
    const Vec3 axis = (lm.elbow[side] - lm.shoulder[side]).normalized();
    const Vec3 end = lm.shoulder[side] + Real(0.5) * (lm.elbow[side] - lm.shoulder[side]);
    spec.cuts.push_back({end, axis, side});
    const Real x = end.x() + (side == 0 ? Real(0.1) : Real(-0.1)) * lm.height;
    if (side == 0) spec.box.max.x() = std::min(bounds.max.x(), x);
    else spec.box.min.x() = std::max(bounds.min.x(), x);
  }
  spec.seed = Vec3(centre, Real(0.5) * (y_yoke + y_hem), lm.neck_position.z() + lm.height);
  return offset_garment(body, spec, lm);
}

Result<TriangleMesh> make_trousers(const Body& body, const OffsetGarmentOptions& o) {
  const Result<BodyLandmarks> found = find_landmarks(body);
  if (!found) return found.error();
  const BodyLandmarks& lm = found.value();
  const OffsetScale sc = offset_scale(lm, o);
  // Skinned from the waist to below the knees (cloth loose over a bending knee or between the
  // thighs gets caught between their proxies), loosening from there down to the ankles.
  const Real y_waist = lm.pelvis_position.y() + Real(0.03) * lm.height;
  const Real y_band = lm.floor + Real(0.22) * lm.height;
  const Real y_ankle = lm.floor + Real(0.07) * lm.height;
  if (!(y_band > y_ankle)) return make_error(ErrorCode::kInvalidArgument, "trousers: the hips are not above the ankles");
  detail::OffsetSurfaceSpec spec;
  spec.spacing = sc.spacing;
  spec.max_offset = sc.loose;
  spec.offset = [=](const Vec3& p) { return sc.tight + (sc.loose - sc.tight) * ramp((y_band - p.y()) / (y_band - y_ankle)); };
  spec.cuts.push_back({Vec3(0, y_waist, 0), Vec3(0, 1, 0), -1});
  spec.cuts.push_back({Vec3(0, y_ankle, 0), Vec3(0, -1, 0), -1});
  spec.ignore_arms = true;
  spec.box = compute_bounds(body.skin.mesh.positions);
  spec.box.min.y() = y_ankle;
  spec.box.max.y() = y_waist;
  spec.seed = lm.pelvis_position + Vec3(0, 0, lm.height);
  return offset_garment(body, spec, lm);
}

const std::vector<std::string>& builtin_garment_names() {
  static const std::vector<std::string> names = {"skirt", "cape", "tube", "tshirt", "trousers"};
  return names;
}

bool is_builtin_garment(const std::string& name) {
  const std::vector<std::string>& names = builtin_garment_names();
  return std::find(names.begin(), names.end(), name) != names.end();
}

Result<BuildSettings> builtin_build_settings(const Body& body, const std::string& name) {
  if (!is_builtin_garment(name)) return make_error(ErrorCode::kInvalidArgument, "unknown built-in garment '" + name + "'");
  BuildSettings settings;
  // The t-shirt's sleeves follow the arms, and the cape's top the shoulders under it.
  if (name == "tshirt" || name == "cape") return settings;
  const Result<BodyLandmarks> lm = find_landmarks(body);
  if (!lm) return lm.error();
  settings.transfer.follow_joints.resize(body.skeleton.joint_count());
  for (std::size_t j = 0; j < settings.transfer.follow_joints.size(); ++j)
    settings.transfer.follow_joints[j] = lm->arm_side[j] == 0 ? 1 : 0;
  return settings;
}

Result<TriangleMesh> make_builtin_garment(const Body& body, const std::string& name) {
  if (name == "skirt") return make_skirt(body);
  if (name == "cape") return make_cape(body);
  if (name == "tube") return make_torso_tube(body);
  if (name == "tshirt") return make_tshirt(body);
  if (name == "trousers") return make_trousers(body);
  return make_error(ErrorCode::kInvalidArgument, "unknown built-in garment '" + name + "' (skirt, cape, tube, tshirt, trousers)");
}

}  // namespace clothsim
