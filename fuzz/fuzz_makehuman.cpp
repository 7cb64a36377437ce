// SPDX-License-Identifier: MIT
//
// Fuzz target: the MakeHuman readers (raw OBJ, MPFB2 rig, weights, .mhclo, MPFB2 pose). The first
// byte picks the reader (makehuman_fixtures.h); the rest is written to a file it reads, against
// small fixed companion files. Any input must give a value or an error, never a crash or a throw.
#include <unistd.h>

#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "clothsim/clothsim.h"
#include "makehuman_fixtures.h"

namespace {

namespace fz = clothsim::fuzz;

const std::string& directory() {
  static const std::string dir = [] {
    const std::string d =
        (std::filesystem::temp_directory_path() / ("clothsim-fuzz-mh-" + std::to_string(getpid()))).string() + "/";
    std::filesystem::create_directories(d);
    std::ofstream(d + "body.obj") << fz::kBodyObj;
    std::ofstream(d + "rig.json") << fz::kRigJson;
    std::ofstream(d + "weights.json") << fz::kWeightsJson;
    std::ofstream(d + "garment.obj") << fz::kGarmentObj;
    static const std::string* const to_remove = new std::string(d);  // outlives `dir` at exit
    std::atexit([] {
      std::error_code ignored;
      std::filesystem::remove_all(*to_remove, ignored);
    });
    return d;
  }();
  return dir;
}

void check_finite(const clothsim::TriangleMesh& mesh) {
  for (const clothsim::Vec3& p : mesh.positions)
    if (!p.allFinite()) __builtin_trap();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  const std::string& dir = directory();
  const std::string input = dir + "input";
  std::ofstream(input, std::ios::binary)
      .write(reinterpret_cast<const char*>(data + 1), static_cast<std::streamsize>(size - 1));
  using clothsim::io::load_rigged_body;
  switch (static_cast<fz::MakeHumanReader>(data[0] % 5)) {
    case fz::MakeHumanReader::kObj:
      if (auto obj = clothsim::io::read_obj(input); obj)
        for (const clothsim::Triangle& t : obj->triangles)
          for (std::uint32_t v : t.v)
            if (v >= obj->positions.size()) __builtin_trap();
      break;
    case fz::MakeHumanReader::kRig:
      if (auto body = load_rigged_body(dir + "body.obj", input, dir + "weights.json"); body)
        check_finite(body->body.skin.mesh);
      break;
    case fz::MakeHumanReader::kWeights:
      if (auto body = load_rigged_body(dir + "body.obj", dir + "rig.json", input); body)
        for (const clothsim::SkinWeights& w : body->body.skin.weights)
          if (!(std::abs(w.sum() - 1) < 1e-3f)) __builtin_trap();
      break;
    case fz::MakeHumanReader::kMhclo: {
      static const auto body = load_rigged_body(dir + "body.obj", dir + "rig.json", dir + "weights.json");
      if (!body) __builtin_trap();
      std::filesystem::copy_file(input, dir + "input.mhclo", std::filesystem::copy_options::overwrite_existing);
      if (auto garment = clothsim::io::load_mhclo(dir + "input.mhclo", *body); garment) {
        check_finite(garment->mesh);
        for (std::uint32_t v : garment->hidden_body_vertices)
          if (v >= body->body.skin.mesh.positions.size()) __builtin_trap();
      }
      break;
    }
    case fz::MakeHumanReader::kPose: {
      static const auto body = load_rigged_body(dir + "body.obj", dir + "rig.json", dir + "weights.json");
      if (!body) __builtin_trap();
      if (auto pose = clothsim::io::load_mpfb_pose(input, body->body.skeleton); pose)
        for (const clothsim::JointTransform& j : *pose)
          if (!j.translation.allFinite() || !j.rotation.coeffs().allFinite()) __builtin_trap();
      break;
    }
  }
  return 0;
}
