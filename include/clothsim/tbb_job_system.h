// SPDX-License-Identifier: MIT
//
// A JobSystem on oneTBB (Debian libtbb-dev), header-only: the library itself does not need TBB.
// Include it where TBB is linked (find_package(TBB) and TBB::tbb in CMake). The tasks of a batch
// run in a task arena of `threads` threads in all, the caller included, with TBB's own stealing.
#pragma once

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include "clothsim/job_system.h"

namespace clothsim {

class TbbJobSystem final : public JobSystem {
 public:
  /// threads < 1 is taken as 1.
  explicit TbbJobSystem(int threads) : m_arena(threads > 1 ? threads : 1, /*reserved_for_masters=*/1) {}

  int thread_count() const override { return m_arena.max_concurrency(); }

  void parallel_for(std::size_t count, TaskFunction task, void* context) override {
    if (count == 0) return;
    m_arena.execute([&] {
      // One index per range: the tasks are whole garments or parts of one, so grain 1 balances best.
      tbb::parallel_for(tbb::blocked_range<std::size_t>(0, count, 1), [&](const tbb::blocked_range<std::size_t>& r) {
        for (std::size_t i = r.begin(); i != r.end(); ++i) task(context, i);
      });
    });
  }

 private:
  mutable tbb::task_arena m_arena;
};

}  // namespace clothsim
