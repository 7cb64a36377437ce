// SPDX-License-Identifier: MIT
//
// Fuzz target: bytes → load_asset, and when it loads, Garment::create and five steps whose
// output must be finite. The first byte decides whether the trailer's checksum is recomputed
// first (odd: so mutations reach the section parser and validate_asset, not only the checksum
// test); the rest is the file. Any input must give an asset or an error, never a crash.
#include <cstdint>
#include <vector>

#include "clothsim/clothsim.h"
#include "serialize.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace clothsim;
  if (size < 1) return 0;
  std::vector<std::uint8_t> bytes(data + 1, data + size);
  if ((data[0] & 1) != 0 && bytes.size() >= 20) {
    const std::uint64_t h = detail::checksum(bytes.data(), bytes.size() - 8);
    for (int i = 0; i < 8; ++i) bytes[bytes.size() - 8 + std::size_t(i)] = static_cast<std::uint8_t>(h >> (8 * i));
  }
  Result<std::shared_ptr<const GarmentAsset>> asset = load_asset(bytes);
  if (!asset) return 0;
  if (!validate_asset(*asset.value())) __builtin_trap();  // load_asset must have refused it
  GarmentSettings settings;
  settings.integrator = (data[0] & 2) != 0 ? Integrator::kFastMassSpring : Integrator::kXpbd;
  Result<Garment> garment = Garment::create(asset.value(), settings);
  if (!garment) return 0;
  Pose pose;
  pose.joints.assign(asset.value()->joint_count, Transform::Identity());
  for (int f = 0; f < 5; ++f) {
    if (!garment->step(pose, 1 / 60.f).ok()) __builtin_trap();
    for (const Vec3& p : garment->positions())
      if (!p.allFinite()) __builtin_trap();
  }
  return 0;
}
