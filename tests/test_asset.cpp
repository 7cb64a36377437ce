// SPDX-License-Identifier: MIT
//
// Saved assets: save_asset → load_asset steps every scene bit-identically (with the saved
// cooked parts, XPBD's colour order and fast mass-spring's permutation), in memory and through
// streams; other versions, corrupt and truncated files are told apart; a hostile file (right
// checksum, wrong content) is refused, and loading never holds more than about 4× its size.
#include <gtest/gtest.h>

#include <malloc.h>

#include <atomic>
#include <cstdlib>
#include <new>
#include <sstream>

#include "clothsim/clothsim.h"
#include "scenes.h"
#include "serialize.h"
#include "simulation_asset.h"

#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
#endif

namespace {
// Live bytes from the global operator new, and their peak since the last reset (malloc's own
// size of each block, so that a delete subtracts what its new added).
std::atomic<long> g_live{0}, g_peak{0};
void reset_peak() { g_peak = g_live.load(); }
long peak_growth(long before) { return g_peak.load() - before; }
}  // namespace

void* operator new(std::size_t size) {
  void* p = std::malloc(size == 0 ? 1 : size);
  if (p == nullptr) throw std::bad_alloc();
  const long live = g_live.fetch_add(static_cast<long>(malloc_usable_size(p))) + static_cast<long>(malloc_usable_size(p));
  for (long peak = g_peak.load(); live > peak && !g_peak.compare_exchange_weak(peak, live);) {
  }
  return p;
}
void* operator new[](std::size_t size) { return operator new(size); }
// std::stable_sort's buffer comes from the nothrow form: replaced too, so that every block the
// replaced delete frees came from the replaced new (ASan checks that they match).
void* operator new(std::size_t size, const std::nothrow_t&) noexcept {
  try {
    return operator new(size);
  } catch (...) {
    return nullptr;
  }
}
void* operator new[](std::size_t size, const std::nothrow_t& tag) noexcept { return operator new(size, tag); }
void operator delete(void* p) noexcept {
  if (p != nullptr) g_live.fetch_sub(static_cast<long>(malloc_usable_size(p)));
  std::free(p);
}
void operator delete[](void* p) noexcept { operator delete(p); }
void operator delete(void* p, std::size_t) noexcept { operator delete(p); }
void operator delete[](void* p, std::size_t) noexcept { operator delete(p); }
void operator delete(void* p, const std::nothrow_t&) noexcept { operator delete(p); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { operator delete(p); }

using namespace clothsim;

namespace {

std::uint64_t run(const std::shared_ptr<const GarmentAsset>& asset, const scenes::Scene& scene, GarmentSettings s, int frames) {
  Result<Garment> g = Garment::create(asset, s);
  EXPECT_TRUE(g.ok()) << g.message();
  if (!g) return 0;
  Pose pose;
  for (int f = 0; f < frames; ++f) {
    scene.pose_at(double(f + 1) / scene.fps, pose);
    EXPECT_TRUE(g->step(pose, 1 / scene.fps).ok());
  }
  return hash_positions(g->positions());
}

std::vector<std::uint8_t> saved(const GarmentAsset& asset) {
  std::vector<std::uint8_t> bytes;
  const Status s = save_asset(asset, bytes);
  EXPECT_TRUE(s.ok()) << s.message();
  return bytes;
}

// The container's trailer is a checksum of everything before it: recomputed after an edit, the
// edit reaches the parser and the validation.
void fix_checksum(std::vector<std::uint8_t>& bytes) {
  const std::uint64_t h = detail::checksum(bytes.data(), bytes.size() - 8);
  for (int i = 0; i < 8; ++i) bytes[bytes.size() - 8 + std::size_t(i)] = static_cast<std::uint8_t>(h >> (8 * i));
}

}  // namespace

TEST(Asset, SavedAndLoadedEverySceneStepsBitIdentically) {
  for (const std::string& name : scenes::scene_names()) {
    if (name == "s1-flag-128") continue;  // the same code as the 32² and 64² flags, and slow here
    SCOPED_TRACE(name);
    Result<scenes::Scene> scene = scenes::make_scene(name);
    ASSERT_TRUE(scene.ok());
    const std::vector<std::uint8_t> bytes = saved(*scene->asset);
    Result<std::shared_ptr<const GarmentAsset>> loaded = load_asset(bytes);
    ASSERT_TRUE(loaded.ok()) << loaded.message();
    EXPECT_TRUE(loaded.value()->cooked->xpbd_part.has());  // the saved order, not re-cooked
    EXPECT_EQ(loaded.value()->cooked->saved_fast_mass_spring_permutation.size(), std::size_t(scene->asset->network.dynamic_count));
    EXPECT_EQ(saved(*loaded.value()), bytes);  // the same bytes again
    for (Integrator i : {Integrator::kXpbd, Integrator::kFastMassSpring}) {
      GarmentSettings s = scene->settings;
      s.integrator = i;
      s.self_collision.edges = false;  // s4-pile's edge test triples its time here (the point test reads the same saved triangles)
      EXPECT_EQ(run(loaded.value(), scene.value(), s, 30), run(scene->asset, scene.value(), s, 30)) << to_string(i);
    }
  }
}

TEST(Asset, StreamsCarryTheSameBytes) {
  Result<scenes::Scene> scene = scenes::make_scene("s3-legs");
  ASSERT_TRUE(scene.ok());
  std::stringstream stream;
  ASSERT_TRUE(save_asset(*scene->asset, stream).ok());
  Result<std::shared_ptr<const GarmentAsset>> loaded = load_asset(stream);
  ASSERT_TRUE(loaded.ok()) << loaded.message();
  EXPECT_EQ(saved(*loaded.value()), saved(*scene->asset));
}

// A layout in parts (threads project them at once) is saved and loaded whole: the loaded asset
// gives the same bits.
TEST(Asset, PartsOfTheXpbdPassRoundTrip) {
  scenes::SceneOverrides parts;
  parts.solver_parts = 4;
  Result<scenes::Scene> scene = scenes::make_scene("s1-flag-128", parts);
  ASSERT_TRUE(scene.ok());
  const std::vector<std::uint8_t> bytes = saved(*scene->asset);
  Result<std::shared_ptr<const GarmentAsset>> loaded = load_asset(bytes);
  ASSERT_TRUE(loaded.ok()) << loaded.message();
  EXPECT_EQ(saved(*loaded.value()), bytes);
  EXPECT_EQ(loaded.value()->network.solver_parts, 4u);
  const auto run = [&](std::shared_ptr<const GarmentAsset> asset) {
    Garment g = Garment::create(std::move(asset), scene->settings).value();
    Pose pose;
    for (int f = 0; f < 3; ++f) EXPECT_TRUE(g.step(pose, Real(1) / 60).ok());
    return hash_positions(g.positions());
  };
  EXPECT_EQ(run(loaded.value()), run(scene->asset));
}

// XPBD's runs, as the wide kernels trust them: no two constraints of an independent run share a
// particle; as few as the pass's order allows (a stretch of independent runs is as long as its
// longest chain of constraints that share particles, in the layout's own order); and almost
// every constraint in a run's multiple of four (the wide kernels need no one-by-one tail), in one
// part and in four.
TEST(Asset, XpbdRunsAreIndependentFewAndMultiplesOfFour) {
  for (const auto& [name, parts] : {std::pair<std::string, int>{"s1-flag-32", 1}, {"character", 1}, {"s1-flag-128", 4}}) {
    SCOPED_TRACE(name);
    scenes::SceneOverrides o;
    o.solver_parts = parts;
    Result<scenes::Scene> scene = scenes::make_scene(name, o);
    ASSERT_TRUE(scene.ok());
    const SpringNetwork& net = scene->asset->network;
    const detail::XpbdLayout& layout = scene->asset->cooked->xpbd(net);
    ASSERT_EQ(layout.part_count(), std::size_t(parts));
    std::vector<std::size_t> run_of(net.particle_count(), ~std::size_t(0));  // the last run that touched each particle
    std::vector<std::size_t> chain(net.particle_count(), 0);                  // per particle: the longest chain ending there
    std::size_t in_fours = 0, stretch_runs = 0, longest = 0;
    const std::size_t runs = layout.run_begin.size() - 1;
    for (std::size_t r = 0; r <= runs; ++r) {
      const bool stretch_ends = r == runs || layout.run_kind[r] == detail::kPinnedRun ||
                                std::find(layout.part_run_begin.begin(), layout.part_run_begin.end(), r) != layout.part_run_begin.end();
      if (stretch_ends) {
        EXPECT_EQ(stretch_runs, longest) << "the stretch before run " << r;
        stretch_runs = longest = 0;
        std::fill(chain.begin(), chain.end(), 0);
      }
      if (r == runs || layout.run_kind[r] != detail::kIndependentRun) continue;
      ++stretch_runs;
      in_fours += (layout.run_begin[r + 1] - layout.run_begin[r]) / 4 * 4;
      for (std::uint32_t i = layout.run_begin[r]; i < layout.run_begin[r + 1]; ++i) {
        const detail::DistanceConstraint& c = layout.constraints[i];
        ASSERT_TRUE(run_of[c.a] != r && run_of[c.b] != r) << "run " << r;
        run_of[c.a] = run_of[c.b] = r;
        chain[c.a] = chain[c.b] = std::max(chain[c.a], chain[c.b]) + 1;
        longest = std::max(longest, chain[c.a]);
      }
    }
    EXPECT_GT(double(in_fours), 0.98 * double(layout.constraints.size()));
  }
}

TEST(Asset, OtherVersionsCorruptAndTruncatedFilesAreToldApart) {
  Result<scenes::Scene> scene = scenes::make_scene("s2-drape");
  ASSERT_TRUE(scene.ok());
  const std::vector<std::uint8_t> bytes = saved(*scene->asset);
  const auto message = [](const std::vector<std::uint8_t>& b) { return load_asset(b).message(); };

  std::vector<std::uint8_t> other_version = bytes;
  other_version[4] = 1;  // the version follows the 4-byte magic (1: before the XPBD parts)
  EXPECT_NE(message(other_version).find("re-cook"), std::string::npos) << message(other_version);
  EXPECT_EQ(load_asset(other_version).error().code, ErrorCode::kUnsupported);

  std::vector<std::uint8_t> flipped = bytes;
  flipped[bytes.size() / 3] ^= 0x40;
  EXPECT_NE(message(flipped).find("corrupt or truncated"), std::string::npos) << message(flipped);
  const std::vector<std::uint8_t> truncated(bytes.begin(), bytes.begin() + static_cast<long>(bytes.size() - 100));
  EXPECT_NE(message(truncated).find("corrupt or truncated"), std::string::npos) << message(truncated);
  EXPECT_NE(message({}).find("truncated"), std::string::npos);
  std::vector<std::uint8_t> state;
  Result<Garment> g = Garment::create(scene->asset);
  ASSERT_TRUE(g.ok());
  EXPECT_FALSE(g->save_state(state).ok());  // nothing of its own before a step or reset
  ASSERT_TRUE(g->reset(Pose{}).ok());
  ASSERT_TRUE(g->save_state(state).ok());
  EXPECT_NE(message(state).find("not a clothsim garment asset"), std::string::npos) << message(state);
}

TEST(Asset, AHostileFileWithARightChecksumIsRefusedBeforeItAllocatesMuch) {
  Result<scenes::Scene> scene = scenes::make_scene("s3-legs");
  ASSERT_TRUE(scene.ok());
  const std::vector<std::uint8_t> bytes = saved(*scene->asset);
  // The first array of the first section (the mesh's positions): its count, 8 + 12 bytes in.
  std::vector<std::uint8_t> huge = bytes;
  for (int i = 0; i < 4; ++i) huge[20 + std::size_t(i)] = 0xff;
  fix_checksum(huge);
  long before = g_live.load();
  reset_peak();
  const Result<std::shared_ptr<const GarmentAsset>> refused = load_asset(huge);
  EXPECT_FALSE(refused.ok());
  EXPECT_NE(refused.message().find("corrupt"), std::string::npos) << refused.message();
  EXPECT_LT(peak_growth(before), long(huge.size()));  // refused before any array was made

  // Every byte of the payload changed in turn (checksum fixed): an error or an asset that passes
  // validation, and never more than ~4× the file's size allocated.
  std::size_t refused_count = 0;
  for (std::size_t at = 8; at + 12 < bytes.size(); at += 397) {
    std::vector<std::uint8_t> edited = bytes;
    edited[at] ^= 0xa5;
    fix_checksum(edited);
    before = g_live.load();
    reset_peak();
    const Result<std::shared_ptr<const GarmentAsset>> r = load_asset(edited);
    EXPECT_LT(peak_growth(before), long(4 * edited.size() + 65536)) << "byte " << at;
    if (!r) {
      ++refused_count;
      continue;
    }
    EXPECT_TRUE(validate_asset(*r.value()).ok());
    Result<Garment> g = Garment::create(r.value());
    if (g)
      for (int f = 0; f < 3; ++f) (void)g->step(Pose{{Transform::Identity(), Transform::Identity(), Transform::Identity()}}, 1 / 60.f);
  }
  EXPECT_GT(refused_count, 0u);
}

TEST(Asset, CookAssetRefusesAnInconsistentAssetWithAReason) {
  Result<scenes::Scene> scene = scenes::make_scene("s1-flag-32");
  ASSERT_TRUE(scene.ok());
  GarmentAsset edited = *scene->asset;
  edited.network.structural[3].b = 1u << 30;
  const Status s = cook_asset(edited);
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message().find("spring"), std::string::npos) << s.message();
  // An edited copy keeps the old cooked part until re-cooked: create() notices the sizes.
  GarmentAsset grown = *scene->asset;
  ColliderProxy sphere;
  sphere.shape = ColliderShape::sphere(0.1f);
  grown.proxies.push_back(sphere);
  auto shared = std::make_shared<GarmentAsset>(grown);
  EXPECT_NE(Garment::create(shared).message().find("cook_asset"), std::string::npos);
  ASSERT_TRUE(cook_asset(*shared).ok());
  EXPECT_TRUE(Garment::create(shared).ok());
  // Uncooked, an asset is validated by create() itself; a dihedral rest angle of 1e30 (finite,
  // but no wrap brings it back) once hung a step (fuzz_asset).
  auto uncooked = std::make_shared<GarmentAsset>(*scene->asset);
  uncooked->cooked = nullptr;
  uncooked->network.dihedral.push_back(DihedralBend{0, 1, 32, 33, 1e30f, 1});
  const Result<Garment> hostile = Garment::create(uncooked);
  EXPECT_FALSE(hostile.ok());
  EXPECT_NE(hostile.message().find("rest angle"), std::string::npos) << hostile.message();
}
