// SPDX-License-Identifier: MIT
//
// Procedural cloth: grids, tubes, and a skirt fitted to any body.
#include <algorithm>
#include <cctype>
#include <cmath>

#include "scenes.h"

namespace clothsim::scenes {

TriangleMesh make_grid(int rows, int columns, const Vec3& origin, const Vec3& u, const Vec3& v) {
  TriangleMesh m;
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < columns; ++c)
      m.positions.push_back(origin + (Real(c) / Real(columns - 1)) * u + (Real(r) / Real(rows - 1)) * v);
  const auto id = [&](int r, int c) { return static_cast<std::uint32_t>(r * columns + c); };
  for (int r = 0; r + 1 < rows; ++r)
    for (int c = 0; c + 1 < columns; ++c) {
      m.triangles.push_back({{id(r, c), id(r, c + 1), id(r + 1, c + 1)}});
      m.triangles.push_back({{id(r, c), id(r + 1, c + 1), id(r + 1, c)}});
    }
  return m;
}

TriangleMesh make_tube(int around, int rings, Real radius, Real y_top, Real height) {
  TriangleMesh m;
  for (int r = 0; r < rings; ++r)
    for (int k = 0; k < around; ++k) {
      const Real phi = 2 * kPi * Real(k) / Real(around);
      m.positions.push_back(Vec3(radius * std::cos(phi), y_top - height * Real(r) / Real(rings - 1), radius * std::sin(phi)));
    }
  const auto id = [&](int r, int k) { return static_cast<std::uint32_t>(r * around + (k % around)); };
  for (int r = 0; r + 1 < rings; ++r)
    for (int k = 0; k < around; ++k) {
      // Outward: going down the rings and around with increasing angle.
      m.triangles.push_back({{id(r, k), id(r, k + 1), id(r + 1, k + 1)}});
      m.triangles.push_back({{id(r, k), id(r + 1, k + 1), id(r + 1, k)}});
    }
  return m;
}

namespace {

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

// "mixamorig:Hips" names the word "hips": the name ends with it after a non-letter.
bool names_word(const std::string& name, const std::string& word) {
  const std::string n = lower(name);
  if (n == word) return true;
  if (n.size() <= word.size() || n.compare(n.size() - word.size(), word.size(), word) != 0) return false;
  return !std::isalpha(static_cast<unsigned char>(n[n.size() - word.size() - 1]));
}

// The joint a skirt hangs from: a pelvis/hips joint by name, else where the legs branch off:
// the highest joint with two child chains that reach down to near the floor.
std::int32_t find_hip_joint(const Skeleton& skel) {
  for (const char* word : {"pelvis", "hips", "hip"})
    for (std::size_t j = 0; j < skel.joint_count(); ++j)
      if (names_word(skel.names[j], word)) return static_cast<std::int32_t>(j);
  const std::size_t n = skel.joint_count();
  std::vector<Vec3> at(n);
  for (std::size_t j = 0; j < n; ++j) at[j] = skel.inverse_bind[j].inverse().translation();
  std::vector<Real> lowest(n);  // lowest joint height in each subtree
  for (std::size_t j = 0; j < n; ++j) lowest[j] = at[j].y();
  for (std::size_t j = n; j-- > 0;)
    if (skel.parents[j] >= 0) lowest[static_cast<std::size_t>(skel.parents[j])] = std::min(lowest[static_cast<std::size_t>(skel.parents[j])], lowest[j]);
  Real floor = std::numeric_limits<Real>::infinity(), top = -floor;
  for (const Vec3& p : at) {
    floor = std::min(floor, p.y());
    top = std::max(top, p.y());
  }
  const Real reach = floor + Real(0.15) * (top - floor);
  std::int32_t best = 0;
  Real best_y = -std::numeric_limits<Real>::infinity();
  for (std::size_t j = 0; j < n; ++j) {
    int legs = 0;
    for (std::size_t c = 0; c < n; ++c)
      if (skel.parents[c] == static_cast<std::int32_t>(j) && lowest[c] <= reach && at[c].y() < at[j].y() + Real(0.05) * (top - floor)) ++legs;
    if (legs >= 2 && at[j].y() > best_y) {
      best_y = at[j].y();
      best = static_cast<std::int32_t>(j);
    }
  }
  return best;
}

// Joints near the hips in the hierarchy (arms are farther): their vertices form the waist section.
std::vector<std::uint8_t> hip_region(const Skeleton& skel, std::int32_t hip) {
  std::vector<std::uint8_t> in(skel.joint_count(), 0);
  for (std::int32_t j = hip; j >= 0; j = skel.parents[static_cast<std::size_t>(j)]) in[static_cast<std::size_t>(j)] = 1;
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

}  // namespace

namespace {

// The body around its hip joint: the vertical axis through the hip, and the body's radius about it
// per angle at any height (the outermost crossing of the plane with the hip region's triangles,
// so any mesh density works). Arms are outside the hip region and do not count.
class BodySections {
 public:
  BodySections(const Body& body, int around) : m_body(body), m_around(around) {
    const Skeleton& skel = body.skeleton;
    height = compute_bounds(body.skin.mesh.positions).extent().y();
    const std::int32_t hip_joint = find_hip_joint(skel);
    hip = skel.inverse_bind[static_cast<std::size_t>(hip_joint)].inverse().translation();
    const std::vector<std::uint8_t> region = hip_region(skel, hip_joint);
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

Status check_body(const Body& body, int around, int rings) {
  if (around < 8 || rings < 3) return make_error(ErrorCode::kInvalidArgument, "a built-in garment needs >= 8 around and >= 3 rings");
  if (body.skeleton.joint_count() == 0 || body.skin.mesh.positions.empty() || body.skin.weights.size() != body.skin.mesh.positions.size())
    return make_error(ErrorCode::kInvalidArgument, "a built-in garment needs a skinned body");
  return {};
}

}  // namespace

Result<TriangleMesh> make_skirt(const Body& body, const SkirtOptions& o) {
  if (Status s = check_body(body, o.around, o.rings); !s) return s.error();
  const BodySections sections(body, o.around);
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

Result<TriangleMesh> make_torso_tube(const Body& body, const SkirtOptions& o) {
  if (Status s = check_body(body, o.around, o.rings); !s) return s.error();
  const BodySections sections(body, o.around);
  // From the chest (below the arms) down past the hips: hugging at the top, 3 cm off below.
  const Real y_top = sections.hip.y() + 0.24f * sections.height;
  const Real y_bottom = sections.hip.y() - 0.06f * sections.height;
  TriangleMesh m;
  for (int i = 0; i < o.rings; ++i) {
    const Real s = Real(i) / Real(o.rings - 1);
    const Real y = y_top + s * (y_bottom - y_top);
    const std::vector<Real> ring = sections.at(y);
    if (!(mean(ring) > 0)) return make_error(ErrorCode::kInvalidArgument, "tube: found no body surface around the torso");
    // The top two rings hug the chest closely (the tight band the rest hangs from).
    const Real offset = i < 2 ? Real(0.5) * o.offset : o.offset + Real(0.02) * sections.height * std::min(Real(1), 3 * s);
    for (int k = 0; k < o.around; ++k) m.positions.push_back(sections.point(k, ring[static_cast<std::size_t>(k)] + offset, y));
  }
  close_band(m, o.rings, o.around, true);
  return m;
}

Result<TriangleMesh> make_cape(const Body& body, const SkirtOptions& o) {
  if (Status s = check_body(body, o.around, o.rings); !s) return s.error();
  const int around = 2 * o.around;  // finer bins: the cape spans a third of the turn
  const BodySections sections(body, around);
  // Across the back (the −Z side, glTF's back), from the shoulder blades down to the knees.
  const Real y_top = sections.hip.y() + 0.27f * sections.height;
  const Real y_bottom = sections.hip.y() - 0.30f * sections.height;
  const std::vector<Real> top = sections.at(y_top);
  if (!(mean(top) > 0)) return make_error(ErrorCode::kInvalidArgument, "cape: found no body surface at the shoulders");
  const int first = around / 12, columns = around / 3 + 1;  // angles −150° … −30°
  TriangleMesh m;
  for (int i = 0; i < o.rings; ++i) {
    const Real s = Real(i) / Real(o.rings - 1);
    const Real y = y_top + s * (y_bottom - y_top);
    const std::vector<Real> ring = sections.at(y);
    for (int c = 0; c < columns; ++c) {
      const int k = first + c;
      const Real hang = top[static_cast<std::size_t>(k)] + (i < 2 ? Real(0.5) : Real(1)) * o.offset + Real(0.03) * sections.height * s;
      const Real r = std::max(hang, ring[static_cast<std::size_t>(k)] + o.offset + Real(0.03) * sections.height * std::min(Real(1), 4 * s));
      m.positions.push_back(sections.point(k, r, y));
    }
  }
  close_band(m, o.rings, columns, false);
  return m;
}

}  // namespace clothsim::scenes
