// SPDX-License-Identifier: MIT
//
// Golden determinism hashes: every scene × integrator (and a few variants that reach other paths:
// wind, dual-quaternion skinning with inertia scaling, the edge pass) stepped a fixed number of
// frames on the scalar kernels, its final positions hashed and compared with the hash recorded in
// tests/golden/<scene>.txt. A refactor that changes no physics leaves every hash as it is; a
// change of physics on purpose re-records them (tests/golden/README.md) and says why.
//
// The SIMD kernels are then run on the same configuration and must give the same bits.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "clothsim/clothsim.h"
#include "scenes.h"

using namespace clothsim;

namespace {

constexpr int kFrames = 60;
// Explicit integrators run hundreds of substeps a frame (and the character's diverge and are reset
// at the capped count): fewer frames keep the suite short.
constexpr int kExplicitFrames = 20;

struct Config {
  std::string label;  // integrator name, plus a variant suffix
  GarmentSettings settings;
  int frames = kFrames;
};

// The stable substep count of an explicit integrator at this frame time, as the bench finds it,
// capped lower than the bench's 400 to keep the suite short (the 64² flag needs more than 100:
// its explicit rows diverge and are reset, which is deterministic too).
int stable_substeps(const GarmentAsset& asset, Real dt) {
  const Real stable = explicit_stable_step(asset.network);
  const int needed = std::isfinite(stable) ? static_cast<int>(std::ceil(dt / (Real(0.9) * stable))) : 1;
  return std::clamp(needed, 1, 100);
}

std::vector<Config> configs_for(const scenes::Scene& scene) {
  std::vector<Config> out;
  const auto with = [&](Integrator i, int substeps, int iterations) {
    GarmentSettings s = scene.settings;
    s.integrator = i;
    s.substeps = substeps;
    set_iterations(s, iterations);
    return s;
  };
  const int stable = stable_substeps(*scene.asset, 1 / scene.fps);
  out.push_back({"xpbd", with(Integrator::kXpbd, scene.settings.substeps, scene.settings.xpbd.passes)});
  out.push_back({"xpbd-2x4", with(Integrator::kXpbd, 2, 4)});
  out.push_back({"implicit-euler", with(Integrator::kImplicitEuler, 1, 10)});
  out.push_back({"fast-mass-spring", with(Integrator::kFastMassSpring, 1, 5)});
  out.push_back({"verlet", with(Integrator::kVerlet, stable, 1), kExplicitFrames});
  out.push_back({"symplectic-euler", with(Integrator::kSymplecticEuler, stable, 1), kExplicitFrames});
  out.push_back({"explicit-euler", with(Integrator::kExplicitEuler, std::max(1, stable / 4), 1), kExplicitFrames});
  if (scene.name == "character") {
    GarmentSettings wind = scene.settings;
    wind.wind.velocity = Vec3(3, 0, 0);
    wind.wind.gust_amplitude = 0.3f;
    wind.wind.turbulence = 0.2f;
    out.push_back({"xpbd-wind", wind});
    GarmentSettings dqs = scene.settings;
    dqs.skinning = SkinningMethod::kDualQuaternion;
    dqs.inertia_scale = 0.5f;
    out.push_back({"xpbd-dqs-inertia", dqs});
  }
  if (scene.name == "s2-drape" || scene.name == "s3-legs") {
    GarmentSettings edges = with(Integrator::kXpbd, 1, 1);
    edges.collision.edges = true;
    out.push_back({"xpbd-1x1-edges", edges});
  }
  return out;
}

std::uint64_t run_hash(const scenes::Scene& scene, const GarmentSettings& settings, int frames) {
  Result<Garment> g = Garment::create(scene.asset, settings);
  EXPECT_TRUE(g.ok()) << g.message();
  if (!g) return 0;
  Pose pose;
  for (int f = 0; f < frames; ++f) {
    scene.pose_at(double(f + 1) / scene.fps, pose);
    EXPECT_TRUE(g->step(pose, 1 / scene.fps).ok());
  }
  return hash_positions(g->positions());
}

std::string hex(std::uint64_t h) {
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

std::string golden_path(const std::string& scene) { return std::string(CLOTHSIM_GOLDEN_DIR) + "/" + scene + ".txt"; }

// label → hash, from lines "label hash" (# starts a comment).
std::map<std::string, std::string> read_golden(const std::string& path) {
  std::map<std::string, std::string> out;
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ss(line);
    std::string label, hash;
    if (ss >> label >> hash) out[label] = hash;
  }
  return out;
}

// Runs every configuration of one scene on the scalar kernels, then the SIMD ones; with
// CLOTHSIM_RECORD_GOLDEN set, writes the scalar hashes instead of checking them.
void check_scene(const std::string& name) {
  Result<scenes::Scene> scene = scenes::make_scene(name);
  ASSERT_TRUE(scene.ok()) << scene.message();
  const bool record = std::getenv("CLOTHSIM_RECORD_GOLDEN") != nullptr;
  const std::map<std::string, std::string> golden = read_golden(golden_path(name));
  std::ostringstream recorded;
  recorded << "# " << name << ": final-position hash after " << kFrames << " frames (explicit integrators "
           << kExplicitFrames << "), scalar kernels (tests/golden/README.md)\n";
  for (const Config& c : configs_for(scene.value())) {
    GarmentSettings scalar = c.settings;
    scalar.kernels = KernelPath::kScalar;
    const std::string h = hex(run_hash(scene.value(), scalar, c.frames));
    recorded << c.label << " " << h << "\n";
    if (!record) {
      const auto it = golden.find(c.label);
      ASSERT_NE(it, golden.end()) << name << " " << c.label << ": no recorded hash (got " << h << ")";
      EXPECT_EQ(h, it->second) << name << " " << c.label << ": the physics changed (re-record if on purpose)";
    }
    if (c.settings.integrator != Integrator::kXpbd) continue;  // the only integrator with SIMD kernels
    GarmentSettings simd = c.settings;
    simd.kernels = KernelPath::kAuto;
    EXPECT_EQ(hex(run_hash(scene.value(), simd, c.frames)), h) << name << " " << c.label << ": the SIMD kernels' bits differ";
  }
  if (record) {
    std::ofstream out(golden_path(name));
    ASSERT_TRUE(out) << "cannot write " << golden_path(name);
    out << recorded.str();
  }
}

}  // namespace

TEST(Golden, CharacterHashesMatchTheRecordedOnes) { check_scene("character"); }
TEST(Golden, Flag32HashesMatchTheRecordedOnes) { check_scene("s1-flag-32"); }
TEST(Golden, Flag64HashesMatchTheRecordedOnes) { check_scene("s1-flag-64"); }
TEST(Golden, DrapeHashesMatchTheRecordedOnes) { check_scene("s2-drape"); }
TEST(Golden, LegsHashesMatchTheRecordedOnes) { check_scene("s3-legs"); }
