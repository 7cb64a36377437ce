// SPDX-License-Identifier: MIT
//
// Built when Bullet is not installed: clothsim-bench then prints clothsim rows only.
#include "bullet_scenes.h"

namespace clothsim::bench {

bool bullet_available() { return false; }

std::unique_ptr<BulletScene> make_bullet_scene(const std::string&, int, const std::vector<Vec3>&, const std::vector<Triangle>&) {
  return nullptr;
}

}  // namespace clothsim::bench
