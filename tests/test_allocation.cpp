// SPDX-License-Identifier: MIT
//
// step() allocates nothing after its first two steps, for every integrator and with the
// closed-form collision path (a counting global operator new).
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>
#include <thread>

#include "clothsim/clothsim.h"
#include "scenes.h"
#ifdef CLOTHSIM_HAVE_TBB
#include "clothsim/tbb_job_system.h"
#endif

// GCC at -O1 with sanitizers inlines our delete into gtest's `new TestClass` and cannot see that
// our new is malloc: a false -Wmismatched-new-delete. Every new here is malloc, every delete free.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
#endif

namespace {
std::atomic<long> g_allocations{0};
std::atomic<bool> g_counting{false};
}  // namespace

void* operator new(std::size_t size) {
  if (g_counting.load(std::memory_order_relaxed)) g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t size) { return operator new(size); }
void* operator new(std::size_t size, std::align_val_t align) {
  if (g_counting.load(std::memory_order_relaxed)) g_allocations.fetch_add(1, std::memory_order_relaxed);
  const std::size_t a = static_cast<std::size_t>(align);
  if (void* p = std::aligned_alloc(a, (size + a - 1) / a * a)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t size, std::align_val_t align) { return operator new(size, align); }
// The nothrow forms (std::stable_sort's buffer uses them) must count and pair with our delete too.
void* operator new(std::size_t size, const std::nothrow_t&) noexcept {
  try {
    return operator new(size);
  } catch (...) {
    return nullptr;
  }
}
void* operator new[](std::size_t size, const std::nothrow_t& tag) noexcept { return operator new(size, tag); }
void operator delete(void* p, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }

// malloc too, for allocators that do not go through operator new (TBB's): glibc's own entry
// points under a counting malloc/calloc/realloc of this executable. Not under the sanitizers,
// which replace malloc themselves.
#if defined(CLOTHSIM_HAVE_TBB) && !defined(__SANITIZE_ADDRESS__) && !defined(__SANITIZE_THREAD__)
#define CLOTHSIM_COUNT_MALLOC 1
namespace {
std::atomic<long> g_mallocs{0};
std::atomic<bool> g_counting_mallocs{false};
}  // namespace
extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void* malloc(std::size_t size) noexcept {
  if (g_counting_mallocs.load(std::memory_order_relaxed)) g_mallocs.fetch_add(1, std::memory_order_relaxed);
  return __libc_malloc(size);
}
void* calloc(std::size_t n, std::size_t size) noexcept {
  if (g_counting_mallocs.load(std::memory_order_relaxed)) g_mallocs.fetch_add(1, std::memory_order_relaxed);
  return __libc_calloc(n, size);
}
void* realloc(void* p, std::size_t size) noexcept {
  if (g_counting_mallocs.load(std::memory_order_relaxed)) g_mallocs.fetch_add(1, std::memory_order_relaxed);
  return __libc_realloc(p, size);
}
}
#endif

using namespace clothsim;

namespace {

// How frame times vary between steps: fixed at the scene's, alternating 1/60 ↔ 1/50 s (a game
// whose frame rate wobbles), or drawn in [1/90, 1/30] s from a fixed seed.
enum class FrameTimes { kFixed, kAlternating, kRandom };

Real frame_time(FrameTimes kind, int frame, Real fixed, std::uint32_t& seed) {
  switch (kind) {
    case FrameTimes::kFixed: return fixed;
    case FrameTimes::kAlternating: return frame % 2 == 0 ? Real(1.0 / 60.0) : Real(1.0 / 50.0);
    case FrameTimes::kRandom:
      seed = seed * 1664525u + 1013904223u;  // LCG
      return Real(1.0 / 90.0) + Real(seed >> 8) / Real(1 << 24) * Real(1.0 / 30.0 - 1.0 / 90.0);
  }
  return fixed;
}

long allocations_in_steps(const std::string& scene_name, Integrator integrator, int frames,
                          FrameTimes times = FrameTimes::kFixed, void (*edit)(GarmentSettings&) = nullptr) {
  auto scene = scenes::make_scene(scene_name);
  EXPECT_TRUE(scene.ok()) << scene.message();
  GarmentSettings s = scene->settings;
  s.integrator = integrator;
  if (edit) edit(s);
  set_iterations(s, integrator == Integrator::kImplicitEuler ? 10 : 2);
  auto g = Garment::create(scene->asset, s);
  EXPECT_TRUE(g.ok()) << g.message();
  Pose pose;
  std::uint32_t seed = 7;
  double t = 0;
  for (int f = 0; f < 2; ++f) {
    const Real dt = frame_time(times, f, 1 / scene->fps, seed);
    t += dt;
    scene->pose_at(t, pose);
    EXPECT_TRUE(g->step(pose, dt).ok());
  }
  long counted = 0;
  for (int f = 2; f < frames; ++f) {
    const Real dt = frame_time(times, f, 1 / scene->fps, seed);
    t += dt;
    scene->pose_at(t, pose);  // sized already: does not allocate
    g_allocations = 0;
    g_counting = true;
    const StepResult r = g->step(pose, dt);
    g_counting = false;
    counted += g_allocations.load();
    EXPECT_TRUE(r.ok());
  }
  return counted;
}

const Integrator kAll[] = {Integrator::kExplicitEuler, Integrator::kSymplecticEuler, Integrator::kVerlet,
                           Integrator::kXpbd,          Integrator::kImplicitEuler,   Integrator::kFastMassSpring};

}  // namespace

TEST(Allocation, StepAllocatesNothingAfterTwoStepsForEveryIntegrator) {
  for (Integrator i : kAll) EXPECT_EQ(allocations_in_steps("s1-flag-32", i, 20), 0) << to_string(i);
}

// A new substep length refactors what depends on it (fast mass-spring's matrix, XPBD's
// compliance terms) in place: varying frame times allocate nothing either, with contacts.
TEST(Allocation, AlternatingAndRandomFrameTimesAllocateNothingForEveryIntegrator) {
  for (const char* scene : {"s1-flag-32", "s3-legs"})
    for (FrameTimes times : {FrameTimes::kAlternating, FrameTimes::kRandom})
      for (Integrator i : kAll)
        EXPECT_EQ(allocations_in_steps(scene, i, 12, times), 0)
            << scene << " " << to_string(i) << (times == FrameTimes::kRandom ? " random dt" : " alternating dt");
}

TEST(Allocation, ClosedFormCollisionPathAllocatesNothing) {
  EXPECT_EQ(allocations_in_steps("s3-legs", Integrator::kXpbd, 40), 0);
  EXPECT_EQ(allocations_in_steps("s2-drape", Integrator::kXpbd, 40), 0);
  EXPECT_EQ(allocations_in_steps("character", Integrator::kXpbd, 40), 0);
  // The edge pass: its filter's lists are sized at create() (the drape's clusters run the plain pass).
  for (const char* scene : {"character", "s2-drape", "s3-legs"})
    EXPECT_EQ(allocations_in_steps(scene, Integrator::kXpbd, 40, FrameTimes::kFixed,
                                   [](GarmentSettings& s) { s.collision.edges = true; }),
              0)
        << scene << " with edges";
}

// The self-collision tree is built and its pair lists sized when it is turned on; a pile too
// dense for the lists is resolved in batches, never by growing them.
TEST(Allocation, SelfCollisionAllocatesNothing) {
  EXPECT_EQ(allocations_in_steps("s4-pile", Integrator::kXpbd, 40), 0);
  EXPECT_EQ(allocations_in_steps("s4-pile", Integrator::kImplicitEuler, 20), 0);
  // The edge test's pairs are held and resolved in batches too; every 3rd substep, the paths'
  // starts are a buffer sized at create().
  EXPECT_EQ(allocations_in_steps("s4-pile", Integrator::kXpbd, 40, FrameTimes::kFixed,
                                 [](GarmentSettings& s) {
                                   s.self_collision.edges = true;
                                   s.self_collision.substep_interval = 3;
                                 }),
            0);
}

// The world colliders' lists are sized for the most colliders a garment has seen: a set that
// changes without growing past that (a collider removed, one moved) allocates nothing.
TEST(Allocation, WorldCollidersAllocateNothingUnlessTheSetGrows) {
  auto scene = scenes::make_scene("s1-flag-32");
  ASSERT_TRUE(scene.ok()) << scene.message();
  WorldColliders world;
  const auto box = world.add_shape(ColliderShape::box(Vec3(0.2f, 0.2f, 0.2f)), Transform(Eigen::Translation<Real, 3>(0.3f, 0.1f, 0.15f)));
  ASSERT_TRUE(box.ok()) << box.message();
  ASSERT_TRUE(world.add_height_field(HeightField{2, 2, 2, {0, 0, 0, 0}}, Transform(Eigen::Translation<Real, 3>(-1, -0.9f, -1))).ok());
  auto g = Garment::create(scene->asset, scene->settings);
  ASSERT_TRUE(g.ok()) << g.message();
  g->set_world_colliders(&world);
  Pose pose;
  long counted = 0;
  for (int f = 0; f < 60; ++f) {
    if (f == 30) {
      ASSERT_TRUE(world.set_placement(box.value(), Transform(Eigen::Translation<Real, 3>(0.2f, 0.1f, 0.15f))).ok());
    }
    if (f == 45) {
      ASSERT_TRUE(world.remove(box.value()).ok());
    }
    scene->pose_at(f / scene->fps, pose);
    g_allocations = 0;
    g_counting = f >= 2;
    const StepResult r = g->step(pose, 1 / scene->fps);
    g_counting = false;
    counted += g_allocations.load();
    EXPECT_TRUE(r.ok());
    if (f == 40) {
      EXPECT_GT(g->stats().world_contacts, 0u);
    }
  }
  EXPECT_EQ(counted, 0);
}

// The body's skin as the collider, and a cape over a tube: their trees, skinned positions and
// normals are sized when they are set.
TEST(Allocation, BodyColliderAndOutfitAllocateNothing) {
  auto scene = scenes::make_scene("character");
  ASSERT_TRUE(scene.ok()) << scene.message();
  const Body& body = *scene->body;
  Outfit outfit;
  for (const char* name : {"tube", "cape"}) {
    auto asset = build_garment(body, make_builtin_garment(body, name).value());
    ASSERT_TRUE(asset.ok()) << asset.message();
    ASSERT_TRUE(outfit.add(Garment::create(asset.value(), scene->settings).value()).ok());
  }
  ASSERT_TRUE(outfit.layer(0).set_body_collider(make_body_collider(body).value()).ok());
  Pose pose;
  long counted = 0;
  std::uint64_t contacts = 0;
  for (int f = 0; f < 40; ++f) {
    scene->pose_at((f + 1) / scene->fps, pose);
    g_allocations = 0;
    g_counting = f >= 2;
    const StepResult r = outfit.step(pose, 1 / scene->fps);
    g_counting = false;
    counted += g_allocations.load();
    EXPECT_TRUE(r.ok());
    contacts += outfit.layer(0).stats().body_contacts + outfit.layer(1).stats().layer_contacts;
  }
  EXPECT_GT(contacts, 0u);
  EXPECT_EQ(counted, 0);
}

// A level-of-detail switch (and the blend after it) allocates nothing once both levels have
// been stepped to, nor do the steps around it.
// The character scene, and its skirt as made and at half its vertices, both built on its body.
struct TwoSkirts {
  scenes::Scene scene;
  TriangleMesh skirt;
  std::shared_ptr<const GarmentAsset> fine, coarse;
};
TwoSkirts two_skirts() {
  TwoSkirts out{scenes::make_scene("character").value(), {}, nullptr, nullptr};
  const Body& body = *out.scene.body;
  out.skirt = make_builtin_garment(body, "skirt").value();
  SimplifySettings half;
  half.target_vertices = out.skirt.positions.size() / 2;
  out.fine = build_garment(body, out.skirt).value();
  out.coarse = build_garment(body, simplify_mesh(out.skirt, half).value()).value();
  return out;
}

TEST(Allocation, LevelOfDetailSwitchesAllocateNothing) {
  TwoSkirts two = two_skirts();
  const scenes::Scene* scene = &two.scene;
  LodSettings settings;
  settings.garment = scene->settings;
  GarmentLod lod = GarmentLod::create({two.fine, two.coarse}, two.skirt, settings).value();
  Pose pose;
  long counted = 0;
  for (int f = 0; f < 40; ++f) {
    scene->pose_at((f + 1) / scene->fps, pose);
    g_allocations = 0;
    g_counting = f >= 12;  // each level has stepped twice after its first switch
    const Status switched = f % 5 == 0 ? lod.set_level(1 - lod.level()) : Status{};
    const StepResult r = lod.step(pose, 1 / scene->fps);
    g_counting = false;
    counted += g_allocations.load();
    EXPECT_TRUE(switched);
    EXPECT_TRUE(r.ok());
  }
  EXPECT_EQ(counted, 0);
}

// A render mesh with learned detail and the push-out: features, offsets, the render mesh's own
// normals and the push-out's bounds go into arrays sized by create and set_detail.
TEST(Allocation, RenderMeshWithDetailUpdatesAllocateNothing) {
  TwoSkirts two = two_skirts();
  const scenes::Scene* scene = &two.scene;
  RenderDetailSettings learn;
  learn.frames = 2;
  learn.skip_frames = 0;
  const auto detail = train_render_detail(two.coarse, two.fine, scene->settings, scene->pose_at, learn);
  ASSERT_TRUE(detail.ok()) << detail.message();
  RenderMeshSettings keep_out;
  keep_out.keep_out_of_proxies = true;
  RenderMesh render = RenderMesh::create(two.coarse, two.skirt).value(), kept = RenderMesh::create(two.coarse, two.skirt, keep_out).value();
  ASSERT_TRUE(render.set_detail(detail.value()).ok());
  RenderMesh both = RenderMesh::create(two.coarse, two.skirt, keep_out).value();  // the push-out's bound with a detail
  ASSERT_TRUE(both.set_detail(detail.value()).ok());
  Garment g = Garment::create(two.coarse, scene->settings).value();
  Pose pose;
  long counted = 0;
  for (int f = 0; f < 8; ++f) {
    scene->pose_at((f + 1) / scene->fps, pose);
    EXPECT_TRUE(g.step(pose, 1 / scene->fps).ok());
    g_allocations = 0;
    g_counting = true;
    const Status updated = render.update(g), kept_out = kept.update(g), detailed_kept_out = both.update(g);
    g_counting = false;
    EXPECT_TRUE(kept_out);
    EXPECT_TRUE(detailed_kept_out);
    counted += g_allocations.load();
    EXPECT_TRUE(updated);
  }
  EXPECT_EQ(counted, 0);
}

// Their contact handling (implicit Euler's CG filter, fast mass-spring's held solve) fills
// lists sized at creation; the character touches its body from frame 6 on.
TEST(Allocation, ImplicitSolversWithContactsAllocateNothing) {
  EXPECT_EQ(allocations_in_steps("character", Integrator::kImplicitEuler, 40), 0);
  EXPECT_EQ(allocations_in_steps("character", Integrator::kFastMassSpring, 40), 0);
}

// Runs `work`; when `warm`, adds what it allocated (on any thread) to `counted`, and what it
// took from malloc to `*mallocs` where malloc is counted.
template <class F>
void counting_allocations(bool warm, long& counted, long* mallocs, const F& work) {
  g_allocations = 0;
  g_counting = warm;
#ifdef CLOTHSIM_COUNT_MALLOC
  g_mallocs = 0;
  g_counting_mallocs = warm;
#endif
  work();
  g_counting = false;
#ifdef CLOTHSIM_COUNT_MALLOC
  g_counting_mallocs = false;
  if (warm) *mallocs += g_mallocs.load();
#else
  (void)mallocs;
#endif
  if (warm) counted += g_allocations.load();
}

// A crowd stepped on a job system: after it exists and the stepper has seen the crowd, neither
// the calling thread nor the workers allocate (operator new, and malloc where counted).
static long crowd_allocations(JobSystem& jobs, long* mallocs) {
  auto scene = scenes::make_scene("character");
  if (!scene) return -1;
  std::vector<Garment> garments;
  for (int i = 0; i < 4; ++i) {
    auto g = Garment::create(scene->asset, scene->settings);
    if (!g) return -1;
    garments.push_back(std::move(g.value()));
  }
  std::vector<Pose> poses(garments.size());
  std::vector<CrowdMember> members(garments.size());
  CrowdStepper stepper;
  long counted = 0;
  *mallocs = 0;
  for (int f = 0; f < 12; ++f) {
    for (std::size_t i = 0; i < garments.size(); ++i) {
      scene->pose_at(double(f) / 60 + 0.25 * double(i), poses[i]);
      members[i] = CrowdMember{&garments[i], &poses[i], Real(1) / 60, {}};
    }
    Status s;
    counting_allocations(f >= 2, counted, mallocs, [&] { s = stepper.step(members, jobs); });
    EXPECT_TRUE(s.ok()) << s.message();
    for (const CrowdMember& m : members) EXPECT_TRUE(m.result.ok());
  }
  return counted;
}

TEST(Allocation, CrowdOnAThreadPoolAllocatesNothing) {
  ThreadPool pool(3);
  long mallocs = 0;
  EXPECT_EQ(crowd_allocations(pool, &mallocs), 0);
  EXPECT_EQ(mallocs, 0);
}

#ifdef CLOTHSIM_HAVE_TBB
TEST(Allocation, CrowdOnTbbAllocatesNothingCountingMallocToo) {
  TbbJobSystem tbb(3);
  long mallocs = 0;
  EXPECT_EQ(crowd_allocations(tbb, &mallocs), 0);
  EXPECT_EQ(mallocs, 0);
#ifndef CLOTHSIM_COUNT_MALLOC
  std::printf("malloc not counted in this build (sanitizers replace it)\n");
#endif
}
#endif

// One big garment with its XPBD pass in parts, stepped on a job system: nothing allocates after
// two steps, on the caller or the workers.
static long parts_allocations(JobSystem& jobs, long* mallocs) {
  scenes::SceneOverrides parts;
  parts.solver_parts = 4;
  auto scene = scenes::make_scene("s1-flag-128", parts);
  if (!scene) return -1;
  auto g = Garment::create(scene->asset, scene->settings);
  if (!g) return -1;
  Pose pose;
  long counted = 0;
  *mallocs = 0;
  for (int f = 0; f < 6; ++f) {
    scene->pose_at(double(f) / 60, pose);
    StepResult r;
    counting_allocations(f >= 2, counted, mallocs, [&] { r = g->step(pose, Real(1) / 60, jobs); });
    EXPECT_TRUE(r.ok());
  }
  return counted;
}

TEST(Allocation, OneGarmentInPartsOnAThreadPoolAllocatesNothing) {
  ThreadPool pool(2);
  long mallocs = 0;
  EXPECT_EQ(parts_allocations(pool, &mallocs), 0);
  EXPECT_EQ(mallocs, 0);
}

#ifdef CLOTHSIM_HAVE_TBB
TEST(Allocation, OneGarmentInPartsOnTbbAllocatesNothing) {
  TbbJobSystem tbb(2);
  long mallocs = 0;
  EXPECT_EQ(parts_allocations(tbb, &mallocs), 0);
  EXPECT_EQ(mallocs, 0);
}
#endif

#ifdef CLOTHSIM_COUNT_MALLOC
// The malloc counter itself counts (so the zero above is not a counter that never moves).
TEST(Allocation, TheMallocCounterSeesMallocOnAnyThread) {
  g_mallocs = 0;
  g_counting_mallocs = true;
  void* volatile here = std::malloc(64);
  std::thread([] {
    void* volatile there = std::malloc(64);
    std::free(there);
  }).join();
  g_counting_mallocs = false;
  std::free(here);
  EXPECT_GE(g_mallocs.load(), 2);
}
#endif
