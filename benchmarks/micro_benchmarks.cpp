// SPDX-License-Identifier: MIT
//
// Kernel micro-benchmarks (Google Benchmark; --benchmark_format=json for JSON): skinning, the
// spring pass, particle–proxy queries closed-form vs FCL, the collision stage on the standard
// scenes (closed-form vs FCL-only, with 50 far proxies), and bind time against the seed's
// brute-force nearest vertex.
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <random>

#include "clothsim/clothsim.h"
#include "collision/collision_stage.h"
#include "collision/fcl_backend.h"
#include "scenes.h"

using namespace clothsim;

namespace {

// --- skinning ----------------------------------------------------------------------------------

void BM_SkinLinearBlend(benchmark::State& state) {
  const Body body = make_mannequin();
  const Pose pose = [&] {
    Pose p;
    sample_pose(body.clips[0], body.skeleton, 0.3f, WrapMode::kLoop, p);
    return p;
  }();
  std::vector<Transform> skin(body.skeleton.joint_count());
  std::vector<Vec3> out(body.skin.mesh.positions.size());
  for (auto _ : state) {
    compute_skin_matrices(body.skeleton.inverse_bind, pose, skin);
    skin_linear_blend(skin, body.skin.weights, body.skin.mesh.positions, {}, out, {});
    benchmark::DoNotOptimize(out.data());
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(out.size()));
  state.counters["ns_per_vertex"] = benchmark::Counter(double(out.size()), benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_SkinLinearBlend);

void BM_SkinDualQuaternion(benchmark::State& state) {
  const Body body = make_mannequin();
  Pose pose;
  sample_pose(body.clips[0], body.skeleton, 0.3f, WrapMode::kLoop, pose);
  std::vector<Transform> skin(body.skeleton.joint_count());
  std::vector<DualQuat> dq(skin.size());
  std::vector<Vec3> out(body.skin.mesh.positions.size());
  for (auto _ : state) {
    compute_skin_matrices(body.skeleton.inverse_bind, pose, skin);
    for (std::size_t j = 0; j < skin.size(); ++j) dq[j] = DualQuat::from_transform(skin[j]);
    skin_dual_quaternion(dq, body.skin.weights, body.skin.mesh.positions, {}, out, {});
    benchmark::DoNotOptimize(out.data());
  }
  state.counters["ns_per_vertex"] = benchmark::Counter(double(out.size()), benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_SkinDualQuaternion);

// --- the spring pass: a whole XPBD step of s1-flag-N at 1 substep, per particle and pass ---------

void BM_XpbdPass(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  auto scene = scenes::make_scene("s1-flag-" + std::to_string(n));
  GarmentSettings s = scene->settings;
  s.substeps = 1;
  s.xpbd.passes = static_cast<int>(state.range(1));
  if (state.range(2) != 0) s.kernels = KernelPath::kFloat;
  Garment g = Garment::create(scene->asset, s).value();
  const Pose pose;
  for (int f = 0; f < 60; ++f) (void)g.step(pose, 1 / 60.f);  // hanging
  double solve_us = 0;
  for (auto _ : state) {
    (void)g.step(pose, 1 / 60.f);
    solve_us += g.timings().solve_us;
  }
  const double passes = double(state.iterations()) * double(s.xpbd.passes);
  state.counters["solve_ns_per_particle_per_pass"] = 1000.0 * solve_us / (passes * double(scene->asset->network.dynamic_count));
  state.counters["springs"] = double(scene->asset->network.spring_count());
}
// Third argument 1: KernelPath::kFloat.
BENCHMARK(BM_XpbdPass)
    ->ArgNames({"n", "passes", "float"})
    ->Args({32, 1, 0})->Args({64, 1, 0})->Args({128, 1, 0})->Args({32, 4, 0})
    ->Args({32, 1, 1})->Args({64, 1, 1})->Args({128, 1, 1})->Args({32, 4, 1})
    ->Unit(benchmark::kMicrosecond);

// --- one particle against one proxy ------------------------------------------------------------

struct Points {
  std::vector<Vec3> p;
  explicit Points(std::size_t n) {
    std::mt19937 rng(1);
    std::uniform_real_distribution<Real> u(-0.3f, 0.3f);
    for (std::size_t i = 0; i < n; ++i) p.emplace_back(u(rng), u(rng), u(rng));
  }
};

void BM_ClosedFormCapsule(benchmark::State& state) {
  const Points pts(4096);
  const Vec3 a(0, -0.2f, 0), b(0, 0.2f, 0);
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(distance_to_capsule(pts.p[i++ & 4095], a, b, 0.08f));
  }
}
BENCHMARK(BM_ClosedFormCapsule);

void BM_ClosedFormTaperedCapsule(benchmark::State& state) {
  const Points pts(4096);
  const Vec3 a(0, -0.2f, 0), b(0, 0.2f, 0);
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(distance_to_tapered_capsule(pts.p[i++ & 4095], a, b, 0.09f, 0.06f));
  }
}
BENCHMARK(BM_ClosedFormTaperedCapsule);

void BM_FclCapsuleReused(benchmark::State& state) {
  const Points pts(4096);
  ColliderProxy proxy;
  proxy.shape = ColliderShape::capsule(0.08f, 0.2f);
  detail::FclBackend fcl;
  (void)fcl.init({proxy}, 1);
  const Transform t = Transform::Identity();
  SurfaceDistance d;
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(fcl.point_distance(0, t, pts.p[i++ & 4095], d));
  }
}
BENCHMARK(BM_FclCapsuleReused);

void BM_FclCapsuleRebuiltPerQuery(benchmark::State& state) {
  const Points pts(4096);
  const ColliderShape capsule = ColliderShape::capsule(0.08f, 0.2f);
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(signed_distance(capsule, Transform::Identity(), pts.p[i++ & 4095], DistancePath::kFcl));
  }
}
BENCHMARK(BM_FclCapsuleRebuiltPerQuery);

// --- the broadphase's two paths: clusters × proxies, each pair's boxes or FCL's two trees --------

// Boxes scattered over a character's 2 m: clusters of 12 cm, proxies of 16 cm (a limb's
// capsule), each moved a little every frame as a walk moves them; a few percent of pairs overlap.
struct BroadphaseBoxes {
  std::vector<Aabb> clusters, proxies;
  std::vector<Vec3> centre;  // clusters' then proxies'
  explicit BroadphaseBoxes(std::size_t nc, std::size_t np) : clusters(nc), proxies(np) {
    std::mt19937 rng(7);
    std::uniform_real_distribution<Real> u(-1, 1);
    for (std::size_t i = 0; i < nc + np; ++i) centre.emplace_back(0.3f * u(rng), 1 + 0.8f * u(rng), 0.3f * u(rng));
  }
  void place(int frame) {
    const Real sway = Real(0.02) * std::sin(Real(0.1) * Real(frame));
    for (std::size_t i = 0; i < centre.size(); ++i) {
      const bool cluster = i < clusters.size();
      const Vec3 c = centre[i] + Vec3(sway * Real(i % 3), 0, 0);
      Aabb& b = cluster ? clusters[i] : proxies[i - clusters.size()];
      const Real half = cluster ? Real(0.06) : Real(0.08);
      b.min = c.array() - half;
      b.max = c.array() + half;
    }
  }
};

void BM_BroadphasePairs(benchmark::State& state) {
  const auto nc = static_cast<std::size_t>(state.range(0)), np = static_cast<std::size_t>(state.range(1));
  const bool tree = state.range(2) != 0;
  BroadphaseBoxes boxes(nc, np);
  std::vector<ColliderProxy> proxies(np);
  detail::FclBackend fcl;
  if (!fcl.init(proxies, nc)) std::abort();
  std::vector<detail::ClusterProxyPair> pairs;
  pairs.reserve(nc * np);
  int frame = 0;
  for (auto _ : state) {
    boxes.place(++frame);
    if (tree)
      benchmark::DoNotOptimize(fcl.overlapping_pairs(boxes.proxies, boxes.clusters, pairs));
    else
      detail::direct_overlapping_pairs(boxes.proxies, boxes.clusters, pairs);
    benchmark::DoNotOptimize(pairs.data());
  }
  state.counters["pairs"] = double(nc * np);
  state.counters["overlapping"] = double(pairs.size());
}
// Arguments: clusters, proxies, 0 = each pair, 1 = FCL's trees. 16 × 15 is the walking character,
// 80 × 21 the full poncho, 256 × 50 a 128² cloth among 50 proxies.
BENCHMARK(BM_BroadphasePairs)
    ->ArgsProduct({{16}, {15}, {0, 1}})
    ->ArgsProduct({{80}, {21}, {0, 1}})
    ->ArgsProduct({{64}, {64}, {0, 1}})
    ->ArgsProduct({{256}, {50}, {0, 1}})
    ->ArgsProduct({{256}, {200}, {0, 1}})
    ->Unit(benchmark::kMicrosecond);

// --- the collision stage on a scene: closed-form vs FCL-only, and 50 far proxies ----------------

std::shared_ptr<const GarmentAsset> with_far_proxies(const scenes::Scene& scene, int extra) {
  if (extra == 0) return scene.asset;
  const GarmentAsset& a = *scene.asset;
  auto copy = std::make_shared<GarmentAsset>(a);
  for (int i = 0; i < extra; ++i) {
    ColliderProxy p;
    p.shape = ColliderShape::capsule(0.1f, 0.2f);
    p.joint = a.joint_count > 0 ? static_cast<std::int32_t>(static_cast<std::size_t>(i) % a.joint_count) : -1;
    p.local = Transform(Eigen::Translation<Real, 3>(50.0f + Real(i), 20, 0));
    copy->proxies.push_back(p);
  }
  if (Status s = cook_asset(*copy); !s) std::abort();  // edited after build: re-cook
  return copy;
}

// 600 frames (10 s of the scene) from a new garment, a fixed count: the scenes settle and their
// contacts change, so a count chosen by time would compare different frames.
void BM_CollisionStage(benchmark::State& state, const char* scene_name, CollisionPath path, int far, bool edges) {
  auto scene = scenes::make_scene(scene_name);
  GarmentSettings s = scene->settings;
  s.collision.path = path;
  s.collision.edges = edges;
  Garment g = Garment::create(with_far_proxies(scene.value(), far), s).value();
  Pose pose;
  int frame = 0;
  double collide_us = 0, broadphase_us = 0, tests = 0;
  for (auto _ : state) {
    scene->pose_at(double(++frame) / 60, pose);
    (void)g.step(pose, 1 / 60.f);
    collide_us += g.timings().collide_us;
    broadphase_us += g.timings().proxies_us;
    tests += double(g.stats().proxy_tests);
  }
  const double n = double(state.iterations());
  state.counters["collide_us"] = collide_us / n;
  state.counters["proxies_broadphase_us"] = broadphase_us / n;
  state.counters["tests_per_step"] = tests / n;
}
BENCHMARK_CAPTURE(BM_CollisionStage, legs_closed_form, "s3-legs", CollisionPath::kClosedForm, 0, false)->Unit(benchmark::kMicrosecond)->Iterations(600);
BENCHMARK_CAPTURE(BM_CollisionStage, legs_fcl_only, "s3-legs", CollisionPath::kFclOnly, 0, false)->Unit(benchmark::kMicrosecond)->Iterations(600);
BENCHMARK_CAPTURE(BM_CollisionStage, legs_50_far_proxies, "s3-legs", CollisionPath::kClosedForm, 50, false)->Unit(benchmark::kMicrosecond)->Iterations(600);
BENCHMARK_CAPTURE(BM_CollisionStage, character_closed_form, "character", CollisionPath::kClosedForm, 0, false)->Unit(benchmark::kMicrosecond)->Iterations(600);
BENCHMARK_CAPTURE(BM_CollisionStage, character_fcl_only, "character", CollisionPath::kFclOnly, 0, false)->Unit(benchmark::kMicrosecond)->Iterations(600);
BENCHMARK_CAPTURE(BM_CollisionStage, character_50_far_proxies, "character", CollisionPath::kClosedForm, 50, false)->Unit(benchmark::kMicrosecond)->Iterations(600);
// GarmentSettings::edge_collision's cost: the same scenes with springs pushed out of round proxies.
BENCHMARK_CAPTURE(BM_CollisionStage, drape_closed_form, "s2-drape", CollisionPath::kClosedForm, 0, false)->Unit(benchmark::kMicrosecond)->Iterations(600);
BENCHMARK_CAPTURE(BM_CollisionStage, drape_edges, "s2-drape", CollisionPath::kClosedForm, 0, true)->Unit(benchmark::kMicrosecond)->Iterations(600);
BENCHMARK_CAPTURE(BM_CollisionStage, legs_edges, "s3-legs", CollisionPath::kClosedForm, 0, true)->Unit(benchmark::kMicrosecond)->Iterations(600);
BENCHMARK_CAPTURE(BM_CollisionStage, character_edges, "character", CollisionPath::kClosedForm, 0, true)->Unit(benchmark::kMicrosecond)->Iterations(600);

// --- world colliders: s2-drape settled onto a floor of each kind, and 50 out of its reach -------

enum class Floor { kNone, kPlane, kBox, kHeightField, kMesh, kFarBoxes };

WorldColliders floor_of(Floor kind) {
  WorldColliders world;
  const auto at = [](Real x, Real y, Real z) { return Transform(Eigen::Translation<Real, 3>(x, y, z)); };
  const auto check = [](const Result<WorldColliders::Id>& added) {
    if (!added) std::abort();
  };
  switch (kind) {
    case Floor::kNone: break;
    case Floor::kPlane: check(world.add_shape(ColliderShape::plane(), at(0, -0.1f, 0))); break;
    case Floor::kBox: check(world.add_shape(ColliderShape::box(Vec3(1, 0.05f, 1)), at(0, -0.15f, 0))); break;
    case Floor::kHeightField:  // flat, 41 x 41 samples over 2 m
      check(world.add_height_field(HeightField{41, 41, 0.05f, std::vector<Real>(41 * 41, 0)}, at(-1, -0.1f, -1)));
      break;
    case Floor::kMesh: check(world.add_mesh(scenes::make_grid(41, 41, Vec3(-1, 0, 1), Vec3(2, 0, 0), Vec3(0, 0, -2)), at(0, -0.1f, 0))); break;
    case Floor::kFarBoxes:
      for (int i = 0; i < 50; ++i) check(world.add_shape(ColliderShape::box(Vec3::Constant(0.2f)), at(5.0f + Real(i), 0, 0)));
      break;
  }
  return world;
}

void BM_WorldColliders(benchmark::State& state, Floor kind) {
  auto scene = scenes::make_scene("s2-drape");
  const WorldColliders world = floor_of(kind);
  Garment g = Garment::create(scene->asset, scene->settings).value();
  g.set_world_colliders(&world);
  Pose pose;
  for (int f = 0; f < 120; ++f) (void)g.step(pose, 1 / 60.f);  // settled on the floor
  double collide_us = 0, tests = 0, contacts = 0;
  for (auto _ : state) {
    (void)g.step(pose, 1 / 60.f);
    collide_us += g.timings().collide_us;
    tests += double(g.stats().world_tests);
    contacts += double(g.stats().world_contacts);
  }
  const double n = double(state.iterations());
  state.counters["collide_us"] = collide_us / n;
  state.counters["world_tests_per_step"] = tests / n;
  state.counters["world_contacts_per_step"] = contacts / n;
}
BENCHMARK_CAPTURE(BM_WorldColliders, none, Floor::kNone)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_WorldColliders, plane, Floor::kPlane)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_WorldColliders, box, Floor::kBox)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_WorldColliders, height_field_41x41, Floor::kHeightField)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_WorldColliders, mesh_3200_triangles, Floor::kMesh)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_WorldColliders, boxes_50_out_of_reach, Floor::kFarBoxes)->Unit(benchmark::kMicrosecond);

// --- the body's own surface as the collider: the character walking in a 3 m/s wind ------------

enum class BodyContact { kProxies, kMesh, kBoth };

void BM_BodyCollider(benchmark::State& state, BodyContact kind) {
  auto scene = scenes::make_scene("character");
  GarmentSettings s = scene->settings;
  s.wind.velocity = Vec3(3, 0, 0);
  s.wind.gust_amplitude = 0.3f;
  s.wind.turbulence = 0.2f;
  s.collision.proxies = kind != BodyContact::kMesh;
  Garment g = Garment::create(scene->asset, s).value();
  if (kind != BodyContact::kProxies && !g.set_body_collider(make_body_collider(*scene->body).value()).ok()) std::abort();
  Pose pose;
  int frame = 0;
  double collide_us = 0, proxies_us = 0, tests = 0;
  for (auto _ : state) {
    scene->pose_at(double(++frame) / 60, pose);
    (void)g.step(pose, 1 / 60.f);
    collide_us += g.timings().collide_us;
    proxies_us += g.timings().proxies_us;
    tests += double(g.stats().body_tests);
  }
  const double n = double(state.iterations());
  state.counters["collide_us"] = collide_us / n;
  state.counters["proxies_and_body_skin_us"] = proxies_us / n;
  state.counters["body_tests_per_step"] = tests / n;
}
BENCHMARK_CAPTURE(BM_BodyCollider, proxies, BodyContact::kProxies)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_BodyCollider, mesh, BodyContact::kMesh)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_BodyCollider, both, BodyContact::kBoth)->Unit(benchmark::kMicrosecond);

// --- an outfit: the built-in cape over the built-in tube on the walking character -------------

void BM_Outfit(benchmark::State& state, bool layered) {
  auto scene = scenes::make_scene("character");
  const Body& body = *scene->body;
  Outfit outfit;
  for (const char* name : {"tube", "cape"})
    if (!outfit.add(Garment::create(build_garment(body, make_builtin_garment(body, name).value()).value(), scene->settings).value()).ok())
      std::abort();
  if (!layered && !outfit.layer(1).set_inner_layers({}).ok()) std::abort();
  Pose pose;
  int frame = 0;
  double tests = 0, contacts = 0;
  for (auto _ : state) {
    scene->pose_at(double(++frame) / 60, pose);
    (void)outfit.step(pose, 1 / 60.f);
    tests += double(outfit.layer(1).stats().layer_tests);
    contacts += double(outfit.layer(1).stats().layer_contacts);
  }
  const double n = double(state.iterations());
  state.counters["layer_tests_per_step"] = tests / n;
  state.counters["layer_contacts_per_step"] = contacts / n;
}
BENCHMARK_CAPTURE(BM_Outfit, tube_and_cape_apart, false)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_Outfit, cape_over_tube, true)->Unit(benchmark::kMicrosecond);

// --- bind time: classification + skin transfer, garments of 1k–100k on bodies of 5k–100k -------

// A vertical cylinder body with about `vertices` vertices on a 3-joint chain.
Body cylinder_body(std::size_t vertices) {
  const int around = std::max(16, static_cast<int>(std::sqrt(double(vertices) / 4)));
  const int rings = std::max(4, static_cast<int>(vertices) / around);
  Body body;
  for (int j = 0; j < 3; ++j) {
    JointTransform local;
    local.translation = Vec3(0, j == 0 ? 0.0f : 0.5f, 0);
    body.skeleton.add_joint("j" + std::to_string(j), j - 1, local, Transform::Identity());
  }
  bind_at_rest_pose(body.skeleton);
  body.skin.mesh = scenes::make_tube(around, rings, 0.15f, 1.0f, 1.0f);
  for (const Vec3& p : body.skin.mesh.positions) {
    const Real f = std::clamp(p.y() * 2, Real(0), Real(1.999f));
    const std::uint16_t ids[2] = {static_cast<std::uint16_t>(f), static_cast<std::uint16_t>(std::min(2, static_cast<int>(f) + 1))};
    const Real w[2] = {1 - (f - std::floor(f)), f - std::floor(f)};
    body.skin.weights.push_back(make_skin_weights(ids, w, 2));
  }
  return body;
}

// A garment tube of about `vertices` around the body: hugging at the top, flaring below.
TriangleMesh garment_tube(std::size_t vertices) {
  const int around = std::max(16, static_cast<int>(std::sqrt(double(vertices) / 2)));
  const int rings = std::max(4, static_cast<int>(vertices) / around);
  TriangleMesh m = scenes::make_tube(around, rings, 1.0f, 0.95f, 0.8f);
  for (Vec3& p : m.positions) {
    const Real s = (0.95f - p.y()) / 0.8f;
    const Real r = 0.155f + 0.1f * s;
    p.x() *= r;
    p.z() *= r;
  }
  return m;
}

void BM_Bind(benchmark::State& state) {
  const Body body = cylinder_body(static_cast<std::size_t>(state.range(1)));
  const TriangleMesh garment = garment_tube(static_cast<std::size_t>(state.range(0)));
  BuildSettings b;
  b.proxy_fit.enabled = false;  // classification + transfer + springs
  for (auto _ : state) {
    auto asset = build_garment(body, garment, b);
    benchmark::DoNotOptimize(asset);
  }
  state.counters["garment_vertices"] = double(garment.vertex_count());
  state.counters["body_vertices"] = double(body.skin.mesh.positions.size());
}
BENCHMARK(BM_Bind)->Args({1000, 5000})->Args({10000, 20000})->Args({100000, 100000})->Unit(benchmark::kMillisecond)->Iterations(1);

// Garment fitting (fit_garment): the garment tube made 5 % narrower than the body at its top
// and placed by two landmark pairs, so that the drape has to push its band out of the body.
void BM_FitGarment(benchmark::State& state) {
  const Body body = cylinder_body(static_cast<std::size_t>(state.range(1)));
  TriangleMesh garment = garment_tube(static_cast<std::size_t>(state.range(0)));
  for (Vec3& p : garment.positions) p = Vec3(0.95f * p.x(), p.y(), 0.95f * p.z());
  FitSettings settings;
  settings.landmarks = {{Vec3(0, 0.95f, 0), Vec3(0, 0.95f, 0)}, {Vec3(0, 0.15f, 0), Vec3(0, 0.15f, 0)}};
  int iterations = 0;
  for (auto _ : state) {
    Result<FittedGarment> fitted = fit_garment(body, garment, settings);
    if (!fitted) {
      state.SkipWithError(fitted.message().c_str());
      break;
    }
    iterations = fitted->report.iterations;
    benchmark::DoNotOptimize(fitted);
  }
  state.counters["garment_vertices"] = double(garment.vertex_count());
  state.counters["body_vertices"] = double(body.skin.mesh.positions.size());
  state.counters["drape_iterations"] = double(iterations);
}
BENCHMARK(BM_FitGarment)->Args({3000, 5000})->Args({100000, 100000})->Unit(benchmark::kMillisecond)->Iterations(1);

// The bind's hot loop alone: one closest-point query per garment vertex, each hinted with the
// previous vertex's answer as classify_regions does.
void BM_BodyClosestPoint(benchmark::State& state) {
  const Body body = cylinder_body(static_cast<std::size_t>(state.range(1)));
  const TriangleMesh garment = garment_tube(static_cast<std::size_t>(state.range(0)));
  const TriangleBvh index(body.skin.mesh.positions, body.skin.mesh.triangles);
  for (auto _ : state) {
    std::uint32_t hint = std::numeric_limits<std::uint32_t>::max();
    for (const Vec3& p : garment.positions) {
      const ClosestPoint cp = index.closest_point(p, std::numeric_limits<Real>::infinity(), hint);
      hint = cp.triangle;
      benchmark::DoNotOptimize(cp);
    }
  }
  state.counters["s_per_query"] =
      benchmark::Counter(double(garment.vertex_count()), benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_BodyClosestPoint)->Args({10000, 20000})->Args({100000, 100000})->Unit(benchmark::kMillisecond);

void BM_SeedNearestVertexBruteForce(benchmark::State& state) {
  const Body body = cylinder_body(static_cast<std::size_t>(state.range(1)));
  const TriangleMesh garment = garment_tube(static_cast<std::size_t>(state.range(0)));
  for (auto _ : state) benchmark::DoNotOptimize(nearest_vertices_brute_force(body.skin.mesh.positions, garment.positions));
}
BENCHMARK(BM_SeedNearestVertexBruteForce)->Args({1000, 5000})->Args({10000, 20000})->Args({100000, 100000})->Unit(benchmark::kMillisecond)->Iterations(1);

// --- instances of one asset and saved assets --------------------------------------------------

// The scene's asset without its cooked part, cooked again: as build_garment leaves it, before any
// garment has cooked an integrator's part.
std::shared_ptr<GarmentAsset> freshly_cooked(const scenes::Scene& scene) {
  auto copy = std::make_shared<GarmentAsset>(*scene.asset);
  if (Status s = cook_asset(*copy); !s) std::abort();
  return copy;
}

// Garment::create of the n-th garment of one asset (1: the first, which cooks the integrator's
// shared part; later ones share it), the earlier n − 1 alive.
void BM_CreateGarment(benchmark::State& state, const char* scene_name, int nth) {
  Result<scenes::Scene> scene = scenes::make_scene(scene_name);
  std::vector<Garment> garments;
  garments.reserve(static_cast<std::size_t>(nth));
  for (auto _ : state) {
    state.PauseTiming();
    const std::shared_ptr<GarmentAsset> asset = freshly_cooked(scene.value());
    garments.clear();
    for (int k = 0; k + 1 < nth; ++k) garments.push_back(std::move(Garment::create(asset, scene->settings).value()));
    state.ResumeTiming();
    Result<Garment> g = Garment::create(asset, scene->settings);
    benchmark::DoNotOptimize(g);
    state.PauseTiming();
    garments.clear();
    state.ResumeTiming();
  }
}
BENCHMARK_CAPTURE(BM_CreateGarment, character_1st, "character", 1)->Unit(benchmark::kMicrosecond)->Iterations(30);
BENCHMARK_CAPTURE(BM_CreateGarment, character_16th, "character", 16)->Unit(benchmark::kMicrosecond)->Iterations(30);
BENCHMARK_CAPTURE(BM_CreateGarment, flag128_1st, "s1-flag-128", 1)->Unit(benchmark::kMicrosecond)->Iterations(30);
BENCHMARK_CAPTURE(BM_CreateGarment, flag128_16th, "s1-flag-128", 16)->Unit(benchmark::kMicrosecond)->Iterations(30);

// build_garment of the character's skirt against load_asset of its saved asset.
void BM_BuildCharacterAsset(benchmark::State& state) {
  const Body body = make_mannequin();
  const TriangleMesh skirt = make_skirt(body).value();
  for (auto _ : state) benchmark::DoNotOptimize(build_garment(body, skirt));
}
BENCHMARK(BM_BuildCharacterAsset)->Unit(benchmark::kMicrosecond);

void BM_LoadCharacterAsset(benchmark::State& state) {
  const Body body = make_mannequin();
  const std::shared_ptr<const GarmentAsset> asset = build_garment(body, make_skirt(body).value()).value();
  std::vector<std::uint8_t> bytes;
  if (!save_asset(*asset, bytes)) std::abort();
  for (auto _ : state) benchmark::DoNotOptimize(load_asset(bytes));
  state.counters["bytes"] = double(bytes.size());
}
BENCHMARK(BM_LoadCharacterAsset)->Unit(benchmark::kMicrosecond);

}  // namespace

// One batch of four equal arithmetic tasks (about 18 µs each) on the ThreadPool: what a hand-over
// costs against the work it shares (Arg: threads in all; 1 runs them on the caller).
static void BM_ThreadPoolBatch(benchmark::State& state) {
  ThreadPool pool(static_cast<int>(state.range(0)));
  static double out[4];
  const TaskFunction task = [](void* context, std::size_t i) {
    double x = 1.0 + 1e-9 * double(i), y = 0;
    for (int k = 0; k < 10000; ++k) y += x = x * 1.0000001 + 1e-12;
    static_cast<double*>(context)[i] = y;
  };
  for (auto _ : state) {
    pool.parallel_for(4, task, out);
    benchmark::DoNotOptimize(out[0] + out[3]);
  }
}
BENCHMARK(BM_ThreadPoolBatch)->Arg(1)->Arg(2)->Unit(benchmark::kMicrosecond);

// --- render mesh: a fine mesh following a coarse simulated one (render_mesh.h) ----------------

// A 32×32 sheet hanging from its top row, and a render mesh of range(0)² vertices over it, drawn
// on flat triangles (range(1) = 0), curved patches (1), or flat triangles with learned detail (2:
// its weights learned from a few made-up frames; the cost does not depend on their values).
void BM_RenderMeshUpdate(benchmark::State& state) {
  const int fine = static_cast<int>(state.range(0));
  std::vector<Pin> pins;
  for (std::uint32_t c = 0; c < 32; ++c) pins.push_back({c, kWorldJoint});
  const auto sheet = [](int n) { return scenes::make_grid(n, n, Vec3(0, 1, 0), Vec3(1, 0, 0), Vec3(0, -1, 0)); };
  const auto asset = build_cloth(sheet(32), pins).value();
  GarmentSettings s;
  s.gravity = Vec3(0, Real(-9.81), 3);
  Garment g = Garment::create(asset, s).value();
  for (int f = 0; f < 30; ++f) (void)g.step(Pose{}, 1 / 60.f);
  RenderMeshSettings settings;
  settings.curved = state.range(1) == 1;
  RenderMesh render = RenderMesh::create(asset, sheet(fine), settings).value();
  if (state.range(1) == 2) {
    RenderDetailTrainer trainer = RenderDetailTrainer::create(asset, sheet(fine)).value();
    (void)render.update(g);
    std::vector<Vec3> target(render.positions().begin(), render.positions().end());
    for (int f = 0; f < 4; ++f) {
      for (std::size_t v = 0; v < target.size(); ++v) target[v].z() += Real(0.001 * std::sin(0.37 * double(v * (f + 1))));
      (void)trainer.add_frame(g, target);
    }
    (void)render.set_detail(trainer.finish().value());
  }
  for (auto _ : state) {
    (void)render.update(g);
    benchmark::DoNotOptimize(render.positions().data());
  }
  state.counters["ns_per_render_vertex"] =
      benchmark::Counter(double(state.iterations()) * double(render.vertex_count()), benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.counters["render_vertices"] = double(render.vertex_count());
}
BENCHMARK(BM_RenderMeshUpdate)->ArgsProduct({{64, 128}, {0, 1, 2}})->ArgNames({"", "curved"})->Unit(benchmark::kMicrosecond);

// simplify_mesh at bind time: a 92×92 sheet (8464 vertices, the poncho's size) to range(0).
void BM_SimplifyMesh(benchmark::State& state) {
  const TriangleMesh sheet = scenes::make_grid(92, 92, Vec3(0, 1, 0), Vec3(1, 0, 0), Vec3(0, -1, 0));
  SimplifySettings settings;
  settings.target_vertices = static_cast<std::size_t>(state.range(0));
  std::size_t vertices = 0;
  for (auto _ : state) {
    const Result<TriangleMesh> coarse = simplify_mesh(sheet, settings);
    vertices = coarse ? coarse->positions.size() : 0;
    benchmark::DoNotOptimize(vertices);
  }
  state.counters["vertices"] = double(vertices);
}
BENCHMARK(BM_SimplifyMesh)->Arg(1000)->Arg(4000)->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();

