// SPDX-License-Identifier: MIT
//
// How far a render mesh drawn on a coarse simulation is from a fine simulation of the render mesh
// itself that tracks the coarse one (issue 21): each frame, where the coarse vertices lie on the
// fine cloth is moved onto the coarse simulation, the move spread over the fine vertices through
// the embedding, so that what remains between the two is what the coarse mesh cannot draw. RMS
// over frames 10 on, drawn on flat triangles and on curved patches (RenderMeshSettings::curved).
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
#include "detail/embedded_points.h"
#include "scene_options.h"

using namespace clothsim;

int main(int argc, char** argv) {
  CLI::App app("tracked_embedding_error");
  scenes::SceneOptions options;
  scenes::add_scene_options(app, options);
  int frames = 120;
  app.add_option("--frames", frames);
  CLI11_PARSE(app, argc, argv);
  Result<scenes::Scene> made = scenes::make_scene(app, options);
  if (!made || !made->lod_level) return std::fprintf(stderr, "needs a scene with --sim-vertices N --lod-switch 1:0\n"), 2;
  scenes::Scene& scene = made.value();
  const auto coarse = scene.asset, fine = scene.lod_level;
  RenderMeshSettings curved;
  curved.curved = true;
  RenderMesh flat_drawn = RenderMesh::create(coarse, fine->mesh).value();
  RenderMesh curved_drawn = RenderMesh::create(coarse, fine->mesh, curved).value();
  const std::vector<EmbeddedPoint> coarse_on_fine = embed_render_mesh(*fine, coarse->mesh).value();
  Garment gc = Garment::create(coarse, scene.settings).value(), gf = Garment::create(fine, scene.settings).value();
  (void)gc.set_body_collider(scene.body_collider);
  (void)gf.set_body_collider(scene.body_collider);
  const std::size_t n = fine->vertex_count(), nc = coarse->vertex_count();
  std::vector<Vec3> on_fine(nc), on_fine_normals(nc), error(nc), pull(n), tracked(n);
  double flat2 = 0, curved2 = 0;
  long count = 0;
  Pose pose;
  for (int f = 0; f < frames; ++f) {
    scene.pose_at(double(f + 1) / scene.fps, pose);
    if (!gc.step(pose, 1 / scene.fps).ok() || !gf.step(pose, 1 / scene.fps).ok()) return std::fprintf(stderr, "step failed\n"), 1;
    detail::interpolate_embedded(Span<const EmbeddedPoint>(coarse_on_fine), gf.positions(), gf.normals(), Span<Vec3>(on_fine),
                                 Span<Vec3>(on_fine_normals));
    for (std::size_t c = 0; c < nc; ++c) error[c] = gc.positions()[c] - on_fine[c];
    detail::interpolate_embedded_values(flat_drawn.embedding(), Span<const Vec3>(error), Span<Vec3>(pull));
    for (std::size_t v = 0; v < n; ++v) tracked[v] = gf.positions()[v] + pull[v];
    (void)gf.set_positions(Span<const Vec3>(tracked));
    if (f < 10) continue;
    (void)flat_drawn.update(gc);
    (void)curved_drawn.update(gc);
    for (std::size_t v = 0; v < n; ++v) {
      flat2 += (flat_drawn.positions()[v] - gf.positions()[v]).squaredNorm();
      curved2 += (curved_drawn.positions()[v] - gf.positions()[v]).squaredNorm();
      ++count;
    }
  }
  std::printf("simulated %zu, drawn %zu: RMS to the tracking fine simulation %.2f mm on flat triangles, %.2f mm on curved patches\n",
              nc, n, 1000 * std::sqrt(flat2 / double(count)), 1000 * std::sqrt(curved2 / double(count)));
}
