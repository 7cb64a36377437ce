// SPDX-License-Identifier: MIT
//
// Saved states: a restored Garment continues bit for bit as the one that saved it; switching
// integrator mid-run equals a fresh instance of the new integrator restored from the state saved
// at the switch (solver data such as fast mass-spring's held contact depths is not state);
// bad state data is refused with a reason and leaves the garment untouched.
#include <gtest/gtest.h>

#include <vector>

#include "clothsim/clothsim.h"
#include "scenes.h"

using namespace clothsim;

namespace {

const Integrator kAll[] = {Integrator::kExplicitEuler, Integrator::kSymplecticEuler, Integrator::kVerlet,
                           Integrator::kXpbd,          Integrator::kImplicitEuler,   Integrator::kFastMassSpring};

bool is_explicit(Integrator i) {
  return i == Integrator::kExplicitEuler || i == Integrator::kSymplecticEuler || i == Integrator::kVerlet;
}

// s3-legs: contacts with both legs from the first frames. The explicit integrators run near
// their stable step (70 substeps), the others at a game's settings.
GarmentSettings settings_for(const scenes::Scene& scene, Integrator i) {
  GarmentSettings s = scene.settings;
  s.integrator = i;
  s.substeps = is_explicit(i) ? 70 : 2;
  set_iterations(s, i == Integrator::kImplicitEuler ? 10 : (i == Integrator::kFastMassSpring ? 3 : 2));
  return s;
}

void run(const scenes::Scene& scene, Garment& g, int first_frame, int frames) {
  Pose pose;
  for (int f = first_frame; f < first_frame + frames; ++f) {
    scene.pose_at(double(f + 1) / scene.fps, pose);
    ASSERT_TRUE(g.step(pose, 1 / scene.fps).ok());
  }
}

scenes::Scene legs() {
  Result<scenes::Scene> scene = scenes::make_scene("s3-legs");
  EXPECT_TRUE(scene.ok()) << scene.message();
  return std::move(scene.value());
}

}  // namespace

TEST(State, ARestoredGarmentContinuesBitForBitForEveryIntegrator) {
  const scenes::Scene scene = legs();
  for (Integrator i : kAll) {
    Result<Garment> a = Garment::create(scene.asset, settings_for(scene, i));
    ASSERT_TRUE(a.ok());
    run(scene, *a, 0, 15);
    std::vector<std::uint8_t> saved;
    ASSERT_TRUE(a->save_state(saved).ok());
    run(scene, *a, 15, 10);
    const std::uint64_t continued = hash_positions(a->positions());

    Result<Garment> b = Garment::create(scene.asset, settings_for(scene, i));
    ASSERT_TRUE(b.ok());
    ASSERT_TRUE(b->restore_state(saved).ok());
    run(scene, *b, 15, 10);
    EXPECT_EQ(hash_positions(b->positions()), continued) << to_string(i) << ": a fresh garment";

    ASSERT_TRUE(a->restore_state(saved).ok());  // rollback of the same garment
    run(scene, *a, 15, 10);
    EXPECT_EQ(hash_positions(a->positions()), continued) << to_string(i) << ": rolled back";
    EXPECT_EQ(hash_positions(a->velocities()), hash_positions(b->velocities())) << to_string(i);
  }
}

TEST(State, SwitchingIntegratorMidRunEqualsAFreshInstanceRestoredAtTheSwitch) {
  const scenes::Scene scene = legs();
  for (Integrator from : kAll)
    for (Integrator to : kAll) {
      if (from == to) continue;
      Result<Garment> a = Garment::create(scene.asset, settings_for(scene, from));
      ASSERT_TRUE(a.ok());
      run(scene, *a, 0, 12);
      std::vector<std::uint8_t> saved;
      ASSERT_TRUE(a->save_state(saved).ok());
      ASSERT_TRUE(a->set_settings(settings_for(scene, to)).ok());
      run(scene, *a, 12, 8);

      Result<Garment> b = Garment::create(scene.asset, settings_for(scene, to));
      ASSERT_TRUE(b.ok());
      ASSERT_TRUE(b->restore_state(saved).ok());
      run(scene, *b, 12, 8);
      EXPECT_EQ(hash_positions(a->positions()), hash_positions(b->positions()))
          << to_string(from) << " -> " << to_string(to);
    }
}

TEST(State, BadStateDataIsRefusedAndLeavesTheGarmentUntouched) {
  const scenes::Scene scene = legs();
  Result<Garment> g = Garment::create(scene.asset, scene.settings);
  ASSERT_TRUE(g.ok());
  run(scene, *g, 0, 5);
  std::vector<std::uint8_t> saved;
  ASSERT_TRUE(g->save_state(saved).ok());
  const std::uint64_t before = hash_positions(g->positions());

  std::vector<std::uint8_t> truncated(saved.begin(), saved.begin() + static_cast<long>(saved.size() / 2));
  Status s = g->restore_state(truncated);
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message().find("corrupt or truncated"), std::string::npos) << s.message();

  std::vector<std::uint8_t> flipped = saved;
  flipped[flipped.size() / 2] ^= 0x10;
  s = g->restore_state(flipped);
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message().find("checksum"), std::string::npos) << s.message();

  std::vector<std::uint8_t> other_version = saved;
  other_version[4] = 99;  // the format version follows the 4-byte magic
  s = g->restore_state(other_version);
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message().find("version"), std::string::npos) << s.message();

  EXPECT_FALSE(g->restore_state(Span<const std::uint8_t>()).ok());

  Result<scenes::Scene> flag = scenes::make_scene("s1-flag-32");
  ASSERT_TRUE(flag.ok());
  Result<Garment> other = Garment::create(flag->asset, flag->settings);
  ASSERT_TRUE(other.ok());
  s = other->restore_state(saved);
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message().find("another asset"), std::string::npos) << s.message();

  EXPECT_EQ(hash_positions(g->positions()), before);
}
