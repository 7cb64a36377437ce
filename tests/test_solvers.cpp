// SPDX-License-Identifier: MIT
//
// The integrators against analytic answers: hanging chain, pendulum period, free fall, energy,
// XPBD convergence, tethers, wind, the extremes, teleports.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdlib>
#include <string>

#include "clothsim/clothsim.h"
#include "scenes.h"
#include "support/test_support.h"

using namespace clothsim;

namespace {

const Integrator kAll[] = {Integrator::kExplicitEuler, Integrator::kSymplecticEuler, Integrator::kVerlet,
                           Integrator::kXpbd,          Integrator::kImplicitEuler,   Integrator::kFastMassSpring};

bool is_explicit(Integrator i) {
  return i == Integrator::kExplicitEuler || i == Integrator::kSymplecticEuler || i == Integrator::kVerlet;
}

// A vertical chain: vertex 0 pinned at the origin, `n` free masses below it, spacing `rest`.
std::shared_ptr<const GarmentAsset> make_chain(int n, Real mass_each, Real k, Real rest = 0.1f, bool tethers = false) {
  std::vector<Vec3> x;
  std::vector<Edge> edges;
  for (int i = 0; i <= n; ++i) x.push_back(Vec3(0, -rest * Real(i), 0));
  for (int i = 0; i < n; ++i) edges.push_back({static_cast<std::uint32_t>(i), static_cast<std::uint32_t>(i + 1)});
  BuildSettings b;
  b.springs.total_mass = mass_each * Real(n);
  b.springs.structural_stiffness = k;
  b.springs.tethers = tethers;
  auto asset = build_strands(x, edges, {Pin{0, kWorldJoint}}, b);
  EXPECT_TRUE(asset.ok()) << asset.message();
  return asset.value();
}

GarmentSettings quiet_settings(Integrator integrator, int substeps, int iterations, Real damping) {
  GarmentSettings s;
  s.integrator = integrator;
  s.substeps = substeps;
  set_iterations(s, iterations);
  s.linear_damping = damping;
  s.max_speed = std::numeric_limits<Real>::infinity();
  s.implicit_euler.cg_tolerance = 1e-7f;
  return s;
}

}  // namespace

TEST(Integrators, NamesRoundTrip) {
  for (Integrator i : kAll) {
    Integrator parsed;
    ASSERT_TRUE(integrator_from_string(to_string(i), parsed));
    EXPECT_EQ(parsed, i);
  }
  Integrator dummy;
  EXPECT_FALSE(integrator_from_string("runge-kutta", dummy));
}

TEST(HangingChain, StaticExtensionIsWeightBelowOverStiffness) {
  const int n = 10;
  const Real m = 0.05f, k = 500, g = 9.81f, rest = 0.1f;
  const std::pair<Integrator, KernelPath> cases[] = {
      {Integrator::kImplicitEuler, KernelPath::kAuto}, {Integrator::kXpbd, KernelPath::kAuto}, {Integrator::kXpbd, KernelPath::kFloat}};
  for (const auto& [integrator, kernels] : cases) {
    auto asset = make_chain(n, m, k, rest);
    GarmentSettings s = integrator == Integrator::kXpbd ? quiet_settings(integrator, 4, 200, 4.0f)
                                                        : quiet_settings(integrator, 1, 200, 4.0f);
    s.kernels = kernels;
    const std::string label = std::string(to_string(integrator)) + (kernels == KernelPath::kFloat ? " (float)" : "");
    auto garment = Garment::create(asset, s);
    ASSERT_TRUE(garment.ok());
    const Pose pose;
    for (int f = 0; f < 1500; ++f) ASSERT_TRUE(garment->step(pose, 1 / 60.f).ok());
    const Span<const Vec3> x = garment->positions();
    for (int i = 1; i <= n; ++i) {
      const Real extension = (x[static_cast<std::size_t>(i - 1)] - x[static_cast<std::size_t>(i)]).norm() - rest;
      const Real expected = Real(n - i + 1) * m * g / k;
      EXPECT_NEAR(extension, expected, 1e-3f * expected) << label << " spring " << i;
    }
  }
}

TEST(Pendulum, PeriodMatchesTheAnalyticPeriod) {
  // A 1 kg bob on a stiff 1 m spring, released at 5°: T = 2π·sqrt(L/g)·(1 + θ0²/16).
  const Real length = 1, g = 9.81f, theta0 = 5 * kPi / 180;
  const double expected = 2 * kPi * std::sqrt(length / g) * (1 + theta0 * theta0 / 16);
  const Real dt = 1.0f / 600;
  for (int row = 0; row < 6; ++row) {  // every stable integrator, and XPBD's float passes last
    const Integrator integrator = std::array<Integrator, 6>{Integrator::kSymplecticEuler, Integrator::kVerlet, Integrator::kXpbd,
                                                            Integrator::kImplicitEuler, Integrator::kFastMassSpring,
                                                            Integrator::kXpbd}[std::size_t(row)];
    GarmentSettings s = quiet_settings(integrator, 1, 20, 0);
    if (row == 5) s.kernels = KernelPath::kFloat;
    BuildSettings b;
    b.springs.total_mass = 1;
    b.springs.structural_stiffness = 1e5f;
    b.springs.tethers = false;
    const std::vector<Vec3> x = {Vec3::Zero(), Vec3(length * std::sin(theta0), -length * std::cos(theta0), 0)};
    auto asset = build_strands(x, {{0, 1}}, {Pin{0, kWorldJoint}}, b);
    ASSERT_TRUE(asset.ok());
    auto garment = Garment::create(asset.value(), s);
    const Pose pose;
    double last_x = garment->positions()[1].x(), first_crossing = -1, last_crossing = -1;
    int crossings = 0;
    for (int step = 1; step <= 6000; ++step) {
      ASSERT_TRUE(garment->step(pose, dt).ok());
      const double px = garment->positions()[1].x();
      if ((last_x > 0) != (px > 0)) {  // a zero crossing, interpolated within the step
        const double t = (step - 1 + last_x / (last_x - px)) * double(dt);
        if (crossings == 0) first_crossing = t;
        last_crossing = t;
        ++crossings;
      }
      last_x = px;
    }
    ASSERT_GE(crossings, 5) << row;
    const double period = 2 * (last_crossing - first_crossing) / double(crossings - 1);
    EXPECT_NEAR(period, expected, 0.005 * expected) << to_string(integrator) << " (row " << row << ")";
  }
}

TEST(FreeFall, EachIntegratorFollowsItsOwnRecurrence) {
  const Real h = 1.0f / 60;
  const Vec3 x0(0, 10, 0), v0(1, 2, -0.5f), g(0, -9.81f, 0);
  for (Integrator integrator : kAll) {
    BuildSettings b;
    b.springs.total_mass = 1;
    auto asset = build_strands({x0}, {}, {}, b);
    ASSERT_TRUE(asset.ok()) << asset.message();
    GarmentSettings s = quiet_settings(integrator, 1, 2, 0);
    auto garment = Garment::create(asset.value(), s);
    const Pose pose;
    ASSERT_TRUE(garment->reset(pose).ok());
    ASSERT_TRUE(garment->set_velocities(std::vector<Vec3>{v0}).ok());
    for (int n = 1; n <= 60; ++n) {
      ASSERT_TRUE(garment->step(pose, h).ok());
      const Real t = Real(n) * h;
      const Real nn = Real(n);
      Vec3 expected;
      switch (integrator) {
        case Integrator::kExplicitEuler:  // x(n+1) = x(n) + h·v(n), v(n+1) = v(n) + h·g
          expected = x0 + t * v0 + h * h * nn * (nn - 1) / 2 * g;
          break;
        case Integrator::kVerlet:  // exact for a uniform field
          expected = x0 + t * v0 + Real(0.5) * t * t * g;
          break;
        default:  // symplectic Euler, and XPBD / implicit / FMS without springs reduce to it
          expected = x0 + t * v0 + h * h * nn * (nn + 1) / 2 * g;
          break;
      }
      // The recurrences differ by ½·g·h² per step; float rounding (v = Δx / h) stays far below.
      ASSERT_LT((garment->positions()[0] - expected).norm(), 1e-4f) << to_string(integrator) << " step " << n;
    }
  }
}

TEST(Energy, SymplecticIntegratorsDoNotDriftOverTenThousandSteps) {
  // A 4-mass chain released horizontally, undamped; energy in the first and last 1000 steps.
  for (Integrator integrator : {Integrator::kSymplecticEuler, Integrator::kVerlet}) {
    std::vector<Vec3> x;
    std::vector<Edge> edges;
    for (int i = 0; i <= 4; ++i) x.push_back(Vec3(0.1f * Real(i), 0, 0));
    for (std::uint32_t i = 0; i < 4; ++i) edges.push_back({i, i + 1});
    BuildSettings b;
    b.springs.total_mass = 0.4f;
    b.springs.structural_stiffness = 1000;
    b.springs.tethers = false;
    auto asset = build_strands(x, edges, {Pin{0, kWorldJoint}}, b);
    ASSERT_TRUE(asset.ok());
    auto garment = Garment::create(asset.value(), quiet_settings(integrator, 1, 1, 0));
    const Pose pose;
    ASSERT_TRUE(garment->reset(pose).ok());
    const double scale = 0.4 * 9.81 * 0.25;  // m·g·(mean drop) of the swing
    double first = 0, last = 0;
    const int steps = 10000;
    for (int n = 0; n < steps; ++n) {
      ASSERT_TRUE(garment->step(pose, 1e-3f).ok());
      const double e = mechanical_energy(garment.value());
      if (n < 1000) first += e / 1000;
      if (n >= steps - 1000) last += e / 1000;
    }
    EXPECT_LT(std::abs(last - first) / scale, 0.01) << to_string(integrator);
  }
}

namespace {

// An n × n cloth, 0.5 m wide, top row pinned, released from horizontal so it swings.
std::shared_ptr<const GarmentAsset> make_swinging_cloth(int n, Real stiffness, bool tethers) {
  const TriangleMesh m = scenes::make_grid(n, n, Vec3(-0.25f, 1, 0), Vec3(0.5f, 0, 0), Vec3(0, 0, 0.5f));
  std::vector<Pin> pins;
  for (int c = 0; c < n; ++c) pins.push_back(Pin{static_cast<std::uint32_t>(c), kWorldJoint});
  BuildSettings b;
  b.springs.total_mass = 0.2f;
  b.springs.structural_stiffness = stiffness;
  b.springs.tethers = tethers;
  auto asset = build_cloth(m, pins, b);
  EXPECT_TRUE(asset.ok());
  return asset.value();
}

std::vector<Vec3> run(const std::shared_ptr<const GarmentAsset>& asset, const GarmentSettings& s, int frames, Real dt) {
  auto garment = Garment::create(asset, s);
  EXPECT_TRUE(garment.ok()) << garment.message();
  const Pose pose;
  for (int f = 0; f < frames; ++f) EXPECT_TRUE(garment->step(pose, dt).ok());
  return {garment->positions().begin(), garment->positions().end()};
}

double rms_difference(const std::vector<Vec3>& a, const std::vector<Vec3>& b) {
  double sum = 0;
  for (std::size_t i = 0; i < a.size(); ++i) sum += (a[i] - b[i]).squaredNorm();
  return std::sqrt(sum / double(a.size()));
}

}  // namespace

TEST(Xpbd, MoreSubstepsConvergeTowardOneAnswer) {
  const auto asset = make_swinging_cloth(12, 2000, false);
  GarmentSettings s = quiet_settings(Integrator::kXpbd, 64, 1, 0);
  const std::vector<Vec3> reference = run(asset, s, 20, 1 / 60.f);
  double previous = std::numeric_limits<double>::infinity();
  for (int substeps : {2, 4, 8, 16}) {
    s.substeps = substeps;
    const double error = rms_difference(run(asset, s, 20, 1 / 60.f), reference);
    EXPECT_LT(error, previous) << substeps << " substeps";
    previous = error;
  }
  EXPECT_LT(previous, 0.01);
}

TEST(Xpbd, RestShapeDoesNotDependOnTheFrameRate) {
  // A soft vertical flag that sags under its weight; converged iterations; damped to rest.
  const int n = 8;
  const TriangleMesh m = scenes::make_grid(n, n, Vec3(-0.25f, 1, 0), Vec3(0.5f, 0, 0), Vec3(0, -0.5f, 0));
  std::vector<Pin> pins;
  for (int c = 0; c < n; ++c) pins.push_back(Pin{static_cast<std::uint32_t>(c), kWorldJoint});
  BuildSettings b;
  b.springs.total_mass = 0.2f;
  b.springs.structural_stiffness = 50;
  b.springs.shear_stiffness = 50;
  b.springs.tethers = false;
  const auto asset = build_cloth(m, pins, b).value();
  GarmentSettings s = quiet_settings(Integrator::kXpbd, 2, 100, 3.0f);
  const std::vector<Vec3> at60 = run(asset, s, 600, 1 / 60.f);
  const std::vector<Vec3> at120 = run(asset, s, 1200, 1 / 120.f);
  const std::size_t corner = at60.size() - 1;
  const Real sag = asset->mesh.positions[corner].y() - at60[corner].y();
  EXPECT_GT(sag, 0.005f);
  EXPECT_LT(rms_difference(at60, at120), 0.01 * sag);
}

// x86-64 CPUs with AVX2 run the distance pass four constraints at a time (KernelPath::kFloat:
// eight), and the prediction, velocity and speed-clamp loops four particles at a time; each must
// give its scalar loop's bits (CLOTHSIM_NO_AVX2 selects the scalar one). The walking character
// and the flag in wind are chaotic, so a difference in the last bit of one constraint shows in
// the positions.
TEST(Xpbd, WidePassesGiveTheirScalarPassesBits) {
#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
  if (!__builtin_cpu_supports("avx2")) GTEST_SKIP() << "this CPU has no AVX2: only the scalar pass runs";
#else
  GTEST_SKIP() << "the wide pass is built for x86-64 only";
#endif
  // The character's particles have max distances (its speed clamp is the limits stage's); the
  // flag's are free (XPBD clamps speeds in its last loop).
  for (const char* name : {"character", "s1-flag-32"}) {
    for (KernelPath kernels : {KernelPath::kAuto, KernelPath::kFloat})
      for (int iterations : {1, 3}) {  // without and with XPBD's multipliers
        SCOPED_TRACE(name);
        auto scene = scenes::make_scene(name);
        ASSERT_TRUE(scene.ok());
        GarmentSettings s = scene->settings;
        s.integrator = Integrator::kXpbd;
        s.substeps = 2;
        s.xpbd.passes = iterations;
        s.kernels = kernels;
        const bool flag = std::string(name) != "character";
        if (iterations == 3 || flag) s.wind.velocity = Vec3(3, 0, 1);  // per-particle accelerations, not gravity alone
        if (iterations == 1) s.max_speed = 0.3f;                        // the speed clamp at work
        std::vector<Vec3> out[2];
        bool clamped = false;
        for (int scalar = 0; scalar < 2; ++scalar) {
          if (scalar) setenv("CLOTHSIM_NO_AVX2", "1", 1);
          auto garment = Garment::create(scene->asset, s);
          unsetenv("CLOTHSIM_NO_AVX2");
          ASSERT_TRUE(garment.ok()) << garment.message();
          Pose pose;
          for (int f = 0; f < 120; ++f) {
            scene->pose_at(double(f + 1) / scene->fps, pose);
            const StepResult r = garment->step(pose, 1 / scene->fps);
            ASSERT_TRUE(r.ok());
            clamped |= r.has(kWarnSpeedClamped);
          }
          out[scalar].assign(garment->positions().begin(), garment->positions().end());
        }
        EXPECT_EQ(clamped, iterations == 1);
        ASSERT_EQ(out[0].size(), out[1].size());
        std::size_t differing = 0;
        for (std::size_t v = 0; v < out[0].size(); ++v) differing += out[0][v] == out[1][v] ? 0 : 1;
        EXPECT_EQ(differing, 0u) << iterations << " iterations" << (kernels == KernelPath::kFloat ? ", float" : "");
      }
  }
}

// The float passes are not the reference's bits, but a flag hanging under its pins settles where
// the double ones put it, with the same strain.
TEST(Xpbd, FloatPassesHangAFlagWhereTheDoublePassesDo) {
  auto scene = scenes::make_scene("s1-flag-32");
  ASSERT_TRUE(scene.ok());
  for (int passes : {1, 2}) {
    std::vector<Vec3> out[2];
    Real strain[2] = {0, 0};
    for (int k = 0; k < 2; ++k) {
      GarmentSettings s = scene->settings;
      s.xpbd.passes = passes;
      s.kernels = k == 0 ? KernelPath::kScalar : KernelPath::kFloat;
      auto garment = Garment::create(scene->asset, s);
      ASSERT_TRUE(garment.ok()) << garment.message();
      Pose pose;
      for (int f = 0; f < 240; ++f) {
        scene->pose_at(double(f + 1) / scene->fps, pose);
        ASSERT_TRUE(garment->step(pose, 1 / scene->fps).ok());
      }
      out[k].assign(garment->positions().begin(), garment->positions().end());
      strain[k] = structural_strain(garment->asset(), garment->positions()).max;
    }
    Real largest = 0;
    for (std::size_t v = 0; v < out[0].size(); ++v) largest = std::max(largest, (out[0][v] - out[1][v]).norm());
    EXPECT_LT(largest, 1e-5f) << passes << " passes";  // 0.5 µm here
    EXPECT_NEAR(strain[1], strain[0], 0.02f * strain[0]) << passes << " passes";
  }
}

TEST(Tethers, LargeFlagsStayFiniteAndBelowTwoPercentStrain) {
  for (const char* name : {"s1-flag-64", "s1-flag-128"})
    for (Integrator integrator : {Integrator::kXpbd, Integrator::kImplicitEuler}) {
      // Implicit Euler on 16k particles is the one slow case of the suite; 64² shows the same.
      if (integrator == Integrator::kImplicitEuler && std::string(name) == "s1-flag-128") continue;
      auto scene = scenes::make_scene(name);
      ASSERT_TRUE(scene.ok());
      GarmentSettings s = scene->settings;
      s.integrator = integrator;
      set_iterations(s, integrator == Integrator::kImplicitEuler ? 20 : 1);
      auto garment = Garment::create(scene->asset, s);
      const Pose pose;
      Real peak = 0;
      for (int f = 0; f < 600; ++f) {
        const StepResult r = garment->step(pose, 1 / 60.f);
        ASSERT_TRUE(r.ok());
        ASSERT_FALSE(r.has(kWarnUnstableReset)) << name << " " << to_string(integrator) << " frame " << f;
        if (f >= 60 && f % 5 == 0) peak = std::max(peak, structural_strain(*scene->asset, garment->positions()).max);
      }
      for (const Vec3& p : garment->positions()) ASSERT_TRUE(p.allFinite());
      EXPECT_LT(structural_strain(*scene->asset, garment->positions()).max, 0.02f) << name << " " << to_string(integrator);
      EXPECT_LT(peak, 0.05f) << name << " " << to_string(integrator);
    }
}

TEST(Wind, AFlagFacingTheWindIsPushedFurtherThanOneEdgeOn) {
  const int n = 12;
  const TriangleMesh m = scenes::make_grid(n, n, Vec3(-0.5f, 1, 0), Vec3(1, 0, 0), Vec3(0, -1, 0));
  std::vector<Pin> pins;
  for (int c = 0; c < n; ++c) pins.push_back(Pin{static_cast<std::uint32_t>(c), kWorldJoint});
  BuildSettings b;
  b.springs.total_mass = 0.2f;
  auto asset = build_cloth(m, pins, b).value();
  const auto bottom_displacement = [&](const Vec3& wind) {
    GarmentSettings s;
    s.wind.velocity = wind;
    const std::vector<Vec3> x = run(asset, s, 120, 1 / 60.f);
    double d = 0;
    for (int c = 0; c < n; ++c) {
      const std::size_t v = static_cast<std::size_t>((n - 1) * n + c);
      d += (x[v] - asset->mesh.positions[v]).norm() / n;
    }
    return d;
  };
  const double still = bottom_displacement(Vec3::Zero());
  const double facing = bottom_displacement(Vec3(0, 0, 6));  // along the flag's normal
  const double edge_on = bottom_displacement(Vec3(6, 0, 0)); // in the flag's plane
  EXPECT_GT(facing, 0.1);
  EXPECT_GT(facing, 5 * (edge_on + 1e-3));
  EXPECT_LT(std::abs(edge_on - still), 0.02);
}

TEST(Wind, NoWindIsBitIdenticalToNoAerodynamicPass) {
  const auto asset = make_swinging_cloth(10, 2000, true);
  GarmentSettings plain;
  GarmentSettings calm = plain;  // everything about the wind set except a velocity
  calm.wind.gust_amplitude = 0.8f;
  calm.wind.turbulence = 0.5f;
  calm.wind.drag_coefficient = 3;
  calm.wind.seed = 99;
  EXPECT_EQ(hash_positions(run(asset, plain, 60, 1 / 60.f)), hash_positions(run(asset, calm, 60, 1 / 60.f)));
}

TEST(Wind, GustsAreDeterministicForASeed) {
  WindSettings w;
  w.velocity = Vec3(4, 0, 1);
  w.gust_amplitude = 0.5f;
  w.turbulence = 0.3f;
  w.seed = 5;
  // Two flags in this gusty wind, stepped apart, end bit-identical; another seed differs.
  auto scene = scenes::make_scene("s1-flag-32");
  ASSERT_TRUE(scene.ok());
  const auto run = [&](std::uint32_t seed) {
    GarmentSettings s = scene->settings;
    s.wind = w;
    s.wind.seed = seed;
    auto g = Garment::create(scene->asset, s);
    for (int f = 0; f < 30; ++f) EXPECT_TRUE(g->step(Pose{}, 1 / 60.f).ok());
    return hash_positions(g->positions());
  };
  const std::uint64_t first = run(5);
  EXPECT_EQ(run(5), first);
  EXPECT_NE(run(6), first);
  // Gusts vary in time.
  EXPECT_NE(wind_velocity_at(w, Vec3(0.3f, 1, 0.2f), 0.4f), wind_velocity_at(w, Vec3(0.3f, 1, 0.2f), 1.7f));
  const Vec3 a = wind_velocity_at(w, Vec3(0.3f, 1, 0.2f), 1.7f);
  w.seed = 6;
  EXPECT_NE(a, wind_velocity_at(w, Vec3(0.3f, 1, 0.2f), 1.7f));
  // Edge-on triangles feel nothing; facing ones are pushed downwind.
  EXPECT_EQ(triangle_aerodynamic_force(w, Vec3(5, 0, 0), Vec3(0, 0, 1)).norm(), 0.0f);
  EXPECT_GT(triangle_aerodynamic_force(w, Vec3(0, 0, 5), Vec3(0, 0, 1)).z(), 0.0f);
}

TEST(Extremes, StableIntegratorsNeverProduceNaNAndExplicitOnesFlagInstability) {
  const TriangleMesh m = scenes::make_grid(8, 8, Vec3(-0.2f, 1, 0), Vec3(0.4f, 0, 0), Vec3(0, -0.4f, 0));
  std::vector<Pin> pins;
  for (std::uint32_t c = 0; c < 8; ++c) pins.push_back(Pin{c, kWorldJoint});
  for (Real stiffness : {1.0f, 1e3f, 1e6f, 1e9f})
    for (Real mass_ratio : {1.0f, 1e6f}) {
      BuildSettings b;
      b.springs.total_mass = 0.1f;
      b.springs.structural_stiffness = stiffness;
      b.springs.shear_stiffness = stiffness / 10;
      b.springs.bend_stiffness = stiffness / 100;
      b.springs.vertex_mass_scale.resize(64);
      for (std::size_t v = 0; v < 64; ++v) b.springs.vertex_mass_scale[v] = (v % 2) ? mass_ratio : 1.0f;
      auto asset = build_cloth(m, pins, b);
      ASSERT_TRUE(asset.ok()) << asset.message();
      for (Real dt : {1e-4f, 1.0f / 60, 0.1f})
        for (std::size_t row = 0; row <= std::size(kAll); ++row) {  // every integrator, then XPBD's float passes
          const Integrator integrator = row < std::size(kAll) ? kAll[row] : Integrator::kXpbd;
          GarmentSettings s;
          s.integrator = integrator;
          if (row == std::size(kAll)) s.kernels = KernelPath::kFloat;
          set_iterations(s, integrator == Integrator::kImplicitEuler ? 20 : 4);
          auto garment = Garment::create(asset.value(), s);
          const Pose pose;
          std::uint32_t warnings = 0;
          bool finite = true;
          for (int f = 0; f < 50; ++f) {
            const StepResult r = garment->step(pose, dt);
            ASSERT_TRUE(r.ok());
            warnings |= r.warnings;
            for (const Vec3& p : garment->positions()) finite &= p.allFinite();
          }
          const std::string what = std::string(to_string(integrator)) + (row == std::size(kAll) ? " float" : "") + " k=" + std::to_string(stiffness) +
                                   " dt=" + std::to_string(dt) + " mass ratio " + std::to_string(mass_ratio);
          EXPECT_TRUE(finite) << what;
          if (!is_explicit(integrator)) continue;
          // Above the stable step an explicit integrator must say so.
          const Real h = std::min(dt, s.max_dt * Real(s.max_dt_splits)) /
                         Real(s.substeps * std::min(s.max_dt_splits, static_cast<int>(std::ceil(dt / s.max_dt))));
          if (h > explicit_stable_step(asset.value()->network)) {
            EXPECT_TRUE(warnings & kWarnExplicitUnstable) << what;
          }
        }
    }
}

TEST(Teleport, HundredMetresMidRunLeavesNoSpringOverstretched) {
  auto scene = scenes::make_scene("character");
  ASSERT_TRUE(scene.ok());
  auto garment = Garment::create(scene->asset, scene->settings);
  Pose pose;
  for (int f = 0; f < 30; ++f) {
    scene->pose_at(double(f + 1) / 60, pose);
    ASSERT_TRUE(garment->step(pose, 1 / 60.f).ok());
  }
  scene->pose_at(31.0 / 60, pose);
  pose.world = Transform(Eigen::Translation<Real, 3>(100, 0, 0)) * pose.world;
  ASSERT_TRUE(garment->teleport(pose).ok());
  scene->pose_at(32.0 / 60, pose);
  pose.world = Transform(Eigen::Translation<Real, 3>(100, 0, 0)) * pose.world;
  const StepResult r = garment->step(pose, 1 / 60.f);
  ASSERT_TRUE(r.ok());
  EXPECT_FALSE(r.has(kWarnUnstableReset));
  const GarmentAsset& a = *scene->asset;
  for (const std::vector<Spring>* springs : {&a.network.structural, &a.network.shear})
    for (const Spring& s : *springs) {
      const Real l = (garment->positions()[a.network.particle_vertex[s.a]] - garment->positions()[a.network.particle_vertex[s.b]]).norm();
      EXPECT_LT(l, 1.5f * s.rest_length);
    }
  EXPECT_GT(garment->positions()[0].x(), 99.0f);
}

TEST(InertiaScale, ZeroCarriesTheClothWithTheCharacter) {
  // A cloth pinned to the character (frame 0); the character's world placement jumps 5 cm in one
  // frame. With inertia 0 the free cloth moves with it; with 1 its far corner lags behind.
  const int n = 8;
  const TriangleMesh m = scenes::make_grid(n, n, Vec3(-0.25f, 1, 0), Vec3(0.5f, 0, 0), Vec3(0, -0.5f, 0));
  std::vector<Pin> pins;
  for (int c = 0; c < n; ++c) pins.push_back(Pin{static_cast<std::uint32_t>(c), 0});
  BuildSettings b;
  b.springs.total_mass = 0.2f;
  const auto asset = build_cloth(m, pins, b).value();
  const std::size_t corner = static_cast<std::size_t>(n * n - 1);
  for (Real inertia : {0.0f, 1.0f}) {
    GarmentSettings s;
    s.inertia_scale = inertia;
    auto garment = Garment::create(asset, s);
    Pose pose;
    pose.joints.assign(1, Transform::Identity());
    for (int f = 0; f < 120; ++f) ASSERT_TRUE(garment->step(pose, 1 / 60.f).ok());
    const Vec3 before = garment->positions()[corner];
    pose.world = Transform(Eigen::Translation<Real, 3>(0.05f, 0, 0));
    ASSERT_TRUE(garment->step(pose, 1 / 60.f).ok());
    const Real moved = garment->positions()[corner].x() - before.x();
    if (inertia == 0) {
      EXPECT_NEAR(moved, 0.05f, 0.005f);
    } else {
      EXPECT_LT(moved, 0.02f);
    }
  }
}
