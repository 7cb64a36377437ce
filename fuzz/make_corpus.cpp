// SPDX-License-Identifier: MIT
//
// Writes the seed corpora of the fuzz targets: make_corpus IMPORT_DIR STEP_DIR ASSET_DIR
// MAKEHUMAN_DIR. MakeHuman seeds are the fixtures of makehuman_fixtures.h, one per reader. Import
// seeds are small procedural files of each format the importer's hints name; step seeds are
// pseudo-random byte strings (every byte string is a valid input of the step target); asset
// seeds are saved assets of small cloths (a first byte, then the file: see fuzz_asset.cpp).
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>

#include "clothsim/clothsim.h"
#include "makehuman_fixtures.h"

namespace {

void write(const std::filesystem::path& p, const std::string& bytes) { std::ofstream(p, std::ios::binary) << bytes; }

std::string grid_obj(int n) {
  std::string s;
  for (int r = 0; r < n; ++r)
    for (int c = 0; c < n; ++c) s += "v " + std::to_string(c * 0.1) + " " + std::to_string(1 - r * 0.1) + " 0\n";
  for (int r = 0; r + 1 < n; ++r)
    for (int c = 0; c + 1 < n; ++c) {
      const int a = r * n + c + 1;
      s += "f " + std::to_string(a) + " " + std::to_string(a + 1) + " " + std::to_string(a + n + 1) + "\n";
      s += "f " + std::to_string(a) + " " + std::to_string(a + n + 1) + " " + std::to_string(a + n) + "\n";
    }
  return s;
}

// A 4 × 4 cloth pinned at a corner over a sphere, a strand, and a cloth on two joints with a
// capsule and a box: small files that reach every section.
void write_asset_seeds(const std::filesystem::path& dir) {
  using namespace clothsim;
  TriangleMesh grid;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) grid.positions.push_back(Vec3(Real(c) * 0.1f, 1 - Real(r) * 0.1f, 0));
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) {
      const auto id = [](int rr, int cc) { return static_cast<std::uint32_t>(rr * 4 + cc); };
      grid.triangles.push_back({{id(r, c), id(r + 1, c + 1), id(r, c + 1)}});
      grid.triangles.push_back({{id(r, c), id(r + 1, c), id(r + 1, c + 1)}});
    }
  BuildSettings b;
  ColliderProxy sphere;
  sphere.shape = ColliderShape::sphere(0.1f);
  b.proxies.push_back(sphere);
  const auto save = [&](const char* name, const Result<std::shared_ptr<const GarmentAsset>>& asset) {
    std::vector<std::uint8_t> bytes;
    if (!asset || !save_asset(*asset.value(), bytes)) return;
    for (char first : {'\0', '\1', '\2', '\3'}) write(dir / (std::string(name) + "-" + std::to_string(int(first))),
                                                   std::string(1, first) + std::string(bytes.begin(), bytes.end()));
  };
  save("cloth", build_cloth(grid, {Pin{0, kWorldJoint}}, b));
  BuildSettings strand;
  strand.springs.total_mass = 1;
  save("strand", build_strands({Vec3(0, 0, 0), Vec3(0, -0.1f, 0), Vec3(0, -0.2f, 0)}, {{0, 1}, {1, 2}}, {Pin{0, kWorldJoint}}, strand));
  BuildSettings jointed;
  ColliderProxy capsule;
  capsule.shape = ColliderShape::capsule(0.05f, 0.1f);
  capsule.joint = 1;
  ColliderProxy box;
  box.shape = ColliderShape::box(Vec3(0.1f, 0.1f, 0.1f));
  jointed.proxies = {capsule, box};
  jointed.springs.bend = BendModel::kDihedral;
  save("jointed", build_cloth(grid, {Pin{0, 0}, Pin{3, 1}}, jointed));
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 5) {
    std::fprintf(stderr, "usage: make_corpus IMPORT_DIR STEP_DIR ASSET_DIR MAKEHUMAN_DIR\n");
    return 2;
  }
  const std::filesystem::path import_dir = argv[1], step_dir = argv[2], asset_dir = argv[3], makehuman_dir = argv[4];
  std::filesystem::create_directories(makehuman_dir);
  namespace fz = clothsim::fuzz;
  const auto reader = [](fz::MakeHumanReader r) { return std::string(1, static_cast<char>(r)); };
  write(makehuman_dir / "body.obj", reader(fz::MakeHumanReader::kObj) + fz::kBodyObj);
  write(makehuman_dir / "rig.json", reader(fz::MakeHumanReader::kRig) + fz::kRigJson);
  write(makehuman_dir / "weights.json", reader(fz::MakeHumanReader::kWeights) + fz::kWeightsJson);
  write(makehuman_dir / "garment.mhclo", reader(fz::MakeHumanReader::kMhclo) + fz::kMhclo);
  write(makehuman_dir / "pose.json", reader(fz::MakeHumanReader::kPose) + fz::kPoseJson);
  std::filesystem::create_directories(import_dir);
  std::filesystem::create_directories(step_dir);
  std::filesystem::create_directories(asset_dir);
  write_asset_seeds(asset_dir);
  // First byte: the hint index of fuzz_import (0 obj, 1 gltf, 2 glb, 3 x, 4 fbx, 5 dae, 6 ply, 7 stl),
  // plus 8 to load a garment instead of a body.
  write(import_dir / "grid.obj", std::string(1, '\0') + grid_obj(4));
  write(import_dir / "garment-grid.obj", std::string(1, '\x08') + grid_obj(4));
  write(import_dir / "coloured.obj", std::string(1, '\0') + "v 0 0 0 1 0 0\nv 1 0 0 0 1 0\nv 0 1 0 0 0 1\nf 1 2 3\n");
  // A glTF triangle with its buffer as a data URI: 3 float positions, 3 ushort indices.
  write(import_dir / "triangle.gltf",
        std::string(1, '\1') +
            R"({"asset":{"version":"2.0"},"scene":0,"scenes":[{"nodes":[0]}],"nodes":[{"mesh":0}],)"
            R"("meshes":[{"primitives":[{"attributes":{"POSITION":1},"indices":0}]}],)"
            R"("buffers":[{"byteLength":44,"uri":"data:application/octet-stream;base64,AAABAAIAAAAAAAAAAAAAAAAAAAAAAIA/AAAAAAAAAAAAAAAAAACAPwAAAAA="}],)"
            R"("bufferViews":[{"buffer":0,"byteOffset":0,"byteLength":6,"target":34963},{"buffer":0,"byteOffset":8,"byteLength":36,"target":34962}],)"
            R"("accessors":[{"bufferView":0,"componentType":5123,"count":3,"type":"SCALAR","max":[2],"min":[0]},)"
            R"({"bufferView":1,"componentType":5126,"count":3,"type":"VEC3","max":[1,1,0],"min":[0,0,0]}]})");
  write(import_dir / "triangle.x", std::string(1, '\3') +
                                       "xof 0303txt 0032\nMesh tri {\n 3;\n 0.0;0.0;0.0;,\n 1.0;0.0;0.0;,\n 0.0;1.0;0.0;;\n 1;\n 3;0,1,2;;\n}\n");
  write(import_dir / "triangle.dae",
        std::string(1, '\5') +
            R"(<?xml version="1.0"?><COLLADA xmlns="http://www.collada.org/2005/11/COLLADASchema" version="1.4.1">)"
            R"(<library_geometries><geometry id="g"><mesh><source id="p"><float_array id="a" count="9">0 0 0 1 0 0 0 1 0</float_array>)"
            R"(<technique_common><accessor source="#a" count="3" stride="3"><param name="X" type="float"/><param name="Y" type="float"/>)"
            R"(<param name="Z" type="float"/></accessor></technique_common></source><vertices id="v"><input semantic="POSITION" source="#p"/>)"
            R"(</vertices><triangles count="1"><input semantic="VERTEX" source="#v" offset="0"/><p>0 1 2</p></triangles></mesh>)"
            R"(</geometry></library_geometries><library_visual_scenes><visual_scene id="s"><node><instance_geometry url="#g"/></node>)"
            R"(</visual_scene></library_visual_scenes><scene><instance_visual_scene url="#s"/></scene></COLLADA>)");
  write(import_dir / "triangle.ply", std::string(1, '\6') +
                                         "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
                                         "element face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n");
  write(import_dir / "triangle.stl", std::string(1, '\7') +
                                         "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid t\n");
  std::mt19937 rng(2026);
  for (int i = 0; i < 16; ++i) {
    std::string bytes(64 + 64 * static_cast<std::size_t>(i), '\0');
    for (char& c : bytes) c = static_cast<char>(rng() & 0xff);
    write(step_dir / ("seed" + std::to_string(i)), bytes);
  }
  return 0;
}
