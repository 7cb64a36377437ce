// SPDX-License-Identifier: MIT
#include "clothsim/outfit.h"

#include <string>
#include <utility>

namespace clothsim {

Status Outfit::add(Garment garment) {
  if (!m_layers.empty() && garment.asset().joint_count != m_layers[0].asset().joint_count)
    return make_error(ErrorCode::kInvalidArgument, "Outfit::add: a garment for " + std::to_string(garment.asset().joint_count) +
                                                       " joints over one for " + std::to_string(m_layers[0].asset().joint_count));
  m_layers.push_back(std::move(garment));
  // Every layer is told its inner ones again: the vector may have moved the garments (their
  // simulations, which the layers hold, stay where they are).
  for (std::size_t i = 1; i < m_layers.size(); ++i) {
    m_under.clear();
    for (std::size_t j = 0; j < i; ++j) m_under.push_back(&m_layers[j]);
    if (Status s = m_layers[i].set_inner_layers(m_under); !s) return s;
  }
  return {};
}

StepResult Outfit::step(const Pose& pose, Real dt) {
  StepResult all;
  for (Garment& g : m_layers) {
    const StepResult r = g.step(pose, dt);
    all.warnings |= r.warnings;
    if (!r.ok()) {
      all.status = r.status;
      all.message = r.message;
      return all;
    }
  }
  return all;
}

}  // namespace clothsim
