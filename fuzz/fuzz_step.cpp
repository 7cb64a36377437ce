// SPDX-License-Identifier: MIT
//
// Fuzz target: bytes → a small cloth (vertices, triangles, pins, proxies), build settings, garment
// settings, world colliders and ten poses / time steps → build_cloth + Garment::create + 10 steps. Any input must
// give an error or finite output: a NaN or infinity reaching the positions is a failure.
#include <fuzzer/FuzzedDataProvider.h>

#include <cmath>
#include <cstdint>
#include <optional>
#include <vector>

#include "clothsim/clothsim.h"

using namespace clothsim;

namespace {

Real any_real(FuzzedDataProvider& in) {
  switch (in.ConsumeIntegralInRange<int>(0, 7)) {
    case 0: return std::numeric_limits<Real>::quiet_NaN();
    case 1: return std::numeric_limits<Real>::infinity();
    case 2: return 0;
    case 3: return in.ConsumeFloatingPoint<Real>();  // anything, huge included
    default: return in.ConsumeFloatingPointInRange<Real>(-2, 2);
  }
}

Real positive(FuzzedDataProvider& in, Real lo, Real hi) {
  return in.ConsumeBool() ? any_real(in) : in.ConsumeFloatingPointInRange<Real>(lo, hi);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  FuzzedDataProvider in(data, size);
  TriangleMesh mesh;
  const int n = in.ConsumeIntegralInRange<int>(0, 40);
  for (int i = 0; i < n; ++i) {
    const bool wild = in.ConsumeIntegralInRange<int>(0, 15) == 0;
    mesh.positions.push_back(wild ? Vec3(any_real(in), any_real(in), any_real(in))
                                  : Vec3(in.ConsumeFloatingPointInRange<Real>(-1, 1), in.ConsumeFloatingPointInRange<Real>(-1, 1),
                                         in.ConsumeFloatingPointInRange<Real>(-1, 1)));
  }
  const int nt = in.ConsumeIntegralInRange<int>(0, 60);
  for (int t = 0; t < nt; ++t)
    mesh.triangles.push_back({{in.ConsumeIntegralInRange<std::uint32_t>(0, static_cast<std::uint32_t>(n + 1)),
                               in.ConsumeIntegralInRange<std::uint32_t>(0, static_cast<std::uint32_t>(n + 1)),
                               in.ConsumeIntegralInRange<std::uint32_t>(0, static_cast<std::uint32_t>(n + 1))}});
  std::vector<Pin> pins;
  const int np = in.ConsumeIntegralInRange<int>(0, 6);
  for (int i = 0; i < np; ++i)
    pins.push_back(Pin{in.ConsumeIntegralInRange<std::uint32_t>(0, static_cast<std::uint32_t>(n + 1)), in.ConsumeIntegralInRange<int>(-2, 2)});

  BuildSettings b;
  b.springs.density = positive(in, Real(0.01), 2);
  b.springs.total_mass = in.ConsumeBool() ? positive(in, Real(1e-6), 10) : 0;
  b.springs.structural_stiffness = positive(in, 1, Real(1e9));
  b.springs.shear_stiffness = positive(in, 1, Real(1e9));
  b.springs.bend_stiffness = positive(in, 0, Real(1e6));
  b.springs.dihedral_stiffness = b.springs.bend_stiffness;
  b.springs.bend = in.ConsumeBool() ? BendModel::kDihedral : BendModel::kDistance;
  b.springs.tethers = in.ConsumeBool();
  const int nproxies = in.ConsumeIntegralInRange<int>(0, 3);
  for (int i = 0; i < nproxies; ++i) {
    ColliderProxy p;
    switch (in.ConsumeIntegralInRange<int>(0, 5)) {
      case 0: p.shape = ColliderShape::sphere(positive(in, Real(0.01), 1)); break;
      case 1: p.shape = ColliderShape::capsule(positive(in, Real(0.01), 1), positive(in, 0, 1)); break;
      case 2: p.shape = ColliderShape::tapered_capsule(positive(in, Real(0.01), 1), positive(in, Real(0.01), 1), positive(in, 0, 1)); break;
      case 3: p.shape = ColliderShape::cylinder(positive(in, Real(0.01), 1), positive(in, Real(0.01), 1)); break;
      case 4: p.shape = ColliderShape::plane(); break;
      default: p.shape = ColliderShape::box(Vec3(positive(in, Real(0.01), 1), positive(in, Real(0.01), 1), positive(in, Real(0.01), 1))); break;
    }
    p.joint = in.ConsumeIntegralInRange<int>(-2, 2);
    p.local = Transform(Eigen::Translation<Real, 3>(any_real(in), in.ConsumeFloatingPointInRange<Real>(-1, 1), 0));
    b.proxies.push_back(p);
  }
  Result<std::shared_ptr<const GarmentAsset>> asset = build_cloth(mesh, pins, b);
  if (!asset) return 0;

  GarmentSettings s;
  s.integrator = static_cast<Integrator>(in.ConsumeIntegralInRange<int>(0, 5));
  s.substeps = in.ConsumeIntegralInRange<int>(0, 6);
  set_iterations(s, in.ConsumeIntegralInRange<int>(0, 8));
  s.linear_damping = positive(in, 0, 5);
  s.stiffness_scale = positive(in, Real(0.01), 100);
  s.inertia_scale = in.ConsumeFloatingPointInRange<Real>(-0.5f, 1.5f);
  s.collision.thickness = positive(in, 0, Real(0.05));
  s.max_speed = positive(in, 1, 100);
  s.wind.velocity = in.ConsumeBool() ? Vec3(any_real(in), any_real(in), any_real(in)) : Vec3::Zero();
  s.wind.gust_amplitude = positive(in, 0, 1);
  s.wind.turbulence = positive(in, 0, 1);
  s.collision.continuous = in.ConsumeBool();
  s.collision.path = in.ConsumeBool() ? CollisionPath::kFclOnly : CollisionPath::kClosedForm;
  s.collision.edges = in.ConsumeBool();
  s.self_collision.enabled = in.ConsumeBool();
  s.self_collision.thickness = positive(in, 0, Real(0.05));  // 0 is refused by create()
  s.self_collision.friction = positive(in, 0, 2);
  s.collision.proxies = in.ConsumeBool();
  s.self_collision.substep_interval = in.ConsumeIntegralInRange<int>(0, 5);  // 0 is refused by create()
  s.self_collision.edges = in.ConsumeBool();
  s.self_collision.clear_interval = in.ConsumeIntegralInRange<int>(0, 5);  // 0 is refused by create()
  Result<Garment> garment = Garment::create(asset.value(), s);
  if (!garment) return 0;
  // World colliders, some of them removed or moved between steps.
  WorldColliders world;
  const int nworld = in.ConsumeIntegralInRange<int>(0, 3);
  for (int i = 0; i < nworld; ++i) {
    const Transform at(Eigen::Translation<Real, 3>(any_real(in), in.ConsumeFloatingPointInRange<Real>(-1, 1), 0));
    switch (in.ConsumeIntegralInRange<int>(0, 3)) {
      case 0: (void)world.add_shape(ColliderShape::box(Vec3::Constant(positive(in, Real(0.001), 1))), at); break;
      case 1: (void)world.add_shape(ColliderShape::capsule(positive(in, Real(0.001), 1), positive(in, 0, 1)), at); break;
      case 2: {
        HeightField f;
        f.columns = in.ConsumeIntegralInRange<std::uint32_t>(1, 5);
        f.rows = in.ConsumeIntegralInRange<std::uint32_t>(1, 5);
        f.spacing = positive(in, Real(0.01), 1);
        for (std::uint32_t k = 0; k < f.columns * f.rows; ++k) f.heights.push_back(in.ConsumeBool() ? any_real(in) : Real(0));
        (void)world.add_height_field(f, at);
        break;
      }
      default: (void)world.add_mesh(mesh, at, in.ConsumeBool() ? MeshSides::kOutside : MeshSides::kTwoSided); break;
    }
  }
  garment->set_world_colliders(&world);

  const std::size_t joints = asset.value()->joint_count;
  // The body's surface: the cloth's own mesh moved off it, bound to a joint that may not exist.
  if (in.ConsumeBool()) {
    auto body = std::make_shared<BodyColliderMesh>();
    body->positions = mesh.positions;
    const Vec3 by(0, in.ConsumeFloatingPointInRange<Real>(-1, 1), 0);
    for (Vec3& p : body->positions) p += by;
    body->triangles = mesh.triangles;
    body->joint_count = joints;
    body->weights.assign(mesh.positions.size(), SkinWeights::rigid(in.ConsumeIntegralInRange<std::uint16_t>(0, 3)));
    (void)garment->set_body_collider(std::move(body));
  }
  // An outfit of two: the same cloth under itself, stepped first.
  std::optional<Garment> under;
  if (in.ConsumeBool()) {
    Result<Garment> inner = Garment::create(asset.value(), s);
    if (inner) {
      under.emplace(std::move(inner.value()));
      const Garment* layers[] = {&*under};
      (void)garment->set_inner_layers(Span<const Garment* const>(layers, 1));
    }
  }
  for (int f = 0; f < 10; ++f) {
    Pose pose;
    pose.joints.assign(joints, Transform::Identity());
    for (Transform& t : pose.joints)
      t = Transform(Eigen::Translation<Real, 3>(in.ConsumeFloatingPointInRange<Real>(-1, 1), 0, 0)) *
          Transform(Eigen::AngleAxis<Real>(in.ConsumeFloatingPointInRange<Real>(-3, 3), Vec3::UnitZ()));
    if (in.ConsumeIntegralInRange<int>(0, 20) == 0 && joints > 0) pose.joints[0](0, 3) = any_real(in);
    if (in.ConsumeIntegralInRange<int>(0, 10) == 0) pose.world = Transform(Eigen::Translation<Real, 3>(any_real(in), 0, 0));
    const Real dt = in.ConsumeIntegralInRange<int>(0, 6) == 0 ? any_real(in) : in.ConsumeFloatingPointInRange<Real>(Real(1e-4), Real(0.2));
    if (in.ConsumeIntegralInRange<int>(0, 15) == 0) (void)garment->teleport(pose);
    if (!world.empty() && in.ConsumeIntegralInRange<int>(0, 8) == 0) (void)world.remove(world.colliders()[0].id);
    if (!world.empty() && in.ConsumeIntegralInRange<int>(0, 8) == 0)
      (void)world.set_placement(world.colliders()[0].id, Transform(Eigen::Translation<Real, 3>(0, any_real(in), 0)));
    if (under) (void)under->step(pose, dt);
    (void)garment->step(pose, dt);
    for (const Vec3& p : garment->positions())
      if (!p.allFinite()) __builtin_trap();
    for (const Vec3& nrm : garment->normals())
      if (!nrm.allFinite()) __builtin_trap();
  }
  return 0;
}
