// SPDX-License-Identifier: MIT
//
// Collider proxies: the closed-form queries against FCL as the oracle, penetration in the
// standard scenes, continuous collision, friction, culling and proxy fitting.
#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <utility>

#include "clothsim/clothsim.h"
#include "collision/collision_stage.h"
#include "scenes.h"
#include "support/test_support.h"

using namespace clothsim;

namespace {

Transform random_pose(std::mt19937& rng) {
  std::uniform_real_distribution<Real> u(-1, 1);
  const Quat q = Quat(u(rng), u(rng), u(rng), u(rng)).normalized();
  Transform t = Transform::Identity();
  t.linear() = q.toRotationMatrix();
  t.translation() = Vec3(u(rng), u(rng), u(rng));
  return t;
}

// The i-th of a row of capsules bound to `joint`, 50 m away from any scene: they can touch nothing.
ColliderProxy far_capsule(int i, std::int32_t joint) {
  ColliderProxy p;
  p.shape = ColliderShape::capsule(0.1f, 0.2f);
  p.joint = joint;
  p.local = Transform(Eigen::Translation<Real, 3>(50.0f + Real(i), 20, 0));
  return p;
}

ColliderShape random_shape(ShapeType type, std::mt19937& rng) {
  std::uniform_real_distribution<Real> r(0.03f, 0.2f), h(0.05f, 0.3f);
  switch (type) {
    case ShapeType::kSphere: return ColliderShape::sphere(r(rng));
    case ShapeType::kCapsule: return ColliderShape::capsule(r(rng), h(rng));
    case ShapeType::kTaperedCapsule: return ColliderShape::tapered_capsule(r(rng), r(rng), h(rng));
    case ShapeType::kCylinder: return ColliderShape::cylinder(r(rng), h(rng));
    case ShapeType::kPlane: return ColliderShape::plane();
    case ShapeType::kBox: return ColliderShape::box(Vec3(r(rng), r(rng), r(rng)));
    case ShapeType::kConvex: break;
  }
  return ColliderShape::sphere(0.1f);
}

// Distance to a tapered capsule's surface by dense sampling of its surface of revolution (the
// profile's two arcs and the tangent line, revolved): an oracle independent of both
// implementations, accurate to the sampling's spacing (~1 mm here).
Real sampled_tapered_distance(const ColliderShape& shape, const Transform& t, const Vec3& p) {
  const Vec3 local = t.inverse() * p;
  const Real h = shape.half_height, ra = shape.radius, rb = shape.radius_top, d = 2 * h;
  const Real phi = std::asin(std::clamp((ra - rb) / d, Real(-1), Real(1)));
  // The profile in the (axial, radial) plane through the point: closest point by sampling.
  const Real axial = local.y(), radial = Vec2(local.x(), local.z()).norm();
  Real best = std::numeric_limits<Real>::infinity();
  const int n = 4000;
  for (int i = 0; i <= n; ++i) {
    const Real s = Real(i) / Real(n);
    Vec2 q;
    if (s < Real(1) / 3) {  // bottom arc from the pole to the tangent point
      const Real a = -kPi / 2 + (phi + kPi / 2) * s * 3;
      q = Vec2(-h + ra * std::sin(a), ra * std::cos(a));
    } else if (s < Real(2) / 3) {  // the straight side
      const Real u = (s - Real(1) / 3) * 3;
      const Vec2 q0(-h + ra * std::sin(phi), ra * std::cos(phi)), q1(h + rb * std::sin(phi), rb * std::cos(phi));
      q = q0 + u * (q1 - q0);
    } else {  // top arc from the tangent point to the pole
      const Real a = phi + (kPi / 2 - phi) * (s - Real(2) / 3) * 3;
      q = Vec2(h + rb * std::sin(a), rb * std::cos(a));
    }
    best = std::min(best, (q - Vec2(axial, radial)).norm());
  }
  return best;
}

// Independent box distance for checking the FCL path of boxes.
Real box_distance(const Vec3& half, const Transform& t, const Vec3& p) {
  const Vec3 local = t.inverse() * p;
  const Vec3 q = local.cwiseAbs() - half;
  return q.cwiseMax(Vec3::Zero()).norm() + std::min(q.maxCoeff(), Real(0));
}

}  // namespace

TEST(ClosedForm, MatchesFclSignedDistanceOverRandomPointsAndPoses) {
  // Tolerances: float rounding for the shapes FCL has exactly (sphere, capsule, cylinder; GJK/EPA
  // inside); tapered capsules go to FCL as an inscribed polyhedron (96 around × 50 profile
  // points), so FCL sees them up to the polyhedron's sagitta smaller. Half-spaces: FCL answers
  // the inside case only (it has no half-space distance).
  struct Case {
    ShapeType type;
    Real tolerance;
  };
  const Case cases[] = {{ShapeType::kSphere, 1e-5f},
                        {ShapeType::kCapsule, 1e-5f},
                        {ShapeType::kCylinder, 1e-5f},
                        {ShapeType::kTaperedCapsule, 5e-4f},
                        {ShapeType::kPlane, 1e-5f}};
  std::mt19937 rng(42);
  std::uniform_real_distribution<Real> u(-0.5f, 0.5f);
  for (const Case& c : cases) {
    int compared = 0, inside = 0;
    for (int pose = 0; pose < 20; ++pose) {
      const ColliderShape shape = random_shape(c.type, rng);
      const Transform t = random_pose(rng);
      for (int i = 0; i < 50; ++i) {
        const Vec3 p = t * Vec3(u(rng), u(rng), u(rng));
        const Result<SurfaceDistance> analytic = signed_distance(shape, t, p);
        ASSERT_TRUE(analytic.ok()) << analytic.message();
        if (c.type == ShapeType::kTaperedCapsule && analytic->distance < 0) {
          // Inside a polytope FCL's depth is MPR's (a penetration, not the minimal one).
          EXPECT_NEAR(-analytic->distance, sampled_tapered_distance(shape, t, p), 1e-3f) << "pose " << pose;
          ++inside;
          ++compared;
          continue;
        }
        const Result<SurfaceDistance> oracle = signed_distance(shape, t, p, DistancePath::kFcl);
        ASSERT_TRUE(oracle.ok()) << oracle.message();
        EXPECT_NEAR(analytic->distance, oracle->distance, c.tolerance)
            << to_string(c.type) << " pose " << pose << " point " << i;
        EXPECT_NEAR(analytic->normal.norm(), 1.0f, 1e-4f);
        // Away from the surface, both agree on the push-out direction too.
        if (std::abs(analytic->distance) > 0.02f) {
          EXPECT_GT(analytic->normal.dot(oracle->normal), 0.98f) << to_string(c.type);
        }
        inside += analytic->distance < 0 ? 1 : 0;
        ++compared;
      }
    }
    EXPECT_EQ(compared, 1000);
    EXPECT_GT(inside, 5) << to_string(c.type) << ": the sample must cover the interior";
  }
}

TEST(ClosedForm, BoxesGoThroughFcl) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<Real> u(-0.5f, 0.5f);
  for (int pose = 0; pose < 10; ++pose) {
    const ColliderShape box = random_shape(ShapeType::kBox, rng);
    const Transform t = random_pose(rng);
    for (int i = 0; i < 50; ++i) {
      const Vec3 p = t * Vec3(u(rng), u(rng), u(rng));
      const Result<SurfaceDistance> d = signed_distance(box, t, p, DistancePath::kFcl);
      ASSERT_TRUE(d.ok()) << d.message();
      EXPECT_NEAR(d->distance, box_distance(box.half_extents, t, p), 2e-3f);
      // A box has no closed form: the default path is FCL's.
      const Result<SurfaceDistance> by_default = signed_distance(box, t, p);
      ASSERT_TRUE(by_default.ok());
      EXPECT_EQ(by_default->distance, d->distance);
    }
  }
}

TEST(ClosedForm, PointOnTheAxisGetsAFixedPushOutDirection) {
  const Vec3 a(0, 0, 0), b(0, 1, 0);
  for (const SurfaceDistance& d :
       {distance_to_capsule(Vec3(0, 0.5f, 0), a, b, 0.1f), distance_to_tapered_capsule(Vec3(0, 0.5f, 0), a, b, 0.1f, 0.05f),
        distance_to_cylinder(Vec3(0, 0.5f, 0), a, b, 0.1f), distance_to_sphere(Vec3::Zero(), Vec3::Zero(), 0.1f)}) {
    EXPECT_TRUE(d.normal.allFinite());
    EXPECT_NEAR(d.normal.norm(), 1.0f, 1e-6f);
    EXPECT_LT(d.distance, 0.0f);
  }
  EXPECT_NEAR(distance_to_capsule(Vec3(0, 0.5f, 0), a, b, 0.1f).normal.dot(Vec3::UnitY()), 0.0f, 1e-6f);
  // A degenerate tapered capsule (one sphere inside the other) is the larger sphere.
  EXPECT_NEAR(distance_to_tapered_capsule(Vec3(1, 0, 0), a, Vec3(0, 0.01f, 0), 0.5f, 0.1f).distance, 0.5f, 1e-6f);
}

TEST(ClosedForm, InvalidShapesAreRejected) {
  EXPECT_FALSE(validate_shape(ColliderShape::sphere(-1)).ok());
  EXPECT_FALSE(validate_shape(ColliderShape::capsule(0.1f, std::numeric_limits<Real>::quiet_NaN())).ok());
  EXPECT_FALSE(validate_shape(ColliderShape::cylinder(0.1f, 0)).ok());
  EXPECT_FALSE(validate_shape(ColliderShape::box(Vec3(1, 0, 1))).ok());
  EXPECT_FALSE(validate_shape(ColliderShape::convex({Vec3::Zero()})).ok());
  ColliderProxy bad;
  bad.shape = ColliderShape::sphere(0.1f);
  bad.joint = 5;
  BuildSettings b;
  b.proxies.push_back(bad);
  EXPECT_FALSE(build_garment(test::make_cylinder_body(2), test::make_square(4, 0.1f, 0.5f), b).ok());
}

namespace {

// The worst of a scene's run: penetration of any dynamic particle into its proxies, and strain.
struct Worst {
  Real penetration = 0;  ///< m, over every frame
  Real strain = 0;       ///< max structural strain from frame `strain_from` on
};

// Steps a scene for `frames` frames; no step may fail or reset.
Worst run_scene(scenes::Scene& scene, GarmentSettings settings, int frames, int strain_from = 0) {
  Worst worst;
  auto garment = Garment::create(scene.asset, settings);
  EXPECT_TRUE(garment.ok()) << garment.message();
  if (!garment) return worst;
  Pose pose;
  for (int f = 0; f < frames; ++f) {
    scene.pose_at(double(f + 1) / scene.fps, pose);
    const StepResult r = garment->step(pose, 1 / scene.fps);
    EXPECT_TRUE(r.ok());
    EXPECT_FALSE(r.has(kWarnUnstableReset)) << "frame " << f;
    worst.penetration = std::max(worst.penetration, max_penetration(garment.value()));
    if (f >= strain_from) worst.strain = std::max(worst.strain, structural_strain(*scene.asset, garment->positions()).max);
  }
  return worst;
}

}  // namespace

TEST(Penetration, DrapeNeverSinksMoreThanAMillimetre) {
  auto scene = scenes::make_scene("s2-drape");
  ASSERT_TRUE(scene.ok());
  EXPECT_LT(run_scene(scene.value(), scene->settings, 600).penetration, 1e-3f);
}

// Particle tests alone let a spring of the falling drape pass through the sphere at one
// substep; its two particles then stay held on either side (max strain 30–50 from frame 60 on).
// Edge tests push the spring out instead. (The impact itself still stretches this cloth up to
// ~14x for a few frames at one XPBD pass: a convergence limit, not a collision one.)
TEST(EdgeCollision, KeepsTheDrapesSpringsOutOfTheSphereAtOneSubstep) {
  auto scene = scenes::make_scene("s2-drape");
  ASSERT_TRUE(scene.ok());
  GarmentSettings s = scene->settings;
  s.substeps = 1;
  s.xpbd.passes = 1;
  s.collision.edges = true;
  const Worst worst = run_scene(scene.value(), s, 240, 120);
  EXPECT_LT(worst.penetration, 1e-3f);
  EXPECT_LT(worst.strain, 2.0f);
}

// An edge touching a capsule near a held (or much heavier) end is pushed out by moving its other
// end: depth / s for a contact at edge parameter s, metres when s is small. The tube on the
// walking mannequin reached strain 44.9 in its first 10 frames that way; the move is capped at
// twice the depth.
TEST(EdgeCollision, NeverFlingsTheFreeEndOfAnEdgeNearAHeldOne) {
  const std::shared_ptr<const Body> body = scenes::mannequin();
  auto scene = scenes::make_character_scene(make_builtin_garment(*body, "tube").value(), "tube");
  ASSERT_TRUE(scene.ok()) << scene.message();
  GarmentSettings s = scene->settings;
  s.collision.edges = true;
  EXPECT_LT(run_scene(scene.value(), s, 20).strain, 1.0f);
}

// With AVX2 the edge pass first keeps a cluster's round candidates near the box of its edges,
// then filters the pairs of edges and candidates eight edges at a time, and runs the exact test
// on the pairs left (and on every candidate of an edge a contact moved after the filter read it).
// It must end with the bits of the plain pass (every pair tested, CLOTHSIM_NO_AVX2), after fewer
// tests: the character at its defaults and with 64 far proxies more, the drape at one substep
// (springs cross its sphere), and scenes crowded with overlapping proxies, where an edge pushed
// out of one is pushed into the next (without them, leaving out the retests passes too).
TEST(EdgeCollision, FilteredPassGivesTheBitsOfThePlainOne) {
#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
  if (!__builtin_cpu_supports("avx2")) GTEST_SKIP() << "this CPU has no AVX2: only the plain pass runs";
#else
  GTEST_SKIP() << "the filter is built for x86-64 only";
#endif
  struct Case {
    const char* scene;
    int substeps;     // 0: the scene's
    int far_proxies;  // capsules 50 m away
    int crowd;        // spheres and (tapered) capsules at random around the first proxy, overlapping
  };
  for (const Case& c : {Case{"character", 0, 0, 0}, Case{"character", 0, 64, 0}, Case{"character", 1, 0, 30},
                        Case{"s2-drape", 1, 0, 0}, Case{"s2-drape", 1, 0, 30}, Case{"s3-legs", 1, 0, 30}}) {
    auto scene = scenes::make_scene(c.scene);
    ASSERT_TRUE(scene.ok()) << scene.message();
    GarmentSettings s = scene->settings;
    s.collision.edges = true;
    if (c.substeps > 0) s.substeps = c.substeps;
    auto asset = std::make_shared<GarmentAsset>(*scene->asset);
    for (int i = 0; i < c.far_proxies; ++i) asset->proxies.push_back(far_capsule(i, 0));
    std::mt19937 rng(7);
    std::uniform_real_distribution<Real> u(-0.3f, 0.3f);
    const ColliderProxy model = asset->proxies.front();
    for (int i = 0; i < c.crowd; ++i) {
      ColliderProxy p = model;
      p.shape = random_shape(i % 3 == 0 ? ShapeType::kSphere : i % 3 == 1 ? ShapeType::kCapsule : ShapeType::kTaperedCapsule, rng);
      p.local = model.local * Transform(Eigen::Translation<Real, 3>(u(rng), u(rng), u(rng))) * random_pose(rng).rotation();
      asset->proxies.push_back(p);
    }
    ASSERT_TRUE(cook_asset(*asset).ok());
    auto run = [&](bool plain) {
      if (plain) setenv("CLOTHSIM_NO_AVX2", "1", 1);
      auto garment = Garment::create(asset, s);
      unsetenv("CLOTHSIM_NO_AVX2");
      EXPECT_TRUE(garment.ok()) << garment.message();
      Pose pose;
      std::uint64_t tests = 0;
      for (int f = 0; f < 90; ++f) {
        scene->pose_at(double(f + 1) / scene->fps, pose);
        EXPECT_TRUE(garment->step(pose, 1 / scene->fps).ok());
        tests += garment->stats().proxy_tests;
      }
      return std::make_pair(hash_positions(garment->positions()), tests);
    };
    const auto filtered = run(false), plain = run(true);
    EXPECT_EQ(filtered.first, plain.first) << c.scene << ", " << c.crowd << " crowded, " << c.far_proxies << " far proxies";
    EXPECT_LT(filtered.second, plain.second) << c.scene << ": the filter kept every pair";
  }
}

// A converged implicit step at one substep per frame used to pull the skirt's contact particles
// into the swinging legs for the push-out to undo, frame after frame, until the skirt hung at
// max strain 6 (implicit Euler, 30 CG iterations) or 8 (fast mass-spring, 5 iterations). Implicit
// Euler's CG filters those contacts; fast mass-spring's last global step holds them.
TEST(ImplicitContacts, ConvergedImplicitStepsDoNotRatchetTheSkirtOnTheLegs) {
  auto scene = scenes::make_scene("s3-legs");
  ASSERT_TRUE(scene.ok());
  for (const auto& [integrator, iterations] :
       {std::pair{Integrator::kImplicitEuler, 30}, std::pair{Integrator::kFastMassSpring, 5}}) {
    SCOPED_TRACE(to_string(integrator));
    GarmentSettings s = scene->settings;
    s.integrator = integrator;
    s.substeps = 1;
    set_iterations(s, iterations);
    const Worst worst = run_scene(scene.value(), s, 360, 240);
    EXPECT_LT(worst.penetration, 1e-3f);
    EXPECT_LT(worst.strain, 1.5f);
  }
}

TEST(Penetration, LegsNeverEnterTheSkirtAtOneAndThreeMetresPerSecond) {
  for (Real speed : {1.0f, 3.0f}) {
    scenes::SceneOverrides o;
    o.hip_speed = speed;
    auto scene = scenes::make_scene("s3-legs", o);
    ASSERT_TRUE(scene.ok());
    EXPECT_LT(run_scene(scene.value(), scene->settings, 600).penetration, 1e-3f) << speed << " m/s";
  }
}

TEST(Penetration, FclOnlyPathAgreesWithTheClosedForm) {
  auto scene = scenes::make_scene("s3-legs");
  ASSERT_TRUE(scene.ok());
  GarmentSettings s = scene->settings;
  s.collision.path = CollisionPath::kFclOnly;
  EXPECT_LT(run_scene(scene.value(), s, 120).penetration, 1e-3f);
}

TEST(ContinuousCollision, AThinCapsuleSweptThroughACalmClothInOneFrameDoesNotTunnel) {
  // A horizontal cloth at y = 0, pinned at its four corners; a capsule of radius 1 cm crosses it
  // from 10 cm above to 10 cm below in a single frame (a shin at 6 m/s).
  const TriangleMesh m = test::make_square(15, 0.6f, 0);
  BuildSettings b;
  b.springs.total_mass = 0.1f;
  ColliderProxy rod;
  rod.name = "rod";
  rod.shape = ColliderShape::capsule(0.01f, 0.15f);
  rod.joint = 0;
  rod.local = Transform(Eigen::AngleAxis<Real>(kPi / 2, Vec3::UnitZ()));  // along x
  b.proxies.push_back(rod);
  auto asset = build_cloth(m, {Pin{0, kWorldJoint}, Pin{14, kWorldJoint}, Pin{210, kWorldJoint}, Pin{224, kWorldJoint}}, b);
  ASSERT_TRUE(asset.ok()) << asset.message();
  for (bool ccd : {true, false}) {
    GarmentSettings s;
    s.substeps = 1;
    s.gravity.setZero();
    s.collision.continuous = ccd;
    auto garment = Garment::create(asset.value(), s);
    Pose pose;
    pose.joints.assign(1, Transform(Eigen::Translation<Real, 3>(0, 0.1f, 0)));
    ASSERT_TRUE(garment->step(pose, 1 / 60.f).ok());
    pose.joints[0] = Transform(Eigen::Translation<Real, 3>(0, -0.1f, 0));
    ASSERT_TRUE(garment->step(pose, 1 / 60.f).ok());
    // Particles in the rod's path (|z| < 2 cm, |x| within its 0.16 m half-length) meet the rod's
    // underside first and must be pushed down under it (y ≈ −0.1 − r − thickness), not left
    // behind above it as it tunnels through (y ≈ 0).
    int crossed = 0, carried = 0;
    for (std::size_t v = 0; v < m.positions.size(); ++v) {
      if (std::abs(m.positions[v].z()) > 0.02f || std::abs(m.positions[v].x()) > 0.14f) continue;
      ++crossed;
      carried += garment->positions()[v].y() < -0.1f ? 1 : 0;
    }
    ASSERT_GT(crossed, 0);
    if (ccd)
      EXPECT_EQ(carried, crossed) << "with continuous collision every particle stays below the rod";
    else
      EXPECT_LT(carried, crossed) << "without it the rod tunnels (this is what the swept test prevents)";
  }
}

TEST(Friction, HoldsADrapedClothThatSlidesOffWithoutIt) {
  // S2 with the cloth off-centre by 15 cm: friction decides whether it stays on the sphere.
  BuildSettings b;
  b.springs.total_mass = 1;
  ColliderProxy sphere;
  sphere.shape = ColliderShape::sphere(0.3f);
  b.proxies.push_back(sphere);
  const TriangleMesh m = scenes::make_grid(20, 20, Vec3(-0.35f, 0.4f, -0.5f), Vec3(1, 0, 0), Vec3(0, 0, 1));
  auto asset = build_cloth(m, {}, b).value();
  // Fast mass-spring holds contact particles out of the sphere in its solve; friction must still
  // feel the normal force that took up.
  for (Integrator integrator : {Integrator::kXpbd, Integrator::kFastMassSpring}) {
    SCOPED_TRACE(to_string(integrator));
    Real mean_y[2];
    for (int with_friction = 0; with_friction < 2; ++with_friction) {
      GarmentSettings s;
      s.integrator = integrator;
      s.collision.static_friction = with_friction ? 1.0f : 0.0f;
      s.collision.kinetic_friction = with_friction ? 0.8f : 0.0f;
      auto garment = Garment::create(asset, s);
      const Pose pose;
      for (int f = 0; f < 240; ++f) ASSERT_TRUE(garment->step(pose, 1 / 60.f).ok());
      Real sum = 0;
      for (const Vec3& p : garment->positions()) sum += p.y();
      mean_y[with_friction] = sum / Real(garment->positions().size());
    }
    EXPECT_LT(mean_y[0], -0.3f) << "frictionless cloth slides off and falls";
    EXPECT_GT(mean_y[1], 0.0f) << "with friction it stays draped";
  }
}

namespace {
// s3-legs with `far` capsules out of the cloth's reach: its positions' hash and its proxy tests.
std::pair<std::uint64_t, std::uint64_t> legs_with_far_proxies(int far, std::size_t* pairs = nullptr) {
  auto scene = scenes::make_scene("s3-legs");
  BuildSettings b;
  b.springs.total_mass = 1;
  for (const ColliderProxy& p : scene->asset->proxies) b.proxies.push_back(p);
  for (int i = 0; i < far; ++i) b.proxies.push_back(far_capsule(i, i % 3));
  std::vector<Pin> pins;
  for (std::uint32_t k = 0; k < 48; ++k) pins.push_back(Pin{k, 0});
  auto asset = build_cloth(scene->asset->mesh, pins, b).value();
  if (pairs) *pairs = asset->proxies.size() * (asset->network.cluster_begin.size() - 1);
  auto garment = Garment::create(asset, scene->settings);
  Pose pose;
  std::uint64_t tests = 0;
  for (int f = 0; f < 120; ++f) {
    scene->pose_at(double(f + 1) / 60, pose);
    EXPECT_TRUE(garment->step(pose, 1 / 60.f).ok());
    tests += garment->stats().proxy_tests;
    EXPECT_LE(garment->stats().proxies_active, 2u);
  }
  return {hash_positions(garment->positions()), tests};
}
}  // namespace

TEST(Culling, FiftyFarProxiesLeaveTheResultBitIdentical) {
  const auto without = legs_with_far_proxies(0), with = legs_with_far_proxies(50);
  EXPECT_EQ(without.first, with.first);
  EXPECT_EQ(without.second, with.second) << "far proxies must never be tested";
  EXPECT_GT(without.second, 0u);
}

// The broadphase tests up to kDirectBroadphasePairs proxy–cluster pairs one by one and more
// through FCL's trees: both must find the same pairs.
TEST(Culling, TheDirectAndTheTreeBroadphaseFindTheSamePairs) {
  std::size_t few = 0, many = 0;
  const auto direct = legs_with_far_proxies(0, &few), tree = legs_with_far_proxies(400, &many);
  ASSERT_LE(few, detail::kDirectBroadphasePairs);
  ASSERT_GT(many, detail::kDirectBroadphasePairs) << "400 far proxies must take the scene past the direct broadphase";
  EXPECT_EQ(direct.first, tree.first);
  EXPECT_EQ(direct.second, tree.second);
}

TEST(Culling, AGarmentWithNoLooseParticleDoesNoCollisionWork) {
  const Body body = test::make_cylinder_body(2, 0.1f);
  // A sleeve hugging the cylinder everywhere: all tight.
  TriangleMesh sleeve;
  for (int r = 0; r < 6; ++r)
    for (int k = 0; k < 16; ++k) {
      const Real a = 2 * kPi * Real(k) / 16;
      sleeve.positions.push_back(Vec3(0.101f * std::cos(a), 0.3f + 0.05f * Real(r), 0.101f * std::sin(a)));
    }
  for (int r = 0; r < 5; ++r)
    for (int k = 0; k < 16; ++k) {
      const auto id = [&](int rr, int kk) { return static_cast<std::uint32_t>(rr * 16 + (kk % 16)); };
      sleeve.triangles.push_back({{id(r, k), id(r, k + 1), id(r + 1, k + 1)}});
      sleeve.triangles.push_back({{id(r, k), id(r + 1, k + 1), id(r + 1, k)}});
    }
  auto asset = build_garment(body, sleeve);
  ASSERT_TRUE(asset.ok()) << asset.message();
  EXPECT_EQ(asset.value()->network.dynamic_count, 0u);
  auto garment = Garment::create(asset.value());
  ASSERT_TRUE(garment->step(bind_pose(body.skeleton), 1 / 60.f).ok());
  EXPECT_EQ(garment->stats().proxy_tests, 0u);
  EXPECT_EQ(garment->stats().proxies_active, 0u);
}

namespace {

// Fraction of a body's vertices inside (within 5 mm of) any fitted proxy, and how far the proxies
// reach beyond the body on average: the mean depth at which the body's surface lies inside them.
void check_fit(const Body& body, const std::vector<ColliderProxy>& proxies, const std::string& what) {
  ASSERT_FALSE(proxies.empty()) << what;
  std::vector<Transform> placement;
  for (const ColliderProxy& p : proxies)
    placement.push_back(body.skeleton.inverse_bind[static_cast<std::size_t>(p.joint)].inverse() * p.local);
  std::size_t contained = 0, counted = 0;
  double depth_sum = 0;
  const Aabb bounds = compute_bounds(body.skin.mesh.positions);
  const Real height = bounds.extent().maxCoeff();
  for (std::size_t v = 0; v < body.skin.mesh.positions.size(); ++v) {
    const Vec3& x = body.skin.mesh.positions[v];
    Real best = std::numeric_limits<Real>::infinity();
    for (std::size_t i = 0; i < proxies.size(); ++i)
      best = std::min(best, distance_to(place_shape(proxies[i].shape, placement[i]), x).distance);
    ++counted;
    contained += best <= 0.005f * height / 1.7f ? 1 : 0;
    depth_sum += std::max(Real(0), -best);
  }
  const double fraction = double(contained) / double(counted);
  const double mean_depth = depth_sum / double(counted) / double(height / 1.7f);  // in metres of a 1.7 m figure
  EXPECT_GE(fraction, 0.95) << what;
  EXPECT_LT(mean_depth, 0.03) << what;
  std::printf("%s: %zu proxies contain %.1f %% of the vertices, surface %.1f mm inside them on average\n", what.c_str(),
              proxies.size(), 100 * fraction, 1000 * mean_depth);
}

}  // namespace

TEST(Fitting, ProxiesCoverTheMannequinWithoutBeingFat) {
  const Body body = make_mannequin();
  const Result<std::vector<ColliderProxy>> fitted = fit_proxies(body, ProxyFitSettings{});
  ASSERT_TRUE(fitted.ok()) << fitted.message();
  check_fit(body, fitted.value(), "mannequin");
  ProxyFitSettings off;
  off.enabled = false;
  ASSERT_TRUE(fit_proxies(body, off).ok());
  EXPECT_TRUE(fit_proxies(body, off)->empty());
  // Nothing to fit is said, not returned as an empty list.
  ProxyFitSettings demanding;
  demanding.min_vertices = 1000000;
  const Result<std::vector<ColliderProxy>> none = fit_proxies(body, demanding);
  EXPECT_FALSE(none.ok());
  EXPECT_NE(none.message().find("nothing to fit"), std::string::npos) << none.message();
}

// Where the skin weights of two bones blend all along them (CesiumMan's right shoulder), the
// vertices the two share lie far from the joint and once made a sphere wider than the limb
// (11.9 cm against bones of 1.9 and 6.2 cm) that reached the torso and pinched the cloth.
TEST(Fitting, AJointSphereIsNoWiderThanItsLimbWhereWeightsBlendFar) {
  Body body = make_mannequin();
  const Skeleton& skel = body.skeleton;
  const auto joint = [&](const char* name) {
    const auto it = std::find(skel.names.begin(), skel.names.end(), name);
    return static_cast<std::uint16_t>(it - skel.names.begin());
  };
  const std::uint16_t upper = joint("upperarm_l"), fore = joint("forearm_l");
  ASSERT_LT(fore, skel.joint_count());
  std::size_t blended = 0;
  for (SkinWeights& w : body.skin.weights) {
    if (w.joints[0] != upper && w.joints[0] != fore) continue;
    const std::uint16_t own = w.joints[0];  // each keeps its bone, sharing 45 % with the other
    w = SkinWeights{};
    w.joints[0] = own, w.weights[0] = Real(0.55);
    w.joints[1] = own == upper ? fore : upper, w.weights[1] = Real(0.45);
    ++blended;
  }
  ASSERT_GT(blended, 50u);
  const std::vector<ColliderProxy> fitted = fit_proxies(body, ProxyFitSettings{}).value();
  Real bone = 0, sphere = 0;
  for (const ColliderProxy& p : fitted) {
    if (p.name == "fit:upperarm_l") bone = std::max(p.shape.radius, p.shape.radius_top);
    if (p.name == "fit:forearm_l:joint") sphere = p.shape.radius;
  }
  ASSERT_GT(bone, 0) << "the blended upper arm still gets a bone";
  EXPECT_GT(sphere, 0);
  EXPECT_LE(sphere, Real(1.5) * bone) << "the elbow sphere spans the blend, not the limb";
}

TEST(Fitting, BuildGarmentTrimsFittedProxiesClearOfTheGarment) {
  auto scene = scenes::make_scene("character");
  ASSERT_TRUE(scene.ok());
  const GarmentAsset& a = *scene->asset;
  const Skeleton& skel = scene->body->skeleton;
  for (const ColliderProxy& p : a.proxies) {
    if (!p.fitted) continue;
    const PlacedShape placed = place_shape(p.shape, skel.inverse_bind[static_cast<std::size_t>(p.joint)].inverse() * p.local);
    for (std::uint32_t q = 0; q < a.network.dynamic_count; ++q)
      ASSERT_GE(distance_to(placed, a.network.rest_positions[q]).distance, 0.0099f) << p.name;
  }
}

// penetration_depths: each point's depth in the deepest proxy, zero outside; max_penetration is
// their maximum. Two overlapping spheres: a point inside both takes the deeper.
TEST(Metrics, PenetrationDepthsAreEachPointsDepthInItsDeepestProxy) {
  BuildSettings b;
  for (const Real x : {Real(0), Real(0.15)}) {
    ColliderProxy sphere;
    sphere.shape = ColliderShape::sphere(0.1f);
    sphere.local = Transform(Eigen::Translation<Real, 3>(x, 0, 0));
    b.proxies.push_back(sphere);
  }
  const TriangleMesh sheet = scenes::make_grid(3, 3, Vec3(-1, 2, 0), Vec3(1, 0, 0), Vec3(0, 0, 1));  // far above them
  const auto asset = build_cloth(sheet, {}, b).value();
  Garment g = Garment::create(asset).value();
  ASSERT_TRUE(g.step(Pose{}, Real(1.0 / 60)).ok());
  const std::vector<Vec3> points = {Vec3(0, 0, 0), Vec3(0.075f, 0, 0), Vec3(0.2f, 0, 0), Vec3(0, 0.5f, 0)};
  std::vector<Real> depths(points.size(), -1);
  penetration_depths(g, points, Span<Real>(depths));
  EXPECT_NEAR(depths[0], 0.1f, 1e-6f);
  EXPECT_NEAR(depths[1], 0.025f, 1e-6f) << "0.025 deep in both: either";
  EXPECT_NEAR(depths[2], 0.05f, 1e-6f) << "in the second sphere only";
  EXPECT_EQ(depths[3], 0);
  EXPECT_EQ(max_penetration(g, points), *std::max_element(depths.begin(), depths.end()));
  std::vector<Real> wrong(2, -1);
  penetration_depths(g, points, Span<Real>(wrong));
  EXPECT_EQ(wrong[0], -1) << "a wrong size is left untouched";
}
