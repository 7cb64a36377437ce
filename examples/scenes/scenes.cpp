// SPDX-License-Identifier: MIT
//
// The scene table: `character` and the standard scenes of docs/benchmark-scenes.md.
#include "scenes.h"

#include <algorithm>
#include <cmath>

namespace clothsim::scenes {

const std::vector<std::string>& scene_names() {
  static const std::vector<std::string> names = {"character", "s1-flag-32", "s1-flag-64", "s1-flag-128", "s2-drape", "s3-legs", "s4-pile"};
  return names;
}

namespace {

// The benchmark cloths carry 1 kg spread evenly over their free vertices.
BuildSettings benchmark_build(const SceneOverrides& o) {
  BuildSettings b;
  b.springs.total_mass = 1;
  b.springs.solver_parts = o.solver_parts;
  if (o.stiffness > 0) b.springs.structural_stiffness = o.stiffness;
  return b;
}

// XPBD with small steps (one pass per substep); finer cloths need more substeps to hold their
// edges below 1 % strain (measured: 32 → 2, 64 → 3, 128 → 4).
GarmentSettings benchmark_settings(int substeps = 2) {
  GarmentSettings s;
  s.integrator = Integrator::kXpbd;
  s.substeps = substeps;
  s.xpbd.passes = 1;
  return s;
}

// S1: N × N flag, 1 m × 1 m, vertical in the x–y plane at z = 0; row 0 at y = 1 pinned in the world.
Result<Scene> make_flag(int n, const SceneOverrides& o) {
  Scene scene;
  scene.name = "s1-flag-" + std::to_string(n);
  scene.description = "S1: " + std::to_string(n) + "x" + std::to_string(n) + " hanging flag, top row pinned";
  const TriangleMesh mesh = make_grid(n, n, Vec3(-0.5f, 1, 0), Vec3(1, 0, 0), Vec3(0, -1, 0));
  std::vector<Pin> pins;
  for (int c = 0; c < n; ++c) pins.push_back(Pin{static_cast<std::uint32_t>(c), kWorldJoint});
  Result<std::shared_ptr<const GarmentAsset>> asset = build_cloth(mesh, pins, benchmark_build(o));
  if (!asset) return asset.error();
  scene.asset = asset.value();
  scene.settings = benchmark_settings(n <= 32 ? 2 : (n <= 64 ? 3 : 4));
  scene.pose_at = [](double, Pose& pose) {
    pose.joints.clear();
    pose.world = Transform::Identity();
  };
  return scene;
}

// S2: N = 32 cloth, horizontal at y = 0.8, centred over a static sphere of radius 0.3 at the origin.
Result<Scene> make_drape(const SceneOverrides& o) {
  Scene scene;
  scene.name = "s2-drape";
  scene.description = "S2: 32x32 cloth dropped on a sphere";
  const TriangleMesh mesh = make_grid(32, 32, Vec3(-0.5f, 0.8f, -0.5f), Vec3(1, 0, 0), Vec3(0, 0, 1));
  BuildSettings b = benchmark_build(o);
  ColliderProxy sphere;
  sphere.name = "sphere";
  sphere.shape = ColliderShape::sphere(0.3f);
  b.proxies.push_back(sphere);
  Result<std::shared_ptr<const GarmentAsset>> asset = build_cloth(mesh, {}, b);
  if (!asset) return asset.error();
  scene.asset = asset.value();
  scene.settings = benchmark_settings();
  scene.pose_at = [](double, Pose& pose) {
    pose.joints.clear();
    pose.world = Transform::Identity();
  };
  return scene;
}

// S3: a tube skirt (r 0.25 m, 0.5 m, 48 × 16) pinned at y = 1 to a hip moving at 1 m/s along +x;
// two capsule legs (r 0.08 m, 0.4 m between the cap centres) hang from pivots at z = ±0.1 and
// swing about z: θ_L = +30°·sin(2π·1 Hz·t), θ_R = −θ_L. Frames: 0 hip, 1 left leg, 2 right leg.
Result<Scene> make_legs(const SceneOverrides& o) {
  Scene scene;
  scene.name = "s3-legs";
  scene.description = "S3: tube skirt on a hip moving at 1 m/s with two swinging capsule legs";
  const TriangleMesh mesh = make_tube(48, 16, 0.25f, 1.0f, 0.5f);
  std::vector<Pin> pins;
  for (int k = 0; k < 48; ++k) pins.push_back(Pin{static_cast<std::uint32_t>(k), 0});
  BuildSettings b = benchmark_build(o);
  for (int side = 0; side < 2; ++side) {
    ColliderProxy leg;
    leg.name = side == 0 ? "leg_l" : "leg_r";
    leg.shape = ColliderShape::capsule(0.08f, 0.2f);
    leg.joint = 1 + side;
    leg.local = Transform(Eigen::Translation<Real, 3>(0, -0.2f, 0));  // pivot at the top cap's centre
    b.proxies.push_back(leg);
  }
  Result<std::shared_ptr<const GarmentAsset>> asset = build_cloth(mesh, pins, b);
  if (!asset) return asset.error();
  scene.asset = asset.value();
  scene.settings = benchmark_settings();
  const double speed = o.hip_speed > 0 ? double(o.hip_speed) : 1.0;
  scene.pose_at = [speed](double t, Pose& pose) {
    pose.joints.resize(3);
    pose.world = Transform::Identity();
    const Real x = static_cast<Real>(speed * t);
    const Real theta = static_cast<Real>(30.0 * kPi / 180.0 * std::sin(2.0 * kPi * t));
    pose.joints[0] = Transform(Eigen::Translation<Real, 3>(x, 0, 0));
    for (int side = 0; side < 2; ++side) {
      const Real z = side == 0 ? 0.1f : -0.1f;
      const Real a = side == 0 ? theta : -theta;
      pose.joints[static_cast<std::size_t>(1 + side)] =
          Transform(Eigen::Translation<Real, 3>(x, 1.0f, z)) * Transform(Eigen::AngleAxis<Real>(a, Vec3::UnitZ()));
    }
  };
  return scene;
}

// S4: a 1 m x 1 m cloth of 48 x 48 vertices, vertical in the x-y plane at z = 0 with its lower
// edge 0.05 m above a ground plane (y = 0), released at t = 0: it falls and piles onto itself.
// A 1 cm ripple in z along its height (wavelength 0.2 m) makes it buckle into folds, where a
// flat sheet would fall within its own plane.
// Self-collision is on in its settings (the scene is there to measure it), with the edge test and
// 8 substeps: the least that keeps the heap from crossing itself (4 substeps without the edge
// test: 848 crossing pairs at worst; with it, 550; 6 with it, 7; docs/self-collision.md).
Result<Scene> make_pile(const SceneOverrides& o) {
  Scene scene;
  scene.name = "s4-pile";
  scene.description = "S4: 48x48 cloth released upright above the ground, piling onto itself";
  TriangleMesh mesh = make_grid(48, 48, Vec3(-0.5f, 1.05f, 0), Vec3(1, 0, 0), Vec3(0, -1, 0));
  for (Vec3& p : mesh.positions) p.z() = Real(0.01) * std::sin(Real(2 * kPi) * p.y() / Real(0.2));
  BuildSettings b = benchmark_build(o);
  ColliderProxy ground;
  ground.name = "ground";
  ground.shape = ColliderShape::plane();
  b.proxies.push_back(ground);
  Result<std::shared_ptr<const GarmentAsset>> asset = build_cloth(mesh, {}, b);
  if (!asset) return asset.error();
  scene.asset = asset.value();
  scene.settings = benchmark_settings(8);
  scene.settings.self_collision.enabled = true;
  scene.settings.self_collision.edges = true;
  scene.frames = 240;
  scene.pose_at = [](double, Pose& pose) {
    pose.joints.clear();
    pose.world = Transform::Identity();
  };
  return scene;
}

}  // namespace

BuildSettings garment_build(const Body& body, const std::string& garment_name, const SceneOverrides& o) {
  BuildSettings b;
  if (is_builtin_garment(garment_name))
    if (Result<BuildSettings> own = builtin_build_settings(body, garment_name)) b = std::move(own.value());
  if (o.stiffness > 0) b.springs.structural_stiffness = o.stiffness;
  if (o.density > 0) b.springs.density = o.density;
  b.springs.solver_parts = o.solver_parts;
  b.transfer.smoothing_passes = o.skin_smoothing;
  return b;
}

std::shared_ptr<const Body> mannequin() { return std::make_shared<const Body>(make_mannequin()); }

Result<Scene> make_character_scene(const TriangleMesh& garment, const std::string& garment_name, const SceneOverrides& o) {
  const std::shared_ptr<const Body> body = mannequin();
  Result<Scene> scene = make_body_scene("character", body, garment, 0, garment_build(*body, garment_name, o));
  if (!scene) return scene;
  scene->description = "procedural mannequin walking in a " + garment_name + (garment_name == "skirt" ? " (the seed's scene)" : "");
  scene->frames = 180;
  // Root motion: walking forward along +Z.
  scene->pose_at = [body](double t, Pose& pose) {
    sample_pose(body->clips[0], body->skeleton, static_cast<Real>(t), WrapMode::kLoop, pose);
    pose.world = Transform(Eigen::Translation<Real, 3>(0, 0, static_cast<Real>(kWalkSpeed * t)));
  };
  return scene;
}

namespace {

Result<Scene> make_character(const SceneOverrides& o) {
  const std::shared_ptr<const Body> body = mannequin();
  Result<TriangleMesh> skirt = make_skirt(*body);
  if (!skirt) return skirt.error();
  return make_character_scene(skirt.value(), "skirt", o);
}

}  // namespace

Result<Scene> make_body_scene(std::string name, std::shared_ptr<const Body> body, const TriangleMesh& garment, int clip,
                              const BuildSettings& build, WrapMode wrap) {
  if (!body) return make_error(ErrorCode::kInvalidArgument, "no body");
  if (clip >= static_cast<int>(body->clips.size()))
    return make_error(ErrorCode::kInvalidArgument, "clip " + std::to_string(clip) + " does not exist (" +
                                                       std::to_string(body->clips.size()) + " clips)");
  Result<std::shared_ptr<const GarmentAsset>> asset = build_garment(*body, garment, build);
  if (!asset) return asset.error();
  Scene scene;
  scene.name = std::move(name);
  scene.body = body;
  scene.asset = asset.value();
  scene.settings.integrator = Integrator::kXpbd;
  scene.settings.substeps = 4;
  scene.settings.xpbd.passes = 2;
  scene.frames = 180;
  if (clip >= 0) {
    // The clip may start mid-stride: the garment eases in from the bind pose on its first step
    // (GarmentSettings::ease_in), as it would in a game.
    scene.pose_at = [body, clip, wrap](double t, Pose& pose) {
      sample_pose(body->clips[static_cast<std::size_t>(clip)], body->skeleton, static_cast<Real>(t), wrap, pose);
      pose.world = Transform::Identity();
    };
  } else {
    const Pose rest = bind_pose(body->skeleton);
    scene.pose_at = [rest](double, Pose& pose) {
      pose.joints.resize(rest.joints.size());
      std::copy(rest.joints.begin(), rest.joints.end(), pose.joints.begin());
      pose.world = Transform::Identity();
    };
  }
  return scene;
}

Result<Scene> make_scene(const std::string& name, const SceneOverrides& overrides) {
  if (name == "character") return make_character(overrides);
  if (name == "s1-flag-32") return make_flag(32, overrides);
  if (name == "s1-flag-64") return make_flag(64, overrides);
  if (name == "s1-flag-128") return make_flag(128, overrides);
  if (name == "s2-drape") return make_drape(overrides);
  if (name == "s3-legs") return make_legs(overrides);
  if (name == "s4-pile") return make_pile(overrides);
  std::string known;
  for (const std::string& n : scene_names()) known += (known.empty() ? "" : ", ") + n;
  return make_error(ErrorCode::kInvalidArgument, "unknown scene '" + name + "' (known: " + known + ")");
}

}  // namespace clothsim::scenes
