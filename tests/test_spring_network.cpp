// SPDX-License-Identifier: MIT
//
// The spring network on a grid whose counts and lengths are known: structural, shear and bending
// springs per kind, rest lengths, masses, and each tether's anchor and length.
#include <gtest/gtest.h>

#include <cmath>

#include "clothsim/clothsim.h"
#include "scenes.h"

using namespace clothsim;

namespace {

constexpr int kN = 9;           // vertices per side
constexpr Real kSpacing = 0.1f;  // m between neighbours

// A flat N × N grid in the x–y plane, row 0 at the top; quads split on one diagonal.
TriangleMesh grid() {
  return scenes::make_grid(kN, kN, Vec3(0, 0, 0), Vec3(kSpacing * (kN - 1), 0, 0), Vec3(0, -kSpacing * (kN - 1), 0));
}

std::vector<std::uint8_t> top_row_kinematic() {
  std::vector<std::uint8_t> k(kN * kN, 0);
  for (int c = 0; c < kN; ++c) k[static_cast<std::size_t>(c)] = 1;
  return k;
}

}  // namespace

TEST(SpringNetwork, AGridHasItsCountsPerKindAndRestLengths) {
  SpringNetworkSettings s;
  s.tethers = false;
  const std::vector<std::uint8_t> free(kN * kN, 0);
  Result<SpringNetwork> net = build_spring_network(grid(), {}, free, s);
  ASSERT_TRUE(net.ok()) << net.message();
  // Horizontal and vertical neighbours; both diagonals of each quad; a bending spring across each
  // interior horizontal and vertical edge.
  EXPECT_EQ(net->structural.size(), std::size_t(2 * kN * (kN - 1)));
  EXPECT_EQ(net->shear.size(), std::size_t(2 * (kN - 1) * (kN - 1)));
  EXPECT_EQ(net->bend.size(), std::size_t(2 * (kN - 1) * (kN - 2)));
  for (const Spring& sp : net->structural) {
    EXPECT_NEAR(sp.rest_length, kSpacing, 1e-6f);
    EXPECT_EQ(sp.stiffness, s.structural_stiffness);
  }
  for (const Spring& sp : net->shear) EXPECT_NEAR(sp.rest_length, kSpacing * std::sqrt(2.0f), 1e-6f);
  for (const Spring& sp : net->bend) {
    // Across an edge to the opposite corners of its two triangles: two spacings along the grid,
    // or that and one across.
    const bool straight = std::abs(sp.rest_length - 2 * kSpacing) < 1e-5f;
    const bool knight = std::abs(sp.rest_length - std::sqrt(5.0f) * kSpacing) < 1e-5f;
    EXPECT_TRUE(straight || knight) << sp.rest_length;
    EXPECT_EQ(sp.stiffness, s.bend_stiffness);
  }
  EXPECT_TRUE(net->dihedral.empty());
  EXPECT_TRUE(net->tethers.empty());
}

TEST(SpringNetwork, MassesComeFromTheDensityOrSumToTheTotalMass) {
  const std::vector<std::uint8_t> kinematic = top_row_kinematic();
  SpringNetworkSettings by_density;
  by_density.density = 0.25f;
  Result<SpringNetwork> a = build_spring_network(grid(), {}, kinematic, by_density);
  ASSERT_TRUE(a.ok());
  double all = 0;
  for (Real m : a->mass) all += m;
  const double area = double(kSpacing * (kN - 1)) * double(kSpacing * (kN - 1));
  EXPECT_NEAR(all, 0.25 * area, 1e-6);  // every particle keeps its area share, kinematic ones too
  for (std::size_t p = a->dynamic_count; p < a->particle_count(); ++p) EXPECT_EQ(a->inv_mass[p], 0.0f);

  SpringNetworkSettings total;
  total.total_mass = 2;
  Result<SpringNetwork> b = build_spring_network(grid(), {}, kinematic, total);
  ASSERT_TRUE(b.ok());
  double dynamic = 0;
  for (std::uint32_t p = 0; p < b->dynamic_count; ++p) {
    dynamic += b->mass[p];
    EXPECT_NEAR(b->inv_mass[p], 1 / b->mass[p], 1e-3f);
  }
  EXPECT_NEAR(dynamic, 2.0, 1e-5);
  EXPECT_EQ(b->dynamic_count, std::uint32_t(kN * (kN - 1)));
}

TEST(SpringNetwork, TethersAnchorEachFreeParticleToItsNearestPinAlongTheCloth) {
  Result<SpringNetwork> net = build_spring_network(grid(), {}, top_row_kinematic(), SpringNetworkSettings{});
  ASSERT_TRUE(net.ok());
  ASSERT_EQ(net->tethers.size(), std::size_t(net->dynamic_count));
  for (const Tether& t : net->tethers) {
    ASSERT_LT(t.particle, net->dynamic_count);
    ASSERT_GE(t.anchor, net->dynamic_count);  // a pin
    const Vec3 x = net->rest_positions[t.particle], anchor = net->rest_positions[t.anchor];
    // A geodesic is never shorter than the straight line; below a pin it is the straight line.
    EXPECT_GE(t.max_length, (x - anchor).norm() - 1e-5f);
    const Vec3 pin_above = Vec3(x.x(), 0, 0);
    EXPECT_NEAR((anchor - pin_above).norm(), 0.0f, 1e-5f) << "the pin straight above is the nearest";
    EXPECT_NEAR(t.max_length, -x.y(), 1e-5f);
  }
  SpringNetworkSettings slack;
  slack.tether_slack = 0.1f;
  Result<SpringNetwork> loose = build_spring_network(grid(), {}, top_row_kinematic(), slack);
  ASSERT_TRUE(loose.ok());
  for (std::size_t i = 0; i < loose->tethers.size(); ++i)
    EXPECT_NEAR(loose->tethers[i].max_length, 1.1f * net->tethers[i].max_length, 1e-5f);
}
