// SPDX-License-Identifier: MIT
//
// The wind field with its seeded phases drawn once (internal; the per-step fast path).
#pragma once

#include "clothsim/forces.h"

namespace clothsim::detail {

class WindField {
 public:
  WindField() = default;
  explicit WindField(const WindSettings& settings);
  Vec3 at(const Vec3& p, Real t) const;
  const WindSettings& settings() const { return m_settings; }

 private:
  WindSettings m_settings;
  Real m_speed = 0;
  Real m_gust_phase[2] = {0, 0};
  Vec3 m_turb_dir[3][2];
  Real m_turb_phase[3][2] = {};
};

}  // namespace clothsim::detail
