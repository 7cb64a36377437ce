// SPDX-License-Identifier: MIT
//
// hello_clothsim: the smallest complete use of the library. It dresses the procedural mannequin
// in a skirt, walks it for two seconds and prints where the hem went. It needs only the
// installed package (the consumer test builds it against one) and also runs as a test.
#include <clothsim/clothsim.h>

#include <cstdio>

int main() {
  using namespace clothsim;

  // 1. A body: a skinned mesh, its skeleton and a walk clip. Engines bring their own (or load one
  //    with clothsim's importer); here it is generated.
  const Body body = make_mannequin();

  // 2. A garment in the body's bind pose. Any triangle mesh will do; this built-in skirt is cut
  //    from the body's own cross-sections (clothsim/builtin_garments.h).
  Result<TriangleMesh> skirt = make_skirt(body);
  if (!skirt) return std::fprintf(stderr, "skirt: %s\n", skirt.message().c_str()), 1;

  // 3. Bind once: regions (tight / control / loose), skin transfer, springs, collider proxies.
  //    The asset is immutable and can be shared by many instances. A built-in comes with its
  //    build settings (the skirt follows no arm joint: the hands hang beside it).
  Result<BuildSettings> build = builtin_build_settings(body, "skirt");
  if (!build) return std::fprintf(stderr, "settings: %s\n", build.message().c_str()), 1;
  Result<std::shared_ptr<const GarmentAsset>> asset = build_garment(body, skirt.value(), build.value());
  if (!asset) return std::fprintf(stderr, "build: %s\n", asset.message().c_str()), 1;

  // 4. One instance with its run-time settings (integrator, substeps, wind, ...).
  GarmentSettings settings;
  settings.integrator = Integrator::kXpbd;
  settings.substeps = 4;
  Result<Garment> garment = Garment::create(asset.value(), settings);
  if (!garment) return std::fprintf(stderr, "create: %s\n", garment.message().c_str()), 1;

  // 5. Every frame: pose the character (model-space joints + world placement), then step. The
  //    first step eases the skirt in from the bind pose (GarmentSettings::ease_in).
  Pose pose;
  const float dt = 1.0f / 60.0f;
  for (int frame = 1; frame <= 120; ++frame) {
    const float t = frame * dt;
    sample_pose(body.clips[0], body.skeleton, t, WrapMode::kLoop, pose);
    pose.world = Transform(Eigen::Translation3f(0, 0, kMannequinWalkSpeed * t));  // walking forward
    const StepResult r = garment->step(pose, dt);
    if (!r.ok()) return std::fprintf(stderr, "step: %s\n", r.message), 1;
  }

  // 6. Positions and normals come back in the garment's own vertex order, ready for rendering.
  const Span<const Vec3> x = garment->positions();
  const Vec3 hem = x[x.size() - 1];
  std::printf("%zu vertices (%zu loose); a hem vertex is at (%.3f, %.3f, %.3f); %.1f us per step\n", x.size(),
              asset.value()->regions.count(VertexClass::kLoose), hem.x(), hem.y(), hem.z(), garment->timings().total_us);
  for (const Vec3& p : x)
    if (!p.allFinite()) return 1;
  return 0;
}
