// SPDX-License-Identifier: MIT
#include "clothsim/landmarks.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <limits>
#include <string>

#include "clothsim/mesh.h"

namespace clothsim {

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

struct JointInfo {
  std::vector<Vec3> at;               // bind-pose position per joint
  std::vector<std::uint8_t> weighted;  // carries skin weight
  std::vector<std::uint8_t> leaf;      // weighted, no weighted descendant
};

JointInfo joint_info(const Body& body) {
  const Skeleton& skel = body.skeleton;
  const std::size_t n = skel.joint_count();
  JointInfo info;
  info.at.resize(n);
  for (std::size_t j = 0; j < n; ++j) info.at[j] = skel.inverse_bind[j].inverse().translation();
  info.weighted.assign(n, 0);
  for (const SkinWeights& w : body.skin.weights)
    for (std::size_t k = 0; k < w.joints.size(); ++k)
      if (w.weights[k] > Real(0.05) && w.joints[k] < n) info.weighted[w.joints[k]] = 1;
  std::vector<std::uint8_t> below(n, 0);  // a weighted joint somewhere under j
  for (std::size_t j = n; j-- > 0;) {
    const std::int32_t p = skel.parents[j];
    if (p >= 0 && (info.weighted[j] || below[j])) below[static_cast<std::size_t>(p)] = 1;
  }
  info.leaf.resize(n);
  for (std::size_t j = 0; j < n; ++j) info.leaf[j] = info.weighted[j] && !below[j];
  return info;
}

// The joint the legs hang from: a pelvis/hips joint by name, else where the legs branch off:
// the highest joint with two child chains that reach down to near the floor.
std::int32_t find_pelvis(const Skeleton& skel, const JointInfo& info, Real floor, Real height) {
  for (const char* word : {"pelvis", "hips", "hip"})
    for (std::size_t j = 0; j < skel.joint_count(); ++j)
      if (names_word(skel.names[j], word)) return static_cast<std::int32_t>(j);
  const std::size_t n = skel.joint_count();
  std::vector<Real> lowest(n);  // lowest joint height in each subtree
  for (std::size_t j = 0; j < n; ++j) lowest[j] = info.at[j].y();
  for (std::size_t j = n; j-- > 0;)
    if (skel.parents[j] >= 0) {
      Real& l = lowest[static_cast<std::size_t>(skel.parents[j])];
      l = std::min(l, lowest[j]);
    }
  const Real reach = floor + Real(0.25) * height;
  std::int32_t best = -1;
  Real best_y = -std::numeric_limits<Real>::infinity();
  for (std::size_t j = 0; j < n; ++j) {
    int legs = 0;
    for (std::size_t c = 0; c < n; ++c)
      if (skel.parents[c] == static_cast<std::int32_t>(j) && lowest[c] <= reach && info.at[c].y() < info.at[j].y() + Real(0.05) * height)
        ++legs;
    if (legs >= 2 && info.at[j].y() > best_y) {
      best_y = info.at[j].y();
      best = static_cast<std::int32_t>(j);
    }
  }
  return best;
}

// Lateral reach about the spine of the skin that no arm joint dominates, in a band below the
// arms' branch: the 98th percentile, so that a stray vertex does not set it.
Real torso_reach(const Body& body, const BodyLandmarks& lm, const Vec3& branch) {
  std::vector<Real> lateral;
  const std::vector<Vec3>& pos = body.skin.mesh.positions;
  for (std::size_t v = 0; v < pos.size(); ++v) {
    const SkinWeights& w = body.skin.weights[v];
    const std::size_t dominant = std::max_element(w.weights.begin(), w.weights.end()) - w.weights.begin();
    if (w.joints[dominant] < lm.arm_side.size() && lm.arm_side[w.joints[dominant]] != 0) continue;
    if (pos[v].y() > branch.y() || pos[v].y() < branch.y() - Real(0.1) * lm.height) continue;
    lateral.push_back(std::abs(pos[v].x() - branch.x()));
  }
  if (lateral.empty()) return Real(0.1) * lm.height;
  const std::size_t k = std::min(lateral.size() - 1, static_cast<std::size_t>(Real(0.98) * Real(lateral.size())));
  std::nth_element(lateral.begin(), lateral.begin() + static_cast<std::ptrdiff_t>(k), lateral.end());
  return lateral[k];
}

// Along the arm's polyline (branch point, then its joints out to the hand's tip): where it leaves
// the torso, and the elbow: the first joint at least a tenth of the height beyond that.
void place_arm(const std::vector<Vec3>& line, Real reach, Real height, Vec3& shoulder, Vec3& elbow) {
  const Vec3& origin = line.front();
  shoulder = line.size() > 1 ? line[1] : origin;
  std::size_t after = 1;
  for (std::size_t i = 0; i + 1 < line.size(); ++i) {
    const Real l0 = std::abs(line[i].x() - origin.x()), l1 = std::abs(line[i + 1].x() - origin.x());
    if (l1 >= reach && l0 < reach) {
      const Real t = l1 > l0 ? (reach - l0) / (l1 - l0) : Real(1);
      shoulder = line[i] + t * (line[i + 1] - line[i]);
      after = i + 1;
      break;
    }
  }
  elbow = line.back();
  for (std::size_t i = after; i < line.size(); ++i)
    if ((line[i] - shoulder).norm() >= Real(0.1) * height) {
      elbow = line[i];
      break;
    }
}

// Per side, the lowest weighted leaf that hangs from the spine below the arms, down to near the
// floor; along its chain the hip (first joint), the ankle (first joint in the lowest eighth of
// the height) and the knee (the joint between them nearest their mid-height).
void place_legs(const Skeleton& skel, const JointInfo& info, const std::vector<std::uint8_t>& on_spine, BodyLandmarks& lm) {
  const std::size_t n = skel.joint_count();
  std::array<std::int32_t, 2> tip{{-1, -1}};
  for (std::size_t j = 0; j < n; ++j) {
    if (!info.leaf[j] || on_spine[j] || lm.arm_side[j] != 0 || info.at[j].y() > lm.pelvis_position.y() - Real(0.05) * lm.height) continue;
    const std::int32_t parent = skel.parents[j];
    if (parent < 0 || on_spine[static_cast<std::size_t>(parent)]) continue;  // a foot on its own (IK rigs): no leg
    const int side = info.at[j].x() >= lm.pelvis_position.x() ? 0 : 1;
    if (tip[side] < 0 || info.at[j].y() < info.at[static_cast<std::size_t>(tip[side])].y()) tip[side] = static_cast<std::int32_t>(j);
  }
  if (tip[0] < 0 || tip[1] < 0) return;
  for (int side = 0; side < 2; ++side) {
    std::vector<Vec3> chain;  // hip first
    for (std::int32_t j = tip[side]; j >= 0 && !on_spine[static_cast<std::size_t>(j)]; j = skel.parents[static_cast<std::size_t>(j)])
      chain.insert(chain.begin(), info.at[static_cast<std::size_t>(j)]);
    if (chain.size() < 2) return;
    lm.hip[side] = chain.front();
    // A chain that stops at the knee (IK rigs keep the feet apart): the shin taken to be as long
    // as the thigh, down to a twentieth of the height above the floor.
    const Vec3 last = chain.back(), before = chain[chain.size() - 2];
    const Real low = lm.floor + Real(0.05) * lm.height;
    if (last.y() > lm.floor + Real(0.125) * lm.height && before.y() > last.y())
      chain.push_back(last + (last - before) * std::min(Real(1), (last.y() - low) / (before.y() - last.y())));
    std::size_t ankle = chain.size() - 1;
    for (std::size_t i = 1; i < chain.size(); ++i)
      if (chain[i].y() < lm.floor + Real(0.125) * lm.height) {
        ankle = i;
        break;
      }
    lm.ankle[side] = chain[ankle];
    const Real mid = Real(0.5) * (chain.front().y() + chain[ankle].y());
    lm.knee[side] = Real(0.5) * (chain.front() + chain[ankle]);
    Real best = std::numeric_limits<Real>::infinity();
    for (std::size_t i = 1; i < ankle; ++i)
      if (std::abs(chain[i].y() - mid) < best) {
        best = std::abs(chain[i].y() - mid);
        lm.knee[side] = chain[i];
      }
  }
  lm.has_legs = true;
}

}  // namespace

Result<BodyLandmarks> find_landmarks(const Body& body) {
  const Skeleton& skel = body.skeleton;
  const std::size_t n = skel.joint_count();
  if (n == 0 || body.skin.mesh.positions.empty() || body.skin.weights.size() != body.skin.mesh.positions.size())
    return make_error(ErrorCode::kInvalidArgument, "landmarks need a skinned body (skeleton, skin and a weight per vertex)");
  BodyLandmarks lm;
  const Aabb bounds = compute_bounds(body.skin.mesh.positions);
  lm.floor = bounds.min.y();
  lm.height = bounds.extent().y();
  const JointInfo info = joint_info(body);
  lm.pelvis = find_pelvis(skel, info, lm.floor, lm.height);
  if (lm.pelvis < 0)
    return make_error(ErrorCode::kInvalidArgument, n <= 1 ? "landmarks: the body has no skeleton (a static mesh): no legs or arms to find"
                                                          : "landmarks: found no joint the legs hang from");
  lm.pelvis_position = info.at[static_cast<std::size_t>(lm.pelvis)];
  for (std::size_t j = 0; j < n; ++j)
    if (info.leaf[j] && (lm.head < 0 || info.at[j].y() > info.at[static_cast<std::size_t>(lm.head)].y())) lm.head = static_cast<std::int32_t>(j);
  if (lm.head < 0) return make_error(ErrorCode::kInvalidArgument, "landmarks: no joint carries skin weight");
  lm.head_position = info.at[static_cast<std::size_t>(lm.head)];
  std::vector<std::uint8_t> on_spine(n, 0);  // the head's ancestors
  for (std::int32_t j = lm.head; j >= 0; j = skel.parents[static_cast<std::size_t>(j)]) on_spine[static_cast<std::size_t>(j)] = 1;

  // The arms: per side, the leaf that branches off the spine above the hips and reaches farthest.
  const Real branch_floor = lm.pelvis_position.y() + Real(0.1) * lm.height;
  std::array<std::int32_t, 2> tip{{-1, -1}}, branch{{-1, -1}};
  std::array<Real, 2> best{{0, 0}};
  for (std::size_t j = 0; j < n; ++j) {
    if (!info.leaf[j] || on_spine[j]) continue;
    std::int32_t b = static_cast<std::int32_t>(j);
    while (b >= 0 && !on_spine[static_cast<std::size_t>(b)]) b = skel.parents[static_cast<std::size_t>(b)];
    if (b < 0 || info.at[static_cast<std::size_t>(b)].y() < branch_floor) continue;
    const Real dx = info.at[j].x() - info.at[static_cast<std::size_t>(b)].x();
    const int side = dx >= 0 ? 0 : 1;
    if (std::abs(dx) > best[side]) {
      best[side] = std::abs(dx);
      tip[side] = static_cast<std::int32_t>(j);
      branch[side] = b;
    }
  }
  if (tip[0] < 0 || tip[1] < 0) return make_error(ErrorCode::kInvalidArgument, "landmarks: found no two arms branching off the spine");
  lm.arm_side.assign(n, 0);
  std::array<std::vector<Vec3>, 2> lines;
  for (int side = 0; side < 2; ++side) {
    std::vector<std::int32_t> chain;  // tip up to the branch's child
    for (std::int32_t j = tip[side]; j != branch[side]; j = skel.parents[static_cast<std::size_t>(j)]) chain.push_back(j);
    lm.arm_root[side] = chain.back();
    lines[side].push_back(info.at[static_cast<std::size_t>(branch[side])]);
    for (auto it = chain.rbegin(); it != chain.rend(); ++it) lines[side].push_back(info.at[static_cast<std::size_t>(*it)]);
    lm.hand[side] = lines[side].back();
  }
  for (std::size_t j = 0; j < n; ++j)  // parents come first: a joint inherits its parent's side
    for (int side = 0; side < 2; ++side)
      if (static_cast<std::int32_t>(j) == lm.arm_root[side] || (skel.parents[j] >= 0 && lm.arm_side[static_cast<std::size_t>(skel.parents[j])] == 1 + side))
        lm.arm_side[j] = static_cast<std::uint8_t>(1 + side);
  const std::int32_t top = info.at[static_cast<std::size_t>(branch[0])].y() >= info.at[static_cast<std::size_t>(branch[1])].y() ? branch[0] : branch[1];
  lm.neck = top;
  for (std::int32_t j = lm.head; j >= 0 && j != top; j = skel.parents[static_cast<std::size_t>(j)]) lm.neck = j;
  lm.neck_position = info.at[static_cast<std::size_t>(lm.neck)];
  lm.torso_half_width = torso_reach(body, lm, info.at[static_cast<std::size_t>(top)]);
  for (int side = 0; side < 2; ++side) place_arm(lines[side], lm.torso_half_width, lm.height, lm.shoulder[side], lm.elbow[side]);
  place_legs(skel, info, on_spine, lm);
  return lm;
}

}  // namespace clothsim
