// SPDX-License-Identifier: MIT
//
// The first step's ease-in (GarmentSettings::ease_in): a garment made in the bind pose and
// stepped straight into a pose far from it settles into that pose instead of snapping, the
// caller's pose is what the tight vertices show, the clock does not count the pre-roll, and an
// asset without a skeleton is unaffected.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "clothsim/clothsim.h"
#include "clothsim/io/import.h"
#include "scenes.h"
#include "support/test_support.h"

using namespace clothsim;

namespace {

constexpr Real kDt = Real(1.0 / 60.0);

// The mannequin in its skirt, and a pose far from its bind pose: a high kick, the left thigh
// swung 45° forward.
struct Dressed {
  std::shared_ptr<const Body> body;
  std::shared_ptr<const GarmentAsset> asset;
  Pose stride;
};

Dressed dressed_mannequin() {
  Dressed d;
  d.body = scenes::mannequin();
  Result<TriangleMesh> skirt = make_skirt(*d.body);
  EXPECT_TRUE(skirt.ok()) << skirt.message();
  Result<std::shared_ptr<const GarmentAsset>> asset = build_garment(*d.body, skirt.value());
  EXPECT_TRUE(asset.ok()) << asset.message();
  d.asset = asset.value();
  const Skeleton& skel = d.body->skeleton;
  std::vector<JointTransform> local = skel.rest_local;
  const auto thigh = std::find(skel.names.begin(), skel.names.end(), "thigh_l");
  EXPECT_NE(thigh, skel.names.end());
  JointTransform& kick = local[static_cast<std::size_t>(thigh - skel.names.begin())];
  kick.rotation = Quat(Eigen::AngleAxis<Real>(Real(-45) * kPi / 180, Vec3::UnitX())) * kick.rotation;
  d.stride.joints.resize(local.size());
  local_to_model(skel, local, d.stride.joints);
  return d;
}

// The worst structural strain over the first second held at that pose.
Real peak_strain_from_stride(const Dressed& d, Real ease_in) {
  GarmentSettings s;
  s.ease_in = ease_in;
  Result<Garment> g = Garment::create(d.asset, s);
  EXPECT_TRUE(g.ok()) << g.message();
  Real peak = 0;
  for (int f = 0; f < 60; ++f) {
    const StepResult r = g->step(d.stride, kDt);
    EXPECT_TRUE(r.ok()) << r.message;
    EXPECT_FALSE(r.warnings & kWarnUnstableReset);
    peak = std::max(peak, structural_strain(*d.asset, g->positions()).max);
  }
  return peak;
}

}  // namespace

TEST(EaseIn, SettlesIntoAFarPoseWhereASnapLeavesTheClothStrained) {
  const Dressed d = dressed_mannequin();
  // Snapped, the loose cloth sits on the stride's skinned positions, which LBS stretches over
  // the lifted thigh; eased, it has hung and collided its way there.
  const Real snapped = peak_strain_from_stride(d, 0);
  const Real eased = peak_strain_from_stride(d, Real(0.5));
  EXPECT_LT(eased, Real(0.5) * snapped) << "eased " << eased << ", snapped " << snapped;
}

TEST(EaseIn, TheTightVerticesShowTheCallersPoseAndTheClockStartsAtTheFirstStep) {
  const Dressed d = dressed_mannequin();
  Result<Garment> g = Garment::create(d.asset);
  ASSERT_TRUE(g.ok());
  ASSERT_TRUE(g->step(d.stride, kDt).ok());
  EXPECT_DOUBLE_EQ(g->time(), double(kDt));
  std::vector<Transform> skin(d.asset->joint_count + 1, Transform::Identity());
  for (std::size_t j = 0; j < d.asset->joint_count; ++j) skin[j] = d.stride.joints[j] * d.asset->inverse_bind[j];
  const Span<const Vec3> out = g->positions();
  int tight = 0;
  for (std::size_t v = 0; v < d.asset->vertex_count(); ++v) {
    if (d.asset->regions.vertex_class[v] != VertexClass::kTight) continue;
    Vec3 lbs = Vec3::Zero();
    const SkinWeights& w = d.asset->skin[v];
    for (std::size_t k = 0; k < w.joints.size(); ++k) lbs += w.weights[k] * (skin[w.joints[k]] * d.asset->mesh.positions[v]);
    EXPECT_LT((out[v] - lbs).norm(), Real(1e-4)) << "tight vertex " << v;
    ++tight;
  }
  EXPECT_GT(tight, 0);
}

TEST(EaseIn, ResetCanEaseInAndTheBindPoseNeedsNoPreRoll) {
  const Dressed d = dressed_mannequin();
  // reset(pose, kEaseIn) then a step equals a first step that eases in.
  Result<Garment> first = Garment::create(d.asset);
  Result<Garment> reset = Garment::create(d.asset);
  ASSERT_TRUE(first.ok() && reset.ok());
  ASSERT_TRUE(reset->reset(d.stride, ResetMode::kEaseIn).ok());
  ASSERT_TRUE(first->step(d.stride, kDt).ok());
  ASSERT_TRUE(reset->step(d.stride, kDt).ok());
  EXPECT_EQ(hash_positions(first->positions()), hash_positions(reset->positions()));
  // At the bind pose there is nothing to settle: eased and snapped first steps are the same.
  const Pose bind = bind_pose(d.body->skeleton);
  GarmentSettings off;
  off.ease_in = 0;
  Result<Garment> eased = Garment::create(d.asset);
  Result<Garment> snapped = Garment::create(d.asset, off);
  ASSERT_TRUE(eased.ok() && snapped.ok());
  ASSERT_TRUE(eased->step(bind, kDt).ok());
  ASSERT_TRUE(snapped->step(bind, kDt).ok());
  EXPECT_EQ(hash_positions(eased->positions()), hash_positions(snapped->positions()));
}

TEST(EaseIn, AClothWithoutASkeletonIsUnaffected) {
  Result<scenes::Scene> flag = scenes::make_scene("s2-drape");
  ASSERT_TRUE(flag.ok()) << flag.message();
  GarmentSettings off = flag->settings;
  off.ease_in = 0;
  std::uint64_t hashes[2];
  for (int i = 0; i < 2; ++i) {
    Result<Garment> g = Garment::create(flag->asset, i == 0 ? flag->settings : off);
    ASSERT_TRUE(g.ok());
    Pose pose;
    for (int f = 0; f < 20; ++f) {
      flag->pose_at((f + 1) * double(kDt), pose);
      ASSERT_TRUE(g->step(pose, kDt).ok());
    }
    hashes[i] = hash_positions(g->positions());
  }
  EXPECT_EQ(hashes[0], hashes[1]);
}

TEST(EaseIn, DurationIsValidated) {
  GarmentSettings s;
  for (Real bad : {Real(-1), Real(11), std::numeric_limits<Real>::quiet_NaN()}) {
    s.ease_in = bad;
    EXPECT_FALSE(validate_settings(s).ok()) << bad;
  }
}

// The README's program steps straight into CesiumMan's clip; with the library's ease-in it ends
// no more strained (+10 %) than the same garment eased in by the caller over the clip's first
// half second, as the demo did before the library did it.
TEST(EaseIn, SteppingStraightIntoCesiumMansClipEndsAsWellAsACallerSideEaseIn) {
  CLOTHSIM_REQUIRE_DATA(path, "khronos-gltf/CesiumMan/CesiumMan.glb");
  Result<Body> loaded = io::load_body(path.string());
  ASSERT_TRUE(loaded.ok()) << loaded.message();
  const Body& body = loaded.value();
  for (const char* name : {"skirt", "tshirt"}) {
    Result<TriangleMesh> garment = make_builtin_garment(body, name);
    ASSERT_TRUE(garment.ok()) << garment.message();
    Result<std::shared_ptr<const GarmentAsset>> asset = build_garment(body, garment.value());
    ASSERT_TRUE(asset.ok()) << asset.message();
    Real end[2];
    for (int caller_eases = 0; caller_eases < 2; ++caller_eases) {
      GarmentSettings s;
      if (caller_eases) s.ease_in = 0;
      Result<Garment> g = Garment::create(asset.value(), s);
      ASSERT_TRUE(g.ok());
      const Pose bind = bind_pose(body.skeleton);
      std::vector<JointTransform> local(body.skeleton.joint_count()), rest(local.size());
      for (std::size_t j = 0; j < rest.size(); ++j) {
        const std::int32_t p = body.skeleton.parents[j];
        rest[j] = decompose(p < 0 ? bind.joints[j] : Transform(bind.joints[std::size_t(p)].inverse() * bind.joints[j]));
      }
      Pose pose;
      for (int f = 0; f < 300; ++f) {
        const Real t = Real(f + 1) * kDt;
        sample_local(body.clips[0], body.skeleton, t, WrapMode::kLoop, local);
        const Real u = std::min(Real(1), t / Real(0.5)), w = caller_eases ? u * u * (3 - 2 * u) : Real(1);
        for (std::size_t j = 0; j < local.size(); ++j) {
          local[j].translation = rest[j].translation + w * (local[j].translation - rest[j].translation);
          local[j].rotation = rest[j].rotation.slerp(w, local[j].rotation);
          local[j].scale = rest[j].scale + w * (local[j].scale - rest[j].scale);
        }
        pose.joints.resize(local.size());
        local_to_model(body.skeleton, local, pose.joints);
        const StepResult r = g->step(pose, kDt);
        ASSERT_TRUE(r.ok());
        ASSERT_FALSE(r.warnings & kWarnUnstableReset) << name << " frame " << f;
      }
      end[caller_eases] = structural_strain(*asset.value(), g->positions()).max;
    }
    EXPECT_LE(end[0], Real(1.1) * end[1]) << name << ": library ease-in " << end[0] << ", caller's " << end[1];
  }
}
