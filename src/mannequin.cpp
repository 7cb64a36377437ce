// SPDX-License-Identifier: MIT
//
// The procedural mannequin and its walk cycle.
#include "clothsim/mannequin.h"

#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

namespace clothsim {

namespace {

struct JointDef {
  const char* name;
  int parent;
  Vec3 position;  // bind pose, model space
};

// Bind positions: pelvis at 0.95 m, feet on the floor, arms slightly abducted, facing +Z.
const JointDef kJoints[] = {
    {"pelvis", -1, {0, 0.95f, 0}},        {"spine", 0, {0, 1.10f, 0}},
    {"chest", 1, {0, 1.28f, 0}},          {"neck", 2, {0, 1.47f, 0}},
    {"head", 3, {0, 1.58f, 0}},           {"thigh_l", 0, {0.09f, 0.92f, 0}},
    {"shin_l", 5, {0.09f, 0.50f, 0}},     {"foot_l", 6, {0.09f, 0.08f, 0}},
    {"thigh_r", 0, {-0.09f, 0.92f, 0}},   {"shin_r", 8, {-0.09f, 0.50f, 0}},
    {"foot_r", 9, {-0.09f, 0.08f, 0}},    {"upperarm_l", 2, {0.19f, 1.42f, 0}},
    {"forearm_l", 11, {0.25f, 1.15f, 0}}, {"hand_l", 12, {0.30f, 0.90f, 0}},
    {"upperarm_r", 2, {-0.19f, 1.42f, 0}}, {"forearm_r", 14, {-0.25f, 1.15f, 0}},
    {"hand_r", 15, {-0.30f, 0.90f, 0}},
};
enum Joint : std::uint16_t {
  kPelvis, kSpine, kChest, kNeck, kHead, kThighL, kShinL, kFootL, kThighR, kShinR, kFootR,
  kUpperArmL, kForearmL, kHandL, kUpperArmR, kForearmR, kHandR
};

Real smoothstep(Real e0, Real e1, Real x) {
  const Real t = std::clamp((x - e0) / (e1 - e0), Real(0), Real(1));
  return t * t * (3 - 2 * t);
}

// Piecewise-linear profile through (s, value) samples.
Real profile(const std::vector<std::pair<Real, Real>>& samples, Real s) {
  if (s <= samples.front().first) return samples.front().second;
  for (std::size_t i = 1; i < samples.size(); ++i)
    if (s <= samples[i].first) {
      const Real t = (s - samples[i - 1].first) / (samples[i].first - samples[i - 1].first);
      return samples[i - 1].second + t * (samples[i].second - samples[i - 1].second);
    }
  return samples.back().second;
}

// Weights blended along a chain: breakpoints (s, joint); between consecutive joints a smooth
// band of ±band around the breakpoint of the second.
SkinWeights chain_weights(const std::vector<std::pair<Real, std::uint16_t>>& chain, Real s, Real band) {
  std::uint16_t joints[2] = {chain.front().second, chain.front().second};
  Real weights[2] = {1, 0};
  for (std::size_t i = 1; i < chain.size(); ++i) {
    const Real w = smoothstep(chain[i].first - band, chain[i].first + band, s);
    if (w <= 0) break;
    joints[0] = chain[i - 1].second;
    joints[1] = chain[i].second;
    weights[0] = 1 - w;
    weights[1] = w;
  }
  return make_skin_weights(joints, weights, 2, chain.front().second);
}

struct MeshBuilder {
  SkinnedMesh out;

  // A capped tube along p0 → p1 with elliptical sections (radius_x along `lateral`).
  template <class RadiusFn, class WeightFn>
  void tube(const Vec3& p0, const Vec3& p1, const Vec3& lateral, int around, int rings, RadiusFn radius, WeightFn weight) {
    const Vec3 axis = (p1 - p0).normalized();
    const Vec3 e1 = (lateral - lateral.dot(axis) * axis).normalized();
    const Vec3 e2 = axis.cross(e1);
    const auto base = static_cast<std::uint32_t>(out.mesh.positions.size());
    const std::size_t first_triangle = out.mesh.triangles.size();
    for (int r = 0; r < rings; ++r) {
      const Real s = Real(r) / Real(rings - 1);
      const Vec3 c = p0 + s * (p1 - p0);
      const Vec2 rad = radius(s);
      for (int k = 0; k < around; ++k) {
        const Real phi = 2 * kPi * Real(k) / Real(around);
        const Vec3 p = c + rad.x() * std::cos(phi) * e1 + rad.y() * std::sin(phi) * e2;
        out.mesh.positions.push_back(p);
        out.weights.push_back(weight(s, p));
      }
    }
    const auto ring = [&](int r, int k) { return base + static_cast<std::uint32_t>(r * around + (k % around)); };
    for (int r = 0; r + 1 < rings; ++r)
      for (int k = 0; k < around; ++k) {
        // Outward for e1 × e2 = axis... (counter-clockwise seen from outside).
        out.mesh.triangles.push_back({{ring(r, k), ring(r, k + 1), ring(r + 1, k + 1)}});
        out.mesh.triangles.push_back({{ring(r, k), ring(r + 1, k + 1), ring(r + 1, k)}});
      }
    // Caps: one centre vertex each.
    for (int end = 0; end < 2; ++end) {
      const int r = end == 0 ? 0 : rings - 1;
      const Real s = Real(r) / Real(rings - 1);
      const auto centre = static_cast<std::uint32_t>(out.mesh.positions.size());
      out.mesh.positions.push_back(p0 + s * (p1 - p0));
      out.weights.push_back(weight(s, out.mesh.positions.back()));
      for (int k = 0; k < around; ++k) {
        if (end == 0)
          out.mesh.triangles.push_back({{centre, ring(r, k + 1), ring(r, k)}});
        else
          out.mesh.triangles.push_back({{centre, ring(r, k), ring(r, k + 1)}});
      }
    }
    orient_outward(first_triangle, p0, p1);
  }

  // An ellipsoid centred at c with radii along the model axes, one joint.
  void ellipsoid(const Vec3& c, const Vec3& radii, int around, int rings, std::uint16_t joint) {
    const Vec3 bottom = c - Vec3(0, radii.y(), 0), top = c + Vec3(0, radii.y(), 0);
    tube(bottom, top, Vec3::UnitX(), around, rings,
         [&](Real s) {
           const Real t = 2 * s - 1;
           const Real f = std::sqrt(std::max(Real(0), 1 - t * t));
           return Vec2(radii.x() * f, radii.z() * f);
         },
         [&](Real, const Vec3&) { return SkinWeights::rigid(joint); });
  }

  // Flips the part's triangles if, summed over the part, they face the axis.
  void orient_outward(std::size_t first_tri, const Vec3& p0, const Vec3& p1) {
    double sum = 0;
    for (std::size_t t = first_tri; t < out.mesh.triangles.size(); ++t) {
      const Triangle& tri = out.mesh.triangles[t];
      const Vec3& a = out.mesh.positions[tri.v[0]];
      const Vec3& b = out.mesh.positions[tri.v[1]];
      const Vec3& c = out.mesh.positions[tri.v[2]];
      const Vec3 centre = (a + b + c) / 3;
      const Vec3 axis = (p1 - p0).normalized();
      const Vec3 on_axis = p0 + (centre - p0).dot(axis) * axis;
      sum += (b - a).cross(c - a).dot(centre - on_axis);
    }
    if (sum < 0)
      for (std::size_t t = first_tri; t < out.mesh.triangles.size(); ++t) std::swap(out.mesh.triangles[t].v[1], out.mesh.triangles[t].v[2]);
  }
};

Vec3 joint_position(int j) { return kJoints[j].position; }

}  // namespace

Body make_mannequin(const MannequinOptions& options) {
  Body body;
  for (const JointDef& j : kJoints) {
    JointTransform local;
    local.translation = j.parent < 0 ? j.position : Vec3(j.position - kJoints[j.parent].position);
    body.skeleton.add_joint(j.name, j.parent, local, Transform::Identity());
  }
  bind_at_rest_pose(body.skeleton);

  MeshBuilder mb;
  const int around = std::max(12, options.ring_segments);
  const int limb = std::max(8, around / 2);

  // Torso: hips, waist, chest, shoulders, closing at the neck; the crotch follows the thighs a bit.
  const std::vector<std::pair<Real, Real>> torso_rx = {{0.80f, 0.06f}, {0.86f, 0.13f}, {0.92f, 0.165f}, {1.00f, 0.16f},
                                                       {1.08f, 0.14f}, {1.20f, 0.15f}, {1.32f, 0.17f}, {1.42f, 0.18f},
                                                       {1.47f, 0.10f}, {1.50f, 0.06f}};
  const std::vector<std::pair<Real, Real>> torso_rz = {{0.80f, 0.06f}, {0.86f, 0.10f}, {0.92f, 0.115f}, {1.00f, 0.11f},
                                                       {1.08f, 0.10f}, {1.20f, 0.105f}, {1.32f, 0.11f}, {1.42f, 0.10f},
                                                       {1.47f, 0.07f}, {1.50f, 0.055f}};
  const Real y0 = 0.80f, y1 = 1.50f;
  const std::vector<std::pair<Real, std::uint16_t>> torso_chain = {
      {0, kPelvis}, {(1.02f - y0) / (y1 - y0), kSpine}, {(1.22f - y0) / (y1 - y0), kChest}, {(1.46f - y0) / (y1 - y0), kNeck}};
  mb.tube(Vec3(0, y0, 0), Vec3(0, y1, 0), Vec3::UnitX(), around, 36,
          [&](Real s) {
            const Real y = y0 + s * (y1 - y0);
            return Vec2(profile(torso_rx, y), profile(torso_rz, y));
          },
          [&](Real s, const Vec3& p) {
            SkinWeights w = chain_weights(torso_chain, s, 0.06f);
            const Real wt = Real(0.6) * smoothstep(0.93f, 0.82f, p.y()) * smoothstep(0.0f, 0.06f, std::abs(p.x()));
            if (wt <= 0) return w;
            std::uint16_t j[5];
            Real ws[5];
            std::size_t n = 0;
            for (int k = 0; k < kMaxInfluences; ++k)
              if (w.weights[k] > 0) {
                j[n] = w.joints[k];
                ws[n++] = w.weights[k] * (1 - wt);
              }
            j[n] = p.x() > 0 ? kThighL : kThighR;
            ws[n++] = wt;
            return make_skin_weights(j, ws, n);
          });

  // Neck and head.
  mb.tube(Vec3(0, 1.45f, 0), Vec3(0, 1.56f, 0), Vec3::UnitX(), 16, 4, [](Real) { return Vec2(0.055f, 0.055f); },
          [](Real s, const Vec3&) { return chain_weights({{0, kNeck}, {1, kHead}}, s, 0.4f); });
  mb.ellipsoid(Vec3(0, 1.64f, 0.01f), Vec3(0.085f, 0.115f, 0.10f), 24, 16, kHead);

  // Legs: thigh, knee, calf, ankle.
  for (int side = 0; side < 2; ++side) {
    const std::uint16_t thigh = side == 0 ? kThighL : kThighR;
    const std::uint16_t shin = side == 0 ? kShinL : kShinR;
    const std::uint16_t foot = side == 0 ? kFootL : kFootR;
    const Vec3 hip = joint_position(thigh), knee = joint_position(shin), ankle = joint_position(foot);
    const Real s_knee = (hip.y() - knee.y()) / (hip.y() - ankle.y());
    // The thigh starts inside the hips (r 0.07 < the torso's half-width minus 0.09) and the upper
    // thigh blends from the pelvis, as a rig's weights would, so the hip surface moves smoothly.
    const std::vector<std::pair<Real, Real>> r = {{0, 0.070f}, {0.08f, 0.085f}, {0.30f, 0.070f}, {s_knee, 0.050f},
                                                  {0.65f, 0.055f}, {1, 0.035f}};
    mb.tube(hip, ankle, Vec3::UnitX(), limb, 32, [&](Real s) { return Vec2(profile(r, s), profile(r, s)); },
            [&](Real s, const Vec3&) {
              return chain_weights({{0, kPelvis}, {0.10f, thigh}, {s_knee, shin}, {0.97f, foot}}, s, 0.06f);
            });
    mb.ellipsoid(ankle + Vec3(0, -0.035f, 0.06f), Vec3(0.045f, 0.04f, 0.12f), 16, 8, foot);
  }

  // Arms: shoulder, elbow, wrist, and a flat hand.
  for (int side = 0; side < 2; ++side) {
    const std::uint16_t upper = side == 0 ? kUpperArmL : kUpperArmR;
    const std::uint16_t fore = side == 0 ? kForearmL : kForearmR;
    const std::uint16_t hand = side == 0 ? kHandL : kHandR;
    const Vec3 shoulder = joint_position(upper), elbow = joint_position(fore), wrist = joint_position(hand);
    const Real s_elbow = (elbow - shoulder).norm() / ((elbow - shoulder).norm() + (wrist - elbow).norm());
    const std::vector<std::pair<Real, Real>> r = {{0, 0.048f}, {s_elbow, 0.036f}, {1, 0.028f}};
    mb.tube(shoulder, wrist, Vec3::UnitZ(), 16, 22, [&](Real s) { return Vec2(profile(r, s), profile(r, s)); },
            [&](Real s, const Vec3&) {
              return chain_weights({{0, kChest}, {0.06f, upper}, {s_elbow, fore}, {0.98f, hand}}, s, 0.05f);
            });
    const Vec3 dir = (wrist - elbow).normalized();
    mb.ellipsoid(wrist + 0.08f * dir, Vec3(0.022f, 0.08f, 0.04f), 12, 8, hand);
  }

  body.skin = std::move(mb.out);
  body.mesh_names = {"mannequin"};
  body.source_mesh.assign(body.skin.mesh.positions.size(), 0);
  body.clips.push_back(make_walk_clip(body.skeleton));
  return body;
}

AnimationClip make_walk_clip(const Skeleton& skeleton, Real period) {
  AnimationClip clip;
  clip.name = "walk";
  clip.duration = period;
  constexpr int kKeys = 31;
  const auto deg = [](Real d) { return d * kPi / 180; };
  const auto rot_x = [](Real a) { return Quat(Eigen::AngleAxis<Real>(a, Vec3::UnitX())); };
  const auto channel = [&](const char* name) -> JointChannel* {
    const std::int32_t j = skeleton.find(name);
    if (j < 0) return nullptr;
    clip.channels.push_back(JointChannel{});
    clip.channels.back().joint = j;
    return &clip.channels.back();
  };
  clip.channels.reserve(16);
  JointChannel* pelvis = channel("pelvis");
  JointChannel* spine = channel("spine");
  JointChannel* legs[2][3] = {{channel("thigh_l"), channel("shin_l"), channel("foot_l")},
                              {channel("thigh_r"), channel("shin_r"), channel("foot_r")}};
  JointChannel* arms[2][2] = {{channel("upperarm_l"), channel("forearm_l")}, {channel("upperarm_r"), channel("forearm_r")}};
  for (int k = 0; k < kKeys; ++k) {
    const Real t = period * Real(k) / Real(kKeys - 1);
    const Real phase = 2 * kPi * t / period;
    if (pelvis != nullptr) {
      pelvis->translation.times.push_back(t);
      pelvis->translation.values.push_back(skeleton.rest_local[static_cast<std::size_t>(pelvis->joint)].translation +
                                           Vec3(0, 0.015f * std::cos(2 * phase), 0));
      pelvis->rotation.times.push_back(t);
      pelvis->rotation.values.push_back(Quat(Eigen::AngleAxis<Real>(deg(4) * std::sin(phase), Vec3::UnitY())) *
                                        Quat(Eigen::AngleAxis<Real>(deg(2) * std::cos(phase), Vec3::UnitZ())));
    }
    if (spine != nullptr) {
      spine->rotation.times.push_back(t);
      spine->rotation.values.push_back(Quat(Eigen::AngleAxis<Real>(-deg(6) * std::sin(phase), Vec3::UnitY())));
    }
    for (int side = 0; side < 2; ++side) {
      const Real ph = phase + (side == 0 ? 0 : kPi);
      // Thigh: negative pitch swings the leg forward (+Z). Knee flexes most mid-swing.
      const Real thigh = -deg(25) * std::sin(ph);
      const Real knee = deg(5) + deg(45) * std::pow(std::max(Real(0), std::cos(ph)), Real(1.5));
      const Real ankle = deg(8) * std::sin(ph);
      const Real values[3] = {thigh, knee, ankle};
      for (int j = 0; j < 3; ++j)
        if (legs[side][j] != nullptr) {
          legs[side][j]->rotation.times.push_back(t);
          legs[side][j]->rotation.values.push_back(rot_x(values[j]));
        }
      // Arms swing against the leg of their side.
      if (arms[side][0] != nullptr) {
        arms[side][0]->rotation.times.push_back(t);
        arms[side][0]->rotation.values.push_back(rot_x(deg(18) * std::sin(ph)));
      }
      if (arms[side][1] != nullptr) {
        arms[side][1]->rotation.times.push_back(t);
        arms[side][1]->rotation.values.push_back(rot_x(-deg(15) - deg(10) * std::max(Real(0), -std::sin(ph))));
      }
    }
  }
  return clip;
}

}  // namespace clothsim
