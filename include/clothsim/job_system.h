// SPDX-License-Identifier: MIT
//
// The seam through which the library hands out parallel work: the garments of a crowd
// (crowd.h), and the stages of one big garment (Garment::step with a JobSystem). An engine implements JobSystem over its own
// scheduler; the library ships a serial one (what it uses unless told otherwise: it never starts
// threads behind the caller's back) and a small fixed thread pool. "N threads" always means N
// threads working in all, the calling thread included.
#pragma once

#include <cstddef>
#include <memory>

namespace clothsim {

/// One batch of independent tasks: task(context, i) for every i in [0, count).
using TaskFunction = void (*)(void* context, std::size_t index);

class JobSystem {
 public:
  virtual ~JobSystem() = default;
  /// Threads that run tasks, the caller included (>= 1).
  virtual int thread_count() const = 0;
  /// Calls task(context, i) exactly once for every i in [0, count) and returns when every call
  /// has returned. Calls may run on any thread, in any order, at once; the calling thread takes
  /// part. An implementation must not allocate per call (step() promises no allocation).
  virtual void parallel_for(std::size_t count, TaskFunction task, void* context) = 0;
};

/// Runs every task on the calling thread, in index order.
class SerialJobSystem final : public JobSystem {
 public:
  int thread_count() const override { return 1; }
  void parallel_for(std::size_t count, TaskFunction task, void* context) override;
};

/// `threads − 1` worker threads started once, plus the caller. Thread k (the caller is 0) first
/// runs task k, so a batch of one task per thread puts the same work on the same thread every
/// time and its data stays in that core's cache; the other tasks are claimed one at a time from
/// a shared counter, so uneven tasks balance themselves, and a thread's own task not yet started
/// when the others run out is taken by whichever thread is free. Between batches a worker spins for
/// up to 200 µs (the batches of one step come microseconds apart), then sleeps. parallel_for is
/// not re-entrant (a task must not call it on the same pool); calls from several threads take turns.
class ThreadPool final : public JobSystem {
 public:
  /// threads < 1 is taken as 1 (no workers: everything runs on the caller).
  explicit ThreadPool(int threads);
  ~ThreadPool() override;
  ThreadPool(const ThreadPool&) = delete;
  ThreadPool& operator=(const ThreadPool&) = delete;

  int thread_count() const override;
  void parallel_for(std::size_t count, TaskFunction task, void* context) override;

 private:
  struct Impl;
  std::unique_ptr<Impl> m_impl;
};

}  // namespace clothsim
