// SPDX-License-Identifier: MIT
//
// SerialJobSystem and ThreadPool. A step of one garment hands the pool a few dozen small batches
// a frame, microseconds apart, so the workers spin for a while after a batch (a condition
// variable's wake-up costs tens of microseconds) before they sleep. A batch is published by
// bumping `batch`; every thread (the caller too) first claims its own index (thread k, task k),
// then indices from an atomic counter; the caller returns when every task has finished and no
// worker is still inside the batch. A worker that wakes late, after the others have done its
// task too, holds nothing up. Nothing allocates after the constructor.
#include "clothsim/job_system.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <condition_variable>
#include <mutex>
#include <thread>
#include <vector>

#if defined(__x86_64__) || defined(__i386__)
#include <immintrin.h>
#define CLOTHSIM_PAUSE() _mm_pause()
#else
#define CLOTHSIM_PAUSE() std::this_thread::yield()
#endif

namespace clothsim {

void SerialJobSystem::parallel_for(std::size_t count, TaskFunction task, void* context) {
  for (std::size_t i = 0; i < count; ++i) task(context, i);
}

namespace {
// How long a worker spins for the next batch before it sleeps: longer than the gaps between the
// batches of one step, much shorter than a frame.
constexpr auto kSpin = std::chrono::microseconds(200);
}  // namespace

struct ThreadPool::Impl {
  std::vector<std::thread> workers;
  std::mutex call_mutex;  // one batch at a time
  // The batch being run; read by workers once they see `batch` change, written only while no
  // worker is inside a batch.
  TaskFunction task = nullptr;
  void* context = nullptr;
  std::size_t count = 0;
  std::atomic<std::uint64_t> batch{0};   // id of the last published batch
  std::atomic<std::uint64_t> closed{0};  // id of the last batch whose tasks have all finished
  // Tasks [0, min(count, owners)) are each first offered to their own thread (run_claimed):
  // one per thread, up to the 64 bits of `own`.
  std::size_t owners = 1;
  std::atomic<std::uint64_t> own{0};     // which of those are claimed
  std::atomic<std::size_t> next{0};      // next index to claim from the shared counter
  std::atomic<std::size_t> done{0};      // tasks of this batch finished
  std::atomic<int> inside{0};            // workers between joining and leaving a batch
  std::atomic<int> sleepers{0};
  std::atomic<bool> stop{false};
  std::mutex sleep_mutex;
  std::condition_variable wake;

  // Thread `self` (the caller is 0) first runs task `self`, so that a batch of one task per
  // thread puts the same work on the same thread every time (its data stays in that core's
  // cache); then tasks from the shared counter; then any thread's own task not yet claimed (a
  // worker that wakes late holds nothing up).
  void run_claimed(std::size_t self) {
    std::size_t finished = 0;
    const std::size_t owned = std::min(count, owners);
    const auto claim_own = [&](std::size_t k) {
      const std::uint64_t bit = std::uint64_t(1) << k;
      if (own.fetch_or(bit, std::memory_order_relaxed) & bit) return;
      task(context, k);
      ++finished;
    };
    if (self < owned) claim_own(self);
    for (std::size_t i = next.fetch_add(1, std::memory_order_relaxed); i < count; i = next.fetch_add(1, std::memory_order_relaxed)) {
      task(context, i);
      ++finished;
    }
    for (std::size_t k = 0; k < owned; ++k) claim_own(k);
    if (finished > 0) done.fetch_add(finished, std::memory_order_release);
  }

  // Waits for a batch other than `seen` (or stop): spins first, then sleeps.
  std::uint64_t wait_for_batch(std::uint64_t seen) {
    const auto until = std::chrono::steady_clock::now() + kSpin;
    for (int k = 0;; ++k) {
      const std::uint64_t b = batch.load(std::memory_order_acquire);
      if (b != seen || stop.load(std::memory_order_relaxed)) return b;
      if ((k & 63) == 63 && std::chrono::steady_clock::now() > until) break;
      CLOTHSIM_PAUSE();
    }
    std::unique_lock<std::mutex> lock(sleep_mutex);
    sleepers.fetch_add(1);
    wake.wait(lock, [&] { return batch.load() != seen || stop.load(); });
    sleepers.fetch_sub(1);
    return batch.load(std::memory_order_acquire);
  }

  void work(std::size_t self) {
    std::uint64_t seen = 0;
    for (;;) {
      seen = wait_for_batch(seen);
      if (stop.load()) return;
      inside.fetch_add(1);
      // Still the batch seen and not closed: the caller waits for this worker before it reuses
      // the fields. Otherwise the caller may already be publishing another one: touch nothing.
      if (batch.load() == seen && closed.load() != seen) run_claimed(self);
      inside.fetch_sub(1, std::memory_order_release);
    }
  }

  void notify_sleepers() {
    if (sleepers.load() == 0) return;
    { const std::lock_guard<std::mutex> lock(sleep_mutex); }  // a worker is now either waiting or will see the batch
    wake.notify_all();
  }
};

ThreadPool::ThreadPool(int threads) : m_impl(std::make_unique<Impl>()) {
  const int workers = threads > 1 ? threads - 1 : 0;
  m_impl->owners = std::min<std::size_t>(std::size_t(workers) + 1, 64);
  m_impl->workers.reserve(static_cast<std::size_t>(workers));
  for (int i = 0; i < workers; ++i)
    m_impl->workers.emplace_back([impl = m_impl.get(), self = std::size_t(i) + 1] { impl->work(self); });
}

ThreadPool::~ThreadPool() {
  m_impl->stop.store(true);
  { const std::lock_guard<std::mutex> lock(m_impl->sleep_mutex); }
  m_impl->wake.notify_all();
  for (std::thread& t : m_impl->workers) t.join();
}

int ThreadPool::thread_count() const { return static_cast<int>(m_impl->workers.size()) + 1; }

void ThreadPool::parallel_for(std::size_t count, TaskFunction task, void* context) {
  Impl& p = *m_impl;
  if (count == 0) return;
  if (p.workers.empty() || count == 1) {  // nothing to share: no hand-over cost
    for (std::size_t i = 0; i < count; ++i) task(context, i);
    return;
  }
  const std::lock_guard<std::mutex> call(p.call_mutex);
  p.task = task;
  p.context = context;
  p.count = count;
  p.own.store(0, std::memory_order_relaxed);
  p.next.store(std::min(count, p.owners), std::memory_order_relaxed);
  p.done.store(0, std::memory_order_relaxed);
  const std::uint64_t id = p.batch.load(std::memory_order_relaxed) + 1;
  p.batch.store(id);  // publishes the fields above
  p.notify_sleepers();
  p.run_claimed(0);
  for (int k = 0; p.done.load(std::memory_order_acquire) != count; ++k) k < 1024 ? CLOTHSIM_PAUSE() : std::this_thread::yield();
  p.closed.store(id);
  for (int k = 0; p.inside.load(std::memory_order_acquire) != 0; ++k) k < 1024 ? CLOTHSIM_PAUSE() : std::this_thread::yield();
}

}  // namespace clothsim
