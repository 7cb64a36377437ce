// SPDX-License-Identifier: MIT
//
// The job-system seam and the crowd: every task runs exactly once on any pool size, and a crowd
// gives every garment the same bits whatever the job system, the thread count or the order the
// tasks run in (a test-only job system shuffles them across threads of its own).
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <random>
#include <thread>
#include <vector>

#include "clothsim/clothsim.h"
#include "scenes.h"
#ifdef CLOTHSIM_HAVE_TBB
#include "clothsim/tbb_job_system.h"
#endif

using namespace clothsim;

namespace {

// Runs a batch's tasks in a shuffled order, spread round-robin over threads it starts per batch
// (test-only: it allocates, which a real job system must not).
class ShuffledJobSystem final : public JobSystem {
 public:
  ShuffledJobSystem(int threads, unsigned seed) : m_threads(threads), m_random(seed) {}
  int thread_count() const override { return m_threads; }
  void parallel_for(std::size_t count, TaskFunction task, void* context) override {
    std::vector<std::size_t> order(count);
    for (std::size_t i = 0; i < count; ++i) order[i] = i;
    std::shuffle(order.begin(), order.end(), m_random);
    std::vector<std::thread> threads;
    for (int t = 1; t < m_threads; ++t)
      threads.emplace_back([&, t] {
        for (std::size_t k = static_cast<std::size_t>(t); k < count; k += static_cast<std::size_t>(m_threads)) task(context, order[k]);
      });
    for (std::size_t k = 0; k < count; k += static_cast<std::size_t>(m_threads)) task(context, order[k]);
    for (std::thread& t : threads) t.join();
  }

 private:
  int m_threads;
  std::mt19937 m_random;
};

struct Counts {
  std::vector<std::atomic<int>> calls;
  explicit Counts(std::size_t n) : calls(n) {}
};

void count_call(void* context, std::size_t i) { static_cast<Counts*>(context)->calls[i].fetch_add(1); }

}  // namespace

TEST(ThreadPool, RunsEveryTaskExactlyOnceOnAnyPoolSize) {
  for (int threads : {1, 2, 3, 4, 8}) {
    ThreadPool pool(threads);
    EXPECT_EQ(pool.thread_count(), threads);
    for (std::size_t count : {std::size_t(0), std::size_t(1), std::size_t(2), std::size_t(7), std::size_t(1000)})
      for (int round = 0; round < 50; ++round) {
        Counts counts(count);
        pool.parallel_for(count, &count_call, &counts);
        for (std::size_t i = 0; i < count; ++i) ASSERT_EQ(counts.calls[i].load(), 1) << threads << " threads, task " << i << " of " << count;
      }
  }
#ifdef CLOTHSIM_HAVE_TBB
  for (int threads : {1, 2, 4}) {
    TbbJobSystem tbb(threads);
    EXPECT_EQ(tbb.thread_count(), threads);
    for (std::size_t count : {std::size_t(0), std::size_t(1), std::size_t(7), std::size_t(1000)}) {
      Counts counts(count);
      tbb.parallel_for(count, &count_call, &counts);
      for (std::size_t i = 0; i < count; ++i) ASSERT_EQ(counts.calls[i].load(), 1) << "tbb, " << threads << " threads";
    }
  }
#endif
  EXPECT_EQ(ThreadPool(0).thread_count(), 1);
  EXPECT_EQ(SerialJobSystem().thread_count(), 1);
}

// Calls from several threads at once take turns; none is lost.
TEST(ThreadPool, CallsFromSeveralThreadsTakeTurns) {
  ThreadPool pool(3);
  std::vector<std::thread> callers;
  std::atomic<int> wrong{0};
  for (int c = 0; c < 3; ++c)
    callers.emplace_back([&] {
      for (int round = 0; round < 100; ++round) {
        Counts counts(37);
        pool.parallel_for(37, &count_call, &counts);
        for (std::size_t i = 0; i < 37; ++i) wrong += counts.calls[i].load() != 1;
      }
    });
  for (std::thread& t : callers) t.join();
  EXPECT_EQ(wrong.load(), 0);
}

namespace {

// A crowd of mixed assets: three characters sharing one asset at different phases of the walk,
// two s3-legs skirts and a flag; returns each garment's final-position hash.
std::vector<std::uint64_t> crowd_hashes(JobSystem& jobs, int frames = 25) {
  struct Member {
    scenes::Scene scene;
    double phase;
  };
  std::vector<Member> scenes;
  for (const auto& [name, phase] : {std::pair<const char*, double>{"character", 0.0},
                                    {"character", 0.3},
                                    {"character", 0.6},
                                    {"s3-legs", 0.0},
                                    {"s3-legs", 0.5},
                                    {"s1-flag-32", 0.0}}) {
    auto s = scenes::make_scene(name);
    EXPECT_TRUE(s.ok());
    scenes.push_back(Member{std::move(s.value()), phase});
  }
  scenes[1].scene.asset = scenes[0].scene.asset;  // shared assets
  scenes[2].scene.asset = scenes[0].scene.asset;
  std::vector<Garment> garments;
  for (const Member& m : scenes) {
    auto g = Garment::create(m.scene.asset, m.scene.settings);
    EXPECT_TRUE(g.ok());
    garments.push_back(std::move(g.value()));
  }
  std::vector<Pose> poses(scenes.size());
  std::vector<CrowdMember> members(scenes.size());
  CrowdStepper stepper;
  for (int f = 1; f <= frames; ++f) {
    for (std::size_t i = 0; i < scenes.size(); ++i) {
      const Real dt = Real(1) / scenes[i].scene.fps * (i % 2 == 0 ? Real(1) : Real(1.2));  // own dt each
      scenes[i].scene.pose_at(scenes[i].phase + double(f) * double(dt), poses[i]);
      members[i] = CrowdMember{&garments[i], &poses[i], dt, {}};
    }
    const Status s = stepper.step(members, jobs);
    EXPECT_TRUE(s.ok()) << s.message();
    for (const CrowdMember& m : members) EXPECT_TRUE(m.result.ok());
  }
  std::vector<std::uint64_t> hashes;
  for (const Garment& g : garments) hashes.push_back(hash_positions(g.positions()));
  return hashes;
}

}  // namespace

TEST(Crowd, EveryGarmentGetsTheSameBitsForAnyThreadCountAndJobSystem) {
  SerialJobSystem serial;
  const std::vector<std::uint64_t> reference = crowd_hashes(serial);
  ASSERT_EQ(reference.size(), 6u);
  EXPECT_NE(reference[0], reference[1]);  // the phases differ, so do the results
  for (int threads : {1, 2, 3, 4}) {
    ThreadPool pool(threads);
    EXPECT_EQ(crowd_hashes(pool), reference) << threads << " threads";
    ShuffledJobSystem shuffled(threads, 17u + unsigned(threads));
    EXPECT_EQ(crowd_hashes(shuffled), reference) << threads << " shuffled threads";
#ifdef CLOTHSIM_HAVE_TBB
    TbbJobSystem tbb(threads);
    EXPECT_EQ(crowd_hashes(tbb), reference) << threads << " TBB threads";
#endif
  }
}

// The same garments stepped one by one, without a crowd: the crowd changes nothing.
TEST(Crowd, MatchesStepsOutsideACrowd) {
  SerialJobSystem serial;
  auto scene = scenes::make_scene("s3-legs");
  ASSERT_TRUE(scene.ok());
  auto alone = Garment::create(scene->asset, scene->settings);
  auto in_crowd = Garment::create(scene->asset, scene->settings);
  ASSERT_TRUE(alone.ok() && in_crowd.ok());
  ThreadPool pool(2);
  CrowdStepper stepper;
  Pose pose;
  for (int f = 1; f <= 30; ++f) {
    scene->pose_at(double(f) / 60, pose);
    ASSERT_TRUE(alone->step(pose, Real(1) / 60).ok());
    CrowdMember m{&in_crowd.value(), &pose, Real(1) / 60, {}};
    ASSERT_TRUE(stepper.step(Span<CrowdMember>(&m, 1), pool).ok());
  }
  EXPECT_EQ(hash_positions(alone->positions()), hash_positions(in_crowd->positions()));
}

TEST(Crowd, RefusesMissingAndRepeatedGarments) {
  auto scene = scenes::make_scene("s1-flag-32");
  ASSERT_TRUE(scene.ok());
  auto g = Garment::create(scene->asset, scene->settings);
  ASSERT_TRUE(g.ok());
  Pose pose;
  scene->pose_at(0, pose);
  SerialJobSystem serial;
  CrowdStepper stepper;
  std::vector<CrowdMember> twice{{&g.value(), &pose, Real(1) / 60, {}}, {&g.value(), &pose, Real(1) / 60, {}}};
  const Status repeated = stepper.step(twice, serial);
  ASSERT_FALSE(repeated.ok());
  EXPECT_NE(repeated.message().find("listed twice"), std::string::npos);
  EXPECT_EQ(g->time(), 0.0);  // nothing was stepped
  std::vector<CrowdMember> missing{{&g.value(), nullptr, Real(1) / 60, {}}};
  EXPECT_FALSE(stepper.step(missing, serial).ok());
  // A bad dt is the garment's own error, reported per member.
  std::vector<CrowdMember> bad_dt{{&g.value(), &pose, Real(-1), {}}};
  ASSERT_TRUE(stepper.step(bad_dt, serial).ok());
  EXPECT_EQ(bad_dt[0].result.status, StepStatus::kInvalidDt);
  EXPECT_TRUE(stepper.step(Span<CrowdMember>(), serial).ok());  // an empty crowd
}

namespace {

// A 100 × 100 flag pinned along its top row, its XPBD pass in `parts` parts (four of about
// 2500 particles), with wind: `frames` steps on `jobs` (null: Garment::step without a job
// system), on `kernels`; returns the final-position hash.
std::uint64_t parts_hash(JobSystem* jobs, int parts, int passes = 1, int frames = 12, KernelPath kernels = KernelPath::kAuto) {
  const TriangleMesh mesh = scenes::make_grid(100, 100, Vec3(-0.5f, 1, 0), Vec3(1, 0, 0), Vec3(0, -1, 0));
  std::vector<Pin> pins;
  for (std::uint32_t c = 0; c < 100; ++c) pins.push_back(Pin{c, kWorldJoint});
  BuildSettings b;
  b.springs.total_mass = 1;
  b.springs.solver_parts = parts;
  auto asset = build_cloth(mesh, pins, b);
  EXPECT_TRUE(asset.ok());
  GarmentSettings s;
  s.integrator = Integrator::kXpbd;
  s.substeps = 2;
  s.xpbd.passes = passes;
  s.kernels = kernels;
  s.wind.velocity = Vec3(0, 0, 3);
  auto g = Garment::create(asset.value(), s);
  EXPECT_TRUE(g.ok());
  Pose pose;
  for (int f = 0; f < frames; ++f) {
    const StepResult r = jobs ? g->step(pose, Real(1) / 60, *jobs) : g->step(pose, Real(1) / 60);
    EXPECT_TRUE(r.ok());
  }
  return hash_positions(g->positions());
}

}  // namespace

// One garment's pass in parts, projected at once: the same bits as on one thread, for 1 to 4
// threads on every job system (with one pass per substep, and with XPBD's multipliers), with the
// double passes and the float ones.
TEST(Parts, OneGarmentGetsTheSameBitsForAnyThreadCountAndJobSystem) {
  for (KernelPath kernels : {KernelPath::kAuto, KernelPath::kFloat})
    for (int passes : {1, 2}) {
      const auto hash = [&](JobSystem* jobs) { return parts_hash(jobs, 4, passes, 12, kernels); };
      const std::string what = std::to_string(passes) + " passes" + (kernels == KernelPath::kFloat ? ", float" : "");
      const std::uint64_t reference = hash(nullptr);
      SerialJobSystem serial;
      EXPECT_EQ(hash(&serial), reference) << what;
      for (int threads : {1, 2, 3, 4}) {
        ThreadPool pool(threads);
        EXPECT_EQ(hash(&pool), reference) << threads << " threads, " << what;
        ShuffledJobSystem shuffled(threads, 29u + unsigned(threads));
        EXPECT_EQ(hash(&shuffled), reference) << threads << " shuffled threads, " << what;
#ifdef CLOTHSIM_HAVE_TBB
        TbbJobSystem tbb(threads);
        EXPECT_EQ(hash(&tbb), reference) << threads << " TBB threads, " << what;
#endif
      }
    }
}

// Every scene stepped alone with a job system (its pass in four parts where it has the particles
// for them: the 64² and 128² flags; elsewhere the shared loops are skinning and output): the
// bits of stepping it without one, for 1 to 4 threads on every job system.
TEST(Parts, EverySceneGetsTheSameBitsForAnyThreadCountAndJobSystem) {
  scenes::SceneOverrides in_parts;
  in_parts.solver_parts = 4;
  for (const std::string& name : scenes::scene_names()) {
    auto scene = scenes::make_scene(name, in_parts);
    ASSERT_TRUE(scene.ok()) << name;
    const auto hash = [&](JobSystem* jobs) {
      auto g = Garment::create(scene->asset, scene->settings);
      EXPECT_TRUE(g.ok()) << name;
      Pose pose;
      for (int f = 1; f <= 6; ++f) {
        scene->pose_at(double(f) / scene->fps, pose);
        const StepResult r = jobs ? g->step(pose, Real(1) / scene->fps, *jobs) : g->step(pose, Real(1) / scene->fps);
        EXPECT_TRUE(r.ok()) << name;
      }
      return hash_positions(g->positions());
    };
    const std::uint64_t reference = hash(nullptr);
    for (int threads : {1, 2, 3, 4}) {
      ThreadPool pool(threads);
      EXPECT_EQ(hash(&pool), reference) << name << ", " << threads << " threads";
      ShuffledJobSystem shuffled(threads, 41u + unsigned(threads));
      EXPECT_EQ(hash(&shuffled), reference) << name << ", " << threads << " shuffled threads";
#ifdef CLOTHSIM_HAVE_TBB
      TbbJobSystem tbb(threads);
      EXPECT_EQ(hash(&tbb), reference) << name << ", " << threads << " TBB threads";
#endif
    }
  }
}

// The parts change the Gauss–Seidel order (the seams are projected after the parts), so the
// result differs from the whole pass; one part is the whole pass, whatever the job system.
TEST(Parts, OnePartIsTheWholePassAndMorePartsAnotherOrder) {
  ThreadPool pool(2);
  const std::uint64_t whole = parts_hash(nullptr, 1);
  EXPECT_EQ(parts_hash(&pool, 1), whole);
  EXPECT_NE(parts_hash(nullptr, 4), whole);
  EXPECT_EQ(parts_hash(nullptr, 64), parts_hash(nullptr, 4));  // at least 2048 particles a part: 4 here
}

TEST(Parts, BadCountsAreRefused) {
  const TriangleMesh mesh = scenes::make_grid(4, 4, Vec3(0, 1, 0), Vec3(1, 0, 0), Vec3(0, -1, 0));
  for (int parts : {0, -1, 65}) {
    BuildSettings b;
    b.springs.solver_parts = parts;
    auto asset = build_cloth(mesh, {Pin{0, kWorldJoint}}, b);
    ASSERT_FALSE(asset.ok()) << parts;
    EXPECT_NE(asset.message().find("solver_parts"), std::string::npos) << asset.message();
  }
}
