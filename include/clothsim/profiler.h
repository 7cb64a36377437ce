// SPDX-License-Identifier: MIT
//
// A profiler hook: named begin/end zones around every stage of Garment::step, for an engine's
// profiler (Tracy, Optick, Superluminal, a frame-graph of its own). No hooks are installed by
// default, and each zone then costs one well-predicted branch. StageTimings (garment.h) are the
// library's own always-on totals of the same stages.
//
// Zones nest: "clothsim.step" holds "clothsim.ease_in" (first step only; the pre-roll's own
// stage zones nest inside it), "clothsim.skin", "clothsim.proxies" (placement and broadphase),
// one "clothsim.substep" per substep (holding "clothsim.solve", "clothsim.limits" and
// "clothsim.collide") and "clothsim.output". Names are string literals: their addresses are
// stable and may be used as zone identifiers.
#pragma once

namespace clothsim {

struct ProfilerHooks {
  void (*begin_zone)(void* user, const char* name) = nullptr;
  void (*end_zone)(void* user, const char* name) = nullptr;
  void* user = nullptr;  ///< Passed back to both.
};

/// Installs hooks for every Garment (both or neither must be set; {} removes them) and returns the
/// previous ones. Install before stepping: the hooks are read without synchronisation, so they
/// must not change while another thread steps. The hooks are called from the stepping thread.
ProfilerHooks set_profiler_hooks(const ProfilerHooks& hooks);
const ProfilerHooks& profiler_hooks();

}  // namespace clothsim
