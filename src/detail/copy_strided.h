// SPDX-License-Identifier: MIT
//
// Copying per-vertex vectors into a caller's interleaved vertex buffer (internal): Garment's and
// RenderMesh's copy_positions / copy_normals.
#pragma once

#include <cstring>
#include <string>

#include "clothsim/result.h"
#include "clothsim/types.h"

namespace clothsim::detail {

/// xyz floats, one vertex every `stride` bytes (>= 12); `capacity` bounds dst.
inline Status copy_strided(Span<const Vec3> src, void* dst, std::size_t stride, std::size_t capacity) {
  if (dst == nullptr) return make_error(ErrorCode::kInvalidArgument, "destination is null");
  if (stride < 3 * sizeof(float)) return make_error(ErrorCode::kInvalidArgument, "stride must be >= 12 bytes");
  if (src.empty()) return {};
  if (capacity < (src.size() - 1) * stride + 3 * sizeof(float))
    return make_error(ErrorCode::kInvalidArgument, "destination is too small for " + std::to_string(src.size()) + " vertices");
  auto* out = static_cast<unsigned char*>(dst);
  for (std::size_t i = 0; i < src.size(); ++i) {
    const float xyz[3] = {src[i].x(), src[i].y(), src[i].z()};
    std::memcpy(out + i * stride, xyz, sizeof(xyz));
  }
  return {};
}

}  // namespace clothsim::detail
