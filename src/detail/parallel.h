// SPDX-License-Identifier: MIT
//
// Splitting one stage's loop over a JobSystem. Every loop split here writes only its own items,
// so the result is the same bits for any split, thread count or job system. A loop shorter than
// its grain (chosen by measurement: what a hand-over costs against the work it shares) runs
// inline on the caller, with no hand-over at all.
#pragma once

#include <algorithm>
#include <cstddef>

#include "clothsim/job_system.h"

namespace clothsim::detail {

/// [begin, end) of a stage's items (vertices, particles, triangles, runs).
struct IndexRange {
  std::size_t begin = 0, end = 0;
};

/// Grain of the per-vertex loops (output, normals, skinning), in items: about 10 µs of work
/// (the pool's hand-over costs about 2 µs on 2 cores). The per-substep particle loops
/// (prediction, velocity, limits) are not split: they stream memory, and on the 2-core machine
/// two threads ran them slower than one (docs/performance.md).
constexpr std::size_t kVertexGrain = 4096;

/// True when `jobs` would share work (more than one thread).
inline bool shares_work(const JobSystem* jobs) { return jobs != nullptr && jobs->thread_count() > 1; }

/// f(IndexRange) over [0, n) in chunks of at least `grain` items (a few per thread, for balance).
template <class F>
void for_each_chunk(JobSystem* jobs, std::size_t n, std::size_t grain, const F& f) {
  const std::size_t most = shares_work(jobs) ? 4 * static_cast<std::size_t>(jobs->thread_count()) : 1;
  const std::size_t chunks = std::min(most, std::max<std::size_t>(1, n / std::max<std::size_t>(1, grain)));
  if (chunks <= 1) {
    f(IndexRange{0, n});
    return;
  }
  struct Context {
    const F* f;
    std::size_t n, size;
  } context{&f, n, (n + chunks - 1) / chunks};
  jobs->parallel_for(
      chunks,
      [](void* c, std::size_t i) {
        const Context& k = *static_cast<const Context*>(c);
        const std::size_t begin = std::min(k.n, i * k.size);
        (*k.f)(IndexRange{begin, std::min(k.n, begin + k.size)});
      },
      &context);
}

/// f(i) for every i in [0, count), each a task of its own (items that are already big: parts).
template <class F>
void for_each_task(JobSystem* jobs, std::size_t count, const F& f) {
  if (!shares_work(jobs) || count <= 1) {
    for (std::size_t i = 0; i < count; ++i) f(i);
    return;
  }
  jobs->parallel_for(count, [](void* c, std::size_t i) { (*static_cast<const F*>(c))(i); }, const_cast<F*>(&f));
}

}  // namespace clothsim::detail
