// SPDX-License-Identifier: MIT
//
// Profiler zones (clothsim/profiler.h): a branch each when no hooks are installed.
#pragma once

#include "clothsim/profiler.h"

namespace clothsim::detail {

inline void zone_begin(const char* name) {
  const ProfilerHooks& h = profiler_hooks();
  if (h.begin_zone != nullptr) h.begin_zone(h.user, name);
}
inline void zone_end(const char* name) {
  const ProfilerHooks& h = profiler_hooks();
  if (h.end_zone != nullptr) h.end_zone(h.user, name);
}

class ProfileZone {
 public:
  explicit ProfileZone(const char* name) : m_name(name) { zone_begin(name); }
  ~ProfileZone() { zone_end(m_name); }
  ProfileZone(const ProfileZone&) = delete;
  ProfileZone& operator=(const ProfileZone&) = delete;

 private:
  const char* m_name;
};

}  // namespace clothsim::detail
