// SPDX-License-Identifier: MIT
//
// An outfit: several garments on one body, inner first (a t-shirt under a poncho, a tube under
// a cape), stepped in one call. Each garment keeps its loose particles outside the garments
// under it as they are after their own step this frame (one way: an inner garment is not
// pushed by the ones over it), so nothing of an outer garment ends inside an inner one.
#pragma once

#include <cstddef>
#include <vector>

#include "clothsim/garment.h"

namespace clothsim {

class Outfit {
 public:
  /// Puts `garment` on over the layers already there (the first one added is the innermost).
  /// Errors: a garment for a skeleton with another joint count than the first layer's.
  Status add(Garment garment);

  std::size_t size() const { return m_layers.size(); }
  bool empty() const { return m_layers.empty(); }
  /// Layer i, 0 the innermost. Valid until the next add().
  Garment& layer(std::size_t i) { return m_layers[i]; }
  const Garment& layer(std::size_t i) const { return m_layers[i]; }

  /// Steps every layer to `pose`, inner first. The warnings of all layers together; the first
  /// layer whose step fails stops the outfit there (the ones over it are not stepped).
  StepResult step(const Pose& pose, Real dt);

 private:
  std::vector<Garment> m_layers;
  std::vector<const Garment*> m_under;  // scratch: the layers under the one being wired
};

}  // namespace clothsim
