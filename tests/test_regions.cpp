// SPDX-License-Identifier: MIT
//
// Region classification and skin transfer.
#include <gtest/gtest.h>

#include "clothsim/clothsim.h"
#include "scenes.h"
#include "support/test_support.h"

using namespace clothsim;

namespace {

// The body's own surface pushed out along its vertex normals: a garment that hugs it everywhere.
TriangleMesh offset_surface(const Body& body, Real offset) {
  TriangleMesh m = body.skin.mesh;
  std::vector<Vec3> normals;
  compute_vertex_normals(m.positions, m.triangles, normals);
  for (std::size_t v = 0; v < m.positions.size(); ++v) m.positions[v] += offset * normals[v];
  m.colors.clear();
  return m;
}

Real weight_of(const SkinWeights& w, std::uint16_t joint) {
  Real sum = 0;
  for (int k = 0; k < kMaxInfluences; ++k)
    if (w.joints[static_cast<std::size_t>(k)] == joint) sum += w.weights[static_cast<std::size_t>(k)];
  return sum;
}

void expect_valid_weights(const std::vector<SkinWeights>& weights, std::size_t joints) {
  for (const SkinWeights& w : weights) {
    EXPECT_NEAR(w.sum(), 1.0f, 1e-5f);
    for (int k = 0; k < kMaxInfluences; ++k) {
      EXPECT_TRUE(std::isfinite(w.weights[static_cast<std::size_t>(k)]));
      EXPECT_GE(w.weights[static_cast<std::size_t>(k)], 0.0f);
      if (w.weights[static_cast<std::size_t>(k)] > 0) {
        EXPECT_LT(w.joints[static_cast<std::size_t>(k)], joints);
      }
    }
  }
}

}  // namespace

TEST(Regions, AGarmentOneMillimetreOffTheBodyIsAllTight) {
  for (const Body& body : {test::make_cylinder_body(3, 0.1f), make_mannequin()}) {
    const TriangleMesh garment = offset_surface(body, 0.001f);
    const BodySurface index(body);
    auto regions = classify_regions(index, garment, RegionSettings{});
    ASSERT_TRUE(regions.ok()) << regions.message();
    EXPECT_EQ(regions->count(VertexClass::kTight), garment.vertex_count());
    EXPECT_LE(regions->threshold, 0.006f);
  }
}

// A close-fitting piece with an even gap (a cone 2.5 → 4 cm off a cylinder) has no polygon under
// the seed's threshold: its closest quarter is made tight so that it does not fall off.
TEST(Regions, APieceWithNoTightPolygonIsAnchoredByItsClosestQuarter) {
  const Body body = test::make_cylinder_body(3, 0.1f);
  TriangleMesh cone = scenes::make_tube(32, 13, 0.125f, 0.8f, 0.6f);
  for (Vec3& p : cone.positions) {
    const Real radius = 0.125f + 0.015f * (0.8f - p.y()) / 0.6f;
    const Real scale = radius / std::hypot(p.x(), p.z());
    p.x() *= scale;
    p.z() *= scale;
  }
  const BodySurface index(body);
  RegionSettings free;
  free.free_piece_anchor = 0;
  auto loose = classify_regions(index, cone, free);
  ASSERT_TRUE(loose.ok()) << loose.message();
  EXPECT_EQ(loose->count(VertexClass::kTight) + loose->count(VertexClass::kControl), 0u);  // it would hang on nothing

  auto anchored = classify_regions(index, cone, RegionSettings{});
  ASSERT_TRUE(anchored.ok()) << anchored.message();
  std::size_t tight_triangles = 0;
  for (std::size_t t = 0; t < cone.triangles.size(); ++t) {
    if (!anchored->triangle_tight[t]) continue;
    ++tight_triangles;
    for (std::uint32_t v : cone.triangles[t].v) EXPECT_GT(cone.positions[v].y(), 0.6f);  // the closest rings, at the top
  }
  EXPECT_EQ(tight_triangles, (cone.triangles.size() + 3) / 4);
  EXPECT_GT(anchored->count(VertexClass::kControl), 0u);
  RegionSettings bad;
  bad.free_piece_anchor = 2;
  EXPECT_FALSE(classify_regions(index, cone, bad).ok());
}

TEST(SkinTransfer, SeedModeCopiesTheNearestVertexAndTheDefaultInterpolates) {
  const Body body = test::make_cylinder_body(3, 0.1f);
  const TriangleMesh garment = offset_surface(body, 0.001f);
  const BodySurface index(body);
  SkinTransferSettings seed;
  seed.mode = TransferMode::kNearestVertex;
  auto exact = transfer_skin_weights(index, garment, seed);
  ASSERT_TRUE(exact.ok()) << exact.message();
  auto blended = transfer_skin_weights(index, garment, SkinTransferSettings{});
  ASSERT_TRUE(blended.ok()) << blended.message();
  for (std::size_t v = 0; v < garment.vertex_count(); ++v)
    for (std::uint16_t j = 0; j < 3; ++j) {
      EXPECT_EQ(weight_of(exact->weights[v], j), weight_of(body.skin.weights[v], j)) << "vertex " << v;
      EXPECT_NEAR(weight_of(blended->weights[v], j), weight_of(body.skin.weights[v], j), 0.02f) << "vertex " << v;
    }
  expect_valid_weights(exact->weights, 3);
  expect_valid_weights(blended->weights, 3);
}

TEST(SkinTransfer, TheMannequinsOwnSurfaceGetsItsOwnWeights) {
  const Body body = make_mannequin();
  const TriangleMesh garment = offset_surface(body, 0.001f);
  const BodySurface index(body);
  auto blended = transfer_skin_weights(index, garment, SkinTransferSettings{});
  ASSERT_TRUE(blended.ok());
  expect_valid_weights(blended->weights, body.skeleton.joint_count());
  // Closest points at concave spots fall between vertices: most match closely, all roughly.
  std::size_t close = 0;
  for (std::size_t v = 0; v < garment.vertex_count(); ++v) {
    Real diff = 0;
    for (std::uint16_t j = 0; j < body.skeleton.joint_count(); ++j)
      diff += std::abs(weight_of(blended->weights[v], j) - weight_of(body.skin.weights[v], j));
    close += diff < 0.05f ? 1 : 0;
  }
  EXPECT_GT(double(close) / double(garment.vertex_count()), 0.95);
}

// The mannequin's own surface with its arms not followed: every weight an arm joint had is on the
// arm's nearest allowed ancestor (the chest side), the torso's weights keep their bits, and a mask
// of the wrong size is refused.
TEST(SkinTransfer, AJointMaskMovesWeightsToTheNearestAllowedAncestor) {
  const Body body = make_mannequin();
  const TriangleMesh garment = offset_surface(body, 0.001f);
  const BodySurface index(body);
  const BodyLandmarks lm = find_landmarks(body).value();
  SkinTransferSettings masked;
  masked.follow_joints.resize(body.skeleton.joint_count());
  for (std::size_t j = 0; j < masked.follow_joints.size(); ++j) masked.follow_joints[j] = lm.arm_side[j] == 0;
  auto all = transfer_skin_weights(index, garment, SkinTransferSettings{});
  auto torso = transfer_skin_weights(index, garment, masked);
  ASSERT_TRUE(all.ok() && torso.ok());
  expect_valid_weights(torso->weights, body.skeleton.joint_count());
  std::size_t moved = 0;
  for (std::size_t v = 0; v < garment.vertex_count(); ++v) {
    Real arm = 0;
    for (std::uint16_t j = 0; j < body.skeleton.joint_count(); ++j) {
      EXPECT_TRUE(lm.arm_side[j] == 0 || weight_of(torso->weights[v], j) == 0) << v;
      arm += lm.arm_side[j] != 0 ? weight_of(all->weights[v], j) : 0;
    }
    if (arm == 0) {
      EXPECT_EQ(torso->weights[v].joints, all->weights[v].joints) << v;
      EXPECT_EQ(torso->weights[v].weights, all->weights[v].weights) << v;
      continue;
    }
    ++moved;
    // Each arm's weight is now on the joint its chain hangs from.
    std::vector<Real> expected(body.skeleton.joint_count(), 0);
    for (std::uint16_t j = 0; j < body.skeleton.joint_count(); ++j) {
      const int side = lm.arm_side[j];
      const std::int32_t to = side == 0 ? j : body.skeleton.parents[static_cast<std::size_t>(lm.arm_root[static_cast<std::size_t>(side - 1)])];
      expected[static_cast<std::size_t>(to)] += weight_of(all->weights[v], j);
    }
    for (std::uint16_t j = 0; j < body.skeleton.joint_count(); ++j) EXPECT_NEAR(weight_of(torso->weights[v], j), expected[j], 1e-5f) << v;
  }
  EXPECT_GT(moved, garment.vertex_count() / 10) << "the arms are a good part of the mannequin";
  masked.follow_joints.pop_back();
  auto bad = transfer_skin_weights(index, garment, masked);
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.message().find("follow_joints"), std::string::npos) << bad.message();
}

TEST(SkinTransfer, AFarVertexIsReportedNotBound) {
  const Body body = test::make_cylinder_body(2, 0.1f);
  TriangleMesh garment = offset_surface(body, 0.01f);
  garment.positions[17] += Vec3(3, 0, 0);
  const BodySurface index(body);
  auto r = transfer_skin_weights(index, garment, SkinTransferSettings{});
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.message().find("vertex 17"), std::string::npos) << r.message();
  auto built = build_garment(body, garment);
  ASSERT_FALSE(built.ok());
  EXPECT_NE(built.message().find("vertex 17"), std::string::npos) << built.message();
}

TEST(SkinTransfer, SmoothingKeepsWeightsValidAndReducesCreases) {
  const Body body = make_mannequin();
  auto skirt = make_skirt(body);
  ASSERT_TRUE(skirt.ok());
  const BodySurface index(body);
  SkinTransferSettings smooth;
  smooth.smoothing_passes = 4;
  auto raw = transfer_skin_weights(index, skirt.value(), SkinTransferSettings{});
  auto soft = transfer_skin_weights(index, skirt.value(), smooth);
  ASSERT_TRUE(raw.ok() && soft.ok());
  expect_valid_weights(soft->weights, body.skeleton.joint_count());
  // Largest weight jump across an edge, summed over joints.
  const auto crease = [&](const std::vector<SkinWeights>& w) {
    Real worst = 0;
    for (const Edge& e : unique_edges(skirt->triangles)) {
      Real d = 0;
      for (std::uint16_t j = 0; j < body.skeleton.joint_count(); ++j) d += std::abs(weight_of(w[e.a], j) - weight_of(w[e.b], j));
      worst = std::max(worst, d);
    }
    return worst;
  };
  EXPECT_LT(crease(soft->weights), crease(raw->weights));
}

TEST(Regions, TheSkirtHasATightWaistbandALooseHemAndControlPointsOnlyBetween) {
  auto scene = scenes::make_scene("character");
  ASSERT_TRUE(scene.ok());
  const GarmentAsset& a = *scene->asset;
  const RegionMap& r = a.regions;
  const int around = 48, rings = static_cast<int>(a.vertex_count()) / around;
  for (int k = 0; k < around; ++k) {
    EXPECT_EQ(r.vertex_class[static_cast<std::size_t>(k)], VertexClass::kTight) << "waistband " << k;
    EXPECT_EQ(r.vertex_class[static_cast<std::size_t>((rings - 1) * around + k)], VertexClass::kLoose) << "hem " << k;
  }
  // Control points are exactly the vertices with both a tight and a loose polygon.
  std::vector<std::uint8_t> tight(a.vertex_count()), loose(a.vertex_count());
  for (std::size_t t = 0; t < a.mesh.triangles.size(); ++t)
    for (std::uint32_t v : a.mesh.triangles[t].v) (r.triangle_tight[t] ? tight : loose)[v] = 1;
  std::size_t controls = 0;
  for (std::size_t v = 0; v < a.vertex_count(); ++v) {
    EXPECT_EQ(r.vertex_class[v] == VertexClass::kControl, tight[v] && loose[v]) << "vertex " << v;
    controls += r.vertex_class[v] == VertexClass::kControl ? 1 : 0;
  }
  EXPECT_GT(controls, 0u);
  // The three classes partition the vertices; control points have zero inverse mass.
  EXPECT_EQ(r.count(VertexClass::kTight) + r.count(VertexClass::kControl) + r.count(VertexClass::kLoose), a.vertex_count());
  for (std::size_t v = 0; v < a.vertex_count(); ++v) {
    const std::int32_t p = a.network.vertex_particle[v];
    if (r.vertex_class[v] == VertexClass::kTight) {
      EXPECT_LT(p, 0);
    }
    if (r.vertex_class[v] == VertexClass::kControl) {
      EXPECT_EQ(a.network.inv_mass[static_cast<std::size_t>(p)], 0.0f);
    }
    if (r.vertex_class[v] == VertexClass::kLoose) {
      EXPECT_GT(a.network.inv_mass[static_cast<std::size_t>(p)], 0.0f);
    }
  }
  // Max distance: 0 for tight and control, growing down the skirt.
  for (int ring = 1; ring < rings; ++ring) {
    const std::size_t v = static_cast<std::size_t>(ring * around);
    const std::size_t above = static_cast<std::size_t>((ring - 1) * around);
    if (r.vertex_class[v] == VertexClass::kLoose && r.vertex_class[above] == VertexClass::kLoose) {
      EXPECT_GT(r.max_distance[v], r.max_distance[above]);
    }
    if (r.vertex_class[v] != VertexClass::kLoose) {
      EXPECT_EQ(r.max_distance[v], 0.0f);
    }
  }
  expect_valid_weights(a.skin, scene->body->skeleton.joint_count());
}

TEST(Regions, APaintedMaskWinsOverTheComputedClass) {
  const Body body = make_mannequin();
  auto skirt = make_skirt(body);
  ASSERT_TRUE(skirt.ok());
  const std::size_t n = skirt->vertex_count();
  const std::size_t around = 48;
  BuildSettings b;
  b.regions.painted.assign(n, PaintedClass::kAuto);
  for (std::size_t k = 0; k < around; ++k) {
    b.regions.painted[k] = PaintedClass::kLoose;               // waistband painted loose
    b.regions.painted[n - around + k] = PaintedClass::kTight;  // hem painted tight
  }
  auto asset = build_garment(body, skirt.value(), b);
  ASSERT_TRUE(asset.ok()) << asset.message();
  const RegionMap& r = asset.value()->regions;
  for (std::size_t k = 0; k < around; ++k) {
    EXPECT_EQ(r.vertex_class[k], VertexClass::kLoose);
    EXPECT_NE(r.vertex_class[n - around + k], VertexClass::kLoose);  // tight, or pinned where it meets loose cloth
  }
  // The same mask through vertex colours (red: 0 tight, 1 loose).
  TriangleMesh coloured = skirt.value();
  coloured.colors.assign(n, Vec4(0.5f, 0.5f, 0.5f, 1));
  for (std::size_t k = 0; k < around; ++k) coloured.colors[n - around + k] = Vec4(0, 0, 0, 1);
  BuildSettings c;
  c.regions.use_vertex_colors = true;
  auto from_colours = build_garment(body, coloured, c);
  ASSERT_TRUE(from_colours.ok());
  for (std::size_t k = 0; k < around; ++k) EXPECT_NE(from_colours.value()->regions.vertex_class[n - around + k], VertexClass::kLoose);
  BuildSettings wrong;
  wrong.regions.painted.assign(3, PaintedClass::kTight);
  EXPECT_FALSE(build_garment(body, skirt.value(), wrong).ok());
}

TEST(Regions, ALooseTubeAroundTheShinIsASleeveWhenEnabled) {
  const Body body = make_mannequin();
  const std::int32_t shin = body.skeleton.find("shin_l"), foot = body.skeleton.find("foot_l");
  const Vec3 knee = body.skeleton.inverse_bind[static_cast<std::size_t>(shin)].inverse().translation();
  const Vec3 ankle = body.skeleton.inverse_bind[static_cast<std::size_t>(foot)].inverse().translation();
  // A trouser leg: its top ring hugs the leg just below the knee, the rest hangs 4 cm off it.
  TriangleMesh tube;
  const int around = 24, rings = 12;
  for (int r = 0; r < rings; ++r)
    for (int k = 0; k < around; ++k) {
      const Real s = 0.05f + 0.8f * Real(r) / Real(rings - 1);
      const Vec3 c = knee + s * (ankle - knee);
      const Real radius = r == 0 ? 0.054f : 0.095f;
      const Real a = 2 * kPi * Real(k) / Real(around);
      tube.positions.push_back(c + Vec3(radius * std::cos(a), 0, radius * std::sin(a)));
    }
  for (int r = 0; r + 1 < rings; ++r)
    for (int k = 0; k < around; ++k) {
      const auto id = [&](int rr, int kk) { return static_cast<std::uint32_t>(rr * around + (kk % around)); };
      tube.triangles.push_back({{id(r, k), id(r, k + 1), id(r + 1, k + 1)}});
      tube.triangles.push_back({{id(r, k), id(r + 1, k + 1), id(r + 1, k)}});
    }
  const BodySurface index(body);
  RegionSettings s;
  auto off = classify_regions(index, tube, s);
  ASSERT_TRUE(off.ok());
  EXPECT_EQ(off->sleeve_count(), 0u);
  s.detect_sleeves = true;
  auto on = classify_regions(index, tube, s);
  ASSERT_TRUE(on.ok());
  EXPECT_GT(on->sleeve_count(), on->count(VertexClass::kLoose) / 2);
  for (std::size_t v = 0; v < tube.vertex_count(); ++v) {
    if (on->sleeve_joint[v] < 0) continue;
    EXPECT_EQ(on->vertex_class[v], VertexClass::kLoose);  // a subset of loose
    EXPECT_EQ(on->sleeve_joint[v], shin);
    EXPECT_GT(on->max_distance[v], 0.1f);   // anywhere within the bounding cylinder's section
    EXPECT_LT(on->max_distance[v], 0.25f);
  }
}

namespace {

void classify_real_pair(const char* body_file, const char* garment_file, io::ImportSettings body_settings,
                        io::ImportSettings garment_settings) {
  const std::filesystem::path body_path = test::data_file(body_file), garment_path = test::data_file(garment_file);
  if (body_path.empty() || garment_path.empty()) GTEST_SKIP() << "shared data not found under " << test::data_dir();
  Result<Body> body = io::load_body(body_path.string(), body_settings);
  ASSERT_TRUE(body.ok()) << body.message();
  Result<io::ImportedGarment> garment = io::load_garment(garment_path.string(), garment_settings);
  ASSERT_TRUE(garment.ok()) << garment.message();
  auto asset = build_garment(body.value(), garment->mesh);
  ASSERT_TRUE(asset.ok()) << asset.message();
  const RegionMap& r = asset.value()->regions;
  const std::size_t n = asset.value()->vertex_count();
  EXPECT_EQ(r.count(VertexClass::kTight) + r.count(VertexClass::kControl) + r.count(VertexClass::kLoose), n);
  expect_valid_weights(asset.value()->skin, body->skeleton.joint_count());
  std::printf("%s on %s: %zu vertices: %zu tight, %zu control, %zu loose (threshold %.1f mm, mean distance %.1f mm)\n",
              garment_file, body_file, n, r.count(VertexClass::kTight), r.count(VertexClass::kControl),
              r.count(VertexClass::kLoose), 1000 * r.threshold, 1000 * r.mean_distance);
}

}  // namespace

TEST(RegionsRealData, MakeHumanSuitOnTheBaseMeshClassifiesAndBinds) {
  io::ImportSettings body;
  body.units = io::Units::kDecimetres;
  body.meshes = {"body"};
  io::ImportSettings garment;
  garment.units = io::Units::kDecimetres;
  classify_real_pair("makehuman/3dobjs/base.obj", "makehuman/clothes/male_casualsuit04/male_casualsuit04.obj", body, garment);
}

TEST(RegionsRealData, ArcsimTshirtOnTheMannequinClassifiesAndBinds) {
  io::ImportSettings zup;
  zup.up = io::UpAxis::kZ;
  classify_real_pair("arcsim/guy.obj", "arcsim/tshirt.obj", zup, zup);
}
