// SPDX-License-Identifier: MIT
//
// The programs' --job-system option (demo and bench), header-only: whether TbbJobSystem exists
// depends on the program, which defines CLOTHSIM_HAVE_TBB when it links TBB.
#pragma once

#include <memory>
#include <string>

#include "clothsim/job_system.h"
#ifdef CLOTHSIM_HAVE_TBB
#include "clothsim/tbb_job_system.h"
#endif

namespace clothsim::scenes {

#ifdef CLOTHSIM_HAVE_TBB
constexpr bool kHaveTbb = true;
#else
constexpr bool kHaveTbb = false;
#endif

/// Turns "auto" into "tbb" when this program has TBB, else "pool"; returns why `kind` cannot be
/// used ("" when it can).
inline std::string resolve_job_system(std::string& kind) {
  if (kind == "auto") kind = kHaveTbb ? "tbb" : "pool";
  if (kind == "pool" || (kind == "tbb" && kHaveTbb)) return "";
  return "--job-system " + kind + ": this build has " + (kHaveTbb ? "pool and tbb" : "pool only (no libtbb-dev at build time)");
}

/// A resolved kind's job system of `threads` threads in all.
inline std::unique_ptr<JobSystem> make_job_system(const std::string& kind, int threads) {
#ifdef CLOTHSIM_HAVE_TBB
  if (kind == "tbb") return std::make_unique<TbbJobSystem>(threads);
#endif
  (void)kind;
  return std::make_unique<ThreadPool>(threads);
}

}  // namespace clothsim::scenes
