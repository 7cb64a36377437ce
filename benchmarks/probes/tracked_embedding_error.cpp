// SPDX-License-Identifier: MIT
//
// How far a render mesh drawn on a coarse simulation is from a fine simulation of the render mesh
// itself that tracks the coarse one (issue 21, TrackedFineGarment), so that what remains between
// the two is what the coarse mesh cannot draw. RMS
// over frames 10 on, drawn on flat triangles and on curved patches (RenderMeshSettings::curved).
// With --train-frames K: also on flat triangles with the detail learned (train_render_detail)
// from frames 10 … 9 + K, and all three over the frames after those only (held out); with
// --test-wind W the held-out frames blow a wind of W m/s along +x that training never saw.
// The fine level is the garment as given: pass --sim-vertices N --lod-switch 1:0 (the probe
// builds no GarmentLod; it takes the scene's second level as the fine garment).
//
// Not built by CMake (it needs the demo's scene flags); from the project root, after a build:
//   g++ -std=c++17 -O2 -Iinclude -Isrc -Iexamples -Iexamples/scenes -isystem /usr/include/eigen3 \
//     benchmarks/probes/tracked_embedding_error.cpp examples/scene_options.cpp \
//     build/examples/scenes/libclothsim_scenes.a build/libclothsim.a \
//     -lfcl -lccd -loctomap -loctomath -lassimp -pthread -o /tmp/tracked_embedding_error
//   /tmp/tracked_embedding_error --scene character --garment skirt --sim-vertices 400 --lod-switch 1:0
#include <cmath>
#include <cstdio>

#include <CLI/CLI.hpp>

#include "clothsim/clothsim.h"
#include "scene_options.h"

using namespace clothsim;

int main(int argc, char** argv) {
  CLI::App app("tracked_embedding_error");
  scenes::SceneOptions options;
  scenes::add_scene_options(app, options);
  int frames = 120, train_frames = 0;
  double test_wind = 0, ridge = 1e-3;
  app.add_option("--frames", frames);
  app.add_option("--train-frames", train_frames);
  app.add_option("--test-wind", test_wind);
  app.add_option("--ridge", ridge);
  bool detail_curved = false;
  app.add_flag("--detail-curved", detail_curved, "learn the detail on top of the curved patches");
  CLI11_PARSE(app, argc, argv);
  Result<scenes::Scene> made = scenes::make_scene(app, options);
  if (!made || !made->lod_level) return std::fprintf(stderr, "needs a scene with --sim-vertices N --lod-switch 1:0\n"), 2;
  scenes::Scene& scene = made.value();
  const auto coarse = scene.asset, fine = scene.lod_level;
  RenderMeshSettings curved;
  curved.curved = true;
  RenderMesh flat_drawn = RenderMesh::create(coarse, fine->mesh).value();
  RenderMesh curved_drawn = RenderMesh::create(coarse, fine->mesh, curved).value();
  RenderMeshSettings detail_drawing;
  detail_drawing.curved = detail_curved;
  RenderMesh detailed = RenderMesh::create(coarse, fine->mesh, detail_drawing).value();
  const int first = train_frames > 0 ? 10 + train_frames : 10;  // the first frame measured
  if (train_frames > 0) {
    RenderDetailSettings learn;
    learn.frames = train_frames;
    learn.fps = scene.fps;
    learn.ridge = static_cast<Real>(ridge);
    learn.render = detail_drawing;
    (void)detailed.set_detail(train_render_detail(coarse, fine, scene.settings, scene.pose_at, learn).value());
  }
  Garment gc = Garment::create(coarse, scene.settings).value();
  TrackedFineGarment tracked = TrackedFineGarment::create(coarse, fine, scene.settings).value();
  Garment& gf = tracked.garment();
  (void)gc.set_body_collider(scene.body_collider);
  (void)gf.set_body_collider(scene.body_collider);
  const std::size_t n = fine->vertex_count(), nc = coarse->vertex_count();
  double flat2 = 0, curved2 = 0, detail2 = 0;
  long count = 0;
  Pose pose;
  for (int f = 0; f < frames; ++f) {
    if (f == first && test_wind != 0) {
      GarmentSettings windy = scene.settings;
      windy.wind.velocity = Vec3(static_cast<Real>(test_wind), 0, 0);
      (void)gc.set_settings(windy);
      (void)gf.set_settings(windy);
    }
    scene.pose_at(double(f + 1) / scene.fps, pose);
    if (!gc.step(pose, 1 / scene.fps).ok() || !tracked.step(gc, pose, 1 / scene.fps).ok()) return std::fprintf(stderr, "step failed\n"), 1;
    if (f < first) continue;
    (void)flat_drawn.update(gc);
    (void)curved_drawn.update(gc);
    (void)detailed.update(gc);
    for (std::size_t v = 0; v < n; ++v) {
      flat2 += (flat_drawn.positions()[v] - gf.positions()[v]).squaredNorm();
      curved2 += (curved_drawn.positions()[v] - gf.positions()[v]).squaredNorm();
      detail2 += (detailed.positions()[v] - gf.positions()[v]).squaredNorm();
      ++count;
    }
  }
  std::printf("simulated %zu, drawn %zu, frames %d-%d: RMS to the tracking fine simulation %.2f mm on flat triangles, %.2f mm on curved patches",
              nc, n, first, frames - 1, 1000 * std::sqrt(flat2 / double(count)), 1000 * std::sqrt(curved2 / double(count)));
  if (train_frames > 0)
    std::printf(", %.2f mm with the detail of %d frames%s", 1000 * std::sqrt(detail2 / double(count)), train_frames,
                detail_curved ? " on curved patches" : "");
  std::printf("\n");
}
