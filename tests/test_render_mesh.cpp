// SPDX-License-Identifier: MIT
//
// A render mesh driven by the simulated one (render_mesh.h).
#include <gtest/gtest.h>

#include <map>

#include "clothsim/clothsim.h"
#include "detail/embedded_points.h"
#include "scenes.h"

using namespace clothsim;

namespace {

// A vertical sheet in the x–y plane, `n` × `n` vertices over 1 m, hanging from its top row.
TriangleMesh vertical_sheet(int n) {
  return scenes::make_grid(n, n, Vec3(0, 1, 0), Vec3(1, 0, 0), Vec3(0, -1, 0));
}

std::shared_ptr<const GarmentAsset> hanging_sheet(int n) {
  std::vector<Pin> pins;
  for (int c = 0; c < n; ++c) pins.push_back({static_cast<std::uint32_t>(c), kWorldJoint});
  return build_cloth(vertical_sheet(n), pins).value();
}

Garment stepped(const std::shared_ptr<const GarmentAsset>& asset, int frames, const Vec3& gravity = Vec3(0, Real(-9.81), 0)) {
  GarmentSettings s;
  s.gravity = gravity;
  Garment g = Garment::create(asset, s).value();
  for (int f = 0; f < frames; ++f) EXPECT_TRUE(g.step(Pose{}, Real(1.0 / 60.0)).ok());
  return g;
}

}  // namespace

TEST(RenderMesh, AMeshIdenticalToTheSimulatedOneReproducesIt) {
  const auto asset = hanging_sheet(9);
  // Sideways gravity swings the sheet out of its plane: positions and normals both move.
  const Garment g = stepped(asset, 40, Vec3(0, Real(-9.81), Real(3)));
  RenderMesh render = RenderMesh::create(asset, asset->mesh).value();
  ASSERT_TRUE(render.update(g).ok());
  ASSERT_EQ(render.vertex_count(), g.positions().size());
  for (std::size_t v = 0; v < render.vertex_count(); ++v) {
    EXPECT_EQ(render.positions()[v], g.positions()[v]) << v;
    EXPECT_LT((render.normals()[v] - g.normals()[v]).norm(), 1e-6f) << v;
  }
}

TEST(RenderMesh, ASubdividedFlatClothEmbeddedInItsCoarseVersionStaysFlat) {
  const auto asset = hanging_sheet(9);  // gravity in the sheet's plane: it swings, and stays in it
  const Garment g = stepped(asset, 60, Vec3(Real(5), Real(-9.81), 0));
  const TriangleMesh fine = vertical_sheet(33);  // every fourth fine vertex is a coarse one
  RenderMesh render = RenderMesh::create(asset, fine).value();
  ASSERT_TRUE(render.update(g).ok());
  for (std::size_t v = 0; v < render.vertex_count(); ++v) {
    EXPECT_NEAR(render.positions()[v].z(), 0, 1e-6f) << v;
    EXPECT_NEAR(render.normals()[v].norm(), 1, 1e-6f) << v;
    EXPECT_GT(std::abs(render.normals()[v].z()), 1 - 1e-6f) << v;
  }
  // The fine vertices on coarse ones follow them; the bottom corner has swung sideways.
  const std::size_t fine_corner = 33 * 33 - 1, coarse_corner = 9 * 9 - 1;
  EXPECT_LT((render.positions()[fine_corner] - g.positions()[coarse_corner]).norm(), 1e-6f);
  EXPECT_GT(render.positions()[fine_corner].x(), fine.positions[fine_corner].x() + Real(0.001));
}

TEST(RenderMesh, AnOffsetAlongTheNormalIsKept) {
  const auto asset = hanging_sheet(9);
  const Garment g = stepped(asset, 40, Vec3(0, Real(-9.81), Real(3)));
  TriangleMesh shell = asset->mesh;
  std::vector<Vec3> n;
  compute_vertex_normals(shell.positions, shell.triangles, n);
  for (std::size_t v = 0; v < shell.positions.size(); ++v) shell.positions[v] += Real(0.01) * n[v];
  RenderMesh render = RenderMesh::create(asset, shell).value();
  ASSERT_TRUE(render.update(g).ok());
  for (std::size_t v = 0; v < render.vertex_count(); ++v)
    EXPECT_LT((render.positions()[v] - (g.positions()[v] + Real(0.01) * g.normals()[v])).norm(), 1e-6f) << v;
}

// A flat sheet rolled into half a cylinder: drawn on the flat triangles the fine sheet follows
// the coarse one's chords; on the curved patches it stays within a fraction of that of the circle.
TEST(RenderMesh, OnCurvedPatchesARolledSheetIsDrawnRoundNotAsChords) {
  const auto asset = build_cloth(vertical_sheet(9), {{0, kWorldJoint}}).value();
  const Real radius = Real(1 / 3.14159265358979);  // the sheet's 1 m width over half a turn
  const auto roll = [&](const Vec3& p) {
    const Real angle = p.x() / radius;
    return Vec3(radius * std::sin(angle), p.y(), radius * (1 - std::cos(angle)));
  };
  Garment g = Garment::create(asset).value();
  ASSERT_TRUE(g.reset(Pose{}));
  std::vector<Vec3> rolled;
  for (const Vec3& p : asset->mesh.positions) rolled.push_back(roll(p));
  ASSERT_TRUE(g.set_positions(rolled));  // the pinned corner is where the roll leaves it
  const TriangleMesh fine = vertical_sheet(33);
  Real worst[2] = {0, 0}, worst_inside[2] = {0, 0};  // inside: away from the side edges, whose normals lean
  for (int curved = 0; curved < 2; ++curved) {
    RenderMeshSettings settings;
    settings.curved = curved != 0;
    RenderMesh render = RenderMesh::create(asset, fine, settings).value();
    ASSERT_TRUE(render.update(g));
    for (std::size_t v = 0; v < render.vertex_count(); ++v) {
      const Vec3& p = render.positions()[v];
      const Real off_circle = std::abs(std::hypot(p.x(), p.z() - radius) - radius), x = fine.positions[v].x();
      worst[curved] = std::max(worst[curved], off_circle);
      if (x > Real(0.125) && x < Real(0.875)) worst_inside[curved] = std::max(worst_inside[curved], off_circle);
      EXPECT_NEAR(render.normals()[v].norm(), 1, 1e-5f);
    }
  }
  // The chords of 8 segments over half a turn sag 6.1 mm; the patches 1.2 mm inside, 4.3 mm at
  // the side edges (measured).
  EXPECT_GT(worst_inside[0], Real(0.005));
  EXPECT_LT(worst_inside[1], worst_inside[0] / 4);
  EXPECT_LT(worst[1], worst[0]);
  // Flat cloth is drawn as on the flat triangles.
  const Garment flat = stepped(asset, 30, Vec3(Real(5), Real(-9.81), 0));
  RenderMeshSettings curved;
  curved.curved = true;
  RenderMesh a = RenderMesh::create(asset, fine).value(), b = RenderMesh::create(asset, fine, curved).value();
  ASSERT_TRUE(a.update(flat) && b.update(flat));
  for (std::size_t v = 0; v < a.vertex_count(); ++v) EXPECT_LT((a.positions()[v] - b.positions()[v]).norm(), 1e-5f) << v;
}

// Whether a drawn vertex is on loose cloth: one of its triangle's corners a dynamic particle.
// keep_out_of_proxies leaves the others alone: they follow the skin, as their corners do.
bool on_loose_cloth(const GarmentAsset& asset, const EmbeddedPoint& e) {
  return asset.network.is_dynamic_vertex(e.corner[0]) || asset.network.is_dynamic_vertex(e.corner[1]) ||
         asset.network.is_dynamic_vertex(e.corner[2]);
}

// The mannequin's cape simulated at 400 particles and drawn as made: over the shoulders a coarse
// triangle's chord cuts into the proxy; keep_out_of_proxies puts the drawn vertices back out.
TEST(RenderMesh, KeptOutOfTheProxiesTheDrawnCapeDoesNotCutIntoTheShoulders) {
  const std::shared_ptr<const Body> body = scenes::mannequin();
  const TriangleMesh cape = make_builtin_garment(*body, "cape").value();
  SimplifySettings coarse;
  coarse.target_vertices = 400;
  auto scene = scenes::make_character_scene(simplify_mesh(cape, coarse).value(), "cape");
  ASSERT_TRUE(scene.ok()) << scene.message();
  Garment g = Garment::create(scene->asset, scene->settings).value();
  RenderMeshSettings keep_out;
  keep_out.keep_out_of_proxies = true;
  RenderMesh plain = RenderMesh::create(scene->asset, cape).value(), kept = RenderMesh::create(scene->asset, cape, keep_out).value();
  std::vector<Vec3> loose[2];
  Real deepest[2] = {0, 0};
  Pose pose;
  for (int f = 0; f < 120; ++f) {
    scene->pose_at(double(f + 1) / 60, pose);
    ASSERT_TRUE(g.step(pose, Real(1) / 60).ok());
    ASSERT_TRUE(plain.update(g) && kept.update(g));
    for (int m = 0; m < 2; ++m) {
      const RenderMesh& drawn = m == 0 ? plain : kept;
      loose[m].clear();
      for (std::size_t v = 0; v < drawn.vertex_count(); ++v)
        if (on_loose_cloth(*scene->asset, drawn.embedding()[v])) loose[m].push_back(drawn.positions()[v]);
      deepest[m] = std::max(deepest[m], max_penetration(g, loose[m]));
    }
  }
  EXPECT_GT(deepest[0], Real(0.001));
  EXPECT_LT(deepest[1], Real(1e-5));
}

// keep_out_of_proxies tests a drawn vertex only against the proxies its triangle is not clear of
// (a chord dips into a round proxy by its sagitta), then only those its own weights and offset are
// not clear of. Against every proxy at every drawn vertex: on loose cloth, no drawn vertex ends
// deeper in a proxy than the deepest of its triangle's corners, and a drawn vertex in none is left
// as it was drawn (as is every one on tight cloth). The t-shirt and the cape at 300 particles on
// the walk, 4 cm edges over the 4 cm arm capsules, drawn on flat triangles and on curved patches
// (their looser bound).
TEST(RenderMesh, KeepingOutPushesOutEveryDrawnVertexInAProxyAndMovesNoOther) {
  const std::shared_ptr<const Body> body = scenes::mannequin();
  for (int run = 0; run < 4; ++run) {
    const char* name = run % 2 == 0 ? "tshirt" : "cape";
    const bool curved = run >= 2;
    const TriangleMesh drawn = make_builtin_garment(*body, name).value();
    SimplifySettings coarse;
    coarse.target_vertices = 300;
    auto scene = scenes::make_character_scene(simplify_mesh(drawn, coarse).value(), name);
    ASSERT_TRUE(scene.ok()) << scene.message();
    const GarmentAsset& asset = *scene->asset;
    Garment g = Garment::create(scene->asset, scene->settings).value();
    RenderMeshSettings drawing, keep_out;
    drawing.curved = keep_out.curved = curved;
    keep_out.keep_out_of_proxies = true;
    RenderMesh plain = RenderMesh::create(scene->asset, drawn, drawing).value(), kept = RenderMesh::create(scene->asset, drawn, keep_out).value();
    const auto depth = [&](const Vec3& p) {  // in the deepest closed-form proxy, every one tested
      Real deepest = 0;
      for (std::size_t k = 0; k < asset.proxies.size(); ++k)
        if (asset.proxies[k].shape.closed_form())
          deepest = std::max(deepest, -distance_to(place_shape(asset.proxies[k].shape, g.proxy_transforms()[k]), p).distance);
      return deepest;
    };
    std::size_t pushed = 0;
    Pose pose;
    for (int f = 0; f < 90; ++f) {
      scene->pose_at(double(f + 1) / 60, pose);
      ASSERT_TRUE(g.step(pose, Real(1) / 60).ok());
      ASSERT_TRUE(plain.update(g) && kept.update(g));
      for (std::size_t v = 0; v < drawn.positions.size(); ++v) {
        const EmbeddedPoint& e = plain.embedding()[v];
        if (!on_loose_cloth(asset, e) || depth(plain.positions()[v]) == 0) {
          ASSERT_EQ(kept.positions()[v], plain.positions()[v]) << name << (curved ? ", curved" : "") << ", frame " << f << ", drawn vertex " << v;
          continue;
        }
        ++pushed;
        const Real corners = std::max({depth(g.positions()[e.corner[0]]), depth(g.positions()[e.corner[1]]), depth(g.positions()[e.corner[2]])});
        ASSERT_LE(depth(kept.positions()[v]), corners + Real(1e-5)) << name << (curved ? ", curved" : "") << ", frame " << f << ", drawn vertex " << v;
      }
    }
    EXPECT_GT(pushed, 0u) << name << ": some drawn vertex must cut in, or this tests nothing";
  }
}

// The pass four floats at a time (x, y, z and a spare lane) gives the plain formula's bits,
// also for points on the last simulated vertex and for the last point.
TEST(RenderMesh, TheEmbeddingPassIsThePlainFormulaBitForBit) {
  const std::size_t nx = 50, np = 400;
  std::vector<Vec3> x(nx), n(nx), positions(np), normals(np);
  std::uint32_t seed = 3;
  const auto next = [&] { return Real((seed = seed * 1664525u + 1013904223u) >> 8) / Real(1 << 24); };
  for (std::size_t i = 0; i < nx; ++i) x[i] = Vec3(next(), next(), next()), n[i] = Vec3(next() - 0.5f, next() - 0.5f, next());
  n[7] = Vec3::Zero();  // a corner with no normal
  std::vector<EmbeddedPoint> points(np);
  for (std::size_t v = 0; v < np; ++v) {
    EmbeddedPoint& e = points[v];
    for (int k = 0; k < 3; ++k) e.corner[k] = v % 17 == 5 && k == 1 ? std::uint32_t(nx - 1) : std::uint32_t(next() * Real(nx - 1));
    const Real a = next(), b = next() * (1 - a);
    e.weight[0] = a, e.weight[1] = b, e.weight[2] = 1 - a - b;
    e.offset = next() - Real(0.5);
    e.triangle = 0;
  }
  detail::interpolate_embedded(points, x, n, Span<Vec3>(positions), Span<Vec3>(normals));
  for (std::size_t v = 0; v < np; ++v) {
    const EmbeddedPoint& e = points[v];
    Real nrm[3], len2 = 0;
    for (int k = 0; k < 3; ++k) {
      nrm[k] = e.weight[0] * n[e.corner[0]][k] + e.weight[1] * n[e.corner[1]][k] + e.weight[2] * n[e.corner[2]][k];
      len2 += nrm[k] * nrm[k];
    }
    const Real scale = len2 > 0 ? Real(1) / std::sqrt(len2) : Real(0);
    for (int k = 0; k < 3; ++k) {
      nrm[k] *= scale;
      const Real p = e.weight[0] * x[e.corner[0]][k] + e.weight[1] * x[e.corner[1]][k] + e.weight[2] * x[e.corner[2]][k] + e.offset * nrm[k];
      ASSERT_EQ(positions[v][k], p) << v;
      ASSERT_EQ(normals[v][k], nrm[k]) << v;
    }
  }
}

TEST(RenderMesh, BadInputIsAnErrorWithAReason) {
  const auto asset = hanging_sheet(5);
  TriangleMesh far = asset->mesh;
  for (Vec3& p : far.positions) p.z() += 5;
  const Result<RenderMesh> refused = RenderMesh::create(asset, far);
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(refused.message().find("vertex 0"), std::string::npos) << refused.message();
  EXPECT_FALSE(RenderMesh::create(asset, TriangleMesh{}).ok());
  EXPECT_FALSE(RenderMesh::create(nullptr, asset->mesh).ok());
  RenderMeshSettings negative;
  negative.max_distance = -1;
  EXPECT_FALSE(RenderMesh::create(asset, asset->mesh, negative).ok());
  RenderMesh render = RenderMesh::create(asset, asset->mesh).value();
  const Garment other = stepped(hanging_sheet(5), 1);
  EXPECT_FALSE(render.update(other).ok());
  float small[3];
  EXPECT_FALSE(render.copy_positions(small, 12, sizeof(small)).ok());
}

// simplify_mesh makes the coarse mesh a fine garment is simulated as (--sim-vertices).
TEST(Simplify, AFlatSheetBecomesAboutTheAskedVerticesStaysFlatAndKeepsItsOutline) {
  const TriangleMesh fine = vertical_sheet(41);
  SimplifySettings settings;
  settings.target_vertices = 300;
  const Result<TriangleMesh> coarse = simplify_mesh(fine, settings);
  ASSERT_TRUE(coarse) << coarse.message();
  EXPECT_NEAR(double(coarse->positions.size()), 300.0, 300.0 * 0.1);
  EXPECT_TRUE(validate_mesh(*coarse));
  for (const Vec3& p : coarse->positions) {
    EXPECT_NEAR(p.z(), 0, 1e-6f);  // on the input's surface
    EXPECT_GE(p.x(), -1e-3f);  // boundary relaxation slides along the outline, within a millimetre
    EXPECT_LE(p.x(), 1 + 1e-3f);
  }
  for (const Triangle& t : coarse->triangles) {  // no triangle flipped: all face the input's way
    const Vec3 n = (coarse->positions[t.v[1]] - coarse->positions[t.v[0]]).cross(coarse->positions[t.v[2]] - coarse->positions[t.v[0]]);
    EXPECT_LT(n.z(), 0) << "flipped";
  }
  const std::vector<std::vector<std::uint32_t>> loops = boundary_loops(*coarse);
  ASSERT_EQ(loops.size(), 1u);  // one outline, no hole opened
  // Corners are cut by at most about one coarse edge (measured 1.4–3.1 cm; edges about 6 cm).
  for (const Vec3& corner : {Vec3(0, 1, 0), Vec3(1, 1, 0), Vec3(0, 0, 0), Vec3(1, 0, 0)}) {
    Real nearest = 1;
    for (const Vec3& p : coarse->positions) nearest = std::min(nearest, (p - corner).norm());
    EXPECT_LT(nearest, Real(0.05));
  }
  // A render mesh of the fine sheet embeds in it.
  EXPECT_TRUE(embed_render_mesh(*build_cloth(*coarse, {{0, kWorldJoint}}).value(), fine));
  SimplifySettings bad;
  bad.target_vertices = 3;
  EXPECT_FALSE(simplify_mesh(fine, bad));
  settings.target_vertices = 5000;
  EXPECT_EQ(simplify_mesh(fine, settings)->positions.size(), fine.positions.size());
}

// GarmentLod: one garment at several resolutions, switched while it moves (lod.h).
namespace {

// The mannequin's walk with the built-in skirt at its own resolution (level 0) and simplified to
// about half (level 1), the full skirt drawn on both.
struct WalkingSkirt {
  scenes::Scene scene = scenes::make_scene("character").value();
  TriangleMesh skirt = make_builtin_garment(*scene.body, "skirt").value();
  std::vector<std::shared_ptr<const GarmentAsset>> levels;
  WalkingSkirt() {
    SimplifySettings half;
    half.target_vertices = skirt.positions.size() / 2;
    const BuildSettings build = builtin_build_settings(*scene.body, "skirt").value();
    levels.push_back(build_garment(*scene.body, skirt, build).value());
    levels.push_back(build_garment(*scene.body, simplify_mesh(skirt, half).value(), build).value());
  }
  // The drawn skirt of each of `frames` frames, switched to `switches[f]` before frame f's step.
  std::vector<std::vector<Vec3>> walk(int frames, const std::map<int, std::size_t>& switches) const {
    LodSettings s;
    s.garment = scene.settings;
    GarmentLod lod = GarmentLod::create(levels, skirt, s).value();
    std::vector<std::vector<Vec3>> drawn;
    Pose pose;
    for (int f = 0; f < frames; ++f) {
      if (switches.count(f)) {
        EXPECT_TRUE(lod.set_level(switches.at(f)));
      }
      scene.pose_at(double(f + 1) / 60, pose);
      EXPECT_TRUE(lod.step(pose, Real(1) / 60).ok());
      drawn.emplace_back(lod.positions().begin(), lod.positions().end());
    }
    return drawn;
  }
};

Real motion(const std::vector<std::vector<Vec3>>& x, int frame, std::size_t v) { return (x[frame][v] - x[frame - 1][v]).norm(); }

// Largest over the drawn vertices of its motion over `frame` beyond the larger of its motions
// over the frames either side: a jump shows at one frame, a level that moves differently does not.
Real pop(const std::vector<std::vector<Vec3>>& x, int frame) {
  Real worst = 0;
  for (std::size_t v = 0; v < x[frame].size(); ++v)
    worst = std::max(worst, motion(x, frame, v) - std::max(motion(x, frame - 1, v), motion(x, frame + 1, v)));
  return worst;
}

}  // namespace

TEST(Lod, ASwitchInTheMiddleOfAWalkMovesNoRenderVertexACentimetreBeyondItsMotion) {
  const WalkingSkirt skirt;
  ASSERT_LT(skirt.levels[1]->vertex_count(), skirt.levels[0]->vertex_count() * 3 / 4);
  // Down to the half-resolution level at frame 30, back up at frame 45.
  const std::vector<std::vector<Vec3>> unswitched = skirt.walk(50, {});
  const std::vector<std::vector<Vec3>> switched = skirt.walk(50, {{30, 1}, {45, 0}});
  ASSERT_EQ(unswitched[29], switched[29]);
  EXPECT_LT(pop(switched, 30), Real(0.01));
  EXPECT_LT(pop(switched, 45), Real(0.01));
  // Without the blend the drawing would jump where the levels draw a fold apart; the drawn
  // motion over the switch frame is near the unswitched run's (the coarse level then moves on
  // its own: about 1 cm a frame apart a few frames later, at 3-4 cm of motion a frame).
  Real strict = 0, apart = 0;
  for (std::size_t v = 0; v < switched[30].size(); ++v) {
    strict = std::max(strict, motion(switched, 30, v) - motion(unswitched, 30, v));
    apart = std::max(apart, (switched[44][v] - unswitched[44][v]).norm());
  }
  EXPECT_LT(strict, Real(0.02));
  EXPECT_GT(apart, Real(1e-3)) << "the coarse level simulates: not where the full one is 14 frames on";
  RecordProperty("pop_down_mm", std::to_string(1000 * pop(switched, 30)));
  RecordProperty("pop_up_mm", std::to_string(1000 * pop(switched, 45)));
  RecordProperty("strict_down_mm", std::to_string(1000 * strict));
}

TEST(Lod, LevelsOfOneMeshCarryTheClothAcrossExactly) {
  const auto asset = hanging_sheet(9);
  const auto twin = hanging_sheet(9);
  GarmentSettings s;
  s.gravity = Vec3(0, Real(-9.81), Real(3));
  LodSettings settings;
  settings.garment = s;
  GarmentLod lod = GarmentLod::create({asset, twin}, asset->mesh, settings).value();
  for (int f = 0; f < 30; ++f) ASSERT_TRUE(lod.step(Pose{}, Real(1) / 60).ok());
  const std::vector<Vec3> x(lod.garment().positions().begin(), lod.garment().positions().end());
  const std::vector<Vec3> v(lod.garment().velocities().begin(), lod.garment().velocities().end());
  ASSERT_TRUE(lod.set_level(1));
  EXPECT_EQ(&lod.garment().asset(), twin.get());
  for (std::size_t i = 0; i < x.size(); ++i) {
    EXPECT_EQ(lod.garment().positions()[i], x[i]) << i;
    EXPECT_EQ(lod.positions()[i], x[i]) << i;
    if (i >= 9) {  // the top row is pinned
      EXPECT_EQ(lod.garment().velocities()[i], v[i]) << i;
    }
  }
}

TEST(Lod, BudgetsDistancesAndBadInput) {
  const auto coarse = hanging_sheet(5), fine = hanging_sheet(9);
  GarmentLod lod = GarmentLod::create({fine, coarse}, fine->mesh).value();
  EXPECT_EQ(lod.level_count(), 2u);
  EXPECT_EQ(lod.level_for_budget(81), 0u);
  EXPECT_EQ(lod.level_for_budget(80), 1u);
  EXPECT_EQ(lod.level_for_budget(1), 1u) << "none fits: the smallest";
  EXPECT_EQ(lod.level_for_distance(1, 2), 0u);
  EXPECT_EQ(lod.level_for_distance(3, 2), 1u);  // 81 × (2/3)² = 36 vertices
  EXPECT_FALSE(lod.set_level(2));
  ASSERT_TRUE(lod.set_level(1));  // before the first step: only where it starts
  ASSERT_TRUE(lod.step(Pose{}, Real(1) / 60).ok());
  EXPECT_EQ(&lod.garment().asset(), coarse.get());
  EXPECT_FALSE(GarmentLod::create({}, fine->mesh));
  EXPECT_FALSE(GarmentLod::create({fine, nullptr}, fine->mesh));
  LodSettings backwards;
  backwards.blend_steps = -1;
  EXPECT_FALSE(GarmentLod::create({fine, coarse}, fine->mesh, backwards));
  TriangleMesh far = coarse->mesh;
  for (Vec3& p : far.positions) p.z() += 5;
  EXPECT_FALSE(GarmentLod::create({fine, build_cloth(far, {{0, kWorldJoint}}).value()}, fine->mesh));
  // Garment::set_positions, which the switch uses, refuses what it cannot take.
  Garment g = Garment::create(fine).value();
  std::vector<Vec3> x(fine->vertex_count(), Vec3::Zero());
  EXPECT_FALSE(g.set_positions(x)) << "before the first step";
  ASSERT_TRUE(g.step(Pose{}, Real(1) / 60).ok());
  EXPECT_FALSE(g.set_positions(Span<const Vec3>(x.data(), 3)));
  x[10].x() = std::numeric_limits<Real>::quiet_NaN();
  EXPECT_FALSE(g.set_positions(x));
}
