// SPDX-License-Identifier: MIT
//
// Fuzz target: bytes → load_body_from_memory or load_garment_from_memory. The first byte picks
// the format hint (low 3 bits) and the loader (bit 3: 0 body, 1 garment; one per input keeps the
// slow importer's throughput up). Any input must give a value or an error, never a crash or hang.
#include <cstdint>
#include <vector>

#include "clothsim/clothsim.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  static const char* const kHints[] = {"obj", "gltf", "glb", "x", "fbx", "dae", "ply", "stl"};
  const char* hint = kHints[data[0] % 8];
  const std::vector<std::uint8_t> bytes(data + 1, data + size);
  if ((data[0] & 8) == 0) {
    clothsim::Result<clothsim::Body> body = clothsim::io::load_body_from_memory(bytes, hint);
    if (body) {
      for (const clothsim::Vec3& p : body->skin.mesh.positions)
        if (!p.allFinite()) __builtin_trap();  // validate_body must have refused it
    }
  } else {
    clothsim::Result<clothsim::io::ImportedGarment> garment = clothsim::io::load_garment_from_memory(bytes, hint);
    if (garment) {
      for (std::uint32_t m : garment->source_to_mesh)
        if (m >= garment->mesh.vertex_count()) __builtin_trap();
    }
  }
  return 0;
}
