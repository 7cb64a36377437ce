// SPDX-License-Identifier: MIT
//
// SerialJobSystem and ThreadPool. The pool's workers sleep on a condition variable between
// batches; a batch publishes its task under the mutex, then every thread (the caller too) claims
// indices from an atomic counter until none is left, and the caller waits until the last worker
// has left the batch. Nothing allocates after the constructor.
#include "clothsim/job_system.h"

#include <atomic>
#include <condition_variable>
#include <mutex>
#include <thread>
#include <vector>

#include "clothsim/assert.h"

namespace clothsim {

void SerialJobSystem::parallel_for(std::size_t count, TaskFunction task, void* context) {
  for (std::size_t i = 0; i < count; ++i) task(context, i);
}

struct ThreadPool::Impl {
  std::vector<std::thread> workers;
  std::mutex call_mutex;  // one batch at a time
  std::mutex mutex;       // guards the fields below
  std::condition_variable wake, finished;
  TaskFunction task = nullptr;
  void* context = nullptr;
  std::size_t count = 0;
  std::uint64_t batch = 0;  // incremented for every published batch
  std::size_t busy = 0;     // workers that have not yet left the current batch
  bool stop = false;
  std::atomic<std::size_t> next{0};

  void run_claimed() {
    for (std::size_t i = next.fetch_add(1, std::memory_order_relaxed); i < count; i = next.fetch_add(1, std::memory_order_relaxed))
      task(context, i);
  }

  void work() {
    std::uint64_t seen = 0;
    std::unique_lock<std::mutex> lock(mutex);
    for (;;) {
      wake.wait(lock, [&] { return stop || batch != seen; });
      if (stop) return;
      seen = batch;
      lock.unlock();
      run_claimed();
      lock.lock();
      if (--busy == 0) finished.notify_one();
    }
  }
};

ThreadPool::ThreadPool(int threads) : m_impl(std::make_unique<Impl>()) {
  const int workers = threads > 1 ? threads - 1 : 0;
  m_impl->workers.reserve(static_cast<std::size_t>(workers));
  for (int i = 0; i < workers; ++i) m_impl->workers.emplace_back([impl = m_impl.get()] { impl->work(); });
}

ThreadPool::~ThreadPool() {
  {
    const std::lock_guard<std::mutex> lock(m_impl->mutex);
    m_impl->stop = true;
  }
  m_impl->wake.notify_all();
  for (std::thread& t : m_impl->workers) t.join();
}

int ThreadPool::thread_count() const { return static_cast<int>(m_impl->workers.size()) + 1; }

void ThreadPool::parallel_for(std::size_t count, TaskFunction task, void* context) {
  Impl& p = *m_impl;
  if (count == 0) return;
  if (p.workers.empty() || count == 1) {  // nothing to share: no wake-up cost
    for (std::size_t i = 0; i < count; ++i) task(context, i);
    return;
  }
  const std::lock_guard<std::mutex> call(p.call_mutex);
  {
    const std::lock_guard<std::mutex> lock(p.mutex);
    CLOTHSIM_ASSERT(p.busy == 0, "ThreadPool::parallel_for: a batch is still running");
    p.task = task;
    p.context = context;
    p.count = count;
    p.next.store(0, std::memory_order_relaxed);
    p.busy = p.workers.size();
    ++p.batch;
  }
  p.wake.notify_all();
  p.run_claimed();
  std::unique_lock<std::mutex> lock(p.mutex);
  p.finished.wait(lock, [&] { return p.busy == 0; });
}

}  // namespace clothsim
