// SPDX-License-Identifier: MIT
//
// Garment fitting (fitting.h) and the winding number it tells inside from outside by, on
// procedural bodies and garments: a tube onto a capped cylinder, a t-shirt made for a bigger
// mannequin in other units, determinism, and the errors a user gets for what cannot be fitted.
#include <gtest/gtest.h>

#include <cmath>

#include "clothsim/clothsim.h"

namespace clothsim {
namespace {

// A tube around +Y: `rings` rings of `around` vertices from y0 to y1; capped when `closed`.
TriangleMesh make_tube(Real radius, Real y0, Real y1, int around, int rings, bool closed) {
  TriangleMesh m;
  for (int r = 0; r < rings; ++r)
    for (int a = 0; a < around; ++a) {
      const Real t = 2 * kPi * Real(a) / Real(around);
      m.positions.emplace_back(radius * std::cos(t), y0 + (y1 - y0) * Real(r) / Real(rings - 1), -radius * std::sin(t));
    }
  auto at = [&](int r, int a) { return static_cast<std::uint32_t>(r * around + (a % around)); };
  for (int r = 0; r + 1 < rings; ++r)
    for (int a = 0; a < around; ++a) {
      m.triangles.push_back({{at(r, a), at(r, a + 1), at(r + 1, a + 1)}});
      m.triangles.push_back({{at(r, a), at(r + 1, a + 1), at(r + 1, a)}});
    }
  if (closed) {  // caps facing out, fanned from a centre vertex
    const auto bottom = static_cast<std::uint32_t>(m.positions.size());
    m.positions.emplace_back(0, y0, 0);
    m.positions.emplace_back(0, y1, 0);
    for (int a = 0; a < around; ++a) {
      m.triangles.push_back({{bottom, at(0, a + 1), at(0, a)}});
      m.triangles.push_back({{bottom + 1, at(rings - 1, a), at(rings - 1, a + 1)}});
    }
  }
  return m;
}

Body cylinder_body() {
  Body body;
  body.skin.mesh = make_tube(Real(0.15), 0, Real(1.7), 32, 18, true);
  return body;
}

TEST(WindingNumber, ClosedSurfaceIsOneInsideZeroOutsideAndFastAgreesWithExact) {
  const TriangleMesh m = make_tube(Real(0.3), 0, 1, 24, 8, true);
  const WindingNumber w(m.positions, m.triangles);
  EXPECT_NEAR(w.exact_at(Vec3(0, Real(0.5), 0)), 1, 1e-4);
  EXPECT_NEAR(w.exact_at(Vec3(Real(0.29), Real(0.5), 0)), 1, 1e-3);
  EXPECT_NEAR(w.exact_at(Vec3(Real(0.31), Real(0.5), 0)), 0, 1e-2);
  EXPECT_NEAR(w.exact_at(Vec3(2, 3, 1)), 0, 1e-4);
  Real worst = 0;
  for (int i = 0; i < 200; ++i) {
    const Vec3 p(Real(0.8) * std::sin(Real(i)), Real(0.5) + std::cos(Real(1.7) * Real(i)), Real(0.8) * std::sin(Real(2.3) * Real(i)));
    worst = std::max(worst, std::abs(w.at(p) - w.exact_at(p)));
  }
  EXPECT_LT(worst, Real(0.02));
}

TEST(WindingNumber, OpenTubeIsFractionalAndSeparatesSidesOfTheWall) {
  const TriangleMesh open = make_tube(Real(0.3), 0, 1, 24, 8, false);
  const WindingNumber w(open.positions, open.triangles);
  const Real middle = w.exact_at(Vec3(0, Real(0.5), 0));
  EXPECT_GT(middle, Real(0.5));  // an open tube is mostly closed seen from its middle
  EXPECT_LT(middle, Real(1));
  EXPECT_LT(w.exact_at(Vec3(Real(0.4), Real(0.5), 0)), Real(0.2));
}

TEST(Fitting, BoundaryLoopsOfATubeAreItsTwoEnds) {
  const std::vector<std::vector<std::uint32_t>> loops = boundary_loops(make_tube(1, 0, 1, 16, 4, false));
  ASSERT_EQ(loops.size(), 2u);
  EXPECT_EQ(loops[0].size(), 16u);
  EXPECT_EQ(loops[1].size(), 16u);
  EXPECT_TRUE(boundary_loops(make_tube(1, 0, 1, 16, 4, true)).empty());
}

// A tube twice its right size and off to the side, placed by two landmark pairs (its ends' centres
// to the waist and chest of a cylinder body), comes back at half the size around the body.
TEST(Fitting, TubeFromTwiceItsSizeAndAnOffsetLandsAroundTheCylinder) {
  const Body body = cylinder_body();
  TriangleMesh tube = make_tube(Real(0.17), 0, Real(0.4), 32, 9, false);
  for (Vec3& p : tube.positions) p = 2 * p + Vec3(Real(0.3), Real(0.2), Real(-0.1));
  FitSettings settings;
  settings.landmarks = {{Vec3(Real(0.3), Real(0.2), Real(-0.1)), Vec3(0, Real(0.8), 0)},
                        {Vec3(Real(0.3), Real(1.0), Real(-0.1)), Vec3(0, Real(1.2), 0)}};
  Result<FittedGarment> fitted = fit_garment(body, tube, settings);
  ASSERT_TRUE(fitted) << fitted.message();
  const FitReport& r = fitted->report;
  EXPECT_EQ(r.registration, "landmarks");
  EXPECT_NEAR(r.scale, Real(0.5), 1e-3);
  EXPECT_EQ(r.inside_vertices, 0u);
  EXPECT_TRUE(r.settled);
  const WindingNumber w(body.skin.mesh.positions, body.skin.mesh.triangles);
  for (const Vec3& p : fitted->mesh.positions) {
    EXPECT_LT(w.exact_at(p), Real(0.5));
    EXPECT_NEAR(std::hypot(p.x(), p.z()), Real(0.17), Real(0.01));  // its own size, centred
    EXPECT_GT(p.y(), Real(0.79));
    EXPECT_LT(p.y(), Real(1.21));
  }
  EXPECT_EQ(fitted->mesh.triangles.size(), tube.triangles.size());
}

// A tube narrower than the body can't leave it within its stretch bound: refused without
// grading (saying so), fitted with it.
TEST(Fitting, TooSmallIsRefusedWithoutGradingAndGrownWithIt) {
  const Body body = cylinder_body();
  const TriangleMesh tube = make_tube(Real(0.135), Real(0.8), Real(1.2), 32, 9, false);
  FitSettings settings;
  settings.placement = Transform::Identity();
  settings.max_grading = 1;
  Result<FittedGarment> refused = fit_garment(body, tube, settings);
  ASSERT_FALSE(refused);
  EXPECT_NE(refused.message().find("too small"), std::string::npos) << refused.message();
  EXPECT_NE(refused.message().find("grading"), std::string::npos) << refused.message();
  settings.max_grading = Real(1.3);
  Result<FittedGarment> graded = fit_garment(body, tube, settings);
  ASSERT_TRUE(graded) << graded.message();
  EXPECT_GT(graded->report.grading, Real(1.05));
  EXPECT_LE(graded->report.grading, Real(1.3));
  EXPECT_EQ(graded->report.inside_vertices, 0u);
}

// An outfit of two tubes on the cylinder: the outer one, made narrower than the inner, ends
// outside it by the clearance; the inner one is as it is fitted alone.
TEST(Fitting, OutfitKeepsTheOuterGarmentOutsideTheInner) {
  const Body body = cylinder_body();
  const std::vector<TriangleMesh> outfit = {make_tube(Real(0.17), Real(0.8), Real(1.2), 32, 9, false),
                                            make_tube(Real(0.165), Real(0.85), Real(1.15), 40, 8, false)};
  FitSettings settings;
  settings.placement = Transform::Identity();
  Result<std::vector<FittedGarment>> fitted = fit_outfit(body, Span<const TriangleMesh>(outfit.data(), outfit.size()), settings);
  ASSERT_TRUE(fitted) << fitted.message();
  ASSERT_EQ(fitted->size(), 2u);
  Result<FittedGarment> alone = fit_garment(body, outfit[0], settings);
  ASSERT_TRUE(alone);
  EXPECT_EQ((*fitted)[0].mesh.positions, alone->mesh.positions);
  EXPECT_EQ((*fitted)[1].report.under_inner_vertices, 0u);
  // The inner tube's faces are nearer the axis than its vertices (32 sides).
  const Real inner_radius = std::hypot((*fitted)[0].mesh.positions[0].x(), (*fitted)[0].mesh.positions[0].z());
  const Real inner_faces = inner_radius * std::cos(kPi / 32);
  for (const Vec3& p : (*fitted)[1].mesh.positions)
    EXPECT_GT(std::hypot(p.x(), p.z()), inner_faces + settings.clearance * Real(0.9));
  // One layer at a time over the garments already fitted: the same bits as fit_outfit.
  Result<FittedGarment> over = fit_garment(body, outfit[1], Span<const TriangleMesh>(&(*fitted)[0].mesh, 1), settings);
  ASSERT_TRUE(over) << over.message();
  EXPECT_EQ(over->mesh.positions, (*fitted)[1].mesh.positions);
  // Without the inner garment it would stay where it is, inside the inner one.
  Result<FittedGarment> outer_alone = fit_garment(body, outfit[1], settings);
  ASSERT_TRUE(outer_alone);
  EXPECT_LT(std::hypot(outer_alone->mesh.positions[0].x(), outer_alone->mesh.positions[0].z()), inner_radius);
}

struct ShirtCase {
  Body body;
  TriangleMesh shirt;  // the mannequin's own t-shirt, made 20 % bigger, moved and written in cm
  TriangleMesh original;
};

ShirtCase shirt_case() {
  ShirtCase c;
  c.body = make_mannequin();
  Result<TriangleMesh> shirt = make_builtin_garment(c.body, "tshirt");
  EXPECT_TRUE(shirt) << shirt.message();
  // The built-in t-shirt is cut from an offset of the skin that the mannequin's shoulder parts
  // poke through (docs/fitting.md): fitted in place first, it is a shirt that fits the mannequin.
  FitSettings in_place;
  in_place.placement = Transform::Identity();
  Result<FittedGarment> fitting = fit_garment(c.body, shirt.value(), in_place);
  EXPECT_TRUE(fitting) << fitting.message();
  c.original = fitting.value().mesh;
  c.shirt = c.original;
  for (Vec3& p : c.shirt.positions) p = Real(100) * (Real(1.2) * p + Vec3(Real(0.25), Real(0.3), Real(0.1)));
  return c;
}

TEST(Fitting, ShirtWithFourOpeningsComesBackOntoTheMannequin) {
  const ShirtCase c = shirt_case();
  Result<FittedGarment> fitted = fit_garment(c.body, c.shirt);
  ASSERT_TRUE(fitted) << fitted.message();
  const FitReport& r = fitted->report;
  EXPECT_EQ(r.registration, "openings");
  EXPECT_NEAR(r.unit_scale, Real(0.01), 1e-6);
  ASSERT_FALSE(r.warnings.empty());
  EXPECT_NE(r.warnings[0].find("cm"), std::string::npos) << r.warnings[0];
  EXPECT_NEAR(r.scale, Real(1 / 1.2), Real(0.08));
  std::vector<std::string> names;
  for (const FitOpening& o : r.openings) {
    names.push_back(o.name);
    if (o.matched) {
      EXPECT_LT(o.error, Real(0.03)) << o.name;
      EXPECT_TRUE(o.surrounds_landmark) << o.name;
    }
  }
  for (const char* name : {"neck", "sleeve_left", "sleeve_right", "hem"})
    EXPECT_NE(std::find(names.begin(), names.end(), name), names.end()) << name;
  EXPECT_LE(r.inside_vertices, c.shirt.positions.size() / 200);
  EXPECT_LE(r.max_depth, Real(0.005));
  // Close to where it was made: the mean distance to the original within 4 cm (the girth rule
  // sizes it 8 % bigger around than the body, the original hugs it: measured 3.4 cm).
  Real mean = 0;
  for (std::size_t v = 0; v < c.original.positions.size(); ++v) mean += (fitted->mesh.positions[v] - c.original.positions[v]).norm();
  EXPECT_LT(mean / Real(c.original.positions.size()), Real(0.04));
}

TEST(Fitting, IsDeterministic) {
  const ShirtCase c = shirt_case();
  Result<FittedGarment> a = fit_garment(c.body, c.shirt), b = fit_garment(c.body, c.shirt);
  ASSERT_TRUE(a && b);
  EXPECT_EQ(a->report.iterations, b->report.iterations);
  for (std::size_t v = 0; v < a->mesh.positions.size(); ++v) ASSERT_EQ(a->mesh.positions[v], b->mesh.positions[v]) << v;
}

TEST(Fitting, BadInputGetsAReason) {
  const ShirtCase c = shirt_case();
  // No openings: nothing to place it by.
  Result<FittedGarment> closed = fit_garment(c.body, make_tube(Real(0.2), Real(0.8), Real(1.2), 16, 5, true));
  ASSERT_FALSE(closed);
  EXPECT_NE(closed.message().find("landmarks"), std::string::npos) << closed.message();
  // A body with no skeleton: no landmarks to match openings to.
  Result<FittedGarment> no_rig = fit_garment(cylinder_body(), c.shirt);
  ASSERT_FALSE(no_rig);
  EXPECT_NE(no_rig.message().find("landmarks"), std::string::npos) << no_rig.message();
  // Settings out of range, and a broken mesh.
  FitSettings bad;
  bad.max_grading = Real(0.5);
  EXPECT_FALSE(fit_garment(c.body, c.shirt, bad));
  TriangleMesh broken = c.shirt;
  broken.positions[3].x() = std::numeric_limits<Real>::quiet_NaN();
  EXPECT_FALSE(fit_garment(c.body, broken));
  EXPECT_FALSE(fit_garment(Body{}, c.shirt));
}

}  // namespace
}  // namespace clothsim
